"""Writing results: atomic files, atomic run folders, and :func:`write_run`.

A run folder is written into a temporary sibling directory and renamed into place only once every
file is complete, so a failed or interrupted run leaves nothing at the target (and an earlier run
folder there stays intact until the new one is complete).

Files of a run folder (see ``docs/case-file.md``, "Output files", for columns and units):

- ``summary.json``  ``result.summary()`` and a ``units`` table (every scalar by dotted name, and
  every column of ``timeseries.csv`` and ``cycle.csv``), from :mod:`caudal.quantities`
- ``timeseries.csv``  ``result.timeseries()``, header cells ``name [unit]``, SI units
- ``cycle.csv``  ``result.cycle_signals()`` (harmonic motion), same format
- ``timeseries.nc``  the same, with CF ``units``/``long_name`` attributes (netCDF4/HDF5)
- ``case.toml``  the fully resolved case; ``caudal run case.toml`` repeats the run
- ``forces.png``, ``wake.png``, ``wake.gif``  figures from :mod:`caudal.plot`
"""

from __future__ import annotations

import glob
import json
import math
import os
import secrets
import shutil
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from caudal import __version__
from caudal.errors import InputError

__all__ = [
    "REQUIRED_COLUMNS",
    "RUN_MARKERS",
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_path",
    "atomic_directory",
    "check_output_dir",
    "remove_stale_partials",
    "RUN_FILES",
    "timeseries_columns",
    "write_summary",
    "write_timeseries_csv",
    "write_timeseries_nc",
    "write_case",
    "write_plots",
    "write_run",
    "read_csv_columns",
    "columns_dataset",
    "units_table",
    "CF_CONVENTIONS",
]

REQUIRED_COLUMNS = ("t", "h", "theta", "X", "Y", "M")
"""First columns of ``timeseries.csv``, in this order."""

RUN_MARKERS = ("summary.json", "case.toml")
"""Files that identify an existing folder as a caudal run folder (which a new run may replace)."""

RUN_FILES = (*RUN_MARKERS, "timeseries.csv", "timeseries.nc", "cycle.csv", "forces.png",
             "actuator_power.png", "wake.png", "wake.gif")
"""Every file a run folder may hold; a folder holding anything else is never replaced."""

CF_CONVENTIONS = "CF-1.8"
"""The ``Conventions`` attribute of the netCDF files (units and long names from
:mod:`caudal.quantities`)."""


# --------------------------------------------------------------------------------------------
# atomic files and folders
# --------------------------------------------------------------------------------------------


def _temporary_sibling(path: Path, tag: str) -> Path:
    """``.NAME.TAG-PID-RANDOM`` beside ``path``: the process id tells a stale one (see
    :func:`remove_stale_partials`)."""
    return path.with_name(f".{path.name}.{tag}-{os.getpid()}-{secrets.token_hex(4)}")


