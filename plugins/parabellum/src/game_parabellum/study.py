"""The study ``parabellum-variants``: the paper's seven GAME variants and ablations on Parabellum
(section "GAME variants and ablations"), and the domain's own report sections on atomic usage.

Arms, in the paper's words: **GAME-SO** (single-objective fitness), **GAME-MO** (fitness, then
a smaller tree), **GAME-SO (no bootstrap)**, **Diversity-only** ("do not use fitness, only rule
(g.1)"), **Quality-only** ("MT-ME instead of MTMB-ME, i.e., each task has only one solution":
the core's ``archive=single``), **GAME-SO (Positions)** (the units' positions at 4 steps
instead of a VEM) and **GAME-SO (Handcrafted)** (average remaining health and time before
completion). At ``paper`` scale every run has the domain's ``paper`` preset ("three
replications of N_gen = 20 generations ... N_budget = 100,000 evaluations ..., N_task = 100
tasks ..., and N_cell = 25 cells", CLIP as the VEM).

Atomic usage (Figs. "Parabellum global trends" and "Arms race example"; REFERENCE.md 3). The
**elites of a generation** are the tasks of its per-generation tournament, the reference's
"block": the generation's new tasks and the previous generation's tasks they were evolved
against (the run store's ``tournament`` table; generation 0's random Blue tasks appear in
generation 1's). An elite **uses** an atomic when (``usage = "ran"``, the default, the
reference's and the paper's "looking at the activation of different atomics") it executed it
in at least one duel of that block, read from the duels' ``atomic_ids_*`` / ``atomic_counts_*``
features; or (``usage = "tree"``) when its tree has the atomic as a leaf. The global trends pool
both sides (the reference's ``100 (red users + blue users) / (n_red + n_blue)``); the arms race
counts each side among its own elites. An Attack *target* is any ``attack <target> <type>``
atomic, a Go_to *threshold* any ``go_to <slot> <threshold>`` atomic
(:mod:`game_parabellum.atomics`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from game import ConfigError, Replayer
from game.studies import (
    Arm,
    Scale,
    Section,
    Study,
    StudyContext,
    StudyRun,
    esc,
    figure,
    note,
    num,
)
from game.studies import sections as core
from game.studies.stats import band

from . import atomics as A
from . import trees as T

NAME = "parabellum-variants"
#: how an elite "uses" an atomic: executed it in a duel of its block, or has it in its tree
USAGES = ("ran", "tree")

#: per Attack target, its 6 atomics (one per enemy type and ``any``)
ATTACK_TARGETS: dict[str, frozenset[int]] = {
    q: frozenset(A.IDS[("attack", (q, t))] for t in A.TYPES) for q in A.Q}
#: per Go_to threshold (% of the sight range), its 5 atomics (one per target slot)
GO_TO_THRESHOLDS: dict[str, frozenset[int]] = {
    d: frozenset(A.IDS[("go_to", (s, d))] for s in A.SLOTS) for d in A.DISTANCES}
#: the two panels of Fig. "Parabellum global trends": (key, what a line is, lines)
TRENDS: tuple[tuple[str, str, dict[str, frozenset[int]]], ...] = (
    ("attack", "Attack target", ATTACK_TARGETS),
    ("go_to", "Go_to threshold (% of sight)", GO_TO_THRESHOLDS),
)
#: Fig. "Arms race example": Red's ``attack weakest archer`` (13), Blue's ``heal random
#: archer`` (176)
ARMS_RACE = {"red": A.IDS[("attack", ("weakest", "archer"))],
             "blue": A.IDS[("heal", ("random", "archer"))]}
SIDES = ("red", "blue")
COLOURS = {"red": "#c62828", "blue": "#1f4fb4"}

#: per block (generation), per side, per elite (solution id): the atomics it used
Usage = dict[int, dict[str, dict[int, frozenset[int]]]]


# -- the study --------------------------------------------------------------------------------

ARMS = (
    Arm("game-so", "GAME-SO", presets=("game-so",),
        help="full variant, single-objective fitness (the opposing side's depleted health)"),
    Arm("game-mo", "GAME-MO", presets=("game-mo",),
        help="full variant, fitness first and then a smaller behaviour tree"),
    Arm("no-bootstrap", "GAME-SO (no bootstrap)", presets=("game-so", "no-bootstrap"),
        help="GAME-SO without the bootstrapping between generations"),
    Arm("diversity-only", "Diversity-only", presets=("diversity-only",),
        help="no fitness, only rule (g.1)"),
    Arm("quality-only", "Quality-only", presets=("game-so", "quality-only"),
        help="MT-ME instead of MTMB-ME: each task has only one solution"),
    Arm("positions", "GAME-SO (Positions)", presets=("game-so",),
        settings={"components.descriptor": "parabellum-positions"},
        help="the units' positions at steps 25, 50, 75, 100 instead of a VEM"),
    Arm("handcrafted", "GAME-SO (Handcrafted)", presets=("game-so",),
        settings={"components.descriptor": "parabellum-handcrafted"},
        help="average remaining health and time before completion instead of a VEM"),
)

#: what the domain's sections read at every scale
OPTIONS = {"trend_arm": "game-mo", "arms_race_arm": "game-so", "usage": "ran",
           "arms_race": {"red": A.text(ARMS_RACE["red"]), "blue": A.text(ARMS_RACE["blue"])}}

SMALL = {"n_gen": 6, "n_task": 8, "n_cell": 5, "budget": 128, "n_init": 32,
         "components.descriptor": "efficientnet-lite0"}
SMOKE = {"n_gen": 3, "n_task": 3, "n_cell": 2, "budget": 24, "n_init": 8, "batch_size": 8,
         "checkpoint_every": 8,
         "domain.units": 2, "domain.steps": 20, "domain.batch": 1,
         "components.descriptor": "parabellum-handcrafted"}

SCALES = {
    "paper": Scale(seeds=3, presets=("paper",), options={
        **OPTIONS, "top": 10, "robustness_seed": 1},
        help="the paper's: 20 generations of 100,000 evaluations, 100 tasks, 25 cells, CLIP; "
             "3 replications (a cluster)"),
    "small": Scale(seeds=1, settings=SMALL, options={
        **OPTIONS, "top": 3, "robustness_seed": 1},
        help="6 generations of 128 evaluations, 8 tasks, 5 cells, EfficientNet-Lite0 as the "
             "VEM; 1 replication (about 25 minutes on 2 cores)"),
    "smoke": Scale(seeds=1, settings=SMOKE, options={
        **OPTIONS, "top": 2, "robustness_seed": 1},
        help="3 generations of 24 evaluations, 3 tasks, 2 units per type, 20 steps, the "
             "handcrafted descriptor for the VEM arms (tests; seconds per run; too short for "
             "the sides to meet, so no elite executes an Attack or a Go_to)"),
}

NOTES = (
    "Scale small uses EfficientNet-Lite0 (game-clip's efficientnet-lite0, ImageNet weights "
    "shipped in a wheel) as the VEM where the paper uses CLIP ViT-B/32, with 6 generations of "
    "128 evaluations, 8 tasks and 5 cells per task instead of 20 x 100,000, 100 and 25, and "
    "1 replication instead of 3; scale smoke uses the handcrafted descriptor for the VEM arms.",
    "Quality-only is the core's archive=single (the paper's MT-ME: one solution per task); "
    "the reference code reached it through a CVT archive (REFERENCE.md 6).",
    "Atomic usage: a generation's elites are the tasks of its tournament (its new tasks and "
    "the previous generation's, which they were evolved against: the reference's block); an "
    "elite uses an atomic when it executed it in at least one duel of that block "
    "(option usage=ran, the reference's; usage=tree: a leaf of its tree). Red evolves in odd "
    "generations, Blue in even ones (the paper counts from 0).",
)


def make_study() -> Study:
    """The study ``parabellum-variants`` (its sections: the core's, then the domain's)."""
    return Study(
        name=NAME, plugin="parabellum", arms=ARMS, scales=SCALES,
        sections=(core.overview, core.measures("size", "complexity", "novelty"),
                  core.joint_coverage, core.joint_elo, core.generation_heatmap,
                  core.seed_robustness, atomic_trends, arms_race),
        robustness_arm="game-so",
        help="the seven GAME variants and ablations on Parabellum: size, complexity, coverage, "
             "QD-score, open-endedness, top-10 Elo, seed robustness, atomic-usage trends, arms "
             "race",
        paper='section "Case Study: Parabellum": "GAME variants and ablations", "Measures", '
              'Figs. "Variants and ablations comparisons", "PCA projections ...", "Tournament '
              'ELO score ...", "Parabellum global trends", "Arms race example"; "Robustness to '
              'fixed random seed"',
        notes=NOTES,
    )


# -- which atomics the elites use ---------------------------------------------------------------

def tree_atomics(tree: T.Tree) -> frozenset[int]:
    """The atomic ids (:data:`game_parabellum.atomics.ATOMICS`) of a tree's leaves."""
    return frozenset(A.atomic_id(leaf) for leaf in T.leaves(tree))


