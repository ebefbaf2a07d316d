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

import os
import platform
from dataclasses import dataclass
from typing import Any

import numpy as np

from caudal.bench.commands import bench_optimise, bench_reproduce, bench_run, bench_sweep
from caudal.bench.measure import (
    Report,
    _relative,
    bench_case,
    bench_coupled,
    bench_crossover,
    bench_cycles,
    bench_design,
    bench_early_stop,
    bench_free_swimming,
    bench_kernel_share,
    bench_large_wake,
    bench_management_default,
    bench_options,
    bench_pair_rate,
    bench_span,
    random_cloud,
    synthetic_wake,
)

__all__ = ["BenchSettings", "bench_case", "bench_coupled", "bench_crossover", "bench_cycles",
           "bench_design", "bench_early_stop", "bench_free_swimming", "bench_kernel_share",
           "bench_large_wake", "bench_management_default", "bench_optimise", "bench_options",
           "bench_pair_rate", "bench_reproduce", "bench_run", "bench_span", "bench_sweep",
           "format_report", "machine", "random_cloud", "run_benchmarks", "synthetic_wake"]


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
