"""Replays of stored duels: re-simulated from the run store, rendered, written as videos.

Frames are never stored (see :mod:`game.store`): a duel is deterministic given the two
genomes and the run's duel seed (``RunConfig.duel_seed``), so :func:`render_duel` rebuilds
the run's search space, evaluator and renderer from the stored config, plays the duel again
and renders it. Nothing comes from the run's process; the descriptor is not built (a vision
model would only cost time), so a replay needs the domain's plugins, not the descriptor's.

:func:`write_video` writes ``.gif`` (Pillow, through imageio) or ``.mp4`` (H.264 through the
ffmpeg binary that the ``imageio-ffmpeg`` wheel carries). Both come with the ``report`` extra
(``pip install 'game-core[report]'``).

Every problem a user can cause raises :class:`ReplayError` (or the store's and config's own
one-line errors), never a traceback.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from ..config import KIND, ConfigError, RunConfig, resolve
from ..errors import ReplayError  # noqa: F401 (re-exported)
from ..model import BLUE, RED, Matchup, Outcome, Side
from ..plugins import registry
from ..store import RunStore

VIDEO_EXTENSIONS = (".gif", ".mp4")
EXTRA_HINT = "install the report extra: pip install 'game-core[report]'"



@attrs.define
class Replayer:
    """The components a replay needs, rebuilt once from a run's stored config.

    Attributes:
        config: the run's configuration.
        search_space: the run's search space (genomes from JSON, phenotypes).
        evaluator: the run's evaluator, with the run's ``domain.*`` options.
        renderer: the run's renderer, or None when the domain has none.
        run: the run directory, for messages.
        store: the run's store (genomes are read from it).
    """

    config: RunConfig
    search_space: Any
    evaluator: Any
    renderer: Any
    run: str
    store: RunStore

    @classmethod
    def from_store(cls, store: RunStore) -> Replayer:
        """The replay components of ``store``'s run; ConfigError when its plugins are missing."""
        config = resolve(None, file=store.meta("config"))
        reg = registry()
        made: dict[str, Any] = {}
        for key in ("search_space", "evaluator", "renderer"):
            name = config.components[key]
            if name is None:
                made[key] = None
                continue
            component = reg.get(KIND[key], name)
            options = {k: v for k, v in config.domain.items() if k in component.options}
            try:
                made[key] = component.factory(**options)
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"{key.replace('_', ' ')} {name!r}: {exc}") from None
        return cls(config=config, run=str(store.path.parent), store=store, **made)

    def genome(self, solution_id: int, side: Side) -> Any:
        """The stored genome of ``solution_id``, checked to belong to ``side``."""
        row = self.store.solution(int(solution_id))
        if row is None:
            last = self.store.conn.execute("SELECT MAX(id) FROM solutions").fetchone()[0]
            raise ReplayError(
                f"no solution {solution_id} in the run at {self.run} (stored ids go up to "
                f"{last}; `game show {self.run}` lists the tasks)"
            )
        if row.side != side:
            flag = "--red" if row.side == RED else "--blue"
            raise ReplayError(
                f"solution {solution_id} is a {row.side} solution, not {side}; "
                f"give it as {flag}"
            )
        return self.store.decode_genomes(self.search_space, [solution_id])[int(solution_id)]

    def play(self, red_id: int, blue_id: int) -> Outcome:
        """Re-simulate the duel of ``red_id`` against ``blue_id`` with the run's duel seed."""
        red = self.search_space.express(self.genome(red_id, RED), RED)
        blue = self.search_space.express(self.genome(blue_id, BLUE), BLUE)
        return self.evaluator.evaluate([Matchup(red, blue, self.config.duel_seed)])[0]

    def render(self, red_id: int, blue_id: int,
               steps: Sequence[int] | None = None) -> tuple[Outcome, np.ndarray]:
        """The replayed outcome and its frames ``(T, H, W, 3)`` uint8 at ``steps`` (1-based;
        default every step ``1..evaluator.n_steps``)."""
        if self.renderer is None:
            raise ReplayError(
                f"domain {self.config.plugin!r} has no renderer, so its duels cannot be "
                "replayed as video"
            )
        n_steps = int(self.evaluator.n_steps)
        steps = list(range(1, n_steps + 1)) if steps is None else [int(s) for s in steps]
        if not steps:
            raise ReplayError("no timesteps to render")
        bad = [s for s in steps if not 1 <= s <= n_steps]
        if bad:
            raise ReplayError(f"timestep {bad[0]} is out of range; duels have steps 1..{n_steps}")
        outcome = self.play(red_id, blue_id)
        if not outcome.valid:
            raise ReplayError(
                f"the duel of red {red_id} against blue {blue_id} is invalid "
                f"({outcome.reason}); there is nothing to render"
            )
        frames = np.asarray(self.renderer.render(outcome, steps))
        if frames.dtype != np.uint8 or frames.ndim != 4 or frames.shape[0] != len(steps) \
                or frames.shape[3] != 3:
            raise ReplayError(
                f"renderer {self.config.components['renderer']!r} returned frames of shape "
                f"{frames.shape} and dtype {frames.dtype}; expected ({len(steps)}, H, W, 3) uint8"
            )
        return outcome, frames


