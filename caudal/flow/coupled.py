"""The foil moved by its drive: coupled foil-spring-water time marching of free joints.

A joint (sway h or yaw theta) in mode *free* is not prescribed: its coordinate obeys the foil's
equation of motion (the inertia of the founding paper's Eqs. 12-17, 20-21) under the water's load,
a parallel spring ``k`` and damper ``c`` to the body, and a series spring ``k_s`` to an actuator
whose position ``x_a(t)`` is prescribed:

    F_i(h, theta) = Y + F_a,    F_a = -k h - c hdot + k_s (h_a - h)                (sway)
    M_i(h, theta) = M + M_a,    M_a = -k theta - c thetadot + k_s (theta_a - theta)  (yaw)

The water's added mass is about ten times the foil's own (``rho pi c^2/4`` against ``m``), so an
explicit, loosely coupled scheme is unstable.  Here the coupling is strong (monolithic): each step
solves the joint equations *together with* the flow's load at the same instant, by Newton
iteration to a tolerance of ``1e-9`` (chord or rad) on the free coordinates.  The unknowns are
the free coordinates at the new step; their velocity and acceleration follow by second-order
backward differences (BDF2), and so does the fluid load from the impulse history, ``Y = -dP/dt``,
``M = -dL_p/dt - Im(conj(V_p) P)`` (``docs/theory.md`` section 7).  Every residual evaluation
takes the body's velocity exactly: the Kutta strength of the newly shed vortex, the body-motion
impulse through the exact added-mass matrix of the conformal map.  The Jacobian is that
added-mass one, recomputed every step at the current yaw, plus a correction measured by finite
differences and kept current by Broyden's rank-one update.

The wake is convected to the pose extrapolated from the five previous steps; the part of the step
that depends on the foil's position (body-frame wake, release point, the wake's share of the Kutta
condition and of the impulse) is computed at that pose, and again at the converged pose when the
two differ by more than :data:`GEOMETRY_TOLERANCE`.  With every joint prescribed this
module is not used: prescribed runs go through :func:`caudal.flow.solver.simulate_flow` unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow.geometry import outline
from caudal.flow.kinematics import Motion, Pose, to_inertial
from caudal.flow.leading_edge import lesp
from caudal.flow.march import (
    FlowSettings,
    Foil,
    StepGeometry,
    WakeState,
    advance,
    check_finite,
    geometry_impulse,
    kutta_basis,
    loads_from_impulse,
    merge,
    shed_strength,
    step_geometry,
    trailing_edge_slip,
)
from caudal.flow.solver import FlowResult, Observer, WakeSnapshot

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
SWAY, YAW = 0, 1
JOINT_NAMES = ("sway", "yaw")


@dataclass(frozen=True)
class ActuatorMotion:
    """Periodic actuator position ``x_a(t) = Re sum_k coefficients[k] exp(i k w t)``.

    Parameters
    ----------
    frequency : float
        f [Hz], ``w = 2 pi f``.
    coefficients : tuple of complex
        ``coefficients[0]`` is the mean, ``coefficients[k]`` the complex amplitude of harmonic k;
        [m] for the sway actuator, [rad] for the yaw actuator.
    """

    frequency: float
    coefficients: tuple[complex, ...]

    @classmethod
    def harmonic(cls, amplitude: float, frequency: float, phase: float = 0.0) -> ActuatorMotion:
        """``x_a = amplitude cos(w t + phase)`` (amplitude [m] or [rad], phase [rad])."""
        return cls(frequency, (0j, amplitude * complex(math.cos(phase), math.sin(phase))))

    @classmethod
    def from_cycle(cls, time: FloatArray, values: FloatArray, frequency: float,
                   n_harmonics: int | None = None) -> ActuatorMotion:
        """Fourier series of one cycle sampled uniformly (``time`` spans one period, end excluded).

        Used to drive a free joint with an actuator motion that a spring design computed
        (``caudal.drive.actuator_position``, Eqs. 18-19).
        """
        x = np.asarray(values, float)
        n = x.size
        spec = np.fft.fft(x) / n
        keep = n // 2 - 1 if n_harmonics is None else min(n_harmonics, n // 2 - 1)
        k = np.arange(1, keep + 1)
        shift = np.exp(-1j * k * 2.0 * np.pi * frequency * float(time[0]))
        coef = np.concatenate(([spec[0]], 2.0 * spec[1:keep + 1] * shift))
        return cls(frequency, tuple(complex(c) for c in coef))

    def _series(self, t: FloatArray | float, derivative: int) -> FloatArray:
        w = 2.0 * np.pi * self.frequency
        tt = np.asarray(t, float)
        out = np.zeros_like(tt)
        for k, c in enumerate(self.coefficients):
            if derivative and k == 0:
                continue
            out = out + np.real(c * (1j * k * w) ** derivative * np.exp(1j * k * w * tt))
        return out

    def position(self, t: FloatArray | float) -> FloatArray:
        """x_a(t) [m] or [rad]."""
        return self._series(t, 0)

    def velocity(self, t: FloatArray | float) -> FloatArray:
        """dx_a/dt [m/s] or [rad/s]."""
        return self._series(t, 1)


@dataclass(frozen=True)
class FreeJoint:
    """A free joint: parallel spring and damper to the body, series spring to an actuator.

    Parameters
    ----------
    parallel_stiffness : float
        k [N/m per m] (sway) or [N m/rad per m] (yaw), body to foil.
    damping : float
        c [N s/m per m] or [N m s/rad per m], body to foil.
    series_stiffness : float
        k_s, actuator to foil (0 = no actuator connected).
    actuator : ActuatorMotion or None
        Actuator position; None holds it at 0.
    initial_position, initial_velocity : float
        Coordinate [m or rad] and its rate [m/s or rad/s] at t = 0.
    """

    parallel_stiffness: float = 0.0
    damping: float = 0.0
    series_stiffness: float = 0.0
    actuator: ActuatorMotion | None = None
    initial_position: float = 0.0
    initial_velocity: float = 0.0

    def actuator_position(self, t: FloatArray | float) -> FloatArray:
        """x_a(t) [m or rad]."""
        return (self.actuator.position(t) if self.actuator is not None
                else np.zeros_like(np.asarray(t, float)))

    def actuator_velocity(self, t: FloatArray | float) -> FloatArray:
        """dx_a/dt [m/s or rad/s]."""
        return (self.actuator.velocity(t) if self.actuator is not None
                else np.zeros_like(np.asarray(t, float)))

    def series_load(self, t: FloatArray | float, x: FloatArray | float) -> FloatArray:
        """Load of the series spring on the foil, ``k_s (x_a - x)`` [N/m or N m/m]."""
        return self.series_stiffness * (self.actuator_position(t) - np.asarray(x, float))

    def load(self, t: FloatArray | float, x: FloatArray | float,
             rate: FloatArray | float) -> FloatArray:
        """Drive load on the foil, ``F_a = -k x - c xdot + k_s (x_a - x)`` [N/m or N m/m]."""
        return (-self.parallel_stiffness * np.asarray(x, float)
                - self.damping * np.asarray(rate, float) + self.series_load(t, x))


@dataclass(frozen=True)
class FoilInertia:
    """Foil mass m [kg/m], moment of inertia I_zz about the pivot [kg m^2/m], x_G [m] (Eq. 14)."""

    mass: float
    inertia: float
    x_cg: float = 0.0


@dataclass(frozen=True)
class CoupledSettings:
    """Free joints and the tolerance of the strong coupling.

    ``sway`` / ``yaw``: a :class:`FreeJoint`, or None when that coordinate is prescribed by the
    motion.  ``tolerance``: Newton converges when the update of every free coordinate is below
    ``tolerance`` chords (sway) or radians (yaw).
    """

    inertia: FoilInertia
    sway: FreeJoint | None = None
    yaw: FreeJoint | None = None
    tolerance: float = 1e-9
    max_iterations: int = 30

    @property
    def joints(self) -> tuple[FreeJoint | None, FreeJoint | None]:
        return (self.sway, self.yaw)

    @property
    def free(self) -> tuple[int, ...]:
        """Indices (0 = sway, 1 = yaw) of the free coordinates."""
        return tuple(j for j, joint in enumerate(self.joints) if joint is not None)


@dataclass(frozen=True)
class CoupledResult:
    """A coupled run: the flow result (with the realised motion) and the drive's histories.

    Attributes
    ----------
    flow : FlowResult
        Motion and loads as :func:`caudal.flow.solver.simulate_flow` reports them (loads by
        central differences of the impulse).
    force_y, moment : ndarray
        Y [N/m] and M [N m/m] as the time marching used them (backward differences).
    actuator_position, actuator_velocity : ndarray, shape (2, n + 1)
        x_a and dx_a/dt of the sway [m, m/s] and yaw [rad, rad/s] actuators (0 if prescribed).
    series_load : ndarray, shape (2, n + 1)
        Load of each series spring on the foil [N/m, N m/m] (0 if prescribed).
    drive_load : ndarray, shape (2, n + 1)
        F_a and M_a of Eqs. 20-21 (springs, damper and actuator together) [N/m, N m/m].
    iterations : ndarray of int
        Newton iterations of each step.
    residual : float
        Largest converged residual of the joint equations over the run, relative to the RMS of
        the fluid load on the same joint [-].
    """

    flow: FlowResult
    force_y: FloatArray
    moment: FloatArray
    actuator_position: FloatArray
    actuator_velocity: FloatArray
    series_load: FloatArray
    drive_load: FloatArray
    iterations: NDArray[np.int64]
    residual: float

    def actuator_power(self) -> FloatArray:
        """Power each actuator delivers through its series spring, ``k_s (x_a - x) dx_a/dt``."""
        return self.series_load * self.actuator_velocity


@dataclass(slots=True)
class _Trial:
    """Everything one step computes for one trial value of the free coordinates (a private
    record, not frozen: it is built several times per step)."""

    x: FloatArray
    v: FloatArray
    a: FloatArray
    pose: Pose
    geometry: StepGeometry
    g_new: float
    p: complex
    lp: float
    force_y: float
    moment: float
    residual: FloatArray


@dataclass
class _March:
    """Mutable state of the time marching (private to :func:`simulate_coupled`)."""

    foil: Foil
    settings: FlowSettings
    coupled: CoupledSettings
    time: FloatArray
    x: FloatArray
    v: FloatArray
    a: FloatArray
    wake: WakeState
    p_hist: ComplexArray
    l_hist: FloatArray
    fy: FloatArray
    mom: FloatArray
    res: FloatArray
    shed: FloatArray
    drive_x: FloatArray
    slip: float
    kutta_basis: tuple[complex, complex, complex]
    free: list[int] = field(default_factory=list)
    joints: list[FreeJoint] = field(default_factory=list)
    scales: FloatArray | None = None
    added: list[list[float]] = field(default_factory=list)
    p_offset: complex = 0j
    l_offset: float = 0.0
    jacobian: FloatArray | None = None
    observer: Observer | None = None
    geometry_updates: int = 0
    snaps: list[WakeSnapshot] = field(default_factory=list)
    suction: FloatArray = field(default_factory=lambda: np.zeros(0))  # LESP per step


def _ddt(hist: NDArray[np.generic], i: int, new: complex | float, dt: float) -> complex:
    """Backward-difference rate at step i: BDF2, first order at step 1."""
    if i >= 2:
        return complex((3.0 * new - 4.0 * hist[i - 1] + hist[i - 2]) / (2.0 * dt))
    return complex((new - hist[i - 1]) / dt)


def _kinematics(mr: _March, i: int, y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Coordinates, rates and accelerations at step i for free coordinates ``y``."""
    x, v, a = mr.x[i].copy(), mr.v[i].copy(), mr.a[i].copy()
    if i == 0:  # the initial state is given
        return x, v, a
    dt = mr.settings.time_step
    for k, j in enumerate(mr.free):
        yk = float(y[k])
        if i >= 2:  # BDF2
            vk = (3.0 * yk - 4.0 * mr.x[i - 1, j] + mr.x[i - 2, j]) / (2.0 * dt)
            ak = (3.0 * vk - 4.0 * mr.v[i - 1, j] + mr.v[i - 2, j]) / (2.0 * dt)
        else:  # first order at step 1
            vk = (yk - mr.x[0, j]) / dt
            ak = (vk - mr.v[0, j]) / dt
        x[j], v[j], a[j] = yk, vk, ak
    return x, v, a


