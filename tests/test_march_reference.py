"""The marches against the numbers recorded from the pure-Python march before it was compiled.

``tests/data/march_reference.json`` was written by ``python experiments/record_march_reference.py``
at commit c5aa844 (caudal 0.4.0, the pure-Python march): the default case, each physics and
numerics option, a free joint and three fins.

Two tolerances, both measured (docs/performance.md, "The compiled march"):

- over the first 96 steps, 1e-9 of each history's largest value: the compiled march runs the
  same algorithm, so only round-off may differ there (measured: at most 3e-13);
- the metrics of the whole run, 2e-3 relative: a vortex sheet amplifies round-off by about ten
  times every 20 steps once it rolls up (the Python march itself, its forward speed changed by
  1e-15 relative, moves the loads by 1e-7 after one cycle and 1e-5 after four; numpy's own
  results differ at 1e-16 with the alignment of its arrays in memory), and the far-wake
  merging's and the periodic stop's thresholds turn such differences into steps of about 1e-4
  in C_T. Leading-edge shedding (a threshold on the suction parameter every step) gets 1e-2.

The free joint (``free_yaw``, the compiled coupled march) gets 1e-8 over the first 96 steps: its
Newton iteration's Broyden update amplifies round-off more (the Python march itself, its forward
speed changed by 1e-15 relative, moves its yaw by 3e-9 there; tests/test_compiled_coupled.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.simulation import simulate

DATA = json.loads((Path(__file__).parent / "data" / "march_reference.json").read_text())
EARLY = 13  # samples of every 8th step: steps 0 ... 96
EARLY_RTOL = {"leading_edge": 1e-6, "free_yaw": 1e-8}
METRIC_RTOL = {"leading_edge": 1e-2}
FAST = ("default", "free_yaw", "fin_rectangular", "naca", "no_merge")


def _cases() -> list[object]:
    return [pytest.param(name, marks=() if name in FAST else pytest.mark.slow)
            for name in DATA["cases"]]


@pytest.mark.parametrize("name", _cases())
def test_march_reproduces_the_recorded_numbers(name: str) -> None:
    ref = DATA["cases"][name]
    result = simulate(case_from_dict(ref["case"]))
    flow = result.flow
    spc = 256
    assert abs(flow.time.size - ref["steps"]) <= spc  # the periodic stop: a cycle either way
    early_rtol = EARLY_RTOL.get(name, 1e-9)
    for key in ("force_x", "force_y", "moment", "heave", "pitch"):
        got = np.asarray(getattr(flow, key))[::8][:EARLY]
        want = np.asarray(ref[key])[:EARLY]
        scale = max(float(np.max(np.abs(ref[key]))), 1e-300)
        assert float(np.max(np.abs(got - want))) <= early_rtol * scale, key
    metrics = result.metrics.as_dict()
    rtol = METRIC_RTOL.get(name, 2e-3)
    for key in ("C_T", "C_P", "efficiency", "C_L", "C_D"):
        if key in ref["metrics"]:
            assert metrics[key] == pytest.approx(ref["metrics"][key], rel=rtol), key
