"""The core's sections of a study's report: what every study of the paper shows.

- :func:`overview`: the study, its arms at this scale, its runs and their state;
- :func:`measures`: per-generation measures of each run's own analysis (Elo, coverage,
  QD-score, open-endedness, size, behavioural complexity) as the paper draws them: per arm
  "the median, and the shaded area the min and max" over replications;
- :func:`joint_coverage`: coverage and QD-score on "a single 2D PCA projection for all the
  behaviors of the intergenerational tournaments for all replications", 100 x 100, cumulative
  over generations, with one PCA panel per arm and replication (arms of another descriptor,
  e.g. GAME-SO (Positions), measured on their tournament described with the first arm's);
- :func:`joint_elo`: "select the best 10 solutions from each side for each run of each
  variant, perform a round-robin tournament, and compute the ELO score", Mann-Whitney U tests
  with Bonferroni correction between arms;
- :func:`generation_heatmap`: the mean Red score of every Red generation against every Blue
  generation, one panel per arm;
- :func:`seed_robustness`: the tournament of the robustness arm's first replication replayed
  with another duel seed (mean and mean absolute fitness change, Spearman rho of the Elo).

Each is a function of the :class:`~game.studies.context.StudyContext` returning a
:class:`~game.analysis.report.page.Section` (or None when it has nothing to show); each
writes its figures as PNG and SVG, its numbers as CSV, and its comparisons as findings.
"""

from __future__ import annotations

import sqlite3
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from ..analysis.elo import rate
from ..analysis.measures import side_measures
from ..analysis.points import duel_points
from ..analysis.report.generations import generation_scores
from ..analysis.report.page import Section, esc, note
from ..analysis.report.plots import SIDE_COLOURS, figure
from ..analysis.results import Grid
from ..analysis.tournament import AnalysisError, load, run_config, scores, sides
from ..config import build
from ..model import BLUE, RED, SIDES
from ..plugins import registry
from .context import StudyContext, StudyRun
from .model import StudyMatchup
from .play import RoundRobin, round_robin, top_tasks
from .runner import MEASURE_TAG, measure_descriptor
from .stats import Band, band, mann_whitney

#: the per-run measures :func:`measures` draws: name -> (label, what the paper calls it)
MEASURES: dict[str, tuple[str, str]] = {
    "elo": ("mean Elo", "ELO score of each generation's elites (intergenerational tournament)"),
    "coverage": ("coverage", "coverage per generation (own PCA)"),
    "qd_score": ("QD-score", "QD-score per generation (own PCA)"),
    "coverage_cumulative": ("coverage (cumulative)", "coverage through generations"),
    "qd_score_cumulative": ("QD-score (cumulative)", "QD-score through generations"),
    "novelty": ("open-endedness", "share of new rankings (open-endedness)"),
    "size": ("solution size", "number of nodes of the elites (solution size)"),
    "complexity": ("behavioural complexity", "entropy of the actions (behavioral complexity)"),
}


def _colour(i: int) -> str:
    return f"C{i % 10}"


def _draw_band(ax: Any, b: Band, colour: str, label: str) -> None:
    if not b.generations:
        return
    x = np.array(b.generations)
    ax.plot(x, b.median, "o-", color=colour, label=label, linewidth=1.8, markersize=3)
    if max(b.n) > 1:
        ax.fill_between(x, b.low, b.high, color=colour, alpha=0.2, linewidth=0)


# -- overview ---------------------------------------------------------------------------------

