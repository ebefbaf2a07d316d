"""A fin of finite span: unsteady lifting-line theory with caudal's 2-D vortex solution as strips.

Method (docs/theory.md, section 10; after Sclavounos 1987 and Bird, Otomo, Ramesh and Viola
2019, with a planar outer wake):

1. **Strips.** At each of ``N`` span stations per half span (the fin is symmetric about
   mid-span: two free tips), the local section runs caudal's own nonlinear 2-D solution
   (:mod:`caudal.flow.march`) with the fin's sway and yaw and its local chord.
2. **The 3-D correction.** Each strip also sees a uniform onset flow ``i w_j(t)`` (lateral, +Y):
   the velocity that the fin's 3-D wake induces on the lifting line *minus* what the strip's own
   2-D wake already induces (so that an infinite span gives the 2-D result exactly). The onset
   flow carries the strip's wake vortices with it and sets the body's velocity relative to the
   local fluid in the Kutta condition and the impulse; its acceleration adds the Froude-Krylov
   force ``rho A_section dw/dt`` (the pressure gradient of an accelerating stream). The velocity
   is taken on a line through the trailing edges (``SpanSettings.control = "line"``) or three
   quarters of a chord behind a line through the quarter chords (``"three_quarter"``).
3. **The outer wake.** A planar lattice of vortex rings, frozen in the fluid, one row per step:
   the row shed ``L`` steps ago lies ``(L + q) U dt`` behind the lifting line (``q`` the strips'
   release fraction); each ring carries the bound circulation of its span segment at the step it
   was shed, interpolated from the stations by the symmetric Glauert series
   ``Gamma = sum_k A_k sin((2k - 1) theta)``, ``z = s cos(theta)``. Its trailing legs are the
   trailing vorticity ``-dGamma/dz``, its spanwise edges the shed vorticity. The velocity at the
   stations is a convolution ``w(n) = sum_L Q_L Gamma(n - L)`` with kernels ``Q_L`` computed once.
4. **Coupling.** For a given wake the new vortex's strength is affine in the body's velocity, so
   each strip's bound circulation is affine in its ``w_j``; the newest ring's part of the
   convolution is solved with it, implicitly, each step (an N x N system). The strips' wakes are
   convected with the onset flow extrapolated from the three previous steps.
5. **Loads.** The strips' loads per unit span are summed over the span with weights that
   integrate a uniform load and the first ``N - 1`` Glauert modes exactly.

Neglected (as in every lifting-line theory): spanwise flow, the chordwise variation of the
induced velocity, the tips' 3-D flow within about a chord of them, the wake's roll-up and its
lateral motion (the outer wake is planar), the curvature of the line through the trailing edges
of a non-rectangular planform, and 3-D added mass (each strip has its 2-D added mass).

The settings, the stations and the outer wake's kernels (steps 1 and 3) are in
:mod:`caudal.flow.outer_wake`, re-exported here.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field, fields

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow import compiled, compiled_span
from caudal.flow.geometry import outline
from caudal.flow.kinematics import (
    Motion,
    MotionState,
    Pose,
    pose_arrays,
    pose_at,
    relative_pose,
    to_inertial,
)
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
from caudal.flow.outer_wake import SpanSettings, Stations, outer_kernel, stations
from caudal.flow.periodic import PeriodicStop
from caudal.flow.planform import Planform
from caudal.flow.solver import FlowResult, Observer, WakeSnapshot

__all__ = ["SpanSettings", "Stations", "stations", "outer_kernel",
           "SpanResult", "simulate_span"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class SpanResult:
    """A finite-span run: the whole fin's loads and each strip's histories.

    Attributes
    ----------
    flow : FlowResult
        The fin's motion and its loads on the whole fin: ``force_x``, ``force_y`` [N],
        ``moment`` [N m] about the pivot axis; ``te_y``, ``shed_gamma``, ``lesp``,
        ``snapshots`` and the wake counts are the mid-span strip's.
    stations : Stations
        Where the strips are.
    circulation : ndarray, shape (n + 1, N)
        Each strip's bound circulation [m^2/s].
    onset : ndarray, shape (n + 1, N)
        Each strip's 3-D correction velocity w [m/s] (lateral, +Y).
    force_x, force_y, moment : ndarray, shape (n + 1, N)
        Each strip's loads per unit span [N/m, N/m, N m/m], the Froude-Krylov force included.
    strips : tuple of FlowResult
        Each strip's own record per unit span, its loads by the impulse route in the frame of its
        onset flow (without the Froude-Krylov force): what the surface pressure of the strip
        gives too, for the run checks (:mod:`caudal.flow.checks`).
    """

    flow: FlowResult
    stations: Stations
    circulation: FloatArray
    onset: FloatArray
    force_x: FloatArray
    force_y: FloatArray
    moment: FloatArray
    strips: tuple[FlowResult, ...] = ()


@dataclass
class _Strip:
    """One strip's marching state (private to :func:`simulate_span`)."""

    foil: Foil
    settings: FlowSettings
    wake: WakeState
    basis: tuple[complex, complex, complex]
    added: list[list[float]]
    slip: float
    p: ComplexArray
    lp: FloatArray
    shed: FloatArray
    suction: FloatArray
    p_offset: complex = 0j
    l_offset: float = 0.0
    snaps: list[WakeSnapshot] = field(default_factory=list)


