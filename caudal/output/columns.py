"""Named columns with units: ``timeseries.csv``, ``cycle.csv``, netCDF files and xarray tables.

A column is ``name -> (1-D array, unit)``; its unit and long name come from
:mod:`caudal.quantities`, and a column whose unit disagrees with the registry is refused. CSV
header cells are ``name [unit]``; netCDF variables carry CF ``units`` and ``long_name``
attributes.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from caudal.errors import InputError
from caudal.files import atomic_write_text

__all__ = ["REQUIRED_COLUMNS", "CF_CONVENTIONS", "timeseries_columns", "write_timeseries_csv",
           "read_csv_columns", "read_csv_cells", "header_cell", "split_header_cell",
           "write_timeseries_nc", "columns_dataset", "units_table"]


REQUIRED_COLUMNS = ("t", "h", "theta", "X", "Y", "M")
"""First columns of ``timeseries.csv``, in this order."""


CF_CONVENTIONS = "CF-1.8"
"""The ``Conventions`` attribute of the netCDF files (units and long names from
:mod:`caudal.quantities`)."""


def timeseries_columns(result: Any) -> dict[str, tuple[np.ndarray, str]]:
    """``result.timeseries()`` checked and ordered: :data:`REQUIRED_COLUMNS` first.

    Returns
    -------
    dict
        name -> (1-D float array, unit).

    Raises
    ------
    ValueError
        If a required column is missing or the columns differ in length or are not 1-D.
    """
    series = dict(result.timeseries())
    missing = [name for name in REQUIRED_COLUMNS if name not in series]
    if missing:
        raise ValueError(f"timeseries() lacks the columns {missing}")
    names = [*REQUIRED_COLUMNS, *(n for n in series if n not in REQUIRED_COLUMNS)]
    out: dict[str, tuple[np.ndarray, str]] = {}
    for name in names:
        values, unit = series[name]
        array = np.asarray(values, dtype=float)
        if array.ndim != 1:
            raise ValueError(f"timeseries column {name!r} has shape {array.shape}; must be 1-D")
        out[name] = (array, str(unit))
    lengths = {name: a.size for name, (a, _) in out.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"timeseries columns differ in length: {lengths}")
    return out


def write_timeseries_csv(columns: Mapping[str, tuple[np.ndarray, str]], path: str | Path) -> Path:
    """CSV with a header of ``name [unit]`` cells and values in SI units (shortest exact float
    text); :func:`read_csv_columns` reads it back.

    Raises
    ------
    ValueError
        If a column's unit differs from its entry in :mod:`caudal.quantities` (or it has none).
    """
    names = list(columns)
    header = [header_cell(name, _checked_unit(name, columns[name][1])) for name in names]
    rows = zip(*(columns[n][0].tolist() for n in names), strict=True)
    lines = [",".join(header)] + [",".join(map(repr, row)) for row in rows]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def header_cell(name: str, unit: str) -> str:
    """A CSV header cell: ``name [unit]``, or ``name`` alone for a text column (``unit`` "")."""
    return f"{name} [{unit}]" if unit else name


def split_header_cell(cell: str) -> tuple[str, str]:
    """``(name, unit)`` of a header cell written by :func:`header_cell` (unit "" if none)."""
    name, _, rest = cell.strip().partition(" [")
    return name, rest.removesuffix("]")


def _checked_unit(name: str, given: str) -> str:
    """The registry's unit of ``name``, checked against the unit the result object gives.

    Raises
    ------
    ValueError
        If ``name`` is not registered in :mod:`caudal.quantities`, or ``given`` differs from it.
    """
    from caudal.quantities import unit, whole_fin_unit

    try:
        registered = unit(name)
    except KeyError:
        raise ValueError(f"column {name!r} has no entry in caudal.quantities: register its "
                         "unit and meaning") from None
    if given and given not in (registered, whole_fin_unit(name, registered)):
        raise ValueError(f"column {name!r}: unit {given!r} differs from the registry's "
                         f"{registered!r}")
    return given or registered


def read_csv_columns(path: str | Path) -> dict[str, tuple[np.ndarray, str]]:
    """Read a ``timeseries.csv`` or ``cycle.csv`` written by :func:`write_timeseries_csv`.

    Returns
    -------
    dict
        name -> (1-D float array, unit); a header cell without ``[unit]`` gets unit ``""``.

    Raises
    ------
    caudal.errors.InputError
        If the file is missing, empty, or holds a non-numeric cell or a ragged row.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    if not lines:
        raise InputError(f"{path}: empty file")
    names, units = zip(*(split_header_cell(c) for c in lines[0].split(",")), strict=True)
    try:
        table = np.array([[float(v) for v in line.split(",")] for line in lines[1:] if line],
                         dtype=float).reshape(-1, len(names))
    except ValueError:
        raise InputError(f"{path}: a row is not {len(names)} numbers") from None
    return {n: (table[:, k], u) for k, (n, u) in enumerate(zip(names, units, strict=True))}