def _pose(mr: _March, i: int, x: FloatArray, v: FloatArray) -> Pose:
    """Pose at step i from (h, theta) and their rates (as :func:`pose_at`, on scalars)."""
    theta, omega = float(x[YAW]), float(v[YAW])
    rot = complex(math.cos(theta), math.sin(theta))
    pivot = mr.settings.origin + complex(mr.settings.speed * float(mr.time[i]), float(x[SWAY]))
    pivot_vel = complex(mr.settings.speed, float(v[SWAY]))
    arm = rot * mr.foil.pivot_x
    vel_inertial = pivot_vel - 1j * omega * arm
    return Pose(pivot - arm, rot, vel_inertial / rot, omega, pivot, pivot_vel)


def _solve(jac: FloatArray, rhs: FloatArray) -> FloatArray:
    """``jac^-1 rhs`` for the 1 x 1 or 2 x 2 joint system (closed form)."""
    if rhs.size == 1:
        return rhs / jac[0, 0]
    det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
    return np.array([jac[1, 1] * rhs[0] - jac[0, 1] * rhs[1],
                     jac[0, 0] * rhs[1] - jac[1, 0] * rhs[0]]) / det


def _inertial(inertia: FoilInertia, x: FloatArray, v: FloatArray,
              a: FloatArray) -> tuple[float, float]:
    """F_i and M_i at the pivot (closed form of Eqs. 12-17, 20; see caudal.drive.inertia)."""
    m, xg = inertia.mass, inertia.x_cg
    cos, sin = math.cos(x[YAW]), math.sin(x[YAW])
    f_i = m * a[SWAY] + m * xg * (a[YAW] * cos - v[YAW] ** 2 * sin)  # Eq. (20)
    m_i = inertia.inertia * a[YAW] + m * xg * a[SWAY] * cos  # Eq. (14)
    return f_i, m_i


