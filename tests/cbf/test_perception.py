"""Perception barrier: the trajectory mask, the support render, the relative threshold and
∂h_p/∂q against finite differences over the joints."""

import numpy as np
import pytest

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig, TrajectoryMask
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import ConfigError, UnknownNameError
from kinova_splat.splat.info.eig_grad import appearance_eig
from kinova_splat.splat.info.fisher import FisherPrior, param_columns


def spread_prior(n, seed=0):
    """A plausible prior: log-normal information, 10 % of the Gaussians never observed."""
    rng = np.random.default_rng(seed)
    seen = rng.uniform(size=n) > 0.1
    color = rng.lognormal(-4.0, 1.5, (n, 3)) * seen[:, None]
    opacity = rng.lognormal(-5.0, 1.5, n) * seen
    means = rng.lognormal(-4.0, 1.5, (n, 3)) * seen[:, None]
    return color, opacity, means


def prior_of(color, opacity, means=None):
    """A FisherPrior whose colour, opacity and means columns are ``color`` [N, 3],
    ``opacity`` [N] and ``means`` [N, 3] (zero if None)."""
    prior = FisherPrior(len(opacity))
    cols = param_columns(prior.params)
    prior.H[:, cols["colors"]] = color
    prior.H[:, cols["opacity_logits"]] = opacity[:, None]
    if means is not None:
        prior.H[:, cols["means"]] = means
    return prior


# configurations of the Gen3 looking into the shelf, with a nominal command toward it
U_TOWARD = np.array([0.0, 0.4, 0.0, 0.3, 0.0, 0.2, 0.0])


@pytest.fixture(scope="module")
def world(shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))


@pytest.fixture(scope="module")
def barrier_factory(robot, world):
    def make(**kw):
        return PerceptionBarrier(robot, PerceptionConfig(**kw))

    return make


def ctx(robot, q, world, u=U_TOWARD, motion=0):
    return StepContext.at(robot, q, u, world, motion=motion)


def barrier_image(b, T):
    """The whole barrier image (no support window) of the view ``T``: the reference camera."""
    W, H = b.config.resolution
    return Camera(intrinsics_from_fovy(b.config.fovy, W, H), W, H, T)


def test_mask_is_the_union_of_balls(robot, shelf_map, world):
    cfg = PerceptionConfig(view_lookahead=(), min_lookahead=0.0)
    mask = TrajectoryMask(cfg)
    q = robot.configuration("home")
    robot.update(q)
    m = mask.compute(robot, U_TOWARD, world)
    assert m.stretch == 1.0 and len(m.centers) == cfg.horizon + 1
    # radius rule r = r_min + β1 exp(−β2 max(min ρ, 0)), brute force over all Gaussians
    rho = (
        np.linalg.norm(shelf_map.means[None] - m.centers[:, None], axis=2)
        - mask.c_eps * shelf_map.max_sigma()[None]
        - cfg.r_rob
    ).min(axis=1)
    # min ρ over the k nearest means is an upper bound of the exact one (and equal here)
    assert np.all(m.min_rho >= rho - 1e-12)
    np.testing.assert_allclose(
        m.radii, cfg.r_min + cfg.beta1 * np.exp(-cfg.beta2 * np.maximum(m.min_rho, 0)), 1e-12
    )
    d = np.linalg.norm(shelf_map.means[:, None] - m.centers[None], axis=2)
    inside = np.flatnonzero(np.any(d <= m.radii[None], axis=1))
    np.testing.assert_array_equal(m.index, inside)


