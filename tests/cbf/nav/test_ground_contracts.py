"""Contracts of the ground robots (:mod:`kinova_splat.nav.ground`) written against the
survivors of the mutation run (docs/mutation.md): the second-order row of a plant with a
non-trivial ``p̈ = B u + c`` against finite differences of ψ₁, the per-period sphere
displacement bounds as true (and tight) bounds over sampled states and commands, the
geometry against closed-form rigid motion, and the constructors' documented parameters and
checks.  Every expected value is computed here from the physics or the documented formula,
never read back from the code under test."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.barriers.second_order import SecondOrderInfo
from kinova_splat.cbf.interface import StepContext
from kinova_splat.errors import ConfigError, ParameterError, ShapeError
from kinova_splat.nav.ground import Bicycle, BicycleSecondOrder, Unicycle
from kinova_splat.nav.robots import DoubleIntegrator
from kinova_splat.splat.gaussian_map import GaussianMap

SIGMA = 0.01


def _one_gaussian():
    return GaussianMap.from_arrays(
        np.zeros((1, 3)), np.full((1, 3), SIGMA), np.full((1, 3), 0.5), np.full(1, 0.9)
    )


class _PushedSphere(DoubleIntegrator):
    """A sphere whose acceleration is ``p̈ = B u + c``: a skewed, scaled actuator and a
    constant push (wind, a slope), the general plant :class:`BicycleSecondOrder` documents
    (the bicycle itself has ``c = 0``, which hides the ``∇hᵀc`` term)."""

    B = np.array([[1.0, 0.3, 0.0], [-0.2, 0.8, 0.1], [0.0, 0.4, 1.2]])
    c = np.array([0.7, -1.1, 0.4])

    def acceleration_map(self):
        return self.B.copy(), self.c.copy()


def _pushed_barrier(robot, **kw):
    inner = EnvironmentBarrier(robot.kinematic(), margin=0.0, buffer=0.0, activation=1.0, **kw)
    return BicycleSecondOrder(inner, alpha1=2.0)


def _psi(bar, robot, world, x):
    robot.update(x)
    return bar.compute(StepContext(robot, np.zeros(robot.nu), world, 0.05))


# ---------------------------------------------------------------------- second-order rows
def test_row_with_a_drift_term_predicts_the_derivative_of_psi():
    """ψ̇₁ = grad·u + drift along ẋ = (v, B u + c): the row must hold ∇hᵀB as its gradient
    and add ∇hᵀc to the drift (module formula).  The reference is a central difference of
    ψ₁ itself along the declared dynamics, independent of how the row is assembled."""
    robot = _PushedSphere(radius=0.1)
    world = MapView(_one_gaussian())
    bar = _pushed_barrier(robot)
    rng = np.random.default_rng(10)
    for _ in range(8):
        d = rng.normal(size=3)
        p = d / np.linalg.norm(d) * rng.uniform(0.35, 0.7)
        x = np.r_[p, rng.normal(size=3) * 0.5]
        u = rng.normal(size=3)
        val = _psi(bar, robot, world, x)
        assert val.valid is not None and val.valid[0]
        pred = float(val.grad[0] @ u + val.drift[0])
        f = np.r_[x[3:], robot.B @ u + robot.c]
        e = 1e-6
        fd = (_psi(bar, robot, world, x + e * f).h[0] - _psi(bar, robot, world, x - e * f).h[0]) / (
            2 * e
        )
        assert pred == pytest.approx(fd, rel=1e-5, abs=1e-6)
        # the push alone (u = 0) changes ψ₁ by ∇hᵀc: a drift term, not a gradient one
        f0 = np.r_[x[3:], robot.c]
        fd0 = (
            _psi(bar, robot, world, x + e * f0).h[0] - _psi(bar, robot, world, x - e * f0).h[0]
        ) / (2 * e)
        assert float(val.drift[0]) == pytest.approx(fd0, rel=1e-5, abs=1e-6)


def test_padding_rows_stay_padding_with_zero_drift_and_keep_the_diagnostics():
    """A per-sphere row beyond the activation distance is padding (BarrierValue: valid False,
    no gradient, no drift) after the map through ``B`` and ``c``, whatever the push; a live
    row reports the position barrier's diagnostics (SecondOrderInfo: h of the inner barrier,
    here the analytic distance to one Gaussian less the radius and the AV@R shift)."""
    robot = _PushedSphere(radius=0.1)
    world = MapView(_one_gaussian())
    bar = _pushed_barrier(robot, mode="per_sphere")
    far = _psi(bar, robot, world, np.r_[2.0, 0.0, 0.0, 0.3, -0.2, 0.1])
    assert far.valid is not None and not far.valid[0]
    assert far.drift[0] == 0.0 and not np.any(far.grad)
    near = _psi(bar, robot, world, np.r_[0.5, 0.0, 0.0, -0.3, 0.2, 0.0])
    assert near.valid[0] and np.isfinite(near.h[0])
    assert isinstance(near.info, SecondOrderInfo)
    robot.update(np.r_[0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    inner = bar.inner.compute(StepContext(robot.kinematic(), np.zeros(3), world))
    assert near.info.h[0] == pytest.approx(inner.h[0], abs=1e-12)
    assert near.info.h[0] < 0.5 - 0.1 and near.info.h[0] > 0.5 - 0.1 - 5 * SIGMA


def test_a_robot_without_an_acceleration_map_is_named_in_the_error():
    di = DoubleIntegrator()
    bar = BicycleSecondOrder(EnvironmentBarrier(di.kinematic()))
    with pytest.raises(ConfigError, match="DoubleIntegrator has no acceleration_map"):
        bar.evaluate(di, np.zeros(6))


# ---------------------------------------------------------------------- step bounds
def test_bicycle_step_bound_is_a_true_and_attained_bound():
    """Over sampled states and commands of the box, the sphere never moves farther in one
    period than ``|v| dt + ½ a_max dt²`` (the arc length at most; the chord is shorter); the
    straight full-throttle (or full-reverse) command attains it exactly (the straight line
    under constant acceleration, which RK4 integrates exactly)."""
    b = Bicycle(radius=0.2, wheelbase=0.35, v_max=1.2, a_max=3.0, steer_max=0.6)
    rng = np.random.default_rng(11)
    for _ in range(200):
        x = np.r_[rng.normal(size=2), rng.uniform(-np.pi, np.pi), rng.uniform(-1.2, 1.2)]
        u = np.r_[rng.uniform(-3.0, 3.0), rng.uniform(-b.kappa_max, b.kappa_max)]
        dt = rng.uniform(0.01, 0.4)
        b.update(x)
        bound = b.sphere_step_bound(dt)
        assert bound.shape == (1,)
        moved = np.linalg.norm(b.sphere_centers(b.step(x, u, dt)) - b.sphere_centers(), axis=1)
        assert moved[0] <= bound[0] + 1e-9
    for v, a in ((0.8, 3.0), (-0.8, -3.0), (0.0, 3.0)):
        dt = 0.2
        x = np.array([0.3, -0.1, 0.4, v])
        b.update(x)
        want = abs(v) * dt + 0.5 * 3.0 * dt * dt
        moved = np.linalg.norm(b.step(x, [a, 0.0], dt)[:2] - x[:2])
        assert moved == pytest.approx(want, rel=1e-12)
        assert b.sphere_step_bound(dt)[0] == pytest.approx(want, rel=1e-12)


def test_unicycle_step_bound_is_a_true_and_nearly_attained_bound():
    """Each sphere's displacement over sampled commands of the box stays within its bound,
    and the box's corner attains it up to the chord/arc ratio ``sinc(ω dt / 2)`` of a point
    turning about the instantaneous centre (≥ 0.9997 at ω dt = 0.075)."""
    r = Unicycle(radius=0.15, v_max=0.8, omega_max=1.5, lookahead=0.12, v_min=-0.3)
    rng = np.random.default_rng(12)
    dt = 0.05
    for _ in range(200):
        q = np.r_[rng.normal(size=2), rng.uniform(-np.pi, np.pi)]
        u = np.r_[rng.uniform(-0.3, 0.8), rng.uniform(-1.5, 1.5)]
        r.update(q)
        moved = np.linalg.norm(r.sphere_centers(r.step(q, u, dt)) - r.sphere_centers(), axis=1)
        assert np.all(moved <= r.sphere_step_bound(dt) + 1e-12)
    q = np.array([0.2, 0.1, -0.5])
    r.update(q)
    bound = r.sphere_step_bound(dt)
    # arc lengths of the two spheres at the corner (v_max, ω_max): l = 0 and l = 0.12
    assert bound == pytest.approx([0.8 * dt, dt * np.hypot(0.8, 0.12 * 1.5)], rel=1e-12)
    moved = np.linalg.norm(r.sphere_centers(r.step(q, [0.8, 1.5], dt)) - r.sphere_centers(), axis=1)
    assert np.all(moved >= bound * np.sinc(1.5 * dt / (2 * np.pi)) - 1e-12)


# ---------------------------------------------------------------------- geometry
def test_sphere_centres_are_ahead_along_the_heading_at_the_body_height():
    """Rigid geometry: a sphere at offset l sits at (x, y) + l (cosθ, sinθ), at the body
    height (the body does not tilt); ``q`` evaluates at another state and leaves this one."""
    r = Unicycle(radius=0.2, lookahead=0.15, height=0.25)
    r.update([1.0, -2.0, 2.0])
    c = r.sphere_centers()
    assert c == pytest.approx(
        np.array([[1.0, -2.0, 0.25], [1.0 + 0.15 * np.cos(2.0), -2.0 + 0.15 * np.sin(2.0), 0.25]])
    )
    b = Bicycle(radius=0.3, height=0.4)
    b.update([0.5, 0.5, 0.0, 1.0])
    got = b.sphere_centers([-1.0, 3.0, 1.0, -0.5])
    assert got == pytest.approx(np.array([[-1.0, 3.0, 0.4]]))
    assert b.q == pytest.approx([0.5, 0.5, 0.0, 1.0])


def test_spheres_are_one_moving_chassis_as_the_sphere_set_protocol_says():
    """SphereSet: ``body`` [S] all 0 (the chassis), ``moving`` [S] bool, all True.  A
    half-space barrier (which masks the centres with ``moving``) then sees both spheres: its
    h is the log-sum-exp soft-min of the analytic clearances from the wall x = 0."""
    r = Unicycle(radius=0.15, lookahead=0.1)
    assert r.spheres.body.tolist() == [0, 0]
    assert r.spheres.moving.dtype == bool and r.spheres.moving.tolist() == [True, True]
    bar = HalfSpaceBarrier(r, planes=[((1.0, 0.0, 0.0), 0.0)], margin=0.01, beta=50.0)
    th = 2.5
    val = bar.evaluate(r, [0.6, 0.0, th])
    rho = np.array([0.6, 0.6 + 0.1 * np.cos(th)]) - 0.15 - 0.01
    want = -np.log(np.exp(-50.0 * rho).sum()) / 50.0
    assert val.h[0] == pytest.approx(want, rel=1e-12)
    # and the yaw rate acts on it through the look-ahead sphere: ∂ρ₂/∂θ = −0.1 sinθ
    w = np.exp(-50.0 * rho) / np.exp(-50.0 * rho).sum()
    assert val.grad[0] == pytest.approx([w.sum() * np.cos(th), -w[1] * 0.1 * np.sin(th)])


def test_camera_pose_is_a_homogeneous_transform():
    r = Unicycle(camera_height=0.4, camera_offset=0.1)
    T = r.camera_pose([1.0, 2.0, 0.3])
    assert T.shape == (4, 4) and T[3].tolist() == [0.0, 0.0, 0.0, 1.0]
    assert T[:3, 3] == pytest.approx([1.0 + 0.1 * np.cos(0.3), 2.0 + 0.1 * np.sin(0.3), 0.4])


def test_unicycle_camera_path_follows_the_exact_arc_at_every_step():
    """Every row of the path is the camera on the circle of radius v/ω about the centre of
    rotation (closed form), from the current state; the state is left as it is."""
    r = Unicycle(radius=0.15, camera_height=0.35, camera_offset=0.12)
    q = np.array([0.1, 0.2, 0.3])
    r.update(q)
    r.camera_path([0.2, 0.4], 6, 0.1)  # a different path first: no stale rows can pass
    v, w, dt, H = 0.5, -1.0, 0.1, 6
    path = r.camera_path([v, w], H, dt)
    assert path.shape == (H + 1, 3) and r.q == pytest.approx(q)
    centre = q[:2] + v / w * np.array([-np.sin(q[2]), np.cos(q[2])])
    for k in range(H + 1):
        th = q[2] + w * dt * k
        body = centre + v / w * np.array([np.sin(th), -np.cos(th)])
        cam = body + 0.12 * np.array([np.cos(th), np.sin(th)])
        assert path[k] == pytest.approx([*cam, 0.35], abs=1e-12)


def test_bicycle_camera_drift_default_is_the_local_twist_at_zero_input():
    """At u = 0 the camera moves with the body at speed v along the heading: the local twist
    is the central difference of the pose along ẋ = (v cosθ, v sinθ, 0, 0), in camera axes
    (the default reference, as :meth:`camera_jacobian`)."""
    b = Bicycle(camera_height=0.3, camera_pitch=0.2, camera_offset=0.25)
    x = np.array([0.3, -0.4, 0.9, 0.7])
    b.update(x)
    f = np.array([0.7 * np.cos(0.9), 0.7 * np.sin(0.9), 0.0, 0.0])
    e = 1e-6
    Tp, Tm, T0 = b.camera_pose(x + e * f), b.camera_pose(x - e * f), b.camera_pose(x)
    dp = (Tp[:3, 3] - Tm[:3, 3]) / (2 * e)
    want = np.r_[T0[:3, :3].T @ dp, 0.0, 0.0, 0.0]  # no rotation at zero curvature
    assert b.camera_drift() == pytest.approx(want, abs=1e-8)


def test_unicycle_control_box_is_symmetric_in_the_yaw_rate():
    r = Unicycle(v_max=0.6, omega_max=1.2, v_min=-0.2)
    lo, hi = r.control_bounds()
    assert lo.tolist() == [-0.2, -1.2] and hi.tolist() == [0.6, 1.2]


def test_bicycle_brake_stays_in_the_acceleration_box():
    """Documented: ``a = clip(−v/dt, ±a_max)``: at speed 1 m/s over 0.05 s the unclipped
    −20 m/s² exceeds the box and the brake gives −a_max (and +a_max reversing)."""
    b = Bicycle(a_max=2.5)
    b.update([0.0, 0.0, 0.0, 1.0])
    assert b.brake(0.05).tolist() == [-2.5, 0.0]
    b.update([0.0, 0.0, 0.0, -1.0])
    assert b.brake(0.05).tolist() == [2.5, 0.0]


def test_bicycle_at_full_steering_drives_the_circle_of_radius_l_over_tan_delta():
    """Ackermann geometry: with wheelbase L and steering δ the rear axle turns on a circle
    of radius L / tan δ.  δ_max = 1.2 rad (inside (0, π/2), beyond π/3) is accepted."""
    L, delta = 0.5, 1.2
    b = Bicycle(wheelbase=L, steer_max=delta, substeps=40)
    R = L / np.tan(delta)
    assert b.control_bounds()[1][1] == pytest.approx(1.0 / R)
    s = 0.5 * np.pi * R  # a quarter of the circle at 1 m/s
    end = b.step([0.0, 0.0, 0.0, 1.0], [0.0, b.kappa_max], s)
    assert end == pytest.approx([R, R, np.pi / 2, 1.0], abs=1e-8)


# ---------------------------------------------------------------------- constructors
@pytest.mark.parametrize(
    "kw, name",
    [
        ({"wheelbase": 0.0}, "wheelbase"),
        ({"wheelbase": -0.3}, "wheelbase"),
        ({"v_max": 0.0}, "v_max"),
        ({"v_max": -1.0}, "v_max"),
        ({"a_max": 0.0}, "a_max"),
        ({"a_max": -1.0}, "a_max"),
        ({"steer_max": 0.0}, "steer_max"),
        ({"steer_max": -0.2}, "steer_max"),
        ({"steer_max": np.pi / 2}, "steer_max"),
        ({"substeps": 0}, "substeps"),
        ({"substeps": -2}, "substeps"),
        ({"substeps": 2.5}, "substeps"),
        ({"radius": 0.0}, "radius"),
        ({"height": float("nan")}, "height"),
        ({"camera_height": float("nan")}, "camera_height"),
        ({"camera_pitch": 2.0}, "camera_pitch"),
    ],
)
def test_bicycle_rejects_parameters_outside_their_documented_range_by_name(kw, name):
    """wheelbase, v_max, a_max > 0; δ_max ∈ (0, π/2); substeps a positive integer; radius > 0;
    heights finite; pitch ∈ (−π/2, π/2): a ParameterError that names the parameter."""
    with pytest.raises(ParameterError, match=rf"^{name}:"):
        Bicycle(**kw)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"v_max": 0.0}, "v_max"),
        ({"v_max": -0.5}, "v_max"),
        ({"omega_max": 0.0}, "omega_max"),
        ({"omega_max": -1.0}, "omega_max"),
        ({"v_max": 0.5, "v_min": -1.0}, "v_min"),
        ({"v_min": 0.1}, "v_min"),
        ({"lookahead": -0.05}, "lookahead"),
        ({"radius": 0.0}, "radius"),
        ({"radius": -0.1, "lookahead": 0.0}, "radius"),
        ({"height": float("nan")}, "height"),
        ({"camera_height": float("nan")}, "camera_height"),
        ({"camera_pitch": -np.pi / 2}, "camera_pitch"),
    ],
)
def test_unicycle_rejects_parameters_outside_their_documented_range_by_name(kw, name):
    """v_max, omega_max, radius > 0; v_min ∈ [−v_max, 0]; lookahead ≥ 0; heights finite;
    pitch ∈ (−π/2, π/2)."""
    with pytest.raises(ParameterError, match=rf"^{name}:"):
        Unicycle(**kw)


def test_small_positive_limits_are_accepted_and_used():
    """The open lower bounds are at 0, not above: a small positive a_max, ω_max and one RK4
    substep are valid and set the box (and the integration) as given."""
    b = Bicycle(a_max=0.5, substeps=1)
    assert b.control_bounds()[1][0] == 0.5 and b.substeps == 1
    x, u, h = np.array([0.0, 0.0, 0.3, 0.8]), np.array([0.4, 1.5]), 0.3

    def f(s):
        return np.array([s[3] * np.cos(s[2]), s[3] * np.sin(s[2]), s[3] * u[1], u[0]])

    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    assert b.step(x, u, h) == pytest.approx(x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), abs=1e-14)
    r = Unicycle(omega_max=0.5)
    assert r.control_bounds()[1][1] == 0.5
    r = Unicycle(camera_pitch=1.2)  # a steep camera, still inside (−π/2, π/2)
    R = r.camera_pose([0.0, 0.0, 0.0])[:3, :3]
    assert R[:, 2] == pytest.approx([np.cos(1.2), 0.0, -np.sin(1.2)])


def test_unicycle_lookahead_default_given_and_zero():
    """Documented: look-ahead ``radius / 2`` by default; a given one is used; 0 leaves the
    centre sphere only (at the body origin)."""
    r = Unicycle(radius=0.3)
    assert r.lookahead == pytest.approx(0.15) and r.spheres.offset.tolist() == [0.0, 0.15]
    r = Unicycle(radius=0.3, lookahead=0.05)
    assert r.lookahead == 0.05 and r.spheres.offset.tolist() == [0.0, 0.05]
    r = Unicycle(radius=0.3, lookahead=0.0)
    assert r.lookahead == 0.0 and r.spheres.offset.tolist() == [0.0]
    assert r.spheres.radius.tolist() == [0.3]
    r.update([1.0, 2.0, 0.7])
    assert r.sphere_centers() == pytest.approx(np.array([[1.0, 2.0, 0.3]]))


def test_height_defaults_to_the_radius_and_a_given_height_is_used():
    assert Unicycle(radius=0.2).sphere_centers()[:, 2].tolist() == [0.2, 0.2]
    assert Unicycle(radius=0.2, height=0.5).sphere_centers()[:, 2].tolist() == [0.5, 0.5]
    assert Bicycle(radius=0.3).sphere_centers()[:, 2].tolist() == [0.3]
    b = Bicycle(radius=0.3, height=0.45)
    assert b.sphere_centers()[:, 2].tolist() == [0.45]
    assert b.kinematic().sphere_centers()[:, 2].tolist() == [0.45]


def test_a_new_bicycle_rests_at_the_origin_and_its_kinematic_view_agrees():
    """Before any update the state is ``(0, 0, 0, 0)`` [4] and the shared first-order view
    (``kinematic()``) sits at the sphere centre with the speed box ``±v_max`` per axis."""
    b = Bicycle(radius=0.25, v_max=0.7)
    assert b.q.shape == (4,) and not np.any(b.q) and b.speed == 0.0
    assert b.kinematic().sphere_centers() == pytest.approx(b.sphere_centers())
    assert b.kinematic().sphere_centers() == pytest.approx(np.array([[0.0, 0.0, 0.25]]))
    lo, hi = b.kinematic().control_bounds()
    assert hi.tolist() == [0.7, 0.7, 0.7] and lo.tolist() == [-0.7, -0.7, -0.7]


# ---------------------------------------------------------------------- typed errors
@pytest.mark.parametrize(
    "bad_q, bad_u",
    [(np.zeros(2), np.zeros(3)), (np.zeros(4), [np.nan, 0.0]), ([0.0, np.nan, 0.0], [[0.0, 0.0]])],
)
def test_unicycle_state_and_input_errors_name_the_argument(bad_q, bad_u):
    """A wrong shape or a NaN is a ShapeError naming the argument (``as_array``)."""
    r = Unicycle()
    with pytest.raises(ShapeError, match=r"^q:"):
        r.check_q(bad_q)
    with pytest.raises(ShapeError, match=r"^u:"):
        r.step(np.zeros(3), bad_u, 0.1)


@pytest.mark.parametrize(
    "bad_x, bad_u",
    [(np.zeros(3), np.zeros(3)), (np.zeros(5), [np.inf, 0.0]), ([0.0, 0.0, np.nan, 0.0], [1.0])],
)
def test_bicycle_state_and_input_errors_name_the_argument(bad_x, bad_u):
    b = Bicycle()
    with pytest.raises(ShapeError, match=r"^x:"):
        b.check_q(bad_x)
    with pytest.raises(ShapeError, match=r"^u:"):
        b.step(np.zeros(4), bad_u, 0.1)
