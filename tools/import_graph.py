"""The package's import graph: module-level and function-level imports alike.

``python tools/import_graph.py`` prints every cycle between sub-packages and between
modules (nothing when there are none); the test suite runs the same check
(``tests/test_import_structure.py``).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import networkx as nx

PKG = "kinova_splat"


def module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path, name: str, is_pkg: bool) -> set[str]:
    """Every ``kinova_splat`` module imported anywhere in ``path`` (relative ones resolved)."""
    out: set[str] = set()
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == PKG}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                mod = ".".join(
                    base[: len(base) - node.level + 1] + ([node.module] if node.module else [])
                )
            else:
                mod = node.module or ""
            if mod.split(".")[0] != PKG:
                continue
            out.add(mod)
            out |= {f"{mod}.{a.name}" for a in node.names}
    return out


def module_graph(root: Path) -> nx.DiGraph:
    """Modules of the package and the modules each imports (package ``__init__``s excluded
    as targets when a submodule is named, since importing a submodule runs them anyway)."""
    files = {module_name(p, root): p for p in (root / PKG).rglob("*.py")}
    g = nx.DiGraph()
    g.add_nodes_from(files)
    for name, path in files.items():
        for target in imports_of(path, name, path.name == "__init__.py"):
            if target in files and target != name and not name.startswith(target + "."):
                g.add_edge(name, target)
    return g


def subpackage(module: str) -> str:
    """``kinova_splat.cbf.filter`` -> ``kinova_splat.cbf``; top-level modules stand alone."""
    parts = module.split(".")
    return ".".join(parts[:2])


def subpackage_graph(g: nx.DiGraph) -> nx.DiGraph:
    s = nx.DiGraph()
    for a, b in g.edges:
        pa, pb = subpackage(a), subpackage(b)
        if pa != pb and pa != PKG and pb != PKG:
            s.add_edge(pa, pb)
    return s


def cycles(root: Path) -> tuple[list[list[str]], list[list[str]]]:
    """(cycles between sub-packages, cycles between modules)."""
    g = module_graph(root)
    # a package __init__ re-exporting its own submodules is not a cycle of the code
    inner = nx.DiGraph(
        (a, b)
        for a, b in g.edges
        if not (a == subpackage(a) and b.startswith(a + ".")) and not b.startswith(a + ".")
    )
    return list(nx.simple_cycles(subpackage_graph(g))), list(nx.simple_cycles(inner))


if __name__ == "__main__":
    root = Path(__file__).resolve().parents[1]
    pkg_cycles, mod_cycles = cycles(root)
    for c in pkg_cycles:
        print("sub-package cycle:", " -> ".join(c + c[:1]))
    for c in mod_cycles:
        print("module cycle:", " -> ".join(c + c[:1]))
    sys.exit(1 if pkg_cycles or mod_cycles else 0)