def ran_atomics(features: Mapping[str, Any], side: str) -> frozenset[int]:
    """The action atomics ``side`` executed in one duel (its stored features
    ``atomic_ids_<side>`` and ``atomic_counts_<side>``); none when they are missing."""
    ids, counts = features.get(f"atomic_ids_{side}"), features.get(f"atomic_counts_{side}")
    if ids is None or counts is None:
        return frozenset()
    return frozenset(int(i) for i, c in zip(ids, counts, strict=False)
                     if i is not None and c is not None and i >= 0 and c > 0)


def share(used: Sequence[Iterable[int]], ids: Iterable[int]) -> float:
    """The share of elites (each given by the atomics it uses) that use at least one of
    ``ids``; NaN without elites."""
    if not used:
        return math.nan
    wanted = frozenset(ids)
    return sum(1 for u in used if wanted.intersection(u)) / len(used)


def block_usage(store: Any, usage: str = "ran") -> Usage:
    """Per generation whose tournament is complete, per side, per elite of its block (module
    docstring): the atomics it used."""
    if usage not in USAGES:
        raise ConfigError(f"usage must be one of {', '.join(USAGES)}, got {usage!r}")
    space = None
    out: Usage = {}
    for row in store.generation_rows():
        if row.phase != "done":
            continue
        duels = store.duels(row.generation)
        if not duels:
            continue
        used: dict[str, dict[int, set[int]]] = {"red": {}, "blue": {}}
        for d in duels:
            red = used["red"].setdefault(int(d.red_id), set())
            blue = used["blue"].setdefault(int(d.blue_id), set())
            if usage == "ran" and d.valid:
                red |= ran_atomics(d.features, "red")
                blue |= ran_atomics(d.features, "blue")
        if usage == "tree":
            if space is None:
                space = Replayer.from_store(store).search_space
            ids = [*used["red"], *used["blue"]]
            genomes = store.decode_genomes(space, ids, what="a task")
            for side in SIDES:
                for sid in used[side]:
                    used[side][sid] = set(tree_atomics(genomes[sid]))
        out[row.generation] = {s: {sid: frozenset(v) for sid, v in used[s].items()}
                               for s in SIDES}
    return out


