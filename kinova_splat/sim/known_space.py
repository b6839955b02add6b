"""Space a scene declares as known free: MJCF box sites named ``known_free*``.

A scene may declare volumes it knows to be empty before any observation (the space around
the robot's mounting point, an aisle the operator keeps clear) as box sites whose name
starts with ``known_free``::

    <site name="known_free_base" type="box" pos="0 0 0.6" size="0.3 0.3 0.6"/>

``size`` holds the half-extents, ``pos``/``quat`` (or any MJCF orientation) the pose.  The
sites must be static (in the worldbody or a body welded to it): their pose is read at the
model's reference configuration.  :func:`known_free_boxes` returns them in the form
:meth:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid.mark_free_box` takes; see
``docs/scenes.md`` ("Known space").

>>> import mujoco
>>> m = mujoco.MjModel.from_xml_string(
...     '<mujoco><worldbody><site name="known_free_a" type="box" pos="0 0 1" size="1 2 3"/>'
...     '</worldbody></mujoco>')
>>> [(c.tolist(), h.tolist()) for c, h, _ in known_free_boxes(m)]
[([0.0, 0.0, 1.0], [1.0, 2.0, 3.0])]
"""

from __future__ import annotations

import mujoco
import numpy as np

from kinova_splat.errors import SceneFormatError

PREFIX = "known_free"


def known_free_boxes(mj_model) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``[(center [3], half_size [3], R [3, 3])]`` of every site named ``known_free*``.

    ``R`` is the rotation world-from-box (its columns are the box axes).  Raises
    :class:`~kinova_splat.errors.SceneFormatError` for such a site that is not a box or that
    is attached to a moving body.
    """
    data = mujoco.MjData(mj_model)
    mujoco.mj_kinematics(mj_model, data)
    out = []
    for i in range(mj_model.nsite):
        name = mj_model.site(i).name
        if not name.startswith(PREFIX):
            continue
        if mj_model.site_type[i] != mujoco.mjtGeom.mjGEOM_BOX:
            raise SceneFormatError(f"site {name!r}: a known_free site must have type='box'")
        body = int(mj_model.site_bodyid[i])
        if int(mj_model.body_weldid[body]) != 0:
            raise SceneFormatError(
                f"site {name!r}: a known_free site must be static (on the worldbody or a "
                f"body without joints), it is on body {mj_model.body(body).name!r}"
            )
        center = data.site_xpos[i].copy()
        R = data.site_xmat[i].reshape(3, 3).copy()
        half = np.asarray(mj_model.site_size[i], float).copy()
        out.append((center, half, R))
    return out


__all__ = ["known_free_boxes"]
