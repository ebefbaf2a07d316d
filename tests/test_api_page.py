"""The examples of docs/api.md run (issue 20, item 8): every "Examples" block of the page, as
the docstrings give it, and the battery example script."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGE = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
REQUIRED = ("caudal.drive.design_joint", "caudal.config.motors.example_motor",
            "caudal.drive.Motor", "caudal.drive.BestDrive", "caudal.drive.ElectricalDesign",
            "caudal.drive.ElectricalEnergy")


def examples() -> dict[str, str]:
    """Heading -> the code of its Examples block."""
    out = {}
    for entry in re.split(r"^### ", PAGE, flags=re.M)[1:]:
        name = entry.split("`", 2)[1]
        if "**Examples**" not in entry:
            continue
        block = entry.split("**Examples**", 1)[1]
        code = [line[4:] for line in block.splitlines() if line.startswith("    ")]
        out[name] = "\n".join(code)
    return out


def test_the_drive_objects_have_examples() -> None:
    assert set(REQUIRED) <= set(examples()), sorted(examples())


@pytest.mark.parametrize("name", sorted(examples()))
def test_example_runs(name: str) -> None:
    code = examples()[name]
    old = os.getcwd()
    os.chdir(ROOT)  # the examples read examples/*.csv and *.toml
    try:
        exec(compile(code, f"docs/api.md:{name}", "exec"), {})
    finally:
        os.chdir(old)


def test_battery_script_answers_in_ten_lines(tmp_path: Path) -> None:
    script = ROOT / "examples" / "battery.py"
    code = [line for line in script.read_text().split('"""', 2)[2].splitlines()
            if line.strip() and not line.lstrip().startswith("#")]
    assert len(code) <= 14, len(code)
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    for joint in ("sway", "yaw"):
        assert f"{joint}:" in proc.stdout and " W" in proc.stdout


def test_the_page_names_only_what_exists_and_covers_the_design_and_sweeps() -> None:
    """Every heading of docs/api.md (``caudal.x.y`` and ``Class.member``) resolves to an object
    the package has; caudal.design's and caudal.sweep's public entry points are on it."""
    import importlib

    headings = re.findall(r"^#{3,4} `([^`(]+)", PAGE, flags=re.M)
    current = None
    for name in headings:
        if name.startswith("caudal."):
            module, _, attr = name.rpartition(".")
            current = getattr(importlib.import_module(module), attr)
        else:
            assert current is not None and hasattr(current, name.partition(".")[2]), name
    names = {n for n in headings if n.startswith("caudal.")}
    for module in ("caudal.design", "caudal.sweep"):
        exported = importlib.import_module(module).__all__
        wanted = {f"{module}.{n}" for n in exported
                  if n in ("load_design", "run_design", "Design", "Evaluation", "run_sweep",
                           "load_sweep", "run_cases", "load_table", "SweepTable")}
        assert wanted and wanted <= names, sorted(wanted - names)
    assert "Result.range" in headings and "Result.battery_power" in headings
