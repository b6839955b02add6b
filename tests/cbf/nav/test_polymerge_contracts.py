"""PolyMerge's offline stage (kinova_splat.nav.polymerge) against independent computations.

Every test checks a property that the module's docstrings state (or geometry dictates)
with a computation that does not go through the code under test: the occupancy by a
per-voxel brute force of the documented tests and by points sampled inside the ellipsoids,
the default voxel by its closed form on axis-aligned maps, box covers and pair sets by
brute force over the labels / centroids, the H-representation by scipy's ConvexHull and
Delaunay, and the merging by hand-built scenes whose least-added-volume pair is known in
closed form (the hull of two collinear unit-section boxes, ``vol(C ⊕ [0, t]) = 1 + ‖t‖₁``
for a unit cube ``C``).
"""

import itertools
import re
import time

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay

from kinova_splat.errors import ParameterError, ShapeError
from kinova_splat.nav import polymerge as pm
from kinova_splat.nav.polymerge import (
    PolytopeCover,
    build_cover,
    default_voxel,
    greedy_boxes,
    merge_polytopes,
    occupancy_grid,
)
from kinova_splat.splat.gaussian_map import GaussianMap


def _gmap(means, scales, opac=None, quats=None) -> GaussianMap:
    means = np.asarray(means, float)
    n = len(means)
    scales = np.broadcast_to(np.asarray(scales, float), (n, 3)).copy()
    opac = np.full(n, 0.9) if opac is None else np.asarray(opac, float)
    return GaussianMap.from_arrays(means, scales, np.full((n, 3), 0.5), opac, quats)


