"""A free-swimming robot's run (``robot.free_swimming``): the body's recoil and surge.

The run, in three parts:

1. the clamped self-propelled search (:func:`caudal.simulation.robot.self_propel`) gives the
   first guess of the mean speed, ``clamped_speed``;
2. the body, its fin and the wake are marched together from that speed
   (``physics.finite_span = "strip"``: :func:`caudal.flow.free_body.simulate_free_swimming`,
   the 2-D section with the fin's span ``foil.span`` multiplying its loads, mass and inertia,
   strips without tip losses; ``"lifting_line"``: :func:`caudal.flow.free_span.
   simulate_free_span`, the lifting line's strips with their 3-D correction) for at most
   :data:`SETTLE` surge time constants, stopped once the tests below pass (on 2-D strips its
   mean speed extrapolated on the way, :func:`caudal.flow.free_settle.settle_free_swimming`;
   not on the lifting line, whose strips' wakes and outer wake's spacing would have to move
   with the speed), and the march is refused unless periodic: the recoil's
   first harmonics within :data:`caudal.flow.free_body.PERIODIC_TOLERANCE` from one cycle to the
   next and the mean speed, extrapolated geometrically from its last three cycle means, within
   :data:`SPEED_TOLERANCE` of its limit;
3. the clamped body at the free mean speed (the recoil's price), marched for as many cycles as
   the free march, so that the two are compared on wakes of the same length: its run is the
   case's result (its loads, metrics, joint designs and battery table), and the free body's
   figures are its ``free_swimming`` table and the ``body_*`` time series (the free march's
   samples on the clamped run's time).

Why the same cycles: the yaw joint's load converges slowly with the wake's length (the 2-D
wake's far vortices still act on the fin: at 32 steps per cycle its first harmonic falls by
22 % between 4 and 47 cycles), and the yaw drive's best scheme is a discrete choice (a parallel
spring or a variable compliance, 11 % apart in battery power there); on a body that cannot
recoil, a clamped twin of the case's 4 cycles against a free march run for 47 differed by 2.1 %
in battery power, the same twin on 47 cycles by 0.3 % (docs/design.md, "With recoil"). Where
the march settles within the case's cycles, the twin runs those.

Recoil amplitudes are first harmonics at the beat frequency over the last cycle, fitted with a
mean and a linear drift (the lateral position is held by nothing: its drift is reported).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.config.model import Case
from caudal.config.overrides import update_case
from caudal.config.parse import case_from_dict
from caudal.config.robot import FREE_BODY_KEYS
from caudal.drive import design_joint
from caudal.errors import DivergenceError
from caudal.flow.coupled import FoilInertia
from caudal.flow.free_body import (
    FreeBody,
    FreeSwimResult,
    check_periodic,
    joint_loads,
    slender_body_added_mass,
)
from caudal.flow.free_settle import settle_free_swimming
from caudal.flow.free_span import simulate_free_span
from caudal.flow.kinematics import HarmonicMotion
from caudal.simulation.build import flow_inputs, span_inputs
from caudal.simulation.robot import GRAVITY, battery, self_propel

__all__ = ["swim_free", "free_body_of", "march_cycles", "first_harmonic", "free_swimming_cost",
           "free_battery", "SETTLE", "MAX_CYCLES", "SPEED_TOLERANCE", "FREE_NOTE"]

FloatArray = NDArray[np.float64]
Run = Callable[[Case], Any]

SETTLE = 3.0
"""Surge time constants the free march runs at most [-] (the drag's alone: the thrust falling
with speed shortens the real one)."""
MAX_CYCLES = 400
"""Most cycles the free march runs."""
SPEED_TOLERANCE = 2.5e-3
"""Largest change of the mean speed still to come, extrapolated from the last three cycles [-]
(the clamped search's tolerance, :data:`caudal.simulation.robot.TOLERANCE`)."""
FREE_NOTE = ("free swimming ({model}): the loads, metrics, joint designs and "
             "battery table are the clamped body's at the free mean speed (the recoil's price); "
             "the free body's are in free_swimming and the body_* time series")
_MODELS = {"strip": "2-D strips times foil.span", "lifting_line": "the fin on the lifting line"}


def free_body_of(case: Case) -> FreeBody:
    """The :class:`caudal.flow.free_body.FreeBody` of a case's ``[robot]``: the body is the
    robot's mass less the fin's, its added mass given or slender-body (about mid-length, taken
    as the centre of mass)."""
    robot, foil = case.robot, case.foil
    assert robot is not None and robot.free_swimming and foil.span is not None
    assert robot.mass is not None and robot.yaw_inertia is not None
    assert robot.joint_offset is not None and robot.body_length is not None
    if robot.added_sway is not None and robot.added_yaw is not None:
        m_y, j_a = robot.added_sway, robot.added_yaw
    else:
        assert robot.body_diameter is not None
        m_y, j_a = slender_body_added_mass(robot.body_length, robot.body_diameter,
                                           case.fluid.density)
    mass, inertia = foil.per_metre_mass_inertia()
    return FreeBody(mass=robot.mass - mass * foil.span, yaw_inertia=robot.yaw_inertia,
                    added_sway=m_y, added_yaw=j_a, added_surge=robot.added_surge,
                    joint_offset=robot.joint_offset, span=foil.span,
                    fin=FoilInertia(mass, inertia, foil.x_cg),
                    drag_area=robot.drag_area or 0.0, drag_speed=robot.drag_speed,
                    drag_force=robot.drag_force, lateral_drag_area=robot.lateral_drag_area,
                    length=robot.body_length, heading_period=robot.heading_period)


def surge_time_constant(body: FreeBody, speed: float, density: float) -> float:
    """``(M + m_x + s m_fin) / (dD/dU)`` [s] at ``speed`` [m/s]: how fast the body's mean speed
    relaxes against its drag alone."""
    du = 1e-3 * speed
    slope = (body.forward_drag(speed + du, density) - body.forward_drag(speed - du, density)) / (
        2 * du)
    mass = body.mass + body.added_surge + body.span * body.fin.mass
    return mass / slope if slope > 0 else math.inf


def march_cycles(case: Case, body: FreeBody, speed: float) -> int:
    """Most cycles of the free march: the case's ``numerics.cycles``, or :data:`SETTLE` surge time
    constants and two more cycles, at most :data:`MAX_CYCLES`."""
    motion = case.motion
    assert isinstance(motion, HarmonicMotion) and case.numerics.cycles is not None
    tau = surge_time_constant(body, speed, case.fluid.density)
    need = SETTLE * tau / motion.period + 2 if math.isfinite(tau) else MAX_CYCLES
    return int(min(MAX_CYCLES, max(case.numerics.cycles, math.ceil(need))))


def first_harmonic(t: FloatArray, x: FloatArray, frequency: float) -> tuple[float, float]:
    """Amplitude of the first harmonic of ``x`` and its drift rate (per second), a least-squares
    fit of ``a + b t + c cos(2 pi f t) + d sin(2 pi f t)``."""
    w = 2 * math.pi * frequency
    basis = np.column_stack([np.ones_like(t), t - t[0], np.cos(w * t), np.sin(w * t)])
    coef = np.linalg.lstsq(basis, x, rcond=None)[0]
    return float(math.hypot(coef[2], coef[3])), float(coef[1])


def _speed_remaining(res: FreeSwimResult, spc: int, beats: float = math.inf) -> float:
    """The mean speed's change still to come relative to it [-], extrapolated geometrically
    from the last three cycle means: their last change ``d2`` times ``r / (1 - r)``, ``r`` the
    ratio of the last change to the one before. The surge relaxes at least as fast as its
    drag alone makes it, ``exp(-1 / beats)`` per cycle with ``beats`` that time constant in
    periods; where the changes shrink more slowly than that, or not at all (a drift at the level
    of the wake's cycle-to-cycle noise, or a growth), ``r`` is that decay: a drift the surge
    would still carry far is refused, a noise-level one is not (``beats`` infinite: changes
    that do not shrink are refused whatever their size)."""
    means = res.surge[1:].reshape(-1, spc).mean(axis=1)
    m0, m1, m2 = means[-3:]
    d1, d2 = m1 - m0, m2 - m1
    if abs(d2) <= 1e-9 * abs(m2):
        return 0.0
    r = d2 / d1 if d1 != 0 else math.inf
    slowest = math.exp(-1.0 / beats) if beats > 0 and math.isfinite(beats) else math.inf
    r = min(r, slowest)
    remaining = abs(d2) * r / (1 - r) if 0 < r < 1 else abs(d2) if r <= 0 else math.inf
    return float(remaining / abs(m2))


def _settled(res: FreeSwimResult, period: float, chord: float, spc: int,
             beats: float = math.inf) -> bool:
    """Whether the march so far passes :func:`_march`'s tests of the periodic state (``beats``:
    the surge time constant in periods, :func:`_speed_remaining`)."""
    try:
        check_periodic(res, period, chord)
    except DivergenceError:
        return False
    return _speed_remaining(res, spc, beats) <= SPEED_TOLERANCE


def _march(case: Case, body: FreeBody, speed: float) -> tuple[FreeSwimResult, int]:
    """The free march from ``speed`` [m/s] and its steps per cycle, refused unless periodic."""
    motion = case.motion
    assert isinstance(motion, HarmonicMotion) and case.numerics.steps_per_cycle is not None
    spc = int(round(case.numerics.steps_per_cycle))
    cycles = march_cycles(case, body, speed)
    least = (case.numerics.cycles or 0) * spc  # the clamped run's length: the body_* series' rows
    tau = surge_time_constant(body, speed, case.fluid.density)
    beats = tau / motion.period

    def settled(r: FreeSwimResult) -> bool:
        return r.time.size > least and _settled(r, motion.period, case.foil.chord, spc, beats)

    at_speed = update_case(case, {"fluid.speed": speed})
    if case.physics.finite_span == "lifting_line":
        span = span_inputs(at_speed)
        strips = [dataclasses.replace(s, n_steps=cycles * spc, snapshot_steps=())
                  for s in span.settings]
        res = simulate_free_span(span.foils, span.planform, span.span, motion, strips, body,
                                 settled, spc).free
    else:
        inputs = flow_inputs(at_speed)
        settings = dataclasses.replace(inputs.settings, n_steps=cycles * spc, snapshot_steps=())
        res = settle_free_swimming(inputs.foil, motion, settings, body, spc, settled)
    check_periodic(res, motion.period, case.foil.chord)
    remaining = _speed_remaining(res, spc, beats)
    if not remaining <= SPEED_TOLERANCE:
        means = res.surge[1:].reshape(-1, spc).mean(axis=1)[-3:]
        still = (f"{100 * remaining:.3g} % of it is still to come" if math.isfinite(remaining)
                 else f"its last cycle means ({', '.join(f'{u:.6g}' for u in means)} m/s) do "
                 "not approach a limit")
        raise DivergenceError(
            f"the free-swimming body's mean speed did not settle in {cycles} cycles: {still} "
            f"(allowed {100 * SPEED_TOLERANCE:g} % still to come; surge time constant "
            f"{tau:.3g} s = {tau / motion.period:.3g} beats)")
    return res, spc


def _joint_battery(case: Case, res: FreeSwimResult, win: NDArray[np.bool_], speed: float
                   ) -> tuple[float | None, float, FloatArray, FloatArray]:
    """Battery power [W] of the driven joints with recoil (None without both drive tables), the
    joints' mean mechanical power [W] over ``win`` (the last cycle, its start excluded) and the
    sway force [N] and yaw moment [N m] they apply."""
    span = case.foil.span
    assert span is not None
    force, moment, power = joint_loads(res, span)
    sway = np.real(np.conj(force) * 1j * np.exp(1j * res.heading))
    mechanical = float(np.mean(power[win]))
    motors = case.motors
    robot = case.robot
    assert robot is not None
    total = robot.hotel_power
    dt = res.time[1] - res.time[0]
    win = np.asarray(res.time >= res.time[-1] - (res.time[-1] - res.time[win][0]) - 1.5 * dt)
    t = res.time[win]  # the cycle closed: its first and last rows a period apart
    for name, dof, x, load in (("sway", "lateral", res.relative[:, 0], sway),
                               ("yaw", "rotational", res.relative[:, 2], moment)):
        if np.ptp(x[win]) <= 1e-9 * (case.foil.chord if dof == "lateral" else 1.0):
            continue
        if name not in motors:
            return None, mechanical, sway, moment
        design = design_joint(t, x[win], load[win] / span, dof=dof, tuning_cost="stored_energy",
                              motor=motors[name], speed=speed)
        if design.best.energy is None:
            return None, mechanical, sway, moment
        total += float(design.best.energy) / design.period
    return total, mechanical, sway, moment


def _recoil(res: FreeSwimResult, win: NDArray[np.bool_], frequency: float) -> dict[str, float]:
    """The body's and the fin's realised motion over the window ``win``."""
    t = res.time[win]
    heading = float(np.mean(res.heading[win]))
    across = np.exp(-1j * heading)  # the mean path's axes
    sway, drift = first_harmonic(t, np.imag(res.position[win] * across), frequency)
    yaw, _ = first_harmonic(t, res.heading[win], frequency)
    fin_sway, _ = first_harmonic(t, np.imag(res.pivot[win] * across), frequency)
    fin_yaw, _ = first_harmonic(t, res.fin_angle[win], frequency)
    u = res.surge[win]
    return {"mean_speed": float(np.mean(u)), "surge_amplitude": 0.5 * float(np.ptp(u)),
            "sway_recoil": sway, "yaw_recoil": math.degrees(yaw),
            "fin_sway_amplitude": fin_sway, "fin_yaw_amplitude": math.degrees(fin_yaw),
            "mean_heading": math.degrees(heading), "lateral_drift": drift}


def swim_free(case: Case, search_run: Run, designed_run: Run) -> Any:
    """The free-swimming run of ``case`` (see the module notes): the clamped body's
    :class:`caudal.simulation.CaseResult` at the free mean speed with the ``free_swimming``
    table and the body's time series. ``search_run`` runs a case at its speed without the
    joints' designs, ``designed_run`` with them.

    Raises
    ------
    caudal.errors.DivergenceError
        The free march not periodic (or diverging).
    caudal.errors.SelfPropulsionError
        No clamped self-propelled speed to start from.
    """
    motion = case.motion
    assert isinstance(motion, HarmonicMotion)
    _, search = self_propel(case, search_run)
    clamped_speed = float(search["speed"])
    body = free_body_of(case)
    t0 = time.perf_counter()
    res, spc = _march(case, body, clamped_speed)
    wall = time.perf_counter() - t0
    win = np.asarray(res.time > res.time[-1] - motion.period + 0.5 * (res.time[1] - res.time[0]))
    table = _recoil(res, win, motion.frequency)
    speed = table["mean_speed"]
    clamped = designed_run(update_case(case, {"fluid.speed": speed,
                                              "numerics.cycles": res.time.size // spc,
                                              "numerics.periodic_tolerance": 0.0}))
    power, mechanical, sway, moment = _joint_battery(case, res, win, speed)
    clamped_table, _ = battery(clamped)
    table |= {
        "clamped_speed": clamped_speed,
        "joint_power": mechanical,
        "clamped_joint_power": float(clamped.metrics.power),
        "sway_force_amplitude": first_harmonic(res.time[win], sway[win], motion.frequency)[0],
        "yaw_moment_amplitude": first_harmonic(res.time[win], moment[win], motion.frequency)[0],
        "cycles": res.time.size // spc, "wall_seconds": wall,
        "surge_time_constant": surge_time_constant(body, clamped_speed, case.fluid.density),
        "added_sway": body.added_sway, "added_yaw": body.added_yaw}
    if power is not None:
        table["power"] = power
        table |= free_battery(case, power, speed)
    if clamped_table is not None and "power" in clamped_table:
        table["clamped_power"] = float(clamped_table["power"])
    return dataclasses.replace(clamped, self_propulsion=search, free_swimming=table,
                               body_motion=_body_columns(res, clamped.flow.time.size),
                               notes=(*clamped.notes, FREE_NOTE.format(model=_MODELS.get(
                                   str(case.physics.finite_span), "2-D strips"))))


def free_battery(case: Case, power: float, speed: float) -> dict[str, float]:
    """The free body's battery figures from its battery power ``power`` [W] at its mean speed
    ``speed`` [m/s], as :func:`caudal.simulation.robot.battery` makes the clamped body's:
    energy per metre [J/m], cost of transport [-] (with ``robot.mass``), endurance [h] and
    range [km] (with ``robot.battery_capacity``); none where the battery does not pay
    (``power <= 0``) or the body does not advance."""
    robot = case.robot
    assert robot is not None
    if not (power > 0 and speed > 0):
        return {}
    out = {"energy_per_metre": power / speed}
    if robot.mass is not None:
        out["cost_of_transport"] = power / (robot.mass * GRAVITY * speed)
    if robot.battery_capacity is not None:
        out["endurance"] = robot.battery_capacity / power
        out["range"] = robot.battery_capacity * 3600.0 / power * speed / 1000.0
    return out


def _body_columns(res: FreeSwimResult, size: int) -> dict[str, FloatArray]:
    """The free march's last ``size`` samples of the body's motion."""
    tail = slice(res.time.size - size, None)
    return {"body_x": res.position.real[tail] - res.position.real[0],
            "body_y": res.position.imag[tail] - res.position.imag[0],
            "body_heading": res.heading[tail], "body_yaw_rate": res.yaw_rate[tail],
            "body_surge": res.surge[tail], "body_sway": res.sway[tail],
            "fin_angle_free": res.fin_angle[tail]}


def clamped_case(case: Case) -> Case:
    """The same robot with a clamped body (``robot.free_swimming`` off, its body keys left
    out)."""
    data = case.to_dict()
    data["robot"] = {k: v for k, v in data["robot"].items() if k not in FREE_BODY_KEYS}
    data["robot"]["free_swimming"] = False
    return case_from_dict(data)


def free_swimming_cost(case: Case, simulate: Run) -> tuple[float, float]:
    """Wall times [s] of the free-swimming run of ``case`` and of the clamped self-propelled run
    of the same robot (:func:`clamped_case`), for ``caudal bench``'s ``free_swimming_ratio``;
    ``simulate`` is :func:`caudal.simulation.simulate` (passed in: it imports this module)."""
    t0 = time.perf_counter()
    simulate(case)
    t1 = time.perf_counter()
    simulate(clamped_case(case))
    return t1 - t0, time.perf_counter() - t1
