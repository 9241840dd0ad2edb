"""The study ``parabellum-bt-vs-neural``: behaviour trees against neural controllers at equal
budget (issue 18: the paper's proposed next experiment, "end-to-end neural networks that map
observations to actions, potentially employing neuroevolution").

Two arms, the same GAME (SO) settings, descriptor and budget; only ``domain.controller``
differs: **GAME (neural)** (every unit runs its side's MLP, :mod:`game_parabellum.neural`,
varied by Iso+LineDD) and **GAME (BT)** (the paper's behaviour trees). The joint round-robin
pits every arm's best Red picks against every arm's best Blue picks, so trees meet networks
directly: the headline comparison (section ``head-to-head``: the mean score of each
controller's Red picks against each controller's Blue picks). The neural arm comes first:
the joint round-robin decodes and plays every pick with the first run's search space and
evaluator, and the neural ones read trees too (:class:`~game_parabellum.neural.Networks`);
both arms must then use the same network shape (``domain.hidden``, ``domain.activation``:
the defaults here), or the other arm's networks are invalid duels there.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from game.studies import Arm, Scale, Section, Study, StudyContext, esc, note
from game.studies import sections as core

from .study import SMALL, SMOKE

NAME = "parabellum-bt-vs-neural"

ARMS = (
    Arm("neural", "GAME (neural)", presets=("game-so",),
        settings={"domain.controller": "neural"},
        help="every unit runs its side's MLP (38 observations, 32 tanh units, 22 action "
             "logits), Iso+LineDD with prune/grow"),
    Arm("bt", "GAME (BT)", presets=("game-so",),
        help="the paper's behaviour trees and their five operators"),
)

OPTIONS = {"top": 3}

SCALES = {
    "paper": Scale(seeds=3, presets=("paper",), options={"top": 10},
                   help="the paper's Parabellum settings (20 generations of 100,000 "
                        "evaluations, 100 tasks, 25 cells, CLIP), 3 replications (a cluster)"),
    "small": Scale(seeds=1, settings=SMALL, options=OPTIONS,
                   help="parabellum-variants' small scale: 6 generations of 128 evaluations, "
                        "8 tasks, 5 cells, EfficientNet-Lite0; 1 replication"),
    "smoke": Scale(seeds=1, settings=SMOKE, options={"top": 2},
                   help="3 generations of 24 evaluations, 3 tasks, 2 units per type, 20 "
                        "steps, the handcrafted descriptor (tests; seconds per run)"),
}

NOTES = (
    "Both arms are GAME-SO with the same settings; only domain.controller differs. The neural "
    "arm's size is its number of non-zero connection weights, the trees' their number of "
    "nodes: the sizes are not comparable across arms.",
    "The joint round-robin uses the first arm's (neural) run's settings and duel seed; its "
    "evaluator plays a tree against a network with the battle's own rules.",
)


def make_study() -> Study:
    """The study ``parabellum-bt-vs-neural``."""
    return Study(
        name=NAME, plugin="parabellum", arms=ARMS, scales=SCALES,
        sections=(core.overview, core.measures("elo", "size", "novelty"),
                  core.joint_coverage, core.joint_elo, head_to_head,
                  core.generation_heatmap),
        help="behaviour trees against neural controllers at equal budget: Elo, size, "
             "open-endedness, joint coverage, joint Elo (trees meet networks), head to head",
        paper='section "Conclusion": "an interesting future direction is to use end-to-end '
              'neural networks that map observations to actions, potentially employing '
              'neuroevolution" (not in the paper: issue 18)',
        notes=NOTES,
        beyond_paper=True,
    )


def head_to_head(ctx: StudyContext) -> Section | None:
    """The joint round-robin's scores by controller: the mean Red score of each arm's Red
    picks against each arm's Blue picks (0.5: even), and each arm's median Elo there."""
    anchor, title = "head-to-head", "Trees against networks (joint round-robin)"
    top = int(ctx.options.get("top", 10))
    rows, values = [], {}
    for m in ctx.problems:
        runs = ctx.usable(m)
        if not runs:
            continue
        arm_of = {r.name: r.arm.name for r in runs}
        rr = core.joint_round_robin(ctx, m, top)  # cached: joint_elo played it
        score = np.asarray(rr.duels.score, float)
        valid = np.asarray(rr.duels.valid, bool)
        red_arm = np.array([arm_of[run] for run, _ in rr.red])
        blue_arm = np.array([arm_of[run] for run, _ in rr.blue])
        table: dict[str, Any] = {}
        for a in ctx.study.arms:
            for b in ctx.study.arms:
                block = (red_arm[:, None] == a.name) & (blue_arm[None, :] == b.name) & valid
                mean = float(score[block].mean()) if block.any() else None
                table[f"{a.name}_red_vs_{b.name}_blue"] = {"mean_red_score": mean,
                                                            "duels": int(block.sum())}
                rows.append((m.title or "-", a.title, b.title, int(block.sum()), mean))
        elo = {a.name: float(np.median(np.concatenate([
            np.asarray(rr.elo_red)[red_arm == a.name],
            np.asarray(rr.elo_blue)[blue_arm == a.name]])))
            if (red_arm == a.name).any() or (blue_arm == a.name).any() else None
            for a in ctx.study.arms}
        values[m.name or "all"] = {"top": top, "scores": table, "median_elo": elo,
                                   "invalid": int((~valid).sum())}
    if not values:
        return None
    ctx.finding("bt_vs_neural", section=anchor, values=values,
                paper="not in the paper: issue 18's comparison of the behaviour-tree and "
                      "neural controllers at equal budget",
                claim="trees and networks meet in one round-robin; a mean Red score above "
                      "0.5 means Red's controller beat Blue's")
    html = ctx.table(anchor, ["match-up", "Red picks", "Blue picks", "duels",
                              "mean Red score"], rows)
    return Section(anchor, title, html + note(
        "Each arm's best Red picks against each arm's best Blue picks in the joint round-robin "
        f"(top {top} per side and run): the mean of Red's score (0.5 + (f_red - f_blue) / 2; "
        "0.5 is even). The off-diagonal rows are trees against networks. Median Elo per "
        "arm in the joint round-robin: "
        + "; ".join(f"{esc(ctx.study.arm(k).title)} {v:.0f}" for k, v in
                    next(iter(values.values()))["median_elo"].items() if v is not None)
        + "."))
