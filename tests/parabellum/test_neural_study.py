"""The study parabellum-bt-vs-neural end to end at smoke scale: run, report, findings."""

import json

from click.testing import CliRunner
from game import plugins
from game.cli import cli
from game.store import RunStore


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_the_study_runs_and_reports_trees_against_networks(tmp_path, monkeypatch):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "game-parabellum")
    plugins.reset()
    try:
        root = tmp_path / "study"
        ran = invoke("study", "run", "parabellum-bt-vs-neural", "--scale", "smoke", "--out",
                     root, "--executor", "serial", "--quiet")
        assert ran.exit_code == 0, ran.output
        report = invoke("study", "report", root, "--executor", "serial", "--quiet")
        assert report.exit_code == 0, report.output
    finally:
        plugins.reset()
    findings = json.loads((root / "report" / "findings.json").read_text())
    assert findings["errors"] == {}
    assert [(r["arm"], r["status"]) for r in findings["runs"]] == [("neural", "done"),
                                                                   ("bt", "done")]
    # the two runs' settings differ only in the controller
    configs = {}
    for arm in ("neural", "bt"):
        store = RunStore.open(root / "runs" / f"{arm}--seed-0")
        configs[arm] = store.meta("config")
        store.close()
    assert configs["neural"]["domain"].pop("controller") == "neural"
    assert configs["bt"]["domain"].pop("controller") == "bt"
    assert configs["neural"] == configs["bt"]
    ids = set(findings["findings"])
    assert {"runs", "elo.top", "coverage.final", "measures.elo", "measures.size",
            "measures.novelty", "generations", "bt_vs_neural"} <= ids
    # a study beyond the paper: the core sections cite the paper's measure, not its claim
    for fid in ("elo.top", "coverage.final"):
        assert findings["findings"][fid]["claim"] == ""
        assert findings["findings"][fid]["paper"].startswith("not in the paper")
    elo = findings["findings"]["elo.top"]["values"]["all"]
    assert set(elo["elo"]) == {"neural", "bt"} and elo["invalid"] == 0
    # top 2 per side and run, 2 runs: every one of 4 Red picks met every one of 4 Blue picks
    assert elo["duels"] == 16
    head = findings["findings"]["bt_vs_neural"]["values"]["all"]
    # trees met networks: each (Red arm, Blue arm) block is 2 x 2 valid duels, scores in [0, 1]
    for a in ("neural", "bt"):
        for b in ("neural", "bt"):
            block = head["scores"][f"{a}_red_vs_{b}_blue"]
            assert block["duels"] == 4 and 0.0 <= block["mean_red_score"] <= 1.0
    assert head["invalid"] == 0 and set(head["median_elo"]) == {"neural", "bt"}
    page = (root / "report" / "index.html").read_text()
    assert "This section failed" not in page and "Trees against networks" in page