def usage_series(usage: Usage, ids: Iterable[int], sides: Sequence[str] = SIDES
                 ) -> dict[int, float]:
    """Per generation, the percentage of the block's elites of ``sides`` (pooled) that use
    one of ``ids``."""
    ids = frozenset(ids)
    return {g: 100 * share([u for s in sides for u in block[s].values()], ids)
            for g, block in sorted(usage.items())}


def trend_series(usage: Usage) -> dict[str, dict[str, dict[int, float]]]:
    """Both panels of the global trends for one run: ``{panel: {line: {generation: %}}}``."""
    return {key: {q: usage_series(usage, ids) for q, ids in lines.items()}
            for key, _, lines in TRENDS}


def usage_json(usage: Usage) -> dict[str, Any]:
    """:func:`block_usage`'s value as JSON (for the study's cache)."""
    return {str(g): {s: {str(sid): sorted(u) for sid, u in block[s].items()} for s in SIDES}
            for g, block in usage.items()}


def usage_from_json(data: Mapping[str, Any]) -> Usage:
    """:func:`usage_json`'s inverse."""
    return {int(g): {s: {int(sid): frozenset(int(i) for i in u)
                         for sid, u in block[s].items()} for s in SIDES}
            for g, block in data.items()}


def resolve_atomic(value: Any) -> int:
    """An atomic given by id or text (``attack weakest archer``): its id."""
    if isinstance(value, bool):
        raise ConfigError(f"an atomic is an id or its text, got {value!r}")
    if isinstance(value, (int, np.integer)):
        if 0 <= int(value) < len(A.ATOMICS):
            return int(value)
        raise ConfigError(f"no atomic {value}: ids go from 0 to {len(A.ATOMICS) - 1}")
    text = " ".join(str(value).split())
    for i in range(len(A.ATOMICS)):
        if A.text(i) == text:
            return i
    raise ConfigError(f"no atomic {value!r}; `game parabellum atomics` lists them")


