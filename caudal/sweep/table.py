"""The sweep table: records in grid order, assembled from the store, and its output files.

``sweep.nc`` (an :class:`xarray.Dataset` with the axes as dimensions), ``sweep.csv`` (one row per
point) and ``failures.json``; see :mod:`caudal.sweep` for their content.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from caudal.config.overrides import key_of
from caudal.errors import InputError
from caudal.quantities import flatten
from caudal.sweep.spec import Dim
from caudal.sweep.store import Store
from caudal.version import __version__

__all__ = [
    "Record",
    "SweepTable",
    "load_table",
    "write_table",
    "metric_unit",
    "flatten_summary",
    "read_sweep_csv",
    "TEXT_COLUMNS",
    "LEFT_OUT",
    "TABLE_FILES",
]

LEFT_OUT = ("numerics_wall_seconds",)
"""Summary scalars not put in the table: they differ between otherwise identical runs."""

TABLE_FILES = ("sweep.nc", "sweep.csv", "failures.json")

TEXT_COLUMNS = ("status", "case_key", "error")
"""The columns of ``sweep.csv`` that hold text, without a unit; every other header cell is
``name [unit]`` with the registry's unit."""

def metric_unit(name: str, whole_fin: bool = False) -> str:
    """Unit of a flattened summary scalar, from the registry (:func:`caudal.quantities.unit`;
    ``whole_fin``: the summaries of a fin with a span).

    Raises
    ------
    KeyError
        For a name the registry does not know (every output name is registered).
    """
    from caudal import quantities

    return quantities.unit(name, whole_fin)


def long_name(name: str, whole_fin: bool = False) -> str:
    """Long name of a flattened summary scalar (:func:`caudal.quantities.long_name`)."""
    from caudal import quantities

    return quantities.long_name(name, whole_fin)


def flatten_summary(summary: Mapping[str, Any]) -> dict[str, float | int | bool | None]:
    """The scalars of a case summary, nested tables joined by ``_``
    (:func:`caudal.quantities.flatten`).

    ``version``, ``case`` and wall times (:data:`LEFT_OUT`) are left out; ``None`` (a
    non-finite number in JSON) is kept as None.
    """
    return {name: value for name, value in flatten(summary, "_").items()
            if (value is None or isinstance(value, bool | int | float)) and name not in LEFT_OUT}


@dataclass(frozen=True)
class Record:
    """One point of a sweep table.

    Attributes
    ----------
    index : tuple of int
        Position in the grid.
    values : dict
        Axis values (dotted case key -> value).
    key : str or None
        Store key of the resolved case (None if it could not be resolved).
    status : str
        ``"ok"``, ``"failed"`` or ``"missing"`` (not stored: the sweep was interrupted).
    summary : dict or None
        ``summary.json`` of a computed case.
    error : dict or None
        ``{"type", "message"}`` of a failed case, and ``"lost": True`` when the executor lost
        it (a worker died; the case itself may be fine).
    path : Path or None
        The case folder in the store.
    """

    index: tuple[int, ...]
    values: dict[str, Any]
    key: str | None
    status: str
    summary: dict[str, Any] | None
    error: dict[str, Any] | None
    path: Path | None


