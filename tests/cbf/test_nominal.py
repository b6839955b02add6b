"""The mink nominal controller drives the camera frame toward its target."""

import numpy as np
import pytest

from kinova_splat.cbf.nominal import NominalController


def test_nominal_moves_camera_toward_target(env):
    r = env.robot
    ctrl = NominalController(env.model, r, dt=env.control_dt)
    env.reset("home")
    target = r.camera_pose(env.q)[:3, 3] + np.array([0.05, 0.05, -0.05])
    d0 = np.linalg.norm(r.camera_pose(env.q)[:3, 3] - target)
    for _ in range(40):
        u = ctrl.compute(env.q_ref, position=target)
        assert u.shape == (r.nv,) and np.all(np.abs(u) <= r.v_max + 1e-9)
        env.step(u)
    assert np.linalg.norm(r.camera_pose(env.q)[:3, 3] - target) < 0.2 * d0


def test_nominal_rejects_bad_input(env):
    from kinova_splat.errors import ShapeError

    ctrl = NominalController(env.model, env.robot)
    with pytest.raises(ShapeError):
        ctrl.compute(env.q, position=[0.0, np.nan, 0.0])
