"""What every figure shares: the Agg figure, the case title and the symbols of case keys.

Figures are built on matplotlib's object API with the Agg canvas; pyplot is never imported, so
drawing changes no global matplotlib state (and computation modules never import matplotlib).
"""

from __future__ import annotations

import math
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["LABELS", "SYMBOLS", "figure", "case_title", "input_text"]

LABELS = {
    "h_star": ("h*", ""),
    "h0": ("h0", " m"),
    "alpha0_deg": ("alpha0", " deg"),
    "theta0_deg": ("theta0", " deg"),
    "st_te": ("St_TE", ""),
    "st": ("St", ""),
    "frequency": ("f", " Hz"),
    "phase_deg": ("phi", " deg"),
    "alpha_deg": ("alpha", " deg"),
}
"""Symbol and unit text of the motion inputs (the units are the schema's, :func:`input_text`)."""

SYMBOLS = {**{name: symbol for name, (symbol, _) in LABELS.items()},
           "speed": "U", "chord": "c", "thickness": "t/c", "pivot": "b*", "mass": "m",
           "inertia": "I_zz", "x_cg": "x_G", "density": "rho", "span": "span", "taper": "taper",
           "parallel_stiffness": "k", "series_stiffness": "k_s"}
"""Symbols of the case keys a title states."""


def input_text(dotted: str, value: Any, fmt: str = "g") -> str:
    """``symbol = value unit`` of a case input, its unit from the schema
    (:func:`caudal.config.overrides.key_of`; none for a pure number)."""
    from caudal.config.overrides import key_of

    name = dotted.rpartition(".")[2]
    try:
        unit = key_of(dotted).unit
    except Exception:  # a key the schema does not know: no unit is guessed
        unit = ""
    number = format(value, fmt) if isinstance(value, int | float) else str(value)
    shown = "" if unit in ("-", "", "1") else f" {unit}"
    return f"{SYMBOLS.get(name, name)} = {number}{shown}"


def figure(width: float, height: float, margins: dict[str, float] | None = None) -> Figure:
    """An Agg figure; laid out by matplotlib's constrained layout, or with fixed ``margins``
    (``subplots_adjust`` fractions), which draws about a third faster (``caudal run``)."""
    fig = Figure(figsize=(width, height), layout=None if margins else "constrained")
    FigureCanvasAgg(fig)
    if margins:
        fig.subplots_adjust(**margins)
    return fig


def _joint_text(spec: Any, joint: str) -> str:
    """'yaw free (k = 2 N m/rad per m)': a free joint and its springs, with their units."""
    springs = [input_text(f"joints.{joint}.parallel_stiffness", spec.parallel_stiffness)] + (
        [input_text(f"joints.{joint}.series_stiffness", spec.series_stiffness)]
        if spec.series_stiffness else [])
    return f"{joint} free ({', '.join(springs)})"


def case_title(case: Any) -> str:
    """Two-line title stating each input of the case once, with its unit: the motion as given,
    then the motion derived from it (what was not given), the flow and the foil (a fin's span).

    Parameters
    ----------
    case : caudal.config.Case
        Resolved case.
    """
    motion = case.motion
    given = dict(case.motion_keys)
    stated = ", ".join(input_text(f"motion.{k}", v) for k, v in case.motion_keys if k in LABELS)
    foil = [input_text("fluid.speed", case.fluid.speed), input_text("foil.chord", case.foil.chord),
            input_text("foil.thickness", case.foil.thickness),
            input_text("foil.pivot", case.foil.pivot, ".3g")]
    if case.foil.span is not None:
        foil.append(input_text("foil.span", case.foil.span, ".4g"))
        if case.foil.planform != "rectangular":
            foil.append(f"{case.foil.planform} planform")
        if case.foil.taper is not None:
            foil.append(input_text("foil.taper", case.foil.taper))
    if motion.kind != "harmonic":
        return f"impulsive start: {stated}\n{', '.join(foil)}"
    free = {spec.name: spec for spec in getattr(case, "joints", ())}
    derived = [] if "frequency" in given else [input_text("motion.frequency", motion.frequency,
                                                          ".4g")]
    for joint, key, value in (("sway", "h0", motion.h0),
                              ("yaw", "theta0_deg", math.degrees(motion.theta0))):
        if joint in free:
            derived.append(_joint_text(free[joint], joint))
        elif key not in given:
            derived.append(input_text(f"motion.{key}", value, ".4g"))
    return f"harmonic: {stated}\n{'; '.join(filter(None, (', '.join(derived), ', '.join(foil))))}"
