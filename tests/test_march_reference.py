"""The marches hold the numbers recorded from the pure-Python march before it was compiled.

``tests/data/march_reference.json`` was written by ``python experiments/record_march_reference.py``
at commit 781f8f9 (caudal 0.4.0): the default case, each physics and numerics option, a free
joint and three fins. The compiled march runs the same algorithm, so only round-off may differ:
1e-9 relative (of the largest value of each history; of each metric).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.simulation import simulate

DATA = json.loads((Path(__file__).parent / "data" / "march_reference.json").read_text())
RTOL = 1e-9
FAST = ("default", "free_yaw", "fin_rectangular", "naca", "leading_edge")


def _cases() -> list[object]:
    return [pytest.param(name, marks=() if name in FAST else pytest.mark.slow)
            for name in DATA["cases"]]


@pytest.mark.parametrize("name", _cases())
def test_march_reproduces_the_recorded_numbers(name: str) -> None:
    ref = DATA["cases"][name]
    result = simulate(case_from_dict(ref["case"]))
    flow = result.flow
    assert flow.time.size == ref["steps"]
    for key in ("force_x", "force_y", "moment", "heave", "pitch"):
        got = np.asarray(getattr(flow, key))[::8]
        want = np.asarray(ref[key])
        scale = max(float(np.max(np.abs(want))), 1e-300)
        assert float(np.max(np.abs(got - want))) <= RTOL * scale, key
    metrics = result.metrics.as_dict()
    for key, want in ref["metrics"].items():
        assert metrics[key] == pytest.approx(want, rel=RTOL, abs=1e-12), key
