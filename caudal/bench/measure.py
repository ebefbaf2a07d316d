"""The benchmarks' measurements in process: the wake sums, the cases and their cost
ratios (the figures of :mod:`caudal.bench`)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.flow.kernels import (
    TREE_CROSSOVER,
    pair_sums_only,
    pair_sums_only_numpy,
    wake_sums,
)
from caudal.flow.solver import FlowResult, simulate_flow
from caudal.simulation.metrics import HarmonicMetrics
from caudal.validation import (
    CHORD,
    DEFAULT_CORE,
    DEFAULT_SPC,
    SPEED,
    harmonic_settings,
    make_foil,
    mean_coefficients,
    paper_motion,
)

Report = Callable[[str], None]

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
"""The repository's example files, which some benchmarks run (absent from an installed copy)."""


def synthetic_wake(n: int, seed: int = 0
                   ) -> tuple[NDArray[np.complex128], NDArray[np.float64], float, float]:
    """A wake-like set of ``n`` vortices in the circle plane of the default foil.

    The vortices lie where the default case sheds them, one per time step (256 per cycle),
    along the trailing edge's past sinusoidal path seen from the foil (no roll-up), with a
    jitter of 0.3 of the spacing; the strengths follow the shedding phase.  This is the wake of a
    long run without amalgamation (n = 20000 is 78 cycles, 420 chords).

    Returns
    -------
    zeta : ndarray of complex, shape (n,)
        Circle-plane positions [m].
    gamma : ndarray, shape (n,)
        Circulations [m^2/s].
    radius : float
        Circle radius [m].
    delta : float
        Blob core radius [m] of the default numerics.
    """
    foil = make_foil()
    motion = paper_motion()
    dt = motion.period / DEFAULT_SPC
    rng = np.random.default_rng(seed)
    age = dt * np.arange(1, n + 1)
    z_te = complex(foil.cmap.z(np.array([foil.cmap.zeta_trailing_edge]))[0])
    phase = 2.0 * np.pi * motion.frequency * age
    z = z_te - SPEED * age + 1j * 0.8 * CHORD * (np.cos(phase) - 1.0)
    z = z + 0.3 * SPEED * dt * (rng.random(n) - 0.5 + 1j * (rng.random(n) - 0.5))
    gamma = 2e-4 * np.sin(phase) * (1.0 + 0.2 * rng.random(n))
    return (np.asarray(foil.cmap.zeta(z)), gamma, float(foil.body.radius),
            DEFAULT_CORE * CHORD)


def random_cloud(n: int, seed: int = 1
                 ) -> tuple[NDArray[np.complex128], NDArray[np.float64], float, float]:
    """``n`` vortices uniformly at random in the annulus ``a < |zeta| < 6a`` (a dense cloud)."""
    rng = np.random.default_rng(seed)
    radius = 0.03
    zeta = radius * (1.01 + 5.0 * rng.random(n)) * np.exp(2j * np.pi * rng.random(n))
    return zeta, rng.normal(0.0, 1e-3, n), radius, 0.002


