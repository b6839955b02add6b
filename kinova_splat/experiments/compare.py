"""``kinova-splat compare``: every selector × controller × seed, written as it goes.

Layout of ``runs/NAME/`` (see :mod:`kinova_splat.experiments.report`):
``config.json``, ``results.jsonl`` (one row per finished run, appended and flushed at
once, so an interrupted compare loses nothing), ``steps/<run_id>.csv``,
``evals/<run_id>.csv``, ``runlogs/<run_id>.npz`` (joint path, views), ``maps/<run_id>.ply``
(the run's final Gaussian map, 3DGS PLY with degree-0 colours), then ``report.md`` and plots, and
``scene.html`` (a static meshcat page of the last run's final state, linked from the
report; ``scene_html=False`` skips it).  With ``resume=True`` runs whose ``run_id``
already has a row are skipped.

``run_id = <selector>_<controller>_<seed>``.

The ablation (:func:`run_ablation`) runs Splat-CBF with one selector over slack modes
(adaptive, fixed weights, hard) and reports the time to reach the task pose and the
cumulative information gained.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import replace
from pathlib import Path

from tqdm import tqdm

from kinova_splat.experiments.report import write_report
from kinova_splat.experiments.shelf import CONTROLLERS, ShelfConfig, ShelfRun
from kinova_splat.nbv import available_selectors
from kinova_splat.results import append_result, load_results
from kinova_splat.splat.ply import write_ply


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


def run_grid(
    out: Path,
    jobs: list[tuple[str, str, int, str, ShelfConfig]],
    resume: bool = False,
    viz=None,
) -> list[dict]:
    """Run ``jobs`` = [(selector, controller, seed, tag, config)], appending results."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = out / "results.jsonl"
    done: set = set()
    if resume:
        kept = load_results(results)  # drops a line cut short by an interruption
        results.write_text("".join(json.dumps(r) + "\n" for r in kept))
        done = {r.get("run_id") for r in kept}
    elif results.exists():
        results.unlink()
    rows = []
    todo = [j for j in jobs if run_id(j[0], j[1], j[2], j[3]) not in done]
    bar = tqdm(todo, desc="runs", unit="run")
    for selector, controller, seed, tag, cfg in bar:
        rid = run_id(selector, controller, seed, tag)
        bar.set_postfix_str(rid)
        run = ShelfRun(selector, controller, seed, cfg)
        if viz is not None:
            run.observers.append(viz)
        row = run.run(progress=lambda msg, rid=rid: bar.set_postfix_str(f"{rid}: {msg}"))
        row["run_id"] = rid
        row["tag"] = tag
        _write_csv(out / "steps" / f"{rid}.csv", run.steps)
        _write_csv(out / "evals" / f"{rid}.csv", run.evals)
        (out / "runlogs").mkdir(exist_ok=True)
        run.runlog().save(out / "runlogs" / f"{rid}.npz")
        (out / "maps").mkdir(exist_ok=True)  # degree-0 colours only (no zero f_rest bands)
        write_ply(run.mapper.gmap, out / "maps" / f"{rid}.ply", sh_rest=False)
        append_result(results, row)
        rows.append(row)
    return rows


def run_compare(
    out: str | Path,
    config: ShelfConfig,
    selectors=None,
    controllers=CONTROLLERS,
    seeds=(0,),
    resume: bool = False,
    viz=None,
    scene_html: bool = True,
) -> Path:
    """The main job: every selector × controller × seed, then ``report.md``.

    ``viz``: True to watch live (a :class:`~kinova_splat.viz.live.LiveRunViewer` on
    localhost, closed at the end), or any observer with ``notify(run, event, **data)``.
    ``scene_html``: write ``scene.html`` beside the report (needs meshcat; a failure
    there is reported and skipped, the results stay).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    selectors = list(selectors or available_selectors())
    (out / "config.json").write_text(
        json.dumps(
            {
                "selectors": selectors,
                "controllers": list(controllers),
                "seeds": list(seeds),
                "protocol": config.to_dict(),
            },
            indent=2,
            default=str,
        )
    )
    t0 = time.perf_counter()
    jobs = [(s, c, seed, "", config) for seed in seeds for s in selectors for c in controllers]
    viewer, own = (viz, False) if hasattr(viz, "notify") else (None, False)
    if viz is True:
        from kinova_splat.viz.live import LiveRunViewer

        viewer, own = LiveRunViewer(), True
        print(f"meshcat (live): {viewer.url}", flush=True)
    try:
        run_grid(out, jobs, resume=resume, viz=viewer)
    finally:
        if own:
            viewer.close()
    report = write_report(out, title="kinova_splat: NBV selectors × controllers on the shelf")
    if scene_html:
        _scene_page(out, report)
    print(f"compare finished in {time.perf_counter() - t0:.1f} s -> {report}")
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


ABLATION_MODES = (
    ("adaptive", None),
    ("fixed", 0.05),
    ("fixed", 0.25),
    ("fixed", 0.5),
    ("fixed", 2.0),
    ("hard", None),
)


def run_ablation(
    out: str | Path,
    config: ShelfConfig,
    selector: str = "fisherrf",
    seeds=(0,),
    resume: bool = False,
) -> Path:
    """Splat-CBF under each slack mode (paper's ablation); writes ``ablation.md``."""
    from kinova_splat.experiments.report import markdown_table

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = []
    for mode, xi in ABLATION_MODES:
        tag = mode if xi is None else f"fixed{xi}"
        cfg = replace(config, slack_mode=mode, xi_fixed=xi if xi is not None else config.xi_fixed)
        jobs += [(selector, "splat_cbf", seed, tag, cfg) for seed in seeds]
    (out / "config.json").write_text(
        json.dumps(
            {
                "ablation": [list(m) for m in ABLATION_MODES],
                "selector": selector,
                "seeds": list(seeds),
                "protocol": config.to_dict(),
            },
            indent=2,
            default=str,
        )
    )
    run_grid(out, jobs, resume=resume)
    rows = load_results(out / "results.jsonl")
    metrics = [
        ("task_reached", "task reached (share)", 2),
        ("time_to_task_s", "time to task [s] ↓ (runs that reached it)", 2),
        ("info_gain_total", "cumulative info gain ↑", 1),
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
    return path
