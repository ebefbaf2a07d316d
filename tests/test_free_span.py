"""The free-swimming robot with its fin on the lifting line (caudal.flow.free_span).

Independent truths: the conservation of the whole system's momentum with no drag and no heading
control, rebuilt here from the strips' records (each strip's impulse again from its final wake
by the impulse formula, a second route); the clamped lifting line's self-propelled speed for a
very heavy body; and the 2-D strips' free swimming for a long fin, within the lifting line's
known 1/AR effect.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.flow.coupled import FoilInertia
from caudal.flow.free_body import FreeBody, joint_loads, simulate_free_swimming
from caudal.flow.free_span import simulate_free_span
from caudal.flow.kinematics import Pose, relative_pose
from caudal.flow.lifting_line import simulate_span
from caudal.flow.march import impulse
from caudal.flow.solver import simulate_flow
from caudal.simulation.build import flow_inputs, span_inputs

FIN = FoilInertia(0.05, 2e-5, 0.0)  # kg/m, kg m^2/m, m
MOTION = {"frequency": 2.0, "h0": 0.02, "theta0_deg": 15.0, "phase_deg": 90.0}
HEAVING = {"frequency": 1.0, "h0": 0.04, "theta0_deg": 10.0, "phase_deg": 90.0}  # k = 0.44


def _case(span: float, cycles: int, spc: int = 32, stations: int = 2,
          motion: dict[str, float] = MOTION, speed: float = 0.5, **physics: Any) -> Any:
    foil = {"chord": 0.07, "span": span, "planform": "rectangular", "mass": FIN.mass,
            "inertia": FIN.inertia, "pivot": 0.0}
    data = {"foil": foil, "fluid": {"speed": speed}, "motion": motion,
            "numerics": {"cycles": cycles, "steps_per_cycle": spc, "span_stations": stations}}
    if physics:
        data["physics"] = physics
    return case_from_dict(data)


def _body(span: float, **values: float) -> FreeBody:
    base = dict(mass=0.5, yaw_inertia=0.01, added_sway=0.2, added_yaw=0.004, joint_offset=0.2,
                span=span, fin=FIN, length=0.4)
    return FreeBody(**{**base, **values})  # type: ignore[arg-type]


def _run(case: Any, body: FreeBody, merge: bool = True) -> Any:
    inputs = span_inputs(case)
    settings = [s if merge else dataclasses.replace(s, merge=None) for s in inputs.settings]
    return simulate_free_span(inputs.foils, inputs.planform, inputs.span, inputs.motion,
                              settings, body)


def _last_cycle(t: np.ndarray, period: float) -> np.ndarray:
    return np.asarray(t > t[-1] - period + 0.5 * (t[1] - t[0]))


def _conserved(res: Any, rho: float) -> tuple[np.ndarray, np.ndarray]:
    """The whole system's momentum rebuilt from the records, (n + 1, 3), and the onset's
    accumulated moment, (n + 1,) (see the test below)."""
    free = res.free
    span = float(np.sum(res.weight))
    own = free.momentum - span * np.column_stack([free.water_impulse.real,
                                                  free.water_impulse.imag, free.water_angular])
    linear = (res.impulse - 1j * rho * res.area * res.onset) @ res.weight
    z_a = free.pivot[:, None] + np.exp(1j * free.fin_angle)[:, None] * res.centroid[None, :]
    rate = free.yaw_rate + free.relative[:, 3]
    v_a = free.pivot_velocity[:, None] + 1j * rate[:, None] * (z_a - free.pivot[:, None])
    turn = (res.onset * np.real(res.impulse + rho * res.area * v_a)) @ res.weight
    turned = np.concatenate([[0.0], np.cumsum(0.5 * (turn[1:] + turn[:-1])
                                              * np.diff(free.time))])
    angular = (res.angular - rho * res.area * np.real(z_a) * res.onset) @ res.weight
    return own + np.column_stack([linear.real, linear.imag, angular + turned]), turned


def test_momentum_is_conserved_without_drag() -> None:
    """No drag, no heading control: the body's, its added mass' and the fin's momentum with the
    water's, rebuilt from the strips' records, is constant. Linear: the water's impulse is
    ``sum_j w_j (P_j - i rho A_j w_j)`` (a strip's force is ``-dP_j/dt`` and the Froude-Krylov
    force ``i rho A_j dw_j/dt``, both rates), conserved to the iteration's tolerance. Angular:
    ``sum_j w_j (L_j - rho A_j Re(Z_A) w_j)`` plus the time integral of the onset's moment
    ``sum_j w_j w_j Re(P_j + rho A_j dZ_A/dt)`` (the uniform onset carrying each strip's
    vortex system across its impulse's arm: the lifting line's outer wake does not return it),
    conserved to the march's second order: its drift falls fourfold as the step halves (the
    integral by the trapezoidal rule, the march's rates by BDF2); without the onset's moment the
    drift stays more than four times the fine step's."""
    span = 0.21  # AR 3
    drifts = []
    for spc in (32, 64):
        case = _case(span, 3, spc)
        res = _run(case, _body(span), merge=False)
        free = res.free
        total, turned = _conserved(res, case.fluid.density)
        scale = np.max(np.abs(total), axis=0)
        drift = np.max(np.abs(total - total[0]), axis=0)
        # the Newton tolerance (1e-9 chord a step) accumulated: 2e-8 to 3e-6 of the scale measured
        assert np.all(drift[:2] <= 1e-5 * scale[:2]), (drift, scale)
        assert drift[2] <= 5e-3 * scale[2], (drift, scale)
        drifts.append(drift[2])
    assert free.surge[-1] > 1.2 * free.surge[0] and np.ptp(free.heading) > math.radians(2)
    assert drifts[0] > 3.5 * drifts[1], drifts
    without = total[:, 2] - turned
    assert np.max(np.abs(without - without[0])) > 4 * drifts[1]
    # second route: each strip's impulse from its final wake by the impulse formula
    rate = free.yaw_rate[-1] + free.relative[-1, 3]
    for j, strip in enumerate(res.strips):
        pivot_x = strip.foil.pivot_x
        e = np.exp(1j * free.fin_angle[-1])
        origin = free.pivot[-1] - e * pivot_x
        pose = Pose(origin, e, (free.pivot_velocity[-1] - 1j * rate * e * pivot_x) / e, rate,
                    free.pivot[-1], free.pivot_velocity[-1])
        rel = relative_pose(pose, 1j * res.onset[-1, j])
        z_body = (strip.wake.z - origin) / e
        p, _ = impulse(strip.foil, case.fluid.density, strip.foil.cmap.zeta(z_body),
                       strip.wake.gamma, z_body, rel)
        assert abs(p - res.impulse[-1, j]) <= 1e-6 * abs(res.impulse[-1, j])


