"""The duel as a user sees it: who wins, symmetry, determinism, metrics, blow-ups."""

import numpy as np
import pytest
from game.executors import EvaluationJob, ProcessExecutor
from game.model import Matchup
from game_wrestling import Duel, morphology
from game_wrestling.duel import closer_fractions, voxel_centres
from game_wrestling.physics import TIMESTEP, BlowUp, Params, _check_trajectory, plan_body

SHORT = 80  # timesteps: enough for robots to meet, short enough for tests


def random_pairs(n, seed=0):
    rng = np.random.default_rng(seed)
    return [(morphology.sample(rng), morphology.sample(rng)) for _ in range(n)]


@pytest.fixture(scope="module")
def duel():
    return Duel()


# with EvoGym's actuator response the walker covers ~7 of the 14.5 voxels to the centre
# (1.09 voxels/s); with none (domain.response=1, the first behaviour) it gallops there
@pytest.mark.parametrize("response, within, speed", [(None, 6.0, 0.8), (1.0, 1.0, 2.0)])
def test_a_walker_heads_for_the_centre_and_beats_a_twitcher(walker, twitcher, response, within,
                                                            speed):
    duel = Duel() if response is None else Duel(response=response)
    for red, blue, side in ((walker, twitcher, "red"), (twitcher, walker, "blue")):
        (o,) = duel.evaluate([Matchup(red, blue, 0)])
        assert o.valid
        w = getattr(o.trajectory, side).astype(float)
        t = o.trajectory.blue if side == "red" else o.trajectory.red
        w_x, t_x = np.abs(w[..., 0].mean(axis=1)), np.abs(t[..., 0].mean(axis=1))
        arrival = int(np.argmax(w_x < within))  # first timestep this close to the centre
        assert 0 < arrival < 190
        assert t_x[: arrival + 1].min() > 8.0  # the twitcher is still near its wall
        assert o.fitness(side) >= 0.9
        v = o.features["velocity"]
        assert (v[0] if side == "red" else v[1]) > speed  # voxels per second toward the centre


def test_mirrored_duels_mirror_exactly(duel):
    pairs = random_pairs(6, seed=3)
    ab = duel.evaluate([Matchup(a, b, 0) for a, b in pairs])
    ba = duel.evaluate([Matchup(b, a, 0) for a, b in pairs])
    for x, y in zip(ab, ba, strict=True):
        assert x.valid and y.valid
        assert (x.fitness_red, x.fitness_blue) == (y.fitness_blue, y.fitness_red)
        np.testing.assert_array_equal(x.features["velocity"], y.features["velocity"][::-1])
        np.testing.assert_array_equal(x.features["bounce"], y.features["bounce"][::-1])
        mirrored = y.trajectory.blue.copy()
        mirrored[..., 0] *= -1
        np.testing.assert_array_equal(x.trajectory.red, mirrored)


def test_mirror_images_stay_mirror_images_until_they_touch(walker):
    # no canonical-order trick here: one simulation, a robot against its own mirror image
    params = Params(steps=SHORT)
    plan = plan_body(walker, params)
    from game_wrestling.physics import simulate

    sim = simulate(plan, plan, params)
    left, right = sim.points[:, : sim.n_left], sim.points[:, sim.n_left :].copy()
    right[..., 0] *= -1
    apart = left[..., 0].max(axis=1) < -0.7  # 2 radii from x = 0: no contact yet
    assert apart[:40].all()
    np.testing.assert_array_equal(left[apart], right[apart])


def test_fitness_is_zero_sum_in_half_steps_and_a_robot_against_itself_draws(duel, walker):
    outcomes = duel.evaluate([Matchup(a, b, 0) for a, b in random_pairs(6, seed=4)])
    for o in outcomes:
        assert o.fitness_red + o.fitness_blue == 1.0
        half_points = o.fitness_red * 2 * duel.n_steps
        assert abs(half_points - round(half_points)) < 1e-9
    (same,) = duel.evaluate([Matchup(walker, walker.copy(), 0)])
    assert (same.fitness_red, same.fitness_blue) == (0.5, 0.5)


def test_ties_count_half_to_each():
    d_red = np.array([1.0, 2.0, 3.0, 4.0])
    d_blue = np.array([2.0, 2.0, 1.0, 4.0 + 1e-12])
    assert closer_fractions(d_red, d_blue) == (0.5, 0.5)  # one win each, two ties
    assert closer_fractions(d_red, d_red + 1) == (1.0, 0.0)


def test_duels_do_not_depend_on_the_seed_the_batch_or_the_process():
    duel = Duel(steps=SHORT)
    matchups = [Matchup(a, b, seed) for seed, (a, b) in enumerate(random_pairs(4, seed=5))]
    here = duel.evaluate(matchups)
    reseeded = duel.evaluate([Matchup(m.red, m.blue, 99) for m in matchups])
    with ProcessExecutor(EvaluationJob(Duel(steps=SHORT)), workers=2) as pool:
        there = pool.map(matchups)
    for a, b, c in zip(here, reseeded, there, strict=True):
        assert (a.fitness_red, a.valid) == (b.fitness_red, b.valid) == (c.fitness_red, c.valid)
        for key in a.features:
            np.testing.assert_array_equal(a.features[key], c.features[key])
        np.testing.assert_array_equal(a.trajectory.red, c.trajectory.red)


