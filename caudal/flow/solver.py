"""Time marching of a foil with a free wake of discrete vortices shed at the trailing edge.

Method (Streitlien and Triantafyllou 1995; details and conventions in ``docs/theory.md``):

1. The complex potential is written in the circle plane, body axes: the body-motion potential
   (exact, :mod:`caudal.flow.body`) plus each wake vortex with its circle-theorem image.  The body
   is impermeable exactly and the total circulation (body plus wake) is zero (Kelvin).
2. Each step releases one vortex a short distance behind the cusped trailing edge, along the cusp,
   with the strength that removes the velocity singularity there (Kutta condition).
3. Vortices convect with the local velocity (blob kernel, Routh's mapping correction), positions
   held in the inertial frame, Heun's second-order predictor-corrector.
4. With leading-edge shedding on (:mod:`caudal.flow.leading_edge`), a second vortex may be
   released off the leading edge in the same step; the images then act on the vortices as point
   vortices (:func:`caudal.flow.march.vortex_velocity`).
5. Loads on the body follow from the rate of change of the fluid's linear and angular impulse
   (:func:`caudal.flow.march.impulse`), differenced in time; a second route by surface pressure
   is in :mod:`caudal.flow.pressure`.

The pieces of a step (settings, the wake state, convection, merging, the Kutta strength, the
impulse) are in :mod:`caudal.flow.march`, shared with the coupled scheme and the pressure route.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from caudal.flow import compiled
from caudal.flow.geometry import outline
from caudal.flow.kinematics import Motion, MotionState, Pose, pose_arrays, pose_at, to_inertial
from caudal.flow.leading_edge import lesp, shed_both
from caudal.flow.march import (
    RELEASE_RULES,
    FlowSettings,
    Foil,
    WakeState,
    absorb,
    advance,
    check_finite,
    impulse,
    kutta_strength,
    loads_from_impulse,
    locate,
    merge,
    release_point,
    trailing_edge_slip,
)
from caudal.flow.periodic import PeriodicStop

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class WakeSnapshot:
    """The wake and body at one instant (inertial frame).

    Attributes: ``time`` [s], ``vortex_z`` [m] complex positions, ``vortex_gamma`` [m^2/s],
    ``body_z`` [m] closed body outline.
    """

    time: float
    vortex_z: ComplexArray
    vortex_gamma: FloatArray
    body_z: ComplexArray


@dataclass(frozen=True)
class FlowResult:
    """Time histories of a flow simulation (per unit span, SI units).

    ``time`` [s]; ``heave`` h, ``heave_velocity``, ``heave_acceleration`` [m, m/s, m/s^2];
    ``pitch`` theta, ``pitch_velocity``, ``pitch_acceleration`` [rad, rad/s, rad/s^2];
    ``force_x`` X and ``force_y`` Y [N/m] on the foil, inertial axes; ``moment`` M [N m/m] on the
    foil about the pivot, counter-clockwise; ``te_y`` [m] trailing-edge lateral position;
    ``impulse`` [N s/m] complex linear impulse and ``angular_impulse`` [N s] about the pivot
    (displaced fluid excluded); ``shed_gamma`` [m^2/s] circulation shed at each step (both edges);
    ``snapshots``; ``body_hits`` (vortices pushed back out of the body); ``n_vortices`` at the
    end; ``merged`` (vortices absorbed by far-wake amalgamation); ``lesp`` [-] the leading-edge
    suction parameter after each step's shedding (:mod:`caudal.flow.leading_edge`; None where a
    solver does not record it); with leading-edge shedding, ``leading_gamma`` [m^2/s] the part of
    ``shed_gamma`` the leading edge shed and ``absorbed_gamma`` [m^2/s] the circulation of the
    leading-edge vortices absorbed into the wall at each step (both None without).
    """

    time: FloatArray
    heave: FloatArray
    heave_velocity: FloatArray
    heave_acceleration: FloatArray
    pitch: FloatArray
    pitch_velocity: FloatArray
    pitch_acceleration: FloatArray
    force_x: FloatArray
    force_y: FloatArray
    moment: FloatArray
    te_y: FloatArray
    impulse: ComplexArray
    angular_impulse: FloatArray
    shed_gamma: FloatArray
    snapshots: tuple[WakeSnapshot, ...] = field(default=())
    body_hits: int = 0
    n_vortices: int = 0
    merged: int = 0
    lesp: FloatArray | None = None
    leading_gamma: FloatArray | None = None
    absorbed_gamma: FloatArray | None = None


_EDGES = (np.array([False]), np.array([False, True]))
"""Leading-edge flags of a step's release: the trailing-edge vortex, then the leading edge's."""

Observer = Callable[[int, Pose, ComplexArray, FloatArray, NDArray[np.bool_]], None]
"""Called after each step's shedding with (step, pose, circle-plane positions, circulations,
which vortices the leading edge shed)."""


def simulate_flow(foil: Foil, motion: Motion, settings: FlowSettings,
                  progress: Callable[[float], None] | None = None,
                  observer: Observer | None = None,
                  stop: PeriodicStop | None = None, *,
                  observe_steps: Collection[int] | None = None,
                  compiled_march: bool = True) -> FlowResult:
    """Simulate the foil's motion and wake; return the load histories.

    Parameters
    ----------
    foil : Foil
        Section, body model and pivot.
    motion : Motion
        Prescribed sway and yaw (exact derivatives).
    settings : FlowSettings
        Physics and numerics.
    progress : callable, optional
        Called with the completed fraction in [0, 1] now and then.
    observer : callable, optional
        Sees the flow state after every step (used by :mod:`caudal.flow.pressure`).
    stop : PeriodicStop, optional
        Ends the run at the end of the first cycle that is periodic
        (:mod:`caudal.flow.periodic`); the result then holds the steps run.
    observe_steps : collection of int, optional
        The steps at which ``observer`` needs the flow (e.g.
        :attr:`caudal.flow.checks.CheckRecorder.steps`); None: every step.
    compiled_march : bool
        March in compiled code (:mod:`caudal.flow.compiled`) where it covers the foil and the
        settings (:func:`caudal.flow.compiled.compilable`) and the observer is called at given
        steps only; False: the Python march below, its readable twin, in every case.

    Returns
    -------
    FlowResult
    """
    if settings.release_rule not in RELEASE_RULES:
        raise ValueError(f"release_rule must be one of {RELEASE_RULES}")
    if (compiled_march and compiled.compilable(foil, settings)
            and (observer is None or observe_steps is not None)):
        result = _simulate_compiled(foil, motion, settings, progress, observer,
                                    observe_steps or (), stop)
        if result is not None:
            return result
    n = settings.n_steps
    time = settings.time_step * np.arange(n + 1, dtype=np.float64)
    state = motion.state(time)
    poses = [pose_at(state, float(t), settings.speed, foil.pivot_x, i, settings.origin)
             for i, t in enumerate(time)]
    wake = WakeState.empty()
    p_hist = np.zeros(n + 1, complex)
    l_hist = np.zeros(n + 1)
    shed = np.zeros(n + 1)
    suction = np.zeros(n + 1)
    leading = np.zeros(n + 1)
    absorbed = np.zeros(n + 1)
    episode = 0.0
    snaps: list[WakeSnapshot] = []
    body_outline = outline(foil.cmap)
    slip = settings.speed
    p_offset, l_offset = 0j, 0.0
    every = max(1, n // 100)
    pivot_vel = np.array([p.pivot_velocity for p in poses])
    last = n
    for i in range(n + 1):
        if i > 0:
            advance(foil, wake, (poses[i - 1], poses[i]), settings)
            if settings.merge is not None:
                jump = merge(foil, wake, poses[i], settings)
                p_offset += jump[0]
                l_offset += jump[1] + float(np.imag(np.conj(poses[i].pivot) * jump[0]))
            if settings.leading_edge is not None:
                p_jump, l_jump, absorbed[i] = absorb(foil, wake, poses[i], settings)
                p_offset += p_jump
                l_offset += l_jump + float(np.imag(np.conj(poses[i].pivot) * p_jump))
        pose = poses[i]
        zeta, z_body = locate(foil, wake, pose)
        z_new = release_point(foil, pose, slip, settings)
        zeta_new = complex(foil.cmap.zeta(np.array([z_new]))[0])
        z_add, zeta_add = np.array([z_new]), np.array([zeta_new])
        gamma_add = np.array([kutta_strength(foil, zeta, wake.gamma, pose, zeta_new)])
        if settings.leading_edge is not None:
            out = shed_both(foil, zeta, wake.gamma, pose, zeta_new, float(gamma_add[0]),
                            settings.speed, settings.leading_edge, episode)
            episode, gamma_add[0], leading[i] = out.episode, out.trailing, out.leading
            if out.zeta_leading is not None:
                zeta_add = np.append(zeta_add, out.zeta_leading)
                z_add = np.append(z_add, foil.cmap.z(zeta_add[1:]))
                gamma_add = np.append(gamma_add, out.leading)
        wake.z = np.append(wake.z, to_inertial(z_add, pose))
        wake.gamma = np.append(wake.gamma, gamma_add)
        wake.leading = np.append(wake.leading, _EDGES[zeta_add.size - 1])
        zeta = np.append(zeta, zeta_add)
        z_body = np.append(z_body, z_add)
        shed[i] = float(np.sum(gamma_add))
        p_hist[i], l_hist[i] = impulse(foil, settings.density, zeta, wake.gamma, z_body, pose)
        p_hist[i] += p_offset
        l_hist[i] += l_offset - float(np.imag(np.conj(pose.pivot) * p_offset))
        slip = trailing_edge_slip(foil, zeta, wake.gamma, pose)
        suction[i] = lesp(foil, zeta, wake.gamma, pose, settings.speed)
        check_finite(i, float(time[i]), wake.z, p_hist[i], l_hist[i], slip)
        if observer is not None:
            observer(i, pose, zeta, wake.gamma, wake.leading)
        if i in settings.snapshot_steps:
            snaps.append(WakeSnapshot(float(time[i]), wake.z.copy(), wake.gamma.copy(),
                                      to_inertial(body_outline, pose)))
        if stop is not None and stop.done(i, time, p_hist, l_hist, pivot_vel,
                                          state.heave_velocity, state.pitch_velocity):
            last = i
            break
        if progress is not None and (i % every == 0 or i == n):
            progress(i / n if n else 1.0)
    if last < n and progress is not None:
        progress(1.0)
    k = slice(0, last + 1)
    return _record(foil, state, time, pivot_vel, (p_hist, l_hist, shed, suction), k,
                   tuple(snaps), (wake.hits, int(wake.gamma.size), wake.merged),
                   (leading[k], absorbed[k]) if settings.leading_edge is not None
                   else (None, None))


def _simulate_compiled(foil: Foil, motion: Motion, settings: FlowSettings,
                       progress: Callable[[float], None] | None, observer: Observer | None,
                       observe_steps: Collection[int],
                       stop: PeriodicStop | None) -> FlowResult | None:
    """:func:`simulate_flow` on the compiled march: the Python level runs only at the steps where
    it has work (the observer's, snapshots, the periodic stop's cycle ends, progress); None when
    the wake outgrows the direct sums (the caller then runs the Python march)."""
    n = settings.n_steps
    time = settings.time_step * np.arange(n + 1, dtype=np.float64)
    state = motion.state(time)
    poses = pose_arrays(state, time, settings.speed, foil.pivot_x, settings.origin)
    march = compiled.new_state(n, settings.speed)
    body = compiled.body_arrays(foil, settings)
    observed = set(observe_steps) if observer is not None else set()
    snap_steps = set(settings.snapshot_steps)
    stops, cycle_ends = compiled.pauses(n, observed | snap_steps,
                                        stop.steps_per_cycle if stop is not None else None,
                                        progress is not None)
    body_outline = outline(foil.cmap)
    snaps: list[WakeSnapshot] = []
    first, last = 0, n
    for i in stops:
        status = compiled.march_range(march, body, poses[:5], first, i)
        if status == compiled.NEEDS_TREE:
            return None
        if status == compiled.DIVERGED:
            bad = int(march.ints[4])
            check_finite(bad, float(time[bad]), np.nan)
        first = i + 1
        count = march.count
        if i in observed or i in snap_steps:
            pose = Pose(complex(poses[0][i]), complex(poses[1][i]), complex(poses[2][i]),
                        float(poses[3][i]), complex(poses[4][i]), complex(poses[5][i]))
            if i in observed and observer is not None:
                observer(i, pose, march.zeta[:count].copy(), march.gamma[:count].copy(),
                         np.zeros(count, bool))
            if i in snap_steps:
                snaps.append(WakeSnapshot(float(time[i]), march.z[:count].copy(),
                                          march.gamma[:count].copy(),
                                          to_inertial(body_outline, pose)))
        if i in cycle_ends and stop is not None and stop.done(
                i, time, march.impulse, march.angular_impulse, poses[5],
                state.heave_velocity, state.pitch_velocity):
            last = i
            break
        if progress is not None:
            progress(i / n if n else 1.0)
    if last < n and progress is not None:
        progress(1.0)
    return _result(foil, state, time, poses[5], march, tuple(snaps), last)


def _result(foil: Foil, state: MotionState, time: FloatArray, pivot_vel: ComplexArray,
            march: compiled.MarchState, snaps: tuple[WakeSnapshot, ...], last: int) -> FlowResult:
    """The :class:`FlowResult` of the compiled march's first ``last + 1`` steps."""
    histories = (march.impulse, march.angular_impulse, march.shed, march.suction)
    return _record(foil, state, time, pivot_vel, histories, slice(0, last + 1), snaps,
                   (int(march.ints[1]), march.count, int(march.ints[2])), (None, None))


