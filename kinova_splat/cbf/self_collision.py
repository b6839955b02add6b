"""Self-collision barrier from exact coal distances between collision primitives.

For each listed link pair ``(a, b)`` and each pair of their collision geometries
(``RobotModel.link_geoms``), coal gives the distance ``d``, witness points ``p₁`` (on a),
``p₂`` (on b) and the unit normal ``n`` from a to b.  The row is ``h = d − margin`` and, since
the witness points move with their links, ``∂d/∂q = nᵀ (J_{p₂} − J_{p₁})`` with ``J_p`` the
translational Jacobian of a point fixed on the link (from Pinocchio's joint Jacobians).
For convex primitives (capsules, cylinders, spheres) ``d`` is differentiable wherever the
witness points are unique and ``d > 0``.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from kinova_splat.cbf._kinematics import projected_point_jacobians, support_mask
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.errors import KinovaSplatError


def skew(r) -> np.ndarray:
    """The matrix [3, 3] of ``x ↦ r × x``."""
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def point_jacobian(robot, joint_id: int, p: np.ndarray) -> np.ndarray:
    """Translational Jacobian [3, nv] of the world point ``p`` fixed to joint ``joint_id``.

    ``v_p = v_o + ω × (p − o)``, so ``J_p = J_v − [p − o]× J_ω`` (LOCAL_WORLD_ALIGNED).
    """
    J = pin.getJointJacobian(robot.model, robot.data, int(joint_id), pin.LOCAL_WORLD_ALIGNED)
    r = p - robot.data.oMi[int(joint_id)].translation
    return J[:3] - skew(r) @ J[3:]


class SelfCollisionBarrier(Barrier):
    """One row per collision-geometry pair of the robot's ``self_collision_pairs``."""

    name = "self_collision"

    def __init__(
        self,
        robot,
        margin: float = 0.01,
        pairs=None,
        alpha: ClassK | None = None,
        buffer: float = 0.005,
    ):
        super().__init__(alpha, buffer=buffer)
        self.margin = float(margin)  # [m]
        pairs = robot.self_collision_pairs if pairs is None else [tuple(p) for p in pairs]
        gm = robot.geom_model
        self.geom_pairs: list[tuple[int, int]] = []
        names = []
        for a, b in pairs:
            if a not in robot.link_geoms or b not in robot.link_geoms:
                raise KinovaSplatError(
                    f"self-collision pair {(a, b)}: links must be among {robot.links}"
                )
            for i in robot.link_geoms[a]:
                for j in robot.link_geoms[b]:
                    self.geom_pairs.append((i, j))
                    names.append(f"self[{gm.geometryObjects[i].name}|{gm.geometryObjects[j].name}]")
        self._names = tuple(names)
        self._shapes = [
            (gm.geometryObjects[i].geometry, gm.geometryObjects[j].geometry)
            for i, j in self.geom_pairs
        ]
        self._joints = [
            (gm.geometryObjects[i].parentJoint, gm.geometryObjects[j].parentJoint)
            for i, j in self.geom_pairs
        ]
        # sphere–sphere pairs are done in closed form (vectorised; the same result as coal's)
        self._sph = np.array(
            [
                type(a).__name__ == "Sphere" and type(b).__name__ == "Sphere"
                for a, b in self._shapes
            ],
            dtype=bool,
        )
        self._coal_pairs = [k for k in range(len(self._shapes)) if not self._sph[k]]
        sph = np.flatnonzero(self._sph)
        self._sph_idx = sph
        self._sph_g = np.array([self.geom_pairs[k] for k in sph], dtype=int).reshape(-1, 2)
        self._sph_r = np.array(
            [[self._shapes[k][0].radius, self._shapes[k][1].radius] for k in sph]
        ).reshape(-1, 2)
        self._req = coal.DistanceRequest()
        self._req.gjk_tolerance = 1e-9
        self._res = coal.DistanceResult()
        m = len(self.geom_pairs)
        self.witness = np.zeros((m, 2, 3))  # last witness points (p1 on a, p2 on b) [m, 2, 3]
        self._mask1 = support_mask(robot, [a for a, _ in self._joints])
        self._mask2 = support_mask(robot, [b for _, b in self._joints])
        self._h, self._P1, self._P2, self._N = (
            np.zeros(m),
            np.zeros((m, 3)),
            np.zeros((m, 3)),
            np.zeros((m, 3)),
        )

    def n_rows(self) -> int:
        return len(self.geom_pairs)

    def row_names(self) -> tuple[str, ...]:
        return self._names

    def distances(self, robot) -> np.ndarray:
        """Exact distances [m] (no margin) of every geometry pair at the current state."""
        return self.compute(robot).h + self.margin

    def compute(self, robot) -> BarrierValue:
        robot.update_geometry()
        od = robot.geom_data.oMg
        res, req = self._res, self._req
        h, P1, P2, N = self._h, self._P1, self._P2, self._N
        for k in self._coal_pairs:
            (i, j), (s1, s2) = self.geom_pairs[k], self._shapes[k]
            res.clear()
            h[k] = coal.distance(s1, od[i], s2, od[j], req, res)
            P1[k] = res.getNearestPoint1()
            P2[k] = res.getNearestPoint2()
            N[k] = res.normal
        if self._sph_idx.size:
            c = np.array([M.translation for M in od.tolist()])  # [G, 3] sphere centres
            c1, c2 = c[self._sph_g[:, 0]], c[self._sph_g[:, 1]]
            dv = c2 - c1
            dn = np.linalg.norm(dv, axis=1)
            n = dv / np.maximum(dn, 1e-12)[:, None]
            k = self._sph_idx
            h[k] = dn - self._sph_r[:, 0] - self._sph_r[:, 1]
            P1[k] = c1 + n * self._sph_r[:, :1]
            P2[k] = c2 - n * self._sph_r[:, 1:]
            N[k] = n
        nn = np.linalg.norm(N, axis=1)
        if not np.all(np.isfinite(h)) or np.any(nn < 1e-12):
            k = int(np.argmin(nn))
            raise KinovaSplatError(f"coal returned no distance/normal for {self._names[k]}")
        N /= nn[:, None]
        self.witness[:, 0], self.witness[:, 1] = P1, P2
        J = robot.data.J
        grad = projected_point_jacobians(J, P2, N, self._mask2) - projected_point_jacobians(
            J, P1, N, self._mask1
        )
        return BarrierValue(h - self.margin, grad)
