"""The API page ``docs/api.md``, generated from the docstrings (``make api``).

    python -m caudal.pages.api docs/api.md

:func:`api_markdown` renders the public names of ``caudal`` (:data:`PAGE`) with their
signatures and numpy-style docstrings as Markdown: section headings (``Parameters``,
``Returns``, ...) become bold lines and ``name : type`` entries become list items. The test
suite checks that the page in the repository equals what the code gives now.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path
from typing import Any

__all__ = ["PAGE", "api_markdown", "write_api_markdown", "docstring_markdown"]

PAGE: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Running a case", ("caudal.run", "caudal.make_case", "caudal.Result", "caudal.Value",
                        "caudal.simulation.HarmonicMetrics", "caudal.simulation.SteadyMetrics")),
    ("Units and long names of the outputs", (
        "caudal.unit", "caudal.long_name", "caudal.quantities.label",
        "caudal.quantities.quantity", "caudal.quantities.register",
        "caudal.quantities.Quantity")),
    ("Springs, motors and what the battery pays", (
        "caudal.drive.design_joint", "caudal.drive.JointDesign", "caudal.drive.format_design",
        "caudal.drive.read_joint_csv", "caudal.config.motors.example_motor",
        "caudal.config.motors.load_motor_file", "caudal.drive.Motor", "caudal.drive.BestDrive",
        "caudal.drive.ElectricalDesign", "caudal.drive.ElectricalEnergy")),
    ("Sweeps: many cases through a resumable store", (
        "caudal.sweep.load_sweep", "caudal.sweep.parse_sweep", "caudal.sweep.Sweep",
        "caudal.sweep.run_sweep", "caudal.sweep.run_cases", "caudal.sweep.load_table",
        "caudal.sweep.SweepTable", "caudal.sweep.Record", "caudal.sweep.write_table",
        "caudal.sweep.LocalPool", "caudal.sweep.DaskCluster", "caudal.sweep.DaskScheduler")),
    ("Design search (`caudal design`)", (
        "caudal.design.load_design", "caudal.design.parse_design", "caudal.design.Design",
        "caudal.design.run_design", "caudal.design.DesignOutcome", "caudal.design.Evaluation",
        "caudal.design.front", "caudal.design.resolve_output")),
    ("Lower-level steps", ("caudal.load_case", "caudal.simulate")),
)
"""Sections of the page and the objects each documents, in order, by the dotted path they are
imported from (``caudal.run`` is ``from caudal import run``)."""

_HEADER = """# Python API

Generated from the docstrings by `make api` (`python -m caudal.pages.api docs/api.md`); do not edit.
Each heading is the path an object is imported from: `caudal.run` is `from caudal import run`,
`caudal.drive.design_joint` is `from caudal.drive import design_joint`. The examples are run by
the test suite (`tests/test_api_page.py`).

{intro}
"""

_SECTION = re.compile(r"^(Parameters|Returns|Raises|Yields|Attributes|Notes|Examples|See Also)$")


def _resolve(dotted: str) -> Any:
    module, _, name = dotted.rpartition(".")
    return getattr(importlib.import_module(module), name)


def docstring_markdown(doc: str | None) -> str:
    """A numpy-style docstring as Markdown (headings in bold, ``name : type`` as list items)."""
    lines = inspect.cleandoc(doc or "").splitlines()
    out: list[str] = []
    section = ""
    k = 0
    while k < len(lines):
        line = lines[k]
        underline = k + 1 < len(lines) and set(lines[k + 1].strip()) == {"-"}
        if _SECTION.match(line.strip()) and underline:
            section = line.strip()
            out += ["", f"**{section}**", ""]
            k += 2
            continue
        if section in ("Parameters", "Returns", "Raises", "Yields", "Attributes") and line \
                and not line.startswith(" "):
            name, sep, kind = line.partition(" : ")
            item = f"- `{name}` ({kind})" if sep else f"- `{line}`"
            text = []
            while k + 1 < len(lines) and (lines[k + 1].startswith(" ") or not lines[k + 1]) \
                    and not (k + 2 < len(lines) and _SECTION.match(lines[k + 1].strip())):
                k += 1
                if lines[k].strip():
                    text.append(lines[k].strip())
            out.append(f"{item}: {' '.join(text)}" if text else item)
        elif section == "Examples":  # prose as text, indented lines as a code block
            if line.startswith("    ") or not line:
                out.append(line)
            elif line.strip() != "::":
                out.append(line[:-1] if line.endswith("::") else line)
        else:
            out.append(line)
        k += 1
    return _inline(re.sub(r"\n{3,}", "\n\n", "\n".join(out)).strip())


class _Plain(str):
    """An annotation string shown without quotes."""

    def __repr__(self) -> str:
        return str(self)


def _signature(obj: Any, name: str) -> str:
    """``name(params) -> annotation``, without ``self`` and without quoted annotations."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return name
    empty = inspect.Parameter.empty
    params = [p.replace(annotation=_Plain(p.annotation) if p.annotation is not empty else empty)
              for p in sig.parameters.values() if p.name != "self"]
    ret = sig.return_annotation
    return name + str(sig.replace(parameters=params,
                                  return_annotation=_Plain(ret) if ret is not empty else empty))


def _inline(text: str) -> str:
    """reST roles and double back-quotes as Markdown code."""
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"`\1`", text)
    return text.replace("``", "`")


def _members(cls: type) -> list[tuple[str, Any]]:
    """Public methods and properties defined by ``cls`` itself, in source order."""
    out = []
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        target = getattr(member, "func", member)  # cached_property
        if isinstance(member, property):
            target = member.fget
        if callable(target) or isinstance(member, property):
            out.append((name, member))
    return out


def _entry(dotted: str) -> list[str]:
    obj = _resolve(dotted)
    public = dotted.rpartition(".")[2]
    lines = [f"### `{dotted}`", ""]
    if inspect.isclass(obj):
        signature = _signature(obj, public).rpartition(" -> ")[0] or public
        lines += [f"`class {signature}`", "", docstring_markdown(obj.__doc__), ""]
        for name, member in _members(obj):
            func = member.fget if isinstance(member, property) else getattr(member, "func",
                                                                           member)
            is_attribute = isinstance(member, property) or hasattr(member, "func")
            head = f"`{public}.{name}`" if is_attribute else f"`{public}.{_signature(func, name)}`"
            lines += [f"#### {head}", "", docstring_markdown(func.__doc__), ""]
    else:
        lines += [f"`{_signature(obj, public)}`", "", docstring_markdown(obj.__doc__), ""]
    return lines


def api_markdown() -> str:
    """The whole API page as Markdown text."""
    intro = docstring_markdown(importlib.import_module("caudal.api").__doc__)
    lines = [_HEADER.format(intro=intro)]
    for title, names in PAGE:
        lines += [f"## {title}", ""]
        for dotted in names:
            lines += _entry(dotted)
    return "\n".join(lines).rstrip() + "\n"


def write_api_markdown(path: str | Path) -> bool:
    """Write :func:`api_markdown` to ``path``; return whether the file changed."""
    path = Path(path)
    text = api_markdown()
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        return False
    path.write_text(text, encoding="utf-8")
    return True


if __name__ == "__main__":  # pragma: no cover
    target = sys.argv[1] if len(sys.argv) > 1 else "docs/api.md"
    print(f"{target}: {'written' if write_api_markdown(target) else 'up to date'}")
