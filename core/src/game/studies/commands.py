"""``game study list | run | report``, added to the ``game`` group by the built-in plugin's
``register_commands`` (:mod:`game.builtins`), like any plugin's commands.

Errors a user can cause are raised as :class:`~game.errors.GameError` kinds; the ``game``
group prints each as one ``Error:`` line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from .. import progress
from ..cliutil import CommandGroup, json_text, known_executor
from ..errors import GameError, one_line
from ..plugins import registry
from ..schedule import last_generation
from .model import SCALES
from .report import build_study_report
from .runner import estimate, load_study, run_config_of, run_study


@click.group(cls=CommandGroup)
def study() -> None:
    """The paper's experiments: list the installed studies, run one, report it."""


@study.command("list")
@click.option("--json", "as_json", is_flag=True, help="Print the studies as JSON.")
def list_studies(as_json: bool) -> None:
    """The installed studies: their arms, match-ups, and runs and evaluations per scale."""
    reg = registry()
    out: list[dict[str, Any]] = []
    for name in reg.names("studies"):
        component = reg.components["studies"][name]
        try:
            s = load_study(name)
        except GameError as exc:
            out.append({"name": name, "plugin": component.plugin, "error": one_line(exc)})
            continue
        scales = {}
        for scale in SCALES:
            specs = s.runs(scale)
            work = [estimate(run_config_of(spec, s)) for spec in specs]
            scales[scale] = {"runs": len(specs), "seeds": s.scales[scale].seeds,
                             "evaluations": sum(w["evaluations"] for w in work),
                             "analysis_duels": sum(w["analysis_duels"] for w in work),
                             "help": s.scales[scale].help}
        out.append({"name": name, "plugin": s.plugin, "help": s.help, "paper": s.paper,
                    "arms": [{"name": a.name, "label": a.title, "presets": list(a.presets),
                              "settings": a.settings} for a in s.arms],
                    "matchups": [{"name": m.name, "label": m.title} for m in s.matchups],
                    "scales": scales})
    if as_json:
        click.echo(json_text(out))
        return
    if not out:
        click.echo("no study installed (studies come with the domain plugins: "
                   "pip install game-parabellum, game-wrestling or game-hearthbreaker)")
    for item in out:
        if "error" in item:
            click.echo(f"{item['name']} ({item['plugin']}): cannot be loaded: {item['error']}")
            continue
        click.echo(f"{item['name']} ({item['plugin']}): {item['help']}")
        arms = ", ".join(f"{a['label']}" for a in item["arms"])
        click.echo(f"  arms: {arms}")
        if item["matchups"]:
            click.echo(f"  match-ups: {', '.join(m['label'] for m in item['matchups'])}")
        for scale, v in item["scales"].items():
            click.echo(f"  {scale}: {v['runs']} runs ({v['seeds']} seed"
                       f"{'s' if v['seeds'] != 1 else ''} each), {v['evaluations']:,} "
                       f"evaluations + {v['analysis_duels']:,} analysis duels; {v['help']}")


@study.command("run")
@click.argument("name")
@click.option("--scale", type=click.Choice(SCALES), default="small", show_default=True,
              help="smoke (minutes, for tests), small (the experiment's shape on 2 cores), "
                   "paper (the paper's settings).")
@click.option("--seeds", type=click.IntRange(min=1),
              help="Replications per arm and match-up (default: the scale's).")
@click.option("--out", required=True, type=click.Path(file_okay=False),
              help="The study's directory (its runs go under OUT/runs/).")
@click.option("--executor", default="process", show_default=True, callback=known_executor,
              help="How each run's duels are evaluated: serial, process, dask or a plugin's.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Worker processes (default: one per core).")
@click.option("--scheduler", metavar="ADDRESS|FILE",
              help="With --executor dask: a running scheduler (tcp://HOST:PORT or a "
                   "scheduler file).")
@click.option("--quiet", is_flag=True, help="No progress display inside each run.")
def run(name, scale, seeds, out, executor, workers, scheduler, quiet) -> None:
    """Run every run of study NAME (or continue: finished runs are skipped, an interrupted
    one resumes exactly), then analyse each. A run that fails is reported in one line and
    the others go on; the exit status is 1 when any failed."""
    s = load_study(name)
    options = {"scheduler": scheduler} if scheduler else {}

    def display(config):
        return None if quiet else progress.reporter(last_generation(config))

    try:
        results = run_study(s, scale, out, seeds=seeds, executor=executor, workers=workers,
                            executor_options=options, say=lambda line: click.echo(line, err=True),
                            reporter=display)
    except KeyboardInterrupt:
        click.echo(f"\ninterrupted; continue with: game study run {name} --scale {scale} "
                   f"--out {out}", err=True)
        raise SystemExit(130) from None
    failed = [r for r in results if r.status == "failed"]
    click.echo(f"study {name} ({scale}): {len(results) - len(failed)} of {len(results)} runs "
               f"finished and analysed in {out}"
               + (f"; {len(failed)} failed (rerun to retry them)" if failed else "")
               + f"; report: game study report {out}")
    if failed:
        raise SystemExit(1)


@study.command("report")
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--executor", default="process", show_default=True, callback=known_executor,
              help="How the report's own duels (joint tournaments) are played.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Worker processes (default: one per core).")
@click.option("--quiet", is_flag=True, help="No progress lines.")
def report(directory, executor, workers, quiet) -> None:
    """Write DIRECTORY/report/: index.html, every figure as PNG and SVG, every table as CSV,
    and findings.json (the numbers behind each of the paper's comparisons)."""
    say = (lambda line: None) if quiet else (lambda line: click.echo(line, err=True))
    path = build_study_report(Path(directory), executor=executor, workers=workers, say=say)
    click.echo(f"study report written: {path}")
