"""The run folder of ``caudal run``: what it holds, when it may be replaced, and writing it.

A run folder is written into a temporary sibling folder and renamed into place only once every
file is complete (:func:`caudal.files.atomic_directory`), so a failed or interrupted run leaves
nothing at the target (and an earlier run folder there stays intact until the new one is
complete).

Files of a run folder (see ``docs/case-file.md``, "Output files", for columns and units):

- ``.caudal-run``  the marker that makes the folder caudal's (:data:`RUN_MARKER`): only a
  folder holding it, and nothing but the files below, is ever replaced
- ``summary.json``  ``result.summary()`` and a ``units`` table (every scalar by dotted name, and
  every column of ``timeseries.csv`` and ``cycle.csv``), from :mod:`caudal.quantities`
- ``timeseries.csv``  ``result.timeseries()``, header cells ``name [unit]``, SI units
- ``cycle.csv``  ``result.cycle_signals()`` (harmonic motion), same format
- ``timeseries.nc``  the same, with CF ``units``/``long_name`` attributes (netCDF4/HDF5)
- ``case.toml``  the fully resolved case; ``caudal run case.toml`` repeats the run
- ``forces.png``, ``wake.png``, ``wake.gif``  figures from :mod:`caudal.plots`
- ``body_path.png``  a free-swimming robot's path and heading over the last cycle, drawn from
  the ``body_*`` columns of ``timeseries.csv`` (:func:`caudal.plots.body.plot_body_path`)
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from caudal.errors import InputError
from caudal.files import atomic_directory, atomic_write_text, check_target_folder, write_json
from caudal.output.columns import (
    timeseries_columns,
    units_table,
    write_timeseries_csv,
    write_timeseries_nc,
)
from caudal.version import __version__

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["RUN_MARKER", "RUN_MARKERS", "RUN_FILES", "check_output_dir", "check_run_folder",
           "has_marker", "write_marker", "write_case", "write_plots", "write_run", "plot_run",
           "JointRecord", "joint_record"]


def check_output_dir(path: str | Path) -> Path:
    """Check that a run folder may be written at ``path``, before any computation.

    Allowed: a path that does not exist, an empty folder, or an earlier run folder: one that
    holds caudal's marker :data:`RUN_MARKER` and nothing but the files caudal writes there
    (:data:`RUN_FILES`), which is replaced when the new run is complete. A folder holding
    anything else (a user's file, a sub-folder), or no marker (a run folder of an earlier
    caudal, which wrote none, included), is never replaced.

    Raises
    ------
    caudal.errors.InputError
        If ``path`` is empty, a file, a non-empty folder that is not a run folder, lies under
        a file, or cannot be written or replaced.
    """
    return check_target_folder(path, check_run_folder)


RUN_MARKER = ".caudal-run"
"""The file that makes a folder a caudal run folder (which a new run may replace); it holds
:data:`MARKER_TEXT` and the version that wrote it."""

MARKER_TEXT = "caudal run folder"
"""First words of :data:`RUN_MARKER`."""

RUN_MARKERS = (RUN_MARKER,)
"""Files that identify an existing folder as a caudal run folder."""

RUN_FILES = (*RUN_MARKERS, "summary.json", "case.toml", "timeseries.csv", "timeseries.nc",
             "cycle.csv", "forces.png", "actuator_power.png", "battery_power.png", "wake.png",
             "wake.gif", "body_path.png")
"""Every file a run folder may hold; a folder holding anything else is never replaced."""

_OLD_RUN_FILES = ("summary.json", "case.toml")
"""What a run folder of an earlier caudal (which wrote no marker) always held."""


def has_marker(folder: Path, name: str, text: str) -> bool:
    """Whether ``folder/name`` is a regular file (not a link) whose text starts with ``text``."""
    marker = folder / name
    if marker.is_symlink() or not marker.is_file():
        return False
    try:
        with marker.open("rb") as fh:
            head = fh.read(len(text.encode("utf-8")))
    except OSError:
        return False
    return head == text.encode("utf-8")


def check_run_folder(path: Path) -> None:
    """Raise unless ``path`` is empty or a caudal run folder holding only its own files."""
    entries = {p.name: p for p in path.iterdir()}
    if not entries:
        return
    if not has_marker(path, RUN_MARKER, MARKER_TEXT):
        if all(n in entries for n in _OLD_RUN_FILES) and set(entries) <= set(RUN_FILES):
            raise InputError(f"output folder {path} looks like a run folder of an older caudal, "
                             f"but it has no {RUN_MARKER} marker, so caudal does not replace "
                             "it; remove it yourself or choose another --out")
        raise InputError(f"output folder {path} is not empty and is not a caudal run folder "
                         f"(no {RUN_MARKER} marker); choose another --out or empty it")
    foreign = sorted(name for name, p in entries.items()
                     if name not in RUN_FILES or not p.is_file() or p.is_symlink())
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3
                                          else "")
        raise InputError(f"output folder {path} holds files caudal did not write ({shown}); "
                         "it is not replaced: choose another --out or move them")


@dataclass(frozen=True, eq=False)
class JointRecord:
    """One joint's last cycle from a run folder, as the run's own spring design took it.

    Attributes
    ----------
    time, displacement, load : ndarray
        t [s], x [m or rad] and the actuator load f over the last cycle: per metre of span
        [N/m or N m/m] for a 2-D run, the whole fin's [N or N m] for a fin's.
    period : float
        The run's period [s].
    speed : float
        The run's forward speed [m/s].
    whole_fin : bool
        The load is the whole fin's (the run had a span; :func:`caudal.quantities.whole_fin_of`).
    span : float or None
        The fin's span [m]; None for a 2-D run.
    """

    time: Any
    displacement: Any
    load: Any
    period: float
    speed: float
    whole_fin: bool = False
    span: float | None = None


def joint_record(folder: str | Path, dof: str) -> JointRecord:
    """The last cycle of one joint of a run folder (``caudal spring RUNDIR --dof DOF``).

    Parameters
    ----------
    folder : str or Path
        A folder written by ``caudal run`` (harmonic motion).
    dof : {"lateral", "rotational"}
        Its sway (h, F_a) or yaw (theta, M_a) joint.

    Raises
    ------
    caudal.errors.InputError
        Not a run folder, a run without a period (impulsive start), or a joint that does not
        move (the message names the other ``--dof``).
    """
    from caudal.drive.data import read_joint_columns
    from caudal.drive.harmonics import cycle_window
    from caudal.quantities import whole_fin_of

    folder = Path(folder)
    if not all((folder / m).is_file() for m in RUN_MARKERS):
        raise InputError(f"{folder}: a folder, but not a caudal run folder (it has no "
                         f"{' and '.join(RUN_MARKERS)})")
    summary = _read_summary(folder)
    period = summary.get("period")
    if not isinstance(period, int | float) or not period > 0:
        raise InputError(f"{folder}: the run has no period (an impulsive start): no spring design")
    whole = whole_fin_of(summary)
    t, x, f = read_joint_columns(folder / "timeseries.csv", dof, whole_fin=whole)
    try:
        win = cycle_window(t, float(period), 1)
    except ValueError as exc:
        raise InputError(f"{folder}: {exc}") from None
    speed = float(summary.get("case", {}).get("fluid", {}).get("speed", float("nan")))
    span = summary.get("span", {}).get("span") if whole else None  # the fin's [m]
    return JointRecord(t[win.index], x[win.index], f[win.index], float(period), speed, whole,
                       None if span is None else float(span))


def _read_summary(folder: Path) -> dict[str, Any]:
    import json

    try:
        data = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"{folder}: cannot read summary.json ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{folder}: summary.json is not a table")
    return data


def write_marker(folder: Path, name: str = RUN_MARKER, text: str = MARKER_TEXT) -> Path:
    """The marker file ``folder/name``: ``text``, then the version of caudal that wrote it."""
    return atomic_write_text(folder / name, f"{text}, written by caudal {__version__}\n"
                             "caudal writes over or replaces this folder only while it holds "
                             "this file and nothing but caudal's own files.\n")


def write_case(case: Any, path: str | Path) -> Path:
    """The fully resolved case as TOML, with the derived quantities in a header comment."""
    derived = ", ".join(f"{k} = {v!r}" for k, v in case.derived().items() if k != "kind")
    header = (
        f"# Fully resolved case, written by caudal {__version__}.\n"
        "# `caudal run case.toml` repeats the run. Derived while resolving (not read back):\n"
        f"# {derived}\n\n"
    )
    return atomic_write_text(path, header + case.to_toml())


def _body_path_figure(series: Any, case: Any) -> Figure:
    """``body_path.png`` of a free-swimming run from its time-series columns ``series``."""
    from caudal.plots import case_title
    from caudal.plots.body import plot_body_path

    return plot_body_path(series, case.motion.period, case_title(case))


FIGURES = ("forces", "actuator_power", "battery_power", "body_path", "wake")
"""The figures of a run folder, in drawing order (``wake`` includes ``wake.gif``)."""


def write_plots(result: Any, folder: str | Path, *, animation: bool = True,
                figures: Collection[str] = FIGURES) -> list[Path]:
    """``forces.png``, ``actuator_power.png``, ``battery_power.png`` (joints with a motor),
    ``body_path.png`` (a free-swimming robot), ``wake.png`` and (if ``animation``)
    ``wake.gif`` in ``folder``; only those named in ``figures`` (:data:`FIGURES`; a run's
    figures may be drawn by two processes)."""
    from caudal import plots

    unknown = set(figures) - set(FIGURES)
    if unknown:
        raise ValueError(f"unknown figures {sorted(unknown)}: choose from {FIGURES}")
    folder = Path(folder)
    written = []
    if "forces" in figures:
        fig = plots.plot_forces(result.flow, case=result.case,
                                whole_fin=getattr(result, "whole_fin", False))
        fig.savefig(folder / "forces.png", dpi=120)
        written.append(folder / "forces.png")
    if "actuator_power" in figures and any(
            getattr(result, joint, None) is not None for joint in ("lateral", "rotational")):
        fig = plots.plot_actuator_power(result)
        fig.savefig(folder / "actuator_power.png", dpi=120)
        written.append(folder / "actuator_power.png")
    battery = plots.plot_battery_power(result) if "battery_power" in figures else None
    if battery is not None:
        battery.savefig(folder / "battery_power.png", dpi=120)
        written.append(folder / "battery_power.png")
    if "body_path" in figures and getattr(result, "body_motion", None):  # a free swimmer
        body = _body_path_figure(result.timeseries(), result.case)
        body.savefig(folder / "body_path.png", dpi=120)
        written.append(folder / "body_path.png")
    snapshots = tuple(result.flow.snapshots)
    if snapshots and "wake" in figures:
        chord = result.case.foil.chord
        fig = plots.plot_wake(snapshots[-1], chord, case=result.case)
        fig.savefig(folder / "wake.png", dpi=120)
        written.append(folder / "wake.png")
        if animation:
            written.append(
                plots.animate_wake(snapshots, folder / "wake.gif", chord=chord, case=result.case)
            )
    return written


def write_run(
    result: Any, out_dir: str | Path, *, plots: bool = True, animation: bool = False,
    plotter: Any = None, plot_start: Any = None,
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
        :func:`write_plots` (e.g. :meth:`caudal.output.plotworker.PlotWorker.write_plots`, which
        draws in a process started earlier).
    plot_start : callable, optional
        ``plot_start(result, folder, animation)`` starts drawing the figures into ``folder``
        elsewhere and returns a callable that waits for them (e.g.
        :meth:`caudal.output.plotworker.PlotWorker.begin`): the data files are written in the
        meantime. Takes the place of ``plotter``.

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
    with atomic_directory(out_dir, check_run_folder) as tmp:
        write_marker(tmp)
        figures = plot_start(result, tmp, animation) if plots and plot_start else None
        write_json(summary, tmp / "summary.json")
        write_timeseries_csv(columns, tmp / "timeseries.csv")
        write_timeseries_nc(
            columns,
            tmp / "timeseries.nc",
            attrs={
                "title": "caudal run: foil kinematics and hydrodynamic loads",
                "source": f"caudal {__version__}",
                "comment": ("SI units, per unit span; frames and signs in docs/conventions.md"
                            if not getattr(result, "whole_fin", False) else
                            "SI units; loads, powers of the whole fin, the strips' per unit "
                            "span; frames and signs in docs/conventions.md"),
                "case_toml": result.case.to_toml(),
            },
            **_spanwise(result),
        )
        write_case(result.case, tmp / "case.toml")
        if cycle_columns:
            write_timeseries_csv(cycle_columns, tmp / "cycle.csv")
        if figures is not None:
            figures()
        elif plots:
            (plotter or write_plots)(result, tmp, animation=animation)
    return Path(out_dir)


@dataclass(frozen=True)
class _FlowColumns:
    """The ``FlowResult`` fields :func:`plot_forces` reads, from ``timeseries.csv``."""

    time: Any
    heave: Any
    pitch: Any
    force_x: Any
    force_y: Any
    moment: Any


def plot_run(folder: str | Path) -> dict[str, Figure]:
    """The figures of a run folder, re-drawn from its files alone.

    ``forces.png`` from ``timeseries.csv`` and ``case.toml``; ``actuator_power.png`` from
    ``cycle.csv`` and ``summary.json`` (harmonic motion); ``body_path.png`` from
    ``timeseries.csv`` (a free-swimming robot). The wake figures need the vortex
    positions, which the files do not hold; they are not re-drawn.

    Parameters
    ----------
    folder : str or Path
        A run folder (``caudal run --out``).

    Returns
    -------
    dict
        File name -> figure.

    Raises
    ------
    caudal.errors.InputError
        If the folder lacks ``summary.json``, ``case.toml`` or ``timeseries.csv``.
    """
    import json

    from caudal.config.load import load_case
    from caudal.output.columns import read_csv_columns
    from caudal.plots import JointPower, actuator_power_figure, case_title, plot_forces
    from caudal.quantities import whole_fin_of

    folder = Path(folder)
    missing = [n for n in ("summary.json", "case.toml", "timeseries.csv")
               if not (folder / n).is_file()]
    if missing:
        raise InputError(f"{folder} is not a run folder: no {', '.join(missing)}")
    case = load_case(folder / "case.toml")
    series = read_csv_columns(folder / "timeseries.csv")
    flow = _FlowColumns(*(series[n][0] for n in ("t", "h", "theta", "X", "Y", "M")))
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    figures = {"forces.png": plot_forces(flow, case=case, whole_fin=whole_fin_of(summary))}
    if (folder / "cycle.csv").is_file() and "period" in summary:
        cycle = read_csv_columns(folder / "cycle.csv")
        joints = [JointPower.from_files(j, cycle, summary[j], float(summary["period"]),
                                        whole_fin_of(summary))
                  for j in ("lateral", "rotational") if f"{j}_rigid_power" in cycle]
        figures["actuator_power.png"] = actuator_power_figure(joints, case_title(case))
    if "body_x" in series:
        figures["body_path.png"] = _body_path_figure(series, case)
    return figures


def _spanwise(result: Any) -> dict[str, Any]:
    """The strips' histories and stations of a fin for ``timeseries.nc`` (none in 2-D)."""
    spanwise = getattr(result, "spanwise", None)
    table = spanwise() if spanwise is not None else {}
    if not table:
        return {}
    st = result.fin.strips.stations
    return {"spanwise": table, "stations": {"station_z": (st.z, "m"),
                                            "station_chord": (st.chord, "m")}}
