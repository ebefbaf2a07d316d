"""The series stage of one joint's spring design, and the rigid drive priced alone.

:func:`design_series` designs the series schemes of :func:`caudal.drive.design_joint` (rigid,
constant, variable and optimal compliance) and returns a :class:`SeriesDesign`;
:func:`caudal.drive.design.complete_design` adds the parallel schemes and the motor to it. A
study that reads only the series schemes (the paper's readings of Section 3), or designs one
load under several stiffness bounds, calls :func:`design_series` once and never solves the
parallel schemes' linear programmes. :func:`rigid_battery_energy` prices the rigid drive alone
in battery energy: the number ``design_joint(..., motor=m).electrical["rigid"]`` holds, without
any spring scheme.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.drive.compliance import (
    FirstHarmonicPower,
    best_constant_compliance,
    first_harmonic_power,
)
from caudal.drive.data import check_period, detect_cycles, fold_to_cycle, validate_joint_data
from caudal.drive.energy import TUNING_COSTS, SchemeEnergy, savable_fraction, scheme_energy
from caudal.drive.harmonics import Harmonics, cycle_window, fourier_harmonics
from caudal.drive.joint_design import UNITS
from caudal.drive.motor.model import Motor, carrying
from caudal.drive.optimal import OptimalSchedule, optimal_schedule
from caudal.drive.schemes import compared, rigid_drive
from caudal.drive.search import CycleGrid, ElectricalDesign
from caudal.drive.variable import LawResult, variable_compliance_law
from caudal.errors import InputError

FloatArray = NDArray[np.float64]
__all__ = ["Cycle", "SeriesDesign", "design_series", "rigid_battery_energy", "check_options"]


def check_options(
    dof: str, tuning_cost: str, compliance_min: float, compliance_max: float, lp_points: int
) -> None:
    """Raise ValueError for a bad option of :func:`caudal.drive.design_joint`."""
    if dof not in UNITS:
        raise ValueError(f"dof must be 'lateral' or 'rotational', got {dof!r}")
    if tuning_cost not in TUNING_COSTS:
        raise ValueError(f"tuning_cost must be one of {TUNING_COSTS}, got {tuning_cost!r}")
    if not 0.0 <= compliance_min <= compliance_max:
        raise ValueError("compliance bounds must satisfy 0 <= compliance_min <= compliance_max")
    if lp_points < 16:
        raise ValueError("lp_points must be >= 16")


def _harmonics(
    tw: FloatArray, xw: FloatArray, fw: FloatArray, period: float, n_harmonics: int
) -> tuple[Harmonics, Harmonics, Harmonics, Harmonics]:
    """Absolute-phase and displacement-relative harmonics of x and f."""
    x_abs = fourier_harmonics(tw, xw, period, n_harmonics)
    f_abs = fourier_harmonics(tw, fw, period, n_harmonics)
    if f_abs.amplitude[1] <= 1e-12 * float(np.max(np.abs(fw))):
        raise InputError("column f: the load has no component at the motion frequency")
    ref = float(x_abs.phase[1])
    x_rel = fourier_harmonics(tw, xw, period, n_harmonics, reference_phase=ref)
    f_rel = fourier_harmonics(tw, fw, period, n_harmonics, reference_phase=ref)
    return x_abs, f_abs, x_rel, f_rel


def _first_harmonic_signal(h: Harmonics, time: FloatArray) -> FloatArray:
    omega = 2.0 * np.pi * h.frequency
    return np.asarray((h.complex_amplitude[1] * np.exp(1j * omega * time)).real, dtype=float)


@dataclass(frozen=True, eq=False)
class Cycle:
    """Validated joint data folded onto the analysis grid, with its harmonic content.

    Attributes
    ----------
    period : float
        Period T [s].
    cycles : int
        Whole cycles phase-averaged.
    grid : ndarray, shape (n+1,)
        Closed uniform cycle grid [s].
    displacement, load : ndarray, shape (n+1,)
        Phase-averaged displacement [m or rad] and actuator load [N/m or N m/m] on the grid.
    first_displacement, first_load : ndarray, shape (n+1,)
        Their first harmonics on the grid.
    x_rel, f_rel : Harmonics
        Harmonics of displacement and load, phases relative to the displacement's first.
    """

    period: float
    cycles: int
    grid: FloatArray
    displacement: FloatArray
    load: FloatArray
    first_displacement: FloatArray
    first_load: FloatArray
    x_rel: Harmonics
    f_rel: Harmonics


def prepare_cycle(
    time: ArrayLike,
    displacement: ArrayLike,
    load: ArrayLike,
    period: float | None,
    points: int,
    n_harmonics: int,
) -> Cycle:
    """Validate, find the whole cycles, take harmonics and fold onto the cycle grid of
    ``points`` intervals (``period`` [s] detected from the displacement if None)."""
    t, x, f = validate_joint_data(time, displacement, load)
    if period is None:
        period, _ = detect_cycles(t, x)
    else:
        check_period(t, x, period)
    try:
        win = cycle_window(t, period)
    except ValueError as err:
        raise InputError(f"less than one cycle: {err}") from None
    x_abs, f_abs, x_rel, f_rel = _harmonics(win.time, win.values(x), win.values(f), period,
                                            n_harmonics)
    grid, (xg, fg) = fold_to_cycle(t, (x, f), win.start, period, win.cycles, points)
    first_x, first_f = _first_harmonic_signal(x_abs, grid), _first_harmonic_signal(f_abs, grid)
    return Cycle(period, win.cycles, grid, xg, fg, first_x, first_f, x_rel, f_rel)


def _schedules(
    cyc: Cycle,
    c_op: float,
    bounds: tuple[float, float],
    tuning_cost: str,
    regularisation: float,
) -> tuple[float, LawResult, OptimalSchedule]:
    """Best constant spring, the paper's law (Eqs. 37-40) and the linear-programme optimum."""
    c_min, c_max = bounds
    x, f = cyc.displacement, cyc.load
    best = best_constant_compliance(x, f, lower=c_min, upper=c_max, prefer=c_op)
    law = variable_compliance_law(
        cyc.grid,
        x,
        f,
        (cyc.first_displacement, cyc.first_load),
        c_op,
        compliance_min=c_min,
        compliance_max=c_max,
        regularisation=regularisation,
    )
    lp = optimal_schedule(x, f, compliance_min=c_min, compliance_max=c_max, tuning_cost=tuning_cost)
    return best, law, lp


