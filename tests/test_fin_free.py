"""Free joints on a fin of finite span (caudal.flow.coupled_span, caudal.simulation.free_fin).

Checked against independent truths: the energy balance of the whole fin (the joint equations'
work, integrated apart from the marching), the prescribed lifting line (a very stiff series
spring to an actuator follows the actuator), and the 2-D free joint (a fin of aspect ratio 1000).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.errors import CaseError
from caudal.simulation import simulate
from caudal.simulation.build import span_inputs
from caudal.simulation.free_fin import fin_coupled_settings, fin_energy, simulate_free_fin

TAPERED = {"chord": 0.07, "span": 0.14, "planform": "tapered", "taper": 0.5,
           "mass": 0.05, "inertia": 2e-5, "pivot": 0.0}  # AR 2.67
NUMERICS = {"cycles": 5, "steps_per_cycle": 64, "span_stations": 2}


def _case(foil: dict[str, Any], motion: dict[str, Any], joints: dict[str, Any] | None = None,
          **more: Any) -> Any:
    data: dict[str, Any] = {"foil": foil, "fluid": {"speed": 0.5},
                            "motion": {"frequency": 2.0, **motion}, "numerics": NUMERICS, **more}
    if joints is not None:
        data["joints"] = joints
    return case_from_dict(data)


def test_free_yaw_on_a_tapered_fin_closes_the_whole_fin_energy_balance() -> None:
    yaw = {"mode": "free", "parallel_stiffness": 0.5, "damping": 0.005,
           "series_stiffness": 2.0, "actuator_amplitude_deg": 8.0, "actuator_phase_deg": 90.0}
    case = _case(TAPERED, {"h0": 0.01}, {"yaw": yaw})
    assert 2.0 < case.foil.planform_of().aspect_ratio < 3.0
    _, flow, _, summary = simulate_free_fin(case)
    assert summary["realised"]["theta_amplitude_deg"] > 3.0  # the joint moves
    # the energy terms again, from the marching's records, by the trapezoidal rule
    from caudal.flow.coupled_span import simulate_span_coupled
    inputs = span_inputs(case)
    coupled = fin_coupled_settings(case)
    t = inputs.settings[0].time_step * np.arange(inputs.settings[0].n_steps + 1)
    res = simulate_span_coupled(inputs.foils, inputs.planform, inputs.span,
                                case.motion.state(t), inputs.settings, coupled)
    terms = fin_energy(res, coupled, case.motion.period)
    assert terms["water"] != 0 and terms["actuator"] > 0 and terms["damper"] > 0
    assert abs(terms["balance"]) < 0.005 * terms["absolute"]
    assert summary["free_joints"]["energy_balance"] == pytest.approx(
        abs(terms["balance"]) / terms["absolute"], rel=1e-9)
    # the actuator's mean power in the summary is the whole fin's: its work over the cycle
    assert summary["free_joints"]["yaw"]["actuator_work_per_cycle"] == pytest.approx(
        terms["actuator"], rel=0.02)
    assert np.allclose(flow.pitch, res.span.flow.pitch)


def test_a_very_stiff_free_yaw_reproduces_the_prescribed_thrust() -> None:
    motion = {"h0": 0.01, "theta0_deg": 10.0, "phase_deg": 90.0}
    prescribed = simulate(_case(TAPERED, motion))
    yaw = {"mode": "free", "series_stiffness": 2e4, "actuator_amplitude_deg": 10.0,
           "actuator_phase_deg": 90.0}
    free = simulate(_case(TAPERED, {"h0": 0.01}, {"yaw": yaw}))
    assert free.summary()["realised"]["theta_amplitude_deg"] == pytest.approx(10.0, rel=1e-3)
    assert free.metrics.C_T == pytest.approx(prescribed.metrics.C_T, rel=0.01)
    assert free.metrics.C_P == pytest.approx(prescribed.metrics.C_P, rel=0.01)


def test_a_free_yaw_on_a_fin_of_aspect_ratio_1000_is_the_2d_free_yaw() -> None:
    section = {k: v for k, v in TAPERED.items() if k not in ("span", "planform", "taper")}
    yaw = {"mode": "free", "parallel_stiffness": 2.0, "damping": 0.01}
    two_d = simulate(_case(section, {"h0": 0.01}, {"yaw": yaw}))
    fin = simulate(_case({**section, "span": 1000 * section["chord"]}, {"h0": 0.01},
                         {"yaw": yaw}))
    a, b = (r.summary()["realised"] for r in (two_d, fin))
    assert b["theta_amplitude_deg"] == pytest.approx(a["theta_amplitude_deg"], rel=0.01)
    assert b["theta_phase_deg"] == pytest.approx(a["theta_phase_deg"], abs=0.6)  # 1 % of rad
    assert fin.metrics.C_T == pytest.approx(two_d.metrics.C_T, rel=0.01)


def test_strip_theory_runs_free_joints_as_the_2d_section_times_the_span() -> None:
    section = {k: v for k, v in TAPERED.items() if k not in ("span", "planform", "taper")}
    yaw = {"mode": "free", "parallel_stiffness": 2.0, "series_stiffness": 1.0,
           "actuator_amplitude_deg": 5.0}
    two_d = simulate(_case(section, {"h0": 0.01}, {"yaw": yaw})).summary()
    strip = simulate(_case({**section, "span": 0.2}, {"h0": 0.01}, {"yaw": yaw},
                           physics={"finite_span": "strip"})).summary()
    assert strip["theta0_deg"] == pytest.approx(two_d["theta0_deg"], rel=1e-12)
    assert strip["free_joints"]["yaw"]["actuator_power"] == pytest.approx(
        0.2 * two_d["free_joints"]["yaw"]["actuator_power"], rel=1e-12)
    assert strip["thrust"] == pytest.approx(0.2 * two_d["thrust"], rel=1e-12)


def test_strip_theory_refuses_a_tapered_fin_saying_why() -> None:
    with pytest.raises(CaseError, match=r"physics\.finite_span.*root chord"):
        _case(TAPERED, {"h0": 0.01}, {"yaw": {"mode": "free", "parallel_stiffness": 1.0}},
              physics={"finite_span": "strip"})
