"""Descriptor bounds and labels: what a behaviour outside them makes of its duel, the checks
when a run's components are built, ``--raw-units`` binning within them, the report's axes.

A toy 2-D descriptor on blotto (two fields): ``scale`` times Red's and Blue's share of the
first field, declared in [0, 5] x [0, 5] with the labels "red share", "blue share".
"""

import json
import sqlite3

import numpy as np
import pytest
from click.testing import CliRunner
from game import Descriptor, hookimpl, plugins
from game.analysis import analyze
from game.analysis.measures import side_measures
from game.analysis.points import tournament_points, within_bounds
from game.analysis.report import archive as archive_report
from game.analysis.report import pca as pca_report
from game.analysis.report.context import ReportContext, RunAnalysis
from game.analysis.results import Grid, Sides
from game.analysis.tournament import AnalysisError, Tournament
from game.cli import cli
from game.config import ConfigError, build, resolve
from game.store import RunStore
from game.testing import make_run

BOUNDS = ((0.0, 5.0), (0.0, 5.0))
LABELS = ("red share", "blue share")


class Toy(Descriptor):
    """``scale`` x (Red's share of field 1, Blue's share of field 1), declared in [0, 5]²."""

    metric = "euclidean"
    needs = frozenset({"allocations"})
    dim = 2

    def __init__(self, scale: float = 5.0, policy: str = "invalid", n_bounds: int = 2,
                 n_labels: int = 2, low: float = 0.0, open_below: bool = False):
        self.scale = scale
        self.out_of_bounds = policy
        self.bounds = ((-np.inf if open_below else low, 5.0),) * n_bounds
        self.labels = None if n_labels == 0 else (LABELS * 2)[:n_labels]

    def describe(self, outcomes, frames):
        rows = [np.asarray(o.features["allocations"], np.float32)[[0, 2]] * self.scale
                for o in outcomes]
        return np.asarray(rows, np.float32).reshape(len(rows), 2)


class ToyPlugin:
    @hookimpl
    def register_descriptors(register):
        register("toy", Toy, options={"scale": 5.0, "policy": "invalid", "n_bounds": 2,
                                      "n_labels": 2, "low": 0.0, "open_below": False})


@pytest.fixture(autouse=True)
def toy():
    plugins.register_plugin(ToyPlugin, "toy-plugin")
    yield
    plugins.unregister_plugin("toy-plugin")


def toy_settings(**descriptor):
    return {"n_gen": 2, "budget": 60, "batch_size": 16, "domain": {"fields": 2},
            "components": {"descriptor": "toy"}, "descriptor": descriptor}


def run_toy(path, **descriptor):
    return make_run(path, "blotto", **toy_settings(**descriptor))


# -- binning within the bounds -------------------------------------------------------------

def test_raw_units_bin_hand_placed_points_within_the_bounds():
    # 2 Red x 2 Blue tasks, one generation each; Red's points in [0, 5]², cells of side
    # 0.2 of each axis' span = 1 raw unit: 5 x 5 = 25 cells
    t = Tournament(tag="t", red_ids=np.array([0, 1]), blue_ids=np.array([2, 3]),
                   red_gens={1: np.array([0, 1])}, blue_gens={2: np.array([0, 1])},
                   valid=np.ones((2, 2), bool), fitness_red=np.zeros((2, 2)),
                   fitness_blue=np.zeros((2, 2)), features=np.empty((2, 2), object))
    raw = np.array([[[0.5, 0.5], [0.9, 0.1]],    # both in cell (0, 0)
                    [[4.99, 5.0], [4.5, 2.7]]])  # cells (4, 4) (5 is the last cell's), (4, 2)
    points = within_bounds(raw, np.array(BOUNDS))
    np.testing.assert_allclose(points[1], [[0.998, 1.0], [0.9, 0.54]])
    s = np.array([[0.2, 0.6], [1.0, 0.4]])
    out = side_measures(t, s, Sides(points, points), Grid(bin_size=0.2, plane="raw"))
    # Red's elites: cell (0, 0) max(0.2, 0.6), (4, 4) 1.0, (4, 2) 0.4
    assert out.coverage.red[1] == pytest.approx(3 / 25)
    assert out.qd_score.red[1] == pytest.approx((0.6 + 1.0 + 0.4) / 25)
    # a point on the high bound is in the last cell: with (4.6, 4.6) beside it, one cell
    raw[1, 1] = (4.6, 4.6)
    out = side_measures(t, s, Sides(*[within_bounds(raw, np.array(BOUNDS))] * 2),
                        Grid(bin_size=0.2, plane="raw"))
    assert out.coverage.red[1] == pytest.approx(2 / 25)


