"""Neural policies as a search space: a genome is the flat weight vector of a small MLP.

The paper's closing direction ("end-to-end neural networks that map observations to
actions, potentially employing neuroevolution"), as components any domain can use:

- :class:`MLP`: the architecture (observation size in, action size out, hidden widths, the
  hidden activation; the output layer is linear: logits, or a continuous action before
  :func:`squash`). :meth:`MLP.forward` evaluates one policy, or **one policy per row** of a
  batch (a whole batch of duels in one call), with numpy or ``jax.numpy`` (traceable inside
  ``jax.jit``), so a domain simulated in JAX runs the networks inside its compiled step.
- :class:`NeuralPolicies`: the search space (encoding and phenotype ``"neural-mlp"``), one
  architecture per side (two sides may observe and act differently). Genomes are float32
  vectors; ``size`` is the number of non-zero connection weights, so GAME-MO's preference for
  smaller solutions means "fewer connections".
- :class:`GaussianMutation` (``neural-gaussian``) and :class:`IsoLineDD`
  (``neural-iso-line-dd``, Vassiliades & Mouret 2018, the default of pyribs and QDax for
  neural genomes), registered by the core. Both keep the first parent's connections
  (non-zero weights) and perturb those and every bias; then each connection is removed with
  probability ``prune`` and each absent one added (``N(0, sigma)``) with probability
  ``grow``: the structural part that lets sizes vary. ``prune = grow = 0`` is the plain
  operator of the literature.
- :func:`choose` (discrete actions: greedy, or a draw from the softmax, over the legal ones)
  and :func:`squash` (continuous actions into their bounds).

Why numpy here (not torch): the networks are small (hundreds to thousands of weights) and
are evaluated once per environment step; a batched numpy ``matmul`` over a batch's policies
costs microseconds, less than one torch call's dispatch on CPU (``benchmarks/neural.py``
measures both), and needs no extra dependency. Domains simulated in JAX pass
``xp=jax.numpy`` and get XLA (CPU or GPU) for free.

Determinism: networks are deterministic functions; a duel's random draws (:func:`choose`'s
``u``) must come from the duel's own ``numpy.random.default_rng(seed)``, never from a
generator shared by the batch, so an outcome never depends on its batch-mates.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from .components import SearchSpace, Variation
from .model import Side
from .options import Option

__all__ = ["MLP", "NeuralPolicies", "GaussianMutation", "IsoLineDD", "choose", "squash",
           "policy_options", "parse_hidden", "ENCODING", "ACTIVATIONS", "GAUSSIAN_OPTIONS",
           "ISO_LINE_DD_OPTIONS"]

#: the encoding and phenotype tag of neural genomes
ENCODING = "neural-mlp"
#: the hidden-layer activations
ACTIVATIONS = ("tanh", "relu")


def parse_hidden(text: str | Sequence[int]) -> tuple[int, ...]:
    """Hidden widths from ``"32"``, ``"64,64"`` or ``""`` (no hidden layer: a linear policy).

    >>> parse_hidden("64, 32")
    (64, 32)
    """
    if not isinstance(text, str):
        widths = tuple(int(w) for w in text)
    else:
        parts = [p.strip() for p in text.split(",") if p.strip()]
        try:
            widths = tuple(int(p) for p in parts)
        except ValueError:
            raise ValueError(
                f"domain.hidden must be comma-separated layer widths such as '32' or '64,64' "
                f"('' for none), got {text!r}") from None
    if any(w < 1 or w > 65536 for w in widths):
        raise ValueError(f"domain.hidden widths must be between 1 and 65536, got {widths}")
    return widths


@attrs.frozen
class MLP:
    """A multilayer perceptron's architecture; its weights are a flat vector.

    The flat layout, layer by layer: ``W`` (``fan_in × fan_out``, row-major), then ``b``
    (``fan_out``). Hidden layers apply ``activation``; the output layer is linear.
    """

    n_in: int = attrs.field(converter=int)
    n_out: int = attrs.field(converter=int)
    hidden: tuple[int, ...] = attrs.field(default=(32,), converter=parse_hidden)
    activation: str = "tanh"

    _layers: tuple[tuple[int, int], ...] = attrs.field(init=False, eq=False, repr=False)
    _n_params: int = attrs.field(init=False, eq=False, repr=False)
    _weight_mask: np.ndarray = attrs.field(init=False, eq=False, repr=False)

    def __attrs_post_init__(self) -> None:
        if self.n_in < 1 or self.n_out < 1:
            raise ValueError(f"an MLP needs at least one input and one output, got "
                             f"{self.n_in} -> {self.n_out}")
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"unknown activation {self.activation!r}; choose from: "
                             f"{', '.join(ACTIVATIONS)}")
        widths = (self.n_in, *self.hidden, self.n_out)
        layers = tuple(zip(widths[:-1], widths[1:], strict=True))
        object.__setattr__(self, "_layers", layers)
        object.__setattr__(self, "_n_params", sum(i * o + o for i, o in layers))
        mask = np.concatenate([part for i, o in layers
                               for part in (np.ones(i * o, dtype=bool), np.zeros(o, dtype=bool))])
        mask.flags.writeable = False  # shared by every genome of the architecture
        object.__setattr__(self, "_weight_mask", mask)

    @property
    def layers(self) -> tuple[tuple[int, int], ...]:
        """``(fan_in, fan_out)`` of each layer."""
        return self._layers

    @property
    def n_params(self) -> int:
        """The genome's length: every weight and bias."""
        return self._n_params

    @property
    def weight_mask(self) -> np.ndarray:
        """``(n_params,)`` bool, read-only: True for connection weights, False for biases
        (made once per architecture: every sample, child and size reads it)."""
        return self._weight_mask

    def init(self, rng: np.random.Generator) -> np.ndarray:
        """Random weights: ``W ~ N(0, 1 / fan_in)`` (variance-preserving), biases 0."""
        parts = []
        for i, o in self._layers:
            parts += [rng.normal(0.0, 1.0 / np.sqrt(i), i * o), np.zeros(o)]
        return np.concatenate(parts).astype(np.float32)

    def unflatten(self, flat: Any, xp: Any = np) -> list[tuple[Any, Any]]:
        """``[(W, b), ...]`` per layer; ``flat (P,)`` gives ``W (i, o)``, ``flat (B, P)``
        gives ``W (B, i, o)`` and ``b (B, o)``. Evaluate these again and again with
        :meth:`forward` (a duel's policies do not change between its steps)."""
        lead = flat.shape[:-1]
        if flat.shape[-1] != self._n_params:
            raise ValueError(f"expected {self._n_params} weights for {self.describe()}, got "
                             f"{flat.shape[-1]}")
        out, start = [], 0
        for i, o in self._layers:
            w = xp.reshape(flat[..., start:start + i * o], (*lead, i, o))
            if xp is np:  # one copy per batch: a contiguous stack multiplies faster
                w = np.ascontiguousarray(w)
            start += i * o
            b = flat[..., start:start + o]
            start += o
            out.append((w, b if len(lead) == 0 else b[..., None, :]))
        return out

    def forward(self, flat: Any, obs: Any, xp: Any = np) -> Any:
        """The network's outputs (linear last layer).

        - ``flat (P,)`` and ``obs (..., n_in)``: one policy on any number of observations,
          ``(..., n_out)``;
        - ``flat (B, P)`` and ``obs (B, n_in)`` or ``(B, k, n_in)``: policy ``b`` on row
          ``b``'s observation(s), ``(B, n_out)`` or ``(B, k, n_out)``: a batch of duels,
          each with its own weights, in one call.

        ``flat`` may also be :meth:`unflatten`'s layers, made once per batch of duels.
        """
        layers = flat if isinstance(flat, list) else self.unflatten(flat, xp)
        batched = layers[0][0].ndim == 3
        x = obs
        single = batched and obs.ndim == 2
        if single:
            x = x[:, None, :]
        last = len(layers) - 1
        for k, (w, b) in enumerate(layers):
            x = xp.matmul(x, w) + b
            if k < last:
                x = xp.tanh(x) if self.activation == "tanh" else xp.maximum(x, 0)
        return x[:, 0, :] if single else x

    def describe(self) -> str:
        """e.g. ``'MLP 12-32-5 (tanh)'``."""
        widths = "-".join(str(w) for w in (self.n_in, *self.hidden, self.n_out))
        return f"MLP {widths} ({self.activation})"


