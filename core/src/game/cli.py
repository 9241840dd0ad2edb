"""The ``game`` command line (click): run, resume, plugins, show, and plugins' own commands.

Every error a user can cause ends in one ``Error: ...`` line and exit code 2, before anything
is written. The analysis commands (analyze, compare, lineage, replay, report) come from the
built-in plugin's ``register_commands`` hook (:mod:`game.builtins`), as any plugin's commands
do: the group asks every plugin for its commands the first time it looks one up, so nothing
below the command line imports it.
"""

from __future__ import annotations

import json
import signal
import threading
from pathlib import Path
from typing import Any

import click

from ._version import __version__
from .api import default_directory, start
from .cliutil import CommandGroup, json_text
from .coevolution import Game
from .config import (
    RunConfig,
    estimate_memory,
    load_file,
    parse_sets,
    physical_memory,
    settings_rows,
    settings_table,
)
from .discovery import config_toml, lookup, render
from .errors import (
    ConfigError,
    EvaluatorError,
    ExecutorLost,
    GameError,
    PluginError,
    RunError,
    StoreError,
    one_line,
)
from .loggers import Sink, make_loggers
from .plugins import call_hook, plugin_manager, registry
from .progress import Display, reporter
from .schedule import last_generation
from .skeleton import write_plugin
from .store import FILENAME, RunStore
from .summary import print_summary, summarise


class GameGroup(CommandGroup):
    """The ``game`` group: a :class:`~game.errors.GameError` raised by any command (a
    plugin's included) ends in one ``Error:`` line and its exit code, and so do an
    ``sqlite3.Error`` or ``OSError`` that no command turned into a better message.

    Its subcommands are its own (run, plugins, show) and those every plugin adds through
    ``register_commands``, asked for once per plugin manager, when a command is first looked
    up or listed."""

    _commands_for: Any = None  # the plugin manager whose commands were added

    def _add_plugin_commands(self, ctx: click.Context) -> None:
        try:
            pm = plugin_manager()
            if self._commands_for is not pm:
                self._commands_for = pm
                # each plugin's commands on their own: one that raises is skipped with a
                # warning (an error under GAME_STRICT_PLUGINS)
                call_hook(pm, "register_commands", cli=self)
        except PluginError as exc:
            click.echo(f"Error: {one_line(exc)}", err=True)
            ctx.exit(exc.exit_code)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        """A subcommand, plugins' included."""
        self._add_plugin_commands(ctx)
        return super().get_command(ctx, cmd_name)

    def list_commands(self, ctx: click.Context) -> list[str]:
        """The subcommands' names, plugins' included."""
        self._add_plugin_commands(ctx)
        return super().list_commands(ctx)


@click.group(cls=GameGroup)
@click.version_option(__version__, prog_name="game")
def cli() -> None:
    """GAME: Generational Adversarial MAP-Elites, adversarial coevolutionary quality-diversity."""


@cli.command()
@click.option("--markdown", is_flag=True, help="Print README.md's table instead.")
def settings(markdown) -> None:
    """List the core settings of `game run --set KEY=VALUE`: meaning, default, values."""

    if markdown:
        click.echo(settings_table())
        return
    formatter = click.HelpFormatter()
    formatter.write_dl(settings_rows())
    click.echo(formatter.getvalue(), nl=False)


@cli.command()
@click.option("--plugin", help="Domain to run (see `game plugins`).")
@click.option("--descriptor", help="Behaviour descriptor (default: the domain's first); NAME means "
                   "DOMAIN-NAME when the domain registered one.")
@click.option("--search-space", "search_space", help="Swap the domain's search space.")
@click.option("--variation", help="Swap the domain's variation operator.")
@click.option("--renderer", help="Swap the domain's renderer.")
@click.option("--preset", "presets", multiple=True,
              help="Named configuration, repeatable: game-so, game-mo, no-bootstrap, "
                   "diversity-only, quality-only, game-cvt, mtmb-me, me, random, or a domain's.")
@click.option("--config", "config_file", type=click.Path(dir_okay=False),
              help="TOML file of settings (same keys as --set).")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="Override a setting, repeatable: a core key (`game settings` lists them "
                   "with their defaults), domain.X, descriptor.X or components.X.")
@click.option("--seed", type=int, help="The run's seed.")
@click.option("--out", type=click.Path(file_okay=False),
              help="Run directory (default runs/PLUGIN-TIMESTAMP).")
@click.option("--executor", default="process", show_default=True,
              help="How duels are evaluated: serial, process, or a plugin's.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Worker processes (default: one per core). Results do not depend on it.")
@click.option("--scheduler", metavar="ADDRESS|FILE",
              help="With --executor dask: a running scheduler (tcp://HOST:PORT or a scheduler "
                   "file); without it a LocalCluster is started.")
@click.option("--scheduler-timeout", "scheduler_timeout", type=click.FloatRange(min=0.1),
              metavar="SECONDS",
              help="With --executor dask: how long to wait for the scheduler and its first "
                   "worker before giving up  [default: 30]")
@click.option("--resume", type=click.Path(file_okay=False),
              help="Continue the run in this directory from its last checkpoint.")
