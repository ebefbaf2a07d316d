"""``caudal plot map`` and ``caudal plot run``: figures from result folders."""

from __future__ import annotations

import argparse
import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from caudal.cli.common import (
    EXIT_OK,
    Parser,
    usage,
)
from caudal.errors import InputError

IMAGE_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")
"""Formats ``caudal plot map --out`` writes, chosen by the file's suffix (none: png). Left out:
matplotlib's pgf (it needs a LaTeX installation) and its raw pixel buffers."""

DPI_RANGE = (10, 1200)
"""Allowed ``--dpi``: below 10 a figure is a few pixels wide; 1200 is print quality, and beyond
it the image grows past what the drawing library handles (hundreds of megapixels)."""


def _dpi(text: str) -> int:
    """``--dpi``: an integer in :data:`DPI_RANGE`."""
    lo, hi = DPI_RANGE
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer in [{lo}, {hi}] (got "
                                         f"{text!r})") from None
    if not lo <= value <= hi:
        raise argparse.ArgumentTypeError(f"must be in [{lo}, {hi}] (got {value})")
    return value


def _image_format(out: Path) -> str:
    """The image format of ``--out`` from its suffix (none: png).

    Raises
    ------
    caudal.errors.InputError
        For a suffix that is no image format caudal writes.
    """
    fmt = out.suffix.lstrip(".").lower() or "png"
    if fmt not in IMAGE_FORMATS:
        raise InputError(f"--out {out}: '{out.suffix}' is not an image format caudal writes; "
                         f"use one of {', '.join('.' + f for f in IMAGE_FORMATS)}")
    return fmt


def _parse_at(items: Sequence[str]) -> dict[str, float | bool | str]:
    """``AXIS=VALUE`` items: a number, ``true``/``false`` (a boolean axis) or a label."""
    out: dict[str, float | bool | str] = {}
    for item in items:
        key, sep, text = item.partition("=")
        text = text.strip()
        if not sep or not key.strip() or not text:
            raise InputError(f"--at {item!r}: expected AXIS=VALUE, e.g. motion.h_star=0.75 or "
                             "physics.viscous_drag=true")
        value: float | bool | str
        if text.lower() in ("true", "false"):
            value = text.lower() == "true"
        else:
            try:
                value = float(text)
            except ValueError:
                value = text.strip('"')
        out[key.strip()] = value
    return out


def _plot_map(args: argparse.Namespace) -> int:
    import xarray as xr

    from caudal.files import atomic_write_bytes
    from caudal.plots import plot_map
    from caudal.sweep import load_table

    folder = Path(args.dir)
    at = _parse_at(args.at)
    out = Path(args.out) if args.out else folder / f"map_{args.z}.png"
    fmt = _image_format(out)  # before the table is read or anything drawn
    table_file = folder / "sweep.nc"
    if table_file.is_file():
        with xr.open_dataset(table_file, engine="h5netcdf") as ds:
            dataset = ds.load()
    else:  # an interrupted sweep: map what is stored
        dataset = load_table(folder).dataset()
    axes = [str(d) for d in dataset.dims]
    x = args.x or (axes[0] if axes else "")
    # the first further axis not fixed by --at; none: a line along x
    y = args.y or next((a for a in axes if a not in (x, *at)), "")
    fig = plot_map(dataset, x, y, args.z, at=at)
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=args.dpi)
    atomic_write_bytes(out, buffer.getvalue())
    print(f"wrote {out}")
    return EXIT_OK


def add_plot(sub: Any) -> None:
    p = sub.add_parser("plot", help="figures from result folders",
                       description="Figures from result folders.")
    kinds = p.add_subparsers(title="figures", metavar="FIGURE", parser_class=Parser)
    m = kinds.add_parser(
        "map",
        help="contour map of a sweep variable over two axes (a line over one)",
        description="Contour map of one variable of DIR/sweep.nc over two sweep axes, or a "
        "line along --x when the sweep has no further axis (or every other axis is fixed by "
        "--at). For an energy saving (a variable whose name contains 'saved'), the boundary "
        "where a positive constant compliance exists is overlaid.",
    )
    m.add_argument("dir", metavar="DIR", help="sweep folder (caudal sweep --out DIR)")
    m.add_argument("--x", metavar="AXIS", help="axis along x (default: the first)")
    m.add_argument("--y", metavar="AXIS",
                   help="axis along y (default: the next axis not fixed by --at; none: a line)")
    m.add_argument("--z", default="efficiency", metavar="VARIABLE",
                   help="variable (default: efficiency), e.g. lateral_constant_saved_fraction")
    m.add_argument("--at", action="append", default=[], metavar="AXIS=VALUE",
                   help="fix a further axis at its nearest swept value (repeatable)")
    m.add_argument("--out", metavar="FILE",
                   help="image file, its format from the suffix: .png, .pdf, .svg, .eps, .jpg, "
                   ".tif, .webp (default: DIR/map_<z>.png)")
    m.add_argument("--dpi", type=_dpi, default=150,
                   help=f"resolution, {DPI_RANGE[0]} to {DPI_RANGE[1]} (default: 150)")
    m.set_defaults(handler=_plot_map)
    r = kinds.add_parser(
        "run",
        help="re-draw the figures of a run folder from its files",
        description="Re-draw forces.png, actuator_power.png and (a free-swimming robot) "
        "body_path.png of a run folder (caudal run --out DIR) from its timeseries.csv, "
        "cycle.csv, summary.json and case.toml. The wake "
        "figures need the vortex positions, which the files do not hold: run again with "
        "--animate for those.",
    )
    r.add_argument("dir", metavar="DIR", help="run folder")
    r.add_argument("--dpi", type=_dpi, default=120,
                   help=f"resolution, {DPI_RANGE[0]} to {DPI_RANGE[1]} (default: 120)")
    r.set_defaults(handler=_plot_run)
    p.set_defaults(handler=lambda _args: usage(p))


def _plot_run(args: argparse.Namespace) -> int:
    from caudal.files import atomic_write_bytes
    from caudal.output.runfolder import plot_run

    folder = Path(args.dir)
    for name, fig in plot_run(folder).items():
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=args.dpi)
        atomic_write_bytes(folder / name, buffer.getvalue())
        print(f"wrote {folder / name}")
    return EXIT_OK