def choose(logits: Any, mask: Any = None, u: Any = None) -> np.ndarray:
    """Discrete actions from logits ``(..., n)``: the legal entry (``mask`` True) with the
    highest logit (ties to the lowest index), or, given ``u`` (uniforms in ``[0, 1)``, shape
    ``logits.shape[:-1]``), a draw from the softmax over the legal entries (inverse CDF).

    A row with no legal entry is an error (the environment offered no action).
    """
    z = np.asarray(logits, dtype=np.float64)
    if mask is not None:
        legal = np.asarray(mask, dtype=bool)
        if not legal.any(axis=-1).all():
            raise ValueError("no legal action to choose from")
        z = np.where(legal, z, -np.inf)
    if u is None:
        return np.argmax(z, axis=-1)
    z = z - z.max(axis=-1, keepdims=True)
    p = np.exp(z)
    cdf = np.cumsum(p, axis=-1)
    cdf /= cdf[..., -1:]
    pick = (cdf <= np.asarray(u, dtype=np.float64)[..., None]).sum(axis=-1)
    if mask is not None:  # rounding can never land past the last legal entry
        last = z.shape[-1] - 1 - np.argmax(np.flip(legal, axis=-1), axis=-1)
        pick = np.minimum(pick, last)
    return np.minimum(pick, z.shape[-1] - 1)


