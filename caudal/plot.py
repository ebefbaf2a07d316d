"""Figures from result objects.

Figures are built on matplotlib's object API with the Agg canvas; pyplot is never imported, so
using this module changes no global matplotlib state (and computation modules never import it).
Every function returns the :class:`~matplotlib.figure.Figure` (or writes a file) and leaves saving
and closing to the caller.

The functions are duck-typed on the result objects described in the package docs:
``FlowResult`` (``time``, ``heave``, ``pitch``, ``force_x``, ``force_y``, ``moment``,
``snapshots``) and ``WakeSnapshot`` (``time``, ``vortex_z``, ``vortex_gamma``, ``body_z``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Normalize, SymLogNorm
from matplotlib.figure import Figure

__all__ = ["case_title", "plot_forces", "plot_wake", "animate_wake", "plot_actuator_power"]

_LABELS = {
    "h_star": ("h*", ""),
    "h0": ("h0", " m"),
    "alpha0_deg": ("alpha0", " deg"),
    "theta0_deg": ("theta0", " deg"),
    "st_te": ("St_TE", ""),
    "st": ("St", ""),
    "frequency": ("f", " Hz"),
    "phase_deg": ("phi", " deg"),
    "alpha_deg": ("alpha", " deg"),
}


def _figure(width: float, height: float, margins: dict[str, float] | None = None) -> Figure:
    """An Agg figure; laid out by matplotlib's constrained layout, or with fixed ``margins``
    (``subplots_adjust`` fractions), which draws about a third faster (``caudal run``)."""
    fig = Figure(figsize=(width, height), layout=None if margins else "constrained")
    FigureCanvasAgg(fig)
    if margins:
        fig.subplots_adjust(**margins)
    return fig


def case_title(case: Any) -> str:
    """Two-line title with the case's motion inputs and the derived motion.

    Parameters
    ----------
    case : caudal.case.Case
        Resolved case.
    """
    motion = case.motion
    given = ", ".join(
        f"{_LABELS[k][0]} = {v:g}{_LABELS[k][1]}" for k, v in motion.specified if k in _LABELS
    )
    foil = (
        f"U = {case.fluid.speed:g} m/s, c = {case.foil.chord:g} m, t/c = {case.foil.thickness:g}, "
        f"b* = {case.foil.pivot:.3g}"
    )
    if motion.kind == "harmonic":
        derived = (
            f"f = {motion.frequency:.4g} Hz, h0 = {motion.h0:.4g} m, "
            f"theta0 = {math.degrees(motion.theta0):.4g} deg"
        )
        return f"harmonic: {given}\n{derived}; {foil}"
    return f"impulsive start: {given}\n{foil}"


def plot_forces(flow: Any, *, case: Any = None, title: str | None = None) -> Figure:
    """Force, moment and motion histories.

    Parameters
    ----------
    flow : caudal.flow.solver.FlowResult
        Uses ``time`` [s], ``force_x``, ``force_y`` [N/m], ``moment`` [N m/m], ``heave`` [m] and
        ``pitch`` [rad].
    case : caudal.case.Case, optional
        Its parameters go into the title.
    title : str, optional
        Overrides the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from caudal.quantities import unit

    t = np.asarray(flow.time)
    fig = _figure(8.0, 7.0, {"left": 0.11, "right": 0.9, "bottom": 0.07, "top": 0.9,
                             "hspace": 0.12})
    ax_f, ax_m, ax_h = fig.subplots(3, 1, sharex=True)
    ax_f.plot(t, np.asarray(flow.force_x), label="X (thrust > 0)")
    ax_f.plot(t, np.asarray(flow.force_y), label="Y (lateral)")
    ax_f.set_ylabel(f"force on foil [{unit('X')}]")
    ax_f.axhline(0.0, color="0.6", lw=0.6)
    ax_f.legend(loc="upper right", fontsize="small")
    ax_m.plot(t, np.asarray(flow.moment), color="C2", label="M about pivot (CCW > 0)")
    ax_m.set_ylabel(f"moment [{unit('M')}]")
    ax_m.axhline(0.0, color="0.6", lw=0.6)
    ax_m.legend(loc="upper right", fontsize="small")
    ax_h.plot(t, np.asarray(flow.heave), color="C3", label="h")
    ax_h.set_ylabel(f"sway h [{unit('h')}]", color="C3")
    ax_p = ax_h.twinx()
    ax_p.plot(t, np.degrees(np.asarray(flow.pitch)), color="C4", label="theta")
    ax_p.set_ylabel("yaw theta [deg]", color="C4")
    ax_h.set_xlabel(f"t [{unit('t')}]")
    for ax in (ax_f, ax_m, ax_h):
        ax.grid(True, lw=0.4, alpha=0.5)
    if title is None and case is not None:
        title = case_title(case)
    if title:
        fig.suptitle(title, fontsize="medium")
    return fig