def overview(ctx: StudyContext) -> Section:
    """The study, the scale, every arm's settings and every run's state."""
    study, scale = ctx.study, ctx.scale_spec
    help_ = study.help if study.help.endswith(".") or not study.help else study.help + "."
    parts = [note(f"{esc(help_)}" + (f" Paper: {esc(study.paper)}." if study.paper else ""))]
    parts.append(note(f"Scale <b>{esc(ctx.scale)}</b>: {esc(scale.help)} "
                      f"({scale.seeds} replication{'s' if scale.seeds != 1 else ''} by default)."))
    for line in study.notes:
        parts.append(note(f'<span class="warn">Note:</span> {esc(line)}'))
    arms = [(a.title, a.name, ", ".join(a.presets) or "-",
             ", ".join(f"{k}={v}" for k, v in {**a.settings,
                                                **a.scales.get(ctx.scale, {})}.items()) or "-",
             a.help) for a in study.arms]
    parts.append(ctx.table("arms", ["arm", "folder", "presets", "settings", "paper"], arms))
    if study.matchups:
        parts.append(ctx.table("matchups", ["match-up", "folder", "settings"],
                               [(m.title, m.name, ", ".join(f"{k}={v}" for k, v in
                                                           m.settings.items()))
                                for m in study.matchups]))
    rows = [(r.name, r.arm.title, r.matchup.title or "-", r.spec.seed, r.status, r.error or "")
            for r in ctx.runs]
    parts.append(ctx.table("runs", ["run", "arm", "match-up", "seed", "status", "note"], rows))
    done = sum(r.usable for r in ctx.runs)
    ctx.finding("runs", paper="the study's runs", section="overview",
                values={"total": len(ctx.runs), "usable": done,
                        "by_status": {s: sum(r.status == s for r in ctx.runs)
                                      for s in sorted({r.status for r in ctx.runs})}})
    if done < len(ctx.runs):
        parts.append(note(f'<span class="warn">{len(ctx.runs) - done} of {len(ctx.runs)} runs '
                          "are not finished and analysed</span>: the sections below use the "
                          f"{done} that are; `game study run` continues the others."))
    return Section("overview", "Study", "".join(parts))


# -- per-run measures as bands ----------------------------------------------------------------

def measures(*names: str, title: str = "", anchor: str = "") -> Callable[[StudyContext],
                                                                        Section | None]:
    """A section drawing the per-generation measures ``names`` (keys of :data:`MEASURES`) of
    each run's own analysis: per match-up, a row per measure and a column per side, one band
    per arm (median and min-max over its replications)."""
    unknown = [n for n in names if n not in MEASURES]
    if unknown or not names:
        raise ValueError(f"unknown measures {unknown}; choose from {', '.join(MEASURES)}")
    anchor = anchor or "measures-" + "-".join(n.replace("_", "-") for n in names)
    title = title or "Per generation: " + ", ".join(MEASURES[n][0] for n in names)

    def section(ctx: StudyContext) -> Section | None:
        parts, rows, values = [], [], {}
        for m in ctx.problems:
            arms = ctx.by_arm(m)
            if not arms:
                continue
            bands: dict[tuple[str, str, Any], Band] = {}
            for name in names:
                for arm, runs in arms.items():
                    for side in SIDES:
                        series = [_measure(r, name, side) for r in runs]
                        bands[(name, arm, side)] = band([s for s in series if s is not None])
            fig = figure(9.0, 2.8 * len(names))
            axes = np.atleast_2d(fig.subplots(len(names), 2, squeeze=False))
            for i, name in enumerate(names):
                for j, side in enumerate(SIDES):
                    ax = axes[i, j]
                    for k, arm in enumerate(arms):
                        _draw_band(ax, bands[(name, arm, side)], _colour(k),
                                   ctx.study.arm(arm).title)
                    ax.set(xlabel="generation", ylabel=MEASURES[name][0],
                           title=f"{MEASURES[name][0]}: {side.capitalize()}")
                    ax.grid(alpha=0.3)
                    ax.xaxis.get_major_locator().set_params(integer=True)
            axes[0, 0].legend(fontsize=7)
            stem = ctx.slug(m, anchor)
            parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
            parts.append(ctx.figure(fig, stem, ctx.title(m, title)))
            per: dict[str, Any] = {}
            for (name, arm, who), b in bands.items():
                for g, med, lo, hi, n in zip(b.generations, b.median, b.low, b.high, b.n,
                                             strict=True):
                    rows.append((m.name, arm, who, name, g, med, lo, hi, n))
                if b.generations:
                    per.setdefault(name, {}).setdefault(arm, {})[who] = {
                        "final": b.last(), "median": dict(zip(b.generations, b.median,
                                                              strict=True))}
            values[m.name or "all"] = per
        if not parts:
            return Section(anchor, title, note("No finished, analysed run yet."))
        csv = ctx.csv(anchor, ["matchup", "arm", "side", "measure", "generation", "median",
                               "min", "max", "replications"], rows)
        for name in names:
            ctx.finding(f"measures.{name}", section=anchor, paper=MEASURES[name][1],
                        values={m: v.get(name, {}) for m, v in values.items()})
        return Section(anchor, title, "".join(parts) + note(
            "Solid line: the median over an arm's replications; shaded: their min and max "
            f"(as the paper draws them). Numbers: <a href=\"{esc(csv)}\">{esc(csv)}</a>."))

    section.__name__ = anchor.replace("-", "_")
    return section


