"""The frontier distance ``d_k`` of the perception row's slack weight against a reference
implementation (mutation testing, issue 31): the arc length along the predicted camera
path, continued along its last direction up to ``frontier_range``, at half-voxel steps,
to the first point that is not known free; on a bent path (the segment lookup matters),
with a repeated point (a zero-length segment is skipped), a range shorter than the path,
and a path that stays free."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import MaskResult, PerceptionBarrier, PerceptionConfig
from kinova_splat.splat.mapping.occupancy import OccupancyGrid


def _reference(grid, path, rng):
    P = [path[0]]
    for p in path[1:]:
        if np.linalg.norm(p - P[-1]) > 1e-9:
            P.append(p)
    P = np.array(P)
    total = float(sum(np.linalg.norm(b - a) for a, b in zip(P[:-1], P[1:])))
    if total < rng:
        d = (P[-1] - P[-2]) / np.linalg.norm(P[-1] - P[-2])
        P = np.vstack([P, P[-1] + d * (rng - total)])
        total = rng
    step = 0.5 * grid.voxel
    for s in np.arange(0.0, min(rng, total) + 1e-12, step):
        left = s
        for a, b in zip(P[:-1], P[1:]):
            L = np.linalg.norm(b - a)
            if left <= L or b is P[-1]:
                x = a + (b - a) * (left / L)
                break
            left -= L
        if not grid.free_at(x[None])[0]:
            return float(s)
    return float("inf")


@pytest.fixture(scope="module")
def corridor():
    """Known free: an L-shaped corridor, +x from the origin then +y."""
    g = OccupancyGrid((-0.5, -0.5, -0.2), (0.8, 0.8, 0.2), voxel=0.02)
    g.mark_free_box((0.05, 0.0, 0.0), (0.11, 0.05, 0.05))  # x in [-0.06, 0.16]
    g.mark_free_box((0.1, 0.14, 0.0), (0.05, 0.19, 0.05))  # y in [-0.05, 0.33]
    return g


def _mask(path):
    path = np.asarray(path, float)
    return MaskResult(
        np.zeros(0, dtype=np.int64), path, np.full(len(path), 0.1), np.zeros(len(path)), path
    )


@pytest.mark.parametrize(
    "path, rng",
    [
        ([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], 0.5),  # bent, continued along +y
        ([[0, 0, 0], [0.1, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], 0.5),  # a repeated point
        ([[0, 0, 0], [0.05, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0], [0.1, 0.1, 0]], 0.5),
        ([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], 0.15),  # the range ends on the path
        ([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], 0.25),  # ... and just beyond it
        ([[0, 0.004, 0], [0.1, 0.004, 0], [0.1, 0.104, 0]], 0.5),  # shifted steps
        ([[0, 0, 0], [0.107, 0, 0], [0.107, 0.1, 0]], 0.5),  # 0.427: no common step
        ([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], 0.2),  # the range is the path's length
    ],
)
def test_frontier_distance_against_a_reference(robot, corridor, path, rng):
    bar = PerceptionBarrier(robot, PerceptionConfig(frontier_range=rng))
    d = bar.frontier_distance(corridor, _mask(path), np.eye(4))
    want = _reference(corridor, np.asarray(path, float), rng)
    assert d == pytest.approx(want, abs=1e-12)
    if rng == 0.5:
        assert 0.3 < d < 0.5  # the corridor's end along +y, past the bend


def test_a_free_run_is_infinitely_far(robot, corridor):
    bar = PerceptionBarrier(robot, PerceptionConfig(frontier_range=0.1))
    assert bar.frontier_distance(corridor, _mask([[0, 0, 0], [0.05, 0, 0]]), np.eye(4)) == np.inf
    assert bar.frontier_distance(None, _mask([[0, 0, 0], [0.05, 0, 0]]), np.eye(4)) == np.inf
