"""Changing a case by key: ``--set section.key=value`` strings and typed ``{"section.key":
value}`` tables (sweep axes, design variables, the Python API's keywords).

Setting a key of an exclusive group removes the other keys of that group, so ``motion.frequency``
replaces a ``motion.st_te`` from the file; setting a joint's mode likewise removes the file's keys
of the other mode (``joints.yaw.mode = "free"`` the file's ``motion.theta0_deg`` and
``motion.phase_deg``, ``"prescribed"`` the file's ``[joints.yaw]`` springs). Every value is
validated again when the changed case is resolved (:func:`caudal.config.parse.case_from_dict`).
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping
from typing import Any

from caudal.config.joints import drop_inapplicable, joint_key, set_joint_value
from caudal.config.keys import Key, typename
from caudal.config.model import Case
from caudal.config.motors import lookup_motor_key
from caudal.config.parse import case_from_dict, unknown_key, unknown_section
from caudal.config.robot import ROBOT_KEYS
from caudal.config.schema import SCHEMA, group_of
from caudal.errors import CaseError

__all__ = ["key_of", "apply_values", "apply_overrides", "update_case", "override_case"]


def _lookup(dotted: str) -> tuple[str, str, Key]:
    section, sep, name = dotted.partition(".")
    if not sep or not name:
        raise CaseError(dotted or "<override>", "expected section.key, e.g. motion.st_te")
    if section == "drive":  # drive.sway.KEY, drive.yaw.KEY (caudal.config.motors)
        return section, name, lookup_motor_key(dotted)
    if section == "joints":  # joints.sway.KEY, joints.yaw.KEY (caudal.config.joints)
        return section, name, joint_key(dotted)
    if section == "robot":  # robot.KEY (caudal.config.robot)
        if name not in ROBOT_KEYS:
            raise CaseError(dotted, f"unknown key; allowed in [robot]: {', '.join(ROBOT_KEYS)}")
        return section, name, ROBOT_KEYS[name]
    if section not in SCHEMA:
        raise unknown_section(section)
    if name not in SCHEMA[section]:
        raise unknown_key(section, name, None)
    return section, name, SCHEMA[section][name]


def key_of(dotted: str) -> Key:
    """The :class:`Key` of a dotted case key (``motion.st_te``, ``drive.sway.span``).

    Raises
    ------
    caudal.errors.CaseError
        For an unknown section or key, naming it.
    """
    return _lookup(dotted)[2]


def apply_values(data: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """Return a copy of ``data`` with ``{"section.key": value}`` set.

    Setting a key of an exclusive group removes the other keys of that group, so
    ``motion.frequency`` replaces a ``motion.st_te`` from the file, and setting a joint's mode
    removes the file's keys of its other mode (:func:`caudal.config.joints.drop_inapplicable`;
    a key that ``values`` sets is kept, and refused later if it does not apply). Values are
    validated later, by :func:`case_from_dict`.
    """
    out: dict[str, Any] = copy.deepcopy(dict(data))
    for dotted, value in values.items():
        if dotted.startswith("joints."):  # [joints.*] tables (caudal.config.joints)
            set_joint_value(out, dotted, value)
            joint, _, key = dotted.removeprefix("joints.").partition(".")
            if key == "mode" and isinstance(value, str):
                drop_inapplicable(out, joint, value, keep=values)
            continue
        section, name, _ = _lookup(dotted)
        if section == "drive":
            joint, _, key = name.partition(".")
            drive = out.setdefault("drive", {})
            if not isinstance(drive, dict) or not isinstance(drive.setdefault(joint, {}), dict):
                raise CaseError(f"drive.{joint}", "must be a table [drive.sway] or [drive.yaw]")
            drive[joint][key] = value
            continue
        table = out.setdefault(section, {})
        if not isinstance(table, dict):
            raise CaseError(section, f"must be a table [{section}] (got {typename(table)})")
        group = group_of(section, name)
        if group is not None:
            for other in group.keys:
                table.pop(other, None)
        table[name] = value
    return out


def _parse_text(dotted: str, key: Key, text: str) -> Any:
    """Parse one override value according to the schema type of its key."""
    text = text.strip()
    if dotted.startswith("drive.") and dotted.endswith(".gear_ratio") and text in (
            "optimal", '"optimal"', "'optimal'"):
        return "optimal"
    if key.type is str:
        if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'":
            text = text[1:-1]
        return text
    if not text:
        raise CaseError(dotted, "missing value after '='")
    if key.type is bool:
        if text.lower() not in ("true", "false"):
            raise CaseError(dotted, f"must be true or false (got '{text}')")
        return text.lower() == "true"
    try:
        return int(text) if key.type is int else float(text)
    except ValueError:
        what = "an integer" if key.type is int else "a number"
        raise CaseError(dotted, f"must be {what} {key.check.text} (got '{text}')") from None


def apply_overrides(data: Mapping[str, Any], items: Iterable[str]) -> dict[str, Any]:
    """Apply command-line overrides ``"section.key=value"`` to a case dict (returns a copy).

    Each value is parsed with the type the schema declares for its key: ``float``, ``int``,
    ``true``/``false``, or a string (quotes optional). See :func:`apply_values` for exclusive
    groups.
    """
    values: dict[str, Any] = {}
    for item in items:
        dotted, sep, text = item.partition("=")
        dotted = dotted.strip()
        if not sep:
            raise CaseError(
                dotted or "<override>", "expected section.key=value, e.g. motion.st_te=0.25"
            )
        if dotted.startswith("joints."):  # [joints.*] tables (caudal.config.joints)
            key = joint_key(dotted)
        else:
            _, _, key = _lookup(dotted)
        values[dotted] = _parse_text(dotted, key, text)
    return apply_values(data, values)


def update_case(case: Case, values: Mapping[str, Any]) -> Case:
    """A new case with ``{"section.key": value}`` changed (typed values, e.g. for sweeps)."""
    return case_from_dict(apply_values(case.to_dict(), values))


def override_case(case: Case, items: Iterable[str]) -> Case:
    """A new case with ``"section.key=value"`` strings applied (see :func:`apply_overrides`)."""
    return case_from_dict(apply_overrides(case.to_dict(), items))
