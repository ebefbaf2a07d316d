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
    from caudal.design.findings import failure_lines
    from caudal.design.spec import MAX_TRIALS

    design = load_design(args.design)
    out = Path(args.out) if args.out else Path("results") / args.design.stem
    if args.trials is not None and not 2 <= args.trials <= MAX_TRIALS:
        from caudal.errors import InputError

        raise InputError(f"--trials = {args.trials}: must be from 2 to {MAX_TRIALS}")
    names = ", ".join(o.name for o in design.objectives)
    total = design.search.trials if args.trials is None else args.trials
    progress = None if args.no_progress else DesignProgress(total, names)
    outcome = run_design(design, out, jobs=args.jobs, executor=_executor(args),
                         trials=args.trials,
                         report=progress.report if progress else None)
    if progress is not None:
        progress.close()
    n = len(outcome.evaluations)
    for line in failure_lines(outcome.evaluations, markdown=False):
        print(line)
    if outcome.best is not None:
        value = outcome.confirmed[0]
        from caudal.config.joints import applicable

        applies = applicable(design.base, outcome.best.values)  # not a free yaw's theta0
        where = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in applies.items())
        print(f"wrote {out}: design.md, best/ (case.toml), evaluations.csv ({n} evaluations, "
              f"{outcome.wall_seconds:.0f} s)")
        print(f"best: {where}; {names} = {value:.4g} at full numerics"
              + ("" if math.isfinite(value) else " (not finite: see design.md)"))
    else:
        print(f"wrote {out}: design.md, pareto.csv, pareto.nc, pareto.png, pareto/, "
              f"evaluations.csv ({n} evaluations, {len(outcome.front)} on the front, "
              f"{outcome.wall_seconds:.0f} s)")
    return EXIT_OK


class DesignProgress:
    """Progress of a search: a bar on a terminal, a plain line per evaluation otherwise; with
    the search's total and the time left (estimated from the mean time per evaluation). The
    polish, the confirmation and the sensitivity runs come after the total, counted on."""

    def __init__(self, total: int, names: str, stream: Any = None) -> None:
        import time

        self.total, self.names, self.done = total, names, 0
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self.bar: Any = None
        if getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=self.stream, unit="evaluation", leave=True)

    def eta(self) -> str:
        """``12 s elapsed, about 40 s left`` (the left part only within the search)."""
        import time

        elapsed = time.perf_counter() - self.start
        text = f"{elapsed:.0f} s elapsed"
        if 0 < self.done < self.total:
            text += f", about {elapsed / self.done * (self.total - self.done):.0f} s left"
        return text

    def report(self, ev: Any) -> None:
        """One finished evaluation (:class:`caudal.design.Evaluation`)."""
        self.done += ev.phase == "search"
        shown = ", ".join(f"{x:.4g}" for x in ev.objectives) if ev.objectives else ev.error
        mark = "feasible" if ev.feasible else ("failed" if ev.status != "ok" else "infeasible")
        if self.bar is not None:
            if ev.phase == "search":
                self.bar.update(1)
            self.bar.set_postfix_str(f"{ev.phase}: {self.names} = {shown} ({mark})"[:60])
            return
        count = f"{self.done}/{self.total}" if ev.phase == "search" else f"{ev.number + 1}"
        print(f"  {ev.phase} {count}: {self.names} = {shown} ({mark}); {self.eta()}",
              file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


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
