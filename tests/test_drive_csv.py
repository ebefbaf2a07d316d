"""``caudal spring`` CSV robustness: byte-order mark, line numbers, duplicate columns, ';' files,
extreme magnitudes and streaming of large files (issue 12)."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from caudal.cli import main
from caudal.drive import design_joint, read_joint_csv
from caudal.errors import InputError

PERIOD = 0.7


def signals(n: int = 201, cycles: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.linspace(0.0, cycles * PERIOD, n)
    w = 2 * np.pi / PERIOD
    return t, 0.05 * np.sin(w * t), 3.0 * np.cos(w * t + 0.2)


def csv_text(t, x, f, header: str = "t,x,f", sep: str = ",") -> str:
    rows = [sep.join(repr(float(v)) for v in row) for row in zip(t, x, f, strict=True)]
    return "\n".join([header.replace(",", sep), *rows]) + "\n"


def test_a_utf8_byte_order_mark_is_accepted(tmp_path: Path, capsys) -> None:
    t, x, f = signals()
    path = tmp_path / "excel.csv"
    path.write_bytes(b"\xef\xbb\xbf" + csv_text(t, x, f).encode())
    np.testing.assert_array_equal(read_joint_csv(path)[1], x)
    assert main(["spring", str(path)]) == 0


def test_line_numbers_count_comments_and_blank_lines(tmp_path: Path) -> None:
    t, x, f = signals()
    lines = csv_text(t, x, f).splitlines()
    lines[5] = "0.1,oops,2"  # the 6th line of the data block
    text = "# measured 2024\n\n" + "\n".join(lines[:3]) + "\n# a comment\n\n" + \
        "\n".join(lines[3:]) + "\n"
    path = tmp_path / "loads.csv"
    path.write_text(text)
    expected = text.splitlines().index("0.1,oops,2") + 1
    with pytest.raises(InputError, match=rf"line {expected}, column 'x': not a number: 'oops'"):
        read_joint_csv(path)
    # a time step backwards is reported on its own line too
    t2 = t.copy()
    t2[50] = t2[49]
    path.write_text("# header comment\n" + csv_text(t2, x, f))
    with pytest.raises(InputError, match=r"line 53, column t: time is not strictly increasing"):
        read_joint_csv(path)


def test_a_repeated_column_is_refused(tmp_path: Path) -> None:
    t, x, f = signals()
    path = tmp_path / "dup.csv"
    rows = [f"{a!r},{b!r},{b!r},{c!r}" for a, b, c in zip(t, x, f, strict=True)]
    path.write_text("\n".join(["t,x,x,f", *rows]) + "\n")
    with pytest.raises(InputError, match="column 'x' appears 2 times"):
        read_joint_csv(path)


def test_a_semicolon_separated_file_gets_a_hint(tmp_path: Path, capsys) -> None:
    t, x, f = signals()
    path = tmp_path / "semi.csv"
    path.write_text(csv_text(t, x, f, sep=";"))
    assert main(["spring", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "separated by ';'" in err[0]


def test_extreme_but_representable_scales_give_the_scaled_result() -> None:
    t, x, f = signals()
    base = design_joint(t, x, f)
    for sx, sf, st in ((1e28, 1e28, 1.0), (1.0, 1.0, 1e-28), (1e-25, 1e25, 1e25)):
        d = design_joint(t * st, x * sx, f * sf)
        # a compliance scales as x / f, a saved fraction not at all (Eqs. 28, 36)
        assert d.compliance_opt == pytest.approx(base.compliance_opt * sx / sf, rel=1e-9)
        assert d.scheme("constant").saved_fraction == pytest.approx(
            base.scheme("constant").saved_fraction, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize(("scale", "column"), [((1e300, 1.0, 1.0), "x"),
                                                ((1.0, 1.0, 1e300), "f"),
                                                ((1.0, 1e-300, 1.0), "t")])
def test_values_beyond_the_magnitude_limit_give_a_clear_error(tmp_path: Path, capsys,
                                                              scale, column: str) -> None:
    t, x, f = signals()
    sx, st, sf = scale
    path = tmp_path / "huge.csv"
    path.write_text(csv_text(t * st, x * sx, f * sf))
    assert main(["spring", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"column {column}" in err[0] and "in magnitude" in err[0]
    assert "Traceback" not in err[0]


def test_a_large_file_is_streamed(tmp_path: Path) -> None:
    n = 200_000
    t, x, f = signals(n + 1, cycles=20)
    path = tmp_path / "big.csv"
    with path.open("w") as fh:
        fh.write("t,x,f,comment\n")
        for a, b, c in zip(t.tolist(), x.tolist(), f.tolist(), strict=True):
            fh.write(f"{a!r},{b!r},{c!r},sample\n")
    size = path.stat().st_size
    tracemalloc.start()
    try:
        got = read_joint_csv(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    np.testing.assert_array_equal(got[2], f)
    assert peak < 3 * size, (peak, size)  # issue 12: 20x before

