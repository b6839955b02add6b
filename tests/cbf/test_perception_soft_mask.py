"""The perception row's soft mask (``mask_band``, issue 27 item 6): band 0 is the binary
mask exactly; with a band each Gaussian's membership is the smoothstep of its distance
beyond the nearest ball's edge (against brute force); the EIG is linear in the
memberships in every geometry mode; and the EIG over the mask that follows the command is
continuous in the command with a band (its largest step between neighbouring commands
shrinks with the spacing) and jumps without one."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import (
    MaskResult,
    PerceptionBarrier,
    PerceptionConfig,
    TrajectoryMask,
)
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import ConfigError
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior
from tests.cbf.test_perception_mask_contracts import _brute


@pytest.fixture(scope="module")
def world(shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))


def test_band_zero_is_the_binary_mask(robot, world):
    robot.update(robot.configuration("home"))
    m = TrajectoryMask(PerceptionConfig(mask_band=0.0)).compute(robot, U_TOWARD, world)
    *_, inside, _ = _brute(robot, U_TOWARD, world, PerceptionConfig())
    np.testing.assert_array_equal(m.index, inside)
    assert m.weight.shape == m.index.shape and np.all(m.weight == 1.0)


@pytest.mark.parametrize("band", [0.02, 0.08])
def test_memberships_against_brute_force(robot, world, band):
    c = PerceptionConfig(mask_band=band)
    robot.update(robot.configuration("home"))
    m = TrajectoryMask(c).compute(robot, U_TOWARD, world)
    _, _, _, radii, inside, D = _brute(robot, U_TOWARD, world, c)
    t = np.clip((radii[:, None] + band - D) / band, 0.0, 1.0)  # [B, N]
    w = np.max(t * t * (3 - 2 * t), axis=0)
    want = np.flatnonzero(w > 0)
    np.testing.assert_array_equal(m.index, want)
    np.testing.assert_allclose(m.weight, w[want], rtol=0, atol=1e-12)
    # the binary mask's Gaussians keep weight 1; the band adds Gaussians of weight in (0, 1)
    core = np.isin(m.index, inside)
    assert np.all(m.weight[core] == 1.0)
    assert (~core).any() and np.all((m.weight[~core] > 0) & (m.weight[~core] < 1))


def test_a_negative_band_is_a_typed_error(robot):
    with pytest.raises(ConfigError, match="mask_band"):
        PerceptionBarrier(robot, PerceptionConfig(mask_band=-0.01))


@pytest.mark.parametrize("geometry", ["none", "range", "full"])
def test_the_eig_is_linear_in_the_memberships(robot, world, geometry, monkeypatch):
    """Halving every membership halves the EIG (appearance, range and every column of the
    full EIG carry the weight), and a membership of 0 removes a Gaussian as leaving the
    mask would."""
    q = robot.configuration("home") + 0.05
    ctx = StepContext.at(robot, q, U_TOWARD, world)
    kw = {"geometry_eig": geometry, "precision": "float64"}
    full = PerceptionBarrier(robot, PerceptionConfig(**kw))
    m = full.select(ctx)
    T = robot.camera_pose(q)
    e1 = full.eig(T)[0]
    assert e1 > 0
    half = PerceptionBarrier(robot, PerceptionConfig(**kw))
    orig = half.mask.compute

    def scaled(robot_, u, w, factor):
        r = orig(robot_, u, w)
        return MaskResult(r.index, r.centers, r.radii, r.min_rho, r.path, r.stretch, factor)

    monkeypatch.setattr(half.mask, "compute", lambda r, u, w: scaled(r, u, w, 0.5 * m.weight))
    half.select(ctx)
    assert half.eig(T)[0] == pytest.approx(0.5 * e1, rel=1e-9)
    # zero weight on the first half of the mask: the EIG of a mask without those Gaussians
    k = len(m.index) // 2
    drop = m.weight.copy()
    drop[:k] = 0.0
    monkeypatch.setattr(half.mask, "compute", lambda r, u, w: scaled(r, u, w, drop))
    half.select(ctx)
    e_drop = half.eig(T)[0]
    monkeypatch.setattr(
        half.mask,
        "compute",
        lambda r, u, w: (
            lambda x: MaskResult(x.index[k:], x.centers, x.radii, x.min_rho, x.path, x.stretch)
        )(orig(r, u, w)),
    )
    half.select(ctx)
    assert e_drop == pytest.approx(half.eig(T)[0], rel=1e-9)


def _sweep(robot, world, band, n):
    """The EIG of a view ahead (as the goal mode's reference is) over the mask that follows
    the command, for ``n`` commands turning from ``U_TOWARD`` toward its reflection in the
    first joint."""
    q = robot.configuration("home")
    b = PerceptionBarrier(robot, PerceptionConfig(mask_band=band, precision="float64"))
    T = robot.camera_pose(q + 0.6 * U_TOWARD + np.array([0.3, 0, 0, 0, 0, 0, 0]))
    out = []
    for a in np.linspace(0.0, 1.0, n):
        u = U_TOWARD * np.array([1 - 2 * a, 1, 1, 1, 1, 1, 1]) + np.array(
            [0.3 * a, 0, 0, 0, 0, 0, 0]
        )
        b.select(StepContext.at(robot, q, u, world))
        out.append(b.eig(T)[0])
    return np.asarray(out)


def test_the_eig_follows_the_command_continuously_with_a_band(robot, world):
    """Between neighbouring commands the binary mask's EIG jumps (a Gaussian crossing a
    ball's edge enters whole); with a band the largest step shrinks as the commands get
    closer, as a continuous function's does."""
    jumps = {}
    for band in (0.0, 0.05):
        coarse = np.max(np.abs(np.diff(_sweep(robot, world, band, 41))))
        fine = np.max(np.abs(np.diff(_sweep(robot, world, band, 161))))
        jumps[band] = fine / coarse
    assert jumps[0.05] < 0.5  # four times finer: the largest step at most half as large
    assert jumps[0.0] > jumps[0.05]
