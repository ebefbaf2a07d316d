"""The compiled free-body march (caudal.flow.compiled_free) against its Python twin.

The second route is the Python march of caudal.flow.free_body, the same algorithm written in
numpy: both are run over the first 96 steps and compared step by step (the body's surge, sway,
yaw and position, the joints' motion, the fin's loads from its momentum balance, the wake), and
both must refuse what they cannot march with the same error. The two agree to rounding and to
the Newton iteration's stopping tolerance (1e-9 chords per update): each stops at an iterate
that the other reaches only to that tolerance.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from caudal import validation as v
from caudal.errors import DivergenceError
from caudal.flow import compiled
from caudal.flow.coupled import FoilInertia
from caudal.flow.free_body import FreeBody, FreeSwimResult, joint_loads, simulate_free_swimming
from caudal.flow.wake import MergeSettings

SPAN = 0.2  # m
TOL = 1e-9  # relative to each record's largest magnitude
LOADS_TOL = 5e-9  # the fin's loads: the impulses differenced over a step (1 / (omega dt) = 5)


def _body(**values: Any) -> FreeBody:
    base: dict[str, Any] = dict(mass=0.5, yaw_inertia=0.01, added_sway=0.3, added_yaw=0.005,
                                joint_offset=0.2, span=SPAN, fin=FoilInertia(0.8221, 0.000537,
                                                                            0.01),
                                added_surge=0.05, length=0.5)
    return FreeBody(**{**base, **values})


DRAG = dict(drag_area=0.01, lateral_drag_area=0.05, heading_period=0.5)
TABLE = dict(drag_speed=(0.0, 0.5, 1.0, 2.0), drag_force=(0.0, 0.4, 1.5, 6.5),
             lateral_drag_area=0.05, heading_period=0.5)


def _both(body: FreeBody, merge: bool = False) -> tuple[FreeSwimResult, FreeSwimResult]:
    motion = v.paper_motion()
    settings = v.harmonic_settings(motion, 3, 32)  # 96 steps
    settings = dataclasses.replace(
        settings, merge=MergeSettings(min_distance=1.0, tolerance=1e-3) if merge else None)
    foil = v.make_foil()
    assert compiled.compilable(foil, settings)
    return (simulate_free_swimming(foil, motion, settings, body),
            simulate_free_swimming(foil, motion, settings, body, compiled_march=False))


def _close(a: np.ndarray, b: np.ndarray, name: str, tol: float = TOL) -> None:
    scale = float(np.max(np.abs(b)))
    if scale == 0.0:  # no drag: no external load on either march
        assert not np.any(np.asarray(a)), name
        return
    err = float(np.max(np.abs(np.asarray(a) - np.asarray(b))))
    assert err <= tol * scale, (name, err / scale)


@pytest.mark.parametrize(("drag", "merge"), [({}, False), (DRAG, False), (TABLE, True)],
                         ids=["no drag", "drag", "drag table, merging"])
def test_compiled_march_matches_the_python_march(drag: dict[str, Any], merge: bool) -> None:
    fast, slow = _both(_body(**drag), merge)
    for name in ("surge", "sway", "yaw_rate", "heading", "position", "velocity", "pivot",
                 "fin_angle", "water_impulse", "water_angular", "momentum", "external", "shed",
                 "fin_momentum"):
        _close(getattr(fast, name), getattr(slow, name), name)
    for a, b, name in zip(joint_loads(fast, SPAN), joint_loads(slow, SPAN), ("force", "moment",
                                                                           "power"), strict=True):
        _close(a, b, name, LOADS_TOL)
    np.testing.assert_array_equal(fast.iterations, slow.iterations)
    assert fast.n_vortices == slow.n_vortices
    # each vortex's path: rounding and the Newton iteration's stopping tolerance (1e-9 chords),
    # amplified where the rolled-up wake's pairs pass close to each other
    assert np.max(np.abs(fast.wake_z - slow.wake_z)) <= 1e-6 * v.CHORD
    _close(fast.wake_gamma, slow.wake_gamma, "wake_gamma")
    if merge:
        assert fast.n_vortices < fast.time.size  # merging did merge
    # the recorded pivot is where the body carries the joint: Z_c + e^{i psi} (-d + i h)
    lever = np.exp(1j * fast.heading) * (-0.2 + 1j * fast.relative[:, 0])
    assert np.max(np.abs(fast.pivot - fast.position - lever)) <= 1e-12


def test_a_step_that_does_not_converge_is_refused_alike() -> None:
    body = _body(max_iterations=1, tolerance=1e-15, **DRAG)
    messages = []
    for flag in (True, False):
        motion = v.paper_motion()
        with pytest.raises(DivergenceError, match="did not converge") as err:
            simulate_free_swimming(v.make_foil(), motion, v.harmonic_settings(motion, 2, 32),
                                   body, compiled_march=flag)
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def test_a_body_thrown_about_is_refused_alike() -> None:
    """A body nearly without yaw inertia under a violent stroke: both marches give up at the
    same step (the size of a diverging iteration's last update is not reproducible)."""
    motion = dataclasses.replace(v.paper_motion(), theta0=1.2)
    body = _body(yaw_inertia=1e-4, added_yaw=1e-4, joint_offset=0.05)
    messages = []
    for flag in (True, False):
        with pytest.raises(DivergenceError) as err:
            simulate_free_swimming(v.make_foil(), motion, v.harmonic_settings(motion, 6, 32),
                                   body, compiled_march=flag)
        messages.append(str(err.value).split("(last update")[0])
    assert messages[0] == messages[1]


def test_a_wake_for_the_tree_code_hands_the_run_to_the_python_march(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The compiled march stops at the tree code's crossover (lowered here to 40 vortices for
    the compiled march only) and the Python march runs the whole case: the same numbers."""
    monkeypatch.setattr(compiled, "TREE_CROSSOVER", 40)
    fast, slow = _both(_body(**DRAG))
    np.testing.assert_array_equal(fast.surge, slow.surge)
    np.testing.assert_array_equal(fast.wake_z, slow.wake_z)
