"""The design file: a base case, the variables, the objectives, the constraints and the search.

A design file is a sweep file's ``base`` (a case-file path or ``[base.<section>]`` tables) plus::

    [variables]                       # a case key with bounds [low, high], or a list of choices
    "motion.frequency" = [0.6, 2.4]
    "motion.theta0_deg" = [4.0, 28.0]
    "drive.sway.gear_ratio" = {low = 10.0, high = 1000.0, log = true}
    "joints.yaw.mode" = ["prescribed", "free"]
    [objectives]
    maximize = "thrust_per_power"     # or minimize = "battery.power"; a list of two: a front
    [constraints]
    "speed" = ">= 0.4"                # any output name, ">=" or "<=" a number
    [search]                          # optional
    trials = 48                       # evaluations of the search (the polish adds a few)
    seed = 0
    batch = 4                         # evaluations asked at once (run in parallel)
    polish = true                     # a compass search from the best point (one objective)
    numerics = {steps_per_cycle = 64, periodic_tolerance = 5e-3}

Two numbers are bounds (a list of two strings, or of more than two values, are choices; write
``{choices = [a, b]}`` for two numeric choices). Output names are those of the sweep table
(``caudal.sweep.flatten_summary``): a dotted name (``battery.power``) or a unique last part
(``thrust_per_power``) is resolved to its column (:func:`resolve_output`).
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from caudal.config.joints import applicable
from caudal.config.load import read_case_file
from caudal.config.overrides import apply_values, key_of
from caudal.config.parse import case_from_dict
from caudal.config.robot import FREE_BODY_KEYS
from caudal.design.names import check_output, free_reading
from caudal.errors import CaseError

__all__ = ["Variable", "Objective", "Constraint", "Search", "Design", "parse_design",
           "load_design", "resolve_output", "TOP_LEVEL", "MAX_TRIALS"]

TOP_LEVEL = ("base", "variables", "objectives", "constraints", "search")
"""Entries a design file may have."""
_OPERATOR = re.compile(r"^\s*(>=|<=)\s*([-+0-9.eE]+)\s*$")
MAX_TRIALS = 100_000
"""Most evaluations a design's search may ask for (as many as a sweep's points)."""


@dataclass(frozen=True)
class Variable:
    """One design variable: a case key between bounds (``log``: sampled on a log scale;
    ``integer`` for integer keys) or among ``choices``."""

    key: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple[Any, ...] = ()

    @property
    def continuous(self) -> bool:
        return not self.choices


@dataclass(frozen=True)
class Objective:
    """An output name and whether it is maximised."""

    name: str
    maximize: bool


@dataclass(frozen=True)
class Constraint:
    """``name >= value`` (``lower``) or ``name <= value``."""

    name: str
    lower: bool
    value: float

    def violation(self, value: float | None) -> float:
        """How far ``value`` is on the wrong side (0 when satisfied; inf for a missing value),
        in the output's units."""
        if value is None or not math.isfinite(value):
            return math.inf
        return max(0.0, self.value - value) if self.lower else max(0.0, value - self.value)

    def __str__(self) -> str:
        return f"{self.name} {'>=' if self.lower else '<='} {self.value:g}"


@dataclass(frozen=True)
class Search:
    """How the search runs (``[search]``)."""

    trials: int = 48
    seed: int = 0
    batch: int = 4
    polish: bool = True
    numerics: Mapping[str, Any] = field(default_factory=dict)
    """``[numerics]`` keys the search's evaluations override (none by default: the search runs
    at the base case's numerics, so that what it ranks is what it confirms)."""


@dataclass(frozen=True)
class Design:
    """A validated design file."""

    base: dict[str, Any]
    variables: tuple[Variable, ...]
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...]
    search: Search
    base_dir: Path = Path(".")
    """Where the base case's relative file names (``robot.drag_table``) are read from."""


