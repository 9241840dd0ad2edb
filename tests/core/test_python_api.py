"""The Python API as a notebook user meets it: game.run (the same run as `game run`), resume,
the DataFrames of a run (pandas extra), the stored or computed analysis as a long table, and
plot_archive's heat map; README's example runs as written."""

import json
import re
import sqlite3
import sys
from pathlib import Path

import game
import game.plots
import numpy as np
import pytest
from click.testing import CliRunner
from game import plugins
from game.cli import cli
from game.evaluation import Reporter
from game.testing import run_content

pd = pytest.importorskip("pandas")
pytest.importorskip("matplotlib")

README = Path(__file__).resolve().parents[2] / "README.md"
#: 3 tasks of 4 cells, 2 generations: generation 1 Red's, 2 Blue's
SETTINGS = {"n_gen": 2, "n_task": 3, "n_cell": 4, "budget": 60, "batch_size": 16,
            "domain.fields": 2, "descriptor.names": "margins"}
SETS = [f"--set={k}={v}" for k, v in SETTINGS.items()]


def cli_run(*args):
    result = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--executor", "serial",
                                      "--quiet", *args], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A finished 2-D blotto run made by game.run, shared by the read-only tests."""
    out = tmp_path_factory.mktemp("api") / "run"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        game.run("blotto", settings=SETTINGS, seed=1, out=out, executor="serial").close()
        plugins.reset()
    return out


def sql(directory, query):
    conn = sqlite3.connect(Path(directory) / "run.sqlite")
    try:
        return conn.execute(query).fetchall()
    finally:
        conn.close()


def test_readme_example_runs_as_written(tmp_path, monkeypatch, capsys):
    text = README.read_text()
    block = re.search(r"<!-- python-api-example -->\n```python\n(.*?)```", text, re.S)
    assert block, "README.md lost its python-api-example block"
    monkeypatch.chdir(tmp_path)
    exec(compile(block.group(1), "README.md", "exec"), {})
    assert (tmp_path / "runs" / "api" / "run.sqlite").is_file()
    assert (tmp_path / "archive.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "elo" in printed and "fitness" in printed


def test_game_run_stores_what_game_run_stores(tmp_path):
    store = game.run("blotto", settings=SETTINGS, seed=7, out=tmp_path / "api",
                     executor="serial")
    try:
        assert not store.writable  # the run finished: read-only
        api = run_content(store)
        api_config = store.meta("config")
    finally:
        store.close()
    cli_run(*SETS, "--seed", "7", "--out", str(tmp_path / "cli"))
    assert api == run_content(tmp_path / "cli")
    assert len(api["tournament"]) == 2 * 3 * 3  # one 3 x 3 tournament per generation
    cli_meta = dict(sql(tmp_path / "cli", "SELECT key, value FROM meta"))
    assert api_config == json.loads(cli_meta["config"])
    assert api_config["seed"] == 7 and api_config["domain"]["fields"] == 2
    api_meta = dict(sql(tmp_path / "api", "SELECT key, value FROM meta"))
    assert json.loads(api_meta["versions"]) == json.loads(cli_meta["versions"])
    assert {"game-core", "game-blotto", "python", "numpy"} <= set(
        json.loads(api_meta["versions"]))
    assert json.loads(api_meta["executor"]) == json.loads(cli_meta["executor"])


class StopAt(Reporter):
    """Ctrl-C in the middle of generation 2's search."""

    def start_search(self, generation, side, budget, capacity, done):
        self.generation = generation

    def update_search(self, evaluations, elites, invalid):
        if self.generation == 2 and evaluations >= 32:
            raise KeyboardInterrupt


