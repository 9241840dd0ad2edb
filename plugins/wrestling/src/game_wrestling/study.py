"""The study ``wrestling-variants``: the paper's Wrestling case study ("Variants and
Ablations" and its results), with the domain's own report sections.

Arms: GAME, GAME-CVT ("a fixed CVT archive of size N_cell = 20 for each task created at
initialization"), MTMB-ME ("the same total number of evaluations but during only one
generation against a fixed set of randomly sampled opponents for each side") and Random
("continues to use [the] robot sampling function after the initialization phase").

Sections, after the core's (overview, coverage through generations on one PCA, the joint
tournament of the top-10 elites with Mann-Whitney U tests):

- :func:`velocity_pca`: "the PCA projection [...] with the average velocity of the two soft
  robots instead of the fitness", one PCA for every run, one panel per arm;
- :func:`lineage`: "the full lineage of the best Red and Blue solutions of the inter-variant
  tournament", as strips of morphologies;
- :func:`speciation`: k-modes (k = 5) over every elite's morphology of every generation of
  one GAME replication, per side: species per generation, the generation each first
  appears, and their mean Elo in the intergenerational tournament;
- :func:`frames_robustness`: the overlap of the task selection made from behaviours of 1 to 5
  frames with the run's own, against random behaviours.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np
from game import BLUE, RED, SIDES
from game.studies import (
    Arm,
    Scale,
    Section,
    Study,
    StudyContext,
    StudyRun,
    esc,
    figure,
    frame_robustness,
    joint_plane,
    kmodes,
    mean_per_generation,
    note,
    one_hot,
    quartiles,
    sections,
    species_per_generation,
)
from game.studies.stats import mann_whitney

from .morphology import N_TYPES

#: the paper's voxel colours (0 empty: transparent)
VOXEL_COLOURS = ("none", "black", "gray", "orange", "royalblue", "gold", "skyblue")
SIDE_COLOURS = {RED: "#c62828", BLUE: "#1f4fb4"}
#: the study's GAME arm (speciation, frame robustness and lineage fall back on the first arm)
GAME_ARM = "game"
#: morphologies per row of a lineage strip
STRIP = 14
#: the core's ``random`` preset: above any archive's capacity, so every candidate is random
RANDOM_N_INIT = 2**31 - 1


def wrestling_variants() -> Study:
    """The study (module docstring)."""

    options = {"top": 10, "frames": (1, 2, 3, 4, 5), "frame_replications": 20,
               "species": 5, "species_n_init": 5, "species_seed": 0}
    return Study(
        name="wrestling-variants",
        plugin="wrestling",
        arms=(
            Arm("game", "GAME", help="GAME: the full variant (growing archive)"),
            Arm("game-cvt", "GAME-CVT", presets=("game-cvt",),
                help="GAME-CVT: a fixed CVT archive of N_cell cells per task"),
            Arm("mtmb-me", "MTMB-ME", presets=("mtmb-me",),
                help="MTMB-ME: one generation per side against random opponents, the same "
                     "total evaluations"),
            # n_init again as an arm setting: a scale's settings (its n_init) come after the
            # arm's presets, and would make Random vary elites as GAME does
            Arm("random", "Random", presets=("random",), settings={"n_init": RANDOM_N_INIT},
                help="Random: the robot sampler after the initialisation phase"),
        ),
        scales={
            "smoke": Scale(
                seeds=1,
                settings={"n_gen": 3, "n_task": 4, "n_cell": 3, "budget": 24, "n_init": 4,
                          "domain.steps": 60, "domain.frame_size": 32,
                          "components.descriptor": "pixels", "descriptor.frames": 5,
                          "descriptor.resolution": 8, "batch_size": 8, "checkpoint_every": 8},
                options={**options, "top": 3, "frame_replications": 4, "species": 3},
                help="seconds per run: 60-step duels, the pixels descriptor (8x8 pooled "
                     "frames) standing in for the VEM (tests)"),
            "small": Scale(
                seeds=1,
                settings={"n_gen": 6, "n_task": 8, "n_cell": 10, "budget": 200,
                          "n_init": 40, "components.descriptor": "efficientnet-lite0"},
                options=options,
                help="the paper's shape on 2 cores: 6 generations of 200 evaluations, 8 "
                     "tasks, 10 cells, EfficientNet-Lite0 as the VEM"),
            "paper": Scale(
                seeds=3, presets=("paper",), options=options,
                help="the paper's settings: 10 generations, 20,000 evaluations, 50 tasks, 20 "
                     "cells, CLIP on 5 frames, 3 replications (a cluster)"),
        },
        sections=(
            sections.overview,
            sections.joint_coverage,
            sections.joint_elo,
            velocity_pca,
            lineage,
            speciation,
            frames_robustness,
            sections.measures("elo", "coverage", "coverage_cumulative", "size"),
            sections.generation_heatmap,
        ),
        robustness_arm="",
        help="Wrestling: GAME, GAME-CVT, MTMB-ME and Random (the paper's Wrestling case study)",
        paper="Section \"Case study: Wrestling\": Variants and Ablations; Figs. \"visual "
              "diversity through generations\", \"best morphologies' quality\", \"2D PCA of "
              "the visual embedding with velocity\", \"Ancestry of the best morphologies\", "
              "\"Morphological species through generations\", \"Robustness to the number of "
              "frames used by the VEM\"",
        notes=(
            "Scale small uses EfficientNet-Lite0 (ImageNet, 1280-D per frame, weights from "
            "PyPI) as the VEM where the paper uses CLIP ViT-B/32; scale smoke uses the pixels "
            "descriptor (frames pooled to 8x8) so that a run takes seconds. Scale paper uses "
            "CLIP, as the paper does.",
            "Velocity is each robot's mean absolute change of its centre of mass's x per "
            "timestep, in voxels per second (the reference's \"mean of |dCOM x| x 25\" in its "
            "simulator's units); a duel's is the mean of the two robots'.",
            "Morphological species are projected on the 2-D PCA of the one-hot voxel codes, "
            "where the paper uses UMAP (not a dependency here).",
            "The paper reports no seed robustness for Wrestling: the study has no robustness "
            "arm.",
        ),
    )


# -- shared helpers ----------------------------------------------------------------------------

def first_game_run(ctx: StudyContext, matchup: Any) -> StudyRun | None:
    """The first usable replication of the GAME arm (else of the study's first arm with
    usable runs)."""
    for arm in (GAME_ARM, *(a.name for a in ctx.study.arms)):
        runs = sorted(ctx.usable(matchup, arm), key=lambda r: r.spec.replication)
        if runs:
            return runs[0]
    return None


def codes(genome: Any) -> np.ndarray:
    """A morphology's voxel types as a flat ``(grid*grid,)`` int64 array (row-major)."""
    return np.asarray(genome, dtype=np.int64).ravel()