def _gamma_norm(snapshots: Sequence[Any]) -> Normalize:
    """Symmetric log colour scale: the weak shed sheet and the strong merged vortices both show."""
    values = [np.abs(np.asarray(s.vortex_gamma)) for s in snapshots if len(s.vortex_gamma)]
    every = np.concatenate(values) if values else np.ones(1)
    top = float(every.max()) if every.max() > 0 else 1.0
    linthresh = max(float(np.percentile(every, 10)), 1e-3 * top)
    return SymLogNorm(linthresh, vmin=-top, vmax=top, base=10)


def _decade_ticks(norm: Any) -> list[float]:
    """0 and the signed decades above the linear range of a SymLogNorm."""
    top, lin = float(norm.vmax), float(norm.linthresh)
    first, last = math.floor(math.log10(lin)) + 1, math.floor(math.log10(top))
    decades = [10.0**k for k in range(first, last + 1)]
    return [-d for d in reversed(decades)] + [0.0] + decades


def _sizes(gamma: Any, norm: Normalize) -> Any:
    """Marker areas [pt^2] growing like sqrt(|Gamma|), so merged vortices read as stronger."""
    assert norm.vmax is not None
    return 5.0 + 6.0 * np.sqrt(np.abs(np.asarray(gamma)) / float(norm.vmax))


def _draw_wake(ax: Axes, snapshot: Any, norm: Normalize, chord: float) -> tuple[Any, Any]:
    """Scatter of the vortices coloured by circulation, and the filled body outline, in
    chords (x / c, y / c)."""
    z = np.asarray(snapshot.vortex_z) / chord
    body = np.asarray(snapshot.body_z) / chord
    gamma = np.asarray(snapshot.vortex_gamma)
    points = ax.scatter(
        z.real, z.imag, c=gamma, cmap="RdBu_r", norm=norm, s=_sizes(gamma, norm), linewidths=0
    )
    (outline,) = ax.fill(body.real, body.imag, color="0.25", zorder=3)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x / c [-]   (inertial frame)")
    ax.set_ylabel("y / c [-]")
    ax.grid(True, lw=0.4, alpha=0.4)
    return points, outline


def _plain_number(value: float, _position: Any = None) -> str:
    """Tick label ``-0.01``, ``0``, ``0.001``: plain text, no mathtext."""
    return f"{value:g}"


def _gamma_bar(fig: Figure, points: Any, ax: Axes) -> None:
    bar = fig.colorbar(points, ax=ax, label="vortex circulation Gamma [m^2/s]",
                       location="bottom", shrink=0.55, aspect=40)
    bar.set_ticks(_decade_ticks(points.norm))
    bar.ax.xaxis.set_major_formatter(_plain_number)  # no mathtext: cheaper to draw


