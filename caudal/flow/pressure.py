"""Second route to the loads: surface pressure from the unsteady Bernoulli equation.

Independent of the impulse formulas of :mod:`caudal.flow.solver`, used to cross-check them.  On
points fixed on the body surface (body frame),

    p / rho = -(d phi / dt)_body + v_b . u - |u|^2 / 2 + C(t),

with ``phi`` the inertial potential, ``u`` the fluid velocity and ``v_b`` the body velocity at the
point.  The potential of each wake vortex and its image is made single valued on the surface by a
branch cut through the trailing edge: on the circle it is ``Gamma/(2 pi)`` times the angle
``arg((zeta - zeta_k)/(zeta - zeta_k'))`` continued from the trailing edge round the body, in
closed form (:func:`pair_angle`: exact however close a vortex comes to the wall, where unwrapping
sampled angles would miss the turn of 2 pi under it).
A uniform C(t) exerts no force or moment on a closed body.

With leading-edge shedding, the leading-edge vortices enter through the rate of their potential
and each release through the impulse of its cut (:class:`SurfaceRecorder`; docs/theory.md,
section 9); the cut's moment is not added, so with shedding only the force is a cross-check.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow.body import laurent_derivative, laurent_eval
from caudal.flow.kinematics import Motion, Pose
from caudal.flow.march import TWO_PI_I, FlowSettings, Foil, vortex_velocity
from caudal.flow.solver import FlowResult, simulate_flow

ComplexArray = NDArray[np.complex128]


def pair_angle(sigma: NDArray[np.float64], zeta_v: ComplexArray, radius: float,
               cut: float) -> NDArray[np.float64]:
    """``arg(-(zeta - zeta_k) / (zeta - zeta_k'))`` on the circle, continuous except at ``cut``.

    For ``zeta = R e^{i sigma}`` and a vortex at ``zeta_k = r e^{i beta}`` (image
    ``zeta_k' = R^2 / conj(zeta_k)``) the angle is ``-u - 2 arg(1 - (R/r) e^{-iu})`` with
    ``u = sigma - beta`` taken in ``(cut - beta, cut - beta + 2 pi]``: exact however close the
    vortex is to the circle (no unwrapping of sampled values), with the potential's jump at the
    circle angle ``cut`` [rad]. Shape (len(sigma), len(zeta_v)) [rad].
    """
    beta = np.angle(zeta_v)
    rho = radius / np.abs(zeta_v)
    u = cut - beta + np.mod(sigma[:, None] - cut, 2.0 * np.pi)
    return np.asarray(-u - 2.0 * np.angle(1.0 - rho * np.exp(-1j * u)))


@numba.njit(cache=True)
def wake_on_surface(sigma: NDArray[np.float64], zeta_s: ComplexArray, zeta_v: ComplexArray,
                    gamma: NDArray[np.float64], radius: float,
                    cut: float) -> tuple[NDArray[np.float64], ComplexArray]:  # pragma: no cover
    """The trailing-edge vortices' potential [m^2/s] (:func:`pair_angle` times their
    circulations over 2 pi) and ``dW/dzeta`` [m/s] (with their images) at the surface points
    ``zeta_s`` (circle angles ``sigma``), compiled: the two sums over the vortices of
    :meth:`SurfaceRecorder.__call__` (``tests/test_compiled.py`` holds them to the numpy)."""
    n_s, n_v = sigma.size, zeta_v.size
    phi = np.zeros(n_s)
    dw = np.zeros(n_s, np.complex128)
    two_pi = 2.0 * np.pi
    turn = np.empty(n_s)  # the points' angles from the cut, the same for every vortex
    for p in range(n_s):
        turn[p] = np.mod(sigma[p] - cut, two_pi)
    for k in range(n_v):
        beta = np.angle(zeta_v[k])
        rho = radius / abs(zeta_v[k])
        img = radius**2 / zeta_v[k].conjugate()
        for p in range(n_s):
            u = cut - beta + turn[p]
            # arg(1 - rho e^{-iu}), written out: the same floating-point operations
            phi[p] += (-u - 2.0 * np.arctan2(rho * np.sin(u), 1.0 - rho * np.cos(u))) * gamma[k]
            dw[p] += gamma[k] * (1.0 / (zeta_s[p] - zeta_v[k]) - 1.0 / (zeta_s[p] - img))
    for p in range(n_s):
        phi[p] /= two_pi
        dw[p] /= TWO_PI_I
    return phi, dw


@dataclass
class SurfaceRecorder:
    """Observer that samples potential, its rate and the velocity on the body surface.

    Per step it stores the potential of the body's motion and of the trailing-edge vortices
    (differenced in time later).  Vortices the leading edge shed enter through the rate of their
    potential at the fixed surface points, from their own velocities (a vortex gliding close to
    the wall would otherwise ask the time step to resolve its passage); one released in the step
    adds its potential as a jump, and the impulse of its cut from the leading edge as a load
    (:meth:`_cut`), both spread like the impulse route's central difference.  ``core_radius``
    [m] must be the run's blob core.
    """

    foil: Foil
    n_points: int = 1024
    core_radius: float = 0.0
    phi: list[NDArray[np.float64]] = field(default_factory=list)
    phi_rate: list[NDArray[np.float64]] = field(default_factory=list)
    created: list[NDArray[np.float64]] = field(default_factory=list)
    cut: list[complex] = field(default_factory=list)
    velocity: list[ComplexArray] = field(default_factory=list)
    rigid: list[ComplexArray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.sigma_te = float(np.angle(self.foil.cmap.zeta_trailing_edge))
        self.sigma = self.sigma_te + 2.0 * np.pi * (np.arange(self.n_points) + 0.5) / self.n_points
        self.zeta = self.foil.body.radius * np.exp(1j * self.sigma)
        self.z = self.foil.cmap.z(self.zeta)
        self.dz = self.foil.cmap.dz(self.zeta)

    def __call__(self, step: int, pose: Pose, zeta_v: ComplexArray,
                 gamma: NDArray[np.float64], leading: NDArray[np.bool_]) -> None:
        body = self.foil.body
        f = body.motion_coefficients(pose.velocity, pose.yaw_rate)
        phi = np.real(laurent_eval(f, self.zeta))
        dw = laurent_derivative(f, self.zeta)
        rate, created, cut = np.zeros(self.n_points), np.zeros(self.n_points), 0j
        if zeta_v.size:
            img = np.asarray(body.radius**2 / np.conj(zeta_v), dtype=np.complex128)
            te = ~leading
            phi_te, dw_te = wake_on_surface(self.sigma, self.zeta, zeta_v[te], gamma[te],
                                            body.radius, self.sigma_te)
            phi = phi + phi_te
            if leading.any():
                rate = self._rate(pose, zeta_v, gamma, leading, img)
            if leading[-1]:  # released in this step (appended last)
                created = pair_angle(self.sigma, zeta_v[-1:], body.radius,
                                     self.sigma_te + np.pi) @ gamma[-1:] / (2.0 * np.pi)
                cut = self._cut(pose, complex(zeta_v[-1]), float(gamma[-1]))
            dw = dw + dw_te
            if leading.any():
                lead = zeta_v[leading], img[leading]
                dw = dw + (1.0 / (self.zeta[:, None] - lead[0])
                           - 1.0 / (self.zeta[:, None] - lead[1])) @ gamma[leading] / TWO_PI_I
        self.phi.append(phi)
        self.phi_rate.append(rate)
        self.created.append(created)
        self.cut.append(cut)
        self.velocity.append(np.conj(dw / self.dz))
        self.rigid.append(pose.velocity + 1j * pose.yaw_rate * self.z)

    def _cut(self, pose: Pose, zeta_new: complex, gamma_new: float) -> complex:
        """Impulse per unit density [m^3/s], inertial axes, of the cut from the leading edge to
        a vortex released there now: ``-i Gamma (z_v - z_LE)``.

        The impulse of a vortex and its image is the surface integral of its potential (cut at
        the leading edge) plus this term.  A vortex released off the edge brings it in at once:
        the impulse route sees that as a load (the body supplies the impulse of the vorticity
        it sheds), the surface potential does not, so it is added here.  This makes the two
        routes agree on the release by construction (docs/theory.md, section 9)."""
        cmap = self.foil.cmap
        z_v, z_le = cmap.z(np.array([zeta_new, -complex(cmap.zeta_trailing_edge)]))
        return complex(pose.rotation * (-1j) * gamma_new * (z_v - z_le))

    def _rate(self, pose: Pose, zeta_v: ComplexArray, gamma: NDArray[np.float64],
              leading: NDArray[np.bool_], img: ComplexArray) -> NDArray[np.float64]:
        """d/dt [m^2/s^2] of the leading-edge vortices' potential at the surface points, each
        moving at its velocity in the whole wake (body frame); one released in this step counts
        half (it moves over half the central difference's span).
        ``d arg(...)/dt = Im(-zeta_k'/(zeta - zeta_k) + (d zeta_k'/dt)/(zeta - zeta_k'))``."""
        cmap = self.foil.cmap
        weight = gamma * leading
        weight[-1] *= 0.5 if leading[-1] else 1.0
        u = vortex_velocity(self.foil, zeta_v, gamma, pose, self.core_radius, exact_images=True)
        z_b = cmap.z(zeta_v)
        zdot = (u / pose.rotation - (pose.velocity + 1j * pose.yaw_rate * z_b)) / cmap.dz(zeta_v)
        imgdot = -self.foil.body.radius**2 * np.conj(zdot) / np.conj(zeta_v) ** 2
        d = self.zeta[:, None]
        return np.asarray(np.imag(-zdot / (d - zeta_v) + imgdot / (d - img)) @ weight
                          / (2.0 * np.pi))


@dataclass(frozen=True)
class PressureLoads:
    """Loads by surface pressure: ``force`` [N/m] complex, inertial axes; ``moment`` [N m/m]
    about the pivot; ``pressure`` [Pa] on the surface samples (steps x points)."""

    force: ComplexArray
    moment: NDArray[np.float64]
    pressure: NDArray[np.float64]


def pressure_loads(recorder: SurfaceRecorder, time: NDArray[np.float64], density: float,
                   rotation: ComplexArray) -> PressureLoads:
    """Integrate the Bernoulli pressure recorded by ``recorder`` over the surface."""
    phi = np.array(recorder.phi)
    u = np.array(recorder.velocity)
    vb = np.array(recorder.rigid)
    created = np.array(recorder.created)
    span = np.gradient(time) * 2.0  # t[i+1] - t[i-1] inside, twice the step at the ends
    jumps = created + np.concatenate([created[1:], np.zeros((1, created.shape[1]))])
    dphi = (np.gradient(phi, time, axis=0, edge_order=2) + np.array(recorder.phi_rate)
            + jumps / span[:, None])
    p = -density * (dphi - np.real(np.conj(vb) * u) + 0.5 * np.abs(u) ** 2)
    dz = recorder.dz * 1j * recorder.zeta * (2.0 * np.pi / recorder.n_points)
    force_body = 1j * (p @ dz)
    arm = recorder.z - recorder.foil.pivot_x
    moment = np.imag((p * np.conj(arm)) @ (1j * dz))
    cut = np.array(recorder.cut)
    cut_force = -density * (cut + np.concatenate([cut[1:], [0j]])) / span
    return PressureLoads(rotation * force_body + cut_force, moment, p)


def simulate_with_pressure(foil: Foil, motion: Motion, settings: FlowSettings,
                           n_points: int = 1024, first_step: int = 0
                           ) -> tuple[FlowResult, PressureLoads]:
    """Run :func:`simulate_flow` and also return the loads by surface pressure.

    The surface is sampled from step ``first_step`` on (the pressure loads then hold steps
    ``first_step ..`` of the flow's); a window saves most of the sampling's cost, which grows
    with the wake, and leaves the steps before it to the compiled march where it covers the
    case (:func:`caudal.flow.compiled.compilable`). The potential's time derivative is
    one-sided at the window's first step, so compare from ``first_step + 1`` on.
    """
    rec = SurfaceRecorder(foil, n_points, settings.core_radius)

    def observer(step: int, pose: Pose, zeta_v: ComplexArray, gamma: NDArray[np.float64],
                 leading: NDArray[np.bool_]) -> None:
        if step >= first_step:
            rec(step, pose, zeta_v, gamma, leading)

    # the observer names its steps, so that the compiled march runs the steps before the window
    flow = simulate_flow(foil, motion, settings, observer=observer,
                         observe_steps=range(first_step, settings.n_steps + 1))
    rotation = np.exp(1j * flow.pitch[first_step:])
    return flow, pressure_loads(rec, flow.time[first_step:], settings.density, rotation)
