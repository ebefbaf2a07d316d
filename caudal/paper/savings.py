"""What does save energy: series against parallel springs, mechanical and battery energy.

For each of the study's load histories (the flow depends on the motion only, so this is a
post-process), each joint is designed with every scheme of :func:`caudal.drive.design_joint`
twice, on one shared series stage (:func:`caudal.drive.design_series`): with ordinary springs
only (stiffness >= 0, compliance >= 0) and admitting a negative-stiffness parallel mechanism
(stiffness unbounded below). Each design is priced with the example motor of its joint
(``caudal/data/motors/``, the same files as ``examples/motor_*.toml``):
what the battery pays, next to the charged mechanical cost.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from caudal.config.motors import example_motor
from caudal.drive import (
    SCHEMES,
    JointDesign,
    Motor,
    actuator_load,
    complete_design,
    design_series,
)
from caudal.drive.schemes import best_drive
from caudal.paper.readings import LoadHistory
from caudal.paper.text import percent

JOINTS = (("lateral", "sway"), ("rotational", "yaw"))
VARIANTS = {"ordinary": 0.0, "negative": -math.inf}
"""Parallel-stiffness lower bound of each variant [N/m per m or N m/rad per m]."""
SHOWN = ("constant", "optimal", "parallel", "parallel_variable", "series_parallel",
         "series_parallel_variable")
"""Schemes in the report's table and figure (rigid saves 0; the paper's law is in Fig. 4)."""

Savings = dict[str, dict[str, Any]]


def _numbers(design: JointDesign) -> dict[str, Any]:
    assert design.electrical is not None
    mechanical = best_drive(design.energies(), None)
    rigid, best = design.electrical["rigid"].energy, design.best
    chosen = design.electrical[best.scheme]
    return {
        "mechanical": {n: float(design.scheme(n).saved_fraction) for n in SCHEMES},
        "battery": {n: float(design.electrical[n].energy.saved_fraction) for n in SCHEMES},
        "rigid_battery": float(rigid.energy),
        "rigid_power": float(rigid.energy / design.period),
        "rigid_ratio": float(rigid.gear_ratio),
        "rigid_cost": float(design.rigid.cost),
        "best": {"battery": best.scheme, "mechanical": mechanical.scheme},
        "best_battery": {"energy": float(chosen.energy.energy),
                         "power": float(chosen.energy.energy / design.period),
                         "ratio": float(chosen.energy.gear_ratio),
                         "saved": float(chosen.energy.saved_fraction),
                         "stiffness": chosen.stiffness, "compliance": chosen.compliance,
                         "passed_up": best.passed_up,
                         "passed_up_saving": float(best.passed_up_saving)},
        "stiffness_opt": float(design.springs.stiffness_opt),
        "stiffness_rms": float(design.springs.stiffness_rms),
    }


def drive_savings(hist: LoadHistory, motors: Mapping[str, Motor] | None = None,
                  speed: float | None = None) -> Savings:
    """``{joint: {variant: numbers}}`` of one load history (see module docstring).

    Parameters
    ----------
    hist : LoadHistory
        Last cycle of one case's motion and loads.
    motors : mapping, optional
        ``{"sway": Motor, "yaw": Motor}``; the example motors by default.
    speed : float, optional
        Forward speed [m/s] for the energy per metre.

    Returns
    -------
    dict
        For each joint ("lateral", "rotational") and variant ("ordinary", "negative"): saved
        fractions per scheme, mechanical and battery, the best scheme and its saving, the
        rigid drive's battery energy per cycle [J] and the unbounded parallel optima.
    """
    motors = motors or {joint: example_motor(joint) for _, joint in JOINTS}
    loads = {"lateral": (hist.heave, actuator_load(hist.inertial_force, hist.force_y)),
             "rotational": (hist.pitch, actuator_load(hist.inertial_moment, hist.moment))}
    out: Savings = {}
    for dof, joint in JOINTS:
        x, f = loads[dof]
        series = design_series(hist.time, x, f, dof=dof, period=hist.period)  # both variants'
        out[dof] = {
            variant: _numbers(complete_design(series, stiffness_min=k_min, motor=motors[joint],
                                              speed=speed))
            for variant, k_min in VARIANTS.items()
        }
    return out


_UNITS = {"lateral": ("rad/m", "N/m per m", "m/(N/m)"), "rotational": ("", "N m/rad per m",
                                                                      "rad/(N m/m)")}


def _ratio(value: float, dof: str) -> str:
    unit = _UNITS[dof][0]
    return f"{value:.3g}{' ' + unit if unit else ''}"


def _row(st: float, numbers: dict[str, Any], basis: str, dof: str) -> str:
    """One table row: the rigid drive in absolute numbers, each scheme's saving, the
    recommended drive in absolute numbers."""
    cells = " | ".join(percent(numbers[basis][n]) for n in SHOWN)
    if basis == "battery":
        rigid = (f"{numbers['rigid_battery']:.3g} J, {numbers['rigid_power']:.3g} W, "
                 f"n = {_ratio(numbers['rigid_ratio'], dof)}")
        b = numbers["best_battery"]
        best = (f"{numbers['best']['battery']}: {b['energy']:.3g} J, {b['power']:.3g} W, "
                f"n = {_ratio(b['ratio'], dof)}")
    else:
        rigid = f"{numbers['rigid_cost']:.3g} J/m"
        best = numbers["best"]["mechanical"]
    return f"| {st:.2f} | {basis} | {rigid} | {cells} | {best} |"


def _extreme(savings: Mapping[float, Savings], dof: str, variant: str,
             basis: str) -> tuple[float, str, float]:
    """Largest saving over St_TE and schemes: (saving, scheme, St_TE)."""
    best = (-math.inf, "rigid", math.nan)
    for st, by_joint in savings.items():
        for name in SHOWN:
            value = by_joint[dof][variant][basis][name]
            if value > best[0]:
                best = (value, name, st)
    return best


def savings_sentences(savings: Mapping[float, Savings]) -> list[str]:
    """Plain statements derived from the numbers: where springs pay and where they don't."""
    lines = []
    for dof, joint in JOINTS:
        for variant, what in (("ordinary", "ordinary springs (k >= 0, C >= 0)"),
                              ("negative", "a negative-stiffness parallel element admitted")):
            mech = _extreme(savings, dof, variant, "mechanical")
            batt = _extreme(savings, dof, variant, "battery")
            lines.append(
                f"- {joint} joint, {what}: at most {percent(mech[0])} of the charged "
                f"mechanical cost ({mech[1]}, St_TE = {mech[2]:.2f}) and {percent(batt[0])} "
                f"of the battery energy ({batt[1]}, St_TE = {batt[2]:.2f}).")
    return lines


