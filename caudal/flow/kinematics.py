"""Prescribed rigid-body motions of the foil.

The pivot ``O_b`` advances at constant speed ``U`` in +X and sways laterally by ``h(t)``; the foil
yaws by ``theta(t)`` (counter-clockwise) about the pivot.  Every motion returns exact derivatives;
nothing here differentiates numerically.  Frames and signs: ``docs/conventions.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class MotionState:
    """Sway and yaw of the pivot at times ``t`` (arrays of one shape).

    Attributes
    ----------
    heave, heave_velocity, heave_acceleration : ndarray
        h [m], dh/dt [m/s], d2h/dt2 [m/s^2].
    pitch, pitch_velocity, pitch_acceleration : ndarray
        theta [rad], dtheta/dt [rad/s], d2theta/dt2 [rad/s^2].
    """

    heave: FloatArray
    heave_velocity: FloatArray
    heave_acceleration: FloatArray
    pitch: FloatArray
    pitch_velocity: FloatArray
    pitch_acceleration: FloatArray


class Motion:
    """Base of prescribed motions: subclasses implement :meth:`state`."""

    kind: ClassVar[str] = "custom"
    """What motion it is (``motion.kind`` of a case file for the two a case file gives)."""
    period: float | None = None
    """Period [s] of a periodic motion, None otherwise."""

    def state(self, t: ArrayLike) -> MotionState:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class HarmonicMotion(Motion):
    """Harmonic sway and yaw, Eqs. (1)-(2): ``h = h0 cos(wt)``, ``theta = theta0 cos(wt + phi)``.

    Parameters
    ----------
    h0 : float
        Sway amplitude [m].
    theta0 : float
        Yaw amplitude [rad].
    frequency : float
        Frequency f [Hz]; ``w = 2 pi f``.
    phase : float
        Phase phi [rad] by which yaw leads sway.  With the conventions of caudal, ``phi = +pi/2``
        makes the yaw follow the sway velocity and so reduces the angle of attack (feathering),
        the case of Anderson et al. (1998).
    """

    kind: ClassVar[str] = "harmonic"
    h0: float
    theta0: float
    frequency: float
    phase: float = np.pi / 2

    @property
    def period(self) -> float:  # type: ignore[override]
        """T = 1/f [s]."""
        return 1.0 / self.frequency

    @property
    def angular_frequency(self) -> float:
        """w = 2 pi f [rad/s]."""
        return 2.0 * np.pi * self.frequency

    def state(self, t: ArrayLike) -> MotionState:
        w = 2.0 * np.pi * self.frequency
        wt = w * np.asarray(t, dtype=float)
        ph = wt + self.phase
        return MotionState(
            heave=self.h0 * np.cos(wt),  # Eq. (1)
            heave_velocity=-self.h0 * w * np.sin(wt),
            heave_acceleration=-self.h0 * w**2 * np.cos(wt),
            pitch=self.theta0 * np.cos(ph),  # Eq. (2)
            pitch_velocity=-self.theta0 * w * np.sin(ph),
            pitch_acceleration=-self.theta0 * w**2 * np.cos(ph),
        )


@dataclass(frozen=True)
class ImpulsiveStart(Motion):
    """Foil started impulsively at t = 0 to speed U at a fixed angle of attack ``alpha`` [rad];
    the foil's constant yaw angle is theta = alpha (docs/conventions.md)."""

    kind: ClassVar[str] = "impulsive"
    alpha: float

    def state(self, t: ArrayLike) -> MotionState:
        zero = np.zeros_like(np.asarray(t, dtype=float))
        return MotionState(zero, zero, zero, zero + self.alpha, zero, zero)


@dataclass(frozen=True)
class CustomMotion(Motion):
    """User-supplied motion: each callable maps time [s] to the quantity named (SI units).

    ``heave``, ``heave_velocity``, ``heave_acceleration`` [m, m/s, m/s^2] and ``pitch``,
    ``pitch_velocity``, ``pitch_acceleration`` [rad, rad/s, rad/s^2].  Their consistency is the
    caller's responsibility (see :func:`check_derivatives`).
    """

    heave: Callable[[FloatArray], FloatArray]
    heave_velocity: Callable[[FloatArray], FloatArray]
    heave_acceleration: Callable[[FloatArray], FloatArray]
    pitch: Callable[[FloatArray], FloatArray]
    pitch_velocity: Callable[[FloatArray], FloatArray]
    pitch_acceleration: Callable[[FloatArray], FloatArray]
    period: float | None = None

    def state(self, t: ArrayLike) -> MotionState:
        tt = np.asarray(t, dtype=float)
        def ev(f: Callable[[FloatArray], FloatArray]) -> FloatArray:
            return np.broadcast_to(np.asarray(f(tt), dtype=float), tt.shape).copy()
        return MotionState(ev(self.heave), ev(self.heave_velocity), ev(self.heave_acceleration),
                           ev(self.pitch), ev(self.pitch_velocity), ev(self.pitch_acceleration))


