"""Energy accounting of one joint over one cycle, per unit span [J/m].

A cycle is discretised at nodes ``t_0 < ... < t_n = t_0 + T`` (closed: the signals at node n
equal those at node 0). Between nodes the displacement x, the load F and the spring deflection
d are linear, and every work is the exact integral of that piecewise-linear model:

* actuator work on interval j: ``W_j = Fbar_j (dx_j + dd_j)`` (integral of Eq. 28,
  ``F d(x + d)``), with ``Fbar_j`` the interval mean and ``dx_j``, ``dd_j`` increments;
* tuning work (stored-energy model, see :mod:`caudal.drive.actuator`):
  ``S_j = (F_{j+1} d_j - F_j d_{j+1}) / 2``, the change of stored energy ``F d / 2`` minus the
  work ``Fbar_j dd_j`` that entered the spring through its ends;
* work done on the foil: ``sum_j Fbar_j dx_j``.

Hence ``sum W_j + sum S_j = work on the foil`` exactly (to round-off) for any periodic d, and a
constant compliance (d = C F) changes neither the net actuator work nor the tuning work (zero).

A parallel spring of stiffness k (from the body to the foil, force ``-k x`` on the foil) changes
the actuator's load to ``G = F + k x`` and leaves its motion alone. With k varying, its tuning
mechanism delivers ``Q_j = x_j x_{j+1} (k_{j+1} - k_j) / 2`` on interval j (the change of the
stored energy ``k x^2 / 2`` at fixed x, see :mod:`caudal.drive.parallel`), and the balance
``sum W_j + sum S_j + sum Q_j = work on the foil`` still holds exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
TuningCost = Literal["free", "stored_energy"]
TUNING_COSTS: tuple[str, ...] = ("free", "stored_energy")


def interval_works(
    displacement: ArrayLike, load: ArrayLike, deflection: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Actuator and tuning work on each interval of a closed cycle grid [J/m].

    Parameters
    ----------
    displacement : array_like, shape (n+1,)
        Joint displacement at the nodes [m or rad].
    load : array_like, shape (n+1,)
        Actuator load (= spring force) at the nodes [N/m or N m/m].
    deflection : array_like, shape (n+1,)
        Spring deflection d = C F at the nodes [m or rad].

    Returns
    -------
    actuator : ndarray, shape (n,)
        ``W_j = Fbar_j (dx_j + dd_j)`` [J/m] (Eq. 28 integrated over the interval).
    tuning : ndarray, shape (n,)
        ``S_j = (F_{j+1} d_j - F_j d_{j+1}) / 2`` [J/m] (stored-energy model).
    """
    x, f, d = (np.asarray(a, float) for a in (displacement, load, deflection))
    f_mean = 0.5 * (f[1:] + f[:-1])
    actuator = f_mean * (np.diff(x) + np.diff(d))  # Eq. (28)
    tuning = 0.5 * (f[1:] * d[:-1] - f[:-1] * d[1:])
    return actuator, tuning


def parallel_tuning_works(displacement: ArrayLike, stiffness: ArrayLike) -> FloatArray:
    """Work of a parallel spring's tuning mechanism on each interval, ``x_j x_{j+1} dk_j / 2``.

    Parameters
    ----------
    displacement : array_like, shape (n+1,)
        Joint displacement at the nodes [m or rad].
    stiffness : array_like, shape (n+1,)
        Parallel stiffness at the nodes [N/m per m or N m/rad per m].

    Returns
    -------
    ndarray, shape (n,)
        ``Q_j = (k_{j+1} x_{j+1}^2 - k_j x_j^2) / 2 - (kx)bar_j dx_j`` [J/m]: the change of the
        stored energy ``k x^2 / 2`` minus the work the foil's motion did on the spring.
    """
    x, k = np.asarray(displacement, float), np.asarray(stiffness, float)
    return 0.5 * x[:-1] * x[1:] * np.diff(k)


