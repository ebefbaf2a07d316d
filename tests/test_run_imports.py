"""What ``caudal run`` of the default case loads: only what the case needs (import hygiene).

The command's process imports numpy, numba, scipy (the spring designs' programmes) and h5netcdf
(timeseries.nc); matplotlib is imported by the figures' process it forks
(:mod:`caudal.output.plotworker`), the fin, free-joint and free-swimming solvers only by a case
that has a fin or a free joint, and the sweep and design tools (xarray, dask, optuna) never.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

NEVER = ("matplotlib", "xarray", "dask", "optuna", "pandas", "scipy.integrate",
         "caudal.plots", "caudal.sweep", "caudal.design", "caudal.simulation.span",
         "caudal.simulation.free", "caudal.simulation.free_swim", "caudal.simulation.lattice",
         "caudal.flow.coupled", "caudal.flow.free_body", "caudal.flow.lattice")


def _loaded_after(args: list[str]) -> list[str]:
    code = ("import sys\n"
            "from caudal.cli import main\n"
            f"assert main({args!r}) == 0\n"
            f"print('loaded:', *[m for m in {NEVER!r} if m in sys.modules])\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600, check=True)
    last = proc.stdout.strip().splitlines()[-1]
    assert last.startswith("loaded:"), proc.stdout
    return last.split()[1:]


def test_caudal_run_of_the_default_case_loads_what_it_needs_only(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert _loaded_after(["run", "--no-progress", "--out", str(out)]) == []
    assert (out / "forces.png").exists() and (out / "timeseries.nc").exists()
