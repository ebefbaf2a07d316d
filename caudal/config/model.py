"""The resolved case: small frozen dataclasses, validated and with every default filled in.

Build one with :func:`caudal.config.load_case`, :func:`caudal.config.case_from_dict` or
:func:`caudal.config.default_case`; the physics objects it holds (the motion) are those of
:mod:`caudal.flow.kinematics`, so the simulation needs no second description of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import tomli_w

from caudal.config.joints import JointSpec
from caudal.config.motors import motor_to_dict
from caudal.config.robot import Robot, robot_to_dict
from caudal.drive.motor.model import Motor
from caudal.flow.kinematics import HarmonicMotion, ImpulsiveStart
from caudal.flow.planform import Planform

__all__ = ["Specified", "Fluid", "Foil", "Numerics", "Physics", "Case", "CaseMotion"]

CaseMotion = HarmonicMotion | ImpulsiveStart
"""The motions a case file gives (``motion.kind``)."""


Specified = tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class Fluid:
    """Fluid properties.

    Attributes
    ----------
    density : float
        rho [kg/m^3].
    speed : float
        Forward speed U of the foil [m/s]; the fluid is at rest at infinity.
    viscosity : float
        Kinematic viscosity nu [m^2/s] (only the optional viscous drag uses it).
    """

    density: float
    speed: float
    viscosity: float


@dataclass(frozen=True)
class Foil:
    """Foil geometry and inertia, and the fin's planform when it has a span.

    Attributes
    ----------
    chord : float
        c [m].
    thickness : float
        Maximum thickness / chord [-].
    pivot : float
        b* = b/c [-], pivot distance behind the leading edge over the chord.
    mass : float or None
        m [kg/m]; None when the fin's mass is given whole (``fin_mass``).
    inertia : float or None
        I_zz about the pivot [kg m^2/m]; None when the fin's is given whole (``fin_inertia``).
    x_cg : float
        x_G [m], centre of mass along the body axis from the pivot, positive forward (a fin's:
        the whole fin's).
    profile : str
        ``"joukowski"`` or ``"naca"`` (NACA 00tt section, closed trailing edge).
    span : float or None
        Fin span b [m], tip to tip; None: a 2-D section (per unit span, no tips). With a span,
        ``chord`` is the root chord, and ``mass`` and ``inertia`` are per metre of span,
        uniform along it, unless the fin's are given whole.
    planform : str
        ``"rectangular"``, ``"elliptic"`` or ``"tapered"`` (with a span).
    taper : float or None
        Tip chord / root chord of a tapered planform [-].
    fin_mass : float or None
        The whole fin's mass [kg] (with a span, instead of ``mass``).
    fin_inertia : float or None
        The whole fin's moment of inertia about the pivot axis [kg m^2] (with a span, instead
        of ``inertia``).
    """

    chord: float
    thickness: float
    pivot: float
    mass: float | None
    inertia: float | None
    x_cg: float
    profile: str = "joukowski"
    span: float | None = None
    planform: str = "rectangular"
    taper: float | None = None
    fin_mass: float | None = None
    fin_inertia: float | None = None

    @property
    def pivot_distance(self) -> float:
        """b = b* c [m], distance of the pivot behind the leading edge."""
        return self.pivot * self.chord

    def per_metre_mass_inertia(self) -> tuple[float, float]:
        """Mass [kg/m] and moment of inertia about the pivot [kg m^2/m] per metre of span, as a
        2-D section takes them: ``mass`` and ``inertia``, or the fin's ``fin_mass`` and
        ``fin_inertia`` over its span (their mean per metre)."""
        if self.mass is not None and self.inertia is not None:
            return self.mass, self.inertia
        assert self.fin_mass is not None and self.fin_inertia is not None and self.span
        return self.fin_mass / self.span, self.fin_inertia / self.span

    def fin_mass_inertia(self) -> tuple[float, float]:
        """The whole fin's mass [kg] and moment of inertia about the pivot axis [kg m^2]:
        ``fin_mass`` and ``fin_inertia``, or ``mass`` and ``inertia`` (per metre, uniform along
        the span) times the span.

        Raises
        ------
        ValueError
            Without a span (a 2-D section has no whole fin).
        """
        if self.span is None:
            raise ValueError("a 2-D section (no foil.span) has no whole fin's mass or inertia")
        if self.fin_mass is not None and self.fin_inertia is not None:
            return self.fin_mass, self.fin_inertia
        mass, inertia = self.per_metre_mass_inertia()
        return mass * self.span, inertia * self.span

    def planform_of(self) -> Planform | None:
        """The fin's :class:`caudal.flow.planform.Planform`, None without a span."""
        if self.span is None:
            return None
        return Planform(self.span, self.chord, self.planform, self.taper or 1.0)


