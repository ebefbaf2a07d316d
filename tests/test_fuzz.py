"""Fuzzing the inputs (hypothesis): case files, ``--set`` values and load CSVs.

Every input gives either success or exit 2 with one line ``caudal: error: ...`` and nothing
written; never a traceback (issue 12). To stay fast, the case fuzzing stops at the point where
the simulation would start (the run itself is exercised by a few cheap cases at the end). Issue
22 adds the joints and drive tables, sections that are no table, a byte-order mark, fast and
wide motions in the cheap runs (whose efficiency must lie in [0, 1]) and the issue's own inputs.
Issue 29 adds the robot section, drag tables in several encodings, design files, and cheap robot
runs whose battery table must hold only what means something.
"""

from __future__ import annotations

import math
import string
import tempfile
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import caudal.simulation
from caudal.cli import main
from caudal.config.joints import JOINT_SCHEMA
from caudal.config.load import load_case
from caudal.config.motors import MOTOR_KEYS
from caudal.config.robot import ROBOT_KEYS
from caudal.config.schema import SCHEMA
from caudal.errors import CaseError, CaudalError
from caudal.simulation import simulate

FUZZ = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])
CHEAP = {"cycles": 2, "steps_per_cycle": 20, "average_cycles": 1}
RESOLVED = {"cycles": 3, "steps_per_cycle": 64, "average_cycles": 1}
"""Numerics at which the symmetry and periodicity checks apply (three cycles or more)."""


class Reached(Exception):
    """Validation passed: the simulation would start here."""


@pytest.fixture
def stop_before_simulation(monkeypatch):
    def simulate(case, progress=None, force=False):
        raise Reached

    monkeypatch.setattr(caudal.simulation, "simulate", simulate)


KEYS = [f"{section}.{name}" for section, keys in SCHEMA.items() for name in keys]
TABLE_KEYS = ([f"joints.{joint}.{name}" for joint, keys in JOINT_SCHEMA.items() for name in keys]
              + [f"drive.{joint}.{name}" for joint in ("sway", "yaw") for name in MOTOR_KEYS])
"""The keys of the tables of tables (issue 22: joints and drive)."""
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-10**30, max_value=10**30),
    st.sampled_from([0, 1, -1, 0.5, 1e-12, 1e12, 1e300, -1e300, 89.999, 1e9, 20, 2]),
)
TEXT = st.text(alphabet=string.printable, max_size=12)
VALUES = st.one_of(NUMBERS, st.booleans(), TEXT, st.lists(st.integers(), max_size=2),
                   st.sampled_from(["harmonic", "impulsive", "free", "prescribed", "naca",
                                    "optimal"]))


def assert_clean_refusal(code: int, err: str, folder: Path) -> None:
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("caudal: error: "), err
    assert "Traceback" not in err
    assert not any(folder.iterdir()), list(folder.iterdir())


def run_cli(capsys, argv: list[str], folder: Path) -> None:
    try:
        code = main(argv)
    except Reached:
        assert not any(folder.iterdir())
        return
    assert_clean_refusal(code, capsys.readouterr().err, folder)


def _nest(table: dict, dotted: str, value: object) -> None:
    """Set ``a.b.c = value`` in nested tables, leaving a scalar met on the way in place."""
    *path, name = dotted.split(".")
    for part in path:
        inner = table.setdefault(part, {})
        if not isinstance(inner, dict):
            return
        table = inner
    table[name] = value


@FUZZ
@given(st.dictionaries(st.sampled_from(KEYS + TABLE_KEYS + ["fluid.colour", "wing.span",
                                                             "joints.heave.mode",
                                                             "drive.tail.span"]),
                       VALUES, max_size=5),
       st.dictionaries(st.sampled_from(["motion", "foil", "joints", "drive", "numerics"]),
                       st.one_of(NUMBERS, TEXT), max_size=1),  # a section that is no table
       st.booleans())
