"""The one road from a case to the solver: a validated case -> the flow's foil, motion, settings.

Nothing else turns a case's motion and numerics into :mod:`caudal.flow` settings: the run
(:func:`caudal.simulation.simulate`), the validation cases, the Anderson comparison, the paper's
study and the benchmarks all build a :class:`caudal.config.Case` and come through here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from caudal.config.model import Case
from caudal.config.model import Foil as CaseFoil
from caudal.flow.drag import FRICTION_LAW_RANGE, DragLoads, profile_drag
from caudal.flow.geometry import joukowski_foil, leading_edge_x
from caudal.flow.kinematics import HarmonicMotion, Motion
from caudal.flow.leading_edge import LeadingEdgeSettings
from caudal.flow.march import FlowSettings, Foil
from caudal.flow.naca import naca_foil
from caudal.flow.outer_wake import SpanSettings, stations
from caudal.flow.periodic import PeriodicStop
from caudal.flow.planform import Planform
from caudal.flow.solver import FlowResult
from caudal.flow.wake import MergeSettings

FloatArray = NDArray[np.float64]

__all__ = ["FlowInputs", "flow_inputs", "SpanInputs", "span_inputs", "build_foil",
           "periodic_stop", "sampled_steps", "last_cycle", "section_foil", "build_settings",
           "drag_loads", "drag_note", "RELEASE_RULE", "SNAPSHOTS_PER_CYCLE"]

SNAPSHOTS_PER_CYCLE = 48
"""Wake snapshots stored over the last cycle (for the wake plot and animation)."""


RELEASE_RULE = {"joukowski": "local", "naca": "body"}
"""Release rule of new vortices per ``foil.profile`` (:class:`caudal.flow.march.FlowSettings`).
The NACA section's finite trailing-edge angle (rounded into a cusp only within ~1e-4 c) makes the
"local" rule's slip speed depend on the step: its C_T moved 18 % from 128 to 512 steps per cycle
(h* = 0.75, 5 deg, St_TE = 0.45) against 0.1 % with the "body" rule, which on the Joukowski
profile gives the "local" rule's results within 0.3 % (docs/theory.md, section 8)."""


def build_foil(case: Case) -> Foil:
    """Flow-solver foil of a case: the section's map (``foil.profile``) and the pivot position
    in the body frame (the root section of a fin with a span)."""
    return section_foil(case.foil)


def section_foil(f: CaseFoil, chord: float | None = None) -> Foil:
    """Flow-solver foil of the case's section, at its chord or at ``chord`` [m] (a strip of a
    finite-span fin: the pivot at the same fraction of the local chord)."""
    if chord is not None:
        f = replace(f, chord=chord)
    if f.profile == "naca":
        naca = naca_foil(f.chord, f.thickness)
        return Foil.from_map(naca, naca.leading_edge_x - f.pivot * f.chord, f.chord)
    cmap = joukowski_foil(f.chord, f.thickness)
    return Foil.from_map(cmap, leading_edge_x(cmap) - f.pivot * f.chord, f.chord)


def drag_loads(case: Case, heave_velocity: FloatArray, pitch: FloatArray,
               pitch_velocity: FloatArray, chord: float | None = None) -> DragLoads:
    """Profile-drag loads (``physics.viscous_drag``) per unit span of a case's motion history:
    hdot [m/s], theta [rad], thetadot [rad/s]; of the section at its chord or at ``chord`` [m]
    (a strip of a fin)."""
    f = case.foil if chord is None else replace(case.foil, chord=chord)
    return profile_drag(heave_velocity, pitch, pitch_velocity,
                        speed=case.fluid.speed, density=case.fluid.density,
                        viscosity=case.fluid.viscosity, chord=f.chord, thickness=f.thickness,
                        pivot_distance=f.pivot_distance)


def periodic_stop(case: Case) -> PeriodicStop | None:
    """When the case's run may stop (``numerics.periodic_tolerance``): None for an impulsive
    start, free joints, a tolerance of 0, or fewer cycles than the earliest stop."""
    n = case.numerics
    if (case.motion.kind != "harmonic" or case.joints or not n.periodic_tolerance
            or not n.steps_per_cycle):
        return None
    spc = int(round(n.steps_per_cycle))
    if abs(spc - n.steps_per_cycle) > 1e-9 * spc:
        return None  # a time step that does not divide the period: fixed cycles
    earliest = max(3, int(n.average_cycles or 1) + 1)
    if n.steps < (earliest + 1) * spc:
        return None
    return PeriodicStop(spc, float(n.periodic_tolerance), earliest, case.fluid.speed)


def sampled_steps(case: Case, n_steps: int) -> int:
    """The steps over whose last cycle the run checks sample the flow: ``n_steps``, or the end
    of the earliest cycle a periodic stop may end on (the run always gets there)."""
    stop = periodic_stop(case)
    return n_steps if stop is None else stop.min_cycles * stop.steps_per_cycle
