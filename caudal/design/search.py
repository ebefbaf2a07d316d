"""The search of ``caudal design``: optuna asks, the sweep store evaluates, optuna is told.

One objective: optuna's TPE sampler with its constraint handling (each constraint's violation
as a trial's constraint value, ``Trial.set_constraint``), then a compass search from the best
feasible point (each continuous variable moved by a step, the step halved when nothing
improves). Two
objectives: NSGA-II with the same constraint handling; the front is the feasible evaluations no
other feasible evaluation dominates.

Every evaluation is a case run through :func:`caudal.sweep.run_cases` into the design folder's
store, at the search's numerics: a stored case is never computed twice, so a killed design,
run again, is told the same values, asks the same points (the samplers are seeded) and resumes
where it stopped. Why optuna: docs/design.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from caudal.config.joints import applicable
from caudal.config.model import Case
from caudal.config.overrides import apply_values
from caudal.config.parse import case_from_dict
from caudal.design.spec import Design, Objective, Variable, resolve_output
from caudal.errors import CaseError
from caudal.sweep import flatten_summary, run_cases

__all__ = ["Evaluation", "evaluate", "search", "front", "base_case", "as_number", "why_infeasible",
           "POLISH_ROUNDS"]

POLISH_ROUNDS = 3
"""Step halvings of the compass search."""
_INFEASIBLE = 1e30


@dataclass(frozen=True)
class Evaluation:
    """One evaluated design point."""

    number: int
    phase: str
    values: dict[str, Any]
    status: str
    """``"ok"``, ``"failed"`` (the case failed: invalid, diverged, no self-propelled speed) or
    ``"lost"`` (the executor lost it: a worker process died)."""
    row: dict[str, Any] = field(default_factory=dict)
    objectives: tuple[float, ...] = ()
    violations: tuple[float, ...] = ()
    error: str = ""
    key: str | None = None

    @property
    def feasible(self) -> bool:
        return self.status == "ok" and all(v == 0.0 for v in self.violations) and all(
            math.isfinite(v) for v in self.objectives)


def base_case(design: Design, values: dict[str, Any], search_numerics: bool = True) -> Case:
    """The case of a design point: the base with ``values`` (and the search's numerics); a
    variable that does not apply to the joint modes of the point (a prescribed yaw's amplitude
    where the yaw is free, a free yaw's spring where it is prescribed) is left out
    (:func:`caudal.config.joints.applicable`)."""
    extra = {f"numerics.{k}": v for k, v in design.search.numerics.items()} \
        if search_numerics else {}
    return case_from_dict(apply_values(design.base, {**extra, **applicable(design.base, values)}),
                          design.base_dir)


def as_number(value: Any) -> float:
    """A table's value as a float: NaN when it is missing (None); 0 is 0, not missing."""
    return math.nan if value is None else float(value)


def _score(design: Design, row: dict[str, Any]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    names = list(row)
    objectives = tuple(as_number(row.get(resolve_output(o.name, names)))
                       for o in design.objectives)
    violations = []
    for c in design.constraints:
        value = row.get(resolve_output(c.name, names))
        violations.append(c.violation(None if value is None else float(value)))
    return objectives, tuple(violations)


def evaluate(design: Design, points: Sequence[dict[str, Any]], store: Path, phase: str,
             start: int, search_numerics: bool = True, **options: Any) -> list[Evaluation]:
    """Run design points through the store (``options`` as :func:`caudal.sweep.run_cases`)."""
    cases: list[tuple[dict[str, Any], Case | CaseError]] = []
    for values in points:
        try:
            cases.append((values, base_case(design, values, search_numerics)))
        except CaseError as exc:
            cases.append((values, exc))
    table = run_cases(cases, store, **options)
    out = []
    for i, (values, record) in enumerate(zip(points, table.records, strict=True)):
        number = start + i
        if record.status != "ok" or record.summary is None:
            error = record.error or {}
            status = "lost" if error.get("lost") else "failed"
            out.append(Evaluation(number, phase, dict(values), status,
                                  error=str(error.get("message", record.status)),
                                  key=record.key))
            continue
        row = flatten_summary(record.summary)
        try:
            objectives, violations = _score(design, row)
        except CaseError as exc:
            out.append(Evaluation(number, phase, dict(values), "failed", row, error=str(exc),
                                  key=record.key))
            continue
        out.append(Evaluation(number, phase, dict(values), "ok", row, objectives, violations,
                              key=record.key))
    return out


def _distributions(variables: Sequence[Variable]) -> dict[str, Any]:
    from optuna.distributions import (
        CategoricalDistribution,
        FloatDistribution,
        IntDistribution,
    )

    out: dict[str, Any] = {}
    for v in variables:
        if v.choices:
            out[v.key] = CategoricalDistribution(list(v.choices))
        elif v.integer:
            out[v.key] = IntDistribution(int(v.low or 0), int(v.high or 0), log=v.log)
        else:
            out[v.key] = FloatDistribution(float(v.low or 0), float(v.high or 0), log=v.log)
    return out


def _study(design: Design) -> Any:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    seed = design.search.seed
    if len(design.objectives) == 1:
        sampler: Any = optuna.samplers.TPESampler(
            seed=seed, n_startup_trials=min(10, max(2, design.search.trials // 4)))
    else:
        sampler = optuna.samplers.NSGAIISampler(
            seed=seed, population_size=max(4, min(16, design.search.trials // 4)))
    return optuna.create_study(
        sampler=sampler,
        directions=["maximize" if o.maximize else "minimize" for o in design.objectives])


def _tell(study: Any, trial: Any, ev: Evaluation) -> None:
    from optuna.trial import TrialState

    if ev.status != "ok" or not all(math.isfinite(v) for v in ev.objectives):
        study.tell(trial, state=TrialState.FAIL)
        return
    for i, v in enumerate(ev.violations):  # <= 0 is feasible to optuna's samplers
        trial.set_constraint(f"constraint_{i}", min(v, _INFEASIBLE))
    study.tell(trial, list(ev.objectives))


def _better(a: Evaluation, b: Evaluation | None, objective: Objective) -> bool:
    if not a.feasible:
        return False
    if b is None:
        return True
    sign = 1.0 if objective.maximize else -1.0
    return sign * a.objectives[0] > sign * b.objectives[0]


def why_infeasible(evaluations: Sequence[Evaluation], where: str) -> str:
    """The message of a search that found nothing feasible: lost evaluations are a worker
    failure, failed ones the cases' own errors; only evaluations that ran and missed the
    constraints ask for wider bounds. ``where`` names the evaluations file."""
    n = len(evaluations)
    lost = [ev for ev in evaluations if ev.status == "lost"]
    failed = [ev for ev in evaluations if ev.status == "failed"]
    if lost:
        return (f"no feasible design: {len(lost)} of {n} evaluations were lost by the executor "
                f"(a worker process failed: {lost[0].error}); not an answer of the design, run "
                f"it again to retry them (see {where})")
    if len(failed) == n:
        return (f"no feasible design: every one of the {n} evaluations failed (the first: "
                f"{failed[0].error}; see {where})")
    nan = sum(ev.status == "ok" and not all(math.isfinite(v) for v in ev.objectives)
              for ev in evaluations)
    undefined = (f"; the objective is not defined at {nan} of them (a battery table leaves out "
                 "what means nothing, see each run's notes)") if nan else ""
    return (f"no feasible design among {n} evaluations ({len(failed)} failed{undefined}; see "
            f"{where}); widen the variables' bounds or relax the constraints")


def best(evaluations: Sequence[Evaluation], objective: Objective) -> Evaluation | None:
    """The best feasible evaluation (None if none is feasible)."""
    found: Evaluation | None = None
    for ev in evaluations:
        if _better(ev, found, objective):
            found = ev
    return found


def _polish(design: Design, start: Evaluation, run: Callable[[list[dict[str, Any]], str],
                                                             list[Evaluation]]) -> None:
    """Compass search from ``start`` over the continuous variables (one objective)."""
    objective = design.objectives[0]
    current = start
    bounds = {v.key: (float(v.low), float(v.high)) for v in design.variables
              if v.continuous and v.low is not None and v.high is not None and not v.integer}
    steps = {key: 0.1 * (hi - lo) for key, (lo, hi) in bounds.items()}
    for _ in range(POLISH_ROUNDS):
        if not steps:
            return
        trial_points = []
        for key, (lo, hi) in bounds.items():
            for sign in (1.0, -1.0):
                value = min(max(current.values[key] + sign * steps[key], lo), hi)
                if value != current.values[key]:
                    trial_points.append({**current.values, key: value})
        found = best(run(trial_points, "polish"), objective)
        if found is not None and _better(found, current, objective):
            current = found
        else:
            steps = {k: s / 2.0 for k, s in steps.items()}


def search(design: Design, store: Path, *, trials: int | None = None,
           report: Callable[[Evaluation], None] | None = None,
           **options: Any) -> list[Evaluation]:
    """Every evaluation of the search (and the polish), in order (see the module notes)."""
    evaluations: list[Evaluation] = []

    def run(points: list[dict[str, Any]], phase: str) -> list[Evaluation]:
        found = evaluate(design, points, store, phase, len(evaluations), **options) \
            if points else []
        evaluations.extend(found)
        for ev in found:
            if report is not None:
                report(ev)
        return found

    study = _study(design)
    distributions = _distributions(design.variables)
    budget = design.search.trials if trials is None else trials
    while sum(ev.phase == "search" for ev in evaluations) < budget:
        left = budget - sum(ev.phase == "search" for ev in evaluations)
        asked = [study.ask(distributions) for _ in range(min(design.search.batch, left))]
        found = run([dict(t.params) for t in asked], "search")
        for trial, ev in zip(asked, found, strict=True):
            _tell(study, trial, ev)
    if len(design.objectives) == 1 and design.search.polish:
        start = best(evaluations, design.objectives[0])
        if start is not None:
            _polish(design, start, run)
    return evaluations


def front(evaluations: Sequence[Evaluation], objectives: Sequence[Objective]
          ) -> list[Evaluation]:
    """The feasible evaluations no other feasible evaluation dominates (two objectives), sorted
    by the first objective; duplicates of a point kept once."""
    signs = [1.0 if o.maximize else -1.0 for o in objectives]
    pts = [ev for ev in evaluations if ev.feasible]

    def dominates(a: Evaluation, b: Evaluation) -> bool:
        ge = all(s * x >= s * y for s, x, y in zip(signs, a.objectives, b.objectives, strict=True))
        gt = any(s * x > s * y for s, x, y in zip(signs, a.objectives, b.objectives, strict=True))
        return ge and gt

    seen: set[tuple[float, ...]] = set()
    out = []
    for a in pts:
        if any(dominates(b, a) for b in pts) or a.objectives in seen:
            continue
        seen.add(a.objectives)
        out.append(a)
    return sorted(out, key=lambda ev: ev.objectives[0])
