"""Headless Chromium for the viz tests: find (or install) it and take screenshots."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
# Headless, as root, without network side channels; WebGL on SwiftShader (software).
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
)


def find_chromium() -> str | None:
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def install_chromium() -> str:
    """Try Debian's ``chromium`` package (root + apt-get only); '' or the reason it failed."""
    if os.environ.get("KINOVA_SPLAT_NO_INSTALL"):
        return "KINOVA_SPLAT_NO_INSTALL is set"
    if not hasattr(os, "geteuid") or os.geteuid() != 0 or not shutil.which("apt-get"):
        return "not root or no apt-get"
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for cmd in (["apt-get", "update", "-q"], ["apt-get", "install", "-y", "-q", "chromium"]):
        try:
            r = subprocess.run(cmd, capture_output=True, env=env, timeout=900)
        except (OSError, subprocess.TimeoutExpired) as exc:
            return f"{' '.join(cmd)}: {exc}"
        if r.returncode != 0:
            return f"{' '.join(cmd)} failed: {r.stderr.decode(errors='replace')[-300:]}"
    return ""


def screenshot(
    chromium: str, url: str, out: Path, size=(800, 600), budget_ms: int = 8000
) -> np.ndarray:
    """Open ``url``, let it render for ``budget_ms`` of virtual time, save ``out``; RGB [H,W,3]."""
    from PIL import Image

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        cmd = [
            chromium,
            *FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={size[0]},{size[1]}",
            f"--virtual-time-budget={budget_ms}",
            f"--screenshot={out}",
            url,
        ]
        r = subprocess.run(cmd, capture_output=True, timeout=120)
    if r.returncode != 0 or not out.exists():
        raise RuntimeError(
            f"chromium failed ({r.returncode}): {r.stderr.decode(errors='replace')[-1500:]}"
        )
    return np.asarray(Image.open(out).convert("RGB"))


@pytest.fixture(scope="session")
def chromium():
    """Path of a Chromium; installs Debian's package when missing (root), else skips."""
    path = find_chromium()
    if path is None:
        why = install_chromium()
        path = find_chromium()
        if path is None:
            pytest.skip(f"chromium is not installed and could not be installed: {why}")
    return path


@pytest.fixture(scope="session")
def shoot(chromium):
    """``shoot(url, out_png, size=(W, H))`` -> the screenshot as RGB [H, W, 3]."""

    def _shoot(url, out, size=(800, 600), budget_ms=8000):
        return screenshot(chromium, url, out, size, budget_ms)

    return _shoot


def decode_commands(html: str) -> list[dict]:
    """The meshcat commands (decoded msgpack dicts) embedded in a static page."""
    import base64
    import re

    import umsgpack

    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


@pytest.fixture(scope="session")
def meshcat_commands():
    """``meshcat_commands(html)`` -> the decoded commands of a static page."""
    return decode_commands