def code_text(genome: Any) -> str:
    """A morphology as text: its rows of voxel types, ``/``-separated (``00120/...``)."""
    g = np.asarray(genome, dtype=np.int64)
    return "/".join("".join(str(v) for v in row) for row in g)


def draw_morphology(ax: Any, genome: Any, title: str = "") -> None:
    """Draw a grid of voxel types on ``ax`` in the paper's colours (empty: transparent)."""
    from matplotlib.colors import to_rgba

    g = np.asarray(genome, dtype=np.int64)
    image = np.zeros((*g.shape, 4))
    for t in range(1, N_TYPES):
        image[g == t] = to_rgba(VOXEL_COLOURS[t])
    ax.imshow(image, interpolation="nearest")
    n = g.shape[0]
    for k in range(n + 1):  # a light grid shows the empty voxels' places
        ax.axhline(k - 0.5, color="#dddddd", linewidth=0.4)
        ax.axvline(k - 0.5, color="#dddddd", linewidth=0.4)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlim(-0.5, n - 0.5)
    ax.set_ylim(n - 0.5, -0.5)
    for spine in ax.spines.values():
        spine.set_visible(False)
    if title:
        ax.set_title(title, fontsize=6, pad=2)


def _evolved(store: Any, side: str) -> list[int]:
    """The generations of ``side`` that hold elites, in order."""
    return [r.generation for r in store.generation_rows()
            if r.side == side and r.generation > 0 and r.phase != "search"
            and store.elites(r.generation)]


# -- 1. the PCA coloured by velocity -----------------------------------------------------------

def duel_velocity(plane_run: Any) -> tuple[np.ndarray, str]:
    """``(R, B)`` each duel's mean speed of the two robots (feature ``speed``) and the
    feature used; runs made before the feature fall back on ``|velocity|``."""
    v = plane_run.feature("speed")
    if np.isfinite(v).any() or not plane_run.valid.any():
        return v, "speed"
    return plane_run.feature("velocity", lambda x: np.abs(x).mean()), "velocity"


