"""A run is valid or it says so: the physics checks of every run, against documented tolerances.

:mod:`caudal.flow.checks` measures seven residuals of a flow simulation (impulse against surface
pressure, Kutta residual, Kelvin's theorem, vortex speed against body speed, cycle-to-cycle
periodicity of the loads, their half-cycle mirror symmetry, and the power balance). This module
holds their tolerances, observes a run and raises :class:`caudal.errors.DivergenceError` (exit
status 3 from the command line, nothing written) when one is exceeded.

Tolerances (:data:`TOLERANCES`), calibrated on the default case at 20 ... 256 steps per cycle,
on the paper's study (St_TE = 0.1 ... 0.5), on pure sway, pure yaw, a flat plate, phase 0 and
the release fractions and core radii the case schema allows:

- ``impulse_pressure`` 0.75 (body-normal force): largest seen in valid runs 0.25 (20 steps per
  cycle, the coarsest allowed, with release fraction 0.1; the two routes differ to first order
  in the step: about 2.3 / steps per cycle), 0.006 at 256 steps per cycle. A guard against gross
  errors of the impulse bookkeeping; it does not see the release-point errors (the two routes
  share the wake).
- ``kutta`` 1e-8 and ``kelvin`` 1e-9: both are round-off (<= 1e-15) in every valid run; larger
  values mean an ill-conditioned shedding solve or circulation lost by the wake management.
- ``vortex_speed`` 50: largest seen in valid runs 7.2 (phase 0, the trailing edge sweeping
  fastest); a vortex released or cored far below the step's resolution reaches 200 ... 1e5
  (the reproductions of issue 12).
- ``periodicity`` 0.3: largest seen 0.089 (20 steps per cycle, St_TE = 0.52, h* = 0.81, in a
  scan of 160 random cases over the allowed ranges), 0.001 at 256; measured only with at least
  three cycles (the first is the start-up transient). Like ``impulse_pressure`` a guard against
  gross failures: the issue's reproductions were periodic.

The scan (random motions, profiles, pivots, release fractions and core radii at 20 to 64 steps
per cycle) met no refusal of those five; its largest values are those above or smaller.

The two checks of issue 22 (``experiments/check_calibration.py`` measures every value quoted
here):

- ``symmetry`` 0.1: largest seen on the default case at 20 ... 256 steps per cycle 0.019 (at 20;
  0.003 at 256), on the paper's study 0.034 (St_TE = 0.1 ... 0.5, both signs of phi, default
  numerics; 0.021 with its quick numerics, 3 cycles of 64 steps), on variations of the default
  case 0.063 (h* = 0.25 at St_TE = 0.6; pure sway, pure yaw, flat plate, NACA section, pivot at
  either edge, phase 0 and 180 deg, leading-edge shedding, profile drag, release fractions 0.1
  and 1, core radii 1e-4 and 0.2, St_TE up to 1.2: at most 0.056). Refused: the issue's St_TE = 2
  with core 1e-4 and release 0.1 (0.22 at 256 steps per cycle, C_T 3.13; 0.18 at 3 cycles of 64,
  C_T 1.15; 0.14 at 512, C_T 4.14), St_TE = 2 with the default numerics (0.18; its C_T moves
  from 5.5 to 6.1 to 7.3 at 64, 256 and 512 steps and from 2.9 to 11 over the allowed release
  fractions), St_TE = 1.5 (0.16), and small fast sways (h* = 0.1 at St_TE = 0.6: 0.13 at 256
  and 512 steps per cycle; 0.07 at St_TE = 0.5), where the wake loses its symmetry gradually.
  The scan of 159 random cases at 20 ... 64 steps per cycle refuses 2 (0.21, 0.12): both with the
  pivot near the trailing edge (b* = 0.995, 0.916) and a tiny sway (h* = 0.06, 0.03), so that
  St_TE = 0.45 and 0.34 ask for frequencies near 16 and 11 Hz, the leading edge sweeping at many
  times the forward speed. Its next values are 0.096 and 0.077.
- ``power_balance`` 0: no valid run creates energy; largest seen -0.016 (random scan), -0.13
  (variations), -0.21 (study), -0.27 (default case). Refused: h* = 1e4, the issue's 1 km sway at
  6e-5 Hz, which tends to the quasi-steady limit of efficiency 1, where the step's error
  (efficiency 1.0008 at 128 steps per cycle, 1.0002 at 256, 1.00002 at 512: a second-order
  error converging to 1 from above) exceeds the share of the power the wake takes (residual
  +1.8e-4 at 256); h* = 1e3 at 128 steps (efficiency 1.0005; at 256 it passes with 0.99985).
"""

