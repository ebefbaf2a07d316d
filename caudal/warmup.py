"""Compile every numba kernel once into its on-disk cache: ``python -m caudal.warmup``.

A kernel compiled in a process can round differently (at the level of 1e-16) from the same
kernel loaded from numba's cache in another process. The flow itself is insensitive to that,
but the far-wake management merges a pair of vortices when an error estimate falls below a
threshold, and a decision that flips on the last bit moves C_T by up to about 1e-4 (the size of
the management's own effect, docs/performance.md). So two processes, one of which compiled a
kernel and one of which loaded it, can disagree in the fifth digit. ``make test`` runs this
module first, so that every test process (and every sweep worker) loads the same cached machine
code and results repeat to the last bit across processes.
"""

from __future__ import annotations

import numpy as np


def warm_up() -> None:
    """Run each compiled path once: a short case (the compiled march, the run checks), a fin on
    the lifting line and on the vortex lattice, a coupled step (2-D and on the lattice), a
    free-swimming body, the tree code and the threaded direct sum (``caudal warmup``; ``make
    setup`` runs it)."""
    from caudal.config.parse import case_from_dict
    from caudal.errors import DivergenceError
    from caudal.flow import kernels
    from caudal.simulation import simulate

    numerics = {"cycles": 3, "steps_per_cycle": 64, "average_cycles": 1}
    simulate(case_from_dict({"numerics": numerics}))  # the compiled march, the run checks
    simulate(case_from_dict({"numerics": numerics, "foil": {"span": 0.3}}))  # a fin's strips
    simulate(case_from_dict({"numerics": {**numerics, "chordwise_panels": 2,
                                          "spanwise_panels": 4},
                             "foil": {"span": 0.3},
                             "physics": {"finite_span": "vortex_lattice"}}))
    free = {"yaw": {"mode": "free", "parallel_stiffness": 16.0}}
    try:  # only the compilation matters here, not whether so short a coupled run settles
        simulate(case_from_dict({"numerics": numerics, "motion": {"frequency": 0.74},
                                 "joints": free}))
    except DivergenceError:
        pass
    try:  # the lattice's coupled step
        simulate(case_from_dict({"numerics": {**numerics, "chordwise_panels": 2,
                                              "spanwise_panels": 4},
                                 "foil": {"span": 0.3}, "motion": {"frequency": 0.74},
                                 "physics": {"finite_span": "vortex_lattice"},
                                 "joints": free}))
    except DivergenceError:
        pass
    _free_body()
    rng = np.random.default_rng(0)
    z = np.asarray((rng.normal(size=2500) + 1j * rng.normal(size=2500)) * 3.0 + 3.0,
                   dtype=np.complex128)
    g = rng.normal(size=z.size)
    kernels.wake_sums(z, g, 1.0, 0.02, method="tree")
    kernels.wake_sums(z, g, 1.0, 0.02, method="direct", threads=2)



def _free_body() -> None:
    """Two cycles of a free-swimming body (the compiled free march, caudal.flow.compiled_free)."""
    from caudal import validation as v
    from caudal.flow.coupled import FoilInertia
    from caudal.flow.free_body import FreeBody, simulate_free_swimming

    motion = v.paper_motion()
    body = FreeBody(mass=2.0, yaw_inertia=0.05, added_sway=1.0, added_yaw=0.02,
                    joint_offset=0.3, span=0.2, fin=FoilInertia(0.8221, 0.000537, 0.0),
                    drag_area=0.01, lateral_drag_area=0.05, length=0.6, heading_period=1.0)
    simulate_free_swimming(v.make_foil(), motion, v.harmonic_settings(motion, 2, 32), body)


if __name__ == "__main__":
    warm_up()
