"""Sweep files, the results store and the sweep table (caudal.sweep and caudal.sweep.store).

Every computed case here uses coarse numerics (2 cycles of 24 steps): the tests check the
bookkeeping, not the physics.
"""

from __future__ import annotations

import fcntl
import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from caudal.cli import main
from caudal.config import update_case
from caudal.config.parse import case_from_dict
from caudal.errors import CaseError, DivergenceError, InputError
from caudal.sweep import (
    flatten_summary,
    load_sweep,
    load_table,
    metric_unit,
    parse_sweep,
    read_sweep_csv,
    run_cases,
    run_sweep,
)
from caudal.sweep.store import Store, case_key

COARSE = '[base.numerics]\ncycles = 2\nsteps_per_cycle = 24\naverage_cycles = 1\n'
COARSE_DICT = {"numerics": {"cycles": 2, "steps_per_cycle": 24, "average_cycles": 1}}


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def stored_events(root: Path) -> list[dict]:
    lines = (root / "runlog.jsonl").read_text().splitlines()
    return [e for e in map(json.loads, lines) if e["event"] == "stored"]


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture
def no_simulation(monkeypatch):
    """Replace caudal.simulation by a module whose simulate() fails the test if called."""
    calls = []

    def simulate(case, progress=None, force=False):
        calls.append(case)
        raise AssertionError("simulate() must not run on an invalid sweep")

    module = types.ModuleType("caudal.simulation")
    module.simulate = simulate  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "caudal.simulation", module)
    return calls


# --------------------------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------------------------


def test_grid_order_ranges_and_rounding():
    sweep = parse_sweep({
        "axes": {
            "motion.st_te": {"start": 0.1, "stop": 0.5, "num": 5},
            "motion.alpha0_deg": {"start": 10.0, "stop": 20.0, "step": 2.5},
            "numerics.cycles": {"start": 3, "stop": 4, "num": 2},
        }
    })
    assert sweep.shape == (5, 5, 2)
    st, alpha, cycles = (d.values[0] for d in sweep.dims)
    assert st == (0.1, 0.2, 0.3, 0.4, 0.5)  # rounded: no 0.30000000000000004
    assert alpha == (10.0, 12.5, 15.0, 17.5, 20.0)  # the step range includes its stop
    assert cycles == (3, 4) and all(type(c) is int for c in cycles)  # an integer key
    values = sweep.values()
    assert values[0] == {"motion.st_te": 0.1, "motion.alpha0_deg": 10.0, "numerics.cycles": 3}
    assert values[1]["numerics.cycles"] == 4  # the last axis varies fastest
    assert values[2]["motion.alpha0_deg"] == 12.5


def test_zip_and_base_file(tmp_path):
    write(tmp_path / "case.toml", "[foil]\nchord = 0.2\n[numerics]\ncycles = 3\n")
    path = write(tmp_path / "sweep.toml", """
base = "case.toml"
zip = [["motion.h_star", "motion.phase_deg"]]
[axes]
"motion.st_te" = [0.2, 0.3]
"motion.h_star" = [0.5, 0.75, 1.0]
"motion.phase_deg" = [80.0, 90.0, 100.0]
""")
    sweep = load_sweep(path)
    assert [d.name for d in sweep.dims] == ["motion.st_te", "motion.h_star"]
    assert sweep.shape == (2, 3)
    cases = sweep.cases()
    values, case = cases[4]
    assert values == {"motion.st_te": 0.3, "motion.h_star": 0.75, "motion.phase_deg": 90.0}
    assert case.foil.chord == 0.2  # from the base file, read next to the sweep file
    assert dict(case.motion_keys)["h_star"] == 0.75


def test_a_point_sets_its_whole_exclusive_group():
    sweep = parse_sweep({"base": {"motion": {"st_te": 0.3}}, "axes": {"motion.frequency": [1.0]}})
    (_, case), = sweep.cases()
    assert case.motion.frequency == 1.0 and "st_te" not in dict(case.motion_keys)