def _bool(where: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise CaseError(where, f"must be true or false (got {value!r})")
    return value


def _bound(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CaseError(key, f"bounds must be two finite numbers, low < high (got {value!r})")
    return float(value)


def _variable(key: str, spec: Any) -> Variable:
    if not (key.startswith(("motion.", "foil.", "joints.", "drive.", "robot.", "fluid."))):
        raise CaseError(key, "a design variable must be a case key (motion.*, foil.*, joints.*, "
                        "drive.*, robot.*, fluid.*)")
    k = key_of(key) if not key.startswith("joints.") else None
    if isinstance(spec, Mapping):
        unknown = set(spec) - {"low", "high", "log", "choices"}
        if unknown:
            raise CaseError(f"{key}.{sorted(unknown)[0]}", "unknown entry; allowed: low, high, "
                            "log, or choices")
        if "choices" in spec:
            if not isinstance(spec["choices"], list):
                raise CaseError(key, f"choices must be a list (got {spec['choices']!r})")
            choices = tuple(spec["choices"])
            if len(choices) < 2:
                raise CaseError(key, "needs at least two choices")
            return Variable(key, choices=choices)
        low, high = spec.get("low"), spec.get("high")
        log = _bool(f"{key}.log", spec.get("log", False))
    elif isinstance(spec, list) and len(spec) == 2 and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in spec):
        low, high, log = spec[0], spec[1], False
    elif isinstance(spec, list) and len(spec) >= 2:
        return Variable(key, choices=tuple(spec))
    else:
        raise CaseError(key, "must be [low, high], a list of choices, or {low, high, log}")
    low, high = _bound(key, low), _bound(key, high)
    if not low < high:
        raise CaseError(key, f"bounds must be two numbers, low < high (got {low!r}, {high!r})")
    if log and low <= 0:
        raise CaseError(key, "log bounds must be > 0")
    return Variable(key, low, high, log, bool(k is not None and k.type is int))


def _objectives(table: Any) -> tuple[Objective, ...]:
    if not isinstance(table, Mapping) or not table or set(table) - {"maximize", "minimize"}:
        raise CaseError("objectives", 'needs maximize = "name" or minimize = "name" (a list of '
                        "two names for a Pareto front)")
    out = []
    for sense, names in table.items():
        if not isinstance(names, str | list) or not names:
            raise CaseError(f"objectives.{sense}", f"must name an output or a list of two (got "
                            f"{names!r})")
        for name in ([names] if isinstance(names, str) else names):
            if not isinstance(name, str) or not name.strip():
                raise CaseError(f"objectives.{sense}", f"must name outputs (got {name!r})")
            out.append(Objective(name, sense == "maximize"))
    if len(out) > 2:
        raise CaseError("objectives", f"at most two objectives (got {len(out)})")
    flat = [o.name.replace(".", "_") for o in out]
    if len(set(flat)) < len(flat):
        raise CaseError("objectives", f"{out[0].name!r} is named twice (a front needs two "
                        "different outputs)")
    return tuple(out)


def _constraints(table: Any) -> tuple[Constraint, ...]:
    if table is None:
        return ()
    if not isinstance(table, Mapping):
        raise CaseError("constraints", 'must be a table, e.g. "speed" = ">= 0.4"')
    out = []
    for name, text in table.items():
        m = _OPERATOR.match(text) if isinstance(text, str) else None
        try:
            value = float(m.group(2)) if m else math.nan
        except ValueError:
            value = math.nan
        if m is None or not math.isfinite(value):
            raise CaseError(f"constraints.{name}", f'must be ">= number" or "<= number" with a '
                            f"finite number (got {text!r})")
        out.append(Constraint(str(name), m.group(1) == ">=", value))
    return tuple(out)


def _search(table: Any) -> Search:
    if table is None:
        return Search()
    if not isinstance(table, Mapping):
        raise CaseError("search", "must be a table")
    allowed = {"trials", "seed", "batch", "polish", "numerics"}
    for name in table:
        if name not in allowed:
            raise CaseError(f"search.{name}", f"unknown key; allowed: {', '.join(sorted(allowed))}")
    values = dict(table)
    for name, low, high in (("trials", 2, MAX_TRIALS), ("batch", 1, MAX_TRIALS),
                            ("seed", 0, 2**32 - 1)):
        value = values.get(name, low)
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise CaseError(f"search.{name}", f"must be an integer from {low} to {high} (got "
                            f"{value!r})")
    if "polish" in values:
        _bool("search.polish", values["polish"])
    if "numerics" in values:
        if not isinstance(values["numerics"], Mapping):
            raise CaseError("search.numerics", "must be a table of [numerics] keys")
        apply_values({}, {f"numerics.{k}": v for k, v in values["numerics"].items()})
    return Search(**values)


def parse_design(data: Mapping[str, Any], base_dir: str | Path = ".") -> Design:
    """Validate a design given as nested dicts (as read from TOML).

    Raises
    ------
    caudal.errors.CaseError
        Naming the offending entry.
    """
    for name in data:
        if name not in TOP_LEVEL:
            raise CaseError(str(name),
                            f"unknown design-file entry; allowed: {', '.join(TOP_LEVEL)}")
    raw = data.get("base", {})
    folder = Path(base_dir)
    if isinstance(raw, str):
        try:
            base = read_case_file(folder / raw)
        except CaseError as exc:
            raise CaseError("base", exc.message) from exc
        folder = (folder / raw).parent
    elif isinstance(raw, Mapping):
        base = {k: dict(v) if isinstance(v, Mapping) else v for k, v in raw.items()}
    else:
        raise CaseError("base", "must be a case-file path or [base.<section>] tables")
    variables = data.get("variables")
    if not isinstance(variables, Mapping) or not variables:
        raise CaseError("variables", 'a design needs [variables], e.g. "motion.frequency" = '
                        "[0.5, 3.0]")
    _check_free_body(base, [str(k) for k in variables])
    design = Design(base, tuple(_variable(str(k), v) for k, v in variables.items()),
                    _objectives(data.get("objectives")), _constraints(data.get("constraints")),
                    _search(data.get("search")), folder)
    search_numerics = {f"numerics.{k}": v for k, v in design.search.numerics.items()}
    for extra in ({}, search_numerics):  # the base case, and with the search's numerics
        case = case_from_dict(apply_values(base, extra), folder)
    _check_values(design, folder)
    for o in design.objectives:
        check_output(o.name, f"objectives.{'maximize' if o.maximize else 'minimize'}", case)
    for c in design.constraints:
        check_output(c.name, f"constraints.{c.name}", case)
    return design


def _check_free_body(base: Mapping[str, Any], keys: Sequence[str]) -> None:
    """A free body's key (``robot.joint_offset``, ``robot.yaw_inertia``, ...:
    :data:`caudal.config.robot.FREE_BODY_KEYS`) is a variable only of a free-swimming base
    case; ``robot.free_swimming`` is none (a free and a clamped body differ in more keys than
    one: compare them in two designs)."""
    robot = base.get("robot")
    free = isinstance(robot, Mapping) and robot.get("free_swimming") is True
    for key in keys:
        if key == "robot.free_swimming":
            raise CaseError(key, "cannot be a design variable: a free body needs its own keys "
                            "(robot.body_length, robot.yaw_inertia, ...); run one design with "
                            "a free-swimming base case and one with a clamped one")
        if key.startswith("robot.") and key.removeprefix("robot.") in FREE_BODY_KEYS \
                and not free:
            raise CaseError(key, "is a key of a free-swimming robot's body: the base case "
                            "needs robot.free_swimming = true and the body's keys (as "
                            "examples/robot_free.toml)")


def _check_values(design: Design, folder: Path) -> None:
    """Each variable's bounds (or each choice), the others at the base case's values or at a
    choice of the joints' modes under which the variable applies
    (:func:`caudal.config.joints.applicable`), make a valid case: a bound no case may take is
    refused before any work, naming the variable."""
    modes = [v for v in design.variables if v.key.startswith("joints.")
             and v.key.endswith(".mode") and v.choices]
    settings = [dict(zip([m.key for m in modes], combo, strict=True))
                for combo in itertools.product(*(m.choices or () for m in modes))] or [{}]
    for v in design.variables:
        for value in v.choices or (v.low, v.high):
            if v.integer and isinstance(value, float):
                value = int(round(value))
            error = _first_error(design, folder, v.key, value, settings)
            if error is not None:
                what = "the choice" if v.choices else "the bound"
                raise CaseError(v.key, f"{what} {value!r} makes no valid case: {error}")


def _first_error(design: Design, folder: Path, key: str, value: Any,
                 settings: Sequence[Mapping[str, Any]]) -> CaseError | None:
    """None if ``key = value`` makes a valid case under one of the modes' ``settings`` where it
    applies (or the base case's); else the error of the first it applies under."""
    first: CaseError | None = None
    for setting in settings:
        values = applicable(design.base, {**setting, key: value})
        if key not in values:
            continue
        try:
            case_from_dict(apply_values(design.base, values), folder)
            return None
        except CaseError as exc:
            first = first or exc
    return first


def load_design(path: str | Path) -> Design:
    """Read and validate a design file (a relative ``base`` is read next to it)."""
    if not isinstance(path, str | Path):
        raise CaseError("<file>", f"a design file is a path (got {type(path).__name__})")
    path = Path(path)
    return parse_design(read_case_file(path), path.parent)


def resolve_output(name: str, columns: Sequence[str]) -> str:
    """The column of the sweep table that output ``name`` means: itself, its dotted form with
    ``_``, or the one column ending in ``_<name>`` (a free-swimming robot's own before its
    clamped twin's: ``range`` is ``free_swimming_range`` where the table has it,
    :func:`caudal.design.names.free_reading`).

    Raises
    ------
    caudal.errors.CaseError
        If no column, or more than one, matches (the message lists them).
    """
    flat = name.replace(".", "_")
    for candidate in (name, flat):
        if candidate in columns:
            return candidate
    ends = free_reading(flat, [c for c in columns if c.endswith("_" + flat)],
                        f"free_swimming_{flat}" in columns)
    if len(ends) == 1:
        return ends[0]
    if ends:
        raise CaseError(name, f"ambiguous output; it may be any of {', '.join(ends)}")
    raise CaseError(name, "no such output in the case summaries (a name of summary.json, "
                    "flattened with _, e.g. battery_thrust_per_power, or its last part)")
