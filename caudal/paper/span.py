"""The paper's study on fins with tips: rectangular fins of the paper's chord at aspect ratio
1, 2 and 4 (the lifting line, :mod:`caudal.flow.lifting_line`) beside the 2-D section, on a
coarser St_TE grid; how much of the 2-D thrust and of the rigid drives' battery power a real
fin keeps (``fig_span.png`` and the report's section).

The battery power is the rigid drives' (both joints, the example motors of
:mod:`caudal.config.motors` with their span set to the fin's), from each case's last cycle,
for the fin and for the 2-D section times the same span.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from caudal.config.motors import example_motor
from caudal.config.paper import PAPER_CASE
from caudal.drive import actuator_load, rigid_battery_energy
from caudal.paper.readings import LoadHistory
from caudal.validation.span import panel_ratios

__all__ = ["SPAN_ASPECT_RATIOS", "SPAN_ST_TE", "QUICK_SPAN_ST_TE", "fin_span", "battery_power",
           "Kept", "kept", "span_section", "span_curves"]

SPAN_ASPECT_RATIOS = (1.0, 2.0, 4.0)
SPAN_ST_TE = (0.1, 0.2, 0.3, 0.4, 0.5)
QUICK_SPAN_ST_TE = (0.1, 0.3, 0.5)


def fin_span(aspect_ratio: float) -> float:
    """Span [m] of the rectangular fin of the paper's chord with that aspect ratio."""
    return aspect_ratio * float(PAPER_CASE["foil"]["chord"])


def battery_power(hist: LoadHistory, span: float, per_metre: bool) -> float:
    """Mean battery power [W] of both joints' rigid drives over one cycle, with the example
    motors at ``span``; ``per_metre``: the loads of ``hist`` are per metre (a 2-D section),
    otherwise the whole fin's."""
    scale = 1.0 if per_metre else 1.0 / span
    loads = {"lateral": (hist.heave, actuator_load(hist.inertial_force, hist.force_y)),
             "rotational": (hist.pitch, actuator_load(hist.inertial_moment, hist.moment))}
    energy = 0.0
    for dof, joint in (("lateral", "sway"), ("rotational", "yaw")):
        motor = dataclasses.replace(example_motor(joint), span=span)
        x, f = loads[dof]
        rigid = rigid_battery_energy(hist.time, x, scale * f, motor=motor, period=hist.period)
        energy += float(rigid.energy.energy)
    return energy / hist.period


@dataclasses.dataclass(frozen=True)
class Kept:
    """What a fin of one aspect ratio keeps of the 2-D section times its span, at one St_TE:
    thrust and the rigid drives' battery power (ratios), and both C_T."""

    aspect_ratio: float
    st_te: float
    thrust: float
    battery_power: float
    C_T: float
    C_T_2d: float
    efficiency: float


def kept(aspect_ratio: float, st_te: float, fin: tuple[Mapping[str, Any], LoadHistory],
         two: tuple[Mapping[str, Any], LoadHistory]) -> Kept:
    """:class:`Kept` from the fin's and the 2-D section's (summary, last-cycle loads)."""
    b = fin_span(aspect_ratio)
    (fs, fh), (ts, th) = fin, two
    return Kept(aspect_ratio, st_te, float(fs["thrust"]) / (b * float(ts["thrust"])),
                battery_power(fh, b, per_metre=False) / battery_power(th, b, per_metre=True),
                float(fs["C_T"]), float(ts["C_T"]), float(fs["efficiency"] or math.nan))


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def span_section(rows: Sequence[Kept]) -> list[str]:
    """The report's section: the kept fractions at every St_TE, and the sentence."""
    if not rows:
        return []
    lines = ["## A fin with tips", "",
             "The same motion on rectangular fins of the paper's chord (the lifting line, "
             "docs/theory.md section 10): what each keeps of the 2-D section times its span. "
             "Battery power: both joints' rigid drives with the example motors at the fin's "
             "span.", "", "| AR | St_TE | C_T | C_T 2-D | thrust kept | battery power kept |",
             "|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r.aspect_ratio, r.st_te)):
        lines.append(f"| {r.aspect_ratio:g} | {r.st_te:.2f} | {r.C_T:.3f} | {r.C_T_2d:.3f} | "
                     f"{_pct(r.thrust)} | {_pct(r.battery_power)} |")
    at = {r.aspect_ratio: r for r in rows if math.isclose(r.st_te, 0.3)}
    if at:
        parts = [f"AR {ar:g} keeps {_pct(at[ar].thrust)} of the thrust for "
                 f"{_pct(at[ar].battery_power)} of the battery power" for ar in sorted(at)]
        less = all(at[ar].thrust < at[ar].battery_power for ar in at)
        lines += ["", "At St_TE = 0.3 a real fin of " + "; ".join(parts) + "."
                  + (" The tips take away more of the thrust than of the battery power."
                     if less else "")]
    if any(r.thrust > 1.0 for r in rows):
        more = sorted({f"{r.st_te:.2f}" for r in rows if r.thrust > 1.0})
        loss = 1.0 - panel_ratios("paper_st0.5", (4.0,))[4.0][0]
        lines += ["", f"At St_TE = {', '.join(more)} some fins give more thrust than the section "
                  "times the span with the lifting line's default rule. Do not read that as a "
                  "finding: 3-D panels on the same motion at St_TE = 0.5 keep a tip loss (an "
                  f"AR 4 fin {_pct(loss)} below an AR 8 fin, where this rule puts it above), "
                  "and the three-quarter rule stays below the section (docs/validation.md "
                  "section 8.4)."]
    lines += ["", "![fins with tips](fig_span.png)", ""]
    return lines


def span_curves(tables: Mapping[float, Any], two: Any) -> dict[str, tuple[np.ndarray, ...]]:
    """``{label: (St_TE, C_T, efficiency)}`` of the 2-D table and each aspect ratio's, for
    :func:`caudal.plots.paper.fig_span`."""
    out: dict[str, tuple[np.ndarray, ...]] = {
        "2-D": (np.asarray(two["St_TE"]), np.asarray(two["C_T"]), np.asarray(two["efficiency"]))}
    for ar in sorted(tables):
        t = tables[ar]
        out[f"AR {ar:g}"] = (np.asarray(t["St_TE"]), np.asarray(t["C_T"]),
                             np.asarray(t["efficiency"]))
    return out
