"""Running GAME from Python.

:func:`start` is the one place a run is begun: its configuration resolved and validated, its
components built, its executor made and its store created with the run's meta (or an
existing run opened to resume). ``game run`` and :func:`run` both call it, so a run started
from a script or a notebook is resolved, checked and stored exactly as one started from the
command line, and the two give the same store for the same settings and seed.

:func:`run` is a whole run for a script or a notebook: it starts (or resumes) the run, plays
every generation, and returns the finished run's store open read-only, to read with
:mod:`game.frames` or the store's own reads.
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

import attrs

from ._version import __version__
from .coevolution import Game
from .config import KIND, Components, RunConfig, build, load_file, nest_sets, resolve
from .errors import ConfigError
from .evaluation import Reporter, make_executor
from .plugins import registry
from .store import RunStore, open_run

__all__ = ["Started", "default_directory", "run", "run_versions", "start"]


@attrs.define
class Started:
    """A run begun by :func:`start`, ready for :class:`game.coevolution.Game`.

    Attributes:
        config: its validated configuration.
        comps: its components; None when the resumed run is already complete.
        executor: the executor made for them (the run closes it); None when complete.
        store: its store, open to write; None for a dry run (nothing was written) and when
            the resumed run is already complete (closed again).
        directory: the run directory.
        complete: True when the run to resume had already finished (nothing else was made).
    """

    config: RunConfig
    comps: Components | None
    executor: Any
    store: RunStore | None
    directory: Path
    complete: bool = False


def default_directory(plugin: str) -> str:
    """Where a run goes without ``--out``: ``runs/PLUGIN-YYYYmmdd-HHMMSS``."""
    return os.path.join("runs", f"{plugin}-{time.strftime('%Y%m%d-%H%M%S')}")


def start(plugin: str | None = None, *, presets: Iterable[str] = (),
          file: Mapping[str, Any] | None = None, sets: Mapping[str, Any] | None = None,
          overrides: Mapping[str, Any] | None = None, out: str | os.PathLike[str] | None = None,
          executor: str = "process", workers: int | None = None,
          executor_options: Mapping[str, Any] | None = None,
          resume: str | os.PathLike[str] | None = None, dry_run: bool = False) -> Started:
    """Begin a run: resolve and validate its configuration, build its components, make its
    executor, and create its store with meta ``config``, ``versions``, ``created`` and
    ``executor``; or, with ``resume``, open that run's store and rebuild it from its stored
    configuration. Everything a user can get wrong fails here, before anything is written.

    Args:
        plugin: the domain (``--plugin``); may come from ``file`` instead.
        presets: preset names, applied in order (``--preset``).
        file: a parsed ``--config`` file.
        sets: the ``--set`` layer, nested (:func:`game.config.parse_sets`,
            :func:`game.config.nest_sets`).
        overrides: the explicit flags' layer (``{"seed": 3, "components": {...}}``).
        out: the run directory (default :func:`default_directory`); must not hold a run.
        executor, workers, executor_options: how duels are evaluated.
        resume: a run directory to continue from its last checkpoint (the other settings
            are its stored ones).
        dry_run: check everything but create no store (:attr:`Started.store` is None).

    Returns:
        The run begun; on any error (an interruption included) whatever it made is closed
        again before the error propagates.

    Raises:
        GameError: a bad setting, plugin, executor or run directory (one line).
    """
    options = dict(executor_options or {})
    registry().get("executors", executor)
    engine: Any = None
    store: RunStore | None = None
    try:
        if resume is not None:
            store = RunStore.open(resume)
            stored = store.meta("config")
            config = resolve(stored["plugin"], file=stored)
            if store.meta_or("status", None) == "done":
                store.close()
                return Started(config, None, None, None, Path(resume), complete=True)
            comps = build(config)
            engine = make_executor(comps, executor, workers, **options)
            directory = Path(resume)
        else:
            config = resolve(plugin, presets, file, sets, overrides)
            comps = build(config)  # before anything is written: a bad descriptor fails here
            engine = make_executor(comps, executor, workers, **options)
            directory = Path(out or default_directory(config.plugin))
            if dry_run:
                return Started(config, comps, engine, None, directory)
            store = RunStore.create(directory, {"config": config.to_dict(),
                                                "versions": run_versions(config),
                                                "created": time.strftime("%Y-%m-%dT%H:%M:%S")})
        store.set_meta("executor", {"name": executor, **options,
                                    "workers": getattr(engine, "workers", workers)})
        return Started(config, comps, engine, store, directory)
    except BaseException:
        if engine is not None:
            engine.close()
        if store is not None:
            store.close()
        raise


def run(plugin: str | None = None, *, presets: Iterable[str] = (),
        settings: Mapping[str, Any] | None = None,
        config_file: str | os.PathLike[str] | None = None, seed: int | None = None,
        out: str | os.PathLike[str] | None = None, executor: str = "process",
        workers: int | None = None, resume: str | os.PathLike[str] | None = None,
        reporter: Reporter | None = None) -> RunStore:
    """Run GAME from Python, as ``game run`` does, and return the finished run's store.

    The configuration is resolved and validated as the command line's (:func:`start`), so
    ``game.run("blotto", settings={"n_gen": 2, "domain.fields": 2}, seed=1, out=DIR)``
    stores what ``game run --plugin blotto --set n_gen=2 --set domain.fields=2 --seed 1
    --out DIR`` stores.

    Args:
        plugin: the domain (see ``game plugins``); may come from ``config_file`` instead.
        presets: preset names, applied in order (``--preset``); one name may be given as a
            string.
        settings: what ``--set`` takes, as a dict: core keys (``game settings`` lists them)
            and ``domain.X``, ``descriptor.X``, ``components.X`` (or tables:
            ``{"domain": {"fields": 2}}``); values as they are, not parsed from text.
        config_file: a TOML file of settings (``--config``).
        seed: the run's seed (``--seed``).
        out: the run directory (default ``runs/PLUGIN-TIMESTAMP``); must not hold a run.
        executor: how duels are evaluated: ``serial``, ``process`` or a plugin's.
        workers: worker processes (default: one per core); results do not depend on it.
        resume: continue the run in this directory from its last checkpoint, with its
            stored settings (give none of plugin, presets, settings, config_file, seed, out).
        reporter: receives the run's progress (:class:`game.evaluation.Reporter`); default
            silent.

    Returns:
        The run's store, open read-only (:func:`game.open_run`): close it when done, or use
        it as a context manager.

    Raises:
        GameError: a bad setting, plugin or run directory (one line, before anything is
            written), or a run that cannot go on (:class:`~game.errors.RunError`; the run
            is saved up to its last checkpoint and can be resumed).
    """
    if isinstance(presets, str):
        presets = (presets,)
    if resume is not None:
        given = [plugin, settings, config_file, seed, out]
        if any(v is not None for v in given) or tuple(presets):
            raise ConfigError("resume continues a run with its stored settings; give only "
                              "resume, executor, workers and reporter")
        started = start(executor=executor, workers=workers, resume=resume)
    else:
        overrides = {"seed": seed} if seed is not None else None
        started = start(plugin, presets=tuple(presets),
                        file=load_file(os.fspath(config_file)) if config_file else None,
                        sets=nest_sets(settings or {}), overrides=overrides, out=out,
                        executor=executor, workers=workers)
    if not started.complete:
        assert started.store is not None
        try:
            Game(started.config, started.store, executor=started.executor, reporter=reporter,
                 comps=started.comps).run()
        finally:
            started.store.close()
    return open_run(started.directory)


def run_versions(config: RunConfig) -> dict[str, str]:
    """What a run records as meta ``versions`` (``game show --json``, the report): game-core,
    the distributions of the plugins it uses, then its environment: ``python``, and numpy,
    scikit-learn, torch, jax, pymunk where installed (the libraries that decide its numbers:
    arrays, the task selection's K-means, the VEMs' and the domains' simulators), read from
    their metadata so that none is imported."""
    reg = registry()
    used = {reg.get("domains", config.plugin).plugin}
    for key, name in config.components.items():
        if name is not None:
            used.add(reg.get(KIND[key], name).plugin)
    versions = {"game-core": __version__}
    for info in reg.plugins:
        if info.name in used:
            versions[info.distribution] = info.version
    versions["python"] = platform.python_version()
    for dist in ("numpy", "scikit-learn", "torch", "jax", "pymunk"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            pass
    return versions
