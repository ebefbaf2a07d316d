"""Joint data in: validation, period detection, folding onto one cycle, and the CSV reader.

Whole cycles. The samples must span a whole number N >= 1 of periods, the last row one or more
periods after the first (so the last row repeats the phase of the first). This is checked on the
displacement x, which defines the period:

1. x at the last row must return to its value at the first row within 2 % of its range;
   otherwise the rows hold less than one cycle if x crosses its mean (trapezoid mean over the
   samples) fewer than twice, and do not span whole cycles if it does;
2. N is the index of the largest Fourier coefficient of x over the sample span D (x resampled
   uniformly), and the period is T = D / N.

A known period T can be given instead, in which case the last N = floor(D / T) whole cycles
are used, and checked as a detected period is (:func:`check_period`): the record must hold at
least one period, x must return to its value at the start of those cycles within 2 % of its
range, and over them x(t + T) must equal x(t) within 2 % of its range (RMS).
"""

from __future__ import annotations

import csv
import math
from array import array
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.errors import InputError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
CLOSURE_TOLERANCE = 0.02
MIN_ROWS = 8


def validate_joint_data(
    time: ArrayLike, displacement: ArrayLike, load: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Check one joint's samples and return them as float arrays.

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s], strictly increasing.
    displacement : array_like, shape (n,)
        Joint displacement [m or rad].
    load : array_like, shape (n,)
        Actuator load [N/m or N m/m].

    Returns
    -------
    time, displacement, load : ndarray

    Raises
    ------
    caudal.errors.InputError
        Wrong shapes, fewer than 8 samples, NaN or infinite values, time not strictly
        increasing, or a constant displacement; the message names the problem.
    """
    arrays = [np.asarray(a, float) for a in (time, displacement, load)]
    names = ("t", "x", "f")
    for name, arr in zip(names, arrays, strict=True):
        if arr.ndim != 1 or arr.size != arrays[0].size:
            raise InputError(f"column {name}: expected a 1-D series as long as t")
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise InputError(f"column {name}: NaN or infinite value at sample {bad[0]}")
    t, x, f = arrays
    if t.size < MIN_ROWS:
        raise InputError(f"only {t.size} samples; at least {MIN_ROWS} are needed")
    step = np.diff(t)
    if np.any(step <= 0):
        k = int(np.flatnonzero(step <= 0)[0])
        raise InputError(
            f"column t: time is not strictly increasing at sample {k + 1} "
            f"(t = {t[k + 1]:.6g} after {t[k]:.6g})"
        )
    if np.ptp(x) == 0.0:
        raise InputError("column x: the displacement is constant, there is no motion")
    return t, x, f


def detect_cycles(time: FloatArray, displacement: FloatArray) -> tuple[float, int]:
    """Period and number of whole cycles spanned by the samples (see module notes).

    Parameters
    ----------
    time : ndarray, shape (n,)
        Validated sample times [s].
    displacement : ndarray, shape (n,)
        Validated displacement [m or rad].

    Returns
    -------
    period : float
        T [s].
    cycles : int
        N >= 1.

    Raises
    ------
    caudal.errors.InputError
        Less than one cycle, or not whole cycles.
    """
    t, x = time, displacement
    span = float(t[-1] - t[0])
    mismatch = abs(x[-1] - x[0]) / np.ptp(x)
    if mismatch > CLOSURE_TOLERANCE:
        crossings = _mean_crossings(t, x)
        if crossings < 2:
            raise InputError(
                f"less than one cycle: x crosses its mean {crossings} time(s) in "
                f"t = {t[0]:.6g}..{t[-1]:.6g} s; at least one whole cycle is needed"
            )
        raise InputError(
            f"not whole cycles: x at the last row differs from the first by {100 * mismatch:.3g} %"
            f" of its range (> {100 * CLOSURE_TOLERANCE:g} %); the last row must be a whole "
            "number of periods after the first"
        )
    points = max(4 * t.size, 256)
    uniform = np.interp(t[0] + span * np.arange(points) / points, t, x)
    spectrum = np.abs(np.fft.rfft(uniform - uniform.mean()))
    cycles = int(np.argmax(spectrum[1:]) + 1)
    return span / cycles, cycles


def check_period(time: FloatArray, displacement: FloatArray, period: float) -> None:
    """Check that a given period T fits x over the last whole cycles (see module notes).

    Parameters
    ----------
    time : ndarray, shape (n,)
        Validated sample times [s].
    displacement : ndarray, shape (n,)
        Validated displacement [m or rad].
    period : float
        The given period T [s].

    Raises
    ------
    caudal.errors.InputError
        Fewer samples than one period, x not back at its start value after the whole cycles,
        or x not periodic with T over them; the message gives the period x itself shows, when
        it shows one.
    """
    t, x = time, displacement
    span = float(t[-1] - t[0])
    cycles = math.floor(span / period * (1 + 1e-9))
    if cycles < 1:
        raise InputError(f"less than one cycle: the record spans {span:.6g} s, less than the "
                         f"period {period:.6g} s{_own_period(t, x)}")
    start = float(t[-1]) - cycles * period
    scale = float(np.ptp(x))
    mismatch = abs(float(np.interp(start, t, x)) - float(x[-1])) / scale
    phase = start + (t[-1] - start - period) * np.arange(256) / 256
    shifted = np.interp(phase + period, t, x) - np.interp(phase, t, x)
    drift = float(np.sqrt(np.mean(shifted**2))) / scale if cycles > 1 else 0.0
    if mismatch > CLOSURE_TOLERANCE or drift > CLOSURE_TOLERANCE:
        what = (f"x after {cycles} period(s) differs from its start value by "
                f"{100 * mismatch:.3g} %" if mismatch > CLOSURE_TOLERANCE else
                f"x(t + T) differs from x(t) by {100 * drift:.3g} % (RMS)")
        raise InputError(f"period {period:.6g} s does not fit the displacement: {what} of its "
                         f"range (> {100 * CLOSURE_TOLERANCE:g} %){_own_period(t, x)}")


def _own_period(t: FloatArray, x: FloatArray) -> str:
    """'; x itself has a period of ... s' when one is detected, else ''."""
    try:
        period, _ = detect_cycles(t, x)
    except InputError:
        return ""
    return f"; x itself has a period of {period:.6g} s"


def _mean_crossings(t: FloatArray, x: FloatArray) -> int:
    """Sign changes of x about its trapezoid mean, ignoring samples within 1e-9 of it."""
    centred = x - np.trapezoid(x, t) / (t[-1] - t[0])
    signs = np.sign(np.where(np.abs(centred) > 1e-9 * np.ptp(x), centred, 0.0))
    signs = signs[signs != 0]
    return int(np.count_nonzero(np.diff(signs)))


def fold_to_cycle(
    time: FloatArray,
    signals: tuple[FloatArray, ...],
    start: float,
    period: float,
    cycles: int,
    points: int,
) -> tuple[FloatArray, list[FloatArray]]:
    """Phase-average signals over whole cycles onto a closed uniform cycle grid.

    Parameters
    ----------
    time : ndarray, shape (m,)
        Sample times [s].
    signals : tuple of ndarray, each shape (m,)
        Signals to fold [any unit].
    start, period : float
        Start of the first analysed cycle and period [s].
    cycles : int
        Number of cycles averaged.
    points : int
        Intervals per cycle n.

    Returns
    -------
    grid : ndarray, shape (n+1,)
        ``start + period * j / n`` [s].
    folded : list of ndarray, each shape (n+1,)
        Linear interpolation of each signal at the grid phases of every cycle, averaged over
        the cycles; node n is set equal to node 0 (exact periodicity).
    """
    phase = np.arange(points) / points
    grid = start + period * np.arange(points + 1) / points
    sample_times = start + period * (np.arange(cycles)[:, None] + phase[None, :])
    folded = []
    for s in signals:
        mean = np.interp(sample_times, time, s).mean(axis=0)
        folded.append(np.append(mean, mean[0]))
    return grid, folded


COLUMNS = ("t", "x", "f")
MAGNITUDE = (1e-30, 1e30)
"""Smallest and largest magnitude of a non-zero value of each column (in its unit): beyond,
the energies (products of loads, displacements and their rates) over- or underflow."""


def _data_lines(fh: Iterable[str]) -> Iterator[tuple[int, str]]:
    """``(line number, line)`` of the lines that are neither blank nor ``#`` comments."""
    for number, line in enumerate(fh, start=1):
        if line.strip() and not line.lstrip().startswith("#"):
            yield number, line


