"""Running a fin through the vortex lattice (``physics.finite_span = "vortex_lattice"``).

The fin's mean surface as :func:`caudal.flow.lattice.mesh.build_lattice` of the case's
planform, pivot and ``numerics.chordwise_panels`` x ``numerics.spanwise_panels``, marched by
:func:`caudal.flow.lattice.unsteady.simulate_lattice` at its own time step
(:func:`lattice_steps`: the shed ring a fixed fraction of the chord long, not the 2-D march's
step); the record is
a :class:`caudal.simulation.span.FinRun` whose loads are the whole fin's [N, N m], as the
lifting line's. The lattice is thin: ``foil.thickness`` and ``foil.profile`` do not enter
(docs/theory.md, section 11). With ``physics.viscous_drag`` each spanwise panel's strip adds
its section's profile drag at its chord.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from caudal.config.model import Case
from caudal.errors import DivergenceError
from caudal.flow.drag import DragLoads, with_profile_drag
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.lattice.mesh import Lattice, build_lattice
from caudal.flow.lattice.unsteady import LatticeRun, simulate_lattice
from caudal.flow.solver import FlowResult
from caudal.simulation.build import drag_loads
from caudal.simulation.checks import check_value, power_balance
from caudal.simulation.span import FinRun

__all__ = ["simulate_lattice_fin", "lattice_steps", "WAKE_LENGTH", "MIN_STEPS_PER_CYCLE"]

WAKE_LENGTH = 0.125
"""The default of ``numerics.lattice_ring_length``, the lattice's time step: the ring shed each
step is this fraction of the mean chord long (``U dt = WAKE_LENGTH c``). With the wake started
a fraction of ``U dt`` behind the trailing edge
(:data:`caudal.flow.lattice.unsteady.SHED_FRACTION`) the answer no longer depends on the shed
ring's length over a panel's; at this step it is within 1 % of its limit in the time step
(docs/theory.md, section 11)."""

MIN_STEPS_PER_CYCLE = 32
"""Fewest lattice steps per motion cycle (a fast, short fin would otherwise get too few for the
cycle's loads and the drives' derivatives)."""


def lattice_steps(case: Case, mean_chord: float) -> tuple[float, int]:
    """The lattice's time step [s] and number of steps for ``case``: harmonic motion takes
    ``numerics.lattice_ring_length`` (default :data:`WAKE_LENGTH`; at least
    :data:`MIN_STEPS_PER_CYCLE` steps per cycle) over the case's cycles; an impulsive start the
    case's own step."""
    motion, n = case.motion, case.numerics
    if not isinstance(motion, HarmonicMotion) or n.cycles is None:
        return n.time_step, n.steps
    per_cycle = max(MIN_STEPS_PER_CYCLE,
                    int(np.ceil(motion.period * case.fluid.speed
                                / (n.lattice_ring_length * mean_chord))))
    return motion.period / per_cycle, int(n.cycles) * per_cycle


def simulate_lattice_fin(case: Case,
                         progress: Callable[[float], None] | None = None) -> FinRun:
    """Run a case with a span through the vortex lattice (see the module notes).

    Raises
    ------
    caudal.errors.DivergenceError
        If a load is not finite or the whole fin's power balance fails its check.
    """
    planform = case.foil.planform_of()
    assert planform is not None
    lattice = build_lattice(planform, case.foil.pivot, case.numerics.chordwise_panels,
                            case.numerics.spanwise_panels)
    time_step, steps = lattice_steps(case, planform.area / planform.span)
    run = simulate_lattice(lattice, case.motion, case.fluid.speed, case.fluid.density,
                           time_step, steps + 1)
    if progress is not None:
        progress(1.0)
    if not np.all(np.isfinite(run.force_x) & np.isfinite(run.force_y)
                  & np.isfinite(run.moment)):
        raise DivergenceError("the vortex lattice's loads are not finite")
    flow = _flow_record(run, case)
    checks = {"power_balance": power_balance(case, flow)}
    try:
        check_value("power_balance", checks["power_balance"])
    except DivergenceError as exc:
        raise DivergenceError(f"the whole fin (vortex lattice): {exc}") from None
    if case.physics.viscous_drag:
        flow = with_profile_drag(flow, _panel_drag(case, lattice, flow))
    return FinRun(flow, planform, "vortex_lattice", checks, None)


def _flow_record(run: LatticeRun, case: Case) -> FlowResult:
    """The lattice's histories as a flow record: the trailing edge's lateral position and the
    circulation shed at mid-span's chord line (the middle trailing-edge ring's change per
    step, times the span for a whole-fin measure)."""
    arm = (1.0 - case.foil.pivot) * case.foil.chord
    lattice = run.lattice
    middle = lattice.rings - lattice.spanwise + lattice.spanwise // 2
    shed = np.diff(run.gamma[:, middle], prepend=0.0)
    return FlowResult(
        time=run.time, heave=run.heave, heave_velocity=run.heave_velocity,
        heave_acceleration=run.heave_acceleration, pitch=run.pitch,
        pitch_velocity=run.pitch_velocity, pitch_acceleration=run.pitch_acceleration,
        force_x=run.force_x, force_y=run.force_y, moment=run.moment,
        te_y=run.heave - arm * np.sin(run.pitch), impulse=run.impulse,
        angular_impulse=np.full(run.time.size, np.nan), shed_gamma=shed)


def _panel_drag(case: Case, lattice: Lattice, flow: FlowResult) -> DragLoads:
    """Each spanwise panel's strip of profile drag at its mid-chord, summed [N, N m]."""
    z = lattice.grid[0, :, 2]
    width, middle = np.diff(z), 0.5 * (z[1:] + z[:-1])
    chords = lattice.planform.chord(middle)
    parts = [drag_loads(case, flow.heave_velocity, flow.pitch, flow.pitch_velocity, float(c))
             for c in chords]

    def total(name: str) -> np.ndarray:
        return np.asarray(sum(w * getattr(d, name) for w, d in zip(width, parts, strict=True)))

    return dataclasses.replace(parts[0], force_x=total("force_x"), force_y=total("force_y"),
                               moment=total("moment"),
                               coefficient=total("coefficient") / float(np.sum(width)))