from __future__ import annotations

import math

from caudal.config.model import Case
from caudal.errors import DivergenceError
from caudal.flow.checks import (
    CheckRecorder,
    FlowChecks,
    flow_checks,
    power_balance_error,
    sample_steps,
)
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.march import FlowSettings, Foil
from caudal.flow.solver import FlowResult
from caudal.quantities.entries import CHECKS
from caudal.simulation.build import sampled_steps
from caudal.simulation.metrics import coefficients, power_scale

__all__ = ["TOLERANCES", "HINTS", "recorder_for", "check_flow", "check_value", "power_balance",
           "ROUND_OFF"]

ROUND_OFF = 1e-9
"""Loads below this fraction of the dynamic-pressure load ``rho U^2 c / 2`` [N/m] are round-off
to the impulse-pressure, periodicity and symmetry checks (a foil that does not move)."""

TOLERANCES: dict[str, float] = {
    "impulse_pressure": 0.75,
    "kutta": 1e-8,
    "kelvin": 1e-9,
    "vortex_speed": 50.0,
    "periodicity": 0.3,
    "symmetry": 0.1,
    "power_balance": 0.0,
}
"""Largest accepted value of each residual of :class:`caudal.flow.checks.FlowChecks` [-]."""

HINTS: dict[str, str] = {
    "symmetry": "the step does not resolve this wake, or the wake is not periodic; a smaller "
                "time step and more cycles may help, but at high Strouhal numbers (the edge "
                "sweeping several times faster than the foil advances) the method may not "
                "converge at all (docs/case-file.md, Run checks)",
    "power_balance": "the step's error exceeds the energy the wake takes (efficiency would be "
                     "above 1): use a smaller time step",
}
"""What to do when a check fails, where it is not the general advice of :data:`HINT`."""

HINT = ("use a smaller time step or keep numerics.core_radius and numerics.release_fraction "
        "near their defaults")
"""What to do when a check fails."""


def recorder_for(case: Case, foil: Foil, settings: FlowSettings) -> CheckRecorder:
    """The solver observer that samples what :func:`check_flow` needs for this case."""
    centres = sample_steps(sampled_steps(case, settings.n_steps), case.numerics.steps_per_cycle)
    return CheckRecorder(foil, centres, settings.core_radius)


def power_balance(case: Case, flow: FlowResult) -> float:
    """The ``power_balance`` residual of a harmonic run over the cycles its metrics average
    (NaN for an impulsive start, which has no power input)."""
    motion = case.motion
    if not isinstance(motion, HarmonicMotion):
        return float("nan")
    rho, speed, chord = case.fluid.density, case.fluid.speed, case.foil.chord
    cycles = int(case.numerics.average_cycles or 1)
    _, _, c_t, c_p = coefficients(flow, density=rho, speed=speed, chord=chord,
                                  frequency=motion.frequency, average_cycles=cycles)
    scale = power_scale(flow, density=rho, speed=speed, chord=chord,
                        frequency=motion.frequency, average_cycles=cycles)
    return power_balance_error(c_t, c_p, scale)


def check_flow(case: Case, flow: FlowResult, recorder: CheckRecorder,
               balance: bool = True) -> FlowChecks:
    """Evaluate the checks of a finished run and hold them to :data:`TOLERANCES`.

    ``balance=False`` leaves out ``power_balance`` (NaN): a strip of a finite-span fin
    exchanges energy with the others through the 3-D flow, so only the whole fin's power
    balances (:func:`check_value` on :func:`power_balance` of the fin's loads).

    Raises
    ------
    caudal.errors.DivergenceError
        Naming the first check beyond its tolerance, its value and the tolerance.
    """
    floor = ROUND_OFF * 0.5 * case.fluid.density * case.fluid.speed**2 * case.foil.chord
    values = flow_checks(recorder, flow, case.fluid.density, case.numerics.steps_per_cycle,
                         power_balance(case, flow) if balance else float("nan"), floor)
    for name, value in values.as_dict().items():
        check_value(name, value)
    return values


def check_value(name: str, value: float) -> None:
    """Hold one check's residual to its tolerance (NaN: not applicable).

    Raises
    ------
    caudal.errors.DivergenceError
        Naming the check, its value and the tolerance.
    """
    limit = TOLERANCES[name]
    if not math.isnan(value) and not value <= limit:
        raise DivergenceError(
            f"run check {name} failed: {CHECKS[name]} ({name} = {value:.3g} > "
            f"{limit:g}); the result would be wrong: {HINTS.get(name, HINT)}")