def read_csv_cells(path: str | Path) -> dict[str, tuple[list[str], str]]:
    """The text cells of a CSV file whose header cells are :func:`header_cell`'s (a sweep's
    ``sweep.csv``, which has text columns too; quoted cells as the :mod:`csv` module writes).

    Returns
    -------
    dict
        name -> (the column's cells, unit); a header cell without ``[unit]`` gets unit ``""``.

    Raises
    ------
    caudal.errors.InputError
        If the file is missing or empty, or a row has not as many cells as the header.
    """
    import csv

    path = Path(path)
    try:
        with path.open(encoding="utf-8", newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    if not rows:
        raise InputError(f"{path}: empty file")
    header = [split_header_cell(c) for c in rows[0]]
    body = [row for row in rows[1:] if row]
    for number, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise InputError(f"{path}: line {number} has {len(row)} cells, the header "
                             f"{len(header)}")
    return {name: ([row[k] for row in body], unit) for k, (name, unit) in enumerate(header)}


def write_timeseries_nc(
    columns: Mapping[str, tuple[np.ndarray, str]],
    path: str | Path,
    *,
    attrs: Mapping[str, str] | None = None,
    spanwise: Mapping[str, tuple[np.ndarray, str]] | None = None,
    stations: Mapping[str, tuple[np.ndarray, str]] | None = None,
) -> Path:
    """netCDF4 (HDF5) file with the content of :func:`columns_dataset`: dimension and coordinate
    ``t`` (the first column), one variable per further column, CF ``units`` and ``long_name``
    attributes, ``Conventions`` and ``attrs`` on the file.

    ``spanwise``: variables over ``(t, station)`` (a fin's lifting-line strips), with the
    ``stations`` variables over ``station`` (their span positions and chords).

    Written with h5netcdf directly: xarray (and what it imports) costs more than the writing.
    """
    import h5netcdf

    names = list(columns)
    size = columns[names[0]][0].size
    with h5netcdf.File(Path(path), "w") as nc:
        nc.dimensions = {"t": size}
        for name in names:
            array, unit = columns[name]
            variable = nc.create_variable("t" if name == names[0] else name, ("t",),
                                          data=np.asarray(array, dtype=np.float64))
            variable.attrs.update(_cf_attrs(name, unit))
        if spanwise:
            count = next(iter(spanwise.values()))[0].shape[1]
            nc.dimensions["station"] = count
            for dims, table in ((("station",), stations or {}), (("t", "station"), spanwise)):
                for name, (array, unit) in table.items():
                    variable = nc.create_variable(name, dims,
                                                  data=np.asarray(array, dtype=np.float64))
                    variable.attrs.update(_cf_attrs(name, unit))
        nc.attrs.update({"Conventions": CF_CONVENTIONS, **dict(attrs or {})})
    return Path(path)


def columns_dataset(
    columns: Mapping[str, tuple[np.ndarray, str]], attrs: Mapping[str, str] | None = None
) -> Any:
    """An :class:`xarray.Dataset` of named columns, the first one (time) as coordinate ``t``.

    Every variable has CF ``units`` and ``long_name`` attributes from :mod:`caudal.quantities`,
    the dataset a ``Conventions`` attribute, followed by ``attrs``.
    """
    import xarray as xr

    names = list(columns)
    time, time_unit = columns[names[0]]
    variables = {
        name: xr.Variable(("t",), array, _cf_attrs(name, unit))
        for name, (array, unit) in columns.items()
        if name != names[0]
    }
    coords = {"t": xr.Variable(("t",), time, _cf_attrs(names[0], time_unit))}
    return xr.Dataset(variables, coords=coords,
                      attrs={"Conventions": CF_CONVENTIONS, **dict(attrs or {})})


def _cf_attrs(name: str, given_unit: str) -> dict[str, str]:
    """CF attributes of one variable: the registry's unit (checked) and long name."""
    from caudal.quantities import long_name, unit

    checked = _checked_unit(name, given_unit)
    return {"units": checked, "long_name": long_name(name, whole_fin=checked != unit(name))}


def units_table(summary: Mapping[str, Any], **files: Mapping[str, tuple[Any, str]]) -> dict:
    """The ``units`` table of ``summary.json``: every numeric scalar of ``summary`` by dotted
    name, and every column of each file, e.g. ``units_table(s, **{"timeseries.csv": cols})``.

    Raises
    ------
    ValueError
        If a scalar or a column has no entry in :mod:`caudal.quantities`, or a column's unit
        disagrees with the registry: every output name is registered, none is guessed.
    """
    from caudal.quantities import flatten, unit, whole_fin_of

    whole_fin = whole_fin_of(summary)
    scalars: dict[str, str] = {}
    for name, value in flatten(summary).items():
        if value is None or isinstance(value, bool | int | float):
            try:
                scalars[name] = unit(name, whole_fin)
            except KeyError:
                raise ValueError(f"summary scalar {name!r} has no entry in caudal.quantities: "
                                 "register its unit and meaning") from None
    out: dict[str, Any] = {"summary.json": scalars}
    for file, columns in files.items():
        out[file] = {name: _checked_unit(name, given) for name, (_, given) in columns.items()}
    return out
