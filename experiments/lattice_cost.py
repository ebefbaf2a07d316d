"""The vortex lattice's cost on the issue's case: the paper's motion (St_TE 0.3) on a
rectangular AR 2 fin of the paper's chord, 6 x 20 panels, 80 steps per cycle, 3 cycles.

Compiles first (a short run), then times the march alone (``simulate_lattice``: influence
matrix, its inverse and the compiled loop) and the whole case through ``caudal.simulate``
(the same march plus the flow record and checks), each the best of ``REPEATS`` runs, and
prints C_T and C_P so that a change in speed can be seen not to change the numbers. Run from
the repository root: ``python experiments/lattice_cost.py`` (about 15 s).
"""

import time

from caudal.config.paper import paper_case
from caudal.flow.lattice.mesh import build_lattice
from caudal.flow.lattice.unsteady import simulate_lattice
from caudal.simulation import HarmonicMetrics, simulate

REPEATS = 3
CYCLES, STEPS = 3, 80
VALUES = {"foil.span": 0.2, "physics.finite_span": "vortex_lattice",
          "numerics.cycles": CYCLES, "numerics.steps_per_cycle": STEPS,
          "numerics.average_cycles": 1, "numerics.chordwise_panels": 6,
          "numerics.spanwise_panels": 20}

case = paper_case(0.3, VALUES)
planform = case.foil.planform_of()
assert planform is not None
lattice = build_lattice(planform, case.foil.pivot, 6, 20)
period = 1.0 / case.motion.frequency


def march() -> None:
    simulate_lattice(lattice, case.motion, case.fluid.speed, case.fluid.density,
                     period / STEPS, CYCLES * STEPS + 1)


def best(job) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        job()
        times.append(time.perf_counter() - start)
    return min(times)


simulate_lattice(lattice, case.motion, case.fluid.speed, case.fluid.density, period / STEPS, 5)
print(f"march alone: {best(march):.2f} s (best of {REPEATS})")
print(f"whole case:  {best(lambda: simulate(case)):.2f} s (best of {REPEATS})")
metrics = simulate(case).metrics
assert isinstance(metrics, HarmonicMetrics)
print(f"C_T {float(metrics.C_T):.6f}  C_P {float(metrics.C_P):.6f} (last cycle)")
