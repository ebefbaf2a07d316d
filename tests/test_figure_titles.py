"""The figures' titles state each input once, with its unit: read back from the run figures of a
2-D run and of a fin, from a map's title and from the title of a case given by its frequency."""

from __future__ import annotations

import re
import types

import pytest

import caudal
from caudal.config.parse import case_from_dict
from caudal.plots.common import case_title
from caudal.plots.maps import _fixed_text

FAST = {"cycles": 3, "average_cycles": 1, "steps_per_cycle": 32}

UNITS = {"U": "m/s", "c": "m", "f": "Hz", "h0": "m", "theta0": "deg", "alpha0": "deg",
         "alpha": "deg", "phi": "deg", "span": "m", "t": "s", "h*": "", "St_TE": "", "t/c": "",
         "b*": "", "k": "N m/rad per m", "k_s": "N m/rad per m"}
"""The unit every stated input must carry (none for a pure number), from the case file's keys."""

PART = re.compile(r"(?P<symbol>[A-Za-z_*/0-9]+) = (?P<value>-?[0-9.e+-]+)"
                  r"(?: (?P<unit>[^,;()\n]+))?")


def stated(title: str) -> list[tuple[str, str]]:
    """``(symbol, unit)`` of every ``symbol = value unit`` a title states."""
    return [(m["symbol"], (m["unit"] or "").strip()) for m in PART.finditer(title)]


def check(title: str) -> dict[str, str]:
    parts = stated(title)
    symbols = [s for s, _ in parts]
    assert len(symbols) == len(set(symbols)), f"an input stated twice in {title!r}"
    for symbol, unit in parts:
        assert symbol in UNITS, f"{symbol!r} in {title!r} is not an input the test knows"
        assert unit == UNITS[symbol], f"{symbol} in {title!r}: unit {unit!r}"
    return dict(parts)


@pytest.fixture(scope="module")
def titles() -> dict[str, list[str]]:
    out = {}
    for kind, result in (("2d", caudal.run(**FAST)), ("fin", caudal.run(span=0.3, **FAST))):
        figures = [result.plot(k) for k in ("forces", "actuator_power", "wake")]
        out[kind] = [fig.get_suptitle() for fig in figures]
    return out


@pytest.mark.parametrize("kind", ["2d", "fin"])
def test_run_figure_titles_state_each_input_once_with_units(titles: dict, kind: str) -> None:
    for title in titles[kind]:
        parts = check(title)
        assert {"U", "c", "St_TE", "f", "h0", "theta0"} <= set(parts), title
        assert ("span" in parts) is (kind == "fin"), title
    assert "span = 0.3 m" in titles["fin"][0]


def test_a_case_given_by_its_frequency_states_it_once() -> None:
    case = case_from_dict({"motion": {"frequency": 1.0, "h0": 0.02},
                           "joints": {"yaw": {"mode": "free", "parallel_stiffness": 2.0}}})
    title = case_title(case)
    parts = check(title)
    assert parts["f"] == "Hz" and title.count("f = 1 Hz") == 1
    assert "theta0" not in parts and "yaw free (k = 2 N m/rad per m)" in title


def test_a_maps_title_states_the_fixed_inputs_with_units() -> None:
    dataset = types.SimpleNamespace(attrs={"fixed_case_toml": (
        "[motion]\nh_star = 0.75\nphase_deg = 90.0\n[fluid]\nspeed = 0.4\n"
        "[foil]\nchord = 0.1\nspan = 0.25\n")})
    text = _fixed_text(dataset, {"motion.st_te"})
    parts = check(text)
    assert parts == {"h*": "", "phi": "deg", "U": "m/s", "c": "m", "span": "m"}
