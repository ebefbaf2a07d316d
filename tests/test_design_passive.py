"""Motors or springs (issue 25 item 5): examples/design_passive.toml searches the example robot
with its yaw driven ("prescribed") or passive ("free"); each mode's cases take only the variables
that apply to it, both modes evaluate without failures, and design.md sets the best design of
each mode side by side with the springs to order and the difference in range."""

from __future__ import annotations

from pathlib import Path

import pytest

from caudal.design import Evaluation, load_design
from caudal.design.findings import choice_lines, confirmed_lines
from caudal.design.search import base_case, evaluate

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "design_passive.toml"
DRIVEN = {"joints.yaw.mode": "prescribed", "motion.frequency": 4.0, "motion.h0": 0.012,
          "motion.theta0_deg": 20.0, "joints.yaw.parallel_stiffness": 0.1,
          "joints.yaw.damping": 0.001}
PASSIVE = {**DRIVEN, "joints.yaw.mode": "free"}


def test_each_mode_takes_the_variables_that_apply_to_it() -> None:
    design = load_design(EXAMPLE)
    assert {v.key for v in design.variables} >= {
        "joints.yaw.mode", "joints.yaw.parallel_stiffness", "joints.yaw.damping"}
    driven = base_case(design, DRIVEN)
    assert driven.joints == () and dict(driven.motion_keys)["theta0_deg"] == 20.0
    passive = base_case(design, PASSIVE)
    (yaw,) = passive.joints
    assert (yaw.name, yaw.parallel_stiffness, yaw.damping) == ("yaw", 0.1, 0.001)
    assert not {"theta0_deg", "phase_deg"} & set(dict(passive.motion_keys))
    assert passive.robot is not None and passive.robot.self_propelled


def test_both_modes_evaluate_without_failures(tmp_path: Path) -> None:
    """At the example's own search numerics (a free yaw on a large sway needs its 128 steps
    per cycle: at 64 its coupled step diverges)."""
    design = load_design(EXAMPLE)
    driven, passive = evaluate(design, [DRIVEN, PASSIVE], tmp_path / "store", "search", 0,
                               jobs=2)
    for ev in (driven, passive):
        assert ev.status == "ok", ev.error
        assert ev.objectives[0] > 0  # a range [km]
    assert passive.row["battery_yaw_power"] == 0.0 and driven.row["battery_yaw_power"] > 0
    assert 0.0 < passive.row["realised_theta_amplitude_deg"] < 40.0


def _evaluation(number: int, values: dict, range_km: float, row: dict) -> Evaluation:
    base = {"whole_fin": True, "span_span": 0.064, "speed": 0.8, "battery_power": 1.0,
            "battery_range": range_km, "thrust": 0.1}
    return Evaluation(number, "search", values, "ok", {**base, **row}, (range_km,), (0.0, 0.0))


def test_design_md_compares_the_modes_with_their_springs() -> None:
    design = load_design(EXAMPLE)
    driven = _evaluation(0, DRIVEN, 30.0, {"rotational_best_scheme_index": 4,  # parallel
                                           "rotational_parallel_electrical_stiffness": 0.02,
                                           "rotational_best_power": 0.4})
    passive = _evaluation(1, PASSIVE, 33.0, {})
    confirmed = [(driven, _evaluation(0, DRIVEN, 29.0, {})),
                 (passive, _evaluation(1, PASSIVE, 34.8, {}))]
    text = "\n".join(choice_lines(design, [driven, passive], confirmed))
    rows = [line for line in text.splitlines() if line.startswith("| prescribed")
            or line.startswith("| free")]
    driven_row, passive_row = rows
    assert "does not apply" in passive_row and "20" in driven_row  # theta0 of the free yaw
    assert driven_row.count("does not apply") == 2  # the driven yaw's spring and damper
    assert ("- free: parallel stiffness 0.1 N m/rad per m (0.0064 N m/rad for the whole fin), "
            "damping 0.001 N m s/rad per m (6.4e-05 N m s/rad for the whole fin); no motor") \
        in text
    assert ("- prescribed: the yaw motor's recommended drive parallel, stiffness 0.02 N m/rad, "
            "battery power 0.4 W") in text
    assert ("At full numerics, the best design of each choice: prescribed: 29, free: 34.8; "
            "free is ahead of prescribed by 5.8 (+20.0 %) in range.") in text
    candidates = "\n".join(confirmed_lines(design, confirmed, passive))
    assert "| free | 4 | 0.012 | does not apply | 0.1 | 0.001 | 33 | 34.8 | **chosen** |" \
        in candidates


@pytest.mark.parametrize("mode", ["prescribed", "free"])
def test_a_mode_without_a_success_is_named(mode: str) -> None:
    design = load_design(EXAMPLE)
    ok = _evaluation(0, {**DRIVEN, "joints.yaw.mode": mode}, 30.0, {})
    other = "free" if mode == "prescribed" else "prescribed"
    dead = Evaluation(1, "search", {**DRIVEN, "joints.yaw.mode": other}, "failed",
                      error="the free yaw joint did not settle")
    text = "\n".join(choice_lines(design, [ok, dead]))
    assert f"| {other} | NONE SUCCEEDED |" in text
