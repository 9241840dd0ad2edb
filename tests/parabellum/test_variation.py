"""The variation operator: every operator keeps trees valid, children stay within 100 leaves."""

import numpy as np
from game_parabellum import trees as T
from game_parabellum import variation as V
from hypothesis import given, settings
from hypothesis import strategies as st


@st.composite
def tree_pairs(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    return (T.random_tree(rng, draw(st.integers(0, 4))),
            T.random_tree(rng, draw(st.integers(0, 4))), rng)


@settings(max_examples=200)
@given(tree_pairs(), st.sampled_from(sorted(V._FUNCTIONS)))
def test_each_operator_keeps_trees_valid(pair, name):
    a, b, rng = pair
    child = V._FUNCTIONS[name](a, b, rng)
    assert T.invalid_reason(child) is None
    assert T.parse(T.unparse(child)) == child


@settings(max_examples=100)
@given(tree_pairs())
def test_what_each_operator_does_to_the_size(pair):
    a, b, rng = pair
    n = T.n_nodes(a)
    assert T.n_nodes(V.add(a, b, rng)) in (n + 1, n + 2, n + 3)  # a leaf, a composite, a wrap
    assert T.n_nodes(V.change(a, b, rng)) == n
    assert T.n_nodes(V.replace(a, b, rng)) == n
    deleted = V.delete(a, b, rng)
    assert T.n_nodes(deleted) < n or T.n_nodes(deleted) > n  # removes, or adds when it cannot
    assert T.n_nodes(V.crossover(a, b, rng)) > n


def test_change_alters_exactly_one_node():
    rng = np.random.default_rng(0)
    a = T.parse("F(S(C(in_sight enemy any), A(attack closest any)), A(move toward closest "
                "enemy archer))")
    for _ in range(50):
        child = V.change(a, a, rng)
        diff = [p for (p, x), (_, y) in zip(T.walk(a), T.walk(child), strict=True)
                if (x[0], x[1] if x[0] in "AC" else None) != (y[0], y[1] if y[0] in "AC"
                                                              else None)]
        assert len(diff) == 1


def test_operators_are_drawn_with_the_papers_probabilities(monkeypatch):
    calls = []
    for name in V._FUNCTIONS:
        monkeypatch.setitem(V._FUNCTIONS, name,
                            lambda a, b, rng, name=name: calls.append(name) or a)
    m = V.Mutation()
    rng = np.random.default_rng(0)
    tree = T.parse("F(A(stand), A(attack closest any))")
    for _ in range(20000):
        m.vary([tree, tree], rng, "red", None)
    # the paper ("Behavior Tree as Controller"): delete 35 %, add 21 %, change 7 %, replace 7 %,
    # crossover 30 %; written out here, never read from V.OPERATORS. Seeded, so the shares are
    # fixed; the tolerance is 5 binomial standard deviations, sqrt(p (1 - p) / n): 0.017 for
    # 35 %, 0.009 for 7 %, while any swap of two different probabilities moves a share >= 0.05
    paper = {"delete": 0.35, "add": 0.21, "change": 0.07, "replace": 0.07, "crossover": 0.30}
    n = len(calls)
    assert n == 20000 and set(calls) == set(paper)
    for name, p in paper.items():
        sd = (p * (1 - p) / n) ** 0.5
        share = calls.count(name) / n
        assert abs(share - p) < 5 * sd, (
            f"vary chose {name} in {share:.2%} of {n} children; the paper says {p:.0%} "
            f"(tolerance {5 * sd:.2%})")
    assert m.n_parents == 2


def test_children_over_100_leaves_are_drawn_again():
    big = ("F", tuple(("A", ("attack", "random", "any")) for _ in range(99)))
    m = V.Mutation()
    rng = np.random.default_rng(1)
    sizes = []
    for _ in range(300):
        child = m.vary([big, big], rng, "red", None)
        assert T.invalid_reason(child) is None
        sizes.append(len(T.leaves(child)))
    assert max(sizes) == 100 and min(sizes) < 99  # grows to the limit, never past it


def test_long_evolution_stays_valid():
    space, m = V.Trees(), V.Mutation()
    rng = np.random.default_rng(2)
    pool = [space.sample(rng, "blue") for _ in range(8)]
    for _ in range(3000):
        i, j = rng.integers(len(pool), size=2)
        child = m.vary([pool[i], pool[j]], rng, "blue", space)
        assert space.validate(child, "blue") is None
        pool.append(child)
    assert max(len(T.leaves(t)) for t in pool) <= T.MAX_LEAVES


def test_random_trees_have_bounded_depth():
    rng = np.random.default_rng(3)

    def depth(node):
        return 0 if node[0] in "AC" else 1 + max(depth(c) for c in node[1])

    for d in (0, 1, 3):
        assert max(depth(T.random_tree(rng, d)) for _ in range(200)) <= d
    assert T.random_tree(rng, 0)[0] == "A"


def test_reference_random_trees_have_the_references_shape():
    rng = np.random.default_rng(5)
    trees = [T.random_tree_reference(rng, 3) for _ in range(2000)]

    def depth(node):
        return 0 if node[0] in "AC" else 1 + max(depth(c) for c in node[1])

    assert max(depth(t) for t in trees) <= 3
    # the root's depth is uniform in 0..3: a lone leaf a quarter of the time (cleaning can
    # only add to it, when all children are equal)
    lone = np.mean([t[0] in "AC" for t in trees])
    assert 0.24 < lone < 0.30
    for t in trees:
        for _, node in T.walk(t):
            if node[0] in "SF":
                assert 2 <= len(node[1]) <= 3 and len(set(node[1])) == len(node[1])
    leaves = [leaf for t in trees for leaf in T.leaves(t)]
    assert 0.45 < np.mean([leaf[0] == "A" for leaf in leaves]) < 0.55
    assert V.Trees().sample(np.random.default_rng(0), "red") == T.random_tree_reference(
        np.random.default_rng(0), 3)
    assert V.Trees(init_shape="ours").sample(np.random.default_rng(0), "red") == T.random_tree(
        np.random.default_rng(0), 3)


def test_clean_removes_duplicate_siblings_and_single_children():
    a, c = ("A", ("stand",)), ("C", ("is_type", "archer"))
    assert T.clean(("S", (a, a))) == a
    assert T.clean(("F", (("S", (c, c)), a, a))) == ("F", (c, a))
