"""PolyMerge's online CBF (PolytopeBarrier) against independent computations.

Values against the closed-form signed distance of axis-aligned boxes (outside: the norm of
the clamped offset; inside: minus the distance to the nearest face), the activation rule
and the diagnostics against that distance and the boxes' own bounds, gradients on the
Gen3 arm against central finite differences of ``h(q)``, ``step_bound`` against sampled
motions, the cover's sharing and rebuilding against ``build_cover`` of each map.
"""

import itertools
import re
from types import SimpleNamespace

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barrier import LinearClassK
from kinova_splat.cbf.interface import StepContext
from kinova_splat.errors import ParameterError
from kinova_splat.nav.polymerge import PolytopeBarrier, PolytopeCover, build_cover
from kinova_splat.nav.robots import PointKinematics
from kinova_splat.splat.gaussian_map import GaussianMap
from tests.cbf.helpers import fd_grad


def _box(lo, hi):
    return np.array(list(itertools.product(*zip(lo, hi))), float)


BOXES = [  # (lo, hi) of three disjoint axis-aligned boxes
    ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
    ((2.0, -0.5, 0.0), (2.5, 0.5, 0.3)),
    ((-1.0, 2.0, -0.2), (0.0, 2.4, 0.6)),
]


def _cover(boxes=BOXES):
    return PolytopeCover.from_vertices([_box(lo, hi) for lo, hi in boxes])


def _box_sd(c, boxes=BOXES):
    """Signed distance of the point ``c`` to each box (closed form)."""
    out = []
    for lo, hi in boxes:
        lo, hi = np.asarray(lo), np.asarray(hi)
        d = np.maximum(lo - c, c - hi)
        out.append(np.linalg.norm(np.maximum(d, 0.0)) if d.max() > 0 else d.max())
    return np.array(out)


def _box_gap(c, boxes=BOXES):
    """Distance of ``c`` to each box's bounds (0 inside)."""
    return np.array(
        [
            np.linalg.norm(np.maximum(np.maximum(np.subtract(lo, c), np.subtract(c, hi)), 0))
            for lo, hi in boxes
        ]
    )


# ---------------------------------------------------------------------------- parameters
@pytest.mark.parametrize(
    "kw, name",
    [
        ({"margin": -0.01}, "margin"),
        ({"activation": -0.1}, "activation"),
        ({"n_polytopes": 0}, "n_polytopes"),
        ({"n_polytopes": 2.5}, "n_polytopes"),
        ({"voxel": 0.0}, "voxel"),
        ({"voxel": -0.1}, "voxel"),
        ({"level": 0.0}, "level"),
        ({"level": -2.0}, "level"),
    ],
)
def test_constructor_rejects_bad_parameters_by_name(kw, name):
    """Each parameter outside its range is a ParameterError whose message starts with the
    parameter's name (check_scalar's documented contract)."""
    with pytest.raises(ParameterError, match=rf"^{re.escape(name)}:"):
        PolytopeBarrier(PointKinematics(radius=0.1), **kw)


def test_constructor_boundaries_and_defaults():
    """Range boundaries are accepted (``n_polytopes = 1``, ``margin = activation = 0``, any
    ``level > 0``); the defaults are the documented ones: 200 rows per sphere, level 3σ,
    no buffer, the barrier's name as label; given ``alpha``, ``buffer``, ``label`` are kept."""
    robot = PointKinematics(radius=0.1)
    b = PolytopeBarrier(robot, n_polytopes=1, margin=0.0, activation=0.0, level=0.5, voxel=0.01)
    assert b.n_rows() == 1 and b.level == 0.5 and b.voxel == 0.01
    b = PolytopeBarrier(robot)
    assert b.n_rows() == 200 and b.level == 3.0 and b.buffer == 0.0 and b.voxel is None
    assert b.label == "polytopes"
    alpha = LinearClassK(7.0)
    b = PolytopeBarrier(robot, alpha=alpha, buffer=0.03, label="poly_a")
    assert b.alpha is alpha and b.buffer == 0.03 and b.label == "poly_a"
    assert PolytopeBarrier(robot, cover=_cover(), n_polytopes=1).n_rows() == 3


