"""The free-swimming robot in 2-D (caudal.flow.free_body): body, fin and wake marched together.

Independent truths: the conservation of the whole system's momentum with no drag (and the
water's impulse recomputed from the final wake by the impulse formula, a second route), the
cycle-mean balance of thrust and drag, the clamped (prescribed) solver for a very heavy body,
and slender-body theory's closed forms.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from caudal import validation as v
from caudal.errors import DivergenceError
from caudal.flow.coupled import FoilInertia
from caudal.flow.free_body import (
    FreeBody,
    check_periodic,
    cross_flow_drag,
    joint_loads,
    simulate_free_swimming,
    slender_body_added_mass,
)
from caudal.flow.kinematics import Pose
from caudal.flow.march import impulse
from caudal.flow.solver import simulate_flow

SPC = 48  # coarse numerics: the tests compare routes at the same numerics
SPAN = 0.2  # m
FIN = FoilInertia(0.8221, 0.000537, 0.0)  # the paper's foil [kg/m], [kg m^2/m]


def _body(**values: float) -> FreeBody:
    base = dict(mass=2.0, yaw_inertia=0.05, added_sway=1.0, added_yaw=0.02, joint_offset=0.3,
                span=SPAN, fin=FIN, length=0.6)
    return FreeBody(**{**base, **values})  # type: ignore[arg-type]


def _last_cycle(t: np.ndarray, period: float) -> np.ndarray:
    """The samples of the last cycle, its start excluded (a mean over exactly one period)."""
    return np.asarray(t > t[-1] - period + 0.5 * (t[1] - t[0]))


def test_slender_body_added_mass_integrates_the_sections() -> None:
    length, diameter, rho = 0.5, 0.08, 1000.0
    m_y, j_a = slender_body_added_mass(length, diameter, rho)
    x = np.linspace(-length / 2, length / 2, 200001)
    area = rho * math.pi * (diameter / 2) ** 2 * (1 - (2 * x / length) ** 2)
    assert m_y == pytest.approx(np.trapezoid(area, x), rel=1e-8)
    assert j_a == pytest.approx(np.trapezoid(area * x**2, x), rel=1e-8)
    assert m_y == pytest.approx(rho * math.pi * diameter**2 * length / 6)  # displaced mass
    with pytest.raises(ValueError):
        slender_body_added_mass(0.0, diameter, rho)


def test_cross_flow_drag_of_pure_sway_and_pure_yaw() -> None:
    body = _body(lateral_drag_area=0.01, length=0.5)
    side, moment = cross_flow_drag(body, 0.2, 0.0, 1000.0)
    assert side == pytest.approx(-0.5 * 1000 * 0.01 * 0.04)  # rho v|v| C_D A / 2
    assert moment == pytest.approx(0.0, abs=1e-12)
    side, moment = cross_flow_drag(body, 0.0, 2.0, 1000.0, points=2000)
    # pure yaw: -rho C_D A omega|omega| / (2 L) * int |xi| xi^2 dxi = ... L^4 / 32
    assert side == pytest.approx(0.0, abs=1e-12)
    assert moment == pytest.approx(-0.5 * 1000 * 0.01 / 0.5 * 4.0 * 0.5**4 / 32, rel=1e-5)


def test_momentum_and_impulse_are_conserved_without_drag() -> None:
    motion = v.paper_motion()
    settings = dataclasses.replace(v.harmonic_settings(motion, 3, SPC), merge=None)
    foil = v.make_foil()
    res = simulate_free_swimming(foil, motion, settings, _body())
    scale = np.max(np.abs(res.momentum), axis=0)
    drift = np.max(np.abs(res.momentum - res.momentum[0]), axis=0)
    assert np.all(drift <= 1e-6 * scale), (drift, scale)
    assert res.surge[-1] > 1.2 * res.surge[0]  # the fin pushes: the body accelerates
    assert np.ptp(res.heading) > math.radians(2)  # and it recoils
    # second route: the water's impulse from the final wake by the impulse formula
    e = np.exp(1j * res.fin_angle[-1])
    origin = res.pivot[-1] - e * foil.pivot_x
    rate = res.yaw_rate[-1] + res.relative[-1, 3]
    sway = np.exp(1j * res.heading[-1]) * 1j * res.relative[-1, 1]
    lever = res.pivot[-1] - res.position[-1]
    pivot_vel = res.velocity[-1] + 1j * res.yaw_rate[-1] * lever + sway
    pose = Pose(origin, e, (pivot_vel - 1j * rate * e * foil.pivot_x) / e, rate, res.pivot[-1],
                pivot_vel)
    z_body = (res.wake_z - origin) / e
    p, _ = impulse(foil, settings.density, foil.cmap.zeta(z_body), res.wake_gamma, z_body, pose)
    assert abs(p - res.water_impulse[-1]) <= 1e-6 * abs(res.water_impulse[-1])
    # the body's position is the integral of its velocity
    moved = np.sum(0.5 * (res.velocity[1:] + res.velocity[:-1]) * np.diff(res.time))
    assert abs(moved - (res.position[-1] - res.position[0])) < 1e-3 * abs(moved)


def _clamped(motion: object, speed: float, cycles: int) -> tuple[float, float]:
    """Mean thrust [N/m] and power [W/m] of the clamped fin over its last cycle."""
    settings = dataclasses.replace(v.harmonic_settings(motion, cycles, SPC),  # type: ignore
                                   speed=speed)
    flow = simulate_flow(v.make_foil(), motion, settings)  # type: ignore[arg-type]
    win = _last_cycle(flow.time, 1 / motion.frequency)  # type: ignore[attr-defined]
    power = -(flow.force_y * flow.heave_velocity + flow.moment * flow.pitch_velocity)
    return float(np.mean(flow.force_x[win])), float(np.mean(power[win]))


def test_a_very_heavy_body_swims_like_the_clamped_fin() -> None:
    """1e4 times the fin's mass, a large yaw inertia: at the clamped self-propelled speed the
    free march's mean net force vanishes (thrust = drag within 1 %) and its joints' power is
    the clamped fin's."""
    motion, speed, cycles = v.paper_motion(), v.SPEED, 4
    thrust, power = _clamped(motion, speed, cycles)
    area = thrust * SPAN / (0.5 * v.RHO * speed**2)  # the drag that balances at this speed
    heavy = 1e4 * FIN.mass * SPAN
    body = _body(mass=heavy, yaw_inertia=heavy * 0.3**2, added_sway=0.0, added_yaw=0.0,
                 drag_area=area)
    res = simulate_free_swimming(v.make_foil(), motion, v.harmonic_settings(motion, cycles, SPC),
                                 body)
    win = _last_cycle(res.time, 1 / motion.frequency)
    force, _, joint_power = joint_loads(res, SPAN)
    pushed = -float(np.mean(force.real[win]))  # what the fin does on the body
    drag = float(np.mean(res.drag[win]))
    assert pushed == pytest.approx(drag, rel=0.01)
    assert float(np.mean(res.surge[win])) == pytest.approx(speed, rel=0.01)
    assert float(np.mean(joint_power[win])) == pytest.approx(power * SPAN, rel=0.01)


