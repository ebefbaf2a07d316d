"""A design over a free-swimming robot (robot.free_swimming): its body's keys as variables, the
objective read from the free body's numbers, refusals on a clamped robot."""

from __future__ import annotations

import copy
import csv
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from caudal.config.robot import FREE_BODY_KEYS
from caudal.design.names import check_output
from caudal.design.search import base_case
from caudal.design.spec import load_design, parse_design, resolve_output
from caudal.errors import CaseError
from caudal.simulation.robot import GRAVITY

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from test_free_swim_case import CASE  # noqa: E402


def _design(**search: Any) -> dict[str, Any]:
    return {"base": copy.deepcopy(CASE),
            "variables": {"robot.joint_offset": [0.06, 0.2],
                          "robot.yaw_inertia": {"low": 3e-4, "high": 3e-3, "log": True}},
            "objectives": {"maximize": "range"},
            "constraints": {"speed": ">= 0.6"},
            "search": {"trials": 3, "batch": 1, "polish": False, **search}}


def test_the_example_design_file_is_valid() -> None:
    design = load_design(ROOT / "examples" / "design_free.toml")
    assert [v.key for v in design.variables] == ["robot.joint_offset", "robot.yaw_inertia"]
    case = base_case(design, {"robot.joint_offset": 0.1, "robot.yaw_inertia": 1e-3})
    assert case.robot is not None and case.robot.free_swimming
    assert case.robot.joint_offset == 0.1 and case.robot.yaw_inertia == 1e-3


@pytest.mark.parametrize("key", [f"robot.{k}" for k in FREE_BODY_KEYS])
def test_every_free_body_key_is_a_variable_of_a_free_swimmer_only(key: str) -> None:
    clamped = copy.deepcopy(CASE)
    clamped["robot"] = {k: v for k, v in clamped["robot"].items() if k not in FREE_BODY_KEYS}
    clamped["robot"]["free_swimming"] = False
    data = {**_design(), "base": clamped, "variables": {key: [0.1, 0.2]}}
    with pytest.raises(CaseError) as info:
        parse_design(data)
    assert info.value.key == key and "robot.free_swimming = true" in str(info.value)


def test_free_swimming_itself_is_no_variable() -> None:
    data = {**_design(), "variables": {"robot.free_swimming": [True, False]}}
    with pytest.raises(CaseError) as info:
        parse_design(data)
    assert info.value.key == "robot.free_swimming"


def test_a_bound_no_free_body_may_take_is_refused_before_any_work() -> None:
    data = _design()
    data["variables"]["robot.mass"] = [0.001, 0.5]  # below the fin's mass
    with pytest.raises(CaseError) as info:
        parse_design(data)
    assert info.value.key == "robot.mass" and "fin's mass" in str(info.value)


def test_range_means_the_free_body_s_on_a_free_swimmer_and_the_battery_s_otherwise() -> None:
    design = parse_design(_design())
    free = base_case(design, {})
    assert check_output("range", "o", free) == "free_swimming_range"
    assert check_output("cost_of_transport", "o", free) == "free_swimming_cost_of_transport"
    assert check_output("battery.range", "o", free) == "battery_range"
    columns = ["battery_range", "free_swimming_range", "free_swimming_clamped_power"]
    assert resolve_output("range", columns) == "free_swimming_range"
    assert resolve_output("range", ["battery_range"]) == "battery_range"
    clamped = parse_design({**_design(), "base": "robot.toml", "variables": {
        "motion.h0": [0.005, 0.01]}}, ROOT / "examples")
    assert check_output("range", "o", base_case(clamped, {})) == "battery_range"
    with pytest.raises(CaseError, match="robot.free_swimming = true"):
        check_output("free_swimming.range", "o", base_case(clamped, {}))


@pytest.mark.slow
def test_a_tiny_free_swimming_design_runs_through_the_cli(tmp_path: Path) -> None:
    """Three evaluations of the joint's position and the body's yaw inertia: each is ranked by
    the free body's range, capacity / power x mean speed from its own table (not the clamped
    twin's battery.range), and the design's best is the best of them at full numerics."""
    import tomli_w

    path = tmp_path / "design.toml"
    path.write_bytes(tomli_w.dumps(_design()).encode())
    proc = subprocess.run([sys.executable, "-m", "caudal", "design", str(path), "--out",
                           str(tmp_path / "d"), "--jobs", "1", "--no-progress"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    with (tmp_path / "d" / "evaluations.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    search = [r for r in rows if r["phase"] == "search"]
    assert len(search) == 3 and all(r["status"] == "ok" for r in search)
    objective = "range"  # the objective's column, under the name the design gives it
    summary = json.loads((tmp_path / "d" / "best" / "summary.json").read_text(encoding="utf-8"))
    table = summary["free_swimming"]
    robot = summary["case"]["robot"]
    expected = robot["battery_capacity"] * 3600 / table["power"] * table["mean_speed"] / 1000
    assert table["range"] == pytest.approx(expected, rel=1e-12)
    assert table["cost_of_transport"] == pytest.approx(
        table["power"] / (robot["mass"] * GRAVITY * table["mean_speed"]), rel=1e-12)
    assert summary["range"] == table["range"]  # the design's objective is the free body's
    assert not math.isclose(table["range"], summary["battery"]["range"], rel_tol=1e-6)
    values = sorted(float(r[objective]) for r in search)
    assert len(set(values)) == 3  # the variables change the free body's range
    chosen = summary["case"]["robot"]["joint_offset"], summary["case"]["robot"]["yaw_inertia"]
    best = max(search, key=lambda r: float(r[objective]))
    assert chosen == pytest.approx((float(best["robot.joint_offset"]),
                                    float(best["robot.yaw_inertia"])))
    assert float(best[objective]) == pytest.approx(table["range"], rel=1e-12)
    text = (tmp_path / "d" / "design.md").read_text(encoding="utf-8")
    assert f"range {table['range']:.4g} km" in text and "Battery with recoil" in text
