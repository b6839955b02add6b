"""The end-to-end demo job: wrist RGB-D views of the shelf and its ground-truth map.

``kinova-splat demo`` (the README's main command, until the comparison lands) writes
into ``OUT``:

* ``wrist_XX_rgb.png`` / ``wrist_XX_depth.png``: RGB-D from several wrist poses
  (offsets from ``home`` in VIEW_OFFSETS),
* ``overview_rgb.png``: an external view with the arm,
* ``ground_truth.ply``: the scene's ground-truth Gaussian map (standard 3DGS PLY),
* ``views.png``: a contact sheet of the views, and ``summary.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from kinova_splat.sim.ground_truth import sample_scene_gaussians
from kinova_splat.sim.shelf_env import DEFAULT_SCENE, ShelfEnv
from kinova_splat.splat.ply import write_ply
from kinova_splat.viz.images import colorize_depth, save_rgbd

# Offsets from "home" (rad) that point the wrist camera at other parts of the shelf.
VIEW_OFFSETS = {
    "home": np.zeros(7),
    "j1+0.35": np.array([0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    "j1-0.35": np.array([-0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    "j6-0.35": np.array([0.0, 0.0, 0.0, 0.0, 0.0, -0.35, 0.0]),
    "j6+0.35": np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.35, 0.0]),
    "raised": np.array([0.0, -0.2, 0.0, 0.35, 0.0, -0.5, 0.0]),
}


def run_demo(
    out: Path,
    scene: str | Path = DEFAULT_SCENE,
    width: int = 160,
    height: int = 120,
    density: float = 4000.0,
) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    env = ShelfEnv(scene, width=width, height=height)
    gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=density)
    ply = write_ply(gmap, out / "ground_truth.ply")
    frames, names = [], []
    home = env.robot.configuration("home")
    for i, (name, dq) in enumerate(tqdm(VIEW_OFFSETS.items(), desc="wrist views", unit="view")):
        env.reset(home + dq)
        contacts = env.contacts()
        frame = env.render_rgbd()
        save_rgbd(frame, out, f"wrist_{i:02d}")
        frames.append(frame)
        names.append(f"{name} ({len(contacts)} contacts)")
    env.reset(home)
    overview = env.render_rgbd(env.look_at_camera([-0.5, -1.3, 1.3], [0.6, 0.0, 0.5], 640, 480))
    save_rgbd(overview, out, "overview")
    _contact_sheet(frames, names, out / "views.png")
    summary = {
        "scene": str(scene),
        "ground_truth_gaussians": len(gmap),
        "ply": str(ply),
        "views": list(VIEW_OFFSETS),
        "image_size": [width, height],
        "wall_s": round(time.perf_counter() - t0, 3),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    env.close()
    print(json.dumps(summary, indent=2))
    return summary


def _contact_sheet(frames, names, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(frames)
    fig, axes = plt.subplots(2, n, figsize=(2.2 * n, 3.6))
    for k, (f, name) in enumerate(zip(frames, names)):
        axes[0, k].imshow(f.rgb)
        axes[0, k].set_title(name, fontsize=7)
        axes[1, k].imshow(colorize_depth(f.depth))
        for a in axes[:, k]:
            a.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
