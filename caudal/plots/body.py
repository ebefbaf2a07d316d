"""The free-swimming body's path and heading over its last cycle (``body_path.png``).

Drawn from the run's time-series columns alone (``t``, ``body_x``, ``body_y``,
``body_heading``: :meth:`caudal.simulation.CaseResult.timeseries`, or ``timeseries.csv``), so
that the figure shows what the files hold; nothing is computed again.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from caudal.plots.common import figure

__all__ = ["BODY_COLUMNS", "BodyCycle", "body_cycle", "plot_body_path"]

BODY_COLUMNS = ("t", "body_x", "body_y", "body_heading")
"""The time-series columns the figure reads."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BodyCycle:
    """The last cycle of the body's motion, as the figure draws it.

    Attributes
    ----------
    time : ndarray
        t [s] over the last closed cycle (its first and last samples a period apart).
    forward : ndarray
        ``body_x - U (t - t_0)`` [m]: the forward position in the frame moving at the cycle's
        mean forward speed ``U``, from the cycle's start.
    lateral : ndarray
        ``body_y`` [m] less its value at the cycle's start.
    heading : ndarray
        ``body_heading`` [rad].
    speed : float
        U [m/s]: the forward distance the cycle covers over its duration.
    """

    time: FloatArray
    forward: FloatArray
    lateral: FloatArray
    heading: FloatArray
    speed: float


def body_cycle(series: Mapping[str, Any], period: float) -> BodyCycle:
    """The last closed cycle of the time-series columns ``series`` (name -> values, or
    name -> (values, unit)) of a run of period ``period`` [s].

    Raises
    ------
    ValueError
        A column of :data:`BODY_COLUMNS` missing (not a free-swimming run), or less than a
        period of samples.
    """
    missing = [n for n in BODY_COLUMNS if n not in series]
    if missing:
        raise ValueError(f"no free-swimming body in the time series (missing {missing})")

    def column(name: str) -> FloatArray:
        value = series[name]
        return np.asarray(value[0] if isinstance(value, tuple) else value, dtype=float)

    t = column("t")
    if t.size < 3 or t[-1] - t[0] < period * (1 - 1e-9):
        raise ValueError(f"the time series spans {t[-1] - t[0]:.4g} s, less than the period "
                         f"{period:.4g} s")
    dt = float(t[1] - t[0])
    win = t >= t[-1] - period - 0.5 * dt
    tw, x, y = t[win], column("body_x")[win], column("body_y")[win]
    speed = float((x[-1] - x[0]) / (tw[-1] - tw[0]))
    return BodyCycle(tw, x - x[0] - speed * (tw - tw[0]), y - y[0], column("body_heading")[win],
                     speed)


def plot_body_path(series: Mapping[str, Any], period: float, title: str = "") -> Figure:
    """The body's path in the frame moving at its mean speed, and its heading, over the last
    cycle (:func:`body_cycle`); axis labels and units from :mod:`caudal.quantities`.

    Parameters
    ----------
    series : mapping
        Time-series columns with ``t`` [s], ``body_x``, ``body_y`` [m], ``body_heading``
        [rad].
    period : float
        The beat's period T [s].
    title : str
        The figure's title (the case's, :func:`caudal.plots.case_title`).
    """
    from caudal.quantities import long_name, unit

    cyc = body_cycle(series, period)
    fig = figure(8.0, 7.0, {"left": 0.13, "right": 0.95, "bottom": 0.08, "top": 0.86,
                             "hspace": 0.5})
    ax_p, ax_h = fig.subplots(2, 1)
    ax_p.plot(cyc.forward, cyc.lateral, color="C0")
    ax_p.plot(cyc.forward[:1], cyc.lateral[:1], "o", color="C0", label="start of the cycle")
    ax_p.set_xlabel(f"x - U t [{unit('body_x')}]: forward, in the frame moving at U = "
                    f"{cyc.speed:.4g} {unit('free_swimming.mean_speed')}", labelpad=14)
    ax_p.set_ylabel(f"y [{unit('body_y')}]")
    ax_p.set_title(f"path of the {long_name('body_x').split(',')[0]}", fontsize="medium")
    ax_p.legend(loc="upper right", fontsize="small")
    ax_h.plot((cyc.time - cyc.time[0]) / period, cyc.heading, color="C1")
    ax_h.set_xlabel("t / T over the last cycle [-]")
    ax_h.set_ylabel(f"heading psi [{unit('body_heading')}]")
    ax_h.set_title(long_name("body_heading"), fontsize="medium")
    for ax in (ax_p, ax_h):
        ax.grid(True, lw=0.4, alpha=0.5)
    for ax, axis in ((ax_p, "both"), (ax_h, "y")):
        ax.ticklabel_format(axis=axis, style="sci", scilimits=(-2, 3))
    heading = "free-swimming body over its last cycle"
    fig.suptitle(f"{heading}\n{title}" if title else heading, fontsize="medium")
    return fig