def velocity_pca(ctx: StudyContext) -> Section | None:
    """One PCA over every run's tournament behaviours, one panel per arm, each duel coloured
    by the mean velocity of its two robots; per arm, the duels' velocities."""
    from scipy.stats import spearmanr

    anchor, title = "velocity-pca", "PCA of the behaviours coloured by velocity"
    parts, rows, values = [], [], {}
    for m in ctx.problems:
        arms = ctx.by_arm(m)
        runs = ctx.usable(m)
        if not runs:
            continue
        ctx.say(f"study report: one plane over {len(runs)} runs, coloured by velocity")
        plane = joint_plane(runs)
        per_run: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        used = set()
        for rp in plane.runs:
            v, name = duel_velocity(rp)
            used.add(name)
            ok = np.isfinite(v) & np.isfinite(rp.points).all(axis=2)
            per_run[rp.run.name] = (rp.points[ok], v[ok])
            for (i, j), (x, y), vel in zip(np.argwhere(ok), rp.points[ok], v[ok], strict=True):
                rows.append((m.name, rp.run.arm.name, rp.run.spec.seed, int(rp.red_ids[i]),
                             int(rp.blue_ids[j]), float(x), float(y), float(vel)))
        every = np.concatenate([v for _, v in per_run.values()]) if per_run else np.zeros(0)
        if not len(every):
            continue
        lo, hi = float(np.min(every)), float(np.max(every))
        fig = figure(2.6 * len(arms) + 0.9, 2.9)
        axes = fig.subplots(1, len(arms), squeeze=False)[0]
        mappable = None
        for ax, (arm, rs) in zip(axes, arms.items(), strict=True):
            xy = np.concatenate([per_run[r.name][0] for r in rs])
            v = np.concatenate([per_run[r.name][1] for r in rs])
            order = np.argsort(v, kind="stable")  # the fastest drawn last, on top
            mappable = ax.scatter(xy[order, 0], xy[order, 1], c=v[order], s=3, cmap="viridis",
                                  vmin=lo, vmax=hi, edgecolors="none")
            ax.set(xlim=(-0.02, 1.02), ylim=(-0.02, 1.02), xticks=[], yticks=[],
                   title=f"{ctx.study.arm(arm).title} ({len(rs)} run{'s' * (len(rs) != 1)})")
            ax.set_xlabel("PC 1" if plane.explained else "descriptor 1", fontsize=7)
        axes[0].set_ylabel("PC 2" if plane.explained else "descriptor 2", fontsize=7)
        if mappable is not None:
            fig.colorbar(mappable, ax=list(axes), label="mean velocity (voxels/s)", shrink=0.9)
        parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
        parts.append(ctx.figure(fig, ctx.slug(m, anchor),
                                ctx.title(m, "tournament duels on one PCA, by velocity")))
        # the velocities per arm (each dot: one run's median)
        fig = figure(max(3.6, 1.0 * len(arms) + 1.6), 3.2)
        ax = fig.subplots()
        groups = {arm: np.concatenate([per_run[r.name][1] for r in rs])
                  for arm, rs in arms.items()}
        ax.boxplot([groups[a] for a in arms], positions=range(len(arms)), widths=0.5,
                   showfliers=False)
        for k, rs in enumerate(arms.values()):
            med = [float(np.median(per_run[r.name][1])) for r in rs if len(per_run[r.name][1])]
            ax.scatter(np.full(len(med), k), med, s=14, color="C1", zorder=3,
                       label="run median" if k == 0 else None)
        ax.set_xticks(range(len(arms)), [ctx.study.arm(a).title for a in arms], rotation=30,
                      ha="right", fontsize=8)
        ax.set(ylabel="mean velocity of the duel's robots (voxels/s)")
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
        parts.append(ctx.figure(fig, ctx.slug(m, anchor + "-by-arm"),
                                ctx.title(m, "velocity of the tournament duels per arm")))
        xs = np.concatenate([p[:, 0] for p, _ in per_run.values()])
        rho = float(spearmanr(xs, every).statistic) if len(every) > 2 else float("nan")
        by_arm = {}
        for arm, rs in arms.items():
            medians = [float(np.median(per_run[r.name][1])) for r in rs
                       if len(per_run[r.name][1])]
            by_arm[arm] = {"duels": int(len(groups[arm])),
                           "median": float(np.median(groups[arm])) if len(groups[arm]) else None,
                           "run_medians": medians,
                           "run_median_min": min(medians) if medians else None,
                           "run_median_max": max(medians) if medians else None}
        values[m.name or "all"] = {
            "by_arm": by_arm, "pc1_velocity_spearman": rho,
            "explained_variance": list(plane.explained) if plane.explained else None,
            "feature": sorted(used)}
        if plane.explained:
            parts.append(note(f"One PCA over the {len(runs)} runs' tournament behaviours: its "
                              f"components explain {100 * plane.explained[0]:.1f}% and "
                              f"{100 * plane.explained[1]:.1f}% of the variance (the paper's: "
                              "11.8% and 7.7%). Spearman &rho; of PC 1 and the duel's velocity: "
                              f"{rho:.2f} (the sign of a component is arbitrary)."))
    if not parts:
        return Section(anchor, title, note("No finished, analysed run yet."))
    csv = ctx.csv(anchor, ["matchup", "arm", "seed", "red", "blue", "x", "y", "velocity"], rows)
    ctx.finding("velocity.by_arm", section=anchor, values=values,
                paper="Fig. \"Wrestling 2D PCA of the visual embedding with velocity\": \"GAME "
                      "and GAME-CVT discover morphologies with higher velocities, which are "
                      "present more on the left side, suggesting that the VEM embedding PCA "
                      "captures velocity\"",
                claim="GAME and GAME-CVT find morphologies with higher velocities than MTMB-ME "
                      "and Random; the first component captures velocity")
    return Section(anchor, title, "".join(parts) + note(
        "Every valid duel of every run's intergenerational tournament on one PCA of all runs' "
        "behaviours (as the paper's \"a single PCA is used for all replications of all "
        "variants\"), coloured by the mean velocity of its two robots: each robot's mean "
        "absolute horizontal displacement of its centre of mass per timestep, in voxels per "
        "second (Wrestling's fitness is relative, so the paper colours by velocity instead). "
        f"Below: each arm's duel velocities. Numbers: <a href=\"{esc(csv)}\">{esc(csv)}</a>."))


