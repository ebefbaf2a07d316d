"""What a design search found beyond its optimum: how flat the optimum is, the best design of
each choice of a categorical variable, and every failed evaluation with its reason.

Plain functions of the evaluations (:class:`caudal.design.search.Evaluation`), shared by
``design.md`` (:mod:`caudal.design.report`) and the command's printout.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from caudal.config.joints import JOINT_SCHEMA, applicable
from caudal.design.search import Evaluation, best
from caudal.design.spec import Design, Objective, resolve_output
from caudal.drive import SCHEMES
from caudal.quantities import unit, whole_fin_of

__all__ = ["FLAT_WITHIN", "Flatness", "flatness", "flatness_lines", "choice_lines",
           "failure_lines", "confirmed_lines", "CHOICE_OUTPUTS"]

FLAT_WITHIN = 0.01
"""Evaluations within this fraction of the best objective count as "as good" (1 %)."""

CHOICE_OUTPUTS = ("speed", "battery.power", "battery.range", "thrust")
"""What the table of a categorical variable's choices shows of each choice's best design."""


@dataclass(frozen=True)
class Flatness:
    """The spread of each variable over the evaluations within :data:`FLAT_WITHIN` of the best.

    Attributes
    ----------
    count : int
        Feasible evaluations within the band (the best included).
    ranges : dict
        Variable key -> (lowest, highest) value in the band (numbers), or the sorted choices
        (a categorical variable).
    """

    count: int
    ranges: dict[str, Any]


def _within(ev: Evaluation, best_value: float, objective: Objective) -> bool:
    if not ev.feasible:
        return False
    gap = (best_value - ev.objectives[0]) if objective.maximize else \
        (ev.objectives[0] - best_value)
    return gap <= FLAT_WITHIN * abs(best_value)


def flatness(design: Design, evaluations: Sequence[Evaluation]) -> Flatness | None:
    """:class:`Flatness` of the one objective's optimum (None without a feasible evaluation)."""
    objective = design.objectives[0]
    top = best(evaluations, objective)
    if top is None:
        return None
    band = [ev for ev in evaluations if _within(ev, top.objectives[0], objective)]
    ranges: dict[str, Any] = {}
    for v in design.variables:  # over the evaluations where the variable applies
        values = [ev.values[v.key] for ev in band
                  if v.key in applicable(design.base, ev.values)]
        if values and all(isinstance(x, int | float) and not isinstance(x, bool)
                          for x in values):
            ranges[v.key] = (min(values), max(values))
        else:
            ranges[v.key] = sorted({str(x) for x in values})
    return Flatness(len(band), ranges)


