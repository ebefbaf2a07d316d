"""Parallel and series-parallel schemes of one joint, their battery energy, and the best drive.

:func:`caudal.drive.design_joint` designs the series schemes (rigid, constant, variable,
optimal) and calls :func:`parallel_schemes` for the rest, and :func:`electrical_schemes` and
:func:`best_drive` when a motor is given. Scheme names:

========================== ============================================== ================
name                       spring(s)                                      designed by
========================== ============================================== ================
rigid                      none                                           -
constant                   constant series compliance C                   exact
variable                   series compliance by the paper's law           Eqs. 37-40
optimal                    series compliance schedule                     linear programme
parallel                   constant parallel stiffness k                  exact
parallel_variable          parallel stiffness schedule                    linear programme
series_parallel            constant k and constant C                      search
series_parallel_variable   best of constant k + series schedule, and the  linear programmes
                           three schemes above it
========================== ============================================== ================

Mechanical designs minimise the charged cost (positive actuator work, plus positive tuning work
under ``tuning_cost = "stored_energy"``); see docs/energy.md.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from caudal.drive.energy import SchemeEnergy, scheme_energy
from caudal.drive.motor.model import Motor
from caudal.drive.optimal import optimal_schedule
from caudal.drive.parallel import (
    SeriesParallel,
    best_constant_stiffness,
    best_series_parallel,
    least_squares_stiffness,
    optimal_stiffness_schedule,
)
from caudal.drive.search import CycleGrid, ElectricalDesign, optimise_constant, price_schedule

FloatArray = NDArray[np.float64]
SERIES_SCHEMES = ("rigid", "constant", "variable", "optimal")
PARALLEL_SCHEMES = ("parallel", "parallel_variable", "series_parallel", "series_parallel_variable")
SCHEMES = SERIES_SCHEMES + PARALLEL_SCHEMES
SPECIAL_CASES = {"constant": ("rigid",), "optimal": ("constant",), "parallel": ("rigid",),
                 "parallel_variable": ("parallel",), "series_parallel": ("constant", "parallel"),
                 "series_parallel_variable": ("series_parallel", "parallel_variable", "optimal")}
"""Scheme -> the schemes it holds as special cases, so that it never costs more than they do
(with the default bounds; the paper's law, ``variable``, is a law and not an optimum)."""
COMPLEXITY = {"rigid": 0, "constant": 1, "parallel": 1, "series_parallel": 2, "variable": 3,
              "optimal": 3, "parallel_variable": 3, "series_parallel_variable": 4}
"""Order of complexity of the schemes' mechanisms, simplest 0: no spring; one constant spring
(series or parallel); two constant springs; one scheduled spring (its tuning mechanism is a
second, powered and controlled drive); a constant and a scheduled spring together."""
SIMPLER_FIRST = ("rigid", "constant", "parallel", "series_parallel", "variable", "optimal",
                 "parallel_variable", "series_parallel_variable")
"""The schemes by :data:`COMPLEXITY`, and within a level in this order: the order in which ties
are broken when the recommended drive is chosen."""
MIN_SAVING = 0.01
"""Default least saving [-] for which a more complex mechanism is recommended over a simpler
one (:func:`best_drive`)."""


@dataclass(frozen=True, eq=False)
class ParallelDesign:
    """Parallel springs of one joint.

    Attributes
    ----------
    stiffness_opt : float
        Constant stiffness with the least positive work, unbounded [N/m per m or N m/rad per m];
        negative means a negative-stiffness mechanism would be needed.
    stiffness_rms : float
        Constant stiffness with the least mean squared actuator load, unbounded.
    stiffness_constant : float
        Best constant stiffness within ``[stiffness_min, stiffness_max]``, used by ``parallel``.
    stiffness_min, stiffness_max : float
        Bounds (default 0 and inf: ordinary springs only).
    feasible : bool
        ``stiffness_min <= stiffness_opt <= stiffness_max``.
    series_parallel : SeriesParallel
        Constant (k, C) of ``series_parallel``.
    parallel, parallel_variable, series_parallel_energy, series_parallel_variable : SchemeEnergy
        The four schemes' energies and signals.
    """

    stiffness_opt: float
    stiffness_rms: float
    stiffness_constant: float
    stiffness_min: float
    stiffness_max: float
    feasible: bool
    series_parallel: SeriesParallel
    parallel: SchemeEnergy
    parallel_variable: SchemeEnergy
    series_parallel_energy: SchemeEnergy
    series_parallel_variable: SchemeEnergy

    def scheme(self, name: str) -> SchemeEnergy:
        """Energy of the parallel scheme called ``name``."""
        table = {"parallel": self.parallel, "parallel_variable": self.parallel_variable,
                 "series_parallel": self.series_parallel_energy,
                 "series_parallel_variable": self.series_parallel_variable}
        return table[name]


def parallel_schemes(
    time: FloatArray,
    displacement: FloatArray,
    load: FloatArray,
    *,
    stiffness_bounds: tuple[float, float],
    compliance_bounds: tuple[float, float],
    tuning_cost: str,
    series_optimal: SchemeEnergy,
) -> ParallelDesign:
    """Design the parallel and series-parallel schemes on a closed cycle grid.

    Parameters
    ----------
    time, displacement, load : ndarray, shape (n+1,)
        Closed cycle grid [s], joint displacement [m or rad], rigid-drive load [N/m or N m/m].
    stiffness_bounds, compliance_bounds : tuple of float
        Bounds on k [N/m per m or N m/rad per m] and C [m/(N/m) or rad/(N m/m)].
    tuning_cost : {"free", "stored_energy"}
    series_optimal : SchemeEnergy
        The series linear-programme optimum (a special case of ``series_parallel_variable``).

    Returns
    -------
    ParallelDesign
    """
    t, x, f = time, displacement, load
    k_lo, k_hi = stiffness_bounds
    k_opt = best_constant_stiffness(x, f, lower=-np.inf, upper=np.inf)
    k_best = best_constant_stiffness(x, f, lower=k_lo, upper=k_hi)
    lp_k = optimal_stiffness_schedule(x, f, stiffness_min=k_lo, stiffness_max=k_hi,
                                      tuning_cost=tuning_cost)
    both = best_series_parallel(x, f, stiffness_bounds=stiffness_bounds,
                                compliance_bounds=compliance_bounds, candidates=(0.0, k_best))

    def energy(d: FloatArray | float, k: FloatArray | float) -> SchemeEnergy:
        d_arr = np.broadcast_to(np.asarray(d, float), x.shape)
        return scheme_energy(t, x, f, d_arr, tuning_cost=tuning_cost,
                             stiffness=np.broadcast_to(np.asarray(k, float), x.shape))

    g_both = f + both.stiffness * x
    sp = energy(both.compliance * g_both, both.stiffness)
    pv = energy(0.0, lp_k.stiffness)
    family = [sp, pv, series_optimal]
    if both.stiffness != 0.0:  # with k = 0 this schedule is series_optimal itself
        lp_d = optimal_schedule(x, g_both, compliance_min=compliance_bounds[0],
                                compliance_max=compliance_bounds[1], tuning_cost=tuning_cost)
        family.append(energy(lp_d.deflection, both.stiffness))
    spv = min(family, key=lambda e: e.cost)
    return ParallelDesign(
        stiffness_opt=k_opt,
        stiffness_rms=least_squares_stiffness(t, x, f),
        stiffness_constant=k_best,
        stiffness_min=k_lo,
        stiffness_max=k_hi,
        feasible=bool(k_lo <= k_opt <= k_hi),
        series_parallel=both,
        parallel=energy(0.0, k_best),
        parallel_variable=pv,
        series_parallel_energy=sp,
        series_parallel_variable=spv,
    )


def _spans(grid: CycleGrid, stiffness_bounds: tuple[float, float],
           compliance_bounds: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Finite search ranges of k and C, three times the load's own stiffness scale."""
    x_max = max(float(np.max(np.abs(grid.displacement))), 1e-300)
    f_max = max(float(np.max(np.abs(grid.load))), 1e-300)
    k_scale, c_scale = 3.0 * f_max / x_max, 3.0 * x_max / f_max
    k_span = (max(stiffness_bounds[0], -k_scale), min(stiffness_bounds[1], k_scale))
    c_span = (compliance_bounds[0], min(compliance_bounds[1], max(c_scale,
                                                                  compliance_bounds[0])))
    return k_span, c_span


def electrical_schemes(
    grid: CycleGrid,
    motor: Motor,
    energies: dict[str, SchemeEnergy],
    *,
    stiffness_bounds: tuple[float, float],
    compliance_bounds: tuple[float, float],
    charge_tuning: bool,
) -> dict[str, ElectricalDesign]:
    """Battery energy of every scheme (see :mod:`caudal.drive.search`), savings against rigid.

    Parameters
    ----------
    grid : CycleGrid
    motor : Motor
    energies : dict of SchemeEnergy
        Mechanical designs by scheme name (:data:`SCHEMES`).
    stiffness_bounds, compliance_bounds : tuple of float
        Bounds on k and C for the re-optimised constant schemes.
    charge_tuning : bool
        Charge tuning mechanisms' positive work to the battery.

    Returns
    -------
    dict of ElectricalDesign
        Keyed like ``energies``.
    """
    k_span, c_span = _spans(grid, stiffness_bounds, compliance_bounds)
    rigid = rigid_drive(grid, motor)
    ratio = rigid.energy.gear_ratio
    out = {"rigid": rigid}

    def constant(spans: tuple[tuple[float, float] | None, ...], start: tuple[float, float],
                 start_ratio: float) -> ElectricalDesign:
        found = optimise_constant(grid, motor, spans, start=start, start_ratio=start_ratio)
        return _springless_is_rigid(found, rigid)

    out["constant"] = constant((None, c_span), (0.0, 0.0), ratio)
    out["parallel"] = constant((k_span, None), (0.0, 0.0), ratio)
    start = min([out["constant"], out["parallel"]], key=lambda d: d.energy.energy)
    out["series_parallel"] = constant((k_span, c_span),
                                      (start.stiffness or 0.0, start.compliance or 0.0),
                                      start.energy.gear_ratio)
    efficiency = _drive_efficiency(energies["rigid"], rigid, motor)
    for name in ("variable", "optimal", "parallel_variable", "series_parallel_variable"):
        specials = SPECIAL_CASES.get(name, ())
        e = energies[name]
        tuning = float(np.sum(np.maximum(e.tuning_power * np.diff(grid.time), 0.0)))
        label = "law" if name == "variable" else "optimal"
        priced = price_schedule(grid, motor, e.deflection, e.stiffness,
                                tuning / efficiency if charge_tuning else 0.0, label)
        out[name] = min([priced, *(out[s] for s in specials)], key=lambda d: d.energy.energy)
    return {name: compared(d, rigid.energy.energy) for name, d in out.items()}


def rigid_drive(grid: CycleGrid, motor: Motor) -> ElectricalDesign:
    """The rigid drive (no spring) priced at its best (or the motor's) gear ratio."""
    return price_schedule(grid, motor, np.zeros_like(grid.load), np.zeros_like(grid.load), 0.0,
                          "none")


def compared(design: ElectricalDesign, reference: float) -> ElectricalDesign:
    """``design`` with its saving against the rigid drive's battery energy ``reference`` [J]
    (nan when the reference is not positive)."""
    saved = 1.0 - design.energy.energy / reference if reference > 0 else np.nan
    return dataclasses.replace(design, energy=dataclasses.replace(design.energy,
                                                                  saved_fraction=saved))


def _springless_is_rigid(design: ElectricalDesign, rigid: ElectricalDesign) -> ElectricalDesign:
    """The rigid drive's pricing for a constant design whose springs are all zero.

    A design with k = 0 and C = 0 is the rigid drive: it must cost exactly what the rigid drive
    costs (a saving there would be an artefact of the search, not of a spring).
    """
    if design.stiffness or design.compliance:
        return design
    return dataclasses.replace(rigid, stiffness=design.stiffness, compliance=design.compliance,
                               schedule="constant")


def _drive_efficiency(rigid: SchemeEnergy, priced: ElectricalDesign, motor: Motor) -> float:
    """Positive mechanical work per battery energy of the rigid drive, in (0, 1].

    A spring-tuning mechanism is charged its positive work divided by this: it is taken to be
    driven no better than the joint's own motor (charging it at unit efficiency would let a
    schedule save battery energy by moving work from the lossy motor to a lossless tuner).
    """
    battery = priced.energy.energy
    if battery <= 0.0 or rigid.positive_work <= 0.0:
        return 1.0
    return float(min(1.0, motor.span * rigid.positive_work / battery))


@dataclass(frozen=True)
class BestDrive:
    """The recommended scheme of a joint.

    Attributes
    ----------
    scheme : str
        Scheme name (:data:`SCHEMES`), chosen by :func:`recommend`: a more complex mechanism
        (:data:`COMPLEXITY`) only where it saves at least ``min_saving`` over the simpler one.
    basis : {"battery", "mechanical"}
        Battery energy when a motor is given, otherwise the charged mechanical cost.
    energy : float or None
        Battery energy per cycle [J] (None without a motor).
    cost : float
        Charged mechanical cost of the scheme per cycle [J/m, or J for a whole fin's load].
    saved_fraction : float
        Against the rigid drive on the same basis [-].
    gear_ratio : float or None
        [-] or [rad/m]; None without a motor.
    min_saving : float
        Least saving over a simpler mechanism for which a more complex one is recommended [-].
    passed_up : str or None
        The cheapest scheme, when it is not the recommended one (it saves less than
        ``min_saving`` over the recommended scheme).
    passed_up_saving : float
        What ``passed_up`` would save against the recommended scheme [-] (nan if none).
    gear_ratio_at_bound : bool
        The gear ratio is a limit of the search (:data:`caudal.drive.motor.GEAR_RATIO_LIMITS`):
        nothing in the motor model bounds it, and the energy is not an optimum.
    power : float or None
        Mean battery power [W], energy / period (None without a motor).
    ratio_unit : str
        Unit of the gear ratio: "-" (yaw) or "rad/m" (sway), for printing.
    cost_unit : str
        Unit of ``cost``: "J/m" (per metre of span) or "J" (a whole fin's load), for printing.

    Examples
    --------
    ``str()`` says it in one line with units::

        import numpy as np
        from caudal.config.motors import example_motor
        from caudal.drive import design_joint

        t = np.linspace(0.0, 1.0, 257)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        best = design_joint(t, x, 60.0 * x + 8.0 * np.sin(2 * np.pi * t),
                            motor=example_motor("sway")).best
        print(best)      # e.g. "rigid at gear ratio 302 rad/m: 3.1 J per cycle, 3.1 W, ..."
        print(best.scheme, best.energy, "J", best.power, "W", best.gear_ratio, "rad/m")
        assert best.basis == "battery" and not best.gear_ratio_at_bound
    """

    scheme: str
    basis: str
    energy: float | None
    cost: float
    saved_fraction: float
    gear_ratio: float | None
    min_saving: float = MIN_SAVING
    passed_up: str | None = None
    passed_up_saving: float = float("nan")
    gear_ratio_at_bound: bool = False
    power: float | None = None
    ratio_unit: str = "-"
    cost_unit: str = "J/m"

    def to_dict(self) -> dict[str, object]:
        """JSON-able dict of the attributes (the units aside), and ``scheme_index``
        (position in :data:`SCHEMES`, for tables that hold numbers only, such as a sweep's)."""
        out = dataclasses.asdict(self)
        del out["ratio_unit"], out["cost_unit"]
        return {**out, "scheme_index": SCHEMES.index(self.scheme)}

    def __str__(self) -> str:
        """One line: the scheme, its gear ratio and battery energy with units, its saving."""
        if self.basis == "battery" and self.energy is not None:
            bound = " (AT THE BOUND of its search: no optimum)" if self.gear_ratio_at_bound else ""
            text = (f"{self.scheme} at gear ratio {self.gear_ratio:.4g} {self.ratio_unit}{bound}: "
                    f"{self.energy:.4g} J per cycle")
            if self.power is not None:
                text += f", {self.power:.4g} W"
        else:
            text = (f"{self.scheme}: {self.cost:.4g} {self.cost_unit} per cycle (mechanical cost, "
                    "no motor)")
        text += f", {saving_text(self.saved_fraction)} against the rigid drive"
        if self.passed_up is not None:
            text += (f"; passed up {self.passed_up}, which would save "
                     f"{100 * self.passed_up_saving:.2f} % more (below min_saving "
                     f"{100 * self.min_saving:.3g} %)")
        return text


def saving_text(fraction: float) -> str:
    """'saves 3.10 %' or 'costs 12.10 % more' (never a negative saving); 'n/a' for nan."""
    if not np.isfinite(fraction):
        return "n/a"
    if fraction >= 0.0:
        return f"saves {100 * fraction:.2f} %"
    return f"costs {-100 * fraction:.2f} % more"


def recommend(costs: dict[str, float], min_saving: float = MIN_SAVING) -> tuple[str, str | None]:
    """The recommended scheme by cost, and the cheapest one when it was passed up.

    The recommendation starts at the rigid drive and walks up the order of
    :data:`COMPLEXITY`: at each level the cheapest scheme of that level (ties within 1e-9 to
    the first in :data:`SIMPLER_FIRST`) replaces the current recommendation when it saves at
    least ``min_saving`` over it. So the recommended scheme saves at least ``min_saving`` over
    the one it replaced, and the cheapest scheme of all, when passed up, saves less than
    ``min_saving`` over the recommended one.

    Parameters
    ----------
    costs : dict of float
        Cost of every scheme of :data:`SCHEMES` [J or J/m].
    min_saving : float, optional
        In [0, 1).

    Returns
    -------
    scheme : str
    passed_up : str or None
        The cheapest scheme, if it is not ``scheme``.
    """
    def cheapest(names: list[str]) -> str:
        least = min(costs[n] for n in names)
        return next(n for n in names if costs[n] <= least + 1e-9 * abs(least))

    chosen = "rigid"
    for level in sorted(set(COMPLEXITY.values()) - {0}):
        candidate = cheapest([n for n in SIMPLER_FIRST if COMPLEXITY[n] == level])
        if costs[candidate] <= costs[chosen] - min_saving * abs(costs[chosen]) and \
                costs[candidate] < costs[chosen]:
            chosen = candidate
    overall = cheapest(list(SIMPLER_FIRST))
    return chosen, (overall if costs[overall] < costs[chosen] else None)


def best_drive(energies: dict[str, SchemeEnergy],
               electrical: dict[str, ElectricalDesign] | None,
               min_saving: float = MIN_SAVING, period: float | None = None,
               ratio_unit: str = "-", cost_unit: str = "J/m") -> BestDrive:
    """The recommended drive (:func:`recommend`) by battery energy, or by mechanical cost.

    Parameters
    ----------
    energies : dict of SchemeEnergy
    electrical : dict of ElectricalDesign or None
    min_saving : float, optional
        Least saving over a simpler mechanism that buys a more complex one [-].
    period : float, optional
        Cycle period [s], for the mean battery power.
    ratio_unit : str, optional
        Unit of the gear ratio, for printing.
    cost_unit : str, optional
        Unit of the mechanical cost per cycle, for printing: "J/m" per metre of span, "J" for
        a whole fin's load.
    """
    if electrical is not None:
        costs = {n: electrical[n].energy.energy for n in SIMPLER_FIRST}
    else:
        costs = {n: energies[n].cost for n in SIMPLER_FIRST}
    name, passed = recommend(costs, min_saving)
    passed_saving = float("nan") if passed is None else 1.0 - costs[passed] / costs[name]
    cost = energies[name].cost
    if electrical is None:
        best = BestDrive(name, "mechanical", None, cost, energies[name].saved_fraction, None)
    else:
        e = electrical[name].energy
        best = BestDrive(name, "battery", e.energy, cost, e.saved_fraction, e.gear_ratio,
                         gear_ratio_at_bound=electrical[name].gear_ratio_at_bound,
                         power=e.energy / period if period else None)
    return dataclasses.replace(best, min_saving=float(min_saving), passed_up=passed,
                               passed_up_saving=passed_saving, ratio_unit=ratio_unit,
                               cost_unit=cost_unit)
