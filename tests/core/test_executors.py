"""Executors: order, chunking, worker setup, contract errors."""

import os

import numpy as np
import pytest
from game.executors import (
    EvaluationError,
    EvaluationJob,
    ProcessExecutor,
    SerialExecutor,
    split,
)
from game.model import Matchup, Outcome
from game.store import RunStore


class ThreadReport:
    """An evaluator that reports, per duel, its process id and its BLAS thread count."""

    phenotype = "number"
    features = {"pid": 1, "blas": 1}
    trajectory = ""
    n_steps = 1

    def evaluate(self, matchups):
        from threadpoolctl import threadpool_info

        blas = max((p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"),
                   default=1)
        return [Outcome(float(m.red), float(m.blue), features={"pid": os.getpid(), "blas": blas})
                for m in matchups]


class Short:
    phenotype = "number"

    def evaluate(self, matchups):
        return []


def test_split_keeps_order_and_sizes():
    items = list(range(10))
    chunks = split(items, 4)
    assert [x for c in chunks for x in c] == items
    assert len(chunks) == 4 and {len(c) for c in chunks} == {2, 3}
    assert split(items[:2], 8) == [[0], [1]]
    assert split([], 3) == []


@pytest.mark.slow
def test_process_executor_keeps_order_and_pins_one_blas_thread_per_worker():
    matchups = [Matchup(i, -i, 0) for i in range(40)]
    with ProcessExecutor(EvaluationJob(ThreadReport()), workers=2) as ex:
        outcomes = ex.map(matchups)
        again = ex.map(matchups[:3])
    assert [o.fitness_red for o in outcomes] == list(range(40))
    assert [o.fitness_red for o in again] == [0, 1, 2]
    pids = {o.features["pid"] for o in outcomes}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2
    assert {o.features["blas"] for o in outcomes} == {1}


def test_serial_executor_evaluates_in_process():
    outcomes = SerialExecutor(EvaluationJob(ThreadReport())).map([Matchup(3, 4, 0)])
    assert outcomes[0].features["pid"] == os.getpid()
    assert SerialExecutor(EvaluationJob(ThreadReport())).map([]) == []


def test_an_evaluator_that_loses_outcomes_is_an_error():
    with pytest.raises(EvaluationError, match="returned 0 outcomes for 2 matchups"):
        SerialExecutor(EvaluationJob(Short())).map([Matchup(1, 2, 0), Matchup(3, 4, 0)])


def test_job_attaches_frames_to_valid_outcomes_only():
    class Frames:
        trajectory = ""
        frame_shape = (4, 4, 3)

        def render(self, outcome, timesteps):
            return np.full((len(timesteps), 4, 4, 3), 7, np.uint8)

    class Mixed(ThreadReport):
        def evaluate(self, matchups):
            return [Outcome.invalid("boom"), *super().evaluate(matchups[1:])]

    out = EvaluationJob(Mixed(), Frames(), (1, 2))([Matchup(1, 2, 0), Matchup(3, 4, 0)])
    assert out[0].frames is None and not out[0].valid
    assert out[1].frames.shape == (2, 4, 4, 3)


# -- a broken evaluator or worker: one line naming the plugin and the contract it broke ------

import game_blotto  # noqa: E402
from click.testing import CliRunner  # noqa: E402
from game import hookimpl, plugins  # noqa: E402
from game.cli import cli  # noqa: E402

RUN = ["run", "--plugin", "blotto", "--quiet", "--set", "n_gen=1", "--set", "budget=32",
       "--set", "batch_size=16"]


class Raising(game_blotto.Duel):
    """Raises for a duel where Red puts over 60 % on the first field."""

    def evaluate(self, matchups):
        if any(m.red[0] > 0.6 for m in matchups):
            raise ValueError("too much on field 0")
        return super().evaluate(matchups)


class RaisingInvalid(Raising):
    raises_invalid = True


class Lossy(game_blotto.Duel):
    def evaluate(self, matchups):
        return super().evaluate(matchups)[1:]


class Wordy(game_blotto.Duel):
    def evaluate(self, matchups):
        return [Outcome("a lot", 1 - o.fitness_blue, features=o.features)
                for o in super().evaluate(matchups)]


class Forgetful(game_blotto.Duel):
    def evaluate(self, matchups):
        return [Outcome(o.fitness_red, o.fitness_blue, features={"allocations":
                                                                 o.features["allocations"]})
                for o in super().evaluate(matchups)]


class Stretched(game_blotto.Duel):
    def evaluate(self, matchups):
        return [Outcome(o.fitness_red, o.fitness_blue,
                        features={**o.features, "margins": np.zeros(2)})
                for o in super().evaluate(matchups)]


class Exiting(game_blotto.Duel):
    def evaluate(self, matchups):
        import sys

        sys.exit(4)


class Killed(game_blotto.Duel):
    """Dies like a worker the kernel's OOM killer picks (used with worker processes only)."""

    def evaluate(self, matchups):
        import signal

        os.kill(os.getpid(), signal.SIGKILL)


BROKEN = {"raising": Raising, "raising-invalid": RaisingInvalid, "lossy": Lossy,
          "wordy": Wordy, "forgetful": Forgetful, "stretched": Stretched, "exiting": Exiting,
          "killed": Killed}


@pytest.fixture
def broken():
    class P:
        @hookimpl
        def register_evaluators(register):
            for name, cls in BROKEN.items():
                register(name, cls, options={"fields": 5})

    plugins.register_plugin(P, "broken-plugin", "game-broken")
    yield
    plugins.unregister_plugin("broken-plugin")


def run_with(tmp_path, evaluator, *args):
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, [*RUN, "--set", f"components.evaluator={evaluator}",
                                      "--out", str(out), *args])
    return out, result


