"""A vortex-lattice fin (``physics.finite_span = "vortex_lattice"``) with free joints.

:func:`caudal.flow.lattice.coupled.simulate_lattice_coupled` marches the lattice of
:func:`caudal.simulation.lattice.simulate_lattice_fin` (the same panels and the same time step,
:func:`caudal.simulation.lattice.lattice_steps`) with the fin's free joints; the joints are the
whole fin's as for the lifting line (:func:`caudal.simulation.free_fin.fin_coupled_settings`).
The run is held to the whole fin's power balance, each free coordinate to settling into a
periodic state and, over the last cycle, the whole fin to its energy balance
(:data:`caudal.simulation.free_fin.ENERGY_TOLERANCE`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from caudal.config.model import Case
from caudal.errors import DivergenceError
from caudal.flow.coupled import check_settled
from caudal.flow.drag import with_profile_drag
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.lattice.coupled import LatticeCoupledResult, simulate_lattice_coupled
from caudal.flow.lattice.mesh import build_lattice
from caudal.simulation.checks import check_value, power_balance
from caudal.simulation.free import free_summary, spring_hint
from caudal.simulation.free_fin import check_energy, fin_coupled_settings, last_cycle_energy
from caudal.simulation.lattice import _flow_record, _panel_drag, lattice_steps
from caudal.simulation.span import FinRun

__all__ = ["simulate_free_lattice_fin", "lattice_hint"]


def lattice_hint(case: Case) -> str:
    """What to change when a lattice fin's free joint diverges or does not settle: a yaw
    spring softer than the water's static moment (:func:`caudal.simulation.free.spring_hint`),
    else the lattice's time step (``numerics.lattice_ring_length``)."""
    spring = spring_hint(case)
    if spring is not None:
        return spring
    return (f"the springs hold the fin statically, so the likely cause is a time step too coarse "
            f"for the coupled response: shorten the lattice's step (numerics.lattice_ring_length, "
            f"now {case.numerics.lattice_ring_length:g} of the chord per step) or add cycles; if "
            "that does not help, add damping")


def run_free_lattice(case: Case, progress: Callable[[float], None] | None = None
                     ) -> LatticeCoupledResult:
    """The coupled lattice run of a harmonic case with free joints (no checks)."""
    motion = case.motion
    assert isinstance(motion, HarmonicMotion)
    planform = case.foil.planform_of()
    assert planform is not None
    lattice = build_lattice(planform, case.foil.pivot, case.numerics.chordwise_panels,
                            case.numerics.spanwise_panels)
    time_step, steps = lattice_steps(case, planform.area / planform.span)
    t = time_step * np.arange(steps + 1, dtype=np.float64)
    return simulate_lattice_coupled(lattice, motion.state(t), case.fluid.speed,
                                    case.fluid.density, time_step, fin_coupled_settings(case),
                                    progress)


def simulate_free_lattice_fin(case: Case, progress: Callable[[float], None] | None = None
                              ) -> FinRun:
    """Run a lattice fin with free joints (module notes); the record's loads the whole fin's
    [N, N m], its ``free_joints`` the summary of :func:`caudal.simulation.free.free_summary`
    with ``free_joints.energy_balance``.

    Raises
    ------
    caudal.errors.DivergenceError
        If the marching fails, a free joint does not settle, or the whole fin's energy or
        power balance fails its check.
    """
    motion = case.motion
    assert isinstance(motion, HarmonicMotion)
    coupled = fin_coupled_settings(case)
    try:
        res = run_free_lattice(case, progress)
        flow = _flow_record(res.run, case)
        changes = check_settled(flow, coupled, motion.period, case.foil.chord)
    except DivergenceError as exc:
        raise DivergenceError(f"{exc}; {lattice_hint(case)}") from None
    terms = last_cycle_energy(flow, np.vstack([flow.force_y, flow.moment]), coupled,
                              (res.actuator_position, res.actuator_velocity), motion.period)
    residual = check_energy(terms, "shorten the lattice's time step (numerics."
                                   "lattice_ring_length, now "
                                   f"{case.numerics.lattice_ring_length:g})")
    checks = {"power_balance": power_balance(case, flow)}
    try:
        check_value("power_balance", checks["power_balance"])
    except DivergenceError as exc:
        raise DivergenceError(f"the whole fin (vortex lattice): {exc}") from None
    summary = free_summary(case, flow, res.actuator_power(), res.series_load, changes,
                           (res.residual, int(np.max(res.iterations))))
    summary["free_joints"]["energy_balance"] = residual
    planform = res.run.lattice.planform
    if case.physics.viscous_drag:
        flow = with_profile_drag(flow, _panel_drag(case, res.run.lattice, flow))
    return FinRun(flow, planform, "vortex_lattice", checks, None, summary)