def plot_wake(
    snapshot: Any,
    chord: float,
    *,
    case: Any = None,
    title: str | None = None,
    extent_chords: float | None = 12.0,
) -> Figure:
    """The wake vortices and the body at one instant, in the inertial frame, in chords.

    Parameters
    ----------
    snapshot : caudal.flow.solver.WakeSnapshot
        ``vortex_z`` [m] (complex, inertial), ``vortex_gamma`` [m^2/s], ``body_z`` [m] (outline).
    chord : float
        c [m]; the axes are x / c and y / c.
    case : caudal.case.Case, optional
        Its parameters go into the title.
    title : str, optional
        Overrides the title.
    extent_chords : float or None
        Length of wake shown behind the body [chords]; None shows the whole wake.

    Returns
    -------
    matplotlib.figure.Figure
    """
    body = np.asarray(snapshot.body_z) / chord
    z = np.concatenate([np.asarray(snapshot.vortex_z) / chord, body])
    x_hi, x_lo = z.real.max() + 0.5, z.real.min() - 0.5
    if extent_chords is not None:
        x_lo = max(x_lo, body.real.min() - extent_chords)
    shown = z[(z.real >= x_lo) & (z.real <= x_hi)]
    y_lo, y_hi = shown.imag.min() - 0.5, shown.imag.max() + 0.5
    height = float(np.clip(9.0 * (y_hi - y_lo) / (x_hi - x_lo) + 2.0, 2.8, 7.0))
    fig = _figure(9.0, height)
    ax = fig.subplots()
    points, _ = _draw_wake(ax, snapshot, _gamma_norm([snapshot]), chord)
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    _gamma_bar(fig, points, ax)
    if title is None:
        title = case_title(case) if case is not None else ""
        title = f"{title}\nwake at t = {snapshot.time:.4g} s".strip()
    fig.suptitle(title, fontsize="medium")
    return fig


def _frame_window(frames: Sequence[Any], chord: float,
                  behind: float) -> tuple[float, float, float, float]:
    """x range relative to the body centre (at most ``behind`` chords of wake) and absolute y
    range [chords] covering every frame."""
    rel_x, all_y = [], []
    for s in frames:
        body = np.asarray(s.body_z) / chord
        centre = float(body.real.mean())
        z = np.concatenate([np.asarray(s.vortex_z) / chord, body])
        z = z[z.real >= centre - behind]
        rel_x += [z.real.min() - centre, z.real.max() - centre]
        all_y += [z.imag.min(), z.imag.max()]
    return min(rel_x) - 0.5, max(rel_x) + 0.5, min(all_y) - 0.5, max(all_y) + 0.5