@click.option("--quiet", is_flag=True, help="No progress bars.")
@click.option("--log", "logs", multiple=True, metavar="NAME:PATH",
              help="Log the progress, per batch and per generation, repeatable: csv:PATH, "
                   "jsonl:PATH (appended to), or a plugin's logger.")
@click.option("--dry-run", "dry_run", is_flag=True,
              help="Check everything as a run would (same errors), print the resolved "
                   "configuration as the TOML file --config takes (the memory estimate in "
                   "its comments) and exit; nothing is written.")
def run(plugin, descriptor, search_space, variation, renderer, presets, config_file, sets, seed,
        out, executor, workers, scheduler, scheduler_timeout, resume, quiet, logs, dry_run) -> None:
    """Run GAME on a domain, or resume a run.

    The core settings (--set KEY=VALUE, or KEY = VALUE in a --config file) are listed with
    their defaults by `game settings`.

    SIGINT (Ctrl-C, exit status 130) and SIGTERM (what batch schedulers send, 143) stop the
    run alike: the workers are stopped and the resume command is printed.
    """
    options: dict[str, Any] = {"scheduler": scheduler} if scheduler else {}
    if scheduler_timeout is not None:
        options["timeout"] = scheduler_timeout
    engine = store = None
    previous = _on_sigterm(_terminate)  # from the start: a LocalCluster starts workers
    try:
        registry().get("executors", executor)
        sinks = make_loggers(logs)  # before anything is written: a bad --log fails here
        if resume:
            given = [plugin, descriptor, search_space, variation, renderer, config_file, seed, out]
            if any(v is not None for v in given) or presets or sets or dry_run:
                raise ConfigError(
                    "--resume continues a run with its stored settings; give only --resume, "
                    "--executor, --workers, --scheduler, --scheduler-timeout, --quiet and "
                    "--log")
            overrides: dict[str, Any] = {}
            file = None
        else:
            overrides = {}
            if seed is not None:
                overrides["seed"] = seed
            chosen = {"descriptor": descriptor, "search_space": search_space,
                      "variation": variation, "renderer": renderer}
            chosen = {k: v for k, v in chosen.items() if v is not None}
            if chosen:
                overrides["components"] = chosen
            file = load_file(config_file) if config_file else None
            # known here, so that an interruption while the store is created names it
            named = plugin or (file or {}).get("plugin")
            out = out or (default_directory(str(named)) if named else None)
        started = start(plugin, presets=presets, file=file, sets=parse_sets(sets),
                        overrides=overrides, out=out, executor=executor, workers=workers,
                        executor_options=options, resume=resume, dry_run=dry_run)
        config, comps, engine, store = (started.config, started.comps, started.executor,
                                        started.store)
        if started.complete:
            _on_sigterm(previous)
            click.echo(f"{resume}: the run is already complete")
            return
        out = str(started.directory)
        if dry_run:  # checked as the run would be: print what it would store, write nothing
            _dry_run(config, comps, out, executor, getattr(engine, "workers", workers),
                     getattr(getattr(engine, "job", None), "descriptor", None) is not None)
            engine.close()
            for sink in sinks:
                sink.logger.close()
            _on_sigterm(previous)
            return
    except GameError:  # the run never started: the group prints the one line
        _on_sigterm(previous)
        if engine is not None:
            engine.close()
        raise
    except SystemExit:  # e.g. a plugin's sys.exit while starting: the run never started
        _on_sigterm(previous)
        raise
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM while starting
        _on_sigterm(signal.SIG_IGN)
        if engine is not None:
            engine.close()
        # the store may exist although ``store`` is not assigned yet (a signal inside create)
        created = store is not None or bool(out and (Path(out) / FILENAME).exists())
        where = resume or (out if created else None)
        if store is not None:
            store.close()
        _on_sigterm(previous)
        hint = (f"; continue with: {_resume_command(where, executor, scheduler)}" if where
                else " before the run started")
        click.echo(f"\ninterrupted{hint}", err=True)
        raise SystemExit(143 if isinstance(exc, Terminated) else 130) from None
    assert store is not None  # made or opened above, or the command has ended
    directory = Path(resume or out)
    again = _resume_command(directory, executor, scheduler)
    try:
        reporter = _reporter(config, quiet, sinks)
        game = Game(config, store, executor=engine, reporter=reporter, comps=comps)
        if reporter is not None:
            with reporter:
                game.run()
        else:
            game.run()
    except ExecutorLost as exc:
        click.echo(f"Error: {one_line(exc)}; the run is saved up to its last checkpoint: "
                   f"continue it with `{again}`", err=True)
        raise SystemExit(1) from None
    except EvaluatorError as exc:
        click.echo(f"Error: {one_line(exc)}; the run is saved up to its last checkpoint: once "
                   f"the plugin is fixed, continue it with `{again}`", err=True)
        raise SystemExit(1) from None
    except RunError as exc:
        click.echo(f"Error: {exc}", err=True)
        raise SystemExit(1) from None
    except KeyboardInterrupt as exc:
        _on_sigterm(signal.SIG_IGN)  # a second SIGTERM: let the cleanup finish
        click.echo(f"\ninterrupted; continue with: {again}", err=True)
        raise SystemExit(143 if isinstance(exc, Terminated) else 130) from None
    finally:
        store.close()
        _on_sigterm(previous)
    click.echo(f"run complete: {directory}")


