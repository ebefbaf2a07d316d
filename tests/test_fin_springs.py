"""A fin's springs and drives are the whole fin's: the design on the whole fin's load against
the per-metre design of the same loads (a second route: stiffness and work times the span,
compliance over it, battery energy unchanged), and ``caudal spring`` on a fin's run folder."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import caudal
from caudal.cli import main
from caudal.config.motors import example_motor
from caudal.config.parse import case_from_dict
from caudal.drive import SCHEMES, JointDesign, design_joint, format_design

FAST = {"cycles": 3, "average_cycles": 1, "steps_per_cycle": 32}
MOTOR = {"torque_constant": 0.0234, "resistance": 2.18, "rotor_inertia": 1.08e-6,
         "friction_torque": 1.6e-3, "gear_efficiency": 0.7}
"""The example robot's maxon RE 25 + GP 26 A (examples/motor_yaw.toml), without its span."""
SPAN = 0.3
ROUND_OFF = 1e-9
"""The two routes differ by the order of the same floating-point operations."""
SEARCH = 1e-6
"""A battery search's optimum (gear ratio, a scheduled scheme's fall-back) is found to its
tolerance, not to round-off, when its variables are scaled."""


def _scaled(per_metre: JointDesign, fin: JointDesign, span: float) -> None:
    """``fin`` is ``per_metre`` for a fin of ``span``: works, loads and stiffnesses times the
    span, compliances over it, the battery's energies (the whole span's already) unchanged."""
    assert fin.whole_fin and not per_metre.whole_fin
    close = {"rel": ROUND_OFF, "abs": 1e-15}
    assert fin.compliance_opt * span == pytest.approx(per_metre.compliance_opt, **close)
    for name in ("compliance_constant", "compliance_direct"):  # minimisers, found to SEARCH
        assert getattr(fin, name) * span == pytest.approx(getattr(per_metre, name), rel=SEARCH)
    for name in ("stiffness_opt", "stiffness_rms", "stiffness_constant"):
        assert getattr(fin.springs, name) / span == pytest.approx(
            getattr(per_metre.springs, name), **close)
    assert fin.foil_work / span == pytest.approx(per_metre.foil_work, **close)
    np.testing.assert_allclose(fin.load / span, per_metre.load, rtol=ROUND_OFF,
                               atol=ROUND_OFF * np.max(np.abs(per_metre.load)))
    for name in SCHEMES:  # the rigid drive in closed form; the springs by searches
        f, p = fin.scheme(name), per_metre.scheme(name)
        rel = ROUND_OFF if name == "rigid" else SEARCH
        for part in ("positive_work", "negative_work", "net_work", "cost", "rms_load"):
            assert getattr(f, part) / span == pytest.approx(
                getattr(p, part), rel=rel, abs=rel * per_metre.rigid.positive_work), (name, part)
    assert fin.best.scheme == per_metre.best.scheme
    if per_metre.electrical is None:
        return
    assert fin.electrical is not None and fin.motor == per_metre.motor
    for name in SCHEMES:
        f_e, p_e = fin.electrical[name], per_metre.electrical[name]
        assert f_e.energy.energy == pytest.approx(p_e.energy.energy, rel=SEARCH), name
        assert f_e.energy.mechanical == pytest.approx(p_e.energy.mechanical, rel=SEARCH), name
        if p_e.stiffness:
            assert f_e.stiffness / span == pytest.approx(p_e.stiffness, rel=SEARCH), name
        if p_e.compliance:
            assert f_e.compliance * span == pytest.approx(p_e.compliance, rel=SEARCH), name


def test_the_whole_fins_design_is_the_per_metre_design_scaled_by_the_span() -> None:
    """On a load with a stiff and a damping part (a positive parallel spring saves work)."""
    t = np.linspace(0.0, 1.25, 257)
    w = 2 * np.pi / 1.25
    theta = 0.4 * np.cos(w * t)
    per_metre = -0.03 * theta + 0.004 * np.sin(w * t) + 0.002 * np.cos(2 * w * t + 0.3)
    motor = example_motor("yaw")  # span 0.6 m
    two_d = design_joint(t, theta, per_metre, dof="rotational", motor=motor, speed=0.4)
    fin = design_joint(t, theta, motor.span * per_metre, dof="rotational", motor=motor,
                       speed=0.4, whole_fin=True)
    assert two_d.springs.stiffness_constant > 0  # the parallel spring is tested, not just 0
    _scaled(two_d, fin, motor.span)
    assert fin.units["k"] == "N m/rad" and two_d.units["k"] == "N m/rad per m"
    assert "0.6 m of span times the per-metre load" in format_design(two_d)
    assert "the joint carries the whole fin's load" in format_design(fin)


