"""The perception row's construction (mutation testing, issue 31): its class-K default,
softness, buffer and label, every validation boundary of its configuration, the
``"relative"`` alias of the per-motion threshold, and the finite-difference mode's robot
check.  Each test states the contract a caller relies on."""

from types import SimpleNamespace

import pytest

from kinova_splat.cbf.barrier import LinearClassK, TanhClassK
from kinova_splat.cbf.barriers.perception import PerceptionBarrier
from kinova_splat.errors import ConfigError, UnknownNameError


def test_defaults_soft_row_tanh_class_k_no_buffer_and_its_label(robot):
    bar = PerceptionBarrier(robot)
    assert bar.soft is True and bar.buffer == 0.0 and bar.label == "perception"
    assert isinstance(bar.alpha, TanhClassK)
    assert (bar.alpha.gamma, bar.alpha.scale) == (10.0, 1.0)
    assert PerceptionBarrier(robot, label="p2").label == "p2"
    own = PerceptionBarrier(robot, alpha={"kind": "linear", "gamma": 3.0})
    assert isinstance(own.alpha, LinearClassK) and own.alpha.gamma == 3.0


@pytest.mark.parametrize(
    "fields",
    [
        {"occupancy_speed": 1.0},
        {"occupancy_margin": 0.0},
        {"occupancy_weight": 1.0},
        {"occupancy_weight": 0.0, "info_threshold_mode": "absolute"},
        {"geometry_eig": "none"},
        {"ref_floor": 1e-9},
    ],
)
def test_accepted_boundaries(robot, fields):
    bar = PerceptionBarrier(robot, **fields)
    for k, v in fields.items():
        assert getattr(bar.config, k) == v


@pytest.mark.parametrize(
    "fields, match",
    [
        ({"occupancy_speed": 0.0}, "occupancy_speed"),
        ({"occupancy_speed": 1.5}, "occupancy_speed"),
        ({"occupancy_floor": 0.0}, "occupancy_floor"),
        ({"occupancy_weight": 1.5}, "occupancy_weight"),
        ({"occupancy_weight": 0.5, "info_threshold_mode": "absolute"}, "absolute"),
        ({"ref_floor": 0.0}, "ref_floor"),
        ({"occupancy_margin": -0.01}, "occupancy_margin"),
        ({"bogus_field": 1}, "bogus_field"),
    ],
)
def test_rejected_configurations_are_config_errors(robot, fields, match):
    with pytest.raises(ConfigError, match=match):
        PerceptionBarrier(robot, **fields)


def test_unknown_mode_names_are_typed_errors(robot):
    for fields in ({"gradient": "FD"}, {"geometry_eig": "NONE"}, {"info_threshold_mode": "x"}):
        with pytest.raises(UnknownNameError):
            PerceptionBarrier(robot, **fields)


@pytest.mark.parametrize("mode, resets", [("motion", True), ("relative", True), ("goal", False)])
def test_a_new_motion_resets_the_reference_only_in_the_per_motion_modes(robot, mode, resets):
    """``"relative"`` is the former name of ``"motion"``: both forget ``I_ref`` when a new
    motion starts; the goal mode keeps it (it recomputes its own every step)."""
    bar = PerceptionBarrier(robot, info_threshold_mode=mode)
    world = SimpleNamespace(token=1, version=1)
    bar._version = (1, 1)  # the map is read: only the motion changes
    bar._motion = 0
    bar.reference = 5.0
    bar._refresh(SimpleNamespace(world=world, motion=1))
    assert (bar.reference is None) is resets


def test_finite_difference_mode_checks_the_robot(robot):
    """``gradient="fd"`` needs ``q̇ = u``: a robot whose camera drifts at zero input is
    refused (the analytic mode accepts it)."""
    drifting = SimpleNamespace(camera_drift=lambda: None, nu=2, nq=2)
    with pytest.raises(ConfigError, match="camera_drift"):
        PerceptionBarrier(drifting, gradient="fd")
    PerceptionBarrier(drifting, gradient="analytic")
    PerceptionBarrier(robot, gradient="fd")


@pytest.mark.parametrize("geometry", ["range", "full", "none"])
def test_before_any_map_the_row_sees_nothing(robot, geometry):
    """A barrier that has not read a map yet (its initial state) has no support, no
    information and no range weights at any camera pose, with or without the gradient."""

    bar = PerceptionBarrier(robot, geometry_eig=geometry)
    T = robot.camera_pose(robot.configuration("home"))
    assert bar.support(T) is None
    assert bar.eig(T) == (0.0, None)
    info, grad = bar.eig(T, with_grad=True)
    assert info == 0.0 and grad.shape == (6,) and not grad.any()
    assert bar.range_weights(T[:3, 3]).size == 0
    assert len(bar.gmap) == 0 and bar.reference is None
