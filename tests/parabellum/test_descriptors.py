"""The handcrafted descriptor, the reference's and ours, on outcomes computed by hand."""

import numpy as np
import pytest
from game.components import archive_dim, side_behaviours
from game.config import ConfigError, build, resolve
from game.model import BLUE, RED, Outcome
from game_parabellum import Battle, Handcrafted


def outcome(mean_health, remaining_health, end_step):
    return Outcome(0.0, 0.0, features={
        "mean_health": np.array(mean_health, np.float32),
        "remaining_health": np.array(remaining_health, np.float32),
        "end_step": np.array([end_step], np.float32)})


class Steps:
    n_steps = 100


def test_the_reference_variant_is_each_sides_own_health_and_the_time_with_cosine():
    d = Handcrafted()
    d.bind(Steps(), None)
    assert (d.variant, d.metric, d.dim, d.per_side) == ("reference", "cosine", 4, True)
    assert d.needs == {"mean_health", "end_step"}
    # Red's units keep 75 % of their health on average, Blue's 25 %; decided at step 40 of 100:
    # [red 0.75, time 40 / 100, blue 0.25, time 0.40]
    b = d.describe([outcome([0.75, 0.25], [0.5, 0.1], 40)], None)
    np.testing.assert_allclose(b, [[0.75, 0.40, 0.25, 0.40]], rtol=1e-6)
    assert b.dtype == np.float32
    # each side's archives hold only its own pair
    assert archive_dim(d) == 2
    np.testing.assert_allclose(side_behaviours(d, b, RED), [[0.75, 0.40]], rtol=1e-6)
    np.testing.assert_allclose(side_behaviours(d, b, BLUE), [[0.25, 0.40]], rtol=1e-6)
    assert d.describe([], None).shape == (0, 4)


def test_our_variant_is_both_sides_remaining_health_and_the_time_euclidean():
    d = Handcrafted(variant="ours")
    d.bind(Steps(), None)
    assert (d.metric, d.dim, d.per_side) == ("euclidean", 2, False)
    # remaining health 50 % (Red) and 10 % (Blue): mean 0.30; time 40 / 100
    b = d.describe([outcome([0.75, 0.25], [0.5, 0.1], 40)], None)
    np.testing.assert_allclose(b, [[0.30, 0.40]], rtol=1e-6)
    assert d.describe([], None).shape == (0, 2)
    with pytest.raises(ValueError, match="descriptor.variant must be one of reference, ours"):
        Handcrafted(variant="paper")


def test_mean_health_is_each_sides_mean_unit_share_when_the_battle_is_decided():
    ev = Battle(units=1, steps=12, probes=3, batch=1)
    n = ev.n_units  # 10: Red's spearman, archer, cavalry, healer, grenadier, then Blue's
    full = np.array([24, 2, 12, 2, 2] * 2, np.float32)
    hs = np.tile(full, (12, 1))
    hs[2:, 0] = 12  # Red's spearman at half health from step 3 ...
    hs[6:, 0] = 24  # ... healed back to full at step 7, after the battle was decided
    hs[4:, 5:] = 0  # every Blue unit dead at step 5
    o = ev._outcome(np.zeros((12, n, 2), np.float32), hs, np.zeros((n, 7), np.float32),
                    np.zeros((n, 2), np.float32))
    assert o.features["end_step"].tolist() == [5]
    # at step 5 Red's units hold 12/24, 1, 1, 1, 1 of their health: mean 4.5 / 5 = 0.9;
    # Blue's none (the sums at the end would say Red 42/42 = 1 and Blue 0)
    np.testing.assert_allclose(o.features["mean_health"], [0.9, 0.0], rtol=1e-6)
    np.testing.assert_allclose(o.features["remaining_health"], [1.0, 0.0], rtol=1e-6)
    d = Handcrafted()
    d.bind(ev, None)
    # [0.9, 5 / 12, 0, 5 / 12]
    np.testing.assert_allclose(d.describe([o], None), [[0.9, 5 / 12, 0.0, 5 / 12]], rtol=1e-6)


def test_the_variant_is_a_descriptor_option(parabellum):
    config = resolve("parabellum")
    assert config.descriptor == {"variant": "reference"}
    comps = build(config)
    assert (comps.descriptor.metric, comps.descriptor.dim, comps.descriptor.per_side) == (
        "cosine", 4, True)
    ours = build(resolve("parabellum", sets={"descriptor": {"variant": "ours"}}))
    assert (ours.descriptor.metric, ours.descriptor.dim, ours.descriptor.per_side) == (
        "euclidean", 2, False)
    with pytest.raises(ConfigError, match="variant"):
        resolve("parabellum", sets={"descriptor": {"variant": "paper"}})
