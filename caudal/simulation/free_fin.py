"""A fin (``foil.span``) with free joints: the lifting line and the joints stepped together.

:func:`caudal.flow.coupled_span.simulate_span_coupled` marches the strips of
:func:`caudal.simulation.build.span_inputs` with the fin's free joints. The joint is one
rigid-body degree of freedom of the whole fin: its mass and moment of inertia are the whole
fin's (:func:`fin_inertia`: ``foil.fin_mass`` and ``foil.fin_inertia``, or the per-metre keys
times the span), its springs and damper the whole fin's (the ``[joints.*]`` keys,
per metre of span, times the span). Every strip is held to the run checks, the whole fin to its
power balance and, over the last cycle, to its energy balance (:data:`ENERGY_TOLERANCE`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.config.model import Case
from caudal.errors import DivergenceError
from caudal.flow.checks import CheckRecorder
from caudal.flow.coupled import CoupledSettings, FoilInertia, check_settled
from caudal.flow.coupled_span import FinCoupledResult, energy_balance, simulate_span_coupled
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.lifting_line import SpanResult
from caudal.flow.solver import FlowResult
from caudal.simulation.build import span_inputs
from caudal.simulation.checks import recorder_for
from caudal.simulation.free import coupled_settings, divergence_hint, free_summary

__all__ = ["ENERGY_TOLERANCE", "check_energy", "fin_coupled_settings", "fin_inertia",
           "last_cycle_energy", "simulate_free_fin"]

ENERGY_TOLERANCE = 0.005
"""Largest energy-balance residual of a fin with free joints over the last cycle, per the
absolute work of the water and the actuators on the free joints in that cycle [-]."""


def fin_inertia(case: Case) -> FoilInertia:
    """The whole fin's mass [kg], moment of inertia about the pivot axis [kg m^2] and x_G [m]:
    ``foil.fin_mass`` and ``foil.fin_inertia``, or ``foil.mass`` and ``foil.inertia`` (per
    metre of span) times the span (:meth:`caudal.config.model.Foil.fin_mass_inertia`)."""
    f = case.foil
    return FoilInertia(*f.fin_mass_inertia(), f.x_cg)


def fin_coupled_settings(case: Case) -> CoupledSettings:
    """:func:`caudal.simulation.free.coupled_settings` for the whole fin: the springs and the
    damper (per metre of span in ``[joints.*]``) times the span, the fin's inertia."""
    per_metre = coupled_settings(case)
    b = case.foil.span
    assert b is not None

    def whole(joint: Any) -> Any:
        if joint is None:
            return None
        return dataclasses.replace(joint, parallel_stiffness=b * joint.parallel_stiffness,
                                   damping=b * joint.damping,
                                   series_stiffness=b * joint.series_stiffness)

    return dataclasses.replace(per_metre, inertia=fin_inertia(case), sway=whole(per_metre.sway),
                               yaw=whole(per_metre.yaw))


