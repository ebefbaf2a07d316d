"""A self-propelled robot whose yaw is free: it needs only the driven joint's motion and the free
joint's spring, caudal finds its speed (tested against a re-run at that speed as a prescribed
speed) and reports the free joint's realised amplitude and phase there."""

from __future__ import annotations

import pytest

import caudal
from caudal.config.load import load_case
from caudal.config.overrides import apply_values
from caudal.config.parse import case_from_dict
from caudal.errors import CaseError
from caudal.output.printout import run_lines
from caudal.simulation import simulate
from caudal.simulation.robot import TOLERANCE, body_drag

DRAG_AREA = 2.8e-4


def _passive_robot(**motion: object) -> dict[str, object]:
    """The example robot's fin and body (examples/robot.toml) with a passive yaw spring, at
    coarse numerics (64 steps per cycle: at 48 the free yaw does not settle within 1 %)."""
    return {"fluid": {"speed": 1.6, "density": 998.0},
            "foil": {"chord": 0.0179, "span": 0.064, "planform": "elliptic", "pivot": 0.0,
                     "mass": 0.026, "inertia": 2.8e-6, "x_cg": -0.009},
            "motion": {"frequency": 15.0, "h0": 0.0096, **motion},
            "joints": {"yaw": {"mode": "free", "parallel_stiffness": 1.0}},
            "numerics": {"cycles": 6, "steps_per_cycle": 64, "average_cycles": 1},
            "robot": {"drag_area": DRAG_AREA, "self_propelled": True}}


def test_a_passive_yaw_needs_only_the_sway_and_the_spring() -> None:
    """Was: without theta0_deg it asked for theta0_deg, with it it refused theta0_deg."""
    case = case_from_dict(_passive_robot())
    assert case.robot is not None and case.robot.self_propelled
    assert [j.name for j in case.joints] == ["yaw"]
    for key, value in (("theta0_deg", 30.0), ("phase_deg", 90.0), ("alpha0_deg", 15.0)):
        with pytest.raises(CaseError, match="does not apply when joints.yaw.mode") as err:
            case_from_dict(_passive_robot(**{key: value}))
        assert err.value.key == f"motion.{key}"
    # the prescribed yaw of a self-propelled robot still needs a speed-free amplitude
    prescribed = apply_values(_passive_robot(), {"joints.yaw.mode": "prescribed"})
    assert "joints" not in prescribed or not set(prescribed["joints"]["yaw"]) - {"mode"}
    with pytest.raises(CaseError, match="give motion.theta0_deg"):
        case_from_dict(prescribed)


def test_setting_a_joints_mode_replaces_the_files_keys_of_the_other_mode() -> None:
    """examples/robot.toml prescribes the yaw (theta0_deg, phase_deg): --set joints.yaw.mode=free
    makes it passive without editing the file, and back."""
    free = load_case("examples/robot.toml", ["joints.yaw.mode=free",
                                             "joints.yaw.parallel_stiffness=1.0"])
    assert dict(free.motion_keys) == {"kind": "harmonic", "h0": 0.0096, "frequency": 15.0}
    assert free.joints[0].parallel_stiffness == 1.0
    back = load_case(None, ["joints.yaw.mode=prescribed"])
    assert back.joints == ()
    # a key the same override gives is kept, and refused because it does not apply
    with pytest.raises(CaseError, match="does not apply"):
        load_case("examples/robot.toml", ["joints.yaw.mode=free", "motion.theta0_deg=20"])


@pytest.fixture(scope="module")
def found() -> caudal.Result:
    return caudal.Result(simulate(case_from_dict(_passive_robot())))


def test_the_found_speed_balances_the_drag_when_run_again(found: caudal.Result) -> None:
    sp = found.summary()["self_propulsion"]
    assert abs(sp["residual"]) <= TOLERANCE
    again = simulate(case_from_dict(apply_values(_passive_robot(), {
        "fluid.speed": sp["speed"], "robot.self_propelled": False})))
    drag = body_drag(again.case.robot, sp["speed"], 998.0)
    assert float(again.metrics.thrust) == pytest.approx(drag, rel=0.01)
    # the free joint's realised motion at the found speed is the re-run's
    realised = found.realised
    for name in ("theta_amplitude_deg", "theta_phase_deg"):
        assert float(realised[name]) == pytest.approx(
            again.free_joints["realised"][name], rel=1e-9)
    assert realised["theta_amplitude_deg"].unit == "deg"
    assert 1.0 < float(realised["theta_amplitude_deg"]) < 30.0  # it moves, and stays attached


def test_the_printout_gives_the_free_joints_motion_at_the_found_speed(
        found: caudal.Result) -> None:
    lines = run_lines(found.summary())
    line = next(x for x in lines if x.startswith("free yaw joint"))
    amplitude = float(found.realised["theta_amplitude_deg"])
    assert "(passive, on its spring) at that speed" in line
    assert f"amplitude {amplitude:.4g} deg" in line and "phase" in line
    assert lines.index(line) == 2  # after the fin's line and the self-propelled speed
