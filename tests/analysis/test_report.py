"""``game report``: one self-contained HTML page per run, with every section a reader expects."""

import re
import shutil
from html.parser import HTMLParser

import numpy as np
import pytest
from click.testing import CliRunner
from game import plugins
from game.analysis.report import build_report
from game.cli import cli
from game.store import RunStore
from game.testing import make_run as run_blotto
from PIL import Image

SECTIONS = ("run", "elo", "generations", "coverage", "novelty", "pca", "archive", "lineage",
            "duels")


def make_run(directory, **overrides):
    return run_blotto(directory, "blotto", **{"n_gen": 3, "budget": 150, "batch_size": 16,
                                             **overrides})


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two seeds of the default blotto run, and one with a 2-D descriptor (margins of 2 fields)."""
    root = tmp_path_factory.mktemp("report")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        make_run(root / "seed0").close()
        make_run(root / "seed1", seed=1).close()
        make_run(root / "two_d", domain={"fields": 2},
                 descriptor={"names": "margins"}).close()
        plugins.reset()
    return root


@pytest.fixture(scope="module")
def seed0(runs):
    """The report of the first run, built once: (analysis before, page path, raw html)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        store = RunStore.open(runs / "seed0")
        before = store.meta_or("analysis", None)
        path = build_report(store)
        store.close()
        plugins.reset()
    return before, path, path.read_text()


class Page(HTMLParser):
    """The ids, links and text of an HTML page."""

    def __init__(self, text):
        super().__init__()
        self.ids, self.links, self.images, self.text = [], [], [], []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.append(attrs["id"])
        for key in ("src", "href"):
            if key in attrs:
                self.links.append(attrs[key])
        if tag == "img":
            self.images.append(attrs["src"])

    def handle_data(self, data):
        self.text.append(data)

    def section(self, raw, anchor):
        """The raw HTML of one section."""
        match = re.search(rf'<section id="{anchor}">(.*?)</section>', raw, re.S)
        assert match, f"no section {anchor}"
        return match.group(1)


def check_links(page_path):
    """Every link of the page is relative, stays in its folder and names an existing file."""
    raw = page_path.read_text()
    page = Page(raw)
    for link in page.links:
        if link.startswith("#"):
            assert link[1:] in page.ids, link
            continue
        assert "://" not in link and not link.startswith(("/", "data:")) and ".." not in link
        assert (page_path.parent / link).is_file(), link
    return raw, page


def test_report_of_a_run_not_yet_analysed(runs, seed0):
    before, path, _ = seed0
    store = RunStore.open(runs / "seed0")
    assert before is None
    assert path == runs / "seed0" / "report" / "index.html"
    assert store.meta_or("analysis", None) is not None  # it analysed the run first
    raw, page = check_links(path)
    assert page.ids[: len(SECTIONS)] == list(SECTIONS)
    pngs = {"elo.png", "coverage.png", "novelty.png", "pca.png", "lineage.png"}
    assert pngs <= set(page.images)
    gifs = [i for i in page.images if i.endswith(".gif")]
    assert gifs == ["duel-1.gif", "duel-2.gif", "duel-3.gif"]
    for name in page.images:
        with Image.open(path.parent / name) as im:  # real images, not empty files
            assert im.format == ("GIF" if name.endswith(".gif") else "PNG")
            assert min(im.size) >= 150
    with Image.open(path.parent / "duel-1.gif") as im:
        assert im.n_frames >= 2  # an animation
    # nothing outside the page's folder, no script, nothing from the network
    assert "<script" not in raw and "http" not in raw
    store.close()


def test_the_sections_tell_what_a_reader_needs(runs, seed0):
    store = RunStore.open(runs / "seed0")
    analysis = store.meta("analysis")
    raw = seed0[2]
    page = Page(raw)
    # the run's numbers: one row per generation
    run = page.section(raw, "run")
    assert len(re.findall(r"<tr><td>\d+</td><td class=\"(?:red|blue)\">", run)) == 4
    # the Elo table holds the analysis' values
    elo = page.section(raw, "elo")
    for side in ("red", "blue"):
        for g, value in analysis["elo"][side].items():
            assert f'<tr><td>{g}</td><td class="{side}">{side}</td><td>{value:.0f}</td>' in elo
    # the PCA axes say how much variance they explain
    ratio = analysis["pca"]["explained_variance_ratio"]
    assert f"explain {100 * ratio[0]:.0f}% and {100 * ratio[1]:.0f}%" in page.section(raw, "pca")
    # a 15-D descriptor has no heat map, and says why
    archive = page.section(raw, "archive")
    assert "15-dimensional" in archive and "<img" not in archive
    # every replayed duel gives the stored result
    duels = page.section(raw, "duels")
    assert duels.count("replayed: the same") == 3 and 'class="warn"' not in duels
    store.close()


def test_duels_are_the_best_for_each_side_and_the_most_even(runs, seed0):
    store = RunStore.open(runs / "seed0")
    raw = seed0[2]
    duels = Page(raw).section(raw, "duels")
    g = store.conn.execute("SELECT MAX(generation) FROM tournament").fetchone()[0]
    stored = [d for d in store.duels(g) if d.valid]
    found = [(int(r), int(b)) for r, b in re.findall(r"--red (\d+) --blue (\d+)", duels)]
    by_pair = {(d.red_id, d.blue_id): d for d in stored}
    red_best, blue_best, even = (by_pair[p] for p in found)
    margin = [d.fitness_red - d.fitness_blue for d in stored]
    assert red_best.fitness_red - red_best.fitness_blue == max(margin)
    assert blue_best.fitness_red - blue_best.fitness_blue == min(margin)
    assert abs(even.fitness_red - even.fitness_blue) == min(abs(m) for m in margin)
    store.close()


