"""Every sweep file in examples/ resolves: its axes are known keys and every point is a valid
case (validation only, nothing is simulated); the example robot and its design file parse."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from caudal.sweep import load_sweep

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
NOT_SWEEPS = ("robot.toml", "robot_free.toml", "design_robot.toml", "design_passive.toml",
              "design_free.toml")
"""The example case and design files (tested in :func:`test_example_robot_and_design_parse`;
design_free.toml in tests/test_design_free.py)."""
SWEEPS = sorted(p.name for p in EXAMPLES.glob("*.toml")
                if not p.name.startswith("motor_") and p.name not in NOT_SWEEPS)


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


def test_example_robot_and_design_parse() -> None:
    """examples/robot.toml is a self-propelled fin with both drives and a battery; its design
    file resolves its base and names outputs the robot's summary has."""
    from caudal.config.load import load_case
    from caudal.design import load_design
    from caudal.design.search import base_case

    case = load_case(EXAMPLES / "robot.toml")
    assert case.robot is not None and case.robot.self_propelled and set(case.motors) == {
        "sway", "yaw"}
    free = load_case(EXAMPLES / "robot_free.toml")
    assert free.robot is not None and free.robot.free_swimming
    design = load_design(EXAMPLES / "design_robot.toml")
    assert len(design.variables) >= 3 and len(design.objectives) == 1 and design.constraints
    point = {v.key: 0.5 * (v.low + v.high) for v in design.variables}  # type: ignore[operator]
    assert base_case(design, point).robot == case.robot
