"""The second-order rows' padding, their parameter checks and their configuration
defaults.  (Written against the survivors of the mutation run, docs/mutation.md.)"""

import numpy as np
import pytest

from kinova_splat.cbf import BarrierSpec, MapView, SceneInfo
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, avar_factor
from kinova_splat.cbf.barriers.second_order import SecondOrderBarrier
from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.registry import build_barrier
from kinova_splat.errors import ParameterError
from kinova_splat.nav.robots import DoubleIntegrator
from tests.nav.test_second_order import SIGMA, _barrier, _one_gaussian, _psi


def test_padding_rows_and_rows_whose_difference_leaves_the_activation_are_dropped():
    """A per-sphere row beyond the activation distance is padding: ψ = +inf, no gradient,
    no drift, and its diagnostics say so (h = inf, ḣ = 0, curvature 0).  A row live at p
    whose difference point p + η v̂ lies beyond the activation distance has no defined
    difference: it is dropped too."""
    robot = DoubleIntegrator(radius=0.1)
    world = MapView(_one_gaussian())
    bar = _barrier(robot, mode="per_sphere", activation=1.0)
    far = _psi(bar, robot, world, np.r_[2.0, 0.0, 0.0, 0.3, -0.2, 0.1])
    assert not far.valid[0] and np.isinf(far.h[0])
    assert not np.any(far.grad) and far.drift[0] == 0.0
    assert np.isinf(far.info.h[0]) and far.info.hdot[0] == 0.0
    assert far.info.curvature[0] == 0.0
    c = avar_factor(0.3) * SIGMA
    d = bar.inner.activation - 0.5 * bar.fd_step + c + bar.inner.radii[0]
    edge = _psi(bar, robot, world, np.r_[d, 0.0, 0.0, 0.4, 0.0, 0.0])
    robot.update(np.r_[d, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert bar.inner.compute(StepContext(robot.kinematic(), np.zeros(3), world)).valid[0]
    assert not edge.valid[0] and np.isinf(edge.h[0]) and edge.drift[0] == 0.0


def test_parameter_errors_name_the_parameter():
    robot = DoubleIntegrator()
    inner = EnvironmentBarrier(robot.kinematic())
    for kw in ({"alpha1": 0.0}, {"alpha1": -1.0}, {"fd_step": 0.0}, {"fd_step": -1e-4}):
        (name,) = kw
        with pytest.raises(ParameterError, match=rf"^{name}:"):
            SecondOrderBarrier(inner, **kw)
    ok = SecondOrderBarrier(inner, alpha1=0.5, fd_step=0.5)
    assert ok.alpha1 == 0.5 and ok.fd_step == 0.5


def test_configured_rows_take_the_documented_defaults_and_a_class_k_function():
    robot = DoubleIntegrator(radius=0.1)
    spec = BarrierSpec(
        "second_order",
        {"inner": {"name": "halfspace"}, "alpha": {"kind": "linear", "gamma": 4.0}},
    )
    bar = build_barrier(spec, robot, SceneInfo(planes=[((0.0, 0.0, 1.0), 0.0)]))
    assert bar.alpha1 == 5.0 and bar.fd_step == 1e-4
    assert bar.alpha(np.array([0.5]))[0] == pytest.approx(2.0)