def arms_race_atomics(option: Any) -> dict[str, int]:
    """The two atomics of the arms race (``{"red": ..., "blue": ...}``, ids or texts)."""
    option = option or {}
    if not isinstance(option, Mapping):
        raise ConfigError("option arms_race is {'red': ATOMIC, 'blue': ATOMIC}")
    return {s: resolve_atomic(option.get(s, ARMS_RACE[s])) for s in SIDES}


# -- the study's sections ---------------------------------------------------------------------

def _usage_of(ctx: StudyContext, run: StudyRun, usage: str) -> Usage:
    """A run's :func:`block_usage`, kept in the study's cache."""
    store = run.store
    assert store is not None
    stamp = {"run": run.name, "config": store.meta("config"), "usage": usage,
             "generations": [(r.generation, r.phase, store.tournament_count(r.generation))
                             for r in store.generation_rows()]}
    ctx.say(f"atomic usage: {run.name}")
    data = ctx.cached(f"atomic-usage--{run.name}", stamp,
                      lambda: usage_json(block_usage(store, usage)))
    return usage_from_json(data)


def _usage_option(ctx: StudyContext) -> str:
    usage = ctx.options.get("usage", "ran")
    if usage not in USAGES:
        raise ConfigError(f"option usage must be one of {', '.join(USAGES)}, got {usage!r}")
    return usage


def _top(line_values: Mapping[str, float]) -> list[str]:
    """The lines of the highest value (ties: all of them); none when no line is above 0."""
    finite = {k: v for k, v in line_values.items() if math.isfinite(v)}
    best = max(finite.values(), default=0.0)
    return [k for k, v in finite.items() if v == best] if best > 0 else []


def _least(line_values: Mapping[str, float]) -> list[str]:
    """The lines of the lowest value (ties: all of them); none when no line is above 0."""
    finite = {k: v for k, v in line_values.items() if math.isfinite(v)}
    if max(finite.values(), default=0.0) <= 0:
        return []
    low = min(finite.values())
    return [k for k, v in finite.items() if v == low]


def _img(name: str, alt: str, csvs: Sequence[str]) -> str:
    links = [f'<a href="{esc(name)}.png">PNG</a>', f'<a href="{esc(name)}.svg">SVG</a>',
             *(f'<a href="{esc(c)}">CSV</a>' for c in csvs)]
    return (f'<img class="plot" src="{esc(name)}.png" alt="{esc(alt)}">'
            f'<p class="files">Files: {" · ".join(links)}</p>')