def test_thrust_equals_drag_once_periodic() -> None:
    """A light body with a fast surge time constant, from a first guess 20 % off: periodic,
    and the cycle-mean thrust the fin transmits equals the mean drag."""
    motion = v.paper_motion()
    thrust, _ = _clamped(motion, v.SPEED, 3)
    area = thrust * SPAN / (0.5 * v.RHO * v.SPEED**2)
    body = _body(mass=0.5, drag_area=area, lateral_drag_area=0.02, heading_period=5 / 0.74)
    settings = dataclasses.replace(v.harmonic_settings(motion, 10, SPC), speed=0.8 * v.SPEED)
    res = simulate_free_swimming(v.make_foil(), motion, settings, body)
    period = 1 / motion.frequency
    check_periodic(res, period, v.CHORD)
    win = _last_cycle(res.time, period)
    force, _, _ = joint_loads(res, SPAN)
    resistance = -float(np.mean(res.external[win, 0]))  # forward and cross-flow drag, x
    assert -float(np.mean(force.real[win])) == pytest.approx(resistance, rel=0.01)
    assert resistance == pytest.approx(float(np.mean(res.drag[win])), rel=0.05)


def test_check_periodic_refuses_a_drifting_speed() -> None:
    motion = v.paper_motion()
    res = simulate_free_swimming(v.make_foil(), motion, v.harmonic_settings(motion, 3, 32),
                                 _body())  # no drag: the body keeps accelerating
    with pytest.raises(DivergenceError, match="surge did not settle"):
        check_periodic(res, 1 / motion.frequency, v.CHORD)