def test_mask_at_rest_reaches_ahead(robot, world):
    q = robot.configuration("home")
    robot.update(q)
    paper = TrajectoryMask(PerceptionConfig(view_lookahead=(), min_lookahead=0.0))
    ours = TrajectoryMask(PerceptionConfig())
    # u_ref = 0: the paper's mask is one ball of r_min around the camera
    assert np.ptp(paper.compute(robot, np.zeros(7), world).centers, axis=0).max() == 0.0
    m = ours.compute(robot, np.zeros(7), world)
    assert len(m.index) > 0 and len(m.centers) == 11 + 2
    # a tiny command is stretched to the minimum look-ahead, its direction kept
    small = 0.05 * U_TOWARD
    ms = ours.compute(robot, small, world)
    assert ms.stretch > 1.0
    travel = np.linalg.norm(ms.path[-1] - ms.path[0])
    assert 0.5 * ours.config.min_lookahead < travel < 2.0 * ours.config.min_lookahead
    full = ours.compute(robot, ms.stretch * small, world)
    np.testing.assert_array_equal(robot.q, q)  # the rollout leaves the state as it was
    np.testing.assert_allclose(full.path, ms.path, atol=1e-12)


@pytest.mark.slow
def test_support_window_render_equals_full_render(robot, barrier_factory, shelf_map, world):
    b = barrier_factory(precision="float64")
    q = robot.configuration("home")
    b.select(ctx(robot, q, world))
    T = robot.camera_pose(q)
    sup = b.support(T)
    assert sup is not None and sup.n_masked_in_view > 0
    assert len(sup.gmap) < len(shelf_map)
    eig, g = b.eig(T, with_grad=True)
    # reference: the whole map in the whole barrier image
    cam = barrier_image(b, T)
    wc = np.zeros(len(shelf_map))
    wo = np.zeros(len(shelf_map))
    wc[b._index], wo[b._index] = b._w_color + b.range_weights(T[:3, 3]), b._w_opacity
    ref, g_ref = appearance_eig(shelf_map, cam, wc, wo, precision="float64")
    assert eig > 0
    np.testing.assert_allclose(eig, ref, rtol=1e-9)
    np.testing.assert_allclose(g, g_ref, rtol=1e-7, atol=1e-9 * np.abs(g_ref).max())


def _eig_at_one_view(robot, world, *barriers):
    """Each barrier's EIG at one view (``home`` + 0.05 rad, masks selected there): the
    camera pose, the EIGs, the first barrier's image camera and its (W, H)."""
    q = robot.configuration("home") + 0.05
    c_ = ctx(robot, q, world)
    for b in barriers:
        b.select(c_)
    T = robot.camera_pose(q)
    eigs = tuple(b.eig(T)[0] for b in barriers)
    return T, eigs, barrier_image(barriers[0], T), barriers[0].config.resolution


@pytest.mark.slow
def test_range_term_against_the_observed_fisher(robot, barrier_factory, shelf_map, world):
    """EIG(range) − EIG(none) = Σᵢ w_depth·H_obs[cᵢ]/w_rgb / (dᵢᵀ H_prior[μᵢ] dᵢ + λ_μ) over the
    masked set, with H_obs from the renderer's Fisher diagonal (a reference computation
    that does not use the barrier's weights)."""
    from kinova_splat.splat.info.fisher import observed_fisher, relative_damping

    wd = 0.7
    rng_b = barrier_factory(precision="float64", weight_depth=wd)
    app_b = barrier_factory(precision="float64", weight_depth=wd, geometry_eig="none")
    T, (e_rng, e_app), cam, (W, H) = _eig_at_one_view(robot, world, rng_b, app_b)
    Hobs = observed_fisher(shelf_map, cam, weight_rgb=1.0, weight_depth=wd, precision="float64")
    prior = world.fisher_prior
    cols = param_columns(prior.params)
    scale = prior.scale_for(W * H)
    Hm = prior.H[:, cols["means"]] / scale
    lam = relative_damping(Hm, 0.1, 1e-6)
    idx = rng_b._index
    d = shelf_map.means[idx] - T[:3, 3]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    obs = wd * Hobs[idx, cols["colors"].start]  # w_depth Σ_p w_ip² (w_rgb = 1)
    ref = float(np.sum(obs / (np.sum(d * d * Hm[idx], axis=1) + lam)))
    assert ref > 0.05 * e_app  # the range term is not negligible here
    assert e_rng - e_app == pytest.approx(ref, rel=1e-6)