# -- 2. lineage of the best elites -------------------------------------------------------------

def ancestry(store: Any, solution_id: int) -> list[Any]:
    """The solution's line back to its random origin, origin first (each solution's first
    parent: wrestling's variation has one)."""
    chain = []
    seen: set[int] = set()
    sid: int | None = int(solution_id)
    while sid is not None and sid not in seen:
        row = store.solution(sid)
        if row is None:
            break
        chain.append(row)
        seen.add(sid)
        sid = row.parents[0] if row.parents else None
    return chain[::-1]


def changed_voxels(a: Any, b: Any) -> int:
    """The voxels whose type differs between two morphologies."""
    return int(np.count_nonzero(codes(a) != codes(b)))


def lineage(ctx: StudyContext) -> Section | None:
    """The ancestry of the best Red and the best Blue of the joint tournament of the top
    elites (the core's ``joint_elo`` round-robin, read from its cache), as strips of
    morphologies from the random origin to the best; also the GAME arm's best when the
    overall best comes from another arm."""
    anchor, title = "lineage", "Lineage of the best morphologies"
    top = int(ctx.options.get("top", 10))
    parts, rows, values = [], [], {}
    for m in ctx.problems:
        runs = ctx.usable(m)
        if not runs:
            continue
        rr = sections.joint_round_robin(ctx, m, top)  # the joint Elo section's, cached
        by_name = {r.name: r for r in runs}
        found = {}
        for side in SIDES:
            picks, elo = (rr.red, rr.elo_red) if side == RED else (rr.blue, rr.elo_blue)
            order = np.argsort(-np.asarray(elo), kind="stable")
            chosen = [int(order[0])]
            game_first = next((int(i) for i in order
                               if by_name[picks[int(i)][0]].arm.name == GAME_ARM), None)
            if game_first is not None and game_first not in chosen:
                chosen.append(game_first)
            for rank, k in enumerate(chosen):
                run_name, sid = picks[k]
                run = by_name[run_name]
                assert run.store is not None
                chain = ancestry(run.store, sid)
                steps = [0] + [changed_voxels(a.genome, b.genome)
                               for a, b in zip(chain, chain[1:], strict=False)]
                label = "best" if rank == 0 else f"best of {ctx.study.arm(GAME_ARM).title}"
                n = len(chain)
                n_rows = (n + STRIP - 1) // STRIP
                fig = figure(max(4.4, 0.62 * min(n, STRIP) + 0.3), 0.85 * n_rows + 0.45)
                axes = np.atleast_1d(fig.subplots(n_rows, min(n, STRIP), squeeze=False).ravel())
                for ax in axes:
                    ax.set_axis_off()
                for q, (row, changed) in enumerate(zip(chain, steps, strict=True)):
                    ax = axes[q]
                    ax.set_axis_on()
                    draw_morphology(ax, row.genome, f"g{row.generation}"
                                    + (f" Δ{changed}" if q else " origin"))
                fig.suptitle(f"{side.capitalize()} ({label}): {run.arm.title} seed "
                             f"{run.spec.seed}, #{sid}, Elo {float(elo[k]):.0f}",
                             fontsize=7, color=SIDE_COLOURS[side])
                stem = ctx.slug(m, f"{anchor}-{side}" + ("" if rank == 0 else "-game"))
                parts.append(ctx.figure(fig, stem, f"ancestry of the {label} {side}"))
                for q, (row, changed) in enumerate(zip(chain, steps, strict=True)):
                    rows.append((m.name, side, label, run.name, q, row.id, row.generation,
                                 changed, code_text(row.genome)))
                first, last = codes(chain[0].genome), codes(chain[-1].genome)
                found[f"{side}" + ("" if rank == 0 else f".{GAME_ARM}")] = {
                    "arm": run.arm.name, "run": run.name, "solution": int(sid),
                    "elo": float(elo[k]), "ancestors": n - 1,
                    "generations": [int(chain[0].generation), int(chain[-1].generation)],
                    "max_changed_per_step": max(steps[1:], default=0),
                    "mean_changed_per_step": float(np.mean(steps[1:])) if n > 1 else 0.0,
                    "changed_origin_to_best": int(np.count_nonzero(first != last)),
                    "shared_voxels_origin_best": int(np.count_nonzero((first == last)
                                                                      & (first > 0)))}
        values[m.name or "all"] = found
    if not parts:
        return Section(anchor, title, note("No finished, analysed run yet."))
    csv = ctx.csv(anchor, ["matchup", "side", "which", "run", "step", "solution", "generation",
                           "changed_voxels", "morphology"], rows)
    ctx.finding("lineage.best", section=anchor, values=values,
                paper="Fig. \"Ancestry of the best morphologies in the Wrestling tournament\": "
                      "\"Because we mutate at most k=3, the solutions change smoothly [...] "
                      "Still, the initial and final morphologies share very few voxels\"",
                claim="each step changes at most k = 3 voxels; the origin and the best share "
                      "few voxels")
    return Section(anchor, title, "".join(parts) + note(
        "The best Red and the best Blue of the joint tournament of every run's top "
        f"{top} (the section above), each with its line of ancestors back to its random "
        "origin (first parent; wrestling's variation has one), left to right: the generation "
        "that made each (g) and the voxels changed from its parent (&Delta;). Voxels: black "
        "rigid, gray soft, orange/gold horizontal actuators (in/anti-phase), royal/sky blue "
        f"vertical ones. Numbers: <a href=\"{esc(csv)}\">{esc(csv)}</a>."))