STALE_SECONDS = 3600.0
"""Age [s] after which a partial folder without a process id (older caudal) counts as stale."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, owned by someone else
        return True
    except (OverflowError, OSError):
        return False
    return True


def remove_stale_partials(target: str | Path) -> list[Path]:
    """Remove the temporary ``.NAME.partial-*`` folders a killed run left beside ``target``.

    A partial folder is stale when the process that made it (its name carries the process id)
    is gone, or, for a name without a process id, when it is older than :data:`STALE_SECONDS`.
    Partial folders of runs still going are left alone.

    Returns
    -------
    list of Path
        The folders removed.
    """
    target = Path(target).absolute()
    if not target.parent.is_dir():
        return []
    removed = []
    for entry in target.parent.glob(f".{glob.escape(target.name)}.partial-*"):
        if not entry.is_dir() or entry.is_symlink():
            continue
        tail = entry.name.rsplit(".partial-", 1)[1].split("-")
        if len(tail) == 2 and tail[0].isdigit():
            stale = not _pid_alive(int(tail[0]))
        else:
            stale = time.time() - entry.stat().st_mtime > STALE_SECONDS
        if stale:
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary sibling file, fsync, ``os.replace``).

    Readers see either the old file or the complete new one; on failure the old file (if any) is
    untouched and no temporary file is left.
    """
    path = Path(path)
    tmp = _temporary_sibling(path, "tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # the umask applies
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; see :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode(encoding))


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary sibling of ``path`` to write into, renamed onto ``path`` when the block ends.

    For writers that want a file name (netCDF, figures): ``with atomic_path(p) as tmp:
    fig.savefig(tmp)``. Readers see the old file or the complete new one; if the block raises,
    ``path`` is untouched and the temporary file removed. The temporary name keeps the suffix,
    so writers that choose a format from it still do.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp-{secrets.token_hex(4)}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def check_output_dir(path: str | Path) -> Path:
    """Check that a run folder may be written at ``path``, before any computation.

    Allowed: a path that does not exist, an empty folder, or an earlier run folder: one that
    holds :data:`RUN_MARKERS` and nothing but the files caudal writes there (:data:`RUN_FILES`),
    which is replaced when the new run is complete. A folder holding anything else (a user's
    file, a sub-folder) is never replaced.

    Raises
    ------
    caudal.errors.InputError
        If ``path`` is empty, a file, a non-empty folder that is not a run folder, or lies under
        a file.
    """
    if str(path) == "":
        raise InputError("output folder '': the name is empty")
    path = Path(path)
    if path.exists() or path.is_symlink():
        if not path.is_dir() or path.is_symlink():
            raise InputError(f"output folder {path} exists and is not a folder")
        _check_run_folder(path)
    for parent in path.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"output folder {path}: {parent} is not a folder")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise InputError(f"output folder {path}: cannot write in {parent}")
            _probe_writable(path, parent)
            break
    return path


def _probe_writable(path: Path, parent: Path) -> None:
    """Create and remove an empty folder in ``parent``: some file systems (``/proc``, read-only
    mounts) pass the permission test and still refuse."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=f".{path.name}.probe-", dir=parent))
    except OSError as exc:
        raise InputError(f"output folder {path}: cannot create a folder in {parent} "
                         f"({exc.strerror or exc})") from None


def _check_run_folder(path: Path) -> None:
    """Raise unless ``path`` is empty or holds only a caudal run folder's own files."""
    entries = {p.name: p for p in path.iterdir()}
    if not entries:
        return
    if not all(m in entries for m in RUN_MARKERS):
        raise InputError(f"output folder {path} is not empty and is not a caudal run folder; "
                         "choose another --out or empty it")
    foreign = sorted(name for name, p in entries.items()
                     if name not in RUN_FILES or not p.is_file() or p.is_symlink())
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3
                                          else "")
        raise InputError(f"output folder {path} holds files caudal did not write ({shown}); "
                         "it is not replaced: choose another --out or move them")


def _replace_dir(new: Path, target: Path) -> None:
    if not target.exists():
        os.rename(new, target)
        return
    check_output_dir(target)
    old = _temporary_sibling(target, "old")
    os.rename(target, old)
    try:
        os.rename(new, target)
    except BaseException:
        os.rename(old, target)
        raise
    shutil.rmtree(old, ignore_errors=True)


