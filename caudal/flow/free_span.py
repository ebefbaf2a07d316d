"""The free-swimming robot with a fin of finite span: the body, the lifting line's strips and
their wakes marched together (docs/theory.md, sections 10 and 12).

The body is :mod:`caudal.flow.free_body`'s (surge, sway and yaw, its added mass, drag and
heading control); its fin is :mod:`caudal.flow.lifting_line`'s: ``N`` strips, each a 2-D
section in its own onset ``i w_j(t)``, the 3-D correction that the outer wake's rings induce.
The driven joints place the fin on the body (:func:`caudal.flow.free_body.body_fin_pose`), and
every strip moves with the fin's pose. The unknowns of a step are the body's ``(X, Y, psi)``;
the body's equations take the whole fin's loads, the strips' (their Froude-Krylov force
included, :func:`caudal.flow.coupled_span.strip_force`) summed with the span weights ``w_j``,
where :func:`caudal.flow.free_body.simulate_free_swimming` takes the 2-D section's times the
span:

    d/dt (Pi_body + Pi_added + Pi_fin) = F_ext + sum_j w_j F_j,
    d/dt (L_body + L_added + L_fin) = M_ext + sum_j w_j (M_j + Im(conj(Z_p) F_j)),

``F_j`` the strip's force [N/m] and ``M_j`` its moment about the pivot ``Z_p`` [N m/m], every
rate by BDF2. As in :mod:`caudal.flow.coupled_span`, the strips' wake geometries are held for
trial coordinates, each strip's bound circulation is affine in its onset
(:func:`caudal.flow.lifting_line.bound_affine`) and the newest ring's N x N system gives the
onsets. Newton's iteration on the three coordinates takes a finite-difference Jacobian kept
current by Broyden's update, the geometries computed at the predicted pose and again at the
converged one.

What is conserved. A strip's force is ``F_j = -dP_j/dt + i rho A_j dw_j/dt`` (``P_j`` its
impulse relative to its onset, ``A_j`` its section's area): a rate, so the linear momentum
``Pi_body + Pi_added + Pi_fin + sum_j w_j (P_j - i rho A_j w_j)`` changes only by ``F_ext``.
Its moment about the origin is ``-d/dt (L_j - rho A_j Re(Z_A) w_j) - w_j Re(P_j + rho A_j
dZ_A/dt)`` (``L_j`` the angular impulse about the origin, ``Z_A`` the section's centroid): the
uniform onset carries the strip's vortex system across and turns its impulse's moment arm, a
moment the planar outer wake does not return (the lifting line's, not a 3-D flow's). The
water's angular impulse recorded here accumulates that moment (trapezoidal rule), so the
recorded angular momentum changes only by ``M_ext`` too, to the march's accuracy.

The outer wake's rings lie a fixed ``U dt`` apart, ``U`` the settings' speed (the body's first
forward speed): the mean speed should be near it (:mod:`caudal.flow.outer_wake`). The onsets are
lateral in the water's frame, as for a clamped fin (the body's heading small).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow import free_body as fb
from caudal.flow.coupled_span import _ddt, strip_force
from caudal.flow.kinematics import Motion, Pose, relative_pose
from caudal.flow.lifting_line import (
    _commit,
    _control_geometry,
    _extrapolate,
    _start,
    _Strip,
    bound_affine,
)
from caudal.flow.march import FlowSettings, Foil, StepGeometry, advance, merge, step_geometry
from caudal.flow.outer_wake import SpanSettings, outer_kernel, stations
from caudal.flow.planform import Planform

__all__ = ["FreeSpanResult", "simulate_free_span"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class FreeSpanResult:
    """A free-swimming run with the fin on the lifting line.

    Attributes
    ----------
    free : FreeSwimResult
        The body's record (:class:`caudal.flow.free_body.FreeSwimResult`); its water impulse
        and angular impulse are the whole fin's divided by the span (module notes), so that
        ``span * water_impulse`` is the whole fin's and :func:`caudal.flow.free_body.
        joint_loads` applies; its shed circulation and wake are the mid-span strip's.
    weight : ndarray, shape (N,)
        The span weights [m].
    onset, circulation : ndarray, shape (n + 1, N)
        Each strip's 3-D correction w [m/s] and bound circulation [m^2/s].
    impulse : ndarray of complex, shape (n + 1, N)
        Each strip's impulse relative to its onset P_j [N s/m].
    angular : ndarray, shape (n + 1, N)
        Each strip's angular impulse about the origin L_j [N s].
    area, centroid : ndarray, shape (N,)
        Each section's area [m^2] and centroid's abscissa behind its pivot [m] (body frame).
    strips : tuple
        The strips' final marching states (their wakes).
    """

    free: fb.FreeSwimResult
    weight: FloatArray
    onset: FloatArray
    circulation: FloatArray
    impulse: ComplexArray
    angular: FloatArray
    area: FloatArray
    centroid: ComplexArray
    strips: tuple[_Strip, ...]


@dataclass
class _Swim:
    """Mutable state of the marching (private to :func:`simulate_free_span`)."""

    mr: fb._March
    strips: list[_Strip]
    q: FloatArray
    weight: FloatArray
    own: FloatArray
    onset: FloatArray
    gamma: FloatArray
    jacobian: FloatArray | None = None


@dataclass(frozen=True)
class _Trial:
    y: FloatArray
    v: FloatArray
    poses: tuple[Pose, ...]
    onset: FloatArray
    own: FloatArray
    external: FloatArray
    residual: FloatArray


def _poses(sw: _Swim, i: int, y: FloatArray, v: FloatArray) -> tuple[Pose, ...]:
    return tuple(fb.body_fin_pose(sw.mr.body, sw.mr.rel[i], y, v, s.foil.pivot_x)
                 for s in sw.strips)


def _trial(sw: _Swim, i: int, y: FloatArray, geos: Sequence[StepGeometry],
           history: FloatArray) -> _Trial:
    """Onsets, the whole fin's loads and the body's momentum balance at step i for ``y``."""
    mr = sw.mr
    v = fb._rates(mr, i, y) if i else mr.v[0].copy()
    poses = _poses(sw, i, y, v)
    cd = np.array([bound_affine(s, g, p) for s, g, p in zip(sw.strips, geos, poses,
                                                             strict=True)])
    q0 = sw.q[0]
    w = np.linalg.solve(np.eye(len(poses)) - q0 * cd[None, :, 1], history + q0 @ cd[:, 0])
    body = mr.body
    own = fb._body_momentum(body, y, v) + fb._fin_momentum(body.fin, body.span, poses[0])
    ext = fb._external(body, y, v, mr.settings.density)
    res = np.zeros(3)
    if i:
        dt = mr.settings.time_step
        dw = _ddt(sw.onset, i, w, dt)
        water = np.zeros(3)
        for s, g, p, wj, dj, weight in zip(sw.strips, geos, poses, w, dw, sw.weight,
                                           strict=True):
            force, mom = strip_force(s, i, g, p, float(wj), float(dj), dt)
            water += weight * np.array([force.real, force.imag,
                                        mom + (p.pivot.conjugate() * force).imag])
        res = _ddt(sw.own, i, own, dt) - ext - water
    return _Trial(y, v, poses, w, own, ext, res)


def _fd_jacobian(sw: _Swim, i: int, tr: _Trial, geos: Sequence[StepGeometry],
                 history: FloatArray) -> FloatArray:
    """Forward-difference Jacobian of the residual (the strips' geometries held)."""
    scale = fb._scales(sw.mr)
    jac = np.empty((3, 3))
    for k in range(3):
        yk = tr.y.copy()
        yk[k] += 1e-6 * scale[k]
        jac[:, k] = ((_trial(sw, i, yk, geos, history).residual - tr.residual)
                     / (1e-6 * scale[k]))
    return jac


def _converge(sw: _Swim, i: int, y: FloatArray, geos: Sequence[StepGeometry],
              history: FloatArray) -> tuple[_Trial, int]:
    """Newton-Broyden iteration of step i's momentum balance with the geometries ``geos``."""
    scale, body = fb._scales(sw.mr), sw.mr.body
    tr = _trial(sw, i, y, geos, history)
    if sw.jacobian is None or i <= 2:
        sw.jacobian = _fd_jacobian(sw, i, tr, geos, history)
    last = math.inf
    for it in range(1, body.max_iterations + 1):
        dy = np.linalg.solve(sw.jacobian, -tr.residual)
        size = float(np.max(np.abs(dy) / scale))
        if size < body.tolerance:
            return tr, it
        if size > 0.1 * last:  # slow: measure the Jacobian again
            sw.jacobian = _fd_jacobian(sw, i, tr, geos, history)
            dy = np.linalg.solve(sw.jacobian, -tr.residual)
        new = _trial(sw, i, tr.y + dy, geos, history)
        dr = new.residual - tr.residual
        sw.jacobian = sw.jacobian + np.outer(dr - sw.jacobian @ dy, dy) / float(dy @ dy)
        tr, last = new, size
    raise DivergenceError(f"the free-swimming step {i} (t = {sw.mr.time[i]:.6g} s) with the "
                          f"fin on the lifting line did not converge in {body.max_iterations} "
                          f"iterations (last update {last:.3g})")


def _geometries(sw: _Swim, poses: Sequence[Pose], guess: FloatArray) -> list[StepGeometry]:
    return [step_geometry(s.foil, s.wake, relative_pose(p, 1j * float(g)), s.slip, s.settings)
            for s, p, g in zip(sw.strips, poses, guess, strict=True)]


def _advance(sw: _Swim, i: int, predicted: Sequence[Pose], guess: FloatArray) -> None:
    """Carry each strip's wake from step i - 1 to the predicted pose at step i."""
    mr = sw.mr
    before = _poses(sw, i - 1, mr.y[i - 1], mr.v[i - 1])
    for j, s in enumerate(sw.strips):
        w0 = float(sw.onset[i - 1, j])
        advance(s.foil, s.wake, (relative_pose(before[j], 1j * w0),
                                 relative_pose(predicted[j], 1j * float(guess[j]))), s.settings,
                (1j * w0, 1j * complex(guess[j])))
        if s.settings.merge is not None:
            jump = merge(s.foil, s.wake, predicted[j], s.settings)
            s.p_offset += jump[0]
            s.l_offset += jump[1] + float(np.imag(np.conj(predicted[j].pivot) * jump[0]))


def _step(sw: _Swim, i: int) -> int:
    """Advance the strips' wakes to step i, solve the body's balance there, shed."""
    mr = sw.mr
    guess = _extrapolate(sw.onset, i)
    y0 = mr.y[0].copy() if i == 0 else fb._predict(mr, i)
    predicted = _poses(sw, i, y0, mr.v[0] if i == 0 else fb._rates(mr, i, y0))
    if i > 0:
        _advance(sw, i, predicted, guess)
    history = (np.einsum("lij,lj->i", sw.q[1:i + 1], sw.gamma[i - 1::-1]) if i > 0
               else np.zeros(len(sw.strips)))
    geos = _geometries(sw, predicted, guess)
    if i == 0:  # the initial state is given
        _accept(sw, 0, _trial(sw, 0, y0, geos, history), geos)
        return 0
    tr, iterations = _converge(sw, i, y0, geos, history)
    if float(np.max(np.abs(tr.y - y0) / fb._scales(mr))) > 1e-7:
        geos = _geometries(sw, tr.poses, guess)
        tr, more = _converge(sw, i, tr.y, geos, history)
        iterations += more
    _accept(sw, i, tr, geos)
    return iterations


def _accept(sw: _Swim, i: int, tr: _Trial, geos: Sequence[StepGeometry]) -> None:
    """Store the converged step and shed each strip's vortex."""
    mr = sw.mr
    mr.y[i], mr.v[i], mr.external[i] = tr.y, tr.v, tr.external
    sw.own[i], sw.onset[i] = tr.own, tr.onset
    t = float(mr.time[i])
    for j, s in enumerate(sw.strips):
        c, d = bound_affine(s, geos[j], tr.poses[j])
        sw.gamma[i, j] = c + d * tr.onset[j]
        _commit(s, i, geos[j], relative_pose(tr.poses[j], 1j * tr.onset[j]), t, None, False)
    mr.shed[i] = sw.strips[0].shed[i]
    if abs(tr.y[2]) >= 0.5 * math.pi:
        raise DivergenceError(f"the free body's heading reached {math.degrees(tr.y[2]):.1f} deg "
                              f"at step {i}: it turned away (weak or no heading control)")


def simulate_free_span(foils: Sequence[Foil], planform: Planform, span: SpanSettings,
                       motion: Motion, settings: Sequence[FlowSettings], body: fb.FreeBody,
                       stop: Callable[[fb.FreeSwimResult], bool] | None = None,
                       steps_per_cycle: int = 0) -> FreeSpanResult:
    """March the free-swimming robot with its fin on the lifting line (module notes).

    Parameters
    ----------
    foils, planform, span, settings :
        As for :func:`caudal.flow.lifting_line.simulate_span` (release rule "local", no
        leading-edge shedding); ``settings[0].speed`` is the body's first forward speed [m/s].
    motion : Motion
        The fin's sway ``heave`` [m] and yaw ``pitch`` [rad] relative to the body.
    body : FreeBody
        The body and the fin's mounting; ``body.span`` [m] the fin's span (its mass and
        inertia per metre times it).
    stop, steps_per_cycle :
        With both, ``stop`` sees the run so far at each cycle's end and ends it by returning
        True.

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, the body turning beyond 90 deg, or a step that does not converge.
    ValueError
        Mismatched strips or an option the march does not support.
    """
    st = stations(planform, span)
    first = settings[0]
    if len(foils) != st.z.size or len(settings) != st.z.size:
        raise ValueError(f"one foil and one settings per station ({st.z.size}) are needed")
    if any(s.leading_edge is not None or s.release_rule != "local" for s in settings):
        raise ValueError("free swimming sheds at the trailing edge with release_rule = 'local'")
    n = first.n_steps
    u_dt = first.speed * first.time_step
    q = outer_kernel(planform, span, n + 1, first.release_fraction * u_dt, u_dt,
                     *_control_geometry(planform, span))
    count = st.z.size
    sw = _Swim(fb._start(foils[0], motion, first, body),
               [_start(f, s, n) for f, s in zip(foils, settings, strict=True)], q, st.weight,
               np.zeros((n + 1, 3)), np.zeros((n + 1, count)), np.zeros((n + 1, count)))
    iterations = np.zeros(n + 1, dtype=np.int64)
    for i in range(n + 1):
        iterations[i] = _step(sw, i)
        if (stop is not None and steps_per_cycle and i and i % steps_per_cycle == 0
                and i < n and stop(_finish(sw, iterations, i).free)):
            return _finish(sw, iterations, i)
    return _finish(sw, iterations, n)


def _finish(sw: _Swim, iterations: NDArray[np.int64], end: int) -> FreeSpanResult:
    """The record of steps 0 .. ``end``."""
    k = slice(0, end + 1)
    mr, s = sw.mr, sw.mr.body.span
    impulse = np.column_stack([strip.p[k] for strip in sw.strips])
    area = np.array([strip.foil.body.area for strip in sw.strips])
    centroid = np.array([strip.foil.body.centroid - strip.foil.pivot_x for strip in sw.strips],
                        dtype=complex)
    y, v, rel = mr.y[k], mr.v[k], mr.rel[k]
    poses = [_poses(sw, i, y[i], v[i])[0] for i in range(end + 1)]
    pivot = np.array([p.pivot for p in poses])
    rot = np.array([p.rotation for p in poses])
    rate = np.array([p.yaw_rate for p in poses])
    pivot_vel = np.array([p.pivot_velocity for p in poses])
    angular = (np.column_stack([strip.lp[k] for strip in sw.strips])
               + np.imag(np.conj(pivot)[:, None] * impulse))
    w = sw.onset[k]
    z_a = pivot[:, None] + rot[:, None] * centroid[None, :]
    v_a = pivot_vel[:, None] + 1j * rate[:, None] * rot[:, None] * centroid[None, :]
    rho = mr.settings.density
    linear = (impulse - 1j * rho * area * w) @ sw.weight
    source = (w * np.real(impulse + rho * area * v_a)) @ sw.weight  # the onset's moment, - M
    turned = np.concatenate([[0.0], np.cumsum(0.5 * (source[1:] + source[:-1])
                                              * mr.settings.time_step)])
    ang = (angular - rho * area * np.real(z_a) * w) @ sw.weight + turned
    body = dataclasses.replace(mr, time=mr.time[k], rel=rel, y=y, v=v, external=mr.external[k],
                               shed=mr.shed[k], p_hist=linear / s, l_hist=ang / s,
                               momentum=sw.own[k] + np.column_stack([linear.real, linear.imag,
                                                                     ang]),
                               wake=sw.strips[0].wake)
    return FreeSpanResult(fb._finish(body, iterations[k].copy()), sw.weight.copy(),
                          w.copy(), sw.gamma[k].copy(), impulse, angular, area, centroid,
                          tuple(sw.strips))
