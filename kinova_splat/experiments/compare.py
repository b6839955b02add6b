"""``kinova-splat compare``: every selector × controller × seed, written as it goes.

Layout of ``runs/NAME/`` (see :mod:`kinova_splat.experiments.report`):
``config.json`` (the :class:`CompareConfig` / :class:`AblationConfig` of the invocation,
exactly as :func:`kinova_splat.config.to_dict` writes it, so that ``kinova-splat compare
--config runs/NAME/config.json`` reruns the same runs), ``results.jsonl`` (one row per
finished run, appended and flushed at once, so an interrupted compare loses nothing),
``steps/<run_id>.csv``, ``evals/<run_id>.csv``, ``runlogs/<run_id>.npz`` (joint path,
views), ``maps/<run_id>.ply`` (the run's final Gaussian map, 3DGS PLY with degree-0
colours), then ``report.md`` and plots, and ``scene.html`` (a static meshcat page of the
last run's final state, linked from the report; ``scene_html=False`` skips it).  With
``resume=True`` runs whose ``run_id`` already has a row are skipped.  Runs that raised
are listed in ``failures.jsonl`` (with their tracebacks); the others are kept, and
:class:`~kinova_splat.experiments.parallel.RunsFailedError` is raised at the end.

``run_id = <selector>_<controller>_<seed>``.

Paired runs.  Before the runs, the goal plan of every (selector, seed) is computed once
(:func:`run_plans`, on the same workers) and written to ``plans/<selector>_<seed>.json``;
every controller of that (selector, seed) then follows it (same goals, same frame
budget; see :class:`~kinova_splat.experiments.shelf.GoalPlan`).  ``resume`` reuses the
plans written.

The runs of a grid go one after another in this process, to ``workers`` local processes,
or to a Dask cluster (:mod:`kinova_splat.experiments.parallel`); only this process writes
the files, each run's as soon as it finishes.

The ablation (:func:`run_ablation`) runs Splat-CBF with one selector over slack modes
(adaptive, fixed weights, hard) and reports the time to reach the task pose and the
cumulative information gained.
"""

from __future__ import annotations

import csv
import json
import logging
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from tqdm import tqdm

from kinova_splat.config import to_dict
from kinova_splat.errors import ConfigError, UnknownNameError
from kinova_splat.experiments.parallel import (
    Job,
    PlanOutput,
    RunFailure,
    RunOutput,
    RunsFailedError,
    connect,
    describe_target,
    run_jobs,
)
from kinova_splat.experiments.report import write_report
from kinova_splat.experiments.shelf import CONTROLLERS, ShelfConfig
from kinova_splat.nbv import available_selectors
from kinova_splat.results import append_result, load_results
from kinova_splat.splat.ply import write_ply

log = logging.getLogger(__name__)


@dataclass
class CompareConfig:
    """What one ``kinova-splat compare`` (or ``run``) runs: written as ``config.json``.

    ``selectors=None`` means every registered selector (``config.json`` lists them).
    """

    selectors: list[str] | None = None
    controllers: list[str] = field(default_factory=lambda: list(CONTROLLERS))
    # the default run (2 seeds, ≤ 15 min on 2 cores); --seeds 0-9 is the paper-grade run
    seeds: list[int] = field(default_factory=lambda: [0, 1])
    protocol: ShelfConfig = field(default_factory=ShelfConfig)


@dataclass
class SlackMode:
    """One arm of the ablation: ``slack_mode``, for ``fixed`` its weight ξ, and the QP's
    cost weighting (None: the protocol's, ``filter.weighting``)."""

    mode: str
    xi: float | None = None
    weighting: str | None = None

    @property
    def tag(self) -> str:
        base = self.mode if self.xi is None else f"{self.mode}{self.xi}"
        return base + (f"_{self.weighting}" if self.weighting else "")


# the paper's fixed weights (0.05–2.0) and the adaptive range's ends and middle (1, 10, 100)
ABLATION_MODES = (
    ("adaptive", None),
    ("fixed", 0.05),
    ("fixed", 0.25),
    ("fixed", 0.5),
    ("fixed", 1.0),
    ("fixed", 2.0),
    ("fixed", 10.0),
    ("fixed", 100.0),
    ("hard", None),
    ("adaptive", None, "identity"),  # OSCBF's operational weighting (default) vs ‖u − u_ref‖²
)


