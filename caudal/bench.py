"""Benchmarks of the wake sums, the wake management and the whole study (``caudal bench``).

Every figure is measured against a baseline timed in the same run on the same machine:

- ``pair_rate``: vortex-vortex pair interactions per second of the compiled kernel at N = 2000
  (``N (N - 1)`` ordered interactions per call, best of several calls), ``pair_rate_numpy`` for
  the numpy reference, and their ratio;
- ``cycle_time_ratio``: wall time of 20 cycles over wall time of 10 cycles of the default case
  with wake management (far-wake amalgamation) on, ``cycle_time_ratio_off`` without it (both times
  come from one 20-cycle run: the first 10 cycles of it are the 10-cycle run);
- ``management_error_C_T``, ``management_error_C_P``: relative change of C_T and C_P that the
  management causes, on the default case (6 cycles) and after 20 cycles;
- ``case_seconds``: wall time of the default case (:func:`caudal.simulation.simulate`: the
  compiled march, stopped once periodic, the run checks and both joints' spring designs), after
  compilation, beside ``python_case_seconds``, the same case on the Python march it replaced;
  ``kernel_seconds``, the same case's wake sums alone, and ``case_kernel_ratio`` (target <= 3);
- ``sweep_cases_per_second``: a map of default cases through the sweep store on 2 workers;
- ``free_swimming_ratio``: the example free-swimming robot over the same robot clamped and
  self-propelled (wall times; target <= 3);
- ``vortex_lattice_cost_ratio``: the fin of ``finite_span_cost_ratio`` on the vortex lattice
  over the 2-D section (CPU time);
- ``coupled_cost_ratio``: CPU time of the default case with both joints free (coupled
  foil-spring-water marching, :func:`bench_coupled`) over the same case prescribed,
  same steps, 4 cycles, best of three alternated runs (target <= 1.5);
- ``options_cost_ratio``: CPU time of the default case (:func:`caudal.simulation.simulate`, run
  checks included) with ``physics.viscous_drag`` and ``physics.leading_edge_shedding`` on over the
  same case with both off, best of three alternated runs (target <= 2);
- ``finite_span_cost_ratio``: CPU time of the default case as a rectangular fin of span 0.15 m
  (the lifting line, 4 strips per half span: :func:`bench_span`) over the 2-D section, best of
  three alternated runs (target <= 4);
- ``run_seconds``: wall time of ``caudal run`` of the default case into a new folder, end to end
  (a subprocess: interpreter start, imports, the case, every file and figure; the compiled
  kernels' cache warm), best of three;
- ``design_seconds``: wall time of :func:`caudal.drive.design_joint` for one joint of the
  default case with its example motor, every scheme priced in battery energy (the slower of
  the two joints, best of several calls), beside ``design_seconds_mechanical``, the same
  without a motor;
- ``early_stop_speedup``, ``early_stop_max_change``: CPU time of the study's cases (the paper's
  case at St_TE = 0.1 ... 0.5) with fixed cycles over the same with the periodic stop
  (:func:`bench_early_stop`), and the largest relative change it makes to C_T, C_P, efficiency;
- ``optimise_seconds``: wall time of ``caudal design examples/design_robot.toml`` (a
  subprocess, target <= 45 s on 2 cores);
- ``reproduce_seconds``: wall time of ``caudal reproduce`` into a new folder (a subprocess);
- ``large_wake_speedup``, ``large_wake_max_rel_error``: the tree code against the compiled direct
  sum at N = 20000 on a wake-like distribution (and on a random cloud), and the measured crossover.

Benchmarks are not tests: nothing here asserts, and a slow or busy machine just reports slow
figures.  The machine (``nproc``, CPU model, load average) is recorded with the figures.
"""

from __future__ import annotations

import importlib.util
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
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
from caudal.processes import child_environment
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


