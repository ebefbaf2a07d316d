"""The free-swimming robot in 2-D: a rigid body in surge, sway and yaw, its fin and the wake.

The body (mass ``M``, yaw inertia ``J`` about its centre of mass, added mass ``m_x, m_y`` in
surge and sway and ``J_a`` in yaw, body axes at the centre of mass) carries the fin's joint a
distance ``d`` behind its centre of mass. The joints are driven: the fin's sway ``h(t)`` (along
the body's lateral axis) and yaw ``theta(t)`` relative to the body are prescribed by the motion,
so the fin's pivot is ``Z_p = Z_c + e^{i psi} (-d + i h)`` and its angle ``psi + theta``.

The unknowns of a step are the body's ``(X, Y, psi)``; their rates follow by second-order
backward differences (BDF2, first order at step 1) as in :mod:`caudal.flow.coupled`. The
equation is the momentum balance of the whole system (body, fin, water) in the water's frame,
linear momentum and angular momentum about the fixed origin,

    d/dt (Pi_body + Pi_added + Pi_fin + s P_water) = F_ext,
    d/dt (L_body + L_added + L_fin + s L_water) = M_ext,

differenced with the same BDF2. ``P_water, L_water`` are the fin's impulses per metre of span
(:func:`caudal.flow.march.geometry_impulse`, the new vortex's Kutta strength affine in the body
velocity, :func:`caudal.flow.march.shed_strength`), ``s`` the fin's span (a 2-D strip without
tip losses), ``Pi_added = e^{i psi} (m_x u + i m_y v)`` the body's added-mass impulse (its
balance is Kirchhoff's: the Munk moment is in ``L_added = J_a omega + Im(conj(Z_c) Pi_added)``),
and ``F_ext, M_ext`` the body's drag (forward drag, cross-flow drag along its length) and a weak
heading controller. The body's and the fin's potential flows do not interact (the body is far
upstream of the fin in the slender-body picture). ``docs/theory.md`` section 12 derives it.

Newton iteration on the three coordinates, with a finite-difference Jacobian kept current by
Broyden's update; the wake geometry is computed at the predicted pose and again at the converged
one (as in :mod:`caudal.flow.coupled`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow import compiled, compiled_free
from caudal.flow.coupled import FoilInertia, cycle_change
from caudal.flow.kinematics import Motion, Pose, to_inertial
from caudal.flow.march import (
    FlowSettings,
    Foil,
    StepGeometry,
    WakeState,
    advance,
    check_finite,
    geometry_impulse,
    kutta_basis,
    merge,
    shed_strength,
    step_geometry,
    trailing_edge_slip,
)

__all__ = ["FreeBody", "FreeSwimResult", "simulate_free_swimming", "slender_body_added_mass",
           "cross_flow_drag", "check_periodic", "joint_loads", "body_fin_pose",
           "PERIODIC_TOLERANCE"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def slender_body_added_mass(length: float, diameter: float, density: float) -> tuple[float,
                                                                                    float]:
    """Sway added mass [kg] and yaw added inertia about the mid-length [kg m^2] of a slender
    body of revolution with a prolate-spheroid radius ``r(x) = (D/2) sqrt(1 - (2x/L)^2)``.

    Slender-body theory: each section's added mass is that of a circle, ``rho pi r(x)^2``, so
    ``m_y = rho pi D^2 L / 6`` (the displaced mass) and ``J_a = rho pi D^2 L^3 / 120``
    (``docs/theory.md`` section 12).
    """
    if not (length > 0 and diameter > 0 and density > 0):
        raise ValueError("length, diameter and density must be positive")
    return (density * math.pi * diameter**2 * length / 6.0,
            density * math.pi * diameter**2 * length**3 / 120.0)


@dataclass(frozen=True)
class FreeBody:
    """The robot's body and its fin's mounting (whole robot: [kg], [N], not per metre).

    Parameters
    ----------
    mass, yaw_inertia : float
        M [kg] and J about the centre of mass [kg m^2] of the body without the fin.
    added_sway, added_yaw, added_surge : float
        m_y [kg], J_a [kg m^2] and m_x [kg] (body axes, at the centre of mass).
    joint_offset : float
        d [m]: the fin's joint lies d behind the centre of mass on the body's axis.
    span : float
        s [m]: the fin's per-metre loads, mass and inertia are multiplied by it.
    fin : FoilInertia
        The fin's mass [kg/m], inertia about its pivot [kg m^2/m] and x_G [m] per metre.
    drag_area : float
        C_D A [m^2] of the forward drag ``rho u |u| C_D A / 2`` (0: none), unless a table.
    drag_speed, drag_force : tuple of float, optional
        A drag table [m/s], [N] (interpolated; the drag area is then unused).
    lateral_drag_area : float
        C_D A [m^2] of the cross-flow drag, spread uniformly over ``length`` (0: none).
    length : float
        Body length L [m] over which the cross-flow drag acts (centred on the centre of mass).
    heading_period : float
        Period [s] of the critically damped heading controller, a moment
        ``-J_t (w_c^2 psi + 2 w_c omega)`` with ``w_c = 2 pi / heading_period`` and ``J_t`` the
        body's yaw inertia with its added inertia; 0 switches it off.
    tolerance : float
        Newton converges when every update is below ``tolerance`` chords or radians.
    """

    mass: float
    yaw_inertia: float
    added_sway: float
    added_yaw: float
    joint_offset: float
    span: float
    fin: FoilInertia
    added_surge: float = 0.0
    drag_area: float = 0.0
    drag_speed: tuple[float, ...] | None = None
    drag_force: tuple[float, ...] | None = None
    lateral_drag_area: float = 0.0
    length: float = 1.0
    heading_period: float = 0.0
    tolerance: float = 1e-9
    max_iterations: int = 30

    def forward_drag(self, u: float, density: float) -> float:
        """Drag [N] opposing a forward speed ``u`` [m/s] (sign of u), table or drag area."""
        if self.drag_speed is not None and self.drag_force is not None:
            return math.copysign(float(np.interp(abs(u), self.drag_speed, self.drag_force)), u)
        return 0.5 * density * u * abs(u) * self.drag_area


def cross_flow_drag(body: FreeBody, v: float, omega: float, density: float,
                    points: int = 32) -> tuple[float, float]:
    """Lateral force [N] and yaw moment about the centre of mass [N m] of the cross-flow drag.

    Each element ``dxi`` of the body's length sees the lateral velocity ``v + omega xi`` and
    carries ``-rho C_D A |w| w dxi / (2 L)`` (midpoint rule on ``points`` elements).
    """
    if body.lateral_drag_area == 0.0:
        return 0.0, 0.0
    length = body.length
    xi = length * ((np.arange(points) + 0.5) / points - 0.5)
    w = v + omega * xi
    load = -0.5 * density * body.lateral_drag_area / length * np.abs(w) * w * (length / points)
    return float(np.sum(load)), float(np.sum(load * xi))


@dataclass(frozen=True)
class FreeSwimResult:
    """A free-swimming run.

    Attributes
    ----------
    time : ndarray, shape (n + 1,)
        t [s].
    position : ndarray of complex
        The body's centre of mass Z_c [m] (water's frame).
    heading, yaw_rate : ndarray
        psi [rad] and d psi/dt [rad/s].
    velocity : ndarray of complex
        dZ_c/dt [m/s] (water's frame).
    surge, sway : ndarray
        The body's velocity in its own axes, forward u and lateral v [m/s].
    pivot, pivot_velocity, fin_angle : ndarray
        The fin's pivot [m] and its velocity [m/s] (complex), its angle psi + theta [rad], in
        the water's frame.
    water_impulse : ndarray of complex
        The fin's water impulse P per metre [N s/m]; ``water_angular`` about the origin [N s].
    momentum : ndarray, shape (n + 1, 3)
        The whole system's (body, added mass, fin, water) linear momentum x, y [N s] and angular
        momentum about the origin [N m s].
    external : ndarray, shape (n + 1, 3)
        Drag and controller: force x, y [N] and moment about the origin [N m].
    drag : ndarray
        The body's forward drag [N] (opposing u).
    shed : ndarray
        Circulation of the vortex shed at each step [m^2/s].
    iterations : ndarray of int
        Newton iterations of each step.
    n_vortices : int
        Vortices in the wake at the end.
    fin_momentum : ndarray, shape (n + 1, 3)
        The fin's own linear [N s] and angular momentum about the origin [N m s].
    relative : ndarray, shape (n + 1, 4)
        The prescribed joint motion: h [m], dh/dt [m/s], theta [rad], dtheta/dt [rad/s].
    wake_z, wake_gamma : ndarray
        The wake at the end: positions [m] (complex) and circulations [m^2/s].
    """

    time: FloatArray
    position: ComplexArray
    heading: FloatArray
    yaw_rate: FloatArray
    velocity: ComplexArray
    surge: FloatArray
    sway: FloatArray
    pivot: ComplexArray
    pivot_velocity: ComplexArray
    fin_angle: FloatArray
    water_impulse: ComplexArray
    water_angular: FloatArray
    momentum: FloatArray
    external: FloatArray
    drag: FloatArray
    shed: FloatArray
    iterations: NDArray[np.int64]
    n_vortices: int
    fin_momentum: FloatArray
    relative: FloatArray
    wake_z: ComplexArray
    wake_gamma: FloatArray


@dataclass(slots=True)
class _Trial:
    """One trial of a step (private, not frozen: built several times per step)."""

    y: FloatArray
    v: FloatArray
    pose: Pose
    geometry: StepGeometry
    g_new: float
    p: complex
    l0: float
    momentum: FloatArray
    external: FloatArray
    residual: FloatArray


@dataclass
class _March:
    """Mutable state of the marching (private to :func:`simulate_free_swimming`)."""

    foil: Foil
    settings: FlowSettings
    body: FreeBody
    time: FloatArray
    rel: FloatArray  # (n + 1, 4): h, dh/dt, theta, dtheta/dt relative to the body
    y: FloatArray
    v: FloatArray
    momentum: FloatArray
    external: FloatArray
    p_hist: ComplexArray
    l_hist: FloatArray
    shed: FloatArray
    wake: WakeState
    slip: float
    basis: tuple[complex, complex, complex]
    added: list[list[float]] = field(default_factory=list)
    p_offset: complex = 0j
    l_offset: float = 0.0
    jacobian: FloatArray | None = None


def _rates(mr: _March, i: int, y: FloatArray) -> FloatArray:
    """BDF2 rates of the body's coordinates at step i (first order at step 1)."""
    dt = mr.settings.time_step
    if i >= 2:
        return np.asarray((3.0 * y - 4.0 * mr.y[i - 1] + mr.y[i - 2]) / (2.0 * dt))
    return np.asarray((y - mr.y[i - 1]) / dt)


def _pose(mr: _March, i: int, y: FloatArray, v: FloatArray) -> Pose:
    """The fin's pose at step i for the body at ``y`` moving at ``v``."""
    return body_fin_pose(mr.body, mr.rel[i], y, v, mr.foil.pivot_x)


def body_fin_pose(body: FreeBody, rel: FloatArray, y: FloatArray, v: FloatArray,
                  pivot_x: float) -> Pose:
    """The pose of a fin section whose pivot lies at body abscissa ``pivot_x`` [m], for the body
    at ``y`` = (X, Y, psi) [m, m, rad] moving at ``v`` and the driven joints at ``rel`` = (h,
    dh/dt, theta, dtheta/dt) [m, m/s, rad, rad/s] (water's frame)."""
    h, hd, th, thd = rel
    psi, omega = float(y[2]), float(v[2])
    e_psi = complex(math.cos(psi), math.sin(psi))
    lever = e_psi * complex(-body.joint_offset, h)
    pivot = complex(y[0], y[1]) + lever
    pivot_vel = complex(v[0], v[1]) + 1j * omega * lever + e_psi * 1j * hd
    angle, rate = psi + th, omega + thd
    rot = complex(math.cos(angle), math.sin(angle))
    arm = rot * pivot_x
    return Pose(pivot - arm, rot, (pivot_vel - 1j * rate * arm) / rot, rate, pivot, pivot_vel)


def _body_momentum(body: FreeBody, y: FloatArray, v: FloatArray) -> FloatArray:
    """Linear (x, y) and angular (about the origin) momentum of the body and its added mass."""
    psi, omega = float(y[2]), float(v[2])
    e_psi = complex(math.cos(psi), math.sin(psi))
    vel = complex(v[0], v[1])
    local = vel / e_psi
    p = body.mass * vel + e_psi * complex(body.added_surge * local.real,
                                          body.added_sway * local.imag)
    zc = complex(y[0], y[1])
    l0 = (body.yaw_inertia + body.added_yaw) * omega + (zc.conjugate() * p).imag
    return np.array([p.real, p.imag, l0])


def _fin_momentum(fin: FoilInertia, span: float, pose: Pose) -> FloatArray:
    """Linear and angular (about the origin) momentum of the fin's own mass [N s, N m s]."""
    return _fin_rows(fin, span, pose.rotation, pose.yaw_rate, pose.pivot, pose.pivot_velocity)


def _fin_rows(fin: FoilInertia, span: float, rotation: Any, rate: Any, pivot: Any,
              pivot_velocity: Any) -> FloatArray:
    """:func:`_fin_momentum` of one pose or of arrays of them (then rows of arrays)."""
    m = fin.mass * span
    offset = rotation * fin.x_cg
    zg = pivot + offset
    vg = pivot_velocity + 1j * rate * offset
    i_cg = (fin.inertia - fin.mass * fin.x_cg**2) * span
    l0 = i_cg * rate + m * (zg.conjugate() * vg).imag
    return np.array([m * vg.real, m * vg.imag, l0])


def _external(body: FreeBody, y: FloatArray, v: FloatArray, density: float) -> FloatArray:
    """Drag and heading control on the body: force x, y [N] and moment about the origin."""
    psi, omega = float(y[2]), float(v[2])
    e_psi = complex(math.cos(psi), math.sin(psi))
    local = complex(v[0], v[1]) / e_psi
    side, moment = cross_flow_drag(body, local.imag, omega, density)
    force = e_psi * complex(-body.forward_drag(local.real, density), side)
    if body.heading_period > 0:
        wc = 2.0 * math.pi / body.heading_period
        moment -= (body.yaw_inertia + body.added_yaw) * (wc * wc * psi + 2.0 * wc * omega)
    zc = complex(y[0], y[1])
    return np.array([force.real, force.imag, moment + (zc.conjugate() * force).imag])


def _trial(mr: _March, i: int, y: FloatArray, geo: StepGeometry) -> _Trial:
    """Impulses, momenta and the momentum balance's residual at step i for trial ``y``."""
    v = _rates(mr, i, y) if i else mr.v[0].copy()
    pose = _pose(mr, i, y, v)
    g_new = shed_strength(mr.foil, geo, mr.basis, pose.velocity, pose.yaw_rate)
    p, lp = geometry_impulse(mr.foil, geo, mr.added, pose, g_new)
    l0 = lp + (pose.pivot.conjugate() * p).imag + mr.l_offset
    p += mr.p_offset
    s = mr.body.span
    mom = (_body_momentum(mr.body, y, v) + _fin_momentum(mr.body.fin, s, pose)
           + s * np.array([p.real, p.imag, l0]))
    ext = _external(mr.body, y, v, mr.settings.density)
    res = np.zeros(3)
    if i:
        dt = mr.settings.time_step
        rate = ((3.0 * mom - 4.0 * mr.momentum[i - 1] + mr.momentum[i - 2]) / (2.0 * dt)
                if i >= 2 else (mom - mr.momentum[i - 1]) / dt)
        res = rate - ext
    return _Trial(y, v, pose, geo, g_new, p, l0, mom, ext, res)


def _scales(mr: _March) -> FloatArray:
    return np.array([mr.foil.chord, mr.foil.chord, 1.0])


def _fd_jacobian(mr: _March, i: int, tr: _Trial) -> FloatArray:
    """Forward-difference Jacobian of the residual (wake geometry held)."""
    scale = _scales(mr)
    jac = np.empty((3, 3))
    for k in range(3):
        yk = tr.y.copy()
        yk[k] += 1e-6 * scale[k]
        jac[:, k] = (_trial(mr, i, yk, tr.geometry).residual - tr.residual) / (1e-6 * scale[k])
    return jac


def _converge(mr: _March, i: int, y: FloatArray, geo: StepGeometry) -> tuple[_Trial, int]:
    """Newton-Broyden iteration of step i's momentum balance with the wake geometry ``geo``."""
    scale = _scales(mr)
    tr = _trial(mr, i, y, geo)
    if mr.jacobian is None or i <= 2:
        mr.jacobian = _fd_jacobian(mr, i, tr)
    last = math.inf
    for it in range(1, mr.body.max_iterations + 1):
        dy = np.linalg.solve(mr.jacobian, -tr.residual)
        size = float(np.max(np.abs(dy) / scale))
        if size < mr.body.tolerance:
            return tr, it
        if size > 0.1 * last:  # slow: measure the Jacobian again
            mr.jacobian = _fd_jacobian(mr, i, tr)
            dy = np.linalg.solve(mr.jacobian, -tr.residual)
        new = _trial(mr, i, tr.y + dy, geo)
        dr = new.residual - tr.residual
        mr.jacobian = mr.jacobian + np.outer(dr - mr.jacobian @ dy, dy) / float(dy @ dy)
        tr, last = new, size
    raise DivergenceError(f"the free-swimming step {i} (t = {mr.time[i]:.6g} s) did not "
                          f"converge in {mr.body.max_iterations} iterations (last update "
                          f"{last:.3g})")


def _geometry(mr: _March, pose: Pose) -> StepGeometry:
    return step_geometry(mr.foil, mr.wake, pose, mr.slip, mr.settings)


_EXTRAPOLATION = {2: (2.0, -1.0), 3: (3.0, -3.0, 1.0), 4: (4.0, -6.0, 4.0, -1.0),
                  5: (5.0, -10.0, 10.0, -5.0, 1.0)}


def _predict(mr: _March, i: int) -> FloatArray:
    """The body's coordinates at step i extrapolated from up to five previous steps."""
    if i == 1:
        return np.asarray(mr.y[0] + mr.settings.time_step * mr.v[0])
    weights = _EXTRAPOLATION[min(i, 5)]
    return np.asarray(np.asarray(weights[::-1]) @ mr.y[i - len(weights):i])


def _commit(mr: _March, i: int, tr: _Trial) -> None:
    """Store the converged step and shed its vortex."""
    wake, geo = mr.wake, tr.geometry
    mr.y[i], mr.v[i] = tr.y, tr.v
    mr.momentum[i], mr.external[i] = tr.momentum, tr.external
    mr.p_hist[i], mr.l_hist[i], mr.shed[i] = tr.p, tr.l0, tr.g_new
    if geo.hits:
        wake.hits += geo.hits
        wake.z = to_inertial(geo.z_body, geo.pose)
    wake.z = np.append(wake.z, to_inertial(np.array([geo.z_new]), tr.pose))
    wake.gamma = np.append(wake.gamma, tr.g_new)
    wake.leading = np.append(wake.leading, False)
    mr.slip = trailing_edge_slip(mr.foil, np.append(geo.zeta, geo.zeta_new), wake.gamma,
                                 tr.pose)
    check_finite(i, float(mr.time[i]), wake.z, tr.p, tr.l0, tr.y)
    if abs(tr.y[2]) >= 0.5 * math.pi:
        raise DivergenceError(f"the free body's heading reached {math.degrees(tr.y[2]):.1f} deg "
                              f"at step {i}: it turned away (weak or no heading control)")


def _step(mr: _March, i: int) -> int:
    """Advance the wake to step i and solve the body's momentum balance there."""
    y0 = _predict(mr, i)
    predicted = _pose(mr, i, y0, _rates(mr, i, y0))
    previous = _pose(mr, i - 1, mr.y[i - 1], mr.v[i - 1])
    advance(mr.foil, mr.wake, (previous, predicted), mr.settings)
    if mr.settings.merge is not None:
        jump = merge(mr.foil, mr.wake, predicted, mr.settings)
        mr.p_offset += jump[0]
        mr.l_offset += jump[1] + (predicted.pivot.conjugate() * jump[0]).imag
    tr, iterations = _converge(mr, i, y0, _geometry(mr, predicted))
    if float(np.max(np.abs(tr.y - y0) / _scales(mr))) > 1e-7:
        tr, more = _converge(mr, i, tr.y, _geometry(mr, tr.pose))
        iterations += more
    _commit(mr, i, tr)
    return iterations


def _start(foil: Foil, motion: Motion, settings: FlowSettings, body: FreeBody) -> _March:
    n = settings.n_steps
    time = settings.time_step * np.arange(n + 1, dtype=np.float64)
    s = motion.state(time)
    rel = np.column_stack([s.heave, s.heave_velocity, s.pitch, s.pitch_velocity])
    y, v = np.zeros((n + 1, 3)), np.zeros((n + 1, 3))
    y[0, 0], y[0, 1] = settings.origin.real, settings.origin.imag
    v[0, 0] = settings.speed  # the first guess of the mean speed
    return _March(foil, settings, body, time, rel, y, v, np.zeros((n + 1, 3)),
                  np.zeros((n + 1, 3)), np.zeros(n + 1, complex), np.zeros(n + 1),
                  np.zeros(n + 1), WakeState.empty(), settings.speed, kutta_basis(foil),
                  (settings.density * foil.body.added_impulse).tolist())


def simulate_free_swimming(foil: Foil, motion: Motion, settings: FlowSettings,
                           body: FreeBody, compiled_march: bool = True) -> FreeSwimResult:
    """March the free-swimming robot from ``settings.speed`` (its first forward speed [m/s]).

    Parameters
    ----------
    foil : Foil
        The fin's section, body model and pivot.
    motion : Motion
        The fin's sway ``heave`` [m] and yaw ``pitch`` [rad] relative to the body.
    settings : FlowSettings
        The flow's physics and numerics; ``speed`` is the body's initial forward speed.
    body : FreeBody
        The body and the fin's mounting.
    compiled_march : bool
        March in compiled code (:mod:`caudal.flow.compiled_free`, the same algorithm) where it
        covers the foil and the settings (:func:`caudal.flow.compiled.compilable`); False: this
        module's Python march.

    Returns
    -------
    FreeSwimResult

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, the body turning beyond 90 deg, or a step that does not converge.
    """
    if settings.release_rule != "local" or settings.leading_edge is not None:
        raise ValueError("free swimming sheds at the trailing edge with release_rule = 'local'")
    mr = _start(foil, motion, settings, body)
    if compiled_march and compiled.compilable(foil, settings):
        done = compiled_free.march_free(mr)
        if done is not None:
            return _finish(mr, done)
        mr = _start(foil, motion, settings, body)  # the wake needs the tree code
    _commit(mr, 0, _trial(mr, 0, mr.y[0], _geometry(mr, _pose(mr, 0, mr.y[0], mr.v[0]))))
    iterations = np.zeros(settings.n_steps + 1, dtype=np.int64)
    for i in range(1, settings.n_steps + 1):
        iterations[i] = _step(mr, i)
    return _finish(mr, iterations)


def _finish(mr: _March, iterations: NDArray[np.int64]) -> FreeSwimResult:
    psi = mr.y[:, 2].copy()
    e_psi = np.cos(psi) + 1j * np.sin(psi)
    vel = mr.v[:, 0] + 1j * mr.v[:, 1]
    local = vel / e_psi
    lever = e_psi * (-mr.body.joint_offset + 1j * mr.rel[:, 0])  # _pose, every step at once
    pivot = mr.y[:, 0] + 1j * mr.y[:, 1] + lever
    omega = mr.v[:, 2]
    pivot_vel = vel + 1j * omega * lever + e_psi * 1j * mr.rel[:, 1]
    angle = psi + mr.rel[:, 2]
    fin = np.ascontiguousarray(_fin_rows(mr.body.fin, mr.body.span, np.cos(angle)
                                         + 1j * np.sin(angle), omega + mr.rel[:, 3], pivot,
                                         pivot_vel).T)
    drag = np.array([mr.body.forward_drag(float(u), mr.settings.density) for u in local.real])
    return FreeSwimResult(mr.time, mr.y[:, 0] + 1j * mr.y[:, 1], psi, mr.v[:, 2].copy(), vel,
                          local.real.copy(), local.imag.copy(), pivot, pivot_vel,
                          psi + mr.rel[:, 2],
                          mr.p_hist.copy(), mr.l_hist.copy(), mr.momentum.copy(),
                          mr.external.copy(), drag, mr.shed.copy(), iterations,
                          int(mr.wake.gamma.size), fin, mr.rel.copy(), mr.wake.z.copy(),
                          mr.wake.gamma.copy())


def joint_loads(result: FreeSwimResult, span: float) -> tuple[ComplexArray, FloatArray,
                                                              FloatArray]:
    """What the body does on the fin through its joints, and the power the joints deliver.

    From the fin's momentum balance (central differences of the recorded histories): the force
    on the fin ``F_j = dPi_fin/dt + s dP/dt`` [N] (complex, water's frame), the moment on it
    about its pivot ``M_j`` [N m], and the joints' power ``Re(conj(F_j) e^{i psi} i dh/dt) + M_j
    dtheta/dt`` [W] (the work done on the fin relative to the body; ``span`` s [m]).
    """
    t, zp, vp = result.time, result.pivot, result.pivot_velocity
    fin_p = result.fin_momentum[:, 0] + 1j * result.fin_momentum[:, 1]
    force = np.gradient(fin_p + span * result.water_impulse, t, edge_order=2)
    # moments about the moving pivot (differencing about the far origin loses accuracy)
    lever = np.imag(np.conj(zp) * (fin_p + span * result.water_impulse))
    about_pivot = result.fin_momentum[:, 2] + span * result.water_angular - lever
    moment = (np.gradient(about_pivot, t, edge_order=2)
              + np.imag(np.conj(vp) * (fin_p + span * result.water_impulse)))
    sway = np.exp(1j * result.heading) * 1j * result.relative[:, 1]
    power = np.real(np.conj(force) * sway) + moment * result.relative[:, 3]
    return force, moment, power


PERIODIC_TOLERANCE = 0.01
"""Largest cycle-to-cycle change of the body's mean speed and of its recoil's first harmonics
(:func:`caudal.flow.coupled.cycle_change`) that counts as periodic [-]."""


def check_periodic(result: FreeSwimResult, period: float, chord: float,
                   tolerance: float = PERIODIC_TOLERANCE) -> dict[str, float]:
    """Cycle-to-cycle change of the surge speed (relative to its mean), the sway velocity and
    the heading rate; raise if one exceeds ``tolerance``.

    Raises
    ------
    caudal.errors.DivergenceError
        Not periodic (or shorter than two periods): the mean speed is still drifting.
    """
    t = result.time
    mean_u = float(np.mean(result.surge[t >= t[-1] - period]))
    changes = {
        "surge": cycle_change(t, result.surge, period, abs(mean_u)),
        "sway": cycle_change(t, result.sway, period, 0.01 * chord / period),
        "yaw": cycle_change(t, result.yaw_rate, period, 0.01 / period),
    }
    for name, change in changes.items():
        if not change <= tolerance:
            raise DivergenceError(
                f"the free-swimming body's {name} did not settle into a periodic state: it "
                f"changed by {100 * change:.3g} % between the last two cycles (allowed "
                f"{100 * tolerance:g} %); run more cycles or start nearer the mean speed")
    return changes
