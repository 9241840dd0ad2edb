"""A run store made by the previous release (game-core 0.1.0, schema 2) still resumes.

``tests/data/release-0.1.0`` holds two stores that release wrote for the blotto example
(``--seed 5 --set n_gen=3 budget=120 batch_size=16 checkpoint_every=32``): one killed inside
generation 2's search after a checkpoint with inserts, and the same run never interrupted.
Resuming the first with today's code must end exactly as the second: the schema, the JSON
checkpoint and the insert log are a format we keep, not an implementation detail.
"""

import shutil
from pathlib import Path

from click.testing import CliRunner
from game.cli import cli
from game.testing import run_content

DATA = Path(__file__).resolve().parent.parent / "data" / "release-0.1.0"


def test_a_store_killed_by_the_previous_release_resumes_to_its_uninterrupted_result(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(DATA / "killed" / "run.sqlite", run / "run.sqlite")
    before = run_content(run)
    assert [g[2] for g in before["generations"]] == ["done", "done", "search"]

    result = CliRunner().invoke(cli, ["run", "--resume", str(run), "--executor", "serial",
                                      "--quiet"])

    assert result.exit_code == 0, result.output
    reference = shutil.copytree(DATA / "uninterrupted", tmp_path / "reference")
    assert run_content(run) == run_content(reference)
