"""One rule for units: a fin's loads, powers and energies are the whole fin's everywhere they are
shown (API, summary.json, timeseries.csv/.nc, figures, printout); a 2-D run's per metre of span.

Each unit shown is classified by what it measures (force, moment, power, energy, stiffness) and
whether it is per metre of span; the rule is checked on the classification, and the values
against a second route (the whole fin's thrust is the per-metre figure times the span).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5netcdf
import pytest

import caudal
from caudal.output.printout import run_lines
from caudal.output.runfolder import plot_run
from caudal.quantities import whole_fin_of

FAST = {"cycles": 3, "average_cycles": 1, "steps_per_cycle": 32}

WHOLE = {"N": "force", "N m": "moment", "W": "power", "J": "energy", "m/N": "compliance",
         "rad/(N m)": "compliance", "N m/rad": "stiffness"}
PER_METRE = {"N/m": "force", "N m/m": "moment", "W/m": "power", "J/m": "energy",
             "(N/m)/m": "stiffness", "(N m/m)/rad": "stiffness", "m/(N/m)": "compliance",
             "rad/(N m/m)": "compliance"}
WHOLE_STIFFNESS = "N/m"
"""A whole fin's lateral stiffness, which reads as a force per metre: told apart by its name."""

STATED_PER_METRE = ("thrust_per_span", "power_per_span", "span_X", "span_Y", "span_M",
                    "energy_per_metre")
"""Names whose values are per metre in every run: the fin's figures per metre of span, the
strips' loads and energy per metre travelled. The spring designs (lateral.*, rotational.*,
cycle.csv) are the whole fin's in a fin's run, as its note states."""


OF_THE_DRIVE = ("electrical", "best.energy", "best.power", "P_bl", "P_br", "battery",
                "body_drag", "self_propulsion")
"""Names of a motor's battery energy (for the span the motor carries, ``[drive.*] span``), the
battery and the body: whole in a 2-D run too."""


def _of_the_drive(name: str) -> bool:
    return any(part in name for part in OF_THE_DRIVE)


def _stated_per_metre(name: str) -> bool:
    return any(part in name for part in STATED_PER_METRE)


def _basis(name: str, unit: str) -> str | None:
    """"whole", "per metre" or None (neither: a unit that is not a load, power, energy,
    compliance or stiffness)."""
    if unit == WHOLE_STIFFNESS and "stiffness" in name:
        return "whole"
    return "whole" if unit in WHOLE else "per metre" if unit in PER_METRE else None


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[caudal.Result, Path]]:
    """The paper's 2-D section, and the example robot's fin with its motors and battery."""
    out = {}
    for kind, result in (("2d", caudal.run(**FAST)),
                         ("fin", caudal.run("examples/robot.toml", **FAST,
                                               **{"robot.self_propelled": False}))):
        folder = result.write(tmp_path_factory.mktemp(kind) / "run", plots=False)
        out[kind] = (result, folder)
    return out


def _shown_units(result: caudal.Result, folder: Path) -> dict[str, str]:
    """Every (place: name) -> unit shown for one run."""
    shown: dict[str, str] = {}
    for name in ("thrust", "power", "Y_mean", "M_mean", "Y1_amplitude", "M1_amplitude"):
        shown[f"api: {name}"] = getattr(result, name).unit
    for name in ("battery_power", "energy_per_metre", "body_drag"):
        value = getattr(result, name)
        assert (value is not None) is result.whole_fin, name  # only the robot has a battery
        if value is not None:
            shown[f"api: {name}"] = value.unit
    for name, var in result.timeseries.data_vars.items():
        shown[f"api timeseries: {name}"] = var.attrs["units"]
    units = json.loads((folder / "summary.json").read_text())["units"]
    for file, table in units.items():
        for name, unit in table.items():
            shown[f"{file}: {name}"] = unit
    header = (folder / "timeseries.csv").read_text().splitlines()[0].split(",")
    for cell in header:
        name, _, unit = cell.partition(" [")
        shown[f"timeseries.csv header: {name}"] = unit.removesuffix("]")
    with h5netcdf.File(folder / "timeseries.nc", "r") as nc:
        for name, var in nc.variables.items():
            shown[f"timeseries.nc: {name}"] = var.attrs["units"]
    for source, fig in (("api figure", result.plot("forces")),
                        ("redrawn figure", plot_run(folder)["forces.png"])):
        for i, ax in enumerate(fig.axes[:2]):
            shown[f"{source}: forces axis {i}"] = ax.get_ylabel().rpartition("[")[2][:-1]
    return shown