def _axes(ax: Any, ylabel: str) -> None:
    """Percentages from 0 to 100 over whole generations."""
    from matplotlib.ticker import MaxNLocator

    ax.set_ylim(-2, 102)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("generation")
    ax.set_ylabel(ylabel)


def _draw_trends(axes: Sequence[Any], per_run: Sequence[dict[str, dict[str, dict[int, float]]]],
                 title: str = "") -> None:
    """Both trend panels on ``axes``: per line the median over ``per_run`` and its min-max."""
    from matplotlib import colormaps

    colours = colormaps["tab10"]
    for ax, (key, what, lines) in zip(axes, TRENDS, strict=True):
        for k, q in enumerate(lines):
            b = band([r[key][q] for r in per_run])
            if not b.generations:
                continue
            ax.plot(b.generations, b.median, color=colours(k), label=q)
            if len(per_run) > 1:
                ax.fill_between(b.generations, b.low, b.high, color=colours(k), alpha=0.2)
        _axes(ax, "% of elites")
        ax.set_title(f"{title}{what}" if title else what, fontsize=9)
        ax.legend(fontsize=7, ncol=2)


def atomic_trends(ctx: StudyContext) -> Section | None:
    """Fig. "Parabellum global trends": per generation, the percentage of elites using each
    Attack target and each Go_to threshold, median and min-max over the replications of
    ``options["trend_arm"]`` (GAME-MO); the same for every arm in a second figure."""
    usage = _usage_option(ctx)
    trend_arm = str(ctx.options.get("trend_arm", "game-mo"))
    parts = [note(
        "Percentage of elites using (a) the Attack atomic with each target and (b) the Go_to "
        "atomic with each threshold, per generation: the median over replications and, shaded, "
        "their min and max. A generation's elites are the tasks of its tournament (its new "
        "tasks and the previous generation's); an elite uses an atomic when it "
        + ("executed it in at least one duel of that tournament." if usage == "ran" else
           "has it as a leaf of its tree.") + " The paper draws GAME-MO's three replications.")]
    shown = False
    for m in ctx.problems:
        by_arm = ctx.by_arm(m)
        if not by_arm:
            continue
        shown = True
        series = {arm: [(run, trend_series(_usage_of(ctx, run, usage))) for run in runs]
                  for arm, runs in by_arm.items()}
        rows = [(ctx.study.arm(arm).title, run.name, g, key, q, v)
                for arm, items in series.items() for run, s in items
                for key, _, lines in TRENDS for q in lines for g, v in s[key][q].items()]
        per_run_csv = ctx.csv(ctx.slug(m, "atomic-trends-runs"),
                              ("arm", "run", "generation", "panel", "line", "percent"), rows)
        band_rows = []
        for arm, items in series.items():
            for key, _, lines in TRENDS:
                for q in lines:
                    b = band([s[key][q] for _, s in items])
                    band_rows += [(ctx.study.arm(arm).title, key, q, g, b.median[i], b.low[i],
                                   b.high[i], b.n[i]) for i, g in enumerate(b.generations)]
        band_csv = ctx.csv(ctx.slug(m, "atomic-trends"),
                           ("arm", "panel", "line", "generation", "median", "min", "max", "n"),
                           band_rows)
        if trend_arm in series:
            label = ctx.study.arm(trend_arm).title
            fig = figure(10, 3.6)
            axes = fig.subplots(1, 2)
            _draw_trends(axes, [s for _, s in series[trend_arm]])
            for ax, letter in zip(axes, "ab", strict=True):
                ax.set_title(f"({letter}) {ax.get_title()}", fontsize=9)
            n = len(series[trend_arm])
            fig.suptitle(ctx.title(m, f"{label}: atomic usage ({n} replication"
                                      f"{'s' if n > 1 else ''})"), fontsize=10)
            parts.append(ctx.figure(fig, ctx.slug(m, "atomic-trends"),
                                    f"{label}'s atomic usage trends"))
            _trend_findings(ctx, m, trend_arm, series[trend_arm], usage)
        else:
            parts.append(note(f"The trend arm {esc(trend_arm)} has no finished, analysed run: "
                              "only the per-arm figure is drawn."))
        fig = figure(10, 2.3 * len(series) + 0.4)
        axes = fig.subplots(len(series), 2, squeeze=False)
        for row, (arm, items) in zip(axes, series.items(), strict=True):
            _draw_trends(row, [s for _, s in items], title=f"{ctx.study.arm(arm).title}: ")
        parts.append(ctx.figure(fig, ctx.slug(m, "atomic-trends-by-arm"),
                                "atomic usage trends of every arm"))
        parts.append(note(f'Numbers: <a href="{esc(band_csv)}">median, min, max</a> per arm; '
                          f'<a href="{esc(per_run_csv)}">every run</a>.'))
    if not shown:
        return None
    return Section("atomic-trends", "Parabellum global trends (atomic usage)", "".join(parts))


