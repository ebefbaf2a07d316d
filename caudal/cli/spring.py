"""``caudal spring``: a joint's springs and drive from a load history."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from caudal.cli.common import (
    EXIT_OK,
)
from caudal.errors import InputError


def _check_args(args: argparse.Namespace) -> None:
    if not args.loads.exists():
        raise InputError(f"{args.loads}: no such file or folder")
    if args.loads.is_dir() and args.period is not None:
        raise InputError("--period: a run folder has its own period; --period is for CSV files")
    for name in ("period", "speed"):
        value = getattr(args, name)
        if value is not None and not (value > 0 and value < float("inf")):
            raise InputError(f"--{name} = {value}: must be a finite number > 0")
    if args.min_saving is not None and not 0.0 <= args.min_saving < 1.0:
        raise InputError(f"--min-saving = {args.min_saving}: must be a fraction in [0, 1), "
                         "e.g. 0.01 for 1 %")
    bounds = (args.compliance_min, args.compliance_max, args.stiffness_min, args.stiffness_max)
    if any(v != v for v in bounds if v is not None):
        raise InputError("compliance and stiffness bounds must be numbers, not nan")


def _record(args: argparse.Namespace) -> tuple[Any, Any, Any, float | None, float | None,
                                                float | None]:
    """(t, x, f, period, speed, span) from a CSV file or a run folder's last cycle; ``span``
    is a fin's [m], whose run's loads are the whole fin's, and None for a load per metre."""
    from caudal.drive import read_joint_csv
    from caudal.drive.data import close_record

    if args.loads.is_dir():
        from caudal.output.runfolder import joint_record

        rec = joint_record(args.loads, args.dof)
        speed = args.speed if args.speed is not None else rec.speed
        span = (rec.span or float("nan")) if rec.whole_fin else None
        return rec.time, rec.displacement, rec.load, rec.period, speed, span
    time, displacement, load = read_joint_csv(args.loads, args.dof)
    if args.period is not None:
        time, displacement, load = close_record(time, displacement, load, args.period)
    return time, displacement, load, args.period, args.speed, None


def _check_span(motor: Any, span: float | None, folder: Path) -> None:
    """A motor file's span against a fin's run: the run's loads are already the whole fin's,
    so a motor of another span would be priced for a fin that was not run."""
    if motor is None or span is None or motor.span == span:
        return
    raise InputError(f"the motor file's span is {motor.span!r} m but {folder} is a fin of span "
                     f"{span!r} m, whose loads are the whole fin's: give span = {span!r} in the "
                     "motor file (or run the fin at the motor's span)")


def _spring(args: argparse.Namespace) -> int:
    _check_args(args)
    from caudal.drive import design_joint, format_design
    from caudal.drive.data import closure_warning

    motor = None
    if args.motor is not None:
        from caudal.config.motors import load_motor_file

        motor = load_motor_file(args.motor)
    time, displacement, load, period, speed, span = _record(args)
    _check_span(motor, span, args.loads)
    try:
        design = design_joint(time, displacement, load, dof=args.dof,
                              tuning_cost=args.tuning_cost, period=period,
                              compliance_min=args.compliance_min,
                              compliance_max=args.compliance_max,
                              stiffness_min=args.stiffness_min,
                              stiffness_max=args.stiffness_max, motor=motor, speed=speed,
                              min_saving=args.min_saving, whole_fin=span is not None)
    except ValueError as exc:  # bad bounds
        raise InputError(str(exc)) from exc
    warning = None if period else closure_warning(time, (displacement, load), design.period)
    if warning:
        print(warning, file=sys.stderr)
    if args.json:
        print(json.dumps(_with_units(design.to_dict(), design.dof, design.whole_fin), indent=2,
                         allow_nan=False))
    else:
        print(format_design(design))
    return EXIT_OK


def _with_units(table: dict[str, Any], dof: str, whole_fin: bool) -> dict[str, Any]:
    """The design's JSON with a ``units`` table (dotted name -> unit), as in summary.json: a
    fin's run folder's (``whole_fin``) in the whole fin's units, and ``whole_fin`` itself."""
    from caudal.quantities import flatten, unit

    names = [n for n, v in flatten({dof: table}).items()
             if v is None or isinstance(v, bool | int | float)]
    return {**table, "whole_fin": whole_fin,
            "units": {n.split(".", 1)[1]: unit(n, whole_fin) for n in names}}


