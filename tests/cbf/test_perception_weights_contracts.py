"""The perception row's per-Gaussian weights and small helpers against their formulas
(mutation testing, issue 31): the masked set's colour and opacity weights
``Σ 1/(H_prior + λ)``, the range weights ``(w_d / w_rgb) / (dᵀ diag(H_μ) d + λ_μ)``, the
goal fade at and around its radius, and the finite-difference mode's robot check."""

from types import SimpleNamespace

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import (
    PerceptionBarrier,
    PerceptionConfig,
    _check_fd_robot,
)
from kinova_splat.cbf.interface import StepContext
from kinova_splat.errors import ConfigError, KinovaSplatError
from kinova_splat.splat.info.fisher import range_prior
from tests.cbf.test_perception import U_TOWARD
from tests.cbf.test_perception_compute_contracts import world  # noqa: F401


def _read(robot, world, **kw):  # noqa: F811
    bar = PerceptionBarrier(robot, PerceptionConfig(info_threshold_mode="run", **kw))
    q = robot.configuration("home")
    bar.compute(StepContext.at(robot, q, U_TOWARD, world))
    robot.update(q)
    return bar, robot.camera_pose()


def test_masked_weights_are_the_damped_inverse_prior(robot, world):  # noqa: F811
    bar, _ = _read(robot, world)
    idx = bar._index
    assert len(idx) > 0 and bar.lam_color > 0 and bar.lam_opacity > 0
    wc = np.sum(1.0 / (bar.prior_color[idx] + bar.lam_color), axis=1)
    wo = 1.0 / (bar.prior_opacity[idx] + bar.lam_opacity)
    np.testing.assert_allclose(bar._w_color, wc, rtol=1e-12)
    np.testing.assert_allclose(bar._w_opacity, wo, rtol=1e-12)


def test_range_weights_formula_and_modes(robot, world):  # noqa: F811
    bar, T = _read(robot, world, weight_depth=0.7, weight_rgb=1.3)
    idx = bar._index
    pr = range_prior(bar.gmap.means[idx], bar.prior_means[idx], T[:3, 3])
    want = (0.7 / 1.3) / (pr + bar.lam_means)
    np.testing.assert_allclose(bar.range_weights(T[:3, 3]), want, rtol=1e-12)
    assert np.all(want > 0) and bar.lam_means > 0
    none, T = _read(robot, world, geometry_eig="none")
    r = none.range_weights(T[:3, 3])
    assert r.shape == (len(none._index),) and not r.any()


@pytest.mark.parametrize("radius", [0.1, 0.3])
def test_goal_fade_at_and_around_its_radius(robot, radius):
    bar = PerceptionBarrier(robot, PerceptionConfig(goal_radius=radius))
    kappa = bar.config.info_ratio
    goal = np.eye(4)

    def at(p):
        T = np.eye(4)
        T[:3, 3] = p
        return bar._goal_fade_position(T, goal)

    k, g = at([radius, 0.0, 0.0])  # at the radius: the full ask, no gradient
    assert k == kappa and g.shape == (3,) and not g.any()
    k, g = at([0.0, 2 * radius, 0.0])
    assert k == kappa and not g.any()
    k, g = at([0.0, 0.5 * radius, 0.0])  # inside: κ·d/r, gradient κ e / (d r)
    assert k == pytest.approx(0.5 * kappa, rel=1e-12)
    np.testing.assert_allclose(g, [0.0, kappa / radius, 0.0], rtol=1e-12)
    k, g = at([0.0, 0.0, 0.0])  # at the goal: no ask
    assert k == 0.0 and g.shape == (3,) and not g.any()
    k, g = at([1e-13, 0.0, 0.0])
    assert k == 0.0


def test_no_fade_without_a_radius(robot):
    bar = PerceptionBarrier(robot, PerceptionConfig(goal_radius=0.0))
    k, g = bar._goal_fade_position(np.eye(4), np.eye(4))
    assert k == bar.config.info_ratio and g.shape == (3,) and not g.any()


class _NoState:
    nu = 3

    @property
    def q(self):
        raise KinovaSplatError("no state yet")


def test_finite_difference_robot_check():
    class Skid:  # a state of 4 and 2 inputs: q̇ ≠ u
        nu, nq = 2, 4

    with pytest.raises(ConfigError, match=r"Skid has 4 state entries and 2 inputs"):
        _check_fd_robot(Skid())
    # without nq, the state's size (from q)
    with pytest.raises(ConfigError, match="has 5 state entries"):
        _check_fd_robot(SimpleNamespace(nu=3, q=np.zeros(5)))
    _check_fd_robot(SimpleNamespace(nu=3, q=np.zeros(3)))
    _check_fd_robot(_NoState())  # no state yet: checked again in compute

    class Drifting:
        nu, nq = 2, 2
        camera_drift = staticmethod(lambda **kw: np.zeros(6))

    with pytest.raises(ConfigError, match="Drifting's camera moves at zero input"):
        _check_fd_robot(Drifting())
