"""``game analyze``, ``game lineage`` and ``game compare``, added to the ``game`` group by
the built-in plugin's ``register_commands`` (:mod:`game.builtins`), like any plugin's commands.

Errors a user can cause are raised as :class:`~game.errors.GameError` kinds; the ``game``
group prints each as one ``Error:`` line (this module never imports the command line).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from contextlib import nullcontext
from pathlib import Path

import click
from rich import box
from rich.console import Console
from rich.table import Table

from .. import progress
from ..cliutil import MAX_INT, SOLUTION_ID, FiniteRange, json_text, known_executor
from ..evaluation import Reporter
from ..schedule import last_generation
from ..store import RunStore
from .compare import compare as run_compare
from .lineage import ancestry
from .pipeline import analyze as run_analysis
from .pipeline import stored
from .results import Analysis, ComparisonRow
from .tournament import AnalysisError, parse_generations, run_config


def _open(directory: str, mode: str = "read", command: str = "game analyze") -> RunStore:
    """A run's store: read-only (``mode="read"``), or ``"cache"`` for a command that stores
    what it computes when the store can be written (see :meth:`RunStore.open`)."""
    return RunStore.open(directory, mode=mode, command=command)


def open_for_analysis(directory: str, command: str, opener=None) -> RunStore:
    """A run's store read-only when it holds its analysis, else as a writer that caches the
    analysis it computes (read-only again, computing without caching, when it cannot be
    written)."""
    opener = opener or (lambda d, mode, command: RunStore.open(d, mode=mode, command=command))
    store = opener(directory, "read", command)
    if stored(store) is None:
        store.close()
        store = opener(directory, "cache", command)  # a writer checked the store on opening
    if not store.writable:
        try:  # a damaged store is refused, never analysed (its stored analysis neither)
            store.check(pages=True)
        except BaseException:
            store.close()
            raise
    return store


def _reporter(quiet: bool):
    """A progress bar (a context manager), or a silent reporter with ``--quiet``."""
    if quiet:
        return nullcontext(Reporter())
    return progress.reporter(None)


#: the finest coverage grids the options allow: 10 000 x 10 000 PCA cells, and cells of side
#: 1e-6 on a 2-D descriptor's plane
MAX_BINS = 10_000
MIN_BIN_SIZE = 1e-6


def _grid_and_executor_options(command):
    """The coverage grid and the executor options that analyze and compare share."""
    for option in reversed((
        click.option("--bins", type=click.IntRange(1, MAX_BINS), default=100, show_default=True,
                     help="PCA grid cells per axis."),
        click.option("--bin-size", type=FiniteRange(MIN_BIN_SIZE, 1.0), default=0.1,
                     show_default=True,
                     help="Cell side for 2-D descriptors (no PCA), on their plane min-max "
                          "normalised to [0, 1] as the reference does."),
        click.option("--raw-units", is_flag=True,
                     help="Bin a 2-D descriptor within its declared bounds instead (each "
                          "axis's [low, high] as [0, 1], so --bin-size is a share of it); "
                          "refused for a descriptor without bounds."),
        click.option("--executor", default="serial", show_default=True,
                     callback=known_executor),
        click.option("--workers", type=click.IntRange(min=1)),
    )):
        command = option(command)
    return command


@click.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--generations", help="Generations of both sides, e.g. 1-10 or 2,4,6 "
                                     "(default: every evolved generation).")
@click.option("--robustness-seed", type=click.IntRange(0, MAX_INT),
              help="Also replay the tournament with this duel seed (not the run's own) and "
                   "report the change.")
@_grid_and_executor_options
@click.option("--json", "as_json", is_flag=True, help="Print the analysis as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def analyze(directory, generations, robustness_seed, bins, bin_size, raw_units, executor, workers,
            as_json, quiet):
    """Intergenerational tournament, Elo, coverage, QD-score, novelty, size of a run."""
    store = _open(directory, "cache")
    if not store.writable:
        click.echo(f"note: {store.read_only_reason}: the analysis is computed but not stored",
                   err=True)
    try:
        last = last_generation(run_config(store))
        # only generations the run has: those of its config that its store holds
        have = min(last, max((r.generation for r in store.generation_rows()), default=0))
        gens = parse_generations(generations, have) if generations else None
        with _reporter(quiet) as reporter:
            result = run_analysis(store, gens, executor=executor, workers=workers, bins=bins,
                                  bin_size=bin_size, raw_units=raw_units,
                                  robustness_seed=robustness_seed, reporter=reporter)
    finally:
        store.close()
    if as_json:
        click.echo(json_text(result.to_json()))
        return
    _print(result)


def _print(result: Analysis) -> None:
    """``game analyze``'s table: one row per side and generation."""
    table = Table(title=f"intergenerational tournament: {result.duels} duels "
                        f"({result.invalid_duels} invalid)")
    complexity = result.complexity  # entropy of the action (atomic) counts
    for col in ("side", "gen", "elo", "coverage", "qd_score", "cum cov", "cum qd",
                "novelty", "size", *(("complexity",) if complexity else ())):
        table.add_column(col, justify="right")
    nan = float("nan")
    for side, gens in result.generations.items():
        for g in gens:
            measured = [f"{series.of(side).get(g, nan):.4f}"
                        for series in (result.coverage, result.qd_score,
                                       result.coverage_cumulative, result.qd_score_cumulative)]
            table.add_row(side, str(g), f"{result.elo.of(side)[g]:.1f}", *measured,
                          f"{result.novelty.of(side)[g]:.2f}", f"{result.size.of(side)[g]:.2f}",
                          *((f"{complexity.of(side).get(g, nan):.2f}",) if complexity else ()))
    console = Console()
    console.print(table)
    for measure, series in result.pair_measures.items():
        values = ", ".join(f"{g}: {v:.4f}" for g, v in sorted(series.items()))
        console.print(f"{measure} of each generation's best pair: {values}")
    if result.seed_robustness is not None:
        console.print(f"seed robustness: {result.seed_robustness.to_json()}")


