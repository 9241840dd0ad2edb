"""What the single-run report gives the studies (issue #13): every figure also as SVG and its
numbers as CSV, replications drawn per variant as the median and min-max band, significance
stars, the Red-generation x Blue-generation score heat map, and sections from plugins."""

import csv
import json
import re
import sqlite3
import subprocess
import sys

import attrs
import numpy as np
import pytest
from game import hookimpl, plugins
from game.analysis import analyze
from game.analysis.report import MANIFEST, Section, build_report
from game.analysis.report import compare as report_compare
from game.analysis.report import curves as report_curves
from game.analysis.report.context import Variant
from game.analysis.report.page import Written
from game.analysis.results import MannWhitney, Sides
from game.store import RunStore
from game.studies.stats import stars
from game.testing import make_run


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two seeds of one blotto configuration (a variant of two replications) and one run of
    another budget (a second variant); four generations, so that each side has two."""
    root = tmp_path_factory.mktemp("figures")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        for name, settings in {"s0": {"seed": 0}, "s1": {"seed": 1},
                               "big": {"seed": 0, "budget": 48}}.items():
            store = make_run(root / name, "blotto", **{"n_gen": 4, "budget": 40,
                                                       "batch_size": 8, **settings})
            analyze(store)
            store.close()
        plugins.reset()
    return root


def report(runs, out, *names, videos=0):
    stores = [RunStore.open(runs / n, mode="read") for n in names]
    try:
        return build_report(stores[0], out, compare=stores[1:], videos=videos)
    finally:
        for s in stores:
            s.close()


def read_csv(path):
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def section(raw, anchor):
    match = re.search(rf'<section id="{anchor}">(.*?)</section>', raw, re.S)
    assert match, f"no section {anchor}"
    return match.group(1)


@pytest.fixture(scope="module")
def single(runs, tmp_path_factory):
    """The report of s0 alone: (folder, raw html, stored analysis JSON)."""
    out = tmp_path_factory.mktemp("single")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        page = report(runs, out, "s0", videos=1)
        plugins.reset()
    store = RunStore.open(runs / "s0", mode="read")
    analysis = store.meta("analysis")
    store.close()
    return out, page.read_text(), analysis


# -- SVG and CSV beside each PNG ------------------------------------------------------------

def test_every_figure_has_its_svg_and_csv_linked_under_it(single):
    out, raw, _ = single
    figures = re.findall(r'<img class="plot" src="([^"]+)\.png"', raw)
    assert set(figures) == {"elo", "generations", "coverage", "novelty", "pca", "lineage"}
    listed = json.loads((out / MANIFEST).read_text())["files"]
    for stem in figures:
        links = re.search(rf'src="{stem}\.png"[^>]*><p class="files">(.*?)</p>', raw).group(1)
        assert re.findall(r'href="([^"]+)"', links) == [f"{stem}.png", f"{stem}.svg",
                                                        f"{stem}.csv"]
        svg = (out / f"{stem}.svg").read_text()
        assert svg.lstrip().startswith("<?xml") and "<svg" in svg and len(svg) > 1000
        assert len(read_csv(out / f"{stem}.csv")) > 0
        assert {f"{stem}.png", f"{stem}.svg", f"{stem}.csv"} <= set(listed)
    # the stills of the duels are frames, not figures: no SVG of them
    assert (out / "duel-1-end.png").exists() and not (out / "duel-1-end.svg").exists()


def test_the_curves_csv_rows_are_the_analysis_values(single):
    out, _, analysis = single
    rows = read_csv(out / "elo.csv")
    assert list(rows[0]) == ["run", "side", "generation", "mean Elo"]
    got = {(r["side"], r["generation"]): float(r["mean Elo"]) for r in rows}
    assert {r["run"] for r in rows} == {"s0"}
    want = {(side, g): v for side in ("red", "blue") for g, v in analysis["elo"][side].items()}
    assert got == want  # every generation of both sides, to the last digit
    rows = read_csv(out / "coverage.csv")
    for column, key in [("coverage", "coverage"), ("QD-score", "qd_score"),
                        ("cumulative coverage", "coverage_cumulative"),
                        ("cumulative QD-score", "qd_score_cumulative")]:
        assert {(r["side"], r["generation"]): float(r[column]) for r in rows} == {
            (side, g): v for side in ("red", "blue") for g, v in analysis[key][side].items()}
    rows = read_csv(out / "novelty.csv")
    assert {(r["side"], r["generation"]): float(r["solution size"]) for r in rows} == {
        (side, g): v for side in ("red", "blue") for g, v in analysis["size"][side].items()}


def test_the_scatter_csv_is_its_points(single, runs):
    out, _, _ = single
    conn = sqlite3.connect(runs / "s0" / "run.sqlite")
    stored = {(r, b): (x, y, fr, fb) for r, b, x, y, fr, fb in conn.execute(
        "SELECT p.red_id, p.blue_id, p.x, p.y, d.fitness_red, d.fitness_blue FROM "
        "analysis_points p JOIN analysis_duels d USING (tag, red_id, blue_id) "
        "WHERE tag = 'main'")}
    conn.close()
    rows = read_csv(out / "pca.csv")
    got = {(int(r["red_id"]), int(r["blue_id"])): (float(r["x"]), float(r["y"]),
                                                    float(r["fitness_red"]),
                                                    float(r["fitness_blue"])) for r in rows}
    assert len(rows) == len(stored) > 0 and got == stored


def test_a_later_report_removes_the_svg_and_csv_files_it_wrote_and_only_those(runs, tmp_path):
    out = tmp_path / "site"
    out.mkdir()
    mine = {"mine.svg": "<svg/>", "data.csv": "a,b\n", "elo.csv.bak": "x"}
    for name, text in mine.items():
        (out / name).write_text(text)
    report(runs, out, "s0", "s1")
    assert (out / "compare-elo.svg").exists() and (out / "elo-variants.csv").exists()
    report(runs, out, "s0")  # no comparison now: its files go
    for name in ("compare-elo.png", "compare-elo.svg", "compare-elo.csv", "elo-variants.csv"):
        assert not (out / name).exists(), name
    for name, text in mine.items():
        assert (out / name).read_text() == text
    listed = json.loads((out / MANIFEST).read_text())["files"]
    assert "elo.svg" in listed and "elo.csv" in listed and not set(mine) & set(listed)


# -- replications grouped by variant --------------------------------------------------------

@attrs.frozen
class Toy:
    m: Sides


def toy(red, blue=None):
    return Toy(Sides(red, blue if blue is not None else {}))


def plotted(monkeypatch, tmp_path, analyses, names, variants):
    """The figure measure_plot draws (one measure ``m``) and the folder it writes into."""
    figures = {}

    def keep(fig, written, name):
        figures[name] = fig
        return name

    monkeypatch.setattr(report_curves, "save", keep)
    written = Written(tmp_path)
    curve = report_curves.Curve("m", lambda a: a.m)
    report_curves.measure_plot(written, "m.png", analyses, names, [curve], variants)
    return figures["m.png"], written, curve


def test_replications_are_drawn_as_the_median_and_the_min_max_band(monkeypatch, tmp_path):
    # variant A: three replications (the third has no generation 3); B: one run
    analyses = [toy({1: 1.0, 3: 3.0}), toy({1: 4.0, 3: 9.0}), toy({1: 2.0}), toy({1: 5.0, 3: 7.0})]
    variants = [Variant("A", (0, 1, 2)), Variant("B", (3,))]
    fig, written, curve = plotted(monkeypatch, tmp_path, analyses, list("pqrs"), variants)
    red = fig.axes[0]
    lines = {line.get_label(): (list(line.get_xdata()), list(line.get_ydata()))
             for line in red.get_lines()}
    assert lines == {"A (n=3)": ([1, 3], [2.0, 6.0]), "B (n=1)": ([1, 3], [5.0, 7.0])}
    band = red.collections[0].get_paths()[0].vertices  # A's shaded area: min to max
    assert {(1.0, 1.0), (3.0, 3.0), (3.0, 9.0), (1.0, 4.0)} <= set(map(tuple, band))
    report_curves.band_csv(written, "m-variants.csv", analyses, [curve], variants)
    rows = read_csv(tmp_path / "m-variants.csv")
    a = {r["generation"]: (float(r["median"]), float(r["min"]), float(r["max"]), r["runs"])
         for r in rows if r["variant"] == "A" and r["side"] == "red"}
    assert a == {"1": (2.0, 1.0, 4.0, "3"), "3": (6.0, 3.0, 9.0, "2")}


def test_without_replications_each_run_is_a_line(monkeypatch, tmp_path):
    analyses = [toy({1: 1.0, 3: 3.0}), toy({1: 4.0, 3: 9.0})]
    variants = [Variant("A", (0,)), Variant("B", (1,))]
    fig, _, _ = plotted(monkeypatch, tmp_path, analyses, ["p", "q"], variants)
    lines = {line.get_label(): list(line.get_ydata()) for line in fig.axes[0].get_lines()}
    assert lines == {"p": [1.0, 3.0], "q": [4.0, 9.0]} and not fig.axes[0].collections


def test_a_compared_report_groups_the_seeds_of_a_variant(runs, tmp_path):
    out = tmp_path / "site"
    raw = report(runs, out, "s0", "s1", "big").read_text()
    rows = read_csv(out / "elo.csv")
    assert {(r["run"], r["variant"]) for r in rows} == {
        ("s0", "budget=40"), ("s1", "budget=40"), ("big", "budget=48")}
    bands = read_csv(out / "elo-variants.csv")
    elo = {}
    for name in ("s0", "s1"):
        store = RunStore.open(runs / name, mode="read")
        elo[name] = store.meta("analysis")["elo"]
        store.close()
    for r in bands:
        if r["variant"] == "budget=40":
            values = [elo[n][r["side"]][r["generation"]] for n in ("s0", "s1")]
            assert float(r["median"]) == pytest.approx(np.median(values))
            assert (float(r["min"]), float(r["max"])) == (min(values), max(values))
    assert "the line is the median of its runs" in section(raw, "elo")
    assert "median of its runs, shaded between their min and max" in section(raw, "compare")


# -- significance stars ---------------------------------------------------------------------

def test_stars_at_the_boundaries():
    assert [stars(p) for p in (0.0009, 0.001, 0.0099, 0.01, 0.049, 0.05, 1.0)] == [
        "***", "**", "**", "*", "*", "ns", "ns"]


def test_the_tests_table_shows_stars_of_the_corrected_p(runs, tmp_path, monkeypatch):
    real = report_compare.compare
    corrected = (0.0009, 0.001, 0.05)

    def crafted(*args, **kwargs):  # the real round-robin, with tests of chosen p-values
        result = real(*args, **kwargs)
        return attrs.evolve(result, mann_whitney=tuple(
            MannWhitney("A", f"B{k}", 1.0, 0.0001, p) for k, p in enumerate(corrected)))

    monkeypatch.setattr(report_compare, "compare", crafted)
    raw = report(runs, tmp_path / "site", "s0", "big").read_text()
    cmp = section(raw, "compare")
    marks = re.findall(r"<tr><td>A</td><td>B\d</td>(?:<td>[^<]*</td>){3}<td>([^<]*)</td></tr>",
                       cmp)
    assert marks == ["***", "**", "ns"]
    assert ("* = p &lt; 0.05, ** = p &lt; 0.01, *** = p &lt; 0.001, and ns = not "
            "significant") in cmp


# -- the Red-generation x Blue-generation heat map ------------------------------------------

def test_a_cell_is_the_mean_red_score_of_its_generations_duels(runs, tmp_path):
    """Red generation 1's tasks against Blue generation 2's, rigged: the first Red task wins
    every field (Red's score 1, blotto's score being the share of fields Red won), the others
    none (0), and one of the first task's duels is invalid (left out): the mean is
    (n - 1) / (n * n - 1) = 1 / (n + 1)."""
    crafted = tmp_path / "run"
    crafted.mkdir()
    for f in (runs / "s0").iterdir():
        if f.name.startswith("run.sqlite"):
            (crafted / f.name).write_bytes(f.read_bytes())
    store = RunStore.open(crafted, mode="read")
    red, blue = store.tasks(1), store.tasks(2)
    store.close()
    n = len(red)
    conn = sqlite3.connect(crafted / "run.sqlite")
    with conn:
        for r in red:
            for b in blue:
                conn.execute("UPDATE analysis_duels SET fitness_red = ?, valid = ? WHERE "
                             "tag = 'main' AND red_id = ? AND blue_id = ?",
                             (1.0 if r == red[0] else 0.0,
                              0 if (r, b) == (red[0], blue[0]) else 1, r, b))
    conn.close()
    out = tmp_path / "site"
    raw = report(crafted, out, ".").read_text()
    rows = {(r["red_generation"], r["blue_generation"]): r
            for r in read_csv(out / "generations.csv")}
    assert set(rows) == {("1", "2"), ("1", "4"), ("3", "2"), ("3", "4")}
    cell = rows["1", "2"]
    assert float(cell["mean_red_score"]) == pytest.approx(1 / (n + 1))
    assert (cell["valid_duels"], cell["duels"]) == (str(n * n - 1), str(n * n))
    # the other cells: the untouched duels' Red fitness, averaged
    conn = sqlite3.connect(crafted / "run.sqlite")
    store = RunStore.open(crafted, mode="read")
    r3, b4 = store.tasks(3), store.tasks(4)
    store.close()
    want = np.mean([conn.execute("SELECT fitness_red FROM analysis_duels WHERE tag = 'main' "
                                 "AND red_id = ? AND blue_id = ? AND valid = 1",
                                 (r, b)).fetchone()[0] for r in r3 for b in b4])
    conn.close()
    assert float(rows["3", "4"]["mean_red_score"]) == pytest.approx(want)
    html = section(raw, "generations")
    assert f"<td>{1 / (n + 1):.3f}</td>" in html and "1 invalid duel left out" in html


def test_the_heat_map_is_a_section_after_elo(single):
    _, raw, _ = single
    anchors = re.findall(r'<section id="([^"]+)">', raw)
    assert anchors[anchors.index("elo") + 1] == "generations"


# -- sections of plugins --------------------------------------------------------------------

class SectionsPlugin:
    @hookimpl
    def register_report_sections(register):
        def toy_section(ctx):
            return Section("toy", "Toy", f"<p>{len(ctx.runs)} runs, toy</p>")

        def broken_section(ctx):
            raise ValueError("no such atomic\nin this run")

        register("zz-toy", toy_section, help="a toy section")
        register("aa-broken", broken_section)
        register("mm-nothing", lambda ctx: None)


@pytest.fixture
def sections_plugin():
    plugins.register_plugin(SectionsPlugin, "report-sections-tests", "game-toy-sections")
    yield
    plugins.unregister_plugin("report-sections-tests")


def test_plugin_sections_follow_the_core_ones_and_a_failing_one_is_a_note(runs, tmp_path,
                                                                          sections_plugin):
    out = tmp_path / "site"
    raw = report(runs, out, "s0").read_text()
    anchors = re.findall(r'<section id="([^"]+)"><h2>([^<]+)</h2>', raw)
    assert anchors[-3:] == [("duels", "Duels"), ("plugin-aa-broken", "aa-broken"),
                            ("toy", "Toy")]  # name order; the one with nothing is left out
    assert "<p>1 runs, toy</p>" in raw
    assert ("The report section &#x27;aa-broken&#x27; (game-toy-sections) failed: "
            "ValueError: no such atomic in this run") in section(raw, "plugin-aa-broken")
    assert json.loads((out / MANIFEST).read_text())["files"]  # the rest was written


def test_without_the_plugin_its_sections_are_gone(runs, tmp_path):
    raw = report(runs, tmp_path / "site", "s0").read_text()
    assert 'id="toy"' not in raw and "aa-broken" not in raw


# -- the layers ---------------------------------------------------------------------------

@pytest.mark.parametrize("first", ["game.analysis.report", "game.studies",
                                   "game.analysis.report.curves", "game.studies.stats"])
def test_the_report_and_the_studies_import_in_either_order(first):
    """The report's sections import game.studies.stats, whose package imports the report's
    page and plots: neither may import game.studies (a cycle through the package)."""
    code = f"import {first}, game.analysis.report, game.studies"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
