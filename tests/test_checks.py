"""A run is valid or it says so: the run checks (caudal.checks), efficiency only for a propulsor,
joints that do not move, and the Python API's argument types (issue 12)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import caudal
from caudal.cli import main
from caudal.config.load import load_case
from caudal.config.model import Case
from caudal.drive import design_joint
from caudal.errors import CaseError, DivergenceError
from caudal.flow import checks as flow_checks
from caudal.flow.solver import simulate_flow
from caudal.simulation import checks, simulate
from caudal.simulation.build import build_foil, build_settings
from caudal.simulation.metrics import efficiency

SHORT = ["numerics.cycles=2", "numerics.steps_per_cycle=20", "numerics.average_cycles=1"]
COARSE = ["numerics.cycles=3", "numerics.steps_per_cycle=64", "numerics.average_cycles=1"]


def bypass(case: Case, **numerics: float) -> Case:
    """A case with numerics the schema refuses (to exercise the run checks themselves)."""
    return dataclasses.replace(case, numerics=dataclasses.replace(case.numerics, **numerics))


def observed(case: Case):
    foil, settings = build_foil(case), build_settings(case)
    recorder = checks.recorder_for(case, foil, settings)
    flow = simulate_flow(foil, case.motion, settings, observer=recorder)
    return flow, recorder


# ---------------------------------------------------------------------------------------------
# valid runs pass with margin
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("overrides", [[], ["motion.st_te=0.1"], ["motion.st_te=0.5"],
                                       ["foil.thickness=0"]])
def test_valid_runs_pass_every_check_with_margin(overrides: list[str]) -> None:
    case = load_case(None, [*COARSE, *overrides])
    result = simulate(case)
    assert set(result.checks) == set(checks.TOLERANCES)
    for name, value in result.checks.items():
        assert value < checks.TOLERANCES[name] / 3, (name, value)
    # Kutta and Kelvin hold to round-off: they are exact properties of the method
    assert result.checks["kutta"] < 1e-12 and result.checks["kelvin"] < 1e-12


def test_default_case_checks_are_tight_and_summarised() -> None:
    case = load_case()
    result = simulate(case)
    # impulse and pressure routes agree to the step's accuracy (docs/validation.md: 0.9 % RMS)
    assert result.checks["impulse_pressure"] < 0.02
    assert result.checks["periodicity"] < 0.01
    assert result.summary()["checks"] == result.checks


# ---------------------------------------------------------------------------------------------
# the reproductions of issue 12 are refused (schema) and, bypassing the schema, flagged (checks)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("overrides", "key"), [
    (["numerics.core_radius=1e-12", "numerics.release_fraction=1e-12"], "numerics.core_radius"),
    (["numerics.release_fraction=1e-6"], "numerics.release_fraction"),
])
def test_reproductions_are_refused_by_the_documented_ranges(overrides: list[str],
                                                           key: str) -> None:
    with pytest.raises(CaseError) as info:
        load_case(None, [*SHORT, *overrides])
    assert info.value.key == key


@pytest.mark.parametrize("numerics", [{"release_fraction": 1e-6},
                                      {"release_fraction": 1e-12, "core_radius": 1e-12}])
def test_reproductions_fail_the_vortex_speed_check(numerics: dict[str, float]) -> None:
    case = bypass(load_case(None, SHORT), **numerics)
    with pytest.raises(DivergenceError, match=r"vortex_speed = [0-9.e+]+ > 50"):
        simulate(case)


def test_cli_exit_3_names_the_check_and_writes_nothing(tmp_path: Path, capsys,
                                                       monkeypatch) -> None:
    monkeypatch.setitem(checks.TOLERANCES, "vortex_speed", 1e-3)  # any real run exceeds it
    out = tmp_path / "run"
    argv = ["run", "--out", str(out), "--no-progress", *[a for s in SHORT for a in ("--set", s)]]
    assert main(argv) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "vortex_speed" in err[0] and "> 0.001" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_each_check_detects_the_fault_it_is_for() -> None:
    case = load_case(None, ["numerics.cycles=3", "numerics.steps_per_cycle=32",
                            "numerics.average_cycles=1"])
    flow, rec = observed(case)
    density, spc = case.fluid.density, case.numerics.steps_per_cycle
    good = flow_checks.flow_checks(rec, flow, density, spc)
    # circulation lost by the bookkeeping: 1 % of every shed vortex
    lost = dataclasses.replace(flow, shed_gamma=1.01 * flow.shed_gamma)
    assert flow_checks.flow_checks(rec, lost, density, spc).kelvin > 1e3 * checks.TOLERANCES[
        "kelvin"]
    # loads that do not follow from the pressure: a side force off by four times its RMS
    rms = np.sqrt(np.mean(flow.force_x**2 + flow.force_y**2))
    wrong = dataclasses.replace(flow, force_y=flow.force_y + 4.0 * rms)
    tol = checks.TOLERANCES
    assert flow_checks.flow_checks(rec, wrong, density, spc).impulse_pressure > tol[
        "impulse_pressure"]
    # a last cycle that differs from the one before
    drift = dataclasses.replace(flow, force_x=flow.force_x + 2.0 * np.abs(flow.force_y).max()
                                * (flow.time > flow.time[-1] - 1.0 / case.motion.frequency))
    assert flow_checks.flow_checks(rec, drift, density, spc).periodicity > tol["periodicity"]
    assert good.kelvin < 1e-12 and good.periodicity < tol["periodicity"]
    assert good.impulse_pressure < tol["impulse_pressure"]


# ---------------------------------------------------------------------------------------------
# issue 22: an efficiency above 1 and an unresolved wake at exit 0
# ---------------------------------------------------------------------------------------------


def test_an_efficiency_above_one_is_refused() -> None:
    """Issue 22, severe 3: h* = 1e4 (a sweep of 1 km at 6e-5 Hz, the quasi-steady limit where
    the efficiency tends to 1) gave efficiency 1.0002 at exit 0; the step's error (8e-4 at 128
    steps per cycle, 2e-4 at 256, 2e-5 at 512) exceeds the energy the wake takes."""
    with pytest.raises(DivergenceError, match=r"power_balance = [0-9.e-]+ > 0\b"):
        simulate(load_case(None, ["motion.h_star=1e4"]))


def test_the_power_balance_flags_energy_from_nowhere() -> None:
    case = load_case(None, COARSE)
    flow, rec = observed(case)
    good = checks.power_balance(case, flow)
    assert good < 0  # the wake takes 27 % of the power at St_TE = 0.3
    u = case.fluid.speed
    # thrust that does more work than the foil puts in: T U = 1.01 P at every instant
    p = -(flow.force_y * flow.heave_velocity + flow.moment * flow.pitch_velocity)
    made = dataclasses.replace(flow, force_x=1.01 * p / u)
    assert checks.power_balance(case, made) > 0
    with pytest.raises(DivergenceError, match="power_balance"):
        checks.check_flow(case, made, rec)
    # a foil at rest: no power flows, nothing to balance
    still = load_case(None, [*COARSE, "motion.h_star=0", "motion.theta0_deg=0",
                             "motion.frequency=1"])
    assert math.isnan(checks.power_balance(still, observed(still)[0]))


@pytest.mark.parametrize("numerics", [
    ["numerics.steps_per_cycle=64"],  # default core and release: C_T 5.5, 6.1, 7.3 at 64-512
    ["numerics.core_radius=1e-4", "numerics.release_fraction=0.1", "numerics.cycles=3",
     "numerics.steps_per_cycle=64", "numerics.average_cycles=1"],  # C_T 1.15
])
def test_an_unresolved_wake_at_st_te_2_is_refused(numerics: list[str]) -> None:
    """Issue 22, severe 7: St_TE = 2 with core 1e-4 and release 0.1 passed every check; its C_T
    moves by a factor 4 with the step and the release fraction, and its loads are not the mirror
    image of themselves half a cycle later, as the symmetric motion's are.

    The cases at 256 steps per cycle are not here: their symmetry residuals (the issue's 0.12
    on the Python march and 0.027 on the compiled one; 0.18 and 0.083 with the default core
    and release) are round-off amplified by a wake this unresolved, so whether the check
    refuses them is chance (docs/case-file.md, Run checks)."""
    case = load_case(None, ["motion.st_te=2", *numerics])
    with pytest.raises(DivergenceError, match=r"symmetry = 0\.[12][0-9]* > 0\.1"):
        simulate(case)


def test_the_symmetry_check_sees_loads_that_are_not_mirrored() -> None:
    case = load_case(None, COARSE)
    flow, rec = observed(case)
    spc = case.numerics.steps_per_cycle
    assert flow_checks.symmetry_error(flow, spc) < 0.02  # 3 cycles: the start is near
    rms = np.sqrt(np.mean(flow.force_x**2 + flow.force_y**2))
    lopsided = dataclasses.replace(flow, force_y=flow.force_y + 0.2 * rms)  # a mean side force
    assert flow_checks.symmetry_error(lopsided, spc) > checks.TOLERANCES["symmetry"]
    assert math.isnan(flow_checks.symmetry_error(flow, spc + 0.5))  # not whole steps per cycle
    x = np.cos(2 * np.pi * np.arange(7) / 7)  # an odd number of samples: exact as well
    np.testing.assert_allclose(flow_checks.half_cycle_shift(x), -x, atol=1e-12)


def test_kutta_residual_is_zero_after_shedding_and_not_otherwise() -> None:
    case = load_case(None, SHORT)
    states = []
    foil, settings = build_foil(case), build_settings(case)
    simulate_flow(foil, case.motion, settings,
                              observer=lambda i, pose, z, g, le: states.append((pose, z, g.copy())))
    pose, zeta, gamma = states[-1]
    assert flow_checks.kutta_residual(foil, zeta, gamma, pose) < 1e-12
    gamma[-1] *= 1.5  # the newest vortex no longer has the Kutta strength
    assert flow_checks.kutta_residual(foil, zeta, gamma, pose) > 1e-3


def test_periodicity_needs_three_cycles() -> None:
    flow, rec = observed(load_case(None, SHORT))
    assert math.isnan(flow_checks.periodicity_error(flow, 20.0))


def test_sample_steps_lie_in_the_last_cycle() -> None:
    steps = flow_checks.sample_steps(1536, 256.0)
    assert len(steps) == flow_checks.PRESSURE_SAMPLES
    assert min(steps) >= 1536 - 256 and max(steps) <= 1535
    assert flow_checks.sample_steps(1, None) == ()


# ---------------------------------------------------------------------------------------------
# efficiency only for a propulsor
# ---------------------------------------------------------------------------------------------


def test_efficiency_is_defined_only_for_a_propulsor() -> None:
    assert efficiency(0.4, 0.5) == pytest.approx(0.8)
    for c_t, c_p in ((-2.31, -0.76), (-0.1, 0.5), (0.2, -0.3), (0.0, 0.5)):
        assert math.isnan(efficiency(c_t, c_p))


def test_near_broadside_yaw_reports_no_efficiency_with_a_note(tmp_path: Path) -> None:
    result = simulate(load_case(None, [*SHORT, "motion.theta0_deg=89.999"]))
    assert result.metrics.C_T < 0  # drag: the foil moves nearly broadside
    assert math.isnan(result.metrics.efficiency)
    assert any("not a propulsor" in note for note in result.notes)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--no-progress", "--set", "motion.theta0_deg=89.999",
                 *[a for s in SHORT for a in ("--set", s)]]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["efficiency"] is None and "not a propulsor" in summary["notes"][0]


# ---------------------------------------------------------------------------------------------
# joints that do not move
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("override", "still", "moving"), [
    ("motion.theta0_deg=0", "rotational", "lateral"),
    ("motion.h_star=0", "lateral", "rotational"),
])
def test_a_joint_that_does_not_move_has_no_design_and_the_run_goes_on(
        override: str, still: str, moving: str, tmp_path: Path) -> None:
    case = load_case(None, [*SHORT, override])
    result = simulate(case)
    assert getattr(result, still) is None
    assert any(f"{still} joint does not move" in n for n in result.notes)
    # the moving joint's design is the one computed from its own load history
    design = getattr(result, moving)
    x = result.flow.heave if moving == "lateral" else result.flow.pitch
    load = result.actuator_force if moving == "lateral" else result.actuator_moment
    k = result.flow.time >= result.flow.time[-1] - case.motion.period * (1 + 1e-9)
    direct = design_joint(result.flow.time[k], x[k], load[k], dof=moving,
                          tuning_cost="stored_energy")
    assert design.compliance_opt == pytest.approx(direct.compliance_opt, rel=1e-12)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--no-progress", "--set", override,
                 *[a for s in SHORT for a in ("--set", s)]]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert still not in summary and moving in summary


def test_a_huge_phase_is_reduced_exactly_modulo_360() -> None:
    huge = simulate(load_case(None, [*SHORT, "motion.phase_deg=1e300"]))
    same = simulate(load_case(None, [*SHORT, f"motion.phase_deg={math.fmod(1e300, 360.0)!r}"]))
    assert huge.metrics.C_T == same.metrics.C_T
    assert huge.lateral is not None and huge.rotational is not None


# ---------------------------------------------------------------------------------------------
# Python API: arguments of the wrong type
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("call", "message"), [
    (lambda: caudal.simulate(None), "takes a caudal.config.Case as case, got NoneType"),
    (lambda: caudal.simulate("x.toml"), "caudal.load_case"),
    (lambda: caudal.simulate(load_case(), progress=3), "progress must be callable"),
    (lambda: caudal.load_case(123), "path must be a str"),
    (lambda: caudal.load_case(overrides="fluid.speed=1"), r"overrides=\['fluid.speed=1'\]"),
    (lambda: caudal.load_case(overrides=[1.5]), "must be strings"),
    (lambda: caudal.load_case(overrides=5), "got int"),
])
def test_wrong_argument_types_raise_type_error(call, message: str) -> None:
    with pytest.raises(TypeError, match=message):
        call()