def render_duel(store: RunStore, red_id: int, blue_id: int,
                steps: Sequence[int] | None = None) -> np.ndarray:
    """Re-simulate a stored duel with the run's config and seed, and render it.

    Args:
        store: the run's store.
        red_id: id of a Red solution of the run.
        blue_id: id of a Blue solution of the run.
        steps: 1-based timesteps to render; default every step of the duel.

    Returns:
        ``(T, H, W, 3)`` uint8 frames, ``T = len(steps)`` (``evaluator.n_steps`` by default).

    Raises:
        ReplayError: unknown id, id of the wrong side, no renderer, invalid duel.
        ConfigError: the run's plugins are not installed here.
    """
    return Replayer.from_store(store).render(red_id, blue_id, steps)[1]


def upscale(frames: np.ndarray, min_size: int) -> np.ndarray:
    """``frames`` ``(T, H, W, 3)`` enlarged by the smallest integer factor (nearest pixel)
    that makes both H and W at least ``min_size``; unchanged when they already are."""
    h, w = frames.shape[1:3]
    factor = max(1, -(-min_size // max(1, min(h, w))))
    if factor == 1:
        return frames
    return frames.repeat(factor, axis=1).repeat(factor, axis=2)


def write_video(frames: np.ndarray, path: str | os.PathLike[str], fps: float = 10.0) -> Path:
    """Write ``frames`` ``(T, H, W, 3)`` uint8 as a ``.gif`` or ``.mp4`` video.

    GIF: one frame per timestep, looping, ``1000 / fps`` ms each (GIF keeps hundredths of a
    second, so durations are rounded to 10 ms); Pillow merges identical consecutive frames
    into one longer frame, so the play time stays ``T / fps``. MP4: H.264 (yuv420p, which needs
    even sizes: frames are padded with their edge pixels to even H and W).

    Returns:
        The path written.

    Raises:
        ReplayError: unknown extension, bad frames, fps not positive, missing extra, an
            output whose folder is missing or not writable (see :func:`check_writable`).
    """
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in VIDEO_EXTENSIONS:
        raise ReplayError(
            f"cannot write {path.name!r}: unknown video extension {ext or '(none)'!r}; "
            f"use {' or '.join(VIDEO_EXTENSIONS)}"
        )
    if not fps > 0:
        raise ReplayError(f"fps must be positive, got {fps}")
    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[3] != 3 or frames.dtype != np.uint8 or not len(frames):
        raise ReplayError(
            f"frames must be (T, H, W, 3) uint8 with T >= 1, got {frames.shape} {frames.dtype}"
        )
    try:
        import imageio.v3 as iio
    except ImportError:
        raise ReplayError(f"writing videos needs imageio; {EXTRA_HINT}") from None
    check_writable(path)
    if ext == ".gif":
        # encoded in memory, then written: imageio's Pillow writer opens the file only when it
        # is closed, and retries (a second traceback) when it is collected after a failure
        data = iio.imwrite("<bytes>", frames, extension=".gif", duration=1000.0 / fps, loop=0)
        try:
            path.write_bytes(data)
        except OSError as exc:
            raise ReplayError(f"cannot write {path}: {exc.strerror or exc}") from None
        return path
    try:
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary imageio's FFMPEG plugin runs)
    except ImportError:
        raise ReplayError(f"writing .mp4 needs imageio-ffmpeg; {EXTRA_HINT}") from None
    pad_h, pad_w = frames.shape[1] % 2, frames.shape[2] % 2
    if pad_h or pad_w:
        frames = np.pad(frames, ((0, 0), (0, pad_h), (0, pad_w), (0, 0)), mode="edge")
    try:
        iio.imwrite(path, frames, plugin="FFMPEG", fps=fps, codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1)
    except OSError as exc:
        raise ReplayError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def check_writable(path: str | os.PathLike[str]) -> None:
    """Refuse (:class:`ReplayError`, naming the file) an output whose folder does not exist
    or cannot be written, or that is a folder. The folder is probed by creating and removing
    a temporary file in it: ``os.access`` says yes to root on ``/sys`` and the like."""

    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise ReplayError(f"cannot write {path}: directory {folder} does not exist")
    if path.is_dir():
        raise ReplayError(f"cannot write {path}: it is a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=".game-probe-", dir=folder)
    except OSError as exc:
        raise ReplayError(f"cannot write {path}: directory {folder} is not writable "
                          f"({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)
