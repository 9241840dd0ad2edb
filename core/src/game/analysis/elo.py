"""Elo ratings from a Red-versus-Blue score matrix.

Ratings are the fixed point of batch Elo: every player's rating moves until its expected
score over the games it played equals its actual score,
``sum_j S_ij = sum_j E_ij`` with ``E_ij = 1 / (1 + 10 ** ((R_j - R_i) / 400))``. That is the
maximum-likelihood Bradley-Terry fit on the Elo scale, reached here by diagonal Newton steps
(Red and Blue alternately) instead of a pass of sequential updates whose result depends on
the order of the games. Two players with a fixed win rate ``p`` end exactly
``400 * log10(p / (1 - p))`` apart.

Each side's update uses its own expected score: Red's ``E``, Blue's ``1 - E`` (the reference
code used Blue's expected score for Red, which makes ratings diverge).

A player that wins (or loses) every game has no finite maximum-likelihood rating. ``prior``
adds that many virtual draws against a 1500-rated player to every player, which keeps ratings
bounded and barely moves players with many games; ``prior = 0`` is the pure fit. Ratings are
shifted so that their mean over all players is 1500.

:func:`rate` rates a tournament's tasks (:class:`Ratings`); :func:`elo_ratings` is the fit on
a bare score matrix.
"""

from __future__ import annotations

import attrs
import numpy as np

from .results import Series, Sides
from .tournament import Tournament

SCALE = 400.0
BASE = 1500.0
_Q = np.log(10.0) / SCALE


def expected(r_red: np.ndarray, r_blue: np.ndarray) -> np.ndarray:
    """Red's expected score ``(R, B)`` against each Blue player."""
    x = np.subtract.outer(r_blue * _Q, r_red * _Q).T  # (R, B): q * (R_j - R_i)
    np.exp(x, out=x)
    x += 1.0
    return np.reciprocal(x, out=x)


def elo_ratings(scores: np.ndarray, mask: np.ndarray | None = None, prior: float = 1.0,
                iterations: int = 200, tol: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Ratings of the Red players (rows) and Blue players (columns) of a score matrix.

    Args:
        scores: ``(R, B)`` Red's score in [0, 1] in each duel (Blue's is ``1 - score``).
        mask: ``(R, B)`` bool, True where the duel counts (e.g. valid); default all.
        prior: virtual draws against a 1500 player added to each player (0: none).
        iterations: Newton iterations at most.
        tol: stop when no rating moves more than this.

    Returns:
        ``(R,)`` and ``(B,)`` float64 ratings; their mean over all players is 1500.
    """
    s = np.asarray(scores, dtype=np.float64)
    if s.ndim != 2:
        raise ValueError(f"scores must be a matrix (R, B), got shape {s.shape}")
    m = np.ones_like(s, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if m.shape != s.shape:
        raise ValueError(f"mask shape {m.shape} differs from scores shape {s.shape}")
    if m.any() and ((s[m] < 0) | (s[m] > 1) | ~np.isfinite(s[m])).any():
        raise ValueError("scores must lie in [0, 1]")
    w = m.astype(np.float64)
    s = np.where(m, s, 0.0)
    r = np.full(s.shape[0], BASE)
    b = np.full(s.shape[1], BASE)
    won_red = (s * w).sum(axis=1) + 0.5 * prior
    won_blue = ((1.0 - s) * w).sum(axis=0) + 0.5 * prior
    for _ in range(iterations):
        e = expected(r, b)
        e_prior_r = 1.0 / (1.0 + 10.0 ** ((BASE - r) / SCALE))
        grad = won_red - (e * w).sum(axis=1) - prior * e_prior_r
        hess = _Q * ((e * (1 - e) * w).sum(axis=1) + prior * e_prior_r * (1 - e_prior_r))
        step_r = np.clip(grad / np.maximum(hess, 1e-12), -SCALE, SCALE)
        r = r + step_r
        e = expected(r, b)
        e_prior_b = 1.0 / (1.0 + 10.0 ** ((BASE - b) / SCALE))
        grad = won_blue - ((1 - e) * w).sum(axis=0) - prior * e_prior_b
        hess = _Q * ((e * (1 - e) * w).sum(axis=0) + prior * e_prior_b * (1 - e_prior_b))
        step_b = np.clip(grad / np.maximum(hess, 1e-12), -SCALE, SCALE)
        b = b + step_b
        if max(np.abs(step_r).max(initial=0), np.abs(step_b).max(initial=0)) < tol:
            break
    shift = BASE - np.concatenate([r, b]).mean() if (r.size + b.size) else 0.0
    return r + shift, b + shift


@attrs.frozen
class Ratings:
    """The Elo of a tournament's tasks.

    Attributes:
        red: ``(R,)`` float64, the Red tasks' ratings (rows of the tournament).
        blue: ``(B,)`` float64, the Blue tasks' ratings (columns).
    """

    red: np.ndarray
    blue: np.ndarray

    def all(self) -> np.ndarray:
        """``(R + B,)``: Red's ratings, then Blue's."""
        return np.concatenate([self.red, self.blue])

    def by_id(self, t: Tournament) -> dict[int, float]:
        """Every task's rating by solution id, Red's first (``t``: the tournament rated)."""
        return {**{int(i): float(v) for i, v in zip(t.red_ids, self.red, strict=True)},
                **{int(i): float(v) for i, v in zip(t.blue_ids, self.blue, strict=True)}}

    def per_generation(self, t: Tournament) -> Sides[Series]:
        """Each side's mean rating per generation of ``t``."""
        return Sides(t.per_generation("red", self.red), t.per_generation("blue", self.blue))


def rate(t: Tournament, scores: np.ndarray) -> Ratings:
    """The Elo of ``t``'s tasks from Red's ``(R, B)`` scores (NaN where invalid), counting
    only the valid duels."""
    red, blue = elo_ratings(np.nan_to_num(scores), mask=t.valid)
    return Ratings(red, blue)