def _trial(mr: _March, i: int, y: FloatArray, geo: StepGeometry) -> _Trial:
    """Kutta strength, impulse, loads and joint residual at step i for trial ``y``.

    The wake enters through ``geo`` (computed at a pose within the geometry tolerance of the
    trial's); the body's velocity enters exactly.
    """
    foil, st = mr.foil, mr.settings
    x, v, a = _kinematics(mr, i, y)
    pose = _pose(mr, i, x, v)
    g_new = shed_strength(foil, geo, mr.kutta_basis, pose.velocity, pose.yaw_rate)
    p, lp = geometry_impulse(foil, geo, mr.added, pose, g_new)
    p += mr.p_offset
    lp += mr.l_offset - (pose.pivot.conjugate() * mr.p_offset).imag
    fy, mom = 0.0, 0.0
    if i > 0:
        fy = -_ddt(mr.p_hist, i, p, st.time_step).imag
        mom = (-_ddt(mr.l_hist, i, lp, st.time_step).real
               - (pose.pivot_velocity.conjugate() * p).imag)
    inertial = _inertial(mr.coupled.inertia, x, v, a)
    fluid = (fy, mom)
    res = np.empty(len(mr.free))
    for k, j in enumerate(mr.free):
        joint = mr.joints[k]
        drive = (-joint.parallel_stiffness * x[j] - joint.damping * v[j]
                 + joint.series_stiffness * (mr.drive_x[j, i] - x[j]))
        res[k] = inertial[j] - fluid[j] - drive
    return _Trial(x, v, a, pose, geo, g_new, p, lp, fy, mom, res)


