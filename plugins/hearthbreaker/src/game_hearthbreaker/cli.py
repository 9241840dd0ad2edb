"""``game hearthbreaker ...``: the card-support table, elites against the starting deck, and
deck codes in and out.

Errors a user can cause are raised as :class:`game.GameError`; the group (a
:class:`game.CommandGroup`) prints each as one ``Error:`` line with exit status 2.
"""

from __future__ import annotations

from collections import Counter

import click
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
        rows = {r.generation: r for r in store.generation_rows()}
        with_elites = [g for g in sorted(rows) if store.elites(g)]
        if not with_elites:
            raise GameError(f"the run at {directory} has no elites yet")
        gen = with_elites[-1] if generation is None else generation
        if gen not in with_elites:
            raise GameError(f"generation {gen} has no elites; choose from {with_elites}")
        side = rows[gen].side
        elites = store.elites(gen)
        ids = sorted({e.solution_id for e in elites})
        space, evaluator = rep.search_space, rep.evaluator
        opponent = BLUE if side == RED else RED
        # the opponent side's starting deck, as the ME baseline's task (init_tasks = "starting")
        (start,) = space.named_genomes(opponent)["starting"]
        genomes = {i: space.from_json(g) for i, g in store.genomes(ids).items()}
        seed = rep.config.duel_seed
        matchups = [Matchup(genomes[i], start, seed) if side == RED
                    else Matchup(start, genomes[i], seed) for i in ids]
        engine = executor_for(evaluator, executor, workers)
        try:
            outcomes = engine.map(matchups)
        finally:
            engine.close()
    finally:
        store.close()
    scores = {i: o.fitness(side) for i, o in zip(ids, outcomes, strict=True) if o.valid}
    best = sorted(scores.values(), reverse=True)
    summary = {"generation": gen, "side": side, "class": space.classes[side],
               "opponent": f"{space.classes[opponent]} starting deck", "elites": len(ids),
               "invalid": len(ids) - len(scores),
               "mean": sum(best) / len(best) if best else None,
               "max": best[0] if best else None,
               f"top{top}_mean": sum(best[:top]) / len(best[:top]) if best else None}
    if as_json:
        click.echo(json_text({**summary, "scores": {str(k): v for k, v in scores.items()}}))
        return
    click.echo(f"generation {gen}: {len(ids)} {side} ({space.classes[side]}) elites against "
               f"the {space.classes[opponent]} starting deck, {evaluator.n_duels} duels each")
    if best:
        click.echo(f"  mean life difference {summary['mean']:+.2f}, best {best[0]:+.2f}, "
                   f"mean of the best {min(top, len(best))}: {summary[f'top{top}_mean']:+.2f}")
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