def animate_wake(
    snapshots: Sequence[Any],
    path: str | Path,
    *,
    chord: float | None = None,
    case: Any = None,
    fps: int = 16,
    max_frames: int = 48,
    dpi: int = 100,
    extent_chords: float = 12.0,
) -> Path:
    """Write an animated GIF of the wake, the view following the foil, in chords.

    At the defaults a frame is 900 px wide, text is at least 11 px high, and a colour bar
    gives the circulation scale.

    Parameters
    ----------
    snapshots : sequence of WakeSnapshot
        In time order; at most ``max_frames`` evenly spaced ones (always the last) are drawn.
    path : str or Path
        Output ``.gif`` file.
    chord : float, optional
        c [m]; taken from the body outline when omitted.
    case : caudal.case.Case, optional
        Its parameters go into the title.
    fps : int
        Frames per second of the GIF.
    max_frames : int
        Largest number of frames drawn.
    dpi : int
        Resolution [dots per inch] of the 9-inch-wide figure.
    extent_chords : float
        Length of wake shown behind the body [chords].

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    if not snapshots:
        raise ValueError("animate_wake needs at least one snapshot")
    count = len(snapshots)
    picks = np.unique(np.linspace(0, count - 1, min(count, max_frames)).round().astype(int))
    frames = [snapshots[i] for i in picks]
    c = chord if chord is not None else float(np.ptp(np.asarray(frames[0].body_z).real)) or 1.0
    lo, hi, y_lo, y_hi = _frame_window(frames, c, extent_chords)
    norm = _gamma_norm(frames)
    head = case_title(case) if case is not None else ""

    height = float(np.clip(8.0 * (y_hi - y_lo) / (hi - lo) + 2.4, 3.4, 7.0))
    fig = _figure(9.0, height)
    ax = fig.subplots()
    points, outline = _draw_wake(ax, frames[0], norm, c)
    _gamma_bar(fig, points, ax)
    ax.set_ylim(y_lo, y_hi)
    title = ax.set_title(head, fontsize="small")
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi):
        for k, s in enumerate(frames):
            z = np.asarray(s.vortex_z) / c
            body = np.asarray(s.body_z) / c
            points.set_offsets(np.column_stack([z.real, z.imag]))
            points.set_array(np.asarray(s.vortex_gamma))
            points.set_sizes(_sizes(s.vortex_gamma, norm))
            outline.set_xy(np.column_stack([body.real, body.imag]))
            centre = float(body.real.mean())
            ax.set_xlim(centre + lo, centre + hi)
            title.set_text(f"{head}\nt = {s.time:.3f} s".strip())
            if k == 0:  # lay the figure out once; the frames keep that layout
                fig.canvas.draw()
                fig.set_layout_engine("none")
            writer.grab_frame()
    return path


_SCHEME_STYLE: dict[str, dict[str, Any]] = {
    # the rigid curve is drawn wide and pale underneath, so a constant spring equal to it
    # (an infeasible C_op) still shows both
    "rigid": {"color": "0.55", "linestyle": "-", "linewidth": 3.2, "zorder": 1},
    "constant": {"color": "C0", "linestyle": "--", "linewidth": 1.5, "zorder": 3},
    "variable": {"color": "C1", "linestyle": "-", "linewidth": 1.4, "zorder": 2},
    "optimal": {"color": "C2", "linestyle": "-.", "linewidth": 1.4, "zorder": 2},
}
_TUNED = ("variable", "optimal")


@dataclass(frozen=True)
class JointPower:
    """One cycle of one joint's drive powers, as drawn by :func:`plot_actuator_power`.

    Attributes
    ----------
    joint : {"lateral", "rotational"}
    phase : ndarray, shape (n,)
        t / T from the start of the analysed cycle, at the interval midpoints [-].
    actuator : dict
        Scheme -> actuator power [W/m] (Eq. 28).
    tuning : dict
        Scheme -> power of the compliance-tuning mechanism [W/m] (variable, optimal).
    saved : dict
        Scheme -> saved fraction against the rigid drive [-] (NaN if undefined).
    compliance_opt : float
        C_op (Eq. 36) [m/(N/m) or rad/(N m/m)].
    feasible : bool
        Whether C_op lies within the compliance bounds.
    """

    joint: str
    phase: Any
    actuator: dict[str, Any]
    tuning: dict[str, Any]
    saved: dict[str, float]
    compliance_opt: float
    feasible: bool

    @classmethod
    def from_design(cls, joint: str, design: Any) -> JointPower:
        """From a :class:`caudal.drive.JointDesign`."""
        phase = (np.asarray(design.time_mid) - design.time[0]) / design.period
        schemes = {name: design.scheme(name) for name in _SCHEME_STYLE}
        return cls(joint, phase, {n: np.asarray(e.actuator_power) for n, e in schemes.items()},
                   {n: np.asarray(schemes[n].tuning_power) for n in _TUNED
                    if np.size(schemes[n].tuning_power) == np.size(phase)},
                   {n: float(e.saved_fraction) for n, e in schemes.items()},
                   float(design.compliance_opt), bool(design.feasible))

    @classmethod
    def from_files(cls, joint: str, cycle: dict[str, Any], design: dict[str, Any],
                   period: float) -> JointPower:
        """From the columns of ``cycle.csv`` and the joint's table in ``summary.json``."""
        phase = np.asarray(cycle["t"][0]) / period
        actuator = {n: cycle[f"{joint}_{n}_power"][0] for n in _SCHEME_STYLE}
        tuning = {n: cycle[f"{joint}_{n}_tuning_power"][0] for n in _TUNED
                  if f"{joint}_{n}_tuning_power" in cycle}
        saved = {n: float("nan") if design[n]["saved_fraction"] is None
                 else float(design[n]["saved_fraction"]) for n in _SCHEME_STYLE}
        return cls(joint, phase, actuator, tuning, saved, float(design["compliance_opt"]),
                   bool(design["feasible"]))


def saving_text(saved: float) -> str:
    """``saves 3.2 %``, ``costs 12.1 % more`` or ``saving undefined``: never a negative saving."""
    if not math.isfinite(saved):
        return "saving undefined"
    if saved < 0:
        return f"costs {-100 * saved:.1f} % more"
    return f"saves {100 * saved:.1f} %"