def savings_section(savings: Mapping[float, Savings], every: int = 5) -> list[str]:
    """The report's section "What does save energy" (markdown lines)."""
    if not savings:
        return []
    sts = sorted(savings)
    shown = sts[::every] if sts[-1] in sts[::every] else [*sts[::every], sts[-1]]
    lines = ["## What does save energy", "",
             "Every scheme of each joint, designed on the study's own loads with ordinary "
             "springs and again admitting a negative-stiffness parallel element, priced in "
             "battery energy with the example motors (`examples/motor_sway.toml`: maxon RE 40 "
             "through a 0.75-efficient gear; `examples/motor_yaw.toml`: maxon RE 25, 0.70; "
             "span 0.6 m, no regeneration, gear ratio n optimal per scheme). The rigid column "
             "gives the rigid drive's battery energy per cycle [J], its mean battery power [W] "
             "and gear ratio (battery rows), or its charged mechanical cost per cycle per metre "
             "of span [J/m] (mechanical rows); the scheme columns the saving against it "
             "(negative: the scheme costs more); the last column the recommended drive (the "
             "cheapest scheme that saves at least 1 % over every simpler one, docs/energy.md, "
             "section 9) with its battery energy, power and gear ratio. Tuning mechanisms are "
             "charged their positive work divided by the rigid drive's efficiency.", ""]
    lines += savings_sentences(savings)
    lines += ["", "A parallel spring cancels the in-phase part of the load only with the "
              "opposite sign: an ordinary spring (k > 0) helps a mass-like load, and the water "
              "makes both joints' loads stiffness-like over most of the range (the unbounded "
              "optimum `stiffness_opt` is negative), so there it asks for negative stiffness, "
              "exactly where a positive series compliance does not exist either.", ""]
    header = " | ".join(SHOWN)
    for dof, joint in JOINTS:
        for variant in VARIANTS:
            lines += [f"**{joint} joint, {variant} springs** (k_opt = unbounded least-work "
                      f"stiffness [{_UNITS[dof][1]}] per St_TE: " + ", ".join(
                          f"{savings[st][dof][variant]['stiffness_opt']:.3g}" for st in shown)
                      + ")", "", f"| St_TE | basis | rigid | {header} | recommended |",
                      "|---" * (len(SHOWN) + 4) + "|"]
            for st in shown:
                for basis in ("mechanical", "battery"):
                    lines.append(_row(st, savings[st][dof][variant], basis, dof))
            lines.append("")
    lines += ["![savings](fig_savings.png)", ""]
    return lines


