"""Mutation testing of the safety rows: run mutmut, then report the score and the survivors.

    python tools/mutation.py            # mutmut run (resumes an interrupted run), then report
    python tools/mutation.py report     # the report of the last run only

The scope and the fast test subset are ``[tool.mutmut]`` in ``pyproject.toml``.  The report
(``runs/mutation/report.md`` and ``survivors.json``) gives, per file, the mutants mutmut
made and how many the tests detected, and lists every surviving mutant with its diff and
the reason it is left (``tools/mutation_equivalents/*.toml``, one file per area: a mutant
that changes nothing a caller can observe, or only a diagnostic).  A survivor without a
listed reason is "unexplained": the script exits with 1 when any is left, so a run shows
at a glance whether the tests still catch what they must.

A listed reason matches a survivor by file, function and a fragment of the mutated
line (``+`` side of the diff), so the list survives renumbering of the mutants.  mutmut
does not mutate decorated functions (the numba kernels): their mutants are the
hand-written ones of ``tests/cbf/test_mutation_smoke.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENTS = ROOT / "tools" / "mutation_equivalents"
DETECTED = {"killed", "timeout", "segfault", "caught by type check"}
# mutmut's "suspicious": the worker was stopped (SIGTERM, exit -15: an interrupted run, or
# numba's OpenMP layer terminating a forked child, see main) or failed outside the tests:
# no verdict, so it is neither detected nor judged, and counted apart ("stopped")
NO_VERDICT = {"suspicious"}


def _mutmut_api():
    """mutmut's own readers (pinned in the dev extra): results per file and diffs."""
    from mutmut.mutation.data import SourceFileMutationData
    from mutmut.mutation.diff_apply import get_diff_for_mutant
    from mutmut.stats import status_by_exit_code
    from mutmut.utils.file_utils import walk_mutatable_files

    return SourceFileMutationData, get_diff_for_mutant, status_by_exit_code, walk_mutatable_files


def function_of(key: str) -> str:
    """``Class.method`` or ``function`` of a mutant key
    (``pkg.mod.xǁClassǁmethod__mutmut_3`` / ``pkg.mod.x_function__mutmut_3``)."""
    name = key.rpartition(".")[2].rpartition("__mutmut_")[0]
    if name.startswith("xǁ"):
        _, cls, meth = name.split("ǁ", 2)
        return f"{cls}.{meth}"
    return name[2:]


def changed_lines(diff: str) -> tuple[list[str], list[str]]:
    """The removed and added lines of a unified diff (stripped)."""
    minus, plus = [], []
    for line in diff.splitlines():
        if line.startswith(("---", "+++")):
            continue
        if line.startswith("-"):
            minus.append(line[1:].strip())
        elif line.startswith("+"):
            plus.append(line[1:].strip())
    return minus, plus


def load_equivalents(path: Path = EQUIVALENTS) -> list[dict]:
    """Entries ``{file, function, match, reason}`` of every ``*.toml`` under ``path`` (a
    directory, one file per area, or one file) in name order (``match``: a fragment of the
    mutated lines, or with ``exact = true`` all of them, stripped; ``function``: ``*`` for
    any)."""
    if not path.exists():
        return []
    files = sorted(path.glob("*.toml")) if path.is_dir() else [path]
    out: list[dict] = []
    for f in files:
        entries = tomllib.loads(f.read_text("utf-8")).get("survivor", [])
        for k, e in enumerate(entries):
            for field in ("file", "function", "match", "reason"):
                if not isinstance(e.get(field), str) or not e[field]:
                    raise SystemExit(f"{f}: survivor[{k}] needs a non-empty {field!r}")
        out += entries
    return out


_STRING = re.compile(r"""[rbfu]*("[^"\\]*(?:\\.[^"\\]*)*"|'[^'\\]*(?:\\.[^'\\]*)*')""")
# calls whose string arguments are message text: raise sites, exception constructors, log
# and warning calls, and the validators' parameter names (``as_array("x", ...)``,
# ``check_scalar("radius", ...)``: the name only labels the error they raise)
_MESSAGE = re.compile(
    r"\braise\b|Error\(|\blog\.(debug|info|warning|error)\(|warnings\.warn\("
    r"|\bas_array\(|\bcheck_scalar\("
)


def _without_strings(line: str) -> str:
    out = _STRING.sub("", line)
    out = re.sub(r"\bNone\b", "", out)
    return re.sub(r",\s*\)", ")", re.sub(r"\(\s*,", "(", out)).replace(" ", "")


def opening_call(diff: str) -> str:
    """The last unchanged line before the first change that opens a call left open (a
    message's ``log.info(`` when the changed line is one of its string arguments), or ""."""
    last = ""
    for line in diff.splitlines():
        if line.startswith(("---", "+++", "@@")):
            continue
        if line.startswith(("-", "+")):
            return last
        text = line[1:].strip()
        if text.count("(") > text.count(")"):
            last = text
    return ""