# -- 3. morphological speciation ---------------------------------------------------------------

def pca_2d(x: np.ndarray) -> tuple[np.ndarray, tuple[float, float]]:
    """``(n, 2)`` the first two principal components of ``x`` ``(n, d)`` and their explained
    variance ratios (numpy SVD of the centred data)."""
    c = x - x.mean(axis=0)
    if len(c) < 2 or not np.any(c):
        return np.zeros((len(x), 2)), (0.0, 0.0)
    u, s, _ = np.linalg.svd(c, full_matrices=False)
    pts = u[:, :2] * s[:2]
    if pts.shape[1] < 2:
        pts = np.pad(pts, ((0, 0), (0, 2 - pts.shape[1])))
    var = s ** 2
    ratio = var[:2] / var.sum()
    return pts, (float(ratio[0]), float(ratio[1]) if len(ratio) > 1 else 0.0)


@attrs.frozen(eq=False)
class SideSpecies:
    """One side's species in one run.

    Attributes:
        side: the side.
        generations: its evolved generations.
        elites: ``(generation, solution id)`` of every elite of those generations.
        genomes: the elites' genomes (JSON data) by solution id.
        kmodes: the clustering (labels one per elite, in ``elites`` order).
        species: elites per species per generation, and first appearances.
        tasks: ``(generation, solution id)`` of the generations' tasks.
        task_species: each task's species.
        task_elo: each task's Elo in the run's intergenerational tournament (NaN outside it).
        mean_elo: per generation, ``(k,)`` each species' tasks' mean Elo.
        task_counts: tasks per species per generation.
        points: ``(n, 2)`` the elites on the 2-D PCA of their one-hot codes.
        explained: that PCA's explained variance ratios.
    """

    side: str
    generations: list[int]
    elites: list[tuple[int, int]]
    genomes: dict[int, Any]
    kmodes: Any
    species: Any
    tasks: list[tuple[int, int]]
    task_species: list[int]
    task_elo: list[float]
    mean_elo: dict[int, np.ndarray]
    task_counts: Any
    points: np.ndarray
    explained: tuple[float, float]

    def best_task(self, c: int) -> tuple[float, int, int] | None:
        """``(elo, generation, solution id)`` of species ``c``'s best task, or None."""
        mine = [(e, g, sid) for (g, sid), e, lab in zip(self.tasks, self.task_elo,
                                                        self.task_species, strict=True)
                if lab == c and np.isfinite(e)]
        return max(mine, key=lambda p: (p[0], -p[2])) if mine else None

    def rows(self, matchup: str) -> list[tuple[Any, ...]]:
        """Per generation and species: elites, tasks, mean and best Elo of its tasks."""
        out = []
        t_gens = list(self.task_counts.generations) if self.task_counts is not None else []
        for gi, g in enumerate(self.species.generations):
            for c in range(self.kmodes.k):
                elo = [e for (tg, _), e, lab in zip(self.tasks, self.task_elo,
                                                    self.task_species, strict=True)
                       if tg == g and lab == c and np.isfinite(e)]
                tasks = int(self.task_counts.counts[t_gens.index(g), c]) if g in t_gens else 0
                mean = self.mean_elo.get(g)
                out.append((matchup, self.side, g, c + 1, int(self.species.counts[gi, c]), tasks,
                            None if mean is None else float(mean[c]),
                            max(elo) if elo else None))
        return out

    def summary(self, run: str) -> dict[str, Any]:
        """The findings' numbers: sizes, first appearances, Elo trends."""
        sp, km = self.species, self.kmodes
        trend = {}
        for c in range(km.k):
            series = [(g, float(self.mean_elo[g][c])) for g in sorted(self.mean_elo)
                      if np.isfinite(self.mean_elo[g][c])]
            if series:
                trend[str(c + 1)] = {"first": list(series[0]), "last": list(series[-1]),
                                     "improved": series[-1][1] > series[0][1]
                                     if len(series) > 1 else None}
        improved = [t["improved"] for t in trend.values() if t["improved"] is not None]
        return {
            "run": run, "elites": len(self.elites), "k": km.k, "cost": km.cost,
            "sizes": [int(s) for s in km.sizes()],
            "first_generation": list(sp.first), "generations": list(sp.generations),
            "share_first_in_first_generation": sp.share_first(),
            "all_in_first_generation": sp.share_first() == 1.0,
            "last_generation_species": int(np.count_nonzero(sp.counts[-1])),
            "elo_trend": trend,
            "share_improving": (sum(improved) / len(improved)) if improved else None}