@pytest.mark.parametrize("evaluator, contract", [
    ("raising", "raised ValueError: too much on field 0 at core/test_executors.py:"),
    ("raising", " in evaluate while playing 16 duels; an evaluator returns "
                "Outcome.invalid(reason) for a duel it cannot play"),
    ("lossy", "returned 15 outcomes for 16 matchups"),
    ("wordy", "returned a non-numeric fitness_red 'a lot' (a str; duel 0 of the batch)"),
    ("forgetful", "returned a valid outcome without feature 'margins', which it declares in "
                  "Evaluator.features"),
    ("stretched", "returned feature 'margins' with 2 values, but declares 5"),
    ("exiting", "called sys.exit(4) while playing duels; a plugin must never end the process"),
])
def test_a_broken_evaluator_ends_the_run_in_one_line_naming_the_plugin(tmp_path, broken,
                                                                      evaluator, contract):
    out, result = run_with(tmp_path, evaluator, "--executor", "serial")
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    assert lines[0].startswith(f"Error: evaluator {evaluator!r} (game-broken) "), lines[0]
    assert contract in lines[0]
    assert "it will happen again, on resume too, until the plugin is fixed" in lines[0]
    assert f"once the plugin is fixed, continue it with `game run --resume {out}" in lines[0]


@pytest.mark.slow
def test_a_worker_process_reports_a_broken_evaluator_in_one_line_not_a_traceback(tmp_path,
                                                                                 broken):
    _, result = run_with(tmp_path, "raising", "--executor", "process", "--workers", "2")
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "Error: evaluator 'raising' (game-broken) raised ValueError: too much on field 0"), \
        result.output


@pytest.mark.slow
def test_a_killed_worker_process_ends_the_run_in_one_line_with_the_resume_hint(tmp_path,
                                                                               broken):
    out, result = run_with(tmp_path, "killed", "--executor", "process", "--workers", "2")
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    assert lines[0].startswith("Error: a worker process died while evaluator 'killed' "
                               "(game-broken) played a batch (killed by a signal"), lines[0]
    assert f"continue it with `game run --resume {out} --executor process`" in lines[0]


def test_an_evaluator_that_raises_invalid_turns_the_raising_duels_into_invalid_outcomes(
        tmp_path, broken):
    out, result = run_with(tmp_path, "raising-invalid", "--executor", "serial",
                           "--set", "budget=200")
    assert result.exit_code == 0, result.output
    store = RunStore.open(out)
    try:
        row = store.generation_rows()[1]
        elite_ids = {e.solution_id for e in store.elites(1)}
        genomes = [store.solution(sid).genome for sid in elite_ids]
    finally:
        store.close()
    assert row.evaluations == 200 and row.invalid > 0
    assert row.summary["invalid_reasons"] == {
        "evaluator raised ValueError: too much on field 0": row.invalid}
    # the duels that did not raise were played as in a batch: the elites are all valid ones
    assert genomes and all(g[0] <= 0.6 for g in genomes)


def test_os_exit_in_a_serial_run_ends_in_one_line_not_a_silent_exit(tmp_path):
    import subprocess
    import sys

    script = (
        "import os, sys, game_blotto\n"
        "from game import hookimpl, plugins\n"
        "from game.cli import cli\n"
        "class Bail(game_blotto.Duel):\n"
        "    def evaluate(self, matchups):\n"
        "        os._exit(3)\n"
        "class P:\n"
        "    @hookimpl\n"
        "    def register_evaluators(register):\n"
        "        register('bail', Bail, options={'fields': 5})\n"
        "plugins.register_plugin(P, 'bail-plugin', 'game-bail')\n"
        "cli(sys.argv[1:])\n"
    )
    out = tmp_path / "run"
    env = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
    done = subprocess.run([sys.executable, "-c", script, *RUN, "--executor", "serial",
                           "--set", "components.evaluator=bail", "--out", str(out)],
                          env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 1, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("Error: evaluator 'bail' (game-bail) called os._exit(3) while "
                               "playing duels"), lines[0]
    assert f"game run --resume {out}" in lines[0]


def test_pools_are_sized_by_the_cores_this_process_may_use(monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 64)
    with ProcessExecutor(EvaluationJob(ThreadReport())) as ex:
        assert ex.workers == 1


def test_a_dask_option_with_another_executor_is_one_line_naming_the_flag(tmp_path):
    out = tmp_path / "never"
    result = CliRunner().invoke(cli, [*RUN, "--executor", "process", "--scheduler-timeout", "3",
                                      "--out", str(out)])
    assert result.exit_code == 2
    assert result.output.startswith(
        "Error: executor 'process' does not take --scheduler-timeout ("), result.output
    assert len(result.output.strip().splitlines()) == 1 and not out.exists()
