"""Hostile design inputs (issue 29): a design script without a main guard, a worker that dies,
an objective of exactly 0, and the design file's entries checked before any work."""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import math
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import pytest

from caudal.cli import main
from caudal.design import load_design, parse_design, run_design
from caudal.design.search import best, evaluate
from caudal.errors import CaseError, CaudalError, InputError, NoFeasibleDesignError

ROOT = Path(__file__).resolve().parent.parent
CHEAP = {"steps_per_cycle": 32, "cycles": 3, "average_cycles": 1}


def _design(**extra: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "base": {"numerics": dict(CHEAP)},
        "variables": {"motion.theta0_deg": [5.0, 20.0]},
        "objectives": {"maximize": "C_T"},
        "search": {"trials": 2, "batch": 2, "polish": False, "numerics": dict(CHEAP)},
    }
    return data | extra


def test_the_readmes_design_script_runs_on_a_process_pool(tmp_path: Path) -> None:
    """Issue 29's severe 4: the README's Python design, saved as a script (no ``if __name__ ==
    "__main__"`` guard) and run on two workers, finds its best design; the workers do not run
    the script again (it would print twice and they would die on the folder it holds)."""
    (tmp_path / "tiny.toml").write_text(
        "[base.numerics]\nsteps_per_cycle = 32\ncycles = 3\n[variables]\n"
        '"motion.theta0_deg" = [5.0, 20.0]\n[objectives]\nmaximize = "C_T"\n'
        "[search]\ntrials = 2\nbatch = 2\npolish = false\n"
        "numerics = {steps_per_cycle = 32, cycles = 3}\n")
    (tmp_path / "script.py").write_text(
        "from caudal.design import load_design, run_design\n\n"
        'print("script ran")\n'
        'outcome = run_design(load_design("tiny.toml"), "out", jobs=2)\n'
        "print(outcome.best.values, outcome.confirmed)\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "script.py"], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.count("script ran") == 1
    assert "motion.theta0_deg" in done.stdout
    rows = (tmp_path / "out" / "evaluations.csv").read_text().splitlines()[1:]
    assert rows and all(",ok," in row or ",True," in row for row in rows)


class _Dying(cf.Executor):
    """An executor whose every case is lost, as when a worker process dies."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        future: cf.Future[Any] = cf.Future()
        future.set_exception(BrokenProcessPool("a worker process died"))
        return future


class _DyingSpec:
    name = "dying"

    @contextlib.contextmanager
    def open(self, tasks: int) -> Iterator[tuple[cf.Executor, int]]:
        yield _Dying(), 2


def test_a_lost_worker_is_reported_as_one_not_as_bounds(tmp_path: Path) -> None:
    with pytest.raises(NoFeasibleDesignError) as info:
        run_design(parse_design(_design()), tmp_path / "d", executor=_DyingSpec())
    message = str(info.value)
    assert "lost by the executor" in message and "a worker process died" in message
    assert "bounds" not in message
    assert "lost" in (tmp_path / "d" / "evaluations.csv").read_text()


def test_an_objective_of_zero_is_zero_and_can_be_best(tmp_path: Path) -> None:
    """Issue 29's severe 5: minimising an output that is exactly 0 at one point (the sway
    amplitude h0 = 0) scores 0 there, not NaN, and that point is the best."""
    design = parse_design(_design(variables={"motion.h0": {"choices": [0.0, 0.005]}},
                                  objectives={"minimize": "h0"}))
    found = evaluate(design, [{"motion.h0": 0.005}, {"motion.h0": 0.0}], tmp_path / "store",
                     "search", 0, jobs=1)
    assert [ev.objectives for ev in found] == [(0.005,), (0.0,)]
    assert all(ev.feasible for ev in found)
    chosen = best(found, design.objectives[0])
    assert chosen is not None and chosen.values == {"motion.h0": 0.0}


def test_a_confirmed_objective_of_zero_is_zero(tmp_path: Path) -> None:
    """The same through run_design: best/summary.json holds the objective 0.0 (not NaN)."""
    design = parse_design(_design(variables={"motion.h0": {"choices": [0.0, 0.005]}},
                                  objectives={"minimize": "h0"},
                                  search={"trials": 4, "batch": 2, "seed": 3,
                                          "numerics": dict(CHEAP)}))
    outcome = run_design(design, tmp_path / "d", jobs=1)
    assert outcome.best is not None and outcome.best.values == {"motion.h0": 0.0}
    assert outcome.confirmed == (0.0,)
    summary = json.loads((tmp_path / "d" / "best" / "summary.json").read_text())
    assert summary["h0"] == 0.0


ROBOT = {"base": "robot.toml", "variables": {"motion.frequency": [2.0, 18.0]},
         "objectives": {"maximize": "range"}}


@pytest.mark.parametrize(("change", "key", "words"), [
    ({"variables": {"motion.theta0_deg": [5.0, math.inf]}}, "motion.theta0_deg", "finite"),
    ({"variables": {"motion.theta0_deg": {"low": 5.0, "high": math.nan}}}, "motion.theta0_deg",
     "finite"),
    ({"variables": {"motion.theta0_deg": {"low": 5.0, "high": 9.0, "log": "false"}}},
     "motion.theta0_deg.log", "true or false"),
    ({"variables": {"motion.theta0_deg": {"choices": 5.0}}}, "motion.theta0_deg", "list"),
    ({"variables": {"motion.theta0_deg": {"choices": "re"}}}, "motion.theta0_deg", "list"),
    ({"variables": {"motion.frequency": [-1.0, 2.0]}}, "motion.frequency", "bound -1.0"),
    ({"constraints": {"C_T": ">= 1.2.3"}}, "constraints.C_T", "finite number"),
    ({"constraints": {"C_T": ">= e"}}, "constraints.C_T", "finite number"),
    ({"constraints": {"C_T": "<= -"}}, "constraints.C_T", "finite number"),
    ({"constraints": {"C_T": 5}}, "constraints.C_T", "finite number"),
    ({"constraints": {"warp": ">= 1"}}, "constraints.warp", "no output named 'warp'"),
    ({"objectives": {"maximize": "warp"}}, "objectives.maximize", "no output named"),
    ({"objectives": {"maximize": "amplitude"}}, "objectives.maximize", "Y1_amplitude"),
    ({"objectives": {"maximize": {"name": "C_T"}}}, "objectives.maximize", "must name"),
    ({"objectives": {"maximize": 5}}, "objectives.maximize", "must name"),
    ({"objectives": {"maximize": True}}, "objectives.maximize", "must name"),
    ({"objectives": {"maximize": []}}, "objectives.maximize", "must name"),
    ({"objectives": {"maximize": "C_T", "minimize": "C_T"}}, "objectives", "twice"),
    ({"objectives": {"maximize": "range"}}, "objectives.maximize", "robot.battery_capacity"),
    ({"objectives": {"minimize": "battery.power"}}, "objectives.minimize", "[drive.sway]"),
    ({"search": {"polish": "no"}}, "search.polish", "true or false"),
    ({"search": {"batch": True}}, "search.batch", "integer"),
    ({"search": {"trials": 10**9}}, "search.trials", "integer from 2 to 100000"),
    ({"search": {"trials": 2.5}}, "search.trials", "integer"),
])
def test_design_file_entries_are_checked_before_any_work(change: dict[str, Any], key: str,
                                                         words: str) -> None:
    with pytest.raises(CaseError) as info:
        parse_design(_design(**change))
    assert info.value.key == key and words in info.value.message


def test_a_speed_dependent_motion_on_a_self_propelled_base_is_refused() -> None:
    """motion.st_te on a self-propelled robot: every point would fail; refused before work."""
    with pytest.raises(CaseError) as info:
        parse_design(ROBOT | {"variables": {"motion.st_te": [0.2, 0.4]}}, ROOT / "examples")
    assert info.value.key == "motion.st_te"
    assert parse_design(ROBOT, ROOT / "examples").objectives[0].name == "range"


def test_the_command_refuses_a_bad_design_file_with_exit_2_and_no_folder(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import tomli_w

    (tmp_path / "d.toml").write_text(tomli_w.dumps(_design(objectives={"maximize": "warp"})))
    assert main(["design", str(tmp_path / "d.toml"), "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("caudal: error: objectives.maximize: no output named 'warp'")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("call", "words"), [
    (lambda d, out: load_design(None), "a design file is a path"),  # type: ignore[arg-type]
    (lambda d, out: run_design(None, out), "needs a Design"),  # type: ignore[arg-type]
    (lambda d, out: run_design(d, out, jobs="2"), "jobs = '2'"),  # type: ignore[arg-type]
    (lambda d, out: run_design(d, out, trials=2.5), "trials = 2.5"),  # type: ignore[arg-type]
    (lambda d, out: run_design(d, out, trials=0), "trials = 0"),
    (lambda d, out: run_design(d, out, trials=True), "trials = True"),
])
def test_the_python_api_refuses_bad_arguments_before_any_work(tmp_path: Path, call: Any,
                                                              words: str) -> None:
    with pytest.raises(CaudalError) as info:
        call(parse_design(_design()), tmp_path / "out")
    assert words in str(info.value)
    assert not (tmp_path / "out").exists()


def test_a_users_file_in_best_is_refused_before_the_search(tmp_path: Path) -> None:
    folder = tmp_path / "d"
    (folder / "best").mkdir(parents=True)
    (folder / ".caudal-design").write_text("caudal design folder\n")
    (folder / "best" / "notes.txt").write_text("mine")
    with pytest.raises(InputError):
        run_design(parse_design(_design()), folder, jobs=1)
    assert not (folder / "store").exists()
    assert (folder / "best" / "notes.txt").read_text() == "mine"
