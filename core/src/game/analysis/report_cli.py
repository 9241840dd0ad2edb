"""The ``game replay`` and ``game report`` commands (added to the ``game`` group in cli.py).

Both read only the run store. Every error a user can cause ends in one ``Error: ...`` line
and exit code 2.
"""

from __future__ import annotations

from pathlib import Path

import click

from ..store import RunStore


def _user_errors() -> tuple[type[Exception], ...]:
    # imported here, not at the top: cli.py imports this module to add the commands
    from ..cli import USER_ERRORS
    from .replay import ReplayError
    from .report import ReportError

    return (*USER_ERRORS, ReplayError, ReportError, *_analysis_errors())


def _analysis_errors() -> tuple[type[Exception], ...]:
    import game.analysis as analysis

    found = getattr(analysis, "AnalysisError", None)
    return (found,) if isinstance(found, type) else ()


def _fail(message: str) -> None:
    from ..cli import fail

    fail(message)


@click.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--red", "red_id", type=int, required=True, help="Id of the Red solution.")
@click.option("--blue", "blue_id", type=int, required=True, help="Id of the Blue solution.")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Video file to write: FILE.gif or FILE.mp4.")
@click.option("--fps", type=float, default=10.0, show_default=True, help="Frames per second.")
@click.option("--scale", type=click.IntRange(min=1), default=1, show_default=True,
              help="Enlarge frames this many times (nearest pixel).")
def replay(directory, red_id, blue_id, out, fps, scale) -> None:
    """Re-simulate a duel of a run (deterministic) and write it as a video.

    The duel is played again with the run's own config and duel seed, and rendered at every
    timestep by the domain's renderer.
    """
    from .replay import Replayer, write_video

    store = None
    try:
        store = RunStore.open(directory)
        outcome, frames = Replayer.from_store(store).render(red_id, blue_id)
        if scale > 1:
            frames = frames.repeat(scale, axis=1).repeat(scale, axis=2)
        write_video(frames, out, fps=fps)
    except _user_errors() as exc:
        _fail(str(exc))
    finally:
        if store is not None:
            store.close()
    t, h, w, _ = frames.shape
    click.echo(f"wrote {out}: {t} frames of {w}x{h} at {fps:g} fps; fitness red "
               f"{outcome.fitness_red:.4g}, blue {outcome.fitness_blue:.4g}")


@click.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--compare", "compare", multiple=True, type=click.Path(file_okay=False),
              help="Another run to plot beside this one, repeatable.")
@click.option("--out", type=click.Path(),
              help="Page to write (FILE.html) or its directory (default DIRECTORY/report).")
@click.option("--videos", type=click.IntRange(min=0), default=3, show_default=True,
              help="How many duels of the last tournament to replay as GIFs.")
@click.option("--quiet", is_flag=True, help="No progress messages.")
def report(directory, compare, out, videos, quiet) -> None:
    """Write an HTML report of a run: Elo, coverage, QD-score, PCA, archive, lineage, videos.

    The run is analysed first (`game analyze`) when it has not been yet. The page and its
    images sit in one folder with relative links only: copy the folder anywhere.
    """
    from .report import build_report

    stores: list[RunStore] = []
    try:
        store = RunStore.open(directory)
        stores.append(store)
        for other in compare:
            stores.append(RunStore.open(other))
        say = None if quiet else (lambda msg: click.echo(msg, err=True))
        page = build_report(store, out, compare=stores[1:], videos=videos, progress=say)
    except _user_errors() as exc:
        _fail(str(exc))
    finally:
        for s in stores:
            s.close()
    click.echo(f"report written: {Path(page)}")
