"""Honest figures: the tuner's power counted, no negative savings, units on every label, a run
folder re-drawn from its files, one-axis sweeps as lines."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

import caudal
from caudal import plots as plot
from caudal.cli import main
from caudal.errors import InputError
from caudal.output.runfolder import plot_run

SHORT = {"cycles": 2, "average_cycles": 1, "steps_per_cycle": 40}


@pytest.fixture(scope="module")
def result():
    return caudal.run(**SHORT)


def lines_by_label(fig):
    return {line.get_label(): line for ax in fig.axes for line in ax.get_lines()}


def test_saving_text_never_says_a_negative_saving() -> None:
    assert plot.saving_text(0.032) == "saves 3.2 %"
    assert plot.saving_text(-0.121) == "costs 12.1 % more"
    assert plot.saving_text(float("nan")) == "saving undefined"


def test_actuator_power_counts_the_tuner(result) -> None:
    fig = result.plot("actuator_power")
    for ax, joint in zip(fig.axes, ("lateral", "rotational"), strict=True):
        design = getattr(result, joint)
        labels = {line.get_label(): line for line in ax.get_lines()}
        for scheme, name in (("variable", "paper's law"), ("optimal", "optimal schedule")):
            e = design.scheme(scheme)
            total = next(v for k, v in labels.items()
                         if k.startswith(f"{name} with its tuner"))
            np.testing.assert_allclose(total.get_ydata(), e.actuator_power + e.tuning_power)
            alone = labels[f"{name}: its actuator's share"]
            np.testing.assert_allclose(alone.get_ydata(), e.actuator_power)
        assert not any("saves -" in k for k in labels)
        # the rigid reference is drawn wider than the constant spring, so neither hides
        constant = next(v for k, v in labels.items() if k.startswith("constant spring"))
        assert labels["rigid (the reference)"].get_linewidth() > 1.5 * constant.get_linewidth()
        assert caudal.unit(f"{joint}.compliance_opt") in ax.get_title()
        assert ax.get_ylabel().endswith("[W/m]")


def test_plot_run_redraws_the_same_curves_from_the_files(result, tmp_path) -> None:
    out = result.write(tmp_path / "run")
    again = plot_run(out)
    assert set(again) == {"forces.png", "actuator_power.png"}
    fresh = lines_by_label(result.plot("actuator_power"))
    redrawn = lines_by_label(again["actuator_power.png"])
    assert set(fresh) == set(redrawn)
    for label, line in fresh.items():  # the same numbers through cycle.csv and summary.json
        np.testing.assert_allclose(redrawn[label].get_ydata(), line.get_ydata(), rtol=1e-12)
    forces = lines_by_label(again["forces.png"])
    np.testing.assert_array_equal(forces["X (thrust > 0)"].get_ydata(),
                                  result.simulation.flow.force_x)


def test_plot_run_command(result, tmp_path, capsys) -> None:
    out = result.write(tmp_path / "run", plots=False)
    assert main(["plot", "run", str(out)]) == 0
    assert (out / "actuator_power.png").is_file() and (out / "forces.png").is_file()
    assert main(["plot", "run", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err


def sweep_table(two_axes: bool) -> xr.Dataset:
    st = np.array([0.2, 0.3, 0.4])
    coords = {"motion.st_te": ("motion.st_te", st, {"units": "1"})}
    dims: tuple[str, ...] = ("motion.st_te",)
    shape: tuple[int, ...] = (3,)
    if two_axes:
        coords["motion.alpha0_deg"] = ("motion.alpha0_deg", np.array([10.0, 15.0]),
                                       {"units": "deg"})
        dims, shape = (*dims, "motion.alpha0_deg"), (3, 2)
    values = np.arange(np.prod(shape), dtype=float).reshape(shape) / 10
    data = {"lateral_constant_saved_fraction": (dims, values, {"units": "?"}),
            "efficiency": (dims, 1 - values, {})}
    return xr.Dataset(data, coords=coords, attrs={"fixed_case_toml": ""})


def test_one_axis_sweep_is_a_line_with_registry_labels() -> None:
    table = sweep_table(two_axes=False)
    fig = plot.plot_map(table, "motion.st_te", None, "lateral_constant_saved_fraction")
    (ax,) = fig.axes
    (line,) = ax.get_lines()
    np.testing.assert_array_equal(line.get_xdata(), [0.2, 0.3, 0.4])
    assert ax.get_ylabel() == "lateral_constant_saved_fraction [-]"  # the registry, not "?"
    assert "lateral joint, constant drive" in fig.get_suptitle()


def test_one_axis_of_two_fixed_by_at_is_a_line_and_two_free_axes_a_map() -> None:
    table = sweep_table(two_axes=True)
    fig = plot.plot_lines(table, "motion.st_te", "efficiency", at={"motion.alpha0_deg": 15.0})
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(),
                               table["efficiency"].isel({"motion.alpha0_deg": 1}).values)
    with pytest.raises(InputError, match="further axis"):
        plot.plot_lines(table, "motion.st_te", "efficiency")
    fig = plot.plot_map(table, "motion.st_te", "motion.alpha0_deg", "efficiency")
    assert fig.axes[-1].get_ylabel() == "efficiency [-]"  # the colour bar


def test_plot_map_command_draws_a_one_axis_sweep(tmp_path) -> None:
    folder = tmp_path / "sweep"
    folder.mkdir()
    sweep_table(two_axes=False).to_netcdf(folder / "sweep.nc", engine="h5netcdf")
    assert main(["plot", "map", str(folder), "--x", "motion.st_te", "--z", "efficiency"]) == 0
    assert (folder / "map_efficiency.png").stat().st_size > 0


def test_wake_axes_are_in_chords(result) -> None:
    fig = result.plot("wake")
    ax = fig.axes[0]
    assert ax.get_xlabel().startswith("x / c")
    snap = result.simulation.flow.snapshots[-1]
    body_x = np.asarray(snap.body_z).real / result.case.foil.chord
    lo, hi = ax.get_xlim()
    assert lo <= body_x.min() and body_x.max() <= hi and math.isfinite(hi - lo)


# ---------------------------------------------------------------------------------------------
# drawing in a forked process (caudal run)
# ---------------------------------------------------------------------------------------------


def test_plot_worker_draws_the_same_files_in_a_child(result, tmp_path) -> None:
    from caudal.output.plotworker import PlotWorker
    from caudal.output.runfolder import write_plots

    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir()
    there.mkdir()
    write_plots(result.simulation, here, animation=False)
    with PlotWorker(start=True) as worker:
        assert worker.forked
        paths = worker.write_plots(result.simulation, there)
        assert not worker.forked  # one job, then the child is gone
    assert sorted(p.name for p in paths) == sorted(p.name for p in here.iterdir())
    assert all(p.stat().st_size > 1000 for p in paths)


def test_plot_worker_draws_while_the_caller_works(result, tmp_path) -> None:
    """begin() returns at once; the figures are there once its callable returned, the same
    files as write_plots draws in one process."""
    from caudal.output.plotworker import PlotWorker
    from caudal.output.runfolder import FIGURES, write_plots

    here = tmp_path / "here"
    here.mkdir()
    expected = sorted(p.name for p in write_plots(result.simulation, here, animation=False))
    with PlotWorker(start=True) as worker:
        finish = worker.begin(result.simulation, tmp_path)
        (tmp_path / "data.txt").write_text("written while the figures are drawn")
        paths = finish()
    assert sorted(p.name for p in paths) == expected
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)
    # the figures split between two processes are each drawn once
    parts = [write_plots(result.simulation, here, animation=False, figures=(name,))
             for name in FIGURES]
    assert sorted(p.name for part in parts for p in part) == expected
    with pytest.raises(ValueError, match="unknown figures"):
        write_plots(result.simulation, here, figures=("forces", "wakes"))


def test_plot_worker_raises_the_wake_process_error(result, tmp_path) -> None:
    """The wake is drawn in a process of its own: its failure is the run's error too."""
    import dataclasses

    from caudal.output.plotworker import PlotWorker

    sim = result.simulation
    bad = dataclasses.replace(sim, flow=dataclasses.replace(sim.flow, snapshots=("no wake",)))
    with PlotWorker(start=True) as worker, pytest.raises(RuntimeError, match="figures failed"):
        worker.write_plots(bad, tmp_path)
    assert (tmp_path / "forces.png").exists()  # the other figures were drawn meanwhile