def test_fuzzed_case_files(capsys, stop_before_simulation, entries, scalars, bom) -> None:
    table: dict = dict(scalars)
    for dotted, value in entries.items():
        if isinstance(value, float) and not math.isfinite(value):
            value = str(value)  # TOML writers refuse nan/inf as Python floats: the text form
        _nest(table, dotted, value)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = folder / "case.toml"
        path.write_text(tomli_w.dumps(table), encoding="utf-8-sig" if bom else "utf-8")
        out = folder / "out"
        out.mkdir()
        run_cli(capsys, ["run", str(path), "--out", str(out / "run"), "--no-progress"], out)


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(KEYS + ["numerics", "x.y", ""]),
                          st.one_of(TEXT, NUMBERS.map(repr))), max_size=4))
def test_fuzzed_set_values(capsys, stop_before_simulation, items) -> None:
    argv = ["run", "--no-progress"]
    for key, text in items:
        argv += ["--set", f"{key}={text}"]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        run_cli(capsys, [*argv, "--out", str(out / "run")], out)


def csv_cell() -> st.SearchStrategy[str]:
    return st.one_of(NUMBERS.map(repr), TEXT, st.just(""), st.just("nan"))


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(header=st.lists(st.sampled_from(["t", "x", "f", "y", "t;x;f", "\ufefft", "", "t [s]",
                                        "x [rad]", "f [N m/m]", "x [mm]", "h", "F_a",
                                        "theta [rad]", "M_a [N m/m]", "t [ms]"]),
                       min_size=1, max_size=4),
       rows=st.lists(st.lists(csv_cell(), min_size=0, max_size=4), max_size=12),
       wave=st.booleans())
def test_fuzzed_load_csv(capsys, header, rows, wave) -> None:
    lines = [",".join(header)]
    if wave:  # a plausible signal, so that some files get through to the design
        lines += [f"{k / 10!r},{math.sin(k * math.pi / 5)!r},{math.cos(k * math.pi / 5)!r}"
                  for k in range(21)]
    lines += [",".join(r) for r in rows]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "loads.csv"
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        code = main(["spring", str(path), "--json"])
        captured = capsys.readouterr()
        if code != 0:
            lines_err = captured.err.strip().splitlines()
            assert code == 2 and len(lines_err) == 1, captured.err
            assert lines_err[0].startswith("caudal: error: ")
        assert sorted(p.name for p in Path(tmp).iterdir()) == ["loads.csv"]


MOTOR_VALUES = {
    "rotor_inertia": st.sampled_from([0.0, 1e-9, 1.08e-6, 1e-3, 1000.0]),
    "friction_torque": st.sampled_from([0.0, 1e-6, 1.6e-3, 1.0, 1e6]),
    "viscous_friction": st.sampled_from([0.0, 1e-9, 2e-6, 1.0, 1e6]),
    "gear_efficiency": st.sampled_from([1e-9, 0.01, 0.7, 1.0]),
    "back_drive_efficiency": st.sampled_from([1e-9, 0.5, 1.0]),
    "regeneration": st.sampled_from([0.0, 0.3, 1.0]),
    "gear_ratio": st.sampled_from(["optimal", 1e-3, 16.0, 1e9]),
    "min_saving": st.sampled_from([0.0, 0.01, 0.5, 0.999]),
    "nominal_torque": st.sampled_from([1e-9, 1.0]),
    "max_speed": st.sampled_from([1e-3, 1e9]),
}


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(motor=st.fixed_dictionaries({}, optional=MOTOR_VALUES),
       period=st.one_of(st.none(), st.sampled_from([0.37, 0.5, 0.999, 1.0, 2.0, 3.0])))
