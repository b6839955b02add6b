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

from typing import cast

import coal
import numpy as np

from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.interface import ArmState, StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.errors import KinovaSplatError


@register_barrier("self_collision")
class SelfCollisionBarrier(Barrier):
    """One row per collision-geometry pair of the robot's ``self_collision_pairs``.

    Needs a robot with a coal collision model: ``geom_model``/``geom_data``,
    ``link_geoms``, ``self_collision_pairs``, ``update_geometry()`` and ``point_rows``.
    """

    candidate_check = True

    def __init__(
        self,
        robot,
        margin: float = 0.01,
        pairs=None,
        alpha: ClassK | dict | None = None,
        buffer: float = 0.005,
        label: str | None = None,
    ):
        super().__init__(alpha, buffer=buffer, label=label)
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
        self._body1 = np.array([a for a, _ in self._joints], dtype=int)
        self._body2 = np.array([b for _, b in self._joints], dtype=int)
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
        """Exact distances [m] (no margin) of every geometry pair at the robot's current state."""
        return self.compute(StepContext(robot, np.zeros(robot.nu))).h + self.margin

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """A pair's distance drops by at most the sum of its witness points' displacements
        (each bounded by the robot's ``point_step_bound``); the largest over the pairs."""
        robot = cast(ArmState, ctx.robot)
        bound = getattr(robot, "point_step_bound", None)
        if bound is None or not len(self.geom_pairs):
            return None
        b1 = bound(self._body1, self.witness[:, 0], ctx.dt)
        b2 = bound(self._body2, self.witness[:, 1], ctx.dt)
        return float(np.max(b1 + b2))

    def values(self, ctx: StepContext) -> tuple[np.ndarray, np.ndarray | None]:
        """The rows' values alone: coal's distances (no witness points, normals or
        Jacobians) less the margin; the same numbers :meth:`compute` reports (which also
        raises where coal gives no normal; the values need none).  The witness points
        of the last :meth:`compute` are left as they are."""
        robot = cast(ArmState, ctx.robot)
        robot.update_geometry()
        od = robot.geom_data.oMg
        res, req = self._res, self._req
        h = np.empty(len(self.geom_pairs))
        for k in self._coal_pairs:
            (i, j), (s1, s2) = self.geom_pairs[k], self._shapes[k]
            res.clear()
            h[k] = coal.distance(s1, od[i], s2, od[j], req, res)
        if self._sph_idx.size:
            c = np.array([M.translation for M in od.tolist()])
            dn = np.linalg.norm(c[self._sph_g[:, 1]] - c[self._sph_g[:, 0]], axis=1)
            h[self._sph_idx] = dn - self._sph_r[:, 0] - self._sph_r[:, 1]
        if not np.all(np.isfinite(h)):
            k = int(np.flatnonzero(~np.isfinite(h))[0])
            raise KinovaSplatError(f"coal returned no distance for {self._names[k]}")
        return h - self.margin, None

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot = cast(ArmState, ctx.robot)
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
            ks = self._sph_idx
            h[ks] = dn - self._sph_r[:, 0] - self._sph_r[:, 1]
            P1[ks] = c1 + n * self._sph_r[:, :1]
            P2[ks] = c2 - n * self._sph_r[:, 1:]
            N[ks] = n
        nn = np.linalg.norm(N, axis=1)
        if not np.all(np.isfinite(h)) or np.any(nn < 1e-12):
            k = int(np.argmin(nn))
            raise KinovaSplatError(f"coal returned no distance/normal for {self._names[k]}")
        N /= nn[:, None]
        self.witness[:, 0], self.witness[:, 1] = P1, P2
        grad = robot.point_rows(self._body2, P2, N) - robot.point_rows(self._body1, P1, N)
        return BarrierValue(h - self.margin, grad)
