"""The figure of ``caudal design`` with two objectives: every feasible evaluation and the front."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from caudal.plots.common import figure

__all__ = ["pareto_figure", "evaluations_figure"]


def _objective_label(name: str, whole_fin: bool, suffix: str = "") -> str:
    """``name [unit]`` of an objective (the registry's unit, the whole fin's for a fin)."""
    from caudal.quantities import unit

    try:
        return f"{name} [{unit(name, whole_fin)}]{suffix}"
    except KeyError:
        return f"{name}{suffix}"


def _variable_label(key: str) -> str:
    """``key [unit]`` of a design variable (its case key's unit from the schema)."""
    from caudal.config.overrides import key_of

    try:
        unit = key_of(key).unit
    except Exception:  # not a case key: no unit is guessed
        return key
    return f"{key} [{'1' if unit in ('-', '') else unit}]"


def pareto_figure(objectives: Sequence[Any], feasible: Sequence[Sequence[float]],
                  front: Sequence[Sequence[float]], whole_fin: bool = False) -> Figure:
    """The two objectives of every feasible evaluation (grey) and the non-dominated front
    (``whole_fin``: the design is a fin's, its loads the whole fin's)."""

    fig = figure(6.5, 5.0)
    ax = fig.subplots()
    if feasible:
        pts = np.asarray(feasible, dtype=float)
        ax.plot(pts[:, 0], pts[:, 1], "o", color="0.7", ms=4, label="feasible evaluations")
    if front:
        f = np.asarray(front, dtype=float)
        ax.plot(f[:, 0], f[:, 1], "-o", color="C3", ms=6, label="Pareto front")
    labels = [_objective_label(o.name, whole_fin, f" ({'max' if o.maximize else 'min'})")
              for o in objectives]
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("caudal design: the best trade-offs found", fontsize=10)
    return fig


def evaluations_figure(design: Any, evaluations: Sequence[Any]) -> Figure:
    """The first objective of every evaluation in order (feasible filled, infeasible open,
    failed as crosses on the axis), and, for one objective, the objective against each
    variable (numbers; a categorical variable by choice), each with its unit."""
    from caudal.quantities import whole_fin_of

    objective = design.objectives[0]
    whole = any(whole_fin_of(ev.row) for ev in evaluations if ev.status == "ok" and ev.row)
    label = _objective_label(objective.name, whole)
    panels = 1 + (len(design.variables) if len(design.objectives) == 1 else 0)
    fig = figure(4.2 * min(panels, 3), 3.6 * ((panels + 2) // 3))
    axes = np.atleast_1d(fig.subplots((panels + 2) // 3, min(panels, 3))).ravel()
    ok = [ev for ev in evaluations if ev.status == "ok" and ev.objectives]
    feasible = [ev for ev in ok if ev.feasible]
    infeasible = [ev for ev in ok if not ev.feasible]
    failed = [ev for ev in evaluations if ev.status != "ok"]
    ax = axes[0]
    for group, style, name in ((feasible, {"ls": "", "marker": "o", "color": "C0"},
                                "feasible"),
                               (infeasible, {"ls": "", "marker": "o", "mfc": "none",
                                             "color": "C1"}, "infeasible")):
        if group:
            ax.plot([ev.number + 1 for ev in group], [ev.objectives[0] for ev in group],
                    ms=4, label=name, **style)
    if failed:
        bottom = min((ev.objectives[0] for ev in ok), default=0.0)
        ax.plot([ev.number + 1 for ev in failed], [bottom] * len(failed), "x", color="C3",
                label=f"failed ({len(failed)})")
    ax.set_xlabel("evaluation")
    ax.set_ylabel(label)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    for ax, v in zip(axes[1:panels], design.variables, strict=False):
        for group, face in ((feasible, "C0"), (infeasible, "none")):
            xs = [ev.values.get(v.key) for ev in group]
            if v.choices:
                xs = [list(v.choices).index(x) if x in v.choices else np.nan for x in xs]
            ax.plot(xs, [ev.objectives[0] for ev in group], "o", ms=4, mfc=face, color="C0"
                    if face != "none" else "C1")
        if v.choices:
            ax.set_xticks(range(len(v.choices)), [str(c) for c in v.choices])
        ax.set_xlabel(_variable_label(v.key))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[panels:]:
        ax.set_visible(False)
    fig.suptitle(f"caudal design: {'maximise' if objective.maximize else 'minimise'} "
                 f"{objective.name}, {len(evaluations)} evaluations", fontsize=10)
    return fig
