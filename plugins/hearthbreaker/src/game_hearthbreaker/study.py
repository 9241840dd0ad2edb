"""``hearthbreaker-game-vs-me``: the paper's Hearthbreaker case study, GAME against ME on five
pairs of classes, and the domain's report sections.

The study (paper, "Case Study: Hearthbreaker", "Results"): **GAME** coevolves both classes'
decks in one run ("N_gen = 8, N_budget = 10000, N_task = 50, and N_cell = 20"); **ME** "only
one generation and one task, with the same total budget of 40000 evaluations per side and
number of cells in the archive", evolving "the deck of one side against the fixed starting deck
of the other side", once per side (here both halves in one run: ``sides = each-once``,
generation 1 Red, generation 3 Blue; :mod:`game.schedule`). At every scale ME's cells are
GAME's ``n_task x n_cell`` and its evaluations per side GAME's ``n_gen x budget // 2``.

Its report, besides the core's overview, intergenerational Elo per generation
("Hearthbreaker intergenerational tournament") and seed-robustness table:

- :func:`rebinned_tournament`: both archives "recomputed ... on a 2D grid with a bin size of
  0.1" and "a tournament between the new archives' elites for each pair of classes" (Fig.
  "Hearthbreaker quality comparison between GAME and ME": top-50 per arm and side,
  Mann-Whitney, 10 comparisons);
- :func:`table2`: coverage, QD-score and best elite against the starting deck at bin 0.05
  (Table "Illumination comparison between GAME and ME in Hearthbreaker against the starting
  deck"), beside the paper's numbers;
- :func:`archive_heatmaps`: those archives on the mana plane coloured by fitness against the
  starting deck (Fig. "Hearthbreaker archive comparison between GAME and ME");
- :func:`minion_share`: the share of minion cards in evolved decks and in the card pool
  (paper, "Limitations").

:func:`vs_starting_section` is the single-run report's ``vs-starting`` section (``game report``
of a hearthbreaker run). Measures on the binned plane are :mod:`game.studies.binning`'s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np
from game import BLUE, RED, GameError, Replayer, executor_for
from game.studies import (
    Arm,
    GridTable,
    Scale,
    Section,
    Study,
    StudyContext,
    StudyMatchup,
    StudyRun,
    esc,
    figure,
    grid_table,
    note,
    num,
    plane_cells,
    play_pairs,
    rebin_best,
    round_robin,
    top_by_fitness,
    union_bounds,
)
from game.studies.stats import mann_whitney, stars

from . import MATCHUPS
from .cards import MINION, pool
from .cli import StartingDuels, starting_duels
from .duel import MANA_SCALE

NAME = "hearthbreaker-game-vs-me"
SIDES = (RED, BLUE)
#: the re-binned tournament's cells (paper: "a 2D grid with a bin size of 0.1")
REBIN = 0.1
#: Table 2's cells (REFERENCE "Table 2": bin 0.05, 400 cells)
TABLE_BIN = 0.05
#: the duel seed of the seed-robustness replay (any seed other than the runs' own)
ROBUSTNESS_SEED = 1001

#: per scale, GAME's settings; ME takes one task of ``n_task x n_cell`` cells and spends
#: ``n_gen x budget // 2`` evaluations per side (``sides = each-once``)
SIZES: dict[str, dict[str, int]] = {
    "smoke": {"n_gen": 2, "n_task": 3, "n_cell": 3, "budget": 30, "n_init": 6,
              "domain.n_duels": 4},
    "small": {"n_gen": 8, "n_task": 10, "n_cell": 10, "budget": 500, "n_init": 40,
              "domain.n_duels": 20},
    "paper": {"n_gen": 8, "n_task": 50, "n_cell": 20, "budget": 10000, "n_init": 100,
              "domain.n_duels": 50},
}
#: smoke runs checkpoint inside their searches (so that a test can kill and resume one)
CHECKPOINTS = {"smoke": {"batch_size": 8, "checkpoint_every": 8}}
#: per scale, the best re-binned elites per arm and side in the tournament (paper: top-50)
TOP_REBINNED = {"smoke": 5, "small": 20, "paper": 50}

#: the paper's Table 2 (columns (a)-(j): each match-up's Red, then Blue; coverage in %)
PAPER_TABLE2: dict[str, dict[str, dict[str, float]]] = {
    letter: {"game": {"coverage": gc, "qd_score": gq, "best": gb},
             "me": {"coverage": mc, "qd_score": mq, "best": mb}}
    for letter, gc, mc, gq, mq, gb, mb in (
        ("a", 33.8, 66.0, 6.3, 12.5, 24.6, 26.1), ("b", 34.3, 70.8, 4.7, 9.1, 23.7, 23.4),
        ("c", 32.3, 65.3, 7.1, 13.3, 27.6, 27.9), ("d", 33.5, 61.5, 7.1, 13.1, 27.3, 27.1),
        ("e", 35.5, 66.3, 5.6, 10.8, 27.1, 26.7), ("f", 30.0, 69.3, 3.4, 6.2, 21.8, 22.6),
        ("g", 36.3, 64.0, 8.2, 14.9, 26.6, 28.0), ("h", 27.3, 63.8, 5.8, 12.1, 27.5, 28.0),
        ("i", 38.3, 66.8, 5.6, 9.3, 24.1, 25.3), ("j", 33.0, 71.5, 7.5, 16.4, 27.2, 28.2))
}

FIG_ELO = ("Fig. 'Hearthbreaker quality comparison between GAME and ME': \"GAME leads to "
           "better top-50 elites than ME for 7 out of 10 comparisons and is not significantly "
           "better for the other 3.\"")
TAB_2 = ("Table 'Illumination comparison between GAME and ME in Hearthbreaker against the "
         "starting deck': \"GAME has lower coverage and QD-Score but similar best fitness.\"")
FIG_ARCHIVE = ("Fig. 'Hearthbreaker archive comparison between GAME and ME against the "
               "starting decks': \"ME yields denser, larger coverage by focusing on a single "
               "task, whereas GAME illuminates 50 tasks simultaneously. Still, GAME finds "
               "solutions with similar quality to ME\"")
LIMITS = ("Section 'Limitations': \"all decks evolved with GAME have at least 86% (26 out of "
          "30) minion cards, with a median of 97% (29 out of 30). In contrast, minions only "
          "correspond to 65% of the available cards\"")


def matchups() -> tuple[StudyMatchup, ...]:
    """The paper's five pairs of classes (Red's class first)."""
    return tuple(StudyMatchup(f"{red}-{blue}", f"{red.capitalize()} vs {blue.capitalize()}",
                              {"domain.red_class": red, "domain.blue_class": blue})
                 for red, blue in MATCHUPS)


def study() -> Study:
    """The study (the factory ``register_studies`` registers)."""
    from game.studies import sections as core  # the core's sections, loaded with the study

    def scale(name: str, seeds: int, help: str) -> Scale:
        return Scale(seeds=seeds, settings={**SIZES[name], **CHECKPOINTS.get(name, {})},
                     help=help,
                     options={"top_rebinned": TOP_REBINNED[name],
                              "robustness_seed": ROBUSTNESS_SEED})

    me_cells = {name: {"n_cell": s["n_task"] * s["n_cell"]} for name, s in SIZES.items()}
    return Study(
        name=NAME,
        plugin="hearthbreaker",
        help="GAME (both sides) against ME (each side against the other's starting deck) on "
             "five pairs of Hearthbreaker classes",
        paper="Section 'Case Study: Hearthbreaker': Figs. 'Hearthbreaker intergenerational "
              "tournament', 'quality comparison between GAME and ME' and 'archive "
              "comparison', Tables 'Illumination comparison between GAME and ME' and "
              "'Robustness evaluation of the random seed in Hearthbreaker', 'Limitations'",
        arms=(
            Arm("game", "GAME", presets=("paper",),
                help="GAME: both decks coevolved in one run, N_task x N_cell cells per "
                     "generation"),
            Arm("me", "ME", presets=("me",), settings={"n_task": 1}, scales=me_cells,
                help="ME: one task of N_task x N_cell cells, each side against the other "
                     "class's starting deck with N_gen x N_budget // 2 evaluations"),
        ),
        matchups=matchups(),
        scales={
            "smoke": scale("smoke", 1, "seconds per run, for tests: 2 generations of 3 tasks "
                                       "x 3 cells, 30 evaluations, 4 duels per evaluation"),
            "small": scale("small", 1, "the paper's shape scaled down, about 20 minutes on 2 "
                                       "cores for the whole study: 8 generations of 10 tasks "
                                       "x 10 cells, 500 evaluations each (ME: 100 cells, "
                                       "2000 per side), 20 duels per evaluation instead of "
                                       "50, the top 20 re-binned elites per arm"),
            "paper": scale("paper", 3, "the paper's settings (N_gen 8, N_budget 10000, N_task "
                                       "50, N_cell 20; ME 1000 cells, 40,000 evaluations per "
                                       "side; 50 duels); 3 replications (the paper ran one "
                                       "replication per pair of classes)"),
        },
        sections=(core.overview, core.measures("elo", title="Hearthbreaker intergenerational "
                                                            "tournament: Elo per generation"),
                  core.generation_heatmap, rebinned_tournament, table2, archive_heatmaps,
                  minion_share, core.seed_robustness),
        robustness_arm="game",
        notes=("The card pool is the launch Basic and Classic cards the engine supports, and "
               "the engine is this package's own, not Hearthbreaker: numbers are the paper's "
               "shape, not its values.",
               "With several replications, the re-binned tournament holds every "
               "replication's picks (the paper ran one), and Table 2 shows the median over "
               "replications."),
    )


# -- the archives compared --------------------------------------------------------------------

@attrs.frozen
class SideArchive:
    """One side's final archive of one run: every elite of its last generation of that side
    (all tasks).

    Attributes:
        run: the run's name; ``arm`` its arm.
        side: the side; ``generation`` the generation.
        ids: ``(n,)`` the elites' solution ids (one per elite: a solution elite in two tasks'
            archives appears twice, with each task's fitness).
        points: ``(n, 2)`` their behaviours (mana cost mean and std / 10).
        fitness: ``(n,)`` their stored fitness (against their task).
    """

    run: str
    arm: str
    side: str
    generation: int
    ids: np.ndarray
    points: np.ndarray
    fitness: np.ndarray


def final_generation(run: StudyRun, side: str) -> int | None:
    """The run's last generation of ``side`` that holds elites (None without one)."""
    assert run.store is not None
    gens = [r.generation for r in run.store.generation_rows()
            if r.side == side and run.store.elites(r.generation)]
    return max(gens) if gens else None