def _random_rotated(n=25, seed=0) -> GaussianMap:
    rng = np.random.default_rng(seed)
    means = rng.uniform([0.0, 0.0, 0.0], [0.3, 0.2, 0.1], (n, 3))
    scales = rng.uniform(0.003, 0.015, (n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return _gmap(means, scales, quats=q)


def _rotations(q):
    """Rotation matrices of unit quaternions (w, x, y, z), written out (not the map's)."""
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        1,
    )


# ---------------------------------------------------------------------------- occupancy
def _brute_occupancy(gmap, origin, shape, v, level, slack):
    """The documented voxel test, voxel by voxel: the voxel's box overlaps the ellipsoid's
    axis-aligned box (support function ``‖diag(k s) Rᵀ e_i‖``) and passes the separating-axis
    test along each principal axis; ``slack`` > 0 widens, < 0 narrows both tests."""
    q = gmap.quats / np.linalg.norm(gmap.quats, axis=1, keepdims=True)
    R = _rotations(q)
    half = level * gmap.scales
    ext = np.linalg.norm(R * half[:, None, :], axis=2)  # rows of R·diag(half)
    idx = np.indices(shape).reshape(3, -1).T
    c = origin + (idx + 0.5) * v
    occ = np.zeros(len(c), bool)
    f = 1.0 + slack
    for mu, Rn, hn, en in zip(gmap.means, R, half, ext):
        d = c - mu
        ok = np.all(np.abs(d) <= (en + 0.5 * v) * f, axis=1)
        proj = np.abs(d @ Rn)  # components along the principal axes (columns)
        rad = hn + 0.5 * v * np.abs(Rn).sum(axis=0)
        ok &= np.all(proj <= rad * f, axis=1)
        occ |= ok
    return occ.reshape(shape)


def test_occupancy_is_the_documented_voxel_test_and_contains_every_ellipsoid():
    """Module docstring: a voxel is occupied iff it lies in an ellipsoid's bounding-box index
    range and passes the separating-axis test, so every point of every ``level``-σ ellipsoid
    lies in an occupied voxel.  Checked by the brute-force test (within a 1e-7 band) and by
    points sampled in and on the ellipsoids; the default ``level`` is 3."""
    g = _random_rotated()
    v = 0.01
    grid, origin = occupancy_grid(g, v)  # the default level: 3σ
    assert grid.dtype == np.uint8 and grid.ndim == 3
    must = _brute_occupancy(g, origin, grid.shape, v, 3.0, -1e-7)
    may = _brute_occupancy(g, origin, grid.shape, v, 3.0, 1e-7)
    assert must.sum() > 100
    assert np.all(grid[must] == 1) and not np.any(grid[~may])
    # independent of the voxel test: sampled points of each ellipsoid fall in occupied voxels
    rng = np.random.default_rng(1)
    u = rng.normal(size=(len(g), 200, 3))
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    u[:, 100:] *= rng.uniform(0, 1, (len(g), 100, 1)) ** (1 / 3)
    R = _rotations(g.quats / np.linalg.norm(g.quats, axis=1, keepdims=True))
    pts = g.means[:, None] + np.einsum("nij,nkj->nki", R, 3.0 * g.scales[:, None] * u)
    ijk = np.floor((pts.reshape(-1, 3) - origin) / v).astype(int)
    assert np.all(ijk >= 0) and np.all(ijk < grid.shape)
    assert np.all(grid[tuple(ijk.T)] == 1)


def test_occupancy_grid_is_the_tight_box_of_the_ellipsoids():
    """The grid spans the ellipsoids' bounding box with at most a voxel of border (what bounds
    its memory): the origin lies within one voxel below the lowest extent and every axis has
    at most ``extent / v + 1.5`` cells.  Extents by sampling the ellipsoid surfaces."""
    g = _random_rotated(seed=3)
    v = 0.007
    grid, origin = occupancy_grid(g, v, 2.0)
    rng = np.random.default_rng(2)
    u = rng.normal(size=(len(g), 4000, 3))
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    R = _rotations(g.quats / np.linalg.norm(g.quats, axis=1, keepdims=True))
    pts = (g.means[:, None] + np.einsum("nij,nkj->nki", R, 2.0 * g.scales[:, None] * u)).reshape(
        -1, 3
    )
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    assert np.all(origin <= lo) and np.all(origin > lo - v)
    assert np.all(np.asarray(grid.shape) <= (hi - lo) / v + 1.5 + 1e-3)
    assert np.all(origin + np.asarray(grid.shape) * v >= hi)


def test_occupancy_at_the_cell_cap_is_accepted_and_beyond_it_refused():
    """The dense grid cap ``_MAX_CELLS`` is a maximum: a grid of exactly that many cells is
    built, one layer more is a ParameterError.  Two tiny Gaussians whose means are 399, 399
    and 199 (then 200) voxels apart give a 400 × 400 × 200 (× 201) grid in closed form:
    ``dims = floor(Δ/v + 1/2 + ε) + 1``."""
    v = 0.01
    g = _gmap([[0, 0, 0], [399 * v, 399 * v, 199 * v]], 1e-6)
    grid, _ = occupancy_grid(g, v)
    assert grid.shape == (400, 400, 200) and grid.size == pm._MAX_CELLS
    assert int(grid.sum()) == 2
    del grid
    g = _gmap([[0, 0, 0], [399 * v, 399 * v, 200 * v]], 1e-6)
    with pytest.raises(ParameterError, match=r"^voxel:"):
        occupancy_grid(g, v)


def test_ellipsoid_frames_extents_by_sampling():
    """``ellipsoid_frames``' axis-aligned half-extents are the largest coordinate offsets of
    the ellipsoid surface (sampled densely): an upper bound, reached within 1 %."""
    g = _random_rotated(n=6, seed=5)
    _, half, ext = pm.ellipsoid_frames(g, 2.5)
    assert np.allclose(half, 2.5 * g.scales)
    R = _rotations(g.quats / np.linalg.norm(g.quats, axis=1, keepdims=True))
    u = np.random.default_rng(0).normal(size=(20000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    for n in range(len(g)):
        off = np.abs((R[n] @ (half[n] * u).T).T).max(axis=0)
        assert np.all(off <= ext[n] * (1 + 1e-12)) and np.all(off >= 0.99 * ext[n])


# ---------------------------------------------------------------------------- default voxel
def _ext_box(means, sigma, level):
    """Bounding box of axis-aligned Gaussians (identity rotations): ``μ ± level·σ``."""
    return (means - level * sigma).min(axis=0), (means + level * sigma).max(axis=0)


def test_default_voxel_closed_form():
    """``max(L / 256, level · median σ_max / 2, 1e-6)`` with ``L`` the largest side of the
    ellipsoids' bounding box, on axis-aligned maps where both are closed form; 0.05 for an
    empty map; the default level is 3."""
    # L dominates; the map's lowest coordinate (y) is not on its longest axis (x)
    means = np.array([[0.0, -5.0, 0.0], [1.0, -4.99, 0.2], [0.4, -4.995, 0.1]])
    sig = np.array([[1e-3, 5e-4, 5e-4], [5e-4, 5e-4, 1.5e-3], [5e-4, 5e-4, 5e-4]])
    g = _gmap(means, sig)
    lo, hi = _ext_box(means, sig, 3.0)
    L = float(np.max(hi - lo))
    assert L == pytest.approx(1.0 + 3 * 1e-3 + 3 * 5e-4, rel=1e-12)  # along x
    assert L / 256 > 0.5 * 4.0 * 1e-3  # the premise: the L term wins (median σ_max 1e-3)
    assert default_voxel(g) == pytest.approx(L / 256, rel=1e-12)
    lo, hi = _ext_box(means, sig, 4.0)
    assert default_voxel(g, 4.0) == pytest.approx(float(np.max(hi - lo)) / 256, rel=1e-12)
    # the σ term dominates: a compact cluster of broad Gaussians (median σ_max 0.02)
    means = np.array([[0.0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01], [0.01, 0.01, 0]])
    sig = np.array([[0.01, 0.005, 0.005], [0.02] * 3, [0.005, 0.03, 0.01], [0.04] * 3, [0.02] * 3])
    g = _gmap(means, sig)
    assert default_voxel(g) == pytest.approx(0.5 * 3.0 * 0.02, rel=1e-12)
    assert default_voxel(g, 2.0) == pytest.approx(0.5 * 2.0 * 0.02, rel=1e-12)
    # both below the floor; an empty map
    assert default_voxel(_gmap([[0.0, 0, 0]], 1e-9)) == 1e-6
    assert default_voxel(GaussianMap.empty()) == 0.05


# ---------------------------------------------------------------------------- boxes and pairs
def _random_grid(seed=0, shape=(9, 8, 7), p=0.45):
    return (np.random.default_rng(seed).uniform(size=shape) < p).astype(np.uint8)


def test_greedy_boxes_partition_the_occupancy():
    """Disjoint boxes exactly covering the occupied voxels, labels −1 on empty voxels (the
    docstring); every voxel's label is the box that contains it (brute force)."""
    grid = _random_grid()
    boxes, labels = greedy_boxes(grid)
    assert np.all(labels[grid == 0] == -1)
    cover = np.full(grid.shape, -1)
    for m, (i0, j0, k0, i1, j1, k1) in enumerate(boxes):
        assert np.all(cover[i0:i1, j0:j1, k0:k1] == -1)  # disjoint
        cover[i0:i1, j0:j1, k0:k1] = m
    assert np.array_equal(cover, labels)
    empty_boxes, empty_labels = greedy_boxes(np.zeros((3, 4, 2), np.uint8))
    assert empty_boxes.shape == (0, 6) and empty_boxes.dtype.kind == "i"
    assert empty_labels.shape == (3, 4, 2) and np.all(empty_labels == -1)


def _brute_face_pairs(labels):
    out = set()
    for axis in range(3):
        a = np.moveaxis(labels, axis, 0)
        x, y = a[:-1].ravel(), a[1:].ravel()
        keep = (x >= 0) & (y >= 0) & (x != y)
        out |= {(min(p, q), max(p, q)) for p, q in zip(x[keep], y[keep])}
    return out


def _as_pair_set(pairs):
    rows = [tuple(int(t) for t in r) for r in np.asarray(pairs)]
    assert len(rows) == len(set(rows)), "a pair listed twice"
    assert all(i < j for i, j in rows)
    return set(rows)


def test_face_pairs_against_brute_force():
    """``_face_pairs``: every pair (i < j, each once) of boxes that share a voxel face, by
    brute force over the label array; also a label layout where box 0 holds nearly every
    voxel (the output must not depend on which labels are nonzero)."""
    _, labels = greedy_boxes(_random_grid(seed=4))
    got = pm._face_pairs(labels)
    assert got.shape[1] == 2 and _as_pair_set(got) == _brute_face_pairs(labels)
    lab = np.zeros((3, 3, 3), np.int32)
    lab[1, 1, 1], lab[2, 2, 2] = 1, 2
    assert _as_pair_set(pm._face_pairs(lab)) == {(0, 1), (0, 2)}
    assert len(pm._face_pairs(np.full((2, 2, 2), -1, np.int32))) == 0


def _brute_near_pairs(centres, ids, k):
    d = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    np.fill_diagonal(d, np.inf)
    out = set()
    for a in range(len(ids)):
        for b in np.argsort(d[a])[: min(k, len(ids) - 1)]:
            out.add((min(ids[a], ids[b]), max(ids[a], ids[b])))
    return out


@pytest.mark.parametrize("k", [1, 2, 3, 6])
def test_near_pairs_against_brute_force(k):
    """``_near_pairs``: the pairs of ids among each other's ``k`` nearest centroids (each
    once), by brute force over all distances; degenerate inputs give an empty integer
    [0, 2] array."""
    rng = np.random.default_rng(k)
    c = rng.uniform(size=(15, 3))
    ids = np.sort(rng.permutation(40)[:15])  # increasing, as every caller passes them
    assert _as_pair_set(pm._near_pairs(c, ids, k)) == _brute_near_pairs(c, ids, k)
    two = pm._near_pairs(c[:2], ids[:2], k)
    assert _as_pair_set(two) == {(min(ids[:2]), max(ids[:2]))}
    for cc, ii, kk in ((c[:1], ids[:1], k), (c, ids, 0)):
        e = pm._near_pairs(cc, ii, kk)
        assert e.shape == (0, 2) and e.dtype.kind == "i"


# ---------------------------------------------------------------------------- H-representation
def _polytopes():
    rng = np.random.default_rng(7)
    sets = [rng.normal(size=(14, 3)) * 0.02 + rng.uniform(-0.2, 0.2, 3) for _ in range(3)]
    box = np.array(list(itertools.product((-1.0, 1.0), repeat=3))) * 0.05  # centred on 0
    prism = np.array([[2, 0, 0], [3, 0, 0], [2.5, 1, 0], [2, 0, 1], [3, 0, 1], [2.5, 1, 1.5]])
    big = np.array(list(itertools.product((3.0, 5.0), (0.0, 2.0), (0.0, 2.0))))  # diagonal > 1 m
    return sets + [box, 0.1 * prism, big]


def test_hrep_against_scipy_hull():
    """``_hrep`` / ``from_vertices``: the vertices are the hull's, the rows are unit normals
    whose offsets are attained by a vertex, every facet plane of the hull is a row, and the
    triangles are the hull's surface wound outward (area = the hull's area, every normal
    pointing away from an interior point); volumes are the hulls'."""
    sets = _polytopes()
    cover = PolytopeCover.from_vertices(sets)
    for V0, V, A, b, T, vol in zip(
        sets, cover.vertices, cover.A, cover.b, cover.triangles, cover.volumes
    ):
        hull = ConvexHull(V0)
        assert {tuple(p) for p in V} == {tuple(p) for p in V0[hull.vertices]}
        assert np.allclose(np.linalg.norm(A, axis=1), 1.0)
        slack = b[None, :] - V @ A.T
        assert slack.min() >= -1e-12 and np.allclose(slack.min(axis=0), 0.0, atol=1e-12)
        for eq in hull.equations:  # each facet plane appears as a row
            assert np.any(np.all(np.abs(A - eq[:3]) < 1e-9, axis=1) & (np.abs(b + eq[3]) < 1e-9))
        assert vol == pytest.approx(hull.volume, rel=1e-12)
        assert T.min() >= 0 and T.max() < len(V)
        p = V[T]
        cr = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        assert 0.5 * np.linalg.norm(cr, axis=1).sum() == pytest.approx(hull.area, rel=1e-9)
        inner = V.mean(axis=0)
        assert np.all(np.einsum("ij,ij->i", cr, p[:, 0] - inner) > 0)
    assert cover.volumes.dtype == float
    assert cover.volumes[3] == pytest.approx(0.1**3)


def test_contains_against_delaunay_membership():
    """``contains``: membership in some hull (scipy Delaunay of each vertex set) for points
    sampled around every polytope; the vertices and the points on the faces of a box are
    inside (within ``tol``), points just beyond a face are outside."""
    sets = _polytopes()
    cover = PolytopeCover.from_vertices(sets)
    rng = np.random.default_rng(8)
    pts = []
    for s in sets:  # around each polytope: its bounding box widened by a fifth each side
        lo, hi = s.min(axis=0), s.max(axis=0)
        pts += [rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), (600, 3))]
    pts = np.vstack(pts)
    inside = np.zeros(len(pts), bool)
    near = np.zeros(len(pts), bool)
    for s in sets:
        inside |= Delaunay(s).find_simplex(pts) >= 0
        h = ConvexHull(s)
        sd = (pts @ h.equations[:, :3].T + h.equations[:, 3]).max(axis=1)
        near |= np.abs(sd) < 1e-6
    got = cover.contains(pts)
    assert inside.sum() > 200 and (~inside).sum() > 200
    assert np.array_equal(got[~near], inside[~near])
    # the box [−0.05, 0.05]³ (centred on the origin): vertices, face points, just outside
    corners = sets[3]
    face = np.array([[0.05, 0.01, -0.02], [-0.03, -0.05, 0.04], [0.0, 0.0, 0.05]])
    assert cover.contains(np.vstack([corners, face])).all()
    assert cover.contains(corners, tol=0.0).all()
    assert not cover.contains(face * (1 + 1e-6) + np.sign(face) * 1e-7).any()
    assert cover.contains(np.zeros((0, 3))).shape == (0,)
    empty = PolytopeCover.from_vertices([])
    assert not empty.contains(np.zeros((3, 3))).any()
    with pytest.raises(ShapeError, match=r"^points:"):
        cover.contains(np.zeros((2, 2)))


def test_from_vertices_defaults_describe_no_occupancy():
    """A cover made from vertex sets counts its parts as the initial cover, took no build
    time and has no occupancy (voxel, level, occupied voxels 0); given values are kept."""
    sets = _polytopes()
    c = PolytopeCover.from_vertices(sets)
    assert c.n_initial == len(sets) == len(c)
    assert c.build_time == 0.0 and c.voxel == 0.0 and c.level == 0.0 and c.n_occupied == 0
    c = PolytopeCover.from_vertices(sets[:2], n_initial=9, voxel=0.02, level=2.0)
    assert (c.n_initial, c.voxel, c.level) == (9, 0.02, 2.0)


# ---------------------------------------------------------------------------- build_cover
def _small_map():
    return _gmap([[0.0, 0, 0], [0.1, 0, 0], [0.3, 0.05, 0]], 0.01)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"n_polytopes": 0}, "n_polytopes"),
        ({"n_polytopes": 2.5}, "n_polytopes"),
        ({"level": 0.0}, "level"),
        ({"level": -1.0}, "level"),
        ({"min_opacity": -0.1}, "min_opacity"),
        ({"min_opacity": 1.0}, "min_opacity"),
        ({"min_opacity": 1.5}, "min_opacity"),
        ({"k_near": 0}, "k_near"),
        ({"k_near": 1.5}, "k_near"),
        ({"voxel": 0.0}, "voxel"),
        ({"voxel": -0.02}, "voxel"),
    ],
)
@pytest.mark.parametrize("empty", [False, True])
def test_build_cover_rejects_bad_parameters_by_name(kw, name, empty):
    """Each parameter outside its documented range is a ParameterError that names it (the
    message starts with the parameter's name, as check_scalar documents), for an empty map
    too (its voxel is still checked)."""
    g = GaussianMap.empty() if empty else _small_map()
    kw = {"n_polytopes": 2, **kw}
    with pytest.raises(ParameterError, match=rf"^{re.escape(name)}:"):
        build_cover(g, **kw)