def _geometry_at(mr: _March, pose: Pose) -> StepGeometry:
    """The position-dependent part of step at ``pose`` (:func:`caudal.flow.march.step_geometry`)."""
    return step_geometry(mr.foil, mr.wake, pose, mr.slip, mr.settings)


def _scales(mr: _March) -> FloatArray:
    """Length scale of each free coordinate: the chord [m] for sway, 1 rad for yaw."""
    if mr.scales is None:
        mr.scales = np.array([mr.foil.chord if j == SWAY else 1.0 for j in mr.free])
    return mr.scales


def _fd_jacobian(mr: _March, i: int, y: FloatArray, tr: _Trial) -> FloatArray:
    """Forward-difference Jacobian of the residual [N/m per m, ...] (wake geometry held)."""
    scale = _scales(mr)
    jac = np.empty((y.size, y.size))
    for k in range(y.size):
        yk = y.copy()
        yk[k] += 1e-6 * scale[k]
        jac[:, k] = (_trial(mr, i, yk, tr.geometry).residual - tr.residual) / (1e-6 * scale[k])
    return jac


def _predict(mr: _March, i: int) -> FloatArray:
    """Free coordinates at step i extrapolated from up to five previous steps (error O(dt^5))."""
    free = mr.free
    if i == 1:
        return np.asarray(mr.x[0, free] + mr.settings.time_step * mr.v[0, free])
    weights = _EXTRAPOLATION[min(i, 5)]
    rows = mr.x[i - len(weights):i, free]  # oldest first
    return np.asarray(np.asarray(weights[::-1]) @ rows)


