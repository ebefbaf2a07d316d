"""Hostile robot inputs (issue 29): drag tables that are not UTF-8 text, a byte-order mark,
inline tables of scalars; each either read as meant or refused in one line naming the key."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
import tomli_w

from caudal.cli import main
from caudal.config.parse import case_from_dict
from caudal.config.robot import read_drag_table
from caudal.errors import CaseError

TABLE = "speed [m/s],drag [N]\n0.1,0.002\n0.5,0.05\n1.0,0.2\n"
PNG = bytes.fromhex("89504e470d0a1a0a0000000d49484452") + bytes(range(256))


def _case(drag_table: object) -> dict[str, object]:
    return {"foil": {"span": 0.15},
            "motion": {"frequency": 1.5, "theta0_deg": 15.0, "h0": 0.01},
            "robot": {"drag_table": drag_table}}


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig"])
def test_a_utf8_table_is_read_with_or_without_a_byte_order_mark(tmp_path: Path,
                                                                encoding: str) -> None:
    """A spreadsheet's "CSV UTF-8" starts with a byte-order mark: the same numbers as plain
    UTF-8 (it was a column named '\\ufeffspeed [m/s]')."""
    path = tmp_path / "drag.csv"
    path.write_text("# measured in the tank\n" + TABLE, encoding=encoding)
    assert read_drag_table(path) == {"speed": [0.1, 0.5, 1.0], "drag": [0.002, 0.05, 0.2]}


def _xlsx(path: Path) -> None:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("[Content_Types].xml", "<Types/>")
        z.writestr("xl/worksheets/sheet1.xml", "<worksheet/>")


@pytest.mark.parametrize("write", [
    lambda p: p.write_text(TABLE, encoding="utf-16"),
    lambda p: p.write_bytes(b"# mesur\xe9 \xe0 1 m/s\n" + TABLE.encode()),  # latin-1 comment
    _xlsx,
    lambda p: p.write_bytes(PNG),
    lambda p: p.write_bytes(bytes([0, 255, 13, 10] * 64)),
], ids=["utf-16", "latin-1", "xlsx", "png", "bytes"])
def test_a_table_that_is_not_utf8_text_exits_2_naming_the_key(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], write: object) -> None:
    path = tmp_path / "drag.csv"
    write(path)  # type: ignore[operator]
    (tmp_path / "case.toml").write_text(tomli_w.dumps(_case("drag.csv")))
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("caudal: error: robot.drag_table: ") and err.count("\n") == 1
    assert "Traceback" not in err and not (tmp_path / "out").exists()


@pytest.mark.parametrize(("table", "key"), [
    ({"speed": 1.0, "drag": 0.14}, "robot.drag_table.speed"),
    ({"speed": [0.5, 1.0], "drag": None}, "robot.drag_table.drag"),
    ({"speed": "0.5, 1.0", "drag": [0.1, 0.2]}, "robot.drag_table.speed"),
    ({"speed": [0.5, None], "drag": [0.1, 0.2]}, "robot.drag_table.speed"),
    (None, "robot.drag_table"),
])
def test_an_inline_table_of_scalars_is_refused_naming_the_key(table: object, key: str) -> None:
    with pytest.raises(CaseError) as info:
        case_from_dict(_case(table))
    assert info.value.key == key


def test_the_api_reads_a_relative_drag_table_next_to_the_case_file(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """caudal.run("sub/case.toml") reads sub/drag.csv, as caudal run does (it read ./drag.csv,
    relative to the working directory)."""
    from caudal.api import make_case
    from caudal.config.load import load_case

    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "drag.csv").write_text(TABLE)
    (tmp_path / "drag.csv").write_text("speed,drag\n0,0\n9,9\n")  # the wrong one
    (tmp_path / "sub" / "case.toml").write_text(tomli_w.dumps(_case("drag.csv")))
    monkeypatch.chdir(tmp_path)
    case = make_case("sub/case.toml")
    assert case.robot is not None and case.robot.drag_speed == (0.1, 0.5, 1.0)
    assert case == load_case(tmp_path / "sub" / "case.toml")


def test_the_api_takes_robot_keys_by_name_and_refuses_an_ambiguous_one() -> None:
    """robot={...} and drag_area=... are the robot's keys (they were unknown); mass is a key of
    foil and of robot: refused, naming both (it silently set foil.mass)."""
    from caudal.api import make_case

    base = _case(None) | {"robot": {"drag_area": 1e-3}}
    case = make_case(base, robot={"mass": 0.3, "battery_capacity": 10.0}, drag_area=2e-3)
    assert case.robot is not None
    assert (case.robot.mass, case.robot.battery_capacity, case.robot.drag_area) == (
        0.3, 10.0, 2e-3)
    with pytest.raises(CaseError) as info:
        make_case(base, mass=0.3)
    assert info.value.key == "mass" and "foil.mass or robot.mass" in info.value.message
    assert make_case(base, **{"robot.mass": 0.3}).robot.mass == 0.3  # type: ignore[union-attr]


@pytest.mark.parametrize("self_propelled", [False, True])
def test_a_speed_outside_the_drag_table_exits_2_before_any_run(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
        self_propelled: bool) -> None:
    """Issue 29 (low): fluid.speed (or a self-propelled robot's first guess) outside the drag
    table was exit 3 after a run; now exit 2 naming fluid.speed, and no flow is computed."""
    import caudal.simulation.run as run_module

    def no_flow(*args: object, **kwargs: object) -> None:
        raise AssertionError("a flow was computed")

    monkeypatch.setattr(run_module, "_flow_of", no_flow)
    data = _case({"speed": [0.1, 0.5], "drag": [0.002, 0.05]}) | {"fluid": {"speed": 1.0}}
    data["robot"] = {**data["robot"], "self_propelled": self_propelled}  # type: ignore[dict-item]
    (tmp_path / "case.toml").write_text(tomli_w.dumps(data))
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("caudal: error: fluid.speed: 1 m/s is outside robot.drag_table")


def test_span_control_with_strips_is_refused() -> None:
    """span_control places the lifting line's 3-D correction; strips have none (it was
    silently ignored)."""
    data = {"foil": {"span": 0.15},
            "physics": {"finite_span": "strip", "span_control": "three_quarter"}}
    with pytest.raises(CaseError) as info:
        case_from_dict(data)
    assert info.value.key == "physics.span_control"
    case_from_dict({"foil": {"span": 0.15}, "physics": {"finite_span": "strip"}})


def test_a_fin_too_short_for_the_lifting_line_says_what_limits_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 29 (low): AR 0.05 ended in exit 3 "use a smaller time step" even at 256 steps per
    cycle. The residual does not move with the step (64 and 128 steps per cycle within 10 %),
    and the message says the aspect ratio is the limit."""
    errors = []
    for steps in (64, 128):
        code = main(["run", "--set", "foil.span=0.005", "--set", "numerics.cycles=3",
                     "--set", f"numerics.steps_per_cycle={steps}", "--out",
                     str(tmp_path / f"r{steps}"), "--no-progress"])
        err = capsys.readouterr().err
        assert code == 3 and err.count("\n") == 1
        assert "at aspect ratio 0.05 the lifting line itself is the limit" in err
        errors.append(float(err.split("power_balance = ")[1].split()[0]))
    assert errors[1] == pytest.approx(errors[0], rel=0.1)
