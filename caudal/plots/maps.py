"""Design maps of a sweep: a contour map of one variable over two axes, or a line over one.

Duck-typed on the sweep's :class:`xarray.Dataset` (``sweep.nc``, :mod:`caudal.sweep`): its axes
are dimensions named by dotted case keys, its variables carry CF ``units`` and ``long_name``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from caudal.plots.common import LABELS, SYMBOLS, figure, input_text

__all__ = ["plot_map", "plot_lines"]


_JOINTS = ("lateral", "rotational")
_FEASIBLE_STYLE: dict[str, tuple[str, Any, str]] = {
    "lateral": ("C1", "--", "//"), "rotational": ("C3", "-.", "\\\\")}


def _unit_text(unit: str) -> str:
    return "-" if unit in ("", "1", "-") else unit


def _axis_label(dataset: Any, key: str) -> str:
    """``St_TE [-]  (motion.st_te)``: the case key's symbol, unit and dotted name."""
    name = key.rpartition(".")[2]
    symbol = LABELS.get(name, (name, ""))[0]
    unit = _unit_text(str(dataset[key].attrs.get("units", "")))
    return f"{symbol} [{unit}]   ({key})"


def _fixed_text(dataset: Any, shown: set[str]) -> str:
    """The base-case parameters that are the same over the map, for its title."""
    import tomllib

    fixed = tomllib.loads(str(dataset.attrs.get("fixed_case_toml", "")))
    parts = []
    for name, value in fixed.get("motion", {}).items():
        if name in LABELS and f"motion.{name}" not in shown:
            parts.append(input_text(f"motion.{name}", value))
    for section in ("fluid", "foil"):
        for name, value in fixed.get(section, {}).items():
            if name in SYMBOLS and name != "density" and f"{section}.{name}" not in shown:
                parts.append(input_text(f"{section}.{name}", value, ".4g"))
    for joint, table in fixed.get("joints", {}).items():
        if isinstance(table, dict) and table.get("mode") == "free":
            parts.append(f"{joint} free")
    numerics = fixed.get("numerics", {})
    parts += [f"{k} = {numerics[k]}" for k in ("cycles", "steps_per_cycle") if k in numerics]
    lines: list[str] = []
    for part in parts:  # wrap between parameters, never inside one
        if lines and len(lines[-1]) + len(part) + 2 <= 95:
            lines[-1] += f", {part}"
        else:
            lines.append(part)
    return "\n".join(lines)


def _dim_of(dataset: Any, key: str, role: str) -> str:
    from caudal.errors import InputError

    if key in dataset.dims:
        return str(key)
    if key in dataset.coords and dataset[key].ndim == 1:
        return str(dataset[key].dims[0])
    axes = [str(k) for k in dataset.coords if dataset[k].ndim == 1 and dataset[k].dims != ()]
    raise InputError(f"{role} {key!r} is not an axis of the sweep; axes: {', '.join(axes)}")


def _value_text(value: Any) -> str:
    """An axis value as written in a sweep file: true/false, a number, or a label."""
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | float | np.number):
        return f"{value:g}"
    return str(value)


def _index_of(axis: Any, key: str, value: Any) -> int:
    """Index of ``value`` on a sweep axis: the nearest number on a numeric axis, else equal."""
    from caudal.errors import InputError

    values = np.asarray(axis.values)
    if values.dtype.kind == "b" or isinstance(value, bool):
        if values.dtype.kind != "b" or not isinstance(value, bool):
            raise InputError(f"--at {key}={_value_text(value)}: the axis holds "
                             f"{', '.join(_value_text(v) for v in values)}")
        matches = np.flatnonzero(values == value)
    elif values.dtype.kind in "iuf" and isinstance(value, int | float):
        return int(np.nanargmin(np.abs(values.astype(float) - float(value))))
    else:
        matches = np.flatnonzero(values.astype(str) == str(value))
    if matches.size == 0:
        raise InputError(f"--at {key}={_value_text(value)}: not a value of the axis; it holds "
                         f"{', '.join(_value_text(v) for v in values)}")
    return int(matches[0])


