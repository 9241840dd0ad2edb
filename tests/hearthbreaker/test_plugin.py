"""The domain as `game` sees it: registration, presets, options, commands, whole runs."""

import json

import click
import numpy as np
import pytest
from click.testing import CliRunner
from game.cli import cli
from game.config import ConfigError, build, resolve
from game.testing import make_run
from game_hearthbreaker import MATCHUPS, from_code, starting_deck
from game_hearthbreaker.cards import pool
from game_hearthbreaker.cli import hearthbreaker as hb_cli

TINY = {"n_gen": 2, "n_task": 3, "n_cell": 3, "budget": 24, "n_init": 6, "batch_size": 8,
        "domain": {"n_duels": 4}}


def invoke(command, *args):
    return CliRunner().invoke(command, list(args), catch_exceptions=False)


def test_the_domain_and_its_components_are_registered(hearthbreaker):
    domain = hearthbreaker.get("domains", "hearthbreaker")
    assert domain.descriptors == ("mana",) and domain.renderer is None
    config = resolve("hearthbreaker")
    assert config.domain == {"red_class": "warrior", "blue_class": "warlock", "n_duels": 50,
                             "max_turns": 60, "agent": "trade"}
    # the analysis' score: Red's mean life difference in [-30, 30] mapped onto [0, 1]
    assert [domain.red_score(f, -f) for f in (-30, -15, 0, 30)] == [0.0, 0.25, 0.5, 1.0]


def test_the_presets_have_the_papers_settings(hearthbreaker):
    presets = hearthbreaker.get("domains", "hearthbreaker").presets
    keys = ("n_gen", "n_task", "n_cell", "budget")
    assert {k: presets["paper"][k] for k in keys} == {"n_gen": 8, "n_task": 50, "n_cell": 20,
                                                      "budget": 10000}
    # the one-sided ME baseline: `--preset me` is the core's me refined by the domain's
    me = resolve("hearthbreaker", ["me"])
    assert {k: me.core[k] for k in keys} == {"n_gen": 8, "n_task": 1, "n_cell": 1000,
                                             "budget": 10000}
    assert me.init_tasks == "starting" and me.sides == "each-once"
    # each side: 40,000 evaluations, the paper's GAME run's total split between the sides
    from game.schedule import schedule

    assert [(s.side, s.budget) for s in schedule(me) if s.evolve] == [("red", 40000),
                                                                     ("blue", 40000)]
    assert resolve("hearthbreaker", ["quick"]).core["budget"] == 800


@pytest.mark.parametrize("red, blue", MATCHUPS)
def test_each_match_up_of_the_paper_is_a_configuration(hearthbreaker, red, blue):
    config = resolve("hearthbreaker", sets={"domain": {"red_class": red, "blue_class": blue}})
    comps = build(config)
    assert comps.search_space.classes == {"red": red, "blue": blue}


def test_a_bad_class_is_a_one_line_error_before_anything_is_written(hearthbreaker, tmp_path):
    with pytest.raises(ConfigError, match="'domain.red_class' must be one of"):
        build(resolve("hearthbreaker", sets={"domain": {"red_class": "paladinn"}}))
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["run", "--plugin", "hearthbreaker", "--quiet",
                                      "--set", "domain.blue_class=deathknight",
                                      "--out", str(out)])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        "Error: config key 'domain.blue_class' must be one of druid, hunter, mage, paladin, "
        "priest, rogue, shaman, warlock, warrior; got 'deathknight'"]
    assert not out.exists()


def test_the_commands_hook_adds_the_hearthbreaker_group(hearthbreaker):
    from game.plugins import plugin_manager

    group = click.Group()
    plugin_manager().hook.register_commands(cli=group)
    assert "hearthbreaker" in group.commands


def test_the_cards_command_prints_the_support_table(hearthbreaker):
    result = invoke(hb_cli, "cards")
    n = len(pool().supported)
    assert n >= 300 and result.output.startswith(f"{n} of 382 cards supported")
    table = invoke(hb_cli, "cards", "--markdown").output
    assert table.startswith("# Card support") and "| VAN_CS2_029 | Fireball |" in table


