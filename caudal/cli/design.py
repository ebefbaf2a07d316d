"""``caudal design``: search motion, springs and drives for the best robot (caudal.design)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from caudal.cli.common import EXIT_OK


def _executor(args: argparse.Namespace) -> Any:
    from caudal.sweep import DaskCluster, DaskScheduler, require_distributed

    if args.scheduler:
        require_distributed("--scheduler")
        scheduler = DaskScheduler(args.scheduler)
        scheduler.probe()
        return scheduler
    if args.dask_workers is not None:
        require_distributed("--dask-workers")
        return DaskCluster(args.dask_workers)
    return None


def _design(args: argparse.Namespace) -> int:
    from caudal.design import load_design, run_design
    from caudal.design.search import Evaluation
    from caudal.design.spec import MAX_TRIALS

    design = load_design(args.design)
    out = Path(args.out) if args.out else Path("results") / args.design.stem
    if args.trials is not None and not 2 <= args.trials <= MAX_TRIALS:
        from caudal.errors import InputError

        raise InputError(f"--trials = {args.trials}: must be from 2 to {MAX_TRIALS}")
    names = ", ".join(o.name for o in design.objectives)
    quiet = args.no_progress

    def report(ev: Evaluation) -> None:
        if quiet:
            return
        shown = ", ".join(f"{x:.4g}" for x in ev.objectives) if ev.objectives else ev.error
        mark = "feasible" if ev.feasible else (ev.status if ev.status != "ok" else "infeasible")
        print(f"  {ev.phase} {ev.number + 1}: {names} = {shown} ({mark})", file=sys.stderr)

    outcome = run_design(design, out, jobs=args.jobs, executor=_executor(args),
                         trials=args.trials, report=report)
    n = len(outcome.evaluations)
    if outcome.best is not None:
        value = outcome.confirmed[0]
        where = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in outcome.best.values.items())
        print(f"wrote {out}: design.md, best/ (case.toml), evaluations.csv ({n} evaluations, "
              f"{outcome.wall_seconds:.0f} s)")
        print(f"best: {where}; {names} = {value:.4g} at full numerics"
              + ("" if math.isfinite(value) else " (not finite: see design.md)"))
    else:
        print(f"wrote {out}: design.md, pareto.csv, pareto.nc, pareto.png, pareto/, "
              f"evaluations.csv ({n} evaluations, {len(outcome.front)} on the front, "
              f"{outcome.wall_seconds:.0f} s)")
    return EXIT_OK


def add_design(sub: Any) -> None:
    p = sub.add_parser(
        "design",
        help="search motion, springs and drives for the most range or speed (resumable)",
        description="Search the variables of a design file (a base case, [variables], "
        "[objectives], [constraints], [search]) for the best design, or the Pareto front of "
        "two objectives; confirm the result at the base case's numerics and write design.md, "
        "best/ (or pareto.*) and evaluations.csv into DIR. Evaluations are stored under "
        "DIR/store: run the same command again to resume. See docs/design.md.",
    )
    p.add_argument("design", type=Path, metavar="DESIGN.toml", help="design file")
    p.add_argument("--out", metavar="DIR", help="design folder (default results/<DESIGN name>)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=None, metavar="N",
                       help="local worker processes (default: one per core)")
    where.add_argument("--dask-workers", type=int, default=None, metavar="N",
                       help="start a Dask LocalCluster of N single-thread worker processes")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="submit to an existing Dask cluster (e.g. tcp://10.0.0.5:8786)")
    p.add_argument("--trials", type=int, default=None, metavar="N",
                   help="evaluations of the search (default: [search] trials)")
    p.add_argument("--no-progress", action="store_true", help="no line per evaluation")
    p.set_defaults(handler=_design)