def _select(dataset: Any, keep: set[str], at: dict[str, Any]) -> tuple[Any, list[str]]:
    """Fix every other dimension: by ``at`` (nearest value), or because it has one point."""
    from caudal.errors import InputError

    notes = []
    for key, value in at.items():
        dim = _dim_of(dataset, key, "--at")
        if dim in keep:
            raise InputError(f"--at {key}: that axis is drawn on the map")
        dataset = dataset.isel({dim: _index_of(dataset[key], key, value)})
        notes.append(f"{key} = {_value_text(dataset[key].item())}")
    for dim in [str(d) for d in dataset.dims if d not in keep]:
        if dataset.sizes[dim] != 1:
            values = ", ".join(_value_text(v) for v in np.asarray(dataset[dim].values)[:6])
            raise InputError(f"the sweep has the further axis {dim} ({dataset.sizes[dim]} values: "
                             f"{values}, ...); choose one with --at {dim}=VALUE")
        dataset = dataset.isel({dim: 0})
        if dim in dataset.coords:
            notes.append(f"{dim} = {_value_text(dataset[dim].item())}")
    return dataset, notes


def _z_unit_and_name(dataset: Any, z: str) -> tuple[str, str]:
    """Unit and long name of a table variable: from :mod:`caudal.quantities`, or (for a
    variable it does not know) from the table's own attributes."""
    from caudal.quantities import long_name, unit

    try:
        return _unit_text(unit(z)), long_name(z)
    except KeyError:
        attrs = dataset[z].attrs
        return _unit_text(str(attrs.get("units", ""))), str(attrs.get("long_name", z))


def _check_variable(dataset: Any, z: str) -> None:
    from caudal.errors import InputError

    if z not in dataset.data_vars or dataset[z].dtype.kind not in "fiub":
        names = [str(n) for n, v in dataset.data_vars.items() if v.dtype.kind in "fiub"]
        raise InputError(f"--z {z!r} is not a variable of the sweep; e.g. {', '.join(names[:12])}"
                         f" ... ({len(names)} in all)")


TITLE_WIDTH = 90
"""Characters per title line: a 7.5-inch figure holds about 95 at the title's font size, so a
title wrapped at this width is never cut."""


def _map_title(dataset: Any, z: str, notes: list[str], shown: set[str]) -> str:
    import textwrap

    head = f"{z}: {_z_unit_and_name(dataset, z)[1]}"
    if notes:
        head += f"  (at {', '.join(notes)})"
    lines = textwrap.wrap(head, TITLE_WIDTH, break_on_hyphens=False)
    return "\n".join(t for t in ("\n".join(lines), _fixed_text(dataset, shown)) if t)


def geometric(values: Any) -> bool:
    """Whether axis values are geometrically spaced (a log axis shows them evenly): all > 0,
    at least 3, ratios equal within 5 % and a span of at least a factor 4, and not also
    evenly spaced."""
    v = np.sort(np.asarray(values, dtype=float))
    if v.size < 3 or not np.all(v > 0) or v[-1] < 4.0 * v[0]:
        return False
    ratios, steps = np.diff(np.log(v)), np.diff(v)
    even_ratio = float(np.ptp(ratios)) <= 0.05 * float(np.mean(ratios))
    even_step = float(np.ptp(steps)) <= 0.05 * float(np.mean(steps))
    return even_ratio and not even_step