def drag_note(case: Case) -> str | None:
    """A note when ``physics.viscous_drag`` is on at a Reynolds number ``U c / nu`` outside the
    friction law's range (:data:`caudal.flow.drag.FRICTION_LAW_RANGE`), or None."""
    if not case.physics.viscous_drag:
        return None
    reynolds = case.fluid.speed * case.foil.chord / case.fluid.viscosity
    lo, hi = FRICTION_LAW_RANGE
    if lo <= reynolds <= hi:
        return None
    where = (f"below {lo:g}, where a boundary layer is no longer thin against the chord"
             if reynolds < lo else f"above {hi:g}, beyond the measurements the law was fitted to")
    return (f"profile drag at the Reynolds number U c / nu = {reynolds:.3g}, {where}: the "
            "flat-plate friction law is extrapolated there (caudal/flow/drag.py), so the drag, "
            "and the C_T and C_P it enters, are not reliable")


def build_settings(case: Case) -> FlowSettings:
    """Flow settings of a case (numerics resolved by :mod:`caudal.config`). With a periodic stop
    the wake snapshots are taken over every cycle it may end on (:func:`last_cycle` keeps the
    last one's)."""
    n = case.numerics
    steps = n.steps
    stop = periodic_stop(case)
    if case.motion.kind == "harmonic" and n.steps_per_cycle:
        spc = n.steps_per_cycle
        every = max(1, int(round(spc / SNAPSHOTS_PER_CYCLE)))
        first = max(0, (steps if stop is None else sampled_steps(case, steps)) - int(round(spc)))
        snaps = tuple(range(first, steps + 1, every))
    else:
        snaps = tuple(int(round(x)) for x in np.linspace(0, steps, 9))
    merge = (MergeSettings(speed=case.fluid.speed) if n.wake_merge else None)
    return FlowSettings(speed=case.fluid.speed, density=case.fluid.density,
                        time_step=n.time_step, n_steps=steps,
                        core_radius=n.core_radius * case.foil.chord,
                        release_fraction=n.release_fraction, snapshot_steps=snaps, merge=merge,
                        wake_method=n.wake_method, threads=n.threads,
                        release_rule=RELEASE_RULE[case.foil.profile],
                        leading_edge=(LeadingEdgeSettings()
                                      if case.physics.leading_edge_shedding else None))


@dataclass(frozen=True)
class SpanInputs:
    """What the finite-span solver takes for one case (:func:`caudal.flow.lifting_line.
    simulate_span`): the planform, its numerics, each strip's section and settings (mid-span
    first), and the fin's motion."""

    planform: Planform
    span: SpanSettings
    foils: tuple[Foil, ...]
    settings: tuple[FlowSettings, ...]
    motion: Motion
    stop: PeriodicStop | None = None


def span_inputs(case: Case) -> SpanInputs:
    """The strips of a case with a span: the local chords of the stations, the core radius a
    fraction of each, one time step for all."""
    planform = case.foil.planform_of()
    if planform is None:
        raise ValueError("the case has no span (foil.span)")
    span = SpanSettings(case.numerics.span_stations, control=case.physics.span_control)
    base = build_settings(case)
    chords = stations(planform, span).chord
    foils = tuple(section_foil(case.foil, float(c)) for c in chords)
    settings = tuple(replace(base, core_radius=case.numerics.core_radius * float(c),
                             snapshot_steps=base.snapshot_steps if j == 0 else ())
                     for j, c in enumerate(chords))
    return SpanInputs(planform, span, foils, settings, case.motion, periodic_stop(case))


@dataclass(frozen=True)
class FlowInputs:
    """What the flow solvers take for one case: the section, the prescribed motion, the
    settings (:func:`caudal.flow.solver.simulate_flow` and its relatives) and when the run may
    stop (:func:`periodic_stop`)."""

    foil: Foil
    motion: Motion
    settings: FlowSettings
    stop: PeriodicStop | None = None


def flow_inputs(case: Case) -> FlowInputs:
    """The foil, motion and settings of a case."""
    return FlowInputs(build_foil(case), case.motion, build_settings(case), periodic_stop(case))


def last_cycle(flow: FlowResult, case: Case) -> FlowResult:
    """``flow`` with only the wake snapshots of its last cycle (a run that may have stopped
    early took them over every cycle it might have ended on)."""
    if periodic_stop(case) is None or not flow.snapshots:
        return flow
    period = 1.0 / case.motion.frequency if isinstance(case.motion, HarmonicMotion) else 0.0
    start = float(flow.time[-1]) - period * (1.0 + 1e-9)
    return replace(flow, snapshots=tuple(s for s in flow.snapshots if s.time >= start))
