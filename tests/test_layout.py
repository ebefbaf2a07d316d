"""The package layout: the import graph of caudal's modules has no loop.

Imports are read from the source (``ast``), both at module level and inside functions (a lazy
import is still a dependency), so a loop between two modules fails here even if Python happens
to tolerate it at run time. ``TYPE_CHECKING`` blocks count too: a type that lives in the wrong
module is a layout error as well.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "caudal"


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """caudal modules imported by the file (a name imported from a package counts as its
    submodule when there is one, else as the package)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in modules)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                if sub in modules:
                    out.add(sub)
                elif node.module in modules:
                    out.add(node.module)
    return out


def graph() -> dict[str, set[str]]:
    files = {_module(p): p for p in ROOT.rglob("*.py")}
    modules = set(files)
    edges = {m: _imports(p, modules) - {m} for m, p in files.items()}
    for m in edges:  # a package's __init__ re-exports its submodules: not a dependency of them
        edges[m] = {d for d in edges[m] if not (m.startswith(d + ".") and d in modules)}
    return edges


def _cycle(edges: dict[str, set[str]], within: str) -> list[str] | None:
    """A cycle among the modules whose name starts with ``within``, or None."""
    nodes = {m for m in edges if m == within or m.startswith(within + ".")}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(edges[m] & nodes):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state and (found := visit(d)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(nodes):
        if m not in state and (found := visit(m)):
            return found
    return None


@pytest.mark.parametrize("package", ["caudal.sweep", "caudal.paper", "caudal.flow",
                                     "caudal.drive"])
def test_no_import_loop_in_package(package: str) -> None:
    assert _cycle(graph(), package) is None, " -> ".join(_cycle(graph(), package) or [])


def test_the_detector_finds_a_loop() -> None:
    """The cycle search itself, on a made-up graph with and without a loop."""
    edges = {"p.a": {"p.b"}, "p.b": {"p.c"}, "p.c": {"p.a"}, "p.d": set()}
    assert _cycle(edges, "p") == ["p.a", "p.b", "p.c", "p.a"]
    edges["p.c"] = {"p.d"}
    assert _cycle(edges, "p") is None


def test_wake_does_not_import_the_solver() -> None:
    """The wake and the kernels sit below the solver: Pose comes from kinematics."""
    edges = graph()
    for low in ("caudal.flow.wake", "caudal.flow.kernels", "caudal.flow.kinematics",
                "caudal.flow.blob", "caudal.flow.tree"):
        assert "caudal.flow.solver" not in edges[low], low


def test_paper_modules_are_layered() -> None:
    """readings <- savings, measured <- study <- claims <- report: no module imports one below
    it in reverse."""
    edges = graph()
    order = ["caudal.paper.readings", "caudal.paper.savings", "caudal.paper.measured",
             "caudal.paper.study", "caudal.paper.claims", "caudal.paper.report"]
    for i, m in enumerate(order):
        assert not edges[m] & set(order[i + 1:]), (m, edges[m] & set(order[i + 1:]))
