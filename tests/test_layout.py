"""The package layout: one order of layers, and no import loop anywhere in caudal.

Imports are read from the source (``ast``), at module level, inside functions (a lazy import is
still a dependency) and in ``TYPE_CHECKING`` blocks (a type that lives in the wrong module is a
layout error as well), so a loop fails here even if Python happens to tolerate it at run time.
The layers are stated in :data:`LAYERS` and in docs/architecture.md: a module may import from
its own layer and the layers below, never from one above. And every module is short enough to
read at once (:data:`MAX_MODULE_LINES`).
"""

from __future__ import annotations

import ast
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "caudal"

LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("base", ("caudal.errors", "caudal.version", "caudal.quantities", "caudal.files",
              "caudal.processes")),
    ("physics", ("caudal.flow", "caudal.drive")),
    ("config", ("caudal.config",)),
    ("simulation", ("caudal.simulation",)),
    ("output", ("caudal.plots", "caudal.output")),
    ("sweep", ("caudal.sweep", "caudal.motormap")),
    ("validation", ("caudal.validation",)),
    ("studies", ("caudal.paper", "caudal.pages", "caudal.design")),
    ("api", ("caudal.api", "caudal")),
    ("cli", ("caudal.cli", "caudal.bench", "caudal.warmup", "caudal.__main__")),
)
"""Layers, lowest first, each with the modules (and packages) it holds: errors < flow, drive <
config < simulation < output < sweep < validation < paper, pages < api < cli."""

MAX_MODULE_LINES = 600
"""Most lines a module of caudal may have: one that is longer is split into cohesive modules
(a package where a job outgrows a file), its old import path re-exporting the public names."""

def _module(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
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


def graph(root: Path = ROOT) -> dict[str, set[str]]:
    files = {_module(p, root): p for p in root.rglob("*.py")}
    modules = set(files)
    edges = {m: _imports(p, modules) - {m} for m, p in files.items()}
    for m in edges:  # a package's __init__ re-exports its submodules: not a dependency of them
        edges[m] = {d for d in edges[m] if not (m.startswith(d + ".") and d in modules)}
    return edges


def cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the import graph, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(edges[m]):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state and (found := visit(d)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(edges):
        if m not in state and (found := visit(m)):
            return found
    return None


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of the most specific entry that holds ``module``."""
    matches = [(len(member), index) for index, (_, members) in enumerate(LAYERS)
               for member in members
               if module == member or (member != "caudal" and module.startswith(member + "."))]
    if not matches:
        raise AssertionError(f"{module} is in no layer of LAYERS: place it")
    return max(matches)[1]


def upward(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Imports from a module into a layer above its own."""
    return sorted((m, d) for m, deps in edges.items() for d in deps if layer_of(d) > layer_of(m))


def test_no_import_loop_anywhere() -> None:
    found = cycle(graph())
    assert found is None, " -> ".join(found or [])


def test_every_import_goes_down_the_layers() -> None:
    assert upward(graph()) == []


def test_every_module_has_a_layer() -> None:
    for module in graph():
        layer_of(module)


def test_the_detectors_find_a_loop_and_an_upward_import(tmp_path: Path) -> None:
    """The checks themselves, on a copy of the package with a temporary module added."""
    copy = tmp_path / "caudal"
    shutil.copytree(ROOT, copy, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    assert cycle(graph(copy)) is None and upward(graph(copy)) == []
    (copy / "flow" / "loop_probe.py").write_text("from caudal.flow import loop_probe2\n")
    (copy / "flow" / "loop_probe2.py").write_text("import caudal.flow.loop_probe\n")
    assert cycle(graph(copy)) is not None
    (copy / "flow" / "loop_probe2.py").write_text("from caudal.simulation import simulate\n")
    assert cycle(graph(copy)) is None
    assert upward(graph(copy)) == [("caudal.flow.loop_probe2", "caudal.simulation")]


def test_wake_does_not_import_the_solver() -> None:
    """The wake and the kernels sit below the solver: Pose comes from kinematics."""
    edges = graph()
    for low in ("caudal.flow.wake", "caudal.flow.kernels", "caudal.flow.kinematics",
                "caudal.flow.blob", "caudal.flow.tree", "caudal.flow.march"):
        assert "caudal.flow.solver" not in edges[low], low


def test_physics_reads_no_configuration_and_draws_nothing() -> None:
    """flow/ and drive/ import only each other, errors and the standard and numeric libraries."""
    for path in [*(ROOT / "flow").rglob("*.py"), *(ROOT / "drive").rglob("*.py")]:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree)
                  if isinstance(n, ast.ImportFrom) and n.module}
        bad = {n for n in names if n.startswith(("matplotlib", "tomllib", "xarray"))
               or (n.startswith("caudal") and not n.startswith(
                   ("caudal.flow", "caudal.drive", "caudal.errors")))}
        assert not bad, (path.name, bad)


@pytest.mark.parametrize("package", ["caudal.paper"])
def test_paper_modules_are_layered(package: str) -> None:
    """readings <- savings, measured <- study <- claims <- report: no module imports one below
    it in reverse."""
    edges = graph()
    order = ["caudal.paper.readings", "caudal.paper.savings", "caudal.paper.measured",
             "caudal.paper.study", "caudal.paper.claims", "caudal.paper.report"]
    for i, m in enumerate(order):
        assert not edges[m] & set(order[i + 1:]), (m, edges[m] & set(order[i + 1:]))


def _line_count(path: Path) -> int:
    return len(path.read_text(encoding="utf-8").splitlines())


def test_every_module_is_short_enough_to_read() -> None:
    """Every module under caudal/ has at most :data:`MAX_MODULE_LINES` lines."""
    too_long = {path.relative_to(ROOT.parent).as_posix(): lines
                for path in sorted(ROOT.rglob("*.py"))
                if (lines := _line_count(path)) > MAX_MODULE_LINES}
    assert not too_long, f"longer than {MAX_MODULE_LINES} lines, split them: {too_long}"