BAD_SWEEPS = {
    "unknown key": ('[axes]\n"foil.colour" = [1.0]\n', ["foil.colour", "unknown key"]),
    "unknown section": ('[axes]\n"wing.span" = [1.0]\n', ["wing", "unknown section"]),
    "not dotted": ('[axes]\n"st_te" = [0.2]\n', ["st_te", "section.key"]),
    "out of range": ('[axes]\n"motion.st_te" = [0.2, -0.1]\n', ["motion.st_te", "> 0"]),
    "range out of range": ('[axes]\n"foil.thickness" = {start = 0.1, stop = 0.6, num = 6}\n',
                           ["foil.thickness", "in [0, 0.5)"]),
    "wrong type": ('[axes]\n"numerics.cycles" = [3.5]\n', ["numerics.cycles", "integer"]),
    "empty list": ('[axes]\n"motion.st_te" = []\n', ["motion.st_te", "empty axis"]),
    "empty range": ('[axes]\n"motion.st_te" = {start = 0.3, stop = 0.5, num = 0}\n',
                    ["motion.st_te", "empty axis"]),
    "backward step": ('[axes]\n"motion.st_te" = {start = 0.3, stop = 0.1, step = 0.1}\n',
                      ["motion.st_te", "empty axis"]),
    "zero step": ('[axes]\n"motion.st_te" = {start = 0.1, stop = 0.3, step = 0}\n',
                  ["motion.st_te", "step"]),
    "bad range": ('[axes]\n"motion.st_te" = {start = 0.1, stop = 0.3}\n',
                  ["motion.st_te", "{start, stop, num}"]),
    "no axes": ("[base.foil]\nchord = 0.1\n", ["axes"]),
    "unknown entry": ('colour = 1\n[axes]\n"motion.st_te" = [0.2]\n', ["colour", "base, axes"]),
    "one group twice": ('[axes]\n"motion.st_te" = [0.2]\n"motion.frequency" = [1.0]\n',
                        ["motion.frequency", "motion.st_te"]),
    "zip lengths": ('zip = [["motion.st_te", "motion.h_star"]]\n[axes]\n'
                    '"motion.st_te" = [0.2, 0.3]\n"motion.h_star" = [0.5]\n',
                    ["motion.h_star", "2 values"]),
    "zip unknown": ('zip = [["motion.st_te", "motion.h_star"]]\n[axes]\n"motion.st_te" = [0.2]\n',
                    ["motion.h_star", "not an axis"]),
    "bad base key": ('[base.foil]\nwingspan = 1.0\n[axes]\n"motion.st_te" = [0.2]\n',
                     ["foil.wingspan", "no point of the sweep resolves"]),
    "bad base value": ('[base.fluid]\nspeed = -1.0\n[axes]\n"motion.st_te" = [0.2]\n',
                       ["fluid.speed", "> 0"]),
    "missing base file": ('base = "absent.toml"\n[axes]\n"motion.st_te" = [0.2]\n',
                          ["base", "absent.toml"]),
    "malformed": ('[axes\n"motion.st_te" = [0.2]\n', ["<file>", "not valid TOML"]),
}


@pytest.mark.parametrize("name", list(BAD_SWEEPS))
def test_invalid_sweep_exits_2_before_any_work(name, tmp_path, capsys, no_simulation):
    text, fragments = BAD_SWEEPS[name]
    path = write(tmp_path / "sweep.toml", text)
    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("caudal: error: "), err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, err)
    assert stdout == ""
    assert not out.exists()
    assert no_simulation == []


def test_library_raises_case_error_with_key():
    with pytest.raises(CaseError) as info:
        parse_sweep({"axes": {"motion.alpha0_deg": [10.0, 95.0]}})
    assert info.value.key == "motion.alpha0_deg"


# --------------------------------------------------------------------------------------------
# running, the store and the table
# --------------------------------------------------------------------------------------------


def test_sweep_resume_and_invalidation(tmp_path, capsys):
    text = COARSE + '[axes]\n"motion.st_te" = [0.2, 0.3]\n"motion.alpha0_deg" = [10.0, 20.0]\n'
    path = write(tmp_path / "sweep.toml", text)
    out = tmp_path / "map"
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1",
                              "--no-progress")
    assert code == 0 and "4 ok, 0 failed; 4 computed" in stdout
    csv_bytes, nc_bytes = (out / "sweep.csv").read_bytes(), (out / "sweep.nc").read_bytes()
    assert len(stored_events(out)) == 4

    # a rerun computes nothing and writes the same bytes
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert code == 0 and "0 computed, 4 from the store" in stdout
    assert len(stored_events(out)) == 4
    assert (out / "sweep.csv").read_bytes() == csv_bytes
    assert (out / "sweep.nc").read_bytes() == nc_bytes

    # a longer axis computes only the new points
    write(path, text.replace("[0.2, 0.3]", "[0.2, 0.3, 0.4]"))
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert code == 0 and "2 computed, 4 from the store" in stdout

    # changed numerics in the base invalidate every case
    write(path, text.replace("steps_per_cycle = 24", "steps_per_cycle = 25"))
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert code == 0 and "4 computed, 0 from the store" in stdout

    # and back: the first cases are still in the store
    write(path, text)
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert "0 computed, 4 from the store" in stdout
    assert (out / "sweep.csv").read_bytes() == csv_bytes
    assert (out / "sweep.nc").read_bytes() == nc_bytes