def test_build_cover_accepts_the_range_boundaries():
    """``n_polytopes ≥ 1``, ``level > 0``, ``k_near ≥ 1``, ``min_opacity ∈ [0, 1)``: the
    boundary values are accepted; the default level is 3 and the default voxel is
    :func:`default_voxel`'s closed form (the σ term here: ``level · 0.01 / 2``)."""
    g = _small_map()
    c = build_cover(g, 1, voxel=0.02, level=0.5, k_near=1, min_opacity=0.0)
    assert len(c) == 1 and c.level == 0.5
    c = build_cover(g, 2, voxel=0.02)
    assert c.level == 3.0 and c.voxel == 0.02 and 1 <= len(c) <= 2
    c = build_cover(g, 10**6)
    assert c.voxel == pytest.approx(max(0.36 / 256, 1.5 * 0.01), rel=1e-12)
    c = build_cover(g, 10**6, level=2.0)
    assert c.voxel == pytest.approx(max(0.34 / 256, 1.0 * 0.01), rel=1e-12) and c.level == 2.0


def test_build_cover_of_an_empty_map():
    """An empty map gives an empty cover: no polytopes, zero volumes, no initial boxes or
    occupied voxels, the given (or default 0.05 m) voxel and level, a short build time."""
    t0 = time.perf_counter()
    c = build_cover(GaussianMap.empty(), 5, voxel=0.07, level=2.0)
    wall = time.perf_counter() - t0
    assert len(c) == 0 and c.vertices == c.A == c.b == c.triangles == ()
    assert c.volumes.shape == (0,) and c.n_initial == 0 and c.n_occupied == 0
    assert c.voxel == 0.07 and c.level == 2.0
    assert 0.0 <= c.build_time <= wall
    assert not c.contains(np.zeros((2, 3))).any()
    c = build_cover(GaussianMap.empty(), 5)
    assert c.voxel == 0.05 and c.level == 3.0