def test_analyze_raw_units_bins_the_toy_descriptor_within_0_5(tmp_path):
    store = run_toy(tmp_path / "run")
    store.close()
    out = CliRunner().invoke(cli, ["analyze", str(tmp_path / "run"), "--raw-units",
                                   "--bin-size", "0.2", "--json", "--quiet"])
    assert out.exit_code == 0, out.output
    result = json.loads(out.output)
    assert result["grid"] == {"bin_size": 0.2, "plane": "raw"}
    store = RunStore.open(tmp_path / "run")
    points = tournament_points(store, "red")
    behaviour = {(int(r), int(b)): v for r, b, v in
                 store.conn.execute("SELECT red_id, blue_id, behaviour FROM tournament")}
    raw = np.array([store._unblob(behaviour[int(r), int(b)])
                    for r, b in zip(points.red_id, points.blue_id, strict=True)])
    assert raw.max() > 1  # the toy's values do pass 1: a [0, 1] grid would overflow
    np.testing.assert_allclose(points.xy, raw / 5, atol=1e-6)  # stored within the bounds
    # Red's generation 1: every duel of it, one unit cells of [0, 5]², counted by hand
    cells = {tuple(np.minimum(np.floor(v), 4).astype(int)) for v in raw}
    assert result["coverage"]["red"]["1"] == pytest.approx(len(cells) / 25)
    assert all(0 < c <= 1 for side in result["coverage"].values() for c in side.values())
    store.close()


def test_raw_units_is_refused_in_one_line_for_a_descriptor_without_bounds(tmp_path):
    make_run(tmp_path / "run", "blotto", n_gen=2, budget=60, batch_size=16,
             domain={"fields": 2}, components={"descriptor": "features"},
             descriptor={"names": "margins"}).close()
    out = CliRunner().invoke(cli, ["analyze", str(tmp_path / "run"), "--raw-units", "--quiet"])
    assert out.exit_code == 2
    assert out.output.strip().splitlines() == [
        "Error: --raw-units bins a 2-D descriptor within its declared bounds, but the run's "
        "descriptor declares no bounds; leave --raw-units out (the plane is then min-max "
        "normalised, the reference's)"]
    # refused before the tournament was played: no duel of the analysis was stored
    conn = sqlite3.connect(tmp_path / "run" / "run.sqlite")
    tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    played = (conn.execute("SELECT COUNT(*) FROM analysis_duels").fetchone()[0]
              if "analysis_duels" in tables else 0)
    conn.close()
    assert played == 0
    # the default, the min-max plane, needs none
    assert CliRunner().invoke(cli, ["analyze", str(tmp_path / "run"), "--quiet"]).exit_code == 0


def test_raw_units_is_refused_for_infinite_bounds_on_the_plane(tmp_path):
    store = run_toy(tmp_path / "run", open_below=True)
    with pytest.raises(AnalysisError, match="declares infinite bounds"):
        analyze(store, raw_units=True)
    store.close()


# -- behaviours outside the bounds ----------------------------------------------------------

def test_a_behaviour_outside_the_bounds_is_an_invalid_duel_with_the_reason(tmp_path):
    # scale 10: a share above one half is above 5
    store = run_toy(tmp_path / "run", scale=10.0)
    rows = store.conn.execute("SELECT valid, reason FROM tournament").fetchall()
    reasons = [r for v, r in rows if not v]
    assert reasons and all(r.startswith("behaviour ") for r in reasons)
    first = reasons[0]
    value = float(first.split()[1])
    assert value > 5
    assert first == f"behaviour {value:.4g} outside [0, 5] in dimension " + (
        "'red share'" if "red" in first else "'blue share'")
    # every valid duel's behaviour is within the bounds
    valid = [store._unblob(b) for (b,) in store.conn.execute(
        "SELECT behaviour FROM tournament WHERE valid = 1")]
    assert valid and max(np.max(v) for v in valid) <= 5
    store.close()
    out = CliRunner().invoke(cli, ["show", str(tmp_path / "run"), "--json"])
    assert out.exit_code == 0, out.output
    gens = json.loads(out.output)["generations"]
    searched = [g for g in gens if g["evaluations"]]
    assert sum(g["invalid"] for g in searched) > 0
    for g in searched:
        counted = g["invalid_reasons"]
        assert sum(counted.values()) == g["invalid"]
        assert all("outside [0, 5] in dimension" in r for r in counted)


def test_under_the_clip_policy_a_behaviour_is_clipped_into_the_bounds(tmp_path):
    store = run_toy(tmp_path / "run", scale=10.0, policy="clip")
    assert store.conn.execute("SELECT COUNT(*) FROM tournament WHERE valid = 0").fetchone()[0] \
        == 0
    values = np.array([store._unblob(b) for (b,) in store.conn.execute(
        "SELECT behaviour FROM tournament")])
    assert values.max() == 5.0 and (values == 5.0).any(axis=1).sum() > 0
    assert sum(r.invalid for r in store.generation_rows()) == 0
    store.close()