def side_archive(run: StudyRun, side: str) -> SideArchive | None:
    """The run's final archive of ``side`` (None without one)."""
    gen = final_generation(run, side)
    if gen is None:
        return None
    assert run.store is not None
    elites = run.store.elites(gen)
    return SideArchive(run.name, run.arm.name, side, gen,
                       np.array([e.solution_id for e in elites], dtype=np.int64),
                       np.array([e.behaviour[:2] for e in elites], dtype=np.float64),
                       np.array([e.fitness for e in elites], dtype=np.float64))


def _pairs(ctx: StudyContext, m: StudyMatchup) -> list[tuple[StudyRun, StudyRun]]:
    """The usable (GAME, ME) runs of a match-up, paired by replication."""
    me = {r.spec.replication: r for r in ctx.usable(m, "me")}
    return [(g, me[g.spec.replication]) for g in ctx.usable(m, "game")
            if g.spec.replication in me]


def _letters(ctx: StudyContext, m: StudyMatchup) -> tuple[str, str]:
    """Table 2's columns of a match-up: (a)/(b) for the first, Red then Blue."""
    i = [x.name for x in ctx.study.matchups].index(m.name)
    return "abcdefghij"[2 * i], "abcdefghij"[2 * i + 1]


def _summary(values: Sequence[float]) -> dict[str, Any]:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not len(v):
        return {"n": 0, "median": None, "min": None, "max": None}
    return {"n": int(len(v)), "median": float(np.median(v)), "min": float(v.min()),
            "max": float(v.max())}


