"""Running a grid of shelf runs: in this process, on a local process pool, or on Dask.

:func:`run_jobs` executes :class:`Job` s and hands each finished one to a callback
*in the submitting process*, as soon as it finishes (in completion order), so that the
caller (:func:`kinova_splat.experiments.compare.run_grid`) appends its row to
``results.jsonl`` and writes its files at once; workers never touch the output folder.
A worker runs :func:`execute` and sends back a :class:`RunOutput` (the row, the per-step
and per-evaluation logs, the run log and the final map) or, when the run raised, a
:class:`RunFailure` carrying the worker-side traceback.

Three ways to run (the rows and files are the same, apart from the timing fields
``wall_s``, ``qp_solve_ms_median``, ``plan_s``, ``fisher_prior_s`` and the ``solve_ms`` /
``step_ms`` columns of the step logs; only the order in which runs finish, and so the order
of ``results.jsonl``, differs):

* ``workers=1`` (default): one after another in this process (a live viewer may watch).
* ``workers=N``: a :class:`concurrent.futures.ProcessPoolExecutor` of N processes started
  by ``forkserver`` (a clean server process that has only imported the toolkit forks
  them; ``spawn`` where the platform lacks it, or on request).  ``fork`` is not used: a
  parent that has already rendered holds an EGL context and numba's worker threads, and
  a pool forked from it deadlocks (tried: the forked workers of a process that had run
  one shelf run hung; ``forkserver`` and ``spawn`` workers gave the parent's rows).
  Each worker gets ``cpu_count // N`` numba threads so that N workers do not
  oversubscribe the machine.  A worker process that dies (e.g. killed for memory, or a
  crash in native code) breaks the pool and every run in flight with it: the pool is
  rebuilt and those runs are retried one at a time, so only the run that kills its
  worker alone is recorded as failed.
* ``cluster=ADDRESS`` (or a ``distributed.Client``): every run is submitted to an existing
  Dask distributed scheduler.

Why Dask distributed rather than Ray: it is pure Python and a light install (``pip
install "dask[distributed]"``, no compiled object store or separate runtime); it has a
``LocalCluster`` that tests can start in-process; the same ``Client(address)`` API
reaches a scheduler started by hand over SSH (``dask scheduler`` / ``dask worker``),
on HPC batch systems (dask-jobqueue: SLURM, PBS, ...) and on Kubernetes (dask-kubernetes)
without changing this code; and a run here is a coarse task (seconds to minutes, a few
MB of results), exactly what its futures interface handles well.  Ray's strengths
(actors, a shared-memory object store, autoscaling) are not needed for that.

Every Dask worker must be able to import ``kinova_splat`` (install the same version of
the package on every worker machine, ``pip install kinova-splat``) and must see the
scene file at the same absolute path (a shared file system, or the same checkout
location).  Jobs travel as plain dicts (:func:`kinova_splat.config.fields_dict`), and the
worker sets ``MUJOCO_GL=egl`` (unless set) before importing MuJoCo.

A run that raises is a failure, not an abort: it is handed to ``on_failure`` with its
traceback and the grid goes on.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports MuJoCo (workers too)

import importlib  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from collections.abc import Callable, Iterable  # noqa: E402
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait  # noqa: E402
from concurrent.futures.process import BrokenProcessPool  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from typing import Any  # noqa: E402

from kinova_splat.errors import KinovaSplatError  # noqa: E402

START_METHODS = ("forkserver", "spawn")
# Preloaded by the fork server, so that its workers start with the heavy imports done (an
# import creates no GL context and no numba thread: forking from it is safe).
PRELOAD = ["kinova_splat.experiments.shelf"]


def default_start_method() -> str:
    """``forkserver`` where the platform has it (Linux, macOS), else ``spawn``."""
    import multiprocessing as mp

    return "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


class RunsFailedError(KinovaSplatError, RuntimeError):
    """Some runs of a grid raised; the others finished and were written.

    ``failures`` holds the :class:`RunFailure` of each failed run.
    """

    def __init__(self, message: str, failures: list | None = None):
        super().__init__(message)
        self.failures = list(failures or [])


@dataclass
class Job:
    """One run of a grid: ``ShelfRun(selector, controller, seed, config)`` tagged ``tag``.

    ``plan``: the goal plan the run follows (``GoalPlan.to_dict()``; None: the run plans
    its own, :func:`~kinova_splat.experiments.shelf.plan_goals`).  ``kind="plan"``: the job
    only computes the goal plan of (selector, seed) and returns it (:class:`PlanOutput`);
    ``kind="per_motion"``: the per-motion paired protocol of (selector, seed) under that
    plan (:func:`~kinova_splat.experiments.per_motion.per_motion_pairs`,
    :class:`PairsOutput`; ``controller`` is not used).
    """

    selector: str
    controller: str
    seed: int
    tag: str
    config: Any  # a ShelfConfig (or any dataclass ShelfRun accepts)
    plan: dict | None = None
    kind: str = "run"

    @property
    def run_id(self) -> str:
        if self.kind == "plan":
            return f"plan_{self.selector}_{self.seed}"
        if self.kind == "per_motion":
            return f"per_motion_{self.selector}_{self.seed}"
        return f"{self.selector}_{self.controller}_{self.seed}" + (
            f"_{self.tag}" if self.tag else ""
        )


@dataclass
class PlanOutput:
    """What a finished plan job sends back: the goal plan as plain data."""

    run_id: str
    selector: str
    seed: int
    plan: dict
    worker: str = ""


@dataclass
class PairsOutput:
    """What a finished per-motion job sends back: its rows (one per motion and branch)."""

    run_id: str
    selector: str
    seed: int
    rows: list[dict]
    worker: str = ""


@dataclass
class RunOutput:
    """What a finished run sends back: the results row and the data of its files."""

    run_id: str
    row: dict
    steps: list[dict]
    evals: list[dict]
    runlog: Any  # kinova_splat.runlog.RunLog
    gmap: Any  # kinova_splat.splat.gaussian_map.GaussianMap (the final map)
    worker: str = ""


@dataclass
class RunFailure:
    """A run that raised (or whose worker died), with the traceback text."""

    run_id: str
    job: Job | None
    error: str
    traceback: str
    worker: str = ""
    extra: dict = field(default_factory=dict)

    def record(self) -> dict:
        j = self.job
        return {
            "run_id": self.run_id,
            "selector": j.selector if j else None,
            "controller": j.controller if j else None,
            "seed": j.seed if j else None,
            "tag": j.tag if j else None,
            "error": self.error,
            "worker": self.worker,
            "traceback": self.traceback,
        }


def _worker_name() -> str:
    import socket

    return f"{socket.gethostname()}:{os.getpid()}"


def execute(
    job: Job, observers: Iterable = (), progress: Callable | None = None
) -> RunOutput | PlanOutput | PairsOutput:
    """Run ``job`` here and return its :class:`RunOutput` (a plan job: its
    :class:`PlanOutput`; a per-motion job: its :class:`PairsOutput`); exceptions
    propagate."""
    from kinova_splat.experiments.shelf import GoalPlan, ShelfRun, plan_goals

    if job.kind == "plan":
        plan = plan_goals(job.selector, job.seed, job.config)
        return PlanOutput(job.run_id, job.selector, job.seed, plan.to_dict(), _worker_name())
    if job.kind == "per_motion":
        from kinova_splat.experiments.per_motion import per_motion_pairs

        rows = per_motion_pairs(
            job.selector,
            job.seed,
            job.config,
            plan=None if job.plan is None else GoalPlan.from_dict(job.plan),
            progress=progress,
        )
        return PairsOutput(job.run_id, job.selector, job.seed, rows, _worker_name())
    run = ShelfRun(job.selector, job.controller, job.seed, job.config)
    run.observers.extend(observers)
    row = run.run(
        progress=progress, plan=None if job.plan is None else GoalPlan.from_dict(job.plan)
    )
    row["run_id"] = job.run_id
    row["tag"] = job.tag
    return RunOutput(
        run_id=job.run_id,
        row=row,
        steps=run.steps,
        evals=run.evals,
        runlog=run.runlog(),
        gmap=run.mapper.gmap,
        worker=_worker_name(),
    )


# ---------------------------------------------------------------------------- payloads
def to_payload(job: Job) -> dict:
    """``job`` as plain data for another process (the config as a dict of its fields)."""
    from kinova_splat.config import fields_dict

    cfg = job.config
    cls = type(cfg)
    return {
        "selector": job.selector,
        "controller": job.controller,
        "seed": int(job.seed),
        "tag": job.tag,
        "config_type": f"{cls.__module__}:{cls.__qualname__}",
        "config": fields_dict(cfg),
        "plan": job.plan,
        "kind": job.kind,
    }


def from_payload(payload: dict) -> Job:
    from kinova_splat.config import from_dict

    module, _, qualname = payload["config_type"].partition(":")
    cls: Any = importlib.import_module(module)
    for part in qualname.split("."):
        cls = getattr(cls, part)
    return Job(
        payload["selector"],
        payload["controller"],
        payload["seed"],
        payload["tag"],
        from_dict(cls, payload["config"]),
        payload.get("plan"),
        payload.get("kind", "run"),
    )


def run_payload(payload: dict) -> RunOutput | PlanOutput | PairsOutput | RunFailure:
    """The worker's entry point: rebuild the job, run it, never raise."""
    job = None
    try:
        job = from_payload(payload)
        return execute(job)
    except Exception as exc:  # noqa: BLE001 - reported to the submitter with its traceback
        rid = job.run_id if job is not None else str(payload.get("selector"))
        return RunFailure(
            rid, job, f"{type(exc).__name__}: {exc}", traceback.format_exc(), _worker_name()
        )


