"""Neural policies: the batched forward pass by backend, then each adapter against its bare loop.

1. ``game.neural.MLP.forward`` of one policy per duel, for a batch of duels at one step
   (what an adapter calls once per environment step, on layers unflattened once per batch),
   numpy against torch (CPU, one thread) on the same weights and observations: the reason
   the core's forward is numpy. Shapes: a batch of B duels, observation 42, hidden 32,
   7 actions; and B x 32 units per duel (a Parabellum side) for the per-unit case.
2. Each adapter's own benchmark, run as a script in this process's interpreter
   (``benchmarks/neural_pettingzoo.py``, ``neural_openspiel.py``: duels/s of the adapter
   with neural policies against the bare environment loop with a random policy, target
   >= 80 %; ``neural_parabellum.py``: battles/s of the neural controller against the
   behaviour-tree battle on the same batch). A script whose plugin is not installed is
   skipped with a line saying so.

    python benchmarks/neural.py [--repeats 7] [--skip-adapters]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from game.neural import MLP  # noqa: E402

HERE = Path(__file__).resolve().parent
ADAPTERS = (("pettingzoo", "neural_pettingzoo.py"), ("openspiel", "neural_openspiel.py"),
            ("parabellum", "neural_parabellum.py"))


def timed(fn, repeats: int, inner: int) -> float:
    """Median seconds of one call of ``fn`` over ``repeats`` rounds of ``inner`` calls."""
    fn()
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(inner):
            fn()
        out.append((time.perf_counter() - t) / inner)
    return statistics.median(out)


def backends(repeats: int) -> None:
    import torch

    torch.set_num_threads(1)
    print("forward of one policy per duel, one step (median of "
          f"{repeats} rounds), microseconds per call:")
    print(f"{'batch':>6} {'obs/duel':>8} {'numpy':>9} {'torch':>9} {'torch/numpy':>11}")
    mlp = MLP(42, 7, hidden=(32,))
    rng = np.random.default_rng(0)
    for batch, per in ((1, 1), (16, 1), (64, 1), (256, 1), (16, 32), (64, 32)):
        flat = np.stack([mlp.init(rng) for _ in range(batch)])
        obs = rng.normal(size=(batch, per, 42)).astype(np.float32)
        if per == 1:
            obs = obs[:, 0]
        layers = [(torch.from_numpy(np.ascontiguousarray(w)), torch.from_numpy(
            np.ascontiguousarray(b))) for w, b in mlp.unflatten(flat)]
        x_t = torch.from_numpy(obs)

        def with_torch(x_t=x_t, layers=layers, per=per):
            x = x_t if per > 1 else x_t[:, None, :]
            with torch.no_grad():
                for k, (w, b) in enumerate(layers):
                    x = torch.bmm(x, w) + b  # b: (B, 1, o)
                    if k < len(layers) - 1:
                        x = torch.tanh(x)
            return x.numpy()

        prepared = mlp.unflatten(flat)  # once per batch, as the adapters do

        def with_numpy(prepared=prepared, obs=obs):
            return mlp.forward(prepared, obs)

        assert np.allclose(with_numpy().reshape(-1), with_torch().reshape(-1), atol=1e-4)
        inner = max(20, 4000 // (batch * per))
        t_np, t_torch = timed(with_numpy, repeats, inner), timed(with_torch, repeats, inner)
        print(f"{batch:>6} {per:>8} {t_np * 1e6:>9.1f} {t_torch * 1e6:>9.1f} "
              f"{t_torch / t_np:>11.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--skip-adapters", action="store_true",
                        help="only the forward pass by backend")
    args = parser.parse_args()
    backends(args.repeats)
    if args.skip_adapters:
        return
    from importlib.util import find_spec

    for plugin, script in ADAPTERS:
        print(f"\n== {script} ==", flush=True)
        if find_spec(f"game_{plugin}") is None:
            print(f"skipped: game-{plugin} is not installed")
            continue
        subprocess.run([sys.executable, str(HERE / script)], check=True)


if __name__ == "__main__":
    main()
