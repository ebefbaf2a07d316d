"""What the physics guarantees, measured after a run: residuals that a valid simulation keeps small.

Seven independent measures of one flow simulation, each a non-dimensional number:

- ``impulse_pressure``: the force by the impulse route (:mod:`caudal.flow.solver`) against the
  force by surface pressure (unsteady Bernoulli, :mod:`caudal.flow.pressure`) at a few sampled
  steps: the largest difference of the body-normal components over the RMS of ``|F|`` in the
  last cycle.  Both are exact consequences of the same potential, so they differ only by the
  time discretisation.  The chordwise component is left out: the pressure quadrature misses the
  leading-edge suction of a thin profile (a flat plate's is a concentrated force).
- ``kutta``: the circle-plane tangential velocity at the trailing edge after shedding,
  ``|Re(i zeta_TE dW/dzeta)|`` over ``U R`` (R the circle radius).  The shed vortex is solved
  to cancel it, so it is round-off unless that solve is ill-conditioned.
- ``kelvin``: the total wake circulation against the sum of the shed strengths,
  ``|sum Gamma_wake - sum Gamma_shed|`` over ``sum |Gamma_shed|`` (Kelvin's theorem: the bound
  circulation is minus the wake's, so the wake must keep all that was shed, less what the wall
  absorbed with leading-edge shedding; far-wake merging must conserve it).
- ``vortex_speed``: the fastest wake vortex at the sampled steps over the fastest point of the
  body surface (inertial frames).  Induced velocities of a wake that the body sheds scale with
  the body's speed; a vortex much faster than any surface point marks a near-singular encounter
  (a core radius or release distance far below the step's resolution).
- ``periodicity``: RMS difference of ``X + iY`` between the last two cycles over the RMS of
  ``|X + iY|`` in the last cycle (a periodic motion must give periodic loads once the starting
  vortex has gone).  NaN when fewer than three cycles are simulated (the first one is the
  start-up transient).
- ``symmetry``: RMS of ``F(t + T/2) - conj(F(t))``, ``F = X + iY``, over the last cycle, over
  the RMS of ``|F|``.  A symmetric section in harmonic sway and yaw is the mirror image of itself
  half a cycle later (h and theta change sign), so a periodic flow about it must repeat its loads
  mirrored: X(t + T/2) = X(t), Y(t + T/2) = -Y(t).  The step resolves the wake when it does;
  where the shed vortices interact too strongly for the step (high Strouhal numbers, an edge
  sweeping far faster than the foil advances) or the wake deflects, it does not, and the cycle
  means are then not those of the flow.  The half-cycle shift is exact (Fourier series of the
  last cycle); NaN under the same conditions as ``periodicity``.
- ``power_balance``: the mean thrust power T U less the mean power the foil delivers to the
  fluid P, over the mean of ``|Y hdot + M thetadot|``.  In inviscid flow the difference
  P - T U is the energy the wake carries away, which cannot be negative (Lighthill 1970; the
  Froude efficiency T U / P of a propulsor is at most 1), so a positive value is a broken energy
  balance: the step's error exceeds the wake's share of the power (the quasi-steady limit of a
  slow, wide sweep, where the efficiency tends to 1).  Measured from the means that the
  metrics report (:func:`power_balance_error`).

The surface-pressure route is costly (surface points x vortices per step), so it is evaluated
only at :data:`PRESSURE_SAMPLES` triples of consecutive steps near the end, on
:data:`SURFACE_POINTS` points.

References: Streitlien and Triantafyllou (1995) for the impulse formulas and the Kutta release;
Saffman, *Vortex Dynamics* (1992), sections 1.2 and 3.2, for Kelvin's theorem and the impulse;
Lighthill, *Aquatic animal propulsion of high hydromechanical efficiency*, J. Fluid Mech. 44
(1970), for the energy left in the wake.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from caudal.flow.geometry import outline
from caudal.flow.kinematics import Pose
from caudal.flow.march import Foil, trailing_edge_dw, vortex_velocity
from caudal.flow.pressure import SurfaceRecorder, pressure_loads
from caudal.flow.solver import FlowResult

FloatArray = NDArray[np.float64]
PRESSURE_SAMPLES = 4
"""Triples of consecutive steps at which the pressure route is evaluated."""
SURFACE_POINTS = 128
"""Surface points of the pressure route (midpoint rule on the circle)."""


def sample_steps(n_steps: int, steps_per_cycle: float | None,
                 samples: int = PRESSURE_SAMPLES) -> tuple[int, ...]:
    """Centre steps of the sampled triples: spread over the last cycle (or the whole run).

    Parameters
    ----------
    n_steps : int
        Steps of the run (the time grid has ``n_steps + 1`` points).
    steps_per_cycle : float or None
        Steps per motion cycle; None for a non-periodic motion.
    samples : int
        Number of centre steps wanted.

    Returns
    -------
    tuple of int
        Distinct steps in ``[1, n_steps - 1]``; empty when the run has fewer than 3 points.
    """
    if n_steps < 2:
        return ()
    span = n_steps if steps_per_cycle is None else min(n_steps, int(round(steps_per_cycle)))
    first = max(1, n_steps - span)
    centres = np.linspace(first, n_steps - 1, samples)
    return tuple(sorted({int(round(c)) for c in centres}))


@dataclass
class CheckRecorder:
    """Solver observer (:data:`caudal.flow.solver.Observer`) that samples what the checks need.

    Parameters
    ----------
    foil : Foil
        The simulated foil.
    centres : tuple of int
        Centre steps (see :func:`sample_steps`); the surface is also sampled one step before
        and after each.
    core_radius : float
        Blob core radius [m] of the run (for the vortex velocities).
    """

    foil: Foil
    centres: tuple[int, ...]
    core_radius: float
    surface: dict[int, SurfaceRecorder] = field(default_factory=dict)
    kutta: list[float] = field(default_factory=list)
    speed_ratio: list[float] = field(default_factory=list)
    circulation: dict[int, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._wanted = {c + d: c for c in self.centres for d in (-1, 0, 1)}
        self._outline = outline(self.foil.cmap, 64)

    @property
    def steps(self) -> tuple[int, ...]:
        """The steps at which the recorder needs the flow (``observe_steps`` of
        :func:`caudal.flow.solver.simulate_flow`): each centre and its two neighbours."""
        return tuple(sorted(self._wanted))

    def __call__(self, step: int, pose: Pose, zeta: NDArray[np.complex128],
                 gamma: FloatArray, leading: NDArray[np.bool_]) -> None:
        centre = self._wanted.get(step)
        if centre is None:
            return
        rec = self.surface.setdefault(
            centre, SurfaceRecorder(self.foil, SURFACE_POINTS, self.core_radius))
        rec(step, pose, zeta, gamma, leading)
        if step != centre:
            return
        self.circulation[step] = float(np.sum(gamma))
        self.kutta.append(kutta_residual(self.foil, zeta, gamma, pose))
        u = vortex_velocity(self.foil, zeta, gamma, pose, self.core_radius,
                            exact_images=bool(leading.any()))
        body = pose.rotation * (pose.velocity + 1j * pose.yaw_rate * self._outline)
        self.speed_ratio.append(float(np.max(np.abs(u)) / np.max(np.abs(body))))


def kutta_residual(foil: Foil, zeta: NDArray[np.complex128], gamma: FloatArray,
                   pose: Pose) -> float:
    """``|Re(i zeta_TE dW/dzeta)| / (|V| R)`` at the trailing edge, all vortices included [-].

    Parameters
    ----------
    foil : Foil
    zeta : ndarray, complex
        Circle-plane positions of the wake vortices [m].
    gamma : ndarray
        Their circulations [m^2/s].
    pose : Pose
        Body pose (velocity [m/s] in body axes, yaw rate [rad/s]).
    """
    zte = foil.cmap.zeta_trailing_edge
    dw = trailing_edge_dw(foil, zeta, gamma, pose)
    scale = abs(pose.velocity) * foil.body.radius
    return float(abs(np.real(1j * zte * dw)) / scale)


def impulse_pressure_error(recorder: CheckRecorder, flow: FlowResult, density: float,
                           force_floor: float = 0.0) -> float:
    """Largest force difference of the two routes at the sampled steps / RMS force [-].

    The RMS force is taken no smaller than ``force_floor`` [N/m]: a foil that hardly moves
    feels a force of round-off size, and two round-off forces need not agree."""
    force = flow.force_x + 1j * flow.force_y
    if not recorder.centres:
        return float("nan")
    scale = max(_rms(force[min(recorder.centres) - 1:]), force_floor)
    worst = 0.0
    for centre, rec in recorder.surface.items():
        if len(rec.phi) != 3:
            continue
        idx = np.arange(centre - 1, centre + 2)
        rotation = np.exp(1j * flow.pitch[idx])
        loads = pressure_loads(rec, flow.time[idx], density, rotation)
        normal = np.imag((loads.force[1] - force[centre]) / rotation[1])
        worst = max(worst, float(abs(normal)))
    return worst / scale if scale > 0 else 0.0


def _rms(values: NDArray[np.complex128]) -> float:
    return float(np.sqrt(np.mean(np.abs(values) ** 2)))


def kelvin_error(recorder: CheckRecorder, flow: FlowResult) -> float:
    """``max |sum Gamma_wake - sum Gamma_shed| / sum |Gamma_shed|`` at the sampled steps [-]
    (less what the wall absorbed, with leading-edge shedding)."""
    kept = flow.shed_gamma if flow.absorbed_gamma is None else flow.shed_gamma - flow.absorbed_gamma
    shed = np.cumsum(kept)
    scale = float(np.sum(np.abs(flow.shed_gamma)))
    if scale == 0.0 or not recorder.circulation:
        return 0.0
    worst = max(abs(total - float(shed[step])) for step, total in recorder.circulation.items())
    return float(worst / scale)


def periodicity_error(flow: FlowResult, steps_per_cycle: float | None,
                      force_floor: float = 0.0) -> float:
    """RMS of the change of ``X + iY`` from the second-last to the last cycle / RMS force [-]
    (the RMS no smaller than ``force_floor`` [N/m], as in :func:`impulse_pressure_error`).

    NaN unless the run holds at least three whole cycles of an integer number of steps.
    """
    n = _whole_cycle(steps_per_cycle, flow.time.size)
    if n is None:
        return float("nan")
    force = flow.force_x + 1j * flow.force_y
    last, before = force[-n:], force[-2 * n:-n]
    scale = max(_rms(last), force_floor)
    return _rms(last - before) / scale if scale > 0 else 0.0


def _whole_cycle(steps_per_cycle: float | None, n_points: int) -> int | None:
    """Steps per cycle as an integer, if the run holds at least three whole cycles of them."""
    if steps_per_cycle is None:
        return None
    n = int(round(steps_per_cycle))
    if n < 2 or abs(n - steps_per_cycle) > 1e-6 * n or n_points < 3 * n + 1:
        return None
    return n


def half_cycle_shift(values: FloatArray) -> FloatArray:
    """One cycle of samples shifted by half a cycle, ``v(t + T/2)`` (exact for its Fourier
    series: each harmonic k turns by k pi)."""
    k = np.fft.fftfreq(values.size, 1.0 / values.size)
    return np.asarray(np.real(np.fft.ifft(np.fft.fft(values) * np.exp(1j * np.pi * k))))


def symmetry_error(flow: FlowResult, steps_per_cycle: float | None,
                   force_floor: float = 0.0) -> float:
    """RMS of ``F(t + T/2) - conj(F(t))`` over the last cycle / RMS ``|F|``, ``F = X + iY``
    [-] (the RMS no smaller than ``force_floor`` [N/m]); NaN unless the run holds at least
    three whole cycles of an integer number of steps."""
    n = _whole_cycle(steps_per_cycle, flow.time.size)
    if n is None:
        return float("nan")
    x, y = flow.force_x[-n:], flow.force_y[-n:]
    mirrored = half_cycle_shift(x) + 1j * half_cycle_shift(y) - (x - 1j * y)
    scale = max(_rms(x + 1j * y), force_floor)
    return _rms(mirrored) / scale if scale > 0 else 0.0


def power_balance_error(thrust_coefficient: float, power_coefficient: float,
                        power_scale: float) -> float:
    """``(C_T - C_P) / C_|p|`` [-]: the thrust power less the power delivered to the fluid, over
    the mean magnitude of the instantaneous power, all in units of ``rho U^3 c / 2``.

    Parameters
    ----------
    thrust_coefficient, power_coefficient : float
        C_T and C_P of the averaged cycles (Eqs. 5-6), as the metrics report them.
    power_scale : float
        Mean of ``|Y hdot + M thetadot|`` over the same cycles, in the units of C_P.

    Returns
    -------
    float
        Positive when the thrust power exceeds the power input (efficiency above 1); NaN when
        no power flows (a foil at rest).
    """
    if not power_scale > 0:
        return float("nan")
    return (thrust_coefficient - power_coefficient) / power_scale


@dataclass(frozen=True)
class FlowChecks:
    """The residuals of one run [-] (see the module notes); NaN where not measured."""

    impulse_pressure: float
    kutta: float
    kelvin: float
    vortex_speed: float
    periodicity: float
    symmetry: float = float("nan")
    power_balance: float = float("nan")

    def as_dict(self) -> dict[str, float]:
        return {"impulse_pressure": self.impulse_pressure, "kutta": self.kutta,
                "kelvin": self.kelvin, "vortex_speed": self.vortex_speed,
                "periodicity": self.periodicity, "symmetry": self.symmetry,
                "power_balance": self.power_balance}


def flow_checks(recorder: CheckRecorder, flow: FlowResult, density: float,
                steps_per_cycle: float | None, power_balance: float = float("nan"),
                force_floor: float = 0.0) -> FlowChecks:
    """Evaluate every check from a finished run and the recorder that observed it
    (``power_balance`` from :func:`power_balance_error`, which needs the metrics' cycles;
    ``force_floor`` [N/m] as in :func:`impulse_pressure_error`, also for the periodicity and
    the symmetry)."""
    nan = float("nan")
    return FlowChecks(
        impulse_pressure=impulse_pressure_error(recorder, flow, density, force_floor),
        kutta=max(recorder.kutta) if recorder.kutta else nan,
        kelvin=kelvin_error(recorder, flow),
        vortex_speed=max(recorder.speed_ratio) if recorder.speed_ratio else nan,
        periodicity=periodicity_error(flow, steps_per_cycle, force_floor),
        symmetry=symmetry_error(flow, steps_per_cycle, force_floor),
        power_balance=power_balance,
    )