def _g(value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    return f"{value:.4g}" if math.isfinite(value) else "n/a"


def flatness_lines(design: Design, found: Flatness | None) -> list[str]:
    """design.md's section on how flat the optimum is."""
    if found is None:
        return []
    lines = ["## How flat the optimum is", "",
             f"{found.count} feasible evaluation(s) lie within {100 * FLAT_WITHIN:.0f} % of the "
             f"best {design.objectives[0].name} (at the search's numerics); over them each "
             "variable spans:", "", "| variable | lowest | highest |", "|---|---|---|"]
    for key, span in found.ranges.items():
        if isinstance(span, tuple):
            lines.append(f"| {key} | {_g(span[0])} | {_g(span[1])} |")
        else:
            lines.append(f"| {key} | {', '.join(span)} | |")
    lines += ["", "A wide span is a flat ridge: any design along it is as good, within "
              f"{100 * FLAT_WITHIN:.0f} %, so choose among them by what is easiest to build; "
              "a narrow one is a sharp optimum.", ""]
    return lines


def _row_value(row: Mapping[str, Any], name: str) -> Any:
    try:
        return row.get(resolve_output(name, list(row)))
    except Exception:  # an output this run does not have (no battery, say)
        return None


def choice_lines(design: Design, evaluations: Sequence[Evaluation],
                 confirmed: Sequence[tuple[Evaluation, Evaluation]] = ()) -> list[str]:
    """design.md's table of each categorical variable: the best design of every choice side by
    side (its values, objective, speed, battery power, range; a variable that does not apply to
    the choice, such as a prescribed yaw's amplitude where the yaw is free, as "does not
    apply"), the choices none of whose evaluations succeeded named as such, and the best
    choices' objectives at full numerics (``confirmed``: the (search, full numerics) pairs) with
    their difference."""
    objective = design.objectives[0]
    lines: list[str] = []
    full = {id(found): again for found, again in confirmed}
    for v in design.variables:
        if not v.choices:
            continue
        others = [w.key for w in design.variables if w.key != v.key]
        lines += [f"## The best design of each choice of {v.key}", "",
                  "At the search's numerics; `evaluations.csv` and the store hold each "
                  "run's springs (`lateral.*`, `rotational.*`).", "",
                  "| " + " | ".join([v.key, *others, objective.name, *CHOICE_OUTPUTS,
                                     "evaluations", "failed"]) + " |",
                  "|---" * (len(others) + len(CHOICE_OUTPUTS) + 4) + "|"]
        at_full: list[tuple[Any, float]] = []
        springs: list[str] = []
        for choice in v.choices:
            mine = [ev for ev in evaluations if ev.values.get(v.key) == choice]
            failed = sum(ev.status != "ok" for ev in mine)
            top = best(mine, objective)
            if top is None:
                why = ("no evaluation" if not mine else
                       "NONE SUCCEEDED" if failed == len(mine) else "none feasible")
                lines.append(f"| {choice} | {why} |" + " |" * (len(others) + len(
                    CHOICE_OUTPUTS)) + f" {len(mine)} | {failed} |")
                continue
            whole = whole_fin_of(top.row)
            applies = applicable(design.base, top.values)
            cells = [_g(top.values.get(k)) if k in applies else "does not apply"
                     for k in others] + [_g(top.objectives[0])]
            for name in CHOICE_OUTPUTS:
                value = _row_value(top.row, name)
                cells.append("-" if value is None else f"{_g(value)} {unit(name, whole)}")
            lines.append(f"| {choice} | " + " | ".join(cells) + f" | {len(mine)} | {failed} |")
            springs += _springs_to_order(v.key, choice, applies, top.row)
            again = full.get(id(top))
            if again is not None and again.status == "ok" and again.objectives:
                at_full.append((choice, again.objectives[0]))
        lines.append("")
        if springs:
            joint = v.key.split(".")[1]
            lines += [f"The {joint} joint's springs to order (free) or its motor's drive "
                      "(prescribed), of each choice's best design:", "", *springs, ""]
        lines += _difference_lines(objective, at_full)
    return lines


_DOF = {"sway": "lateral", "yaw": "rotational"}
FREE_SPRINGS = ("parallel_stiffness", "damping", "series_stiffness")
"""A free joint's ``[joints.*]`` springs and damper, per metre of span."""


def spring_text(joint: str, values: Mapping[str, Any], span: float | None) -> str:
    """A free joint's springs to order: each of :data:`FREE_SPRINGS` in ``values`` (a zero
    damper or series spring left out) with its unit per metre of span, and for a fin of
    ``span`` [m] the whole fin's (the key times the span, as the fin's joint takes it)."""
    texts = []
    for name in FREE_SPRINGS:
        value = values.get(name)
        if not isinstance(value, int | float) or (not value and name != "parallel_stiffness"):
            continue
        per_metre = JOINT_SCHEMA[joint][name].unit  # e.g. "N m/rad per m"
        text = f"{name.replace('_', ' ')} {_g(value)} {per_metre}"
        if span is not None:
            text += f" ({_g(value * span)} {per_metre.rsplit(' per ', 1)[0]} for the whole fin)"
        texts.append(text)
    return ", ".join(texts) or "no spring"


def _springs_to_order(key: str, choice: Any, values: Mapping[str, Any],
                      row: Mapping[str, Any]) -> list[str]:
    """For a joint's mode (``joints.<joint>.mode``): the free joint's springs (its keys per
    metre of span, and the whole fin's), or the prescribed joint's recommended drive and its
    spring (the whole fin's with a span)."""
    parts = key.split(".")
    if len(parts) != 3 or parts[0] != "joints" or parts[2] != "mode" or parts[1] not in _DOF:
        return []
    joint, dof = parts[1], _DOF[parts[1]]
    whole = whole_fin_of(row)
    if choice == "free":
        span = row.get("span_span")
        given = {name: values[f"joints.{joint}.{name}"] for name in FREE_SPRINGS
                 if f"joints.{joint}.{name}" in values}
        text = spring_text(joint, given, span if isinstance(span, int | float) else None) \
            if given else "the base case's springs"
        return [f"- {choice}: {text}; no motor"]
    index = row.get(f"{dof}_best_scheme_index")  # a sweep table holds numbers only
    if not isinstance(index, int | float) or not 0 <= int(index) < len(SCHEMES):
        return []
    scheme = SCHEMES[int(index)]
    texts = [f"{choice}: the {joint} motor's recommended drive {scheme}"]
    for name in ("stiffness", "compliance"):
        column = f"{dof}_{scheme}_electrical_{name}"
        value = row.get(column)
        if isinstance(value, int | float) and value:
            texts.append(f"{name} {_g(value)} {unit(column, whole)}")
    power = row.get(f"{dof}_best_power")
    if isinstance(power, int | float):
        texts.append(f"battery power {_g(power)} {unit(f'{dof}_best_power', whole)}")
    return [f"- {', '.join(texts)}"]


def _difference_lines(objective: Objective, at_full: Sequence[tuple[Any, float]]) -> list[str]:
    """The best design of each choice at full numerics, and how much the best choice gains."""
    if len(at_full) < 2:
        return []
    ranked = sorted(at_full, key=lambda c: c[1], reverse=objective.maximize)
    (first, a), (second, b) = ranked[0], ranked[1]
    text = ", ".join(f"{c}: {_g(x)}" for c, x in at_full)
    gain = f" ({100 * (a / b - 1.0):+.1f} %)" if b else ""
    return [f"At full numerics, the best design of each choice: {text}; {first} is "
            f"{'ahead of' if objective.maximize else 'below'} {second} by {_g(abs(a - b))}"
            f"{gain} in {objective.name}.", ""]


def failure_lines(evaluations: Sequence[Evaluation], markdown: bool = True) -> list[str]:
    """Every failed evaluation, counted and listed with its reason (design.md or printout)."""
    failed = [ev for ev in evaluations if ev.status != "ok"]
    head = (f"{len(failed)} of {len(evaluations)} evaluations failed"
            + (":" if failed else "."))
    if markdown:
        lines = ["## Failed evaluations", "", head, ""]
    else:
        lines = [head]
    for ev in failed:
        where = ", ".join(f"{k} = {_g(x)}" for k, x in ev.values.items())
        text = f"{ev.phase} {ev.number + 1} ({where}): {ev.error}"
        lines.append(f"- {text}" if markdown else f"  {text}")
    return lines + ([""] if markdown else [])


def confirmed_lines(design: Design, pairs: Sequence[tuple[Evaluation, Evaluation]],
                    chosen: Evaluation) -> list[str]:
    """design.md's table of the candidates run again at full numerics, the chosen one marked."""
    objective = design.objectives[0]
    keys = [v.key for v in design.variables]

    def cell(found: Evaluation, key: str) -> str:
        applies = applicable(design.base, found.values)
        return _g(found.values.get(key)) if key in applies else "does not apply"

    lines = ["## The candidates at full numerics", "",
             f"The {len(pairs)} best distinct designs of the search, run again at the base "
             f"case's numerics; the best of them there is the design ({objective_word(objective)}"
             f" {objective.name}).", "",
             "| " + " | ".join([*keys, "search", "full numerics", ""]) + " |",
             "|---" * (len(keys) + 3) + "|"]
    for found, full in pairs:
        value = (_g(full.objectives[0]) + ("" if full.feasible else " (breaks a constraint)")
                 if full.status == "ok" and full.objectives else f"failed: {full.error}")
        mark = "**chosen**" if found is chosen else ""
        lines.append("| " + " | ".join([*(cell(found, k) for k in keys),
                                         _g(found.objectives[0]), value, mark]) + " |")
    return lines + [""]


def objective_word(objective: Objective) -> str:
    return "the most" if objective.maximize else "the least"