@dataclass(frozen=True)
class Numerics:
    """Resolved numerical parameters.

    Every ``[numerics]`` key outside the exclusive groups is a field of the same name (None where
    it does not apply to the motion kind); the groups are resolved into ``duration``,
    ``time_step`` and ``steps``.

    Attributes
    ----------
    duration : float
        Requested simulated time [s].
    time_step : float
        dt [s].
    steps : int
        Number of time steps to take, ``ceil(duration / time_step)`` (exact when they divide).
    cycles : float or None
        Motion cycles in ``duration`` (harmonic motion), else None.
    steps_per_cycle : float or None
        ``period / time_step`` (harmonic motion), else None.
    average_cycles : int or None
        Whole final cycles used for the metrics (harmonic motion), else None.
    core_radius : float
        Vortex-blob core radius / chord [-].
    release_fraction : float
        Release position of new vortices [-] (see docs/conventions.md).
    wake_merge : bool
        Whether far-wake vortices may be merged.
    wake_method : str
        ``"auto"``, ``"direct"`` or ``"tree"``: how the wake sums are computed.
    threads : int
        Threads of the direct wake sum.
    periodic_tolerance : float or None
        When a harmonic run may stop early (:class:`caudal.flow.periodic.PeriodicStop`; 0: never),
        else None.
    span_stations : int
        Strips per half span of the lifting-line model.
    chordwise_panels, spanwise_panels : int
        Rings along the chord and across the span of the vortex lattice.
    lattice_ring_length : float
        The vortex lattice's time step as the ring it sheds over the mean chord, U dt / c.
    specified : tuple of (str, object)
        The ``[numerics]`` keys as the case gave them (defaults filled in).
    """

    duration: float
    time_step: float
    steps: int
    cycles: float | None
    steps_per_cycle: float | None
    average_cycles: int | None
    core_radius: float
    release_fraction: float
    wake_merge: bool
    wake_method: str
    threads: int
    periodic_tolerance: float | None
    span_stations: int
    specified: Specified
    chordwise_panels: int = 12
    spanwise_panels: int = 12
    lattice_ring_length: float = 0.125


@dataclass(frozen=True)
class Physics:
    """Optional physics beyond the inviscid model; every option is off by default.

    Attributes
    ----------
    viscous_drag : bool
        Quasi-steady profile drag of the section (:mod:`caudal.flow.drag`).
    leading_edge_shedding : bool
        Vortices released off the leading edge (:mod:`caudal.flow.leading_edge`).
    finite_span : str or None
        ``"lifting_line"``, ``"strip"`` or ``"vortex_lattice"`` with a fin span
        (:mod:`caudal.flow.lifting_line`, :mod:`caudal.flow.lattice`); None without one.
    span_control : str
        Where the lifting line takes its 3-D correction: ``"line"`` or ``"three_quarter"``.
    """

    viscous_drag: bool = False
    leading_edge_shedding: bool = False
    finite_span: str | None = None
    span_control: str = "line"


