"""Validation of the finite-span model (:mod:`caudal.flow.lifting_line`) against independent
results: the steady lifting line (elliptic exactly, rectangular by Glauert's series), the
harmonic unsteady lifting line of Sclavounos (1987) at small amplitude, 3-D panels
(PteraSoftware) on the paper's motion, and the 2-D limit.

Each function builds its cases from the paper's (:mod:`caudal.config.paper`) and runs them
through :func:`caudal.simulation.simulate`; the tests assert on the numbers and
``docs/validation.md`` (section 8) is written from them.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any, cast

import numpy as np

from caudal.config.model import Case
from caudal.config.overrides import apply_values
from caudal.config.paper import PAPER_CASE, paper_case
from caudal.config.parse import case_from_dict
from caudal.drive.harmonics import cycle_window
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.linear_span import Shape, glauert_lift_slope, ullt_lift
from caudal.flow.planform import Planform
from caudal.flow.theodorsen import Oscillation
from caudal.simulation import HarmonicMetrics, simulate
from caudal.simulation.build import build_foil

__all__ = ["section_lift_slope", "SteadyFin", "steady_fin", "UnsteadyLift", "unsteady_lift",
           "PanelReference", "panel_reference", "panel_ratios", "SteadySlope", "steady_slopes",
           "span_coefficients", "ratios", "span_ratios", "panel_step_change", "two_d_limit",
           "station_convergence", "PANEL_DATA", "STEADY_PANEL_DATA"]

_FLUID, _FOIL = PAPER_CASE["fluid"], PAPER_CASE["foil"]
PANEL_DATA = "data/pterasoftware/reference.csv"
"""PteraSoftware's unsteady runs of the paper's motion (package data; its README gives the
provenance)."""
STEADY_PANEL_DATA = "data/pterasoftware/steady.csv"
"""PteraSoftware's steady lift slopes of flat rectangular fins
(``experiments/pterasoftware_steady.py``)."""


def section_lift_slope(thickness: float = float(_FOIL["thickness"])) -> float:
    """The 2-D steady lift slope a0 [1/rad] of caudal's Joukowski section: ``C_L = a0 sin
    alpha`` exactly, ``a0 = 8 pi a / c`` (a the circle radius)."""
    foil = build_foil(case_from_dict({"foil": {"thickness": thickness}}))
    return 8.0 * math.pi * foil.body.radius / foil.chord


def _planform_of(aspect_ratio: float, shape: str, taper: float | None) -> dict[str, Any]:
    """``[foil]`` keys of a fin of the paper's chord (the root chord) and aspect ratio."""
    chord = float(_FOIL["chord"])
    mean = {"rectangular": 1.0, "elliptic": math.pi / 4.0,
            "tapered": 0.5 * (1.0 + (taper or 1.0))}[shape]
    keys: dict[str, Any] = {"span": aspect_ratio * chord * mean, "planform": shape}
    if shape == "tapered":
        keys["taper"] = taper
    return keys


@dataclass(frozen=True)
class SteadyFin:
    """Long-time lift of an impulsively started fin against the steady lifting line.

    ``simulated``: C_L on the planform area, extrapolated to infinite time; ``reference``: the
    elliptic fin's ``C_l / (1 + a0 / (pi AR))`` or Glauert's series for another planform, with
    ``a0`` and ``C_l`` the section's own 2-D slope and lift."""

    aspect_ratio: float
    shape: str
    simulated: float
    reference: float

    @property
    def error(self) -> float:
        return abs(self.simulated / self.reference - 1.0)