@dataclass(frozen=True, eq=False)
class SeriesDesign:
    """The series schemes of one joint (per metre of span, or the whole fin's load).

    Made by :func:`design_series`; the fields of the same names of
    :class:`~caudal.drive.JointDesign` are these.

    Attributes
    ----------
    dof : {"lateral", "rotational"}
    cycle : Cycle
        The analysed, phase-averaged cycle.
    first_harmonic : FirstHarmonicPower
        Eqs. 30-32 coefficients.
    compliance_opt : float
        First-harmonic optimum C_op (Eq. 36) [m/(N/m) or rad/(N m/m)].
    compliance_constant : float
        Best constant compliance within the bounds.
    compliance_min, compliance_max : float
        Compliance bounds (``compliance_max`` may be inf).
    tuning_cost : {"free", "stored_energy"}
    law : LawResult
        The paper's variable law (Eqs. 37-40).
    rigid, constant, variable, optimal : SchemeEnergy
        Energies and cycle signals of each series scheme [J/m per cycle].
    """

    dof: str
    cycle: Cycle
    first_harmonic: FirstHarmonicPower
    compliance_opt: float
    compliance_constant: float
    compliance_min: float
    compliance_max: float
    tuning_cost: str
    law: LawResult
    rigid: SchemeEnergy
    constant: SchemeEnergy
    variable: SchemeEnergy
    optimal: SchemeEnergy

    @property
    def feasible(self) -> bool:
        """``compliance_min <= compliance_opt <= compliance_max``."""
        return bool(self.compliance_min <= self.compliance_opt <= self.compliance_max)

    @property
    def savable_fraction(self) -> float:
        """The paper's savable energy of the rigid drive, ``2|W-| / (W+ + |W-|)`` [-]."""
        return savable_fraction(self.rigid.positive_work, self.rigid.negative_work)

    @property
    def schemes(self) -> tuple[SchemeEnergy, SchemeEnergy, SchemeEnergy, SchemeEnergy]:
        """(rigid, constant, variable, optimal), the order of :data:`SERIES_SCHEMES`."""
        return self.rigid, self.constant, self.variable, self.optimal