def test_an_interrupted_run_resumes_through_game_run_to_the_same_store(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        game.run("blotto", settings=SETTINGS, seed=3, out=out, executor="serial",
                 reporter=StopAt())
    assert sql(out, "SELECT generation, phase FROM generations") == [
        (0, "done"), (1, "done"), (2, "search")]
    with game.run(resume=out, executor="serial") as store:
        resumed = run_content(store)
    with game.run("blotto", settings=SETTINGS, seed=3, out=tmp_path / "whole",
                  executor="serial") as store:
        assert resumed == run_content(store)
    with game.run(resume=out) as store:  # already complete: the store, nothing run
        assert run_content(store) == resumed


def test_bad_input_is_one_line_and_writes_nothing(tmp_path):
    with pytest.raises(game.ConfigError, match="^config key 'n_task' must be of type int"):
        game.run("blotto", settings={"n_task": "many"}, out=tmp_path / "x")
    with pytest.raises(game.ConfigError, match="unknown config key 'domian.fields'"):
        game.run("blotto", settings={"domian.fields": 2}, out=tmp_path / "x")
    with pytest.raises(game.ConfigError, match="resume continues a run with its stored"):
        game.run(resume=tmp_path, settings={"budget": 3})
    assert list(tmp_path.iterdir()) == []


def test_elites_frame_is_the_stored_elites(run_dir):
    with game.open_run(run_dir) as store:
        frame = game.elites_frame(store)
        rows = [(g, e) for g in (1, 2) for e in store.elites(g)]
        only_2 = game.elites_frame(store, generation=2)
    assert list(frame.columns) == ["generation", "side", "task", "cell", "solution_id",
                                   "fitness", "size", "b0", "b1"]
    counts = dict(sql(run_dir, "SELECT generation, COUNT(*) FROM elites GROUP BY 1"))
    assert frame.groupby("generation").size().to_dict() == counts
    assert all(n <= 3 * 4 for n in counts.values())  # n_task x n_cell at most
    assert len(frame) == len(rows) == sum(counts.values())
    assert frame.side.tolist() == ["red" if g == 1 else "blue" for g, _ in rows]
    for (g, e), row in zip(rows, frame.itertuples(index=False), strict=True):
        assert (row.generation, row.task, row.cell, row.solution_id, row.fitness, row.size) \
            == (g, e.task, e.cell, e.solution_id, e.fitness, e.size)
        assert np.array_equal(np.array([row.b0, row.b1], np.float32), e.behaviour)
    assert frame.b0.dtype == np.float32
    assert only_2.generation.unique().tolist() == [2] and len(only_2) == counts[2]


def test_tasks_and_duels_frames_are_the_stored_rows(run_dir):
    with game.open_run(run_dir) as store:
        tasks = game.tasks_frame(store)
        duels = game.duels_frame(store)
        stored_duels = {g: store.duels(g) for g in (1, 2)}
        with pytest.raises(game.AnalysisError, match="^generation 9 is not in the run; it "
                                                     "holds generations 0 to 2$"):
            game.duels_frame(store, generation=9)
    assert tasks[["generation", "side", "task", "solution_id"]].values.tolist() == [
        [g, side, i, sid] for g, side, i, sid in sql(
            run_dir, "SELECT t.generation, g.side, t.idx, t.solution_id FROM tasks t JOIN "
                     "generations g USING (generation) ORDER BY 1, 3")]
    assert tasks.groupby("generation").size().to_dict() == {0: 3, 1: 3, 2: 3}
    assert tasks.side.tolist() == ["blue"] * 3 + ["red"] * 3 + ["blue"] * 3
    assert tasks["size"].tolist() == [2.0] * 9  # blotto's size: the number of fields
    assert duels.groupby("generation").size().to_dict() == {1: 9, 2: 9}  # n_task x n_task
    flat = [d for g in (1, 2) for d in stored_duels[g]]
    assert duels.drop(columns="generation").values.tolist() == [
        [d.red_id, d.blue_id, d.fitness_red, d.fitness_blue, d.valid, d.reason] for d in flat]
    assert duels.valid.dtype == bool


def test_analysis_frame_is_the_analysis(run_dir, tmp_path):
    with game.open_run(run_dir) as store:
        with pytest.raises(game.AnalysisError, match=r"has no stored analysis: run `game "
                                                     r"analyze .*` first"):
            game.analysis_frame(store)  # never analysed behind the user's back
        assert store.meta_or("analysis", None) is None
    copy = tmp_path / "copy"
    copy.mkdir()
    (copy / "run.sqlite").write_bytes((run_dir / "run.sqlite").read_bytes())
    result = CliRunner().invoke(cli, ["analyze", str(copy), "--quiet"])
    assert result.exit_code == 0, result.output
    with game.open_run(copy) as store:
        frame = game.analysis_frame(store)
        analysis = game.analyze(store)  # computed again, read-only: the same numbers
    assert frame.equals(game.analysis_frame(analysis))
    assert list(frame.columns) == ["generation", "side", "measure", "value"]
    assert frame.measure.unique().tolist() == [
        "elo", "coverage", "qd_score", "coverage_cumulative", "qd_score_cumulative",
        "novelty", "size"]  # blotto reports no action counts: no complexity
    assert len(frame) == 7 * 2  # one Red (1) and one Blue (2) generation per measure
    for row in frame.itertuples(index=False):
        series = getattr(analysis, row.measure).of(row.side)
        assert row.value == series[row.generation]
        assert row.side == ("red" if row.generation == 1 else "blue")
    elo = frame[frame.measure == "elo"].set_index("side").value
    assert elo.red + elo.blue == pytest.approx(3000)  # mean 1500 over all tasks


def test_without_pandas_one_line_names_the_extra(run_dir, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` raises ImportError
    with game.open_run(run_dir) as store:
        for frame in (game.elites_frame, game.tasks_frame, game.duels_frame,
                      game.analysis_frame):
            with pytest.raises(game.GameError) as info:
                frame(store)
            assert str(info.value) == ("DataFrames of a run need pandas; install the pandas "
                                       "extra: pip install 'game-core[pandas]'")


def test_plot_archive_draws_the_2d_elites_heat_map(run_dir):
    import matplotlib
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    matplotlib.use("Agg")
    with game.open_run(run_dir) as store:
        elites = store.elites(2)
        ax = game.plot_archive(store)  # the last generation: Blue's 2
        given = Figure().subplots()
        assert game.plot_archive(store, generation=1, ax=given) is given
        with pytest.raises(game.AnalysisError, match="^generation 0 has no elites; "
                                                     "generations with elites: 1, 2$"):
            game.plot_archive(store, generation=0)
    assert isinstance(ax, Axes) and len(ax.images) == 1
    assert ax.get_title() == f"generation 2 (blue): {len(elites)} elites"
    image = ax.images[0].get_array()
    assert image.shape == (20, 20)
    b = np.stack([e.behaviour for e in elites]).astype(np.float64)
    lo, hi = b.min(axis=0), b.max(axis=0)
    cells = np.clip(((b - lo) / (hi - lo) * 20).astype(int), 0, 19)
    expected = {}
    for (i, j), e in zip(cells, elites, strict=True):
        expected[j, i] = max(expected.get((j, i), -np.inf), e.fitness)
    rows, cols = np.nonzero(~image.mask)
    filled = {(int(j), int(i)): image[j, i] for j, i in zip(rows, cols, strict=True)}
    assert filled == expected
    assert ax.images[0].get_extent() == [lo[0], hi[0], lo[1], hi[1]]


class Reversed:
    """A store whose elites come in reverse order."""

    def __init__(self, store):
        self.store = store

    def __getattr__(self, name):
        return getattr(self.store, name)

    def elites(self, generation):
        return self.store.elites(generation)[::-1]


def test_each_bin_holds_its_best_elite_whatever_their_order(run_dir):
    with game.open_run(run_dir) as store:
        elites = store.elites(1)
        for source in (store, Reversed(store)):
            one = game.plots.archive_grid(source, 1, bins=1)
            assert (one.side, one.plane, one.points) == ("red", "descriptor", len(elites))
            assert one.fitness.tolist() == [[max(e.fitness for e in elites)]]
            two = game.plots.archive_grid(source, 1, bins=2)
            b = np.stack([e.behaviour for e in elites]).astype(np.float64)
            mid = (b.min(axis=0) + b.max(axis=0)) / 2
            for j in (0, 1):
                for i in (0, 1):
                    here = [e.fitness for e, x in zip(elites, b, strict=True)
                            if (x[0] >= mid[0]) == bool(i) and (x[1] >= mid[1]) == bool(j)]
                    assert (two.fitness[j, i] == max(here)) if here else np.isnan(
                        two.fitness[j, i])
    assert {e.fitness for e in elites} == {0.5, 1.0}  # ties and a best: order matters


def test_plot_archive_of_a_6d_descriptor_uses_the_analysis_plane(tmp_path):
    settings = {**SETTINGS, "descriptor.names": ""}  # every feature: 3 x fields = 6
    with game.run("blotto", settings=settings, seed=1, out=tmp_path / "r",
                  executor="serial") as store:
        assert len(store.elites(2)[0].behaviour) == 6
        assert game.plot_archive(store).get_xlabel() == "elites' PC1"  # not analysed
        game.analyze(store)  # its points, in this connection (the store is read-only)
        ax = game.plot_archive(store)
        tasks = set(store.tasks(2))
        duels = [d for d in store.duels(2) + store.duels(1) if d.blue_id in tasks]
    assert ax.get_xlabel() == "tournament plane 1"
    # generation 2's 3 Blue tasks against the 3 Red tasks of the analysed tournament
    assert ax.get_title() == "generation 2 (blue): 9 duels"
    assert np.nanmax(ax.images[0].get_array()) == max(d.fitness_blue for d in duels)


def test_without_matplotlib_plot_archive_names_the_extra(run_dir, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with game.open_run(run_dir) as store, pytest.raises(game.GameError) as info:
        game.plot_archive(store)
    assert str(info.value) == ("plot_archive needs matplotlib; install the report extra: "
                               "pip install 'game-core[report]'")