def _init_worker(numba_threads: int | None) -> None:
    if numba_threads:
        try:
            import numba

            numba.set_num_threads(max(1, min(numba_threads, numba.config.NUMBA_NUM_THREADS)))
        except Exception:  # noqa: BLE001 - numba's default then
            pass


# ---------------------------------------------------------------------------- runner
def run_jobs(
    jobs: list[Job],
    on_result: Callable[[Any], None],
    on_failure: Callable[[RunFailure], None],
    workers: int = 1,
    cluster=None,
    observers: Iterable = (),
    bar=None,
    start_method: str | None = None,
) -> None:
    """Run ``jobs``; call ``on_result`` / ``on_failure`` here as each one ends.

    ``bar``: a tqdm bar (total = len(jobs)) advanced per finished run.  ``observers``
    only apply in-process (``workers=1`` without ``cluster``).  ``start_method`` of the
    local pool: ``"forkserver"`` or ``"spawn"`` (default: :func:`default_start_method`).
    """
    if not jobs:
        return
    if cluster is not None:
        _run_dask(jobs, on_result, on_failure, cluster, bar)
    elif workers <= 1:
        _run_serial(jobs, on_result, on_failure, list(observers), bar)
    else:
        _run_pool(jobs, on_result, on_failure, workers, bar, start_method or default_start_method())