@pytest.fixture(scope="module")
def strip_and_section() -> tuple[caudal.Result, caudal.Result]:
    """A rectangular fin of the paper's section as strips side by side (its loads the 2-D
    section's times the span) and the 2-D section, both joints on the same motors."""
    drive = {"sway": MOTOR, "yaw": MOTOR}
    fin = caudal.run(case_from_dict({"numerics": FAST, "foil": {"span": SPAN},
                                     "physics": {"finite_span": "strip"}, "drive": drive}))
    two_d = caudal.run(case_from_dict({"numerics": FAST, "drive": {
        joint: {**motor, "span": SPAN} for joint, motor in drive.items()}}))
    return fin, two_d


def test_a_fins_run_designs_its_joints_for_the_whole_fin(strip_and_section: tuple) -> None:
    fin, two_d = strip_and_section
    assert fin.whole_fin and not two_d.whole_fin
    for joint in ("lateral", "rotational"):
        _scaled(getattr(two_d, joint), getattr(fin, joint), SPAN)
    # the motors' time series carry the whole fin's load once (the fin's is the section's)
    fin_series, series = fin.simulation.timeseries(), two_d.simulation.timeseries()
    for name in ("I_al_rigid", "V_al_rigid", "P_bl_rigid", "I_ar_rigid", "P_br_rigid",
                 "h_a", "theta_a"):
        np.testing.assert_allclose(fin_series[name][0], series[name][0], rtol=1e-9,
                                   atol=1e-12 * np.max(np.abs(series[name][0])), err_msg=name)
    assert math.isclose(float(fin.battery_power), float(two_d.battery_power), rel_tol=SEARCH)
    design = fin.rotational  # its battery power over the cycle sums to its battery energy
    t, power = design.battery_power("rigid")
    assert float(np.sum(power)) * (t[1] - t[0]) == pytest.approx(
        design.electrical["rigid"].energy.energy, rel=1e-12)
    units = fin.simulation.cycle_signals()
    assert units["rotational_load"][1] == "N m" and units["lateral_rigid_power"][1] == "W"
    note = fin.notes[-1]
    assert "the spring and drive designs are the whole fin's" in note


@pytest.fixture(scope="module")
def fin_folder(tmp_path_factory: pytest.TempPathFactory) -> tuple[caudal.Result, Path]:
    """The example robot's fin (lifting line, elliptic, span 0.064 m) at a prescribed speed."""
    result = caudal.run("examples/robot.toml", **FAST, **{"robot.self_propelled": False})
    return result, result.write(tmp_path_factory.mktemp("fin") / "run", plots=False)


def _spring_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    assert main(["spring", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_caudal_spring_on_a_fins_run_folder_gives_the_whole_fins_design(
        fin_folder: tuple, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    result, folder = fin_folder
    summary = json.loads((folder / "summary.json").read_text())
    out = _spring_json(capsys, str(folder), "--dof", "rotational")
    assert out["whole_fin"] is True
    units = out["units"]
    assert units["parallel.stiffness"] == "N m/rad"
    assert units["compliance_opt"] == "rad/(N m)"
    assert units["rigid.positive_work"] == "J"
    in_run = {k.removeprefix("rotational."): v for k, v in
              summary["units"]["summary.json"].items() if k.startswith("rotational.")}
    common = set(units) & set(in_run)
    assert len(common) > 50 and {k: units[k] for k in common} == {k: in_run[k] for k in common}
    run_design = summary["rotational"]
    for name in ("compliance_opt", "stiffness_opt"):
        assert out[name] == pytest.approx(run_design[name], rel=1e-9)
    assert out["rigid"]["positive_work"] == pytest.approx(run_design["rigid"]["positive_work"],
                                                          rel=1e-9)
    # with the fin's motor (span 0.064 m), the run's own battery energy
    motor = tmp_path / "motor.toml"
    motor.write_text("".join(f"{k} = {v!r}\n" for k, v in {**MOTOR, "span": 0.064}.items()))
    priced = _spring_json(capsys, str(folder), "--dof", "rotational", "--motor", str(motor))
    assert priced["best"]["energy"] == pytest.approx(run_design["best"]["energy"], rel=1e-9)
    assert priced["best"]["energy"] == pytest.approx(
        result.rotational.best.energy, rel=1e-9)
    # a motor of another span would price a fin that was not run
    motor.write_text("".join(f"{k} = {v!r}\n" for k, v in {**MOTOR, "span": 0.6}.items()))
    assert main(["spring", str(folder), "--dof", "rotational", "--motor", str(motor)]) == 2
    assert "is a fin of span 0.064 m" in capsys.readouterr().err


def test_caudal_spring_prints_the_whole_fins_units(fin_folder: tuple,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    _, folder = fin_folder
    assert main(["spring", str(folder), "--dof", "rotational"]) == 0
    text = capsys.readouterr().out
    assert "rad/(N m)" in text and "k in N m/rad (the whole fin)" in text
    assert "N m/m" not in text and "per m" not in text
    # the fin's timeseries.csv alone: its loads are the whole fin's, the folder knows the fin
    assert main(["spring", str(folder / "timeseries.csv"), "--dof", "rotational"]) == 2
    err = capsys.readouterr().err
    assert "is in 'N m', not caudal's 'N m/m'" in err and "give its run folder" in err