def _measure(run: StudyRun, name: str, side: str) -> dict[int, float] | None:
    a = run.analysis
    assert a is not None
    value = getattr(a, name)
    return None if value is None else dict(value.of(side))


# -- joint coverage on one PCA ----------------------------------------------------------------

def joint_coverage(ctx: StudyContext) -> Section | None:
    """Coverage and QD-score of every run on one plane per match-up (a PCA over all runs'
    tournament behaviours, 100 x 100 cells; a 2-D descriptor's min-max plane), per generation
    and cumulative, as bands per arm; and one panel of points per run. A run of another
    descriptor than the study's first arm is measured on its tournament described again
    with the first arm's (``game study run`` makes it); without it, on a plane of its own,
    marked so."""
    anchor, title = "joint-coverage", "Coverage and QD-score on one plane"
    parts, rows, values = [], [], {}
    bins = int(ctx.options.get("bins", 100))
    bin_size = float(ctx.options.get("bin_size", 0.1))
    for m in ctx.problems:
        groups = _by_descriptor(ctx, m)
        if not groups:
            continue
        measured: dict[str, list[tuple[StudyRun, Any, Any]]] = {}
        for descriptor, tagged in groups.items():
            runs = [r for r, _ in tagged]
            ctx.say(f"study report: one plane over {len(runs)} runs ({descriptor})")
            config = run_config(runs[0].reader)
            desc = build(config).descriptor
            domain = registry().get("domains", config.plugin)
            tournaments = [load(r.reader, tag, *_sides_of(r)) for r, tag in tagged]
            plane = duel_points(list(zip([r.reader for r in runs], tournaments, strict=True)),
                                desc)
            described = [r.arm.title for r, tag in tagged if tag == MEASURE_TAG]
            if described:
                parts.append(note(f"{esc(', '.join(sorted(set(described))))}: the "
                                  "tournament described again with "
                                  f"<code>{esc(descriptor)}</code> (the first arm's "
                                  "descriptor), so that every arm is on one plane, as the "
                                  "paper measures them."))
            grid = Grid.of(plane.pca, bins, bin_size, False)
            for k, (r, t) in enumerate(zip(runs, tournaments, strict=True)):
                sm = side_measures(t, scores(t, domain), plane.sides(k), grid)
                measured.setdefault(r.arm.name, []).append((r, sm, plane.sides(k)))
            if plane.explained is not None:
                ratio = plane.explained.red
                parts.append(note(f"{esc(ctx.title(m, descriptor))}: one PCA over "
                                  f"{len(runs)} runs; the components explain "
                                  f"{100 * ratio[0]:.1f}% and {100 * ratio[1]:.1f}% of the "
                                  "variance (the paper's: 22% and 10% for Parabellum)."))
        main = next(iter(groups))
        own = {r.arm.name for d, rs in groups.items() if d != main for r, _ in rs}
        fig = figure(9.0, 5.6)
        axes = fig.subplots(2, 2, squeeze=False)
        per: dict[str, Any] = {}
        for k, (arm, items) in enumerate(measured.items()):
            label = ctx.study.arm(arm).title + (" (own plane)" if arm in own else "")
            for j, side in enumerate(SIDES):
                for i, key in enumerate(("coverage_cumulative", "qd_score_cumulative")):
                    b = band([dict(getattr(sm, key).of(side)) for _, sm, _ in items])
                    _draw_band(axes[i, j], b, _colour(k), label)
                    for g, med, lo, hi, n in zip(b.generations, b.median, b.low, b.high, b.n,
                                                 strict=True):
                        rows.append((m.name, arm, side, key, g, med, lo, hi, n))
                    if b.generations:
                        per.setdefault(key, {}).setdefault(arm, {})[side] = b.last()
        for j, side in enumerate(SIDES):
            axes[0, j].set(title=f"coverage (cumulative): {side.capitalize()}",
                           ylabel="coverage")
            axes[1, j].set(title=f"QD-score (cumulative): {side.capitalize()}",
                           ylabel="QD-score", xlabel="generation")
        for ax in fig.axes:
            ax.grid(alpha=0.3)
            ax.xaxis.get_major_locator().set_params(integer=True)
        axes[0, 0].legend(fontsize=7)
        parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
        parts.append(ctx.figure(fig, ctx.slug(m, "joint-coverage"),
                                ctx.title(m, "coverage and QD-score")))
        parts.append(_panels(ctx, m, measured, own))
        values[m.name or "all"] = per
    if not parts:
        return Section(anchor, title, note("No finished, analysed run yet."))
    csv = ctx.csv(anchor, ["matchup", "arm", "side", "measure", "generation", "median", "min",
                           "max", "replications"], rows)
    ctx.finding("coverage.final", section=anchor, values=values,
                **_cites(
                    ctx, paper="coverage and QD-score on one 2D PCA of all variants' "
                    "tournament behaviours, 100x100 grid, cumulative through generations "
                    "(Parabellum \"Variants and ablations comparisons\" c-d; Wrestling "
                    "\"Wrestling visual diversity through generations\")",
                    claim="GAME leads to higher coverage than GAME-CVT and Random, but lower "
                    "than MTMB-ME (Wrestling); GAME requires the VEM to reach the highest "
                    "diversity and QD-Score (Parabellum)"))
    return Section(anchor, title, "".join(parts) + note(
        f"Cumulative coverage and QD-score over each side's generations on a {bins}x{bins} "
        "grid over the plane (a 2-D descriptor: cells of side "
        f"{bin_size}); solid: the median over replications, shaded: min and max. "
        f"Numbers: <a href=\"{esc(csv)}\">{esc(csv)}</a>."))


