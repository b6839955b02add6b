import numpy as np
import pytest
from plyfile import PlyData, PlyElement

from kinova_splat.errors import PlyFormatError
from kinova_splat.splat.ply import SH_C0, read_ply, write_ply

from .test_gaussian_map import random_map


def test_round_trip_is_exact(tmp_path):
    """Exact for maps and for the files write_ply itself writes (see the next test for
    files from other tools)."""
    g = random_map(500, seed=3)
    g.colors[:3] = [[0.0, 1.0, 0.5], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]]  # at the bounds
    a = write_ply(g, tmp_path / "a.ply")
    h = read_ply(a)
    b = write_ply(h, tmp_path / "b.ply")
    assert a.read_bytes() == b.read_bytes()  # bit-exact second generation
    for name in ("means", "log_scales", "opacity_logits", "quats"):
        np.testing.assert_array_equal(getattr(h, name), getattr(g, name).astype(np.float32))
    np.testing.assert_allclose(h.colors, g.colors, atol=1e-6)


def test_layout_is_the_original_3dgs_one(tmp_path):
    g = random_map(3)
    v = PlyData.read(str(write_ply(g, tmp_path / "m.ply")))["vertex"].data
    names = v.dtype.names
    assert names[:9] == ("x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2")
    assert sum(n.startswith("f_rest_") for n in names) == 45
    assert names[-8:] == (
        "opacity",
        "scale_0",
        "scale_1",
        "scale_2",
        "rot_0",
        "rot_1",
        "rot_2",
        "rot_3",
    )
    np.testing.assert_allclose(v["f_dc_0"], (g.colors[:, 0] - 0.5) / SH_C0, rtol=1e-6)
    np.testing.assert_allclose(v["rot_0"], g.quats[:, 0], rtol=1e-6)


def test_foreign_file_without_sh_rest_loads(tmp_path):
    dt = [
        (k, "f4")
        for k in [
            "x",
            "y",
            "z",
            "f_dc_0",
            "f_dc_1",
            "f_dc_2",
            "opacity",
            "scale_0",
            "scale_1",
            "scale_2",
            "rot_0",
            "rot_1",
            "rot_2",
            "rot_3",
        ]
    ]
    arr = np.zeros(2, dtype=dt)
    arr["rot_0"] = 2.0  # unnormalised, as some trainers store them
    p = tmp_path / "foreign.ply"
    PlyData([PlyElement.describe(arr, "vertex")], text=True).write(str(p))
    g = read_ply(p)
    assert len(g) == 2
    np.testing.assert_allclose(g.quats[:, 0], 1.0)
    np.testing.assert_allclose(g.colors, 0.5)


def test_bad_files_raise_ply_format_error(tmp_path):
    good = write_ply(random_map(20), tmp_path / "good.ply").read_bytes()
    cases = {
        "missing.ply": None,
        "truncated.ply": good[: len(good) - 37],
        "garbage.ply": b"this is not a ply file\n",
        "header_only.ply": good[: good.index(b"end_header") + 11],
    }
    for name, data in cases.items():
        p = tmp_path / name
        if data is not None:
            p.write_bytes(data)
        with pytest.raises(PlyFormatError):
            read_ply(p)
    # a PLY of plain points (no 3DGS properties)
    pts = np.zeros(3, dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    p = tmp_path / "points.ply"
    PlyData([PlyElement.describe(pts, "vertex")]).write(str(p))
    with pytest.raises(PlyFormatError, match="missing"):
        read_ply(p)
    # NaN inside
    g = random_map(2)
    g.means[0, 0] = np.nan
    arr = PlyData.read(str(tmp_path / "good.ply"))["vertex"].data.copy()
    arr["x"][0] = np.nan
    p = tmp_path / "nan.ply"
    PlyData([PlyElement.describe(arr, "vertex")]).write(str(p))
    with pytest.raises(PlyFormatError, match="non-finite"):
        read_ply(p)


def test_foreign_sh_bands_are_dropped_so_bytes_do_not_round_trip(tmp_path):
    """A file with view-dependent bands (non-zero f_rest_*), non-unit quaternions and
    out-of-range DC colours loads, but writes back as a different file: the bands come
    back as zeros, the quaternions normalised, the colours clipped to [0, 1]."""
    src = write_ply(random_map(50, seed=4), tmp_path / "src.ply")
    arr = PlyData.read(str(src))["vertex"].data.copy()
    rng = np.random.default_rng(0)
    for i in range(45):
        arr[f"f_rest_{i}"] = rng.normal(size=len(arr))
    arr["rot_0"][:5] *= 3.0
    arr["f_dc_0"][5] = 4.0  # rgb = 0.5 + C0·4 > 1
    foreign = tmp_path / "foreign.ply"
    PlyData([PlyElement.describe(arr, "vertex")], text=False).write(str(foreign))
    g = read_ply(foreign)
    back = write_ply(g, tmp_path / "back.ply")
    assert back.read_bytes() != foreign.read_bytes()
    v = PlyData.read(str(back))["vertex"].data
    for i in range(45):
        assert not v[f"f_rest_{i}"].any()
    np.testing.assert_allclose(np.linalg.norm(g.quats, axis=1), 1.0, atol=1e-6)
    assert g.colors[5, 0] == 1.0
    for k in ("x", "y", "z", "opacity", "scale_0", "rot_1", "f_dc_1"):  # the rest is kept
        np.testing.assert_array_equal(v[k][5:], arr[k][5:], err_msg=k)
