"""The paper's Hearthbreaker comparison of GAME with its one-sided ME baseline, small."""

from game.analysis import analyze
from game.analysis.compare import compare
from game.testing import make_run


def test_game_and_its_me_baseline_of_one_match_up_compare(hearthbreaker, tmp_path):
    # warrior against warlock; the GAME run's n_gen x budget = 2 x 200 evaluations, which its
    # ME baseline (`--preset me`, only smaller) spends half per side
    small = {"n_gen": 2, "budget": 200, "n_init": 20, "domain": {"n_duels": 4}}
    game = make_run(tmp_path / "game", "hearthbreaker", (), n_task=5, n_cell=5, **small)
    me = make_run(tmp_path / "me", "hearthbreaker", ("me",), n_cell=50, **small)
    rows = me.generation_rows()
    assert [(r.side, r.evaluations) for r in rows] == [
        ("blue", 0), ("red", 200), ("red", 0), ("blue", 200)]
    assert sum(r.evaluations for r in game.generation_rows()) == 400
    generations = analyze(me).generations
    assert (generations.red, generations.blue) == ((1,), (3,))
    result = compare([game, me], ["game", "me"], top=3)
    assert [row.run for row in result.table] == ["game", "me"]
    assert [len(v) for v in result.elo.values()] == [6, 2]