def steady_fin(aspect_ratio: float, shape: str = "elliptic", taper: float | None = None,
               alpha_deg: float = 5.0, chords: float = 40.0, steps_per_chord: int = 20,
               stations: int = 4, thickness: float = float(_FOIL["thickness"]),
               control: str = "line") -> SteadyFin:
    """Impulsive start of a fin; the lift is extrapolated in ``1/s`` and ``1/s^2`` over the
    last half of the record, as for the 2-D section (:func:`caudal.validation.core.steady_lift`);
    ``control`` is ``physics.span_control``."""
    case = case_from_dict({
        "fluid": dict(_FLUID),
        "foil": {**_FOIL, **_planform_of(aspect_ratio, shape, taper), "thickness": thickness},
        "motion": {"kind": "impulsive", "alpha_deg": alpha_deg},
        "numerics": {"chords": chords, "steps_per_chord": steps_per_chord,
                     "span_stations": stations},
        "physics": {"span_control": control}})
    result = simulate(case)
    flow, area = result.flow, _area(case)
    q = 0.5 * case.fluid.density * case.fluid.speed**2 * area
    s = 2.0 * case.fluid.speed * flow.time / case.foil.chord
    sel = s > s[-1] / 2
    design = np.column_stack([np.ones(sel.sum()), 1 / s[sel], 1 / s[sel] ** 2])
    fit = np.linalg.lstsq(design, flow.force_y[sel] / q, rcond=None)[0]
    a0 = section_lift_slope(case.foil.thickness)
    lift_2d = a0 * math.sin(math.radians(alpha_deg))
    ar = case.foil.span**2 / area if case.foil.span else math.inf
    if shape == "elliptic":
        reference = lift_2d / (1.0 + a0 / (math.pi * ar))
    else:
        reference = lift_2d * glauert_lift_slope(ar, a0, cast(Shape, shape),
                                                 taper or 1.0).lift_slope / a0
    return SteadyFin(ar, shape, float(fit[0]), float(reference))


def _area(case: Case) -> float:
    planform = case.foil.planform_of()
    return planform.area if planform is not None else case.foil.chord


@dataclass(frozen=True)
class UnsteadyLift:
    """First harmonic of the lift of a rectangular fin in small-amplitude heave or pitch,
    caudal's and Sclavounos' (``C_L / (h0 / b)`` for heave, ``C_L / theta0`` for pitch, complex:
    ``|.|`` the amplitude, the argument the phase by which the lift leads the motion)."""

    aspect_ratio: float
    motion: str
    k: float
    simulated: complex
    reference: complex

    @property
    def amplitude_error(self) -> float:
        return abs(abs(self.simulated) / abs(self.reference) - 1.0)

    @property
    def phase_error_deg(self) -> float:
        return float(abs(np.degrees(np.angle(self.simulated / self.reference))))


def unsteady_lift(aspect_ratio: float, motion: str, k: float, amplitude: float = 0.02,
                  thickness: float = 0.01, pivot: float = 0.25, steps_per_cycle: int = 128,
                  wake_semichords: float = 60.0) -> UnsteadyLift:
    """caudal's finite-span fin against Sclavounos' unsteady lifting-line theory
    (:func:`caudal.flow.linear_span.ullt_lift`, strips with the downwash's added mass), a thin
    rectangular fin in heave (``amplitude`` h0/c) or pitch about ``pivot`` chords (``amplitude``
    rad), at ``k = w c / (2 U)``; enough cycles (at least 6) for the wake to reach
    ``wake_semichords``."""
    c, u = float(_FOIL["chord"]), float(_FLUID["speed"])
    frequency = k * 2.0 * u / c / (2.0 * math.pi)
    cycles = max(6, math.ceil(wake_semichords * k / (2.0 * math.pi)))
    heave = motion == "heave"
    case = paper_case(values={
        **{f"foil.{key}": value for key, value in
           _planform_of(aspect_ratio, "rectangular", None).items()},
        "foil.thickness": thickness, "foil.pivot": pivot, "motion.frequency": frequency,
        "motion.h_star": amplitude if heave else 0.0,
        "motion.theta0_deg": 0.0 if heave else math.degrees(amplitude), "motion.phase_deg": 0.0,
        "numerics.cycles": cycles, "numerics.steps_per_cycle": steps_per_cycle})
    result = simulate(case)
    flow = result.flow
    q = 0.5 * case.fluid.density * u**2 * _area(case)
    window = cycle_window(flow.time, 1.0 / frequency, 2)
    lift, phase = window.harmonics(flow.force_y / q).harmonic(1)
    norm = amplitude * 2.0 if heave else amplitude  # h0 / b = 2 h*; theta0 [rad]
    simulated = complex(lift * np.exp(1j * phase) / norm)
    reference = ullt_lift(k, aspect_ratio, cast(Oscillation, motion), pivot,
                          added_mass="corrected").lift
    return UnsteadyLift(aspect_ratio, motion, k, simulated, complex(reference))