def _draw_joint_power(ax: Axes, curves: JointPower) -> None:
    from caudal.quantities import unit

    for scheme, style in _SCHEME_STYLE.items():
        power = np.asarray(curves.actuator[scheme])
        label = ("rigid (the reference)" if scheme == "rigid"
                 else f"{scheme}: {saving_text(curves.saved[scheme])}")
        if scheme in curves.tuning:  # what the drive pays: actuator and tuner together
            ax.plot(curves.phase, power, color=style["color"], linestyle=":", linewidth=0.9,
                    zorder=2, label=f"{scheme}: actuator alone")
            power = power + np.asarray(curves.tuning[scheme])
            label = f"{scheme}, actuator + tuner: {saving_text(curves.saved[scheme])}"
        ax.plot(curves.phase, power, label=label, **style)
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.set_xlabel("t / T [-]")
    ax.set_ylabel(f"{curves.joint} drive power [{unit('P_al_rigid')}]")
    c_unit = unit(f"{curves.joint}.compliance_opt")
    ax.set_title(f"{curves.joint}: C_op = {curves.compliance_opt:.3g} {c_unit} "
                 f"({'feasible' if curves.feasible else 'infeasible'})", fontsize=9)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1,
              frameon=False)
    ax.grid(True, lw=0.4, alpha=0.4)


def actuator_power_figure(joints: Sequence[JointPower], title: str = "") -> Figure:
    """Drive power over one cycle, one panel per joint (see :func:`plot_actuator_power`)."""
    fig = _figure(10.0, 6.4, {"left": 0.08, "right": 0.98, "bottom": 0.34, "top": 0.87,
                              "wspace": 0.22})
    axes = np.atleast_1d(fig.subplots(1, max(1, len(joints))))
    for ax, curves in zip(axes, joints, strict=False):
        _draw_joint_power(ax, curves)
    if title:
        fig.suptitle(title, fontsize=9)
    return fig


def plot_actuator_power(result: Any) -> Figure:
    """Drive power over one cycle of each joint for the four drive schemes.

    The variable and optimal schemes need a mechanism that tunes the compliance; its power
    (stored-energy model, Eq. 40) is added to the actuator's, since the drive pays for both,
    and the actuator's share alone is drawn dotted. Savings against the rigid drive are in
    the legend ("costs ... % more" when negative).

    Parameters
    ----------
    result : caudal.simulation.CaseResult
        With ``lateral`` and ``rotational`` spring designs (harmonic motion); a joint without a
        design (at rest) is left out.
    """
    joints = [JointPower.from_design(name, getattr(result, name))
              for name in ("lateral", "rotational") if getattr(result, name) is not None]
    return actuator_power_figure(joints, case_title(result.case))


__all__ += ["JointPower", "saving_text", "actuator_power_figure", "plot_run"]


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
    ``cycle.csv`` and ``summary.json`` (harmonic motion). The wake figures need the vortex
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

    from caudal.case import load_case
    from caudal.errors import InputError
    from caudal.io import read_csv_columns

    folder = Path(folder)
    missing = [n for n in ("summary.json", "case.toml", "timeseries.csv")
               if not (folder / n).is_file()]
    if missing:
        raise InputError(f"{folder} is not a run folder: no {', '.join(missing)}")
    case = load_case(folder / "case.toml")
    series = read_csv_columns(folder / "timeseries.csv")
    flow = _FlowColumns(*(series[n][0] for n in ("t", "h", "theta", "X", "Y", "M")))
    figures = {"forces.png": plot_forces(flow, case=case)}
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    if (folder / "cycle.csv").is_file() and "period" in summary:
        cycle = read_csv_columns(folder / "cycle.csv")
        joints = [JointPower.from_files(j, cycle, summary[j], float(summary["period"]))
                  for j in ("lateral", "rotational") if f"{j}_rigid_power" in cycle]
        figures["actuator_power.png"] = actuator_power_figure(joints, case_title(case))
    return figures


# --------------------------------------------------------------------------------------------
# design maps (caudal.sweep)
# --------------------------------------------------------------------------------------------

__all__ += ["plot_map", "plot_lines"]

_JOINTS = ("lateral", "rotational")
_FEASIBLE_STYLE: dict[str, tuple[str, Any, str]] = {
    "lateral": ("C1", "--", "//"), "rotational": ("C3", "-.", "\\\\")}
_CASE_UNITS = {"speed": ("U", "m/s"), "chord": ("c", "m"), "thickness": ("t/c", ""),
               "pivot": ("b*", ""), "mass": ("m", "kg/m"), "inertia": ("I_zz", "kg m^2/m"),
               "x_cg": ("x_G", "m"), "density": ("rho", "kg/m^3")}


def _unit_text(unit: str) -> str:
    return "-" if unit in ("", "1", "-") else unit