# -- the declarations are checked when the run's components are built -----------------------

@pytest.mark.parametrize(("options", "message"), [
    ({"n_bounds": 3}, "descriptor 'toy' declares 3 bounds for its 2 dimensions; give one "
                      "(low, high) per dimension, or None"),
    ({"n_labels": 1}, "descriptor 'toy' declares 1 labels for its 2 dimensions; give one short "
                      "name per dimension, or None"),
    ({"low": 5.0}, "descriptor 'toy' declares bounds (5, 5) in dimension 1; low must be below "
                   "high"),
    ({"policy": "wrap"}, "descriptor 'toy' has out_of_bounds 'wrap'; choose from: invalid, "
                         "clip"),
])
def test_bad_bounds_or_labels_are_refused_in_one_line_before_anything_is_written(
        tmp_path, options, message):
    with pytest.raises(ConfigError) as err:
        build(resolve("blotto", overrides=toy_settings(**options)))
    assert str(err.value) == message
    sets = [f"--set=descriptor.{k}={v}" for k, v in options.items()]
    out = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--descriptor", "toy",
                                   "--set", "domain.fields=2", *sets, "--executor", "serial",
                                   "--out", str(tmp_path / "run"), "--quiet"])
    assert out.exit_code == 2
    assert out.output.strip().splitlines() == [f"Error: {message}"]
    assert not (tmp_path / "run").exists()


# -- the report's axes ---------------------------------------------------------------------

def test_the_reports_axes_are_the_descriptors_labels(tmp_path, monkeypatch):
    store = run_toy(tmp_path / "run")
    analyze(store, raw_units=True, bin_size=0.2)
    figures = {}

    def keep(fig, written, name):
        figures[name] = fig
        return name

    monkeypatch.setattr(archive_report, "save", keep)
    monkeypatch.setattr(pca_report, "save", keep)
    ctx = ReportContext.build(store, tmp_path / "report" / "index.html")
    archive_report.archive_section(ctx)
    html = pca_report.pca_section(ctx).html
    axes = [ax for ax in figures["archive.png"].axes if ax.get_xlabel()]  # not the colour bars
    assert [(ax.get_xlabel(), ax.get_ylabel()) for ax in axes] == [LABELS, LABELS]
    scatter = [ax for ax in figures["pca.png"].axes if ax.get_title()]
    assert [(ax.get_xlabel(), ax.get_ylabel()) for ax in scatter] == [LABELS, LABELS]
    # drawn in the descriptor's own units, within its bounds
    offsets = np.concatenate([c.get_offsets() for ax in scatter for c in ax.collections])
    assert offsets.max() > 1 and offsets.max() <= 5
    assert "the 2-D descriptor within its declared bounds of every duel" in html
    store.close()


def archive_axes(store, tmp_path, monkeypatch):
    figures = {}

    def keep(fig, written, name):
        figures[name] = fig
        return name

    monkeypatch.setattr(archive_report, "save", keep)
    ctx = ReportContext(tmp_path / "report" / "index.html", store, (), (RunAnalysis(None),),
                        ("run",))
    archive_report.archive_section(ctx)
    return [(ax.get_xlabel(), ax.get_ylabel()) for ax in figures["archive.png"].axes
            if ax.get_xlabel()]  # not the colour bars


def test_without_labels_the_axes_are_descriptor_1_and_2(tmp_path, monkeypatch):
    store = run_toy(tmp_path / "run", n_labels=0)
    assert archive_axes(store, tmp_path, monkeypatch) == [("descriptor 1", "descriptor 2")] * 2
    store.close()


def test_the_features_descriptor_names_its_axes_by_the_features(tmp_path, monkeypatch):
    store = make_run(tmp_path / "run", "blotto", n_gen=2, budget=60, batch_size=16,
                     domain={"fields": 2}, components={"descriptor": "features"},
                     descriptor={"names": "margins"})
    assert archive_axes(store, tmp_path, monkeypatch) == [("margins[0]", "margins[1]")] * 2
    store.close()
    # per side: all Red halves, then all Blue halves, in the behaviour's order
    comps = build(resolve("blotto", overrides={
        "domain": {"fields": 2}, "components": {"descriptor": "features"},
        "descriptor": {"names": "margins,allocations", "per_side": True}}))
    assert comps.descriptor.labels == ("margins[0]", "allocations[0]", "allocations[1]",
                                       "margins[1]", "allocations[2]", "allocations[3]")
