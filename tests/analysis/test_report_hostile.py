"""``game report`` on hostile input (issue #15, items 3 and 11): it deletes only files it wrote
itself (its manifest), never a user's; and it escapes every value it reads from a run store,
so a crafted store cannot put markup or a script into the page."""

import json
import re
import sqlite3

import pytest
from game import plugins
from game.analysis import analyze
from game.analysis.report import MANIFEST, build_report
from game.store import RunStore
from game.testing import make_run

SCRIPT = "<script>alert(1)</script>"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        store = make_run(root / "run", "blotto", n_gen=2, budget=60, batch_size=12)
        analyze(store)
        store.close()
        plugins.reset()
    return root / "run"


def report(run, out, **options):
    store = RunStore.open(run, mode="read")
    try:
        return build_report(store, out, videos=options.pop("videos", 1), **options)
    finally:
        store.close()


def test_a_users_files_in_the_report_folder_survive_reports(run, tmp_path):
    out = tmp_path / "site"
    out.mkdir()
    mine = {"duel-mine.gif": b"GIF89a mine", "duel-1-end.png.bak": b"x",
            "duel-mine-end.png": b"png", "notes.txt": b"my notes"}
    for name, data in mine.items():
        (out / name).write_bytes(data)
    for videos in (2, 1):
        report(run, out, videos=videos)
        for name, data in mine.items():
            assert (out / name).read_bytes() == data, name
    listed = json.loads((out / MANIFEST).read_text())["files"]
    assert "index.html" in listed and "duel-1.gif" in listed and "duel-1-end.png" in listed
    assert not set(mine) & set(listed)
    # the second report removed what the first wrote and it did not write again
    assert not (out / "duel-2.gif").exists() and (out / "duel-1.gif").exists()


@pytest.mark.parametrize("name", ["../victim.txt", "ABSOLUTE", "sub/../../victim.txt",
                                  "link.txt", "folder"])
def test_a_crafted_manifest_deletes_nothing_outside_the_folder(run, tmp_path, name):
    out = tmp_path / "site"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    (out / "link.txt").symlink_to(victim)
    (out / "folder").mkdir()
    (out / "folder" / "inside.txt").write_text("keep me too")
    name = str(victim) if name == "ABSOLUTE" else name
    (out / MANIFEST).write_text(json.dumps({"files": [name, 3, None, ["x"]]}))
    report(run, out)
    assert victim.read_text() == "keep me"
    assert (out / "link.txt").is_symlink()
    assert (out / "folder" / "inside.txt").read_text() == "keep me too"


def test_links_named_like_the_page_or_manifest_are_replaced_not_written_through(run, tmp_path):
    out = tmp_path / "site"
    out.mkdir()
    victims = {name: tmp_path / f"victim-{name}"
               for name in ("index.html", MANIFEST, "elo.png", "duel-1.gif")}
    for name, victim in victims.items():
        victim.write_text("keep me")
        (out / name).symlink_to(victim)
    report(run, out)
    for name, victim in victims.items():
        assert victim.read_text() == "keep me"
        assert not (out / name).is_symlink()


@pytest.mark.parametrize("manifest", ["not json", "[1, 2]", '{"files": "index.html"}', ""])
def test_a_damaged_manifest_is_ignored(run, tmp_path, manifest):
    out = tmp_path / "site"
    out.mkdir()
    (out / MANIFEST).write_text(manifest)
    (out / "duel-mine.gif").write_bytes(b"mine")
    page = report(run, out)
    assert page.exists() and (out / "duel-mine.gif").read_bytes() == b"mine"


def copy_run(run, tmp_path):
    crafted = tmp_path / f"run{SCRIPT.replace('/', '')}"
    crafted.mkdir()
    for f in run.iterdir():
        if f.is_file() and f.name.startswith("run.sqlite"):
            (crafted / f.name).write_bytes(f.read_bytes())
    return crafted


def no_script(raw):
    assert not re.search(r"<\s*script", raw, re.I), re.findall(r".{80}<script.{20}", raw)


def test_values_read_from_the_store_are_escaped(run, tmp_path):
    crafted = copy_run(run, tmp_path)
    conn = sqlite3.connect(crafted / "run.sqlite")
    with conn:
        summary = {"best_fitness": SCRIPT, "mean_fitness": SCRIPT, "num_elites": SCRIPT}
        conn.execute("UPDATE generations SET summary = ?", (json.dumps(summary),))
        conn.execute("UPDATE solutions SET side = ? WHERE generation = 0", (SCRIPT,))
        conn.execute("UPDATE solutions SET genome = ? WHERE generation = 0",
                     (json.dumps(SCRIPT),))

        def meta(key):
            return json.loads(conn.execute("SELECT value FROM meta WHERE key = ?",
                                           (key,)).fetchone()[0])

        def set_meta(key, value):
            conn.execute("UPDATE meta SET value = ? WHERE key = ?", (json.dumps(value), key))

        config = meta("config")
        config["descriptor"] = {**config.get("descriptor", {}), SCRIPT: SCRIPT}
        set_meta("config", config)
        analysis = meta("analysis")
        analysis["grid"] = {"bins": SCRIPT}
        analysis["duels"] = SCRIPT
        analysis["invalid_duels"] = SCRIPT
        set_meta("analysis", analysis)
        conn.execute("INSERT OR REPLACE INTO meta VALUES ('status', ?)", (json.dumps(SCRIPT),))
        conn.execute("INSERT OR REPLACE INTO meta VALUES ('versions', ?)",
                     (json.dumps({SCRIPT: SCRIPT}),))
    conn.close()
    page = report(crafted, tmp_path / "site")
    raw = page.read_text()
    no_script(raw)
    assert raw.count("&lt;script&gt;") >= 10  # the crafted values are shown, escaped


def test_a_crafted_phase_or_side_of_a_generation_is_escaped_or_refused(run, tmp_path):
    from game.errors import StoreError

    crafted = copy_run(run, tmp_path)
    conn = sqlite3.connect(crafted / "run.sqlite")
    with conn:
        conn.execute("UPDATE generations SET phase = ?, side = ? WHERE generation = 1",
                     (SCRIPT, SCRIPT))
    conn.close()
    try:
        page = report(crafted, tmp_path / "site")
    except StoreError as exc:  # a store that checks its rows refuses it: one line
        assert "\n" not in str(exc)
        return
    no_script(page.read_text())