JOINT_UNITS = {"lateral": ("m", "N/m"), "rotational": ("rad", "N m/m")}
"""Units of x and f of each joint, f per metre of span."""
WHOLE_FIN_JOINT_UNITS = {"lateral": ("m", "N"), "rotational": ("rad", "N m")}
"""Units of x and f of each joint of a fin, f the whole fin's (``whole_fin``)."""
RUN_COLUMNS = {"lateral": ("h", "F_a"), "rotational": ("theta", "M_a")}
"""The columns of a caudal ``timeseries.csv`` that hold each joint's x and f."""
RUN_UNITS = {name: unit for dof, names in RUN_COLUMNS.items()
             for name, unit in zip(names, JOINT_UNITS[dof], strict=True)}
"""Unit of each of those columns: the unit :mod:`caudal.quantities` registers for it (the
tests assert that they agree; the physics layer does not read the registry)."""
WHOLE_FIN_RUN_UNITS = {name: unit for dof, names in RUN_COLUMNS.items()
                       for name, unit in zip(names, WHOLE_FIN_JOINT_UNITS[dof], strict=True)}
"""... and in the ``timeseries.csv`` of a fin's run, whose loads are the whole fin's."""
OTHER = {"lateral": "rotational", "rotational": "lateral"}


def _cell(text: str) -> tuple[str, str]:
    """``"name [unit]"`` -> (name, unit); a cell without a unit -> (name, "")."""
    text = text.strip()
    if text.endswith("]") and " [" in text:
        name, _, unit = text[:-1].partition(" [")
        return name.strip(), unit.strip()
    return text, ""


