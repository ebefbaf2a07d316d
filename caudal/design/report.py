"""What ``caudal design`` writes: evaluations.csv, the best design (``best/`` and its case
file) with design.md, or the Pareto front (pareto.csv, pareto.nc, pareto.png, one case file per
point)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from caudal.design.findings import FREE_SPRINGS, spring_text
from caudal.design.search import Evaluation
from caudal.design.spec import Design, Objective, resolve_output
from caudal.files import atomic_write_text
from caudal.quantities import unit, whole_fin_of

__all__ = ["write_evaluations", "objective_text", "design_markdown", "write_front",
           "drive_lines", "SENSITIVITY"]

SENSITIVITY = 0.1
"""Relative change of each continuous variable in the sensitivity table (+-10 %)."""


def objective_text(objective: Objective) -> str:
    return f"{'maximise' if objective.maximize else 'minimise'} {objective.name}"


def write_evaluations(design: Design, evaluations: Sequence[Evaluation], path: Path) -> Path:
    """``evaluations.csv``: every evaluation, its variables, objectives, constraint values and
    whether it is feasible."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    keys = [v.key for v in design.variables]
    objectives = [o.name for o in design.objectives]
    constraints = [c.name for c in design.constraints]
    writer.writerow(["evaluation", "phase", *keys, *objectives,
                     *(f"constraint {c}" for c in design.constraints), "feasible", "status",
                     "error", "store_key"])
    for ev in evaluations:
        names = list(ev.row)
        values = []
        for name in constraints:
            try:
                values.append(ev.row.get(resolve_output(name, names)))
            except Exception:  # a failed run has no outputs
                values.append(None)
        writer.writerow([ev.number, ev.phase, *(ev.values.get(k) for k in keys),
                         *(ev.objectives or [None] * len(objectives)), *values, ev.feasible,
                         ev.status, ev.error, ev.key or ""])
    return atomic_write_text(path, buf.getvalue())


def _unit_text(name: str, whole_fin: bool = False) -> str:
    """The registry's unit of ``name`` for running text: "" for a pure number."""
    text = unit(name, whole_fin)
    return "" if text in ("1", "") else text


def _g(value: Any, digits: int = 4) -> str:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    return f"{value:.{digits}g}" if math.isfinite(value) else "n/a"


def drive_lines(result: Any) -> list[str]:
    """One line per joint: the recommended drive, its spring, gear ratio and battery power."""
    lines = []
    free = {spec.name for spec in result.case.joints}
    whole = bool(result.whole_fin)
    for joint, name in (("sway", "lateral"), ("yaw", "rotational")):
        design = getattr(result, name)
        if joint in free:
            spec = next(s for s in result.case.joints if s.name == joint)
            ordered = spring_text(joint, {n: getattr(spec, n) for n in FREE_SPRINGS},
                                  result.case.foil.span)
            driven = ", driven by its actuator through the series spring" \
                if spec.actuator_amplitude else ", no motor"
            lines.append(f"- **{joint}**: free joint{driven}: {ordered}.")
            continue
        if design is None:
            lines.append(f"- **{joint}**: does not move.")
            continue
        best = design.best
        text = f"- **{joint}**: {best.scheme}"
        if design.electrical is not None:
            priced = design.electrical[best.scheme]
            springs = []
            if priced.stiffness:
                springs.append(f"parallel stiffness {priced.stiffness:.4g} "
                               f"{unit(f'{name}.electrical.stiffness', whole)}")
            if priced.compliance:
                springs.append(f"series compliance {priced.compliance:.4g} "
                               f"{unit(f'{name}.electrical.compliance', whole)}")
            if springs:
                text += (" (" + ", ".join(springs)
                         + (", the whole fin's" if whole else ", per metre of span") + ")")
            text += (f", gear ratio {_g(best.gear_ratio)} {_unit_text(f'{name}.best.gear_ratio')}"
                     f", battery power {best.energy / design.period:.4g} {unit('best.power')}")
        lines.append(text + ".")
    return lines


