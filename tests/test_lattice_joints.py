"""Free joints on a vortex-lattice fin (caudal.flow.lattice.coupled, simulation.lattice_free).

Checked against independent truths: the whole fin's energy balance (the joint equations' work
by the trapezoidal rule over the marching's records, apart from the marching) and its
convergence with the time step; the prescribed lattice (the coupled march's record is the
prescribed march's at the realised motion, and a very stiff series spring to an actuator
follows the actuator and reproduces the prescribed thrust and power).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.errors import DivergenceError
from caudal.flow.kinematics import Motion, MotionState
from caudal.flow.lattice.coupled import simulate_lattice_coupled
from caudal.flow.lattice.mesh import build_lattice
from caudal.flow.lattice.unsteady import LatticeRun, simulate_lattice
from caudal.simulation.free_fin import fin_coupled_settings, last_cycle_energy
from caudal.simulation.lattice import _flow_record
from caudal.simulation.lattice_free import run_free_lattice, simulate_free_lattice_fin

RECT = {"chord": 0.07, "span": 0.14, "mass": 0.05, "inertia": 2e-5, "pivot": 0.0}  # AR 2
NUMERICS = {"cycles": 5, "chordwise_panels": 4, "spanwise_panels": 8}
SERIES = {"mode": "free", "parallel_stiffness": 0.5, "damping": 0.005, "series_stiffness": 2.0,
          "actuator_amplitude_deg": 8.0, "actuator_phase_deg": 90.0}
PARALLEL = {"mode": "free", "parallel_stiffness": 2.0, "damping": 0.01}
STIFF = {"mode": "free", "series_stiffness": 2e4, "actuator_amplitude_deg": 10.0,
         "actuator_phase_deg": 90.0}


def _data(motion: dict[str, Any], joints: dict[str, Any] | None = None,
          **numerics: Any) -> dict[str, Any]:
    data: dict[str, Any] = {"foil": RECT, "fluid": {"speed": 0.5},
                            "motion": {"frequency": 2.0, **motion},
                            "numerics": {**NUMERICS, **numerics},
                            "physics": {"finite_span": "vortex_lattice"}}
    if joints is not None:
        data["joints"] = joints
    return data


def _case(motion: dict[str, Any], joints: dict[str, Any] | None = None, **numerics: Any) -> Any:
    return case_from_dict(_data(motion, joints, **numerics))


def _energy(case: Any, per_cycle: int | None = None) -> dict[str, float]:
    """The last cycle's energy terms of a free-joint lattice run, from its records (at the
    lattice's own step, or at ``per_cycle`` steps per cycle)."""
    if per_cycle is None:
        res = run_free_lattice(case)
    else:
        planform = case.foil.planform_of()
        lattice = build_lattice(planform, case.foil.pivot, case.numerics.chordwise_panels,
                                case.numerics.spanwise_panels)
        dt = case.motion.period / per_cycle
        t = dt * np.arange(int(case.numerics.cycles) * per_cycle + 1)
        res = simulate_lattice_coupled(lattice, case.motion.state(t), case.fluid.speed,
                                       case.fluid.density, dt, fin_coupled_settings(case))
    flow = _flow_record(res.run, case)
    return last_cycle_energy(flow, np.vstack([flow.force_y, flow.moment]),
                             fin_coupled_settings(case),
                             (res.actuator_position, res.actuator_velocity), case.motion.period)


SWAY = {"mode": "free", "parallel_stiffness": 20.0, "damping": 0.5}
FREE = {"series yaw": ({"h0": 0.01}, {"yaw": SERIES}, {}),
        "parallel yaw": ({"h0": 0.01}, {"yaw": PARALLEL}, {}),
        "sway": ({"theta0_deg": 10.0}, {"sway": SWAY},
                  {"cycles": 8, "chordwise_panels": 8, "lattice_ring_length": 0.0625})}


@pytest.mark.parametrize("name", list(FREE))
def test_a_free_joint_on_an_ar2_fin_closes_the_whole_fin_energy_balance(name: str) -> None:
    motion, joints, numerics = FREE[name]
    case = _case(motion, joints, **numerics)
    assert case.foil.planform_of().aspect_ratio == pytest.approx(2.0)
    fin = simulate_free_lattice_fin(case)
    summary = fin.free_joints
    if "yaw" in joints:
        assert summary["realised"]["theta_amplitude_deg"] > 3.0  # the joint moves
    else:
        assert summary["realised"]["h_amplitude"] > 0.1 * case.foil.chord
    terms = _energy(case)
    assert terms["water"] != 0 and terms["damper"] > 0
    if name == "series yaw":
        assert terms["actuator"] > 0
    else:  # no actuator: the water's work on the joint is the damper's
        assert terms["actuator"] == 0 and terms["water"] > 0
    assert abs(terms["balance"]) < 0.005 * terms["absolute"]
    assert summary["free_joints"]["energy_balance"] == pytest.approx(
        abs(terms["balance"]) / terms["absolute"], rel=1e-9)


