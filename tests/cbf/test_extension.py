"""Extending the filter without touching cbf/: a barrier and a robot written in this file.

* ``camera_ceiling`` is a barrier registered here and listed by name in a controller's
  configuration; it runs in a filtered MuJoCo episode of the Gen3 and keeps the camera
  below a height that the nominal command drives it through.
* :class:`PointRobot` is a sphere with velocity input that implements the robot protocol
  (:class:`kinova_splat.cbf.interface.RobotState`) in a few lines; the environment barrier
  keeps it off a wall of Gaussians it is driven into.
"""

import numpy as np
import pytest

from kinova_splat.cbf import (
    Barrier,
    BarrierSpec,
    BarrierValue,
    MapView,
    RobotState,
    SafetyFilter,
    StepContext,
    build_barriers,
)
from kinova_splat.cbf.registry import available_barriers, register_barrier
from kinova_splat.cbf.splat_cbf import ControllerConfig, SplatCBFController
from kinova_splat.errors import ConfigError
from kinova_splat.splat.gaussian_map import GaussianMap
from tests.cbf.helpers import fd_grad


@register_barrier("camera_ceiling")
class CameraCeiling(Barrier):
    """``h = z_max − z_cam``: the camera stays below a horizontal plane (one row)."""

    def __init__(self, robot, z_max: float = 1.0, alpha=None, label=None):
        super().__init__(alpha, label=label)
        self.z_max = float(z_max)

    def n_rows(self):
        return 1

    def compute(self, ctx: StepContext) -> BarrierValue:
        z = ctx.robot.camera_pose()[2, 3]
        J = ctx.robot.camera_jacobian(reference="world")  # [6, nu]
        return BarrierValue(np.array([self.z_max - z]), -J[2:3])


def test_a_barrier_from_a_test_file_runs_in_a_filtered_episode(env):
    from kinova_splat.cbf.nominal import NominalController
    from kinova_splat.nbv import look_at_pose

    assert "camera_ceiling" in available_barriers()
    robot = env.robot
    home = robot.configuration("home")
    z0 = robot.camera_pose(home)[2, 3]
    z_max = z0 + 0.05
    goal = look_at_pose(robot.camera_pose(home)[:3, 3] + [0.0, 0.0, 0.25], env.target)

    def episode(specs):
        ctrl = SplatCBFController(robot, ControllerConfig(barriers=specs))
        nominal = NominalController(env.model, robot, dt=env.control_dt)
        env.reset(home)
        zs, logs = [], []
        for _ in range(120):
            q = env.q_ref
            u_ref = nominal.compute(q, position=goal[:3, 3], rotation=goal[:3, :3])
            res, log = ctrl.step(q, u_ref)
            assert not res.fallback
            env.step(res.u)
            zs.append(robot.camera_pose(env.q_ref)[2, 3])
            logs.append(log)
        return np.array(zs), logs

    base = [BarrierSpec("joint_limits"), BarrierSpec("self_collision")]
    free, _ = episode(base)
    assert free.max() > z_max + 0.05  # the nominal command goes through the ceiling
    zs, logs = episode([*base, BarrierSpec("camera_ceiling", {"z_max": z_max})])
    assert zs.max() <= z_max + 1e-3  # first-order row, PD-tracked plant: within 1 mm
    assert zs.max() > z_max - 0.02  # and it does get there: the row is what stops it
    h = np.array([lg["h_camera_ceiling"] for lg in logs])
    assert h.min() >= -1e-3 and np.all(np.isfinite(h))
    assert all(lg["h_min"] <= lg["h_camera_ceiling"] for lg in logs)


def test_registry_errors_list_the_valid_choices(robot):
    with pytest.raises(ConfigError, match="available: .*camera_ceiling"):
        build_barriers([BarrierSpec("no_such_barrier")], robot)
    with pytest.raises(ConfigError, match=r"unknown parameter\(s\) \['zmax'\]; valid: .*z_max"):
        build_barriers([BarrierSpec("camera_ceiling", {"zmax": 1.0})], robot)
    with pytest.raises(ConfigError, match="valid: .*info_ratio"):
        build_barriers([BarrierSpec("perception", {"info_rato": 1.0})], robot)
    with pytest.raises(ConfigError, match="already registered"):
        register_barrier("environment")(CameraCeiling)
    with pytest.raises(ConfigError, match="alpha"):
        build_barriers([BarrierSpec("camera_ceiling", {"alpha": {"kind": "cubic"}})], robot)
    bars = build_barriers(
        [BarrierSpec("camera_ceiling", {"alpha": {"kind": "tanh", "gamma": 3, "scale": 0.5}})],
        robot,
    )
    assert bars[0].alpha(np.array([10.0]))[0] == pytest.approx(1.5)


