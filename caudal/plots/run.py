"""Figures of one run: loads and motion, the wake (and its animation), the drives' power.

The functions are duck-typed on the result objects: a flow record (``time``, ``heave``,
``pitch``, ``force_x``, ``force_y``, ``moment``; :class:`caudal.flow.solver.FlowResult` or the
columns of a run folder) with its case, a :class:`caudal.flow.solver.WakeSnapshot` (``time``,
``vortex_z``, ``vortex_gamma``, ``body_z``), and a joint's spring design. Each returns the
:class:`~matplotlib.figure.Figure` (or writes a file) and leaves saving and closing to the caller.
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
from matplotlib.colors import Normalize, SymLogNorm
from matplotlib.figure import Figure

from caudal.plots.common import case_title, figure

__all__ = ["plot_forces", "plot_wake", "animate_wake", "plot_actuator_power", "JointPower",
           "saving_text", "actuator_power_figure", "merged_vortices"]


def plot_forces(flow: Any, *, case: Any = None, title: str | None = None,
                whole_fin: bool = False) -> Figure:
    """Force, moment and motion histories.

    Parameters
    ----------
    flow : caudal.flow.solver.FlowResult
        Uses ``time`` [s], ``force_x``, ``force_y`` [N/m], ``moment`` [N m/m], ``heave`` [m] and
        ``pitch`` [rad].
    case : caudal.config.Case, optional
        Its parameters go into the title.
    title : str, optional
        Overrides the title.
    whole_fin : bool
        Whether the loads are the whole fin's [N, N m] (a result with a span) or per metre of
        span [N/m, N m/m]; the labels' units follow (:func:`caudal.quantities.unit`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from caudal.quantities import unit

    t = np.asarray(flow.time)
    fig = figure(8.0, 7.0, {"left": 0.11, "right": 0.9, "bottom": 0.07, "top": 0.9,
                             "hspace": 0.12})
    ax_f, ax_m, ax_h = fig.subplots(3, 1, sharex=True)
    ax_f.plot(t, np.asarray(flow.force_x), label="X (thrust > 0)")
    ax_f.plot(t, np.asarray(flow.force_y), label="Y (lateral)")
    ax_f.set_ylabel(f"force on foil [{unit('X', whole_fin)}]")
    ax_f.axhline(0.0, color="0.6", lw=0.6)
    ax_f.legend(loc="upper right", fontsize="small")
    ax_m.plot(t, np.asarray(flow.moment), color="C2", label="M about pivot (CCW > 0)")
    ax_m.set_ylabel(f"moment [{unit('M', whole_fin)}]")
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


MERGE_FREE_CHORDS = 3.0
"""Vortices nearer the body than this many chords are never merged (the wake management's
``min_distance``, :class:`caudal.flow.wake.MergeSettings`)."""


def merged_vortices(snapshot: Any, chord: float) -> Any:
    """Mask of the vortices that stand for several merged ones: farther than
    :data:`MERGE_FREE_CHORDS` from the body and more than twice as strong as any vortex of the
    near wake, which holds single shed vortices only."""
    z = np.asarray(snapshot.vortex_z) / chord
    gamma = np.abs(np.asarray(snapshot.vortex_gamma))
    centre = complex(np.mean(np.asarray(snapshot.body_z))) / chord
    near = np.abs(z - centre) < MERGE_FREE_CHORDS
    if not near.any() or not (~near).any():
        return np.zeros(z.size, bool)
    return (~near) & (gamma > 2.0 * float(gamma[near].max()))