def test_geometry_eig_checks_its_inputs(robot, shelf_map):
    from kinova_splat.errors import KinovaSplatError

    with pytest.raises(UnknownNameError, match="geometry_eig"):
        PerceptionBarrier(robot, PerceptionConfig(geometry_eig="bogus"))
    with pytest.raises(ConfigError, match="weight_rgb"):
        PerceptionBarrier(robot, PerceptionConfig(weight_rgb=0.0))
    b = PerceptionBarrier(robot, PerceptionConfig())
    prior = FisherPrior(len(shelf_map), params=("colors", "opacity_logits"))
    with pytest.raises(KinovaSplatError, match="means"):
        b.compute(
            StepContext.at(robot, robot.configuration("home"), U_TOWARD, MapView(shelf_map, prior))
        )


@pytest.mark.slow
def test_relative_damping_and_threshold(robot, barrier_factory, world):
    b = barrier_factory(info_threshold_mode="motion")
    q = robot.configuration("home")
    v1 = b.compute(ctx(robot, q, world))
    med = np.median(b.prior_color[b.prior_color > 0])
    np.testing.assert_allclose(b.lam_color, 0.1 * med, rtol=1e-12)
    assert b.reference == pytest.approx(max(v1.info.eig, 1.0))
    assert v1.h[0] == pytest.approx(1.0 - b.config.info_ratio)
    assert b.threshold() == pytest.approx(b.config.info_ratio * b.reference)
    # the reference holds within a motion, is reset by a new motion and by a map update
    q2 = q + 0.05
    v2 = b.compute(ctx(robot, q2, world))
    assert v2.info.eig_ref == v1.info.eig_ref
    v3 = b.compute(ctx(robot, q2, world, motion=1))
    assert v3.info.eig_ref == pytest.approx(max(v2.info.eig, 1.0))
    assert v3.h[0] == pytest.approx(1.0 - b.config.info_ratio)
    updated = MapView(world.gmap, world.fisher_prior)
    updated.update(world.gmap, world.fisher_prior)
    v4 = b.compute(ctx(robot, q, updated, motion=1))
    assert v4.info.eig_ref == pytest.approx(max(v1.info.eig, 1.0))
    # absolute mode: the paper's form in EIG units, FisherRF's λ
    a = barrier_factory(info_threshold_mode="absolute", info_threshold=5.0, damping_rel=0.0)
    va = a.compute(ctx(robot, q, world))
    assert a.lam_color == 1e-6
    assert va.h[0] == pytest.approx(va.info.eig - 5.0)
    with pytest.raises(UnknownNameError):
        PerceptionBarrier(robot, PerceptionConfig(info_threshold_mode="max"))


def test_run_threshold_is_never_reset(robot, barrier_factory, world):
    b = barrier_factory(info_threshold_mode="run")
    q = robot.configuration("home")
    v1 = b.compute(ctx(robot, q, world))
    ref = b.reference
    assert ref == pytest.approx(max(v1.info.eig, 1.0))
    updated = MapView(world.gmap, world.fisher_prior)
    updated.update(world.gmap, world.fisher_prior)
    for k, (qk, w) in enumerate([(q + 0.05, world), (q - 0.05, updated), (q, updated)]):
        v = b.compute(ctx(robot, qk, w, motion=k + 1))  # new motions, a map update
        assert v.info.eig_ref == ref
        scale = max(ref, v.info.eig, b.config.ref_floor)
        assert v.h[0] == pytest.approx((v.info.eig - b.config.info_ratio * ref) / scale)


