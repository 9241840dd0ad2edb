"""The intergenerational tournament: the tasks of chosen generations of one side against those
of the other, as the paper measures a run (10 Red generations against 10 Blue ones).

Duels are played through an executor in batches and stored in the run store's
``analysis_duels`` table as each batch completes (a killed ``game analyze`` resumes where it
stopped; a second one reuses everything). Duels the run already played with the same seed (its
per-generation tournaments) are copied instead of replayed: duels are deterministic. A tag
names each tournament: ``main`` is played with the run's own duel seed, ``seed-N`` with seed
``N`` (seed robustness).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ..config import RunConfig, build, resolve
from ..errors import AnalysisError  # noqa: F401 (re-exported)
from ..evaluation import Context, Reporter, duel_rows, make_executor
from ..model import RED
from ..schedule import default_generations as schedule_defaults
from ..store import RunStore, duel_values, unblob

SCHEMA = """
CREATE TABLE IF NOT EXISTS analysis_duels (
    tag TEXT NOT NULL, red_id INTEGER NOT NULL, blue_id INTEGER NOT NULL,
    fitness_red REAL NOT NULL, fitness_blue REAL NOT NULL, valid INTEGER NOT NULL,
    reason TEXT NOT NULL, features TEXT NOT NULL, behaviour BLOB,
    PRIMARY KEY (tag, red_id, blue_id));
"""



@attrs.frozen
class Tournament:
    """A Red-versus-Blue tournament as matrices.

    Attributes:
        red_ids, blue_ids: ``(R,)``, ``(B,)`` distinct solution ids (rows, columns).
        red_gens, blue_gens: for each generation, the row (column) indices of its tasks.
        fitness_red, fitness_blue: ``(R, B)`` float64 (NaN where invalid).
        valid: ``(R, B)`` bool.
        features: ``(R, B)`` object array of the stored feature dicts.

    Behaviours are not held here (10 GB at paper scale): :func:`behaviours` streams them.
    """

    red_ids: np.ndarray
    blue_ids: np.ndarray
    red_gens: dict[int, np.ndarray]
    blue_gens: dict[int, np.ndarray]
    fitness_red: np.ndarray
    fitness_blue: np.ndarray
    valid: np.ndarray
    features: np.ndarray
    tag: str = "main"

    def per_generation(self, side: str, values: np.ndarray) -> dict[int, float]:
        """The mean of ``values`` over each generation's tasks of ``side``, by generation
        (NaN for a generation without tasks).

        Args:
            side: ``"red"`` (``values`` ``(R,)``, one per row) or ``"blue"`` (``(B,)``).
            values: one value per task of the side.
        """
        gens = self.red_gens if side == RED else self.blue_gens
        return {g: float(np.mean(values[idx])) if len(idx) else float("nan")
                for g, idx in sorted(gens.items())}


def run_config(store: RunStore) -> RunConfig:
    """The stored run's configuration, resolved against the installed plugins."""
    return resolve(None, file=store.meta("config"))


def parse_generations(text: str | None, n_gen: int) -> list[int]:
    """``"1-10"``, ``"2,4,6"`` or ``"1-3,8"`` -> sorted generations; None: the default."""
    if not text:
        return default_generations(n_gen)
    out: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                a, b = (int(x) for x in part.split("-", 1))
            else:
                a = b = int(part)
        except ValueError:
            raise AnalysisError(f"cannot read generations {text!r}; write e.g. 1-10 or 2,4,6") \
                from None
        # bounded before anything is allocated: "1-1000000000" names generations the run
        # does not have
        if not (0 <= a <= n_gen and 0 <= b <= n_gen):
            first = a if not 0 <= a <= n_gen else n_gen + 1  # the first it does not have
            raise AnalysisError(f"generation {first} is out of range: the run has generations "
                                f"0 to {n_gen}")
        if a > b:
            raise AnalysisError(f"generations {part!r} is an empty range; write the first "
                                "generation first, e.g. 1-10")
        out.update(range(a, b + 1))
    return sorted(out)


def default_generations(n_gen: int) -> list[int]:
    """Every evolved generation of a GAME run (``sides = alternate``) of ``n_gen``
    generations; with a single one also generation 0, the random Blue tasks it was evolved
    against, so that the tournament has both sides. Any schedule:
    :func:`game.schedule.default_generations` (what :func:`play` uses)."""
    return list(range(1, n_gen + 1)) if n_gen >= 2 else [0, 1]


