"""Benchmark suite ``sim``: MuJoCo RGB-D rendering of the wrist camera and physics steps."""

from __future__ import annotations

import numpy as np

from kinova_splat.bench import Suite, time_call
from kinova_splat.sim.shelf_env import ShelfEnv


def run(quick: bool = False) -> Suite:
    suite = Suite("sim")
    n = 20 if quick else 50
    env = ShelfEnv()
    home = env.robot.configuration("home")
    rng = np.random.default_rng(0)
    poses = [home + rng.uniform(-0.2, 0.2, 7) for _ in range(8)]
    for w, h in [(160, 120), (320, 240)]:

        def render(i, w=w, h=h):
            env.reset(poses[i % len(poses)])
            env.render_rgbd(env.wrist_camera(w, h))

        suite.results.append(
            time_call(
                render, n, warmup=3, name="render_rgbd_mujoco", params={"width": w, "height": h}
            )
        )
    env.reset("home")
    u = np.zeros(7)
    u[0] = 0.2
    suite.results.append(
        time_call(
            lambda i: env.step(u if (i // 20) % 2 == 0 else -u),
            n,
            warmup=3,
            name="env_step",
            params={"control_dt": env.control_dt, "substeps": env.n_substeps},
        )
    )
    r160 = suite.get("render_rgbd_mujoco", width=160).median_ms
    suite.ratios["render_320_over_160"] = (
        suite.get("render_rgbd_mujoco", width=320).median_ms / r160
    )
    env.close()
    return suite
