"""``caudal bench``: speed figures (a benchmark, not a test)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from caudal.cli.common import (
    EXIT_OK,
)
from caudal.errors import InputError


def _bench(args: argparse.Namespace) -> int:
    import dataclasses

    from caudal.bench import BenchSettings, format_report, run_benchmarks

    out = Path(args.json) if args.json else None
    if out is not None and (out.is_dir() or not out.parent.is_dir()):
        raise InputError(f"--json {out}: not a file in an existing folder")
    settings = BenchSettings.quick() if args.quick else BenchSettings()
    if args.no_reproduce:
        settings = dataclasses.replace(settings, reproduce=False)

    def say(part: str) -> None:
        print(f"... {part}", file=sys.stderr, flush=True)

    results = run_benchmarks(settings, report=say)
    print(format_report(results))
    if out is not None:
        from caudal.files import write_json

        write_json(results, out)
        print(f"wrote {out}")
    return EXIT_OK


def add_bench(sub: Any) -> None:
    p = sub.add_parser(
        "bench",
        help="measure the speed of the wake sums, the wake management and the study",
        description="Time the compiled kernels against the numpy reference, the cost per cycle "
        "with and without far-wake management, one default case, the tree code on a large "
        "wake and `caudal reproduce`, on this machine, and print the figures (a benchmark, not "
        "a test: it never fails on a slow machine).",
    )
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    p.add_argument("--quick", action="store_true",
                   help="a short run: skip the unmanaged wake and the study, fewer repeats")
    p.add_argument("--no-reproduce", action="store_true", help="do not time caudal reproduce")
    p.set_defaults(handler=_bench)


def _warmup(args: argparse.Namespace) -> int:
    import time

    from caudal.warmup import warm_up

    t0 = time.perf_counter()
    warm_up()
    print(f"compiled caudal's kernels into numba's cache in {time.perf_counter() - t0:.0f} s")
    return EXIT_OK


def add_warmup(sub: Any) -> None:
    """Register ``caudal warmup``."""
    p = sub.add_parser("warmup", help="compile every kernel into numba's cache (once after "
                       "installing)",
                       description="Compile every compiled kernel of caudal once into numba's "
                       "on-disk cache, so that no later command waits for the compiler (a fresh "
                       "install's first run otherwise pays a minute or two). make setup runs it.")
    p.set_defaults(handler=_warmup)