def _find_columns(path: Path, names: list[str], dof: str) -> tuple[str, str, str]:
    """The names of the t, x, f columns: ``t,x,f``, or a caudal run's own columns of ``dof``."""
    if len(names) == 1 and ";" in names[0]:
        raise InputError(f"{path}: the header {names[0]!r} is separated by ';'; caudal reads "
                         "comma-separated files: save it with ',' as the separator (and '.' as "
                         "the decimal point)")
    run_x, run_f = RUN_COLUMNS[dof]
    wanted = ("t", "x", "f") if "x" in names or "f" in names or run_x not in names else (
        "t", run_x, run_f)
    for name in wanted:
        if names.count(name) > 1:
            raise InputError(f"{path}: column {name!r} appears {names.count(name)} times in "
                             f"the header ({','.join(names)}); keep one")
        if name not in names:
            raise InputError(f"{path}: missing column {name!r} (header: {','.join(names)}); "
                             "give t, x, f, or a caudal timeseries.csv")
    return wanted


def _check_units(path: Path, columns: tuple[str, str, str], units: dict[str, str],
                 dof: str, whole_fin: bool = False) -> None:
    """Units of the header cells: t in s; x and f those of ``dof`` (a caudal column's its
    registered unit, :data:`RUN_UNITS`), f the whole fin's with ``whole_fin``
    (:data:`WHOLE_FIN_RUN_UNITS`). A record of the other joint names the ``--dof`` to give."""
    t, x, f = columns
    if units[t] not in ("", "s"):
        raise InputError(f"{path}: column 't' is in {units[t]!r}; give the time in s")
    run_units = WHOLE_FIN_RUN_UNITS if whole_fin else RUN_UNITS
    for name in (x, f) if x != "x" else ():
        if units[name] and units[name] != run_units[name]:
            hint = ("; a fin's timeseries.csv holds the whole fin's loads: give its run folder "
                    "(caudal spring RUNDIR), which knows the fin"
                    if not whole_fin and units[name] == WHOLE_FIN_RUN_UNITS[name] else "")
            raise InputError(f"{path}: column {name!r} is in {units[name]!r}, not caudal's "
                             f"{run_units[name]!r}{hint}")
    if x != "x":
        return
    given = (units[x], units[f])
    joint_units = WHOLE_FIN_JOINT_UNITS if whole_fin else JOINT_UNITS

    def fits(joint: str) -> bool:
        return all(g in ("", e) for g, e in zip(given, joint_units[joint], strict=True))

    if fits(dof):
        return
    other = OTHER[dof]
    if fits(other):
        raise InputError(f"{path}: x [{given[0] or '?'}] and f [{given[1] or '?'}] are a "
                         f"{'yaw' if other == 'rotational' else 'sway'} record, not the {dof} "
                         f"joint's; give --dof {other}")
    raise InputError(f"{path}: x [{given[0] or '?'}] and f [{given[1] or '?'}] are not the units "
                     "of one joint: m and N/m (sway, --dof lateral) or rad and N m/m (yaw, "
                     "--dof rotational)")