def test_the_energy_residual_is_the_time_steps_and_falls_as_its_square() -> None:
    """The residual is the time discretisation's (BDF2 marching, trapezoidal work): halving
    the step divides it by about four, where a missing or wrong load term would stay."""
    case = _case({"h0": 0.01}, {"yaw": SERIES})
    coarse, fine = (_energy(case, n) for n in (32, 64))
    ratio = (coarse["balance"] / coarse["absolute"]) / (fine["balance"] / fine["absolute"])
    assert 3.0 < ratio < 5.0


class _Tabulated(Motion):
    """The realised motion of a run, on its own instants."""

    def __init__(self, run: LatticeRun) -> None:
        self.run = run

    def state(self, t: Any) -> MotionState:
        r = self.run
        assert np.array_equal(np.asarray(t), r.time)
        return MotionState(r.heave, r.heave_velocity, r.heave_acceleration, r.pitch,
                           r.pitch_velocity, r.pitch_acceleration)


def test_the_coupled_march_is_the_prescribed_march_at_its_realised_motion() -> None:
    case = _case({"h0": 0.01}, {"yaw": SERIES}, cycles=3)
    res = run_free_lattice(case)
    run = res.run
    again = simulate_lattice(run.lattice, _Tabulated(run), case.fluid.speed, case.fluid.density,
                             float(run.time[1]), run.time.size)
    # the wake's velocity is held at a pose within GEOMETRY_TOLERANCE (1e-7 rad) of the
    # converged one: the records agree to its effect, some 1e-7 of the loads
    for name in ("force_x", "force_y", "moment", "impulse", "gamma"):
        a, b = getattr(run, name), getattr(again, name)
        assert np.max(np.abs(a - b)) <= 1e-5 * np.max(np.abs(b)), name
    assert np.ptp(run.pitch) > np.radians(6.0)


def test_a_very_stiff_series_spring_reproduces_the_prescribed_lattice_run() -> None:
    from caudal.simulation import simulate
    prescribed = simulate(_case({"h0": 0.01, "theta0_deg": 10.0, "phase_deg": 90.0}, cycles=4))
    free = simulate(_case({"h0": 0.01}, {"yaw": STIFF}, cycles=4))
    realised = free.summary()["realised"]
    assert realised["theta_amplitude_deg"] == pytest.approx(10.0, rel=1e-3)
    assert realised["theta_phase_deg"] == pytest.approx(90.0, abs=0.01)
    # the free joint's rates are the BDF2 of its positions (1.3 % off the exact rates at the
    # lattice's 32 steps per cycle), the prescribed motion's exact
    assert free.metrics.C_T == pytest.approx(prescribed.metrics.C_T, rel=0.02)
    assert free.metrics.C_P == pytest.approx(prescribed.metrics.C_P, rel=0.02)


def test_a_yaw_spring_softer_than_the_water_diverges_with_the_springs_hint() -> None:
    """Pivoted behind its quarter chord, the fin's yaw is statically unstable in the water; a
    spring softer than the water's moment derivative lets it diverge, a clear error."""
    soft = {"mode": "free", "parallel_stiffness": 1e-4}
    data = _data({"h0": 0.01}, {"yaw": soft})
    data["foil"] = {**RECT, "pivot": 0.75}
    with pytest.raises(DivergenceError, match="softer than the water's static moment"):
        simulate_free_lattice_fin(case_from_dict(data))


def test_a_free_joint_on_a_lattice_fin_runs_through_caudal_run(tmp_path: Path) -> None:
    from caudal.cli import main
    lines = []
    for section, values in _data({"h0": 0.01}, cycles=3).items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in values.items()]
    lines.append("[joints.yaw]")
    lines += [f"{k} = {json.dumps(v)}" for k, v in SERIES.items()]
    path = tmp_path / "fin.toml"
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "run"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    text = json.dumps(summary)
    assert "energy_balance" in text and "theta_amplitude_deg" in text
    assert "vortex lattice" in text