def test_fuzzed_motors_and_periods_never_report_a_saving_no_spring_makes(capsys, motor,
                                                                         period) -> None:
    """Issue 22, items 4 and 6: at exit 0, a springless constant design saves nothing, a
    gear ratio is within the search's limits (flagged when on one), and a given period fits."""
    import json

    table = {"torque_constant": 0.0234, "resistance": 2.18, "span": 0.6, **motor}
    phases = [2 * math.pi * k / 64 for k in range(129)]  # two cycles of 1 s
    rows = [f"{p / (2 * math.pi)!r},{0.3 * math.cos(p)!r},"
            f"{0.006 * math.cos(p) - 0.004 * math.sin(p)!r}" for p in phases]
    with tempfile.TemporaryDirectory() as tmp:
        loads, motor_file = Path(tmp) / "loads.csv", Path(tmp) / "motor.toml"
        loads.write_text("t [s],x [rad],f [N m/m]\n" + "\n".join(rows) + "\n")
        motor_file.write_text(tomli_w.dumps(table))
        argv = ["spring", str(loads), "--dof", "rotational", "--json", "--motor",
                str(motor_file), *(["--period", repr(period)] if period else [])]
        code = main(argv)
        captured = capsys.readouterr()
    if code != 0:
        assert code == 2 and captured.err.startswith("caudal: error: "), captured.err
        return
    if period is not None:
        assert min(abs(period - 1.0), abs(period - 2.0)) < 0.01, period
    out = json.loads(captured.out)
    for name in ("constant", "parallel", "series_parallel"):
        e = out[name]["electrical"]
        if not (e["stiffness"] or e["compliance"]):
            assert e["saved_fraction"] == 0.0, (name, e)
    for name in out["units"]:
        if name.endswith("electrical.gear_ratio"):
            e = out[name.split(".")[0]]["electrical"]
            assert 1e-6 * (1 - 1e-9) <= e["gear_ratio"] <= 1e9 * (1 + 1e-9)
            if e["gear_ratio_at_bound"]:
                assert min(abs(e["gear_ratio"] / 1e-6 - 1), abs(e["gear_ratio"] / 1e9 - 1)) < 1e-9


@settings(max_examples=8, deadline=None)
@given(st.fixed_dictionaries({}, optional={
    "motion.theta0_deg": st.floats(-89.9, 89.9),
    "motion.h_star": st.one_of(st.floats(0.0, 2.0), st.sampled_from([1e3, 1e4])),
    "motion.phase_deg": st.floats(-1e6, 1e6),
    "motion.st_te": st.one_of(st.floats(0.05, 0.6), st.floats(1.5, 2.5)),
    "foil.thickness": st.floats(0.0, 0.3),
    "foil.pivot": st.floats(0.0, 1.0),
    "numerics.core_radius": st.sampled_from([1e-4, 0.02, 0.2]),
    "numerics.release_fraction": st.sampled_from([0.1, 0.3, 1.0]),
}), st.sampled_from([CHEAP, RESOLVED]))
def test_fuzzed_cheap_runs_succeed_or_fail_cleanly(values, numerics) -> None:
    """Issue 22: no run that succeeds reports an efficiency outside [0, 1]."""
    overrides = [f"numerics.{k}={v}" for k, v in numerics.items()]
    overrides += [f"{k}={v!r}" for k, v in values.items()]
    try:
        case = load_case(None, overrides)
        result = simulate(case)
    except CaudalError:
        return
    summary = result.summary()
    assert math.isfinite(summary["C_T"]) and math.isfinite(summary["C_P"])
    eff = summary["efficiency"]  # NaN (null in summary.json) where Eq. 7 is not defined
    assert eff is None or math.isnan(eff) or 0.0 <= eff <= 1.0, summary


# ---------------------------------------------------------------------------------------------
# the inputs of issue 22, through the command line: success that means what it says, or one line
# ---------------------------------------------------------------------------------------------

ISSUE_22 = [
    ["run", "--set", "motion.h_star=1e4"],  # efficiency 1.0002 at exit 0
    ["run", "--set", "motion.st_te=2", "--set", "numerics.core_radius=1e-4",
     "--set", "numerics.release_fraction=0.1"],  # C_T 3.13 at exit 0
    ["run", "--set", "numerics.steps_per_cycle=1000000000", "--force"],  # a MemoryError
    ["run", "--set", "foil.profile=naca", "--set", "joints.yaw.mode=free",
     "--set", "motion.h0=0.075", "--set", "motion.frequency=0.74"],  # a traceback
    ["run", "--set", "joints.sway.mode=free", "--set", "motion.frequency=1"],  # yaw -15 deg
    ["run", "--set", "motion.kind=impulsive", "--set", "drive.sway.torque_constant=0.03",
     "--set", "drive.sway.resistance=0.3", "--set", "drive.sway.span=0.6"],  # ignored
    ["run", "--set", "physics.viscous_drag=true", "--set", "fluid.viscosity=0.01",
     *[a for k, v in {"cycles": 3, "steps_per_cycle": 32}.items()
       for a in ("--set", f"numerics.{k}={v}")]],  # Re = 4: a note
    ["run", "--set", "foil.chord=1e6", "--set", "foil.profile=naca"],
    ["plot", "map", "DIR", "--out", "DIR/x.tex"],
    ["plot", "map", "DIR", "--dpi", "0"],
    ["plot", "map", "DIR", "--dpi", "100000"],
]


