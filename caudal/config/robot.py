"""The ``[robot]`` section: the body the fin drives, its battery and whether it swims free.

Every key, its unit, default and allowed range is declared once, in :data:`ROBOT_KEYS` (the docs'
table is generated from it). The body's drag is either a drag area, ``D = rho U^2 drag_area /
2``, or a table of measured drag against speed (``drag_table``: a CSV path with the columns
``speed`` [m/s] and ``drag`` [N], read when the case is loaded, or an inline table ``{speed =
[...], drag = [...]}``), interpolated linearly and refused outside its speeds.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from caudal.config.keys import BOOL, NON_NEGATIVE, POSITIVE, Check, Key, coerce, typename
from caudal.errors import CaseError

__all__ = ["ROBOT_KEYS", "Robot", "robot_from_dict", "robot_to_dict", "read_drag_table",
           "check_drag_speed", "SPEED_DEPENDENT_MOTION", "FREE_BODY_KEYS",
           "check_free_swimming"]

_TABLE = Check(lambda v: True, "a CSV path or {speed = [...], drag = [...]}")

ROBOT_KEYS: dict[str, Key] = {
    "drag_area": Key(float, None, POSITIVE, "m^2",
                     "C_D A of the body: drag = rho U^2 drag_area / 2 (or drag_table)."),
    "drag_table": Key(str, None, _TABLE, "-",
                      "Measured body drag: a CSV file (columns speed [m/s], drag [N], path "
                      "relative to the case file) or an inline table; interpolated linearly, "
                      "refused outside its speeds (or drag_area)."),
    "mass": Key(float, None, POSITIVE, "kg",
                "Mass of the robot, for the cost of transport P / (m g U)."),
    "battery_capacity": Key(float, None, POSITIVE, "Wh",
                            "Usable battery energy, for range and endurance."),
    "hotel_power": Key(float, 0.0, NON_NEGATIVE, "W",
                       "Electrical power drawn whatever the fin does (electronics, sensors)."),
    "self_propelled": Key(bool, False, BOOL, "-",
                          "Find the forward speed at which the fin's mean thrust equals the "
                          "body's drag (fluid.speed is then the first guess); needs a "
                          "dimensional motion and foil.span."),
    "free_swimming": Key(bool, False, BOOL, "-",
                         "Make the body a rigid body free in surge, sway and yaw, marched with "
                         "the fin and its wake from the clamped self-propelled speed until "
                         "periodic (needs self_propelled, the body keys below, and the fin on "
                         'the lifting line or on 2-D strips: physics.finite_span = '
                         '"lifting_line" or "strip").'),
    "body_length": Key(float, None, POSITIVE, "m",
                       "Length of the body (free_swimming): the cross-flow drag acts along it, "
                       "and the slender-body added mass integrates over it."),
    "body_diameter": Key(float, None, POSITIVE, "m",
                         "Largest diameter of the body (free_swimming): slender-body added mass "
                         "of a prolate spheroid, unless added_sway and added_yaw are given."),
    "added_sway": Key(float, None, NON_NEGATIVE, "kg",
                      "Sway added mass of the body (free_swimming; with added_yaw, instead of "
                      "body_diameter's slender-body estimate)."),
    "added_yaw": Key(float, None, NON_NEGATIVE, "kg m^2",
                     "Yaw added inertia of the body about its centre of mass (free_swimming; "
                     "with added_sway)."),
    "added_surge": Key(float, 0.0, NON_NEGATIVE, "kg",
                       "Surge added mass of the body (free_swimming; small for a slender body)."),
    "yaw_inertia": Key(float, None, POSITIVE, "kg m^2",
                       "Yaw moment of inertia of the body without the fin about its centre of "
                       "mass (free_swimming)."),
    "joint_offset": Key(float, None, POSITIVE, "m",
                        "Distance of the fin's joint behind the body's centre of mass "
                        "(free_swimming)."),
    "lateral_drag_area": Key(float, 0.0, NON_NEGATIVE, "m^2",
                             "C_D A of the body's cross-flow drag, spread evenly over "
                             "body_length: it resists sway and yaw (free_swimming)."),
    "heading_period": Key(float, 0.0, NON_NEGATIVE, "s",
                          "Period of the critically damped heading controller that holds the "
                          "body's mean heading (free_swimming); 0 switches it off."),
}
"""key -> :class:`caudal.config.keys.Key` of ``[robot]``."""

SPEED_DEPENDENT_MOTION = {"st_te": "motion.frequency", "st": "motion.frequency",
                          "alpha0_deg": "motion.theta0_deg"}
"""``[motion]`` keys that depend on the forward speed, with the key a self-propelled robot takes
instead."""


@dataclass(frozen=True)
class Robot:
    """The robot of a case (``[robot]``; see :data:`ROBOT_KEYS` for the meaning and units).

    ``drag_speed`` [m/s] and ``drag_force`` [N] hold the drag table (None with a drag area).
    """

    drag_area: float | None = None
    drag_speed: tuple[float, ...] | None = None
    drag_force: tuple[float, ...] | None = None
    mass: float | None = None
    battery_capacity: float | None = None
    hotel_power: float = 0.0
    self_propelled: bool = False
    free_swimming: bool = False
    body_length: float | None = None
    body_diameter: float | None = None
    added_sway: float | None = None
    added_yaw: float | None = None
    added_surge: float = 0.0
    yaw_inertia: float | None = None
    joint_offset: float | None = None
    lateral_drag_area: float = 0.0
    heading_period: float = 0.0

    @property
    def has_drag(self) -> bool:
        """Whether the body's drag is known."""
        return self.drag_area is not None or self.drag_speed is not None