@dataclass(frozen=True)
class BenchSettings:
    """What to measure and how often.

    Parameters
    ----------
    pair_n : int
        Vortices for the pair-rate measurement [-].
    repeats : int
        Calls of the compiled kernels per figure (the best is kept) [-].
    large_n : int
        Vortices for the large-wake comparison [-].
    management_off : bool
        Also run the default case without wake management (20 cycles: the longest part).
    reproduce : bool
        Time ``caudal reproduce`` (if the module exists).
    threads : int
        Also time the multithreaded direct sum with this many threads (1: skip).
    """

    pair_n: int = 2000
    repeats: int = 20
    large_n: int = 20000
    management_off: bool = True
    reproduce: bool = True
    threads: int = 2

    @classmethod
    def quick(cls) -> BenchSettings:
        """A short run for development: no unmanaged wake, no study, fewer repeats."""
        return cls(repeats=5, management_off=False, reproduce=False)


# ------------------------------------------------------------------------------------------------
# inputs
# ------------------------------------------------------------------------------------------------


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


# ------------------------------------------------------------------------------------------------
# measurements
# ------------------------------------------------------------------------------------------------


def _best(fn: Callable[[], object], repeats: int) -> float:
    best = np.inf
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def machine() -> dict[str, Any]:
    """The machine the figures are measured on."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import numba

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return {"nproc": os.cpu_count(), "cpu": model, "python": platform.python_version(),
            "numpy": np.__version__, "numba": numba.__version__, "load_average_1min": load}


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

    path = Path(__file__).resolve().parent.parent / "examples" / "robot_free.toml"
    if not path.is_file():
        return {"free_swimming_ratio": None, "note": "examples/robot_free.toml not found"}
    case = load_case(path)
    free_swimming_cost(case, simulate)  # compile / load every kernel
    free, clamped = free_swimming_cost(case, simulate)
    return {"free_swimming_ratio": free / clamped, "free_seconds": free,
            "clamped_seconds": clamped}


def bench_sweep(cases: int = 1000, jobs: int = 2) -> dict[str, Any]:
    """``sweep_cases_per_second``: default cases (St_TE spread over 0.2 ... 0.5) through the
    sweep store on a local pool of ``jobs`` workers, into a new folder; the rate counts the
    pool's start (as a user's map pays it)."""
    from caudal.api import make_case
    from caudal.sweep.runner import run_cases

    values = np.linspace(0.2, 0.5, cases)
    points = [({"motion.st_te": float(v)}, make_case(motion={"st_te": float(v)}))
              for v in values]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_cases(points, Path(tmp) / "sweep", jobs=jobs)
        wall = time.perf_counter() - t0
    return {"sweep_cases_per_second": cases / wall, "cases": cases, "jobs": jobs,
            "seconds": wall}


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


def bench_run(repeats: int = 3, timeout: float = 300.0) -> dict[str, Any]:
    """Wall time of ``caudal run`` (default case, no animation) end to end, best of ``repeats``
    after one warm-up run that fills the compiled-kernel cache."""
    cmd = [sys.executable, "-m", "caudal", "run", "--no-progress", "--out"]
    times = []
    with tempfile.TemporaryDirectory(prefix="caudal-bench-") as tmp:
        for k in range(max(1, repeats) + 1):
            t0 = time.perf_counter()
            try:
                proc = subprocess.run([*cmd, os.path.join(tmp, f"run{k}")], capture_output=True,
                                      text=True, timeout=timeout, check=False,
                                      env=child_environment())
            except subprocess.TimeoutExpired:
                return {"run_seconds": None, "note": f"timed out after {timeout:.0f} s"}
            if proc.returncode != 0:
                tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
                return {"run_seconds": None,
                        "note": f"caudal run failed (exit {proc.returncode}): {tail}"}
            times.append(time.perf_counter() - t0)
    return {"run_seconds": min(times[1:]), "runs": times[1:],
            "note": "caudal run --out <new folder>, default case, warm cache"}


def _timed_command(name: str, args: list[str], key: str, timeout: float
                   ) -> tuple[dict[str, Any] | None, float, str]:
    """Wall time of ``caudal <name> <args> --out <new folder> --no-progress`` in a subprocess:
    (a failure's figures or None, seconds, the last line it printed)."""
    with tempfile.TemporaryDirectory(prefix="caudal-bench-") as tmp:
        cmd = [sys.executable, "-m", "caudal", name, *args, "--out", os.path.join(tmp, name),
               "--no-progress"]
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                                  check=False, env=child_environment())
        except subprocess.TimeoutExpired:
            return {key: None, "note": f"timed out after {timeout:.0f} s"}, 0.0, ""
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return {key: None, "note": f"caudal {name} failed (exit {proc.returncode}): {tail}"}, \
            wall, ""
    return None, wall, (proc.stdout.strip().splitlines() or [""])[-1]


