"""Fit covering capsules to a vendor's link meshes (a development tool, not run by CI).

Usage: python tools/fit_collision.py DIR_WITH_STL_MESHES

For every mesh, prints one or two capsules (endpoints p0, p1 and radius r, in the link
frame) such that every mesh vertex lies inside their union; the capsules chosen
are written by hand into ``robots/kinova_gen3/gen3.xml`` (rounded outward), and
``tests/robot/test_official_reference.py`` checks the coverage against the meshes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.cluster.vq import kmeans2
from scipy.optimize import minimize

from kinova_splat.robot.stl import read_stl_vertices


def segment_distance(V, p0, p1):
    d = p1 - p0
    L2 = float(d @ d)
    t = np.zeros(len(V)) if L2 < 1e-12 else np.clip((V - p0) @ d / L2, 0.0, 1.0)
    return np.linalg.norm(V - (p0 + t[:, None] * d), axis=1)


def tight_capsule(V, c, a):
    """Smallest covering capsule with axis line (c, a): radius, then shortest segment."""
    a = a / np.linalg.norm(a)
    rel = V - c
    t = rel @ a
    perp = np.linalg.norm(rel - t[:, None] * a, axis=1)
    r = perp.max()
    slack = np.sqrt(np.maximum(r * r - perp * perp, 0.0))
    t0, t1 = np.min(t + slack), np.max(t - slack)
    if t0 > t1:
        t0 = t1 = 0.5 * (t0 + t1)
        r = np.linalg.norm(V - (c + t0 * a), axis=1).max()
    return c + t0 * a, c + t1 * a, r


def volume(p0, p1, r):
    return np.pi * r * r * np.linalg.norm(p1 - p0) + 4.0 / 3.0 * np.pi * r**3


def fit_one(V):
    c0 = V.mean(0)
    evals, evecs = np.linalg.eigh(np.cov((V - c0).T))
    a0 = evecs[:, -1]

    # parametrise the axis line by a direction (spherical angles) and a centre offset
    def unpack(x):
        th, ph = x[0], x[1]
        a = np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
        return c0 + x[2:5], a

    th0 = np.arccos(np.clip(a0[2], -1, 1))
    ph0 = np.arctan2(a0[1], a0[0])
    best = None
    for start in ([th0, ph0], [0.0, 0.0], [np.pi / 2, 0.0], [np.pi / 2, np.pi / 2]):
        x0 = np.array([*start, 0.0, 0.0, 0.0])
        res = minimize(
            lambda x: volume(*tight_capsule(V, *unpack(x))),
            x0,
            method="Nelder-Mead",
            options={"maxiter": 4000, "xatol": 1e-6, "fatol": 1e-10},
        )
        cap = tight_capsule(V, *unpack(res.x))
        if best is None or volume(*cap) < volume(*best):
            best = cap
    return best


def fit_two(V, iters=6):
    rng = np.random.default_rng(0)
    _, labels = kmeans2(V, 2, seed=rng, minit="++")
    caps = None
    for _ in range(iters):
        if min(np.sum(labels == k) for k in range(2)) < 10:
            return None
        caps = [fit_one(V[labels == k]) for k in range(2)]
        # reassign each vertex to the capsule whose surface it is deepest inside of
        depth = np.stack([segment_distance(V, p0, p1) - r for p0, p1, r in caps], axis=1)
        new = np.argmin(depth, axis=1)
        if np.array_equal(new, labels):
            break
        labels = new
    return [fit_one(V[labels == k]) for k in range(2)]


def main(mesh_dir: str) -> None:
    for f in sorted(Path(mesh_dir).glob("*.stl")):
        V = read_stl_vertices(f)
        one = fit_one(V)
        two = fit_two(V)
        v1 = volume(*one)
        v2 = sum(volume(*c) for c in two) if two else np.inf
        caps = [one] if v1 <= 1.15 * v2 else two
        print(f"{f.stem}: 1 capsule {v1 * 1e6:.0f} cm3, 2 capsules {v2 * 1e6:.0f} cm3")
        for p0, p1, r in caps:
            print(f"   fromto {np.round(p0, 4)} {np.round(p1, 4)}  r {r:.4f}")


if __name__ == "__main__":
    main(sys.argv[1])