def _header_index(path: Path, header: list[str], dof: str = "lateral",
                  whole_fin: bool = False) -> list[int]:
    """Positions of the t, x, f columns in the header (each exactly once), units checked."""
    cells = [_cell(h) for h in header]
    names = [n for n, _ in cells]
    columns = _find_columns(path, names, dof)
    units = {n: u for n, u in cells}
    _check_units(path, columns, units, dof, whole_fin)
    return [names.index(name) for name in columns]


def _stream_columns(path: Path, fh: Iterable[str], dof: str = "lateral",
                    whole_fin: bool = False) -> tuple[list[FloatArray], IntArray]:
    """Read t, x, f row by row (only these three columns are kept) and each row's line number."""
    current = [0]

    def source() -> Iterator[str]:
        for number, line in _data_lines(fh):
            current[0] = number
            yield line

    reader = csv.reader(source())
    header = next(reader, None)
    if header is None:
        raise InputError(f"{path}: the file is empty")
    t, x, f = _header_index(path, [h.strip() for h in header], dof, whole_fin)
    values = [array("d") for _ in COLUMNS]
    numbers = array("q")
    for row in reader:
        try:
            values[0].append(float(row[t]))
            values[1].append(float(row[x]))
            values[2].append(float(row[f]))
        except (IndexError, ValueError):
            raise _bad_cell(path, current[0], row, (t, x, f)) from None
        numbers.append(current[0])
    return [np.frombuffer(v, dtype=np.float64) for v in values], np.frombuffer(numbers, np.int64)


def _bad_cell(path: Path, number: int, row: list[str], index: tuple[int, ...]) -> InputError:
    for k, name in zip(index, COLUMNS, strict=True):
        cell = row[k] if k < len(row) else ""
        try:
            float(cell)
        except ValueError:
            return InputError(f"{path}: line {number}, column {name!r}: not a number: {cell!r}")
    return InputError(f"{path}: line {number}: unreadable row")


def _check_rows(path: Path, columns: list[FloatArray], numbers: IntArray) -> None:
    """NaN, infinity, magnitudes beyond :data:`MAGNITUDE` and time order, by file line."""
    for name, values in zip(COLUMNS, columns, strict=True):
        size = np.abs(values)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise InputError(f"{path}: line {numbers[bad[0]]}, column {name}: NaN or infinite "
                             "value")
        bad = np.flatnonzero((size > MAGNITUDE[1]) | ((size < MAGNITUDE[0]) & (size > 0)))
        if bad.size:
            raise InputError(
                f"{path}: line {numbers[bad[0]]}, column {name}: {values[bad[0]]:.3g} is beyond "
                f"{MAGNITUDE[0]:g} ... {MAGNITUDE[1]:g} in magnitude; give SI units (s, m or "
                "rad, N/m or N m/m)")
    step = np.diff(columns[0])
    if step.size and np.any(step <= 0):
        k = int(np.flatnonzero(step <= 0)[0]) + 1
        raise InputError(f"{path}: line {numbers[k]}, column t: time is not strictly increasing "
                         f"(t = {columns[0][k]:.6g} after {columns[0][k - 1]:.6g})")