def _trend_findings(ctx: StudyContext, m: Any, arm: str,
                    items: Sequence[tuple[StudyRun, dict[str, dict[str, dict[int, float]]]]],
                    usage: str) -> None:
    """The numbers behind the paper's two takeaways, at the last generation."""
    label = ctx.study.arm(arm).title
    runs = [run.name for run, _ in items]
    prefix = f"atomic_usage.global_trends{'.' + m.name if m.name else ''}"
    paper = ('Fig. "Parabellum global trends": "Percentage of elites using (a) the Attack '
             'atomic with different targets and (b) the Go_to atomic for different thresholds '
             'through the generations. The solid line represents the median, and the shaded '
             'area between the min and max of GAME-MO\'s three replications."')
    claims = {
        "attack": "Regarding the Attack atomic, all replications converged to favor attacking "
                  "either the farthest unit or a unit at random (Fig. global_trends.a).",
        "go_to": "Examining the Go_to atomics, all replications favor using a threshold "
                 "distance equal to 50% of the sight range while avoiding exact positioning, "
                 "i.e., 0% (Fig. global_trends.b).",
    }
    for key, _, lines in TRENDS:
        per_line = {q: band([s[key][q] for _, s in items]) for q in lines}
        last = max((b.generations[-1] for b in per_line.values() if b.generations), default=None)
        if last is None:
            continue
        final = {q: b.at(last) for q, b in per_line.items() if last in b.generations}
        favoured = {run.name: _top({q: s[key][q].get(last, math.nan) for q in lines})
                    for run, s in items}
        values: dict[str, Any] = {"arm": label, "runs": runs, "usage": usage,
                                  "last_generation": last, "final_percent": final,
                                  "favoured_per_run": favoured}
        if key == "attack":
            values["all_favour_farthest_or_random"] = bool(favoured) and all(
                f and set(f) <= {"farthest", "random"} for f in favoured.values())
        else:
            values["all_favour_50"] = bool(favoured) and all(
                f == ["50"] for f in favoured.values())
            # None for a run that used no Go_to at all
            values["zero_least_used_per_run"] = {
                run.name: ("0" in least) if (least := _least(
                    {q: s[key][q].get(last, math.nan) for q in lines})) else None
                for run, s in items}
        ctx.finding(f"{prefix}.{key}", paper=paper, claim=claims[key], values=values,
                    section="atomic-trends")