def _sensitivity_rows(objective: Objective, best_value: float,
                      rows: Mapping[str, tuple[Evaluation | None, Evaluation | None]],
                      values: Mapping[str, Any]) -> list[str]:
    out = ["| variable | value | -10 %: objective | change | +10 %: objective | change |",
           "|---|---|---|---|---|---|"]
    for key, (lo, hi) in rows.items():
        cells = []
        for ev in (lo, hi):
            if ev is None or ev.status != "ok" or not ev.objectives:
                cells += ["failed" if ev is not None else "-", ""]
                continue
            v = ev.objectives[0]
            change = (v / best_value - 1.0) if best_value else math.nan
            mark = "" if ev.feasible else " (breaks a constraint)"
            cells += [f"{_g(v)}{mark}", f"{100 * change:+.1f} %"]
        out.append(f"| {key} | {_g(values[key])} | " + " | ".join(cells) + " |")
    return out


_BATTERY_FIGURES = (("energy_per_metre", "energy per metre travelled"), ("range", "range"),
                    ("endurance", "endurance"), ("cost_of_transport", "cost of transport"))


def _battery_parts(table: dict[str, Any], group: str) -> list[str]:
    """The battery power and what follows from it, of ``battery`` or ``free_swimming``."""
    parts = ([f"battery power {_g(table['power'])} {unit(f'{group}.power')}"] if "power" in table
             else ["battery power not positive (see the notes)"])
    return parts + [f"{w} {_g(table[k])} {_unit_text(f'{group}.{k}')}".rstrip()
                    for k, w in _BATTERY_FIGURES if k in table]


def _free_lines(s: dict[str, Any]) -> list[str]:
    """A free-swimming robot's speed and battery, with its recoil (the ``free_swimming``
    table; the battery table is then its clamped twin's)."""
    free = s["free_swimming"]
    return [f"- **Speed**: {_g(free['mean_speed'])} {unit('free_swimming.mean_speed')}, the "
            "free body's mean speed (self-propelled with recoil; the clamped body's "
            f"self-propelled speed {_g(free['clamped_speed'])} "
            f"{unit('free_swimming.clamped_speed')}).",
            "- **Battery with recoil**: " + ", ".join(_battery_parts(free, "free_swimming"))
            + "."]


def design_markdown(design: Design, best: Evaluation, result: Any, evaluations: int,
                    sensitivity: Mapping[str, tuple[Evaluation | None, Evaluation | None]],
                    confirmed: float) -> str:
    """design.md: in plain words, what to build and how sure the optimum is."""
    s = result.summary()
    objective = design.objectives[0]
    free = {spec.name for spec in result.case.joints}
    realised = s.get("realised", {})
    sway = (f"sway free: its realised amplitude h0 = {_g(s.get('h0'))} m" if "sway" in free
            else f"sway amplitude h0 = {_g(s.get('h0'))} m")
    yaw = ([f"yaw free: its realised amplitude {_g(s.get('theta0_deg'))} deg, leading the sway "
            f"reference by {_g(realised.get('theta_phase_deg'))} deg"] if "yaw" in free else
           [f"yaw amplitude {_g(s.get('theta0_deg'))} deg",
            f"yaw leading sway by {_g(result.case.motion.phase * 180 / math.pi)} deg"])
    motion = [f"frequency {_g(s.get('frequency_hz'))} Hz", sway, *yaw,
              f"pivot {_g(result.case.foil.pivot)} chords behind the leading edge"]
    lines = [f"# The design: {objective_text(objective)}", "",
             f"{evaluations} evaluations at the search's numerics "
             f"({', '.join(f'{k} = {v}' for k, v in design.search.numerics.items())}); the "
             "design below was run again at the base case's numerics (`best/`, "
             "`best/case.toml`).", "",
             "## What to build", "",
             "- **Motion**: " + ", ".join(motion) + f" (St_TE = {_g(s.get('St_TE'))}, largest "
             f"angle of attack {_g(s.get('alpha_max_deg'))} deg).",
             *drive_lines(result)]
    sp = s.get("self_propulsion")
    if s.get("free_swimming"):
        lines += _free_lines(s)
    elif sp:
        lines.append(f"- **Speed**: {_g(sp['speed'])} {unit('speed')}, where the fin's thrust "
                     f"{_g(sp['thrust'])} {unit('self_propulsion.thrust')} equals the body's "
                     "drag (self-propelled).")
    else:
        lines.append(f"- **Speed**: {_g(s.get('speed'))} {unit('speed')} (prescribed); the "
                     f"thrust {_g(s.get('thrust'))} {unit('thrust', whole_fin_of(s))}.")
    bat = s.get("battery")
    if bat:
        what = " of the clamped twin at the free mean speed" if s.get("free_swimming") else ""
        lines.append(f"- **Battery{what}**: " + ", ".join(_battery_parts(bat, "battery")) + ".")
    lines += ["", f"**Objective** {objective.name}: {_g(confirmed)} at full numerics "
              f"({_g(best.objectives[0])} in the search)."]
    if design.constraints:
        lines += ["", "**Constraints** (full numerics):", ""]
        names = list(_flat(s))
        for c in design.constraints:
            value = _flat(s).get(resolve_output(c.name, names))
            ok = c.violation(None if value is None else float(value)) == 0.0
            lines.append(f"- {c}: {_g(value)} ({'met' if ok else 'NOT MET'})")
    bound = _at_bounds(design, best.values)
    if bound:
        lines += ["", "**At the edge of the search**: " + "; ".join(bound) + ". The optimum may "
                  "lie beyond: widen the range if the robot allows it."]
    if sensitivity:
        lines += ["", "## How sharp the optimum is", "",
                  f"The objective with one variable changed by +-{100 * SENSITIVITY:.0f} % "
                  "(the others at the optimum), at the search's numerics (the optimum there: "
                  f"{_g(best.objectives[0])}):", ""]
        lines += _sensitivity_rows(objective, best.objectives[0], sensitivity, best.values)
    lines += ["", "Files: `evaluations.csv` (every evaluation), `best/` (the design's run "
              "folder), `best/case.toml` (run it with `caudal run best/case.toml`).", ""]
    return "\n".join(lines)


