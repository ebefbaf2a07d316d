"""How much the march amplifies round-off: ``python experiments/roundoff_sensitivity.py``.

Runs the default case (4 cycles, no periodic stop) on the Python march twice, the second time
with the forward speed changed by 1e-15 relative, and once on the compiled march; prints the
difference of the thrust histories, relative to their largest value, at eight points of the
run, with and without far-wake merging. docs/performance.md ("The compiled march") quotes it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from caudal.config.parse import case_from_dict
from caudal.flow.solver import simulate_flow
from caudal.simulation.build import flow_inputs


def main() -> None:
    for merge in (False, True):
        case = case_from_dict({"numerics": {"wake_merge": merge, "cycles": 4,
                                            "average_cycles": 1, "periodic_tolerance": 0.0}})
        inp = flow_inputs(case)
        base = simulate_flow(inp.foil, inp.motion, inp.settings, compiled_march=False)
        nudged = dataclasses.replace(inp.settings, speed=inp.settings.speed * (1 + 1e-15))
        runs = {"speed x (1 + 1e-15)": simulate_flow(inp.foil, inp.motion, nudged,
                                                     compiled_march=False),
                "compiled march": simulate_flow(inp.foil, inp.motion, inp.settings)}
        scale = float(np.max(np.abs(base.force_x)))
        steps = range(0, base.time.size, base.time.size // 8)
        print(f"merging {'on' if merge else 'off'}; steps {list(steps)}")
        for name, run in runs.items():
            d = np.abs(run.force_x - base.force_x) / scale
            print(f"  {name:22s}", " ".join(f"{d[i]:.1e}" for i in steps))


if __name__ == "__main__":
    main()
