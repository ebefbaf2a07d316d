"""Alternative readings of the founding paper's Section 3, evaluated on caudal's own loads.

Where caudal's results contradict a claim of the paper, these functions test the plausible
readings of the paper that could explain the difference, without re-running the flow: every
reading is a post-process of one simulated load history (the flow depends on the motion only).

Readings (see ``docs/energy.md`` and the study report):

- ``baseline``: caudal's model: ``F_a = F_i - Y`` (Eq. 20 with Y the load *on* the foil), the
  paper's mass and inertia per unit span, a tuning mechanism that cannot regenerate.
- ``free_tuning``: the same, but the compliance-tuning mechanism costs nothing (the paper counts
  Eq. 40's P_sl but never charges it).
- ``load_sign``: Eq. 20 read with Y (and M) as loads exerted *by* the foil on the water,
  ``F_a = F_i + Y``.
- ``mass xN``: foil mass and inertia multiplied by N (the paper's values are per unit span of a
  1 m span; a shorter or denser fin, or added payload, has more inertia per unit span).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from caudal.drive import JointDesign, SeriesDesign, actuator_load, design_series
from caudal.drive.harmonics import cycle_window

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LoadHistory:
    """What the readings need from one simulation: last whole cycles of motion and loads.

    Attributes (arrays over the same samples): ``time`` [s], ``heave`` h [m], ``pitch`` theta
    [rad], ``force_y`` Y [N/m], ``moment`` M [N m/m], ``inertial_force`` F_i [N/m],
    ``inertial_moment`` M_i [N m/m]; ``period`` [s].
    """

    time: FloatArray
    heave: FloatArray
    pitch: FloatArray
    force_y: FloatArray
    moment: FloatArray
    inertial_force: FloatArray
    inertial_moment: FloatArray
    period: float

    @classmethod
    def from_columns(cls, columns: Mapping[str, FloatArray], period: float) -> LoadHistory:
        """From time-series columns (``t, h, theta, Y, M, F_i, M_i``), keeping the last cycle."""
        win = cycle_window(columns["t"], period, 1)
        a = [win.values(columns[k]) for k in ("h", "theta", "Y", "M", "F_i", "M_i")]
        return cls(win.time, a[0], a[1], a[2], a[3], a[4], a[5], period)


def _designs(hist: LoadHistory, *, mass_factor: float = 1.0, load_sign: float = -1.0,
             tuning_cost: str = "stored_energy") -> tuple[SeriesDesign, SeriesDesign]:
    """Both joints' series schemes (all a reading reports: no parallel spring is read)."""
    # Eqs. (20)-(21), F_a = F_i - Y; the "load_sign" reading flips the sign of Y (and M)
    fa = actuator_load(mass_factor * hist.inertial_force, -load_sign * hist.force_y)
    ma = actuator_load(mass_factor * hist.inertial_moment, -load_sign * hist.moment)
    lat = design_series(hist.time, hist.heave, fa, dof="lateral", tuning_cost=tuning_cost,
                        period=hist.period)
    rot = design_series(hist.time, hist.pitch, ma, dof="rotational", tuning_cost=tuning_cost,
                        period=hist.period)
    return lat, rot


READINGS: dict[str, dict[str, float | str]] = {
    "baseline": {},
    "free_tuning": {"tuning_cost": "free"},
    "load_sign": {"load_sign": 1.0},
}


def joint_numbers(design: JointDesign | SeriesDesign) -> dict[str, float]:
    """The numbers a reading reports for one joint (its series schemes only)."""
    return {
        "compliance_opt": float(design.compliance_opt),
        "feasible": float(design.feasible),
        "savable": float(design.savable_fraction),
        "constant": float(design.constant.saved_fraction),
        "variable": float(design.variable.saved_fraction),
        "optimal": float(design.optimal.saved_fraction),
        "negative_asked": float(design.law.fraction_negative),
        "rigid_positive": float(design.rigid.positive_work),
    }


def evaluate_readings(hist: LoadHistory) -> dict[str, dict[str, dict[str, float]]]:
    """``{reading: {"lateral": numbers, "rotational": numbers}}`` for the named readings."""
    out = {}
    for name, kw in READINGS.items():
        lat, rot = _designs(hist, **kw)  # type: ignore[arg-type]
        out[name] = {"lateral": joint_numbers(lat), "rotational": joint_numbers(rot)}
    return out


def mass_study(hist: LoadHistory, factors: tuple[float, ...],
               baseline: Mapping[str, Mapping[str, float]] | None = None
               ) -> dict[float, dict[str, float]]:
    """Lateral and rotational spring results when mass and inertia are scaled by each factor.

    ``baseline``: the ``"baseline"`` reading of :func:`evaluate_readings` of the same
    ``hist``, if already evaluated: the factor 1 is that reading, and is not designed again.
    """
    out = {}
    for s in factors:
        if s == 1.0 and baseline is not None:
            lat_n, rot_n = dict(baseline["lateral"]), dict(baseline["rotational"])
        else:
            lat, rot = _designs(hist, mass_factor=s)
            lat_n, rot_n = joint_numbers(lat), joint_numbers(rot)
        out[s] = {**{f"lateral_{k}": v for k, v in lat_n.items()},
                  **{f"rotational_{k}": v for k, v in rot_n.items()}}
    return out


def lateral_stiffness(hist: LoadHistory) -> tuple[float, float]:
    """In-phase parts [N/m per m] of the lateral loads' first harmonic against the sway.

    Returns ``(k_hydro, m_w2)``: the stiffness ``-Re(Y1/h1)`` with which the water resists the
    sway and the foil's inertial term ``-Re(F_i1/h1)`` (= m w^2).  A positive constant spring
    exists only if ``m_w2 > k_hydro`` (the drive then sees a mass-like load, Eq. 36).
    """
    win = cycle_window(hist.time, hist.period, 1)

    def first(v: FloatArray) -> complex:
        return complex(win.harmonics(v).complex_amplitude[1])

    h1 = first(hist.heave)
    k_hydro = -np.real(first(hist.force_y) / h1)
    m_w2 = -np.real(first(hist.inertial_force) / h1)
    return float(k_hydro), float(m_w2)