def side_species(store: Any, ratings: dict[int, float], side: str, k: int, n_init: int,
                 seed: int) -> SideSpecies | None:
    """k-modes species of every elite of every evolved generation of ``side`` (None when it
    has none)."""
    gens = _evolved(store, side)
    elites = [(g, e.solution_id) for g in gens for e in store.elites(g)]
    if not elites:
        return None
    genomes = store.genomes({sid for _, sid in elites})
    x = np.stack([codes(genomes[sid]) for _, sid in elites])
    km = kmodes(x, k, n_init=n_init, seed=seed)
    sp = species_per_generation(km.labels, [g for g, _ in elites], km.k)
    label = {(g, sid): int(c) for (g, sid), c in zip(elites, km.labels, strict=True)}
    tasks = [(g, sid) for g in gens for sid in store.tasks(g) if (g, sid) in label]
    t_lab = [label[t] for t in tasks]
    t_gen = [g for g, _ in tasks]
    t_elo = [float(ratings.get(sid, np.nan)) for _, sid in tasks]
    mean_elo = mean_per_generation(t_lab, t_gen, t_elo, km.k) if tasks else {}
    t_count = species_per_generation(t_lab, t_gen, km.k) if tasks else None
    points, ratio = pca_2d(one_hot(x, N_TYPES))
    return SideSpecies(side, gens, elites, genomes, km, sp, tasks, t_lab, t_elo, mean_elo,
                       t_count, points, ratio)


def speciation(ctx: StudyContext) -> Section | None:
    """k-modes species of one GAME replication's elites (all generations of a side
    together), per side: the projection, elites per species per generation, each species'
    first generation, and its tasks' mean Elo per generation."""
    anchor, title = "speciation", "Morphological speciation"
    k = int(ctx.options.get("species", 5))
    n_init = int(ctx.options.get("species_n_init", 5))
    seed = int(ctx.options.get("species_seed", 0))
    parts, gen_rows, species_rows, point_rows, values = [], [], [], [], {}
    for m in ctx.problems:
        run = first_game_run(ctx, m)
        if run is None:
            continue
        assert run.store is not None and run.analysis is not None
        result = {}
        for side in SIDES:
            s = side_species(run.store, run.analysis.ratings, side, k, n_init, seed)
            if s is not None:
                result[side] = s
        if not result:
            continue
        parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
        parts.append(note(f"Run {esc(run.name)} (the first replication of "
                          f"{esc(run.arm.title)})."))
        parts.append(ctx.figure(_projection_figure(result), ctx.slug(m, anchor + "-projection"),
                                "morphologies by species"))
        parts.append(ctx.figure(_generations_figure(result),
                                ctx.slug(m, anchor + "-generations"),
                                "species per generation and their Elo"))
        parts.append(ctx.figure(_modes_figure(result, k), ctx.slug(m, anchor + "-modes"),
                                "each species' mode and its best task"))
        found = {}
        for side, s in result.items():
            gen_rows += s.rows(m.name)
            sizes = s.kmodes.sizes()
            side_len = int(round(np.sqrt(s.kmodes.modes.shape[1])))
            for c in range(s.kmodes.k):
                species_rows.append((m.name, side, c + 1, int(sizes[c]), s.species.first[c],
                                     code_text(s.kmodes.modes[c].reshape(side_len, -1))))
            for (g, sid), c, (px, py) in zip(s.elites, s.kmodes.labels, s.points, strict=True):
                point_rows.append((m.name, side, g, sid, int(c) + 1, float(px), float(py)))
            found[side] = s.summary(run.name)
        values[m.name or "all"] = found
    if not parts:
        return Section(anchor, title, note("No finished, analysed run yet."))
    species_table = ctx.table(anchor + "-species", ["matchup", "side", "species", "elites",
                                                    "first generation", "mode"], species_rows)
    csv = ctx.csv(anchor, ["matchup", "side", "generation", "species", "elites", "tasks",
                           "mean_elo", "best_elo"], gen_rows)
    ctx.csv(anchor + "-points", ["matchup", "side", "generation", "solution", "species", "x",
                                 "y"], point_rows)
    lines = "".join(
        f"<p>{esc(side.capitalize())}: the species first appear in generations "
        f"{esc(', '.join('-' if f is None else str(f) for f in v['first_generation']))} "
        f"({100 * v['share_first_in_first_generation']:.0f}% in the side's first).</p>"
        for vals in values.values() for side, v in vals.items())
    first_keys = ("run", "elites", "k", "sizes", "first_generation", "generations",
                  "share_first_in_first_generation", "all_in_first_generation",
                  "last_generation_species")
    ctx.finding("speciation.first_appearance", section=anchor,
                values={mm: {s: {key: v[key] for key in first_keys} for s, v in vals.items()}
                        for mm, vals in values.items()},
                paper="Fig. \"Morphological species through generations\": \"all species are "
                      "discovered in the first generation, even though clustering is performed "
                      "a posteriori across all generations\"",
                claim="all species are discovered in the first generation")
    ctx.finding("speciation.elo", section=anchor,
                values={mm: {s: {"elo_trend": v["elo_trend"],
                                 "share_improving": v["share_improving"]}
                             for s, v in vals.items()} for mm, vals in values.items()},
                paper="Fig. \"Morphological species through generations\" (c-d): \"for most "
                      "morphological species, the average ELO score improves over "
                      "generations\"",
                claim="most species' mean Elo improves over generations")
    return Section(anchor, title, "".join(parts) + lines + species_table + note(
        f"k-modes (k = {k}, Hamming distance, random initial modes, best of {n_init}, seed "
        f"{seed}) over the 25 voxel codes of every elite of every generation of one side of "
        "one GAME replication (an elite kept by several generations counts once per "
        "generation); the species are numbered by size. The projection is the 2-D PCA of "
        "the one-hot codes (7 types x 25 voxels), where the paper uses UMAP. Elo: the mean "
        "over the species' tasks of each generation of their Elo in the run's "
        "intergenerational tournament (the paper's text; the reference's code plots each "
        "species' best, also in the CSV). Numbers: "
        f"<a href=\"{esc(csv)}\">{esc(csv)}</a>."))