def arms_race(ctx: StudyContext) -> Section | None:
    """Fig. "Arms race example": per generation, the percentage of Red elites using Red's
    atomic (``attack weakest archer``) and of Blue elites using Blue's (``heal random
    archer``), one panel per replication of ``options["arms_race_arm"]`` (GAME-SO)."""
    usage = _usage_option(ctx)
    arm = str(ctx.options.get("arms_race_arm", "game-so"))
    atoms = arms_race_atomics(ctx.options.get("arms_race"))
    words = {s: A.text(atoms[s]) for s in SIDES}
    parts = [note(
        f"Percentage of Red elites using <code>{esc(words['red'])}</code> (atomic "
        f"{atoms['red']}) and of Blue elites using <code>{esc(words['blue'])}</code> (atomic "
        f"{atoms['blue']}) per generation, one panel per replication: an arms race shows as "
        "both rising together. Elites and use as in the global trends.")]
    shown = False
    for m in ctx.problems:
        runs = ctx.usable(m, arm)
        if not runs:
            continue
        shown = True
        label = ctx.study.arm(arm).title
        per_run = []
        for run in runs:
            u = _usage_of(ctx, run, usage)
            per_run.append((run, {s: usage_series(u, [atoms[s]], (s,)) for s in SIDES}))
        rows = [(run.name, run.spec.replication + 1, s, atoms[s], words[s], g, v)
                for run, series in per_run for s in SIDES for g, v in series[s].items()]
        csv = ctx.csv(ctx.slug(m, "arms-race"), ("run", "replication", "side", "atomic",
                                                 "atomic_text", "generation", "percent"), rows)
        fig = figure(3.6 * len(per_run) + 0.4, 3.2)
        axes = fig.subplots(1, len(per_run), squeeze=False)[0]
        for ax, (run, series) in zip(axes, per_run, strict=True):
            for s in SIDES:
                gens = sorted(series[s])
                ax.plot(gens, [series[s][g] for g in gens], color=COLOURS[s], marker="o",
                        markersize=3, label=f"{s.capitalize()}: {words[s]}")
            _axes(ax, "% of the side's elites")
            ax.set_title(f"replication {run.spec.replication + 1}", fontsize=9)
            ax.legend(fontsize=7)
        fig.suptitle(ctx.title(m, f"{label}: arms race"), fontsize=10)
        parts.append(ctx.figure(fig, ctx.slug(m, "arms-race"), f"{label}'s arms race"))
        parts.append(note(f'Numbers: <a href="{esc(csv)}">CSV</a>.'))
        ctx.finding(
            f"arms_race{'.' + m.name if m.name else ''}",
            paper='Fig. "Arms race example": "Percentage of Red elites using the Attack atomic '
                  'on the weakest enemy archer and Blue elites using the Heal atomic on random '
                  'ally archers through the generations for GAME-SO\'s three replications. For '
                  'replication 2, as more Red elites targeted the Blue archers, Blue elites '
                  'evolved to heal their archers."',
            claim="among all Red elites, there was an increasing use of the Attack weakest "
                  "archer atomic from 0% at generation 0 to 40% at generation 16 and at the "
                  "same time, among Blue elites there was a similar increase in usage of the "
                  "Heal random archer atomic from 1% at generation 1 to 30% at generation 17. "
                  "These two atomics were not significantly used in the two other replications",
            values={"arm": label, "usage": usage, "atomics": {s: {"id": atoms[s],
                                                                  "text": words[s]}
                                                              for s in SIDES},
                    "replications": [_race_values(run, series) for run, series in per_run]},
            section="arms-race")
    if not shown:
        return None
    return Section("arms-race", "Arms race example", "".join(parts))


def _race_values(run: StudyRun, series: Mapping[str, Mapping[int, float]]) -> dict[str, Any]:
    """One replication's arms race: each side's first, last and highest percentage, and the
    Spearman correlation of the two sides' percentages over the generations."""
    out: dict[str, Any] = {"run": run.name, "replication": run.spec.replication + 1}
    for s in SIDES:
        gens = sorted(series[s])
        vals = [series[s][g] for g in gens]
        finite = [(g, v) for g, v in zip(gens, vals, strict=True) if math.isfinite(v)]
        if not finite:
            out[s] = None
            continue
        g_max, v_max = max(finite, key=lambda gv: (gv[1], -gv[0]))
        out[s] = {"first": {"generation": finite[0][0], "percent": finite[0][1]},
                  "last": {"generation": finite[-1][0], "percent": finite[-1][1]},
                  "max": {"generation": g_max, "percent": v_max}}
    common = sorted(set(series["red"]) & set(series["blue"]))
    red = np.array([series["red"][g] for g in common], float)
    blue = np.array([series["blue"][g] for g in common], float)
    keep = np.isfinite(red) & np.isfinite(blue)
    rho = None
    if keep.sum() >= 3 and np.ptp(red[keep]) > 0 and np.ptp(blue[keep]) > 0:
        from scipy.stats import spearmanr  # heavy: imported on first use

        rho = float(spearmanr(red[keep], blue[keep]).statistic)
    out["spearman_red_blue"] = rho
    return out