def check_derivatives(motion: Motion, t: FloatArray, rtol: float = 1e-5) -> float:
    """Largest relative mismatch between a motion's derivatives and finite differences of it."""
    dt = 1e-6 * (motion.period or 1.0)
    s, sp, sm = motion.state(t), motion.state(t + dt), motion.state(t - dt)
    worst = 0.0
    pairs = [("heave", "heave_velocity"), ("heave_velocity", "heave_acceleration"),
             ("pitch", "pitch_velocity"), ("pitch_velocity", "pitch_acceleration")]
    for f, d in pairs:
        fd = (getattr(sp, f) - getattr(sm, f)) / (2 * dt)
        ex = getattr(s, d)
        scale = max(float(np.max(np.abs(ex))), 1e-300)
        worst = max(worst, float(np.max(np.abs(fd - ex))) / scale)
    return worst


def angle_of_attack(state: MotionState, speed: float) -> FloatArray:
    """Geometric angle of attack of the chord [rad]: ``theta - atan(hdot / U)``.

    Angle between the body x-axis and the direction of motion of the pivot; positive when the
    relative flow meets the foil from below (lift towards +y).
    """
    return state.pitch - np.arctan2(state.heave_velocity, speed)


def trailing_edge_lateral(state: MotionState, arm: float) -> FloatArray:
    """Lateral position [m] of the trailing edge, ``arm`` [m] behind the pivot along the chord."""
    return state.heave - arm * np.sin(state.pitch)


def theta0_from_alpha0(h0: float, frequency: float, speed: float, alpha0: float) -> float:
    """Yaw amplitude [rad] from the nominal angle of attack, Eq. (41).

    ``alpha0 = atan(w h0 / U) - theta0`` (the paper writes ``atan(-w h0/U)``; with caudal's sign of
    theta and phi = +90 deg the magnitude form is the one that reduces the angle of attack).
    """
    return float(np.arctan(2.0 * np.pi * frequency * h0 / speed) - alpha0)  # Eq. (41)


def te_excursion(h0: float, theta0: float, frequency: float, phase: float, arm: float,
                 n_samples: int = 2048) -> float:
    """Peak-to-peak lateral excursion A_TE [m] of the trailing edge over one cycle, Eq. (9)."""
    motion = HarmonicMotion(h0, theta0, frequency, phase)
    t = np.linspace(0.0, 1.0 / frequency, n_samples, endpoint=False)
    y = trailing_edge_lateral(motion.state(t), arm)
    # refine the extremes with a parabola through the sampled maximum and minimum
    return float(_peak(y) - (-_peak(-y)))


def _peak(y: FloatArray) -> float:
    k = int(np.argmax(y))
    ym, y0, yp = y[k - 1], y[k], y[(k + 1) % y.size]
    denom = ym - 2 * y0 + yp
    return float(y0 - 0.125 * (yp - ym) ** 2 / denom) if denom != 0 else float(y0)


