"""tools/mutation.py: how a survivor is matched to its listed reason."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("mutation_tool", ROOT / "tools" / "mutation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_reasons_match_by_file_function_and_fragment_or_exactly():
    t = _tool()
    entries = [
        {"file": "a.py", "function": "F.g", "match": "x + 1", "reason": "frag"},
        {"file": "a.py", "function": "*", "match": ")", "exact": True, "reason": "exact"},
        {"file": "*", "function": "*", "match": ".reshape(-2, ", "reason": "any"},
    ]
    assert t.explain("a.py", "F.g", ["y = x - 1"], ["y = x + 1"], entries) == "frag"
    assert t.explain("b.py", "F.g", ["y = x - 1"], ["y = x + 1"], entries) is None
    assert t.explain("a.py", "H.k", ["dtype=bool,", ")"], [")"], entries) == "exact"
    assert t.explain("a.py", "H.k", ["f(a)"], ["f(b)"], entries) is None  # ')' only inside
    assert t.explain("c.py", "k", ["a.reshape(-1, 3)"], ["a.reshape(-2, 3)"], entries) == "any"


def test_message_text_only_is_recognised_and_nothing_else():
    t = _tool()
    raise_ = ['raise ParameterError(f"beta: must be > 0")']
    assert t.message_only(raise_, ['raise ParameterError(f"XXbeta: must be > 0XX")'])
    assert t.message_only(raise_, ["raise ParameterError(None)"])
    assert not t.message_only(raise_, ['raise ValueError(f"beta: must be > 0")'])
    assert not t.message_only(['key = ("grid", c)'], ['key = ("GRID", c)'])  # not a message
    assert t.explain("a.py", "f", raise_, ["raise ParameterError(None)"], []) == t.AUTO_REASON


def test_a_message_string_on_its_own_line_is_recognised_by_its_call():
    t = _tool()
    diff = "\n".join(
        [
            "--- a.py",
            "+++ a.py",
            "@@ -1,5 +1,5 @@",
            "     n += 1",
            "     log.info(",
            '-        "check: %r short by %.3g; "',
            '+        "XXcheck: %r short by %.3gXX; "',
            "         row,",
        ]
    )
    minus, plus = t.changed_lines(diff)
    assert t.opening_call(diff) == "log.info("
    assert t.explain("a.py", "f", minus, plus, [], t.opening_call(diff)) == t.AUTO_REASON
    # a string argument of a call that is not a message is not recognised
    other = diff.replace("log.info(", "key = (")
    assert t.explain("a.py", "f", minus, plus, [], t.opening_call(other)) is None
    # nor a changed line with code beside its string
    assert not t.message_only(['"a",'], ["x,"], "log.info(")


def test_every_listed_reason_is_well_formed():
    t = _tool()
    entries = t.load_equivalents()
    assert len(entries) > 50
    kinds = ("equivalent", "conservative", "diagnostic", "message text only", "left")
    for e in entries:
        assert e["reason"].startswith(kinds), e
        assert e["file"] == "*" or (ROOT / e["file"]).exists(), e


def test_clear_stopped_forgets_only_the_results_without_a_verdict(tmp_path):
    """A rerun must retest the workers an interrupted run stopped (exit -15) and, on
    request, the mutants an old test map marked 'no tests' (33), and keep every verdict."""
    import json

    t = _tool()
    meta = tmp_path / "pkg" / "m.py.meta"
    meta.parent.mkdir()
    codes = {"a": -15, "b": 33, "c": 1, "d": 0, "e": None, "f": -15, "g": -24}
    meta.write_text(json.dumps({"exit_code_by_key": codes, "durations_by_key": {}}))
    assert t.clear_stopped(tmp_path) == 2
    got = json.loads(meta.read_text())["exit_code_by_key"]
    assert got == {**codes, "a": None, "f": None}
    assert t.clear_stopped(tmp_path, codes_to_clear=(33,)) == 1
    got = json.loads(meta.read_text())["exit_code_by_key"]
    assert got == {**codes, "a": None, "f": None, "b": None}
    assert t.clear_stopped(tmp_path) == 0


def test_a_results_file_cut_short_is_removed_with_its_mutated_copy(tmp_path, capsys):
    """A run killed while mutmut wrote a file's results leaves truncated JSON: the next run
    must not stop on it, and must run that file's mutants again (copy and results gone),
    keeping the other files' verdicts."""
    import json

    t = _tool()
    (tmp_path / "pkg").mkdir()
    cut, ok = tmp_path / "pkg" / "a.py.meta", tmp_path / "pkg" / "b.py.meta"
    (tmp_path / "pkg" / "a.py").write_text("x = 1\n")
    cut.write_text('{"exit_code_by_key": {"k": 1, "j"')
    ok.write_text(json.dumps({"exit_code_by_key": {"m": -15, "n": 1}}))
    assert t.clear_stopped(tmp_path) == 1
    assert not cut.exists() and not (tmp_path / "pkg" / "a.py").exists()
    assert json.loads(ok.read_text())["exit_code_by_key"] == {"m": None, "n": 1}
    assert "a.py.meta: unreadable" in capsys.readouterr().err