def test_lineage_goes_from_the_best_final_task_to_a_random_origin(runs, seed0):
    store = RunStore.open(runs / "seed0")
    analysis = store.meta("analysis")
    raw = seed0[2]
    lineage = Page(raw).section(raw, "lineage")
    last = max(r.generation for r in store.generation_rows())
    best = max(store.tasks(last), key=lambda t: analysis["ratings"][str(t)])
    rows = re.findall(r"<tr><td>(\d+)</td><td class=\"(red|blue)\">\w+</td><td>(\d+)</td>"
                      r"<td>([^<]*)</td>", lineage)
    assert int(rows[0][0]) == best
    assert rows[-1][3] == "random" and store.solution(int(rows[-1][0])).parents == ()
    for (child, *_), (parent, *_) in zip(rows, rows[1:], strict=False):
        assert int(parent) == store.solution(int(child)).parents[0]
    assert {side for _, side, _, _ in rows} == {store.solution(best).side}
    store.close()


def test_a_two_dimensional_descriptor_gets_an_archive_heat_map(runs):
    store = RunStore.open(runs / "two_d")
    raw, page = check_links(build_report(store))
    archive = page.section(raw, "archive")
    assert '<img class="plot" src="archive.png"' in archive
    last_red = max(r.generation for r in store.generation_rows() if r.side == "red")
    n = len(store.elites(last_red))
    assert f"eneration {last_red} (red): {n} elites" in archive
    with Image.open(store.path.parent / "report" / "archive.png") as im:
        pixels = np.asarray(im.convert("RGB"))
    assert (pixels[..., 0] > pixels[..., 2] + 60).any()  # red bins drawn
    assert (pixels[..., 2] > pixels[..., 0] + 60).any()  # blue bins drawn
    # the reference's binning: the plane min-max normalised (game analyze --raw-units: raw)
    assert "2-D descriptor, min&ndash;max normalised" in page.section(raw, "pca")
    assert "plane, min&ndash;max normalised" in page.section(raw, "coverage")
    store.close()


def test_comparison_with_another_run(runs, tmp_path):
    store, other = RunStore.open(runs / "seed0"), RunStore.open(runs / "seed1")
    out = tmp_path / "cmp" / "page.html"
    raw, page = check_links(build_report(store, out, compare=[other]))
    assert page.ids[-1] == "compare"
    section = page.section(raw, "compare")
    assert "compare-elo.png" in section
    assert "seed=1" in section  # what differs between the runs
    assert section.count("<tr><td>seed0</td>") == 2 and section.count("<tr><td>seed1</td>") == 2
    assert "All runs are one variant" in section  # same settings but the seed
    # the plots carry both runs' curves: the Elo plot has one panel per side
    with Image.open(out.parent / "elo.png") as im:
        assert im.size[0] > im.size[1] * 2
    store.close()
    other.close()


def test_a_domain_without_renderer_still_gets_a_report(tmp_path):
    store = make_run(tmp_path / "norender", n_gen=2, components={"renderer": None})
    raw, page = check_links(build_report(store))
    duels = page.section(raw, "duels")
    assert "has no renderer" in duels and ".gif" not in duels
    store.close()


def test_a_one_generation_run_is_analysed_against_the_random_generation_0(tmp_path):
    """One generation (the paper's MTMB-ME): its Red tasks meet the random Blue tasks they
    were evolved against, so every measure section has numbers."""
    store = make_run(tmp_path / "one", n_gen=1)
    raw, page = check_links(build_report(store))
    assert page.ids[: len(SECTIONS)] == list(SECTIONS)
    for anchor in ("elo", "coverage", "novelty", "pca"):
        assert "Not available" not in page.section(raw, anchor)
    assert store.meta("analysis")["generations"] == {"red": [1], "blue": [0]}
    assert 'src="lineage.png"' in raw and raw.count(".gif") == 3
    store.close()


def test_fewer_videos_leave_no_stale_ones(runs, tmp_path):
    store = RunStore.open(runs / "seed0")
    out = tmp_path / "r"
    build_report(store, out, videos=3)
    assert len(list(out.glob("duel-*.gif"))) == 3
    page = build_report(store, out, videos=1)
    assert page == out / "index.html"
    assert [p.name for p in out.glob("duel-*.gif")] == ["duel-1.gif"]
    build_report(store, out, videos=0)
    assert not list(out.glob("duel-*"))
    store.close()


# -- the command ---------------------------------------------------------------------------


def test_command_writes_the_page_where_asked(runs, tmp_path):
    out = tmp_path / "site" / "seed0.html"
    result = CliRunner().invoke(cli, ["report", str(runs / "seed0"), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    assert result.output.strip() == f"report written: {out}"
    check_links(out)


def test_command_errors_are_one_line(runs, tmp_path):
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    cases = [
        ([str(tmp_path / "nothing")], "no run found"),
        ([str(runs / "seed0"), "--compare", str(tmp_path / "nothing")], "no run found"),
        ([str(runs / "seed0"), "--out", str(blocker)], "is a file that is not .html"),
    ]
    for args, fragment in cases:
        result = CliRunner().invoke(cli, ["report", *args, "--quiet"])
        assert result.exit_code == 2, result.output
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("Error: ") and fragment in lines[0]


def test_the_report_folder_can_be_moved(seed0, tmp_path):
    moved = tmp_path / "elsewhere"
    shutil.copytree(seed0[1].parent, moved)
    check_links(moved / "index.html")
