"""caudal compare on three run folders: the differing inputs named, the table written."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

import caudal
from caudal.cli import main

FAST = {"cycles": 3, "average_cycles": 1, "steps_per_cycle": 32}


def test_compare_three_run_folders(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folders = []
    for i, st in enumerate((0.2, 0.3, 0.3)):
        extra = {"span": 0.3} if i == 2 else {}
        folders.append(caudal.run(st_te=st, **FAST, **extra).write(tmp_path / f"r{i}",
                                                                   plots=False))
    code = main(["compare", *map(str, folders), "--csv", str(tmp_path / "c.csv")])
    assert code == 0
    with (tmp_path / "c.csv").open() as fh:
        rows = {r[0]: r[1:] for r in csv.reader(fh)}
    assert rows["input motion.st_te"] == ["0.2", "0.3", "0.3"]
    assert "input foil.span" in rows and "input motion.frequency" not in rows
    assert rows["thrust"][0].endswith(" N/m") and rows["thrust"][2].endswith(" N")
    assert "input numerics.cycles" not in rows
    assert "thrust" in capsys.readouterr().out
