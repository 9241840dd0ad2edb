"""Behaviour trees: the text form, validation, and the compiled jump tables."""

import numpy as np
import pytest
from game_parabellum import trees as T
from game_parabellum.battle import compile_tree
from hypothesis import given, settings
from hypothesis import strategies as st

EXAMPLE = "F(S(C(in_sight enemy any), A(attack closest any)), A(stand))"


@st.composite
def trees(draw, max_depth=4):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    return T.random_tree(rng, draw(st.integers(0, max_depth)))


def test_the_issue_example_parses_and_prints_back():
    tree = T.parse(EXAMPLE)
    assert tree == ("F", (("S", (("C", ("in_sight", "enemy", "any")),
                                 ("A", ("attack", "closest", "any")))),
                          ("A", ("stand",))))
    assert T.unparse(tree) == EXAMPLE
    assert T.n_nodes(tree) == 5 and len(T.leaves(tree)) == 3


@given(trees())
def test_text_round_trips(tree):
    text = T.unparse(tree)
    assert T.parse(text) == tree
    assert T.unparse(T.parse(text)) == text
    assert T.invalid_reason(tree) is None


@given(trees())
def test_whitespace_does_not_matter_when_parsing(tree):
    spaced = T.unparse(tree).replace("(", " ( ").replace(",", " ,\n ").replace(")", " ) ")
    assert T.parse(spaced) == tree


@pytest.mark.parametrize("text, message", [
    ("", "empty tree text"),
    ("F(A(stand)", "text ends where ')' was expected"),
    ("F()", "expected a node"),
    ("A(stand) A(stand)", "text after the root node"),
    ("A(fly)", "unknown action 'fly'; choose from: stand, attack"),
    ("C(in_sight enemy)", "condition 'in_sight' takes 2 qualifier(s)"),
    ("A(attack nearest any)", "qualifier 'nearest' is not one of closest|farthest"),
    ("X(stand)", "expected a node S(, F(, A( or C("),
    ("A(stand]", "unexpected ']'"),
])
def test_bad_text_ends_in_one_clear_line(text, message):
    with pytest.raises(T.TreeError) as info:
        T.parse(text)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_more_than_100_leaves_is_invalid():
    tree = ("F", (("A", ("stand",)),) * 101)
    assert "101 leaves; at most 100" in T.invalid_reason(tree)
    assert T.invalid_reason(("F", (("A", ("stand",)),) * 100)) is None
    with pytest.raises(T.TreeError, match="101 leaves"):
        T.parse(T.unparse(tree))
    assert "at least one child" in T.invalid_reason(("S", ()))
    assert T.invalid_reason("F(A(stand))").startswith("not a tree node")


def reference_tick(tree, facts):
    """The paper's semantics written plainly: the index of the action performed, or None.

    ``facts[i]`` is leaf ``i``'s truth (a condition's value, an action's validity), leaves
    numbered in preorder.
    """
    leaves = T.leaves(tree)
    starts, pos = {}, 0

    def number(node):
        nonlocal pos
        starts[id(node)] = pos
        if node[0] in "AC":
            pos += 1
        else:
            for c in node[1]:
                number(c)

    number(tree)

    def tick(node):
        if node[0] in "AC":
            i = starts[id(node)]
            if node[0] == "A" and facts[i]:
                return True, i
            return facts[i], None
        for child in node[1]:
            status, chosen = tick(child)
            if chosen is not None:
                return True, chosen
            if (node[0] == "S") != status:
                return status, None
        return node[0] == "S", None

    assert len(leaves) == pos
    return tick(tree)[1]


def jump_walk(prog, facts):
    """The compiled walk, as the JAX step does it for one unit."""
    ptr, chosen = 0, None
    for k in range(int(prog["n_leaves"])):
        if ptr != k:
            continue
        r = facts[k]
        if r and prog["is_action"][k]:
            return k
        ptr = prog["on_true"][k] if r else prog["on_false"][k]
    return chosen


@settings(max_examples=300)
@given(trees(max_depth=5), st.integers(0, 2**32 - 1))
def test_the_jump_tables_choose_the_action_a_plain_tick_chooses(tree, seed):
    prog = compile_tree(tree)
    n = int(prog["n_leaves"])
    facts = np.random.default_rng(seed).random(n) < 0.5
    assert jump_walk(prog, facts) == reference_tick(tree, facts)
    # successors always lie ahead: one pass over the leaves is the whole walk
    ks = np.arange(n)
    assert (prog["on_true"][:n] > ks).all() and (prog["on_false"][:n] > ks).all()


def test_a_sequence_gates_its_action_on_its_condition():
    prog = compile_tree(T.parse(EXAMPLE))
    # leaves: in_sight, attack, stand
    assert jump_walk(prog, [True, True, True]) == 1  # enemy in sight: attack
    assert jump_walk(prog, [False, True, True]) == 2  # none in sight: stand
    assert jump_walk(prog, [True, False, True]) == 2  # attack invalid: falls back to stand
