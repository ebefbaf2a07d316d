"""What caudal design reports (issue 28 item 3, issue 25 items 5-6): progress with a total and
the time left, design.png, the top candidates confirmed at full numerics with the best confirmed
one chosen, the optimum's flatness, the best design of each choice of a categorical variable,
and every failed evaluation counted and listed with its reason."""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path
from typing import Any

import pytest

from caudal.cli import main
from caudal.design.findings import FLAT_WITHIN

DESIGN = """\
[base]
numerics = {steps_per_cycle = 32, cycles = 4, average_cycles = 1}

[variables]
"motion.st_te" = [0.15, 0.45]
"foil.profile" = ["joukowski", "naca"]     # a categorical over a 2-D key
"foil.thickness" = {choices = [0.12, 0.3]}  # 0.3 is refused with the NACA profile: it fails

[objectives]
maximize = "efficiency"

[search]
trials = 8
batch = 4
seed = 2
polish = false
numerics = {steps_per_cycle = 24}
"""


@pytest.fixture(scope="module")
def designed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, str]:
    folder = tmp_path_factory.mktemp("design")
    (folder / "d.toml").write_text(DESIGN)
    out, err = io.StringIO(), io.StringIO()
    import contextlib

    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["design", str(folder / "d.toml"), "--out", str(folder / "out"),
                     "--jobs", "1"])
    assert code == 0, err.getvalue()
    return folder / "out", out.getvalue(), err.getvalue()


def _rows(out: Path) -> list[dict[str, Any]]:
    with (out / "evaluations.csv").open() as fh:
        return list(csv.DictReader(fh))


def test_progress_has_the_total_and_the_time_left(designed: tuple[Path, str, str]) -> None:
    _, _, err = designed
    lines = [line for line in err.splitlines() if line.strip().startswith("search")]
    assert len(lines) == 8
    assert [re.search(r"search (\d+)/8", line).group(1) for line in lines] == \
        [str(i) for i in range(1, 9)]
    assert "s left" in lines[0] and "s left" not in lines[-1]


def test_every_failure_is_counted_listed_and_a_dead_choice_named(
        designed: tuple[Path, str, str]) -> None:
    out, printed, _ = designed
    rows = _rows(out)
    failed = [r for r in rows if r["status"] != "ok"]
    forced = [r for r in rows if r["foil.profile"] == "naca" and r["foil.thickness"] == "0.3"]
    assert forced and all(r in failed for r in forced)  # the refused combination failed
    text = (out / "design.md").read_text()
    head = f"{len(failed)} of {len(rows)} evaluations failed"
    assert head in text and head in printed
    for r in failed:
        assert r["error"] and r["error"] in text and r["error"] in printed
    table = text.split("## The best design of each choice of foil.thickness", 1)[1]
    table = table.split("\n## ", 1)[0]
    thick = [r for r in rows if r["foil.thickness"] == "0.3"]
    if all(r["status"] != "ok" for r in thick):
        assert re.search(r"\| 0\.5 \| NONE SUCCEEDED \|", table), table
    assert "## The best design of each choice of foil.profile" in text


def test_the_best_confirmed_candidate_is_chosen(designed: tuple[Path, str, str]) -> None:
    out, _, _ = designed
    text = (out / "design.md").read_text()
    section = text.split("## The candidates at full numerics", 1)[1].split("\n## ", 1)[0]
    rows = [line.split("|")[1:-1] for line in section.splitlines()
            if line.startswith("|") and not line.startswith("|---")][1:]
    assert len(rows) >= 2
    full = [float(r[-2].split()[0]) for r in rows]
    chosen = [i for i, r in enumerate(rows) if "chosen" in r[-1]]
    assert chosen == [full.index(max(full))]
    import json

    summary = json.loads((out / "best" / "summary.json").read_text())
    assert summary["efficiency"] == pytest.approx(max(full), rel=1e-3)


def test_flatness_spans_the_evaluations_within_one_percent(
        designed: tuple[Path, str, str]) -> None:
    out, _, _ = designed
    rows = [r for r in _rows(out) if r["feasible"] == "True"]
    top = max(float(r["efficiency"]) for r in rows)
    band = [r for r in rows if float(r["efficiency"]) >= top * (1 - FLAT_WITHIN)]
    text = (out / "design.md").read_text()
    section = text.split("## How flat the optimum is", 1)[1].split("\n## ", 1)[0]
    assert f"{len(band)} feasible evaluation(s)" in section
    line = next(x for x in section.splitlines() if x.startswith("| motion.st_te"))
    low, high = (float(c) for c in line.split("|")[2:4])
    values = [float(r["motion.st_te"]) for r in band]
    assert low == pytest.approx(min(values), rel=1e-3)
    assert high == pytest.approx(max(values), rel=1e-3)


def test_the_figure_is_drawn(designed: tuple[Path, str, str]) -> None:
    out, _, _ = designed
    assert (out / "design.png").stat().st_size > 10_000