def read_drag_table(path: str | Path) -> dict[str, list[float]]:
    """``{"speed": [...], "drag": [...]}`` from a CSV file whose header names ``speed`` and
    ``drag`` (units in brackets are checked: m/s and N).

    Raises
    ------
    caudal.errors.CaseError
        ``robot.drag_table``, naming the file and what is wrong.
    """
    where = "robot.drag_table"
    try:  # utf-8-sig: a byte-order mark (a spreadsheet's "CSV UTF-8") is read, not a column
        with Path(path).open(newline="", encoding="utf-8-sig") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise CaseError(where, f"cannot read {path}: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise CaseError(where, f"{path} is not UTF-8 text (byte {exc.start}); save it as CSV "
                        "UTF-8") from None
    except csv.Error as exc:
        raise CaseError(where, f"{path} is not a CSV table ({exc})") from None
    if len(rows) < 3:
        raise CaseError(where, f"{path} needs a header and at least two rows")
    header = [c.strip() for c in rows[0]]
    columns = {}
    for name, unit in (("speed", "m/s"), ("drag", "N")):
        found = [i for i, h in enumerate(header) if h.split("[")[0].strip() == name]
        if not found:
            raise CaseError(where, f"{path} has no column {name!r} (header: {header})")
        cell = header[found[0]]
        if "[" in cell and cell.split("[", 1)[1].rstrip("]").strip() != unit:
            raise CaseError(where, f"{path}: column {cell!r} must be in {unit}")
        columns[name] = found[0]
    try:
        return {name: [float(r[i]) for r in rows[1:]] for name, i in columns.items()}
    except (ValueError, IndexError) as exc:
        raise CaseError(where, f"{path}: every row needs a number in each column ({exc})") from exc


def _table(value: Any, base: Path | None) -> tuple[tuple[float, ...], tuple[float, ...]]:
    where = "robot.drag_table"
    if isinstance(value, str):
        path = Path(value)
        value = read_drag_table(path if path.is_absolute() or base is None else base / path)
    if not isinstance(value, Mapping) or set(value) != {"speed", "drag"}:
        raise CaseError(where, f"must be a CSV path or {{speed = [...], drag = [...]}} (got "
                        f"{typename(value)})")
    for k in ("speed", "drag"):
        if isinstance(value[k], (str, bytes, Mapping)) or not isinstance(value[k], Iterable):
            raise CaseError(f"{where}.{k}", f"must be a list of numbers (got "
                            f"{typename(value[k])})")
    speed, drag = (tuple(float(coerce(f"{where}.{k}", Key(float, None, NON_NEGATIVE, "", ""), x))
                         for x in value[k]) for k in ("speed", "drag"))
    if len(speed) != len(drag) or len(speed) < 2:
        raise CaseError(where, f"needs as many drags as speeds, at least two (got {len(speed)} "
                        f"speeds, {len(drag)} drags)")
    if any(b <= a for a, b in zip(speed, speed[1:], strict=False)):
        raise CaseError(where, f"speeds must increase strictly (got {list(speed)})")
    return speed, drag


def robot_from_dict(section: Any, base: Path | None = None) -> Robot:
    """Validate ``[robot]``; ``base`` is the directory a relative drag-table path is read from.

    Raises
    ------
    caudal.errors.CaseError
        Naming the key.
    """
    if not isinstance(section, Mapping):
        raise CaseError("robot", f"must be a table (got {typename(section)})")
    for name in section:
        if name not in ROBOT_KEYS:
            raise CaseError(f"robot.{name}", f"unknown key; allowed: {', '.join(ROBOT_KEYS)}")
    if "drag_area" in section and "drag_table" in section:
        raise CaseError("robot.drag_table", "give the body's drag once: drag_area or drag_table")
    values: dict[str, Any] = {}
    for name, key in ROBOT_KEYS.items():
        if name == "drag_table":
            if name in section:
                values["drag_speed"], values["drag_force"] = _table(section[name], base)
        elif name in section:
            values[name] = coerce(f"robot.{name}", key, section[name])
    robot = Robot(**values)
    if robot.self_propelled and not robot.has_drag:
        raise CaseError("robot.self_propelled", "needs the body's drag: robot.drag_area or "
                        "robot.drag_table")
    _check_free_body(robot, section)
    return robot


