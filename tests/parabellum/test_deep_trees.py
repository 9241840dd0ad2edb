"""Hostile trees (issue #15, item 9): a tree nested far deeper than any useful one is refused
with one line (a TreeError, an invalid reason, an invalid outcome of its duel alone), never a
RecursionError that breaks a whole batch of duels."""

import pytest
from game.model import Matchup
from game_parabellum import trees as T
from game_parabellum.variation import Trees

STAND = ("A", ("stand",))
DEEP = 2000  # far beyond both the limit and Python's recursion limit


def nested(levels: int, leaf=STAND):
    tree = leaf
    for _ in range(levels):
        tree = ("S", (tree,))
    return tree


def test_deep_tree_text_is_refused_in_one_line():
    text = "S(" * DEEP + "A(stand)" + ")" * DEEP
    with pytest.raises(T.TreeError) as info:
        T.parse(text)
    assert f"nested more than {T.MAX_DEPTH} levels deep" in str(info.value)
    assert "\n" not in str(info.value)
    with pytest.raises(T.TreeError, match="levels deep"):
        Trees().from_json(text)  # what reading a crafted run store does


def test_the_deepest_allowed_tree_parses_prints_and_walks_back():
    tree = nested(T.MAX_DEPTH)
    text = T.unparse(tree)
    assert T.parse(text) == tree
    assert T.n_nodes(tree) == T.MAX_DEPTH + 1 and T.depth(tree) == T.MAX_DEPTH
    with pytest.raises(T.TreeError, match="levels deep"):
        T.parse("S(" + text + ")")


def test_deep_trees_print_and_walk_but_are_invalid():
    tree = nested(DEEP)
    assert T.unparse(tree) == "S(" * DEEP + "A(stand)" + ")" * DEEP
    assert len(list(T.walk(tree))) == DEEP + 1
    reason = T.invalid_reason(tree)
    assert reason == f"the tree is nested more than {T.MAX_DEPTH} levels deep"
    assert Trees().validate(tree, "red") == reason


def test_a_non_tree_deep_inside_is_described_in_one_short_line():
    junk = [[[[[[[[["x"]]]]]]]]]
    for _ in range(DEEP):
        junk = [junk]
    reason = T.invalid_reason(("S", (junk,)))
    assert reason.startswith("not a tree node: ") and len(reason) < 100


def test_a_deep_tree_is_an_invalid_outcome_of_its_own_duel_only(rules):
    attack = T.parse("A(attack closest any)")
    outcomes = rules.evaluate([Matchup(attack, STAND, 0), Matchup(nested(DEEP), STAND, 0),
                               Matchup(STAND, "S(" * DEEP + "A(stand)" + ")" * DEEP, 0),
                               Matchup(STAND, attack, 0)])
    assert [o.valid for o in outcomes] == [True, False, False, True]
    assert outcomes[1].reason == (f"bad red tree: the tree is nested more than {T.MAX_DEPTH} "
                                  "levels deep")
    assert outcomes[2].reason.startswith("bad blue tree: bad tree at character")
