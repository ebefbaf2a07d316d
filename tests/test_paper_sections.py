"""The study's sections on energy savings and on the experiment: second routes to their numbers."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from caudal.config.parse import case_from_dict
from caudal.drive import SCHEMES
from caudal.paper.measured import QUANTITIES, drag_shift, experiment_section, tables
from caudal.paper.readings import LoadHistory, evaluate_readings, mass_study
from caudal.paper.savings import drive_savings, savings_section
from caudal.paper.span import battery_power
from caudal.simulation import simulate

NUMERICS = {"cycles": 3, "steps_per_cycle": 64, "average_cycles": 1}


def columns(result) -> dict[str, np.ndarray]:
    return {name: values for name, (values, _unit) in result.timeseries().items()}


@pytest.fixture(scope="module")
def inviscid():
    return simulate(case_from_dict({"numerics": NUMERICS}))


def test_drag_post_process_equals_a_run_with_drag(inviscid) -> None:
    with_drag = simulate(case_from_dict({"numerics": NUMERICS,
                                         "physics": {"viscous_drag": True}}))
    d_ct, d_cp = drag_shift(columns(inviscid), inviscid.summary())
    assert d_ct < 0 < d_cp  # drag lowers the thrust and costs power
    assert inviscid.metrics.C_T + d_ct == pytest.approx(with_drag.metrics.C_T, rel=1e-6)
    assert inviscid.metrics.C_P + d_cp == pytest.approx(with_drag.metrics.C_P, rel=1e-6)


def test_experiment_section_tables_and_rms(inviscid) -> None:
    st = np.array([0.2, 0.3])
    table = xr.Dataset({"C_T": ("St_TE", [0.3, 0.45]), "C_P": ("St_TE", [0.4, 0.6]),
                        "efficiency": ("St_TE", [0.75, 0.75])}, coords={"St_TE": st})
    drag = {0.3: (-0.02, 0.01), 0.2: (-0.02, 0.01)}  # nominal St_TE keys, in any order
    found = tables(table, drag)
    assert set(found) == set(QUANTITIES)
    ct = found["C_T"]
    assert np.allclose(ct.columns["+drag"], [0.28, 0.43])
    assert np.all(np.isfinite(ct.experiment)) and np.all(np.isfinite(ct.model))
    expected = np.sqrt(np.mean(((ct.columns["inviscid"] - ct.experiment) / ct.experiment) ** 2))
    assert ct.rms_against_experiment("inviscid") == pytest.approx(expected)
    text = "\n".join(experiment_section(table, drag))
    assert "| +drag | Anderson's experiment |" in text and "St_TE" in text


def test_savings_negative_stiffness_never_saves_less(inviscid) -> None:
    hist = LoadHistory.from_columns(columns(inviscid), inviscid.case.motion.period)
    found = drive_savings(hist, speed=0.4)
    for dof in ("lateral", "rotational"):
        ordinary, negative = found[dof]["ordinary"], found[dof]["negative"]
        assert set(ordinary["battery"]) == set(SCHEMES)
        for scheme in ("parallel", "parallel_variable", "series_parallel"):
            # admitting k < 0 widens the search: never a smaller saving
            assert negative["mechanical"][scheme] >= ordinary["mechanical"][scheme] - 1e-9
        for basis in ("mechanical", "battery"):
            assert ordinary[basis]["rigid"] == pytest.approx(0.0, abs=1e-12)
    text = "\n".join(savings_section({0.3: found}))
    assert "## What does save energy" in text and "fig_savings.png" in text


def test_mass_study_reads_its_factor_one_from_the_baseline(inviscid) -> None:
    """The mass factor 1 is the baseline reading: passed in, it is not designed again, and the
    numbers are those designed afresh."""
    hist = LoadHistory.from_columns(columns(inviscid), inviscid.case.motion.period)
    baseline = evaluate_readings(hist)["baseline"]
    shared = mass_study(hist, (1.0, 2.0), baseline=baseline)
    assert repr(shared) == repr(mass_study(hist, (1.0, 2.0)))
    assert shared[1.0]["lateral_compliance_opt"] == baseline["lateral"]["compliance_opt"]


def test_span_battery_power_is_the_rigid_drives(inviscid) -> None:
    """The fins' battery power: both rigid drives of design_joint with the example motors."""
    import dataclasses

    from caudal.config.motors import example_motor
    from caudal.drive import actuator_load, design_joint

    hist = LoadHistory.from_columns(columns(inviscid), inviscid.case.motion.period)
    loads = {"lateral": (hist.heave, actuator_load(hist.inertial_force, hist.force_y)),
             "rotational": (hist.pitch, actuator_load(hist.inertial_moment, hist.moment))}
    energy = 0.0
    for dof, joint in (("lateral", "sway"), ("rotational", "yaw")):
        motor = dataclasses.replace(example_motor(joint), span=0.2)
        design = design_joint(hist.time, *loads[dof], dof=dof, period=hist.period, motor=motor)
        assert design.electrical is not None
        energy += float(design.electrical["rigid"].energy.energy)
    assert battery_power(hist, 0.2, per_metre=True) == energy / hist.period
