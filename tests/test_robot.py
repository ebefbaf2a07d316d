"""The robot (caudal.simulation.robot): self-propulsion checked by an independent run at the
found speed, a drag table against the drag area it samples, the battery identities, and the
inputs a self-propelled robot refuses."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from caudal.cli import main
from caudal.config.limits import SELF_PROPELLED_RUNS
from caudal.config.motors import example_motor, motor_to_dict
from caudal.config.overrides import apply_values
from caudal.config.parse import case_from_dict
from caudal.errors import CaseError, SelfPropulsionError
from caudal.simulation import simulate
from caudal.simulation.robot import GRAVITY, TOLERANCE, body_drag

DRAG_AREA = 1.5e-3


def _motors() -> dict[str, dict[str, object]]:
    return {j: {k: v for k, v in motor_to_dict(example_motor(j)).items() if k != "span"}
            for j in ("sway", "yaw")}


def _robot_case(**robot: object) -> dict[str, object]:
    """A self-propelled fin of the paper's chord, span 0.15 m, at coarse numerics."""
    return {"foil": {"span": 0.15},
            "motion": {"frequency": 1.5, "theta0_deg": 15.0, "h_star": 0.3},
            "numerics": {"steps_per_cycle": 64, "cycles": 5},
            "drive": _motors(),
            "robot": {"drag_area": DRAG_AREA, "mass": 1.5, "battery_capacity": 20.0,
                      "hotel_power": 0.5, "self_propelled": True, **robot}}


@pytest.fixture(scope="module")
def found() -> dict[str, object]:
    return simulate(case_from_dict(_robot_case())).summary()


def test_self_propelled_speed_balances_drag_in_an_independent_run(found: dict) -> None:
    """The found speed, run again as a prescribed speed, gives thrust = drag within 1 %."""
    sp = found["self_propulsion"]
    assert abs(sp["residual"]) <= TOLERANCE
    data = apply_values(_robot_case(), {"fluid.speed": sp["speed"],
                                        "robot.self_propelled": False})
    again = simulate(case_from_dict(data)).summary()
    drag = 0.5 * 1000.0 * sp["speed"] ** 2 * DRAG_AREA
    assert again["thrust"] == pytest.approx(drag, rel=0.01)
    assert again["body_drag"] == pytest.approx(drag, rel=1e-12)
    assert found["speed"] == sp["speed"] and 1 <= sp["runs"] <= SELF_PROPELLED_RUNS
    assert any("surge oscillation is neglected" in n for n in found["notes"])


def test_drag_table_gives_the_drag_areas_speed(found: dict) -> None:
    """A drag table sampled from the same drag area finds the same speed (linear
    interpolation between 21 points: 0.5 %), and its thrust equals the interpolated drag."""
    speeds = np.linspace(0.2, 1.2, 21)
    table = {"speed": speeds.tolist(), "drag": (0.5 * 1000.0 * speeds**2 * DRAG_AREA).tolist()}
    data = _robot_case()
    robot = dict(data["robot"])  # type: ignore[call-overload]
    robot.pop("drag_area")
    data["robot"] = robot | {"drag_table": table}
    summary = simulate(case_from_dict(data)).summary()
    sp = summary["self_propulsion"]
    assert sp["speed"] == pytest.approx(found["self_propulsion"]["speed"], rel=5e-3)
    assert sp["thrust"] == pytest.approx(float(np.interp(sp["speed"], speeds, table["drag"])),
                                         rel=0.01)


def test_drag_table_from_a_csv_next_to_the_case(tmp_path: Path) -> None:
    """A drag table given as a CSV path is read relative to the case file, units checked."""
    (tmp_path / "drag.csv").write_text("speed [m/s],drag [N]\n0.1,0.01\n1.0,0.8\n")
    (tmp_path / "case.toml").write_text(
        '[foil]\nspan = 0.15\n[robot]\ndrag_table = "drag.csv"\n')
    from caudal.config.load import load_case

    case = load_case(tmp_path / "case.toml")
    assert case.robot is not None and case.robot.drag_speed == (0.1, 1.0)
    assert body_drag(case.robot, 0.55, 1000.0) == pytest.approx(0.405)
    with pytest.raises(SelfPropulsionError, match="outside robot.drag_table"):
        body_drag(case.robot, 2.0, 1000.0)
    (tmp_path / "drag.csv").write_text("speed [km/h],drag [N]\n0.1,0.01\n1.0,0.8\n")
    with pytest.raises(CaseError, match="m/s"):
        load_case(tmp_path / "case.toml")


