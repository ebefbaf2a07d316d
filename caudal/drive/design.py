"""Spring design for one joint: rigid, constant, variable (paper) and optimal (LP) schemes.

:func:`design_joint` takes the time, displacement and actuator load of one joint over whole
cycles (from a caudal simulation, a measurement or CFD), and returns a frozen
:class:`JointDesign`; :func:`format_design` renders it for the command line. The energy
accounting is described in ``docs/energy.md``.

:class:`JointDesign` is defined in :mod:`caudal.drive.joint_design` and :func:`format_design`
in :mod:`caudal.drive.design_text`; both are re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.drive.compliance import (
    best_constant_compliance,
    direct_p3_compliance,
    first_harmonic_power,
)
from caudal.drive.data import check_period, detect_cycles, fold_to_cycle, validate_joint_data
from caudal.drive.design_text import format_design
from caudal.drive.energy import (
    TUNING_COSTS,
    foil_work,
    savable_fraction,
    scheme_energy,
)
from caudal.drive.harmonics import Harmonics, cycle_window, fourier_harmonics
from caudal.drive.joint_design import UNITS, WHOLE_FIN_UNITS, JointDesign
from caudal.drive.motor.model import Motor, carrying
from caudal.drive.optimal import OptimalSchedule, optimal_schedule
from caudal.drive.schemes import (
    MIN_SAVING,
    PARALLEL_SCHEMES,
    SCHEMES,
    SERIES_SCHEMES,
    best_drive,
    electrical_schemes,
    parallel_schemes,
)
from caudal.drive.search import CycleGrid
from caudal.drive.variable import LawResult, variable_compliance_law
from caudal.errors import InputError

FloatArray = NDArray[np.float64]
__all__ = ["SCHEMES", "SERIES_SCHEMES", "JointDesign", "design_joint", "format_design"]


def _check_options(
    dof: str, tuning_cost: str, compliance_min: float, compliance_max: float, lp_points: int
) -> None:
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
class _Cycle:
    """Validated data folded onto the analysis grid, with its harmonic content."""

    period: float
    cycles: int
    grid: FloatArray
    displacement: FloatArray
    load: FloatArray
    first_displacement: FloatArray
    first_load: FloatArray
    x_rel: Harmonics
    f_rel: Harmonics


def _prepare(
    time: ArrayLike,
    displacement: ArrayLike,
    load: ArrayLike,
    period: float | None,
    points: int,
    n_harmonics: int,
) -> _Cycle:
    """Validate, find the whole cycles, take harmonics and fold onto the cycle grid."""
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
    return _Cycle(period, win.cycles, grid, xg, fg, first_x, first_f, x_rel, f_rel)


def _schedules(
    cyc: _Cycle,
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


def design_joint(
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
    stiffness_min: float = 0.0,
    stiffness_max: float | None = None,
    motor: Motor | None = None,
    speed: float | None = None,
    min_saving: float | None = None,
    whole_fin: bool = False,
) -> JointDesign:
    """Design the spring of one joint: rigid, constant, variable and optimal compliance.

    Parameters
    ----------
    time : array_like, shape (m,)
        Strictly increasing sample times spanning whole cycles [s] (see
        :mod:`caudal.drive.data` for how cycles and the period are detected).
    displacement : array_like, shape (m,)
        Joint displacement: h [m] (lateral) or theta [rad] (rotational).
    load : array_like, shape (m,)
        Load the drive applies to the foil at the joint: F_a = F_i - Y [N/m] or
        M_a = M_i - M [N m/m] (Eqs. 20-21); the whole fin's [N or N m] with ``whole_fin``.
    dof : {"lateral", "rotational"}, optional
        Which joint (sets the units only).
    compliance_min, compliance_max : float, optional
        Compliance bounds [m/(N/m) or rad/(N m/m); m/N or rad/(N m) with ``whole_fin``]; None
        means no upper bound (the paper's infinity).
    tuning_cost : {"free", "stored_energy"}, optional
        "free": only actuator work is charged (the paper's accounting); "stored_energy": the
        positive work of the compliance-tuning mechanism is charged too (default).
    lp_points : int, optional
        Intervals per cycle of the analysis grid shared by all schemes and the linear programme.
    period : float, optional
        Known period [s]; the last whole cycles are then analysed. Detected from x if None.
    n_harmonics : int, optional
        Highest harmonic reported.
    law_regularisation : float, optional
        eps of the paper's law near load zeros, as a fraction of the load's first-harmonic
        amplitude (see :mod:`caudal.drive.variable`).
    stiffness_min, stiffness_max : float, optional
        Parallel stiffness bounds [N/m per m or N m/rad per m; N/m or N m/rad with
        ``whole_fin``]; None means no upper bound. A negative ``stiffness_min`` admits
        negative-stiffness mechanisms.
    motor : Motor, optional
        Motor, gearbox and span of the joint: every scheme is then priced in battery energy
        and the best drive is chosen by it (:mod:`caudal.drive.search`). Its span multiplies
        a load per metre of span; a whole fin's load it carries as it is.
    speed : float, optional
        Forward speed [m/s], for the battery energy per metre travelled.
    min_saving : float, optional
        Least saving [-] for which the recommended drive (``best``) is a more complex
        mechanism than a simpler one (:func:`caudal.drive.schemes.recommend`); default the
        motor's ``min_saving``, or 0.01 without a motor.
    whole_fin : bool, optional
        The load is the whole fin's [N or N m] (a fin's run), not per metre of span: the
        design is then the whole fin's (works in J, compliances in m/N or rad/(N m),
        stiffnesses in N/m or N m/rad; :attr:`JointDesign.whole_fin`). The physics is the same
        linear accounting: the whole fin's design of a load is the per-metre design of the load
        per metre, its works and stiffnesses times the span, its compliances over it.

    Returns
    -------
    JointDesign

    Raises
    ------
    caudal.errors.InputError
        Bad data (NaN, non-monotonic time, less than one cycle, ...).
    ValueError
        Bad options.

    Notes
    -----
    Eqs. 24-36 give C_op from the first harmonics of x and F_a (Eqs. 30-32 with F_i -> F_a,
    Y -> 0, phases relative to x); Eqs. 37-40 the variable law; the linear programme is in
    :mod:`caudal.drive.optimal`. All schemes are evaluated on the same closed uniform grid
    holding the phase average of the analysed cycles.

    Examples
    --------
    One cycle of a yaw joint, designed mechanically and with the example yaw motor::

        import numpy as np
        from caudal.config.motors import example_motor
        from caudal.drive import design_joint

        t = np.linspace(0.0, 1.25, 257)                          # one whole cycle [s]
        theta = 0.3 * np.cos(2 * np.pi * t / 1.25)               # yaw angle [rad]
        moment = 0.02 * theta + 0.003 * np.sin(2 * np.pi * t / 1.25)  # actuator load [N m/m]
        design = design_joint(t, theta, moment, dof="rotational", motor=example_motor("yaw"))
        print(design.compliance_opt, design.rigid.positive_work)  # rad/(N m/m), J/m per cycle
        print(design.best)         # the recommended drive: gear ratio, J per cycle, W, saving
        assert design.best.basis == "battery"
    """
    c_max = math.inf if compliance_max is None else float(compliance_max)
    _check_options(dof, tuning_cost, compliance_min, c_max, lp_points)
    if min_saving is None:
        min_saving = motor.min_saving if motor is not None else MIN_SAVING
    if not 0.0 <= min_saving < 1.0:
        raise ValueError(f"min_saving must be in [0, 1) (got {min_saving!r})")
    cyc = _prepare(time, displacement, load, period, lp_points, n_harmonics)
    coeffs = first_harmonic_power(
        cyc.x_rel.amplitude[1], 2.0 * np.pi / cyc.period, cyc.f_rel.amplitude[1], cyc.f_rel.phase[1]
    )  # Eqs. (30)-(32) with F_i -> F_a, Y -> 0
    c_op = coeffs.compliance_opt  # Eq. (36)
    bounds = (compliance_min, c_max)
    best, law, lp = _schedules(cyc, c_op, bounds, tuning_cost, law_regularisation)
    deflections = (np.zeros_like(cyc.load), best * cyc.load, law.deflection, lp.deflection)
    schemes = [
        scheme_energy(cyc.grid, cyc.displacement, cyc.load, d, tuning_cost=tuning_cost)
        for d in deflections
    ]
    p3, phi_al = coeffs.oscillation(c_op)  # Eqs. (33)-(34)
    k_bounds = (float(stiffness_min), math.inf if stiffness_max is None else float(stiffness_max))
    _check_stiffness(k_bounds)
    springs = parallel_schemes(cyc.grid, cyc.displacement, cyc.load, stiffness_bounds=k_bounds,
                               compliance_bounds=bounds, tuning_cost=tuning_cost,
                               series_optimal=schemes[3])
    energies = dict(zip(SERIES_SCHEMES, schemes, strict=True))
    energies.update({name: springs.scheme(name) for name in PARALLEL_SCHEMES})
    electrical = None
    if motor is not None:
        travel = speed * cyc.period if speed else None
        grid = CycleGrid(cyc.grid, cyc.displacement, cyc.load, travel)
        electrical = electrical_schemes(grid, carrying(motor, whole_fin), energies,
                                        stiffness_bounds=k_bounds,
                                        compliance_bounds=bounds,
                                        charge_tuning=tuning_cost == "stored_energy")
    return JointDesign(
        dof=dof,
        period=cyc.period,
        cycles=cyc.cycles,
        compliance_opt=c_op,
        feasible=bool(compliance_min <= c_op <= c_max),
        compliance_direct=direct_p3_compliance(
            cyc.displacement[:-1], cyc.load[:-1], cyc.period, c_op
        ),
        compliance_constant=best,
        compliance_min=compliance_min,
        compliance_max=c_max,
        tuning_cost=tuning_cost,
        first_harmonic=coeffs,
        power_oscillation=p3,
        power_phase=phi_al,
        savable_fraction=savable_fraction(schemes[0].positive_work, schemes[0].negative_work),
        foil_work=foil_work(cyc.displacement, cyc.load),
        rigid=schemes[0],
        constant=schemes[1],
        variable=schemes[2],
        optimal=schemes[3],
        law=law,
        time=cyc.grid,
        time_mid=0.5 * (cyc.grid[1:] + cyc.grid[:-1]),
        displacement=cyc.displacement,
        load=cyc.load,
        displacement_harmonics=cyc.x_rel,
        load_harmonics=cyc.f_rel,
        springs=springs,
        motor=motor,
        electrical=electrical,
        best=best_drive(energies, electrical, min_saving, cyc.period, *(
            (WHOLE_FIN_UNITS if whole_fin else UNITS)[dof][u] for u in ("n", "w"))),
        whole_fin=bool(whole_fin),
    )


def _check_stiffness(bounds: tuple[float, float]) -> None:
    lo, hi = bounds
    if math.isnan(lo) or math.isnan(hi) or lo > hi or lo == math.inf or hi == -math.inf:
        raise ValueError("stiffness bounds must satisfy stiffness_min <= stiffness_max")
