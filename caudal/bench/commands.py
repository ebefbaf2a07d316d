"""The benchmarks that time a ``caudal`` command end to end in a subprocess (``caudal run``,
``reproduce``, ``design``) or a map through the sweep store (the figures of
:mod:`caudal.bench`)."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from caudal.bench.measure import EXAMPLES
from caudal.processes import child_environment


def bench_sweep(cases: int = 1000, jobs: int = 2) -> dict[str, Any]:
    """``sweep_cases_per_second``: default cases (St_TE spread over 0.2 ... 0.5) through the
    sweep store on a local pool of ``jobs`` workers, into a new folder; the rate counts the
    pool's start (as a user's map pays it)."""
    from caudal.api import make_case
    from caudal.sweep.runner import run_cases

    values = np.linspace(0.2, 0.5, cases)
    points = [({"motion.st_te": float(v)}, make_case(motion={"st_te": float(v)}))
              for v in values]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_cases(points, Path(tmp) / "sweep", jobs=jobs)
        wall = time.perf_counter() - t0
    return {"sweep_cases_per_second": cases / wall, "cases": cases, "jobs": jobs,
            "seconds": wall}


def bench_run(repeats: int = 3, timeout: float = 300.0) -> dict[str, Any]:
    """Wall time of ``caudal run`` (default case, no animation) end to end, best of ``repeats``
    after one warm-up run that fills the compiled-kernel cache."""
    cmd = [sys.executable, "-m", "caudal", "run", "--no-progress", "--out"]
    times = []
    with tempfile.TemporaryDirectory(prefix="caudal-bench-") as tmp:
        for k in range(max(1, repeats) + 1):
            t0 = time.perf_counter()
            try:
                proc = subprocess.run([*cmd, os.path.join(tmp, f"run{k}")], capture_output=True,
                                      text=True, timeout=timeout, check=False,
                                      env=child_environment())
            except subprocess.TimeoutExpired:
                return {"run_seconds": None, "note": f"timed out after {timeout:.0f} s"}
            if proc.returncode != 0:
                tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
                return {"run_seconds": None,
                        "note": f"caudal run failed (exit {proc.returncode}): {tail}"}
            times.append(time.perf_counter() - t0)
    return {"run_seconds": min(times[1:]), "runs": times[1:],
            "note": "caudal run --out <new folder>, default case, warm cache"}


def _timed_command(name: str, args: list[str], key: str, timeout: float
                   ) -> tuple[dict[str, Any] | None, float, str]:
    """Wall time of ``caudal <name> <args> --out <new folder> --no-progress`` in a subprocess:
    (a failure's figures or None, seconds, the last line it printed)."""
    with tempfile.TemporaryDirectory(prefix="caudal-bench-") as tmp:
        cmd = [sys.executable, "-m", "caudal", name, *args, "--out", os.path.join(tmp, name),
               "--no-progress"]
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                                  check=False, env=child_environment())
        except subprocess.TimeoutExpired:
            return {key: None, "note": f"timed out after {timeout:.0f} s"}, 0.0, ""
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return {key: None, "note": f"caudal {name} failed (exit {proc.returncode}): {tail}"}, \
            wall, ""
    return None, wall, (proc.stdout.strip().splitlines() or [""])[-1]


def bench_reproduce(timeout: float = 900.0) -> dict[str, Any]:
    """Wall time of ``caudal reproduce`` into a fresh temporary folder (all its cases run)."""
    if importlib.util.find_spec("caudal.paper") is None:
        return {"reproduce_seconds": None, "note": "caudal.paper does not exist: skipped"}
    failed, wall, _ = _timed_command("reproduce", [], "reproduce_seconds", timeout)
    return failed or {"reproduce_seconds": wall, "note": "caudal reproduce --out <new folder>"}


def bench_optimise(timeout: float = 1200.0) -> dict[str, Any]:
    """Wall time of ``caudal design examples/design_robot.toml`` into a new folder, end to end
    (a subprocess on every core), and the objective it found."""
    design = EXAMPLES / "design_robot.toml"
    if not design.exists():
        return {"optimise_seconds": None, "note": "examples/design_robot.toml not found"}
    failed, wall, last = _timed_command("design", [str(design)], "optimise_seconds", timeout)
    return failed or {"optimise_seconds": wall, "note": last}
