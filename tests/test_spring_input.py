"""``caudal spring`` reads caudal's own output: ``name [unit]`` headers checked against the
registry, a run folder with ``--dof``, and a yaw record never read as sway (issue 20, item 1)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from caudal.cli import main
from caudal.config.parse import case_from_dict
from caudal.drive import read_joint_csv

ROOT = Path(__file__).resolve().parent.parent
NUMERICS = {"cycles": 3, "steps_per_cycle": 64, "average_cycles": 1}


def make_run(folder: Path, **motion: float) -> dict:
    from caudal.output.runfolder import write_run
    from caudal.simulation import simulate

    case = case_from_dict({"numerics": NUMERICS, **({"motion": motion} if motion else {})})
    result = simulate(case)
    write_run(result, folder, plots=False)
    return result.summary()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    folder = tmp_path_factory.mktemp("spring") / "run"
    return folder, make_run(folder)


def spring(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["spring", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_timeseries_csv_of_a_run_is_read(capsys, run_dir) -> None:
    folder, _ = run_dir
    for dof in ("lateral", "rotational"):
        code, out, err = spring(capsys, str(folder / "timeseries.csv"), "--dof", dof)
        assert code == 0, err
        assert f"{dof} joint" in out


def test_run_folder_gives_the_runs_own_design(capsys, run_dir) -> None:
    folder, summary = run_dir
    for dof in ("lateral", "rotational"):
        code, out, err = spring(capsys, str(folder), "--dof", dof, "--json")
        assert code == 0, err
        design = json.loads(out)
        ref = summary[dof]
        assert design["compliance_opt"] == pytest.approx(ref["compliance_opt"], rel=1e-9)
        assert design["rigid"]["positive_work"] == pytest.approx(ref["rigid"]["positive_work"],
                                                                 rel=1e-9)


def test_run_folder_with_the_example_motor(capsys, run_dir) -> None:
    folder, _ = run_dir
    code, out, err = spring(capsys, str(folder), "--dof", "rotational", "--motor",
                            str(ROOT / "examples" / "motor_yaw.toml"))
    assert code == 0, err
    assert "best drive:" in out and "J per cycle" in out


def write(path: Path, header: str, t: np.ndarray, x: np.ndarray, f: np.ndarray) -> Path:
    rows = "".join(f"{a:.17g},{b:.17g},{c:.17g}\n" for a, b, c in zip(t, x, f, strict=True))
    path.write_text(header + "\n" + rows)
    return path


def record() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 1.0, 129)
    x = 0.2 * np.cos(2 * np.pi * t)
    return t, x, 0.01 * x + 0.002 * np.sin(2 * np.pi * t)


def test_run_columns_have_their_registered_units() -> None:
    from caudal.drive.data import RUN_UNITS, WHOLE_FIN_RUN_UNITS
    from caudal.quantities import unit

    assert RUN_UNITS == {name: unit(name) for name in ("h", "F_a", "theta", "M_a")}
    assert WHOLE_FIN_RUN_UNITS == {name: unit(name, whole_fin=True)
                                   for name in ("h", "F_a", "theta", "M_a")}


def test_units_in_headers_are_read_and_checked(tmp_path: Path, capsys) -> None:
    t, x, f = record()
    good = write(tmp_path / "yaw.csv", "t [s],x [rad],f [N m/m]", t, x, f)
    tt, xx, ff = read_joint_csv(good, dof="rotational")
    assert np.array_equal(xx, x)
    code, _, err = spring(capsys, str(good))  # default --dof lateral
    assert code == 2 and "--dof rotational" in err and "traceback" not in err.lower()
    code, _, err = spring(capsys, str(good), "--dof", "rotational")
    assert code == 0, err
    bad = write(tmp_path / "ms.csv", "t [ms],x [m],f [N/m]", t, x, f)
    code, _, err = spring(capsys, str(bad))
    assert code == 2 and "'t'" in err and "ms" in err
    mixed = write(tmp_path / "mixed.csv", "t [s],x [m],f [N m/m]", t, x, f)
    code, _, err = spring(capsys, str(mixed))
    assert code == 2 and "N m/m" in err


def test_a_yaw_only_run_read_as_sway_names_the_dof(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "yaw-only"
    make_run(folder, h_star=0.0, theta0_deg=10.0, frequency=0.8)
    for source in (folder, folder / "timeseries.csv"):
        code, _, err = spring(capsys, str(source), "--dof", "lateral")
        assert code == 2 and "--dof rotational" in err, err


def test_example_loads_csv_is_used_by_the_docs(capsys) -> None:
    path = ROOT / "examples" / "loads_yaw.csv"
    code, out, err = spring(capsys, str(path), "--dof", "rotational")
    assert code == 0, err
    assert "examples/loads_yaw.csv" in (ROOT / "docs" / "energy.md").read_text()
    assert "examples/loads_yaw.csv" in (ROOT / "README.md").read_text()


def test_battery_numbers_are_printed_with_units(capsys) -> None:
    """Issue 20, item 2: the span, the mechanical energy, J per metre and a units table."""
    loads, motor = ROOT / "examples" / "loads_yaw.csv", ROOT / "examples" / "motor_yaw.toml"
    argv = (str(loads), "--dof", "rotational", "--motor", str(motor), "--speed", "0.4")
    code, out, err = spring(capsys, *argv)
    assert code == 0, err
    assert "span 0.6 m" in out and "mech. J" in out and "J/m trav." in out and "power W" in out
    code, out, err = spring(capsys, *argv, "--json")
    design = json.loads(out)
    units = design["units"]
    assert units["rigid.electrical.energy"] == "J"
    assert units["rigid.electrical.energy_per_metre"] == "J/m"
    assert units["best.gear_ratio"] == "1" and units["best.power"] == "W"
    assert units["compliance_opt"] == "rad/(N m/m)"
    assert set(units) >= {f"{s}.positive_work" for s in ("rigid", "constant", "parallel")}