def test_table_content(tmp_path):
    import xarray as xr

    sweep = parse_sweep({**{"base": COARSE_DICT},
                         "axes": {"motion.st_te": [0.2, 0.3], "motion.alpha0_deg": [10.0]}})
    table = run_sweep(sweep, tmp_path / "t", jobs=1)
    with xr.open_dataset(tmp_path / "t" / "sweep.nc", engine="h5netcdf") as ds:
        assert ds.sizes == {"motion.st_te": 2, "motion.alpha0_deg": 1}
        assert ds["motion.alpha0_deg"].attrs["units"] == "deg"
        for name in ("efficiency", "C_T", "lateral_constant_saved_fraction", "lateral_feasible",
                     "rotational_compliance_opt"):
            assert name in ds.data_vars
        assert ds["thrust"].attrs["units"] == "N/m"
        assert ds["lateral_compliance_opt"].attrs["units"] == "m/(N/m)"
        assert "numerics_wall_seconds" not in ds  # wall times differ between runs
        first = table.records[0].summary
        assert first is not None
        assert ds["efficiency"].values[0, 0] == first["efficiency"]
        assert list(ds["status"].values.ravel()) == ["ok", "ok"]
    for name in table.metric_names():
        assert metric_unit(name), f"no unit for summary scalar {name}"
    columns = read_sweep_csv(tmp_path / "t" / "sweep.csv")
    assert list(columns)[:4] == ["motion.st_te", "motion.alpha0_deg", "status", "case_key"]
    assert list(columns)[-1] == "error" and len(columns["status"][0]) == 2
    assert columns["motion.alpha0_deg"][1] == "deg" and columns["thrust"][1] == "N/m"
    assert load_table(tmp_path / "t").records == table.records


def test_flatten_summary():
    flat = flatten_summary({"version": "x", "case": {"a": 1}, "C_T": 0.5, "efficiency": None,
                            "lateral": {"feasible": True, "constant": {"saved_fraction": 0.1}},
                            "numerics": {"wall_seconds": 3.0, "steps": 10}, "tag": "s"})
    assert flat == {"C_T": 0.5, "efficiency": None, "lateral_feasible": True,
                    "lateral_constant_saved_fraction": 0.1, "numerics_steps": 10}


def test_failures_are_recorded_and_do_not_stop_the_sweep(tmp_path, monkeypatch, capsys):
    import caudal.simulation

    real = caudal.simulation.simulate

    def simulate(case, progress=None, force=False):
        if abs(case.motion.h0 - 0.05) < 1e-12:
            raise DivergenceError("step 7 (t = 0.1 s): non-finite vortex positions")
        return real(case, progress)

    monkeypatch.setattr(caudal.simulation, "simulate", simulate)
    path = write(tmp_path / "sweep.toml", COARSE + """
[axes]
"motion.h_star" = [0.5, 0.75]
"numerics.average_cycles" = [1, 3]
""")
    out = tmp_path / "out"
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert code == 0
    # h* = 0.5 diverges; average_cycles = 3 > cycles - 1 cannot be resolved (twice)
    assert "1 ok, 3 failed" in stdout
    assert "DivergenceError: step 7" in stdout and "numerics.average_cycles" in stdout
    table = load_table(out)
    status = {tuple(r.values.values()): r.status for r in table.records}
    assert status == {(0.5, 1): "failed", (0.5, 3): "failed", (0.75, 1): "ok", (0.75, 3): "failed"}
    failures = json.loads((out / "failures.json").read_text())
    assert [f["error"]["type"] for f in failures] == ["DivergenceError", "CaseError", "CaseError"]
    assert failures[1]["case_key"] is None and failures[1]["error"]["key"] == (
        "numerics.average_cycles")
    columns = read_sweep_csv(out / "sweep.csv")
    first = {name: values[0] for name, (values, _) in columns.items()}
    assert (first["motion.h_star"], first["numerics.average_cycles"]) == (0.5, 1.0)
    assert first["status"] == "failed" and first["error"].endswith("non-finite vortex positions")
    assert len(stored_events(out)) == 2  # the unresolvable points are not cases

    # a rerun keeps the recorded failure; --retry-failed computes it again
    run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert len(stored_events(out)) == 2
    monkeypatch.setattr(caudal.simulation, "simulate", real)
    code, stdout, _ = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1",
                              "--retry-failed")
    assert "2 ok, 2 failed; 1 computed" in stdout