def squash(out: Any, low: Any, high: Any) -> np.ndarray:
    """Continuous actions in ``[low, high]``: ``low + (tanh(out) + 1) / 2 * (high - low)``."""
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    return low + (np.tanh(np.asarray(out, dtype=np.float64)) + 1.0) / 2.0 * (high - low)


def policy_options() -> dict[str, Option]:
    """The options of a neural search space (``domain.hidden``, ``activation``,
    ``density``); a domain's evaluator declares ``hidden`` and ``activation`` too, to build
    the same networks."""
    return {
        "hidden": Option("32", help="hidden layer widths, comma-separated ('' for a linear "
                                    "policy)"),
        "activation": Option("tanh", choices=ACTIVATIONS, help="hidden-layer activation"),
        "density": Option(1.0, min=0.0, max=1.0,
                          help="share of connections present in a random genome"),
    }


class NeuralPolicies(SearchSpace):
    """Genomes: float32 weight vectors of each side's :class:`MLP`."""

    encoding = ENCODING
    phenotype = ENCODING

    def __init__(self, red: MLP, blue: MLP | None = None, density: float = 1.0):
        if not 0.0 <= density <= 1.0:
            raise ValueError(f"domain.density must be in [0, 1], got {density}")
        self.mlps: Mapping[str, MLP] = {"red": red, "blue": blue or red}
        self.density = float(density)

    @classmethod
    def build(cls, red: tuple[int, int], blue: tuple[int, int] | None = None,
              hidden: str | Sequence[int] = "32", activation: str = "tanh",
              density: float = 1.0) -> NeuralPolicies:
        """From option values: ``red``/``blue`` are ``(n_in, n_out)`` of each side."""
        widths = parse_hidden(hidden)
        mlp_red = MLP(red[0], red[1], widths, activation)
        mlp_blue = MLP(blue[0], blue[1], widths, activation) if blue is not None else None
        return cls(mlp_red, mlp_blue, density)

    def mlp(self, side: Side) -> MLP:
        """``side``'s architecture."""
        return self.mlps[side]

    def sample(self, rng: np.random.Generator, side: Side) -> np.ndarray:
        """Random weights, each connection kept with probability ``density``."""
        mlp = self.mlps[side]
        genome = mlp.init(rng)
        if self.density < 1.0:
            drop = mlp.weight_mask & (rng.random(mlp.n_params) >= self.density)
            genome[drop] = 0.0
        return genome

    def validate(self, genome: Any, side: Side) -> str | None:
        """None for a finite 1-D vector of the side's length, else why not."""
        g = np.asarray(genome)
        mlp = self.mlps[side]
        if g.ndim != 1 or g.shape[0] != mlp.n_params:
            return (f"expected {mlp.n_params} weights for {side}'s {mlp.describe()}, got "
                    f"shape {g.shape}")
        if not np.issubdtype(g.dtype, np.floating) or not np.isfinite(g).all():
            return "weights must be finite floats"
        return None

    def to_json(self, genome: Any) -> list[float]:
        """The weights as a list of floats (float32 values: exact both ways)."""
        return [float(x) for x in np.asarray(genome, dtype=np.float32)]

    def from_json(self, data: Any) -> np.ndarray:
        """The weights back as float32."""
        return np.asarray(data, dtype=np.float32)

    def size(self, genome: Any) -> float:
        """The number of connections: non-zero weights, biases not counted."""
        g = np.asarray(genome)
        mask = self.mlps["red"].weight_mask
        if mask.shape != g.shape:
            mask = self.mlps["blue"].weight_mask
        return float(np.count_nonzero(g[mask]))