def test_build_cover_level_and_time():
    """The occupancy is at the given level: the number of occupied voxels lies between the
    brute-force voxel test's narrowed and widened counts at that level (not at 3σ); the
    build time is the wall time of the call."""
    g = _random_rotated(n=12, seed=9)
    t0 = time.perf_counter()
    c = build_cover(g, 10**6, voxel=0.008, level=2.0)
    wall = time.perf_counter() - t0
    grid, origin = occupancy_grid(g, 0.008, 2.0)
    lo_n = _brute_occupancy(g, origin, grid.shape, 0.008, 2.0, -1e-7).sum()
    hi_n = _brute_occupancy(g, origin, grid.shape, 0.008, 2.0, 1e-7).sum()
    assert lo_n <= c.n_occupied <= hi_n
    assert np.isclose(c.volumes.sum(), c.n_occupied * 0.008**3)
    assert 0.0 < c.build_time <= wall


def test_min_opacity_drops_only_gaussians_below_it():
    """Gaussians below ``min_opacity`` are not obstacles; one exactly at it is (the
    docstring: "below it are not obstacles"); ``min_opacity = 0`` keeps every Gaussian."""
    g = _gmap([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]], 0.01, opac=[0.3, 0.5, 0.9])
    thr = float(g.opacities[1])
    c = build_cover(g, 10**6, voxel=0.01, min_opacity=thr)
    assert c.contains(g.means).tolist() == [False, True, True]
    c = build_cover(g, 10**6, voxel=0.01)
    assert c.contains(g.means).all()