def resolve_harmonic(chord: float, pivot: float, speed: float, h0: float, *,
                     alpha0: float | None = None, theta0: float | None = None,
                     st: float | None = None, st_te: float | None = None,
                     frequency: float | None = None,
                     phase: float = np.pi / 2) -> tuple[float, float]:
    """Frequency [Hz] and yaw amplitude [rad] from the paper's non-dimensional inputs.

    Parameters
    ----------
    chord, pivot, speed, h0 : float
        c [m], b* = b/c [-], U [m/s], sway amplitude [m].
    alpha0, theta0 : float, optional
        Exactly one: nominal angle of attack [rad] (Eq. 41) or yaw amplitude [rad].
    st, st_te, frequency : float, optional
        Exactly one: St = f 2 h0 / U (Eq. 8), St_TE = f A_TE / U (Eq. 9) or f [Hz].
    phase : float
        Yaw-sway phase phi [rad].

    Returns
    -------
    frequency : float
    theta0 : float

    Notes
    -----
    With ``st_te`` the frequency is found by root finding, since A_TE depends on theta0, which
    depends on the frequency through Eq. (41) when ``alpha0`` is given.
    """
    if (alpha0 is None) == (theta0 is None):
        raise ValueError("give exactly one of alpha0, theta0")
    if sum(v is not None for v in (st, st_te, frequency)) != 1:
        raise ValueError("give exactly one of st, st_te, frequency")
    arm = (1.0 - pivot) * chord

    def yaw(f: float) -> float:
        return theta0 if theta0 is not None else theta0_from_alpha0(h0, f, speed, alpha0)  # type: ignore[arg-type]

    if frequency is not None:
        return frequency, yaw(frequency)
    if st is not None:
        if h0 <= 0:
            raise ValueError("st needs h0 > 0")
        f = st * speed / (2.0 * h0)  # Eq. (8)
        return f, yaw(f)

    target = float(st_te) if st_te is not None else 0.0

    def mismatch(f: float) -> float:
        return f * te_excursion(h0, yaw(f), f, phase, arm) / speed - target  # Eq. (9)

    f_lo, f_hi = 1e-6 * speed / chord, 1.0 * speed / chord
    while mismatch(f_hi) < 0:
        f_hi *= 2.0
        if f_hi > 1e6 * speed / chord:
            raise ValueError(f"no frequency gives st_te = {st_te}")
    f = brentq(mismatch, f_lo, f_hi, xtol=1e-14, rtol=1e-13)
    return float(f), yaw(float(f))


# --------------------------------------------------------------------------------------------
# the body's placement: pose and frame changes (docs/conventions.md)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Pose:
    """Body placement and velocity at one instant.

    ``origin`` Z_o [m] inertial position of the body-frame origin; ``rotation`` e^{i theta};
    ``velocity`` [m/s] of the body-frame origin in body axes; ``yaw_rate`` [rad/s];
    ``pivot`` Z_p [m]; ``pivot_velocity`` [m/s] inertial.
    """

    origin: complex
    rotation: complex
    velocity: complex
    yaw_rate: float
    pivot: complex
    pivot_velocity: complex


def pose_at(state: MotionState, t: float, speed: float, pivot_x: float, i: int = 0,
            origin: complex = 0j) -> Pose:
    """Pose of the foil from the motion state (index ``i``) at time ``t`` [s]."""
    theta = float(state.pitch[i])
    omega = float(state.pitch_velocity[i])
    rot = np.exp(1j * theta)
    pivot = origin + complex(speed * t, float(state.heave[i]))
    pivot_vel = complex(speed, float(state.heave_velocity[i]))
    origin = pivot - rot * pivot_x
    vel_inertial = pivot_vel - 1j * omega * rot * pivot_x
    return Pose(origin, rot, vel_inertial / rot, omega, pivot, pivot_vel)


def pose_arrays(state: MotionState, time: FloatArray, speed: float, pivot_x: float,
                origin: complex = 0j) -> tuple[ComplexArray, ComplexArray, ComplexArray,
                                               FloatArray, ComplexArray, ComplexArray]:
    """:func:`pose_at` at every time at once: the arrays of :class:`Pose`'s fields (origin,
    rotation, body-axes velocity, yaw rate, pivot, pivot velocity), with the same operations
    elementwise, so that ``pose_arrays(...)[k][i]`` equals the field of ``pose_at(state,
    time[i], ..., i)`` to the last bit."""
    omega = np.asarray(state.pitch_velocity, dtype=float)
    rot = np.exp(1j * np.asarray(state.pitch, dtype=float))
    pivot = origin + (speed * np.asarray(time, dtype=float) + 1j * state.heave)
    pivot_vel = speed + 1j * np.asarray(state.heave_velocity, dtype=float)
    body_origin = pivot - rot * pivot_x
    vel_inertial = pivot_vel - 1j * omega * rot * pivot_x
    return body_origin, rot, vel_inertial / rot, omega, pivot, pivot_vel


def relative_pose(pose: Pose, onset: complex) -> Pose:
    """The same placement, with the velocities relative to a uniform flow ``onset`` [m/s]
    (inertial, complex) instead of to fluid at rest."""
    return Pose(pose.origin, pose.rotation, pose.velocity - onset / pose.rotation, pose.yaw_rate,
                pose.pivot, pose.pivot_velocity - onset)


def to_body(z_inertial: ComplexArray, pose: Pose) -> ComplexArray:
    """Body-frame coordinates [m] of inertial points."""
    return (z_inertial - pose.origin) / pose.rotation


def to_inertial(z_body: ComplexArray, pose: Pose) -> ComplexArray:
    """Inertial coordinates [m] of body-frame points."""
    return pose.origin + pose.rotation * z_body