def _projection_figure(result: dict[str, SideSpecies]) -> Any:
    """(a-b) each side's elites on the PCA of their one-hot codes, by species."""
    fig = figure(9.0, 3.6)
    axes = fig.subplots(1, 2, squeeze=False)[0]
    for ax, side in zip(axes, SIDES, strict=True):
        s = result.get(side)
        if s is None:
            ax.set_axis_off()
            continue
        for c in range(s.kmodes.k):
            sel = s.kmodes.labels == c
            ax.scatter(s.points[sel, 0], s.points[sel, 1], s=6, color=f"C{c}", alpha=0.6,
                       edgecolors="none", label=f"species {c + 1} ({int(sel.sum())})")
        ax.set(title=f"{side.capitalize()}: {len(s.elites)} elites of generations "
                     f"{s.generations[0]}-{s.generations[-1]}",
               xlabel=f"PC 1 ({100 * s.explained[0]:.0f}%)",
               ylabel=f"PC 2 ({100 * s.explained[1]:.0f}%)", xticks=[], yticks=[])
        ax.legend(fontsize=6, markerscale=2)
    return fig


def _generations_figure(result: dict[str, SideSpecies]) -> Any:
    """Elites per species per generation (stacked bars) and the species' mean Elo (lines)."""
    fig = figure(9.0, 5.6)
    axes = fig.subplots(2, 2, squeeze=False)
    for j, side in enumerate(SIDES):
        s = result.get(side)
        if s is None:
            axes[0, j].set_axis_off()
            axes[1, j].set_axis_off()
            continue
        sp = s.species
        bottom = np.zeros(len(sp.generations))
        width = 1.2 if len(sp.generations) > 1 and np.diff(sp.generations).min() > 1 else 0.8
        for c in range(s.kmodes.k):
            axes[0, j].bar(sp.generations, sp.counts[:, c], bottom=bottom, color=f"C{c}",
                           label=f"species {c + 1}", width=width)
            bottom += sp.counts[:, c]
        axes[0, j].set(title=f"{side.capitalize()}: elites per species", ylabel="elites")
        gens = sorted(s.mean_elo)
        for c in range(s.kmodes.k):
            axes[1, j].plot(gens, [s.mean_elo[g][c] for g in gens], "o-", color=f"C{c}",
                            markersize=3, label=f"species {c + 1}")
        axes[1, j].set(title=f"{side.capitalize()}: mean Elo of each species' tasks",
                       xlabel="generation", ylabel="Elo")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
            ax.set_xticks(list(sp.generations))
    axes[0, 0].legend(fontsize=6)
    return fig