@dataclass(frozen=True)
class PanelReference:
    """PteraSoftware's mean C_T and C_P of a rectangular fin on the paper's motion (``case``
    ``"paper"``) or its sway alone (``"heave"``) in the continuum limit of its scheme: the fit
    ``X(nc, n) = X0 + a (40 / n) + b (6 / nc)`` to the runs of the base spanwise mesh and the
    prescribed wake with ``nc`` = 6 or 12 chordwise panels and ``n`` = 40, 80 or 160 steps per
    cycle (package data, :data:`PANEL_DATA`; its README gives the provenance)."""

    case: str
    aspect_ratio: float
    C_T: float
    C_P: float
    runs: int
    residual: float
    """Largest absolute residual of the two fits."""


_BASE_MESH = "clip(round(2*AR),8,32)"


def _panel_runs() -> list[dict[str, str]]:
    text = resources.files("caudal").joinpath(PANEL_DATA).read_text(encoding="utf-8")
    return [row for row in csv.DictReader(text.splitlines())
            if row["wake"] == "prescribed" and row["spanwise_rule"] == _BASE_MESH
            and row["chordwise_spacing"] == "uniform" and row["spanwise_spacing"] == "cosine"
            and row["chordwise_panels"] in ("6", "12")
            and row["steps_per_cycle"] in ("40", "80", "160")]


def panel_reference(case: str, aspect_ratio: float) -> PanelReference:
    """The continuum-limit PteraSoftware numbers of one fin (:class:`PanelReference`)."""
    rows = [r for r in _panel_runs()
            if r["case"] == case and float(r["aspect_ratio"]) == aspect_ratio]
    if len(rows) < 3:
        raise ValueError(f"no PteraSoftware runs enough for {case!r} at AR {aspect_ratio}")
    design = np.array([[1.0, 40.0 / float(r["steps_per_cycle"]),
                        6.0 / float(r["chordwise_panels"])] for r in rows])
    fits, residual = [], 0.0
    for name in ("C_T", "C_P"):
        values = np.array([float(r[name]) for r in rows])
        coefficients = np.linalg.lstsq(design, values, rcond=None)[0]
        residual = max(residual, float(np.max(np.abs(design @ coefficients - values))))
        fits.append(float(coefficients[0]))
    return PanelReference(case, aspect_ratio, fits[0], fits[1], len(rows), residual)


def panel_ratios(case: str, aspect_ratios: Sequence[float] = (2.0, 4.0),
                 reference: float = 8.0) -> dict[float, tuple[float, float]]:
    """PteraSoftware's continuum C_T and C_P over those of the ``reference`` aspect ratio:
    ``{AR: (C_T ratio, C_P ratio)}``, as :func:`span_ratios`."""
    base = panel_reference(case, reference)
    out = {}
    for ar in aspect_ratios:
        fin = panel_reference(case, ar)
        out[ar] = (fin.C_T / base.C_T, fin.C_P / base.C_P)
    return out


@dataclass(frozen=True)
class SteadySlope:
    """The steady lift slope of a rectangular fin over its section's 2-D slope: PteraSoftware's
    flat fin (over 2 pi) and caudal's thin fin with each control-point rule."""

    aspect_ratio: float
    panels: float
    line: float
    three_quarter: float


def steady_slopes(thickness: float = 0.01) -> tuple[SteadySlope, ...]:
    """:class:`SteadySlope` at every aspect ratio of :data:`STEADY_PANEL_DATA` (caudal's fin of
    ``thickness`` started impulsively at 2 degrees, :func:`steady_fin`)."""
    text = resources.files("caudal").joinpath(STEADY_PANEL_DATA).read_text(encoding="utf-8")
    a0, alpha = section_lift_slope(thickness), math.radians(2.0)
    out = []
    for row in csv.DictReader(text.splitlines()):
        ar = float(row["aspect_ratio"])
        ours = [steady_fin(ar, "rectangular", alpha_deg=2.0, thickness=thickness,
                           control=control).simulated / (a0 * math.sin(alpha))
                for control in ("line", "three_quarter")]
        out.append(SteadySlope(ar, float(row["lift_slope_alpha2"]) / (2.0 * math.pi), *ours))
    return tuple(out)


def _coefficients(case: Case) -> tuple[float, float]:
    """Mean C_T and C_P of a harmonic case."""
    metrics = simulate(case).metrics
    assert isinstance(metrics, HarmonicMetrics)
    return float(metrics.C_T), float(metrics.C_P)