def test_default_activation_is_half_a_metre():
    """The docstring's default activation 0.5 m: a box 0.45 m from the sphere gives a live
    row, one 0.55 m away a padding row."""
    robot = PointKinematics(radius=0.1)
    b = PolytopeBarrier(robot, cover=_cover([BOXES[0]]))
    v = b.evaluate(robot, np.array([1.55, 0.5, 0.5]))
    assert v.valid[0] and v.h[0] == pytest.approx(0.45, abs=1e-9)
    v = b.evaluate(robot, np.array([1.65, 0.5, 0.5]))
    assert not v.valid[0] and v.h[0] == np.inf


# ---------------------------------------------------------------------------- values
def test_values_activation_and_diagnostics_against_closed_form():
    """``h = sd(centre, box) − r − margin``; a row is live iff ``h ≤ activation`` (live
    exactly at it); padding rows are ``inf`` with zero gradient; ``info``: the smallest
    live h and its polytope, the live count, and the coal queries = the polytopes whose
    bounding-box distance minus ``r + margin`` is within the activation."""
    robot = PointKinematics(radius=0.1)
    cover = _cover()
    rng = np.random.default_rng(0)
    seen_live, seen_pad, seen_first = 0, 0, False
    for margin, act in ((0.0, 0.6), (0.2, 0.4), (0.15, 1.3)):
        bar = PolytopeBarrier(robot, cover=cover, margin=margin, activation=act)
        for c in rng.uniform((-1.5, -1.0, -0.8), (3.0, 3.0, 1.5), (40, 3)):
            v = bar.evaluate(robot, c)
            ref = _box_sd(c) - 0.1 - margin
            live = ref <= act
            assert np.array_equal(v.valid, live)
            assert np.allclose(v.h[live], ref[live], atol=1e-8)
            assert np.all(np.isinf(v.h[~live])) and np.all(v.grad[~live] == 0.0)
            assert v.info.n_live == live.sum()
            assert v.info.n_queries == int(np.sum(_box_gap(c) - 0.1 - margin <= act))
            if live.any():
                j = int(np.argmin(np.where(live, ref, np.inf)))
                assert v.info.nearest == j and v.info.min_h == pytest.approx(ref[j], abs=1e-8)
                seen_first |= j == 0
            else:
                assert v.info.nearest == -1 and v.info.min_h == np.inf
            seen_live += live.sum()
            seen_pad += (~live).sum()
    assert seen_live > 20 and seen_pad > 20 and seen_first


def test_row_at_exactly_the_activation_distance_is_live():
    """ "Polytopes whose distance exceeds activation give padding rows": at equality (exact in
    floating point here: distances 0.75 − 0.25 and 1 − 0.25 − 0.25) the row is live."""
    robot = PointKinematics(radius=0.25)
    cover = _cover([BOXES[0]])
    v = PolytopeBarrier(robot, cover=cover, activation=0.5).evaluate(robot, [1.75, 0.5, 0.5])
    assert v.valid[0] and v.h[0] == 0.5
    bar = PolytopeBarrier(robot, cover=cover, activation=0.5, margin=0.25)
    v = bar.evaluate(robot, [2.0, 0.5, 0.5])
    assert v.valid[0] and v.h[0] == 0.5 and v.info.n_queries == 1


def test_log_reports_the_diagnostics():
    """The logged numbers are the smallest live h and the live count."""
    robot = PointKinematics(radius=0.1)
    v = PolytopeBarrier(robot, cover=_cover()).evaluate(robot, np.array([1.3, 0.5, 0.5]))
    log = v.info.log()
    assert sorted(log.values()) == sorted([v.info.min_h, float(v.valid.sum())])
    assert all(isinstance(x, float) for x in log.values())