def read_joint_columns(path: str | Path, dof: str = "lateral", whole_fin: bool = False
                       ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Read one joint's t, x, f from a CSV file, without the whole-cycle checks.

    See :func:`read_joint_csv`, which adds them; a run folder's record, whose free joints
    settle only after a start, is windowed first (:func:`caudal.output.runfolder.joint_record`).
    ``whole_fin``: the load is a fin's whole load, in N or N m (:data:`WHOLE_FIN_RUN_UNITS`).
    """
    path = Path(path)
    if dof not in JOINT_UNITS:
        raise ValueError(f"dof must be 'lateral' or 'rotational', got {dof!r}")
    try:
        with path.open(encoding="utf-8-sig", newline="") as fh:  # utf-8-sig: Excel's BOM
            columns, numbers = _stream_columns(path, fh, dof, whole_fin)
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read: {getattr(exc, 'strerror', None) or exc}") from None
    _check_rows(path, columns, numbers)
    if columns[1].size and np.ptp(columns[1]) == 0.0:
        raise InputError(f"{path}: column x: the {dof} joint's displacement is constant, there "
                         f"is no motion; for the other joint give --dof {OTHER[dof]}")
    t, x, f = columns
    return t, x, f


def read_joint_csv(path: str | Path,
                   dof: str = "lateral") -> tuple[FloatArray, FloatArray, FloatArray]:
    """Read one joint's time, displacement and actuator load from a CSV file.

    Parameters
    ----------
    path : str or Path
        CSV file with a header row naming the columns ``t`` [s], ``x`` [m or rad] and ``f``
        [N/m or N m/m] (any order, each once; other columns are ignored; lines starting with
        ``#`` and blank lines are skipped; a UTF-8 byte-order mark is allowed), or a caudal
        ``timeseries.csv``, whose columns h and F_a (lateral) or theta and M_a (rotational) are
        taken. A header cell may carry its unit, ``t [s]``: t must be in s, x and f in the units
        of ``dof`` (m and N/m, or rad and N m/m; a caudal column in its registered unit). The
        rows must span whole cycles (see module notes), uniform or not. The file is streamed:
        only the three columns are kept, as floats (memory about 24 bytes per row).
    dof : {"lateral", "rotational"}, optional
        The joint the record is of.

    Returns
    -------
    t, x, f : ndarray, shape (n,)

    Raises
    ------
    caudal.errors.InputError
        Unreadable file, missing or repeated column, a ';'-separated file, a unit that is not
        the joint's (a yaw record read as sway names ``--dof rotational``), non-numeric cell,
        NaN, a value beyond :data:`MAGNITUDE`, non-monotonic time, constant x, less than one
        cycle or not whole cycles; the message names the problem and the file's line.

    Examples
    --------
    The example loads of the default case's yaw joint (``examples/loads_yaw.csv``)::

        from caudal.drive import design_joint, read_joint_csv

        t, theta, moment = read_joint_csv("examples/loads_yaw.csv", dof="rotational")
        design = design_joint(t, theta, moment, dof="rotational")
        assert design.cycles == 1
    """
    t, x, f = read_joint_columns(path, dof)
    try:
        t, x, f = validate_joint_data(t, x, f)
        detect_cycles(t, x)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    return t, x, f


def closure_warning(time: ArrayLike, columns: tuple[ArrayLike, ArrayLike],
                    period: float) -> str | None:
    """A warning when the record looks one sample short of whole cycles (no repeated end).

    Each column (x and f, scaled by its range) is extrapolated one step past the last row by
    a quadratic; if that lands on the first row's values far better than the last row itself
    does, the file has most likely left out the repeated end point.
    """
    t = np.asarray(time, float)
    dt = np.diff(t)
    if dt.size < 4 or np.ptp(dt) > 1e-6 * np.mean(dt):
        return None
    closed = beyond = 0.0
    for column in columns:
        c = np.asarray(column, float)
        scale = float(np.ptp(c)) or 1.0
        closed += abs(c[-1] - c[0]) / scale
        beyond += abs(3 * c[-1] - 3 * c[-2] + c[-3] - c[0]) / scale  # value at t_last + dt
    if closed < 1e-3 or beyond > 0.1 * closed:
        return None
    span = float(t[-1] - t[0])
    return (f"caudal: warning: the last row looks one sample short of whole cycles (period "
            f"taken as {period:.6g} s; with the end point it would be "
            f"{period * (span + dt[0]) / span:.6g} s): repeat the first row's phase at the "
            "end, or give --period")


def close_record(time: ArrayLike, x: ArrayLike, f: ArrayLike,
                 period: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Append the first row one period-multiple on when the record stops one sample short.

    With a known period a uniformly sampled record that spans N periods less one sample (the
    usual grid without its repeated end point) is closed by its own first row; otherwise it is
    returned as it is.
    """
    t, xs, fs = (np.asarray(a, dtype=np.float64) for a in (time, x, f))
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    span = float(t[-1] - t[0])
    cycles = round((span + dt) / period)
    if cycles < 1 or abs(span + dt - cycles * period) > 1e-6 * period or span >= cycles * period:
        return t, xs, fs
    end = t[0] + cycles * period
    return np.append(t, end), np.append(xs, xs[0]), np.append(fs, fs[0])