def span_coefficients(aspect_ratios: Sequence[float] = (2.0, 4.0, 8.0), st_te: float = 0.3,
                      heave_only: bool = False, values: Mapping[str, Any] | None = None
                      ) -> dict[float, tuple[float, float]]:
    """caudal's mean C_T and C_P (on the planform area) of rectangular fins of the paper's chord
    on the paper's motion (or, ``heave_only``, its sway alone at the same frequency):
    ``{AR: (C_T, C_P)}``."""
    numbers = {}
    for ar in aspect_ratios:
        keys = {f"foil.{key}": value for key, value in
                _planform_of(ar, "rectangular", None).items()} | dict(values or {})
        case = _sway_case(st_te, keys) if heave_only else paper_case(st_te, keys)
        numbers[ar] = _coefficients(case)
    return numbers


def ratios(numbers: Mapping[float, tuple[float, float]], reference: float = 8.0
           ) -> dict[float, tuple[float, float]]:
    """``{AR: (C_T, C_P)}`` over the ``reference`` aspect ratio's."""
    base = numbers[reference]
    return {ar: (ct / base[0], cp / base[1]) for ar, (ct, cp) in numbers.items()}


def span_ratios(aspect_ratios: Sequence[float] = (2.0, 4.0, 8.0), reference: float = 8.0,
                st_te: float = 0.3, heave_only: bool = False,
                values: Mapping[str, Any] | None = None) -> dict[float, tuple[float, float]]:
    """:func:`span_coefficients` over those of the ``reference`` aspect ratio:
    ``{AR: (C_T ratio, C_P ratio)}``."""
    numbers = span_coefficients(sorted({*aspect_ratios, reference}), st_te, heave_only, values)
    return {ar: r for ar, r in ratios(numbers, reference).items() if ar in aspect_ratios}


def panel_step_change(case: str = "paper", aspect_ratio: float = 8.0) -> tuple[float, float]:
    """PteraSoftware's own time-step convergence: the relative change of its C_T and C_P from
    40 to 80 steps per cycle (6 chordwise panels, the base mesh)."""
    rows = {r["steps_per_cycle"]: r for r in _panel_runs() if r["case"] == case
            and float(r["aspect_ratio"]) == aspect_ratio and r["chordwise_panels"] == "6"}
    a, b = rows["40"], rows["80"]
    return (float(b["C_T"]) / float(a["C_T"]) - 1.0, float(b["C_P"]) / float(a["C_P"]) - 1.0)


def _sway_case(st_te: float, values: Mapping[str, Any]) -> Case:
    """The paper's sway alone, at the frequency and amplitude of the paper's case at
    ``st_te`` (the yaw amplitude 0)."""
    motion = paper_case(st_te).motion
    assert isinstance(motion, HarmonicMotion)
    frequency = motion.frequency
    data = {k: dict(v) for k, v in PAPER_CASE.items()}
    data["motion"] = {"kind": "harmonic", "h_star": data["motion"]["h_star"],
                      "theta0_deg": 0.0, "frequency": frequency}
    return case_from_dict(apply_values(data, dict(values)))


def two_d_limit(aspect_ratio: float = 1000.0, st_te: float = 0.3) -> tuple[float, float]:
    """Relative change of C_T and C_P from the 2-D section to a rectangular fin of large
    aspect ratio on the paper's motion."""
    keys = {f"foil.{key}": value for key, value in
            _planform_of(aspect_ratio, "rectangular", None).items()}
    two, fin = (_coefficients(paper_case(st_te, values)) for values in ({}, keys))
    return fin[0] / two[0] - 1.0, fin[1] / two[1] - 1.0


def station_convergence(aspect_ratio: float = 1.5, shape: str = "rectangular",
                        taper: float | None = None, coarse: int = 4, fine: int = 8,
                        st_te: float = 0.3) -> tuple[float, float]:
    """Relative change of C_T and C_P from ``coarse`` to ``fine`` strips per half span, the
    paper's motion."""
    keys = {f"foil.{key}": value for key, value in _planform_of(aspect_ratio, shape,
                                                                taper).items()}
    a, b = (_coefficients(paper_case(st_te, {**keys, "numerics.span_stations": n}))
            for n in (coarse, fine))
    return a[0] / b[0] - 1.0, a[1] / b[1] - 1.0


def planform(aspect_ratio: float, shape: str = "rectangular",
             taper: float | None = None) -> Planform:
    """The fin of the paper's chord with that aspect ratio (:func:`steady_fin` and the rest)."""
    keys = _planform_of(aspect_ratio, shape, taper)
    return Planform(keys["span"], float(_FOIL["chord"]), shape, taper or 1.0)
