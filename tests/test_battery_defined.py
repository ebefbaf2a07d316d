"""The battery table holds only what means something (issue 29): nothing divided by a battery
power P <= 0, no range nor thrust per power from a fin whose mean thrust is not positive, no
range at a prescribed speed the fin cannot hold against the body's drag; each time a note says
what is left out. Checked through ``caudal run`` (printout and summary.json) and a sweep."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import tomli_w

from caudal.cli import main
from caudal.config.parse import case_from_dict
from caudal.simulation import simulate
from caudal.simulation.robot import body_drag
from caudal.sweep import parse_sweep, run_sweep

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
COARSE = {"numerics.cycles": 3, "numerics.steps_per_cycle": 64, "robot.self_propelled": False}
IDEAL = {f"drive.{j}.{k}": v for j in ("sway", "yaw") for k, v in (
    ("resistance", 0.0), ("friction_torque", 0.0), ("gear_efficiency", 1.0),
    ("regeneration", 1.0))}
"""Lossless motors that give back all they take: an energy-harvesting motion then pays the
battery (the issue's -573.9 km range)."""
HARVEST = {"motion.frequency": 2.0, "motion.theta0_deg": 40.0, "robot.hotel_power": 0.0}
DRAG = {"motion.frequency": 2.0, "motion.theta0_deg": 40.0}
"""A slow, wide yaw: the fin makes drag (thrust < 0) while the motors draw power."""
DIVIDED = ("power", "energy_per_metre", "cost_of_transport", "endurance", "range",
           "thrust_per_power")


def _run(tmp_path: Path, name: str, values: dict[str, object],
         capsys: pytest.CaptureFixture[str]) -> tuple[dict, str]:
    argv = ["run", str(EXAMPLES / "robot.toml"), "--out", str(tmp_path / name), "--no-progress"]
    for key, value in {**COARSE, **values}.items():
        argv += ["--set", f"{key}={json.dumps(value)}"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    return json.loads((tmp_path / name / "summary.json").read_text()), out


def test_an_energy_harvesting_motion_has_no_range(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 29's severe 1: the joints' battery powers are kept (and sum below zero), nothing
    is divided by the negative total, and the note says so, in summary.json and the printout."""
    summary, out = _run(tmp_path, "harvest", {**IDEAL, **HARVEST}, capsys)
    battery = summary["battery"]
    assert summary["thrust"] < 0 and summary["power"] < 0  # the water drives the fin
    total = battery["sway_power"] + battery["yaw_power"] + battery["hotel_power"]
    assert total <= 0
    assert not set(DIVIDED) & set(battery)
    assert any("draw no net power" in n for n in summary["notes"])
    assert " km " not in out and "range" not in out.split("note:")[0]
    assert "note: battery: the drives and the hotel draw no net power" in out


def test_a_fin_that_makes_drag_has_no_range(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 29: thrust -0.19 N on a robot that is not self-propelled had a range of 63.55 km.
    The battery pays (power, endurance: capacity / power), but range and thrust per power are
    left out, with a note."""
    summary, out = _run(tmp_path, "drag", DRAG, capsys)
    battery = summary["battery"]
    assert summary["thrust"] < 0 and battery["power"] > 0
    assert battery["endurance"] == pytest.approx(10.0 / battery["power"], rel=1e-12)
    assert "range" not in battery and "thrust_per_power" not in battery
    assert any("thrust is not positive" in n for n in summary["notes"])
    assert "range" not in out.split("note:")[0]


def test_a_speed_the_fin_cannot_hold_has_no_range() -> None:
    """A fin that pushes (thrust > 0) but less than the body's drag at the prescribed speed: no
    range (the robot would slow down), thrust per power kept; the same fin at a drag it beats
    keeps its range, which is capacity / power x speed."""
    from caudal.config.load import read_case_file
    from caudal.config.overrides import apply_values

    base = read_case_file(EXAMPLES / "robot.toml")
    data = apply_values(base, {**COARSE, "motion.frequency": 10.0})
    weak = simulate(case_from_dict(data, EXAMPLES)).summary()
    thrust = weak["thrust"]
    assert thrust > 0
    case = case_from_dict(data, EXAMPLES)
    assert case.robot is not None
    drag = body_drag(case.robot, case.fluid.speed, case.fluid.density)
    assert thrust < drag
    assert "range" not in weak["battery"] and "thrust_per_power" in weak["battery"]
    assert any("cannot hold that speed" in n for n in weak["notes"])
    area = 0.5 * thrust / (0.5 * case.fluid.density * case.fluid.speed**2)  # drag = thrust / 2
    strong = simulate(case_from_dict(apply_values(data, {"robot.drag_area": area}),
                                     EXAMPLES)).summary()
    b = strong["battery"]
    assert b["range"] == pytest.approx(10.0 * 3.6 / b["power"] * case.fluid.speed, rel=1e-12)


def test_a_sweep_leaves_out_what_means_nothing(tmp_path: Path) -> None:
    """In a sweep's table the harvesting point (no hotel power) has no total power nor range
    (not a negative number); the point with hotel power pays the battery, and its fin, which
    makes drag, still has no range."""
    from caudal.config.load import read_case_file
    from caudal.config.overrides import apply_values

    base = apply_values(read_case_file(EXAMPLES / "robot.toml"), {**COARSE, **IDEAL, **DRAG})
    sweep = parse_sweep({"base": base, "axes": {"robot.hotel_power": [0.0, 0.5]}},
                        base_dir=EXAMPLES)
    table = run_sweep(sweep, tmp_path / "out", jobs=1)
    totals = []
    for record in table.records:
        assert record.status == "ok", record.error
        assert record.summary is not None
        battery = record.summary["battery"]
        totals.append(battery["sway_power"] + battery["yaw_power"] + battery["hotel_power"])
        assert "range" not in battery and "thrust_per_power" not in battery
        assert ("power" in battery) == (totals[-1] > 0)
    assert totals[0] <= 0 < totals[1]
    assert table.records[1].summary["battery"]["power"] == pytest.approx(totals[1], rel=1e-12)


def test_a_still_fin_has_no_division_by_zero(tmp_path: Path) -> None:
    """Issue 29 (medium): nothing moves and no hotel power: the battery power is 0, so nothing
    is divided by it (it was a ZeroDivisionError)."""
    from caudal.config.load import read_case_file
    from caudal.config.overrides import apply_values

    data = apply_values(read_case_file(EXAMPLES / "robot.toml"),
                        {**COARSE, "motion.h0": 0.0, "motion.theta0_deg": 0.0,
                         "robot.hotel_power": 0.0})
    (tmp_path / "still.toml").write_text(tomli_w.dumps(data))
    code = main(["run", str(tmp_path / "still.toml"), "--out", str(tmp_path / "out"),
                 "--no-progress"])
    assert code == 0
    battery = json.loads((tmp_path / "out" / "summary.json").read_text())["battery"]
    assert battery["sway_power"] == 0.0 and battery["yaw_power"] == 0.0
    assert not set(DIVIDED) & set(battery)
