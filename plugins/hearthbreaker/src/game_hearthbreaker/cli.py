"""``game hearthbreaker ...``: the card-support table, elites against the starting deck, and
deck codes in and out.

Errors a user can cause are raised as :class:`game.GameError`; the group (a
:class:`game.CommandGroup`) prints each as one ``Error:`` line with exit status 2.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import Any

import attrs
import click
import numpy as np
from game import (
    BLUE,
    RED,
    SOLUTION_ID,
    CommandGroup,
    GameError,
    Matchup,
    Replayer,
    executor_for,
    json_text,
    open_run,
)

from .cards import CLASSES, pool, support_table
from .decks import DeckCodeError, deck_problem, from_code, to_code


@click.group(cls=CommandGroup)
def hearthbreaker() -> None:
    """The hearthbreaker domain's own commands."""


@hearthbreaker.command()
@click.option("--markdown", is_flag=True, help="The full table as Markdown (CARDS.md).")
def cards(markdown) -> None:
    """Which cards the engine supports (summary, or --markdown for the full table)."""
    if markdown:
        click.echo(support_table(), nl=False)
        return
    p = pool()
    click.echo(f"{len(p.supported)} of {len(p.cards)} cards supported ({p.source})")
    for cls in ("neutral", *CLASSES):
        n = [c for c in p.cards if c.cls == cls]
        click.echo(f"  {cls:8} {sum(c.supported for c in n):3} of {len(n)}")


def _open(directory: str):
    """The run's store (read-only) and replayer; a :class:`GameError` when it is not a
    hearthbreaker run."""
    store = open_run(directory)
    try:
        rep = Replayer.from_store(store)
        if rep.config.plugin != "hearthbreaker":
            raise GameError(f"{directory} is a {rep.config.plugin} run, not a hearthbreaker run")
    except BaseException:
        store.close()
        raise
    return store, rep


@attrs.frozen
class StartingDuels:
    """A generation's elites, each paired with the opponent class's starting deck (what
    ``vs-starting`` plays, and the study's Table 2 re-evaluates).

    Attributes:
        generation: whose elites.
        side: their side; ``opponent`` the other.
        hero, opponent_class: the two classes.
        ids: the elites' distinct solution ids, sorted.
        behaviours: ``(n, 2)`` their stored behaviours (mana cost mean and std / 10), in
            ``ids`` order.
        reds, blues: the decks of each duel, in ``ids`` order (the starting deck on the
            opponent's side).
        seed: the run's duel seed.
    """

    generation: int
    side: str
    opponent: str
    hero: str
    opponent_class: str
    ids: tuple[int, ...]
    behaviours: Any
    reds: tuple[Any, ...]
    blues: tuple[Any, ...]
    seed: int

    def matchups(self) -> list[Matchup]:
        """One matchup per elite, in ``ids`` order."""
        return [Matchup(r, b, self.seed) for r, b in zip(self.reds, self.blues, strict=True)]

    def scores(self, fitness: Sequence[float | None]) -> dict[int, float]:
        """The elites' fitness (their side's, one per duel in ``ids`` order; None or NaN:
        invalid, left out) by solution id."""
        return {i: float(f) for i, f in zip(self.ids, fitness, strict=True)
                if f is not None and math.isfinite(f)}


def starting_duels(store, space, seed: int, generation: int | None = None,
                   where: str = "the run") -> StartingDuels:
    """The elites of ``generation`` (default: the last one with elites) of the run in
    ``store``, each against the opponent side's starting deck (the ME baseline's task,
    ``init_tasks = "starting"``); a :class:`GameError` naming ``where`` when there are none."""
    rows = {r.generation: r for r in store.generation_rows()}
    with_elites = [g for g in sorted(rows) if store.elites(g)]
    if not with_elites:
        raise GameError(f"the run at {where} has no elites yet")
    gen = with_elites[-1] if generation is None else generation
    if gen not in with_elites:
        raise GameError(f"generation {gen} has no elites; choose from {with_elites}")
    side = rows[gen].side
    elites = store.elites(gen)
    ids = sorted({e.solution_id for e in elites})
    behaviour = {e.solution_id: e.behaviour for e in elites}
    opponent = BLUE if side == RED else RED
    (start,) = space.named_genomes(opponent)["starting"]
    genomes = {i: space.from_json(g) for i, g in store.genomes(ids).items()}
    mine = tuple(genomes[i] for i in ids)
    theirs = (start,) * len(ids)
    return StartingDuels(gen, side, opponent, space.classes[side], space.classes[opponent],
                         tuple(ids), np.array([behaviour[i] for i in ids], dtype=np.float64),
                         mine if side == RED else theirs, theirs if side == RED else mine,
                         seed)