def _clamped_thrust(case: Any, strip: bool = False) -> tuple[float, float, Any]:
    """Mean thrust [N] and power [W] of the clamped fin over its last cycle, and its record."""
    if strip:
        inputs = flow_inputs(case)
        flow = simulate_flow(inputs.foil, inputs.motion, inputs.settings)
        span = case.foil.span
    else:
        sp = span_inputs(case)
        flow = simulate_span(sp.foils, sp.planform, sp.span, sp.motion, sp.settings).flow
        span = 1.0
    win = _last_cycle(flow.time, case.motion.period)
    power = -(flow.force_y * flow.heave_velocity + flow.moment * flow.pitch_velocity)
    return (span * float(np.mean(flow.force_x[win])), span * float(np.mean(power[win])), flow)


def test_a_very_heavy_body_swims_at_the_clamped_lifting_line_speed() -> None:
    """1e5 times the fin's mass (1e3 times its added mass), a large yaw inertia, the drag that
    the clamped lifting-line fin's mean thrust balances at 0.5 m/s: the free body's mean speed
    stays 0.5 m/s (within 1 %; so heavy a body cannot move much in four cycles, so this is not
    the discriminating check), the fin pushes it with that drag (which a wrong thrust would not
    balance) and its joints deliver the clamped fin's power. At AR 3 the strips' thrust is 16 %
    above the lifting line's: the test tells the two apart."""
    span = 0.21
    case = _case(span, 4, motion=HEAVING)
    thrust, power, _ = _clamped_thrust(case)
    strip, _, _ = _clamped_thrust(_case(span, 4, motion=HEAVING, finite_span="strip"), True)
    assert strip > 1.1 * thrust > 0
    heavy = 1e5 * FIN.mass * span
    body = _body(span, mass=heavy, yaw_inertia=heavy * 0.2**2, added_sway=0.0, added_yaw=0.0,
                 drag_area=thrust / (0.5 * case.fluid.density * 0.5**2))
    free = _run(case, body).free
    win = _last_cycle(free.time, case.motion.period)
    assert float(np.mean(free.surge[win])) == pytest.approx(0.5, rel=0.01)
    force, _, joint_power = joint_loads(free, span)
    assert -float(np.mean(force.real[win])) == pytest.approx(float(np.mean(free.drag[win])),
                                                              rel=0.01)
    assert float(np.mean(joint_power[win])) == pytest.approx(power, rel=0.01)


