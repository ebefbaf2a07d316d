"""What ``caudal run`` prints after a run: the figures a reader looks for first, with units.

:func:`run_lines` is a plain function of the summary (``CaseResult.summary()``), so the design
command and the tests print the same lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from caudal.quantities import quantity, unit, whole_fin_of

__all__ = ["run_lines", "battery_lines", "free_joint_lines"]

BATTERY_ORDER = ("power", "sway_power", "yaw_power", "hotel_power", "energy_per_metre",
                 "cost_of_transport", "range", "endurance", "thrust_per_power")


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _fin_line(summary: Mapping[str, Any]) -> str | None:
    thrust, power = summary.get("thrust"), summary.get("power")
    if not (_number(thrust) and _number(power)):
        return None
    whole = whole_fin_of(summary)
    t_unit, p_unit = unit("thrust", whole), unit("power", whole)
    if whole:
        span = summary.get("span", {})
        return (f"whole fin (span {span.get('span', math.nan):.4g} {unit('span.span')}, aspect "
                f"ratio {summary['aspect_ratio']:.3g}): thrust {thrust:.4g} {t_unit}, power to "
                f"the water {power:.4g} {p_unit} ({summary['thrust_per_span']:.4g} "
                f"{unit('thrust_per_span')}, {summary['power_per_span']:.4g} "
                f"{unit('power_per_span')} per metre of span)")
    return (f"2-D section, per metre of span (no tip losses; give foil.span for a fin): thrust "
            f"{thrust:.4g} {t_unit}, power to the water {power:.4g} {p_unit}")


def battery_lines(table: Mapping[str, Any]) -> list[str]:
    """The battery table, one quantity per line with its unit and meaning."""
    lines = ["battery (each joint at its recommended drive):"]
    for name in BATTERY_ORDER:
        if _number(table.get(name)):
            q = quantity(f"battery.{name}")
            lines.append(f"  {name:<18} {table[name]:>11.4g} {q.unit:<4} {q.long_name}")
    return lines


_REALISED = {"sway": ("h_amplitude", "h_phase_deg"),
             "yaw": ("theta_amplitude_deg", "theta_phase_deg")}
"""Each free joint's realised first harmonic in ``summary.json`` ``realised``."""


def free_joint_lines(summary: Mapping[str, Any]) -> list[str]:
    """One line per free joint: its realised amplitude and phase (at the self-propelled speed
    when the robot finds one), and whether it is passive."""
    realised, free = summary.get("realised", {}), summary.get("free_joints", {})
    at = " at that speed" if summary.get("self_propulsion") else ""
    lines = []
    for joint, (amplitude, phase) in _REALISED.items():
        entry = free.get(joint)
        if not isinstance(entry, Mapping) or not _number(realised.get(amplitude)):
            continue
        passive = entry.get("actuator_work_per_cycle") == 0 and \
            entry.get("series_load_amplitude") == 0
        kind = "passive, on its spring" if passive else "driven through its series spring"
        lines.append(f"free {joint} joint ({kind}){at}: amplitude {realised[amplitude]:.4g} "
                     f"{unit(f'realised.{amplitude}')}, phase {realised[phase]:.4g} "
                     f"{unit(f'realised.{phase}')} against the sway reference cos(w t)")
    return lines


def run_lines(summary: Mapping[str, Any]) -> list[str]:
    """The lines after ``wrote DIR``: the fin's thrust and power with their units, the
    self-propelled speed, the free joints' realised motion, the battery table."""
    lines = [line for line in (_fin_line(summary),) if line]
    sp = summary.get("self_propulsion")
    if sp:
        u = {n: unit(f"self_propulsion.{n}") for n in ("speed", "thrust", "drag")}
        lines.append(f"self-propelled speed {sp['speed']:.4g} {u['speed']}: thrust "
                     f"{sp['thrust']:.4g} {u['thrust']} = body drag {sp['drag']:.4g} "
                     f"{u['drag']} (residual {100 * sp['residual']:+.2f} %, {sp['runs']} runs)")
    lines += free_joint_lines(summary)
    if summary.get("battery"):
        lines += battery_lines(summary["battery"])
    return lines