@contextmanager
def atomic_directory(target: str | Path) -> Iterator[Path]:
    """Build a folder atomically: yield a temporary sibling folder, rename it to ``target`` at exit.

    If the block raises (or is interrupted), the temporary folder and any parent folders this call
    created are removed and ``target`` is left as it was. An existing ``target`` must pass
    :func:`check_output_dir`; it is replaced only once the new folder is complete.

    Parameters
    ----------
    target : str or Path
        Final folder.

    Yields
    ------
    Path
        The temporary folder to write into.
    """
    target = check_output_dir(target).absolute()
    created: list[Path] = []
    for parent in reversed(target.parents):
        if not parent.exists():
            parent.mkdir()
            created.append(parent)
    remove_stale_partials(target)
    tmp = _temporary_sibling(target, "partial")
    try:
        tmp.mkdir()
        yield tmp
        _replace_dir(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for parent in reversed(created):
            try:
                parent.rmdir()
            except OSError:
                break
        raise


# --------------------------------------------------------------------------------------------
# the files of a run folder
# --------------------------------------------------------------------------------------------


def _jsonable(value: Any) -> Any:
    """Plain JSON values: numpy scalars and arrays to Python, non-finite floats to ``null``."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, complex):
        return {"re": _jsonable(value.real), "im": _jsonable(value.imag)}
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise TypeError(f"summary value of type {type(value).__name__} is not JSON-able: {value!r}")


def write_summary(summary: Mapping[str, Any], path: str | Path) -> Path:
    """Write ``summary`` as indented JSON (non-finite numbers become ``null``)."""
    text = json.dumps(_jsonable(summary), indent=2, allow_nan=False)
    return atomic_write_text(path, text + "\n")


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
    header = [f"{name} [{_checked_unit(name, columns[name][1])}]" for name in names]
    rows = zip(*(columns[n][0].tolist() for n in names), strict=True)
    lines = [",".join(header)] + [",".join(map(repr, row)) for row in rows]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def _checked_unit(name: str, given: str) -> str:
    """The registry's unit of ``name``, checked against the unit the result object gives (which
    is used, as a stop-gap, for a column not yet registered; the tests require an entry)."""
    from caudal.quantities import unit

    try:
        registered = unit(name)
    except KeyError:
        if given:
            return given
        raise ValueError(f"column {name!r} has no unit and no entry in caudal.quantities") from None
    if given and given != registered:
        raise ValueError(f"column {name!r}: unit {given!r} differs from the registry's "
                         f"{registered!r}")
    return registered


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
    cells = [c.strip() for c in lines[0].split(",")]
    names = [c.partition(" [")[0] for c in cells]
    units = [c.partition(" [")[2].removesuffix("]") for c in cells]
    try:
        table = np.array([[float(v) for v in line.split(",")] for line in lines[1:] if line],
                         dtype=float).reshape(-1, len(names))
    except ValueError:
        raise InputError(f"{path}: a row is not {len(names)} numbers") from None
    return {n: (table[:, k], u) for k, (n, u) in enumerate(zip(names, units, strict=True))}


def write_timeseries_nc(
    columns: Mapping[str, tuple[np.ndarray, str]],
    path: str | Path,
    *,
    attrs: Mapping[str, str] | None = None,
) -> Path:
    """netCDF4 (HDF5) file with the content of :func:`columns_dataset`: dimension and coordinate
    ``t`` (the first column), one variable per further column, CF ``units`` and ``long_name``
    attributes, ``Conventions`` and ``attrs`` on the file.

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
    from caudal.quantities import long_name

    try:
        described = long_name(name)
    except KeyError:  # not registered yet (see _checked_unit)
        described = name
    return {"units": _checked_unit(name, given_unit), "long_name": described}


def units_table(summary: Mapping[str, Any], **files: Mapping[str, tuple[Any, str]]) -> dict:
    """The ``units`` table of ``summary.json``: every numeric scalar of ``summary`` by dotted
    name, and every column of each file, e.g. ``units_table(s, **{"timeseries.csv": cols})``.

    A scalar without an entry in :mod:`caudal.quantities` gets ``None`` (unknown), never a
    guess; the test suite requires an entry for every scalar a run writes.

    Raises
    ------
    ValueError
        If a column's unit disagrees with the registry.
    """
    from caudal.quantities import flat_names, unit

    scalars: dict[str, str | None] = {}
    for name, value in flat_names(summary).items():
        if value is None or isinstance(value, bool | int | float):
            try:
                scalars[name] = unit(name)
            except KeyError:
                scalars[name] = None
    out: dict[str, Any] = {"summary.json": scalars}
    for file, columns in files.items():
        out[file] = {name: _checked_unit(name, given) for name, (_, given) in columns.items()}
    return out