class Broken:
    """A result the figures cannot be drawn from (but that can be sent to the child)."""

    case = None
    flow = None


def test_plot_worker_raises_the_childs_error(tmp_path) -> None:
    from caudal.output.plotworker import PlotWorker

    with PlotWorker(start=True) as worker, pytest.raises(RuntimeError, match="figures failed"):
        worker.write_plots(Broken(), tmp_path)


def test_plot_worker_is_not_started_where_matplotlib_is_loaded(result, tmp_path) -> None:
    from caudal.output.plotworker import PlotWorker

    worker = PlotWorker.for_run()  # this test process has imported matplotlib
    assert not worker.forked
    assert worker.write_plots(result.simulation, tmp_path)  # drawn in this process
    worker.close()


def test_plot_run_of_an_impulsive_start_draws_the_forces_only(tmp_path) -> None:
    res = caudal.run(kind="impulsive", chords=2, steps_per_chord=8)
    out = res.write(tmp_path / "run", plots=False)
    assert set(plot_run(out)) == {"forces.png"}


@pytest.mark.parametrize("argv", [
    ["map", "DIR", "--out", "OUT/x.tex"],  # issue 22: tracebacks
    ["map", "DIR", "--dpi", "0"],
    ["map", "DIR", "--dpi", "100000"],
    ["map", "DIR", "--dpi", "-5"],
    ["map", "DIR", "--out", "OUT/x.pgf"],  # needs LaTeX
    ["run", "DIR", "--dpi", "0"],
    ["run", "DIR", "--dpi", "100000"],
])
def test_bad_image_options_are_one_line_errors(argv, tmp_path, capsys) -> None:
    from caudal.cli import main

    argv = [a.replace("DIR", str(tmp_path)).replace("OUT", str(tmp_path)) for a in argv]
    try:
        code = main(["plot", *argv])
    except SystemExit as exc:  # argparse's usage errors (one line, status 2)
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("caudal: error: "), err
    assert "--out" in err[0] or "--dpi" in err[0]
    assert list(tmp_path.iterdir()) == []
