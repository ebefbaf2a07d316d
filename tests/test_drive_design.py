"""design_joint output: the JSON contract, the text report, options and phase averaging; its
stages (design_series, complete_design) and the rigid drive priced alone."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from caudal.config.motors import example_motor
from caudal.drive import (
    JointDesign,
    complete_design,
    design_joint,
    design_series,
    format_design,
    rigid_battery_energy,
)

PERIOD = 0.9
OMEGA = 2 * np.pi / PERIOD
SCHEME_KEYS = {"positive_work", "negative_work", "net_work", "tuning_work", "saved_fraction",
               "rms_load"}
ALL_SCHEMES = ("rigid", "constant", "variable", "optimal", "parallel", "parallel_variable",
               "series_parallel", "series_parallel_variable")


def signals(n_cycles: int, n: int = 128) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.linspace(0.0, n_cycles * PERIOD, n_cycles * n + 1)
    x = 0.3 * np.cos(OMEGA * t)  # a yaw angle [rad]
    f = -0.002 * OMEGA**2 * x - 0.01 * OMEGA * 0.3 * np.sin(OMEGA * t)
    return t, x, f + 0.004 * np.cos(3 * OMEGA * t + 0.5)


@pytest.fixture(scope="module")
def design() -> JointDesign:
    return design_joint(*signals(2), dof="rotational")


def test_to_dict_has_exactly_the_documented_keys(design: JointDesign) -> None:
    out = design.to_dict()
    assert set(out) == {"compliance_opt", "feasible", *ALL_SCHEMES, "stiffness_opt",
                        "stiffness_rms", "parallel_feasible", "best"}
    for name in ("rigid", "constant", "variable", "optimal", "parallel_variable",
                 "series_parallel_variable"):
        assert set(out[name]) == SCHEME_KEYS
    assert set(out["parallel"]) == SCHEME_KEYS | {"stiffness"}
    assert set(out["series_parallel"]) == SCHEME_KEYS | {"stiffness", "compliance"}
    assert set(out["best"]) == {"scheme", "basis", "energy", "cost", "saved_fraction",
                                "gear_ratio", "scheme_index", "min_saving", "passed_up",
                                "passed_up_saving", "gear_ratio_at_bound", "power"}
    assert out["best"]["basis"] == "mechanical" and out["best"]["scheme"] in ALL_SCHEMES
    text = json.dumps(out, allow_nan=False)
    assert json.loads(text)["feasible"] is design.feasible


def test_signals_for_plotting(design: JointDesign) -> None:
    n = design.time.size - 1
    assert design.time[-1] - design.time[0] == pytest.approx(PERIOD)
    assert design.time_mid.shape == (n,)
    for name in ("rigid", "constant", "variable", "optimal"):
        s = design.scheme(name)
        assert s.actuator_power.shape == s.tuning_power.shape == (n,)
        assert s.compliance.shape == s.deflection.shape == (n + 1,)
        # the mean power times the period is the net work
        assert np.mean(s.actuator_power) * PERIOD == pytest.approx(s.net_work, rel=1e-12)
    assert design.load_harmonics.amplitude.size == 11
    assert design.load_harmonics.higher_harmonic_share > 0.0


def test_one_series_stage_gives_each_bounds_design_exactly() -> None:
    """design_joint is complete_design of design_series: a series stage shared by two stiffness
    bounds gives each the numbers design_joint gives it, to the last bit."""
    t, x, f = signals(2)
    motor = example_motor("yaw")
    series = design_series(t, x, f, dof="rotational", period=PERIOD)
    for k_min in (0.0, -math.inf):
        alone = design_joint(t, x, f, dof="rotational", period=PERIOD, stiffness_min=k_min,
                             motor=motor, speed=0.4)
        shared = complete_design(series, stiffness_min=k_min, motor=motor, speed=0.4)
        assert json.dumps(shared.to_dict()) == json.dumps(alone.to_dict())
        assert shared.compliance_direct == alone.compliance_direct
        assert shared.power_oscillation == alone.power_oscillation
    assert series.feasible is alone.feasible
    assert series.savable_fraction == alone.savable_fraction


@pytest.mark.parametrize("whole_fin", [False, True])
def test_rigid_drive_priced_alone_is_the_designs(whole_fin: bool) -> None:
    """rigid_battery_energy gives the rigid drive of design_joint(..., motor=...) exactly."""
    t, x, f = signals(2)
    motor = example_motor("yaw")
    design = design_joint(t, x, f, dof="rotational", motor=motor, speed=0.4,
                          whole_fin=whole_fin)
    assert design.electrical is not None
    rigid = rigid_battery_energy(t, x, f, motor=motor, speed=0.4, whole_fin=whole_fin)
    assert rigid.to_dict() == design.electrical["rigid"].to_dict()
    assert rigid.energy.energy == design.electrical["rigid"].energy.energy > 0.0
    with pytest.raises(ValueError, match="lp_points"):
        rigid_battery_energy(t, x, f, motor=motor, lp_points=4)


def test_format_design_reports_units_and_numbers(design: JointDesign) -> None:
    text = format_design(design)
    assert "rotational joint" in text and "rad/(N m/m)" in text
    assert f"{design.compliance_opt:.6g}" in text
    for name in ALL_SCHEMES:
        assert f"\n  {name} " in text
    assert "saves -" not in text
    assert not text.endswith("\n")


def test_phase_averaging_of_identical_cycles_changes_nothing(design: JointDesign) -> None:
    one = design_joint(*signals(1), dof="rotational")
    assert one.compliance_opt == pytest.approx(design.compliance_opt, rel=1e-12)
    for name in ("rigid", "constant", "variable", "optimal"):
        a, b = one.scheme(name), design.scheme(name)
        assert a.positive_work == pytest.approx(b.positive_work, rel=1e-6)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"dof": "twist"}, "dof"),
        ({"tuning_cost": "cheap"}, "tuning_cost"),
        ({"compliance_min": -1.0}, "compliance bounds"),
        ({"compliance_min": 2.0, "compliance_max": 1.0}, "compliance bounds"),
        ({"lp_points": 4}, "lp_points"),
    ],
)
def test_bad_options(options: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        design_joint(*signals(1), **options)  # type: ignore[arg-type]