@click.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.argument("solution_id", type=SOLUTION_ID)
@click.option("--json", "as_json", is_flag=True, help="Print the ancestry as JSON.")
def lineage(directory, solution_id, as_json):
    """The ancestry of a solution back to its random origins, with the genomes."""
    store = _open(directory)
    try:
        rows = ancestry(store, solution_id)
    finally:
        store.close()
    if as_json:
        click.echo(json_text([{"id": r.id, "side": r.side, "generation": r.generation,
                               "parents": list(r.parents), "digest": r.digest,
                               "genome": r.genome} for r in rows]))
        return
    for row in rows:
        parents = ", ".join(map(str, row.parents)) or "random"
        click.echo(f"{row.id:>8}  gen {row.generation:>3} {row.side:<4}  "
                   f"parents: {parents:<20} {row.digest}  {json.dumps(row.genome)[:80]}")


@click.command()
@click.argument("directories", nargs=-1, required=True, type=click.Path(file_okay=False))
@click.option("--top", type=click.IntRange(min=1), default=10, show_default=True,
              help="Best solutions of each side of each run in the round-robin.")
@_grid_and_executor_options
@click.option("--json", "as_json", is_flag=True, help="Print the comparison as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def compare(directories, top, bins, bin_size, raw_units, executor, workers, as_json, quiet):
    """Compare runs: round-robin Elo of their best solutions, Mann-Whitney U, coverage."""
    seen: dict[Path, str] = {}
    for d in directories:  # one run twice would count its picks twice under one name
        again = seen.setdefault(Path(d).resolve(), d)
        if again != d or list(directories).count(d) > 1:
            raise AnalysisError(f"run {d} is given twice (as {again}); compare each run once")
    stores: list[RunStore] = []
    try:
        for d in directories:
            stores.append(open_for_analysis(d, "game compare", _open))
        with _reporter(quiet) as reporter:
            result = run_compare(stores, list(directories), top=top, executor=executor,
                                 workers=workers, bins=bins, bin_size=bin_size,
                                 raw_units=raw_units, reporter=reporter)
    finally:
        for s in stores:
            s.close()
    if as_json:
        click.echo(json_text(result.to_json()))
        return
    table = Table(title=f"round-robin of the best {top} per side and run", box=box.SIMPLE_HEAD)
    for title, _ in COMPARE_COLUMNS:
        table.add_column(title)
    for row in result.table:
        cells = [cell(row) for _, cell in COMPARE_COLUMNS]
        table.add_row(*[f"{c:.4g}" if isinstance(c, float) else str(c) for c in cells])
    console = Console()
    console.print(table)
    for t in result.mann_whitney:
        console.print(f"Mann-Whitney U {t.a} vs {t.b}: U={t.u:.1f}, "
                      f"p={t.p:.3g}, Bonferroni p={t.p_bonferroni:.3g}")


#: ``game compare``'s table: (title, the cell of a row)
COMPARE_COLUMNS: tuple[tuple[str, Callable[[ComparisonRow], object]], ...] = (
    ("run", lambda r: Path(r.run).name),
    ("variant", lambda r: r.variant),
    ("Elo", lambda r: r.elo_mean),
    ("cov R", lambda r: r.coverage.red),
    ("cov B", lambda r: r.coverage.blue),
    ("QD R", lambda r: r.qd_score.red),
    ("QD B", lambda r: r.qd_score.blue),
    ("cum. cov R", lambda r: r.coverage_cumulative.red),
    ("cum. cov B", lambda r: r.coverage_cumulative.blue),
)
