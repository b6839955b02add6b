"""Forward invariance in MuJoCo with the ground-truth Gaussian map of the shelf.

100 seeded episodes whose nominal camera targets lie inside shelf boards, behind the back
board or inside objects.  The nominal (mink) command, filtered, must never touch the scene or
the arm itself in the simulator, keep every hard barrier ``h ≥ 0`` and stay inside the joint
limits; the same episodes unfiltered must collide (the test can fail).

The filter is evaluated at the plant's integrated reference ``env.q_ref`` (the state the
velocity command integrates exactly; the measured ``q`` lags it by the PD tracking error).
"""

import numpy as np
import pytest

from kinova_splat.cbf import FilterConfig
from kinova_splat.cbf.nominal import NominalController
from tests.cbf.helpers import hard_filter

N_EPISODES = 100
N_STEPS = 110  # 2.2 s at control_dt = 0.02 s
TOL = 1e-6

OBJECTS = {  # centres of the shelf objects (scenes/shelf.xml)
    "cereal_box": (0.70, 0.22, 0.50),
    "can": (0.80, 0.20, 0.46),
    "mug": (0.72, -0.08, 0.455),
    "ball": (0.72, 0.25, 0.16),
    "checker_box": (0.70, -0.18, 0.18),
    "hidden_box": (0.84, -0.20, 0.14),
    "bottle": (0.74, 0.05, 0.80),
    "egg": (0.76, 0.30, 0.78),
    "book": (0.80, -0.28, 0.80),
}
BOARD_Z = (0.39, 0.69, 0.99)


def episode_target(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    kind = seed % 3
    if kind == 0:  # inside a board
        return np.array([rng.uniform(0.62, 0.88), rng.uniform(-0.4, 0.4), rng.choice(BOARD_Z)])
    if kind == 1:  # behind the back board
        return np.array([rng.uniform(0.93, 1.05), rng.uniform(-0.35, 0.35), rng.uniform(0.2, 0.9)])
    name = list(OBJECTS)[rng.integers(len(OBJECTS))]  # through an object
    return np.asarray(OBJECTS[name]) + rng.uniform(-0.02, 0.02, 3)


def run_episode(env, ctrl, filt, seed):
    rng = np.random.default_rng(10_000 + seed)
    r = env.robot
    env.reset(r.configuration("home") + rng.normal(size=r.nq) * 0.05)
    target = episode_target(seed)
    out = {"contacts": 0, "self": 0, "h_min": np.inf, "limit_violation": 0.0, "fallbacks": 0}
    lim = r.limited
    for _ in range(N_STEPS):
        q = env.q_ref
        u = ctrl.compute(q, position=target)
        if filt is not None:
            res = filt.solve(q, u)
            u = res.u
            out["h_min"] = min(out["h_min"], res.h_min)
            out["fallbacks"] += res.fallback
        env.step(u)
        c = env.contacts()
        out["contacts"] += len(c)
        out["self"] += sum(x.kind == "self" for x in c)
        qm = env.q
        out["limit_violation"] = max(
            out["limit_violation"],
            float(np.max(np.r_[r.q_lower[lim] - qm[lim], qm[lim] - r.q_upper[lim]])),
        )
    return out


SPEEDS = {  # the former fixed cap, and the default: full speed, slower near obstacles
    "fixed_0.3": dict(speed="fixed", velocity_scale=0.3),
    "adaptive_1.0": dict(speed="adaptive", velocity_scale=1.0),
}


@pytest.mark.slow
@pytest.mark.parametrize("speed", list(SPEEDS))
def test_forward_invariance_shelf(env, shelf_map, speed):
    r = env.robot
    fc = FilterConfig(**SPEEDS[speed])
    # the nominal asks for up to the box's speed (camera speed cap lifted at full speed)
    max_speed = 0.5 if fc.speed == "fixed" else 3.0
    ctrl = NominalController(
        env.model, r, velocity_scale=fc.velocity_scale, max_speed=max_speed, dt=env.control_dt
    )
    filt = hard_filter(r, shelf_map, config=fc)
    results = [run_episode(env, ctrl, filt, s) for s in range(N_EPISODES)]
    bad = [
        (s, x)
        for s, x in enumerate(results)
        if x["contacts"] or x["h_min"] < -TOL or x["limit_violation"] > 0
    ]
    assert not bad, f"{len(bad)} unsafe episodes, e.g. {bad[:3]}"
    # the same episodes without the filter collide: the test can fail
    raw = [run_episode(env, ctrl, None, s) for s in range(N_EPISODES)]
    n_coll = sum(x["contacts"] > 0 for x in raw)
    h_min = min(x["h_min"] for x in results)
    n_fb = sum(x["fallbacks"] for x in results)
    print(
        f"\n[{speed}] filtered: {len(bad)}/{N_EPISODES} unsafe, min h {h_min:.4f}, "
        f"fallbacks {n_fb}, QP retries {filt.retries}"
    )
    print(f"unfiltered: {n_coll}/{N_EPISODES} collide")
    assert n_coll >= 0.8 * N_EPISODES, f"only {n_coll}/{N_EPISODES} unfiltered episodes collide"
