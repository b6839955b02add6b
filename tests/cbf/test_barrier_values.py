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
            live = np.ones(h.size, bool) if valid is None else valid  # None: every row live
            ref = np.ones(v.h.size, bool) if v.valid is None else v.valid
            np.testing.assert_array_equal(live, ref, err_msg=b.label)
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


def test_unknown_space_bound_at_the_edge_of_a_grid_without_the_outside_shell(robot):
    """Without the outside shell (``outside=False``) nothing is indexed beyond the grid box,
    yet a centre beyond it counts as inside: a sphere 0.5 mm below the box's top face, pushed
    up, must get no bound (or a true one), never one above the value at ``q + u·dt``."""
    from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier

    q = robot.configuration("home")
    robot.update(q)
    moving = np.asarray(robot.spheres.moving, bool)
    top = robot.sphere_centers()[moving][:, 2].max()
    v = 0.02
    lower = np.array([-0.7, -0.8, top + 0.0005 - 41 * v])
    g = OccupancyGrid(lower=tuple(lower), upper=(0.9, 0.8, lower[2] + 41 * v), voxel=v)
    g.log_odds[:] = -g.clamp  # all free but a far unknown block
    g.touched[:] = True
    g.log_odds[:3, :3, :3] = 0.0
    g.touched[:3, :3, :3] = False
    world = MapView(occupancy=g)
    bar = UnknownSpaceBarrier(robot, outside=False)
    dt = 0.02
    ctx = StepContext(robot, np.zeros(robot.nu), world, dt)
    value = bar.compute(ctx)
    assert value.h[0] > 0.1
    rng = np.random.default_rng(1)
    lo, hi = robot.control_bounds()
    left = 0
    for scale in (0.1, 0.3, 1.0):
        for _ in range(60):
            u = scale * rng.uniform(lo, hi)
            robot.update(q)
            lb = bar.next_value_bound(ctx, value, u)
            robot.update(q + dt * u)
            out = bar.cells.inside(robot.sphere_centers()[moving]).any()
            left += bool(out)
            if lb is not None:
                h1 = bar.compute(StepContext(robot, np.zeros(robot.nu), world, dt)).h[0]
                assert lb[0] <= h1 + 1e-12, (scale, lb[0], h1)
    assert left > 0  # some commands do take a centre out of the box


def test_the_shortcuts_return_the_commands_of_the_full_check(robot):
    """On the same states, a fresh filter with the next-state shortcuts and one without
    (``next_state_bounds=False``) return the same commands (to the last digits the
    soft-mins' warm start leaves), while the shortcut settles checks without evaluating
    them."""
    from kinova_splat.cbf import FilterConfig, SafetyFilter

    rng = np.random.default_rng(12)
    gmap = random_map(rng, 3000, lo=(0.6, -0.5, 0.0))
    world = MapView(gmap, occupancy=_grid(robot, rng, 0.55, holes=0.0))
    names = ("joint_limits", "self_collision", "environment", "unknown_space")

    def make(flag):
        bars = build_barriers([BarrierSpec(n) for n in names], robot)
        cfg = FilterConfig(near_velocity_scale=1.0, next_state_bounds=flag)
        return SafetyFilter(robot, bars, config=cfg, world=world)

    home = robot.configuration("home")
    states, q = [], home.copy()
    goal = home + rng.normal(size=robot.nq) * 0.8
    walker = make(True)
    for _ in range(40):  # states along one filtered motion
        u_ref = np.clip(10.0 * (goal - q), -robot.v_max, robot.v_max)
        states.append((q.copy(), u_ref))
        q = q + walker.config.dt * walker.solve(q, u_ref).u
    proven = 0
    for q, u_ref in states:
        fast, full = make(True), make(False)
        a, b = fast.solve(q, u_ref), full.solve(q, u_ref)
        assert a.fallback == b.fallback
        # the map view's grid indices (and the soft-mins' warm start in them) are shared by
        # both filters, so the rows at q differ in the last digits (below the pruning bound)
        np.testing.assert_allclose(a.u, b.u, atol=1e-5)
        proven += fast.next_state_proven
    assert proven > 0
