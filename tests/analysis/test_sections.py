"""The report's sections, one by one: every entry of ``SECTIONS`` makes its section for a small
run (or says why it has none), the page shows them in ``SECTIONS``' order, and a new section
is one function and one line."""

import re

import pytest
from game import plugins
from game.analysis import analyze, report
from game.analysis.report import SECTIONS, ReportContext, Section, build_report
from game.analysis.report.page import Written
from game.store import RunStore
from game.testing import make_run

#: what each section of the list is, in the page's order
EXPECTED = [("run", "Run"), ("elo", "Elo"), ("generations", "Red against Blue generations"),
            ("coverage", "Coverage and QD-score"),
            ("novelty", "Open-endedness and size"), ("pca", "Behaviour space"),
            ("archive", "Archive"), ("lineage", "Lineage"), ("duels", "Duels"),
            ("compare", "Comparison")]
#: sections only some domains' runs have, by module: after which section of EXPECTED each comes
ONLY_SOME = {"pairs": ("novelty", ("pair-measures", "Domain measures"))}
#: the modules of SECTIONS in order
ORDER = [a for a, _ in EXPECTED]
for _module, (_after, _) in ONLY_SOME.items():
    ORDER.insert(ORDER.index(_after) + 1, _module)
SHOWN = {**{a: (a, t) for a, t in EXPECTED}, **{m: e for m, (_, e) in ONLY_SOME.items()}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("sections")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        for seed in (0, 1):
            store = make_run(root / f"s{seed}", "blotto", n_gen=2, budget=60, batch_size=12,
                             seed=seed)
            analyze(store)
            store.close()
        plugins.reset()
    return root


def context(runs, tmp_path, compared=()):
    store = RunStore.open(runs / "s0", mode="read")
    others = [RunStore.open(runs / name, mode="read") for name in compared]
    page = tmp_path / "site" / "index.html"
    page.parent.mkdir(parents=True, exist_ok=True)
    return ReportContext.build(store, page, others, videos=1, written=Written(page.parent))


def close(ctx):
    for s in ctx.runs:
        s.close()


def test_the_list_is_the_pages_sections_in_order():
    assert [f.__module__.rsplit(".", 1)[1] for f in SECTIONS] == ORDER


@pytest.mark.parametrize("section", [f for f in SECTIONS
                                     if f.__module__.rsplit(".", 1)[1] not in ONLY_SOME],
                         ids=lambda f: f.__name__)
def test_every_section_makes_its_html_for_a_small_run(runs, tmp_path, section):
    ctx = context(runs, tmp_path, compared=("s1",))
    try:
        made = section(ctx)
    finally:
        close(ctx)
    assert isinstance(made, Section)
    assert (made.anchor, made.title) == SHOWN[section.__module__.rsplit(".", 1)[1]]
    assert made.html and "Not available" not in made.html
    # whatever it links to, it wrote into the folder and noted for the manifest
    for name in re.findall(r'src="([^"]+)"', made.html):
        assert (ctx.folder / name).is_file() and name in ctx.written.names


def test_a_section_without_anything_to_show_gives_none_and_the_others_say_why(runs, tmp_path):
    ctx = context(runs, tmp_path)
    try:
        made = {f.__name__: f(ctx) for f in SECTIONS}
    finally:
        close(ctx)
    assert made.pop("compare_section") is None  # nothing compared
    assert made.pop("pairs_section") is None  # blotto's evaluator declares no pair measures
    assert all(isinstance(m, Section) for m in made.values())
    # a 15-D descriptor: no heat map, and the section says why
    assert "15-dimensional" in made["archive_section"].html


def test_the_page_shows_the_sections_in_the_lists_order(runs, tmp_path):
    stores = [RunStore.open(runs / name, mode="read") for name in ("s0", "s1")]
    try:
        raw = build_report(stores[0], tmp_path / "site", compare=stores[1:], videos=1
                           ).read_text()
    finally:
        for s in stores:
            s.close()
    anchors = re.findall(r'<section id="([^"]+)"><h2>([^<]+)</h2>', raw)
    assert anchors == EXPECTED
    nav = re.findall(r'<a href="#([^"]+)">([^<]+)</a>', raw.split("</nav>")[0])
    assert nav == EXPECTED


def test_a_new_section_is_one_function_and_one_line(runs, tmp_path, monkeypatch):
    def summary_section(ctx):
        return Section("summary", "Summary", f"<p>{len(ctx.analysis.ratings)} tasks rated</p>")

    def nothing_section(ctx):
        return None

    monkeypatch.setattr(report, "SECTIONS", [SECTIONS[0], summary_section, nothing_section,
                                             *SECTIONS[1:]])
    store = RunStore.open(runs / "s0", mode="read")
    try:
        raw = build_report(store, tmp_path / "site", videos=0).read_text()
        rated = len(store.meta("analysis")["ratings"])
    finally:
        store.close()
    anchors = re.findall(r'<section id="([^"]+)">', raw)
    assert anchors == ["run", "summary", *(a for a, _ in EXPECTED[1:-1])]
    assert f"<p>{rated} tasks rated</p>" in raw and '<a href="#summary">Summary</a>' in raw


def test_without_an_analysis_the_measure_sections_say_why(tmp_path, monkeypatch):
    """A run that cannot be analysed here still gets every section; those of the measures
    say why they are empty and what to do."""
    from game.analysis.report import context as report_context
    from game.analysis.tournament import AnalysisError

    def cannot(store, **options):
        raise AnalysisError("the tournament needs generations of both sides")

    monkeypatch.setattr(report_context, "analyze", cannot)
    store = make_run(tmp_path / "one", "blotto", n_gen=1, budget=40, batch_size=8)
    try:
        page = tmp_path / "site" / "index.html"
        page.parent.mkdir()
        ctx = ReportContext.build(store, page, videos=0)
        assert ctx.analysis is None and "both sides" in ctx.analyses[0].error
        made = [f(ctx) for f in SECTIONS if f.__module__.rsplit(".", 1)[1] not in ONLY_SOME]
        assert made[-1] is None
        for m in made[1:6]:  # Elo, generations, coverage, novelty, behaviour space
            assert m.html.startswith('<p class="note">Not available: this run cannot be '
                                     "analysed here (the tournament needs generations of both "
                                     "sides)")
        # the lineage falls back on the tournament's fitness
        assert "the best mean fitness" in made[7].html
    finally:
        store.close()