@pytest.mark.slow
@pytest.mark.parametrize("argv", ISSUE_22, ids=lambda a: " ".join(a[1:4]))
def test_the_inputs_of_issue_22(argv, tmp_path, capsys) -> None:
    argv = [a.replace("DIR", str(tmp_path)) for a in argv]
    if argv[0] == "run":
        argv += ["--out", str(tmp_path / "run"), "--no-progress"]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = int(exc.code or 0)
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    if code == 0:
        import json

        summary = json.loads((tmp_path / "run" / "summary.json").read_text())
        assert summary["efficiency"] is None or 0.0 <= summary["efficiency"] <= 1.0
        if "fluid.viscosity=0.01" in argv:
            assert any("profile drag at the Reynolds number" in n for n in summary["notes"])
        return
    lines = captured.err.strip().splitlines()
    assert code in (2, 3) and len(lines) == 1 and lines[0].startswith("caudal: error: "), lines
    assert not (tmp_path / "run").exists()


# ---------------------------------------------------------------------------------------------
# issue 29: the robot, its drag table (in several encodings), design files; a robot's battery
# table at exit 0 holds only what means something
# ---------------------------------------------------------------------------------------------

ROBOT_BASE = {"foil": {"span": 0.15},
              "motion": {"frequency": 1.5, "theta0_deg": 15.0, "h0": 0.01}}
ROBOT_VALUES = st.one_of(VALUES, st.sampled_from([0.0, 1e-3, 0.3, 10.0, -1.0]),
                         st.fixed_dictionaries({"speed": st.one_of(NUMBERS, st.lists(NUMBERS,
                                                                                     max_size=3)),
                                                "drag": st.one_of(NUMBERS, st.none(),
                                                                  st.lists(NUMBERS, max_size=3))}))


@FUZZ
@given(st.dictionaries(st.sampled_from([*ROBOT_KEYS, "wingspan"]), ROBOT_VALUES, max_size=4),
       st.sampled_from([0.05, 0.5, 1.0, 5.0]))
def test_fuzzed_robot_sections(capsys, stop_before_simulation, robot, speed) -> None:
    table = {**ROBOT_BASE, "fluid": {"speed": speed}, "robot": {
        k: (str(v) if isinstance(v, float) and not math.isfinite(v) else v)
        for k, v in robot.items()}}
    for value in table["robot"].values():
        if isinstance(value, dict):
            for k, v in list(value.items()):
                if v is None:
                    del value[k]  # TOML has no None
                elif isinstance(v, float) and not math.isfinite(v):
                    value[k] = str(v)
                elif isinstance(v, list):
                    value[k] = [x for x in v if not (isinstance(x, float) and not math.isfinite(x))]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "case.toml").write_text(tomli_w.dumps(table))
        out = folder / "out"
        out.mkdir()
        run_cli(capsys, ["run", str(folder / "case.toml"), "--out", str(out / "run"),
                         "--no-progress"], out)


DRAG_HEADERS = st.sampled_from(["speed,drag", "speed [m/s],drag [N]", "\ufeffspeed,drag",
                                "speed [km/h],drag [N]", "drag,speed", "# a comment\nspeed,drag",
                                "v,D", "speed;drag", "", "speed,drag,extra"])


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(header=DRAG_HEADERS,
       rows=st.lists(st.lists(csv_cell(), min_size=0, max_size=3), max_size=6),
       plausible=st.booleans(),
       encoding=st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "utf-32", "latin-1", "cp1252",
                                 "bytes"]),
       comment=st.sampled_from(["", "# mesuré à 20 °C\n", "# ½ scale\n"]))