def _ring_merged(ax: Axes, snapshot: Any, chord: float) -> bool:
    """Black rings around the merged far-wake vortices; whether there are any."""
    mask = merged_vortices(snapshot, chord)
    if mask.any():
        z = np.asarray(snapshot.vortex_z)[mask] / chord
        ax.scatter(z.real, z.imag, s=60.0, facecolors="none", edgecolors="k", linewidths=0.8,
                   zorder=4)
    return bool(mask.any())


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
    case : caudal.config.Case, optional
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
    # the axes are about 7.7 in wide at equal aspect; title, labels and colour bar about 1.9 in
    height = float(np.clip(7.7 * (y_hi - y_lo) / (x_hi - x_lo) + 1.9, 2.8, 7.0))
    fig = figure(9.0, height)
    ax = fig.subplots()
    points, _ = _draw_wake(ax, snapshot, _gamma_norm([snapshot]), chord)
    rings = _ring_merged(ax, snapshot, chord)
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    _gamma_bar(fig, points, ax)
    if title is None:
        title = case_title(case) if case is not None else ""
        title = f"{title}\nwake at t = {snapshot.time:.4g} s".strip()
        if rings:
            title += ("; ringed: merged far-wake vortices, each standing for many shed ones "
                      "(wake management)")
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
    case : caudal.config.Case, optional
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
    fig = figure(9.0, height)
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
        Scheme -> actuator power [W/m] (Eq. 28), the whole fin's [W] with ``whole_fin``.
    tuning : dict
        Scheme -> power of the compliance-tuning mechanism [W/m or W] (variable, optimal).
    saved : dict
        Scheme -> saved fraction against the rigid drive [-] (NaN if undefined).
    compliance_opt : float
        C_op (Eq. 36) [m/(N/m) or rad/(N m/m); m/N or rad/(N m) with ``whole_fin``].
    feasible : bool
        Whether C_op lies within the compliance bounds.
    whole_fin : bool
        The design is the whole fin's (a run with a span): the labels' units follow.
    """

    joint: str
    phase: Any
    actuator: dict[str, Any]
    tuning: dict[str, Any]
    saved: dict[str, float]
    compliance_opt: float
    feasible: bool
    whole_fin: bool = False

    @classmethod
    def from_design(cls, joint: str, design: Any) -> JointPower:
        """From a :class:`caudal.drive.JointDesign`."""
        phase = (np.asarray(design.time_mid) - design.time[0]) / design.period
        schemes = {name: design.scheme(name) for name in _SCHEME_STYLE}
        return cls(joint, phase, {n: np.asarray(e.actuator_power) for n, e in schemes.items()},
                   {n: np.asarray(schemes[n].tuning_power) for n in _TUNED
                    if np.size(schemes[n].tuning_power) == np.size(phase)},
                   {n: float(e.saved_fraction) for n, e in schemes.items()},
                   float(design.compliance_opt), bool(design.feasible),
                   bool(design.whole_fin))

    @classmethod
    def from_files(cls, joint: str, cycle: dict[str, Any], design: dict[str, Any],
                   period: float, whole_fin: bool = False) -> JointPower:
        """From the columns of ``cycle.csv`` and the joint's table in ``summary.json``
        (``whole_fin``: the summary's, :func:`caudal.quantities.whole_fin_of`)."""
        phase = np.asarray(cycle["t"][0]) / period
        actuator = {n: cycle[f"{joint}_{n}_power"][0] for n in _SCHEME_STYLE}
        tuning = {n: cycle[f"{joint}_{n}_tuning_power"][0] for n in _TUNED
                  if f"{joint}_{n}_tuning_power" in cycle}
        saved = {n: float("nan") if design[n]["saved_fraction"] is None
                 else float(design[n]["saved_fraction"]) for n in _SCHEME_STYLE}
        return cls(joint, phase, actuator, tuning, saved, float(design["compliance_opt"]),
                   bool(design["feasible"]), whole_fin)


def saving_text(saved: float) -> str:
    """``saves 3.2 %``, ``costs 12.1 % more`` or ``saving undefined``: never a negative saving."""
    if not math.isfinite(saved):
        return "saving undefined"
    if saved < 0:
        return f"costs {-100 * saved:.1f} % more"
    return f"saves {100 * saved:.1f} %"


_JOINT_NAME = {"lateral": "sway (lateral) joint", "rotational": "yaw (rotational) joint"}
_SCHEME_NAME = {"rigid": "rigid", "constant": "constant spring", "variable": "paper's law",
                "optimal": "optimal schedule"}


def _draw_joint_power(ax: Axes, curves: JointPower) -> None:
    from caudal.quantities import unit

    for scheme, style in _SCHEME_STYLE.items():
        power = np.asarray(curves.actuator[scheme])
        name = _SCHEME_NAME[scheme]
        label = ("rigid (the reference)" if scheme == "rigid"
                 else f"{name}: {saving_text(curves.saved[scheme])}")
        if scheme in curves.tuning:  # what the drive pays: actuator and tuner together
            ax.plot(curves.phase, power, color=style["color"], linestyle=":", linewidth=0.9,
                    zorder=2, label=f"{name}: its actuator's share")
            power = power + np.asarray(curves.tuning[scheme])
            label = f"{name} with its tuner: {saving_text(curves.saved[scheme])}"
        ax.plot(curves.phase, power, label=label, **style)
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.set_xlabel("t / T [-]")
    ax.set_ylabel(f"drive power [{unit(f'{curves.joint}_rigid_power', curves.whole_fin)}]")
    c_unit = unit(f"{curves.joint}.compliance_opt", curves.whole_fin)
    ax.set_title(f"{_JOINT_NAME[curves.joint]}\nC_op = {curves.compliance_opt:.3g} {c_unit} "
                 f"({'feasible' if curves.feasible else 'infeasible: no positive spring'})",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1,
              frameon=False)
    ax.grid(True, lw=0.4, alpha=0.4)


def actuator_power_figure(joints: Sequence[JointPower], title: str = "") -> Figure:
    """Drive power over one cycle, one panel per joint (see :func:`plot_actuator_power`); the
    legends sit under their panels and the layout is fitted to them (no blank band)."""
    fig = figure(10.0, 5.6)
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




def battery_power_figure(traces: Sequence[tuple[str, Any, Any, Any, str, float, float]],
                         title: str = "") -> Figure:
    """Battery power over one cycle of each joint for its rigid and its recommended drive.

    Parameters
    ----------
    traces : sequence of (joint, t / T, rigid power [W], best power [W], best scheme, rigid
        mean [W], best mean [W])
        One per joint with a motor (:meth:`caudal.drive.JointDesign.battery_power`).
    """
    fig = figure(10.0, 4.4)
    axes = np.atleast_1d(fig.subplots(1, max(1, len(traces))))
    for ax, (joint, phase, rigid, best, scheme, rigid_mean, best_mean) in zip(
            axes, traces, strict=False):
        ax.plot(phase, rigid, color="k", lw=1.6, label=f"rigid: mean {rigid_mean:.3g} W")
        if scheme != "rigid":
            ax.plot(phase, best, color="C1", lw=1.6,
                    label=f"recommended, {scheme}: mean {best_mean:.3g} W")
        ax.axhline(0.0, color="0.6", linewidth=0.8)
        ax.set_xlabel("t / T [-]")
        ax.set_ylabel("battery power [W]")
        ax.set_title(f"{_JOINT_NAME[joint]}: what its motor takes from the battery", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(True, lw=0.4, alpha=0.4)
    if title:
        fig.suptitle(title, fontsize=9)
    return fig


def plot_battery_power(result: Any) -> Figure | None:
    """:func:`battery_power_figure` of a run's joints that have a motor (None if none has)."""
    traces = []
    for joint in ("lateral", "rotational"):
        design = getattr(result, joint, None)
        if design is None or design.motor is None or design.electrical is None:
            continue
        t, rigid = design.battery_power("rigid")
        best = design.best.scheme
        _, chosen = design.battery_power(best)
        phase = (np.asarray(t) - design.time[0]) / design.period
        traces.append((joint, phase, rigid, chosen, best,
                       design.electrical["rigid"].energy.energy / design.period,
                       design.electrical[best].energy.energy / design.period))
    return battery_power_figure(traces, case_title(result.case)) if traces else None
