"""What ``caudal run`` prints after a run: the figures a reader looks for first, with units.

:func:`run_lines` is a plain function of the summary (``CaseResult.summary()``), so the design
command and the tests print the same lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from caudal.quantities import quantity, unit, whole_fin_of

__all__ = ["run_lines", "battery_lines"]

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


def run_lines(summary: Mapping[str, Any]) -> list[str]:
    """The lines after ``wrote DIR``: the fin's thrust and power with their units, the
    self-propelled speed, the battery table."""
    lines = [line for line in (_fin_line(summary),) if line]
    sp = summary.get("self_propulsion")
    if sp:
        u = {n: unit(f"self_propulsion.{n}") for n in ("speed", "thrust", "drag")}
        lines.append(f"self-propelled speed {sp['speed']:.4g} {u['speed']}: thrust "
                     f"{sp['thrust']:.4g} {u['thrust']} = body drag {sp['drag']:.4g} "
                     f"{u['drag']} (residual {100 * sp['residual']:+.2f} %, {sp['runs']} runs)")
    if summary.get("battery"):
        lines += battery_lines(summary["battery"])
    return lines