def sides(store: RunStore, generations: Sequence[int]) -> tuple[dict[int, list[int]],
                                                                dict[int, list[int]]]:
    """The tasks of the chosen generations, split by side: ({gen: ids} Red, {gen: ids} Blue)."""
    rows = {r.generation: r for r in store.generation_rows()}
    red: dict[int, list[int]] = {}
    blue: dict[int, list[int]] = {}
    for g in generations:
        row = rows.get(g)
        if row is None or (g > 0 and row.phase == "search"):
            raise AnalysisError(f"generation {g} has not finished its search in this run")
        (red if row.side == RED else blue)[g] = store.tasks(g)
    if not red or not blue:
        raise AnalysisError("the tournament needs generations of both sides; choose others with "
                            "--generations")
    return red, blue


def play(store: RunStore, generations: Sequence[int] | None = None, *, tag: str = "main",
         seed: int | None = None, executor: str = "serial", workers: int | None = None,
         reporter: Reporter | None = None, batch: int = 256,
         descriptor: tuple[str, Mapping[str, Any]] | None = None,
         executor_options: Mapping[str, Any] | None = None) -> Tournament:
    """Play (or finish) the tournament ``tag`` between the chosen generations and return it.

    Args:
        store: the run.
        generations: generations of both sides (default: every evolved generation, 1..n_gen
            for GAME; the two one-sided generations of MTMB-ME and ME, never their random or
            fixed opponents: :func:`game.schedule.default_generations`).
        tag: the tournament's name in the store.
        seed: the duel seed (default: the run's own).
        executor, workers: how duels are evaluated.
        reporter: progress (the CLI shows a bar).
        batch: duels per stored batch.
        executor_options: the executor's options (e.g. a Dask ``scheduler``).
        descriptor: describe the duels with this descriptor (its name and options) instead
            of the run's, e.g. a study measuring every arm in one behaviour space; the run's
            own duels (described with its descriptor) are then never copied.
    """
    config = run_config(store)
    if descriptor is not None:
        config = attrs.evolve(config, components={**config.components,
                                                  "descriptor": descriptor[0]},
                              descriptor=dict(descriptor[1]))
    generations = list(generations) if generations is not None else schedule_defaults(config)
    red, blue = sides(store, generations)
    red_ids = list(dict.fromkeys(i for g in sorted(red) for i in red[g]))
    blue_ids = list(dict.fromkeys(i for g in sorted(blue) for i in blue[g]))
    store.ensure_tables(SCHEMA)
    done = {(r, b) for r, b in store.conn.execute(
        "SELECT red_id, blue_id FROM analysis_duels WHERE tag = ?", (tag,))}
    if seed is None or seed == config.duel_seed:
        seed = config.duel_seed
        if descriptor is None:
            _copy_run_duels(store, tag, set(red_ids), set(blue_ids), done)
    todo = [(r, b) for r in red_ids for b in blue_ids if (r, b) not in done]
    reporter = reporter or Reporter()
    total = len(red_ids) * len(blue_ids)
    reporter.start_tournament(0, total, total - len(todo))
    if todo:
        if seed != config.duel_seed:
            config = attrs.evolve(config, core={**config.core, "eval_seed": seed})
        comps = build(config)
        space = comps.search_space
        genomes = store.decode_genomes(space, {*red_ids, *blue_ids}, what="a task")
        engine = make_executor(comps, executor, workers, **dict(executor_options or {}))
        try:
            ctx = Context(config, comps, store, engine, reporter)
            timings: dict[str, float] = {}
            for start in range(0, len(todo), batch):
                pairs = todo[start : start + batch]
                outcomes, valid, behaviours = ctx.play(
                    RED, [genomes[r] for r, _ in pairs], [genomes[b] for _, b in pairs], timings)
                rows = [(tag, *duel_values(d))
                        for d in duel_rows(pairs, outcomes, valid, behaviours)]
                with store.conn:
                    store.conn.executemany(
                        "INSERT OR REPLACE INTO analysis_duels VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        rows)
                reporter.update_tournament(total - len(todo) + start + len(pairs))
        finally:
            engine.close()
    return load(store, tag, red, blue)


def _copy_run_duels(store: RunStore, tag: str, red_ids: set[int], blue_ids: set[int],
                    done: set[tuple[int, int]]) -> None:
    # stored values copied as they are (a DuelRow's columns), nothing decoded
    rows = [row for row in store.conn.execute(
        "SELECT red_id, blue_id, fitness_red, fitness_blue, valid, reason, features, behaviour"
        " FROM tournament") if row[0] in red_ids and row[1] in blue_ids
        and (row[0], row[1]) not in done]
    if rows:
        with store.conn:
            store.conn.executemany(
                "INSERT OR IGNORE INTO analysis_duels VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(tag, *row) for row in rows])
        done.update((r[0], r[1]) for r in rows)


def load(store: RunStore, tag: str, red: dict[int, list[int]],
         blue: dict[int, list[int]]) -> Tournament:
    """The stored tournament ``tag`` restricted to these generations' tasks, as matrices."""
    red_ids = np.array(list(dict.fromkeys(i for g in sorted(red) for i in red[g])), np.int64)
    blue_ids = np.array(list(dict.fromkeys(i for g in sorted(blue) for i in blue[g])), np.int64)
    row = {int(s): i for i, s in enumerate(red_ids)}
    col = {int(s): j for j, s in enumerate(blue_ids)}
    shape = (len(red_ids), len(blue_ids))
    fr = np.full(shape, np.nan)
    fb = np.full(shape, np.nan)
    valid = np.zeros(shape, dtype=bool)
    seen = np.zeros(shape, dtype=bool)
    features = np.empty(shape, dtype=object)
    # the columns of a DuelRow but the behaviour, which this never decodes (10 GB at paper scale)
    for red_id, blue_id, f_red, f_blue, ok, text in store.conn.execute(
        "SELECT red_id, blue_id, fitness_red, fitness_blue, valid, features FROM analysis_duels"
        " WHERE tag = ?", (tag,)
    ):
        i, j = row.get(red_id), col.get(blue_id)
        if i is None or j is None:
            continue
        seen[i, j] = True
        features[i, j] = store._json(text, f"the features of duel {red_id}-{blue_id}")
        if ok:
            valid[i, j] = True
            fr[i, j], fb[i, j] = f_red, f_blue
    if not seen.all():
        raise AnalysisError(f"tournament {tag!r} is incomplete: run `game analyze` to finish it")
    return Tournament(
        red_ids, blue_ids,
        {g: np.array([row[i] for i in ids], dtype=np.int64) for g, ids in red.items()},
        {g: np.array([col[i] for i in ids], dtype=np.int64) for g, ids in blue.items()},
        fr, fb, valid, features, tag,
    )


def behaviours(store: RunStore, tournament: Tournament, chunk: int = 4096,
               only: set[tuple[int, int]] | None = None, part: slice = slice(None)):
    """Stream the valid duels' behaviours: yields ``(rows (n,), cols (n,), X (n, dim))``.

    ``only`` restricts to these (row, col) index pairs (e.g. a sample for fitting a PCA);
    ``part`` takes these columns of each behaviour (a side's half).
    """
    row = {int(s): i for i, s in enumerate(tournament.red_ids)}
    col = {int(s): j for j, s in enumerate(tournament.blue_ids)}
    rows: list[int] = []
    cols: list[int] = []
    vecs: list[np.ndarray] = []
    for r, b, data in store.conn.execute(
        "SELECT red_id, blue_id, behaviour FROM analysis_duels WHERE tag = ? AND valid = 1"
        " AND behaviour IS NOT NULL", (tournament.tag,)
    ):
        i, j = row.get(r), col.get(b)
        if i is None or j is None or (only is not None and (i, j) not in only):
            continue
        rows.append(i)
        cols.append(j)
        vecs.append(unblob(data, store.path)[part])
        if len(vecs[-1]) != len(vecs[0]):
            raise store._damaged("tournament behaviours have different lengths")
        if len(vecs) == chunk:
            yield np.array(rows), np.array(cols), np.stack(vecs)
            rows, cols, vecs = [], [], []
    if vecs:
        yield np.array(rows), np.array(cols), np.stack(vecs)


def scores(tournament: Tournament, domain: Any) -> np.ndarray:
    """Red's score in [0, 1] for every duel (NaN where invalid), from the domain's mapping."""
    out = np.full(tournament.valid.shape, np.nan)
    for i, j in zip(*np.nonzero(tournament.valid), strict=True):
        out[i, j] = domain.red_score(tournament.fitness_red[i, j], tournament.fitness_blue[i, j])
    return out
