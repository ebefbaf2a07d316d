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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.drive.compliance import direct_p3_compliance
from caudal.drive.design_text import format_design
from caudal.drive.energy import foil_work
from caudal.drive.joint_design import UNITS, WHOLE_FIN_UNITS, JointDesign
from caudal.drive.motor.model import Motor, carrying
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
from caudal.drive.series import SeriesDesign, check_options, design_series

FloatArray = NDArray[np.float64]
__all__ = ["SCHEMES", "SERIES_SCHEMES", "JointDesign", "complete_design", "design_joint",
           "format_design"]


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
    check_options(dof, tuning_cost, compliance_min, c_max, lp_points)
    _check_min_saving(motor, min_saving)
    series = design_series(time, displacement, load, dof=dof, compliance_min=compliance_min,
                           compliance_max=compliance_max, tuning_cost=tuning_cost,
                           lp_points=lp_points, period=period, n_harmonics=n_harmonics,
                           law_regularisation=law_regularisation)
    return complete_design(series, stiffness_min=stiffness_min, stiffness_max=stiffness_max,
                           motor=motor, speed=speed, min_saving=min_saving, whole_fin=whole_fin)


def complete_design(
    series: SeriesDesign,
    *,
    stiffness_min: float = 0.0,
    stiffness_max: float | None = None,
    motor: Motor | None = None,
    speed: float | None = None,
    min_saving: float | None = None,
    whole_fin: bool = False,
) -> JointDesign:
    """The whole design of one joint from its series schemes: the parallel schemes, the motor
    and the recommended drive added to ``series``.

    ``design_joint(t, x, f, stiffness_min=k, motor=m, ...)`` is
    ``complete_design(design_series(t, x, f, ...), stiffness_min=k, motor=m, ...)``: one load
    designed under several stiffness bounds or motors shares its series stage.

    Parameters
    ----------
    series : SeriesDesign
        From :func:`caudal.drive.series.design_series`.
    stiffness_min, stiffness_max, motor, speed, min_saving, whole_fin
        As :func:`design_joint` (stiffnesses in N/m per m or N m/rad per m, the speed in m/s).

    Returns
    -------
    JointDesign
    """
    min_saving = _check_min_saving(motor, min_saving)
    cyc, bounds = series.cycle, (series.compliance_min, series.compliance_max)
    k_bounds = (float(stiffness_min), math.inf if stiffness_max is None else float(stiffness_max))
    _check_stiffness(k_bounds)
    springs = parallel_schemes(cyc.grid, cyc.displacement, cyc.load, stiffness_bounds=k_bounds,
                               compliance_bounds=bounds, tuning_cost=series.tuning_cost,
                               series_optimal=series.optimal)
    energies = dict(zip(SERIES_SCHEMES, series.schemes, strict=True))
    energies.update({name: springs.scheme(name) for name in PARALLEL_SCHEMES})
    electrical = None
    if motor is not None:
        travel = speed * cyc.period if speed else None
        grid = CycleGrid(cyc.grid, cyc.displacement, cyc.load, travel)
        electrical = electrical_schemes(grid, carrying(motor, whole_fin), energies,
                                        stiffness_bounds=k_bounds,
                                        compliance_bounds=bounds,
                                        charge_tuning=series.tuning_cost == "stored_energy")
    units = (WHOLE_FIN_UNITS if whole_fin else UNITS)[series.dof]
    p3, phi_al = series.first_harmonic.oscillation(series.compliance_opt)  # Eqs. (33)-(34)
    return JointDesign(
        dof=series.dof,
        period=cyc.period,
        cycles=cyc.cycles,
        compliance_opt=series.compliance_opt,
        feasible=series.feasible,
        compliance_direct=direct_p3_compliance(
            cyc.displacement[:-1], cyc.load[:-1], cyc.period, series.compliance_opt
        ),
        compliance_constant=series.compliance_constant,
        compliance_min=series.compliance_min,
        compliance_max=series.compliance_max,
        tuning_cost=series.tuning_cost,
        first_harmonic=series.first_harmonic,
        power_oscillation=p3,
        power_phase=phi_al,
        savable_fraction=series.savable_fraction,
        foil_work=foil_work(cyc.displacement, cyc.load),
        rigid=series.rigid,
        constant=series.constant,
        variable=series.variable,
        optimal=series.optimal,
        law=series.law,
        time=cyc.grid,
        time_mid=0.5 * (cyc.grid[1:] + cyc.grid[:-1]),
        displacement=cyc.displacement,
        load=cyc.load,
        displacement_harmonics=cyc.x_rel,
        load_harmonics=cyc.f_rel,
        springs=springs,
        motor=motor,
        electrical=electrical,
        best=best_drive(energies, electrical, min_saving, cyc.period, units["n"], units["w"]),
        whole_fin=bool(whole_fin),
    )


def _check_min_saving(motor: Motor | None, min_saving: float | None) -> float:
    """The least saving of the recommended drive: ``min_saving``, else the motor's, else
    :data:`MIN_SAVING`; ValueError outside [0, 1)."""
    if min_saving is None:
        min_saving = motor.min_saving if motor is not None else MIN_SAVING
    if not 0.0 <= min_saving < 1.0:
        raise ValueError(f"min_saving must be in [0, 1) (got {min_saving!r})")
    return min_saving


def _check_stiffness(bounds: tuple[float, float]) -> None:
    lo, hi = bounds
    if math.isnan(lo) or math.isnan(hi) or lo > hi or lo == math.inf or hi == -math.inf:
        raise ValueError("stiffness bounds must satisfy stiffness_min <= stiffness_max")