def _tick(bar, text: str) -> None:
    if bar is not None:
        bar.update(1)
        bar.set_postfix_str(text)


def _run_serial(jobs, on_result, on_failure, observers, bar) -> None:
    for job in jobs:
        rid = job.run_id
        if bar is not None:
            bar.set_postfix_str(rid)

        def progress(msg, rid=rid):
            if bar is not None:
                bar.set_postfix_str(f"{rid}: {msg}")

        try:
            out = execute(job, observers, progress)
        except Exception as exc:  # noqa: BLE001 - recorded; the grid goes on
            on_failure(
                RunFailure(
                    rid, job, f"{type(exc).__name__}: {exc}", traceback.format_exc(), "local"
                )
            )
        else:
            on_result(out)
        _tick(bar, rid)


def _handle(value, job: Job, on_result, on_failure) -> None:
    if isinstance(value, RunFailure):
        if value.job is None:
            value.job = job
        value.run_id = job.run_id
        on_failure(value)
    else:
        on_result(value)


def _run_pool(jobs, on_result, on_failure, workers, bar, start_method) -> None:
    import multiprocessing as mp

    if start_method not in START_METHODS:
        raise KinovaSplatError(
            f"start_method {start_method!r}: use one of {list(START_METHODS)} (fork is unsafe "
            "with EGL contexts and numba threads)"
        )
    n = max(1, min(int(workers), len(jobs)))
    threads = max(1, (os.cpu_count() or 1) // n)
    ctx = mp.get_context(start_method)
    if start_method == "forkserver":
        ctx.set_forkserver_preload(PRELOAD)

    def new_pool():
        return ProcessPoolExecutor(
            max_workers=n, mp_context=ctx, initializer=_init_worker, initargs=(threads,)
        )

    # ``pending`` is a stack of (job, alone).  When a worker process dies, the pool breaks
    # and every run in flight fails with it; those runs are put back to run *alone*, so
    # that the one that kills its worker is identified (it fails) and the others finish.
    pending: list[tuple[Job, bool]] = [(j, False) for j in reversed(jobs)]
    running: dict = {}  # future -> (job, pool, alone)
    pool = new_pool()
    try:
        while pending or running:
            while pending and len(running) < n:
                job, alone = pending[-1]
                if running and (alone or any(a for _, _, a in running.values())):
                    break
                pending.pop()
                try:
                    fut = pool.submit(run_payload, to_payload(job))
                except BrokenProcessPool:  # a worker died since the last wait: its run
                    pool.shutdown(wait=False, cancel_futures=True)  # comes back broken (and
                    pool = new_pool()  # is retried alone); this one goes to a new pool
                    fut = pool.submit(run_payload, to_payload(job))
                running[fut] = (job, pool, alone)
                if alone:
                    break
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in done:
                job, owner, alone = running.pop(fut)
                try:
                    value = fut.result()
                except BrokenProcessPool as exc:
                    if owner is pool:  # rebuild once per broken pool
                        pool.shutdown(wait=False, cancel_futures=True)
                        pool = new_pool()
                    if not alone:  # maybe a victim of another run's crash: again, alone
                        pending.append((job, True))
                        continue
                    value = RunFailure(
                        job.run_id,
                        job,
                        f"the worker process died running this run ({exc})",
                        "".join(traceback.format_exception(exc)),
                        "pool",
                    )
                except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable result
                    value = RunFailure(
                        job.run_id,
                        job,
                        f"{type(exc).__name__}: {exc}",
                        "".join(traceback.format_exception(exc)),
                        "pool",
                    )
                _handle(value, job, on_result, on_failure)
                _tick(bar, f"{job.run_id} ({len(running)} running)")
    except BaseException:  # e.g. Ctrl-C: do not wait for the runs in flight
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def connect(cluster):
    """``(client, own)``: a ``distributed.Client`` for ``cluster`` (an address, or a Client
    returned as is with ``own=False``)."""
    try:
        from distributed import Client
    except ImportError as exc:
        raise KinovaSplatError(
            'cluster runs need Dask distributed: pip install "kinova-splat[cluster]"'
        ) from exc
    if isinstance(cluster, Client):
        return cluster, False
    try:
        return Client(cluster, timeout="30s"), True
    except (OSError, ValueError) as exc:
        raise KinovaSplatError(f"cannot reach the Dask scheduler at {cluster!r}: {exc}") from exc


def _run_dask(jobs, on_result, on_failure, cluster, bar) -> None:
    from distributed import as_completed

    client, own = connect(cluster)
    try:
        stamp = f"{os.getpid()}-{time.time_ns()}"
        futures = {}
        for job in jobs:
            fut = client.submit(
                run_payload, to_payload(job), key=f"kinova-splat-{job.run_id}-{stamp}", pure=False
            )
            futures[fut.key] = (fut, job)
        for fut in as_completed([f for f, _ in futures.values()]):
            _, job = futures.pop(fut.key)
            try:
                value = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker, a missing package
                value = RunFailure(
                    job.run_id,
                    job,
                    f"{type(exc).__name__}: {exc}",
                    "".join(traceback.format_exception(exc)),
                    "dask",
                )
            fut.release()
            _handle(value, job, on_result, on_failure)
            _tick(bar, f"{job.run_id} ({len(futures)} left)")
    finally:
        if own:
            client.close()


def describe_target(workers: int = 1, cluster=None) -> str:
    """A short text for logs: where the runs go."""
    if cluster is not None:
        address = getattr(getattr(cluster, "scheduler", None), "address", None)
        return f"the Dask cluster at {address or cluster}"
    return "this process" if workers <= 1 else f"{workers} local worker processes"


__all__ = [
    "Job",
    "PlanOutput",
    "RunFailure",
    "RunOutput",
    "RunsFailedError",
    "execute",
    "run_jobs",
    "run_payload",
]