def _dry_run(config: RunConfig, comps: Any, out: str, executor: str, workers: Any,
             on_workers: bool) -> None:
    """Print what ``game run --dry-run`` shows: the configuration a run would store, as the
    TOML file ``--config`` reads, after comments with the memory estimate (the main
    process's: without frames when the descriptor runs on the workers, ``on_workers``)."""
    if (Path(out) / FILENAME).exists():  # the one refusal of RunStore.create not met yet
        raise StoreError(f"{out} already holds a run; use --resume {out} or another --out")
    parts = estimate_memory(config, comps, on_workers)
    each = ", ".join(f"{name} {_size(size)}" for name, size in
                     sorted(parts.items(), key=lambda kv: -kv[1]))
    available = physical_memory()
    comments = [
        "game run --dry-run: checked as a run would be; nothing was written",
        f"run directory: {out} (not created)",
        f"executor: {executor}" + (f", {workers} workers" if workers else ""),
        f"memory: about {_size(sum(parts.values()))} at once ({each})"
        + (f", of this machine's {_size(available)}" if available else ""),
        "`game run --config FILE` with this file makes the same run",
    ]
    click.echo(config_toml(config.to_dict(), comments), nl=False)


def _size(size: float) -> str:
    """Bytes as a user reads them: ``512 B``, ``31.7 MiB``."""
    for unit in ("B", "KiB", "MiB", "GiB"):
        if size < 1024:
            return f"{size:.0f} B" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1024
    return f"{size:.1f} TiB"


def _resume_command(directory: Any, executor: str, scheduler: str | None) -> str:
    """The command that continues the run in ``directory`` on the same executor."""
    return " ".join(["game run --resume", str(directory), "--executor", executor,
                     *(["--scheduler", scheduler] if scheduler else [])])


class Terminated(KeyboardInterrupt):
    """SIGTERM received: the run stops as after Ctrl-C, with exit status 143 (128 + 15)."""


def _terminate(signum: int, frame: Any) -> None:
    _on_sigterm(signal.SIG_IGN)  # once: the cleanup is not interrupted again
    raise Terminated()


def _on_sigterm(handler: Any) -> Any:
    """Install ``handler`` for SIGTERM (main thread only); the previous handler."""
    if handler is None or threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, handler)


def _reporter(config: RunConfig, quiet: bool, sinks: list[Sink]) -> Display | None:
    """The run's progress display and loggers; None when there is nothing to show or log."""
    if quiet and not sinks:
        return None
    return reporter(last_generation(config), quiet=quiet, loggers=sinks)


@cli.command()
def plugins() -> None:
    """List the installed plugins and their components, as JSON.

    Where two plugins register a component of the same kind and name, the one used lists it
    under ``shadows`` (kind -> name -> the plugin it hides), the other under ``shadowed``
    (kind -> name -> the plugin that hides it).
    """
    reg = registry()
    data = [
        {"name": p.name, "distribution": p.distribution, "version": p.version,
         "components": p.components, "shadows": p.shadows, "shadowed": p.shadowed}
        for p in reg.plugins
    ]
    click.echo(json.dumps(data, indent=2))


@cli.command()
@click.argument("words", nargs=-1, metavar="[KIND] [NAME]")
@click.option("--json", "as_json", is_flag=True, help="Print it as JSON.")
def info(words, as_json) -> None:
    """Describe a domain or component: its help, options, and the plugin that registered it.

    `game info` lists every installed domain and component; `game info KIND` those of one
    kind (domain, search-space, variation, evaluator, renderer, descriptor, archive,
    executor, logger); `game info NAME` the domain NAME (its components, descriptors,
    options with their defaults and accepted values, recommended settings and presets),
    else every component called NAME; `game info KIND NAME` that component.
    """
    entries = lookup(registry(), tuple(words))
    if as_json:
        click.echo(json_text(entries[0] if len(entries) == 1 else entries))
        return
    click.echo("\n".join(render(entry) for entry in entries), nl=False)


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
def show(directory, as_json) -> None:
    """Summarise a run: per generation its side, tasks, fitness, evaluations."""
    store = RunStore.open(directory, mode="read")
    try:
        summary = summarise(store)
    finally:
        store.close()
    if as_json:
        click.echo(json_text(summary))
        return
    print_summary(summary)


@cli.command("new-plugin")
@click.argument("name")
@click.option("--out", default=".", show_default=True, type=click.Path(file_okay=False),
              help="Folder in which to write game-NAME/ (created when missing).")
def new_plugin(name, out) -> None:
    """Write game-NAME/, a working domain plugin to start from (see its README.md)."""
    target = write_plugin(name, out)
    click.echo(f"Wrote {target}: pip install -e {target} && pytest {target}")


def main() -> None:
    """Entry point of the ``game`` console script."""
    cli()
