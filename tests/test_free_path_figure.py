"""body_path.png: a free-swimming robot's path and heading over its last cycle, drawn from the
time series (caudal.plots.body), written by caudal run beside the other figures."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.output.columns import read_csv_columns
from caudal.plots.body import body_cycle, plot_body_path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_free_swim_case import _case  # noqa: E402

PERIOD = 0.25


def _series(n_cycles: int = 3, spc: int = 40) -> dict[str, np.ndarray]:
    """A body advancing at 1.2 m/s with a 2 mm figure of eight around its mean path and a
    0.01 rad heading oscillation (a closed form the figure must draw back)."""
    t = PERIOD * np.arange(n_cycles * spc + 1) / spc
    w = 2 * math.pi / PERIOD
    return {"t": t, "body_x": 1.2 * t + 0.002 * np.sin(2 * w * t),
            "body_y": 0.002 * np.sin(w * t), "body_heading": 0.01 * np.cos(w * t)}


def test_the_cycle_is_the_last_one_in_the_frame_moving_at_its_mean_speed() -> None:
    series = _series()
    cyc = body_cycle({k: (v, "") for k, v in series.items()}, PERIOD)
    tw = cyc.time
    assert tw[0] == pytest.approx(2 * PERIOD) and tw[-1] == pytest.approx(3 * PERIOD)
    w = 2 * math.pi / PERIOD
    assert cyc.speed == pytest.approx(1.2, rel=1e-12)
    np.testing.assert_allclose(cyc.forward, 0.002 * np.sin(2 * w * tw), atol=1e-15)
    np.testing.assert_allclose(cyc.lateral, 0.002 * np.sin(w * tw), atol=1e-15)
    np.testing.assert_allclose(cyc.heading, 0.01 * np.cos(w * tw), atol=1e-15)


def test_the_figure_draws_the_columns_with_the_registry_s_units() -> None:
    series = _series()
    fig = plot_body_path(series, PERIOD, "a title")
    path, heading = fig.axes[:2]
    cyc = body_cycle(series, PERIOD)
    x, y = path.lines[0].get_data()
    np.testing.assert_array_equal(x, cyc.forward)
    np.testing.assert_array_equal(y, cyc.lateral)
    np.testing.assert_array_equal(heading.lines[0].get_ydata(), series["body_heading"][-41:])
    assert "[m]" in path.get_xlabel() and "[m]" in path.get_ylabel()
    assert "[rad]" in heading.get_ylabel() and "1.2 m/s" in path.get_xlabel()
    assert "a title" in fig._suptitle.get_text()  # type: ignore[union-attr]


def test_a_clamped_run_has_no_body_to_draw() -> None:
    with pytest.raises(ValueError, match="body_x"):
        body_cycle({"t": np.arange(5.0)}, 1.0)
    with pytest.raises(ValueError, match="less than the period"):
        body_cycle(_series(1, 8) | {"t": np.linspace(0, 0.1, 9)}, PERIOD)


@pytest.mark.slow
def test_caudal_run_writes_the_path_figure_from_its_timeseries(tmp_path: Path) -> None:
    """The run folder of a free swimmer holds body_path.png; the figure drawn again from the
    folder's timeseries.csv plots exactly its body_* columns' last cycle, and that cycle is the
    free march's: its forward advance over the period is the summary's mean speed."""
    from caudal.output.runfolder import plot_run, write_run
    from caudal.simulation import simulate

    result = simulate(case_from_dict(_case()))
    folder = write_run(result, tmp_path / "run")
    assert (folder / "body_path.png").stat().st_size > 10_000
    series = read_csv_columns(folder / "timeseries.csv")
    fig = plot_run(folder)["body_path.png"]
    cyc = body_cycle(series, 1 / 15.0)
    x, y = fig.axes[0].lines[0].get_data()
    np.testing.assert_array_equal(x, cyc.forward)
    np.testing.assert_array_equal(y, cyc.lateral)
    table = result.summary()["free_swimming"]
    assert cyc.speed == pytest.approx(table["mean_speed"], rel=2e-3)
    amplitude = 0.5 * float(np.ptp(cyc.lateral))
    assert amplitude == pytest.approx(table["sway_recoil"], rel=0.1)
