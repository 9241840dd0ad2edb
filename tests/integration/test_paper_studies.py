"""Each of the paper's studies end to end at smoke scale: run, one run killed inside its
search, rerun (which resumes it), report; ``findings.json`` follows the schema, every figure
is there as PNG and SVG and non-empty, every table as CSV, and no section failed."""

import json

import pytest
from click.testing import CliRunner
from game import plugins
from game.cli import cli
from game.search import GenerationSearch
from game.studies.report import FINDINGS_SCHEMA

#: study -> (the plugins it loads, the findings its report must hold: the core sections' and
#: the domain's own, by id or id prefix)
STUDIES = {
    "parabellum-variants": ("game-parabellum,game-clip", {
        "runs", "elo.top", "coverage.final", "measures.size", "measures.complexity",
        "measures.novelty", "seed_robustness", "generations", "atomic_usage", "arms_race"}),
    "wrestling-variants": ("game-wrestling,game-clip", {
        "runs", "elo.top", "coverage.final", "measures.elo", "generations", "velocity", "lineage",
        "speciation", "frames"}),
    # GAME against ME is compared on re-binned archives (ME has one task: no joint top 10)
    "hearthbreaker-game-vs-me": ("game-hearthbreaker", {
        "runs", "measures.elo", "seed_robustness", "table2", "rebinned", "minions"}),
}


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(STUDIES))
def test_a_study_runs_resumes_and_reports_at_smoke_scale(name, tmp_path, monkeypatch):
    load, wanted = STUDIES[name]
    monkeypatch.setenv("GAME_LOAD_PLUGINS", load)
    plugins.reset()
    root = tmp_path / "study"
    original = GenerationSearch._checkpoint
    state: dict = {"killed": None, "checkpoints": 0}

    def checkpoint_then_die(self):
        original(self)
        state["checkpoints"] += 1
        # the second run of the study dies at its first checkpoint inside a search
        folder = self.ctx.store.path.parent.name
        if state["killed"] is None and state.setdefault("first", folder) != folder:
            state["killed"] = folder
            raise KeyboardInterrupt

    monkeypatch.setattr(GenerationSearch, "_checkpoint", checkpoint_then_die)
    first = invoke("study", "run", name, "--scale", "smoke", "--out", root, "--executor",
                   "serial", "--quiet")
    monkeypatch.undo()
    monkeypatch.setenv("GAME_LOAD_PLUGINS", load)
    assert first.exit_code == 130, first.output
    assert state["killed"], "no run checkpointed inside its search: smoke too small to kill"
    again = invoke("study", "run", name, "--scale", "smoke", "--out", root, "--executor",
                   "serial", "--quiet")
    assert again.exit_code == 0, again.output
    assert f"{state['killed']}: continuing" in again.output
    report = invoke("study", "report", root, "--executor", "serial", "--quiet")
    assert report.exit_code == 0, report.output
    folder = root / "report"
    findings = json.loads((folder / "findings.json").read_text())
    assert set(findings) == set(FINDINGS_SCHEMA["top"])
    assert findings["errors"] == {}, findings["errors"]
    assert all(r["status"] == "done" for r in findings["runs"])
    for f in findings["findings"].values():
        assert set(f) == set(FINDINGS_SCHEMA["finding"]) and f["paper"]
    ids = set(findings["findings"])
    for prefix in wanted:  # each section's findings, under its own ids
        assert any(i == prefix or i.startswith(prefix + ".") for i in ids), (prefix, ids)
    page = (folder / "index.html").read_text()
    assert "This section failed" not in page
    pngs = sorted(folder.glob("*.png"))
    assert len(pngs) >= 5
    for png in pngs:
        assert png.stat().st_size > 1000, png.name
        assert png.with_suffix(".svg").stat().st_size > 1000, png.name
    assert len(list(folder.glob("*.csv"))) >= 4
    plugins.reset()
