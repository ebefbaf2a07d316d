"""Record the marching solvers' results as a fixture (the command: see ``main``).

Writes ``tests/data/march_reference.json``: for each case below, the metrics and the load
histories (every 8th step) of ``caudal.simulation.simulate``. The fixture was recorded with the
pure-Python march of caudal 0.4.0 (commit 781f8f9) before the march was compiled;
``tests/test_march_reference.py`` holds every later version of the marches to it within 1e-9
relative (the compiled march runs the same algorithm, so only round-off may differ).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from caudal.config.parse import case_from_dict
from caudal.simulation import simulate

SHORT = {"cycles": 4, "average_cycles": 1}
CASES: dict[str, dict[str, Any]] = {
    "default": {},
    "no_merge": {"numerics": {"wake_merge": False, **SHORT}},
    "release_half_core_01": {"numerics": {"release_fraction": 0.5, "core_radius": 0.01, **SHORT}},
    "flat_plate": {"foil": {"thickness": 0.0}, "numerics": SHORT},
    "pivot_quarter_phase_70": {"foil": {"pivot": 0.25}, "motion": {"phase_deg": 70.0},
                               "numerics": SHORT},
    "no_periodic_stop": {"numerics": {"periodic_tolerance": 0.0, **SHORT}},
    "naca": {"foil": {"profile": "naca"}, "numerics": SHORT},
    "viscous_drag": {"physics": {"viscous_drag": True}, "numerics": SHORT},
    "leading_edge": {"physics": {"leading_edge_shedding": True}},
    "impulsive": {"motion": {"kind": "impulsive", "alpha_deg": 5.0},
                  "numerics": {"chords": 6.0}},
    "tree": {"numerics": {"wake_method": "tree", **SHORT}},
    "free_yaw": {"motion": {"frequency": 0.74},
                 "joints": {"yaw": {"mode": "free", "parallel_stiffness": 16.0}},
                 "numerics": SHORT},
    "fin_rectangular": {"foil": {"span": 0.4}, "numerics": SHORT},
    "fin_tapered_three_quarter": {"foil": {"span": 0.3, "planform": "tapered", "taper": 0.5},
                                  "physics": {"span_control": "three_quarter"},
                                  "numerics": SHORT},
    "fin_strip": {"foil": {"span": 0.4}, "physics": {"finite_span": "strip"},
                  "numerics": SHORT},
}

SERIES = ("force_x", "force_y", "moment", "heave", "pitch")


def record(name: str) -> dict[str, Any]:
    """The metrics and sampled load histories of one case."""
    result = simulate(case_from_dict(CASES[name]))
    flow = result.flow
    out: dict[str, Any] = {"case": CASES[name], "steps": int(flow.time.size),
                           "metrics": {k: float(v) for k, v in result.metrics.as_dict().items()
                                       if isinstance(v, float | int) and np.isfinite(v)}}
    for key in SERIES:
        out[key] = [float(v) for v in np.asarray(getattr(flow, key))[::8]]
    return out


def main(path: str = "tests/data/march_reference.json") -> None:
    data = {"recorded_with": "caudal 0.4.0, pure-Python march (commit 781f8f9)",
            "command": "python experiments/record_march_reference.py",
            "cases": {name: record(name) for name in CASES}}
    Path(path).write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:])
