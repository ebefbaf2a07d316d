"""The result of one joint's spring design: :class:`JointDesign` and its units.

Made by :func:`caudal.drive.design.design_joint`, rendered by
:func:`caudal.drive.design_text.format_design`; the energy accounting is described in
``docs/energy.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.drive.compliance import FirstHarmonicPower
from caudal.drive.energy import SchemeEnergy
from caudal.drive.harmonics import Harmonics
from caudal.drive.motor.model import Motor, carrying
from caudal.drive.motor.model import battery_power as motor_battery_power
from caudal.drive.schemes import SCHEMES, SERIES_SCHEMES, BestDrive, ParallelDesign
from caudal.drive.search import CycleGrid, ElectricalDesign
from caudal.drive.variable import LawResult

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
__all__ = ["UNITS", "WHOLE_FIN_UNITS", "JointDesign"]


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