def _by_descriptor(ctx: StudyContext, m: StudyMatchup
                   ) -> dict[str, list[tuple[StudyRun, str]]]:
    """The usable runs of a match-up with the tag of their tournament to measure, grouped by
    the descriptor of its behaviours: the first arm's group first. A run of another
    descriptor joins it with its tournament described again with the first arm's
    (:data:`~game.studies.runner.MEASURE_TAG`, made by ``game study run``); without that
    tournament it forms a group of its own descriptor."""
    groups: dict[str, list[tuple[StudyRun, str]]] = {}
    main: tuple[str, dict[str, Any]] | None = None
    for r in ctx.usable(m):
        mine = measure_descriptor(run_config(r.reader))
        main = main or mine
        if mine == main:
            groups.setdefault(main[0], []).append((r, "main"))
        elif _has_tournament(r, MEASURE_TAG):
            groups.setdefault(main[0], []).append((r, MEASURE_TAG))
        else:
            groups.setdefault(mine[0], []).append((r, "main"))
    return groups


def _has_tournament(run: StudyRun, tag: str) -> bool:
    try:
        load(run.reader, tag, *_sides_of(run))
    except (AnalysisError, sqlite3.Error):
        return False
    return True


def _sides_of(run: StudyRun) -> tuple[Any, Any]:
    a = run.analysis
    assert a is not None and run.store is not None
    return sides(run.store, sorted({*a.generations.red, *a.generations.blue}))