def _extrapolate(history: FloatArray, i: int) -> FloatArray:
    """Values at step i from those of steps i-3 .. i-1 (quadratic; fewer at the start)."""
    if i >= 3:
        return np.asarray(3.0 * history[i - 1] - 3.0 * history[i - 2] + history[i - 3])
    if i == 2:
        return np.asarray(2.0 * history[1] - history[0])
    return np.asarray(history[max(i - 1, 0)])


def _start(foil: Foil, settings: FlowSettings, n: int) -> _Strip:
    return _Strip(foil, settings, WakeState.empty(), kutta_basis(foil),
                  (settings.density * foil.body.added_impulse).tolist(), settings.speed,
                  np.zeros(n + 1, complex), np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1))


def _affine(strip: _Strip, pose: Pose, guess: float) -> tuple[float, float, StepGeometry]:
    """Bound circulation ``Gamma(w) = c + d w`` [m^2/s, m] of the strip at ``pose`` (relative to
    fluid at rest) and the step's geometry (its release point with the body's velocity relative
    to the guessed onset ``i guess``)."""
    geo = step_geometry(strip.foil, strip.wake, relative_pose(pose, 1j * guess), strip.slip,
                        strip.settings)
    c, d = bound_affine(strip, geo, pose)
    return c, d, geo


def bound_affine(strip: _Strip, geo: StepGeometry, pose: Pose) -> tuple[float, float]:
    """``(c, d)`` of the strip's bound circulation ``Gamma(w) = c + d w`` [m^2/s, m] for the
    body at ``pose`` (velocities relative to fluid at rest, exact) and the wake through ``geo``:
    the new vortex's Kutta strength is affine in the body's velocity relative to the onset."""
    kc, kv, kh = strip.basis
    zte = complex(strip.foil.cmap.zeta_trailing_edge)
    unit = -1j / pose.rotation  # d(velocity)/dw of the body relative to an onset i w
    motion0 = pose.velocity.conjugate() * kc + pose.velocity * kv + pose.yaw_rate * kh
    motion1 = unit.conjugate() * kc + unit * kv
    g0 = -((1j * zte * motion0).real + geo.kutta_wake) / geo.kutta_unit
    g1 = -((1j * zte * motion1).real) / geo.kutta_unit
    old = float(np.sum(strip.wake.gamma))
    return -(old + g0), -g1


