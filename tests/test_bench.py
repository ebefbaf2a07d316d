"""The benchmark module and ``caudal bench``: shapes and plumbing only (benchmarks never fail
the suite on a slow machine, so nothing here asserts a speed)."""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from caudal import bench
from caudal.bench import commands
from caudal.cli import main


def test_synthetic_wake_is_outside_the_circle() -> None:
    zeta, gamma, radius, delta = bench.synthetic_wake(500)
    assert zeta.shape == gamma.shape == (500,)
    assert np.all(np.abs(zeta) > radius)
    assert 0 < delta < radius
    assert np.all(np.diff(-zeta.real)[10:] > 0)  # older vortices are farther downstream


def test_small_measurements_have_their_keys() -> None:
    pr = bench.bench_pair_rate(n=120, repeats=1, threads=2)
    assert pr["pair_rate"] > 0 and pr["pair_rate_numpy"] > 0 and pr["pair_error"] < 1e-13
    assert pr["wake_sums_seconds_threads"] > 0
    lw = bench.bench_large_wake(n=400, repeats=1)
    for name in ("wake", "cloud"):
        assert lw[name]["max_rel_error"] < 1e-8 and lw[name]["speedup"] > 0
    co = bench.bench_crossover(sizes=(50, 100), repeats=1)
    assert [r["n"] for r in co["wake"]["table"]] == [50, 100]


def test_reproduce_is_skipped_without_its_module(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(commands.importlib.util, "find_spec", lambda name: None)
    out = bench.bench_reproduce()
    assert out["reproduce_seconds"] is None and "skipped" in out["note"]


def test_run_seconds_times_the_command_end_to_end(monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess

    calls: list[list[str]] = []

    def fake_run(cmd: list[str], **kwargs: Any) -> subprocess.CompletedProcess[str]:
        calls.append(cmd)
        return subprocess.CompletedProcess(cmd, 0, "", "")

    monkeypatch.setattr(commands.subprocess, "run", fake_run)
    out = bench.bench_run(repeats=2)
    assert len(calls) == 3  # one warm-up, two timed
    assert calls[0][2:5] == ["caudal", "run", "--no-progress"] and calls[0][-1] != calls[1][-1]
    assert out["run_seconds"] == min(out["runs"]) and len(out["runs"]) == 2

    monkeypatch.setattr(commands.subprocess, "run", lambda cmd, **kw: subprocess.CompletedProcess(
        cmd, 2, "", "caudal: error: bad"))
    failed = bench.bench_run(repeats=1)
    assert failed["run_seconds"] is None and "bad" in failed["note"]


def _fake_results() -> dict[str, Any]:
    wake = {"direct_seconds": 0.3, "tree_seconds": 0.02, "speedup": 15.0, "max_rel_error": 1e-10,
            "max_pointwise_rel_error": 1e-9}
    return {"machine": bench.machine(), "pair_n": 2000, "pair_rate": 3e9, "pair_rate_numpy": 4e7,
            "pair_rate_ratio": 75.0, "pair_error": 1e-15, "wake_sums_seconds": 0.002,
            "case_seconds": 0.7, "case": {"vortices": 107, "steps": 1281},
            "python_case_seconds": 0.6, "kernel_seconds": 0.06, "case_kernel_ratio": 2.5,
            "design_seconds": 0.031,
            "design_seconds_mechanical": 0.022,
            "cycle_time_ratio": 1.95, "cycles_managed": {"seconds_20": 2.5, "vortices_20": 136},
            "large_wake": {"n": 20000, "wake": wake, "cloud": wake},
            "tree_crossover": {"switch": 2000, "wake": {"crossover": 750},
                               "cloud": {"crossover": None}},
            "reproduce_seconds": None, "reproduce_note": "skipped"}


def test_cli_bench_prints_and_writes_json(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    seen: dict[str, Any] = {}

    def fake(settings: bench.BenchSettings, report: Any = None) -> dict[str, Any]:
        seen["settings"] = settings
        report("part")
        return _fake_results()

    monkeypatch.setattr(bench, "run_benchmarks", fake)
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "pair_rate" in text and "cycle_time_ratio" in text and "reproduce_seconds" in text
    assert "design_seconds     31 ms" in text
    data = json.loads(out.read_text())
    assert data["pair_rate"] == 3e9 and data["reproduce_seconds"] is None
    assert seen["settings"] == bench.BenchSettings.quick()
    assert main(["bench", "--no-reproduce"]) == 0
    assert seen["settings"].reproduce is False and seen["settings"].management_off


def test_cli_bench_refuses_a_bad_json_path(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--json", str(tmp_path / "missing" / "b.json")]) == 2
    assert "caudal: error: --json" in capsys.readouterr().err


def test_the_benchmarks_find_the_examples_they_run() -> None:
    """``free_swimming_ratio`` and ``optimise_seconds`` run example files of the repository;
    from the package's folder they are found (a wrong depth skipped both silently)."""
    from caudal.bench.measure import EXAMPLES

    assert (EXAMPLES / "robot_free.toml").is_file()
    assert (EXAMPLES / "design_robot.toml").is_file()
