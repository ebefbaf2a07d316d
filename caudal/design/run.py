"""``caudal design``: search, confirm at full numerics, write the design folder.

The folder holds ``store/`` (the search's evaluations, a sweep store), ``confirm/`` (the
full-numerics runs of the final designs and the sensitivity), ``evaluations.csv``, and either
``best/`` (a run folder with ``case.toml``) and ``design.md`` (with the objective at +-10 % of
each continuous variable, at the search's numerics), or ``pareto.csv``, ``pareto.nc``,
``pareto.png``, ``pareto/point_NN.toml`` and ``design.md``. A folder is caudal's design folder by
its marker (``.caudal-design``); another non-empty folder is never written into.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from caudal.config.joints import applicable
from caudal.design.findings import (
    choice_lines,
    confirmed_lines,
    failure_lines,
    flatness,
    flatness_lines,
)
from caudal.design.report import (
    SENSITIVITY,
    design_markdown,
    objective_text,
    write_evaluations,
    write_front,
)
from caudal.design.search import (
    Evaluation,
    as_number,
    base_case,
    best,
    evaluate,
    front,
    search,
    why_infeasible,
)
from caudal.design.spec import MAX_TRIALS, Design, resolve_output
from caudal.errors import InputError, NoFeasibleDesignError
from caudal.files import atomic_write_text, check_target_folder, write_json

__all__ = ["DesignOutcome", "run_design", "MARKER"]

MARKER = ".caudal-design"


@dataclass(frozen=True)
class DesignOutcome:
    """What a design run found: every evaluation, the best one (one objective) or the front
    (two), the full-numerics value(s), the wall time [s]."""

    evaluations: tuple[Evaluation, ...]
    best: Evaluation | None
    front: tuple[Evaluation, ...]
    confirmed: tuple[float, ...]
    wall_seconds: float


def _replaceable(path: Path) -> None:
    if (path / MARKER).exists() or not any(path.iterdir()):
        return
    raise InputError(f"output folder {path} exists and is not a caudal design folder (no "
                     f"{MARKER}); caudal writes only into its own folders")


def _sensitivity_points(design: Design, values: dict[str, Any]
                        ) -> tuple[list[str], list[dict[str, Any]]]:
    """The continuous variables that apply at the optimum (not a free yaw's prescribed
    amplitude, say) and, for each, the optimum with it at -10 % and +10 %."""
    keys, points = [], []
    applies = applicable(design.base, values)
    for v in design.variables:
        if v.continuous and isinstance(values.get(v.key), int | float) and v.key in applies:
            keys.append(v.key)
            for factor in (1.0 - SENSITIVITY, 1.0 + SENSITIVITY):
                x = values[v.key] * factor
                points.append({**values, v.key: int(round(x)) if v.integer else x})
    return keys, points


def _with_objectives(design: Design, folder: Path, summary_path: Path) -> float:
    """Add each objective under its own name to ``best/summary.json``; its value."""
    from caudal.sweep import flatten_summary

    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    flat = flatten_summary(summary)
    value = math.nan
    for o in design.objectives:
        value = as_number(flat.get(resolve_output(o.name, list(flat))))
        summary.setdefault(o.name.replace(".", "_"), value)
    summary["design"] = {"objectives": [objective_text(o) for o in design.objectives],
                         "folder": str(folder)}
    write_json(summary, summary_path)
    return value


CONFIRMED = 3
"""Candidates of a one-objective search run again at full numerics; the best of them is the
design (the search's numerics rank designs less finely than the differences between them)."""


def _candidates(design: Design, evaluations: list[Evaluation]) -> list[Evaluation]:
    """The :data:`CONFIRMED` best feasible evaluations at distinct design points, and the best
    of each choice of every categorical variable that is not among them (so that design.md
    compares the choices at full numerics too)."""
    sign = 1.0 if design.objectives[0].maximize else -1.0
    ranked = sorted((ev for ev in evaluations if ev.feasible),
                    key=lambda ev: -sign * ev.objectives[0])
    out: list[Evaluation] = []
    for ev in ranked:
        if all(ev.values != c.values for c in out):
            out.append(ev)
        if len(out) == CONFIRMED:
            break
    for v in design.variables:
        for choice in v.choices:
            top = next((ev for ev in ranked if ev.values.get(v.key) == choice), None)
            if top is not None and all(top.values != c.values for c in out):
                out.append(top)
    return out


def _confirm_store(design: Design, folder: Path) -> Path:
    """Where the full-numerics runs are stored: the search's own store when the search runs at
    the base case's numerics (its cases are then the same, and stored already), a store of
    their own otherwise."""
    return folder / ("confirm" if design.search.numerics else "store")


def _confirm(design: Design, folder: Path, evaluations: list[Evaluation],
             options: dict[str, Any]) -> tuple[Evaluation, list[tuple[Evaluation, Evaluation]]]:
    """The design: the best of the candidates at full numerics, and every (search, confirmed)
    pair."""
    candidates = _candidates(design, evaluations)
    if not candidates:
        raise NoFeasibleDesignError(why_infeasible(evaluations, str(folder / "evaluations.csv")))
    full = evaluate(design, [c.values for c in candidates], _confirm_store(design, folder),
                    "confirm", 0, search_numerics=False, **options)
    pairs = list(zip(candidates, full, strict=True))
    chosen = best([f for _, f in pairs], design.objectives[0])
    if chosen is None:  # none holds at full numerics: the search's best, reported as such
        return candidates[0], pairs
    return next(c for c, f in pairs if f is chosen), pairs


def _single(design: Design, folder: Path, evaluations: list[Evaluation],
            options: dict[str, Any]) -> tuple[Evaluation, float]:
    from caudal.output.runfolder import write_run
    from caudal.simulation import simulate

    found, pairs = _confirm(design, folder, evaluations, options)
    result = simulate(base_case(design, found.values, search_numerics=False))
    write_run(result, folder / "best")
    confirmed = _with_objectives(design, folder, folder / "best" / "summary.json")
    keys, points = _sensitivity_points(design, found.values)
    runs = evaluate(design, points, folder / "store", "sensitivity", 0,
                    **options) if points else []
    table: dict[str, tuple[Evaluation | None, Evaluation | None]] = {
        key: (runs[2 * i], runs[2 * i + 1]) for i, key in enumerate(keys)}
    text = design_markdown(design, found, result, len(evaluations), table, confirmed)
    extra = [*confirmed_lines(design, pairs, found), *flatness_lines(
        design, flatness(design, evaluations)), *choice_lines(design, evaluations, pairs),
        *failure_lines(evaluations)]
    atomic_write_text(folder / "design.md", _before_files(text, extra))
    _figure(design, evaluations, folder)
    return found, confirmed


def _before_files(text: str, extra: list[str]) -> str:
    """design.md with ``extra`` sections before its closing list of files."""
    head, sep, tail = text.rpartition("\nFiles: ")
    body = "\n".join(extra)
    return f"{head}\n\n{body}{sep}{tail}" if sep else f"{text}\n{body}\n"


def _figure(design: Design, evaluations: list[Evaluation], folder: Path) -> Path:
    """design.png: every evaluation's objective in order, and against each variable."""
    from caudal.files import atomic_path
    from caudal.plots.design import evaluations_figure

    fig = evaluations_figure(design, evaluations)
    with atomic_path(folder / "design.png") as tmp:
        fig.savefig(tmp, dpi=110)
    return folder / "design.png"


def _pareto(design: Design, folder: Path, evaluations: list[Evaluation],
            options: dict[str, Any]) -> tuple[list[Evaluation], list[float]]:
    points = front(evaluations, design.objectives)
    if not points:
        raise NoFeasibleDesignError(why_infeasible(evaluations, str(folder / "evaluations.csv")))
    full = evaluate(design, [p.values for p in points], _confirm_store(design, folder),
                    "front", 0, search_numerics=False, **options)
    (folder / "pareto").mkdir(exist_ok=True)
    for i, p in enumerate(points):
        atomic_write_text(folder / "pareto" / f"point_{i:02d}.toml",
                          base_case(design, p.values, search_numerics=False).to_toml())
    write_front(design, points, full, evaluations, folder)
    _figure(design, evaluations, folder)
    lines = ["# The design: the Pareto front of " + " and ".join(
        objective_text(o) for o in design.objectives), "",
        f"{len(evaluations)} evaluations; {len(points)} non-dominated feasible points "
        "(pareto.csv, pareto.png; each point's case at full numerics in pareto/).", "",
        "| point | " + " | ".join(v.key for v in design.variables) + " | "
        + " | ".join(f"{o.name} (full numerics)" for o in design.objectives) + " |",
        "|---" * (1 + len(design.variables) + len(design.objectives)) + "|"]
    for i, (p, f) in enumerate(zip(points, full, strict=True)):
        cells = [f"{p.values[v.key]:.4g}" if isinstance(p.values[v.key], float)
                 else str(p.values[v.key]) for v in design.variables]
        cells += [f"{x:.4g}" for x in (f.objectives or [math.nan] * len(design.objectives))]
        lines.append(f"| {i} | " + " | ".join(cells) + " |")
    lines += ["", "Read the front from one end to the other: every point is the best of one "
              "objective for its value of the other; between neighbours, what one gains the "
              "other pays.", "", *failure_lines(evaluations)]
    atomic_write_text(folder / "design.md", "\n".join(lines))
    return points, [f.objectives[0] if f.objectives else math.nan for f in full]


def _check_arguments(design: Any, out_dir: Any, jobs: Any, trials: Any) -> None:
    """run_design's arguments, as the command checks its options (InputError, not TypeError)."""
    if not isinstance(design, Design):
        raise InputError(f"run_design needs a Design (load_design or parse_design), not "
                         f"{type(design).__name__}")
    if not isinstance(out_dir, str | Path):
        raise InputError(f"the design folder must be a path (got {type(out_dir).__name__})")
    for name, value, low in (("jobs", jobs, 1), ("trials", trials, 2)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                  or not low <= value <= MAX_TRIALS):
            raise InputError(f"{name} = {value!r}: must be an integer from {low} to "
                             f"{MAX_TRIALS}")


def run_design(design: Design, out_dir: str | Path, *, jobs: int | None = None,
               executor: Any = None, trials: int | None = None,
               report: Callable[[Evaluation], None] | None = None) -> DesignOutcome:
    """Run a design (see the module notes) into ``out_dir``.

    Parameters
    ----------
    design : Design
    out_dir : str or Path
        The design folder (new, empty, or an earlier design folder: stored evaluations are
        reused).
    jobs : int, optional
        Local workers (default one per core); or ``executor``, a sweep executor spec
        (:class:`caudal.sweep.DaskCluster`, :class:`caudal.sweep.DaskScheduler`).
    trials : int, optional
        The search's evaluations (default ``[search] trials``).
    report : callable, optional
        Called with every finished :class:`Evaluation`.

    Raises
    ------
    caudal.errors.NoFeasibleDesignError
        When no evaluation meets the constraints (``evaluations.csv`` is written first).
    caudal.errors.InputError
        Before any work: arguments of the wrong type or range (``jobs``, ``trials``), a folder
        that is not caudal's, a ``best/`` in it holding files of yours.
    """
    from caudal.output.runfolder import check_output_dir
    from caudal.sweep import LocalPool

    _check_arguments(design, out_dir, jobs, trials)
    start = time.perf_counter()
    folder = check_target_folder(out_dir, _replaceable)
    if (folder / "best").exists():  # a user's file there is refused now, not after the search
        check_output_dir(folder / "best")
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / MARKER, "caudal design folder\n")
    spec = LocalPool(jobs) if executor is None else executor
    with spec.open(max(2, design.search.batch)) as (pool, _):
        options: dict[str, Any] = {"executor": pool}
        assert isinstance(pool, cf.Executor)
        evaluations = search(design, folder / "store", trials=trials, report=report, **options)
        write_evaluations(design, evaluations, folder / "evaluations.csv")
        if len(design.objectives) == 1:
            found, value = _single(design, folder, evaluations, options)
            return DesignOutcome(tuple(evaluations), found, (), (value,),
                                 time.perf_counter() - start)
        points, values = _pareto(design, folder, evaluations, options)
        return DesignOutcome(tuple(evaluations), None, tuple(points), tuple(values),
                             time.perf_counter() - start)
