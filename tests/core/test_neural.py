"""game.neural: MLP policies as genomes, their operators, and action selection, on hand cases."""

import math

import numpy as np
import pytest
from game.neural import MLP, GaussianMutation, IsoLineDD, NeuralPolicies, choose, squash


def test_the_flat_layout_is_row_major_weights_then_biases_layer_by_layer():
    linear = MLP(2, 2, hidden="")
    flat = np.array([1, 2, 3, 4, 10, 20], dtype=np.float32)  # W = [[1, 2], [3, 4]], b = [10, 20]
    assert linear.n_params == 6
    assert linear.forward(flat, np.array([1.0, 0.0])).tolist() == [11.0, 22.0]
    assert linear.forward(flat, np.array([0.0, 1.0])).tolist() == [13.0, 24.0]
    assert MLP(3, 2, hidden="4").n_params == 3 * 4 + 4 + 4 * 2 + 2
    assert MLP(3, 2, hidden="4").weight_mask.sum() == 3 * 4 + 4 * 2


@pytest.mark.parametrize("activation, expected",
                         [("tanh", 2 * math.tanh(0.5) + 0.5), ("relu", 0.5 + 0.5)])
def test_a_hidden_layer_applies_its_activation_and_the_output_is_linear(activation, expected):
    mlp = MLP(2, 1, hidden=(2,), activation=activation)
    # W1 = identity, b1 = 0, W2 = [1, -1], b2 = 0.5; input (0.5, -0.5)
    flat = np.array([1, 0, 0, 1, 0, 0, 1, -1, 0.5], dtype=np.float32)
    assert mlp.forward(flat, np.array([0.5, -0.5]))[0] == pytest.approx(expected, rel=1e-6)


def test_a_batch_of_policies_evaluates_each_row_with_its_own_weights():
    linear = MLP(2, 2, hidden="")
    a = np.array([1, 2, 3, 4, 10, 20], dtype=np.float32)
    b = np.array([0, 1, 1, 0, 0, 0], dtype=np.float32)  # swaps the two inputs
    obs = np.array([[1.0, 0.0], [5.0, 7.0]])
    assert linear.forward(np.stack([a, b]), obs).tolist() == [[11.0, 22.0], [7.0, 5.0]]
    # several observations per policy (the units of a side)
    many = linear.forward(np.stack([a, b]), np.array([[[1.0, 0.0], [0.0, 1.0]]] * 2))
    assert many.tolist() == [[[11.0, 22.0], [13.0, 24.0]], [[0.0, 1.0], [1.0, 0.0]]]


def test_the_same_network_runs_under_jax_jit():
    import jax
    import jax.numpy as jnp

    mlp = MLP(2, 1, hidden=(2,))
    flat = np.array([1, 0, 0, 1, 0, 0, 1, -1, 0.5], dtype=np.float32)
    out = jax.jit(lambda f, o: mlp.forward(f, o, xp=jnp))(jnp.asarray(flat),
                                                          jnp.asarray([[0.5, -0.5]]))
    assert float(out[0, 0]) == pytest.approx(2 * math.tanh(0.5) + 0.5, rel=1e-5)


def test_choose_is_the_best_legal_action_or_a_softmax_draw_over_the_legal_ones():
    logits = np.array([[1.0, 3.0, 2.0], [0.0, 0.0, 0.0]])
    assert choose(logits).tolist() == [1, 0]  # ties go to the lowest index
    assert choose(logits, mask=np.array([[1, 0, 1], [0, 1, 1]])).tolist() == [2, 1]
    # softmax of (0, ln 3) is (1/4, 3/4): inverse CDF at u
    two = np.array([[0.0, math.log(3.0)]] * 3)
    assert choose(two, u=np.array([0.2, 0.26, 0.99])).tolist() == [0, 1, 1]
    # an illegal entry is never drawn, however large its logit
    masked = np.array([[0.0, 100.0, math.log(3.0)]] * 3)
    legal = np.array([[True, False, True]] * 3)
    assert choose(masked, legal, u=np.array([0.2, 0.3, 0.999999])).tolist() == [0, 2, 2]
    with pytest.raises(ValueError, match="no legal action"):
        choose(np.zeros((1, 2)), np.zeros((1, 2), dtype=bool))


