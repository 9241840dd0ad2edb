"""The ``game replay`` and ``game report`` commands, added to the ``game`` group by the
built-in plugin's ``register_commands`` (:mod:`game.builtins`).

Both read only the run store. Every error a user can cause is raised as a
:class:`~game.errors.GameError` kind, which the ``game`` group prints as one ``Error: ...``
line with exit code 2.
"""

from __future__ import annotations

from pathlib import Path

import click

from .. import progress
from ..cliutil import SOLUTION_ID, FiniteRange, known_executor
from ..errors import ReplayError, ReportError
from ..store import RunStore
from .commands import open_for_analysis
from .replay import VIDEO_EXTENSIONS, Replayer, check_writable, write_video
from .report import build_report

#: bounds of ``game replay``'s options: frames per second (GIF keeps hundredths of a second),
#: the side of an enlarged frame, and the memory the enlarged frames may take
MIN_FPS, MAX_FPS = 0.1, 100.0
MAX_FRAME_SIDE = 4096
MAX_VIDEO_BYTES = 2**31


def check_scale(shape: tuple[int, ...], scale: int) -> None:
    """Refuse a ``--scale`` whose frames (``shape`` ``(T, H, W, 3)`` before it) would be more
    than :data:`MAX_FRAME_SIDE` pixels a side or take more than :data:`MAX_VIDEO_BYTES`."""
    t, h, w = (int(x) for x in shape[:3])
    if max(h, w) * scale > MAX_FRAME_SIDE:
        most = max(1, MAX_FRAME_SIDE // max(h, w, 1))
        raise ReplayError(f"--scale {scale} makes frames of {w * scale}x{h * scale} pixels; at "
                          f"most {MAX_FRAME_SIDE} a side: use --scale {most} or less")
    size = t * h * w * 3 * scale * scale
    if size > MAX_VIDEO_BYTES:
        raise ReplayError(f"--scale {scale} makes {t} frames of {w * scale}x{h * scale} pixels, "
                          f"{size / 2**30:.1f} GiB; at most {MAX_VIDEO_BYTES / 2**30:.0f} GiB: "
                          "use a smaller --scale")


@click.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--red", "red_id", type=SOLUTION_ID, required=True, help="Id of the Red solution.")
@click.option("--blue", "blue_id", type=SOLUTION_ID, required=True,
              help="Id of the Blue solution.")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Video file to write: FILE.gif or FILE.mp4.")
@click.option("--fps", type=FiniteRange(MIN_FPS, MAX_FPS), default=10.0, show_default=True,
              help="Frames per second.")
@click.option("--scale", type=click.IntRange(1, MAX_FRAME_SIDE), default=1, show_default=True,
              help=f"Enlarge frames this many times (nearest pixel), to at most "
                   f"{MAX_FRAME_SIDE} pixels a side.")
def replay(directory, red_id, blue_id, out, fps, scale) -> None:
    """Re-simulate a duel of a run (deterministic) and write it as a video.

    The duel is played again with the run's own config and duel seed, and rendered at every
    timestep by the domain's renderer.
    """
    if Path(out).suffix.lower() not in VIDEO_EXTENSIONS:  # before the duel is played
        raise ReplayError(f"cannot write {Path(out).name!r}: unknown video extension "
                          f"{Path(out).suffix or '(none)'!r}; use "
                          f"{' or '.join(VIDEO_EXTENSIONS)}")
    check_writable(out)  # before the duel is played, too
    store = None
    try:
        store = RunStore.open(directory, mode="read")
        outcome, frames = Replayer.from_store(store).render(red_id, blue_id)
        if scale > 1:
            check_scale(frames.shape, scale)
            frames = frames.repeat(scale, axis=1).repeat(scale, axis=2)
        write_video(frames, out, fps=fps)
    finally:
        if store is not None:
            store.close()
    t, h, w, _ = frames.shape
    click.echo(f"wrote {out}: {t} frames of {w}x{h} at {fps:g} fps; fitness red "
               f"{outcome.fitness_red:.4g}, blue {outcome.fitness_blue:.4g}")


@click.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--compare", "compare", multiple=True, type=click.Path(file_okay=False),
              help="Another run to compare with this one, repeatable.")
@click.option("--out", type=click.Path(),
              help="Page to write (FILE.html) or its folder (default DIRECTORY/report).")
@click.option("--videos", type=click.IntRange(0, 100), default=3, show_default=True,
              help="How many duels of the last tournament to replay as GIFs.")
@click.option("--executor", default="serial", show_default=True, callback=known_executor,
              help="How duels are played when a run is not analysed yet, and for --compare.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Worker processes for --executor process (default: one per core).")
@click.option("--quiet", is_flag=True, help="No progress messages.")
def report(directory, compare, out, videos, executor, workers, quiet) -> None:
    """Write an HTML report of a run: Elo, coverage, QD-score, PCA, archive, lineage, videos.

    A run that has not been analysed yet is analysed first (as `game analyze`). The page and
    its images sit in one folder with relative links only: copy the folder anywhere.
    """
    stores: list[RunStore] = []
    say = None
    runs = [Path(d).resolve() for d in (directory, *compare)]
    for k, run in enumerate(runs):
        if run in runs[:k]:
            raise ReportError(f"run {(directory, *compare)[k]} is given twice; compare each "
                              "run once")
    try:
        stores.append(open_for_analysis(directory, "game report"))
        for other in compare:
            stores.append(open_for_analysis(other, "game report"))
        reporter = None
        if not quiet:
            reporter = progress.reporter(None)
            say = reporter.console.print  # lines above the live progress bar
        options = {"compare": stores[1:], "videos": videos, "executor": executor,
                   "workers": workers, "progress": say}
        if reporter is None:
            page = build_report(stores[0], out, **options)
        else:
            with reporter:
                page = build_report(stores[0], out, reporter=reporter, **options)
    finally:
        for s in stores:
            s.close()
    click.echo(f"report written: {Path(page)}")
