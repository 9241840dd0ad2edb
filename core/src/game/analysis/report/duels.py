"""Section **Duels**: GIFs of the last tournament's best duel for Red, best for Blue and most
even duel, re-simulated by :mod:`..replay`, with stored and replayed fitness."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...components import frame_timesteps
from ...rows import DuelRow
from ..replay import Replayer, ReplayError, upscale, write_video
from .context import ReportContext
from .page import Section, esc, note, num

MAX_GIF_FRAMES = 120  # longer duels are sampled at this many evenly spaced steps
GIF_MIN_SIZE = 192  # small frames are enlarged (nearest pixel) to at least this many pixels
GIF_SECONDS = 3.0  # a duel's GIF lasts about this long


def pick_duels(duels: list[DuelRow], n: int) -> list[tuple[str, DuelRow]]:
    """Up to ``n`` distinct duels: best for Red, best for Blue, most even, then the next of each."""
    valid = [d for d in duels if d.valid]
    if not valid or n <= 0:
        return []
    kinds = [
        ("Best duel for Red", sorted(valid, key=lambda d: d.fitness_blue - d.fitness_red)),
        ("Best duel for Blue", sorted(valid, key=lambda d: d.fitness_red - d.fitness_blue)),
        ("Most even duel", sorted(valid, key=lambda d: abs(d.fitness_red - d.fitness_blue))),
    ]
    out, seen = [], set()
    for rank in range(len(valid)):
        for title, ordered in kinds:
            d = ordered[rank]
            if (d.red_id, d.blue_id) in seen:
                continue
            seen.add((d.red_id, d.blue_id))
            out.append((title if rank == 0 else f"{title} (#{rank + 1})", d))
            if len(out) == n:
                return out
    return out


def write_png(frame: np.ndarray, path: Path) -> None:
    """Write one ``(H, W, 3)`` uint8 frame as a PNG image."""
    from PIL import Image

    Image.fromarray(frame).save(path)


def duels_section(ctx: ReportContext) -> Section:
    """Videos of the last tournament's chosen duels, replayed, with their stored results."""
    ctx.say("report: replaying duels")
    return Section("duels", "Duels", _content(ctx))


def _content(ctx: ReportContext) -> str:
    store, n_videos, folder = ctx.store, ctx.videos, ctx.folder
    row = store.conn.execute("SELECT MAX(generation) FROM tournament").fetchone()
    if row[0] is None:
        return note("No tournament has been played yet.")
    g = int(row[0])
    if n_videos <= 0:
        return note("No videos asked for (<code>--videos 0</code>).")
    try:
        replayer = Replayer.from_store(store)
    except ValueError as exc:
        return note(f"Duels cannot be replayed here: {esc(exc)}.")
    if replayer.renderer is None:
        return note(f"The domain <code>{esc(replayer.config.plugin)}</code> has no "
                     "renderer, so its duels have no video.")
    n_steps = int(replayer.evaluator.n_steps)
    steps = frame_timesteps(n_steps, min(n_steps, MAX_GIF_FRAMES))
    fps = float(np.clip(len(steps) / GIF_SECONDS, 2.0, 30.0))
    generation = dict(store.conn.execute(
        "SELECT id, generation FROM solutions WHERE id IN (SELECT red_id FROM tournament"
        " WHERE generation = ? UNION SELECT blue_id FROM tournament WHERE generation = ?)",
        (g, g)))

    def gen_of(sid: int) -> str:
        return esc(generation.get(sid, "?"))

    cards = []
    for k, (title, d) in enumerate(pick_duels(store.duels(g), n_videos), start=1):
        red, blue = d.red_id, d.blue_id
        shown = {"red": esc(red), "blue": esc(blue)}
        try:
            outcome, frames = replayer.render(red, blue, steps)
        except ReplayError as exc:
            cards.append(f'<figure class="duel"><figcaption><b>{title}</b>: '
                         f"{esc(exc)}</figcaption></figure>")
            continue
        name, still = ctx.written.add(f"duel-{k}.gif"), ctx.written.add(f"duel-{k}-end.png")
        big = upscale(frames, GIF_MIN_SIZE)
        write_video(big, folder / name, fps=fps)
        write_png(big[-1], folder / still)
        same = np.isclose(outcome.fitness_red, d.fitness_red) and \
            np.isclose(outcome.fitness_blue, d.fitness_blue)
        check = ("replayed: the same" if same else
                 f'<span class="warn">replayed: red {outcome.fitness_red:.3f}, blue '
                 f"{outcome.fitness_blue:.3f}, not the stored result (is the domain "
                 "deterministic, and its plugin the version of the run?)</span>")
        cards.append(
            f'<figure class="duel"><div class="pair"><img src="{name}" alt="{esc(title)}">'
            f'<img src="{still}" alt="last step of the duel"></div>'
            f"<figcaption><b>{title}</b><br>"
            f'<span class="red">red #{shown["red"]}</span> (generation {gen_of(red)}) vs '
            f'<span class="blue">blue #{shown["blue"]}</span> (generation {gen_of(blue)})<br>'
            f"fitness red {num(d.fitness_red, '{:.3f}')}, blue "
            f"{num(d.fitness_blue, '{:.3f}')}; {check}<br>"
            f"<code>game replay DIR --red {shown['red']} --blue {shown['blue']} "
            "--out duel.mp4</code>"
            "</figcaption></figure>")
    if not cards:
        return note(f"Generation {esc(g)}'s tournament has no valid duel to replay.")
    return (note(f"Duels of the last tournament (generation {esc(g)}: its new tasks against the "
                  f"previous ones), re-simulated from the run store with the run's duel seed "
                  f"and rendered at {len(steps)} of {n_steps} steps, {fps:.1f} frames per "
                  "second; beside each animation, its last step.")
            + '<div class="duels">' + "".join(cards) + "</div>")