def _commit(strip: _Strip, i: int, geo: StepGeometry, pose: Pose, time: float,
            observer: Observer | None, snapshot: bool) -> None:
    """Shed the step's vortex for the relative ``pose``; record the impulse and the rest."""
    foil, wake = strip.foil, strip.wake
    g_new = shed_strength(foil, geo, strip.basis, pose.velocity, pose.yaw_rate)
    p, lp = geometry_impulse(foil, geo, strip.added, pose, g_new)
    if geo.hits:
        wake.hits += geo.hits
        wake.z = to_inertial(geo.z_body, geo.pose)
    wake.z = np.append(wake.z, to_inertial(np.array([geo.z_new]), pose))
    wake.gamma = np.append(wake.gamma, g_new)
    wake.leading = np.append(wake.leading, False)
    zeta = np.append(geo.zeta, geo.zeta_new)
    strip.p[i] = p + strip.p_offset
    strip.lp[i] = lp + strip.l_offset - float(np.imag(np.conj(pose.pivot) * strip.p_offset))
    strip.shed[i] = g_new
    strip.slip = trailing_edge_slip(foil, zeta, wake.gamma, pose)
    strip.suction[i] = lesp(foil, zeta, wake.gamma, pose, strip.settings.speed)
    check_finite(i, time, wake.z, strip.p[i], strip.lp[i], strip.slip)
    if observer is not None:
        observer(i, pose, zeta, wake.gamma, wake.leading)
    if snapshot:
        strip.snaps.append(WakeSnapshot(time, wake.z.copy(), wake.gamma.copy(),
                                        to_inertial(outline(foil.cmap), pose)))


def _periodic(stop: PeriodicStop, i: int, strips: Sequence[_Strip], state: MotionState,
              time: FloatArray, onset: FloatArray) -> bool:
    """Whether every strip is periodic at step ``i`` (:class:`PeriodicStop` on its loads per
    unit span, relative to its local onset flow)."""
    if i % stop.steps_per_cycle:
        return False
    end = i + 1
    for j, strip in enumerate(strips):
        rel = (strip.settings.speed + 1j * (state.heave_velocity[:end] - onset[:end, j]))
        if not stop.done(i, time, strip.p, strip.lp, rel.astype(np.complex128),
                         state.heave_velocity, state.pitch_velocity):
            return False
    return True


