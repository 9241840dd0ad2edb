"""The reference's atomic vocabulary: 501 actions + 127 conditions = 628 (REFERENCE.md 2)."""

import json

from click.testing import CliRunner
from game_parabellum import atomics as A
from game_parabellum import trees as T
from game_parabellum.cli import parabellum as pb_cli

PER_NAME = {"attack": 30, "heal": 30, "move": 120, "stand": 1, "go_to": 20,
            "set_target": 300, "in_sight": 12, "in_reach": 96, "is_type": 5, "is_dying": 9,
            "is_set_target": 5}


def test_the_vocabulary_has_the_references_628_atomics():
    assert len(A.ATOMICS) == 628 and (A.N_ACTIONS, A.N_CONDITIONS) == (501, 127)
    assert A.counts_by_name() == PER_NAME
    assert len(set(A.ATOMICS)) == 628
    # the actions come first; the ids the reference's analysis names
    assert all(k == "action" for k, *_ in A.ATOMICS[:501])
    assert all(k == "condition" for k, *_ in A.ATOMICS[501:])
    assert A.text(150) == "stand"
    assert A.text(13) == "attack weakest archer" and A.text(176) == "heal random archer"


def test_every_tree_leaf_maps_onto_one_atomic_of_its_kind():
    seen = {}
    for kind, table in T.LEAVES.items():
        for name, sets in table.items():
            import itertools
            for quals in itertools.product(*sets):
                i = A.atomic_id((kind, (name, *quals)))
                assert A.ATOMICS[i][0] == ("action" if kind == "A" else "condition")
                assert A.ATOMICS[i][1] == name
                assert i not in seen, (quals, seen.get(i))
                seen[i] = quals
    assert A.atomic_id(("A", ("go_to", "t4", "50"))) == A.IDS[("go_to", ("E", "50"))]
    assert A.atomic_id(T.parse("C(in_reach enemy any)")) == A.IDS[
        ("in_reach", ("foe", "them_from_me", "0", "any"))]
    assert A.atomic_id(T.parse("C(in_reach ally me_from_them 2 cavalry)")) == A.IDS[
        ("in_reach", ("friend", "me_from_them", "2", "cavalry"))]
    # the grammar writes every atomic of the vocabulary
    assert A.EXPRESSIBLE == frozenset(range(628))


def test_in_reach_has_a_short_form_that_prints_back():
    for text in ("C(in_reach enemy any)", "C(in_reach ally me_from_them 2 cavalry)",
                 "C(in_reach enemy them_from_me 3 archer)"):
        assert T.unparse(T.parse(text)) == text
    assert T.parse("C(in_reach enemy any)") == T.parse("C(in_reach enemy them_from_me 0 any)")


def test_the_command_lists_the_atomics_and_their_count():
    out = CliRunner().invoke(pb_cli, ["atomics"], catch_exceptions=False).output
    lines = out.splitlines()
    assert len(lines) == 629 and lines[-1].startswith("628 atomics: 501 actions + 127 conditions")
    assert lines[150].split() == ["150", "action", "stand"]
    data = json.loads(CliRunner().invoke(pb_cli, ["atomics", "--json"]).output)
    assert data["count"] == 628 and data["per_name"] == PER_NAME
    assert [r["id"] for r in data["atomics"]] == list(range(628))