def _axis_label(dataset: Any, key: str) -> str:
    """``St_TE [-]  (motion.st_te)``: the case key's symbol, unit and dotted name."""
    name = key.rpartition(".")[2]
    symbol = _LABELS.get(name, (name, ""))[0]
    unit = _unit_text(str(dataset[key].attrs.get("units", "")))
    return f"{symbol} [{unit}]   ({key})"


def _fixed_text(dataset: Any, shown: set[str]) -> str:
    """The base-case parameters that are the same over the map, for its title."""
    import tomllib

    fixed = tomllib.loads(str(dataset.attrs.get("fixed_case_toml", "")))
    parts = []
    for name, value in fixed.get("motion", {}).items():
        if name in _LABELS and f"motion.{name}" not in shown:
            parts.append(f"{_LABELS[name][0]} = {value:g}{_LABELS[name][1]}")
    for section in ("fluid", "foil"):
        for name, value in fixed.get(section, {}).items():
            if name in _CASE_UNITS and name != "density" and f"{section}.{name}" not in shown:
                symbol, unit = _CASE_UNITS[name]
                parts.append(f"{symbol} = {value:.4g}{' ' + unit if unit else ''}")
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


def _select(dataset: Any, keep: set[str], at: dict[str, float]) -> tuple[Any, list[str]]:
    """Fix every other dimension: by ``at`` (nearest value), or because it has one point."""
    from caudal.errors import InputError

    notes = []
    for key, value in at.items():
        dim = _dim_of(dataset, key, "--at")
        if dim in keep:
            raise InputError(f"--at {key}: that axis is drawn on the map")
        index = int(np.nanargmin(np.abs(np.asarray(dataset[key].values, dtype=float) - value)))
        dataset = dataset.isel({dim: index})
        notes.append(f"{key} = {dataset[key].item():g}")
    for dim in [str(d) for d in dataset.dims if d not in keep]:
        if dataset.sizes[dim] != 1:
            values = ", ".join(f"{v:g}" for v in np.asarray(dataset[dim].values)[:6])
            raise InputError(f"the sweep has the further axis {dim} ({dataset.sizes[dim]} values: "
                             f"{values}, ...); choose one with --at {dim}=VALUE")
        dataset = dataset.isel({dim: 0})
        if dim in dataset.coords:
            notes.append(f"{dim} = {dataset[dim].item():g}")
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


def _map_title(dataset: Any, z: str, notes: list[str], shown: set[str]) -> str:
    head = f"{z}: {_z_unit_and_name(dataset, z)[1]}"
    if notes:
        head += f"  (at {', '.join(notes)})"
    return "\n".join(t for t in (head, _fixed_text(dataset, shown)) if t)


def plot_lines(
    dataset: Any,
    x: str,
    z: str,
    *,
    at: dict[str, float] | None = None,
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
    fig = _figure(7.5, 5.0)
    ax = fig.subplots()
    ax.plot(xs, values, "o-", color="C0", markersize=4)
    bad = ~np.isfinite(values)
    if bad.any():
        ax.plot(xs[bad], np.full(int(bad.sum()), np.nanmin(values)), "x", color="C3",
                label=f"failed / missing case ({int(bad.sum())})")
        ax.legend(fontsize="small")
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
    at: dict[str, float] | None = None,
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
    if not np.isfinite(values).any():
        raise InputError(f"{z} has no finite value on this map (every case failed?)")
    fig = _figure(7.5, 5.6)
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
    ax.plot(xx.ravel(), yy.ravel(), ".", color="w", markersize=2.0, alpha=0.6)
    handles: list[Any] = []
    if "status" in data:
        status = np.asarray(data["status"].transpose(ydim, xdim).values).astype(str)
        bad = status != "ok"
        if bad.any():
            ax.plot(xx[bad], yy[bad], "x", color="C3", markersize=6)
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
        ax.legend(handles=handles, loc="best", fontsize="small", framealpha=0.8)
    ax.set_xlabel(_axis_label(data, x))
    ax.set_ylabel(_axis_label(data, y))
    ax.grid(True, lw=0.3, alpha=0.4)
    if title is None:
        title = _map_title(dataset, z, notes, {x, y, *(at or {})})
    fig.suptitle(title, fontsize="medium")
    return fig