_EXTRAPOLATION = {2: (2.0, -1.0), 3: (3.0, -3.0, 1.0), 4: (4.0, -6.0, 4.0, -1.0),
                  5: (5.0, -10.0, 10.0, -5.0, 1.0)}
"""Weights of the polynomial extrapolation through the last 2..5 values (binomial rows)."""


def _added_mass(mr: _March, theta: float) -> FloatArray:
    """:func:`added_mass_matrix` of the marching's foil at yaw ``theta``."""
    return added_mass_matrix(mr.added, mr.foil.pivot_x, theta)


def added_mass_matrix(added: list[list[float]], pivot_x: float, theta: float) -> FloatArray:
    """d(P_Y, L_p)/d(hdot, thetadot): the exact added-mass matrix in the joint coordinates.

    From the conformal map's generalised added-mass matrix ``added`` (rho times it, body axes,
    body-frame origin, as rows), ``P = e^{i theta} rho (A q)_{x,y}``,
    ``L_p = rho (A q)_Omega + Im(conj(Z_o - Z_p) P)`` with ``dq/dhdot = (sin theta, cos theta,
    0)`` and ``dq/dthetadot = (0, -x_p, 1)``; ``pivot_x`` [m] is the pivot's body-frame
    abscissa, ``theta`` [rad] the yaw [kg/m, ...].
    """
    rot = complex(math.cos(theta), math.sin(theta))
    arm = -rot * pivot_x
    out = np.empty((2, 2))
    for k, dq in enumerate(((rot.imag, rot.real, 0.0), (0.0, -pivot_x, 1.0))):
        pm = [row[0] * dq[0] + row[1] * dq[1] + row[2] * dq[2] for row in added]
        p = rot * complex(pm[0], pm[1])
        out[0, k] = p.imag
        out[1, k] = pm[2] + (arm.conjugate() * p).imag
    return out


def _base_jacobian(mr: _March, i: int, theta: float) -> FloatArray:
    """Jacobian of the joint equations from the foil's mass, the added mass and the springs.

    ``(9/(4 dt^2)) (M_foil + M_added) + (3/(2 dt)) c + (k + k_s)`` (BDF2; first order at step 1).
    """
    dt = mr.settings.time_step
    c2, c1 = ((2.25 / dt**2, 1.5 / dt) if i >= 2 else (1.0 / dt**2, 1.0 / dt))
    inert = mr.coupled.inertia
    coupling = inert.mass * inert.x_cg * math.cos(theta)
    full = c2 * (np.array([[inert.mass, coupling], [coupling, inert.inertia]])
                 + _added_mass(mr, theta))
    free = mr.free
    jac = full[free][:, free] if len(free) < 2 else full
    for k, joint in enumerate(mr.joints):
        jac[k, k] += c1 * joint.damping + joint.parallel_stiffness + joint.series_stiffness
    return jac


GEOMETRY_TOLERANCE = 1e-7
"""The wake's body-frame geometry of a step is recomputed when the converged free coordinates
differ from those it was computed at by more than this many chords (sway) or radians (yaw)."""