def test_squash_maps_outputs_into_the_action_bounds():
    out = squash(np.array([0.0, 50.0, -50.0]), low=np.array([-1.0, 0.0, 2.0]), high=3.0)
    assert out.tolist() == pytest.approx([1.0, 3.0, 2.0])


def test_genomes_are_valid_float32_round_trip_and_size_counts_connections():
    space = NeuralPolicies.build(red=(3, 2), blue=(4, 5), hidden="4", density=1.0)
    rng = np.random.default_rng(0)
    red, blue = space.sample(rng, "red"), space.sample(rng, "blue")
    assert red.dtype == np.float32 and red.shape == (26,) and blue.shape == (4 * 4 + 4 + 4 * 5 + 5,)
    assert space.validate(red, "red") is None and space.validate(blue, "blue") is None
    assert "expected 45 weights" in space.validate(red, "blue")
    assert space.validate(np.full(26, np.nan), "red") == "weights must be finite floats"
    assert np.array_equal(space.from_json(space.to_json(red)), red)  # exact, via JSON floats
    assert space.size(red) == 20 and space.size(blue) == 36  # every connection, no bias
    sparse = NeuralPolicies.build(red=(3, 2), hidden="4", density=0.0)
    assert sparse.size(sparse.sample(rng, "red")) == 0


def test_gaussian_mutation_keeps_the_parents_structure_unless_it_prunes_or_grows():
    space = NeuralPolicies.build(red=(3, 2), hidden="4")
    mlp = space.mlp("red")
    parent = mlp.init(np.random.default_rng(1))
    parent[:6] = 0.0  # six absent connections
    child = GaussianMutation(sigma=0.1, prune=0.0, grow=0.0).vary(
        [parent], np.random.default_rng(2), "red", space)
    assert child.dtype == np.float32 and space.validate(child, "red") is None
    assert (child[:6] == 0).all() and space.size(child) == space.size(parent) == 14
    assert (child[~mlp.weight_mask] != 0).all()  # biases (0 in the parent) are mutated too
    gone = GaussianMutation(prune=1.0, grow=0.0).vary([parent], np.random.default_rng(3), "red",
                                                      space)
    assert space.size(gone) == 0
    full = GaussianMutation(prune=0.0, grow=1.0).vary([parent], np.random.default_rng(3), "red",
                                                      space)
    assert space.size(full) == 20


def test_iso_line_dd_steps_along_the_line_between_the_parents():
    space = NeuralPolicies.build(red=(3, 2), hidden="4")
    rng = np.random.default_rng(4)
    x1, x2 = space.sample(rng, "red"), space.sample(rng, "red")
    line = IsoLineDD(iso_sigma=0.0, line_sigma=0.5, prune=0.0, grow=0.0)
    child = line.vary([x1, x2], np.random.default_rng(5), "red", space).astype(np.float64)
    # child - x1 = t (x2 - x1) for one t: the operator's line term alone
    d, step = x2.astype(np.float64) - x1, child - x1
    t = step @ d / (d @ d)
    assert t != 0 and np.allclose(step, t * d, atol=1e-6)
    same = line.vary([x1, x1], np.random.default_rng(6), "red", space)
    assert np.array_equal(same, x1)  # no isotropic noise, no line: the parent
    a = IsoLineDD().vary([x1, x2], np.random.default_rng(7), "red", space)
    b = IsoLineDD().vary([x1, x2], np.random.default_rng(7), "red", space)
    assert np.array_equal(a, b)  # deterministic given the generator


def test_the_core_registers_both_operators_with_their_options():
    from game.plugins import registry

    reg = registry()
    assert reg.get("variations", "neural-iso-line-dd").factory is IsoLineDD
    assert reg.get("variations", "neural-iso-line-dd").options == {
        "iso_sigma": 0.01, "line_sigma": 0.2, "prune": 0.01, "grow": 0.01}
    assert reg.get("variations", "neural-gaussian").options == {
        "sigma": 0.05, "prune": 0.01, "grow": 0.01}


def test_bad_architectures_are_one_line_errors():
    with pytest.raises(ValueError, match="comma-separated layer widths"):
        MLP(2, 2, hidden="32;32")
    with pytest.raises(ValueError, match="unknown activation 'sigmoid'"):
        MLP(2, 2, activation="sigmoid")
    with pytest.raises(ValueError, match="expected 6 weights"):
        MLP(2, 2, hidden="").forward(np.zeros(5), np.zeros(2))