class PointRobot:
    """A sphere of radius ``radius`` at ``p`` with velocity input ``u = ṗ`` (``nu = 3``).

    Everything the environment barrier and the filter need, nothing from kinova_splat.
    """

    nu = 3

    def __init__(self, radius=0.05, v_max=1.0):
        self.spheres = type(
            "Spheres",
            (),
            {"radius": np.array([radius]), "body": np.array([0]), "moving": np.array([True])},
        )()
        self.v_max = np.full(3, v_max)
        self._p = np.zeros(3)

    @property
    def q(self):
        return self._p.copy()

    def check_q(self, q):
        return np.asarray(q, float).reshape(3)

    def update(self, q):
        self._p = self.check_q(q).copy()

    def control_bounds(self):
        return -self.v_max, self.v_max.copy()

    def sphere_centers(self):
        return self._p[None, :]

    def point_rows(self, bodies, points, directions):
        return np.asarray(directions, float)  # ṗ = u: the Jacobian is the identity

    def camera_pose(self, q=None):
        T = np.eye(4)
        T[:3, 3] = self._p if q is None else q
        return T

    def camera_jacobian(self, q=None, reference="local"):
        return np.vstack([np.eye(3), np.zeros((3, 3))])

    def camera_path(self, u, horizon, dt):
        return self._p + np.arange(horizon + 1)[:, None] * dt * np.asarray(u)[None, :]


def _wall(n=3000, seed=0):
    """Gaussians on the plane x = 1 (|y|, |z| < 0.5)."""
    rng = np.random.default_rng(seed)
    means = np.c_[np.ones(n), rng.uniform(-0.5, 0.5, (n, 2))]
    return GaussianMap.from_arrays(
        means, np.full((n, 3), 0.01), np.full((n, 3), 0.5), np.full(n, 0.9)
    )


def test_a_point_robot_from_a_test_file_runs_through_the_filter():
    robot = PointRobot()
    assert isinstance(robot, RobotState)  # the structural protocol
    wall = _wall()
    bars = build_barriers([BarrierSpec("environment")], robot)
    world = MapView(wall)
    # the environment barrier's gradient against finite differences along the inputs
    env_bar = bars[0]
    for p in ([0.6, 0.0, 0.0], [0.8, 0.1, -0.2]):
        v = env_bar.evaluate(robot, np.array(p), world)
        G = fd_grad(lambda x: env_bar.evaluate(robot, x, world).h, np.array(p), 1e-6)
        np.testing.assert_allclose(v.grad, G, rtol=1e-4, atol=1e-7)
    filt = SafetyFilter(robot, bars, world=world)
    rng = np.random.default_rng(1)
    dt, collided_unfiltered, min_h = 0.02, 0, np.inf
    for _ in range(10):  # seeded starts, each driven straight into the wall
        start = np.array([0.3, *rng.uniform(-0.3, 0.3, 2)])
        goal = start + [1.0, 0.0, 0.0]
        p_f, p_u = start.copy(), start.copy()
        gap_f, gap_u = np.inf, np.inf
        for _ in range(100):
            u_ref = np.clip(2.0 * (goal - p_f), -1, 1)
            res = filt.solve(p_f, u_ref)
            assert not res.fallback
            p_f = p_f + dt * res.u
            min_h = min(min_h, res.h_min)
            p_u = p_u + dt * np.clip(2.0 * (goal - p_u), -1, 1)
            r = robot.spheres.radius[0]
            gap_f = min(gap_f, np.min(np.linalg.norm(wall.means - p_f, axis=1)) - r)
            gap_u = min(gap_u, np.min(np.linalg.norm(wall.means - p_u, axis=1)) - r)
        collided_unfiltered += gap_u < 0
        assert gap_f > 0.0  # never touches a Gaussian mean, at any step
        assert p_f[0] > 0.8  # and it did approach the wall
    assert min_h >= -1e-6
    assert collided_unfiltered == 10