def _at_bounds(design: Design, values: Mapping[str, Any]) -> list[str]:
    """The variables the optimum holds at a bound of their range (within 0.5 % of it)."""
    out = []
    for v in design.variables:
        if v.low is None or v.high is None or not isinstance(values.get(v.key), int | float):
            continue
        margin = 0.005 * (v.high - v.low)
        for edge, name in ((v.low, "lower"), (v.high, "upper")):
            if abs(values[v.key] - edge) <= margin:
                out.append(f"{v.key} = {_g(values[v.key])} is at the {name} bound")
    return out


def _flat(summary: Mapping[str, Any]) -> dict[str, Any]:
    from caudal.sweep import flatten_summary

    return dict(flatten_summary(summary))


def write_front(design: Design, points: Sequence[Evaluation],
                confirmed: Sequence[Evaluation], everything: Sequence[Evaluation],
                folder: Path) -> list[Path]:
    """pareto.csv, pareto.nc and pareto.png of the front (search and full-numerics values)."""
    import numpy as np
    import xarray as xr

    from caudal.files import atomic_path
    from caudal.plots.design import pareto_figure

    names = [o.name for o in design.objectives]
    keys = [v.key for v in design.variables]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["point", "case_file", *keys, *names, *(f"{n} (full numerics)" for n in names)])
    for i, (ev, full) in enumerate(zip(points, confirmed, strict=True)):
        writer.writerow([i, f"pareto/point_{i:02d}.toml", *(ev.values[k] for k in keys),
                         *ev.objectives, *(full.objectives if full.status == "ok"
                                           else [None] * len(names))])
    written = [atomic_write_text(folder / "pareto.csv", buf.getvalue())]
    data = {n: ("point", np.array([ev.objectives[j] for ev in points]))
            for j, n in enumerate(names)}
    data |= {f"{n}_full_numerics": ("point", np.array(
        [full.objectives[j] if full.status == "ok" else np.nan for full in confirmed]))
        for j, n in enumerate(names)}
    for k in keys:
        values = [ev.values[k] for ev in points]
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
            data[k] = ("point", np.array(values, dtype=float))
        else:
            data[k] = ("point", np.array([str(v) for v in values]))
    ds = xr.Dataset(data, coords={"point": np.arange(len(points))},
                    attrs={"title": "caudal design: Pareto front",
                           "objectives": ", ".join(objective_text(o) for o in design.objectives)})
    with atomic_path(folder / "pareto.nc") as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    written.append(folder / "pareto.nc")
    whole = any(whole_fin_of(ev.row) for ev in points if ev.row)
    fig = pareto_figure(design.objectives, [ev.objectives for ev in everything if ev.feasible],
                        [ev.objectives for ev in points], whole_fin=whole)
    with atomic_path(folder / "pareto.png") as tmp:
        fig.savefig(tmp, dpi=120)
    written.append(folder / "pareto.png")
    return written
