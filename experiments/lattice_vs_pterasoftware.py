"""The vortex lattice's cost beside PteraSoftware's, on this machine and in one run.

The case: the paper's motion (St_TE 0.3) on a rectangular AR 2 fin of the paper's chord,
6 x 20 panels (uniform chordwise, cosine spanwise in both codes), 80 steps per cycle, 3 cycles
(241 instants), C_T and C_P on the planform area over the last cycle. PteraSoftware runs in a
subprocess with the Python of its own virtual environment (PteraSoftware is not a dependency of
caudal): ``experiments/pterasoftware_reference.py --one`` builds its problem (frames, motion
mapping and kinematics check in that script's header), runs a 3-step warm-up so that numba's
compilation is not timed, then the case, and prints C_T, C_P and the wall seconds of its solver
alone and of the whole case. caudal's lattice runs here on the same mesh, step and cycles,
compiled and warmed up first, each timing the best of ``--repeats`` runs in a round before each
PteraSoftware run and one after the last (the machine may be shared; the best over the rounds
is reported):

* the march alone (:func:`caudal.flow.lattice.unsteady.simulate_lattice`: influence matrix, its
  inverse and the compiled loop), with caudal's default wake start (``SHED_FRACTION`` of
  ``U dt`` behind the trailing edge) and with ``shed_fraction=None`` (the trailing-edge rings a
  quarter panel long behind the trailing edge, PteraSoftware's rule); also with the panel's
  span midpoint as collocation point (PteraSoftware's rule as well) on that wake;
* the whole case through :func:`caudal.simulate` (the same march plus the flow record and its
  checks), ``numerics.lattice_ring_length`` set so that the lattice takes 80 steps per cycle
  (its default step is coarser).

Both codes' C_T and C_P from the histories are means over the last 80 samples (a rectangle rule,
as ``pterasoftware_reference.py``); ``caudal.simulate``'s own metrics are printed beside them.
The ratio reported is caudal's time over PteraSoftware's (the target: at most 0.1).

Run from the repository root with caudal's Python::

    python experiments/lattice_vs_pterasoftware.py --ptera-python PATH/TO/ptera-venv/bin/python

(or set ``PTERA_PYTHON``); ``--ptera-runs 2`` times PteraSoftware twice (several minutes each on
2 cores). ``--json FILE`` also writes the numbers as JSON.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from caudal.config.paper import paper_case
from caudal.flow.lattice.mesh import build_lattice
from caudal.flow.lattice.unsteady import SHED_FRACTION, LatticeRun, simulate_lattice
from caudal.simulation import HarmonicMetrics, simulate
from caudal.simulation.lattice import lattice_steps

HERE = Path(__file__).resolve().parent
REFERENCE = HERE / "pterasoftware_reference.py"
ASPECT_RATIO, CHORDWISE, SPANWISE, STEPS, CYCLES = 2.0, 6, 20, 80, 3
TARGET = 0.1
MARCH = f"march, default wake (shed_fraction {SHED_FRACTION})"
WHOLE = "whole case, caudal.simulate (default wake)"


def load() -> str:
    """The load averages (1, 5, 15 min), as ``uptime`` prints them."""
    try:
        one, five, fifteen = os.getloadavg()
    except OSError:
        return "unknown"
    return f"{one:.2f}, {five:.2f}, {fifteen:.2f}"


def check_ptera_python(python: str | None) -> str:
    """The PteraSoftware interpreter, or exit with a message saying what is missing."""
    if not python:
        sys.exit("error: give the Python of the environment that has PteraSoftware: "
                 "--ptera-python PATH (or PTERA_PYTHON=PATH); e.g. make one with "
                 "`python3 -m venv ptera-venv && ptera-venv/bin/pip install "
                 "pterasoftware==5.1.0`")
    if not (Path(python).is_file() and os.access(python, os.X_OK)):
        sys.exit(f"error: --ptera-python {python} is not an executable file")
    probe = subprocess.run(
        [python, "-c", "import importlib.metadata as m, pterasoftware; "
                 "print(m.version('pterasoftware'))"],
        capture_output=True, text=True, check=False)
    if probe.returncode != 0:
        sys.exit(f"error: {python} cannot import pterasoftware (install it there with "
                 f"`{python} -m pip install pterasoftware==5.1.0`): "
                 f"{(probe.stderr.strip().splitlines() or ['no output'])[-1]}")
    return probe.stdout.strip()


def run_ptera(python: str) -> dict:
    """One PteraSoftware run of the case in a subprocess (warm-up, then the timed case)."""
    cmd = [python, str(REFERENCE), "--one", "--warm-up", "--cases", "paper",
           "--ar", f"{ASPECT_RATIO:g}", "--steps", str(STEPS), "--cycles", str(CYCLES),
           "--nc", str(CHORDWISE), "--ns-min", str(SPANWISE), "--ns-max", str(SPANWISE)]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    process = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"error: the PteraSoftware run failed ({done.returncode}):\n{done.stderr}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if out["spanwise_panels"] != SPANWISE or out["chordwise_panels"] != CHORDWISE:
        sys.exit(f"error: PteraSoftware ran {out['chordwise_panels']} x "
                 f"{out['spanwise_panels']} panels, not {CHORDWISE} x {SPANWISE}")
    out["process_seconds"] = process
    return out


def last_cycle(run: LatticeRun, area: float, density: float, speed: float
               ) -> tuple[float, float]:
    """C_T and C_P on ``area`` over the last ``STEPS`` samples (pterasoftware_reference.py's
    rectangle rule)."""
    q = 0.5 * density * speed**2 * area
    return (float(np.mean(run.force_x[-STEPS:])) / q,
            float(np.mean(run.power[-STEPS:])) / (q * speed))


def best(job: Callable[[], object], repeats: int) -> tuple[float, object]:
    """The shortest wall time of ``repeats`` calls [s], and the last call's value."""
    times, value = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        value = job()
        times.append(time.perf_counter() - start)
    return min(times), value