# ---------------------------------------------------------------------------- the arm
@pytest.fixture(scope="module")
def arm_case(robot):
    """The Gen3 at home with a box 6 cm beyond its highest sphere and one beside it."""
    q = robot.configuration("home")
    robot.update(q)
    c = robot.sphere_centers()
    top = int(np.argmax(c[:, 2]))
    r = float(robot.spheres.radius[top])
    p = c[top] + np.array([0.0, 0.0, r + 0.06])
    boxes = [
        (tuple(p - [0.05, 0.05, 0.0]), tuple(p + [0.05, 0.05, 0.08])),
        (tuple(c[top] + [r + 0.1, -0.1, -0.1]), tuple(c[top] + [r + 0.25, 0.1, 0.1])),
    ]
    return q, boxes


def test_arm_rows_values_and_gradients(robot, arm_case):
    """On the arm (many spheres): row ``s·P + j`` is sphere s against box j with the
    closed-form value, the live rows' gradients match central differences of ``h(q)``,
    the coal queries count every sphere's candidates, and the row names are one per row
    naming its sphere and polytope."""
    q, boxes = arm_case
    cover = _cover(boxes)
    bar = PolytopeBarrier(robot, cover=cover, activation=0.3)
    v = bar.evaluate(robot, q)
    c, rad = robot.sphere_centers(), np.asarray(robot.spheres.radius, float)
    S, P = len(rad), len(boxes)
    assert S > 1 and v.h.shape == (S * P,) and v.grad.shape == (S * P, robot.nu)
    ref = np.concatenate([_box_sd(c[s], boxes) - rad[s] for s in range(S)])
    live = ref <= 0.3
    assert np.array_equal(v.valid, live) and live.sum() >= 3
    assert np.allclose(v.h[live], ref[live], atol=1e-8)
    n_q = sum(int(np.sum(_box_gap(c[s], boxes) - rad[s] <= 0.3)) for s in range(S))
    assert v.info.n_queries == n_q > live.sum() - 1
    G = fd_grad(lambda x: bar.evaluate(robot, x).h, q, 1e-6)
    robot.update(q)
    assert np.abs(v.grad[live]).max() > 0.1
    assert np.allclose(v.grad[live], G[live], atol=1e-5)
    names = bar.row_names()
    assert len(names) == bar.n_rows() == S * P and len(set(names)) == S * P
    for k, name in enumerate(names):
        assert re.fullmatch(rf"polytopes\[sphere {k // P}, {k % P}\]", name)


def test_single_sphere_row_names():
    """One sphere: one row per polytope named by the polytope alone."""
    bar = PolytopeBarrier(PointKinematics(radius=0.1), cover=_cover())
    assert bar.row_names() == ("polytopes[0]", "polytopes[1]", "polytopes[2]")


# ---------------------------------------------------------------------------- step bound
def test_step_bound_is_a_true_bound_by_sampling():
    """``h`` drops by at most the largest sphere displacement of one period: for sampled
    positions and commands in the input box, ``h(p + u·dt) ≥ h(p) − bound`` on every live
    row (1-Lipschitz distance); robots without ``sphere_step_bound`` give None, robots
    without spheres 0."""
    robot = PointKinematics(radius=0.1, v_max=2.0)
    bar = PolytopeBarrier(robot, cover=_cover(), activation=np.inf)
    rng = np.random.default_rng(3)
    for p in rng.uniform((-1.5, -1.0, -0.8), (3.0, 3.0, 1.5), (10, 3)):
        ctx = StepContext.at(robot, p)
        v = bar.compute(ctx)
        bound = bar.step_bound(ctx, v)
        assert bound == pytest.approx(np.sqrt(3) * 2.0 * ctx.dt)
        for u in rng.uniform(-2.0, 2.0, (20, 3)):
            w = bar.evaluate(robot, p + u * ctx.dt)
            assert np.all(w.h >= v.h - bound - 1e-12)
    ctx = SimpleNamespace(robot=object(), dt=0.02)
    assert bar.step_bound(ctx, None) is None
    no_spheres = SimpleNamespace(sphere_step_bound=lambda dt: np.zeros(0))
    assert bar.step_bound(SimpleNamespace(robot=no_spheres, dt=0.02), None) == 0.0


