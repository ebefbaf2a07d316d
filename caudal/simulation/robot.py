"""The robot around the fin: the body's drag, what the battery pays, and the self-propelled
speed.

Self-propulsion (``robot.self_propelled``) finds the mean forward speed U at which the whole
fin's mean thrust T(U) (Eq. 3 on the whole fin, profile drag included when asked for) equals the
body's drag D(U): the residual ``T(U) - D(U)`` is bracketed by walking from the first guess
``fluid.speed`` by factors of :data:`STEP` (at most :data:`STEPS` times each way), then
:func:`scipy.optimize.brentq` narrows the bracket and stops as soon as ``|T - D| <=
TOLERANCE D``. Every run is kept, so no speed is computed twice. The forward speed is held at its
mean: the surge oscillation the thrust's second harmonic would drive is neglected.

The battery table (:func:`battery`): each driven joint at its recommended drive
(``caudal.drive.JointDesign`` ``best``, battery energy per cycle over the period), plus the
robot's hotel power; energy per metre ``P / U``; cost of transport ``P / (m g U)``; range
``capacity / P * U`` and endurance ``capacity / P``; thrust per battery power ``T / P``. Each is
given only where it means something: nothing divided by a power P <= 0 (drives that give back
what they take, or nothing moving), no range nor thrust per power from a fin whose mean thrust
T <= 0, and no range at a prescribed speed the fin's thrust cannot hold against the body's drag;
the run's note says what is left out and why.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import brentq

from caudal.config.model import Case
from caudal.config.overrides import update_case
from caudal.config.robot import Robot, check_drag_speed
from caudal.errors import DivergenceError, SelfPropulsionError

__all__ = ["body_drag", "battery", "self_propel", "TOLERANCE", "STEP", "STEPS", "GRAVITY",
           "SURGE_NOTE"]

TOLERANCE = 2.5e-3
"""Largest accepted ``|T - D| / D`` of the self-propelled speed [-]."""
STEP = 1.5
"""Factor between the speeds tried while bracketing [-]."""
STEPS = 10
"""Most bracketing steps each way from the first guess."""
GRAVITY = 9.80665
"""Standard gravity [m/s^2] (cost of transport)."""
SURGE_NOTE = ("self-propelled: the forward speed is held at its mean, where the fin's mean "
              "thrust equals the body's drag; the surge oscillation is neglected")


def body_drag(robot: Robot, speed: float, density: float) -> float:
    """The body's drag D [N] at forward speed ``speed`` [m/s] in a fluid of ``density``
    [kg/m^3]: ``rho U^2 drag_area / 2`` or the drag table interpolated.

    Raises
    ------
    caudal.errors.SelfPropulsionError
        Outside the drag table's speeds (nothing is extrapolated).
    ValueError
        Without a drag (neither key given).
    """
    if robot.drag_area is not None:
        return 0.5 * density * speed**2 * robot.drag_area
    if robot.drag_speed is None or robot.drag_force is None:
        raise ValueError("the robot has no drag (robot.drag_area or robot.drag_table)")
    lo, hi = robot.drag_speed[0], robot.drag_speed[-1]
    if not lo <= speed <= hi:
        raise SelfPropulsionError(f"speed {speed:.4g} m/s is outside robot.drag_table "
                                  f"({lo:g} to {hi:g} m/s); extend the table")
    return float(np.interp(speed, robot.drag_speed, robot.drag_force))


def _whole_fin_thrust(result: Any) -> float | None:
    """Mean thrust of the fin [N]: the run's own with a span, else per metre times the motors'
    common span (2-D strips), else None."""
    thrust = getattr(result.metrics, "thrust", None)
    if thrust is None:
        return None
    if result.case.foil.span is not None:
        return float(thrust)
    spans = {m.span for m in result.case.motors.values()}
    return float(thrust) * spans.pop() if len(spans) == 1 else None


def battery(result: Any) -> tuple[dict[str, float] | None, str | None]:
    """The battery table of a run with ``[drive.*]`` tables (see the module notes) and a note
    saying what is left out; ``(None, reason)`` when a driven joint has no drive table.

    Only what means something is in the table: the joints' and hotel powers always; the total
    ``power`` and everything divided by it only where it is positive (the battery pays); range
    and thrust per power only where the fin's mean thrust is positive too (the fin pushes), and
    range, on a robot that is not self-propelled, only where that thrust holds the prescribed
    speed against the body's drag. What is left out is said in the note.
    """
    case: Case = result.case
    if not case.drive:
        return None, None
    free = {spec.name for spec in case.joints}
    out: dict[str, float] = {}
    for joint, design in (("sway", result.lateral), ("yaw", result.rotational)):
        if design is None or joint in free:  # does not move, or a passive free joint
            out[f"{joint}_power"] = 0.0
            continue
        if design.motor is None or design.best.energy is None:
            return None, (f"no battery table: the {joint} joint is driven but has no "
                          f"[drive.{joint}] table")
        out[f"{joint}_power"] = float(design.best.energy) / design.period
    robot = case.robot
    hotel = robot.hotel_power if robot is not None else 0.0
    out["hotel_power"] = hotel
    notes = [] if free.isdisjoint({"sway", "yaw"}) else [
        "battery: free joints are passive (no motor), their battery power is 0"]
    power = out["sway_power"] + out["yaw_power"] + hotel
    if not power > 0:
        notes.append(f"battery: the drives and the hotel draw no net power ({power:.4g} W: "
                     "the joints give back at least what they take), so the total power, "
                     "energy per metre, cost of transport, endurance, range and thrust per power "
                     "are left out")
        return out, "; ".join(notes)
    speed = case.fluid.speed
    out |= {"power": power, "energy_per_metre": power / speed}
    if robot is not None and robot.mass is not None:
        out["cost_of_transport"] = power / (robot.mass * GRAVITY * speed)
    if robot is not None and robot.battery_capacity is not None:
        out["endurance"] = robot.battery_capacity / power
    thrust = getattr(result.metrics, "thrust", None)
    whole = _whole_fin_thrust(result)
    if thrust is None or not thrust > 0:
        unit = "N" if case.foil.span is not None else "N/m"
        shown = "unknown" if thrust is None else f"{thrust:.4g} {unit}"
        notes.append(f"battery: the fin's mean thrust is not positive ({shown}: it makes "
                     "drag), so range and thrust per power are left out")
        return out, "; ".join(notes)
    if whole is not None:
        out["thrust_per_power"] = whole / power
    if robot is not None and robot.battery_capacity is not None:
        short = _short_of_drag(case, whole)
        if short is None:
            out["range"] = robot.battery_capacity * 3600.0 / power * speed / 1000.0
        else:
            notes.append(short)
    return out, "; ".join(notes) or None


def _short_of_drag(case: Case, thrust: float | None) -> str | None:
    """Why a range is left out on a robot that is not self-propelled: the fin's whole thrust
    ``thrust`` [N] below the body's drag at the prescribed speed; None when it holds the speed
    (or when the drag or the whole fin's thrust is unknown)."""
    robot = case.robot
    if robot is None or robot.self_propelled or not robot.has_drag or thrust is None:
        return None
    try:
        drag = body_drag(robot, case.fluid.speed, case.fluid.density)
    except SelfPropulsionError:  # outside the drag table: refused when the case is read
        return None
    if thrust >= drag * (1.0 - TOLERANCE):
        return None
    return (f"battery: the fin's thrust {thrust:.4g} N is below the body's drag {drag:.4g} N at "
            f"{case.fluid.speed:.4g} m/s, so the robot cannot hold that speed and the range is "
            "left out (robot.self_propelled = true finds the speed it can hold)")


@dataclass
class _Search:
    """The runs of one self-propulsion search, by speed."""

    case: Case
    run: Callable[[Case], Any]
    runs: dict[float, Any] = field(default_factory=dict)

    def at(self, speed: float) -> Any:
        if speed not in self.runs:
            self.runs[speed] = self.run(update_case(self.case, {"fluid.speed": speed}))
        return self.runs[speed]

    def residual(self, speed: float) -> tuple[float, float, float]:
        """(T - D, T, D) [N] at ``speed``."""
        robot = self.case.robot
        assert robot is not None
        drag = body_drag(robot, speed, self.case.fluid.density)  # outside the table: no run
        thrust = _whole_fin_thrust(self.at(speed))
        assert thrust is not None
        return thrust - drag, thrust, drag


class _Balanced(Exception):
    def __init__(self, speed: float) -> None:
        self.speed = speed


def _bracket(search: _Search, start: float) -> tuple[float, float]:
    """Speeds around the balance (the residual changes sign between them), or the balanced
    speed itself as ``(u, u)``."""
    r0, _, d0 = search.residual(start)
    if abs(r0) <= TOLERANCE * d0:
        return start, start
    factor = STEP if r0 > 0 else 1.0 / STEP  # more thrust than drag: faster
    speed, residual = start, r0
    for _ in range(STEPS):
        nxt = speed * factor
        try:
            r1 = search.residual(nxt)[0]
        except DivergenceError as exc:
            raise SelfPropulsionError(f"the run at {nxt:.4g} m/s failed while bracketing the "
                                      f"speed ({exc})") from None
        if (r1 > 0) != (residual > 0):
            return (min(speed, nxt), max(speed, nxt))
        speed, residual = nxt, r1
    lo, hi = sorted((start, speed))
    raise SelfPropulsionError(
        f"no forward speed from {lo:.4g} to {hi:.4g} m/s balances the fin's thrust and the body's "
        f"drag (thrust - drag = {r0:+.4g} N at {start:.4g} m/s, {residual:+.4g} N at "
        f"{speed:.4g} m/s): the fin {'always' if r0 > 0 else 'never'} out-thrusts the body there")


def self_propel(case: Case, run: Callable[[Case], Any]) -> tuple[Any, dict[str, Any]]:
    """The run at the self-propelled speed and the ``self_propulsion`` table: ``speed`` [m/s],
    ``thrust`` and ``drag`` [N] there, ``residual`` (T - D) / D [-], ``runs``, and
    ``bracket_low``, ``bracket_high`` [m/s]. ``run`` simulates a case at its prescribed speed.

    Raises
    ------
    caudal.errors.SelfPropulsionError
        When no speed in the bracket balances (see :func:`_bracket`).
    caudal.errors.CaseError
        ``fluid.speed``, the first guess, outside the robot's drag table (before any run).
    """
    assert case.robot is not None
    check_drag_speed(case.robot, case.fluid.speed)  # the first guess, before any run
    search = _Search(case, run)
    lo, hi = _bracket(search, case.fluid.speed)
    speed = lo
    if hi > lo:
        def f(u: float) -> float:
            r, _, d = search.residual(u)
            if abs(r) <= TOLERANCE * d:
                raise _Balanced(u)
            return r

        try:
            speed = float(brentq(f, lo, hi, xtol=1e-9 * hi, maxiter=60))
        except _Balanced as done:
            speed = done.speed
    residual, thrust, drag = search.residual(speed)
    if not abs(residual) <= TOLERANCE * drag * (1 + 1e-9) and not math.isclose(lo, hi):
        raise SelfPropulsionError(f"the search ended at {speed:.6g} m/s with thrust - drag = "
                                  f"{residual:+.3g} N, more than {100 * TOLERANCE:g} % of the "
                                  "drag")
    table = {"speed": speed, "thrust": thrust, "drag": drag, "residual": residual / drag,
             "runs": len(search.runs), "bracket_low": lo, "bracket_high": hi}
    return search.at(speed), table