def _mean_speed(res: Any, period: float) -> float:
    return float(np.mean(res.surge[_last_cycle(res.time, period)]))


def test_a_long_fin_swims_as_fast_as_the_strips() -> None:
    """AR 20: the lifting line's free body against the 2-D strips' (``finite_span = "strip"``),
    the same body and drag from the same speed, near the mean one (the outer wake's spacing).
    The 3-D correction lowers a fin's lift by about ``2 / AR`` in steady flow, less in unsteady
    (this motion at 0.5 m/s, reduced frequency 0.44: the clamped lifting line's thrust is 1.1 %
    below the strips' at AR 20, 16 % at AR 3); with a quadratic drag the speed goes as the
    thrust's square root: the lifting line is slower, by less than ``1 / AR`` (5 %; measured
    0.4 % at 32 steps per cycle, 2 stations, 8 cycles)."""
    span, cycles, speed = 1.4, 8, 0.33
    body = _body(span, mass=20.0, added_sway=10.0, yaw_inertia=2.0, added_yaw=1.0,
                 joint_offset=0.5, length=1.0, drag_area=0.022, heading_period=2.0)
    line = _mean_speed(_run(_case(span, cycles, motion=HEAVING, speed=speed), body).free, 1.0)
    inputs = flow_inputs(_case(span, cycles, motion=HEAVING, speed=speed, finite_span="strip"))
    strip = _mean_speed(simulate_free_swimming(inputs.foil, inputs.motion, inputs.settings, body),
                        1.0)
    assert 0.25 < line < 0.45
    assert strip > line > strip * (1 - 1 / 20), (line, strip)


def test_a_free_swimmer_on_the_lifting_line_through_simulate() -> None:
    """The example robot (examples/robot_free.toml) on the lifting line through
    :func:`caudal.simulation.simulate`, coarse: its table is the body's time series', it starts
    from the clamped lifting line's self-propelled speed, and it says which fin model it
    marched."""
    import tomllib
    from pathlib import Path

    from caudal.simulation import simulate
    from caudal.simulation.free_swim import first_harmonic

    path = Path(__file__).resolve().parent.parent / "examples" / "robot_free.toml"
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    data["physics"] = {"finite_span": "lifting_line"}
    data["numerics"] = {"cycles": 4, "steps_per_cycle": 32, "span_stations": 2}
    result = simulate(case_from_dict(data))
    table = result.summary()["free_swimming"]
    assert table["clamped_speed"] == result.self_propulsion["speed"]
    assert result.case.fluid.speed == pytest.approx(table["mean_speed"])
    assert any("lifting line" in note and "free swimming" in note for note in result.notes)
    series = result.timeseries()
    t, y = series["t"][0], series["body_y"][0]
    win = _last_cycle(t, 1 / 15.0)
    assert float(np.mean(series["body_surge"][0][win])) == pytest.approx(table["mean_speed"])
    assert first_harmonic(t[win], y[win], 15.0)[0] == pytest.approx(table["sway_recoil"],
                                                                     rel=1e-2)
    assert 0.0 < table["yaw_recoil"] < 2.0 and table["cycles"] >= 4


def test_mismatched_strips_and_other_release_rules_are_refused() -> None:
    span = 0.21
    inputs = span_inputs(_case(span, 3))
    body = _body(span)
    with pytest.raises(ValueError, match="one foil and one settings per station"):
        simulate_free_span(inputs.foils[:1], inputs.planform, inputs.span, inputs.motion,
                           inputs.settings, body)
    other = [dataclasses.replace(s, release_rule="body") for s in inputs.settings]
    with pytest.raises(ValueError, match="release_rule"):
        simulate_free_span(inputs.foils, inputs.planform, inputs.span, inputs.motion, other,
                           body)
