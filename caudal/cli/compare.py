"""``caudal compare DIR... [--csv FILE]``: the headline numbers of run folders side by side,
with the inputs that differ between them named."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path
from typing import Any

from caudal.cli.common import EXIT_OK

__all__ = ["HEADLINE", "compare_table", "add_compare"]

HEADLINE = ("speed", "thrust", "power", "efficiency", "battery.sway_power",
            "battery.yaw_power", "battery.power", "battery.range", "lateral.best.scheme",
            "rotational.best.scheme")
"""The summary entries shown for each run folder (those it has)."""


def _read(folder: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    from caudal.errors import InputError
    from caudal.quantities import flatten

    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError(f"{folder} is not a run folder: no readable summary.json") from None
    return flatten(summary), flatten(summary.get("case", {}))


def compare_table(folders: list[Path]) -> tuple[list[str], list[list[str]]]:
    """Header and rows: one row per differing input (``case.<key>``) and per headline number,
    one column per folder; units from the registry through each run's basis."""
    from caudal.quantities import unit, whole_fin_of

    read = [_read(f) for f in folders]
    header = ["quantity", *(str(f) for f in folders)]
    rows: list[list[str]] = []
    keys = sorted({k for _, case in read for k in case})
    for key in keys:
        values = [case.get(key) for _, case in read]
        if len({json.dumps(v) for v in values}) > 1:
            rows.append([f"input {key}", *("-" if v is None else str(v) for v in values)])
    for name in HEADLINE:
        cells = []
        for flat, _ in read:
            value = flat.get(name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                cells.append("-" if value is None else str(value))
                continue
            u = unit(name, whole_fin_of(flat))
            text = f"{value:.4g}" if math.isfinite(value) else "n/a"
            cells.append(text if u in ("1", "") else f"{text} {u}")
        if any(c != "-" for c in cells):
            rows.append([name, *cells])
    return header, rows


def _compare(args: argparse.Namespace) -> int:
    header, rows = compare_table([Path(d) for d in args.dirs])
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    for r in [header, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
    if args.csv:
        from caudal.files import atomic_write_text

        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows([header, *rows])
        atomic_write_text(args.csv, buf.getvalue())
        print(f"wrote {args.csv}")
    return EXIT_OK


def add_compare(sub: Any) -> None:
    p = sub.add_parser("compare", help="headline numbers of run folders side by side",
                       description="The speed, thrust, power, efficiency, battery power per "
                       "joint, range and recommended drives of several run folders side by "
                       "side, after the inputs that differ between them.")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run folders (caudal run --out)")
    p.add_argument("--csv", type=Path, metavar="FILE", help="also write the table as CSV")
    p.set_defaults(handler=_compare)