def prepare_caudal() -> tuple[Callable[[int], dict], dict]:
    """caudal's case, compiled and warmed up: a function that times one round of every job
    (each the best of its argument's runs) and returns ``{job: seconds, C_T, C_P}``, and
    facts about the warm-up (module notes)."""
    values = {"foil.span": ASPECT_RATIO * 0.1, "physics.finite_span": "vortex_lattice",
              "numerics.cycles": CYCLES, "numerics.average_cycles": 1,
              "numerics.chordwise_panels": CHORDWISE, "numerics.spanwise_panels": SPANWISE}
    case = paper_case(0.3, values)
    planform = case.foil.planform_of()
    assert planform is not None and math.isclose(planform.aspect_ratio, ASPECT_RATIO)
    period = 1.0 / case.motion.frequency
    mean_chord = planform.area / planform.span
    # the ring length that gives exactly STEPS steps per cycle (lattice_steps rounds up)
    ring = period * case.fluid.speed / (STEPS * mean_chord) * (1.0 + 1e-9)
    whole_case = paper_case(0.3, {**values, "numerics.lattice_ring_length": ring})
    step, steps = lattice_steps(whole_case, mean_chord)
    assert steps == CYCLES * STEPS and math.isclose(step, period / STEPS), (step, steps)
    rho, speed = case.fluid.density, case.fluid.speed

    def march(collocation: str, shed: float | None) -> Callable[[], LatticeRun]:
        lattice = build_lattice(planform, case.foil.pivot, CHORDWISE, SPANWISE, collocation)
        return lambda: simulate_lattice(lattice, case.motion, speed, rho, period / STEPS,
                                        CYCLES * STEPS + 1, shed_fraction=shed)

    jobs = {
        MARCH: march("angular", SHED_FRACTION),
        "march, shed_fraction=None": march("angular", None),
        "march, shed_fraction=None, midpoint collocation": march("midpoint", None),
    }
    start = time.perf_counter()
    jobs[MARCH]()  # compiles the kernels (numba caches them on disk)
    simulate(whole_case)
    warm_up = time.perf_counter() - start

    def timed_round(repeats: int) -> dict:
        rows = {}
        for name, job in jobs.items():
            seconds, run = best(job, repeats)
            assert isinstance(run, LatticeRun) and run.time.size == CYCLES * STEPS + 1
            c_t, c_p = last_cycle(run, planform.area, rho, speed)
            rows[name] = {"seconds": seconds, "C_T": c_t, "C_P": c_p}
        seconds, result = best(lambda: simulate(whole_case), repeats)
        assert result is not None
        metrics = result.metrics
        assert isinstance(metrics, HarmonicMetrics)
        rows[WHOLE] = {"seconds": seconds, "C_T": float(metrics.C_T),
                       "C_P": float(metrics.C_P)}
        return rows

    return timed_round, {"warm_up_seconds": warm_up, "planform_area": planform.area}