def _printed_units(summary: dict) -> list[str]:
    """The unit after every number of the printout's fin line."""
    line = run_lines(summary)[0]
    words = line.replace(",", " ").replace("(", " ").replace(")", " ").split()
    out = []
    for i, word in enumerate(words[:-1]):
        try:
            float(word)
        except ValueError:
            continue
        unit = words[i + 1]
        if unit == "N" and i + 2 < len(words) and words[i + 2] in ("m", "m/m"):
            unit = f"N {words[i + 2]}"
        out.append(unit)
    return out


@pytest.mark.parametrize("kind", ["2d", "fin"])
def test_every_unit_shown_follows_the_result(runs: dict, kind: str) -> None:
    result, folder = runs[kind]
    whole = kind == "fin"
    assert result.whole_fin is whole
    summary = result.summary()
    assert whole_fin_of(summary) is whole
    shown = _shown_units(result, folder)
    kinds = {"whole": 0, "per metre": 0}
    design = {"whole": 0, "per metre": 0}
    for place, unit in shown.items():
        name = place.partition(": ")[2]
        basis = _basis(name, unit)
        if basis is None:
            continue
        kinds[basis] += 1
        if name.startswith(("lateral", "rotational")):
            design[basis] += 1
        if basis == "whole":
            assert whole or _of_the_drive(name), \
                f"2-D run shows {place} in {unit!r}, a whole fin's unit"
        elif whole and not _stated_per_metre(name):
            pytest.fail(f"fin run shows {place} in {unit!r}, per metre of span")
    assert kinds["whole" if whole else "per metre"] > 20, kinds  # the walk found them
    # the spring designs (summary.json, cycle.csv) among them, stiffnesses and compliances too
    assert design["whole" if whole else "per metre"] > 50, design
    stiffness = shown["summary.json: lateral.parallel.stiffness"]
    assert stiffness == ("N/m" if whole else "(N/m)/m")
    assert shown["summary.json: rotational.compliance_opt"] == (
        "rad/(N m)" if whole else "rad/(N m/m)")
    printed = [u for u in _printed_units(summary) if u in WHOLE or u in PER_METRE]
    assert printed, run_lines(summary)
    per_metre_printed = [u for u in printed if u in PER_METRE]
    if whole:  # the whole fin's figures, then the same per metre of span
        assert [u for u in printed if u in WHOLE] == ["N", "W"]
        assert per_metre_printed == ["N/m", "W/m"]
    else:
        assert per_metre_printed == printed == ["N/m", "W/m"]


def test_the_whole_fins_values_are_the_per_metre_ones_times_the_span(runs: dict) -> None:
    result, _ = runs["fin"]
    s = result.summary()
    span = s["span"]["span"]
    assert math.isclose(float(result.thrust), s["thrust_per_span"] * span, rel_tol=1e-12)
    # the battery's sway power is the whole fin's (J per cycle / period), the whole fin's
    # spring and drive design's (tests/test_fin_springs.py: the same as the per-metre design
    # of the load per metre)
    design = result.lateral
    assert design is not None and design.electrical is not None
    best = design.electrical[design.best.scheme].energy
    assert result.sway_battery_power is not None
    assert math.isclose(float(result.sway_battery_power), best.energy / design.period,
                        rel_tol=1e-9)


def test_robot_outputs_are_typed_attributes(runs: dict) -> None:
    result, _ = runs["fin"]
    battery = result.summary()["battery"]
    assert result.range is not None and result.range.unit == "km"
    assert result.endurance is not None and result.endurance.unit == "h"
    # independent: range = endurance x speed
    assert math.isclose(float(result.range), float(result.endurance) * 3.6 * float(result.speed),
                        rel_tol=1e-9)
    assert float(result.battery_power) == battery["power"]
    assert result.speed.unit == "m/s"
    plain = caudal.run(cycles=3, average_cycles=1, steps_per_cycle=32)
    assert plain.range is None and plain.battery_power is None  # no battery: no range


@pytest.mark.parametrize(("span", "noted"), [(0.2, True), (0.4, False)])
def test_a_fin_below_aspect_ratio_3_is_noted_with_the_bracket(span: float, noted: bool) -> None:
    """AR 2 (span 0.2 m, chord 0.1 m) gets the note naming the lower estimate; AR 4 does not."""
    result = caudal.run(span=span, **FAST)
    text = " ".join(result.notes)
    assert result.summary()["aspect_ratio"] == pytest.approx(span / 0.1)
    assert ('span_control = "three_quarter" gives the lower one' in text) is noted