def message_only(minus: list[str], plus: list[str], opener: str = "") -> bool:
    """The mutant changes only the text of an error or log message (a string literal in
    a ``raise``, an exception's constructor or a ``log``/``warnings`` call, or that
    argument replaced by None; ``opener``: the call a changed line of string literals
    alone continues): what is raised or logged, and when, is unchanged."""
    if not minus or len(minus) != len(plus):
        return False
    if not any(_MESSAGE.search(m) for m in minus):
        strings_only = all(_without_strings(x) in ("", ",") for x in minus + plus)
        if not (strings_only and _MESSAGE.search(opener)):
            return False
    return all(_without_strings(a) == _without_strings(b) for a, b in zip(minus, plus))


AUTO_REASON = (
    "message text only: an error or log message's words changed; the error's type and the "
    "condition that raises or logs it are unchanged (and tested)"
)


def explain(
    file: str,
    function: str,
    minus: list[str],
    plus: list[str],
    entries: list[dict],
    opener: str = "",
) -> str | None:
    """The listed reason of a survivor, or None."""
    text = "\n".join(plus)
    for e in entries:
        if e["file"] not in ("*", file) or e["function"] not in ("*", function):
            continue
        if (text == e["match"]) if e.get("exact") else (e["match"] in text):
            return e["reason"]
    if message_only(minus, plus, opener):
        return AUTO_REASON
    return None


def collect() -> tuple[dict[str, Counter], list[dict]]:
    """Status counts per file and the survivors (key, file, function, diff)."""
    SourceFileMutationData, get_diff, status_by_exit_code, walk = _mutmut_api()
    counts: dict[str, Counter] = {}
    survivors = []
    for path in walk():
        m = SourceFileMutationData(path=path)
        m.load()
        if not m.exit_code_by_key:
            continue
        c = counts.setdefault(str(path), Counter())
        for key, code in sorted(m.exit_code_by_key.items()):
            status = status_by_exit_code[code]
            c[status] += 1
            if status in ("survived", "no tests"):
                diff = get_diff(key, path=m.path)
                survivors.append(
                    {
                        "key": key,
                        "file": str(path),
                        "function": function_of(key),
                        "status": status,
                        "diff": diff,
                    }
                )
    return counts, survivors


def score(c: Counter) -> tuple[int, int, float]:
    """(detected, judged, share): ``judged`` leaves out mutants not run (skipped,
    interrupted, not checked)."""
    detected = sum(c[s] for s in DETECTED)
    judged = detected + c["survived"] + c["no tests"]
    return detected, judged, (detected / judged if judged else float("nan"))


def group_score(
    counts: dict[str, Counter], prefix: str, exclude: tuple[str, ...] = ()
) -> tuple[int, int, float]:
    total: Counter = Counter()
    for f, c in counts.items():
        if f.startswith(prefix) and f not in exclude:
            total.update(c)
    return score(total)


PERCEPTION = "kinova_splat/cbf/barriers/perception.py"
GROUPS = (
    (
        "safety rows (kinova_splat/cbf/barriers/ less perception.py)",
        "kinova_splat/cbf/barriers/",
        (PERCEPTION,),
    ),
    ("soft perception row (perception.py)", PERCEPTION, ()),
    ("filter (kinova_splat/cbf/filter.py)", "kinova_splat/cbf/filter.py", ()),
    ("all of kinova_splat/cbf/", "kinova_splat/cbf/", ()),
    ("navigation (kinova_splat/nav/)", "kinova_splat/nav/", ()),
)