# ---------------------------------------------------------------------------- merging
V0 = 0.1  # lattice voxel [m]


def _lattice_map(cells):
    """One tiny Gaussian per lattice cell (integer coordinates, voxel ``V0``): each occupies
    exactly its own voxel, so the initial boxes are the greedy runs of the given cells."""
    return _gmap(np.asarray(cells, float) * V0, 1e-5)


def _run(x0, x1, y=0, z=0):
    return [(x, y, z) for x in range(x0, x1)]


def _box(lo, hi):
    return np.array(list(itertools.product(*zip(lo, hi))), float)


def _aabbs(vertex_sets):
    return sorted(
        (tuple(np.round(v.min(axis=0), 9)), tuple(np.round(v.max(axis=0), 9))) for v in vertex_sets
    )


def _rods_and_cubes():
    """Rods A = x∈[0, 10) and B = x∈[14, 24) (unit section) and six unit cubes ≈ 7 cells
    around each rod's centre: the pair of least added volume is (A, B) (4 cells: the
    hull is the 24-cell rod), but each rod's six nearest centroids are its cubes (B is the
    seventh); the cheapest pair among the 6-nearest candidates is two cubes (6 cells)."""
    offs = [(0, 5, 5), (0, -5, 5), (0, 5, -5), (0, -5, -5), (0, 0, 7), (0, 0, -7)]
    cubes = [(5 + a, b, c) for a, b, c in offs] + [(19 + a, b, c) for a, b, c in offs]
    return _run(0, 10), _run(14, 24), cubes