# -- 1. the re-binned tournament ---------------------------------------------------------------

def rebinned_tournament(ctx: StudyContext) -> Section | None:
    """GAME's and ME's final archives re-binned at 0.1 on the mana plane, their best
    re-binned elites in one round-robin per match-up, Elo per arm and side, Mann-Whitney."""
    anchor = "rebinned-tournament"
    k = int(ctx.options.get("top_rebinned", 50))
    n_tests = 2 * max(1, len(ctx.study.matchups))
    elo_rows, test_rows, panels = [], [], []
    verdicts: list[tuple[float, float, float]] = []
    for m in ctx.problems:
        by = ctx.by_arm(m)
        if "game" not in by or "me" not in by:
            continue
        runs = by["game"] + by["me"]
        picks: dict[str, list[tuple[str, int]]] = {RED: [], BLUE: []}
        fit: dict[tuple[str, int, str], float] = {}
        for side in SIDES:
            archives = [a for a in (side_archive(r, side) for r in runs) if a is not None]
            lo, hi = union_bounds(*(a.points for a in archives))
            for a in archives:
                best = rebin_best(a.points, a.fitness, REBIN, lo, hi)
                for i in top_by_fitness(best, a.fitness, k):
                    picks[side].append((a.run, int(a.ids[i])))
                    fit[(a.run, int(a.ids[i]), side)] = float(a.fitness[i])
        if not picks[RED] or not picks[BLUE]:
            continue
        ctx.say(f"study report: re-binned tournament of {m.title} "
                f"({len(picks[RED])} x {len(picks[BLUE])} duels)")
        rr = round_robin(ctx, runs, picks[RED], picks[BLUE], key=ctx.slug(m, anchor))
        groups: dict[str, dict[str, list[float]]] = {}
        for side in SIDES:
            groups[side] = {}
            for arm in ("game", "me"):
                values: list[float] = []
                for r in by[arm]:
                    values += rr.side_elo_of(r.name, side)
                groups[side][arm] = values
            own = rr.red if side == RED else rr.blue
            elo = rr.elo_red if side == RED else rr.elo_blue
            for (run, sid), e in zip(own, elo, strict=True):
                arm = next(r.arm.name for r in runs if r.name == run)
                elo_rows.append((m.name, side, arm, run, sid, fit[(run, sid, side)], float(e)))
            (t,) = mann_whitney({"GAME": groups[side]["game"], "ME": groups[side]["me"]},
                                pairs=[("GAME", "ME")], n_tests=n_tests)
            test_rows.append((m.title, side, t.n_a, t.n_b, t.median_a, t.median_b, t.u, t.p,
                              stars(t.p), t.p_corrected, stars(t.p_corrected)))
            verdicts.append((t.median_a, t.median_b, t.p))
            ctx.finding(f"rebinned.elo.{m.name}.{side}", paper=FIG_ELO, section=anchor,
                        claim="GAME's re-binned top elites have a higher Elo than ME's",
                        values={"game": _summary(groups[side]["game"]),
                                "me": _summary(groups[side]["me"]), "u": t.u, "p": t.p,
                                "stars": stars(t.p), "p_bonferroni": t.p_corrected,
                                "stars_bonferroni": stars(t.p_corrected),
                                "n_tests": n_tests, "top": k, "bin_size": REBIN})
        panels.append((m, groups, {side: row for side, row in zip(
            SIDES, test_rows[-2:], strict=True)}))
    if not panels:
        return None
    parts = [note(
        f"For each match-up and side, every elite of the side's final archive in each arm "
        f"(GAME: its last generation of that side, all tasks; ME: its one task) is re-binned "
        f"on the mana plane (mean and standard deviation of the mana cost), min-max "
        f"normalised over both arms' elites of that side, with square cells of side {REBIN}; "
        f"the best elite of each cell by its stored fitness is kept, and the {k} fittest of "
        f"each arm play a round-robin (every Red pick against every Blue pick). Stars: "
        f"two-sided Mann-Whitney U test of GAME's against ME's Elo, uncorrected as in the "
        f"paper's figure (* p &lt; 0.05, ** p &lt; 0.01, *** p &lt; 0.001, ns); the "
        f"Bonferroni-corrected p over the {n_tests} comparisons is beside it.")]
    fig = figure(2.6 * len(panels) + 0.6, 3.4)
    axes = np.atleast_1d(fig.subplots(1, len(panels), squeeze=False)[0])
    for ax, (m, groups, tests) in zip(axes, panels, strict=True):
        data = [groups[s][a] or [math.nan] for s in SIDES for a in ("game", "me")]
        box = ax.boxplot(data, positions=[0, 1, 3, 4], widths=0.7, patch_artist=True,
                         showfliers=False)
        for patch, colour in zip(box["boxes"], ("#c62828", "#ef9a9a", "#1f4fb4", "#90caf9"),
                                 strict=True):
            patch.set_facecolor(colour)
        for x, values in zip((0, 1, 3, 4), data, strict=True):
            jitter = np.linspace(-0.15, 0.15, len(values)) if len(values) > 1 else [0.0]
            ax.scatter(x + np.asarray(jitter), values, s=4, color="k", alpha=0.4, zorder=3)
        finite = [v for d in data for v in d if np.isfinite(v)] or [1500.0]
        low, high = min(finite), max(finite)
        pad = 0.08 * (high - low or 100.0)
        for mid, side in ((0.5, RED), (3.5, BLUE)):
            ax.text(mid, high + pad, tests[side][8], ha="center", va="bottom", fontsize=10)
        ax.set_ylim(low - pad, high + 3 * pad)
        ax.set_xticks([0, 1, 3, 4], ["GAME\nRed", "ME\nRed", "GAME\nBlue", "ME\nBlue"],
                      fontsize=8)
        ax.set(title=m.title)
        ax.title.set_fontsize(9)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("Elo (re-binned round-robin)")
    parts.append(ctx.figure(fig, "rebinned-elo", "Elo of the re-binned top elites of GAME and "
                            "ME per match-up and side"))
    parts.append(ctx.table("rebinned-tests", [
        "match-up", "side", "n GAME", "n ME", "median Elo GAME", "median Elo ME", "U", "p",
        "stars (p)", "p Bonferroni", "stars (Bonferroni)"], test_rows))
    file = ctx.csv("rebinned-elo", ["matchup", "side", "arm", "run", "solution_id",
                                    "stored_fitness", "elo"], elo_rows)
    parts.append(note(f'Every pick\'s Elo: <a href="{esc(file)}">CSV</a>.'))
    better = sum(1 for a, b, p in verdicts if a > b and p < 0.05)
    ns = sum(1 for a, b, p in verdicts if not p < 0.05)
    worse = sum(1 for a, b, p in verdicts if a < b and p < 0.05)
    ctx.finding("rebinned.summary", paper=FIG_ELO, section=anchor,
                claim="GAME significantly better in 7 of 10 comparisons, not significantly "
                      "better in the other 3",
                values={"comparisons": len(verdicts), "game_better_significant": better,
                        "not_significant": ns, "me_better_significant": worse,
                        "paper": {"comparisons": 10, "game_better_significant": 7,
                                  "not_significant": 3}})
    parts.append(note(f"GAME significantly better (p &lt; 0.05, uncorrected) in {better} of "
                      f"{len(verdicts)} comparisons, ME in {worse}, not significant in {ns} "
                      "(paper: GAME in 7 of 10, not significant in 3)."))
    return Section(anchor, "GAME vs ME: re-binned tournament", "".join(parts))


