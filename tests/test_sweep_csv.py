"""``sweep.csv`` carries its units like ``timeseries.csv``: every header cell but the three text
columns is ``name [unit]`` with the registry's unit (a fin's loads the whole fin's), and the one
reader (:func:`caudal.sweep.read_sweep_csv`) gives back the table's values."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from caudal.errors import InputError
from caudal.output.columns import header_cell, read_csv_cells, split_header_cell
from caudal.quantities import unit
from caudal.sweep import SweepTable, parse_sweep, read_sweep_csv, run_sweep
from caudal.sweep.table import TEXT_COLUMNS

COARSE = {"numerics": {"cycles": 2, "steps_per_cycle": 24, "average_cycles": 1}}


@pytest.fixture(scope="module")
def tables(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[SweepTable, Path]]:
    """A 2-D sweep over St_TE and a fin's (a span of 0.3 m) over the pitch amplitude."""
    out = {}
    for kind, base, axes in (
            ("2d", COARSE, {"motion.st_te": [0.2, 0.3]}),
            ("fin", {**COARSE, "foil": {"span": 0.3}}, {"motion.alpha0_deg": [10.0, 15.0]})):
        folder = tmp_path_factory.mktemp(kind) / "sweep"
        out[kind] = (run_sweep(parse_sweep({"base": base, "axes": axes}), folder, jobs=1),
                     folder)
    return out


@pytest.mark.parametrize("kind", ["2d", "fin"])
def test_every_header_has_the_registrys_unit(tables: dict, kind: str) -> None:
    table, folder = tables[kind]
    header = (folder / "sweep.csv").read_text().splitlines()[0].split(",")
    whole = kind == "fin"
    assert table.whole_fin() is whole
    axis = "motion.st_te" if kind == "2d" else "motion.alpha0_deg"
    for name, cell_unit in map(split_header_cell, header):
        if name in TEXT_COLUMNS:
            assert cell_unit == "", f"text column {name} has a unit"
        elif name == axis:
            assert cell_unit == ("1" if kind == "2d" else "deg")
        else:
            assert cell_unit, f"{name} has no unit in sweep.csv"
            assert cell_unit == unit(name, whole), name
    names = [split_header_cell(c)[0] for c in header]
    assert set(TEXT_COLUMNS) <= set(names) and "thrust" in names
    expected = "N" if whole else "N/m"  # the whole fin's newtons, or per metre of span
    assert f"thrust [{expected}]" in header


@pytest.mark.parametrize("kind", ["2d", "fin"])
def test_sweep_csv_reads_back_to_the_tables_values(tables: dict, kind: str) -> None:
    table, folder = tables[kind]
    columns = read_sweep_csv(folder / "sweep.csv")
    assert columns["status"] == (["ok", "ok"], "")
    assert columns["case_key"][0] == [r.key for r in table.records]
    for name in table.metric_names():
        values, cell_unit = columns[name]
        assert cell_unit == table.units()[name]
        for got, row in zip(values, table.flat(), strict=True):
            want = row.get(name)
            if isinstance(want, float) and math.isnan(want):
                assert isinstance(got, float) and math.isnan(got)
            else:
                assert got == want, name
    for dim in table.dims:
        for key, column in zip(dim.keys, dim.values, strict=True):
            assert columns[key][0] == [float(v) for v in column]


def test_header_cells_and_a_ragged_file(tmp_path: Path) -> None:
    assert header_cell("thrust", "N") == "thrust [N]" and header_cell("status", "") == "status"
    assert split_header_cell("lateral_stiffness [(N/m)/m]") == ("lateral_stiffness", "(N/m)/m")
    assert split_header_cell("status") == ("status", "")
    path = tmp_path / "t.csv"
    path.write_text('a [m],error\n1.0,"x, y"\n')
    assert read_csv_cells(path) == {"a": (["1.0"], "m"), "error": (["x, y"], "")}
    path.write_text("a [m],b [s]\n1.0\n")
    with pytest.raises(InputError, match="line 2 has 1 cells"):
        read_sweep_csv(path)
    with pytest.raises(InputError, match="cannot read"):
        read_sweep_csv(tmp_path / "none.csv")