def _k_nearest_premise(centres, k):
    """The premise of the rods scene: rods 0 and 1 are not among each other's k nearest."""
    d = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return [int(np.sum(d[a] < d[a, 1 - a])) for a in (0, 1)]


def test_merging_picks_the_least_added_volume_among_the_candidates():
    """One merge of the rods scene (default ``k_near`` = 6, no face-adjacent boxes): the
    candidates are the 6-nearest-centroid pairs, so the rods stay apart and two cubes are
    merged with the least candidate added volume, 6 cells (``‖t‖₁ − 1`` for unit cubes offset
    by t = (0, 5, 2)); coverage holds.  Same through :func:`merge_polytopes` with no given
    pairs (its candidates then come from its own default ``k_near`` = 6)."""
    A, B, cubes = _rods_and_cubes()
    g = _lattice_map(A + B + cubes)
    c = build_cover(g, 13, voxel=V0)
    assert c.n_initial == 14 and len(c) == 13
    assert c.contains(g.means).all()
    assert not c.contains(np.array([[12 * V0, 0.0, 0.0]]))[0]  # the rods' gap stays free
    assert c.volumes.sum() == pytest.approx((32 + 6) * V0**3, rel=1e-9)
    # direct: unit cells, boxes at the cells, no initial pairs
    cells = [(0, 10), (14, 24)]
    V = [_box((a, 0, 0), (b, 1, 1)) for a, b in cells] + [_box(p, np.add(p, 1)) for p in cubes]
    cen = np.array([v.mean(axis=0) for v in V])
    assert _k_nearest_premise(cen, 6) == [6, 6]
    out = merge_polytopes(V, [ConvexHull(v).volume for v in V], np.zeros((0, 2), int), 13)
    assert len(out) == 13
    vols = np.sort([ConvexHull(v).volume for v in out])
    assert np.allclose(vols, [1.0] * 10 + [8.0, 10.0, 10.0])  # rods kept; cubes 1 + 1 + 6


