"""Physical plausibility: no energy from nowhere, and no robots living in the air."""

import numpy as np
import pymunk
import pytest
from game_wrestling.duel import centre_of_mass
from game_wrestling.physics import (
    AIR_DAMPING,
    GRAVITY,
    RESPONSE,
    TIMESTEP,
    Params,
    _add_robot,
    _arena,
    plan_body,
    response_gain,
    simulate,
)

COLUMN = np.array([[0, 0, 0, 0, 0], [0, 0, 6, 0, 0], [0, 0, 6, 0, 0], [0, 0, 6, 0, 0],
                   [0, 0, 6, 0, 0]])
PASSIVE = np.array([[0] * 5] * 4 + [[0, 0, 1, 0, 0]])
BODIES = {
    "column": COLUMN,
    "rigid block": np.ones((5, 5), dtype=int),
    "soft block": np.full((5, 5), 2),
    "walker": np.array([[6, 6, 2, 0, 5], [3, 5, 0, 0, 1], [1, 1, 6, 4, 4], [2, 0, 0, 1, 0],
                        [2, 0, 0, 0, 0]]),
}


def drop_energies(grid, lift=3.0, steps=150, air=AIR_DAMPING):
    """Mechanical energy at every timestep of a passive robot dropped ``lift`` voxels.

    Kinetic (with the time-centred velocity, the mean of the velocities before and after the
    last substep: pymunk moves positions with the old velocity, then updates the velocity, so
    positions and velocities are half a substep apart) + gravitational + spring potential.
    """
    params = Params(amplitude=0.0)  # no actuation: every rest length stays at rest
    plan = plan_body(np.asarray(grid), params)
    assert len(plan.actuated) == 0
    space = pymunk.Space()
    space.gravity = (0.0, -GRAVITY)
    space.damping = air
    space.iterations = params.iterations
    space.collision_slop = 0.01
    _arena(space, params.arena)
    bodies = []
    _add_robot(space, plan, 1.0, 1, bodies)
    for b in bodies:
        b.position = (b.position.x + 10.0, b.position.y + lift)

    def state():
        return (np.array([tuple(b.position) for b in bodies]),
                np.array([tuple(b.velocity) for b in bodies]))

    def energy(pos, vel):
        d = np.linalg.norm(pos[plan.springs[:, 0]] - pos[plan.springs[:, 1]], axis=1)
        return (0.5 * (plan.mass * (vel**2).sum(axis=1)).sum()
                + (plan.mass * GRAVITY * pos[:, 1]).sum()
                + 0.5 * (plan.stiffness * (d - plan.rest) ** 2).sum())

    pos, vel = state()
    energies = [energy(pos, vel)]
    h = TIMESTEP / params.substeps
    for _ in range(steps):
        for _ in range(params.substeps):
            before = vel
            space.step(h)
            pos, vel = state()
        energies.append(energy(pos, 0.5 * (before + vel)))
    return np.array(energies), plan.mass.sum()


@pytest.mark.parametrize("air", [AIR_DAMPING, 1.0], ids=["air damping", "no air damping"])
@pytest.mark.parametrize("name", sorted(BODIES))
def test_a_dropped_passive_robot_never_gains_energy(name, air):
    lift = 3.0
    e, mass = drop_energies(BODIES[name], lift=lift, air=air)
    gains = np.diff(e)
    scale = mass * GRAVITY * lift  # the energy the drop releases
    # measured: at most 3e-5 of it, all in the first timestep (the time-centred velocity
    # starts half a substep late); the landing dissipates most of it
    assert gains[gains > 0].sum() < 1e-3 * scale
    assert e.max() - e[0] < 1e-3 * scale
    assert e[0] - e[-1] > 0.5 * scale


def test_the_actuator_response_is_evogyms_first_order_lag():
    assert RESPONSE == pytest.approx(1 - 0.994**30)  # 30 updates of 0.006 each per step
    assert response_gain(RESPONSE, 12) == pytest.approx(0.3297, abs=1e-4)
    assert response_gain(1.0, 12) == 1.0
    # the filter it stands for: iterate it on the target sine and measure its steady swing
    r, t = RESPONSE, np.arange(1200)
    target, e = np.sin(2 * np.pi * t / 12), np.zeros(len(t))
    for i in range(1, len(t)):
        e[i] = e[i - 1] + r * (target[i - 1] - e[i - 1])
    assert np.abs(e[-120:]).max() == pytest.approx(response_gain(r, 12), rel=0.02)


def column_heights(**params):
    p = Params(**params)
    column, passive = plan_body(COLUMN, p), plan_body(PASSIVE, p)
    sim = simulate(column, passive, p)
    return centre_of_mass(sim.points[:, : sim.n_left], column.mass)[1:, 1]


def test_a_column_of_vertical_actuators_does_not_live_in_the_air():
    # at rest its centre of mass is 2 voxels up; with the full swing (response 1, the first
    # behaviour) it hopped 17.6 voxels high on average; with EvoGym's response, 3.7
    assert column_heights().mean() < 5.0
    assert column_heights(response=1.0).mean() > 10.0