FREE_BODY_KEYS = ("body_length", "body_diameter", "added_sway", "added_yaw", "added_surge",
                  "yaw_inertia", "joint_offset", "lateral_drag_area", "heading_period")
"""``[robot]`` keys of the free body, refused unless ``free_swimming``."""


def _check_free_body(robot: Robot, section: Mapping[str, Any]) -> None:
    """The free body's keys: only with ``free_swimming``, and then those it needs."""
    if not robot.free_swimming:
        for name in FREE_BODY_KEYS:
            if name in section:
                raise CaseError(f"robot.{name}", "is a free body's: it needs "
                                "robot.free_swimming = true")
        return
    if not robot.self_propelled:
        raise CaseError("robot.free_swimming", "a free-swimming robot is self-propelled: set "
                        "robot.self_propelled = true (its clamped speed is the first guess)")
    for name in ("mass", "yaw_inertia", "joint_offset", "body_length"):
        if getattr(robot, name) is None:
            raise CaseError(f"robot.{name}", "is required with robot.free_swimming = true")
    given = [k for k in ("added_sway", "added_yaw") if getattr(robot, k) is not None]
    if len(given) == 1:
        raise CaseError(f"robot.{given[0]}", "give both robot.added_sway and robot.added_yaw, "
                        "or neither (robot.body_diameter then estimates them)")
    if not given and robot.body_diameter is None:
        raise CaseError("robot.body_diameter", "is required with robot.free_swimming = true "
                        "unless robot.added_sway and robot.added_yaw are given")


def check_drag_speed(robot: Robot, speed: float) -> None:
    """Refuse a forward speed ``speed`` [m/s] outside the robot's drag table (nothing is
    extrapolated), before any run.

    Raises
    ------
    caudal.errors.CaseError
        ``fluid.speed``, with the table's speeds.
    """
    if robot.drag_speed is not None and not robot.drag_speed[0] <= speed <= robot.drag_speed[-1]:
        raise CaseError("fluid.speed", f"{speed:g} m/s is outside robot.drag_table's speeds "
                        f"({robot.drag_speed[0]:g} to {robot.drag_speed[-1]:g} m/s; nothing is "
                        "extrapolated): extend the table or change the speed")


def robot_to_dict(robot: Robot) -> dict[str, Any]:
    """TOML-writable ``[robot]`` (a drag table inline, so that the case is self-contained)."""
    out: dict[str, Any] = {}
    for name in ROBOT_KEYS:
        if name == "drag_table":
            if robot.drag_speed is not None and robot.drag_force is not None:
                out[name] = {"speed": list(robot.drag_speed), "drag": list(robot.drag_force)}
        elif name in FREE_BODY_KEYS and not robot.free_swimming:
            continue  # refused without a free body
        elif getattr(robot, name) is not None:
            out[name] = getattr(robot, name)
    return out



def check_free_swimming(robot: Robot, foil: Any, physics: Any, joints: tuple[Any, ...]) -> None:
    """Refuse what a free-swimming robot does not have built: the vortex lattice (the free
    body is marched with the 2-D section, strips of the fin's span, or with the lifting line's
    strips), free joints, leading-edge shedding, the fin's profile drag and the NACA section
    (whose release rule the free march does not take). ``foil``, ``physics``: the case's
    :class:`caudal.config.model.Foil` and :class:`~caudal.config.model.Physics`.

    Raises
    ------
    caudal.errors.CaseError
        Naming the key that asks for what is not built.
    """
    if not robot.free_swimming:
        return
    if physics.finite_span not in ("strip", "lifting_line"):
        raise CaseError("physics.finite_span", f"{physics.finite_span!r} is not built "
                        'with robot.free_swimming = true yet; set physics.finite_span = '
                        '"lifting_line" (the fin\'s strips with the 3-D correction) or "strip" '
                        '(2-D sections times foil.span, foil.planform = "rectangular"), or '
                        "robot.free_swimming = false")
    if joints:
        raise CaseError(f"joints.{joints[0].name}", "free joints are not built for a "
                        "free-swimming robot yet (robot.free_swimming): drive both joints")
    for name in ("leading_edge_shedding", "viscous_drag"):
        if getattr(physics, name):
            raise CaseError(f"physics.{name}", "is not built for a free-swimming robot yet "
                            "(robot.free_swimming): remove it")
    fin = foil.fin_mass_inertia()[0]
    if robot.mass is not None and not robot.mass > fin:
        raise CaseError("robot.mass", f"{robot.mass:g} kg must exceed the fin's mass "
                        f"{fin:.4g} kg (the body is the robot without its fin)")
    if foil.profile != "joukowski":
        raise CaseError("foil.profile", f"{foil.profile!r} is not built for a free-swimming "
                        'robot yet (robot.free_swimming): use "joukowski"')