def bench_reproduce(timeout: float = 900.0) -> dict[str, Any]:
    """Wall time of ``caudal reproduce`` into a fresh temporary folder (all its cases run)."""
    if importlib.util.find_spec("caudal.paper") is None:
        return {"reproduce_seconds": None, "note": "caudal.paper does not exist: skipped"}
    failed, wall, _ = _timed_command("reproduce", [], "reproduce_seconds", timeout)
    return failed or {"reproduce_seconds": wall, "note": "caudal reproduce --out <new folder>"}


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


def bench_optimise(timeout: float = 1200.0) -> dict[str, Any]:
    """Wall time of ``caudal design examples/design_robot.toml`` into a new folder, end to end
    (a subprocess on every core), and the objective it found."""
    design = Path(__file__).resolve().parent.parent / "examples" / "design_robot.toml"
    if not design.exists():
        return {"optimise_seconds": None, "note": "examples/design_robot.toml not found"}
    failed, wall, last = _timed_command("design", [str(design)], "optimise_seconds", timeout)
    return failed or {"optimise_seconds": wall, "note": last}


# ------------------------------------------------------------------------------------------------
# the whole benchmark
# ------------------------------------------------------------------------------------------------


def _relative(a: float, b: float) -> float:
    return abs(a / b - 1.0)