def _converge(mr: _March, i: int, y: FloatArray, geo: StepGeometry) -> tuple[_Trial, int]:
    """Newton iteration of the joint equations at step i with the wake geometry ``geo``.

    The Jacobian is the exact added-mass one of :func:`_base_jacobian` at the trial yaw plus a
    correction (new vortex's Kutta strength, velocity-dependent terms) measured by finite
    differences at the first steps and kept current by Broyden's rank-one update.
    """
    scale = _scales(mr)
    tr = _trial(mr, i, y, geo)
    base = _base_jacobian(mr, i, float(tr.x[YAW]))
    if mr.jacobian is None or i <= 2:  # BDF1 at step 1, BDF2 from step 2
        mr.jacobian = _fd_jacobian(mr, i, y, tr) - base
    last = math.inf
    for it in range(1, mr.coupled.max_iterations + 1):
        jac = base + mr.jacobian
        dy = _solve(jac, -tr.residual)
        size = max(abs(float(d)) / sc for d, sc in zip(dy, scale, strict=True))
        if size < mr.coupled.tolerance:
            return tr, it
        if size > 0.1 * last:  # slow: measure the correction again here
            mr.jacobian = _fd_jacobian(mr, i, y, tr) - base
            jac = base + mr.jacobian
            dy = _solve(jac, -tr.residual)
        new = _trial(mr, i, y + dy, geo)
        dr = new.residual - tr.residual
        mr.jacobian = mr.jacobian + np.outer(dr - jac @ dy, dy) / float(dy @ dy)  # Broyden
        y, tr, last = y + dy, new, size
    raise DivergenceError(
        f"the coupled foil-spring-water step {i} (t = {mr.time[i]:.6g} s) did not converge in "
        f"{mr.coupled.max_iterations} iterations (last update {last:.3g}): the free joint's "
        "response is violent or unstable")


def _newton(mr: _March, i: int, y: FloatArray, pose: Pose) -> tuple[_Trial, int]:
    """Solve step i from the prediction ``y`` (at ``pose``); return the trial and iterations.

    The wake geometry is computed at the predicted pose, and once more at the converged one if
    that moved by more than :data:`GEOMETRY_TOLERANCE`.
    """
    tr, iterations = _converge(mr, i, y, _geometry_at(mr, pose))
    free = mr.free
    moved = np.abs(tr.x[free] - y) / _scales(mr)
    if float(np.max(moved)) > GEOMETRY_TOLERANCE:
        mr.geometry_updates += 1
        tr, more = _converge(mr, i, tr.x[free], _geometry_at(mr, tr.pose))
        iterations += more
    return tr, iterations


def _commit(mr: _March, i: int, tr: _Trial) -> None:
    """Store the converged step and shed its vortex."""
    foil, wake, geo = mr.foil, mr.wake, tr.geometry
    mr.x[i], mr.v[i], mr.a[i] = tr.x, tr.v, tr.a
    if geo.hits:
        wake.hits += geo.hits
        wake.z = to_inertial(geo.z_body, geo.pose)
    wake.z = np.append(wake.z, to_inertial(np.array([geo.z_new]), tr.pose))
    wake.gamma = np.append(wake.gamma, tr.g_new)
    wake.leading = np.append(wake.leading, False)
    zeta = np.append(geo.zeta, geo.zeta_new)
    mr.p_hist[i], mr.l_hist[i] = tr.p, tr.lp
    mr.fy[i], mr.mom[i] = tr.force_y, tr.moment
    mr.shed[i] = tr.g_new
    mr.res[i] = np.abs(tr.residual)
    mr.slip = trailing_edge_slip(foil, zeta, wake.gamma, tr.pose)
    mr.suction[i] = lesp(foil, zeta, wake.gamma, tr.pose, mr.settings.speed)
    check_finite(i, float(mr.time[i]), wake.z, tr.p, tr.lp, mr.slip, tr.x)
    if abs(tr.x[YAW]) >= 0.5 * math.pi:
        raise DivergenceError(f"the foil's yaw reached {math.degrees(tr.x[YAW]):.1f} deg at "
                              f"step {i} (t = {mr.time[i]:.6g} s): the free joint's response "
                              "diverged")
    if mr.observer is not None:
        mr.observer(i, tr.pose, zeta, wake.gamma, np.zeros(wake.gamma.size, bool))
    if i in mr.settings.snapshot_steps:
        mr.snaps.append(WakeSnapshot(float(mr.time[i]), wake.z.copy(), wake.gamma.copy(),
                                     to_inertial(outline(foil.cmap), tr.pose)))


def _step(mr: _March, i: int) -> int:
    """Advance the wake to step i and solve the coupled equations there; return iterations."""
    st = mr.settings
    y0 = _predict(mr, i)
    x, v, _ = _kinematics(mr, i, y0)
    predicted = _pose(mr, i, x, v)
    previous = _pose(mr, i - 1, mr.x[i - 1], mr.v[i - 1])
    advance(mr.foil, mr.wake, (previous, predicted), st)
    if st.merge is not None:
        jump = merge(mr.foil, mr.wake, predicted, st)
        mr.p_offset += jump[0]
        mr.l_offset += jump[1] + float(np.imag(np.conj(predicted.pivot) * jump[0]))
    tr, iterations = _newton(mr, i, y0, predicted)
    _commit(mr, i, tr)
    return iterations


