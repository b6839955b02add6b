"""The package's import graph has no cycles, between sub-packages or between modules."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location(
        "import_graph", ROOT / "tools" / "import_graph.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_no_import_cycles():
    pkg_cycles, mod_cycles = _tool().cycles(ROOT)
    assert pkg_cycles == []
    assert mod_cycles == []


def test_barriers_do_not_import_the_robot_package():
    """cbf/ talks to robots through its protocol only."""
    ig = _tool()
    g = ig.module_graph(ROOT)
    bad = [
        (a, b)
        for a, b in g.edges
        if a.startswith("kinova_splat.cbf") and b.startswith("kinova_splat.robot")
    ]
    assert bad == []


def test_checker_finds_a_cycle(tmp_path):
    """The checker is not blind: a two-module cycle in a scratch package is reported."""
    pkg = tmp_path / "kinova_splat" / "a"
    pkg.mkdir(parents=True)
    (tmp_path / "kinova_splat" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "x.py").write_text("from kinova_splat.a.y import f\n")
    (pkg / "y.py").write_text("def f():\n    from kinova_splat.a import x\n")
    (tmp_path / "kinova_splat" / "b.py").write_text("import kinova_splat.a.x\n")
    (pkg / "z.py").write_text("from kinova_splat import b\n")
    pkg_cycles, mod_cycles = _tool().cycles(tmp_path)
    assert mod_cycles and pkg_cycles
