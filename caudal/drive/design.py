"""Spring design for one joint: rigid, constant, variable (paper) and optimal (LP) schemes.

:func:`design_joint` takes the time, displacement and actuator load of one joint over whole
cycles (from a caudal simulation, a measurement or CFD), and returns a frozen
:class:`JointDesign`; :func:`format_design` renders it for the command line. The energy
accounting is described in ``docs/energy.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.drive.compliance import (
    FirstHarmonicPower,
    best_constant_compliance,
    direct_p3_compliance,
    first_harmonic_power,
)
from caudal.drive.data import check_period, detect_cycles, fold_to_cycle, validate_joint_data
from caudal.drive.energy import (
    TUNING_COSTS,
    SchemeEnergy,
    foil_work,
    savable_fraction,
    scheme_energy,
)
from caudal.drive.harmonics import Harmonics, cycle_window, fourier_harmonics
from caudal.drive.motor import GEAR_RATIO_LIMITS, Motor, carrying, exceeded_text
from caudal.drive.motor import battery_power as motor_battery_power
from caudal.drive.optimal import OptimalSchedule, optimal_schedule
from caudal.drive.schemes import (
    MIN_SAVING,
    PARALLEL_SCHEMES,
    SCHEMES,
    SERIES_SCHEMES,
    BestDrive,
    ParallelDesign,
    best_drive,
    electrical_schemes,
    parallel_schemes,
    saving_text,
)
from caudal.drive.search import CycleGrid, ElectricalDesign
from caudal.drive.variable import LawResult, variable_compliance_law
from caudal.errors import InputError

FloatArray = NDArray[np.float64]
UNITS = {
    "lateral": {"x": "m", "f": "N/m", "c": "m/(N/m)", "k": "N/m per m", "n": "rad/m",
                "w": "J/m"},
    "rotational": {"x": "rad", "f": "N m/m", "c": "rad/(N m/m)", "k": "N m/rad per m",
                   "n": "-", "w": "J/m"},
}
"""Units of a design per metre of span (caudal's 2-D loads): displacement, load, compliance,
stiffness, gear ratio and work per cycle."""
WHOLE_FIN_UNITS = {
    "lateral": {"x": "m", "f": "N", "c": "m/N", "k": "N/m", "n": "rad/m", "w": "J"},
    "rotational": {"x": "rad", "f": "N m", "c": "rad/(N m)", "k": "N m/rad", "n": "-",
                   "w": "J"},
}
"""Units of a design on a whole fin's load (``design_joint(..., whole_fin=True)``)."""
__all__ = ["SCHEMES", "SERIES_SCHEMES", "JointDesign", "design_joint", "format_design"]


@dataclass(frozen=True, eq=False)
class JointDesign:
    """Compliance design of one joint; all works per cycle per unit span [J/m], or the whole
    fin's [J] when its load is the whole fin's (:attr:`whole_fin`).

    Made by :func:`design_joint`; ``design.scheme(name)`` gives the mechanical energies of one
    scheme, ``design.electrical[name]`` its battery energy (with a motor), ``design.best`` the
    recommended drive and ``design.to_dict()`` the ``caudal spring --json`` table.

    Attributes
    ----------
    dof : {"lateral", "rotational"}
        Joint: displacement in m or rad, load in N/m or N m/m, compliance in m/(N/m) or
        rad/(N m/m).
    period : float
        Period T [s]; ``cycles`` whole cycles were phase-averaged.
    cycles : int
        Number of cycles analysed.
    compliance_opt : float
        First-harmonic optimum C_op (Eq. 36), possibly negative.
    feasible : bool
        ``compliance_min <= compliance_opt <= compliance_max``.
    compliance_direct : float
        Minimiser of the 2w amplitude of the full-signal actuator power (cross-check of Eq. 36).
    compliance_constant : float
        Best constant spring within the bounds (least positive actuator work), used by
        ``constant``; equals C_op for a feasible single-harmonic load.
    compliance_min, compliance_max : float
        Compliance bounds (``compliance_max`` may be inf).
    tuning_cost : {"free", "stored_energy"}
        Cost model of the compliance-tuning mechanism.
    first_harmonic : FirstHarmonicPower
        Eqs. 30-32 coefficients; ``first_harmonic.mean`` is P0 [W/m].
    power_oscillation, power_phase : float
        P3 [W/m] and phi_al [rad] at C_op (Eqs. 33-34).
    savable_fraction : float
        Paper's savable energy of the rigid drive, ``2|W-| / (W+ + |W-|)`` (Fig. 4) [-].
    foil_work : float
        Work done on the foil per cycle [J/m] (= rigid net work).
    rigid, constant, variable, optimal : SchemeEnergy
        Energies and cycle signals of each scheme.
    law : LawResult
        Diagnostics of the paper's law: bounds hit, negative compliance asked, P_sl (Eq. 40).
    time : ndarray, shape (n+1,)
        Closed cycle grid [s]; ``time_mid`` (n,) holds the interval midpoints where the
        powers of each scheme are given.
    time_mid : ndarray, shape (n,)
        Interval midpoints [s].
    displacement, load : ndarray, shape (n+1,)
        Phase-averaged displacement and actuator load on the grid.
    displacement_harmonics, load_harmonics : Harmonics
        Harmonic content over the analysed cycles, phases relative to the displacement's
        fundamental (time origin at its maximum).
    springs : ParallelDesign
        The parallel and series-parallel schemes (:mod:`caudal.drive.schemes`).
    motor : Motor or None
        The joint's motor, gearbox and span, when given.
    electrical : dict of ElectricalDesign or None
        Battery energy of every scheme (None without a motor).
    best : BestDrive
        The cheapest scheme, by battery energy with a motor, else by charged mechanical cost.
    whole_fin : bool
        The load is the whole fin's [N or N m] (a fin's run): every work is then the whole
        fin's [J], every compliance in m/N or rad/(N m), every stiffness in N/m or N m/rad,
        and the motor carries the load as it is (:attr:`drive_motor`). False: caudal's 2-D
        load per metre of span, which the motor's span multiplies.
    """

    dof: str
    period: float
    cycles: int
    compliance_opt: float
    feasible: bool
    compliance_direct: float
    compliance_constant: float
    compliance_min: float
    compliance_max: float
    tuning_cost: str
    first_harmonic: FirstHarmonicPower
    power_oscillation: float
    power_phase: float
    savable_fraction: float
    foil_work: float
    rigid: SchemeEnergy
    constant: SchemeEnergy
    variable: SchemeEnergy
    optimal: SchemeEnergy
    law: LawResult
    time: FloatArray
    time_mid: FloatArray
    displacement: FloatArray
    load: FloatArray
    displacement_harmonics: Harmonics
    load_harmonics: Harmonics
    springs: ParallelDesign
    motor: Motor | None
    electrical: dict[str, ElectricalDesign] | None
    best: BestDrive
    whole_fin: bool = False

    @property
    def units(self) -> dict[str, str]:
        """Units of this design's displacement ``x``, load ``f``, compliance ``c``, stiffness
        ``k``, gear ratio ``n`` and work per cycle ``w``."""
        return (WHOLE_FIN_UNITS if self.whole_fin else UNITS)[self.dof]

    @property
    def drive_motor(self) -> Motor | None:
        """The motor as it carries this design's load (None without one): itself for a load
        per metre of span, which its span multiplies; for a whole fin's load
        (:attr:`whole_fin`), one that carries the load as it is (:func:`carrying`)."""
        return None if self.motor is None else carrying(self.motor, self.whole_fin)

    def scheme(self, name: str) -> SchemeEnergy:
        """The scheme called ``name`` (one of :data:`SCHEMES`)."""
        if name not in SCHEMES:
            raise KeyError(name)
        if name not in SERIES_SCHEMES:
            return self.springs.scheme(name)
        result: SchemeEnergy = getattr(self, name)
        return result

    def energies(self) -> dict[str, SchemeEnergy]:
        """Every scheme's mechanical energies by name (:data:`SCHEMES`)."""
        return {name: self.scheme(name) for name in SCHEMES}

    def battery_power(self, name: str) -> tuple[FloatArray, FloatArray]:
        """Battery power [W] of scheme ``name`` over the cycle with the joint's motor at the
        scheme's gear ratio: ``(t, P)`` at the grid nodes ``time[:-1]``. Its sum times the node
        spacing, plus the tuning mechanism's share, is the scheme's battery energy
        (``electrical[name].energy.energy``).

        Raises
        ------
        ValueError
            Without a motor.
        """
        motor = self.drive_motor
        if motor is None or self.electrical is None:
            raise ValueError("the joint has no motor: no battery power")
        priced = self.electrical[name]
        grid = CycleGrid(self.time, self.displacement, self.load)
        if priced.schedule in ("none", "constant"):
            v, a, g = (x[0] for x in grid.constant_signals(priced.stiffness or 0.0,
                                                          priced.compliance or 0.0))
        else:
            e = self.scheme(name)
            jm = grid.motion(e.deflection, e.stiffness)
            v, a, g = jm.velocity, jm.acceleration, jm.load
        power = motor_battery_power(v, a, g, motor, priced.energy.gear_ratio)
        return self.time[:-1], np.asarray(power, dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able dict: compliance_opt, feasible, every scheme's energies and the best drive.

        Parallel schemes carry their constant ``stiffness`` (and ``compliance`` for
        ``series_parallel``); with a motor every scheme carries ``electrical``.
        """
        out: dict[str, Any] = {
            "compliance_opt": float(self.compliance_opt),
            "feasible": bool(self.feasible),
        }
        out.update({name: self.scheme(name).to_dict() for name in SCHEMES})
        sp = self.springs
        out["parallel"]["stiffness"] = sp.stiffness_constant
        out["series_parallel"].update(stiffness=sp.series_parallel.stiffness,
                                      compliance=sp.series_parallel.compliance)
        out.update(stiffness_opt=sp.stiffness_opt, stiffness_rms=sp.stiffness_rms,
                   parallel_feasible=sp.feasible)
        if self.electrical is not None:
            for name, design in self.electrical.items():
                out[name]["electrical"] = design.to_dict()
        out["best"] = self.best.to_dict()
        return _finite_or_none(out)


def _finite_or_none(value: Any) -> Any:
    """A copy of nested dicts with every non-finite float replaced by None (JSON null)."""
    if isinstance(value, dict):
        return {key: _finite_or_none(v) for key, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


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


_saving = saving_text


def _spring_text(design: JointDesign, name: str) -> str:
    """The spring parameter of a scheme as shown in the table."""
    if name == "rigid":
        return "-"
    if name == "constant":
        return f"C={design.compliance_constant:.4g}"
    if name == "parallel":
        return f"k={design.springs.stiffness_constant:.4g}"
    if name == "series_parallel":
        sp = design.springs.series_parallel
        return f"k={sp.stiffness:.3g},C={sp.compliance:.3g}"
    return "schedule"


def _scheme_row(name: str, spring: str, s: SchemeEnergy) -> str:
    return (
        f"  {name:<25} {spring:>22} {s.positive_work:>10.4g} {s.negative_work:>10.4g} "
        f"{s.net_work:>10.4g} {s.tuning_work:>10.4g} {s.rms_load:>10.4g}  "
        f"{_saving(s.saved_fraction)}"
    )


def _header(design: JointDesign) -> list[str]:
    u = design.units
    status = "feasible" if design.feasible else "INFEASIBLE (outside the compliance bounds)"
    k_status = "feasible" if design.springs.feasible else "INFEASIBLE (outside the bounds)"
    law = design.law
    closed = ("" if law.periodic else
              " (its schedule did not close over one cycle: the drift was removed)")
    sp = design.springs
    return [
        f"{design.dof} joint: period {design.period:.6g} s, {design.cycles} cycle(s) averaged, "
        f"{design.time.size - 1} points per cycle",
        f"  optimum constant compliance (Eq. 36): {design.compliance_opt:.6g} {u['c']}  [{status}]",
        f"  check, full-signal minimum of P3:     {design.compliance_direct:.6g} {u['c']}",
        f"  best constant spring within bounds:   {design.compliance_constant:.6g} {u['c']}",
        f"  parallel stiffness, least positive work: {sp.stiffness_opt:.6g} {u['k']}  "
        f"[{k_status}]; least mean squared load: {sp.stiffness_rms:.6g}",
        f"  load higher-harmonic share: {design.load_harmonics.higher_harmonic_share:.4g}; "
        f"savable fraction of the rigid drive (Fig. 4): {100 * design.savable_fraction:.2f} %",
        f"  paper's law (Eqs. 37-40): at lower bound {100 * law.fraction_lower:.1f} % of the "
        f"cycle, at upper bound {100 * law.fraction_upper:.1f} %,",
        f"    asks for negative compliance {100 * law.fraction_negative:.1f} %{closed}",
    ]


def _motor_line(design: JointDesign) -> str:
    m = design.motor
    assert m is not None
    ratio = "optimal" if m.gear_ratio is None else f"{m.gear_ratio:.4g} {design.units['n']}"
    carried = ("the whole fin's load" if design.whole_fin else
               f"{m.span:.4g} m of span times the per-metre load")
    return (f"  motor: K_t {m.torque_constant:.4g} N m/A, R {m.resistance:.4g} ohm, span "
            f"{m.span:.4g} m (the joint carries {carried}), gear ratio {ratio}, gear "
            f"efficiency {m.gear_efficiency:.3g}")


def _electrical_lines(design: JointDesign) -> list[str]:
    if design.electrical is None or design.motor is None:
        return []
    u = design.units
    per_metre = any(np.isfinite(d.energy.energy_per_metre) for d in design.electrical.values())
    lines = ["", _motor_line(design),
             f"  {'battery, per cycle':<25} {'energy J':>10} {'power W':>9} {'mech. J':>10} "
             f"{'copper J':>10} {'friction J':>10} {'gear J':>10} {'braking J':>10} "
             f"{'ratio ' + u['n']:>12} {'rms N m':>9} {'peak rad/s':>10}"
             + (f" {'J/m trav.':>10}" if per_metre else "") + "  saving"]
    for name in SCHEMES:
        d = design.electrical[name]
        e = d.energy
        ratio = f"{e.gear_ratio:.4g}{'*' if d.gear_ratio_at_bound else ''}"
        lines.append(
            f"  {name:<25} {e.energy:>10.4g} {e.energy / design.period:>9.4g} "
            f"{e.mechanical:>10.4g} {e.copper_loss:>10.4g} {e.friction_loss:>10.4g} "
            f"{e.gear_loss:>10.4g} {e.braking_loss:>10.4g} {ratio:>12} {e.rms_torque:>9.3g} "
            f"{e.peak_speed:>10.4g}" + (f" {e.energy_per_metre:>10.4g}" if per_metre else "")
            + f"  {_saving(e.saved_fraction)}")
    lines.append(f"  energies per cycle of {design.period:.6g} s for the whole span; power = "
                 "energy / period; mech. = the actuator's net work on the joint")
    for name in SCHEMES:
        text = exceeded_text(design.electrical[name].energy, design.motor)
        if text:
            lines.append(f"  {name}: {text}")
    if any(d.gear_ratio_at_bound for d in design.electrical.values()):
        lo, hi = GEAR_RATIO_LIMITS
        lines.append(f"  * gear ratio at a limit of the search ({lo:g} ... {hi:g}): nothing in "
                     "the motor model bounds it (give rotor_inertia, friction or a gear_ratio)")
    return lines


def _best_line(design: JointDesign) -> str:
    best = design.best
    if best.basis == "battery":
        return f"  best drive: {best}"
    return f"  best drive (mechanical cost, no motor given): {best}"


def format_design(design: JointDesign) -> str:
    """Human-readable multi-line summary of a :class:`JointDesign` for the command line.

    Parameters
    ----------
    design : JointDesign

    Returns
    -------
    str
        Text without a trailing newline.

    Examples
    --------
    The table that ``caudal spring`` prints::

        import numpy as np
        from caudal.drive import design_joint, format_design

        t = np.linspace(0.0, 1.0, 129)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        text = format_design(design_joint(t, x, 60.0 * x + np.sin(2 * np.pi * t)))
        assert text.startswith("lateral joint: period 1 s")
    """
    u = design.units
    lines = _header(design) + [
        "",
        f"  {'scheme':<25} {'spring':>22} {'positive':>10} {'negative':>10} {'net':>10} "
        f"{'tuning':>10} {'rms load':>10}  saving",
    ]
    for name in SCHEMES:
        lines.append(_scheme_row(name, _spring_text(design, name), design.scheme(name)))
    lines += [
        f"  work in {u['w']} per cycle, load in {u['f']}, C in {u['c']}, k in {u['k']}"
        f"{' (the whole fin)' if design.whole_fin else ''}; tuning cost: {design.tuning_cost}",
        "  saving = 1 - cost / rigid cost, cost = positive actuator work (+ positive tuning "
        "work when charged):",
        "  what a drive that cannot regenerate saves; 'savable' (Fig. 4) is the most any "
        "spring could save a drive",
        "  that pays for negative work as for positive work.",
    ]
    lines += _electrical_lines(design)
    lines.append(_best_line(design))
    if design.tuning_cost == "free":
        lines.append(
            f"  note: tuning is not charged, and the optimal schedule lets the tuning mechanism "
            f"supply {design.optimal.tuning_work:.4g} {u['w']};\n"
            "  charge it (tuning_cost='stored_energy') for a physical yardstick"
        )
    return "\n".join(lines)
