"""What one case produces: the typed result below the API, and its summary.

:class:`CaseResult` holds the case, the flow record, the typed metrics
(:class:`caudal.simulation.metrics.HarmonicMetrics` or ``SteadyMetrics``), the spring and drive
design of each joint (:class:`caudal.drive.JointDesign`), the run checks and notes; its
:meth:`CaseResult.summary` is ``summary.json``, whose every name is registered in
:mod:`caudal.quantities`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from caudal.config.model import Case
from caudal.drive import JointDesign, actuator_load
from caudal.drive.motor.model import motor_signals
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.solver import FlowResult
from caudal.quantities import unit as registered_unit
from caudal.simulation.metrics import Metrics
from caudal.simulation.robot import battery, body_drag
from caudal.version import __version__

if TYPE_CHECKING:  # pragma: no cover - the fin's run, imported where a fin is simulated
    from caudal.simulation.span import FinRun

__all__ = ["CaseResult", "design_summary"]

@dataclass(frozen=True)
class CaseResult:
    """Everything one case produces.

    Attributes
    ----------
    case : Case
        The resolved case.
    flow : FlowResult
        Load and motion histories.
    metrics : HarmonicMetrics or SteadyMetrics
        Scalar performance figures (:mod:`caudal.simulation.metrics`).
    lateral, rotational : JointDesign or None
        Spring design of each joint (harmonic motion only).
    inertial_force, inertial_moment : ndarray
        F_i [N/m] and M_i [N m/m] of the foil's own mass (Eqs. 12-17, 20-21).
    wall_seconds : float
        Wall time of the flow simulation [s].
    checks : dict
        Residuals of the run checks (:mod:`caudal.simulation.checks`), all within their
        tolerances.
    notes : tuple of str
        What the reader must know to read the result (a joint that does not move, an
        efficiency that is not defined).
    free_joints : dict
        With free joints (:mod:`caudal.simulation.free`): the summary's ``realised`` motion and
        ``free_joints`` energies; empty otherwise.
    fin : FinRun or None
        With a span (``foil.span``): the fin's run (planform, model, strips); the flow's loads,
        the inertial loads and the metrics are then the whole fin's [N, N m, W]
        (:data:`caudal.quantities.PER_SPAN`), and so are the joint designs.
    self_propulsion : dict
        With ``robot.self_propelled``: the search's table (:func:`caudal.simulation.robot.
        self_propel`); the case is then the one at the found speed. Empty otherwise.
    free_swimming : dict
        With ``robot.free_swimming``: the free body's table (:func:`caudal.simulation.
        free_swim.swim_free`); the rest of the result is then the clamped body's at the free
        mean speed. Empty otherwise.
    body_motion : dict
        With ``robot.free_swimming``: the body's motion, columns on the flow's time (the free
        march's last cycles shifted by whole periods). Empty otherwise.
    """

    case: Case
    flow: FlowResult
    metrics: Metrics
    lateral: JointDesign | None
    rotational: JointDesign | None
    inertial_force: NDArray[np.float64]
    inertial_moment: NDArray[np.float64]
    wall_seconds: float
    checks: dict[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    free_joints: dict[str, Any] = field(default_factory=dict)
    fin: FinRun | None = None
    self_propulsion: dict[str, Any] = field(default_factory=dict)
    free_swimming: dict[str, Any] = field(default_factory=dict)
    body_motion: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    @property
    def whole_fin(self) -> bool:
        """Whether the loads are the whole fin's (a case with a span)."""
        return self.fin is not None

    def unit(self, name: str) -> str:
        """The unit of output ``name`` in this result: the registry's
        (:mod:`caudal.quantities`), of the whole fin where :attr:`whole_fin`."""
        return registered_unit(name, self.whole_fin)

    def _columns(self, columns: dict[str, NDArray[np.float64]]
                 ) -> dict[str, tuple[NDArray[np.float64], str]]:
        """Named arrays with their units from the registry."""
        return {name: (values, self.unit(name)) for name, values in columns.items()}

    @property
    def actuator_force(self) -> NDArray[np.float64]:
        """F_a = F_i - Y [N/m], the lateral drive load with a rigid connection (Eq. 20)."""
        return actuator_load(self.inertial_force, self.flow.force_y)  # Eq. (20)

    @property
    def actuator_moment(self) -> NDArray[np.float64]:
        """M_a = M_i - M [N m/m], the rotational drive load (Eq. 21)."""
        return actuator_load(self.inertial_moment, self.flow.moment)  # Eq. (21)

    def summary(self) -> dict[str, Any]:
        """JSON-able summary: version, resolved case, derived motion, metrics, spring designs."""
        out: dict[str, Any] = {"version": __version__, "case": self.case.to_dict(),
                               "whole_fin": self.whole_fin}
        m = self.case.motion
        if isinstance(m, HarmonicMotion):
            out.update(frequency_hz=m.frequency, theta0_deg=math.degrees(m.theta0),
                       h0=m.h0, period=m.period)
            out.update(self._realised_amplitudes())
        out.update(self.metrics.as_dict())
        time_step, per_cycle = self._time_step()
        out["numerics"] = {"time_step": time_step,
                           "steps": self.flow.time.size - 1,
                           "vortices_at_end": self.flow.n_vortices,
                           "vortices_merged": self.flow.merged,
                           "body_hits": self.flow.body_hits,
                           "wall_seconds": self.wall_seconds}
        if per_cycle:  # fewer than numerics.cycles if it stopped early
            out["numerics"]["cycles_run"] = (self.flow.time.size - 1) / per_cycle
        for name, design in (("lateral", self.lateral), ("rotational", self.rotational)):
            if design is not None:
                out[name] = design_summary(design)
        out["checks"] = dict(self.checks)
        out["notes"] = list(self.notes)
        out.update(self.free_joints)
        if self.fin is not None:
            out.update(self._span_summary(self.fin))
        out.update(self._robot_summary())
        return out

    def _robot_summary(self) -> dict[str, Any]:
        """The forward speed, the body's drag, the battery table and the self-propulsion
        search (:mod:`caudal.simulation.robot`), where they apply."""
        out: dict[str, Any] = {"speed": self.case.fluid.speed}
        robot = self.case.robot
        if robot is not None and robot.has_drag:
            out["body_drag"] = body_drag(robot, self.case.fluid.speed, self.case.fluid.density)
        table, _ = battery(self)
        if table is not None:
            out["battery"] = table
        if self.self_propulsion:
            out["self_propulsion"] = dict(self.self_propulsion)
        if self.free_swimming:
            out["free_swimming"] = dict(self.free_swimming)
        return out

    def _time_step(self) -> tuple[float | None, float | None]:
        """The run's time step [s] and steps per cycle: the case's, or the vortex lattice's own
        (:func:`caudal.simulation.lattice.lattice_steps`, read off the record)."""
        n = self.case.numerics
        if self.fin is None or self.fin.model != "vortex_lattice" or self.flow.time.size < 2:
            return n.time_step, n.steps_per_cycle
        step = float(self.flow.time[1] - self.flow.time[0])
        m = self.case.motion
        return step, (m.period / step if isinstance(m, HarmonicMotion) else None)

    def _span_summary(self, fin: FinRun) -> dict[str, Any]:
        """Aspect ratio, planform area, the figures per metre of span, and the model."""
        pf = fin.planform
        out: dict[str, Any] = {"aspect_ratio": pf.aspect_ratio, "planform_area": pf.area}
        thrust, power = getattr(self.metrics, "thrust", None), getattr(self.metrics, "power", None)
        if thrust is not None and power is not None:
            out |= {"thrust_per_span": thrust / pf.span, "power_per_span": power / pf.span}
        span: dict[str, Any] = {"span": pf.span, "planform": pf.shape, "model": fin.model}
        if fin.strips is not None:
            span["stations"] = int(fin.strips.stations.z.size)
        return out | {"span": span}

    def _realised_amplitudes(self) -> dict[str, float]:
        """``h0`` and ``theta0_deg`` of the free joints: the realised first-harmonic amplitudes
        (a free joint's [motion] amplitude is not an input)."""
        realised = self.free_joints.get("realised", {})
        free = {spec.name for spec in self.case.joints}
        out = {}
        if "sway" in free:
            out["h0"] = float(realised["h_amplitude"])
        if "yaw" in free:
            out["theta0_deg"] = float(realised["theta_amplitude_deg"])
        return out

    def timeseries(self) -> dict[str, tuple[NDArray[np.float64], str]]:
        """Named columns with units: motion, loads, actuator loads and rigid-drive power."""
        f = self.flow
        fa, ma = self.actuator_force, self.actuator_moment
        columns = {
            "t": f.time, "h": f.heave, "theta": f.pitch, "X": f.force_x, "Y": f.force_y,
            "M": f.moment, "hdot": f.heave_velocity, "thetadot": f.pitch_velocity,
            "te_y": f.te_y, "shed_gamma": f.shed_gamma,
            **({"lesp": f.lesp} if f.lesp is not None else {}),
            **({"leading_gamma": f.leading_gamma} if f.leading_gamma is not None else {}),
            "F_i": self.inertial_force, "M_i": self.inertial_moment, "F_a": fa, "M_a": ma,
            "P_al_rigid": fa * f.heave_velocity, "P_ar_rigid": ma * f.pitch_velocity,
            **self._constant_spring_columns(),
            **self._motor_columns(),
            **self.body_motion,
        }
        return self._columns(columns)

    def spanwise(self) -> dict[str, tuple[NDArray[np.float64], str]]:
        """The lifting-line strips' histories, (time, station) arrays per unit span: bound
        circulation, onset (3-D correction) velocity and loads; empty without strips."""
        strips = self.fin.strips if self.fin is not None else None
        if strips is None:
            return {}
        return self._columns({"span_circulation": strips.circulation,
                              "span_onset": strips.onset, "span_X": strips.force_x,
                              "span_Y": strips.force_y, "span_M": strips.moment})

    def _motor_columns(self) -> dict[str, NDArray[np.float64]]:
        """Current, voltage and battery power of each joint's motor driving it rigidly, at the
        rigid drive's gear ratio (joints with a ``[drive.*]`` table only)."""
        f = self.flow
        out: dict[str, NDArray[np.float64]] = {}
        for design, v, a, load, side in (
                (self.lateral, f.heave_velocity, f.heave_acceleration, self.actuator_force, "l"),
                (self.rotational, f.pitch_velocity, f.pitch_acceleration, self.actuator_moment,
                 "r")):
            motor = design.drive_motor if design is not None else None
            if design is None or motor is None or design.electrical is None:
                continue
            ratio = design.electrical["rigid"].energy.gear_ratio
            sig = motor_signals(v, a, load, motor, ratio)
            out.update({f"I_a{side}_rigid": sig.current, f"V_a{side}_rigid": sig.voltage,
                        f"P_b{side}_rigid": sig.battery_power})
        return out

    def _constant_spring_columns(self) -> dict[str, NDArray[np.float64]]:
        """Actuator positions and power with the best constant spring of each moving joint."""
        f = self.flow
        out: dict[str, NDArray[np.float64]] = {}
        for design, x, load, name in ((self.lateral, f.heave, self.actuator_force, "h_a"),
                                      (self.rotational, f.pitch, self.actuator_moment,
                                       "theta_a")):
            if design is None:
                continue
            xa = x + design.compliance_constant * load  # Eqs. (18)-(19)
            out[name] = xa
            power = load * np.gradient(xa, f.time, edge_order=2)  # Eq. (28)
            out[f"P_{'al' if name == 'h_a' else 'ar'}_constant"] = power
        return out

    def cycle_signals(self) -> dict[str, tuple[NDArray[np.float64], str]]:
        """One phase-averaged cycle of each joint: load, compliance and actuator power per scheme.

        Sampled at the interval midpoints of the spring design's cycle grid (t from the start
        of the analysed cycle).
        """
        first = self.lateral or self.rotational
        if first is None:
            return {}
        cols: dict[str, NDArray[np.float64]] = {"t": first.time_mid - first.time[0]}
        for design, joint in ((self.lateral, "lateral"), (self.rotational, "rotational")):
            if design is None:
                continue
            load_mid = 0.5 * (design.load[1:] + design.load[:-1])
            cols[f"{joint}_load"] = load_mid
            for scheme in ("rigid", "constant", "variable", "optimal"):
                e = design.scheme(scheme)
                cols[f"{joint}_{scheme}_power"] = e.actuator_power
                if scheme in ("variable", "optimal") and \
                        e.tuning_power.size == e.actuator_power.size:
                    cols[f"{joint}_{scheme}_tuning_power"] = e.tuning_power
                if e.deflection.size == design.load.size:
                    d_mid = 0.5 * (e.deflection[1:] + e.deflection[:-1])
                    with np.errstate(divide="ignore", invalid="ignore"):
                        cols[f"{joint}_{scheme}_compliance"] = d_mid / load_mid
        return self._columns(cols)


def design_summary(design: JointDesign) -> dict[str, Any]:
    """JSON-able spring design of one joint: the ``caudal spring --json`` keys and diagnostics.

    Adds to :meth:`JointDesign.to_dict` the paper's savable fraction (Fig. 4), the best feasible
    constant compliance, the Eq. 36 cross-check, the share of higher harmonics in the load, how
    often the paper's law hits its bounds or asks for negative compliance, and each scheme's
    saving under the two other accountings (pays for negative work; ideal regeneration).
    """
    out = design.to_dict()
    for scheme in ("rigid", "constant", "variable", "optimal"):
        e = design.scheme(scheme)
        out[scheme].update(tuning_positive_work=float(e.tuning_positive_work),
                           saved_fraction_absolute=float(e.saved_fraction_absolute),
                           saved_fraction_regenerative=float(e.saved_fraction_regenerative))
    out.update(
        savable_fraction=float(design.savable_fraction),
        compliance_constant=float(design.compliance_constant),
        compliance_direct=float(design.compliance_direct),
        foil_work=float(design.foil_work),
        tuning_cost=design.tuning_cost,
        load_higher_harmonic_share=float(design.load_harmonics.higher_harmonic_share),
        law_fraction_negative=float(design.law.fraction_negative),
        law_fraction_lower=float(design.law.fraction_lower),
        law_fraction_upper=float(design.law.fraction_upper),
    )
    return out