def report(out: Path, wall: float | None = None) -> int:
    counts, survivors = collect()
    if not counts:
        print("no mutation results: run `make mutation` first", file=sys.stderr)
        return 2
    entries = load_equivalents()
    used = set()
    for s in survivors:
        minus, plus = changed_lines(s["diff"])
        opener = opening_call(s["diff"])
        reason = explain(s["file"], s["function"], minus, plus, entries, opener)
        s["reason"] = reason
        if reason is not None:
            used.add(reason)
    unexplained = [s for s in survivors if s["reason"] is None]
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# Mutation testing of the safety rows", ""]
    if wall is not None:
        lines += [f"mutmut run: {wall:.0f} s on this machine.", ""]
    lines += ["| group | detected | judged | score |", "|---|---|---|---|"]
    for name, prefix, exclude in GROUPS:
        d, j, sc = group_score(counts, prefix, exclude)
        lines.append(f"| {name} | {d} | {j} | {100 * sc:.1f} % |")
    lines += [
        "",
        "| file | killed | timeout | survived | no tests | stopped | not run | score |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for f in sorted(counts):
        c = counts[f]
        other = c["segfault"] + c["caught by type check"]  # detected otherwise
        lines.append(
            f"| {f} | {c['killed'] + other} | {c['timeout']} | {c['survived']} | {c['no tests']} "
            f"| {c['suspicious']} | {c['not checked']} | {100 * score(c)[2]:.1f} % |"
        )
    lines += [
        "",
        "stopped: mutmut's 'suspicious', the worker stopped by SIGTERM (an interrupted run)",
        "or failed outside the tests: no verdict, neither detected nor judged.",
    ]
    lines += ["", f"## Survivors ({len(survivors)}; unexplained: {len(unexplained)})", ""]
    for s in survivors:
        minus, plus = changed_lines(s["diff"])
        why = s["reason"] or "**UNEXPLAINED**"
        lines.append(f"- `{s['function']}` ({s['file']}, {s['status']}): {why}")
        for a, b in zip(minus, plus):
            lines.append(f"  - `{a}` → `{b}`")
    (out / "report.md").write_text("\n".join(lines) + "\n", "utf-8")
    (out / "survivors.json").write_text(json.dumps(survivors, indent=1, ensure_ascii=False))
    for name, prefix, exclude in GROUPS:
        d, j, sc = group_score(counts, prefix, exclude)
        print(f"{name}: {d}/{j} detected ({100 * sc:.1f} %)")
    stopped = sum(c["suspicious"] for c in counts.values())
    if stopped:
        print(f"stopped without a verdict (SIGTERM or worker error): {stopped}")
    print(f"survivors: {len(survivors)}, unexplained: {len(unexplained)}")
    print(f"report: {out / 'report.md'}")
    stale = [e for e in entries if e["reason"] not in used]
    if stale:
        print(f"note: {len(stale)} listed reasons matched no survivor (killed since?):")
        for e in stale:
            print(f"  {e['file']} {e['function']}: {e['match']!r}")
    return 1 if unexplained else 0


def clear_stopped(mutants: Path = ROOT / "mutants", codes_to_clear=(-15,)) -> int:
    """Forget the results of workers stopped without a verdict (exit -15: SIGTERM, sent
    when a run is interrupted; with ``codes_to_clear`` also others, e.g. 33, "no tests")
    so that the next ``mutmut run`` runs them again; mutmut resumes only mutants without a
    result.  Returns how many were cleared.  A results file cut short (a run killed while
    writing it) is removed with its mutated copy, so that the next run makes that file's
    mutants again and runs them all."""
    n = 0
    for meta in sorted(mutants.rglob("*.meta")):
        try:
            data = json.loads(meta.read_text("utf-8"))
        except json.JSONDecodeError:
            print(
                f"{meta}: unreadable (cut short); removed, its mutants run again", file=sys.stderr
            )
            meta.unlink()
            meta.with_suffix("").unlink(missing_ok=True)  # pkg/m.py.meta -> pkg/m.py
            continue
        codes = data.get("exit_code_by_key", {})
        stopped = [k for k, v in codes.items() if v in codes_to_clear]
        if stopped:
            for k in stopped:
                codes[k] = None
            meta.write_text(json.dumps(data, indent=4), "utf-8")
            n += len(stopped)
    return n


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", nargs="?", choices=("run", "report"), default="run")
    p.add_argument("--out", type=Path, default=ROOT / "runs" / "mutation")
    p.add_argument(
        "--keep-stopped",
        action="store_true",
        help="do not rerun mutants whose worker an interrupted run stopped (exit -15)",
    )
    p.add_argument(
        "--fresh-stats",
        action="store_true",
        help="collect the tests covering each function again (mutants/mutmut-stats.json) and "
        "rerun the mutants found without tests: after adding tests for new code, whose "
        "mutants the old map marks 'no tests'",
    )
    p.add_argument(
        "--rerun-crashes",
        action="store_true",
        help="rerun the mutants whose worker crashed (exit -11, -6; counted as detected): "
        "a crash of the forked worker itself, not of the tests, would be a false kill",
    )
    a = p.parse_args(argv)
    wall = None
    if a.what == "run":
        if a.fresh_stats:
            (ROOT / "mutants" / "mutmut-stats.json").unlink(missing_ok=True)
            if n := clear_stopped(codes_to_clear=(33,)):
                print(f"rerunning {n} mutants marked 'no tests' by the old test map")
        if a.rerun_crashes and (n := clear_stopped(codes_to_clear=(-11, -6))):
            print(f"rerunning {n} mutants whose worker crashed (SIGSEGV, SIGABRT)")
        if not a.keep_stopped and (n := clear_stopped()):
            print(f"rerunning {n} mutants an interrupted run stopped without a verdict")
        t0 = time.perf_counter()
        mutmut = Path(sys.executable).with_name("mutmut")
        # numba's OpenMP layer terminates (SIGTERM) a child forked after the parent ran a
        # parallel kernel ("fork() called from a process already using GNU OpenMP"), and
        # mutmut forks every worker from the process that ran the tests once: every mutant
        # whose tests render got exit -15 and no verdict.  The workqueue layer is fork-safe.
        env = dict(os.environ, NUMBA_THREADING_LAYER="workqueue")
        rc = subprocess.call([str(mutmut), "run"], cwd=ROOT, env=env)
        wall = time.perf_counter() - t0
        if rc != 0:
            print(f"mutmut run exited with {rc}", file=sys.stderr)
            return rc
    return report(a.out, wall)


if __name__ == "__main__":
    sys.exit(main())