def _best(fn: Callable[[], object], repeats: int) -> float:
    best = np.inf
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def bench_pair_rate(n: int = 2000, repeats: int = 20, threads: int = 2) -> dict[str, Any]:
    """Pair interactions per second: compiled antisymmetric kernel and numpy reference."""
    zeta, gamma, radius, delta = synthetic_wake(n)
    pair_sums_only(zeta[:8], gamma[:8], delta)  # compile / load
    t_fast = _best(lambda: pair_sums_only(zeta, gamma, delta), repeats)
    t_numpy = _best(lambda: pair_sums_only_numpy(zeta, gamma, delta), 3)
    pairs = n * (n - 1)
    out: dict[str, Any] = {
        "pair_n": n, "pair_rate": pairs / t_fast, "pair_rate_numpy": pairs / t_numpy,
        "pair_rate_ratio": t_numpy / t_fast,
        "pair_error": float(np.max(np.abs(pair_sums_only(zeta, gamma, delta)
                                          - pair_sums_only_numpy(zeta, gamma, delta)))
                            / np.max(np.abs(pair_sums_only_numpy(zeta, gamma, delta)))),
    }
    wake_sums(zeta, gamma, radius, delta, method="direct")
    out["wake_sums_seconds"] = _best(
        lambda: wake_sums(zeta, gamma, radius, delta, method="direct", threads=1), repeats)
    out["wake_sums_rate"] = 2 * n * n / out["wake_sums_seconds"]  # pairs and images
    if threads > 1:
        wake_sums(zeta, gamma, radius, delta, method="direct", threads=threads)
        out["threads"] = threads
        out["wake_sums_seconds_threads"] = _best(
            lambda: wake_sums(zeta, gamma, radius, delta, method="direct", threads=threads),
            repeats)
    return out


def _timed_run(cycles: int, merge: bool, mark: int | None = None
               ) -> tuple[FlowResult, float, float | None]:
    """Default case for ``cycles`` cycles: result, wall time, and wall time at cycle ``mark``."""
    motion = paper_motion()
    marks: dict[str, float] = {}
    step = None if mark is None else mark * DEFAULT_SPC
    t0 = time.perf_counter()

    def observer(i: int, *_: object) -> None:
        if i == step:
            marks["t"] = time.perf_counter() - t0

    flow = simulate_flow(make_foil(), motion, harmonic_settings(motion, cycles, merge=merge),
                         observer=observer, observe_steps=() if step is None else (step,))
    return flow, time.perf_counter() - t0, marks.get("t")


def bench_cycles(merge: bool) -> dict[str, Any]:
    """Wall time of 10 and 20 cycles of the default case (one 20-cycle run)."""
    flow, t20, t10 = _timed_run(20, merge, mark=10)
    assert t10 is not None
    m = mean_coefficients(flow, paper_motion())
    return {"seconds_10": t10, "seconds_20": t20, "ratio": t20 / t10,
            "vortices_20": flow.n_vortices, "C_T": m.C_T, "C_P": m.C_P}


def bench_case(repeats: int = 3) -> dict[str, Any]:
    """The default case (:func:`caudal.simulation.simulate`: the march stopped once periodic,
    the run checks, both joints' spring designs), best wall time of ``repeats`` after a warm-up:
    ``case_seconds``; the same case on the Python march (``python_case_seconds``, the code the
    compiled march replaced, measured in the same run); the wake sums of the same case alone
    (``kernel_seconds``, :func:`bench_kernel_share`) and ``case_kernel_ratio``."""
    from caudal.api import make_case
    from caudal.flow import compiled
    from caudal.simulation import simulate

    case = make_case()
    simulate(case)  # compile / load every kernel
    best = min(_wall(lambda: simulate(case)) for _ in range(max(1, repeats)))
    result = simulate(case)
    original = compiled.compilable
    compiled.compilable = _never
    try:
        python = min(_wall(lambda: simulate(case)) for _ in range(max(1, min(2, repeats))))
    finally:
        compiled.compilable = original
    kernel = bench_kernel_share(result.flow.time.size - 1)
    m = result.metrics
    assert isinstance(m, HarmonicMetrics)
    return {"case_seconds": best, "python_case_seconds": python,
            "kernel_seconds": kernel, "case_kernel_ratio": best / kernel,
            "C_T": m.C_T, "C_P": m.C_P, "vortices": result.flow.n_vortices,
            "steps": result.flow.time.size}


def _never(foil: object, settings: object) -> bool:
    """A stand-in for :func:`caudal.flow.compiled.compilable`: the Python march everywhere."""
    return False