def _march(strips: Sequence[_Strip], poses: list[list[Pose]], q: FloatArray, time: FloatArray,
           observers: Sequence[Observer | None], snapshots: tuple[int, ...],
           progress: Callable[[float], None] | None,
           stop: tuple[PeriodicStop, MotionState] | None = None
           ) -> tuple[FloatArray, FloatArray, int]:
    """March the strips together; return the circulations and onset velocities, (n + 1, N),
    and the last step run (``n`` unless ``stop`` ended the run)."""
    n, count = time.size - 1, len(strips)
    gamma = np.zeros((n + 1, count))
    onset = np.zeros((n + 1, count))
    eye = np.eye(count)
    every = max(1, n // 100)
    for i in range(n + 1):
        if i > 0:
            guess = _extrapolate(onset, i)
            for j, strip in enumerate(strips):
                previous = relative_pose(poses[j][i - 1], 1j * onset[i - 1, j])
                ahead = relative_pose(poses[j][i], 1j * guess[j])
                advance(strip.foil, strip.wake, (previous, ahead), strip.settings,
                        (1j * onset[i - 1, j], 1j * complex(guess[j])))
                if strip.settings.merge is not None:
                    jump = merge(strip.foil, strip.wake, poses[j][i], strip.settings)
                    strip.p_offset += jump[0]
                    strip.l_offset += jump[1] + float(np.imag(np.conj(poses[j][i].pivot)
                                                              * jump[0]))
        guess = _extrapolate(onset, i)
        parts = [_affine(strip, poses[j][i], float(guess[j])) for j, strip in enumerate(strips)]
        c = np.array([part[0] for part in parts])
        d = np.array([part[1] for part in parts])
        history = np.einsum("lij,lj->i", q[1:i + 1], gamma[i - 1::-1]) if i > 0 else 0.0
        w = np.linalg.solve(eye - q[0] * d[None, :], history + q[0] @ c)
        onset[i] = w
        gamma[i] = c + d * w
        for j, strip in enumerate(strips):
            _commit(strip, i, parts[j][2], relative_pose(poses[j][i], 1j * w[j]), float(time[i]),
                    observers[j], i in snapshots and j == 0)
        if stop is not None and _periodic(stop[0], i, strips, stop[1], time, onset):
            if progress is not None:
                progress(1.0)
            return gamma, onset, i
        if progress is not None and (i % every == 0 or i == n):
            progress(i / n if n else 1.0)
    return gamma, onset, n


def _head(strips: Sequence[_Strip], state: MotionState, last: int) -> MotionState:
    """Cut the strips' records and the motion to steps ``0 .. last`` (a run that stopped)."""
    k = slice(0, last + 1)
    for strip in strips:
        strip.p, strip.lp, strip.shed, strip.suction = (strip.p[k], strip.lp[k], strip.shed[k],
                                                        strip.suction[k])
    return MotionState(*(getattr(state, f.name)[k] for f in fields(MotionState)))


def simulate_span(foils: Sequence[Foil], planform: Planform, span: SpanSettings,
                  motion: Motion, settings: Sequence[FlowSettings],
                  progress: Callable[[float], None] | None = None,
                  observers: Sequence[Observer | None] | None = None,
                  stop: PeriodicStop | None = None, *,
                  observe_steps: Collection[int] | None = None,
                  compiled_march: bool = True) -> SpanResult:
    """Simulate a fin of finite span (see the module notes).

    Parameters
    ----------
    foils : sequence of Foil
        The section at each station, mid-span first (:func:`stations`), each with its local
        chord and the pivot on the fin's straight pivot axis.
    planform : Planform
    span : SpanSettings
    motion : Motion
        The fin's prescribed sway and yaw (the same at every station).
    settings : sequence of FlowSettings
        Each strip's (one time step and number of steps for all).
    progress : callable, optional
        Receives the completed fraction.
    observers : sequence of callables, optional
        One per strip, as in :func:`caudal.flow.solver.simulate_flow` (relative poses).
    stop : PeriodicStop, optional
        Ends the run at the end of the first cycle at which every strip is periodic
        (:mod:`caudal.flow.periodic`).
    observe_steps : collection of int, optional
        The steps at which the observers need the flow; None: every step.
    compiled_march : bool
        Step the strips in compiled code (:mod:`caudal.flow.compiled_span`) where it covers
        them and the observers are called at given steps only; False: the Python march below,
        its readable twin, in every case.

    Returns
    -------
    SpanResult

    Raises
    ------
    caudal.errors.DivergenceError
        If a strip's state becomes non-finite.
    ValueError
        For strips that do not match the stations, or leading-edge shedding (not available).
    """
    st = stations(planform, span)
    first = settings[0]
    if len(foils) != st.z.size or len(settings) != st.z.size:
        raise ValueError(f"one foil and one settings per station ({st.z.size}) are needed")
    if any(s.leading_edge is not None for s in settings):
        raise ValueError("leading-edge shedding is not available with a finite span")
    if any(s.time_step != first.time_step or s.n_steps != first.n_steps for s in settings):
        raise ValueError("every strip must have the same time step and number of steps")
    n = first.n_steps
    time = first.time_step * np.arange(n + 1, dtype=np.float64)
    state = motion.state(time)
    u_dt = first.speed * first.time_step
    q = outer_kernel(planform, span, n + 1, first.release_fraction * u_dt, u_dt,
                     *_control_geometry(planform, span))
    watchers = list(observers or [None] * len(foils))
    ran = None
    if (compiled_march and compiled_span.compilable(foils, settings)
            and (observe_steps is not None or not any(watchers))):
        strips = [_start(f, s, n) for f, s in zip(foils, settings, strict=True)]
        ran = _march_compiled(strips, state, time, q, watchers, set(observe_steps or ()),
                              progress, stop)
    if ran is None:  # fresh strips: a compiled run handed back may have taken snapshots
        poses = [[pose_at(state, float(t), s.speed, f.pivot_x, i, s.origin)
                  for i, t in enumerate(time)] for f, s in zip(foils, settings, strict=True)]
        strips = [_start(f, s, n) for f, s in zip(foils, settings, strict=True)]
        ran = _march(strips, poses, q, time, watchers, first.snapshot_steps, progress,
                     None if stop is None else (stop, state))
    gamma, onset, last = ran
    if last < n:
        state, time, gamma, onset = (_head(strips, state, last), time[:last + 1],
                                     gamma[:last + 1], onset[:last + 1])
    return _assemble(strips, st, state, time, gamma, onset)


def _control_geometry(planform: Planform, span: SpanSettings
                      ) -> tuple[FloatArray | None, FloatArray | None]:
    """Control-point and trailing-edge distances of :func:`outer_kernel` for ``span.control``."""
    if span.control == "line":
        return None, None
    m = 2 * span.stations * span.segments
    nodes = -0.5 * planform.span * np.cos(np.arange(m + 1) * np.pi / m)
    chord_segments = planform.chord(0.5 * (nodes[1:] + nodes[:-1]))
    return 0.5 * stations(planform, span).chord, 0.75 * chord_segments


def _assemble(strips: Sequence[_Strip], st: Stations, state: MotionState, time: FloatArray,
              gamma: FloatArray, onset: FloatArray) -> SpanResult:
    """Strip loads (impulse route and Froude-Krylov), the fin's loads and its flow record."""
    fx, fy, mom = (np.zeros_like(gamma) for _ in range(3))
    dw = np.gradient(onset, time, axis=0, edge_order=2)
    rot = np.exp(1j * state.pitch)
    records = []
    for j, strip in enumerate(strips):
        rel = strip.settings.speed + 1j * (state.heave_velocity - onset[:, j])
        x, y, m = loads_from_impulse(time, strip.p, strip.lp, rel.astype(np.complex128))
        records.append(_record(strip, state, time, (x, y, m)))
        body = strip.foil.body
        force = 1j * strip.settings.density * body.area * dw[:, j]  # Froude-Krylov
        arm = rot * (body.centroid - strip.foil.pivot_x)  # centroid from the pivot, inertial
        fx[:, j], fy[:, j] = x + force.real, y + force.imag
        mom[:, j] = m + np.imag(np.conj(arm) * force)
    if not np.all(np.isfinite(fx) & np.isfinite(fy) & np.isfinite(mom)):
        raise DivergenceError("non-finite load of a strip: the finite-span coupling diverged")
    w = st.weight
    root = records[0]
    flow = FlowResult(time, state.heave, state.heave_velocity, state.heave_acceleration,
                      state.pitch, state.pitch_velocity, state.pitch_acceleration,
                      fx @ w, fy @ w, mom @ w, root.te_y, root.impulse, root.angular_impulse,
                      root.shed_gamma, root.snapshots, root.body_hits, root.n_vortices,
                      root.merged, root.lesp)
    return SpanResult(flow, st, gamma, onset, fx, fy, mom, tuple(records))


def _record(strip: _Strip, state: MotionState, time: FloatArray,
            loads: tuple[FloatArray, FloatArray, FloatArray]) -> FlowResult:
    """One strip's flow record, per unit span."""
    foil = strip.foil
    arm = foil.pivot_x - float(np.real(foil.cmap.z(np.array([foil.cmap.zeta_trailing_edge]))[0]))
    return FlowResult(time, state.heave, state.heave_velocity, state.heave_acceleration,
                      state.pitch, state.pitch_velocity, state.pitch_acceleration, *loads,
                      state.heave - arm * np.sin(state.pitch), strip.p, strip.lp, strip.shed,
                      tuple(strip.snaps), strip.wake.hits, int(strip.wake.gamma.size),
                      strip.wake.merged, strip.suction)


def _march_compiled(strips: list[_Strip], state: MotionState, time: FloatArray, q: FloatArray,
                    observers: Sequence[Observer | None], observed: set[int],
                    progress: Callable[[float], None] | None, stop: PeriodicStop | None
                    ) -> tuple[FloatArray, FloatArray, int] | None:
    """:func:`_march` on the compiled strips (:mod:`caudal.flow.compiled_span`), the Python level
    run only where it has work (observers, snapshots, the periodic stop, progress); the strips'
    records are written into ``strips``. None when a wake outgrows the direct sums."""
    n = time.size - 1
    foils = [s.foil for s in strips]
    settings = [s.settings for s in strips]
    poses = [pose_arrays(state, time, s.speed, f.pivot_x, s.origin)
             for f, s in zip(foils, settings, strict=True)]
    stacked = tuple(np.ascontiguousarray(np.array([p[k] for p in poses])) for k in range(5))
    march = compiled_span.new_span_state(len(strips), n, settings[0].speed)
    arrays = compiled_span.strip_arrays(foils, settings)
    snaps = set(settings[0].snapshot_steps)
    pauses, ends = compiled.pauses(n, observed | snaps,
                                   stop.steps_per_cycle if stop is not None else None,
                                   progress is not None)
    first, last = 0, n
    for i in pauses:
        status = compiled_span.march_span(march, arrays, stacked, q, first, i)  # type: ignore[arg-type]
        if status == 2:
            return None
        if status == 1:
            check_finite(int(march.status[1]), float(time[march.status[1]]), np.nan)
        first = i + 1
        _observe(strips, march, poses, observers, i, float(time[i]), i in observed,
                 i in snaps)
        if i in ends and stop is not None and _periodic_compiled(stop, i, march, state, time,
                                                                  settings[0].speed):
            last = i
            break
        if progress is not None:
            progress(i / n if n else 1.0)
    if last < n and progress is not None:
        progress(1.0)
    for j, strip in enumerate(strips):
        count = int(march.ints[j, 0])
        strip.wake = WakeState(march.z[j, :count].copy(), march.gamma[j, :count].copy(),
                               int(march.ints[j, 1]), int(march.ints[j, 2]))
        strip.p, strip.lp = march.impulse[j].copy(), march.angular_impulse[j].copy()
        strip.shed, strip.suction = march.shed[j].copy(), march.suction[j].copy()
    return march.circulation, march.onset, last


def _strip_pose(poses: tuple[NDArray[np.complex128] | NDArray[np.float64], ...], i: int,
                onset: float) -> Pose:
    """Strip pose at step ``i`` relative to its onset flow ``i onset`` [m/s]."""
    pose = Pose(complex(poses[0][i]), complex(poses[1][i]), complex(poses[2][i]),
                float(poses[3][i]), complex(poses[4][i]), complex(poses[5][i]))
    return relative_pose(pose, 1j * onset)


def _observe(strips: list[_Strip], march: compiled_span.SpanState,
             poses: Sequence[tuple[NDArray[np.complex128] | NDArray[np.float64], ...]],
             observers: Sequence[Observer | None], i: int, time: float, observe: bool,
             snapshot: bool) -> None:
    """The observers and the mid-span strip's snapshot at step ``i`` of the compiled march."""
    for j, strip in enumerate(strips):
        watch = observers[j]
        if not ((observe and watch is not None) or (snapshot and j == 0)):
            continue
        count = int(march.ints[j, 0])
        pose = _strip_pose(poses[j], i, float(march.onset[i, j]))
        gamma = march.gamma[j, :count].copy()
        if observe and watch is not None:
            watch(i, pose, march.zeta[j, :count].copy(), gamma, np.zeros(count, bool))
        if snapshot and j == 0:
            strip.snaps.append(WakeSnapshot(time, march.z[j, :count].copy(), gamma,
                                            to_inertial(outline(strip.foil.cmap), pose)))


def _periodic_compiled(stop: PeriodicStop, i: int, march: compiled_span.SpanState,
                       state: MotionState, time: FloatArray, speed: float) -> bool:
    """:func:`_periodic` on the compiled strips' records (forward speed ``speed`` [m/s])."""
    end = i + 1
    for j in range(march.z.shape[0]):
        rel = speed + 1j * (state.heave_velocity[:end] - march.onset[:end, j])
        if not stop.done(i, time, march.impulse[j], march.angular_impulse[j],
                         rel.astype(np.complex128), state.heave_velocity, state.pitch_velocity):
            return False
    return True