def min_positive_affine(
    a: ArrayLike, b: ArrayLike, lower: float, upper: float, prefer: float
) -> float:
    """Minimiser over ``p`` in [lower, upper] of ``sum_j max(a_j + p b_j, 0)``.

    Parameters
    ----------
    a, b : array_like, shape (n,)
        Interval works at p = 0 [J/m] and their slopes in p.
    lower, upper : float
        Bounds of p (either may be infinite, not both on the same side).
    prefer : float
        Among equally good values the one closest to ``prefer`` is returned.

    Returns
    -------
    float

    Notes
    -----
    The objective is convex and piecewise linear in p, so its global minimum lies at a finite
    bound or a breakpoint ``-a_j / b_j``; all are evaluated (exact, no iteration).
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        breaks = -a / b
    inside = breaks[np.isfinite(breaks) & (breaks >= lower) & (breaks <= upper)]
    ends = [e for e in (lower, upper) if np.isfinite(e)]
    candidates = np.concatenate([inside, ends, [float(np.clip(prefer, lower, upper))]])
    values = np.concatenate(
        [
            np.maximum(a[None, :] + chunk[:, None] * b[None, :], 0.0).sum(axis=1)
            for chunk in np.array_split(candidates, max(1, candidates.size // 256))
        ]
    )
    best = values.min()
    tied = candidates[values <= best + 1e-12 * max(abs(best), float(np.sum(np.abs(a))))]
    return float(np.clip(prefer, tied.min(), tied.max()))


def foil_work(displacement: ArrayLike, load: ArrayLike) -> float:
    """Work done by the actuator load on the foil over the cycle, ``sum Fbar_j dx_j`` [J/m].

    Parameters
    ----------
    displacement : array_like, shape (n+1,)
        Joint displacement at the nodes [m or rad].
    load : array_like, shape (n+1,)
        Actuator load at the nodes [N/m or N m/m].

    Returns
    -------
    float
        Work per cycle per unit span [J/m]; equals the rigid drive's net work.
    """
    x, f = np.asarray(displacement, float), np.asarray(load, float)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))


def savable_fraction(positive_work: float, negative_work: float) -> float:
    """The paper's savable energy of a rigid drive, ``2 |W-| / (W+ + |W-|)`` [-] (Fig. 4).

    Parameters
    ----------
    positive_work : float
        Positive actuator work per cycle W+ [J/m].
    negative_work : float
        Negative actuator work per cycle W- <= 0 [J/m].

    Returns
    -------
    float
        The fraction (nan when no work is done). It is the saving available to a drive that
        pays for negative work as for positive work, whose cost falls from W+ + |W-| to the net
        work W+ - |W-|; a drive that merely cannot regenerate can save at most |W-| / W+.
    """
    total = positive_work + abs(negative_work)
    return 2.0 * abs(negative_work) / total if total > 0.0 else float("nan")


@dataclass(frozen=True, eq=False)
class SchemeEnergy:
    """Work per cycle per unit span of one drive scheme, and its signals over the cycle.

    Attributes
    ----------
    positive_work, negative_work, net_work : float
        Sums of the positive and negative interval works of the actuator, and their sum [J/m].
    tuning_work : float
        Net work of the compliance-tuning mechanism, stored-energy model [J/m]; zero for a
        constant spring. ``net_work + tuning_work`` is the work done on the foil.
    saved_fraction : float
        ``1 - cost / W+_rigid`` [-] for a drive that cannot regenerate: cost = positive actuator
        work (+ positive tuning work when ``tuning_cost = "stored_energy"``).
    tuning_positive_work : float
        Positive part of the tuning work [J/m].
    saved_fraction_absolute : float
        Same, for a drive that pays for negative work as for positive work [-].
    saved_fraction_regenerative : float
        Same, for an ideal regenerative drive, whose cost is the net work [-]; zero under the
        stored-energy tuning model (springs then save nothing).
    deflection, compliance : ndarray, shape (n+1,)
        Spring deflection d [m or rad] and compliance d / F at the cycle nodes (inf where
        F = 0 and d != 0, nan where both vanish).
    actuator_power, tuning_power : ndarray, shape (n,)
        Interval-mean actuator and tuning powers [W/m], at the interval midpoints.
    load : ndarray, shape (n+1,)
        Actuator load at the nodes [N/m or N m/m]: ``F`` for series schemes, ``F + k x`` with a
        parallel spring.
    stiffness : ndarray, shape (n+1,)
        Parallel stiffness at the nodes [N/m per m or N m/rad per m]; zeros without one.
    rms_load : float
        Root mean square of the actuator load over the cycle [N/m or N m/m] (trapezoid); the
        copper loss of a motor follows its square.
    cost : float
        Charged cost per cycle [J/m] for a drive that cannot regenerate: positive actuator work
        (+ positive tuning work when ``tuning_cost = "stored_energy"``).
    """

    positive_work: float
    negative_work: float
    net_work: float
    tuning_work: float
    saved_fraction: float
    tuning_positive_work: float = 0.0
    saved_fraction_absolute: float = 0.0
    saved_fraction_regenerative: float = 0.0
    deflection: FloatArray = field(default_factory=lambda: np.zeros(0))
    compliance: FloatArray = field(default_factory=lambda: np.zeros(0))
    actuator_power: FloatArray = field(default_factory=lambda: np.zeros(0))
    tuning_power: FloatArray = field(default_factory=lambda: np.zeros(0))
    load: FloatArray = field(default_factory=lambda: np.zeros(0))
    stiffness: FloatArray = field(default_factory=lambda: np.zeros(0))
    rms_load: float = 0.0
    cost: float = 0.0

    def to_dict(self) -> dict[str, float | None]:
        """JSON-able dict with the keys of the ``caudal spring --json`` output per scheme."""
        keys = ("positive_work", "negative_work", "net_work", "tuning_work", "saved_fraction",
                "rms_load")
        return {key: _json_float(getattr(self, key)) for key in keys}


def _json_float(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def _costs(
    actuator: FloatArray, tuning: FloatArray, tuning_cost: str
) -> tuple[float, float, float]:
    """(non-regenerating, absolute, regenerative) cost of one scheme [J/m]."""
    counted = tuning if tuning_cost == "stored_energy" else np.zeros_like(tuning)
    plain = float(np.sum(np.maximum(actuator, 0.0)) + np.sum(np.maximum(counted, 0.0)))
    absolute = float(np.sum(np.abs(actuator)) + np.sum(np.abs(counted)))
    regenerative = float(np.sum(actuator) + np.sum(counted))
    return plain, absolute, regenerative


def _saved(cost: float, reference: float) -> float:
    return 1.0 - cost / reference if reference > 0.0 else float("nan")


def rms(time: ArrayLike, signal: ArrayLike) -> float:
    """Root mean square of a signal over a closed cycle grid (trapezoid rule).

    Parameters
    ----------
    time : array_like, shape (n+1,)
        Cycle nodes [s].
    signal : array_like, shape (n+1,)
        Values at the nodes, last = first.

    Returns
    -------
    float
        In the signal's unit.
    """
    t, s = np.asarray(time, float), np.asarray(signal, float)
    span = float(t[-1] - t[0])
    return float(np.sqrt(np.trapezoid(s**2, t) / span)) if span > 0 else float("nan")


def scheme_energy(
    time: ArrayLike,
    displacement: ArrayLike,
    load: ArrayLike,
    deflection: ArrayLike,
    *,
    tuning_cost: str = "free",
    stiffness: ArrayLike | None = None,
) -> SchemeEnergy:
    """Energy accounting of a drive scheme given its spring deflection over a closed cycle.

    Parameters
    ----------
    time : array_like, shape (n+1,)
        Cycle nodes [s], last = first + period.
    displacement : array_like, shape (n+1,)
        Joint displacement [m or rad], last = first.
    load : array_like, shape (n+1,)
        Actuator load [N/m or N m/m], last = first.
    deflection : array_like, shape (n+1,)
        Series spring deflection d = C G [m or rad], last = first; zeros without one.
    tuning_cost : {"free", "stored_energy"}, optional
        Whether the tuning mechanisms' positive work is charged in the cost.
    stiffness : array_like, shape (n+1,), optional
        Parallel stiffness k at the nodes [N/m per m or N m/rad per m]; the actuator load is
        then ``G = F + k x`` and ``deflection`` is that of a series spring carrying G.

    Returns
    -------
    SchemeEnergy
        All works per cycle [J/m]; saved fractions relative to the rigid drive of the same
        displacement and load under each accounting.
    """
    t, x, f, d = (np.asarray(a, float) for a in (time, displacement, load, deflection))
    if tuning_cost not in TUNING_COSTS:
        raise ValueError(f"tuning_cost must be one of {TUNING_COSTS}, got {tuning_cost!r}")
    k = np.zeros_like(x) if stiffness is None else np.broadcast_to(
        np.asarray(stiffness, float), x.shape).copy()
    g = f + k * x  # actuator load with the parallel spring beside it
    actuator, tuning = interval_works(x, g, d)
    tuning = tuning + parallel_tuning_works(x, k)
    rigid_actuator, rigid_tuning = interval_works(x, f, np.zeros_like(d))
    cost = _costs(actuator, tuning, tuning_cost)
    reference = _costs(rigid_actuator, rigid_tuning, tuning_cost)
    dt = np.diff(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        compliance = d / g
    return SchemeEnergy(
        positive_work=float(np.sum(np.maximum(actuator, 0.0))),
        negative_work=float(np.sum(np.minimum(actuator, 0.0))),
        net_work=float(np.sum(actuator)),
        tuning_work=float(np.sum(tuning)),
        saved_fraction=_saved(cost[0], reference[0]),
        tuning_positive_work=float(np.sum(np.maximum(tuning, 0.0))),
        saved_fraction_absolute=_saved(cost[1], reference[1]),
        saved_fraction_regenerative=_saved(cost[2], reference[2]),
        deflection=d,
        compliance=np.where((g == 0.0) & (d != 0.0), np.inf, compliance),
        actuator_power=actuator / dt,
        tuning_power=tuning / dt,
        load=g,
        stiffness=k,
        rms_load=rms(t, g),
        cost=cost[0],
    )