# -- 2. Table 2 and 3. its heat maps ----------------------------------------------------------

@attrs.frozen
class StartingSet:
    """One of Table 2's four sets of a match-up: elites and their fitness against the
    opponent class's starting deck.

    Attributes:
        arm, side: whose; ``generation`` the generation they come from.
        points: ``(n, 2)`` behaviours (mana cost mean and std / 10).
        fitness: ``(n,)`` fitness against the starting deck (NaN: invalid).
    """

    arm: str
    side: str
    generation: int
    points: np.ndarray
    fitness: np.ndarray


def vs_starting(ctx: StudyContext, run: StudyRun, side: str) -> StartingSet | None:
    """GAME's final elites of ``side`` (distinct solutions) re-evaluated against the opponent
    class's starting deck, with the run's settings and duel seed (cached: a second report
    plays nothing)."""
    gen = final_generation(run, side)
    if gen is None:
        return None
    assert run.store is not None
    rep = Replayer.from_store(run.store)
    duels = starting_duels(run.store, rep.search_space, rep.config.duel_seed, gen,
                           str(run.path))
    ctx.say(f"study report: {run.name}: {len(duels.ids)} {side} elites against the "
            f"{duels.opponent_class} starting deck")
    played = play_pairs(ctx, run, duels.reds, duels.blues,
                        key=f"vs-starting--{run.name}--{side}",
                        inputs={"run": run.name, "generation": gen, "ids": list(duels.ids)})
    fitness = played.fitness_red if side == RED else played.fitness_blue
    return StartingSet("game", side, gen, duels.behaviours, np.asarray(fitness, dtype=float))