def test_a_small_run_completes_and_its_decks_export_as_deck_codes(hearthbreaker, tmp_path):
    store = make_run(tmp_path / "run", "hearthbreaker", **TINY)
    try:
        elites = store.elites(2)
        assert elites and store.meta("status") == "done"
        sid = elites[0].solution_id
    finally:
        store.close()
    out = invoke(hb_cli, "deck", str(tmp_path / "run"), str(sid)).output.splitlines()
    assert out[0] == "### warlock deck"  # generation 2 evolves Blue
    deck = from_code(out[-1])
    decoded = json.loads(invoke(hb_cli, "decode", out[-1], "--json").output)
    assert decoded == {"class": "warlock", "cards": list(deck.cards)}


def test_the_me_baseline_plays_against_the_starting_deck(hearthbreaker, tmp_path):
    # the preset's own settings, only smaller
    settings = {"n_gen": 2, "n_cell": 10, "budget": 30, "n_init": 6, "batch_size": 8,
                "domain": {"n_duels": 4}}  # each side: n_gen x budget // 2 = 30 evaluations
    store = make_run(tmp_path / "me", "hearthbreaker", ("me",), **settings)
    try:
        (task,) = store.tasks(0)
        genome = store.genomes([task])[task]
        space = build(resolve("hearthbreaker")).search_space
        assert space.from_json(genome) == starting_deck("warlock")
        evolved = [r.generation for r in store.generation_rows()
                   if store.elites(r.generation)]
        # a schedule that evolves Blue too (the core's sides = each-once) plays Blue against
        # Red's starting deck: its generation 2 tasks
        if 3 in evolved:
            (task,) = store.tasks(2)
            assert space.from_json(store.genomes([task])[task]) == starting_deck("warrior")
    finally:
        store.close()
    assert 1 in evolved
    out = str(tmp_path / "me")
    result = invoke(hb_cli, "vs-starting", out, "--generation", "1", "--json", "--workers", "2")
    data = json.loads(result.output)
    assert data["generation"] == 1 and data["side"] == "red" and data["invalid"] == 0
    assert data["opponent"] == "warlock starting deck" and data["elites"] >= 1
    assert -30 <= data["max"] <= 30
    # two worker processes score exactly what one process does
    serial = json.loads(invoke(hb_cli, "vs-starting", out, "--generation", "1", "--json",
                               "--executor", "serial").output)
    assert serial == data
    text = invoke(hb_cli, "vs-starting", out, "--generation", "1", "--executor",
                  "serial").output
    assert "red (warrior) elites against the warlock starting deck, 4 duels each" in text
    if 3 in evolved:
        blue = json.loads(invoke(hb_cli, "vs-starting", out, "--json", "--executor",
                                 "serial").output)
        assert blue["generation"] == 3 and blue["side"] == "blue"
        assert blue["opponent"] == "warrior starting deck" and blue["invalid"] == 0
    bad = CliRunner().invoke(hb_cli, ["vs-starting", out, "--executor", "ray"])
    assert bad.exit_code == 2 and bad.output.startswith("Error: unknown executor 'ray'")


def test_vs_starting_refuses_what_it_cannot_score(hearthbreaker, tmp_path):
    result = CliRunner().invoke(hb_cli, ["vs-starting", str(tmp_path / "nothing")])
    assert result.exit_code == 2 and result.output.startswith("Error: ")


def test_a_run_is_the_same_on_one_process_or_two_workers(hearthbreaker, tmp_path):
    from game.testing import run_content

    settings = {**TINY, "n_gen": 2, "budget": 16}
    serial = make_run(tmp_path / "serial", "hearthbreaker", **settings)
    process = make_run(tmp_path / "process", "hearthbreaker", executor="process", **settings)
    try:
        assert run_content(serial) == run_content(process)
    finally:
        serial.close()
        process.close()


def test_each_sides_archives_hold_its_own_decks_mana_curve(hearthbreaker, tmp_path):
    from game_hearthbreaker.duel import deck_stats

    store = make_run(tmp_path / "run", "hearthbreaker", (), n_gen=2, n_task=2, n_cell=3,
                     budget=16, n_init=4, batch_size=8, domain={"n_duels": 2})
    try:
        space = build(resolve("hearthbreaker")).search_space
        for generation in (1, 2):
            elites = store.elites(generation)
            genomes = store.genomes([e.solution_id for e in elites])
            for e in elites:
                mean, std, _ = deck_stats(space.from_json(genomes[e.solution_id]))
                np.testing.assert_allclose(e.behaviour, np.array([mean, std]) / 10, rtol=1e-5)
    finally:
        store.close()