def _start(foil: Foil, motion: Motion, settings: FlowSettings,
           coupled: CoupledSettings) -> _March:
    n = settings.n_steps
    time = settings.time_step * np.arange(n + 1, dtype=np.float64)
    s = motion.state(time)
    x = np.column_stack([s.heave, s.pitch])
    v = np.column_stack([s.heave_velocity, s.pitch_velocity])
    a = np.column_stack([s.heave_acceleration, s.pitch_acceleration])
    for j in coupled.free:
        joint = coupled.joints[j]
        assert joint is not None
        x[:, j], v[:, j], a[:, j] = 0.0, 0.0, 0.0
        x[0, j], v[0, j] = joint.initial_position, joint.initial_velocity
    wake = WakeState.empty()
    drive_x = np.zeros((2, n + 1))
    for j in coupled.free:
        joint = coupled.joints[j]
        assert joint is not None
        drive_x[j] = joint.actuator_position(time)
    return _March(foil, settings, coupled, time, x, v, a, wake, np.zeros(n + 1, complex),
                  np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1),
                  np.zeros((n + 1, len(coupled.free))), np.zeros(n + 1), drive_x,
                  settings.speed, kutta_basis(foil), suction=np.zeros(n + 1))


def simulate_coupled(foil: Foil, motion: Motion, settings: FlowSettings,
                     coupled: CoupledSettings,
                     progress: Callable[[float], None] | None = None,
                     observer: Observer | None = None) -> CoupledResult:
    """Simulate the foil with free joints moved by their drives through springs.

    Parameters
    ----------
    foil : Foil
        Section, body model and pivot.
    motion : Motion
        Gives the prescribed coordinates (those whose joint in ``coupled`` is None).
    settings : FlowSettings
        Physics and numerics of the flow.
    coupled : CoupledSettings
        Foil inertia and the free joints.
    progress : callable, optional
        Called with the completed fraction in [0, 1] now and then.
    observer : callable, optional
        Sees the flow state after every step, as in :func:`caudal.flow.solver.simulate_flow`.

    Returns
    -------
    CoupledResult

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, a yaw beyond 90 deg, or a step whose iteration does not converge.
    """
    if settings.release_rule != "local":
        raise ValueError('the coupled scheme supports release_rule = "local" only')
    if not coupled.free:
        raise ValueError("no free joint: use caudal.flow.solver.simulate_flow")
    if settings.leading_edge is not None:
        raise ValueError("leading-edge shedding is not available with free joints: the coupled "
                         "scheme sheds at the trailing edge only")
    mr = _start(foil, motion, settings, coupled)
    mr.observer = observer
    mr.free = list(coupled.free)
    mr.joints = [j for j in coupled.joints if j is not None]
    mr.added = (settings.density * foil.body.added_impulse).tolist()
    n = settings.n_steps
    iterations = np.zeros(n + 1, dtype=np.int64)
    iterations[0] = 0
    y0 = mr.x[0, list(coupled.free)]
    _commit(mr, 0, _trial(mr, 0, y0, _geometry_at(mr, _pose(mr, 0, mr.x[0], mr.v[0]))))
    every = max(1, n // 100)
    for i in range(1, n + 1):
        iterations[i] = _step(mr, i)
        if progress is not None and (i % every == 0 or i == n):
            progress(i / n)
    for j in coupled.free:
        mr.a[0, j] = mr.a[1, j] if n else 0.0
    return _finish(mr, iterations)


def _finish(mr: _March, iterations: NDArray[np.int64]) -> CoupledResult:
    foil, t = mr.foil, mr.time
    pivot_vel = (mr.settings.speed + 1j * mr.v[:, SWAY]).astype(np.complex128)
    fx, fy, mom = loads_from_impulse(t, mr.p_hist, mr.l_hist, pivot_vel)
    arm = foil.pivot_x - float(np.real(foil.cmap.z(np.array([foil.cmap.zeta_trailing_edge]))[0]))
    h, th = mr.x[:, SWAY].copy(), mr.x[:, YAW].copy()
    flow = FlowResult(t, h, mr.v[:, SWAY].copy(), mr.a[:, SWAY].copy(), th, mr.v[:, YAW].copy(),
                      mr.a[:, YAW].copy(), fx, fy, mom, h - arm * np.sin(th), mr.p_hist,
                      mr.l_hist, mr.shed.copy(), tuple(mr.snaps), mr.wake.hits,
                      int(mr.wake.gamma.size), mr.wake.merged, mr.suction)
    xa, va, series, drive = (np.zeros((2, t.size)) for _ in range(4))
    rel = 0.0
    for k, j in enumerate(mr.coupled.free):
        joint = mr.coupled.joints[j]
        assert joint is not None
        xa[j], va[j] = joint.actuator_position(t), joint.actuator_velocity(t)
        series[j] = joint.series_load(t, mr.x[:, j])
        drive[j] = joint.load(t, mr.x[:, j], mr.v[:, j])
        fluid = mr.fy if j == SWAY else mr.mom
        rms = float(np.sqrt(np.mean(fluid**2))) or 1.0
        rel = max(rel, float(np.max(mr.res[1:, k])) / rms)
    return CoupledResult(flow, mr.fy.copy(), mr.mom.copy(), xa, va, series, drive, iterations,
                         rel)


def cycle_change(time: FloatArray, values: FloatArray, period: float,
                 floor: float = 0.0) -> float:
    """Change of a record's mean and first harmonic from the last cycle but one to the last.

    ``max(|c1_last - c1_prev|, |mean_last - mean_prev|) / max(|c1_last|, floor)``, with ``c1`` the
    complex first-harmonic amplitude over one cycle [-]; 0 for an exactly periodic record, ``nan``
    if the record is shorter than two periods. ``floor`` [units of ``values``] keeps the wake's
    cycle-to-cycle noise on a joint that hardly moves from counting as unsettled.
    """
    t_end = float(time[-1])
    if t_end - float(time[0]) < 2.0 * period * (1 - 1e-9):
        return float("nan")
    w = 2.0 * np.pi / period
    parts = []
    for start in (t_end - 2.0 * period, t_end - period):
        t = start + period * (np.arange(256) + 0.5) / 256  # midpoint rule on one cycle
        x = np.interp(t, time, values)
        parts.append((float(np.mean(x)), complex(2.0 * np.mean(x * np.exp(-1j * w * t)))))
    (m0, c0), (m1, c1) = parts
    scale = max(abs(c1), floor) or 1.0
    return float(max(abs(c1 - c0), abs(m1 - m0)) / scale)


SETTLE_TOLERANCE = 0.01
"""Largest cycle-to-cycle change (:func:`cycle_change`) of a free coordinate that counts as
settled."""
SETTLE_FLOOR = (0.01, 0.01)
"""Amplitude floors of :func:`cycle_change` for sway [chords] and yaw [rad]."""


def check_settled(result: CoupledResult | FlowResult, coupled: CoupledSettings, period: float,
                  chord: float, tolerance: float = SETTLE_TOLERANCE) -> dict[str, float]:
    """Cycle-to-cycle change of each free coordinate; raise if one has not settled.

    ``result``: the coupled run or its (a fin's) flow record; ``period`` [s] of the motion,
    ``chord`` [m] (scales the sway's amplitude floor,
    :data:`SETTLE_FLOOR`). Returns ``{"sway": change, "yaw": change}`` for the free joints (see
    :func:`cycle_change`).

    Raises
    ------
    caudal.errors.DivergenceError
        If a change exceeds ``tolerance`` (or the record is shorter than two periods): the
        response is not periodic and must not be averaged as if it were.
    """
    f = result.flow if isinstance(result, CoupledResult) else result
    floors = (SETTLE_FLOOR[SWAY] * chord, SETTLE_FLOOR[YAW])
    changes = {JOINT_NAMES[j]: cycle_change(f.time, (f.heave, f.pitch)[j], period, floors[j])
               for j in coupled.free}
    for name, change in changes.items():
        if not change <= tolerance:
            raise DivergenceError(
                f"the free {name} joint did not settle into a periodic state: its mean and "
                f"first harmonic changed by {100 * change:.3g} % of its amplitude between the "
                f"last two cycles (allowed {100 * tolerance:g} %)")
    return changes