def starting_sets(ctx: StudyContext, game: StudyRun, me: StudyRun) -> dict[tuple[str, str],
                                                                           StartingSet]:
    """Table 2's four sets of one replication: GAME's final Red and Blue elites against the
    starting deck (:func:`vs_starting`), and ME's archives with their fitness as is (they
    were evolved against the starting deck), by (arm, side)."""
    out: dict[tuple[str, str], StartingSet] = {}
    for side in SIDES:
        g = vs_starting(ctx, game, side)
        if g is not None:
            out[("game", side)] = g
        a = side_archive(me, side)
        if a is not None:
            out[("me", side)] = StartingSet("me", side, a.generation, a.points, a.fitness)
    return out


def table_measures(sets: dict[tuple[str, str], StartingSet], bin_size: float = TABLE_BIN
                   ) -> tuple[dict[tuple[str, str], GridTable], np.ndarray, np.ndarray]:
    """Coverage, QD-score and best fitness of each set on the plane min-max normalised over
    the union of all of them (REFERENCE "Table 2"), and that normalisation (``lo``, ``hi``)."""
    lo, hi = union_bounds(*(s.points for s in sets.values()))
    return ({key: grid_table(s.points, s.fitness, bin_size, lo, hi)
             for key, s in sets.items()}, lo, hi)


def table2(ctx: StudyContext) -> Section | None:
    """Table 2: coverage, QD-score and best elite of GAME and ME against the starting deck
    (bin 0.05), beside the paper's."""
    anchor = "table-2"
    rows, per_letter = [], {}
    for m in ctx.problems:
        if m.name not in {x.name for x in ctx.study.matchups}:
            continue
        letters = dict(zip(SIDES, _letters(ctx, m), strict=True))
        values: dict[tuple[str, str], list[GridTable]] = {}
        for game, me in _pairs(ctx, m):
            tables, _, _ = table_measures(starting_sets(ctx, game, me))
            for (arm, side), t in tables.items():
                values.setdefault((arm, side), []).append(t)
                paper = PAPER_TABLE2[letters[side]][arm]
                rows.append((m.name, letters[side], side, arm, game.spec.replication,
                             t.coverage, t.qd_score, t.best, t.filled, t.cells,
                             paper["coverage"] / 100, paper["qd_score"], paper["best"]))
        for side in SIDES:
            if ("game", side) not in values or ("me", side) not in values:
                continue
            letter = letters[side]
            ours = {arm: {key: float(np.median([getattr(t, key) for t in values[(arm, side)]]))
                          for key in ("coverage", "qd_score", "best")} for arm in ("game", "me")}
            per_letter[letter] = (m, side, ours)
            ctx.finding(f"table2.{letter}", paper=TAB_2, section=anchor,
                        claim="GAME has lower coverage and QD-score than ME, similar best",
                        values={"matchup": m.name, "side": side, **ours,
                                "replications": len(values[("game", side)]),
                                "paper": {arm: {"coverage": p["coverage"] / 100,
                                                "qd_score": p["qd_score"], "best": p["best"]}
                                          for arm, p in PAPER_TABLE2[letter].items()}})
    if not per_letter:
        return None
    letters_done = sorted(per_letter)
    head = "".join(f"<th>{esc(per_letter[c][0].title)} ({c}) {esc(per_letter[c][1])}</th>"
                   for c in letters_done)
    body = []
    for key, label, fmt in (("coverage", "Coverage", "{:.1%}"), ("qd_score", "QD-Score",
                                                                 "{:.1f}"),
                            ("best", "Best Elite", "{:.1f}")):
        for arm, arm_label in (("game", "GAME"), ("me", "ME")):
            cells = []
            for c in letters_done:
                printed = PAPER_TABLE2[c][arm][key] / (100 if key == "coverage" else 1)
                cells.append(f"<td>{num(per_letter[c][2][arm][key], fmt)} "
                             f"<span class=\"note\">(paper {num(printed, fmt)})</span></td>")
            body.append(f"<tr><th>{label}</th><th>{arm_label}</th>{''.join(cells)}</tr>")
    file = ctx.csv("table2", ["matchup", "column", "side", "arm", "replication", "coverage",
                              "qd_score", "best", "filled", "cells", "paper_coverage",
                              "paper_qd_score", "paper_best"], rows)
    parts = [note(
        f"GAME: every elite of its final Red and Blue archives, re-evaluated against the "
        f"opposing class's starting deck; ME: its archives' fitness as is (evolved against "
        f"that deck). Per match-up the four sets are binned on the mana plane min-max "
        f"normalised over their union, cells of side {TABLE_BIN} "
        f"({round(1 / TABLE_BIN) ** 2} cells): coverage = filled cells / cells, QD-score = "
        f"the sum over cells of the cell's best fitness (raw life difference) / cells, best "
        f"= the best fitness. Ours, with the paper's in brackets"
        + (" (median over replications)." if ctx.scale_spec.seeds > 1 else ".")),
        f"<table><tr><th></th><th></th>{head}</tr>{''.join(body)}</table>",
        note(f'Table: <a href="{esc(file)}">CSV</a> (every replication).')]
    lower_cov = sum(v[2]["game"]["coverage"] < v[2]["me"]["coverage"]
                    for v in per_letter.values())
    lower_qd = sum(v[2]["game"]["qd_score"] < v[2]["me"]["qd_score"]
                   for v in per_letter.values())
    gaps = [v[2]["game"]["best"] - v[2]["me"]["best"] for v in per_letter.values()]
    paper_gaps = [PAPER_TABLE2[c]["game"]["best"] - PAPER_TABLE2[c]["me"]["best"]
                  for c in letters_done]
    ctx.finding("table2.summary", paper=TAB_2, section=anchor,
                values={"columns": len(per_letter), "game_lower_coverage": int(lower_cov),
                        "game_lower_qd_score": int(lower_qd),
                        "best_gap_game_minus_me": _summary(gaps),
                        "paper": {"columns": 10, "game_lower_coverage": 10,
                                  "game_lower_qd_score": 10,
                                  "best_gap_game_minus_me": _summary(paper_gaps)}})
    parts.append(note(f"GAME's coverage is lower than ME's in {lower_cov} of {len(per_letter)} "
                      f"columns and its QD-score in {lower_qd} (paper: 10 and 10 of 10); "
                      f"GAME's best minus ME's best: median {num(np.median(gaps), '{:+.1f}')} "
                      f"(paper, same columns: {num(np.median(paper_gaps), '{:+.1f}')})."))
    return Section(anchor, "Table 2: illumination against the starting deck", "".join(parts))


