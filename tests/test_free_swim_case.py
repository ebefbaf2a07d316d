"""A free-swimming robot's case (robot.free_swimming): the case file, the run, the CLI, and the
recoil against linear theory (caudal.flow.recoil, Theodorsen's loads on the fin)."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from caudal import validation as v
from caudal.config.parse import case_from_dict
from caudal.errors import CaseError
from caudal.flow.coupled import FoilInertia
from caudal.flow.free_body import FreeBody, simulate_free_swimming
from caudal.flow.recoil import linear_recoil
from caudal.simulation import simulate
from caudal.simulation.free_swim import first_harmonic

ROOT = Path(__file__).resolve().parent.parent
DRIVE = {"torque_constant": 0.0234, "resistance": 2.18, "rotor_inertia": 1.08e-6,
         "friction_torque": 1.6e-3, "viscous_friction": 0.0, "gear_ratio": "optimal",
         "gear_efficiency": 0.7, "regeneration": 0.0, "supply_voltage": 24.0,
         "max_current": 11.0}
CASE: dict[str, Any] = {
    "fluid": {"speed": 1.0, "density": 998.0},
    "foil": {"chord": 0.0141, "span": 0.064, "planform": "rectangular", "thickness": 0.12,
             "pivot": 0.0, "mass": 0.026, "inertia": 2.8e-6, "x_cg": -0.009},
    "motion": {"frequency": 15.0, "h0": 0.0096, "theta0_deg": 30.0, "phase_deg": 90.0},
    "numerics": {"cycles": 4, "steps_per_cycle": 32},
    "physics": {"finite_span": "strip"},
    "robot": {"drag_area": 2.8e-4, "mass": 0.3, "battery_capacity": 10.0, "hotel_power": 0.5,
              "self_propelled": True, "free_swimming": True, "body_length": 0.255,
              "body_diameter": 0.057, "yaw_inertia": 1e-3, "joint_offset": 0.12,
              "lateral_drag_area": 0.015, "heading_period": 0.5},
    "drive": {"sway": DRIVE, "yaw": DRIVE},
}


def _case(**robot: Any) -> dict[str, Any]:
    data = copy.deepcopy(CASE)
    data["robot"].update(robot)
    return data


def test_linear_model_predicts_small_recoil() -> None:
    """The paper's foil at a tenth of its amplitudes on a light body: the march's sway and yaw
    recoil within 5 % of the linear oscillators driven by Theodorsen's loads."""
    base = v.paper_motion()
    motion = dataclasses.replace(base, h0=0.1 * base.h0, theta0=0.1 * base.theta0)
    period = 1 / motion.frequency
    body = FreeBody(mass=0.5, yaw_inertia=0.01, added_sway=0.3, added_yaw=0.005,
                    joint_offset=0.2, span=0.2, fin=FoilInertia(0.8221, 0.000537, 0.0),
                    heading_period=3 * period)
    res = simulate_free_swimming(v.make_foil(), motion, v.harmonic_settings(motion, 8, 48), body)
    win = res.time > res.time[-1] - period + 0.5 * (res.time[1] - res.time[0])
    sway, _ = first_harmonic(res.time[win], res.position.imag[win], motion.frequency)
    yaw, _ = first_harmonic(res.time[win], res.heading[win], motion.frequency)
    linear = linear_recoil(body, density=v.RHO, speed=float(np.mean(res.surge[win])),
                           chord=v.CHORD, pivot=1 / 3, frequency=motion.frequency,
                           heave=motion.h0, pitch=motion.theta0 * np.exp(1j * motion.phase))
    assert sway == pytest.approx(abs(linear.sway), rel=0.05)
    assert yaw == pytest.approx(abs(linear.yaw), rel=0.05)
    assert yaw > 0.05 * motion.theta0  # the recoil is not negligible here


@pytest.mark.parametrize(("change", "key"), [
    ({"physics": {"finite_span": "vortex_lattice"}}, "physics.finite_span"),
    ({"robot": {"self_propelled": False}}, "robot.free_swimming"),
    ({"robot": {"joint_offset": None}}, "robot.joint_offset"),
    ({"robot": {"body_diameter": None}}, "robot.body_diameter"),
    ({"robot": {"added_sway": 0.4}}, "robot.added_sway"),
    ({"robot": {"mass": 0.001}}, "robot.mass"),
    ({"robot": {"free_swimming": False}}, "robot.body_length"),
    ({"physics": {"finite_span": "strip", "viscous_drag": True}}, "physics.viscous_drag"),
])
def test_what_is_not_built_is_refused_naming_the_key(change: dict[str, Any], key: str) -> None:
    data = copy.deepcopy(CASE)
    for section, values in change.items():
        data.setdefault(section, {}).update(values)
        for name in [k for k, x in values.items() if x is None]:
            del data[section][name]
    with pytest.raises(CaseError) as info:
        case_from_dict(data)
    assert info.value.key == key, str(info.value)


def test_the_vortex_lattice_is_refused_naming_both_keys() -> None:
    """The vortex lattice with a free body: one clear refusal naming physics.finite_span and
    robot.free_swimming and the two fin models that are built, before any work."""
    data = copy.deepcopy(CASE)
    data["physics"] = {"finite_span": "vortex_lattice"}
    with pytest.raises(CaseError) as info:
        case_from_dict(data)
    text = str(info.value)
    assert info.value.key == "physics.finite_span"
    assert "robot.free_swimming" in text and '"strip"' in text and '"lifting_line"' in text
    assert "'vortex_lattice'" in text


