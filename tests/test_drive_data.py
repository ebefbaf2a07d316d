"""Joint data in: CSV reading, validation and whole-cycle detection."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from caudal.drive import design_joint, detect_cycles, read_joint_csv, validate_joint_data
from caudal.errors import InputError

PERIOD = 0.7
OMEGA = 2 * np.pi / PERIOD


def write_csv(
    path: Path, t: np.ndarray, x: np.ndarray, f: np.ndarray, header: str = "t,x,f"
) -> Path:
    columns = {"t": t, "x": x, "f": f}
    names = header.split(",")
    rows = [
        ",".join(repr(float(columns[n][i])) if n in columns else "0" for n in names)
        for i in range(t.size)
    ]
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


def cycles(n_cycles: float, n: int = 100) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.linspace(0.0, n_cycles * PERIOD, int(n_cycles * n) + 1)
    return t, 0.05 * np.sin(OMEGA * t), 3.0 * np.cos(OMEGA * t + 0.2)


def test_round_trip_with_extra_columns_in_any_order(tmp_path: Path) -> None:
    t, x, f = cycles(2)
    path = write_csv(tmp_path / "loads.csv", t, x, f, header="f,comment,t,x")
    got = read_joint_csv(path)
    for a, b in zip(got, (t, x, f), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda t, x, f: (t, x, f, "t,x"), "missing column 'f'"),
        (lambda t, x, f: (t[::-1].copy(), x, f, "t,x,f"), "not strictly increasing"),
        (lambda t, x, f: (t, np.where(t > 0.3, np.nan, x), f, "t,x,f"), "column x: NaN"),
        (lambda t, x, f: (t, x, np.where(t > 0.3, np.inf, f), "t,x,f"), "column f: NaN or inf"),
        (lambda t, x, f: (t[:30], x[:30], f[:30], "t,x,f"), "less than one cycle"),
        (lambda t, x, f: (t[:150], x[:150], f[:150], "t,x,f"), "not whole cycles"),
        (lambda t, x, f: (t, 0 * x, f, "t,x,f"), "constant"),
        (lambda t, x, f: (t[:5], x[:5], f[:5], "t,x,f"), "at least 8"),
    ],
)
def test_malformed_files_name_the_problem(
    tmp_path: Path,
    mutate: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray, str]],
    message: str,
) -> None:
    t, x, f, header = mutate(*cycles(2))
    path = write_csv(tmp_path / "bad.csv", t, x, f, header=header)
    with pytest.raises(InputError, match=message):
        read_joint_csv(path)


def test_non_numeric_cell_and_empty_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,f\n0,0,1\n0.1,abc,2\n")
    with pytest.raises(InputError, match=r"line 3, column 'x': not a number"):
        read_joint_csv(bad)
    empty = tmp_path / "empty.csv"
    empty.write_text("# only a comment\n")
    with pytest.raises(InputError, match="empty"):
        read_joint_csv(empty)
    with pytest.raises(InputError, match="cannot read"):
        read_joint_csv(tmp_path / "missing.csv")


def test_cycles_detected_from_non_uniform_samples() -> None:
    rng = np.random.default_rng(5)
    t = np.sort(np.concatenate([[0.2, 0.2 + 3 * PERIOD], rng.uniform(0.2, 0.2 + 3 * PERIOD, 400)]))
    x = 0.05 * np.cos(OMEGA * t + 1.0) + 0.01 * np.cos(2 * OMEGA * t)
    t, x, _ = validate_joint_data(t, x, x)
    period, n = detect_cycles(t, x)
    assert n == 3
    assert period == pytest.approx(PERIOD, rel=1e-12)


def test_known_period_uses_the_last_whole_cycles() -> None:
    t = np.linspace(0.0, 3.4 * PERIOD, 341)  # a 0.4-cycle start-up is discarded
    x = 0.05 * np.cos(OMEGA * t)
    f = -0.8 * OMEGA**2 * x - 3.0 * OMEGA * 0.05 * np.sin(OMEGA * t)
    f = np.where(t < 0.4 * PERIOD, 10.0, f)  # garbage in the transient
    design = design_joint(t, x, f, period=PERIOD)
    assert design.cycles == 3 and design.period == PERIOD
    w2 = OMEGA**2
    assert design.compliance_opt == pytest.approx(0.8 * w2 / (0.64 * w2**2 + 9.0 * w2), rel=1e-4)
    with pytest.raises(InputError, match="less than one cycle"):
        design_joint(t, x, f, period=4 * PERIOD)


def test_design_rejects_bad_arrays() -> None:
    t, x, f = cycles(1)
    with pytest.raises(InputError, match="column f"):
        design_joint(t, x, f[:-1])
    with pytest.raises(InputError, match="no component at the motion frequency"):
        design_joint(t, x, np.cos(2 * OMEGA * t))