def simulate_free_fin(case: Case, progress: Callable[[float], None] | None = None
                      ) -> tuple[SpanResult, FlowResult, list[CheckRecorder], dict[str, Any]]:
    """Run a fin with free joints.

    Returns
    -------
    result : SpanResult
        The lifting line's record with the realised motion.
    flow : FlowResult
        Its flow record with the free joints' loads as the marching balanced them
        (:func:`marched_flow`), the whole fin's [N, N m].
    recorders : list
        The strips' check recorders (for :func:`caudal.simulation.checks.check_flow`).
    summary : dict
        ``realised`` and ``free_joints`` (:func:`caudal.simulation.free.free_summary`, the whole
        fin's [W, J, N or N m]) with ``free_joints.energy_balance``.

    Raises
    ------
    caudal.errors.DivergenceError
        If the marching fails, a free joint does not settle, or the energy balance does not
        close within :data:`ENERGY_TOLERANCE`.
    """
    motion = case.motion
    assert isinstance(motion, HarmonicMotion)
    inputs = span_inputs(case)
    coupled = fin_coupled_settings(case)
    recorders = [recorder_for(case, f, s) for f, s in zip(inputs.foils, inputs.settings,
                                                          strict=True)]
    first = inputs.settings[0]
    time = first.time_step * np.arange(first.n_steps + 1, dtype=np.float64)
    try:
        res = simulate_span_coupled(inputs.foils, inputs.planform, inputs.span,
                                    motion.state(time), inputs.settings, coupled, progress,
                                    recorders)
        changes = check_settled(res.span.flow, coupled, motion.period, case.foil.chord)
    except DivergenceError as exc:
        raise DivergenceError(f"{exc}; {divergence_hint(case)}") from None
    residual = check_energy(fin_energy(res, coupled, motion.period),
                            "use more steps per cycle")
    flow = marched_flow(res, coupled)
    summary = free_summary(case, flow, res.actuator_power(),
                           res.series_load, changes,
                           (res.residual, int(np.max(res.iterations))))
    summary["free_joints"]["energy_balance"] = residual
    return res.span, flow, recorders, summary


def marched_flow(res: FinCoupledResult, coupled: CoupledSettings) -> FlowResult:
    """The fin's flow record with each free joint's load as the marching balanced it (see
    :func:`caudal.simulation.free.integrated_loads`)."""
    flow = res.span.flow
    loads: dict[str, Any] = {}
    for j, name, marched in ((0, "force_y", res.force_y), (1, "moment", res.moment)):
        if j in coupled.free:
            value = np.array(marched, dtype=float)
            value[0] = getattr(flow, name)[0]
            loads[name] = value
    return dataclasses.replace(flow, **loads)


def fin_energy(res: FinCoupledResult, coupled: CoupledSettings, period: float
               ) -> dict[str, float]:
    """:func:`caudal.flow.coupled_span.energy_balance` over the last cycle of a fin's run."""
    return last_cycle_energy(res.span.flow, np.vstack([res.force_y, res.moment]), coupled,
                             (res.actuator_position, res.actuator_velocity), period)


def last_cycle_energy(flow: FlowResult, fluid: NDArray[np.float64], coupled: CoupledSettings,
                      actuator: tuple[NDArray[np.float64], NDArray[np.float64]],
                      period: float) -> dict[str, float]:
    """:func:`caudal.flow.coupled_span.energy_balance` over the last cycle of a run whose
    record is ``flow`` (the realised motion), ``fluid`` the water's Y [N] and M [N m] as the
    marching balanced them and ``actuator`` the actuators' positions and rates, each shape
    (2, n)."""
    f = flow
    k = np.flatnonzero(f.time >= f.time[-1] - period * (1.0 + 1e-9))  # the last cycle
    motion = (np.vstack([f.heave, f.pitch])[:, k], np.vstack([f.heave_velocity,
                                                             f.pitch_velocity])[:, k],
              np.vstack([f.heave_acceleration, f.pitch_acceleration])[:, k])
    return energy_balance(f.time[k], motion, fluid[:, k], coupled,
                          (actuator[0][:, k], actuator[1][:, k]))


def check_energy(terms: dict[str, float], advice: str) -> float:
    """The energy balance's residual per the absolute work (:func:`last_cycle_energy`) [-].

    Raises
    ------
    caudal.errors.DivergenceError
        If it exceeds :data:`ENERGY_TOLERANCE` (``advice``: what to refine).
    """
    residual = abs(terms["balance"]) / terms["absolute"] if terms["absolute"] > 0 else 0.0
    if not residual <= ENERGY_TOLERANCE:
        raise DivergenceError(
            f"the whole fin's energy balance over the last cycle does not close: the water's "
            f"and the actuators' work on the free joints less the damper's and the change of "
            f"the springs' and the fin's energy is {100 * residual:.3g} % of their absolute "
            f"work (allowed {100 * ENERGY_TOLERANCE:g} %); {advice}")
    return residual