def add_spring(sub: Any) -> None:
    p = sub.add_parser(
        "spring",
        help="design a joint's springs and drive from a load history",
        description="Read a CSV with a header naming the columns t [s] (time), x [m or rad] "
        "(joint displacement: sway h or yaw theta) and f [N/m or N m/m] (the load the drive "
        "applies to the foil per metre of span, F_a = F_i - Y or M_a = M_i - M), over whole "
        "cycles (the last row repeats the first row's phase); other columns are ignored and "
        "lines starting with # are comments. Prints the series, parallel and series-parallel "
        "spring schemes with their actuator energies, and, with --motor, the battery energy of "
        "each and the best drive.",
        epilog="saved = 1 - cost / rigid drive's cost, where cost is the positive actuator work "
        "(plus positive tuning work under --tuning-cost stored_energy): what a scheme actually "
        "saves a drive that cannot regenerate. savable (Fig. 4 of the founding paper) = "
        "2 |W-| / (W+ + |W-|) of the rigid drive: the most any spring could save a drive that "
        "pays for negative work as for positive work. See docs/energy.md.",
    )
    p.add_argument("loads", type=Path, metavar="LOADS.csv|RUNDIR",
                   help="CSV with columns t [s], x [m or rad], f [N/m or N m/m] (header cells "
                   "may carry units: 't [s]'), a caudal timeseries.csv, or a run folder of "
                   "caudal run (its last cycle, as the run's own design; a fin's run folder "
                   "gives the whole fin's design, in N, N m, J, m/N, N m/rad)")
    p.add_argument("--dof", choices=("lateral", "rotational"), default="lateral",
                   help="which joint: lateral (sway: x in m, f in N/m) or rotational (yaw: x "
                   "in rad, f in N m/m) (default: lateral)")
    p.add_argument("--json", action="store_true", help="print the design as JSON")
    p.add_argument("--tuning-cost", choices=("stored_energy", "free"), default="stored_energy",
                   help="charge the spring-tuning mechanisms for their positive work "
                   "(stored_energy, default) or not at all (free, the paper's accounting)")
    p.add_argument("--motor", type=Path, metavar="MOTOR.toml",
                   help="motor, gearbox and span of the joint (docs/energy.md): price every "
                   "scheme in battery energy and pick the best drive by it (with a fin's run "
                   "folder, its span must be the fin's)")
    p.add_argument("--period", type=float, metavar="T",
                   help="known period [s]; the last whole cycles are analysed, and a record "
                   "one sample short of whole cycles is closed with its first row (default: "
                   "detected from x)")
    p.add_argument("--speed", type=float, metavar="U",
                   help="forward speed [m/s], for the battery energy per metre travelled "
                   "(default: a run folder's own speed)")
    p.add_argument("--min-saving", type=float, default=None, metavar="FRACTION",
                   help="least saving over a simpler mechanism for which a more complex one "
                   "is recommended as the best drive, e.g. 0.01 for 1 %% (default: the motor "
                   "file's min_saving, 0.01)")
    p.add_argument("--compliance-min", type=float, default=0.0, metavar="C",
                   help="least series compliance [m/(N/m) or rad/(N m/m); m/N or rad/(N m) "
                   "for a fin's run folder] (default 0)")
    p.add_argument("--compliance-max", type=float, default=None, metavar="C",
                   help="largest series compliance (default: no bound)")
    p.add_argument("--stiffness-min", type=float, default=0.0, metavar="K",
                   help="least parallel stiffness [N/m per m or N m/rad per m; N/m or N m/rad "
                   "for a fin's run folder] (default 0; "
                   "negative admits a negative-stiffness mechanism, e.g. --stiffness-min=-inf)")
    p.add_argument("--stiffness-max", type=float, default=None, metavar="K",
                   help="largest parallel stiffness (default: no bound)")
    p.set_defaults(handler=_spring)