def test_merge_replaces_the_cheapest_pair_by_its_hull():
    """Given candidate pairs (A, B) (added volume 4) and two cubes (added 6): the merge of
    the least added volume ``vol(hull) − vol(P) − vol(Q)`` is the rods' hull, the 24-cell rod."""
    V = [
        _box((0, 0, 0), (10, 1, 1)),
        _box((14, 0, 0), (24, 1, 1)),
        _box((5, 5, 5), (6, 6, 6)),
        _box((5, 0, 7), (6, 1, 8)),
    ]
    out = merge_polytopes(V, [10.0, 10.0, 1.0, 1.0], np.array([[0, 1], [2, 3]]), 3)
    assert _aabbs(out) == _aabbs([V[2], V[3], _box((0, 0, 0), (24, 1, 1))])
    assert sorted(ConvexHull(v).volume for v in out) == pytest.approx([1, 1, 24])


def test_merged_polytope_inherits_both_parents_candidates():
    """Graph contraction (module docstring): unit cubes at x = 0, 1.5, 3.5, 6 with the chain
    pairs (0,1), (1,2), (2,3) (added 0.5, 1, 1.5).  After 0+1 merge the hull inherits 1's
    candidate 2 (added 4.5 − 2.5 − 1 = 1 < 1.5): two merges leave [0, 4.5] and [6, 7]."""
    xs = [0.0, 1.5, 3.5, 6.0]
    V = [_box((x, 0, 0), (x + 1, 1, 1)) for x in xs]
    out = merge_polytopes(V, [1.0] * 4, np.array([[0, 1], [1, 2], [2, 3]]), 2)
    assert _aabbs(out) == _aabbs([_box((0, 0, 0), (4.5, 1, 1)), V[3]])


def _three_components():
    """Rods R1 = [0, 11], R2 = [13, 24] and a cube column C above their middle: the pair of
    least added volume is (R1, R2) (2 cells), but with one nearest neighbour the candidates
    are (R1, C) and (R2, C) only (C is each rod's nearest centroid)."""
    return [_box((0, 0, 0), (11, 1, 1)), _box((13, 0, 0), (24, 1, 1)), _box((11, 8, 0), (12, 9, 3))]