def _wall(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def bench_kernel_share(n_steps: int) -> float:
    """Wall time [s] of the wake sums alone of the default case's first ``n_steps`` steps: its
    wake is stored at every step (a separate run), then the compiled direct sums are timed on
    each stored wake twice (the Heun step's two evaluations), as the march calls them."""
    from dataclasses import replace

    from caudal.flow.kernels import _direct
    from caudal.flow.kinematics import pose_at, to_body

    motion = paper_motion()
    foil = make_foil()
    settings = replace(harmonic_settings(motion, 6), n_steps=n_steps,
                       snapshot_steps=tuple(range(n_steps + 1)))
    flow = simulate_flow(foil, motion, settings)
    state = motion.state(flow.time)
    wakes = []
    for i, snap in enumerate(flow.snapshots):
        pose = pose_at(state, float(flow.time[i]), settings.speed, foil.pivot_x, i)
        zeta = np.ascontiguousarray(foil.cmap.zeta(to_body(snap.vortex_z, pose)))
        wakes.append((zeta, np.ascontiguousarray(snap.vortex_gamma)))
    a2, d2 = foil.body.radius**2, settings.core_radius**2
    _direct(*wakes[1], a2, d2)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for zeta, gamma in wakes[:-1]:
            _direct(zeta, gamma, a2, d2)
            _direct(zeta, gamma, a2, d2)
        best = min(best, time.perf_counter() - t0)
    return float(best)


def bench_free_swimming() -> dict[str, Any]:
    """``free_swimming_ratio``: the example free-swimming robot (examples/robot_free.toml) over
    the same robot clamped and self-propelled (wall times, after a warm-up run of each)."""
    from caudal.config.load import load_case
    from caudal.simulation import simulate
    from caudal.simulation.free_swim import free_swimming_cost

    path = EXAMPLES / "robot_free.toml"
    if not path.is_file():
        return {"free_swimming_ratio": None, "note": "examples/robot_free.toml not found"}
    case = load_case(path)
    free_swimming_cost(case, simulate)  # compile / load every kernel
    free, clamped = free_swimming_cost(case, simulate)
    return {"free_swimming_ratio": free / clamped, "free_seconds": free,
            "clamped_seconds": clamped}


def _cpu_ratio(base: Any, other: Any, repeats: int) -> tuple[float, float]:
    """Best CPU times [s] of :func:`caudal.simulation.simulate` on two cases, ``repeats``
    alternated runs after a warm-up of each."""
    from caudal.simulation import simulate

    simulate(base)  # warm-up: compiled kernels
    simulate(other)
    best = [np.inf, np.inf]
    for _ in range(max(1, repeats)):
        for i, case in enumerate((base, other)):
            t0 = time.process_time()
            simulate(case)
            best[i] = min(best[i], time.process_time() - t0)
    return best[0], best[1]


def bench_options(repeats: int = 3) -> dict[str, Any]:
    """The default case with both physics options against it without them (CPU time, best of
    ``repeats`` alternated runs after a warm-up)."""
    from caudal.api import make_case

    plain, both = _cpu_ratio(make_case(), make_case(physics={"viscous_drag": True,
                                                             "leading_edge_shedding": True}),
                             repeats)
    return {"options_cost_ratio": both / plain, "plain_seconds": plain, "options_seconds": both}


def bench_span(span: float = 0.15, repeats: int = 3) -> dict[str, Any]:
    """The default case as a rectangular fin of ``span`` [m] (the lifting line, 4 strips per
    half span) against the 2-D section (CPU time, best of ``repeats`` alternated runs), and the
    same fin with the vortex lattice (``vortex_lattice_cost_ratio``, its default panels)."""
    from caudal.api import make_case

    plain, fin = _cpu_ratio(make_case(), make_case(foil={"span": span}), repeats)
    lattice_case = make_case(foil={"span": span}, physics={"finite_span": "vortex_lattice"})
    _, lattice = _cpu_ratio(make_case(), lattice_case, max(1, repeats - 1))
    return {"finite_span_cost_ratio": fin / plain, "span": span, "plain_seconds": plain,
            "fin_seconds": fin, "vortex_lattice_cost_ratio": lattice / plain,
            "lattice_seconds": lattice}


def bench_design(repeats: int = 5) -> dict[str, Any]:
    """One joint's drive design on the default case's loads, with and without a motor."""
    from caudal.config.motors import example_motor
    from caudal.config.parse import default_case
    from caudal.drive import design_joint
    from caudal.drive.harmonics import cycle_window
    from caudal.flow.kinematics import HarmonicMotion
    from caudal.simulation import simulate

    case = default_case()
    result = simulate(case)
    assert isinstance(case.motion, HarmonicMotion)
    win = cycle_window(result.flow.time, case.motion.period, 1).index
    t = result.flow.time[win]
    joints = (("lateral", result.flow.heave[win], result.actuator_force[win], "sway"),
              ("rotational", result.flow.pitch[win], result.actuator_moment[win], "yaw"))
    out: dict[str, Any] = {"design_seconds": 0.0, "design_seconds_mechanical": 0.0}
    for dof, x, f, joint in joints:
        motor = example_motor(joint)

        def with_motor(x: Any = x, f: Any = f, dof: str = dof, motor: Any = motor) -> object:
            return design_joint(t, x, f, dof=dof, motor=motor)

        def without(x: Any = x, f: Any = f, dof: str = dof) -> object:
            return design_joint(t, x, f, dof=dof)

        timed, plain = _best(with_motor, repeats), _best(without, repeats)
        out[f"{joint}_seconds"] = timed
        out["design_seconds"] = max(out["design_seconds"], timed)
        out["design_seconds_mechanical"] = max(out["design_seconds_mechanical"], plain)
    return out


def bench_coupled(cycles: int = 4, repeats: int = 3) -> dict[str, Any]:
    """Wall time of a case with both joints free over the same case prescribed (``caudal bench``).

    The paper's foil and motion (:mod:`caudal.validation`), 256 steps per cycle; the free case
    drives both joints through series springs (sway: k = 40, k_s = 300 N/m per m, actuator 0.08 m;
    yaw: k = 1, k_s = 2 N m/rad per m, actuator at the paper's yaw amplitude and phase). Runs
    alternate, after a warm-up, and the best of ``repeats`` is kept for each; times are the
    process's CPU time [s], steadier than wall time on a shared machine (one thread).
    """
    import time

    from caudal.flow.coupled import (
        ActuatorMotion,
        CoupledSettings,
        FoilInertia,
        FreeJoint,
        simulate_coupled,
    )
    motion, foil = paper_motion(), make_foil()
    f = motion.frequency
    coupled = CoupledSettings(
        FoilInertia(0.8221, 0.000537),
        sway=FreeJoint(40.0, 0.0, 300.0, ActuatorMotion.harmonic(0.08, f), motion.h0),
        yaw=FreeJoint(1.0, 0.0, 2.0, ActuatorMotion.harmonic(motion.theta0, f, motion.phase)))
    simulate_flow(foil, motion, harmonic_settings(motion, 2))  # warm-up: compiled kernels
    simulate_coupled(foil, motion, harmonic_settings(motion, 2), coupled)
    settings = harmonic_settings(motion, cycles)
    best_p, best_c = math.inf, math.inf
    result = None
    for _ in range(max(1, repeats)):
        t0 = time.process_time()
        simulate_flow(foil, motion, settings)
        best_p = min(best_p, time.process_time() - t0)
        t0 = time.process_time()
        result = simulate_coupled(foil, motion, settings, coupled)
        best_c = min(best_c, time.process_time() - t0)
    assert result is not None
    return {"coupled_cost_ratio": best_c / best_p, "prescribed_seconds": best_p,
            "coupled_seconds": best_c, "steps": settings.n_steps,
            "newton_iterations_mean": float(np.mean(result.iterations[1:])),
            "newton_residual": result.residual}


def bench_management_default() -> dict[str, Any]:
    """C_T, C_P of the default case without management (for the management error)."""
    flow, t, _ = _timed_run(6, False)
    m = mean_coefficients(flow, paper_motion())
    return {"seconds": t, "C_T": m.C_T, "C_P": m.C_P, "vortices": flow.n_vortices}


def bench_large_wake(n: int = 20000, repeats: int = 5) -> dict[str, Any]:
    """Tree code against the compiled direct sum (one thread each) at ``n`` vortices."""
    out: dict[str, Any] = {"n": n}
    for name, make in (("wake", synthetic_wake), ("cloud", random_cloud)):
        zeta, gamma, radius, delta = make(n)
        wake_sums(zeta[:50], gamma[:50], radius, delta, method="tree")  # compile / load
        ref = wake_sums(zeta, gamma, radius, delta, method="direct", threads=1)
        tree = wake_sums(zeta, gamma, radius, delta, method="tree")
        err = np.abs(tree - ref)
        t_direct = _best(partial(wake_sums, zeta, gamma, radius, delta, method="direct",
                                 threads=1), 3)
        t_tree = _best(partial(wake_sums, zeta, gamma, radius, delta, method="tree"), repeats)
        out[name] = {"direct_seconds": t_direct, "tree_seconds": t_tree,
                     "speedup": t_direct / t_tree,
                     "max_rel_error": float(err.max() / np.abs(ref).max()),
                     "max_pointwise_rel_error": float(np.max(err / np.abs(ref)))}
    return out


def bench_crossover(sizes: tuple[int, ...] = (250, 500, 750, 1000, 1500, 2000, 3000),
                    repeats: int = 5) -> dict[str, Any]:
    """Smallest N (of ``sizes``) from which the tree code beats the direct sum, per distribution."""
    out: dict[str, Any] = {"switch": TREE_CROSSOVER}
    for name, make in (("wake", synthetic_wake), ("cloud", random_cloud)):
        rows = []
        found = None
        for n in sizes:
            zeta, gamma, radius, delta = make(n)
            wake_sums(zeta, gamma, radius, delta, method="tree")
            t_d = _best(partial(wake_sums, zeta, gamma, radius, delta, method="direct",
                                threads=1), repeats)
            t_t = _best(partial(wake_sums, zeta, gamma, radius, delta, method="tree"), repeats)
            rows.append({"n": n, "direct_seconds": t_d, "tree_seconds": t_t})
            if found is None and t_t < t_d:
                found = n
        out[name] = {"crossover": found, "table": rows}
    return out


def bench_early_stop(st_te: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4, 0.5),
                     span: float | None = None) -> dict[str, Any]:
    """The study's cases (the paper's case over ``st_te``, 2-D or a fin of ``span``) with the
    periodic stop (the default ``numerics.periodic_tolerance``) against the fixed cycles
    (``periodic_tolerance = 0``): CPU time of all of them, side by side, and the largest
    relative change of C_T, C_P and efficiency."""
    from caudal.config.paper import paper_case
    from caudal.simulation import simulate

    extra: dict[str, Any] = {} if span is None else {"foil.span": span}
    simulate(paper_case(0.3, {**extra, "numerics.cycles": 3}))  # warm-up: compiled kernels
    times, change = [0.0, 0.0], 0.0
    for st in st_te:
        found = []
        for i, tol in enumerate((None, 0.0)):
            values = extra if tol is None else {**extra, "numerics.periodic_tolerance": tol}
            t0 = time.process_time()
            found.append(simulate(paper_case(st, values)).summary())
            times[i] += time.process_time() - t0
        change = max([change] + [_relative(found[0][q], found[1][q])
                                 for q in ("C_T", "C_P", "efficiency")])
    return {"early_stop_speedup": times[1] / times[0], "early_stop_max_change": change,
            "stop_seconds": times[0], "fixed_seconds": times[1], "st_te": list(st_te),
            "span": span}


def _relative(a: float, b: float) -> float:
    return abs(a / b - 1.0)