@dataclass(frozen=True)
class Case:
    """A fully validated and resolved case.

    Build one with :func:`load_case`, :func:`case_from_dict` or :func:`default_case`.
    """

    fluid: Fluid
    foil: Foil
    motion: CaseMotion
    numerics: Numerics
    motion_keys: Specified
    """The ``[motion]`` keys as the case gave them (defaults filled in), e.g. ``h_star``,
    ``alpha0_deg``, ``st_te``; :meth:`to_dict` writes these back (the motion's derived values,
    frequency and theta0, are in :meth:`derived`)."""
    drive: tuple[tuple[str, Motor], ...] = ()
    """``(("sway", Motor), ("yaw", Motor))``: the optional ``[drive.*]`` motor tables
    (:mod:`caudal.config.motors`); the physics never reads them, the spring design prices them."""
    joints: tuple[JointSpec, ...] = ()
    """The free joints (:class:`caudal.config.joints.JointSpec`) of ``[joints.*]``; empty when every
    joint follows ``[motion]`` (the default)."""
    physics: Physics = Physics()
    """The optional physics of ``[physics]`` (all off by default)."""
    robot: Robot | None = None
    """The robot of ``[robot]`` (:mod:`caudal.config.robot`): body drag, battery, whether it
    swims free; None without one."""

    @property
    def motors(self) -> dict[str, Motor]:
        """``{"sway": Motor, "yaw": Motor}`` for the joints that have a ``[drive.*]`` table."""
        return dict(self.drive)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Every key of the case, defaults filled in, as plain TOML-writable values.

        ``case_from_dict(case.to_dict()) == case``. Within each exclusive group the key the case
        gave (or the default key) is written, so derived values (frequency, theta0) are not
        repeated here; see :meth:`derived`.
        """
        out: dict[str, dict[str, Any]] = {
            "fluid": _table(self.fluid),
            "foil": {k: v for k, v in _table(self.foil).items()
                     if self.foil.span is not None or k != "planform"},  # 2-D: no planform
            "motion": dict(self.motion_keys),
            "numerics": dict(self.numerics.specified),
            "physics": {k: v for k, v in _table(self.physics).items()
                        if self.foil.span is not None or k != "span_control"},
        }
        if self.drive:  # absent when not given, so that cases without motors keep their keys
            out["drive"] = {name: motor_to_dict(motor) for name, motor in self.drive}
        if self.joints:  # absent when every joint is prescribed
            out["joints"] = {j.name: j.to_dict() for j in self.joints}
        if self.robot is not None:  # absent without a robot
            out["robot"] = robot_to_dict(self.robot)
        return out

    def to_toml(self) -> str:
        """:meth:`to_dict` as TOML text."""
        return tomli_w.dumps(self.to_dict())

    def derived(self) -> dict[str, float | int | str]:
        """Quantities derived while resolving the case, with their units in the names."""
        n = self.numerics
        out: dict[str, float | int | str] = {"kind": self.motion.kind}
        if isinstance(self.motion, HarmonicMotion):
            m = self.motion
            out |= {
                "frequency_hz": m.frequency,
                "period_s": m.period,
                "h0_m": m.h0,
                "theta0_deg": math.degrees(m.theta0),
                "phase_deg": math.degrees(m.phase),
            }
            assert n.cycles is not None and n.steps_per_cycle is not None
            out |= {"cycles": n.cycles, "steps_per_cycle": n.steps_per_cycle}
        else:
            out |= {
                "alpha_deg": math.degrees(self.motion.alpha),
                "chords": n.duration * self.fluid.speed / self.foil.chord,
            }
        out |= {"duration_s": n.duration, "time_step_s": n.time_step, "steps": n.steps}
        return out


def _table(section: Fluid | Foil | Physics) -> dict[str, Any]:
    """The fields of a section as case-file keys; None (a key not given) is left out."""
    return {f.name: getattr(section, f.name) for f in fields(section)
            if getattr(section, f.name) is not None}