def test_battery_identities(found: dict) -> None:
    """range = capacity / power x speed, energy per metre = power / speed, thrust per power,
    endurance, cost of transport, and the power the sum of its parts, to round-off."""
    b, u = found["battery"], found["speed"]
    assert b["power"] == pytest.approx(b["sway_power"] + b["yaw_power"] + b["hotel_power"],
                                       rel=1e-12)
    assert b["range"] == pytest.approx(20.0 * 3600.0 / b["power"] * u / 1000.0, rel=1e-12)
    assert b["endurance"] == pytest.approx(20.0 / b["power"], rel=1e-12)
    assert b["energy_per_metre"] == pytest.approx(b["power"] / u, rel=1e-12)
    assert b["thrust_per_power"] == pytest.approx(found["thrust"] / b["power"], rel=1e-12)
    assert b["cost_of_transport"] == pytest.approx(b["power"] / (1.5 * GRAVITY * u), rel=1e-12)
    for joint in ("lateral", "rotational"):
        best = found[joint]["best"]
        assert best["energy"] / found["period"] == pytest.approx(
            b["sway_power" if joint == "lateral" else "yaw_power"], rel=1e-12)


def test_battery_trace_integrates_to_the_battery_energy() -> None:
    """JointDesign.battery_power (battery_power.png) summed over the cycle, plus the tuner's
    share, is each scheme's battery energy (a second route through the motor model)."""
    data = apply_values(_robot_case(), {"robot.self_propelled": False, "fluid.speed": 0.6})
    result = simulate(case_from_dict(data))
    for design in (result.lateral, result.rotational):
        assert design is not None and design.electrical is not None
        for name, priced in design.electrical.items():
            t, p = design.battery_power(name)
            assert np.sum(p) * (t[1] - t[0]) + priced.energy.tuning == pytest.approx(
                priced.energy.energy, rel=1e-9)


@pytest.mark.parametrize(("change", "key"), [
    ({"motion": {"st_te": 0.3, "theta0_deg": 15.0, "h_star": 0.3}}, "motion.st_te"),
    ({"motion": {"frequency": 1.5, "h_star": 0.3}}, "motion.alpha0_deg"),
    ({"motion": {"kind": "impulsive"}}, "robot.self_propelled"),
    ({"foil": {}}, "robot"),
])
def test_self_propulsion_refuses_what_it_cannot_use(change: dict, key: str) -> None:
    """A speed-dependent motion key, an impulsive start, a robot without a fin span: each
    refused naming the key."""
    data = _robot_case() | change
    if "kind" in change.get("motion", {}) or key == "robot":
        data.pop("drive")
        data["numerics"] = {}
    with pytest.raises(CaseError) as info:
        case_from_dict(data)
    assert info.value.key == key


def test_robot_keys_are_checked() -> None:
    base = _robot_case()
    for robot, key in (({"drag_area": 1e-3, "drag_table": {"speed": [0, 1], "drag": [0, 1]}},
                        "robot.drag_table"),
                       ({"drag_area": -1.0}, "robot.drag_area"),
                       ({"wingspan": 1.0}, "robot.wingspan"),
                       ({"drag_table": {"speed": [1, 0], "drag": [0, 1]}}, "robot.drag_table"),
                       ({"self_propelled": True}, "robot.self_propelled")):
        with pytest.raises(CaseError) as info:
            case_from_dict(base | {"robot": robot})
        assert info.value.key == key


def test_no_balance_exits_3(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A body far too draggy for the fin: no speed balances (the bracket walks down until the
    runs fail); exit 3, a message, no folder."""
    import tomli_w

    data = _robot_case(drag_area=50.0)
    data.pop("drive")
    (tmp_path / "case.toml").write_text(tomli_w.dumps(data))
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 3
    assert "no self-propelled speed" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_run_prints_the_fin_and_the_battery(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """caudal run: whole-fin thrust and power with units, the self-propelled speed, the battery
    table; summary.json holds the battery table with its units; a 2-D run says per metre."""
    import tomli_w

    (tmp_path / "case.toml").write_text(tomli_w.dumps(_robot_case()))
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "whole fin (span 0.15 m, aspect ratio 1.5)" in out and " N, power" in out
    assert "self-propelled speed" in out and "range" in out and " km " in out
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    units = summary["units"]["summary.json"]
    assert units["battery.range"] == "km" and units["battery.thrust_per_power"] == "N/W"
    assert (tmp_path / "out" / "battery_power.png").stat().st_size > 0
    assert main(["run", "--set", "numerics.cycles=3", "--set", "numerics.steps_per_cycle=32",
                 "--out", str(tmp_path / "plain"), "--no-progress"]) == 0
    assert "2-D section, per metre of span" in capsys.readouterr().out
    assert math.isfinite(summary["battery"]["power"])