def _structure(child: np.ndarray, weights: np.ndarray, rng: np.random.Generator,
               prune: float, grow: float, sigma: float) -> np.ndarray:
    """Remove each connection with probability ``prune``, add each absent one with
    probability ``grow`` (a draw from ``N(0, sigma)``); biases untouched."""
    if prune > 0 or grow > 0:
        present = weights & (child != 0)
        absent = weights & (child == 0)
        draw = rng.random(child.shape)
        fresh = rng.normal(0.0, sigma, child.shape)
        child = np.where(present & (draw < prune), 0.0, child)
        child = np.where(absent & (draw < grow), fresh, child)
    return child.astype(np.float32)


def _weight_mask(space: Any, side: Side, n: int) -> np.ndarray:
    mlp = space.mlp(side) if hasattr(space, "mlp") else None
    if mlp is None or mlp.n_params != n:
        return np.ones(n, dtype=bool)
    return mlp.weight_mask


class GaussianMutation(Variation):
    """One parent: ``N(0, sigma)`` on its connections and biases, then prune / grow."""

    encoding = ENCODING
    n_parents = 1

    def __init__(self, sigma: float = 0.05, prune: float = 0.01, grow: float = 0.01):
        self.sigma, self.prune, self.grow = float(sigma), float(prune), float(grow)

    def vary(self, parents, rng, side, space):
        """A mutated copy of the parent."""
        parent = np.asarray(parents[0], dtype=np.float64)
        weights = _weight_mask(space, side, parent.size)
        live = ~weights | (parent != 0)
        child = parent + np.where(live, rng.normal(0.0, self.sigma, parent.shape), 0.0)
        return _structure(child, weights, rng, self.prune, self.grow, self.sigma)


class IsoLineDD(Variation):
    """Iso+LineDD: ``x1 + N(0, iso_sigma) + N(0, line_sigma) * (x2 - x1)`` (one line draw
    per child) on ``x1``'s connections and biases, then prune / grow."""

    encoding = ENCODING
    n_parents = 2

    def __init__(self, iso_sigma: float = 0.01, line_sigma: float = 0.2, prune: float = 0.01,
                 grow: float = 0.01):
        self.iso_sigma, self.line_sigma = float(iso_sigma), float(line_sigma)
        self.prune, self.grow = float(prune), float(grow)

    def vary(self, parents, rng, side, space):
        """A child on the line through two parents, with isotropic noise."""
        x1, x2 = (np.asarray(p, dtype=np.float64) for p in parents)
        if x1.shape != x2.shape:
            raise ValueError(f"parents of different lengths {x1.size} and {x2.size}")
        weights = _weight_mask(space, side, x1.size)
        live = ~weights | (x1 != 0)
        step = rng.normal(0.0, self.iso_sigma, x1.shape) + rng.normal(0.0, self.line_sigma) * (
            x2 - x1)
        child = x1 + np.where(live, step, 0.0)
        return _structure(child, weights, rng, self.prune, self.grow, self.iso_sigma)


#: the options of the structural step, shared by both operators
STRUCTURE_OPTIONS = {
    "prune": Option(0.01, min=0.0, max=1.0,
                    help="probability of removing each connection of a child"),
    "grow": Option(0.01, min=0.0, max=1.0,
                   help="probability of adding each absent connection of a child"),
}
#: :class:`GaussianMutation`'s options (``domain.*``), for a domain that wraps it
GAUSSIAN_OPTIONS = {"sigma": Option(0.05, min=0.0, max=100.0, help="mutation noise"),
                    **STRUCTURE_OPTIONS}
#: :class:`IsoLineDD`'s options (``domain.*``), for a domain that wraps it
ISO_LINE_DD_OPTIONS = {
    "iso_sigma": Option(0.01, min=0.0, max=100.0, help="isotropic noise"),
    "line_sigma": Option(0.2, min=0.0, max=100.0, help="noise along the line between the parents"),
    **STRUCTURE_OPTIONS}


def register(register_variation: Any) -> None:
    """Register the two operators (called by :mod:`game.builtins`)."""
    register_variation(
        "neural-gaussian", GaussianMutation, options=GAUSSIAN_OPTIONS,
        help="Gaussian mutation of neural-policy weights (one parent), with prune/grow")
    register_variation(
        "neural-iso-line-dd", IsoLineDD, options=ISO_LINE_DD_OPTIONS,
        help="Iso+LineDD of neural-policy weights (two parents), with prune/grow")
