"""Every sweep file in examples/ resolves: its axes are known keys and every point is a valid
case (validation only, nothing is simulated)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from caudal.sweep import load_sweep

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SWEEPS = sorted(p.name for p in EXAMPLES.glob("*.toml") if not p.name.startswith("motor_"))


def test_there_are_example_sweeps() -> None:
    assert {"map_st_alpha.toml", "passive_yaw.toml"} <= set(SWEEPS)


@pytest.mark.parametrize("name", SWEEPS)
def test_example_sweep_resolves(name: str) -> None:
    sweep = load_sweep(EXAMPLES / name)
    cases = sweep.cases()
    assert len(cases) == math.prod(sweep.shape) > 0
    for values, case in cases:
        assert not isinstance(case, Exception), (values, case)


def test_passive_yaw_sweep_frees_the_yaw_joint() -> None:
    sweep = load_sweep(EXAMPLES / "passive_yaw.toml")
    stiffness = sorted({case.joints[0].parallel_stiffness  # type: ignore[union-attr]
                        for _, case in sweep.cases()})
    assert stiffness == [1.0, 2.0, 4.0, 16.0]
