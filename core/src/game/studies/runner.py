"""``game study run``: every run of a study, one after another, each resumable.

A study's directory holds ``study.json`` (the study, its scale and replications), and under
``runs/`` one run store per arm, match-up and seed (:attr:`RunSpec.folder`). Each run is
started, or resumed exactly as ``game run --resume`` resumes it, then analysed
(:func:`game.analysis.analyze`: its intergenerational tournament, stored in the run; the
robustness arm's first replication also with the scale's ``robustness_seed``). Rerunning the
same command continues where it stopped: finished and analysed runs are skipped, a killed
one resumes from its last checkpoint, a killed analysis from its last batch. A run that
fails is reported in one line and the others go on.

Everything a user can get wrong (a study, scale or setting, a directory of another study or
scale) is refused in one line before anything is written.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import attrs

from ..analysis.pipeline import analyze, stored
from ..analysis.tournament import load, play, sides
from ..api import start
from ..coevolution import Game
from ..config import RunConfig, nest_sets, resolve
from ..errors import AnalysisError, ConfigError, GameError, StoreError, one_line
from ..model import RED
from ..plugins import registry
from ..schedule import schedule
from ..store import FILENAME, RunStore
from .model import RunSpec, Study

#: the study's own file in its directory
STUDY_FILE = "study.json"
#: the tournament (in each run's ``analysis_duels``) of a run whose descriptor is not the
#: study's first arm's, described with that one: the joint measures put every arm on one
#: plane (the paper measures GAME-SO (Positions) and (Handcrafted) in the VEM's space)
MEASURE_TAG = "measure"


@attrs.frozen
class RunResult:
    """What became of one run: ``done`` (already finished and analysed), ``ran``
    (finished and analysed now), or ``failed`` with the error's line."""

    spec: RunSpec
    path: Path
    status: str
    error: str | None = None
    seconds: float = 0.0


def load_study(name: str) -> Study:
    """The installed study ``name`` (one line listing the installed ones otherwise)."""
    component = registry().get("studies", name)
    study = component.factory()
    if not isinstance(study, Study):
        raise ConfigError(f"study {name!r} ({component.plugin}) is not a game.studies.Study")
    if study.name != name:
        raise ConfigError(f"study {name!r} ({component.plugin}) names itself {study.name!r}")
    return study


def run_config_of(spec: RunSpec, study: Study) -> RunConfig:
    """The resolved and validated configuration of one run (as ``game run`` resolves it)."""
    return resolve(study.plugin, spec.presets, None, nest_sets(spec.settings),
                   {"seed": spec.seed})


def read_study_file(root: Path) -> dict[str, Any] | None:
    """The study directory's ``study.json``, or None when it has none; one line when it is
    not one GAME wrote (a study directory is data: it is read as JSON only)."""
    path = root / STUDY_FILE
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise StoreError(f"{path} is not a study file GAME wrote: {one_line(exc)}") from None
    if not isinstance(data, dict) or not isinstance(data.get("study"), str) \
            or not isinstance(data.get("scale"), str) or not isinstance(data.get("seeds"), int):
        raise StoreError(f"{path} is not a study file GAME wrote")
    return data


def check_directory(root: Path, study: Study, scale: str, seeds: int) -> None:
    """Refuse a directory that holds another study or scale (one line)."""
    found = read_study_file(root)
    if found is None:
        if root.exists() and not root.is_dir():
            raise ConfigError(f"--out {root} is a file; give a folder")
        return
    if found["study"] != study.name or found["scale"] != scale:
        raise ConfigError(f"{root} holds study {found['study']!r} at scale {found['scale']!r}, "
                          f"not {study.name!r} at {scale!r}; use another --out")


def write_study_file(root: Path, study: Study, scale: str, seeds: int) -> None:
    """Write ``study.json`` (the replications kept at the most ever asked for)."""
    found = read_study_file(root) or {}
    data = {"study": study.name, "scale": scale, "plugin": study.plugin,
            "seeds": max(seeds, int(found.get("seeds", 0)))}
    root.mkdir(parents=True, exist_ok=True)
    tmp = root / f".{STUDY_FILE}.tmp"
    tmp.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    tmp.replace(root / STUDY_FILE)


def run_study(study: Study, scale: str, root: str | Path, *, seeds: int | None = None,
              executor: str = "process", workers: int | None = None,
              executor_options: Mapping[str, Any] | None = None,
              say: Callable[[str], None] = lambda line: None,
              reporter: Callable[[RunConfig], Any] | None = None,
              only: Callable[[RunSpec], bool] | None = None) -> list[RunResult]:
    """Run (or continue) every run of ``study`` at ``scale`` under ``root``.

    Args:
        study, scale: what to run.
        root: the study's directory.
        seeds: replications (default the scale's).
        executor, workers, executor_options: how each run's duels are evaluated.
        say: called with one line per run (and per failure).
        reporter: makes a run's progress display from its configuration (a context
            manager and :class:`game.evaluation.Reporter`), or None for none.
        only: run only the runs it accepts (tests; default every run).

    Returns:
        One result per run, in :meth:`Study.runs` order.

    Raises:
        GameError: a bad study, scale, setting or directory, before anything is written.
        KeyboardInterrupt: interrupted (the run in progress is saved up to its last
            checkpoint; the same command continues).
    """
    root = Path(root)
    specs = study.runs(scale, seeds)
    n_seeds = max(s.replication for s in specs) + 1
    check_directory(root, study, scale, n_seeds)
    registry().get("executors", executor)
    configs = [run_config_of(spec, study) for spec in specs]  # every setting checked first
    robustness = study.scale(scale).options.get("robustness_seed")
    measure = measure_descriptor(configs[0])
    write_study_file(root, study, scale, n_seeds)
    results = []
    for k, (spec, config) in enumerate(zip(specs, configs, strict=True)):
        if only is not None and not only(spec):
            continue
        path = root / "runs" / spec.folder
        label = f"[{k + 1}/{len(specs)}] {spec.folder}"
        t0 = time.perf_counter()
        seed = robustness if (spec.arm.name == study.robustness_arm and spec.replication == 0
                              ) else None
        try:
            status = _one(path, config, label, seed,
                          None if measure_descriptor(config) == measure else measure,
                          executor, workers, dict(executor_options or {}), say, reporter)
        except GameError as exc:
            say(f"{label}: failed: {one_line(exc)}")
            results.append(RunResult(spec, path, "failed", one_line(exc),
                                     time.perf_counter() - t0))
            continue
        except (KeyboardInterrupt, SystemExit):
            raise
        except Exception as exc:  # a plugin's bug: this run fails, the study goes on
            line = f"{type(exc).__name__}: {one_line(exc)}"
            say(f"{label}: failed: {line}")
            results.append(RunResult(spec, path, "failed", line, time.perf_counter() - t0))
            continue
        seconds = time.perf_counter() - t0
        if status == "ran":
            say(f"{label}: done in {seconds:.0f} s")
        results.append(RunResult(spec, path, status, None, seconds))
    return results


