"""The compiled coupled march of free joints (caudal.flow.compiled_coupled) against its twin, the
Python march (caudal.flow.coupled_newton), and against the numbers recorded before either.

Both run the same algorithm, so over the first 96 steps only round-off may differ, and every
count and iteration agrees exactly. The coupled march amplifies round-off more than the
prescribed one: Broyden's update on the Newton iteration's last steps (about 1e-9 chords or rad)
divides the residual's round-off by them, which moves the Jacobian's correction by about 1e-7
relative between the marches and, through the next steps' first updates (about 1e-6), the
coordinates by 1e-12 and their second differences, the loads and accelerations, by 1e-9 of
their largest value. The Python march itself, its forward speed changed by 1e-15 relative, moves
by as much: 3e-9 in the yaw and 1.7e-9 in the sway force of the recorded case ``free_yaw``
(measured; the compiled march: 4.9e-9 and 2.2e-9). Hence 1e-8 here, where the prescribed march
gets 1e-9. A run that diverges raises the same error in both.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from caudal import validation as v
from caudal.config.parse import case_from_dict
from caudal.errors import DivergenceError
from caudal.flow import compiled, coupled
from caudal.flow.checks import CheckRecorder, sample_steps
from caudal.flow.coupled import (
    ActuatorMotion,
    CoupledResult,
    CoupledSettings,
    FoilInertia,
    FreeJoint,
    simulate_coupled,
)
from caudal.flow.march import FlowSettings, Foil
from caudal.flow.naca import naca_foil
from caudal.flow.wake import MergeSettings
from caudal.simulation import simulate

STEPS = 96
INERTIA = FoilInertia(0.8221, 0.000537, 0.004)  # the paper's foil, its centre of mass aft
MOTION = v.paper_motion()
F = MOTION.frequency
SWAY_SERIES = FreeJoint(40.0, 0.0, 300.0, ActuatorMotion.harmonic(0.08, F), MOTION.h0)
YAW_PARALLEL = FreeJoint(16.0, 0.05, initial_position=0.1)
YAW_SERIES = FreeJoint(1.0, 0.0, 2.0, ActuatorMotion.harmonic(MOTION.theta0, F, MOTION.phase))


SPEED = v.harmonic_settings(MOTION, 2).speed


def _settings(**kw: object) -> FlowSettings:
    return dataclasses.replace(v.harmonic_settings(MOTION, 2), n_steps=STEPS, **kw)


CASES = {
    "free_yaw_parallel_damped": (CoupledSettings(INERTIA, yaw=YAW_PARALLEL), _settings()),
    "free_sway_series": (CoupledSettings(INERTIA, sway=SWAY_SERIES), _settings()),
    "both_free": (CoupledSettings(INERTIA, sway=SWAY_SERIES, yaw=YAW_SERIES), _settings()),
    "both_free_merging": (CoupledSettings(INERTIA, sway=SWAY_SERIES, yaw=YAW_SERIES),
                          _settings(merge=MergeSettings(0.3, 1e-2, SPEED))),
    "free_sway_parallel_damped_origin": (CoupledSettings(INERTIA, sway=FreeJoint(
        60.0, 2.0, initial_position=0.01, initial_velocity=-0.05)), _settings(origin=2.0 - 1.0j)),
}


def _both(joints: CoupledSettings, settings: FlowSettings) -> tuple[CoupledResult, CoupledResult]:
    foil = v.make_foil()
    assert compiled.compilable(foil, settings)
    py = simulate_coupled(foil, MOTION, settings, joints, compiled_march=False)
    fast = simulate_coupled(foil, MOTION, settings, joints)
    return py, fast


RTOL = 1e-8
"""Largest difference of a history over its largest value (module notes)."""


def _close(a: object, b: object) -> float:
    x, y = np.asarray(a), np.asarray(b)
    assert x.shape == y.shape
    scale = max(float(np.max(np.abs(x))), 1e-300)
    return float(np.max(np.abs(x - y))) / scale


@pytest.mark.parametrize("name", list(CASES))
def test_compiled_coupled_march_equals_the_python_march(name: str) -> None:
    joints, settings = CASES[name]
    py, fast = _both(joints, settings)
    for key in ("impulse", "angular_impulse", "shed_gamma", "lesp", "force_x", "force_y",
                "moment", "heave", "heave_velocity", "heave_acceleration", "pitch",
                "pitch_velocity", "pitch_acceleration"):
        assert _close(getattr(py.flow, key), getattr(fast.flow, key)) <= RTOL, key
    for key in ("force_y", "moment", "series_load", "drive_load"):
        assert _close(getattr(py, key), getattr(fast, key)) <= RTOL, key
    assert np.array_equal(py.iterations, fast.iterations)
    assert (py.flow.n_vortices, py.flow.merged, py.flow.body_hits) == (
        fast.flow.n_vortices, fast.flow.merged, fast.flow.body_hits)
    assert fast.residual == pytest.approx(py.residual, rel=1e-3, abs=1e-9)
    for j in joints.free:  # the free coordinate moved: the coupling was exercised
        assert np.ptp((fast.flow.heave, fast.flow.pitch)[j]) > 1e-3
    if name == "both_free_merging":
        assert fast.flow.merged > 5  # the merging's impulse bookkeeping is exercised


def test_the_observer_and_snapshots_see_the_same_flow() -> None:
    joints, settings = CASES["both_free"]
    settings = dataclasses.replace(settings, snapshot_steps=(0, 24, 48))
    foil = v.make_foil()
    recorders = [CheckRecorder(foil, sample_steps(STEPS, 64), settings.core_radius)
                 for _ in range(2)]
    py = simulate_coupled(foil, MOTION, settings, joints, observer=recorders[0],
                          compiled_march=False)
    fast = simulate_coupled(foil, MOTION, settings, joints, observer=recorders[1],
                            observe_steps=recorders[1].steps)
    assert recorders[0].circulation.keys() == recorders[1].circulation.keys()
    for step, value in recorders[0].circulation.items():
        assert recorders[1].circulation[step] == pytest.approx(value, rel=RTOL, abs=1e-12)
    assert np.allclose(recorders[0].kutta, recorders[1].kutta, rtol=0.0, atol=1e-12)  # round-off
    assert _close(recorders[0].speed_ratio, recorders[1].speed_ratio) <= RTOL
    assert len(py.flow.snapshots) == len(fast.flow.snapshots) == 3
    for a, b in zip(py.flow.snapshots, fast.flow.snapshots, strict=True):
        assert a.time == b.time
        assert _close(a.vortex_z, b.vortex_z) <= RTOL
        assert _close(a.vortex_gamma, b.vortex_gamma) <= RTOL
        assert _close(a.body_z, b.body_z) <= RTOL


def test_an_observer_at_every_step_keeps_the_python_march(monkeypatch: pytest.MonkeyPatch) -> None:
    joints, settings = CASES["free_yaw_parallel_damped"]
    seen: list[int] = []
    monkeypatch.setattr(coupled, "_march_compiled", None)  # the compiled route must not run
    simulate_coupled(v.make_foil(), MOTION, dataclasses.replace(settings, n_steps=8), joints,
                     observer=lambda i, *_: seen.append(i))
    assert seen == list(range(9))


def test_a_run_handed_to_the_python_march_is_observed_once(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A compiled run whose wake outgrows the direct sums goes back to the Python march from the
    start; the steps the compiled march had already observed are not observed twice."""
    from caudal.flow import compiled_coupled

    joints, settings = CASES["free_yaw_parallel_damped"]
    real = compiled_coupled.coupled_range

    def outgrown(wake, joints_, body, scalars, time, drive_x, first, last):  # type: ignore[no-untyped-def]
        status = real(wake, joints_, body, scalars, time, drive_x, first, last)
        return compiled_coupled.NEEDS_TREE if last >= 48 else status

    monkeypatch.setattr(compiled_coupled, "coupled_range", outgrown)
    seen: list[int] = []
    steps = (0, 12, 24, 60, 90)
    simulate_coupled(v.make_foil(), MOTION, settings, joints,
                     observer=lambda i, *_: seen.append(i), observe_steps=steps)
    assert seen == list(range(STEPS + 1))  # the Python march, once, at every step