def _heatmap(ax: Any, s: StartingSet, lo: np.ndarray, hi: np.ndarray, bin_size: float,
             norm: Any, cmap: str = "RdBu") -> tuple[Any, list[tuple[int, int, float, int]]]:
    """Draw one set's grid on ``ax``: each cell coloured by its best fitness, on the mana
    plane in mana (the normalisation's edges mapped back); the cells drawn, as
    ``(i, j, best, elites)``."""
    c, n_cells = plane_cells(s.points, bin_size, lo, hi)
    per_axis = int(round(math.sqrt(n_cells)))
    grid = np.full((per_axis, per_axis), np.nan)
    count = np.zeros((per_axis, per_axis), dtype=int)
    for cell, f in zip(c, s.fitness, strict=True):
        i, j = divmod(int(cell), per_axis)
        if np.isfinite(f):
            count[i, j] += 1
            grid[i, j] = f if np.isnan(grid[i, j]) else max(grid[i, j], f)
    span = np.where(hi > lo, hi - lo, 1.0)
    edges = np.linspace(0.0, 1.0, per_axis + 1)
    x = (lo[0] + edges * span[0]) * float(MANA_SCALE)
    y = (lo[1] + edges * span[1]) * float(MANA_SCALE)
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(grid.T), cmap=cmap, norm=norm)
    ax.set(xlabel="mean mana cost", ylabel="std of mana cost")
    cells = [(i, j, float(grid[i, j]), int(count[i, j])) for i in range(per_axis)
             for j in range(per_axis) if count[i, j]]
    return mesh, cells