def measure_descriptor(config: RunConfig) -> tuple[str, dict[str, Any]]:
    """A run's descriptor as (name, options): the study's first run's is the one every run's
    tournament is also described with for the joint measures (:data:`MEASURE_TAG`)."""
    return (str(config.components["descriptor"]), dict(config.descriptor))


def _stored_settings(store: RunStore) -> dict[str, Any] | None:
    """A stored run's configuration resolved as this release resolves it (an option a
    plugin added since, with its default, is not a difference), or None when it no longer
    resolves."""
    try:
        return resolve(None, file=store.meta("config")).to_dict()
    except ConfigError:
        return None


def _one(path: Path, config: RunConfig, label: str, robustness_seed: int | None,
         measure: tuple[str, dict[str, Any]] | None, executor: str, workers: int | None,
         options: dict[str, Any], say: Callable[[str], None],
         reporter: Callable[[RunConfig], Any] | None) -> str:
    """Run, resume or skip one run, then analyse it (and with ``measure``, describe its
    tournament again with that descriptor); ``done`` or ``ran``."""
    exists = (path / FILENAME).exists()
    if exists:
        with RunStore.open(path, mode="read") as store:
            if _stored_settings(store) != config.to_dict():
                raise ConfigError(f"{path} holds a run of other settings than this study's "
                                  "(the study changed?); move it away to run it afresh")
            finished = store.meta_or("status", None) == "done"
            analysed = _analysed(store, robustness_seed) and _measured(store, measure)
        if finished and analysed:
            say(f"{label}: done")
            return "done"
    say(f"{label}: {'continuing' if exists else 'running'}")
    started = (start(executor=executor, workers=workers, executor_options=options,
                     resume=path) if exists else
               start(config.plugin, file=config.to_dict(), out=path, executor=executor,
                     workers=workers, executor_options=options))
    if not started.complete:
        assert started.store is not None
        display = reporter(started.config) if reporter is not None else None
        try:
            game = Game(started.config, started.store, executor=started.executor,
                        reporter=display, comps=started.comps)
            if display is not None:
                with display:
                    game.run()
            else:
                game.run()
        finally:
            started.store.close()
    with RunStore.open(path, command="game study run") as store:
        if not _analysed(store, robustness_seed):
            say(f"{label}: analysing (the intergenerational tournament"
                + (f", and again with duel seed {robustness_seed}" if robustness_seed is not None
                   else "") + ")")
            analyze(store, executor=executor, workers=workers,
                    robustness_seed=robustness_seed, executor_options=options)
        if not _measured(store, measure):
            assert measure is not None
            say(f"{label}: describing its tournament with the study's descriptor "
                f"{measure[0]!r} (the joint measures)")
            play(store, tag=MEASURE_TAG, descriptor=measure, executor=executor,
                 workers=workers, executor_options=options)
    return "ran"


def _measured(store: RunStore, measure: tuple[str, dict[str, Any]] | None) -> bool:
    """Whether the run needs no :data:`MEASURE_TAG` tournament, or has it complete."""
    if measure is None:
        return True
    a = stored(store)
    if a is None:
        return False
    try:
        load(store, MEASURE_TAG, *sides(store, sorted({*a.generations.red,
                                                        *a.generations.blue})))
    except (AnalysisError, StoreError, sqlite3.Error):
        return False
    return True


def _analysed(store: RunStore, robustness_seed: int | None) -> bool:
    """Whether the run's stored analysis is there (with the seed robustness asked for)."""
    found = stored(store)
    return found is not None and (robustness_seed is None or found.seed_robustness is not None)


def estimate(config: RunConfig) -> dict[str, int]:
    """A run's work for ``game study list``: ``evaluations`` (the search's budget over its
    generations) and ``analysis_duels`` (its intergenerational tournament: every task of an
    evolved Red generation against every task of an evolved Blue one); per-generation
    tournaments and bootstraps not counted."""
    steps = [s for s in schedule(config) if s.evolve]
    n_task = int(config.core["n_task"])
    red = sum(1 for s in steps if s.side == RED)
    blue = len(steps) - red
    return {"evaluations": sum(int(s.budget) for s in steps),
            "analysis_duels": (red * n_task) * (blue * n_task)}
