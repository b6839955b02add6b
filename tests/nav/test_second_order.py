"""The second-order (exponential) CBF rows of a double integrator: the curvature term against
the analytic Hessian, the whole row against finite differences of ψ₁ along the dynamics, and
forward invariance of seeded episodes around an analytic obstacle."""

import numpy as np
import pytest

from kinova_splat.cbf import BarrierSpec, FilterConfig, MapView, SafetyFilter, build_barriers
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, avar_factor
from kinova_splat.cbf.barriers.second_order import SecondOrderBarrier, SecondOrderInfo
from kinova_splat.cbf.interface import StepContext
from kinova_splat.errors import ConfigError
from kinova_splat.nav.robots import DoubleIntegrator
from kinova_splat.splat.gaussian_map import GaussianMap

SIGMA = 0.01


def _one_gaussian(c=(0.0, 0.0, 0.0)):
    return GaussianMap.from_arrays(
        np.array([c], float), np.full((1, 3), SIGMA), np.full((1, 3), 0.5), np.full(1, 0.9)
    )


def _ball(center, R, n=4000, seed=0):
    """Small Gaussians on the sphere ‖x − c‖ = R (an obstacle with an analytic surface)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return GaussianMap.from_arrays(
        np.asarray(center) + R * d, np.full((n, 3), SIGMA), np.full((n, 3), 0.5), np.full(n, 0.9)
    )


def _barrier(robot, alpha1=5.0, **kw):
    inner = EnvironmentBarrier(robot.kinematic(), margin=0.0, buffer=0.0, **kw)
    return SecondOrderBarrier(inner, alpha1=alpha1)


def _psi(bar, robot, world, x):
    robot.update(x)
    return bar.compute(StepContext(robot, np.zeros(3), world, 0.05))


def test_curvature_matches_the_analytic_hessian_of_one_gaussian():
    robot = DoubleIntegrator(radius=0.1)
    world = MapView(_one_gaussian())
    bar = _barrier(robot)
    rng = np.random.default_rng(0)
    c = avar_factor(0.3) * SIGMA
    for _ in range(20):
        p = rng.normal(size=3)
        p *= rng.uniform(0.3, 1.5) / np.linalg.norm(p)
        v = rng.normal(size=3)
        val = _psi(bar, robot, world, np.r_[p, v])
        d = np.linalg.norm(p)
        n = p / d
        info = val.info
        assert isinstance(info, SecondOrderInfo)
        # one term: h = ‖p‖ − c_ε σ − r (less the reported pruning bound), ∇²h = (I − nnᵀ)/‖p‖
        assert info.h[0] == pytest.approx(d - c - 0.1 - bar.inner.prune_error, abs=1e-9)
        assert info.hdot[0] == pytest.approx(n @ v, rel=1e-9)
        assert info.curvature[0] == pytest.approx((v @ v - (n @ v) ** 2) / d, rel=1e-5, abs=1e-8)
        assert val.h[0] == pytest.approx(n @ v + 5.0 * info.h[0], rel=1e-9)


@pytest.mark.parametrize("beta", [30.0, 300.0])
def test_row_predicts_the_derivative_of_psi_along_the_dynamics(beta):
    """ψ̇₁ = grad·u + drift against a central difference of ψ₁ along ẋ = (v, u), on a
    many-term soft-min (the curvature term includes the soft-min's own coupling)."""
    robot = DoubleIntegrator(radius=0.1)
    world = MapView(_ball([0.0, 0.0, 0.0], 0.5, n=800))
    bar = _barrier(robot, beta=beta)
    rng = np.random.default_rng(1)
    for _ in range(10):
        d = rng.normal(size=3)
        p = d / np.linalg.norm(d) * rng.uniform(0.7, 1.0)
        x = np.r_[p, rng.normal(size=3) * 0.5]
        u = rng.normal(size=3)
        val = _psi(bar, robot, world, x)
        pred = float(val.grad[0] @ u + val.drift[0])
        e = 1e-5
        f = np.r_[x[3:], u]
        fd = (_psi(bar, robot, world, x + e * f).h[0] - _psi(bar, robot, world, x - e * f).h[0]) / (
            2 * e
        )
        assert pred == pytest.approx(fd, rel=1e-4, abs=1e-5)


@pytest.mark.parametrize("mode", ["composite", "per_sphere"])
def test_each_curvature_branch_against_the_analytic_hessian(mode):
    """``composite`` gives the exact curvature (the barrier's own), ``per_sphere`` has none
    and takes the central difference of the gradient: both equal vᵀ∇²h v = (‖v‖² −
    (nᵀv)²)/‖p‖ of one Gaussian, and the drift is that plus α₁ḣ; at rest the term is 0.
    A row beyond the per-sphere activation distance is padding: ψ = +inf, no gradient,
    no drift."""
    robot = DoubleIntegrator(radius=0.1)
    world = MapView(_one_gaussian())
    bar = _barrier(robot, mode=mode, activation=1.0)
    branch = "exact_curvature" if mode == "composite" else "difference_curvature"
    rng = np.random.default_rng(3)
    for _ in range(10):
        p = rng.normal(size=3)
        p *= rng.uniform(0.3, 0.9) / np.linalg.norm(p)
        v = rng.normal(size=3)
        val = _psi(bar, robot, world, np.r_[p, v])
        assert val.info.branches() == {branch}
        d = np.linalg.norm(p)
        n = p / d
        curv = (v @ v - (n @ v) ** 2) / d
        assert val.info.curvature[0] == pytest.approx(curv, rel=1e-6, abs=1e-9)
        assert val.drift[0] == pytest.approx(curv + 5.0 * (n @ v), rel=1e-6, abs=1e-9)
        np.testing.assert_allclose(val.grad[0], n, atol=1e-9)
        rest = _psi(bar, robot, world, np.r_[p, 0.0, 0.0, 0.0])
        assert rest.info.branches() == {"at_rest_curvature"}
        assert rest.info.curvature[0] == 0.0 and rest.drift[0] == 0.0
    if mode == "per_sphere":
        far = _psi(bar, robot, world, np.r_[2.0, 0.0, 0.0, 0.3, -0.2, 0.1])
        assert not far.valid[0] and np.isinf(far.h[0])
        assert not np.any(far.grad) and far.drift[0] == 0.0


def _episode(filt, robot, world_truth, start, goal, steps=240, dt=0.05, v_max=1.0, a_max=2.0):
    """PD toward ``goal`` (SAFER-Splat's nominal, clamped), filtered; the true clearances."""
    x = np.r_[start, np.zeros(3)]
    clear = []
    for _ in range(steps):
        p, v = x[:3], x[3:]
        v_des = np.clip(5.0 * (goal - p), -v_max, v_max) - v
        u_des = np.clip(v_des, -a_max, a_max)
        res = filt.solve(x, u_des)
        x = robot.step(x, res.u, dt)
        clear.append(world_truth(x[:3]))
    return np.array(clear), x


def test_forward_invariance_around_a_ball_over_seeded_trials():
    """Trials whose straight line crosses a ball (radius 0.6) built of Gaussians: the true
    clearance of the robot's sphere to the ball's surface stays ≥ 0 at every step."""
    c, R, r = np.zeros(3), 0.6, 0.1
    robot = DoubleIntegrator(radius=r, a_max=2.0, v_max=1.0)
    world = MapView(_ball(c, R))
    cfg = FilterConfig(
        weighting="identity", speed="fixed", velocity_scale=1.0, next_state_check=False, dt=0.05
    )
    bars = build_barriers(
        [BarrierSpec("second_order", {"inner": {"name": "environment"}, "alpha1": 5.0})], robot
    )
    filt = SafetyFilter(robot, bars, config=cfg, world=world)
    rng = np.random.default_rng(2)
    worst = np.inf
    for k in range(12):
        t = 2 * np.pi * k / 12
        offset = rng.normal(size=3) * 0.1
        start = c + 2.0 * np.array([np.cos(t), np.sin(t), 0.1]) + offset
        goal = c - 2.0 * np.array([np.cos(t), np.sin(t), 0.1]) + offset
        clear, _ = _episode(filt, robot, lambda p: np.linalg.norm(p - c) - R - r, start, goal)
        worst = min(worst, clear.min())
    assert worst >= 0.0


def test_without_the_filter_the_same_trials_collide():
    c, R, r = np.zeros(3), 0.6, 0.1
    robot = DoubleIntegrator(radius=r, a_max=2.0)
    hits = 0
    for k in range(12):
        t = 2 * np.pi * k / 12
        start = 2.0 * np.array([np.cos(t), np.sin(t), 0.1])
        x = np.r_[start, np.zeros(3)]
        for _ in range(240):
            v_des = np.clip(5.0 * (-start - x[:3]), -1, 1) - x[3:]
            x = robot.step(x, np.clip(v_des, -2, 2), 0.05)
            if np.linalg.norm(x[:3] - c) - R - r < 0:
                hits += 1
                break
    assert hits == 12


def test_fallback_brakes_a_double_integrator():
    robot = DoubleIntegrator(radius=0.1, a_max=1.0)
    robot.update(np.r_[0.0, 0, 0, 0.4, -2.0, 0.0])
    assert np.allclose(robot.brake(0.05), [-1.0, 1.0, 0.0])


def test_configuration_errors():
    robot = DoubleIntegrator()
    with pytest.raises(ConfigError):
        build_barriers([BarrierSpec("second_order", {})], robot)
    with pytest.raises(ConfigError):
        build_barriers([BarrierSpec("second_order", {"inner": {"name": "nope"}})], robot)


class _Recorder(EnvironmentBarrier):
    """An environment barrier that records the contexts it is evaluated in."""

    def __init__(self, robot, **kw):
        super().__init__(robot, **kw)
        self.seen = []

    def compute(self, ctx):
        self.seen.append(ctx)
        return super().compute(ctx)


def test_the_inner_barrier_sees_the_step_on_the_kinematic_view():
    """The inner barrier is evaluated on the first-order view at p, with the velocity as its
    reference command and every other field of the step context passed through (a barrier
    with per-motion state or a step bound reads them)."""
    robot = DoubleIntegrator(radius=0.1)
    robot.update(np.r_[0.4, 0.1, 0.2, 0.3, -0.2, 0.1])
    inner = _Recorder(robot.kinematic(), mode="per_sphere")  # no exact curvature: 3 calls
    bar = SecondOrderBarrier(inner)
    goal = np.array([1.0, 2.0, 3.0])
    ctx = StepContext(robot, np.zeros(3), MapView(_one_gaussian()), 0.037, 4, False, goal)
    bar.compute(ctx)
    assert len(inner.seen) == 3
    for k in inner.seen:
        assert k.world is ctx.world and k.dt == 0.037 and k.motion == 4
        assert k.perceive is False and k.goal is goal
        np.testing.assert_array_equal(k.u_ref, robot.velocity)
        assert k.robot.nu == 3 and not hasattr(k.robot, "velocity")
    # the kinematic view is back at p after the difference
    np.testing.assert_array_equal(inner.seen[-1].robot.q, robot.position)


def test_parameters_defaults_and_labels():
    robot = DoubleIntegrator()
    inner = EnvironmentBarrier(robot.kinematic(), label="env_a")
    bar = SecondOrderBarrier(inner)
    # the documented defaults: α₁ = 5 s⁻¹, α₂ linear with γ = 1, η = 1e-4 m
    assert bar.alpha1 == 5.0 and bar.fd_step == 1e-4
    assert bar.alpha(np.array([2.0]))[0] == pytest.approx(2.0)
    assert bar.label == "env_a" and bar.row_names() == inner.row_names()
    assert bar.n_rows() == inner.n_rows()
    assert SecondOrderBarrier(inner, label="mine").label == "mine"
    from kinova_splat.cbf.barrier import LinearClassK

    assert SecondOrderBarrier(inner, alpha=LinearClassK(3.0)).alpha(np.array([1.0]))[0] == 3.0
    from kinova_splat.errors import ParameterError

    for kw in ({"alpha1": 0.0}, {"alpha1": -1.0}, {"fd_step": 0.0}, {"fd_step": -1e-4}):
        (name,) = kw
        with pytest.raises(ParameterError, match=name):
            SecondOrderBarrier(inner, **kw)
    with pytest.raises(ConfigError, match="must be a Barrier"):
        SecondOrderBarrier("environment")
    soft = EnvironmentBarrier(robot.kinematic())
    soft.soft = True
    with pytest.raises(ConfigError, match="hard"):
        SecondOrderBarrier(soft)


def test_from_spec_builds_the_inner_barrier_on_the_kinematic_view():
    from kinova_splat.cbf import SceneInfo
    from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
    from kinova_splat.cbf.registry import build_barrier

    robot = DoubleIntegrator(radius=0.1)
    floor = [((0.0, 0.0, 1.0), 0.0)]
    spec = BarrierSpec(
        "second_order",
        {"inner": {"name": "halfspace", "params": {}}, "alpha1": 2.0, "fd_step": 1e-3},
    )
    bar = build_barrier(spec, robot, SceneInfo(planes=floor))
    assert isinstance(bar, SecondOrderBarrier) and isinstance(bar.inner, HalfSpaceBarrier)
    assert bar.alpha1 == 2.0 and bar.fd_step == 1e-3 and bar.label == bar.inner.label
    # the scene's plane reached the inner barrier: h = z − r at height 0.5
    robot.update(np.r_[0.0, 0.0, 0.5, 0.0, 0.0, -0.4])
    v = bar.compute(StepContext(robot, np.zeros(3), MapView(), 0.05))
    assert v.info.h[0] == pytest.approx(0.5 - bar.inner.radii[0], abs=1e-9)
    assert bar.inner.radii[0] == pytest.approx(0.1 + 0.01)  # r + the default margin
    assert v.h[0] == pytest.approx(-0.4 + 2.0 * v.info.h[0], abs=1e-9)
    # an already-built spec object works as the inner spec, a labelled one keeps its label
    spec2 = BarrierSpec(
        "second_order",
        {"inner": BarrierSpec("halfspace"), "label": "floor2"},
    )
    bar2 = build_barrier(spec2, robot, SceneInfo(planes=floor))
    assert isinstance(bar2.inner, HalfSpaceBarrier) and bar2.label == "floor2"
    with pytest.raises(ConfigError, match="inner"):
        build_barrier(BarrierSpec("second_order", {}), robot)


def test_second_order_log_has_the_inner_diagnostics():
    robot = DoubleIntegrator(radius=0.1)
    robot.update(np.r_[0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    bar = _barrier(robot)
    v = bar.compute(StepContext(robot, np.zeros(3), MapView(_one_gaussian()), 0.05))
    log = v.info.log()
    assert log["h0_min"] == pytest.approx(v.info.h[0])
    assert set(log) == {"h0_min", "env_min_rho", "env_terms"}
    empty = SecondOrderInfo(np.array([np.inf]), np.zeros(1), np.zeros(1), None)
    assert empty.log() == {"h0_min": np.inf}
