"""Running a fin with a span (``foil.span``): the lifting-line model or strips side by side.

``physics.finite_span = "lifting_line"`` runs :func:`caudal.flow.lifting_line.simulate_span`
with the strips of :func:`caudal.simulation.build.span_inputs`, holds every strip to the run
checks, and adds each strip's profile drag with ``physics.viscous_drag``; ``"strip"`` runs the
2-D section once and multiplies its loads by the span (no tip losses, for comparison). Either
way the flow record's loads are the whole fin's [N, N m].
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.config.model import Case
from caudal.errors import DivergenceError
from caudal.flow.drag import DragLoads, with_profile_drag
from caudal.flow.lifting_line import SpanResult, simulate_span
from caudal.flow.planform import Planform
from caudal.flow.solver import FlowResult, simulate_flow
from caudal.simulation.build import drag_loads, flow_inputs, last_cycle, span_inputs
from caudal.simulation.checks import check_flow, check_value, power_balance, recorder_for
from caudal.simulation.free import simulate_free_joints
from caudal.simulation.free_fin import simulate_free_fin

__all__ = ["FinRun", "simulate_fin"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FinRun:
    """A fin's run.

    Attributes
    ----------
    flow : FlowResult
        Motion and the whole fin's loads [N, N m] (profile drag included when asked for).
    planform : Planform
    model : str
        ``"lifting_line"`` or ``"strip"``.
    checks : dict
        The run checks' residuals, the largest over the strips.
    strips : SpanResult or None
        The lifting-line record (circulation, onset flow and loads per station), None for
        ``"strip"``.
    free_joints : dict
        With free joints: the summary's ``realised`` motion and ``free_joints`` energies (the
        whole fin's); empty otherwise.
    """

    flow: FlowResult
    planform: Planform
    model: str
    checks: dict[str, float]
    strips: SpanResult | None
    free_joints: dict[str, Any] = field(default_factory=dict)


def simulate_fin(case: Case, progress: Callable[[float], None] | None = None) -> FinRun:
    """Run a case that has a span (see the module notes).

    Raises
    ------
    caudal.errors.DivergenceError
        If a strip diverges or fails a run check (the message names the strip).
    """
    planform = case.foil.planform_of()
    assert planform is not None and case.physics.finite_span is not None
    if case.physics.finite_span == "strip":
        return _strip_theory(case, planform, progress)
    free: dict[str, Any] = {}
    if case.joints:  # the fin's free joints stepped with the strips
        result, marched, recorders, free = simulate_free_fin(case, progress)
    else:
        inputs = span_inputs(case)
        recorders = [recorder_for(case, f, s) for f, s in zip(inputs.foils, inputs.settings,
                                                              strict=True)]
        result = simulate_span(inputs.foils, inputs.planform, inputs.span, inputs.motion,
                               inputs.settings, progress, recorders, inputs.stop,
                               observe_steps=set().union(*(r.steps for r in recorders)))
    checks: dict[str, float] = {}
    for j, (strip, recorder) in enumerate(zip(result.strips, recorders, strict=True)):
        try:
            values = check_flow(case, strip, recorder, balance=False).as_dict()
        except DivergenceError as exc:
            where = f"strip {j + 1} of {len(recorders)} (z = {result.stations.z[j]:.4g} m)"
            raise DivergenceError(f"{where}: {exc}") from None
        for name, value in values.items():
            checks[name] = _largest(checks.get(name, math.nan), value)
    flow = last_cycle(marched if case.joints else result.flow, case)
    checks["power_balance"] = power_balance(case, flow)  # the whole fin's, before profile drag
    try:
        check_value("power_balance", checks["power_balance"])
    except DivergenceError as exc:
        raise DivergenceError(f"the whole fin: {exc}{_short_span_hint(planform)}") from None
    if case.physics.viscous_drag:
        flow = with_profile_drag(flow, _span_drag(case, result))
    return FinRun(flow, planform, "lifting_line", checks, result, free)


SHORT_SPAN = 1.0
"""Aspect ratio below which a failed whole-fin power balance is put down to the model: the
lifting line is an expansion in 1 / AR, its 3-D correction no longer small below AR 2
(docs/validation.md, section 8.4)."""


def _short_span_hint(planform: Planform) -> str:
    """What limits a fin too short for the lifting line (the steps are then not the cause)."""
    ar = planform.aspect_ratio
    if ar >= SHORT_SPAN:
        return ""
    return (f"; at aspect ratio {ar:.3g} the lifting line itself is the limit (an expansion in "
            "1 / aspect ratio, its 3-D correction is not small below 2), which no smaller time "
            f"step lifts: caudal's model does not cover fins shorter than {SHORT_SPAN:g} chord")


def _largest(a: float, b: float) -> float:
    if math.isnan(a):
        return b
    return a if math.isnan(b) else max(a, b)


def _strip_theory(case: Case, planform: Planform,
                  progress: Callable[[float], None] | None) -> FinRun:
    """The 2-D section times the span (a rectangular fin without tip losses)."""
    if planform.shape != "rectangular":
        raise ValueError('finite_span = "strip" takes a rectangular planform')
    inputs = flow_inputs(case)
    recorder = recorder_for(case, inputs.foil, inputs.settings)
    b = planform.span
    free: dict[str, Any] = {}
    if case.joints:  # the section's free joints, per metre: the springs per metre of span
        flow, free = simulate_free_joints(case, inputs.foil, inputs.motion, inputs.settings,
                                          progress, recorder, recorder.steps)
        free = _whole_fin_free(free, b)
    else:
        flow = last_cycle(simulate_flow(inputs.foil, inputs.motion, inputs.settings, progress,
                                        recorder, inputs.stop, observe_steps=recorder.steps),
                          case)
    checks = check_flow(case, flow, recorder).as_dict()
    if case.physics.viscous_drag:
        flow = with_profile_drag(flow, drag_loads(case, flow.heave_velocity, flow.pitch,
                                                  flow.pitch_velocity))
    whole = dataclasses.replace(flow, force_x=b * flow.force_x, force_y=b * flow.force_y,
                                moment=b * flow.moment)
    return FinRun(whole, planform, "strip", checks, None, free)


_PER_METRE = ("actuator_power", "actuator_work_per_cycle", "actuator_positive_work_per_cycle",
              "series_load_amplitude")
"""The free joints' summary entries that are per metre of span for a 2-D section."""


def _whole_fin_free(free: dict[str, Any], span: float) -> dict[str, Any]:
    """A 2-D section's free-joint summary for strips of its section over ``span`` [m]: the
    drive's energies and loads times the span (the realised motion unchanged)."""
    joints = {name: ({k: span * v if k in _PER_METRE else v for k, v in entry.items()}
                     if isinstance(entry, dict) else entry)
              for name, entry in free["free_joints"].items()}
    return {**free, "free_joints": joints}


def _span_drag(case: Case, result: SpanResult) -> DragLoads:
    """Each strip's profile drag at its chord, summed over the span [N, N m] (its coefficient
    the span weights' mean)."""
    f = result.flow
    parts = [drag_loads(case, f.heave_velocity, f.pitch, f.pitch_velocity, float(chord))
             for chord in result.stations.chord]
    w = result.stations.weight

    def total(name: str) -> FloatArray:
        return np.asarray(sum(wj * getattr(d, name) for wj, d in zip(w, parts, strict=True)))

    return DragLoads(total("force_x"), total("force_y"), total("moment"),
                     total("coefficient") / float(np.sum(w)))