def test_fuzzed_drag_tables(capsys, stop_before_simulation, header, rows, plausible, encoding,
                            comment) -> None:
    """A drag table in any encoding: read (UTF-8, with or without a byte-order mark) or exit 2
    naming robot.drag_table; never a traceback."""
    lines = [header] + ([f"{0.1 * k!r},{0.01 * k * k!r}" for k in range(1, 12)] if plausible
                        else [])
    text = comment + "\n".join(lines + [",".join(r) for r in rows]) + "\n"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if encoding == "bytes":
            (folder / "drag.csv").write_bytes(bytes(range(256)) + text.encode("utf-8"))
        else:
            try:
                (folder / "drag.csv").write_bytes(text.encode(encoding))
            except UnicodeEncodeError:
                (folder / "drag.csv").write_bytes(text.encode(encoding, "replace"))
        case = {**ROBOT_BASE, "fluid": {"speed": 0.5}, "robot": {"drag_table": "drag.csv"}}
        (folder / "case.toml").write_text(tomli_w.dumps(case))
        out = folder / "out"
        out.mkdir()
        try:
            code = main(["run", str(folder / "case.toml"), "--out", str(out / "run"),
                         "--no-progress"])
        except Reached:
            return
        err = capsys.readouterr().err
        assert_clean_refusal(code, err, out)
        assert err.startswith(("caudal: error: robot.drag_table",
                               "caudal: error: fluid.speed")), err


DESIGN_VALUES = st.one_of(VALUES, st.just([5.0, math.inf]), st.just({"choices": 5.0}),
                          st.just({"choices": "re"}), st.just({"low": 1.0, "high": 2.0,
                                                               "log": "false"}),
                          st.just([-1.0, 2.0]), st.just([0.5, 2.0]))
OBJECTIVE_NAMES = st.one_of(st.sampled_from(["C_T", "warp", "amplitude", "range", "battery.power",
                                             "thrust_per_power", "efficiency", "h0", ""]),
                            NUMBERS, st.booleans(), st.just([]), st.just({"a": 1}))


@FUZZ
@given(variables=st.dictionaries(st.sampled_from(["motion.frequency", "motion.theta0_deg",
                                                  "motion.h0", "foil.span", "wing.span",
                                                  "robot.mass"]),
                                 DESIGN_VALUES, min_size=1, max_size=2),
       objectives=st.dictionaries(st.sampled_from(["maximize", "minimize", "best"]),
                                  OBJECTIVE_NAMES, min_size=1, max_size=2),
       constraints=st.dictionaries(st.sampled_from(["C_T", "speed", "warp"]),
                                   st.one_of(st.sampled_from([">= 0.1", "<= 1e3", ">= 1.2.3",
                                                              ">= e", "<= -", "> 1"]), NUMBERS),
                                   max_size=2),
       search=st.dictionaries(st.sampled_from(["trials", "batch", "seed", "polish", "colour"]),
                              st.one_of(VALUES, st.just(10**9)), max_size=2))
def test_fuzzed_design_files(capsys, monkeypatch, variables, objectives, constraints,
                             search) -> None:
    """A design file: validated before any work (exit 2, one line) or handed to the search."""
    import caudal.design

    def run_design(*args, **kwargs):
        raise Reached

    monkeypatch.setattr(caudal.design, "run_design", run_design)

    def clean(value):
        if isinstance(value, float) and not math.isfinite(value):
            return str(value)
        if isinstance(value, list):
            return [clean(v) for v in value]
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        return value

    data = {"base": {"numerics": {"steps_per_cycle": 32, "cycles": 3}},
            "variables": variables, "objectives": objectives, "constraints": constraints,
            "search": search}
    data = {k: v for k, v in clean(data).items() if v != {} or k == "variables"}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        try:
            (folder / "design.toml").write_text(tomli_w.dumps(data))
        except (TypeError, ValueError):
            return  # not writable as TOML (mixed-type arrays with tomli_w): no design file
        out = folder / "out"
        out.mkdir()
        run_cli(capsys, ["design", str(folder / "design.toml"), "--out", str(out / "d"),
                         "--no-progress"], out)


@settings(max_examples=6, deadline=None)
@given(st.fixed_dictionaries({
    "motion.frequency": st.sampled_from([0.5, 2.0, 6.0, 15.0]),
    "motion.theta0_deg": st.sampled_from([0.0, 10.0, 40.0]),
    "motion.h0": st.sampled_from([0.0, 0.005, 0.0096]),
    "robot.hotel_power": st.sampled_from([0.0, 0.5]),
}, optional={f"drive.{j}.{k}": v for j in ("sway", "yaw") for k, v in (
    ("resistance", st.sampled_from([0.0, 2.18])), ("friction_torque", st.sampled_from([0.0])),
    ("gear_efficiency", st.sampled_from([0.7, 1.0])),
    ("regeneration", st.sampled_from([0.0, 1.0])))}))
