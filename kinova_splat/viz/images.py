"""Image helpers: RGB and colour-mapped depth PNGs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from kinova_splat.camera import RGBDFrame


def colorize_depth(
    depth: np.ndarray, vmin: float | None = None, vmax: float | None = None
) -> np.ndarray:
    """Depth [H, W] (m, 0 = invalid) to uint8 RGB with matplotlib's turbo map; invalid = black."""
    from matplotlib import colormaps

    d = np.asarray(depth, dtype=np.float64)
    valid = np.isfinite(d) & (d > 0)
    if not valid.any():
        return np.zeros(d.shape + (3,), dtype=np.uint8)
    lo = d[valid].min() if vmin is None else vmin
    hi = d[valid].max() if vmax is None else vmax
    t = np.clip((d - lo) / max(hi - lo, 1e-9), 0, 1)
    rgb = (colormaps["turbo"](t)[..., :3] * 255).astype(np.uint8)
    rgb[~valid] = 0
    return rgb


def save_rgbd(frame: RGBDFrame, out_dir: Path, name: str) -> list[Path]:
    """Write ``NAME_rgb.png`` and ``NAME_depth.png`` (colour-mapped) into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    a, b = out_dir / f"{name}_rgb.png", out_dir / f"{name}_depth.png"
    Image.fromarray(frame.rgb).save(a)
    Image.fromarray(colorize_depth(frame.depth)).save(b)
    return [a, b]