@dataclass
class AblationConfig:
    """What one ``kinova-splat ablation`` runs: written as ``config.json``."""

    selector: str = "fisherrf"
    seeds: list[int] = field(default_factory=lambda: [0])
    modes: list[SlackMode] = field(default_factory=lambda: [SlackMode(*m) for m in ABLATION_MODES])
    protocol: ShelfConfig = field(default_factory=ShelfConfig)


def run_id(selector: str, controller: str, seed: int, tag: str = "") -> str:
    return f"{selector}_{controller}_{seed}" + (f"_{tag}" if tag else "")


def _write_csv(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def _as_job(j) -> Job:
    return j if isinstance(j, Job) else Job(*j)


def _write_run(out: Path, res: RunOutput) -> None:
    rid = res.run_id
    _write_csv(out / "steps" / f"{rid}.csv", res.steps)
    _write_csv(out / "evals" / f"{rid}.csv", res.evals)
    (out / "runlogs").mkdir(exist_ok=True)
    res.runlog.save(out / "runlogs" / f"{rid}.npz")
    (out / "maps").mkdir(exist_ok=True)  # degree-0 colours only (no zero f_rest bands)
    write_ply(res.gmap, out / "maps" / f"{rid}.ply", sh_rest=False)


def absolute_scene(cfg):
    """``cfg`` with its scene path made absolute: for other processes, maybe in another
    working directory."""
    return replace(cfg, scene=str(Path(cfg.scene).resolve()))


def run_grid(
    out: Path,
    jobs: list,
    resume: bool = False,
    viz=None,
    workers: int = 1,
    cluster=None,
    start_method: str | None = None,
) -> list[dict]:
    """Run ``jobs`` (:class:`~kinova_splat.experiments.parallel.Job` s or tuples
    ``(selector, controller, seed, tag, config)``), appending each row as it finishes.

    ``workers``: local worker processes (1: this process); ``cluster``: a Dask scheduler
    address or ``distributed.Client`` (see :mod:`kinova_splat.experiments.parallel`).
    ``viz``: an observer of the runs (in-process only).  Returns the rows of the runs
    done now; raises :class:`RunsFailedError` after all runs if any failed (the failures
    are in ``failures.jsonl`` with their tracebacks, the other runs are written).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if viz is not None and (workers > 1 or cluster is not None):
        raise ConfigError("a live viewer (--viz) watches runs in this process: use --jobs 1")
    client, own_client = (None, False)
    if cluster is not None:  # before touching results.jsonl: an unreachable one changes nothing
        client, own_client = connect(cluster)
    try:
        return _run_grid(out, list(map(_as_job, jobs)), resume, viz, workers, client, start_method)
    finally:
        if own_client and client is not None:
            client.close()


def _run_grid(out, jobs, resume, viz, workers, cluster, start_method) -> list[dict]:
    results = out / "results.jsonl"
    failures_path = out / "failures.jsonl"
    done: set = set()
    if resume:
        kept = load_results(results)  # drops a line cut short by an interruption
        results.write_text("".join(json.dumps(r) + "\n" for r in kept))
        done = {r.get("run_id") for r in kept}
    elif results.exists():
        results.unlink()
    if failures_path.exists():  # failed runs are retried: the file lists this call's
        failures_path.unlink()
    todo = []
    for j in jobs:
        if j.run_id in done:
            continue
        if (workers > 1 or cluster is not None) and hasattr(j.config, "scene"):
            # other processes, maybe in another working directory: an absolute scene path
            j = replace(j, config=absolute_scene(j.config))
        todo.append(j)
    rows: list[dict] = []
    failed: list[RunFailure] = []

    def on_result(res: RunOutput) -> None:
        _write_run(out, res)
        append_result(results, res.row)
        rows.append(res.row)

    def on_failure(f: RunFailure) -> None:
        log.error("run %s failed on %s: %s\n%s", f.run_id, f.worker, f.error, f.traceback)
        append_result(failures_path, f.record())
        failed.append(f)

    if todo and (workers > 1 or cluster is not None):
        print(f"{len(todo)} runs on {describe_target(workers, cluster)}", flush=True)
    with tqdm(total=len(todo), desc="runs", unit="run") as bar:
        run_jobs(
            todo,
            on_result,
            on_failure,
            workers=workers,
            cluster=cluster,
            observers=[viz] if viz is not None else [],
            bar=bar,
            start_method=start_method,
        )
    if failed:
        ids = ", ".join(f.run_id for f in failed)
        raise RunsFailedError(
            f"{len(failed)} of {len(todo)} runs failed ({ids}); tracebacks in {failures_path}",
            failed,
        )
    return rows


def run_plans(
    out: Path,
    pairs: list[tuple[str, int, ShelfConfig]],
    resume: bool = False,
    workers: int = 1,
    cluster=None,
) -> dict[tuple[str, int], dict]:
    """The goal plan of every (selector, seed, protocol) in ``pairs``, computed on the
    workers, written to ``plans/<selector>_<seed>.json`` as each finishes (read back
    instead when ``resume`` and the file exists).  Returns ``{(selector, seed): plan}``
    without the plans that failed (logged)."""
    folder = Path(out) / "plans"
    folder.mkdir(parents=True, exist_ok=True)
    plans: dict[tuple[str, int], dict] = {}
    todo = []
    for sel, seed, cfg in pairs:
        path = folder / f"{sel}_{seed}.json"
        if resume and path.exists():
            plans[(sel, int(seed))] = json.loads(path.read_text())
            continue
        if workers > 1 or cluster is not None:
            cfg = absolute_scene(cfg)
        todo.append(Job(sel, cfg.planner, int(seed), "", cfg, kind="plan"))
    failed: list[RunFailure] = []

    def on_result(res: PlanOutput) -> None:
        (folder / f"{res.selector}_{res.seed}.json").write_text(json.dumps(res.plan) + "\n")
        plans[(res.selector, int(res.seed))] = res.plan

    def on_failure(f: RunFailure) -> None:
        log.error("plan %s failed on %s: %s\n%s", f.run_id, f.worker, f.error, f.traceback)
        failed.append(f)

    with tqdm(total=len(todo), desc="goal plans", unit="plan") as bar:
        run_jobs(todo, on_result, on_failure, workers=workers, cluster=cluster, bar=bar)
    # a failed plan is not fatal here: its runs plan for themselves and, if the cause
    # persists, fail as runs (failures.jsonl, RunsFailedError after the grid)
    return plans


def _check_scene(protocol: ShelfConfig) -> None:
    if not Path(protocol.scene).is_file():
        raise ConfigError(
            f"protocol.scene: no scene file {protocol.scene!r} (a relative path is read from "
            f"the working directory, {Path.cwd()})"
        )


def _check_names(selectors, controllers) -> None:
    known = available_selectors()
    for s in selectors:
        if s not in known:
            raise UnknownNameError(f"unknown selector {s!r}; available: {known}")
    for c in controllers:
        if c not in CONTROLLERS:
            raise UnknownNameError(f"unknown controller {c!r}; available: {list(CONTROLLERS)}")


def _write_config(out: Path, cfg) -> None:
    (out / "config.json").write_text(json.dumps(to_dict(cfg), indent=2, default=str) + "\n")


def run_compare(
    out: str | Path,
    config: ShelfConfig | CompareConfig,
    selectors=None,
    controllers=CONTROLLERS,
    seeds=(0,),
    resume: bool = False,
    viz=None,
    scene_html: bool = True,
    workers: int = 1,
    cluster=None,
) -> Path:
    """The main job: every selector × controller × seed, then ``report.md``.

    ``config``: a :class:`CompareConfig` (then ``selectors``, ``controllers`` and
    ``seeds`` are taken from it) or the protocol's :class:`ShelfConfig`.
    ``viz``: True to watch live (a :class:`~kinova_splat.viz.live.LiveRunViewer` on
    localhost, closed at the end), or any observer with ``notify(run, event, **data)``.
    ``scene_html``: write ``scene.html`` beside the report (needs meshcat; a failure
    there is reported and skipped, the results stay).  ``workers`` / ``cluster``: see
    :func:`run_grid`.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if isinstance(config, CompareConfig):
        cc = config
    else:
        cc = CompareConfig(
            None if selectors is None else list(selectors), list(controllers), list(seeds), config
        )
    cc = replace(cc, selectors=list(cc.selectors or available_selectors()))
    _check_names(cc.selectors, cc.controllers)
    _check_scene(cc.protocol)
    _write_config(out, cc)
    t0 = time.perf_counter()
    sel_names: list[str] = list(cc.selectors or [])
    client, own_client = connect(cluster) if cluster is not None else (None, False)
    try:
        plans = run_plans(
            out,
            [(s, seed, cc.protocol) for seed in cc.seeds for s in sel_names],
            resume=resume,
            workers=workers,
            cluster=client,
        )
    finally:
        if own_client and client is not None:
            client.close()
    jobs = [
        Job(s, c, seed, "", cc.protocol, plans.get((s, int(seed))))
        for seed in cc.seeds
        for s in sel_names
        for c in cc.controllers
    ]
    viewer, own = (viz, False) if hasattr(viz, "notify") else (None, False)
    if viz is True:
        if workers > 1 or cluster is not None:
            raise ConfigError("a live viewer (--viz) watches runs in this process: use --jobs 1")
        from kinova_splat.viz.live import LiveRunViewer

        viewer, own = LiveRunViewer(), True
        print(f"meshcat (live): {viewer.url}", flush=True)
    failure = None
    try:
        run_grid(out, jobs, resume=resume, viz=viewer, workers=workers, cluster=cluster)
    except RunsFailedError as exc:
        failure = exc
    finally:
        if own and viewer is not None:
            viewer.close()
    if failure is not None and not load_results(out / "results.jsonl"):
        raise failure
    scene = Path(cc.protocol.scene).stem
    report = write_report(out, title=f"kinova_splat: NBV selectors × controllers on {scene}")
    if scene_html:
        _scene_page(out, report)
    print(f"compare finished in {time.perf_counter() - t0:.1f} s -> {report}")
    if failure is not None:
        raise failure
    return report


def _scene_page(out: Path, report: Path) -> Path | None:
    """``scene.html`` of the last run, and a line linking it from the report."""
    try:
        from kinova_splat.viz.live import save_run_page

        page = save_run_page(out)
    except Exception as exc:  # noqa: BLE001 - the page is optional; the results are kept
        print(f"scene.html skipped: {type(exc).__name__}: {exc}")
        return None
    rid = load_results(out / "results.jsonl")[-1]["run_id"]
    with open(report, "a") as f:
        f.write(f"\n[3D scene of the last run ({rid}): final map, arm, path, views](scene.html)\n")
    return page


def ablation_jobs(ac: AblationConfig, plans: dict) -> list[Job]:
    """One Splat-CBF job per (arm, seed); every arm of a seed follows that seed's plan."""
    base, jobs = ac.protocol, []
    for m in ac.modes:
        cfg = replace(base, slack_mode=m.mode, xi_fixed=m.xi if m.xi is not None else base.xi_fixed)
        if m.weighting is not None:
            cfg = replace(cfg, filter=replace(cfg.filter, weighting=m.weighting))
        jobs += [
            Job(ac.selector, "splat_cbf", seed, m.tag, cfg, plans.get((ac.selector, int(seed))))
            for seed in ac.seeds
        ]
    return jobs


def run_ablation(
    out: str | Path,
    config: ShelfConfig | AblationConfig,
    selector: str = "fisherrf",
    seeds=(0,),
    resume: bool = False,
    workers: int = 1,
    cluster=None,
) -> Path:
    """Splat-CBF under each slack mode (paper's ablation); writes ``ablation.md``.

    ``config``: an :class:`AblationConfig` (then ``selector`` and ``seeds`` are taken
    from it) or the protocol's :class:`ShelfConfig` (with the default slack modes).
    """
    from kinova_splat.experiments.report import markdown_table

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if isinstance(config, AblationConfig):
        ac = config
    else:
        ac = AblationConfig(selector=selector, seeds=list(seeds), protocol=config)
    _check_names([ac.selector], ["splat_cbf"])
    _check_scene(ac.protocol)
    base = ac.protocol
    _write_config(out, ac)
    client, own_client = connect(cluster) if cluster is not None else (None, False)
    try:  # every slack mode of a seed follows the same goals
        plans = run_plans(out, [(ac.selector, s, base) for s in ac.seeds], resume, workers, client)
    finally:
        if own_client and client is not None:
            client.close()
    jobs = ablation_jobs(ac, plans)
    failure = None
    try:
        run_grid(out, jobs, resume=resume, workers=workers, cluster=cluster)
    except RunsFailedError as exc:
        failure = exc
    rows = load_results(out / "results.jsonl")
    if failure is not None and not rows:
        raise failure
    metrics = [
        ("task_reached", "task reached (share)", 2),
        ("time_to_task_s", "time to task [s] ↓ (runs that reached it)", 2),
        ("info_gain_total", "cumulative info gain ↑", 1),
        ("info_gain_per_frame", "EIG per motion frame ↑", 0),
        ("views_reached", "views reached", 1),
        ("delta_p_share", "share δ_p > 0", 2),
        ("psnr", "PSNR [dB] ↑", 2),
        ("min_h_env_map", "min h_env [m]", 3),
        ("fallback_steps", "fallback steps", 0),
        ("contacts", "contacts", 0),
    ]
    text = "# Perception-slack ablation\n\n" + markdown_table(rows, metrics, keys=("tag",)) + "\n"
    path = out / "ablation.md"
    path.write_text(text)
    print(text)
    if failure is not None:
        raise failure
    return path


def run_per_motion(
    out: str | Path, cc, resume: bool = False, workers: int = 1, cluster=None
) -> Path:
    """Every (selector, seed) of the :class:`CompareConfig` ``cc`` under the per-motion
    protocol (:mod:`kinova_splat.experiments.per_motion`): the goal plans (``plans/``, as
    ``compare``), then one job per (selector, seed) on the shared runner (local pool, Dask
    or this process), its rows appended to ``pairs.jsonl`` as it ends (``resume``: the
    seeds there are skipped; a failed job goes to ``failures.jsonl`` and the others go
    on), then ``per_motion.md``.  Returns that file."""
    from kinova_splat.experiments.per_motion import write_summary

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cc = replace(cc, selectors=list(cc.selectors or available_selectors()))
    _check_scene(cc.protocol)
    _write_config(out, cc)
    protocol = cc.protocol if workers <= 1 and cluster is None else absolute_scene(cc.protocol)
    pairs_path, failures_path = out / "pairs.jsonl", out / "failures.jsonl"
    done = set()
    if resume:
        kept = load_results(pairs_path)
        pairs_path.write_text("".join(json.dumps(r) + "\n" for r in kept))
        done = {(r["selector"], int(r["seed"])) for r in kept}
    elif pairs_path.exists():
        pairs_path.unlink()
    if failures_path.exists():
        failures_path.unlink()
    todo = [(s, int(seed)) for seed in cc.seeds for s in cc.selectors if (s, int(seed)) not in done]
    plans = run_plans(
        out,
        [(s, seed, protocol) for s, seed in todo],
        resume=resume,
        workers=workers,
        cluster=cluster,
    )
    jobs = [
        Job(s, "", seed, "", protocol, plans.get((s, seed)), kind="per_motion") for s, seed in todo
    ]
    failed = []

    def on_result(res) -> None:
        for r in res.rows:
            append_result(pairs_path, r)

    def on_failure(f) -> None:
        log.error("per-motion %s failed on %s: %s\n%s", f.run_id, f.worker, f.error, f.traceback)
        append_result(failures_path, f.record())
        failed.append(f)

    with tqdm(total=len(jobs), desc="per-motion seeds", unit="seed") as bar:
        run_jobs(jobs, on_result, on_failure, workers=workers, cluster=cluster, bar=bar)
    rows = load_results(pairs_path)
    report = write_summary(out, rows) if rows else None
    if failed:
        raise RunsFailedError(f"{len(failed)} per-motion jobs failed; see {failures_path}", failed)
    assert report is not None
    print(f"per-motion protocol -> {report}")
    return report