def test_exhausted_candidates_are_recomputed_with_k_near():
    """With no candidate pairs left the nearest-neighbour candidates are recomputed among the
    remaining polytopes with ``k_near`` (module docstring): for ``k_near = 1`` (R1, R2) is no
    candidate, so the merge is R1 + C, and R2 stays."""
    V = _three_components()
    cen = np.array([v.mean(axis=0) for v in V])
    d = np.linalg.norm(cen[:, None] - cen[None], axis=2)
    assert d[0, 2] < d[0, 1] and d[1, 2] < d[0, 1]  # the premise: C is each rod's nearest
    vols = [ConvexHull(v).volume for v in V]
    out = merge_polytopes(V, vols, np.zeros((0, 2), int), 2, k_near=1)
    assert len(out) == 2 and _aabbs([V[1]])[0] in _aabbs(out)
    out = merge_polytopes(V, vols, np.zeros((0, 2), int), 1, k_near=1)
    assert len(out) == 1 and ConvexHull(out[0]).volume >= sum(vols)


def test_build_cover_recomputes_candidates_with_its_k_near():
    """Each of R1, R2 and C of the scene above as two boxes one cell apart (mutual nearest
    neighbours, so with ``k_near = 1`` the initial candidates are the three inner pairs):
    after those merges the candidates run out and are recomputed with ``k_near = 1``, so
    R1 and R2 are not merged: the cell between them stays outside the cover."""
    cells = _run(0, 5) + _run(6, 11) + _run(13, 18) + _run(19, 24) + [(11, 8, 0), (11, 8, 2)]
    g = _lattice_map(cells)
    c = build_cover(g, 2, voxel=V0, k_near=1)
    assert c.n_initial == 6 and len(c) == 2 and c.contains(g.means).all()
    assert not c.contains(np.array([[12 * V0, 0.0, 0.0]]))[0]
    c = build_cover(g, 1, voxel=V0, k_near=1)
    assert len(c) == 1 and c.contains(g.means).all()


def test_default_k_near_of_build_cover():
    """``build_cover``'s default ``k_near`` is 6: the rods scene built without it merges two
    cubes, not the rods (the rods' hull contains the gap cell x = 12)."""
    A, B, cubes = _rods_and_cubes()
    g = _lattice_map(A + B + cubes)
    c = build_cover(g, 13, voxel=V0)
    assert not c.contains(np.array([[12 * V0, 0.0, 0.0]]))[0]
    c7 = build_cover(g, 13, voxel=V0, k_near=7)  # the premise: with 7 the rods merge
    assert c7.contains(np.array([[12 * V0, 0.0, 0.0]]))[0]


def test_occupancy_holds_voxels_touching_an_ellipsoid_at_a_face():
    """ "Every voxel that contains a point of E_i is occupied" for the closed voxels, also when
    the ellipsoid's extreme point lies on (or a hair beyond) a voxel face, where only the
    tests' slack decides.  Axis-aligned Gaussians in separate lanes put the extreme point
    ``μ + 3σ`` at offsets −50 … 50 pm (σ = 1 cm) and −5 … 5 pm (σ = 0.1 mm) from a face;
    which closed voxels contain it is decided in exact rational arithmetic on the floats."""
    from fractions import Fraction as F

    v = 0.05
    lanes = [(0.01, d * 1e-12) for d in range(-50, 51)] + [
        (1e-4, d * 1e-13) for d in range(-50, 51)
    ]
    ext0 = 3 * 1e-7 * (1 + 1e-9) + 1e-12
    origin_x = (0.0 - ext0) - 0.5 * v  # set by the tiny Gaussian at x = 0 (the lowest x)
    means = [[0.0, 0.0, 0.0]] + [
        [origin_x + 4 * v - 3 * s + d, 0.15 * (k + 1), 0.0] for k, (s, d) in enumerate(lanes)
    ]
    scales = [[1e-7] * 3] + [[s] * 3 for s, _ in lanes]
    g = _gmap(means, scales)
    grid, origin = occupancy_grid(g, v)
    checked = 0
    for n in range(1, len(g)):
        mu, s = g.means[n], g.scales[n]
        tip = F(float(mu[0])) + 3 * F(float(s[0]))  # the extreme point along +x (real)
        j = int(np.floor((mu[1] - origin[1]) / v))
        kz = int(np.floor((0.0 - origin[2]) / v))
        lo_face = (tip - F(float(origin[0]))) / F(v)
        for i in {int(np.floor(lo_face)), int(np.ceil(lo_face)) - 1}:
            if 0 <= i < grid.shape[0] and i <= lo_face <= i + 1:
                assert grid[i, j, kz] == 1, (n, i, float(lo_face - i))
                checked += 1
    assert checked >= len(lanes)
