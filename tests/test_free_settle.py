"""The free-swimming march settled with the mean speed extrapolated (caudal.flow.free_settle).

Second route: the plain march of the same robot over its full length (three surge time
constants), which the run's tests of the periodic state accept; the settled march must reach the
same mean speed within those tests' tolerance, in a fraction of the cycles, on the compiled and
on the Python march alike.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.flow.free_body import FreeSwimResult, check_periodic, simulate_free_swimming
from caudal.flow.free_settle import settle_free_swimming
from caudal.flow.kinematics import HarmonicMotion
from caudal.simulation.build import flow_inputs
from caudal.simulation.free_swim import (
    SPEED_TOLERANCE,
    _settled,
    _speed_remaining,
    free_body_of,
    march_cycles,
)

SPC = 32
CASE: dict[str, Any] = {  # tests/test_free_swim_case.py's robot: 0.3 kg, surge time 14 beats
    "fluid": {"speed": 1.1, "density": 998.0},
    "foil": {"chord": 0.0141, "span": 0.064, "planform": "rectangular", "thickness": 0.12,
             "pivot": 0.0, "mass": 0.026, "inertia": 2.8e-6, "x_cg": -0.009},
    "motion": {"frequency": 15.0, "h0": 0.0096, "theta0_deg": 30.0, "phase_deg": 90.0},
    "numerics": {"cycles": 4, "steps_per_cycle": SPC},
    "physics": {"finite_span": "strip"},
    "robot": {"drag_area": 2.8e-4, "mass": 0.3, "self_propelled": True, "free_swimming": True,
              "body_length": 0.255, "body_diameter": 0.057, "yaw_inertia": 1e-3,
              "joint_offset": 0.12, "lateral_drag_area": 0.015, "heading_period": 0.5},
}


def _inputs() -> tuple[Any, ...]:
    case = case_from_dict(copy.deepcopy(CASE))
    body = free_body_of(case)
    cycles = march_cycles(case, body, case.fluid.speed)
    inputs = flow_inputs(case)
    settings = dataclasses.replace(inputs.settings, n_steps=cycles * SPC, snapshot_steps=())
    motion = case.motion
    assert isinstance(motion, HarmonicMotion)
    return inputs.foil, motion, settings, body, case.foil.chord


def _mean_speed(res: FreeSwimResult) -> float:
    return float(np.mean(res.surge[-SPC:]))


def test_the_settled_march_reaches_the_plain_march_mean_speed() -> None:
    foil, motion, settings, body, chord = _inputs()
    plain = simulate_free_swimming(foil, motion, settings, body)
    check_periodic(plain, motion.period, chord)  # the run's tests accept the plain march
    assert _speed_remaining(plain, SPC) <= SPEED_TOLERANCE
    fast = settle_free_swimming(foil, motion, settings, body, SPC,
                                lambda r: _settled(r, motion.period, chord, SPC))
    check_periodic(fast, motion.period, chord)
    assert _speed_remaining(fast, SPC) <= SPEED_TOLERANCE
    assert abs(_mean_speed(fast) - _mean_speed(plain)) <= SPEED_TOLERANCE * _mean_speed(plain)
    assert fast.time.size - 1 <= (plain.time.size - 1) // 2  # and in half the cycles or less
    # it did have to settle: the first guess was more than the tolerance away
    assert abs(_mean_speed(plain) - 1.1) > 4 * SPEED_TOLERANCE * _mean_speed(plain)


def test_the_settled_march_is_the_same_on_the_python_march() -> None:
    foil, motion, settings, body, chord = _inputs()
    runs = [settle_free_swimming(foil, motion, settings, body, SPC,
                                 lambda r: _settled(r, motion.period, chord, SPC),
                                 compiled_march=flag) for flag in (True, False)]
    assert runs[0].time.size == runs[1].time.size
    scale = float(np.max(np.abs(runs[1].surge)))
    assert float(np.max(np.abs(runs[0].surge - runs[1].surge))) <= 1e-8 * scale


def test_a_march_of_part_cycles_is_refused() -> None:
    foil, motion, settings, body, _ = _inputs()
    with pytest.raises(ValueError, match="whole cycles"):
        settle_free_swimming(foil, motion, dataclasses.replace(settings, n_steps=SPC * 5 + 1),
                             body, SPC, lambda r: True)