@dataclass(frozen=True)
class SweepTable:
    """The results of a sweep, in grid order, assembled from its store.

    Attributes
    ----------
    dims : tuple of Dim
    records : tuple of Record
        One per point, in C order of ``dims``.
    fixed : dict
        Case keys equal at every resolved point, ``{section: {name: value}}``.
    root : Path
        The sweep folder.
    """

    dims: tuple[Dim, ...]
    records: tuple[Record, ...]
    fixed: dict[str, dict[str, Any]]
    root: Path
    _flat: tuple[dict[str, Any], ...] = field(default=(), repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(d.size for d in self.dims)

    def flat(self) -> tuple[dict[str, Any], ...]:
        """:func:`flatten_summary` of every record (empty for records without a summary)."""
        return self._flat

    def metric_names(self) -> list[str]:
        """Every flattened summary scalar, in the order of the first summary that has it."""
        names: dict[str, None] = {}
        for row in self._flat:
            names.update(dict.fromkeys(row))
        return list(names)

    def whole_fin(self) -> bool:
        """Whether the table's loads are the whole fin's (:func:`caudal.quantities.whole_fin_of`
        of its summaries)."""
        from caudal.quantities import whole_fin_of

        return any(whole_fin_of(r.summary) for r in self.records if r.summary is not None)

    def units(self) -> dict[str, str]:
        """``{column: unit}`` of ``sweep.csv``'s axis and metric columns, from the schema and
        the registry (a pure number ``"1"``)."""
        whole = self.whole_fin()
        out = {key: _key_unit(key) for d in self.dims for key in d.keys}
        out.update({m: metric_unit(m, whole) for m in self.metric_names()})
        return out

    def failures(self) -> list[Record]:
        """Records with status ``"failed"``."""
        return [r for r in self.records if r.status == "failed"]

    def missing(self) -> list[Record]:
        """Records not (yet) in the store."""
        return [r for r in self.records if r.status == "missing"]

    def values(self, name: str) -> Any:
        """One metric as a float array of the grid's shape (NaN where there is none)."""
        import numpy as np

        column = [row.get(name) for row in self._flat]
        data = np.array([np.nan if v is None else float(v) for v in column], dtype=float)
        return data.reshape(self.shape)

    def timeseries(self, index: int) -> Any:
        """The stored time series of record ``index`` (an xarray Dataset), if it was stored."""
        import xarray as xr

        record = self.records[index]
        if record.path is None or not (record.path / "timeseries.nc").exists():
            raise InputError(f"no time series stored for point {record.values} "
                             "(run the sweep with timeseries=True / --timeseries)")
        with xr.open_dataset(record.path / "timeseries.nc", engine="h5netcdf") as ds:
            return ds.load()

    def dataset(self) -> Any:
        """The table as an :class:`xarray.Dataset` (the content of ``sweep.nc``)."""
        import numpy as np
        import tomli_w
        import xarray as xr

        from caudal.output.columns import CF_CONVENTIONS

        names = tuple(d.name for d in self.dims)
        coords: dict[str, Any] = {}
        for d in self.dims:
            if d.name not in d.keys:
                coords[d.name] = xr.Variable((d.name,), np.arange(d.size), {"units": "1"})
            for key, column in zip(d.keys, d.values, strict=True):
                spec = key_of(key)  # [drive.*] and [joints.*] keys too
                unit = _key_unit(key)
                if any(isinstance(v, str) for v in column):  # e.g. gear_ratio = "optimal"
                    column = tuple(str(v) for v in column)
                coords[key] = xr.Variable((d.name,), np.asarray(column),
                                          {"units": unit, "long_name": spec.doc})
        data: dict[str, Any] = {}
        whole = self.whole_fin()
        for metric in self.metric_names():
            data[metric] = xr.Variable(names, self.values(metric),
                                       {"units": metric_unit(metric, whole),
                                        "long_name": long_name(metric, whole)})
        text = np.array([r.status for r in self.records], dtype=object).reshape(self.shape)
        data["status"] = xr.Variable(names, text, {"long_name": "ok | failed | missing"})
        errors = [f"{r.error.get('type')}: {r.error.get('message')}" if r.error else ""
                  for r in self.records]
        data["error"] = xr.Variable(names, np.array(errors, dtype=object).reshape(self.shape),
                                    {"long_name": "error of a failed case"})
        keys = np.array([r.key or "" for r in self.records], dtype=object).reshape(self.shape)
        data["case_key"] = xr.Variable(names, keys, {"long_name": "store key, DIR/cases/<key>"})
        attrs = {
            "title": "caudal sweep: case summaries over the sweep axes",
            "source": f"caudal {__version__}",
            "Conventions": CF_CONVENTIONS,
            "comment": (f"SI units, {'the whole fin' if whole else 'per unit span'}; frames "
                        "and signs in docs/conventions.md"),
            "axes": json.dumps([d.to_json()["keys"] for d in self.dims]),
            "fixed_case_toml": tomli_w.dumps(self.fixed),
            "failed": len(self.failures()),
            "missing": len(self.missing()),
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def csv_text(self) -> str:
        """``sweep.csv``: axis values, ``status``, ``case_key``, the metrics and ``error``; header
        cells ``name [unit]`` (:meth:`units`) as in ``timeseries.csv``, the text columns
        (:data:`TEXT_COLUMNS`) without; :func:`read_sweep_csv` reads it back."""
        from caudal.output.columns import header_cell

        axis_keys = [k for d in self.dims for k in d.keys]
        metrics = self.metric_names()
        units = self.units()
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow([*(header_cell(k, units[k]) for k in axis_keys), "status", "case_key",
                         *(header_cell(m, units[m]) for m in metrics), "error"])
        for record, row in zip(self.records, self._flat, strict=True):
            error = (f"{record.error.get('type')}: {record.error.get('message')}"
                     if record.error else "")
            writer.writerow([*(_text(record.values[k]) for k in axis_keys), record.status,
                             record.key or "", *(_text(row.get(m)) for m in metrics), error])
        return buffer.getvalue()


def _key_unit(key: str) -> str:
    """The unit of a dotted case key (``"1"`` for a pure number)."""
    unit = key_of(key).unit
    return "1" if unit in ("-", "") else unit


def read_sweep_csv(path: str | Path) -> dict[str, tuple[list[Any], str]]:
    """The columns of a ``sweep.csv`` (:meth:`SweepTable.csv_text`), the one reader of it.

    Returns
    -------
    dict
        name -> (values, unit): in a column with a unit a number is a float, ``true`` /
        ``false`` a bool, an empty cell None and any other cell its text (a label such as
        ``optimal``); the text columns (unit ``""``) are their text.

    Raises
    ------
    caudal.errors.InputError
        If the file is missing or empty, or a row is ragged.
    """
    from caudal.output.columns import read_csv_cells

    return {name: ([_value(c) for c in cells] if unit else cells, unit)
            for name, (cells, unit) in read_csv_cells(path).items()}


def _value(cell: str) -> Any:
    """A cell of a ``sweep.csv`` column with a unit, as :func:`_text` wrote it."""
    if cell == "":
        return None
    if cell in ("true", "false"):
        return cell == "true"
    try:
        return float(cell)
    except ValueError:
        return cell


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def load_table(out_dir: str | Path) -> SweepTable:
    """The table of the latest sweep in ``out_dir``, assembled from its store.

    Works on an interrupted sweep too (its unfinished points have status ``"missing"``).

    Raises
    ------
    caudal.errors.InputError
        If ``out_dir`` holds no sweep.
    """
    store = Store(out_dir)
    manifest = store.read_manifest()
    dims = tuple(Dim.from_json(d) for d in manifest["dims"])
    ranges = [range(d.size) for d in dims]
    records: list[Record] = []
    flat: list[dict[str, Any]] = []
    for index, point in zip(itertools.product(*ranges), manifest["points"], strict=True):
        key = point["key"]
        summary = error = None
        path = None
        if key is None:
            status, error = "failed", point["error"]
        else:
            record = store.record(key)
            path = store.case_dir(key)
            if record is None:
                status = "missing"
            elif record.status == "ok":
                status, summary = "ok", store.summary(key)
            else:
                status, error = "failed", store.error(key)
                if record.transient:  # the executor lost the case: no answer of the case's
                    error = {**(error or {}), "lost": True}
        records.append(Record(tuple(index), dict(point["values"]), key, status, summary, error,
                              path))
        flat.append(dict(flatten_summary(summary)) if summary is not None else {})
    return SweepTable(dims, tuple(records), dict(manifest.get("fixed", {})), store.root,
                      tuple(flat))


def write_table(table: SweepTable, out_dir: str | Path) -> None:
    """Write ``sweep.nc``, ``sweep.csv`` and ``failures.json`` atomically (deterministic bytes)."""
    from caudal.files import atomic_path, atomic_write_text

    out = Path(out_dir)
    atomic_write_text(out / "sweep.csv", table.csv_text())
    failures = [{"values": r.values, "case_key": r.key, "error": r.error}
                for r in table.failures()]
    atomic_write_text(out / "failures.json",
                      json.dumps(failures, indent=1, sort_keys=True, allow_nan=False) + "\n")
    with atomic_path(out / "sweep.nc") as tmp:
        table.dataset().to_netcdf(tmp, engine="h5netcdf")