def _scale_axes(ax: Any, xs: Any, ys: Any = None) -> None:
    """A log x (and y) axis for geometrically spaced values, ticked at the swept values (at
    most 12 of them) with plain numbers."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    plain = FuncFormatter(lambda value, _pos: f"{value:g}")
    for axis, values, setter in ((ax.xaxis, xs, ax.set_xscale), (ax.yaxis, ys, ax.set_yscale)):
        if values is None or not geometric(values):
            continue
        setter("log")
        ticks = np.sort(np.asarray(values, dtype=float))
        if ticks.size > 12:
            ticks = ticks[:: int(np.ceil(ticks.size / 12))]
        axis.set_major_locator(FixedLocator(ticks.tolist()))
        axis.set_minor_locator(NullLocator())
        axis.set_major_formatter(plain)


def _failed(data: Any, ydim: str | None, xdim: str) -> Any:
    """Mask of the cases that failed or are missing (their status is not "ok")."""
    if "status" not in data:
        return None
    status = data["status"].transpose(ydim, xdim) if ydim else data["status"]
    return np.asarray(status.values).astype(str) != "ok"


def plot_lines(
    dataset: Any,
    x: str,
    z: str,
    *,
    at: dict[str, Any] | None = None,
    title: str | None = None,
) -> Figure:
    """One sweep variable along one sweep axis, as a line with the swept points marked.

    Parameters are those of :func:`plot_map` without ``y``; every other axis must have one
    point or be fixed by ``at``. Failed or missing cases are gaps, marked on the axis.

    Raises
    ------
    caudal.errors.InputError
        If the axis or the variable is not in the table, or further axes are left unfixed.
    """
    from caudal.errors import InputError

    xdim = _dim_of(dataset, x, "--x")
    _check_variable(dataset, z)
    data, notes = _select(dataset, {xdim}, dict(at or {}))
    if data.sizes[xdim] < 2:
        raise InputError(f"a line needs at least 2 values of {x} (got {data.sizes[xdim]})")
    data = data.sortby(data[x])
    xs = np.asarray(data[x].values, dtype=float)
    values = np.asarray(data[z].values, dtype=float)
    if not np.isfinite(values).any():
        raise InputError(f"{z} has no finite value along {x} (every case failed?)")
    failed = _failed(data, None, xdim)
    if failed is not None:
        values = np.where(failed, np.nan, values)  # a failed case's number is not data
    fig = figure(7.5, 5.0)
    ax = fig.subplots()
    ax.plot(xs, values, "o-", color="C0", markersize=4, label="computed case")
    bad = ~np.isfinite(values)
    if bad.any():  # on the axis, off the data scale
        ax.plot(xs[bad], np.zeros(int(bad.sum())), "x", color="C3", clip_on=False,
                transform=ax.get_xaxis_transform(), markersize=8,
                label=f"failed / missing case ({int(bad.sum())}), marked on the axis")
    ax.legend(fontsize="small")
    _scale_axes(ax, xs)
    unit_text, _ = _z_unit_and_name(dataset, z)
    ax.set_xlabel(_axis_label(data, x))
    ax.set_ylabel(f"{z} [{unit_text}]")
    ax.grid(True, lw=0.4, alpha=0.5)
    fig.suptitle(title if title is not None else
                 _map_title(dataset, z, notes, {x, *(at or {})}), fontsize="medium")
    return fig


def plot_map(
    dataset: Any,
    x: str,
    y: str | None,
    z: str,
    *,
    at: dict[str, Any] | None = None,
    title: str | None = None,
) -> Figure:
    """Contour map of one sweep variable over two sweep axes (a line over one axis when
    ``y`` is None or empty: :func:`plot_lines`).

    When ``z`` is an energy saving (its name contains ``saved`` or ``savable``), the boundary
    where a positive constant compliance exists (``lateral_feasible`` / ``rotational_feasible``
    change, Eq. 36) is drawn, and the side where none exists is hatched.

    Parameters
    ----------
    dataset : xarray.Dataset
        The sweep table (``sweep.nc``, or :meth:`caudal.sweep.SweepTable.dataset`).
    x, y : str
        Dotted case keys of two different sweep axes, e.g. ``motion.st_te``; ``y`` None or
        empty for a line along ``x``.
    z : str
        Variable of the table, e.g. ``efficiency`` or ``lateral_constant_saved_fraction``.
    at : dict, optional
        ``{axis key: value}`` fixing further axes (nearest swept value).
    title : str, optional
        Overrides the title (the variable, and the base parameters fixed over the map).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    caudal.errors.InputError
        If an axis or the variable is not in the table, or further axes are left unfixed.
    """
    from matplotlib import rc_context
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from caudal.errors import InputError

    if not y:
        return plot_lines(dataset, x, z, at=at, title=title)
    xdim, ydim = _dim_of(dataset, x, "--x"), _dim_of(dataset, y, "--y")
    if xdim == ydim:
        raise InputError(f"{x} and {y} lie along one dimension (zipped axes); pick two axes")
    _check_variable(dataset, z)
    data, notes = _select(dataset, {xdim, ydim}, dict(at or {}))
    if data.sizes[xdim] < 2 or data.sizes[ydim] < 2:
        raise InputError(f"a map needs at least 2 values on each axis ({x}: {data.sizes[xdim]}, "
                         f"{y}: {data.sizes[ydim]})")
    data = data.sortby([data[x], data[y]])
    xs = np.asarray(data[x].values, dtype=float)
    ys = np.asarray(data[y].values, dtype=float)

    def grid(name: str) -> Any:
        return np.asarray(data[name].transpose(ydim, xdim).values, dtype=float)

    values = grid(z)
    failed = _failed(data, ydim, xdim)
    if failed is not None:
        values = np.where(failed, np.nan, values)  # a failed case's number is not data
    if not np.isfinite(values).any():
        raise InputError(f"{z} has no finite value on this map (every case failed?)")
    fig = figure(7.5, 5.6)
    ax = fig.subplots()
    xx, yy = np.meshgrid(xs, ys)
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    levels: Any = 14
    if high - low <= 1e-9 * max(1.0, abs(high)):  # a flat field: one band around its value
        spread = max(0.05 * abs(high), 1e-3)
        levels = [low - spread, high + spread]
    filled = ax.contourf(xx, yy, np.ma.masked_invalid(values), levels=levels, cmap="viridis")
    ax.contour(xx, yy, np.ma.masked_invalid(values), levels=filled.levels, colors="k",
               linewidths=0.3, alpha=0.5)
    unit, _ = _z_unit_and_name(dataset, z)
    fig.colorbar(filled, ax=ax, label=f"{z} [{unit}]")
    ok = np.isfinite(values)
    ax.plot(xx[ok], yy[ok], "o", markerfacecolor="w", markeredgecolor="k", markersize=3.2,
            markeredgewidth=0.5, linestyle="none", clip_on=False, zorder=5)
    handles: list[Any] = [Line2D([], [], marker="o", markerfacecolor="w", markeredgecolor="k",
                                 markersize=3.2, markeredgewidth=0.5, linestyle="none",
                                 label="computed case (the colours interpolate between them)")]
    bad = ~ok
    if bad.any():
        ax.plot(xx[bad], yy[bad], "x", color="C3", markersize=6, clip_on=False, zorder=5)
        handles.append(Line2D([], [], marker="x", color="C3", linestyle="none",
                              label=f"failed / missing case ({int(bad.sum())})"))
    if "saved" in z or "savable" in z:
        joints = [j for j in _JOINTS if z.startswith(j)] or list(_JOINTS)
        for joint in joints:
            name = f"{joint}_feasible"
            if name not in data:
                continue
            feasible = grid(name)
            colour, style, hatch = _FEASIBLE_STYLE[joint]
            symbol = "C_l" if joint == "lateral" else "C_r"
            finite = feasible[np.isfinite(feasible)]
            if finite.size and finite.min() < 0.5 < finite.max():
                masked = np.ma.masked_invalid(feasible)
                ax.contour(xx, yy, masked, levels=[0.5], colors=colour, linestyles=style,
                           linewidths=1.8)
                with rc_context({"hatch.color": "0.85", "hatch.linewidth": 0.5}):
                    ax.contourf(xx, yy, masked, levels=[-0.5, 0.5], colors="none",
                                hatches=[hatch])
                handles.append(Line2D([], [], color=colour, linestyle=style, linewidth=1.8,
                                      label=f"{joint}: edge of {symbol} > 0 feasible"))
                handles.append(Patch(facecolor="0.3", edgecolor="0.85", hatch=hatch,
                                     label=f"{joint}: no positive constant {symbol}"))
            elif finite.size:
                where = "everywhere" if finite.min() >= 0.5 else "nowhere"
                handles.append(Line2D([], [], linestyle="none",
                                      label=f"{joint}: {symbol} > 0 feasible {where}"))
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  fontsize="small", frameon=False, ncol=2)
    ax.set_xlabel(_axis_label(data, x))
    ax.set_ylabel(_axis_label(data, y))
    _scale_axes(ax, xs, ys)
    ax.grid(True, lw=0.3, alpha=0.4)
    if title is None:
        title = _map_title(dataset, z, notes, {x, y, *(at or {})})
    fig.suptitle(title, fontsize="medium")
    return fig