def _panels(ctx: StudyContext, m: StudyMatchup, measured: dict[str, list[Any]],
            own: set[str]) -> str:
    """One scatter panel per run (a row per arm, a column per replication; with one
    replication, the arms side by side, four to a row), Red's points."""
    arms = list(measured)
    n_rep = max(len(v) for v in measured.values())
    cells = [(arm, j) for arm in arms for j in range(n_rep)]
    n_col = n_rep if n_rep > 1 else min(4, len(arms))
    n_row = len(arms) if n_rep > 1 else -(-len(arms) // n_col)
    fig = figure(2.4 * n_col + 0.6, 2.4 * n_row)
    axes = np.atleast_2d(fig.subplots(n_row, n_col, squeeze=False)).ravel()
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_axis_off()
    for ax, (arm, j) in zip(axes, cells, strict=False):
        if j >= len(measured[arm]):
            continue
        ax.set_axis_on()
        run, _, points = measured[arm][j]
        xy = points.of(RED).reshape(-1, 2)
        xy = xy[np.isfinite(xy).all(axis=1)]
        ax.scatter(xy[:, 0], xy[:, 1], s=2, color=SIDE_COLOURS[RED], alpha=0.5,
                   edgecolors="none")
        ax.set(xlim=(-0.02, 1.02), ylim=(-0.02, 1.02))
        label = ctx.study.arm(arm).title + (" (own plane)" if arm in own else "")
        ax.set_title(f"{label}, seed {run.spec.seed}", fontsize=7)
    return ctx.figure(fig, ctx.slug(m, "pca-panels"),
                      ctx.title(m, "tournament behaviours per arm and replication")) + note(
        "Each panel: one run's intergenerational-tournament duels on the shared plane "
        "(the paper's \"PCA projections of the intergenerational tournaments' behaviors for "
        "each replication of each variant\").")


# -- joint Elo of the best solutions -----------------------------------------------------------

def joint_elo(ctx: StudyContext) -> Section | None:
    """The ``top`` (10) best tasks of each side of every run (by their run's own Elo) in one
    round-robin per match-up; each arm's Elo values (its runs' picks, both sides); two-sided
    Mann-Whitney U tests between every pair of arms, Bonferroni-corrected."""
    anchor, title = "joint-elo", "Elo of the best solutions in one tournament"
    top = int(ctx.options.get("top", 10))
    parts, csv_rows, test_rows, values = [], [], [], {}
    for m in ctx.problems:
        arms = ctx.by_arm(m)
        if not arms:
            continue
        rr = joint_round_robin(ctx, m, top)
        groups = {arm: [v for r in rs for v in rr.elo_of(r.name)] for arm, rs in arms.items()}
        tests = mann_whitney(groups)
        fig = figure(max(4.0, 1.1 * len(arms) + 1.5), 3.6)
        ax = fig.subplots()
        for k, (arm, rs) in enumerate(arms.items()):
            ax.boxplot([groups[arm]], positions=[k], widths=0.5, showfliers=False)
            for j, r in enumerate(rs):
                v = rr.elo_of(r.name)
                jitter = (j - (len(rs) - 1) / 2) * 0.12
                ax.scatter(np.full(len(v), k + jitter), v, s=9, color=_colour(j), alpha=0.7,
                           edgecolors="none", label=f"replication {j + 1}" if k == 0 else None)
        first = next(iter(arms))
        for t in tests:
            if t.a == first:
                k = list(arms).index(t.b)
                ax.annotate(t.stars, (k, max(groups[t.b]) if groups[t.b] else 0),
                            ha="center", va="bottom", fontsize=9)
        ax.set_xticks(range(len(arms)), [ctx.study.arm(a).title for a in arms], rotation=30,
                      ha="right", fontsize=8)
        ax.set(ylabel="Elo", title=ctx.title(m, f"top-{top} of each side of each run"))
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
        parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
        parts.append(ctx.figure(fig, ctx.slug(m, "joint-elo"), ctx.title(m, "joint Elo")))
        for arm, rs in arms.items():
            for r in rs:
                for side in SIDES:
                    for (run, sid), v in zip(rr.red if side == RED else rr.blue,
                                             rr.elo_red if side == RED else rr.elo_blue,
                                             strict=True):
                        if run == r.name:
                            csv_rows.append((m.name, arm, r.spec.seed, side, sid, float(v)))
        for t in tests:
            test_rows.append((m.title or "-", ctx.study.arm(t.a).title,
                              ctx.study.arm(t.b).title, t.median_a, t.median_b, t.u, t.p,
                              t.p_corrected, t.stars))
        values[m.name or "all"] = {
            "top": top, "duels": int(rr.duels.valid.size),
            "invalid": int((~rr.duels.valid).sum()),
            "elo": {arm: {"median": float(np.median(v)), "min": float(np.min(v)),
                          "max": float(np.max(v)), "n": len(v)} for arm, v in groups.items()},
            "mann_whitney": [t.to_json() for t in tests]}
    if not parts:
        return Section(anchor, title, note("No finished, analysed run yet."))
    ctx.csv(anchor, ["matchup", "arm", "seed", "side", "solution", "elo"], csv_rows)
    table = ctx.table("joint-elo-tests", ["match-up", "arm A", "arm B", "median A", "median B",
                                          "U", "p", "p (Bonferroni)", ""], test_rows)
    ctx.finding("elo.top", section=anchor, values=values,
                **_cites(
                    ctx, paper="\"Tournament ELO score between each replication's 10 best "
                    "solutions\" (Parabellum); \"Wrestling best morphologies' quality\"",
                    claim="GAME-SO is significantly better than all variants but Quality-only "
                    "(p < 0.001, Mann-Whitney U, Bonferroni) (Parabellum); GAME and GAME-CVT "
                    "find better morphologies than MTMB-ME and Random (p < 0.001) "
                    "(Wrestling)"))
    return Section(anchor, title, "".join(parts) + table + note(
        f"The {top} best tasks of each side of each run, by their Elo in their own run's "
        "intergenerational tournament, meet in one round-robin (every Red pick against every "
        "Blue pick, with the first run's settings and duel seed); each dot is one pick's Elo. "
        "Two-sided Mann&ndash;Whitney U tests between every pair of arms on their picks' Elo, "
        "p multiplied by the number of pairs (Bonferroni); stars on the corrected p: "
        "* p &lt; 0.05, ** p &lt; 0.01, *** p &lt; 0.001, ns not significant (above each "
        "box: against the first arm)."))


def joint_round_robin(ctx: StudyContext, m: StudyMatchup, top: int) -> RoundRobin:
    """The round-robin of :func:`joint_elo` on one match-up: the ``top`` best tasks of each
    side of every usable run (by their run's own Elo), every Red pick against every Blue pick
    (cached: a domain's section reading it, e.g. Wrestling's lineage, plays nothing)."""
    runs = ctx.usable(m)  # arm by arm, seed by seed (the study's run order)
    red = [(r.name, i) for r in runs for i in top_tasks(r, RED, top)]
    blue = [(r.name, i) for r in runs for i in top_tasks(r, BLUE, top)]
    ctx.say(f"study report: joint tournament{' of ' + m.title if m.name else ''}: "
            f"{len(red)} x {len(blue)} duels")
    return round_robin(ctx, runs, red, blue, key=ctx.slug(m, "joint-elo"))


# -- seed robustness ---------------------------------------------------------------------------

def seed_robustness(ctx: StudyContext) -> Section | None:
    """The robustness arm's first replication's tournament replayed with another duel seed:
    mean and mean absolute fitness change per side, Spearman rho of the Elo ratings, per
    match-up (the paper's Parabellum paragraph and Hearthbreaker Table 3)."""
    anchor, title = "seed-robustness", "Robustness to the duel seed"
    arm = ctx.study.robustness_arm
    if not arm:
        return None
    rows, values = [], {}
    for m in ctx.problems:
        runs = [r for r in ctx.usable(m, arm) if r.spec.replication == 0]
        if not runs or runs[0].analysis is None or runs[0].analysis.seed_robustness is None:
            continue
        s = runs[0].analysis.seed_robustness
        rho = side_spearman(runs[0], s.seed)
        rows.append((m.title or "-", runs[0].name, s.seed, s.duels_valid_in_both,
                     s.mean_fitness_change.red, s.mean_fitness_change.blue,
                     s.mean_absolute_fitness_change.red, s.mean_absolute_fitness_change.blue,
                     rho["red"][0], rho["red"][1], rho["blue"][0], rho["blue"][1],
                     s.elo_spearman))
        values[m.name or "all"] = {**s.to_json(), **{
            f"elo_spearman_{side}": rho[side][0] for side in SIDES}, **{
            f"elo_spearman_p_{side}": rho[side][1] for side in SIDES}}
    if not rows:
        return Section(anchor, title, note(
            f"No analysed replay yet: the first replication of {esc(arm)} is analysed with "
            "the scale's robustness seed by `game study run`."))
    table = ctx.table(anchor, ["match-up", "run", "replay seed", "duels valid in both",
                               "mean change (Red)", "mean change (Blue)",
                               "mean |change| (Red)", "mean |change| (Blue)",
                               "Spearman rho, Red's Elo", "p", "Spearman rho, Blue's Elo", "p",
                               "Spearman rho, all"], rows)
    ctx.finding("seed_robustness", section=anchor, values=values,
                **_cites(
                    ctx, paper="Robustness to fixed random seed (Parabellum: mean fitness "
                    "change 0.04, mean absolute 0.18, Spearman 0.963 Red / 0.961 Blue; "
                    "Hearthbreaker Table 3: Spearman > 0.987)",
                    claim="GAME is robust to the fixed random seed"))
    return Section(anchor, title, table + note(
        f"The intergenerational tournament of {esc(ctx.study.arm(arm).title)}'s first "
        "replication, replayed with another duel seed: the change of every duel's fitness "
        "(replay minus run) and the Spearman rank correlation of each side's tasks' Elo "
        "ratings in the two tournaments (and of all tasks together), with its p-value."))


def side_spearman(run: StudyRun, seed: int) -> dict[str, tuple[float | None, float | None]]:
    """Each side's Spearman rho (and p) between its tasks' Elo in the run's tournament and in
    its replay with duel seed ``seed``, both read from the store (nothing is played)."""
    from scipy.stats import spearmanr  # heavy: imported on first use

    domain = registry().get("domains", run_config(run.reader).plugin)
    red, blue = _sides_of(run)
    ratings = [rate(t, scores(t, domain)) for t in (load(run.reader, "main", red, blue),
                                                    load(run.reader, f"seed-{seed}", red, blue))]
    out: dict[str, tuple[float | None, float | None]] = {}
    for side in SIDES:
        a, b = (getattr(r, side) for r in ratings)
        with warnings.catch_warnings():  # a constant ranking (tiny runs): NaN, shown as such
            warnings.simplefilter("ignore")
            res = spearmanr(a, b) if len(a) >= 2 else None
        ok = res is not None and np.isfinite(res.statistic)
        out[side] = ((float(res.statistic), float(res.pvalue)) if ok and res is not None
                     else (None, None))
    return out


# -- Red generations against Blue generations --------------------------------------------------

def generation_heatmap(ctx: StudyContext) -> Section | None:
    """Per match-up, the mean Red score of every Red generation against every Blue
    generation of the intergenerational tournament, one panel per arm (its first
    replication), numbers in the cells: a side that keeps improving changes the colour along
    its axis."""
    anchor, title = "generations", "Red against Blue generations"
    parts: list[str] = []
    rows: list[tuple[Any, ...]] = []
    values: dict[str, Any] = {}
    for m in ctx.problems:
        arms = {arm: runs[0] for arm, runs in ctx.by_arm(m).items()}
        maps = {arm: generation_scores(r.store, r.analysis)  # type: ignore[arg-type]
                for arm, r in arms.items()}
        maps = {a: g for a, g in maps.items() if len(g.red) > 1 or len(g.blue) > 1}
        if not maps:
            continue
        n_col = min(4, len(maps))  # four panels to a row
        n_row = -(-len(maps) // n_col)
        fig = figure(3.4 * n_col + 0.8, 3.2 * n_row)
        axes = np.atleast_2d(fig.subplots(n_row, n_col, squeeze=False)).ravel()
        for ax in axes[len(maps):]:
            ax.set_axis_off()
        for ax, (arm, g) in zip(axes, maps.items(), strict=False):
            im = ax.imshow(g.mean, vmin=0, vmax=1, cmap="RdBu_r", origin="lower",
                           aspect="auto")
            ax.set_xticks(range(len(g.blue)), [str(b) for b in g.blue], fontsize=7)
            ax.set_yticks(range(len(g.red)), [str(r) for r in g.red], fontsize=7)
            if len(g.red) * len(g.blue) <= 400:
                for i in range(len(g.red)):
                    for j in range(len(g.blue)):
                        if np.isfinite(g.mean[i, j]):
                            ax.text(j, i, f"{g.mean[i, j]:.2f}", ha="center", va="center",
                                    fontsize=6)
            ax.set(xlabel="Blue generation", ylabel="Red generation",
                   title=f"{ctx.study.arm(arm).title}, seed {arms[arm].spec.seed}")
            for i, r in enumerate(g.red):
                for j, b in enumerate(g.blue):
                    rows.append((m.name, arm, arms[arm].spec.seed, r, b, g.mean[i, j],
                                 int(g.valid[i, j]), int(g.duels[i, j])))
            values.setdefault(m.name or "all", {})[arm] = {
                "red": list(g.red), "blue": list(g.blue), "mean_red_score": g.mean}
        fig.colorbar(im, ax=list(axes[:len(maps)]), label="mean Red score")
        parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
        parts.append(ctx.figure(fig, ctx.slug(m, "generations"),
                                ctx.title(m, "Red generations against Blue generations")))
    if not parts:
        return None
    csv = ctx.csv(anchor, ["matchup", "arm", "seed", "red_generation", "blue_generation",
                           "mean_red_score", "valid_duels", "duels"], rows)
    ctx.finding("generations", section=anchor, values=values,
                paper="intergenerational tournament: \"whether there are intergenerational "
                      "improvements\" (each generation's tasks against every generation of "
                      "the other side)")
    return Section(anchor, title, "".join(parts) + note(
        "Each cell: the mean Red score (the domain's mapping of a duel's fitness to [0, 1]) of "
        "a Red generation's tasks against a Blue generation's, over their valid duels, in an "
        "arm's first replication. Later Red generations scoring higher against every Blue one "
        f"(and Blue likewise) is the arms race. Numbers: <a href=\"{esc(csv)}\">"
        f"{esc(csv)}</a>."))


def _cites(ctx: StudyContext, paper: str, claim: str) -> dict[str, str]:
    """A core section's ``paper`` and ``claim`` of a finding; for a study beyond the paper
    (``Study.beyond_paper``, e.g. behaviour trees against neural controllers) the paper's
    claim is not the study's: the reference says so and the claim is left out."""
    if ctx.study.beyond_paper:
        return {"paper": f"not in the paper (the paper's measure of its own variants: {paper})",
                "claim": ""}
    return {"paper": paper, "claim": claim}