def run_benchmarks(settings: BenchSettings | None = None,
                   report: Report | None = None) -> dict[str, Any]:
    """Run every benchmark; return the figures as a JSON-able dict (flat headline keys).

    Parameters
    ----------
    settings : BenchSettings, optional
        What to measure (default: everything).
    report : callable, optional
        Called with a short line before each part (progress on the terminal).
    """
    st = settings or BenchSettings()
    say = report or (lambda _: None)
    res: dict[str, Any] = {"machine": machine()}
    say("pair kernel")
    res.update(bench_pair_rate(st.pair_n, st.repeats, st.threads))
    say("default case")
    case = bench_case()
    res["case_seconds"] = case["case_seconds"]
    res["kernel_seconds"] = case["kernel_seconds"]
    res["case_kernel_ratio"] = case["case_kernel_ratio"]
    res["python_case_seconds"] = case["python_case_seconds"]
    res["case"] = case
    say("drive design of one joint")
    design = bench_design(max(3, st.repeats // 4))
    res.update(design_seconds=design["design_seconds"],
               design_seconds_mechanical=design["design_seconds_mechanical"])
    say("caudal run, end to end")
    run = bench_run(2 if st.repeats < 10 else 3)
    res["run_seconds"] = run["run_seconds"]
    res["run_note"] = run["note"]
    say("free joints (coupled foil-spring-water) against prescribed")
    res["coupled"] = bench_coupled(repeats=max(1, min(3, st.repeats)))
    res["coupled_cost_ratio"] = res["coupled"]["coupled_cost_ratio"]
    say("both physics options against none")
    res["options"] = bench_options(max(1, min(3, st.repeats)))
    res["options_cost_ratio"] = res["options"]["options_cost_ratio"]
    say("a fin of finite span against the 2-D section")
    res["finite_span"] = bench_span(repeats=max(1, min(3, st.repeats)))
    res["finite_span_cost_ratio"] = res["finite_span"]["finite_span_cost_ratio"]
    res["vortex_lattice_cost_ratio"] = res["finite_span"]["vortex_lattice_cost_ratio"]
    say("the free-swimming robot against the clamped one")
    res["free_swimming"] = bench_free_swimming()
    res["free_swimming_ratio"] = res["free_swimming"]["free_swimming_ratio"]
    say("a map through the sweep store, 2 workers")
    res["sweep"] = bench_sweep()
    res["sweep_cases_per_second"] = res["sweep"]["sweep_cases_per_second"]
    say("20 cycles, wake management on")
    on = bench_cycles(True)
    res["cycles_managed"] = on
    res["cycle_time_ratio"] = on["ratio"]
    if st.management_off:
        say("default case, wake management off")
        off6 = bench_management_default()
        res["management_error_C_T"] = _relative(case["C_T"], off6["C_T"])
        res["management_error_C_P"] = _relative(case["C_P"], off6["C_P"])
        res["case_unmanaged"] = off6
        say("20 cycles, wake management off")
        off = bench_cycles(False)
        res["cycles_unmanaged"] = off
        res["cycle_time_ratio_off"] = off["ratio"]
        res["management_error_20_C_T"] = _relative(on["C_T"], off["C_T"])
        res["management_error_20_C_P"] = _relative(on["C_P"], off["C_P"])
    say(f"large wake (N = {st.large_n})")
    large = bench_large_wake(st.large_n, max(3, st.repeats // 4))
    res["large_wake"] = large
    res["large_wake_n"] = st.large_n
    res["large_wake_speedup"] = large["wake"]["speedup"]
    res["large_wake_max_rel_error"] = large["wake"]["max_rel_error"]
    say("tree crossover")
    res["tree_crossover"] = bench_crossover(repeats=max(3, st.repeats // 4))
    say("periodic stop against fixed cycles, the study's cases")
    res["early_stop"] = bench_early_stop()
    res["early_stop_speedup"] = res["early_stop"]["early_stop_speedup"]
    res["early_stop_max_change"] = res["early_stop"]["early_stop_max_change"]
    if st.reproduce:
        say("caudal design examples/design_robot.toml")
        opt = bench_optimise()
        res["optimise_seconds"], res["optimise_note"] = opt["optimise_seconds"], opt["note"]
        say("caudal reproduce")
        rep = bench_reproduce()
    else:
        rep = {"reproduce_seconds": None, "note": "skipped (--quick or --no-reproduce)"}
    res["reproduce_seconds"] = rep["reproduce_seconds"]
    res["reproduce_note"] = rep["note"]
    return res


def _g(x: Any, fmt: str = ".3g") -> str:
    return "-" if x is None else format(x, fmt)


def _ms(seconds: float | None) -> str:
    return _g(None if seconds is None else 1e3 * seconds)


def format_report(res: dict[str, Any]) -> str:
    """The figures as a short plain-text table."""
    m = res["machine"]
    lines = [f"machine: {m['cpu']}, nproc {m['nproc']}, load {m['load_average_1min']:.2f}, "
             f"python {m['python']}, numpy {m['numpy']}, numba {m['numba']}",
             f"pair_rate          {_g(res['pair_rate'])} /s  (N = {res['pair_n']}, compiled, "
             "one core)",
             f"pair_rate_numpy    {_g(res['pair_rate_numpy'])} /s  (ratio "
             f"{_g(res['pair_rate_ratio'], '.0f')}, max difference {_g(res['pair_error'])})",
             f"wake_sums          {_g(1e3 * res['wake_sums_seconds'])} ms at N = "
             f"{res['pair_n']} (pairs + images)"
             + (f", {_g(1e3 * res['wake_sums_seconds_threads'])} ms on {res['threads']} threads"
                if "wake_sums_seconds_threads" in res else ""),
             f"case_seconds       {_g(res['case_seconds'])} s  (default case, "
             f"{res['case']['steps']} steps, {res['case']['vortices']} vortices at the end; "
             f"the Python march {_g(res['python_case_seconds'])} s; target <= 0.15)",
             f"kernel_seconds     {_g(res['kernel_seconds'])} s  (its wake sums alone; "
             f"case_kernel_ratio {_g(res['case_kernel_ratio'])}, target <= 3)",
             f"design_seconds     {_ms(res.get('design_seconds'))} ms  (one joint, every "
             f"scheme with the example motor; {_ms(res.get('design_seconds_mechanical'))} ms "
             "without a motor)",
             f"run_seconds        {_g(res.get('run_seconds'))} s  "
             f"({res.get('run_note', 'not measured')})",
             f"coupled_cost_ratio {_g(res.get('coupled_cost_ratio'))}  (both joints free / "
             "prescribed, same steps; target <= 1.5)",
             f"options_cost_ratio {_g(res.get('options_cost_ratio'))}  (drag and leading-edge "
             "shedding / neither, default case; target <= 2)",
             f"finite_span_cost_ratio {_g(res.get('finite_span_cost_ratio'))}  (a fin of span "
             f"{_g(res.get('finite_span', {}).get('span'))} m, 4 strips / the 2-D section; "
             "target <= 4)",
             f"vortex_lattice_cost_ratio {_g(res.get('vortex_lattice_cost_ratio'))}  (the same "
             "fin on the vortex lattice / the 2-D section)",
             f"free_swimming_ratio {_g(res.get('free_swimming_ratio'))}  (examples/"
             "robot_free.toml / the same robot clamped; target <= 3)",
             f"sweep_cases_per_second {_g(res.get('sweep_cases_per_second'))}  "
             f"({res.get('sweep', {}).get('cases')} cases, 2 workers; target >= 6)",
             f"cycle_time_ratio   {_g(res['cycle_time_ratio'])}  (20 / 10 cycles, management on; "
             f"{_g(res['cycles_managed']['seconds_20'])} s for 20 cycles, "
             f"{res['cycles_managed']['vortices_20']} vortices)"]
    if "cycle_time_ratio_off" in res:
        off = res["cycles_unmanaged"]
        lines += [f"cycle_time_ratio_off {_g(res['cycle_time_ratio_off'])}  (management off; "
                  f"{_g(off['seconds_20'])} s for 20 cycles, {off['vortices_20']} vortices)",
                  f"management_error   C_T {_g(res['management_error_C_T'])}, C_P "
                  f"{_g(res['management_error_C_P'])} (default case); after 20 cycles C_T "
                  f"{_g(res['management_error_20_C_T'])}, C_P {_g(res['management_error_20_C_P'])}"]
    lw = res["large_wake"]
    for name in ("wake", "cloud"):
        r = lw[name]
        lines.append(f"large {name:5s} N = {lw['n']}: tree {_g(1e3 * r['tree_seconds'])} ms, "
                     f"direct {_g(1e3 * r['direct_seconds'])} ms, speed-up "
                     f"{_g(r['speedup'])}, max rel. error {_g(r['max_rel_error'])} "
                     f"(pointwise {_g(r['max_pointwise_rel_error'])})")
    co = res["tree_crossover"]
    lines.append(f"tree crossover     wake {_g(co['wake']['crossover'], 'd')}, cloud "
                 f"{_g(co['cloud']['crossover'], 'd')} (switch set at {co['switch']})")
    if "early_stop_speedup" in res:
        lines.append(f"early_stop_speedup {_g(res['early_stop_speedup'])}  (fixed cycles / "
                     f"periodic stop, the study's cases; largest change of C_T, C_P, efficiency "
                     f"{_g(res['early_stop_max_change'], '.1e')})")
    if "optimise_seconds" in res:
        lines.append(f"optimise_seconds   {_g(res['optimise_seconds'])}  "
                     f"({res.get('optimise_note', '')}; target <= 45)")
    lines.append(f"reproduce_seconds  {_g(res['reproduce_seconds'])}  ({res['reproduce_note']})")
    return "\n".join(lines)