# -- the single-run report's section ----------------------------------------------------------

def atomic_usage_report(ctx: Any) -> Section | None:
    """``game report``'s "Atomic usage" of a Parabellum run: the global trends' two panels
    and the arms race's two atomics for this one run (None for another domain's run)."""
    store = ctx.store
    config = store.meta("config")
    if not isinstance(config, Mapping) or config.get("plugin") != "parabellum":
        return None
    ctx.say("report: atomic usage (reading every generation's tournament)")
    usage = block_usage(store, "ran")
    if not usage:
        return Section("atomic-usage", "Atomic usage", note(
            "No generation has finished its tournament yet: nothing to count."))
    trends = trend_series(usage)
    race = {s: usage_series(usage, [ARMS_RACE[s]], (s,)) for s in SIDES}
    fig = figure(13, 3.4)
    axes = fig.subplots(1, 3)
    _draw_trends(axes[:2], [trends])
    for s in SIDES:
        gens = sorted(race[s])
        axes[2].plot(gens, [race[s][g] for g in gens], color=COLOURS[s], marker="o",
                     markersize=3, label=f"{s.capitalize()}: {A.text(ARMS_RACE[s])}")
    _axes(axes[2], "% of the side's elites")
    axes[2].set_title("Arms-race atomics", fontsize=9)
    axes[2].legend(fontsize=7)
    written = ctx.written
    for suffix in (".png", ".svg"):
        fig.savefig(written.folder / written.add("atomic-usage" + suffix), dpi=100)
    rows = [("trends", key, q, g, v) for key, _, lines in TRENDS for q in lines
            for g, v in trends[key][q].items()]
    rows += [("arms race", s, A.text(ARMS_RACE[s]), g, v) for s in SIDES
             for g, v in race[s].items()]
    _write_csv(written.folder / written.add("atomic-usage.csv"),
               ("figure", "panel", "line", "generation", "percent"), rows)
    last = max(usage)
    top = {key: _top({q: trends[key][q].get(last, math.nan) for q in lines})
           for key, _, lines in TRENDS}
    html = note(
        "Percentage of this run's elites (the tasks of each generation's tournament: its new "
        "tasks and the previous generation's) that executed, in at least one duel of that "
        "tournament, the Attack atomic with each target, the Go_to atomic with each threshold "
        "(both sides pooled, as the paper's Fig. \"Parabellum global trends\"), and, per side, "
        f"Red's <code>{esc(A.text(ARMS_RACE['red']))}</code> and Blue's "
        f"<code>{esc(A.text(ARMS_RACE['blue']))}</code> (Fig. \"Arms race example\")."
        f" At generation {num(last)} the most used target is "
        f"{esc(', '.join(top['attack']) or 'none')} and the most used threshold "
        f"{esc(', '.join(top['go_to']) or 'none')}.")
    html += _img("atomic-usage", "atomic usage of this run", ["atomic-usage.csv"])
    return Section("atomic-usage", "Atomic usage", html)


def _write_csv(path: Any, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    """Write a CSV file through a temporary file renamed over ``path``."""
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if isinstance(v, float) and not math.isfinite(v) else v
                         for v in row])
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(buf.getvalue(), encoding="utf-8")
    tmp.replace(path)