def print_rows(rows: dict) -> None:
    for name, r in rows.items():
        print(f"  {name:52s} {r['seconds']:7.3f} s   C_T {r['C_T']:.5f}  C_P {r['C_P']:.5f}",
              flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ptera-python", default=os.environ.get("PTERA_PYTHON"),
                    help="Python of the environment with pterasoftware (default: "
                    "$PTERA_PYTHON)")
    ap.add_argument("--ptera-runs", type=int, default=1,
                    help="PteraSoftware runs, the shortest reported (default 1)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="caudal runs per timing, the shortest reported (default 5)")
    ap.add_argument("--json", default=None, help="also write the numbers to this file")
    args = ap.parse_args(argv)
    version = check_ptera_python(args.ptera_python)
    stamp = dt.datetime.now(dt.UTC)
    print(f"{stamp:%Y-%m-%d %H:%M} UTC, {os.cpu_count()} cores, load average {load()} "
          f"(at start); Python {platform.python_version()}, PteraSoftware {version}")
    print(f"case: paper motion St_TE 0.3, rectangular AR {ASPECT_RATIO:g}, {CHORDWISE} x "
          f"{SPANWISE} panels, {STEPS} steps per cycle, {CYCLES} cycles\n", flush=True)

    timed_round, info = prepare_caudal()
    print(f"caudal compiled and warmed up ({info['warm_up_seconds']:.1f} s); its timings are "
          f"the best of {args.repeats} runs, a round before each PteraSoftware run and one "
          f"after the last", flush=True)
    rounds: list[dict] = []
    ptera: list[dict] = []
    for k in range(args.ptera_runs + 1):
        rounds.append(timed_round(args.repeats))
        print(f"\ncaudal round {k + 1} (load {load()}):")
        print_rows(rounds[-1])
        if k == args.ptera_runs:
            break
        print(f"\nPteraSoftware run {k + 1} of {args.ptera_runs} ...", flush=True)
        ptera.append(run_ptera(args.ptera_python))
        p = ptera[-1]
        print(f"  solver {p['solver_seconds']:.1f} s, whole case {p['whole_seconds']:.1f} s, "
              f"process {p['process_seconds']:.1f} s (warm-up {p['warm_up_seconds']:.1f} s); "
              f"C_T {p['C_T']:.5f}  C_P {p['C_P']:.5f}; load {load()}", flush=True)
    rows = {name: min((r[name] for r in rounds), key=lambda r: r["seconds"])
            for name in rounds[0]}
    print(f"\ncaudal, best of {len(rounds)} x {args.repeats} runs:")
    print_rows(rows)
    solver = min(p["solver_seconds"] for p in ptera)
    whole = min(p["whole_seconds"] for p in ptera)
    fastest = min(ptera, key=lambda p: p["solver_seconds"])

    march_default = rows[MARCH]["seconds"]
    whole_caudal = rows[WHOLE]["seconds"]
    print(f"PteraSoftware {version}: solver {solver:.1f} s, whole case {whole:.1f} s "
          f"(best of {args.ptera_runs}); C_T {fastest['C_T']:.5f}  C_P {fastest['C_P']:.5f}")
    print("ratio caudal / PteraSoftware (target at most 0.1):")
    print(f"  march (default wake) / solver:        {march_default / solver:.4f}  "
          f"(PteraSoftware {solver / march_default:.0f} times longer)")
    print(f"  caudal.simulate / whole case:         {whole_caudal / whole:.4f}  "
          f"(PteraSoftware {whole / whole_caudal:.0f} times longer)")
    verdict = "met" if max(march_default / solver, whole_caudal / whole) <= TARGET else "MISSED"
    print(f"  target {verdict}; load average at end {load()}")
    if args.json:
        Path(args.json).write_text(json.dumps(
            {"date": f"{stamp:%Y-%m-%d %H:%M} UTC", "cores": os.cpu_count(),
             "pterasoftware_version": version, "caudal": rows, "caudal_rounds": rounds,
             "caudal_info": {**info, "repeats": args.repeats},
             "pterasoftware": ptera, "ratio_march_solver": march_default / solver,
             "ratio_whole": whole_caudal / whole, "load_end": load()}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
