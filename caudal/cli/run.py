"""``caudal run``: one case into a run folder."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from caudal.cli.common import (
    EXIT_OK,
    terminate_as_exit,
)


def _progress_bar(enabled: bool) -> tuple[Callable[[float], None] | None, Callable[[], None]]:
    """A ``progress(fraction)`` callback drawing a tqdm bar on stderr, and its closer."""
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(
        total=1000,
        file=sys.stderr,
        desc="simulating",
        bar_format="{l_bar}{bar}| {elapsed}<{remaining}",
        leave=False,
    )

    def progress(fraction: float) -> None:
        done = int(round(1000 * min(max(fraction, 0.0), 1.0)))
        if done > bar.n:
            bar.update(done - bar.n)

    return progress, bar.close


def _run(args: argparse.Namespace) -> int:
    from caudal.config.load import load_case
    from caudal.output.runfolder import check_output_dir, write_run

    case = load_case(args.case, args.overrides)
    name = args.case.stem if args.case else "default"
    out = check_output_dir(args.out if args.out is not None else Path("results") / name)
    from caudal.config.limits import check_limits

    check_limits(case, force=args.force)

    from caudal.files import folder_lock
    from caudal.output.plotworker import PlotWorker
    from caudal.simulation import simulate

    show = not args.no_progress and sys.stderr.isatty()
    # one run at a time per folder; the figures' process imports matplotlib while this one
    # simulates
    with terminate_as_exit(), folder_lock(out), PlotWorker.for_run() as worker:
        progress, close = _progress_bar(show)
        try:
            result = simulate(case, progress=progress, force=args.force)
        finally:
            close()
        write_run(result, out, animation=args.animate, plot_start=worker.begin)
    summary = result.summary()
    shown = [f"{k} = {summary[k]:.4g}" for k in ("C_T", "C_P", "efficiency", "St_TE")
             if isinstance(summary.get(k), int | float) and math.isfinite(summary[k])]
    if isinstance(summary.get("frequency_hz"), int | float):
        shown.insert(0, f"f = {summary['frequency_hz']:.4g} Hz")
    print(f"wrote {out}" + (f": {', '.join(shown)}" if shown else ""))
    from caudal.output.printout import run_lines

    for line in run_lines(summary):
        print(line)
    free = {spec.name for spec in result.case.joints}
    for joint, name in (("sway", "lateral"), ("yaw", "rotational")):
        design = getattr(result, name, None)
        if design is None or design.motor is None:
            continue
        if joint in free:  # passive: what the battery table leaves out, said as such
            print(f"{joint} joint: free, no motor (its battery power is 0); the [drive.{joint}] "
                  f"motor moving it as it moved would cost: {design.best}")
        else:
            print(f"{joint} drive ([drive.{joint}]), recommended: {design.best}")
    for note in summary.get("notes", ()):
        print(f"note: {note}")
    return EXIT_OK


def add_run(sub: Any) -> None:
    p = sub.add_parser(
        "run",
        help="simulate one case and write a run folder",
        description="Simulate one case (the embedded default case when CASE is omitted) and write "
        "summary.json, timeseries.csv, timeseries.nc, case.toml and plots into the output folder.",
    )
    p.add_argument("case", nargs="?", type=Path, metavar="CASE", help="TOML case file")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: results/<CASE name>, or results/default)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="SECTION.KEY=VALUE", help="override one case key (repeatable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true",
                   help="start even when the estimated steps, memory or time exceed the limits")
    p.add_argument("--animate", action="store_true",
                   help="also write the wake animation wake.gif (a few seconds more)")
    p.add_argument("--no-animation", action="store_true",
                   help="no wake GIF (the default; kept for old scripts)")
    p.set_defaults(handler=_run)