def test_any_exception_in_a_worker_is_a_failure(tmp_path, monkeypatch):
    import caudal.simulation

    def simulate(case, progress=None, force=False):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(caudal.simulation, "simulate", simulate)
    cases = [({"motion.st_te": s}, update_case(case_from_dict(COARSE_DICT), {"motion.st_te": s}))
             for s in (0.2, 0.3)]
    table = run_cases(cases, tmp_path / "out", jobs=1)
    assert [r.status for r in table.records] == ["failed", "failed"]
    assert table.records[0].error == {"type": "ZeroDivisionError", "message": "boom"}


def test_lock_refuses_a_second_sweep(tmp_path, capsys, no_simulation):
    path = write(tmp_path / "sweep.toml", COARSE + '[axes]\n"motion.st_te" = [0.2]\n')
    out = tmp_path / "out"
    with Store(out).lock():  # another sweep is writing the folder
        code, _, err = run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")
    assert code == 2
    assert "in use by another sweep" in err and str(out) in err
    assert no_simulation == []
    assert not (out / "sweep.json").exists()


def test_lock_is_held_against_other_processes(tmp_path):
    store = Store(tmp_path / "out")
    with store.lock():
        with (tmp_path / "out" / ".lock").open() as fh, pytest.raises(BlockingIOError):
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    with (tmp_path / "out" / ".lock").open() as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)  # released


def test_foreign_folder_is_refused(tmp_path, capsys, no_simulation):
    path = write(tmp_path / "sweep.toml", COARSE + '[axes]\n"motion.st_te" = [0.2]\n')
    out = tmp_path / "mine"
    out.mkdir()
    write(out / "notes.txt", "keep")
    code, _, err = run_cli(capsys, "sweep", str(path), "--out", str(out))
    assert code == 2 and "not a caudal sweep folder" in err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_run_cases_layouts_and_timeseries(tmp_path):
    base = case_from_dict(COARSE_DICT)
    grid = [({"motion.st_te": s}, update_case(base, {"motion.st_te": s})) for s in (0.2, 0.3)]
    progress = []
    table = run_cases(grid, tmp_path / "a", jobs=1, timeseries=True, progress=progress.append)
    assert [d.name for d in table.dims] == ["motion.st_te"]
    assert [p.done for p in progress] == [0, 1, 2]
    assert progress[-1].rate > 0 and progress[-1].remaining == 0
    series = table.timeseries(1)
    assert series["Y"].attrs["units"] == "N/m" and series.sizes["t"] == 2 * 24 + 1

    # points that form no grid lie along one dimension "case"
    mixed = [({"motion.st_te": 0.2, "motion.phase_deg": 90.0}, grid[0][1]),
             ({"motion.st_te": 0.3, "motion.phase_deg": 90.0}, grid[1][1]),
             ({"motion.st_te": 0.2, "motion.phase_deg": -90.0},
              update_case(base, {"motion.st_te": 0.2, "motion.phase_deg": -90.0}))]
    table = run_cases(mixed, tmp_path / "b", jobs=1)
    ds = table.dataset()
    assert ds.sizes == {"case": 3}
    assert list(ds["motion.phase_deg"].values) == [90.0, 90.0, -90.0]
    assert np.isfinite(ds["efficiency"].values).all()


def test_deleted_case_is_recomputed_alone(tmp_path):
    base = case_from_dict(COARSE_DICT)
    cases = [({"motion.st_te": s}, update_case(base, {"motion.st_te": s})) for s in (0.2, 0.3, 0.4)]
    out = tmp_path / "out"
    first = run_cases(cases, out, jobs=1)
    csv_bytes = (out / "sweep.csv").read_bytes()
    import shutil

    shutil.rmtree(out / "cases" / case_key(cases[1][1]))
    (out / "cases" / ".half-written.partial-1234").mkdir()  # left by a killed sweep
    assert load_table(out).records[1].status == "missing"
    run_cases(cases, out, jobs=1)
    assert [e["key"] for e in stored_events(out)][3:] == [case_key(cases[1][1])]
    assert (out / "sweep.csv").read_bytes() == csv_bytes
    assert load_table(out).flat() == first.flat()  # the summaries differ only in wall time
    assert not (out / "cases" / ".half-written.partial-1234").exists()


