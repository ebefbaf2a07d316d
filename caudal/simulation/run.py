"""Run one case: flow, run checks, metrics and, for harmonic motion, both joints' designs.

The flow runs once per motion; the actuator and spring analysis of both joints is a cheap
post-process of its loads (:mod:`caudal.drive`), so a study of springs never re-runs the vortex
code.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from caudal.config.joints import check_free_joint_options
from caudal.config.limits import check_limits
from caudal.config.model import Case
from caudal.config.model import Foil as CaseFoil
from caudal.config.parse import default_case
from caudal.drive import JointDesign, actuator_load, design_joint, inertial_loads
from caudal.drive.harmonics import cycle_window
from caudal.drive.motor.battery import exceeded_text
from caudal.flow.drag import with_profile_drag
from caudal.flow.kinematics import HarmonicMotion, ImpulsiveStart
from caudal.flow.solver import FlowResult, simulate_flow
from caudal.simulation.build import drag_loads, drag_note, flow_inputs, last_cycle
from caudal.simulation.checks import check_flow, recorder_for
from caudal.simulation.metrics import (
    efficiency_note,
    harmonic_metrics,
    leading_edge_note,
    steady_metrics,
)
from caudal.simulation.results import CaseResult
from caudal.simulation.robot import SURGE_NOTE, battery, self_propel

if TYPE_CHECKING:  # pragma: no cover
    from caudal.simulation.span import FinRun

__all__ = ["simulate", "joint_moves", "TUNING_COST", "JOINT_AT_REST"]

FloatArray = NDArray[np.float64]

TUNING_COST = "stored_energy"
"""Spring designs in summaries charge the tuning mechanism for the positive work it does
(it cannot regenerate either); see docs/energy.md."""


def simulate(case: Case, progress: Callable[[float], None] | None = None, *,
             force: bool = False) -> CaseResult:
    """Run one case: flow, metrics and, for harmonic motion, the spring design of both joints.

    Parameters
    ----------
    case : Case
        A validated case (:func:`caudal.config.load_case`).
    progress : callable, optional
        Receives the completed fraction of the flow simulation.
    force : bool
        Start a case beyond the size limits of :mod:`caudal.config.limits` (``caudal run
        --force``); one beyond the machine's memory is refused all the same.

    Raises
    ------
    TypeError
        If ``case`` is not a :class:`caudal.config.Case` or ``progress`` is not callable.
    caudal.errors.CaseError
        Before any work, if the case exceeds the size limits (:func:`check_limits`).
    caudal.errors.DivergenceError
        If the flow diverges or a run check (:mod:`caudal.simulation.checks`) fails.
    """
    _check_arguments(case, progress)
    check_limits(case, force=bool(force))
    check_free_joint_options(case.joints, case.foil.profile, case.physics.viscous_drag,
                             case.physics.leading_edge_shedding)
    if case.robot is not None and case.robot.free_swimming:
        from caudal.simulation.free_swim import swim_free

        return swim_free(case, lambda c: _simulate_at_speed(c, progress, designed=False),
                         lambda c: _simulate_at_speed(c, progress))
    if case.robot is not None and case.robot.self_propelled:
        # the search needs only the thrust: the joints are designed once, at the found speed
        found, table = self_propel(case, lambda c: _simulate_at_speed(c, progress,
                                                                      designed=False))
        found = _designed(found)
        return dataclasses.replace(found, self_propulsion=table,
                                   notes=(*found.notes, SURGE_NOTE))
    return _simulate_at_speed(case, progress)


def _simulate_at_speed(case: Case, progress: Callable[[float], None] | None,
                       designed: bool = True) -> CaseResult:
    """:func:`simulate` at the case's forward speed (``fluid.speed``); without the joints'
    spring and drive designs unless ``designed`` (:func:`_designed` adds them)."""
    t0 = time.perf_counter()
    flow, checks, free, fin = _flow_of(case, progress)
    wall = time.perf_counter() - t0
    f = case.foil
    # a fin's inertial loads are the whole fin's: its mass and inertia about the pivot axis
    mass, inertia = f.fin_mass_inertia() if f.span is not None else f.per_metre_mass_inertia()
    fi, mi = inertial_loads(flow.heave_acceleration, flow.pitch, flow.pitch_velocity,
                            flow.pitch_acceleration, mass=mass, inertia=inertia, x_cg=f.x_cg)
    area = fin.planform.area if fin is not None else None
    span_notes = [_span_note(case, fin)]
    m = case.motion
    if isinstance(m, ImpulsiveStart):
        steady = steady_metrics(flow, density=case.fluid.density, speed=case.fluid.speed,
                                chord=f.chord, area=area)
        return CaseResult(case, flow, steady, None, None, fi, mi, wall, checks,
                          tuple(n for n in (drag_note(case), *span_notes) if n), fin=fin)
    h0 = free["realised"]["h_amplitude"] if "sway" in {j.name for j in case.joints} else m.h0
    metrics = harmonic_metrics(flow, density=case.fluid.density, speed=case.fluid.speed,
                               chord=f.chord, h0=h0, frequency=m.frequency,
                               average_cycles=int(case.numerics.average_cycles or 1), area=area)
    notes = [n for n in (efficiency_note(metrics),
                         leading_edge_note(metrics, case.physics.leading_edge_shedding),
                         chord_note(case), drag_note(case)) if n]
    result = CaseResult(case, flow, metrics, None, None, fi, mi, wall, checks,
                        tuple(notes + span_notes), free, fin)  # the span's note last
    return _designed(result) if designed else result


def _designed(result: CaseResult) -> CaseResult:
    """A harmonic run's result with the joints' spring and drive designs, their notes (before
    the span's note, the last) and the battery's note."""
    case = result.case
    notes = list(result.notes[:-1])
    designs = _designs(case, result.flow, (result.inertial_force, result.inertial_moment),
                       result.whole_fin, notes)
    out = dataclasses.replace(result, lateral=designs[0], rotational=designs[1],
                              notes=(*notes, result.notes[-1]))
    note = battery(out)[1]
    return out if note is None else dataclasses.replace(out, notes=(*out.notes, note))


def _flow_of(case: Case, progress: Callable[[float], None] | None
             ) -> tuple[FlowResult, dict[str, float], dict[str, Any], FinRun | None]:
    """The flow record (a fin's loads whole-fin), the run checks, the free joints' summary
    entries and the fin's run (None without a span)."""
    # the fin and free-joint solvers are imported where a case needs them: a 2-D section with
    # prescribed joints (the default case) runs without loading them
    if case.physics.finite_span == "vortex_lattice":
        from caudal.simulation.lattice import simulate_lattice_fin
        from caudal.simulation.lattice_free import simulate_free_lattice_fin

        fin = (simulate_free_lattice_fin(case, progress) if case.joints
               else simulate_lattice_fin(case, progress))
        return fin.flow, fin.checks, fin.free_joints, fin
    if case.foil.span is not None:
        from caudal.simulation.span import simulate_fin

        fin = simulate_fin(case, progress)
        return fin.flow, fin.checks, fin.free_joints, fin
    inputs = flow_inputs(case)
    foil, settings = inputs.foil, inputs.settings
    recorder = recorder_for(case, foil, settings)
    free: dict[str, Any] = {}
    if case.joints:  # free joints: coupled foil-spring-water marching
        from caudal.simulation.free import simulate_free_joints

        flow, free = simulate_free_joints(case, foil, inputs.motion, settings, progress,
                                          recorder, recorder.steps)
    else:
        flow = last_cycle(simulate_flow(foil, inputs.motion, settings, progress,
                                        observer=recorder, stop=inputs.stop,
                                        observe_steps=recorder.steps), case)
    checks = check_flow(case, flow, recorder).as_dict()
    if case.physics.viscous_drag:  # added after the checks, which concern the inviscid flow
        flow = with_profile_drag(flow, drag_loads(case, flow.heave_velocity, flow.pitch,
                                                  flow.pitch_velocity))
    return flow, checks, free, None


def _span_note(case: Case, fin: FinRun | None) -> str:
    """What the loads are for: per metre of a 2-D section, or the whole fin."""
    if fin is None:
        return ("2-D: loads, powers and energies per metre of span, no tip losses (give "
                "foil.span for a fin)")
    pf = fin.planform
    how = ("unsteady lifting line, " f"{case.numerics.span_stations} strips per half span"
           if fin.model == "lifting_line" else
           f"vortex lattice, {case.numerics.chordwise_panels} x {case.numerics.spanwise_panels} "
           "rings, thin fin" if fin.model == "vortex_lattice"
           else "2-D strips side by side, no tip losses")
    return (f"whole fin: span {pf.span:.4g} m, {pf.shape} planform, aspect ratio "
            f"{pf.aspect_ratio:.3g} ({how}); loads, powers, energies and the spring and drive "
            "designs are the whole fin's" + _low_aspect_text(case, fin))


LOW_ASPECT_RATIO = 3.0
"""Below this aspect ratio the lifting line's two rules for where the 3-D correction is taken
bracket the 3-D panels rather than agree with them (docs/validation.md, section 8.4), and the
vortex lattice is the model of the fin (docs/theory.md, section 11)."""


def _low_aspect_text(case: Case, fin: FinRun) -> str:
    """The bracket of a lifting-line fin below :data:`LOW_ASPECT_RATIO`; "" otherwise."""
    ar = fin.planform.aspect_ratio
    if fin.model != "lifting_line" or ar >= LOW_ASPECT_RATIO:
        return ""
    rule = case.physics.span_control
    end = ("the upper estimate of the thrust; physics.span_control = \"three_quarter\" gives "
           "the lower one" if rule != "three_quarter" else
           "the lower estimate of the thrust; the default physics.span_control = \"line\" "
           "gives the upper one")
    return (f". Aspect ratio {ar:.3g} < {LOW_ASPECT_RATIO:g}: the lifting line's 3-D "
            f"correction is not small here, and this run (span_control = \"{rule}\") is {end}; "
            "the 3-D panels lie between the two (docs/validation.md, section 8.4). "
            "physics.finite_span = \"vortex_lattice\" models the fin's surface (within 5 % of "
            "the panels' thrust ratio at aspect ratio 2; docs/theory.md, section 11)")


def _designs(case: Case, flow: FlowResult, inertial: tuple[FloatArray, FloatArray],
             whole_fin: bool, notes: list[str]) -> list[JointDesign | None]:
    """Spring and drive design of each joint from the run's own load: per metre of span for a
    2-D section (a drive table's span multiplies it), the whole fin's with a span
    (``whole_fin``: the design is the whole fin's, and its motor carries the load as it is)."""
    m = case.motion
    assert isinstance(m, HarmonicMotion)
    win = cycle_window(flow.time, m.period, 1)
    t = flow.time[win.index]
    designs: list[JointDesign | None] = []
    motors = case.motors
    fi, mi = inertial
    loads = (("lateral", flow.heave, actuator_load(fi, flow.force_y), "sway"),  # Eq. (20)
             ("rotational", flow.pitch, actuator_load(mi, flow.moment), "yaw"))  # Eq. (21)
    for dof, x, load, joint in loads:
        if joint_moves(x[win.index], case.foil.chord if dof == "lateral" else 1.0):
            designs.append(design_joint(t, x[win.index], load[win.index], dof=dof,
                                        tuning_cost=TUNING_COST, motor=motors.get(joint),
                                        speed=case.fluid.speed, whole_fin=whole_fin))
        else:
            designs.append(None)
            notes.append(f"the {dof} joint does not move (amplitude {np.ptp(x) / 2:.3g} "
                         f"{'m' if dof == 'lateral' else 'rad'}): no spring design")
    notes += [n for n in (motor_limit_note(d) for d in designs) if n]
    return designs


def chord_note(case: Case) -> str | None:
    """A note when the chord differs from the paper's while the foil's mass or inertia keeps the
    paper's value (the defaults belong to the paper's 0.1 m foil); None otherwise.

    The note gives the values of a geometrically similar foil of the same density: the mass per
    span scales with c^2 and the moment of inertia per span with c^4.
    """
    paper = _paper_foil()
    foil = case.foil
    if foil.chord == paper.chord:
        return None
    scale = foil.chord / paper.chord
    kept = [(name, value, unit, power) for name, value, unit, power in (
        ("mass", paper.mass, "kg/m", 2), ("inertia", paper.inertia, "kg m^2/m", 4))
        if value is not None and getattr(foil, name) == value]  # None: the fin's given whole
    if not kept:
        return None
    kept_text = " and ".join(f"foil.{n} = {v:g} {u}" for n, v, u, _ in kept)
    similar = ", ".join(f"foil.{n} = {v * scale**p:.4g} {u}" for n, v, u, p in kept)
    return (f"foil.chord = {foil.chord:g} m differs from the paper's {paper.chord:g} m, but "
            f"{kept_text} keep the paper's value{'s' if len(kept) > 1 else ''} for its "
            f"{paper.chord:g} m foil; give your foil's (a similar foil of the same density: "
            f"{similar})")


@functools.cache
def _paper_foil() -> CaseFoil:
    """The embedded default case's foil (parsed once: a frozen dataclass)."""
    return default_case().foil


def motor_limit_note(design: JointDesign | None) -> str | None:
    """A run note when the recommended drive of a joint exceeds a limit of its motor, naming
    the other schemes that exceed one too; None when none does (or there is no motor)."""
    if design is None or design.motor is None or design.electrical is None:
        return None
    best = design.best.scheme
    others = [n for n, d in design.electrical.items() if d.energy.exceeded and n != best]
    text = exceeded_text(design.electrical[best].energy, design.motor)
    if not text and not others:
        return None
    joint = "sway" if design.dof == "lateral" else "yaw"
    head = (f"the {joint} motor ([drive.{joint}]) with the recommended drive ({best}): {text}"
            if text else f"the {joint} motor ([drive.{joint}]): the recommended drive ({best}) "
            "is within its limits")
    tail = f"; schemes over a limit: {', '.join(others)}" if others else ""
    return head + tail


JOINT_AT_REST = 1e-9
"""A joint whose displacement range over the analysed cycle is below this fraction of its scale
(the chord for sway, 1 rad for yaw) does not move: it has no spring design."""


def joint_moves(displacement: NDArray[np.float64], scale: float) -> bool:
    """Whether a joint's displacement [m or rad] varies by more than :data:`JOINT_AT_REST`
    of ``scale`` [m or rad]."""
    return bool(np.ptp(displacement) > JOINT_AT_REST * scale)


def _check_arguments(case: object, progress: object) -> None:
    if not isinstance(case, Case):
        hint = (" (load a case file with caudal.load_case(path))"
                if isinstance(case, str | Path) else "")
        raise TypeError(f"simulate() takes a caudal.config.Case as case, got "
                        f"{type(case).__name__}{hint}")
    if progress is not None and not callable(progress):
        raise TypeError(f"simulate() progress must be callable or None, got "
                        f"{type(progress).__name__}")