def _spring_text(b: Mapping[str, Any], dof: str) -> str:
    k_unit, c_unit = _UNITS[dof][1], _UNITS[dof][2]
    parts = [f"k = {b['stiffness']:.3g} {k_unit}" if b.get("stiffness") else "",
             f"C = {b['compliance']:.3g} {c_unit}" if b.get("compliance") else ""]
    text = ", ".join(p for p in parts if p)
    return f" ({text})" if text else ""


def _runs(savings: Mapping[float, Savings], dof: str, variant: str) -> list[list[float]]:
    """St_TE values grouped into runs that share the recommended scheme."""
    runs: list[list[float]] = []
    for st in sorted(savings):
        scheme = savings[st][dof][variant]["best"]["battery"]
        if runs and savings[runs[-1][0]][dof][variant]["best"]["battery"] == scheme:
            runs[-1].append(st)
        else:
            runs.append([st])
    return runs


def _span(values: list[float], fmt: str = "{:.3g}") -> str:
    lo, hi = min(values), max(values)
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)}-{fmt.format(hi)}"


def recommendation_section(savings: Mapping[float, Savings]) -> list[str]:
    """The report's last section: the drive to build for each joint, in plain words."""
    if not savings:
        return []
    lines = ["## The drive to build", "",
             "For each joint, with its example motor and ordinary springs, the recommended drive "
             "over the study's St_TE (battery energy per cycle, mean battery power, gear ratio); "
             "a negative-stiffness mechanism, if one can be built, is the second line.", ""]
    for dof, joint in JOINTS:
        unit = f" {_UNITS[dof][0]}" if _UNITS[dof][0] else ""
        for variant, what in (("ordinary", "ordinary springs"),
                              ("negative", "a negative-stiffness element admitted")):
            parts = []
            for run in _runs(savings, dof, variant):
                rows = [savings[st][dof][variant]["best_battery"] for st in run]
                scheme = savings[run[0]][dof][variant]["best"]["battery"]
                spring = _spring_text(rows[-1], dof) if scheme != "rigid" else ""
                saved = ("" if scheme == "rigid" else
                         f", saving {_span([100 * r['saved'] for r in rows], '{:.1f}')} %")
                parts.append(
                    f"{scheme}{spring} at St_TE {_span(run, '{:.2f}')}: "
                    f"{_span([r['energy'] for r in rows])} J per cycle, "
                    f"{_span([r['power'] for r in rows])} W, gear ratio "
                    f"{_span([r['ratio'] for r in rows])}{unit}{saved}")
            passed = [(savings[st][dof][variant]["best_battery"]["passed_up_saving"], st,
                       savings[st][dof][variant]["best_battery"]["passed_up"])
                      for st in savings if savings[st][dof][variant]["best_battery"]["passed_up"]]
            tail = ""
            if passed:
                most = max(passed)
                tail = (f" (passed up: at most {percent(most[0])} more with {most[2]} at "
                        f"St_TE = {most[1]:.2f}, below the 1 % that pays for the mechanism)")
            lines.append(f"- **{joint} joint, {what}**: " + "; ".join(parts) + tail + ".")
    return lines + [""]
