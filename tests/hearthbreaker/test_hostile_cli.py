"""`game hearthbreaker ...` on hostile input (issue #15, items 9 and 10): a deck code claiming a
billion cards, bad option values, another domain's run: one ``Error:`` line and exit 2,
nothing allocated or played first."""

import pytest
from click.testing import CliRunner
from game.testing import make_run
from game_hearthbreaker.cli import hearthbreaker as hb_cli
from game_hearthbreaker.decks import DeckCodeError, from_code
from hearthstone.deckstrings import write_deckstring
from hearthstone.enums import FormatType

WARRIOR = 7  # Garrosh's dbfId


def code(cards, heroes=(WARRIOR,)):
    return write_deckstring(list(cards), list(heroes), FormatType.FT_CLASSIC)


def one_error(result, fragment=""):
    assert result.exit_code == 2, result.output
    errors = [line for line in result.output.splitlines() if line.startswith("Error:")]
    assert len(errors) == 1 and fragment in errors[0], result.output
    assert "Traceback" not in result.output


@pytest.mark.parametrize("count", [31, 10**9, 2**62])
def test_a_code_claiming_more_cards_than_a_deck_is_refused_before_allocating(hearthbreaker,
                                                                             count):
    with pytest.raises(DeckCodeError, match=f"lists {count} cards; a deck holds 30"):
        from_code(code([(1, count)]))
    result = CliRunner().invoke(hb_cli, ["decode", code([(1, count)])])
    one_error(result, f"the deck code lists {count} cards")


def test_many_entries_adding_up_to_more_than_a_deck_are_refused(hearthbreaker):
    with pytest.raises(DeckCodeError, match="lists 40 cards"):
        from_code(code([(i, 2) for i in range(1, 21)]))


@pytest.mark.parametrize("args, fragment", [
    (["vs-starting", "RUN", "--top", "0"], "--top"),
    (["vs-starting", "RUN", "--top", "-3"], "--top"),
    (["vs-starting", "RUN", "--generation", "-1"], "--generation"),
    (["deck", "RUN", str(2**70)], "SOLUTION_ID"),
])
def test_bad_option_values_are_one_error_line(hearthbreaker, tmp_path, args, fragment):
    args = [str(tmp_path) if a == "RUN" else a for a in args]
    one_error(CliRunner().invoke(hb_cli, args), fragment)


def test_commands_on_another_domains_run_are_one_error_line(game_plugins, tmp_path):
    game_plugins("game-blotto", "game-hearthbreaker")
    make_run(tmp_path / "blotto", "blotto", n_gen=1, budget=20, batch_size=10).close()
    for args in (["deck", str(tmp_path / "blotto"), "3"],
                 ["vs-starting", str(tmp_path / "blotto")]):
        result = CliRunner().invoke(hb_cli, args)
        one_error(result, "is a blotto run, not a hearthbreaker run")