def archive_heatmaps(ctx: StudyContext) -> Section | None:
    """GAME's re-evaluated final elites and ME's archive on the mana plane, coloured by
    fitness against the starting deck (the first replication of each match-up)."""
    from matplotlib.colors import Normalize

    anchor = "archive-heatmaps"
    parts, rows, found = [], [], {}
    for m in ctx.problems:
        pairs = _pairs(ctx, m)
        if not pairs:
            continue
        sets = starting_sets(ctx, *pairs[0])
        if not sets:
            continue
        tables, lo, hi = table_measures(sets)
        top = max((float(np.nanmax(np.abs(s.fitness))) for s in sets.values()
                   if np.isfinite(s.fitness).any()), default=1.0) or 1.0
        norm = Normalize(-top, top)
        fig = figure(8.0, 6.4)
        axes = fig.subplots(2, 2, squeeze=False)
        mesh = None
        for i, arm in enumerate(("game", "me")):
            for j, side in enumerate(SIDES):
                ax = axes[i, j]
                s = sets.get((arm, side))
                title = f"{ctx.study.arm(arm).title}, {side.capitalize()}"
                if s is None:
                    ax.set_axis_off()
                    continue
                mesh, cells = _heatmap(ax, s, lo, hi, TABLE_BIN, norm)
                t = tables[(arm, side)]
                ax.set_title(f"{title}: {t.filled} cells, best {t.best:+.1f}", fontsize=9)
                for ci, cj, best, n in cells:
                    rows.append((m.name, arm, side, ci, cj, best, n))
        if mesh is not None:
            fig.colorbar(mesh, ax=axes, label="fitness against the starting deck "
                                              "(life difference)")
        parts.append(f"<h3>{esc(m.title)}</h3>")
        parts.append(ctx.figure(fig, ctx.slug(m, anchor), ctx.title(m, "archives against the "
                                                                       "starting deck")))
        found[m.name] = {f"{arm}_{side}": {"filled": t.filled, "coverage": t.coverage,
                                           "best": t.best}
                         for (arm, side), t in tables.items()}
    if not found:
        return None
    file = ctx.csv("archive-heatmaps", ["matchup", "arm", "side", "cell_mean", "cell_std",
                                        "best_fitness", "elites"], rows)
    ctx.finding("archive_heatmaps", paper=FIG_ARCHIVE, section=anchor,
                claim="ME covers more cells; GAME's best is similar",
                values=found)
    intro = note(f"Each panel: the cells of Table 2's grid (side {TABLE_BIN} on the mana "
                 "plane normalised over the four sets, drawn back in mana) coloured by the "
                 "best fitness against the opponent class's starting deck among the elites in "
                 "the cell; GAME's elites re-evaluated against it, ME's as evolved against it. "
                 f'First replication of each match-up. Cells: <a href="{esc(file)}">CSV</a>.')
    return Section(anchor, "Archives against the starting deck", intro + "".join(parts))


# -- 4. minion share ----------------------------------------------------------------------------

def minion_fraction(deck: Any) -> float:
    """The share of minion cards in a deck."""
    by_id = pool().by_id
    return sum(by_id[c].kind == MINION for c in deck.cards) / len(deck.cards)


def pool_minion_share(hero: str) -> dict[str, float]:
    """Minions' share of the cards a deck of ``hero`` may hold: ``pool`` among the supported
    cards (what the variation draws from), ``data`` among all the data's cards of the class
    and neutral ones, supported or not."""
    p = pool()
    playable = p.playable(hero)
    every = [c for c in p.cards if c.cls in ("neutral", hero)]
    return {"pool": sum(c.kind == MINION for c in playable) / len(playable),
            "data": sum(c.kind == MINION for c in every) / len(every),
            "cards": len(playable)}


def minion_share(ctx: StudyContext) -> Section | None:
    """The share of minion cards in the decks of each arm's final generations, and in the
    card pool of each class."""
    anchor = "minion-share"
    shares: dict[tuple[str, str], list[float]] = {}
    classes: set[str] = set()
    for m in ctx.problems:
        for arm, runs in ctx.by_arm(m).items():
            for run in runs:
                assert run.store is not None
                space = Replayer.from_store(run.store).search_space
                for side in SIDES:
                    a = side_archive(run, side)
                    if a is None:
                        continue
                    classes.add(space.classes[side])
                    decks = run.store.decode_genomes(space, sorted(set(a.ids.tolist())),
                                                     what="an elite")
                    shares.setdefault((m.name, arm), []).extend(
                        minion_fraction(d) for d in decks.values())
    if not shares:
        return None
    rows: list[tuple[Any, ...]] = []
    values: dict[str, dict[str, Any]] = {}
    for arm in (a.name for a in ctx.study.arms):
        every: list[float] = []
        for m in ctx.problems:
            s = shares.get((m.name, arm))
            if not s:
                continue
            every += s
            rows.append((m.title, ctx.study.arm(arm).title, len(s), min(s), float(np.median(s)),
                         max(s), round(min(s) * 30), round(float(np.median(s)) * 30)))
            values.setdefault(arm, {})[m.name] = _summary(s)
        if every:
            rows.append(("all", ctx.study.arm(arm).title, len(every), min(every),
                         float(np.median(every)), max(every), round(min(every) * 30),
                         round(float(np.median(every)) * 30)))
            values.setdefault(arm, {})["all"] = _summary(every)
    pool_rows = [(hero, *pool_minion_share(hero).values()) for hero in sorted(classes)]
    ctx.finding("minions.evolved", paper=LIMITS, section=anchor,
                claim="every GAME deck is at least 86% minions (26 of 30), median 97% (29)",
                values={**values, "paper": {"game": {"min": 26 / 30, "median": 29 / 30}}})
    ctx.finding("minions.pool", paper=LIMITS, section=anchor,
                claim="minions are 65% of the available cards",
                values={"by_class": {h: {"pool": p, "data": d, "cards": n}
                                     for h, p, d, n in pool_rows},
                        "paper": {"available": 0.65}})
    fig = figure(6.5, 3.0)
    ax = fig.subplots()
    bins = np.arange(-0.5, 31.5, 1.0)
    for i, arm in enumerate(a.name for a in ctx.study.arms):
        counts = [round(v * 30) for (mm, aa), s in shares.items() if aa == arm for v in s]
        if counts:
            ax.hist(counts, bins=bins, alpha=0.6, color=f"C{i}",
                    label=ctx.study.arm(arm).title)
    ax.axvline(0.65 * 30, color="k", linestyle="--", linewidth=1,
               label="paper: 65% of the cards")
    here = float(np.mean([p for _, p, _, _ in pool_rows]))
    ax.axvline(here * 30, color="k", linestyle=":", linewidth=1,
               label=f"this pool: {here:.0%} of the cards")
    ax.set(xlabel="minion cards in the deck (of 30)", ylabel="decks")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    parts = [note("Every distinct elite deck of each run's final Red and Blue generations; "
                  "the paper reports GAME's decks as at least 86% minions (26 of 30), median "
                  "97% (29 of 30), against 65% of the available cards."),
             ctx.figure(fig, "minion-share", "minion cards per evolved deck"),
             ctx.table("minion-share", ["match-up", "arm", "decks", "min share", "median share",
                                        "max share", "min cards", "median cards"], rows),
             note("Minions among the cards a deck of each class may hold: the supported pool "
                  "(what the variation draws from), and all of the data's cards of the class "
                  "and neutral ones (supported or not)."),
             ctx.table("minion-pool", ["class", "share (pool)", "share (data)", "cards"],
                       pool_rows)]
    return Section(anchor, "Minion cards in evolved decks", "".join(parts))