def test_a_naca_section_keeps_the_python_march(monkeypatch: pytest.MonkeyPatch) -> None:
    """What the compiled prescribed march does not cover (a NACA section's map) is not compiled
    here either; the Python march runs it."""
    joints, settings = CASES["free_yaw_parallel_damped"]
    foil = v.make_foil()
    naca = Foil.from_map(naca_foil(foil.chord, 0.12), foil.pivot_x, foil.chord)
    assert not compiled.compilable(naca, settings)
    monkeypatch.setattr(coupled, "_march_compiled", None)  # the compiled route must not run
    res = simulate_coupled(naca, MOTION, dataclasses.replace(settings, n_steps=4), joints)
    assert res.iterations.size == 5 and np.all(res.iterations[1:] > 0)


DATA = json.loads((Path(__file__).parent / "data" / "march_reference.json").read_text())


def test_the_compiled_march_reproduces_the_recorded_free_yaw(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The fixture of tests/test_march_reference.py, the compiled route enforced: 1e-8 over the
    first 96 steps (module notes), 2e-3 on the whole run's metrics (the chaotic wake,
    docs/performance.md)."""
    def refuse(*_: object) -> None:
        raise AssertionError("the Python march ran")

    monkeypatch.setattr(coupled, "march_python", refuse)
    ref = DATA["cases"]["free_yaw"]
    result = simulate(case_from_dict(ref["case"]))
    for key in ("force_x", "force_y", "moment", "heave", "pitch"):
        got = np.asarray(getattr(result.flow, key))[::8][:13]
        want = np.asarray(ref[key])[:13]
        assert float(np.max(np.abs(got - want))) <= RTOL * float(np.max(np.abs(ref[key]))), key
    metrics = result.metrics.as_dict()
    for key in ("C_T", "C_P", "efficiency"):
        assert metrics[key] == pytest.approx(ref["metrics"][key], rel=2e-3), key


def _error(joints: CoupledSettings, settings: FlowSettings, compiled_march: bool) -> str:
    with pytest.raises(DivergenceError) as info:
        simulate_coupled(v.make_foil(), MOTION, settings, joints, compiled_march=compiled_march)
    return str(info.value)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the non-finite rate, in numpy
@pytest.mark.parametrize("case", ["no_convergence", "yaw_beyond_90", "non_finite"])
def test_a_diverging_run_raises_the_same_error_in_both_marches(case: str) -> None:
    joints, settings = CASES["both_free"]
    if case == "no_convergence":  # one iteration cannot meet 1e-9
        joints = dataclasses.replace(joints, max_iterations=1)
    elif case == "yaw_beyond_90":  # a foil turned broadside (the run stops at step 0)
        joints = CoupledSettings(INERTIA, yaw=FreeJoint(initial_position=1.6))
    else:  # a sway rate that is not finite
        joints = CoupledSettings(INERTIA, sway=FreeJoint(initial_velocity=float("inf")))
    python, fast = _error(joints, settings, False), _error(joints, settings, True)
    assert python == fast
    word = {"no_convergence": "did not converge", "yaw_beyond_90": "yaw reached",
            "non_finite": "non-finite"}[case]
    assert word in fast