def test_goal_threshold_is_satisfied_at_the_goal_and_asks_elsewhere(robot, barrier_factory, world):
    b = barrier_factory(info_threshold_mode="goal")
    home = robot.configuration("home")
    goal = robot.camera_pose(home)
    # at the goal view the ask has faded: h_p = EIG/EIG_goal = 1, a motion can rest there
    v = b.compute(StepContext.at(robot, home, U_TOWARD, world, goal=goal))
    assert v.info.eig > 0
    assert v.h[0] == pytest.approx(1.0, rel=1e-9)
    # beyond goal_radius: κ times the goal view's EIG over this step's mask
    q = home + np.array([0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3])
    assert np.linalg.norm(robot.camera_pose(q)[:3, 3] - goal[:3, 3]) > b.config.goal_radius
    v2 = b.compute(StepContext.at(robot, q, U_TOWARD, world, goal=goal))
    goal_eig, _ = b.eig(goal)
    assert v2.info.eig_ref == pytest.approx(goal_eig, rel=1e-9)
    ref, kappa = v2.info.eig_ref, b.config.info_ratio
    scale = max(ref, v2.info.eig, b.config.ref_floor)
    assert v2.h[0] == pytest.approx((v2.info.eig - kappa * ref) / scale)


@pytest.mark.slow
def test_bounded_scale_keeps_the_zero_set_and_bounds_h(robot, barrier_factory, world):
    """``h_scale = "bounded"``: ``h_p = (EIG − κ I_ref) / max(I_ref, EIG, ref_floor)`` with
    ``I_ref`` the goal view's EIG, not floored.  The sign of the paper's ``EIG − I_c``
    everywhere, ``h_p`` in ``[−κ, 1]``, the reference scale's value and gradient wherever
    both have the same ``I_ref`` and the view holds less than it, and a goal view that holds
    less than ``ref_floor`` still satisfies the row (the reference scale's floored threshold
    ``κ·ref_floor`` puts such a goal outside its safe set)."""
    bounded = barrier_factory(info_threshold_mode="goal")
    plain = barrier_factory(info_threshold_mode="goal", h_scale="reference")
    floor = bounded.config.ref_floor
    home = robot.configuration("home")
    rng = np.random.default_rng(5)
    kappa = bounded.config.info_ratio
    below = faded_above = poor_goal = 0
    away = home.copy()
    away[0] += np.pi  # the base turned round: the camera looks away from the map
    for k in range(20):
        # every fifth state and its goal look (half) away from the map: EIGs below the floor
        poor = k % 5 == 4
        q = (0.5 * (home + away) if poor else home) + rng.uniform(-0.4, 0.4, 7)
        # goal views far away and (every other state) within the fade of goal_radius
        spread = 0.5 if k % 2 else 0.03
        base = away if poor else (home if k % 2 else q)
        goal = robot.camera_pose(base + rng.uniform(-spread, spread, 7))
        c = StepContext.at(robot, q, U_TOWARD, world, goal=goal)
        vb, vr = bounded.compute(c), plain.compute(c)
        eig, ref = vb.info.eig, vb.info.eig_ref
        goal_eig, _ = bounded.eig(goal)
        assert ref == pytest.approx(goal_eig, rel=1e-12, abs=1e-12)
        assert vr.info.eig == eig and vr.info.eig_ref == pytest.approx(max(goal_eig, floor))
        kap = eig / vr.info.eig_ref - vr.h[0]  # κ after the goal fade
        assert np.sign(vb.h[0]) == np.sign(eig - kap * ref)
        assert -kappa - 1e-12 <= vb.h[0] <= 1.0 + 1e-12
        if goal_eig < floor:  # the goal satisfies the row; the floored threshold did not
            assert vb.h[0] >= 0.0
            poor_goal += int(eig < kap * floor and vr.h[0] < 0)
        elif eig <= ref:
            assert vb.h[0] == pytest.approx(vr.h[0], rel=1e-12, abs=1e-15)
            np.testing.assert_allclose(vb.grad, vr.grad, rtol=1e-12, atol=1e-15)
            below += 1
        else:  # the reference scale grows without bound; the bounded one is its ref/EIG
            assert vr.h[0] > vb.h[0]
            assert vb.h[0] * eig == pytest.approx(vr.h[0] * ref, rel=1e-9)
            np.testing.assert_allclose(vb.grad * eig, vr.grad * ref, rtol=1e-9, atol=1e-12)
            faded_above += int(kap < kappa - 1e-9)  # inside the fade: ∇κ ≠ 0
    assert below and faded_above and poor_goal, (below, faded_above, poor_goal)
    with pytest.raises(UnknownNameError):
        PerceptionBarrier(robot, PerceptionConfig(h_scale="max"))
    with pytest.raises(ConfigError, match="ref_floor"):
        PerceptionBarrier(robot, PerceptionConfig(ref_floor=0.0))