@pytest.mark.parametrize("physics", [{"finite_span": "lifting_line"}, {}])
def test_the_lifting_line_is_taken_given_or_by_default(physics: dict[str, Any]) -> None:
    data = copy.deepcopy(CASE)
    data["physics"] = physics
    assert case_from_dict(data).physics.finite_span == "lifting_line"


def test_the_cli_refuses_a_vortex_lattice_free_swimmer(tmp_path: Path) -> None:
    path = tmp_path / "free.toml"
    text = (ROOT / "examples" / "robot_free.toml").read_text(encoding="utf-8").replace(
        'finite_span = "strip"', 'finite_span = "vortex_lattice"')
    path.write_text(text, encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "caudal", "run", str(path), "--out",
                           str(tmp_path / "out"), "--no-progress"], capture_output=True,
                          text=True, check=False)
    assert proc.returncode == 2, proc.stderr
    assert "physics.finite_span" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "robot.free_swimming" in proc.stderr


@pytest.mark.slow
def test_a_free_swimmer_through_simulate() -> None:
    """The summary's table is the body's time series' and agrees with the self-propelled
    search it starts from."""
    result = simulate(case_from_dict(_case()))
    table = result.summary()["free_swimming"]
    assert table["clamped_speed"] == result.self_propulsion["speed"]
    assert result.case.fluid.speed == pytest.approx(table["mean_speed"])
    series = result.timeseries()
    t, y = series["t"][0], series["body_y"][0]
    period = 1 / 15.0
    win = t > t[-1] - period + 0.5 * (t[1] - t[0])
    assert float(np.mean(series["body_surge"][0][win])) == pytest.approx(table["mean_speed"])
    assert first_harmonic(t[win], y[win], 15.0)[0] == pytest.approx(table["sway_recoil"],
                                                                     rel=1e-2)
    assert table["power"] > CASE["robot"]["hotel_power"]


@pytest.mark.slow
def test_a_body_that_cannot_recoil_swims_like_the_clamped_robot(tmp_path: Path) -> None:
    """Through the CLI: sway and yaw added mass 1e4 times the fin's (held by the heading
    controller), the surge free: the mean speed is the clamped self-propelled speed within 1 %,
    and the battery power with recoil the clamped body's at that speed within 1 % (0.12 %
    measured: the free march, started at the clamped speed, settles within the case's 4
    cycles). The clamped twin marches as many cycles as the free body: a free march run for 47
    cycles against a twin of 4 differed by 2.1 % (the yaw load's first harmonic 22 % larger on
    the short wake, its drive a parallel spring instead of a variable compliance, 11 % apart),
    against a twin of 47 by 0.3 % (the surge's 0.6 % oscillation and the two routes to the
    joints' loads)."""
    import tomli_w

    data = _case(added_sway=1e3, added_yaw=1e2, heading_period=0.5)
    del data["robot"]["body_diameter"]
    path = tmp_path / "rigid.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    proc = subprocess.run([sys.executable, "-m", "caudal", "run", str(path), "--out",
                           str(tmp_path / "out"), "--no-progress"], capture_output=True,
                          text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    table = summary["free_swimming"]
    assert table["mean_speed"] == pytest.approx(table["clamped_speed"], rel=0.01)
    assert table["power"] == pytest.approx(table["clamped_power"], rel=0.01)
    assert summary["numerics"]["cycles_run"] == table["cycles"]
    assert table["yaw_recoil"] < 1e-3 and math.isfinite(table["surge_amplitude"])
    assert summary["units"]["summary.json"]["free_swimming.mean_speed"] == "m/s"
    assert summary["units"]["timeseries.csv"]["body_surge"] == "m/s"


def test_the_clamped_twin_is_the_same_robot_without_its_free_body() -> None:
    from caudal.simulation.free_swim import clamped_case

    case = case_from_dict(_case())
    twin = clamped_case(case)
    assert twin.robot is not None and not twin.robot.free_swimming
    assert twin.robot.self_propelled and twin.robot.drag_area == case.robot.drag_area  # type: ignore[union-attr]
    assert twin.foil == case.foil and twin.motion == case.motion


def _cycles(means: list[float], spc: int = 8) -> Any:
    from types import SimpleNamespace

    return SimpleNamespace(surge=np.concatenate([[0.0], np.repeat(means, spc)]))


def test_the_speed_still_to_come_is_the_geometric_tail_or_the_surge_s_own() -> None:
    """Cycle means 1 - 0.01 q^k: what is left is the geometric series' tail; changes that
    shrink more slowly than the surge's own decay per cycle, exp(-T / tau), or not at all, take
    that decay, so that a drift at the noise's
    level (the design search's example point: 2e-5 m/s per cycle on 14.5 beats) is accepted
    and one the surge would carry beyond the tolerance is not."""
    from caudal.simulation.free_swim import SPEED_TOLERANCE, _speed_remaining

    q = 0.8
    means = [1.0 - 0.01 * q**k for k in range(5)]
    tail = 0.01 * q**4 / means[-1]  # the way still to go to the limit 1
    assert _speed_remaining(_cycles(means), 8, 14.5) == pytest.approx(tail, rel=1e-9)
    drift = [1.15573, 1.15575, 1.15577]
    r = math.exp(-1 / 14.5)
    assert _speed_remaining(_cycles(drift), 8, 14.5) == pytest.approx(
        2e-5 * r / (1 - r) / 1.15577, rel=1e-6)
    assert _speed_remaining(_cycles(drift), 8, 14.5) < SPEED_TOLERANCE
    assert _speed_remaining(_cycles([1.1, 1.101, 1.102]), 8, 14.5) > SPEED_TOLERANCE
    assert _speed_remaining(_cycles([1.1, 1.101, 1.103]), 8, math.inf) == math.inf