def _record(foil: Foil, state: MotionState, time: FloatArray, pivot_vel: ComplexArray,
            histories: tuple[ComplexArray, FloatArray, FloatArray, FloatArray], k: slice,
            snaps: tuple[WakeSnapshot, ...], counts: tuple[int, int, int],
            edges: tuple[FloatArray | None, FloatArray | None]) -> FlowResult:
    """A march's :class:`FlowResult` over the steps ``k``: the motion, the loads from the
    impulse histories (impulse, angular impulse, shed circulation, LESP), the trailing edge's
    lateral position, the snapshots, the wake's counts (push-outs, vortices, merged) and the
    leading edge's shed and absorbed circulation (None without leading-edge shedding)."""
    p_hist = np.array(histories[0][k], dtype=np.complex128)
    l_hist, shed, suction = (np.array(h[k], dtype=np.float64) for h in histories[1:])
    time = time[k]
    fx, fy, m = loads_from_impulse(time, p_hist, l_hist, pivot_vel[k])
    arm = foil.pivot_x - float(np.real(foil.cmap.z(np.array([foil.cmap.zeta_trailing_edge]))[0]))
    h, th = state.heave[k], state.pitch[k]
    return FlowResult(time, h, state.heave_velocity[k], state.heave_acceleration[k],
                      th, state.pitch_velocity[k], state.pitch_acceleration[k], fx, fy, m,
                      h - arm * np.sin(th), p_hist, l_hist, shed, snaps, *counts, suction,
                      *edges)