# -- the single-run report's section ----------------------------------------------------------

def vs_starting_section(ctx: Any) -> Section | None:
    """``game report``'s ``vs-starting`` section of a hearthbreaker run: the last generation's
    elites against the opponent class's starting deck, a heat map on the mana plane (None for
    another domain's run)."""
    from matplotlib.colors import Normalize

    config = ctx.store.meta("config")
    if not isinstance(config, dict) or config.get("plugin") != "hearthbreaker":
        return None
    anchor, title = "vs-starting", "Elites against the starting deck"
    rep = Replayer.from_store(ctx.store)
    try:
        duels = starting_duels(ctx.store, rep.search_space, rep.config.duel_seed,
                               where=str(ctx.store.path.parent))
    except GameError as exc:
        return Section(anchor, title, note(f"Not available: {esc(exc)}."))
    ctx.say(f"report: {len(duels.ids)} elites against the {duels.opponent_class} starting "
            "deck")
    engine = executor_for(rep.evaluator, ctx.executor, ctx.workers)
    try:
        outcomes = engine.map(duels.matchups())
    finally:
        engine.close()
    scores = duels.scores([o.fitness(duels.side) if o.valid else None for o in outcomes])
    fitness = np.array([scores.get(i, np.nan) for i in duels.ids], dtype=float)
    s = StartingSet("run", duels.side, duels.generation, duels.behaviours, fitness)
    lo, hi = union_bounds(s.points)
    t = grid_table(s.points, s.fitness, TABLE_BIN, lo, hi)
    top = float(np.nanmax(np.abs(fitness))) if np.isfinite(fitness).any() else 1.0
    fig = figure(5.6, 4.2)
    ax = fig.subplots()
    mesh, _ = _heatmap(ax, s, lo, hi, TABLE_BIN, Normalize(-(top or 1.0), top or 1.0))
    fig.colorbar(mesh, ax=ax, label="fitness against the starting deck (life difference)")
    ax.set_title(f"generation {duels.generation} ({duels.side}, {duels.hero}) against the "
                 f"{duels.opponent_class} starting deck", fontsize=9)
    name = "vs-starting"
    fig.savefig(ctx.written.folder / ctx.written.add(name + ".png"), dpi=100)
    fig.savefig(ctx.written.folder / ctx.written.add(name + ".svg"), metadata={"Date": None})
    valid = fitness[np.isfinite(fitness)]
    text = (f"The {len(duels.ids)} elites of generation {duels.generation} "
            f"({esc(duels.side)}, {esc(duels.hero)}) against the "
            f"{esc(duels.opponent_class)} starting deck, {rep.evaluator.n_duels} duels each: "
            f"mean life difference {num(valid.mean() if len(valid) else None, '{:+.2f}')}, "
            f"best {num(valid.max() if len(valid) else None, '{:+.2f}')}"
            + (f", {len(duels.ids) - len(valid)} invalid" if len(valid) < len(duels.ids)
               else "")
            + f". Each cell (side {TABLE_BIN} of the elites' mana plane, min-max normalised) "
            f"shows its best elite; {t.filled} of {t.cells} cells are filled.")
    html = (note(text) + f'<img class="plot" src="{esc(name)}.png" alt="{esc(title)}">'
            + f'<p class="files">Files: <a href="{esc(name)}.png">PNG</a> &middot; '
            f'<a href="{esc(name)}.svg">SVG</a></p>')
    return Section(anchor, title, html)


__all__ = ["NAME", "PAPER_TABLE2", "SIZES", "SideArchive", "StartingDuels", "StartingSet",
           "archive_heatmaps", "final_generation", "matchups", "minion_fraction",
           "minion_share", "pool_minion_share", "rebinned_tournament", "side_archive",
           "starting_sets", "study", "table2", "table_measures", "vs_starting",
           "vs_starting_section"]