def test_goal_fade_gradient_matches_finite_differences(robot, barrier_factory):
    b = barrier_factory(info_threshold_mode="goal")
    home = robot.configuration("home")
    goal = robot.camera_pose(home + 0.02)  # about 4 cm away: inside the fade
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = home + rng.uniform(-0.01, 0.01, 7)
        robot.update(q)
        k, g, _ = b._goal_fade(robot, robot.camera_pose(q), goal)
        assert 0 < k < b.config.info_ratio
        fd = np.zeros(7)
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = 1e-6
            robot.update(q + dq)
            kp, _, _ = b._goal_fade(robot, robot.camera_pose(q + dq), goal)
            robot.update(q - dq)
            km, _, _ = b._goal_fade(robot, robot.camera_pose(q - dq), goal)
            fd[i] = (kp - km) / 2e-6
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-8)


def test_frontier_distance_is_the_free_run_ahead_of_the_motion(robot, barrier_factory):
    from kinova_splat.cbf.barriers.perception import MaskResult
    from kinova_splat.splat.mapping.occupancy import OccupancyGrid

    grid = OccupancyGrid((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), voxel=0.02)
    grid.mark_free_box((0.0, 0.0, 0.0), (0.5, 0.1, 0.1))  # free for x in [-0.5, 0.5]
    b = barrier_factory()
    T = np.eye(4)  # optical axis +z
    path = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    m = MaskResult(np.zeros(0, dtype=np.int64), path, np.full(3, 0.1), np.zeros(3), path)
    d = b.frontier_distance(grid, m, T)
    assert d == pytest.approx(0.5, abs=0.021)  # along +x to the box end; the side is ignored
    # no motion: along the optical axis (+z), the box ends at 0.1
    still = np.zeros((3, 3))
    m0 = MaskResult(np.zeros(0, dtype=np.int64), still, np.full(3, 0.1), np.zeros(3), still)
    assert b.frontier_distance(grid, m0, T) == pytest.approx(0.1, abs=0.021)  # one voxel
    # the paper's form: the nearest frontier voxel to the path (≈ the box's side, 0.1 m)
    p = barrier_factory(frontier_mode="path")
    assert p.frontier_distance(grid, m, T) < 0.11
    assert b.frontier_distance(None, m, T) == np.inf


@pytest.mark.parametrize("mode", ["relative", "absolute"])
def test_analytic_gradient_matches_joint_finite_differences(robot, barrier_factory, world, mode):
    # the rasteriser is piecewise smooth (alpha cut-offs, integer footprints): a tiny step
    # in float64 stays on one smooth piece
    kw = dict(precision="float64", info_threshold_mode=mode, fd_eps=1e-8)
    ana = barrier_factory(**kw)
    fd = barrier_factory(gradient="fd", **kw)
    rng = np.random.default_rng(3)
    home = robot.configuration("home")
    checked = 0
    for k in range(3):
        # generic states: at "home" the camera faces the shelf's planes square-on, many
        # Gaussians share one depth and any translation reorders them (a discontinuity)
        q = home + rng.uniform(-0.1, 0.1, 7)
        va = ana.compute(ctx(robot, q, world, motion=k))
        vf = fd.compute(ctx(robot, q, world, motion=k))
        np.testing.assert_array_equal(robot.q, q)  # the FD mode restores the state
        assert va.h[0] == pytest.approx(vf.h[0], rel=1e-12)
        if va.info.eig <= 0:
            continue
        err = np.linalg.norm(va.grad - vf.grad) / np.linalg.norm(vf.grad)
        assert err < 1e-3, (k, err, va.grad, vf.grad)
        checked += 1
    assert checked >= 2


