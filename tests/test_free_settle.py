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


def test_a_speed_change_is_carried_by_the_body() -> None:
    """No drag: a change ``du`` at a cycle end raises the body's surge speed over the next cycle
    by ``du`` against the same march unchanged (the fin's added mass and the wake, left out of
    the momentum records' change, cost a few per cent), and the whole system's momentum is
    constant again after it, as before it (the change is a new initial condition of the same
    equations)."""
    from caudal import validation as v
    from caudal.flow import free_body as fb
    from caudal.flow.coupled import FoilInertia
    from caudal.flow.free_settle import _set_speed

    motion = v.paper_motion()
    settings = dataclasses.replace(v.harmonic_settings(motion, 3, SPC), merge=None)
    body = fb.FreeBody(mass=2.0, yaw_inertia=0.05, added_sway=1.0, added_yaw=0.02,
                       joint_offset=0.3, span=0.2, fin=FoilInertia(0.8221, 0.000537, 0.0),
                       added_surge=0.2, length=0.6)
    marches = []
    for du in (0.0, 0.05):
        mr = fb._start(v.make_foil(), motion, settings, body)
        fb._commit(mr, 0, fb._trial(mr, 0, mr.y[0],
                                     fb._geometry(mr, fb._pose(mr, 0, mr.y[0], mr.v[0]))))
        for i in range(1, settings.n_steps + 1):
            fb._step(mr, i)
            if i == 2 * SPC and du:
                _set_speed(mr, i, du)
        marches.append(fb._finish(mr, np.zeros(settings.n_steps + 1, np.int64)))
    plain, changed = marches
    after = slice(2 * SPC + 1, None)
    rise = float(np.mean(changed.surge[after] - plain.surge[after]))
    assert rise == pytest.approx(0.05, rel=0.05), rise
    # BDF2's second root (1/3 a step) carries the records' step-to-step difference away
    settled = changed.momentum[2 * SPC + 20:]
    drift = np.max(np.abs(settled - settled[-1]), axis=0)
    assert np.all(drift <= 1e-6 * np.max(np.abs(changed.momentum), axis=0)), drift