# ---------------------------------------------------------------------------- the built cover
def _blob(centre, n=30, seed=0):
    rng = np.random.default_rng(seed)
    means = np.asarray(centre) + rng.normal(0, 0.03, (n, 3))
    return GaussianMap.from_arrays(
        means, np.full((n, 3), 0.01), np.full((n, 3), 0.5), np.full(n, 0.9)
    )


def test_built_cover_follows_parameters_and_map_versions():
    """Without a cover the barrier filters against ``build_cover(map, n_polytopes, voxel,
    level)`` of the current map version: the given voxel and level are used, barriers with
    other parameters get their own cover, a new map version is rebuilt (the new map's
    Gaussians covered, the old one's region free) and its values are those of a barrier
    given that cover."""
    robot = PointKinematics(radius=0.05)
    g1, g2 = _blob([0.0, 0.0, 0.0]), _blob([1.0, 0.0, 0.0], seed=1)
    world = MapView(g1)
    bar = PolytopeBarrier(robot, n_polytopes=4, voxel=0.02, level=2.5, activation=2.0)
    other = PolytopeBarrier(robot, n_polytopes=2, voxel=0.02, level=2.5, activation=2.0)
    c1 = bar.cover_of(world)
    assert c1.voxel == 0.02 and c1.level == 2.5 and len(c1) == 4
    assert c1.contains(g1.means).all()
    assert len(other.cover_of(world)) == 2 and bar.cover_of(world) is c1
    p = np.array([0.5, 0.0, 0.0])
    v1 = bar.compute(StepContext.at(robot, p, world=world))
    world.update(g2)
    c2 = bar.cover_of(world)
    assert c2.contains(g2.means).all() and not c2.contains(g1.means).any()
    v2 = bar.compute(StepContext.at(robot, p, world=world))
    ref = PolytopeBarrier(robot, cover=c2, activation=2.0).evaluate(robot, p)
    assert np.array_equal(v2.valid[: len(c2)], ref.valid) and not v2.valid[len(c2) :].any()
    assert np.allclose(v2.h[: len(c2)][ref.valid], ref.h[ref.valid])
    assert not np.allclose(np.sort(v1.h[v1.valid]), np.sort(v2.h[v2.valid]))


def test_swapped_cover_refreshes_the_bounds():
    """Replacing the barrier's cover by another of the same size: the rows are those of a
    barrier built on the new cover (the bounding boxes are not those of the old one)."""
    robot = PointKinematics(radius=0.1)
    far = [((lo[0] + 10, lo[1], lo[2]), (hi[0] + 10, hi[1], hi[2])) for lo, hi in BOXES]
    bar = PolytopeBarrier(robot, cover=_cover(far), activation=0.5)
    p = np.array([1.3, 0.5, 0.5])
    assert not bar.evaluate(robot, p).valid.any()
    bar.cover = _cover()
    v = bar.evaluate(robot, p)
    ref = PolytopeBarrier(robot, cover=_cover(), activation=0.5).evaluate(robot, p)
    assert v.valid.any() and np.array_equal(v.valid, ref.valid)
    assert np.allclose(v.h[v.valid], ref.h[ref.valid])
    assert v.valid.tolist() == (_box_sd(p) - 0.1 <= 0.5).tolist()
    # and back
    bar.cover = _cover(far)
    assert not bar.evaluate(robot, p).valid.any()


def test_empty_cover_is_all_padding():
    """An empty built cover (empty map): every row padding, nothing queried."""
    robot = PointKinematics(radius=0.05)
    bar = PolytopeBarrier(robot, n_polytopes=3)
    v = bar.compute(StepContext.at(robot, np.zeros(3), world=MapView(GaussianMap.empty())))
    assert v.h.shape == (3,) and not v.valid.any() and np.all(np.isinf(v.h))
    assert v.info.n_queries == 0 and v.info.n_live == 0 and v.info.nearest == -1
    assert build_cover(GaussianMap.empty(), 3).volumes.shape == (0,)
