"""Running a case with free joints: coupled foil-spring-water marching and its summary.

The joints' keys are validated by :mod:`caudal.config.joints`; the time marching is
:func:`caudal.flow.coupled.simulate_coupled`. Here a case's free joints become the flow's
:class:`caudal.flow.coupled.CoupledSettings`, and the run's realised motion and drive energies
become the summary entries ``realised`` and ``free_joints`` (registered in
:mod:`caudal.quantities`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Collection
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.config.model import Case
from caudal.drive.harmonics import cycle_window
from caudal.errors import DivergenceError
from caudal.flow.coupled import (
    ActuatorMotion,
    CoupledResult,
    CoupledSettings,
    FoilInertia,
    FreeJoint,
    check_settled,
    simulate_coupled,
)
from caudal.flow.kinematics import HarmonicMotion, Motion
from caudal.flow.linear import static_moment_derivative
from caudal.flow.march import FlowSettings, Foil
from caudal.flow.solver import FlowResult, Observer

__all__ = ["coupled_settings", "divergence_hint", "simulate_free_joints", "spring_hint"]



def coupled_settings(case: Case) -> CoupledSettings:
    """:class:`caudal.flow.coupled.CoupledSettings` of a case with free joints.

    Each free coordinate starts at rest relative to its actuator, at the static equilibrium of
    its springs: ``x(0) = k_s x_a(0) / (k + k_s)``, ``xdot(0) = k_s xdot_a(0) / (k + k_s)``
    (0 without springs).
    """
    assert isinstance(case.motion, HarmonicMotion)
    f = case.motion.frequency
    joints: dict[str, FreeJoint] = {}
    for spec in case.joints:
        act = ActuatorMotion.harmonic(spec.actuator_amplitude, f, spec.actuator_phase)
        total = spec.parallel_stiffness + spec.series_stiffness
        share = spec.series_stiffness / total if total > 0 else 0.0
        joints[spec.name] = FreeJoint(
            spec.parallel_stiffness, spec.damping, spec.series_stiffness, act,
            share * float(act.position(0.0)), share * float(act.velocity(0.0)))
    foil = case.foil
    return CoupledSettings(FoilInertia(*foil.per_metre_mass_inertia(), foil.x_cg),
                           sway=joints.get("sway"), yaw=joints.get("yaw"))


def integrated_loads(res: CoupledResult, coupled: CoupledSettings) -> FlowResult:
    """The flow record with each free joint's fluid load as the coupled marching integrated it.

    The marching balances the joint equations with the load's backward differences of the
    impulse (``force_y``, ``moment`` of :class:`caudal.flow.coupled.CoupledResult`); the flow
    record's central differences differ from them by a few per cent RMS at 256 steps per
    cycle, enough to show the water doing work on a spring-only joint that it does not do. The
    first sample, which has no backward difference, keeps the flow record's value.
    """
    loads: dict[str, NDArray[np.float64]] = {}
    for j, name, marched in ((0, "force_y", res.force_y), (1, "moment", res.moment)):
        if j in coupled.free:
            value = np.array(marched, dtype=float)
            value[0] = getattr(res.flow, name)[0]
            loads[name] = value
    return dataclasses.replace(res.flow, **loads)  # type: ignore[arg-type]
def divergence_hint(case: Case) -> str:
    """What to change when a run with free joints diverges or does not settle.

    A yaw spring (parallel and series together, the actuator held) softer than the water's
    static moment derivative about the pivot lets the foil diverge statically
    (:func:`spring_hint`): then the spring is the cause. Held statically, the foil diverges
    only through the time marching or a dynamic instability: then the time step comes first
    (at 48 ... 96 steps per cycle a case that runs at 128 diverges).
    """
    spring = spring_hint(case)
    if spring is not None:
        return spring
    n = case.numerics
    steps = f"{n.steps_per_cycle:.4g} steps per cycle" if n.steps_per_cycle else "this step"
    return (f"the springs hold the foil statically, so the likely cause is a time step too "
            f"coarse for the coupled response ({steps}): use more steps per cycle "
            "(numerics.steps_per_cycle, e.g. twice as many) or more cycles; if that does not "
            "help, add damping")


def spring_hint(case: Case) -> str | None:
    """The hint of :func:`divergence_hint` when a yaw spring (parallel and series together)
    is softer than the water's static moment derivative about the pivot
    (:func:`caudal.flow.linear.static_moment_derivative`, per metre of span); None when the
    springs hold the foil statically."""
    f = case.foil
    water = static_moment_derivative(density=case.fluid.density, speed=case.fluid.speed,
                                     chord=f.chord, pivot=f.pivot)
    for spec in case.joints:
        held = spec.parallel_stiffness + spec.series_stiffness
        if spec.name == "yaw" and held < water:
            return (f"the yaw springs (parallel + series {held:.3g} N m/rad per m) are softer "
                    f"than the water's static moment derivative about the pivot (about "
                    f"{water:.3g} N m/rad per m, flat-plate theory), which lets the foil "
                    "diverge: stiffen them (docs/theory.md, section 7)")
    return None


def simulate_free_joints(case: Case, foil: Foil, motion: Motion, settings: FlowSettings,
                         progress: Callable[[float], None] | None = None,
                         observer: Observer | None = None,
                         observe_steps: Collection[int] | None = None
                         ) -> tuple[FlowResult, dict[str, Any]]:
    """Run a case with free joints; return the flow result and its summary entries.

    Returns
    -------
    flow : caudal.flow.solver.FlowResult
        With the realised motion, and each free joint's load as the marching integrated it
        (:func:`integrated_loads`).
    summary : dict
        ``realised`` (first harmonics of h [m] and theta [deg] against cos(w t)) and
        ``free_joints`` (per free joint: actuator work per cycle [J/m] and mean power [W/m]
        through its series spring, the cycle-to-cycle change, and the Newton residual).

    Raises
    ------
    caudal.errors.DivergenceError
        If the coupled marching fails or a free coordinate does not settle into a periodic
        state within the simulated cycles (:func:`caudal.flow.coupled.check_settled`).
    """
    assert isinstance(case.motion, HarmonicMotion)
    coupled = coupled_settings(case)
    period = case.motion.period
    try:
        res = simulate_coupled(foil, motion, settings, coupled, progress, observer,
                               observe_steps=observe_steps)
        changes = check_settled(res, coupled, period, case.foil.chord)
    except DivergenceError as exc:
        raise DivergenceError(f"{exc}; {divergence_hint(case)}") from None
    fl = integrated_loads(res, coupled)
    return fl, free_summary(case, fl, res.actuator_power(), res.series_load, changes,
                            (res.residual, int(np.max(res.iterations))))


def free_summary(case: Case, fl: FlowResult, power: NDArray[np.float64],
                 series_load: NDArray[np.float64], changes: dict[str, float],
                 newton: tuple[float, int]) -> dict[str, Any]:
    """The summary entries ``realised`` and ``free_joints`` of a run with free joints: the
    realised first harmonics, each joint's actuator ``power`` and ``series_load`` histories
    (shape (2, n + 1): [W, N or N m] per metre in 2-D, the whole fin's for a fin), the
    cycle-to-cycle ``changes`` and the Newton residual and most iterations."""
    assert isinstance(case.motion, HarmonicMotion)
    period = case.motion.period
    win = cycle_window(fl.time, period, int(case.numerics.average_cycles or 1))
    h_amp, h_ph = win.harmonics(fl.heave).harmonic(1)
    th_amp, th_ph = win.harmonics(fl.pitch).harmonic(1)
    realised = {"h_amplitude": h_amp, "h_phase_deg": math.degrees(h_ph),
                "theta_amplitude_deg": math.degrees(th_amp), "theta_phase_deg": math.degrees(th_ph)}
    joints_out: dict[str, Any] = {}
    for spec in case.joints:
        j = 0 if spec.name == "sway" else 1
        mean_power = win.mean(power[j])
        joints_out[spec.name] = {
            "actuator_power": mean_power,
            "actuator_work_per_cycle": mean_power * period,
            "actuator_positive_work_per_cycle": win.mean(np.maximum(power[j], 0.0)) * period,
            "series_load_amplitude": win.harmonics(series_load[j]).harmonic(1)[0],
            "cycle_change": changes[spec.name],
        }
    joints_out["newton_residual"] = newton[0]
    joints_out["newton_iterations_max"] = newton[1]
    return {"realised": realised, "free_joints": joints_out}