def write_case(case: Any, path: str | Path) -> Path:
    """The fully resolved case as TOML, with the derived quantities in a header comment."""
    derived = ", ".join(f"{k} = {v!r}" for k, v in case.derived().items() if k != "kind")
    header = (
        f"# Fully resolved case, written by caudal {__version__}.\n"
        "# `caudal run case.toml` repeats the run. Derived while resolving (not read back):\n"
        f"# {derived}\n\n"
    )
    return atomic_write_text(path, header + case.to_toml())


def write_plots(result: Any, folder: str | Path, *, animation: bool = True) -> list[Path]:
    """``forces.png``, ``wake.png`` and (if ``animation``) ``wake.gif`` in ``folder``."""
    from caudal import plot

    folder = Path(folder)
    written = []
    fig = plot.plot_forces(result.flow, case=result.case)
    fig.savefig(folder / "forces.png", dpi=120)
    written.append(folder / "forces.png")
    if any(getattr(result, joint, None) is not None for joint in ("lateral", "rotational")):
        fig = plot.plot_actuator_power(result)
        fig.savefig(folder / "actuator_power.png", dpi=120)
        written.append(folder / "actuator_power.png")
    snapshots = tuple(result.flow.snapshots)
    if snapshots:
        chord = result.case.foil.chord
        fig = plot.plot_wake(snapshots[-1], chord, case=result.case)
        fig.savefig(folder / "wake.png", dpi=120)
        written.append(folder / "wake.png")
        if animation:
            written.append(
                plot.animate_wake(snapshots, folder / "wake.gif", chord=chord, case=result.case)
            )
    return written


def write_run(
    result: Any, out_dir: str | Path, *, plots: bool = True, animation: bool = False,
    plotter: Any = None,
) -> Path:
    """Write a complete run folder atomically.

    Parameters
    ----------
    result : caudal.simulation.CaseResult
        Uses ``case``, ``flow``, ``summary()`` and ``timeseries()``.
    out_dir : str or Path
        Run folder; must pass :func:`check_output_dir`. Missing parents are created.
    plots, animation : bool
        Whether to write the PNG figures, and the GIF animation of the wake (off by default:
        it is the slowest file of a run).
    plotter : callable, optional
        ``plotter(result, folder, animation)`` draws the figures into ``folder`` instead of
        :func:`write_plots` (e.g. :class:`caudal.plotworker.PlotWorker.write_plots`, which
        draws in a process started earlier).

    Returns
    -------
    Path
        ``out_dir``.
    """
    columns = timeseries_columns(result)  # check before touching the disk
    cycle = getattr(result, "cycle_signals", None)
    cycle_columns = cycle() if cycle is not None else {}
    files = {"timeseries.csv": columns, **({"cycle.csv": cycle_columns} if cycle_columns else {})}
    summary = result.summary()
    summary = {**summary, "units": units_table(summary, **files)}
    with atomic_directory(out_dir) as tmp:
        write_summary(summary, tmp / "summary.json")
        write_timeseries_csv(columns, tmp / "timeseries.csv")
        write_timeseries_nc(
            columns,
            tmp / "timeseries.nc",
            attrs={
                "title": "caudal run: foil kinematics and hydrodynamic loads",
                "source": f"caudal {__version__}",
                "comment": "SI units, per unit span; frames and signs in docs/conventions.md",
                "case_toml": result.case.to_toml(),
            },
        )
        write_case(result.case, tmp / "case.toml")
        if cycle_columns:
            write_timeseries_csv(cycle_columns, tmp / "cycle.csv")
        if plots:
            (plotter or write_plots)(result, tmp, animation=animation)
    return Path(out_dir)
