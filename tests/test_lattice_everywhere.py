"""The vortex lattice wherever a fin goes: a self-propelled robot and its battery table, a
sweep, a design, and the run's numerics in the summary (``physics.finite_span =
"vortex_lattice"``).

Each against a second route: the self-propelled speed run again as a prescribed speed gives
thrust = drag; a sweep's and a design's points are the single runs of their cases; the
summary's time step is the one the record was marched at.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import pytest

from caudal.config.load import load_case
from caudal.config.motors import example_motor, motor_to_dict
from caudal.config.overrides import apply_values
from caudal.config.parse import case_from_dict
from caudal.simulation import simulate

LATTICE = {"physics": {"finite_span": "vortex_lattice"},
           "numerics": {"cycles": 3, "average_cycles": 1, "chordwise_panels": 3,
                        "spanwise_panels": 8}}
DRAG_AREA = 2e-3  # m^2


def _robot() -> dict[str, Any]:
    """A self-propelled lattice fin of span 0.15 m and the paper's chord, coarse panels."""
    return {"foil": {"span": 0.15},
            "motion": {"frequency": 1.5, "theta0_deg": 15.0, "h_star": 0.3}, **LATTICE,
            "drive": {j: {k: v for k, v in motor_to_dict(example_motor(j)).items() if k != "span"}
                      for j in ("sway", "yaw")},
            "robot": {"drag_area": DRAG_AREA, "mass": 1.5, "battery_capacity": 20.0,
                      "hotel_power": 0.5, "self_propelled": True}}


def test_a_self_propelled_lattice_fin_balances_drag_in_an_independent_run() -> None:
    found = simulate(case_from_dict(_robot())).summary()
    sp = found["self_propulsion"]
    assert found["span"]["model"] == "vortex_lattice" and sp["runs"] >= 1
    again = simulate(case_from_dict(apply_values(_robot(), {
        "fluid.speed": sp["speed"], "robot.self_propelled": False}))).summary()
    drag = 0.5 * 1000.0 * sp["speed"] ** 2 * DRAG_AREA
    assert again["thrust"] == pytest.approx(drag, rel=0.01)
    table = found["battery"]  # the battery's identities at the found speed
    assert table["power"] > 0.5 and table["energy_per_metre"] == pytest.approx(
        table["power"] / sp["speed"], rel=1e-9)


def test_the_summary_gives_the_lattices_own_step() -> None:
    """The lattice marches at its own step (lattice_steps), not the 2-D one; the summary says
    which, and that it ran the case's 3 cycles."""
    from caudal.simulation.lattice import lattice_steps
    case = case_from_dict({"foil": {"span": 0.2}, **LATTICE})
    result = simulate(case)
    numerics = result.summary()["numerics"]
    planform = case.foil.planform_of()
    step, steps = lattice_steps(case, planform.area / planform.span)
    assert step != pytest.approx(case.numerics.time_step, rel=0.01)
    assert numerics["time_step"] == pytest.approx(step, rel=1e-12)
    assert numerics["steps"] == steps == result.flow.time.size - 1
    assert numerics["cycles_run"] == pytest.approx(3.0, rel=1e-9)


def test_a_lattice_sweep_gives_each_points_single_run(tmp_path: Path) -> None:
    from caudal.cli import main
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('[base.foil]\nspan = 0.2\n[base.physics]\nfinite_span = "vortex_lattice"\n'
                     "[base.numerics]\ncycles = 3\naverage_cycles = 1\nchordwise_panels = 3\n"
                     'spanwise_panels = 8\n[axes]\n"motion.st_te" = [0.2, 0.3]\n')
    out = tmp_path / "map"
    assert main(["sweep", str(sweep), "--out", str(out), "--jobs", "1", "--no-progress"]) == 0
    with (out / "sweep.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    single = simulate(case_from_dict(apply_values({"foil": {"span": 0.2}, **LATTICE},
                                                  {"motion.st_te": 0.3})))
    assert float(rows[1]["C_T [1]"]) == pytest.approx(single.metrics.C_T, rel=1e-9)


def test_a_lattice_design_confirms_its_best_case(tmp_path: Path) -> None:
    from caudal.design import parse_design, run_design
    design = {"base": {"foil": {"span": 0.2}, **LATTICE},
              "variables": {"motion.st_te": [0.15, 0.45]},
              "objectives": {"maximize": "efficiency"}, "constraints": {"C_T": ">= 0.1"},
              "search": {"trials": 4, "batch": 2, "seed": 1, "polish": False}}
    out = tmp_path / "d"
    outcome = run_design(parse_design(design), out, jobs=1)
    summary = json.loads((out / "best" / "summary.json").read_text())
    assert summary["span"]["model"] == "vortex_lattice"
    again = simulate(load_case(out / "best" / "case.toml")).summary()
    assert again["efficiency"] == pytest.approx(summary["efficiency"], rel=1e-9)
    assert summary["efficiency"] == pytest.approx(outcome.confirmed[0], rel=1e-12)


@pytest.mark.parametrize(("span", "model", "points_to_lattice"),
                         [(0.14, "lifting_line", True), (0.35, "lifting_line", False),
                          (0.14, "vortex_lattice", False)])
def test_a_short_lifting_line_fin_is_told_of_the_lattice(span: float, model: str,
                                                        points_to_lattice: bool) -> None:
    """Below aspect ratio 3 (a 0.07 m chord on a 0.14 m span: AR 2) the run's note on the fin
    says the lifting line brackets the panels and names the lattice; at AR 5, or on the
    lattice itself, it does not."""
    from types import SimpleNamespace

    from caudal.flow.planform import Planform
    from caudal.simulation.run import LOW_ASPECT_RATIO, _span_note

    case = case_from_dict({"foil": {"chord": 0.07, "span": span}})
    fin = SimpleNamespace(planform=Planform(span, 0.07), model=model)
    note = _span_note(case, fin)  # type: ignore[arg-type]
    assert (fin.planform.aspect_ratio < LOW_ASPECT_RATIO) == (span < 0.21)
    assert ('finite_span = "vortex_lattice"' in note) == points_to_lattice
    assert ("brackets" in note or "lie between the two" in note) == points_to_lattice