def _modes_figure(result: dict[str, SideSpecies], k: int) -> Any:
    """Each species' mode and best task (by Elo), a pair of rows per side."""
    fig = figure(1.0 * k + 1.0, 4.6)
    axes = fig.subplots(4, k, squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for j, side in enumerate(SIDES):
        s = result.get(side)
        if s is None:
            continue
        side_len = int(round(np.sqrt(s.kmodes.modes.shape[1])))
        for c in range(s.kmodes.k):
            ax = axes[2 * j, c]
            ax.set_axis_on()
            draw_morphology(ax, s.kmodes.modes[c].reshape(side_len, -1),
                            f"{side} {c + 1}: mode")
            best = s.best_task(c)
            if best is not None:
                elo, g, sid = best
                ax = axes[2 * j + 1, c]
                ax.set_axis_on()
                draw_morphology(ax, s.genomes[sid], f"best: g{g}, Elo {elo:.0f}")
    return fig


# -- 4. the VEM's robustness to the number of frames -------------------------------------------

def frames_robustness(ctx: StudyContext) -> Section | None:
    """The overlap of the task selection from 1..5 frames with the run's own selection, on
    one GAME replication's last archive, against random behaviours (median and quartiles
    over K-means seeds)."""
    anchor, title = "frame-robustness", "Robustness of the VEM to the number of frames"
    frames = tuple(int(n) for n in ctx.options.get("frames", (1, 2, 3, 4, 5)))
    reps = int(ctx.options.get("frame_replications", 20))
    parts, rows, test_rows, values = [], [], [], {}
    for m in ctx.problems:
        run = first_game_run(ctx, m)
        if run is None:
            continue
        ctx.say(f"study report: frame robustness on {run.name}")
        fr = frame_robustness(ctx, run, frames=frames, replications=reps,
                              seed=int(ctx.options.get("frame_seed", 0)))
        q = {n: quartiles(fr.overlaps[n]) for n in fr.frames}
        rq = quartiles(fr.random)
        groups = {**{f"{n} frames": list(fr.overlaps[n]) for n in fr.frames},
                  "random": list(fr.random)}
        tests = mann_whitney(groups, pairs=[(f"{n} frames", "random") for n in fr.frames])
        fig = figure(5.6, 3.4)
        ax = fig.subplots()
        x = np.array(fr.frames)
        ax.plot(x, [q[n]["median"] for n in fr.frames], "o-", color="C0", label="VEM")
        ax.fill_between(x, [q[n]["q1"] for n in fr.frames], [q[n]["q3"] for n in fr.frames],
                        color="C0", alpha=0.25, linewidth=0)
        ax.plot(x, [rq["median"]] * len(x), "--", color="gray", label="random behaviours")
        ax.fill_between(x, [rq["q1"]] * len(x), [rq["q3"]] * len(x), color="gray", alpha=0.2,
                        linewidth=0)
        if fr.own in fr.frames:
            ax.axvline(fr.own, color="C3", linestyle=":", linewidth=1,
                       label=f"the run's {fr.own} frames")
        ax.set(xlabel="frames per duel", ylabel="overlap with the run's tasks", ylim=(0, 1.02),
               xticks=list(fr.frames),
               title=f"{fr.n_task} tasks selected from {fr.n_elites} elites (generation "
                     f"{fr.generation})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        parts.append(f"<h3>{esc(m.title)}</h3>" if m.name else "")
        parts.append(ctx.figure(fig, ctx.slug(m, anchor), "overlap by number of frames"))
        for n in fr.frames:
            for r, (s, v) in enumerate(zip(fr.seeds, fr.overlaps[n], strict=True)):
                rows.append((m.name, run.name, str(n), r, s, v))
        for r, (s, v) in enumerate(zip(fr.seeds, fr.random, strict=True)):
            rows.append((m.name, run.name, "random", r, s, v))
        for n, t in zip(fr.frames, tests, strict=True):
            test_rows.append((m.title or "-", n, q[n]["median"], q[n]["q1"], q[n]["q3"],
                              rq["median"], t.p, t.p_corrected, t.stars))
        values[m.name or "all"] = {
            "run": run.name, "generation": fr.generation, "side": fr.side, "own": fr.own,
            "n_elites": fr.n_elites, "n_task": fr.n_task, "replications": len(fr.seeds),
            "overlap": {str(n): q[n] for n in fr.frames}, "random": rq,
            "own_seed_overlap": fr.own_seed_overlap,
            "max_abs_difference": fr.max_abs_difference,
            "mann_whitney_vs_random": [t.to_json() for t in tests]}
        parts.append(note(
            f"Run {esc(run.name)}, generation {fr.generation} ({esc(fr.side)}): replayed with "
            f"its own {fr.own} frames and its own K-means seed, the selection overlaps the "
            f"run's by {_pct(fr.own_seed_overlap)} (the replayed behaviours differ from the "
            f"stored ones by at most {_num(fr.max_abs_difference)})."))
    if not parts:
        return Section(anchor, title, note("No finished, analysed run yet."))
    ctx.csv(anchor, ["matchup", "run", "behaviours", "replication", "kmeans_seed", "overlap"],
            rows)
    table = ctx.table(anchor + "-tests", ["match-up", "frames", "median", "q1", "q3",
                                          "random median", "p", "p (Bonferroni)", ""],
                      test_rows)
    ctx.finding("frames.overlap", section=anchor, values=values,
                paper="Fig. \"Robustness to the number of frames used by the VEM\": \"when at "
                      "least 5 frames are used, the overlap stays constant around 40%; [...] "
                      "still significantly higher than using random behaviors\"",
                claim="the overlap with the main selection is about 40% from 5 frames on, and "
                      "significantly above random behaviours")
    return Section(anchor, title, "".join(parts) + table + note(
        "The last archive of one GAME replication: each elite's duel against its task replayed "
        "once and described by the run's VEM from 1 to 5 evenly spaced frames; the run's own "
        "task selection (K-means into N_task clusters, the fittest elite of each) applied to "
        f"each, with {reps} K-means seeds; the overlap is the share of the run's own tasks of "
        "that generation selected again. Gray: the same with random behaviours. Solid: the "
        "median over seeds; shaded: the first and third quartiles (as the paper draws it). "
        "Mann&ndash;Whitney U of each frame count against random, Bonferroni over the frame "
        "counts."))


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100 * v:.0f}%"


def _num(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.2g}"