def test_features_have_the_declared_meaning(duel, walker, twitcher):
    (o,) = duel.evaluate([Matchup(walker, twitcher, 0)])
    assert set(o.features) == set(duel.features)
    red = o.trajectory.red.astype(np.float64)
    plan = plan_body(walker, duel.params)
    com = (red * (plan.mass / plan.mass.sum())[None, :, None]).sum(axis=1)
    duration = duel.n_steps * TIMESTEP
    assert o.features["velocity"][0] == pytest.approx((com[-1, 0] - com[0, 0]) / duration,
                                                      rel=1e-5)
    assert o.features["height"][0] == pytest.approx(com[1:, 1].mean(), rel=1e-5)
    assert o.features["bounce"][0] == pytest.approx(com[1:, 1].std(), rel=1e-4)
    positions = o.features["voxel_positions"].reshape(5, 2, 25, 2)
    assert positions.dtype == np.float32
    # the last probe is the last timestep; an empty slot of the walker (row 0, col 3) sits
    # at its centre of mass
    np.testing.assert_allclose(positions[-1, 0, 3], com[-1], atol=1e-4)


def test_voxel_centres_fill_empty_slots_with_the_centre_of_mass():
    g = np.zeros((5, 5), np.int8)
    g[4, 0:2] = [1, 3]
    plan = plan_body(g)
    points = plan.start[None]
    com = np.array([[7.0, 8.0]])
    out = voxel_centres(points, plan, com, 5)
    assert out.shape == (1, 25, 2)
    np.testing.assert_allclose(out[0, 20], points[0][plan.voxels[0]].mean(axis=0))
    np.testing.assert_allclose(out[0, 21], points[0][plan.voxels[1]].mean(axis=0))
    assert (out[0, :20] == com).all() and (out[0, 22:] == com).all()


@pytest.mark.parametrize("damage, reason", [
    (lambda p: p.__setitem__((50, 3, 0), np.nan), "non-finite"),
    (lambda p: p.__setitem__((60, 3, 0), 40.0), "left the arena"),
    (lambda p: p.__setitem__((70, 3, 1), -5.0), "left the arena"),
])
def test_a_trajectory_out_of_bounds_is_a_blow_up_with_its_timestep(damage, reason, walker):
    params = Params(steps=SHORT)
    plan = plan_body(walker, params)
    from game_wrestling.physics import simulate

    points = simulate(plan, plan, params).points.copy()
    damage(points)
    with pytest.raises(BlowUp, match=reason) as info:
        _check_trajectory(points, plan, plan, 16.0)
    assert info.value.timestep in (50, 60, 70)


def test_a_stretched_spring_is_a_blow_up(walker):
    params = Params(steps=4)
    plan = plan_body(walker, params)
    points = np.repeat(np.concatenate([plan.start, plan.start * [-1, 1]])[None], 5, axis=0)
    a, b = plan.springs[0]
    points[3, b] = points[3, a] + [0.0, 3.5]  # that spring is now 3.5 voxels long
    with pytest.raises(BlowUp, match="a spring stretched past its bound") as info:
        _check_trajectory(points, plan, plan, 16.0)
    assert info.value.timestep == 3


def test_blow_ups_and_bad_robots_are_invalid_outcomes_never_exceptions():
    # too few substeps for rigid voxels, and the full actuator swing to shake them apart
    unstable = Duel(substeps=1, steps=120, response=1.0)
    rigid = np.full((5, 5), 1, np.int8)
    rigid[2, 2] = 3
    actuators = np.full((5, 5), 3, np.int8)  # every voxel a horizontal actuator
    disconnected = np.zeros((5, 5), np.int8)
    disconnected[0, 0], disconnected[4, 4] = 3, 1
    outcomes = unstable.evaluate([Matchup(rigid, actuators, 0), Matchup(disconnected, actuators, 0),
                                  Matchup(np.zeros(3), actuators, 0)])
    assert [o.valid for o in outcomes] == [False, False, False]
    assert "blew up" in outcomes[0].reason
    assert "bad red robot: all non-empty voxels must be 4-connected" == outcomes[1].reason
    assert outcomes[2].reason.startswith("bad robot:")
    assert all(o.fitness_red == o.fitness_blue == 0.0 for o in outcomes)


# EvoGym's actuator response (a third of the target swing) leaves about 30 % of random robots
# moving > 1 voxel (300 robots: benchmarks/wrestling_heights.py; these 40: 27.5 %) and half
# > 0.5 voxel; without it (domain.response=1) 66 % moved > 1 voxel (these 40: 60 %)
@pytest.mark.parametrize("response, share", [(None, 0.4), (1.0, 0.5)])
def test_many_random_robots_move(response, share):
    duel = Duel() if response is None else Duel(response=response)
    outcomes = duel.evaluate([Matchup(a, b, 0) for a, b in random_pairs(20, seed=6)])
    moved = np.abs(np.concatenate([o.features["velocity"] for o in outcomes if o.valid]))
    threshold = 0.5 if response is None else 1.0
    assert np.mean(moved * duel.n_steps * TIMESTEP > threshold) > share


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="domain.amplitude"):
        Duel(amplitude=1.5)
    with pytest.raises(ValueError, match="domain.response"):
        Duel(response=0.0)
    with pytest.raises(ValueError, match="domain.substeps"):
        Duel(substeps=0)
    with pytest.raises(ValueError, match="domain.arena"):
        Duel(arena=10.0)