def starting_summary(duels: StartingDuels, scores: dict[int, float], top: int = 50
                     ) -> dict[str, Any]:
    """What ``vs-starting`` prints: the elites' count, invalid outcomes, mean, best and the
    mean of the best ``top`` of ``scores`` (:meth:`StartingDuels.scores`)."""
    best = sorted(scores.values(), reverse=True)
    return {"generation": duels.generation, "side": duels.side, "class": duels.hero,
            "opponent": f"{duels.opponent_class} starting deck", "elites": len(duels.ids),
            "invalid": len(duels.ids) - len(scores),
            "mean": sum(best) / len(best) if best else None,
            "max": best[0] if best else None,
            f"top{top}_mean": sum(best[:top]) / len(best[:top]) if best else None}


@hearthbreaker.command("vs-starting")
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--generation", type=click.IntRange(min=0),
              help="Whose elites (default: the last generation).")
@click.option("--top", type=click.IntRange(min=1), default=50, show_default=True,
              help="Also report the mean of the best TOP elites.")
@click.option("--executor", default="process", show_default=True,
              help="How the duels are played: serial, process, or a plugin's.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Worker processes (default: one per core).")
@click.option("--json", "as_json", is_flag=True, help="Print every elite's score as JSON.")
def vs_starting(directory, generation, top, executor, workers, as_json) -> None:
    """Score a run's elites against the opponent class's starting deck (the paper's Fig.)."""
    store, rep = _open(directory)
    try:
        duels = starting_duels(store, rep.search_space, rep.config.duel_seed, generation,
                               directory)
        evaluator = rep.evaluator
        engine = executor_for(evaluator, executor, workers)
        try:
            outcomes = engine.map(duels.matchups())
        finally:
            engine.close()
    finally:
        store.close()
    side = duels.side
    scores = duels.scores([o.fitness(side) if o.valid else None for o in outcomes])
    summary = starting_summary(duels, scores, top)
    if as_json:
        click.echo(json_text({**summary, "scores": {str(k): v for k, v in scores.items()}}))
        return
    gen, best = duels.generation, summary["max"]
    click.echo(f"generation {gen}: {len(duels.ids)} {side} ({duels.hero}) elites against "
               f"the {duels.opponent_class} starting deck, {evaluator.n_duels} duels each")
    if best is not None:
        click.echo(f"  mean life difference {summary['mean']:+.2f}, best {best:+.2f}, "
                   f"mean of the best {min(top, len(scores))}: {summary[f'top{top}_mean']:+.2f}")
    if summary["invalid"]:
        click.echo(f"  {summary['invalid']} invalid outcomes")


@hearthbreaker.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.argument("solution_id", type=SOLUTION_ID)
def deck(directory, solution_id) -> None:
    """Print a stored deck's cards and its Hearthstone deck code."""
    store, rep = _open(directory)
    try:
        row = store.solution(solution_id)
        if row is None:
            raise GameError(f"no solution {solution_id} in the run at {directory}")
        try:
            genome = rep.search_space.from_json(row.genome)
        except (KeyError, TypeError, ValueError) as exc:
            raise GameError(f"solution {solution_id} of the run at {directory} is not a deck: "
                            f"{exc!r:.80}") from None
        problem = deck_problem(genome)
        if problem:
            raise GameError(f"solution {solution_id} of the run at {directory} is not a valid "
                            f"deck: {problem}")
    finally:
        store.close()
    _print_deck(genome, pool())
    click.echo(to_code(genome))


def _print_deck(genome, p) -> None:
    click.echo(f"### {genome.hero} deck")
    for cid, n in sorted(Counter(genome.cards).items(),
                         key=lambda kv: (p.by_id[kv[0]].cost, p.by_id[kv[0]].name)):
        c = p.by_id[cid]
        click.echo(f"# {n}x ({c.cost}) {c.name}")


@hearthbreaker.command()
@click.argument("code")
@click.option("--json", "as_json", is_flag=True, help="Print the genome as JSON.")
def decode(code, as_json) -> None:
    """Read a Hearthstone deck code (from the game client) into a genome."""
    try:
        genome = from_code(code)
    except DeckCodeError as exc:
        raise GameError(str(exc)) from None
    if as_json:
        click.echo(json_text({"class": genome.hero, "cards": list(genome.cards)}, indent=None))
    else:
        _print_deck(genome, pool())