def design_series(
    time: ArrayLike,
    displacement: ArrayLike,
    load: ArrayLike,
    *,
    dof: str = "lateral",
    compliance_min: float = 0.0,
    compliance_max: float | None = None,
    tuning_cost: str = "stored_energy",
    lp_points: int = 256,
    period: float | None = None,
    n_harmonics: int = 10,
    law_regularisation: float = 0.05,
) -> SeriesDesign:
    """The series schemes of one joint: rigid, constant, variable (paper) and optimal (LP).

    Parameters
    ----------
    time, displacement, load : array_like, shape (m,)
        Sample times [s], joint displacement [m or rad] and actuator load [N/m or N m/m, or
        the whole fin's N or N m], as :func:`caudal.drive.design_joint` takes them.
    dof, compliance_min, compliance_max, tuning_cost, lp_points, period, n_harmonics, \
law_regularisation
        As :func:`caudal.drive.design_joint` (compliances in m/(N/m) or rad/(N m/m), the
        period in s).

    Returns
    -------
    SeriesDesign

    Raises
    ------
    caudal.errors.InputError
        Bad data.
    ValueError
        Bad options.
    """
    c_max = math.inf if compliance_max is None else float(compliance_max)
    check_options(dof, tuning_cost, compliance_min, c_max, lp_points)
    cyc = prepare_cycle(time, displacement, load, period, lp_points, n_harmonics)
    coeffs = first_harmonic_power(
        cyc.x_rel.amplitude[1], 2.0 * np.pi / cyc.period, cyc.f_rel.amplitude[1], cyc.f_rel.phase[1]
    )  # Eqs. (30)-(32) with F_i -> F_a, Y -> 0
    c_op = coeffs.compliance_opt  # Eq. (36)
    best, law, lp = _schedules(cyc, c_op, (compliance_min, c_max), tuning_cost,
                               law_regularisation)
    deflections = (np.zeros_like(cyc.load), best * cyc.load, law.deflection, lp.deflection)
    rigid, constant, variable, optimal = (
        scheme_energy(cyc.grid, cyc.displacement, cyc.load, d, tuning_cost=tuning_cost)
        for d in deflections
    )
    return SeriesDesign(dof, cyc, coeffs, c_op, best, compliance_min, c_max, tuning_cost, law,
                        rigid, constant, variable, optimal)


def rigid_battery_energy(
    time: ArrayLike,
    displacement: ArrayLike,
    load: ArrayLike,
    *,
    motor: Motor,
    period: float | None = None,
    lp_points: int = 256,
    speed: float | None = None,
    whole_fin: bool = False,
) -> ElectricalDesign:
    """The rigid drive of one joint priced in battery energy, with no spring scheme.

    The same pricing as ``design_joint(time, displacement, load, motor=motor, period=period,
    lp_points=lp_points, speed=speed, whole_fin=whole_fin).electrical["rigid"]``, on the same
    analysis grid, without designing any spring.

    Parameters
    ----------
    time, displacement, load : array_like, shape (m,)
        Sample times [s], joint displacement [m or rad] and actuator load [N/m or N m/m, or
        the whole fin's N or N m with ``whole_fin``].
    motor : Motor
        Motor, gearbox and span of the joint.
    period : float, optional
        Known period [s]; detected from the displacement if None.
    lp_points : int, optional
        Intervals per cycle of the analysis grid (>= 16).
    speed : float, optional
        Forward speed [m/s], for the battery energy per metre travelled.
    whole_fin : bool, optional
        The load is the whole fin's: the motor carries it as it is.

    Returns
    -------
    ElectricalDesign
        ``energy.energy`` is the battery energy per cycle [J]; ``energy.saved_fraction`` 0.

    Examples
    --------
    The mean battery power of a sway joint's rigid drive::

        import numpy as np
        from caudal.config.motors import example_motor
        from caudal.drive.series import rigid_battery_energy

        t = np.linspace(0.0, 1.0, 257)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        rigid = rigid_battery_energy(t, x, 60.0 * x + 8.0 * np.sin(2 * np.pi * t),
                                     motor=example_motor("sway"), period=1.0)
        print(rigid.energy.energy / 1.0, "W at gear ratio", rigid.energy.gear_ratio, "rad/m")
    """
    if lp_points < 16:
        raise ValueError("lp_points must be >= 16")
    cyc = prepare_cycle(time, displacement, load, period, lp_points, 1)
    travel = speed * cyc.period if speed else None
    grid = CycleGrid(cyc.grid, cyc.displacement, cyc.load, travel)
    rigid = rigid_drive(grid, carrying(motor, whole_fin))
    return compared(rigid, rigid.energy.energy)