def test_fuzzed_robot_runs_report_a_meaningful_battery_table(values) -> None:
    """Issue 29, severe 1: at exit 0 a battery table's total power is positive, and range and
    thrust per power appear only where the fin's thrust is positive."""
    from caudal.config.load import read_case_file
    from caudal.config.overrides import apply_values
    from caudal.config.parse import case_from_dict

    examples = Path(__file__).resolve().parent.parent / "examples"
    data = apply_values(read_case_file(examples / "robot.toml"), {
        **values, "robot.self_propelled": False, "numerics.cycles": 3,
        "numerics.steps_per_cycle": 48})
    try:
        summary = simulate(case_from_dict(data, examples)).summary()
    except CaudalError:
        return
    battery = summary["battery"]
    for name, number in battery.items():
        assert math.isfinite(number), (name, battery)
    if "power" in battery:
        assert battery["power"] > 0, battery
    else:
        assert battery["sway_power"] + battery["yaw_power"] + battery["hotel_power"] <= 0
    for name in ("range", "thrust_per_power"):
        if name in battery:
            assert summary["thrust"] > 0 and battery["power"] > 0, (name, summary["thrust"])


@settings(max_examples=6, deadline=None)
@given(fin=st.fixed_dictionaries({
    "foil.span": st.floats(0.05, 1.0),
    "foil.planform": st.sampled_from(["rectangular", "elliptic", "tapered"]),
    "physics.finite_span": st.sampled_from(["lifting_line", "strip", "vortex_lattice"]),
}), joint=st.sampled_from(["yaw", "sway"]), stiffness=st.sampled_from([0.3, 3.0, 30.0, 300.0]),
    damping=st.sampled_from([0.0, 0.01, 0.1, 1.0]))
def test_fuzzed_free_joints_on_fins_succeed_or_fail_cleanly(fin, joint, stiffness,
                                                          damping) -> None:
    """Issue 29 (severe 2): a free joint with a span, every planform and model, the other
    joint driven: strip theory on a fin that is not rectangular is refused in one line naming
    the key; every other case runs (or its coupled step is refused as diverging), and a run's
    numbers mean what they say, its whole-fin energy balance within the run check's 0.5 %."""
    overrides = [f"{k}={v!r}" for k, v in fin.items()]
    if fin["foil.planform"] == "tapered":
        overrides.append("foil.taper=0.5")
    overrides += ["numerics.cycles=3", "numerics.steps_per_cycle=32", "numerics.span_stations=1",
                  "numerics.average_cycles=1", "motion.frequency=0.74"]
    overrides.append("motion.h0=0.05" if joint == "yaw" else "motion.theta0_deg=10.0")
    scale = 1.0 if joint == "yaw" else 1e3  # N m/rad per m, or N/m per m
    overrides += [f"joints.{joint}.mode='free'",
                  f"joints.{joint}.parallel_stiffness={stiffness * scale!r}",
                  f"joints.{joint}.damping={damping!r}"]
    strip_refused = fin["physics.finite_span"] == "strip" and fin["foil.planform"] != \
        "rectangular"
    try:
        result = simulate(load_case(None, overrides))
    except CaseError as exc:  # strip theory on a tapered fin, or a key out of its range
        assert exc.key == "physics.finite_span" if strip_refused else "\n" not in str(exc), exc
        return
    except CaudalError as exc:  # a coupled step that diverges: exit 3, one line
        assert "\n" not in str(exc).strip()
        return
    assert not strip_refused
    summary = result.summary()
    assert math.isfinite(summary["C_T"]) and math.isfinite(summary["C_P"])
    eff = summary["efficiency"]
    assert eff is None or math.isnan(eff) or 0.0 <= eff <= 1.0, summary
    balance = summary.get("free_joints", {}).get("energy_balance")
    assert balance is None or abs(balance) <= 0.005
