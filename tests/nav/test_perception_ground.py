"""The perception barrier on the ground robots: on the kinematic bicycle the camera moves at
zero input (``ξ = ξ₀ + J u``), so the row's rate is ``∇h·u + L_f h`` with the drift
``L_f h = (∂h/∂ξ)·ξ₀``; both against a central difference of ``h`` along the dynamics (the
barrier's per-step state, mask, support and reference, held), the unicycle (no drift) as
the control, and the joint-space FD gradient refused on robots where ``q̇ ≠ u``."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import ConfigError
from kinova_splat.nav.ground import Bicycle, Unicycle
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.info.fisher import DEFAULT_PARAMS, FisherPrior, n_columns

TAU = 1e-8  # [s] the render is piecewise smooth (alpha cut-offs, integer footprints): a
# tiny step in float64 stays on one smooth piece (1e-6 crosses a kink at some states)
CAM = {"camera_height": 0.3, "camera_pitch": 0.1, "camera_offset": 0.1}
# the whole (small) map masked: the mask is held during a step, its extent is not tested here
WHOLE_MAP = {"r_min": 3.0, "beta1": 0.0, "view_lookahead": ()}
BICYCLE_U = [np.array([0.5, 1.0]), np.array([-1.0, -0.8]), np.array([0.0, 0.0])]
UNICYCLE_U = [np.array([0.4, 0.7]), np.array([0.2, -1.2]), np.array([0.5, 0.0])]


@pytest.fixture(scope="module")
def world():
    return small_world()


def small_world() -> MapView:
    """60 Gaussians 0.8–1.6 m ahead of the origin along +x, around the camera height, with a
    positive random Fisher prior (anisotropic in the means: the range term varies with the
    viewing ray)."""
    rng = np.random.default_rng(0)
    n = 60
    means = rng.uniform([0.8, -0.4, 0.1], [1.6, 0.4, 0.5], (n, 3))
    gmap = GaussianMap.from_arrays(
        means,
        rng.uniform(0.02, 0.05, (n, 3)),
        rng.uniform(0.2, 0.8, (n, 3)),
        rng.uniform(0.5, 0.9, n),
    )
    prior = FisherPrior(n)
    prior.H = rng.lognormal(-2.0, 1.0, (n, n_columns(DEFAULT_PARAMS)))
    return MapView(gmap, fisher_prior=prior)


def _barrier(robot, **kw):
    return PerceptionBarrier(robot, PerceptionConfig(precision="float64", **WHOLE_MAP, **kw))


def _h_along(b, robot, x, u, T_goal=None):
    """``h`` of the barrier after :meth:`compute` at ``x`` as a function of the camera pose,
    per-step state held (mask, support with its ray directions, reference), and the
    central difference ``(h(x₊) − h(x₋)) / 2τ`` with ``x± = robot.step(x, u, ±τ)``."""
    c = b.config
    sup = b.support(robot.camera_pose(x))
    assert sup is not None and sup.n_masked_in_view > 0

    # the divisor of h_p, held during the step (max(I_ref, EIG at x, ref_floor) with
    # h_scale="bounded")
    eig_x, _ = b._eig_on(sup, robot.camera_pose(x), False)
    div = b.reference
    if c.h_scale == "bounded" and b.reference is not None:  # (no I_ref in the absolute mode)
        div = max(b.reference, eig_x, c.ref_floor)

    def h(T):
        eig, _ = b._eig_on(sup, T, False)
        if c.info_threshold_mode == "absolute":
            return eig - c.info_threshold
        kappa = c.info_ratio
        if T_goal is not None:
            kappa, _ = b._goal_fade_position(T, T_goal)
        return (eig - kappa * b.reference) / div

    hp = h(robot.camera_pose(robot.step(x, u, TAU)))
    hm = h(robot.camera_pose(robot.step(x, u, -TAU)))
    return (hp - hm) / (2 * TAU)


def _bicycle_states():
    rng = np.random.default_rng(1)
    return [np.r_[rng.uniform(-0.1, 0.1, 2), rng.uniform(-0.2, 0.2), 0.4] for _ in range(3)]


@pytest.mark.parametrize("mode", ["absolute", "run", "goal", "goal_behind"])
def test_bicycle_rate_with_drift_matches_differences_along_the_dynamics(world, mode):
    robot = Bicycle(**CAM)
    kw = {"info_threshold_mode": mode.split("_")[0]}
    if mode == "absolute":
        kw["info_threshold"] = 0.0  # h is the raw EIG
    if mode.startswith("goal"):
        kw["goal_radius"] = 0.3
    for x in _bicycle_states():
        b = _barrier(robot, **kw)
        goal = None
        if mode.startswith("goal"):  # a goal view 10 cm ahead (behind): inside the fade
            d = 0.1 if mode == "goal" else -0.1
            goal = robot.camera_pose(x + np.array([d * np.cos(x[2]), d * np.sin(x[2]), 0, 0]))
        ctx = StepContext.at(robot, x, np.zeros(2), world, goal=goal)
        v = b.compute(ctx)
        assert v.info.eig > 0
        if mode == "goal_behind":  # the goal view holds less: h_p divides by the view's EIG
            assert v.info.eig > v.info.eig_ref
        assert v.drift is not None and v.drift.shape == (1,)
        drift = float(v.drift[0])
        if mode == "absolute":
            assert v.h[0] == pytest.approx(v.info.eig, rel=1e-12)
        if mode.startswith("goal"):
            assert 0 < b._goal_fade_position(robot.camera_pose(x), goal)[0] < b.config.info_ratio
        scale = abs(drift) + float(np.linalg.norm(v.grad))
        # at v = 0.4 the camera moves at zero input: the drift is a real part of the rate
        assert abs(drift) > 1e-2 * scale
        assert v.grad[0, 0] == 0.0  # the acceleration does not move the camera at first order
        for u in BICYCLE_U:
            fd = _h_along(b, robot, x, u, goal)
            pred = float(v.grad[0] @ u) + drift
            assert pred == pytest.approx(fd, rel=1e-5, abs=1e-6 * scale), (x, u, pred, fd)
            # without the drift the rate is wrong by far more than the tolerance
            assert abs(float(v.grad[0] @ u) - fd) > 1e-3 * scale
        # the filter's row carries the drift: ∇h·u + drift + δ ≥ −α(h)
        rows, _ = b.rows(StepContext.at(robot, x, np.zeros(2), world, goal=goal))
        assert rows.soft
        np.testing.assert_allclose(rows.b, -b.alpha(v.h) - v.drift, rtol=1e-9)


def test_bicycle_at_rest_has_no_drift(world):
    robot = Bicycle(**CAM)
    b = _barrier(robot, info_threshold_mode="absolute", info_threshold=0.0)
    x = np.array([0.0, 0.0, 0.1, 0.0])
    v = b.compute(StepContext.at(robot, x, np.zeros(2), world))
    assert v.info.eig > 0
    np.testing.assert_array_equal(v.drift, [0.0])
    np.testing.assert_array_equal(v.grad, 0.0)  # at rest no input moves the camera either


def test_unicycle_gradient_matches_differences_along_the_dynamics(world):
    robot = Unicycle(**CAM)
    rng = np.random.default_rng(2)
    for _ in range(3):
        x = np.r_[rng.uniform(-0.1, 0.1, 2), rng.uniform(-0.2, 0.2)]
        b = _barrier(robot, info_threshold_mode="absolute", info_threshold=0.0)
        v = b.compute(StepContext.at(robot, x, UNICYCLE_U[0], world))
        assert v.info.eig > 0
        assert v.drift is None  # no camera_drift: the value is as before
        scale = float(np.linalg.norm(v.grad))
        assert scale > 0
        for u in UNICYCLE_U:
            fd = _h_along(b, robot, x, u)
            pred = float(v.grad[0] @ u)
            assert pred == pytest.approx(fd, rel=1e-5, abs=1e-6 * scale), (x, u, pred, fd)


def test_fd_gradient_refuses_robots_whose_state_is_not_the_inputs_integral():
    with pytest.raises(ConfigError, match="camera_drift"):
        PerceptionBarrier(Bicycle(**CAM), PerceptionConfig(gradient="fd"))
    with pytest.raises(ConfigError, match="3 state entries and 2 inputs"):
        PerceptionBarrier(Unicycle(**CAM), PerceptionConfig(gradient="fd"))
    PerceptionBarrier(Bicycle(**CAM), PerceptionConfig())  # the analytic gradient is fine
