"""``Barrier.values``: the value-only evaluation the filter's next-state check uses must
report exactly what ``compute`` reports (from the same warm start of the composite
soft-mins), for every barrier that overrides it (and the default for the others), at
random configurations, including unknown-space states with a sphere centre inside the
obstacle region."""

import numpy as np
import pytest

from kinova_splat.cbf import BarrierSpec, MapView, build_barriers
from kinova_splat.cbf.barrier import Barrier
from kinova_splat.cbf.interface import StepContext
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.helpers import random_map

NAMES = ("joint_limits", "self_collision", "singularity", "environment", "halfspace")


def _grid(robot, rng, free_radius, holes=0.03):
    """Unknown space around a free ball of ``free_radius`` about the arm, with a share
    ``holes`` of its voxels left unknown."""
    g = OccupancyGrid(lower=(-0.7, -0.8, -0.12), upper=(0.9, 0.8, 1.3), voxel=0.04)
    robot.update(robot.configuration("home"))
    c0 = robot.sphere_centers().mean(axis=0)
    ijk = np.stack(np.meshgrid(*[np.arange(n) for n in g.shape], indexing="ij"), -1)
    X = g.lower + (ijk + 0.5) * g.voxel
    ball = np.linalg.norm(X - c0, axis=-1) < free_radius
    u = rng.uniform(size=g.shape)
    g.log_odds[ball & (u >= holes)] = -g.clamp
    g.touched[ball & (u >= holes)] = True
    return g


@pytest.mark.parametrize("free_radius", [0.6, 0.25])  # 0.25: some centres inside
def test_values_equal_compute(robot, free_radius):
    rng = np.random.default_rng(3)
    world = MapView(random_map(rng, 3000), occupancy=_grid(robot, rng, free_radius))
    bars = build_barriers([BarrierSpec(n) for n in NAMES + ("unknown_space",)], robot)
    overridden = {type(b).__name__ for b in bars if type(b).values is not Barrier.values}
    assert {"SelfCollisionBarrier", "EnvironmentBarrier", "UnknownSpaceBarrier"} <= overridden
    home = robot.configuration("home")
    inside_seen = False
    for _ in range(12):
        q = home + rng.normal(size=robot.nq) * 0.3
        robot.update(q)
        ctx = StepContext(robot, np.zeros(robot.nu), world, 0.02)
        for b in bars:
            b.compute(ctx)  # the soft-min's warm start (its last closest pair) settles here
            h, valid = b.values(ctx)
            v = b.compute(ctx)
            np.testing.assert_array_equal(h, v.h, err_msg=b.label)
            if v.valid is not None and valid is not None:
                np.testing.assert_array_equal(valid, v.valid, err_msg=b.label)
            if b.label == "unknown_space" and v.info.softmin is None:
                inside_seen = True  # a centre inside the obstacle region set h
    if free_radius < 0.3:
        assert inside_seen


@pytest.mark.parametrize("name", ["environment", "unknown_space"])
def test_next_value_bound_is_a_lower_bound_at_the_next_state(robot, name):
    """``next_value_bound(ctx, value, u)`` ≤ the value the barrier reports at ``q + u·dt``
    for random commands of the box and of 10 % and 30 % of it (None where it makes no
    claim: a sphere could move its own radius), and it is tight for ``u = 0``
    (within the pruning bound)."""
    rng = np.random.default_rng(5)
    world = MapView(random_map(rng, 3000), occupancy=_grid(robot, rng, 0.55, holes=0.0))
    (bar,) = build_barriers([BarrierSpec(name)], robot)
    lo, hi = robot.control_bounds()
    home = robot.configuration("home")
    dt, checked = 0.02, 0
    for k in range(12):
        q = home + rng.normal(size=robot.nq) * 0.15
        robot.update(q)
        ctx = StepContext(robot, np.zeros(robot.nu), world, dt)
        v = bar.compute(ctx)
        if not np.isfinite(v.h[0]):
            continue
        lb0 = bar.next_value_bound(ctx, v, np.zeros(robot.nu))
        if lb0 is None:  # a centre inside the obstacle region
            continue
        assert v.h[0] - 2 * bar.prune_error - 1e-12 <= lb0[0] <= v.h[0] + 1e-12
        for scale in (0.1, 0.3, 1.0):
            for _ in range(3):
                u = scale * rng.uniform(lo, hi)
                robot.update(q)
                lb = bar.next_value_bound(ctx, v, u)
                if lb is None:
                    continue
                robot.update(q + dt * u)
                ctx1 = StepContext(robot, np.zeros(robot.nu), world, dt)
                h1 = bar.compute(ctx1).h[0]
                assert lb[0] <= h1 + 1e-12, (k, scale, lb[0], h1)
                assert lb[0] <= bar.compute(ctx1).h[0] + 1e-12  # after the warm start too
                checked += 1
        robot.update(q)
    assert checked >= 30


def test_filtered_commands_meet_the_next_state_condition_where_a_bound_proved_it(robot):
    """Along filtered motions (environment and unknown-space rows over a random map and
    grid), every solved command meets the discrete CBF condition
    ``h(q + u·dt) ≥ (1 − γ·dt)·h(q) − tol`` of both soft-min rows, evaluated afresh,
    including the steps whose check a next-value bound settled without evaluating."""
    from kinova_splat.cbf import FilterConfig, SafetyFilter

    rng = np.random.default_rng(11)
    gmap = random_map(rng, 3000, lo=(0.6, -0.5, 0.0))  # in front of the arm at home
    world = MapView(gmap, occupancy=_grid(robot, rng, 0.55, holes=0.0))
    names = ("joint_limits", "self_collision", "environment", "unknown_space")
    # full speed near obstacles too: the one-step second-order loss is largest there
    cfg = FilterConfig(near_velocity_scale=1.0)
    bars = build_barriers([BarrierSpec(n) for n in names], robot)
    filt = SafetyFilter(robot, bars, config=cfg, world=world)
    fresh = {b.label: b for b in build_barriers([BarrierSpec(n) for n in names[2:]], robot)}
    home = robot.configuration("home")
    robot.update(home)
    ctx0 = StepContext(robot, np.zeros(robot.nu), world, 0.02)
    assert all(b.compute(ctx0).h[0] > 0.05 for b in fresh.values())  # a safe start
    dt, tol, steps = filt.config.dt, filt.config.next_state_tol, 0
    for _ in range(3):
        q = home.copy()
        goal = home + rng.normal(size=robot.nq) * 0.8
        for _ in range(60):
            res = filt.solve(q, np.clip(10.0 * (goal - q), -robot.v_max, robot.v_max))
            q_next = q + dt * res.u
            if not res.fallback:
                robot.update(q_next)
                ctx1 = StepContext(robot, np.zeros(robot.nu), world, dt)
                for label, bar in fresh.items():
                    h0 = float(res.values[label].h[0])
                    gamma = bar.alpha.gamma
                    h1 = bar.compute(ctx1).h[0]
                    assert h1 >= (1.0 - gamma * dt) * h0 - tol - 1e-9, (label, h0, h1)
                steps += 1
            q = q_next
    assert steps >= 150
    assert filt.next_state_proven > 0  # the bound settled some checks