def test_full_geometry_eig_against_the_observed_fisher(robot, shelf_map):
    """``geometry_eig = "full"``: the row's EIG is FisherRF's over every prior column of the
    masked set (means, scales, opacity, colours; per-group damped λ), computed on the support
    window; the reference renders the whole map in the whole barrier image.  It is larger
    than the appearance + range EIG of the same view."""
    from kinova_splat.splat.info.fisher import observed_fisher, relative_damping

    rng = np.random.default_rng(4)
    n = len(shelf_map)
    prior = FisherPrior(n, pixels=160 * 120)  # a reference image larger than the barrier's
    seen = rng.uniform(size=n) > 0.1
    prior.H[:] = rng.lognormal(-4.0, 1.5, prior.H.shape) * seen[:, None]
    # parameter groups on different scales, so that one λ per group differs from a global one
    for k, sl in enumerate(param_columns(prior.params).values()):
        prior.H[:, sl] *= 10.0 ** (2 * k - 3)
    world = MapView(shelf_map, prior)
    full = PerceptionBarrier(robot, PerceptionConfig(precision="float64", geometry_eig="full"))
    part = PerceptionBarrier(robot, PerceptionConfig(precision="float64"))
    T, (e_full, e_part), cam, (W, H) = _eig_at_one_view(robot, world, full, part)
    Hobs = observed_fisher(shelf_map, cam, params=prior.params, precision="float64")
    Hp = prior.H / prior.scale_for(W * H)
    lam = np.zeros(Hp.shape[1])
    for sl in param_columns(prior.params).values():
        lam[sl] = relative_damping(Hp[:, sl], 0.1, 1e-6)
    idx = full._index
    ref = float(np.sum(Hobs[idx] / (Hp[idx] + lam)))
    assert ref > 0
    assert e_full == pytest.approx(ref, rel=1e-6)
    assert e_full > e_part


def test_full_geometry_eig_twist_gradient_matches_joint_finite_differences(robot, world):
    """The full mode's pose gradient (forward differences over the camera twist, through the
    LOCAL camera Jacobian) against central differences of the same value over the joints."""
    from kinova_splat.splat.info.fisher import FisherPrior as FP

    n = len(world.gmap)
    prior = FP(n)
    prior.H[:] = np.random.default_rng(6).lognormal(-4.0, 1.5, prior.H.shape)
    w = MapView(world.gmap, prior)
    # a tiny step in float64 stays on one smooth piece of the rasteriser (as above)
    kw = dict(precision="float64", geometry_eig="full", info_threshold_mode="absolute")
    twist = PerceptionBarrier(robot, PerceptionConfig(fd_eps=1e-8, **kw))
    joint = PerceptionBarrier(robot, PerceptionConfig(gradient="fd", fd_eps=1e-8, **kw))
    rng = np.random.default_rng(8)
    home = robot.configuration("home")
    checked = 0
    for k in range(3):
        q = home + rng.uniform(-0.1, 0.1, 7)
        va = twist.compute(ctx(robot, q, w, motion=k))
        vf = joint.compute(ctx(robot, q, w, motion=k))
        assert va.h[0] == pytest.approx(vf.h[0], rel=1e-12)
        if va.info.eig <= 0:
            continue
        err = np.linalg.norm(va.grad - vf.grad) / np.linalg.norm(vf.grad)
        assert err < 1e-3, (k, err)
        checked += 1
    assert checked >= 2