def test_plot_map_cli(tmp_path, capsys):
    path = write(tmp_path / "sweep.toml", COARSE +
                 '[axes]\n"motion.st_te" = [0.2, 0.3]\n"motion.alpha0_deg" = [10.0, 20.0]\n'
                 '"motion.h_star" = [0.75]\n')
    out = tmp_path / "map"
    assert run_cli(capsys, "sweep", str(path), "--out", str(out), "--jobs", "1")[0] == 0
    code, stdout, _ = run_cli(capsys, "plot", "map", str(out), "--x", "motion.st_te",
                              "--y", "motion.alpha0_deg", "--z", "efficiency")
    assert code == 0 and (out / "map_efficiency.png").stat().st_size > 1000
    target = tmp_path / "saved.png"
    code, _, _ = run_cli(capsys, "plot", "map", str(out), "--z",
                         "lateral_constant_saved_fraction", "--out", str(target))
    assert code == 0 and target.stat().st_size > 1000
    code, _, err = run_cli(capsys, "plot", "map", str(out), "--z", "no_such")
    assert code == 2 and "not a variable" in err
    code, _, err = run_cli(capsys, "plot", "map", str(out), "--x", "foil.chord")
    assert code == 2 and "not an axis" in err


def test_plot_map_feasibility_boundary():
    import xarray as xr

    from caudal.plots import plot_map

    x = np.linspace(0.1, 0.5, 9)
    y = np.array([10.0, 15.0, 20.0])
    xx, yy = np.meshgrid(x, y, indexing="ij")
    feasible = (xx < 0.3).astype(float)
    saved = np.where(feasible > 0, 0.2 - xx / 3, 0.0)
    status = np.full(xx.shape, "ok", dtype=object)
    status[-1, -1] = "failed"
    saved[-1, -1] = np.nan
    dims = ("motion.st_te", "motion.alpha0_deg")
    ds = xr.Dataset(
        {"lateral_constant_saved_fraction": (dims, saved, {"units": "1"}),
         "lateral_feasible": (dims, feasible, {"units": "1"}),
         "status": (dims, status)},
        coords={"motion.st_te": ("motion.st_te", x, {"units": "1"}),
                "motion.alpha0_deg": ("motion.alpha0_deg", y, {"units": "deg"})},
        attrs={"fixed_case_toml": '[motion]\nh_star = 0.75\n[fluid]\nspeed = 0.4\n'})
    fig = plot_map(ds, "motion.st_te", "motion.alpha0_deg", "lateral_constant_saved_fraction")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("edge of C_l > 0 feasible" in t for t in labels)
    assert any("no positive constant C_l" in t for t in labels)
    assert any("failed" in t for t in labels)
    assert ax.get_xlabel().startswith("St_TE [-]") and "alpha0 [deg]" in ax.get_ylabel()
    assert "h* = 0.75" in fig.get_suptitle() and "U = 0.4 m/s" in fig.get_suptitle()
    with pytest.raises(InputError, match="further axis|not an axis"):
        plot_map(ds, "motion.st_te", "motion.h_star", "lateral_feasible")


def test_wake_method_and_threads_reach_the_flow_and_the_store_key():
    """[numerics] wake_method and threads are case keys: FlowSettings carries them (no
    environment variable decides), they are part of the store key, and the tree code gives the
    direct sums' C_T to its accuracy (a second route to the same number)."""
    from caudal.simulation import simulate
    from caudal.simulation.build import build_settings

    cases = {m: case_from_dict({"numerics": {**COARSE_DICT["numerics"], "wake_method": m}})
             for m in ("direct", "tree")}
    two = case_from_dict({"numerics": {**COARSE_DICT["numerics"], "threads": 2}})
    default = case_from_dict(COARSE_DICT)
    assert len({case_key(c) for c in (*cases.values(), two, default)}) == 4
    assert build_settings(cases["tree"]).wake_method == "tree"
    assert (build_settings(two).threads, build_settings(default).threads) == (2, 1)
    c_t = {m: simulate(c).summary()["C_T"] for m, c in cases.items()}
    assert c_t["tree"] == pytest.approx(c_t["direct"], rel=1e-8)
    with pytest.raises(CaseError, match="numerics.wake_method"):
        case_from_dict({"numerics": {"wake_method": "fmm"}})
