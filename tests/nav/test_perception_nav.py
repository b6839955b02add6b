"""Active-perception navigation of ground robots (paper §IV-B–D): the perception row on the
unicycle (δ_p = 0 when nothing conflicts, the hard mode's documented fallback), the
route follower, the grids, and the ``--quick`` runs of the three commands (schema, files,
resume, the adaptive weight varying over an episode, zero contacts)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
from kinova_splat.cbf.barriers.perception import PerceptionBarrier
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.errors import ConfigError, UnknownNameError
from kinova_splat.nav.ground import Unicycle
from kinova_splat.nav.perception_nav import (
    ROW_FIELDS,
    STEP_FIELDS,
    GroundNavConfig,
    RouteFollower,
    occupancy_entropy,
    perception_config,
)
from kinova_splat.nav.perception_runs import ablation_grid, mean_ci, perception_grid
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.info.fisher import DEFAULT_PARAMS, FisherPrior, n_columns
from kinova_splat.splat.mapping.occupancy import OccupancyGrid

DT = 0.1


def _wall_map(n: int = 400, x: float = 2.0, seed: int = 0):
    """A textured wall of Gaussians at ``x`` m in front of a robot at the origin facing +x,
    with a Fisher prior of weakly observed Gaussians."""
    rng = np.random.default_rng(seed)
    means = np.c_[
        np.full(n, x) + rng.normal(0, 0.01, n),
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(0.1, 0.8, n),
    ]
    gmap = GaussianMap.from_arrays(
        means, np.full((n, 3), 0.03), rng.uniform(0.2, 0.8, (n, 3)), np.full(n, 0.9)
    )
    prior = FisherPrior(n, DEFAULT_PARAMS)
    prior.add(rng.uniform(0.0, 1.0, (n, n_columns(DEFAULT_PARAMS))), 40 * 30)
    return gmap, prior


def _filter(slack: SlackWeight, info_ratio: float, v_max: float = 0.3):
    robot = Unicycle(radius=0.2, v_max=v_max, omega_max=1.0, height=0.3, camera_height=0.35)
    robot.update([0.0, 0.0, 0.0])
    gmap, prior = _wall_map()
    world = MapView(gmap, fisher_prior=prior)
    cfg = perception_config(GroundNavConfig(), 0.2)
    from dataclasses import replace

    cfg = replace(cfg, info_ratio=info_ratio)
    bars = [EnvironmentBarrier(robot, cell=0.2), PerceptionBarrier(robot, cfg)]
    fcfg = FilterConfig(weighting="identity", dt=DT)
    return robot, SafetyFilter(robot, bars, slack, fcfg, world)


def test_perception_row_unrelaxed_when_nothing_conflicts():
    """The first view sets I_ref (h_p = 1 − κ > 0): a nominal that keeps the view needs no
    slack, and the filter passes it unchanged."""
    robot, filt = _filter(SlackWeight(), info_ratio=0.8)
    u_ref = np.array([0.05, 0.0])
    res = filt.solve(robot.q, u_ref)
    h_p = float(res.values["perception"].h[0])
    assert h_p == pytest.approx(0.2, abs=1e-9)
    assert not res.fallback
    assert res.slack.size == 1 and res.slack[0] <= 1e-9
    np.testing.assert_allclose(res.u, u_ref, atol=1e-6)


def test_perception_row_relaxed_when_the_view_holds_too_little():
    """κ > 1: the view holds less than the threshold (h_p < 0); with a slack the QP stays
    feasible and the slack is positive (the row is relaxed, not dropped)."""
    robot, filt = _filter(SlackWeight(mode="fixed", xi_fixed=0.5), info_ratio=3.0)
    res = filt.solve(robot.q, np.array([0.0, 0.0]))
    assert res.values["perception"].h[0] < -1.0
    assert not res.fallback
    assert res.slack[0] > 1e-3


def test_hard_perception_row_infeasible_brakes_with_a_logged_reason():
    """The paper's hard perception constraint: h_p ≪ 0 asks for more than the input box
    can give, the QP is infeasible and the filter brakes (u = 0) and logs why."""
    robot, filt = _filter(SlackWeight(mode="hard"), info_ratio=50.0, v_max=0.05)
    res = filt.solve(robot.q, np.array([0.05, 0.0]))
    assert res.fallback
    np.testing.assert_array_equal(res.u, np.zeros(2))
    assert filt.events and "braking" in filt.events[-1].message
    # the safety rows alone were feasible: the same state with the slack solves
    robot2, filt2 = _filter(SlackWeight(), info_ratio=50.0, v_max=0.05)
    assert not filt2.solve(robot2.q, np.array([0.05, 0.0])).fallback


def test_route_follower_turns_toward_the_route_and_scans_without_one():
    robot = Unicycle(radius=0.2, v_max=0.3, omega_max=1.0)
    f = RouteFollower(robot, goal=[3.0, 0.0], lookahead=0.6, goal_tol=0.2)
    f.set_route(np.array([[0.0, 0.0], [0.0, 2.0]]), to_goal=False)
    v, w = f(np.array([0.0, 0.0, 0.0]))  # route to the left: turn left, slow
    assert w > 0 and v < 0.05
    v, w = f(np.array([0.0, 0.0, np.pi / 2]))  # aligned: full speed, no turn
    assert v == pytest.approx(0.3) and abs(w) < 1e-9
    f.set_route(None, to_goal=False)
    v, w = f(np.array([0.0, 0.0, 0.0]))
    assert v == 0.0 and w > 0  # scan in place


def test_occupancy_entropy_counts_unknown_voxels_as_one_bit():
    g = OccupancyGrid(lower=(0, 0, 0), upper=(1, 1, 0.4), voxel=0.1)
    assert occupancy_entropy(g, 0, 4) == pytest.approx(10 * 10 * 4)
    g.mark_free_box([0.5, 0.5, 0.2], [0.5, 0.5, 0.2])
    assert occupancy_entropy(g, 0, 4) < 10 * 10 * 4


def test_config_errors_are_typed():
    with pytest.raises(UnknownNameError):
        GroundNavConfig(method="nbv")
    with pytest.raises(ConfigError):
        GroundNavConfig(method="caap", robot="bicycle")
    with pytest.raises(ConfigError):
        GroundNavConfig(slack="fixed", w_p=0.0)


def test_grids_share_start_and_differ_only_in_their_arm():
    g = perception_grid(["splat_cbf", "caap", "passive"], [0, 1])
    assert [c.arm for c in g] == ["splat_cbf"] * 2 + ["caap"] * 2 + ["passive"] * 2
    a = ablation_grid([3])
    assert [c.arm for c in a] == [
        "splat_cbf",
        "fixed_0.05",
        "fixed_0.25",
        "fixed_0.5",
        "fixed_2",
        "hard",
    ]
    assert {c.xi_fixed for c in a if c.slack == "fixed"} == {0.1, 0.5, 1.0, 4.0}
    from dataclasses import asdict

    own = {"method", "slack", "w_p", "arm"}  # what an arm may set; everything else shared
    shared = [{k: v for k, v in asdict(c).items() if k not in own} for c in a]
    assert all(x == shared[0] for x in shared) and shared[0]["seed"] == 3
    p = perception_grid(["splat_cbf", "caap", "passive"], [0])
    shared = [{k: v for k, v in asdict(c).items() if k not in own} for c in p]
    assert all(x == shared[0] for x in shared)


def test_mean_ci_matches_student_t():
    m, h, n = mean_ci([1.0, 2.0, 3.0, float("nan")])
    assert (m, n) == (2.0, 3)
    assert h == pytest.approx(4.302652729911275 * 1.0 / np.sqrt(3))


# ---------------------------------------------------------------------------- commands
def _rows(out):
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


def _steps(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_quick_commands_write_their_schema(tmp_path):
    from kinova_splat.cli import main

    for cmd, arms in (
        ("nav-perception", {"splat_cbf", "caap", "passive"}),
        ("nav-ackermann", {"splat_cbf"}),
    ):
        out = tmp_path / cmd
        assert main([cmd, "--quick", "--out", str(out)]) == 0
        rows = _rows(out)
        assert {r["arm"] for r in rows} == arms
        for r in rows:
            assert set(ROW_FIELDS) <= set(r)
            assert r["contacts"] == 0 and r["steps"] > 0 and r["frames"] >= 1
            st = _steps(out / "steps" / f"{r['robot']}_{r['arm']}_s{r['seed']}.csv")
            assert list(st[0]) == list(STEP_FIELDS) and len(st) == r["steps"]
            xi = np.array([float(s["xi"]) for s in st])
            if r["arm"] == "splat_cbf":  # the adaptive weight moves over the episode
                assert xi.max() - xi.min() > 0.1
            elif r["arm"] == "caap":  # CAAP's weight is fixed
                assert np.all(xi == 1.0)
            else:  # passive: no perception row
                assert np.all(np.isnan(xi))
        report = (out / "report.md").read_text()
        assert "95 %" in report and (out / "trajectories.png").stat().st_size > 0
        assert (out / "uncertainty.png").stat().st_size > 0
        assert (out / "barriers.png").stat().st_size > 0
        # resume adds nothing; a second run without it refuses
        assert main([cmd, "--quick", "--out", str(out), "--resume"]) == 0
        assert len(_rows(out)) == len(rows)
        assert main([cmd, "--quick", "--out", str(out)]) == 2  # ConfigError
    rows = {r["arm"]: r for r in _rows(tmp_path / "nav-perception")}
    assert rows["passive"]["mean_h_p"] is None  # no perception row (NaN in the file)
    assert rows["splat_cbf"]["robot"] == "unicycle"
    assert _rows(tmp_path / "nav-ackermann")[0]["robot"] == "bicycle"


@pytest.mark.slow
def test_quick_ablation_runs_every_arm(tmp_path):
    from kinova_splat.cli import main

    out = tmp_path / "abl"
    assert main(["nav-ablation", "--quick", "--max-steps", "25", "--out", str(out)]) == 0
    rows = _rows(out)
    assert {r["arm"] for r in rows} == {
        "splat_cbf",
        "fixed_0.05",
        "fixed_0.25",
        "fixed_0.5",
        "fixed_2",
        "hard",
    }
    assert all(r["contacts"] == 0 for r in rows)
    fixed = [r for r in rows if r["arm"].startswith("fixed")]
    assert all(r["xi_min"] == r["xi_max"] for r in fixed)  # fixed weights stay fixed


@pytest.mark.slow
def test_bench_nav_perception_quick_times_every_method_at_the_same_states():
    from kinova_splat.bench import run_suite

    suite = run_suite("nav_perception", quick=True)
    names = {r.name for r in suite.results}
    assert names == {
        "nav_passive_step",
        "nav_splat_cbf_step",
        "nav_caap_step",
        "nav_ackermann_splat_cbf_step",
        "nav_frame",
    }
    assert all(r.median_ms > 0 for r in suite.results)
    states = {r.params["states"] for r in suite.results}
    assert states == {4}  # every method at the same four snapshots
    # the perception rows render an EIG per step: dearer than the safety row alone
    assert suite.ratios["splat_cbf_over_passive"] > 1.0
    assert suite.ratios["caap_over_passive"] > 1.0


def test_a_braking_hard_perception_row_ends_the_episode_as_stalled():
    """The hard perception row asks for more information than any input gives: every step
    falls back to the brake (logged), the robot stays put and the episode ends as stalled
    after ``stall_time`` instead of running out its budget."""
    from kinova_splat.nav.perception_nav import run_episode

    cfg = GroundNavConfig(
        slack="hard", perception={"info_ratio": 50.0}, stall_time=1.0, max_steps=60
    )
    row = run_episode(cfg).row
    assert row["stalled"] and not row["reached"]
    assert row["steps"] < 60 and row["fallbacks"] >= row["steps"] - 1
    assert row["path_length"] < 0.1 and row["contacts"] == 0


def test_next_state_check_steps_the_unicycle_along_its_exact_arc():
    """The next-state check (on by default) evaluates a unicycle's rows at the state
    ``robot.step(q, u, dt)`` reaches (the exact arc; ``q + u·dt`` has the wrong size for
    this robot): driven at full speed on a slow turn toward a wall of Gaussians, the
    filter steps the robot itself, and the discrete-time condition
    ``h(q⁺) ≥ h − dt·α(h)`` holds at every step, with ``h`` staying positive."""
    from kinova_splat.cbf.barrier import LinearClassK
    from kinova_splat.cbf.interface import StepContext

    gmap, _ = _wall_map(n=600, x=1.2)
    robot = Unicycle(radius=0.2, v_max=0.5, omega_max=1.5, height=0.3)
    calls = []
    step = robot.step

    def counted(q, u, dt):
        calls.append(1)
        return step(q, u, dt)

    robot.step = counted  # type: ignore[method-assign]
    world = MapView(gmap)
    env = EnvironmentBarrier(robot, cell=0.2, alpha=LinearClassK(5.0))
    dt = 0.1
    cfg = FilterConfig(weighting="identity", dt=dt, speed="fixed", velocity_scale=1.0)
    filt = SafetyFilter(robot, [env], config=cfg, world=world)
    q = np.array([0.0, -0.4, 0.3])
    hs = []
    for _ in range(60):
        res = filt.solve(q, np.array([0.5, 0.3]))
        assert not res.fallback
        h0 = float(res.values["environment"].h[0])
        q_next = step(q, res.u, dt)
        h1 = float(env.compute(StepContext.at(robot, q_next, world=world, dt=dt)).h[0])
        assert h1 >= h0 - dt * float(env.alpha(h0)) - 1e-6
        hs.append(h1)
        q = q_next
    assert len(calls) > 0  # the filter's check stepped the robot along its arc
    assert min(hs) > 0 and min(hs) < 0.05  # it came close to the wall and kept off it


def test_route_follower_escapes_a_deadlock_toward_the_allowed_side():
    robot = Unicycle(radius=0.2, v_max=0.3, omega_max=1.0)
    f = RouteFollower(robot, goal=[3.0, 0.0], lookahead=0.35, goal_tol=0.2)
    f.set_route(np.array([[0.0, 0.0], [3.0, 0.0]]), to_goal=True)
    x = np.array([0.0, 0.0, 0.0])
    u_ref = f(x)
    assert u_ref[0] > 0.2
    for _ in range(RouteFollower.stall_steps - 1):  # held still: not yet an escape
        f.observe(np.zeros(2), u_ref, np.array([-0.05, -0.02]), x)
    assert f.escapes == 0 and f(x)[0] > 0.2
    f.observe(np.zeros(2), u_ref, np.array([-0.05, -0.02]), x)
    assert f.escapes == 1
    v, w = f(x)  # the row allows turning right (∂h/∂ω < 0 forbids the left)
    assert v == 0.0 and w < 0
    for _ in range(RouteFollower.escape_steps):
        f.observe(np.array([0.0, w]), np.array([v, w]), None, x)
    assert f(x)[0] > 0.2  # back to the route
    # moving freely never counts as stalled
    f2 = RouteFollower(robot, goal=[3.0, 0.0], lookahead=0.35, goal_tol=0.2)
    for _ in range(50):
        f2.observe(np.array([0.3, 0.0]), np.array([0.3, 0.0]), None, x)
    assert f2.escapes == 0


def test_report_handles_missing_values_and_counts_reached_episodes(tmp_path):
    from kinova_splat.nav.perception_runs import summarize, write_steps

    rows = []
    for seed, reached in ((0, True), (1, False)):
        r = {k: 0.0 for k in ROW_FIELDS}
        r.update(
            scene="indoor",
            robot="unicycle",
            method="passive",
            arm="passive",
            seed=seed,
            reached=reached,
            time_to_goal=80.0 if reached else None,
            mean_h_p=None,
            compute_s=1.0,
            mapping_s=2.0,
            plan_s=0.5,
        )
        rows.append(r)
    s = summarize(rows)["passive"]
    half = 12.706204736174705 * np.std([1.0, 0.0], ddof=1) / np.sqrt(2)  # t(0.975, 1)
    assert s["reached"][:2] == (0.5, pytest.approx(half))
    assert s["time_to_goal"] == (80.0, pytest.approx(float("nan"), nan_ok=True), 1)
    assert np.isnan(s["mean_h_p"][0]) and s["online_s"][0] == pytest.approx(3.5)
    (tmp_path / "steps").mkdir()
    write_steps(tmp_path / "steps" / "x.csv", [{k: 0.0 for k in STEP_FIELDS}])


def test_command_units_apply_to_splat_cbfs_row_and_never_to_caaps():
    """``GroundNavConfig.soft_scale`` reaches Splat-CBF's filter; CAAP keeps its published
    slack costs whatever it says; an unknown unit is a typed error."""
    from dataclasses import replace

    from kinova_splat.nav.perception_nav import make_filter

    robot = Unicycle(radius=0.2, v_max=0.3, omega_max=1.0, height=0.3, camera_height=0.35)
    robot.update([0.0, 0.0, 0.0])
    base = GroundNavConfig(soft_scale="command")
    for method, want in (("splat_cbf", "command"), ("caap", "raw"), ("passive", "raw")):
        f = make_filter(replace(base, method=method), robot, MapView())
        assert f.config.soft_scale == want, method
    assert make_filter(GroundNavConfig(), robot, MapView()).config.soft_scale == "raw"
    with pytest.raises(UnknownNameError, match="soft_scale"):
        make_filter(replace(base, soft_scale="metres"), robot, MapView())
