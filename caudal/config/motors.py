"""Motor files and the ``[drive.sway]`` / ``[drive.yaw]`` tables of a case: TOML in, Motor out.

A motor file (``caudal spring LOADS.csv --motor MOTOR.toml``) holds the keys of :data:`MOTOR_KEYS`
at its top level; a case file holds the same keys in ``[drive.sway]`` and ``[drive.yaw]``. Every
key, its unit, default and allowed range is declared once, in :data:`MOTOR_KEYS` (the docs'
table is written from it by :mod:`caudal.pages.schema`); errors are
:class:`caudal.errors.CaseError` naming the dotted key (exit status 2), raised before anything is
computed. The physics of the drive is in :mod:`caudal.drive.motor`.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from caudal.config.keys import Key, coerce, interval, show, typename
from caudal.config.tomlfile import read_toml
from caudal.drive.motor.model import Motor
from caudal.errors import CaseError

__all__ = ["MOTOR_KEYS", "REQUIRED", "JOINTS", "lookup_motor_key", "motor_from_dict",
           "motor_to_dict", "load_motor_file", "drive_from_dict", "example_motor", "NOT_GIVEN"]

JOINTS = {"sway": "lateral", "yaw": "rotational"}
"""Drive table name -> joint (``dof``) of :func:`caudal.drive.design_joint`."""


REQUIRED = None
NOT_GIVEN = "not given"
"""Default of an optional key without a value (a datasheet limit): the Motor holds None."""


MOTOR_KEYS: dict[str, Key] = {
    "torque_constant": Key(float, REQUIRED, interval(0, 1e3, lo_open=True), "N m/A",
                           "Motor torque constant K_t (= back-EMF constant in V s/rad).",
                           scaled=False),
    "resistance": Key(float, REQUIRED, interval(0, 1e6), "ohm",
                      "Winding (terminal) resistance R.", scaled=False),
    "span": Key(float, REQUIRED, interval(0, 1e3, lo_open=True), "m",
                "Fin span s: the joint carries s times caudal's per-metre load; in a case file "
                "it may be left out for foil.span (the two must agree when both are given).",
                scaled=False),
    "gear_ratio": Key(float, "optimal", interval(0, 1e9, lo_open=True), "- (yaw) or rad/m (sway)",
                      'Motor angle per joint angle (per metre of sway), or "optimal": the '
                      "ratio that minimises battery energy.", scaled=False),
    "rotor_inertia": Key(float, 0.0, interval(0, 1e3), "kg m^2",
                         "Rotor inertia J (reflected J n^2).", scaled=False),
    "friction_torque": Key(float, 0.0, interval(0, 1e6), "N m",
                           "Coulomb friction torque at the motor.", scaled=False),
    "viscous_friction": Key(float, 0.0, interval(0, 1e6), "N m s/rad",
                            "Viscous friction coefficient at the motor.", scaled=False),
    "gear_efficiency": Key(float, 1.0, interval(0, 1, lo_open=True), "-",
                           "Gearbox efficiency, applied in both directions of power flow."),
    "regeneration": Key(float, 0.0, interval(0, 1), "-",
                        "Fraction of negative electrical power the battery takes back (0: the "
                        "paper's drive, which cannot regenerate)."),
    "min_saving": Key(float, 0.01, interval(0, 1, hi_open=True), "-",
                      "Least saving over a simpler spring mechanism for which a more complex "
                      "one is recommended as the best drive (docs/energy.md, section 9)."),
    "nominal_torque": Key(float, NOT_GIVEN, interval(0, 1e6, lo_open=True), "N m",
                          "Continuous (thermal) motor torque of the datasheet, compared with "
                          "each scheme's RMS torque.", scaled=False),
    "max_speed": Key(float, NOT_GIVEN, interval(0, 1e9, lo_open=True), "rad/s",
                     "Largest motor speed, compared with each scheme's peak speed (rpm x "
                     "pi / 30).", scaled=False),
    "supply_voltage": Key(float, NOT_GIVEN, interval(0, 1e6, lo_open=True), "V",
                          "Supply (battery) voltage, compared with each scheme's peak terminal "
                          "voltage.", scaled=False),
    "max_current": Key(float, NOT_GIVEN, interval(0, 1e6, lo_open=True), "A",
                       "Largest current of the motor or its driver, compared with each "
                       "scheme's peak current.", scaled=False),
    "back_drive_efficiency": Key(float, NOT_GIVEN, interval(0, 1, lo_open=True), "-",
                                 "Gearbox efficiency when power flows from the load to the "
                                 "motor; not given: the gear_efficiency."),
}
"""key -> :class:`caudal.config.keys.Key` of a motor table."""


def _gear_ratio(dotted: str, value: Any) -> float | None:
    if isinstance(value, str):
        if value != "optimal":
            raise CaseError(dotted, f'must be a number > 0 or "optimal" (got {show(value)})')
        return None
    return float(coerce(dotted, MOTOR_KEYS["gear_ratio"], value))


def motor_from_dict(table: Any, prefix: str = "", span: float | None = None) -> Motor:
    """Validate one motor table and build its :class:`~caudal.drive.motor.Motor`.

    Parameters
    ----------
    table : mapping
        Keys of :data:`MOTOR_KEYS`.
    prefix : str, optional
        Dotted prefix for error messages, e.g. ``"drive.sway."``.
    span : float, optional
        The fin's span [m] (``foil.span`` of a case): the motor's when the table gives none;
        a table that gives another is an error naming both.

    Returns
    -------
    Motor

    Raises
    ------
    caudal.errors.CaseError
        Naming the key: unknown, missing, of the wrong type or out of range.
    """
    where = prefix.rstrip(".") or "<motor>"
    if not isinstance(table, Mapping):
        raise CaseError(where, f"must be a table of motor keys (got {typename(table)})")
    for name in table:
        if name not in MOTOR_KEYS:
            allowed = ", ".join(MOTOR_KEYS)
            raise CaseError(f"{prefix}{name}", f"unknown key; allowed: {allowed}")
    values: dict[str, Any] = {}
    for name, key in MOTOR_KEYS.items():
        dotted = f"{prefix}{name}"
        if name == "span" and span is not None:
            values[name] = _fin_span(dotted, table, span)
        elif name not in table:
            if key.default is REQUIRED:
                raise CaseError(dotted, f"missing; give the {key.doc[0].lower()}{key.doc[1:]}")
            values[name] = None if key.default in ("optimal", NOT_GIVEN) else key.default
        elif name == "gear_ratio":
            values[name] = _gear_ratio(dotted, table[name])
        else:
            values[name] = coerce(dotted, key, table[name])
    return Motor(**values)


def _fin_span(dotted: str, table: Mapping[str, Any], span: float) -> float:
    if dotted.rsplit(".", 1)[-1] not in table:
        return span
    given = float(coerce(dotted, MOTOR_KEYS["span"], table["span"]))
    if given != span:
        raise CaseError(dotted, f"is {given!r} m but foil.span is {span!r} m: give the span once "
                        "(foil.span), or the same in both")
    return given


def motor_to_dict(motor: Motor) -> dict[str, Any]:
    """TOML-writable table of a motor (``gear_ratio = "optimal"`` when it is to be chosen)."""
    out = {name: getattr(motor, name) for name in MOTOR_KEYS}
    if out["gear_ratio"] is None:
        out["gear_ratio"] = "optimal"
    return {name: value for name, value in out.items() if value is not None}


def lookup_motor_key(dotted: str) -> Key:
    """The key of ``drive.<joint>.<name>`` (for ``--set`` overrides and sweep axes).

    Raises
    ------
    caudal.errors.CaseError
        For an unknown joint or key, naming it.
    """
    _, joint, name = (dotted.split(".", 2) + ["", ""])[:3]
    if joint not in JOINTS:
        raise CaseError(f"drive.{joint}", "unknown joint; allowed: drive.sway, drive.yaw")
    if name not in MOTOR_KEYS:
        raise CaseError(dotted, f"unknown key; allowed: {', '.join(MOTOR_KEYS)}")
    return MOTOR_KEYS[name]


def drive_from_dict(section: Any, span: float | None = None) -> tuple[tuple[str, Motor], ...]:
    """Validate a case's ``[drive]`` section: ``{"sway": {...}, "yaw": {...}}``, each optional;
    ``span`` is the fin's (``foil.span``), which a table without its own takes."""
    if not isinstance(section, Mapping):
        raise CaseError("drive", f"must be a table of joints (got {typename(section)})")
    for name in section:
        if name not in JOINTS:
            raise CaseError(f"drive.{name}", "unknown joint; allowed: [drive.sway], [drive.yaw]")
    return tuple((name, motor_from_dict(section[name], f"drive.{name}.", span))
                 for name in JOINTS if name in section)


def load_motor_file(path: str | Path) -> Motor:
    """Read and validate a motor file (TOML with the keys of :data:`MOTOR_KEYS`).

    Raises
    ------
    caudal.errors.CaseError
        ``<file>`` when the file cannot be read or parsed; otherwise naming the key.

    Examples
    --------
    ::

        from caudal.config.motors import load_motor_file

        motor = load_motor_file("examples/motor_sway.toml")
        assert motor.gear_ratio is None                  # "optimal": caudal chooses it
    """
    return motor_from_dict(read_toml(path))


def example_motor(joint: str, span: float | None = None) -> Motor:
    """The example motor of the ``"sway"`` or ``"yaw"`` joint: maxon RE 40 or RE 25.

    Parameters
    ----------
    joint : {"sway", "yaw"}
        The files ``examples/motor_sway.toml`` and ``examples/motor_yaw.toml``, packaged with
        caudal (datasheet values, span 0.6 m).
    span : float, optional
        Fin span [m] in place of the file's 0.6 m, in (0, 1000].

    Returns
    -------
    caudal.drive.Motor

    Raises
    ------
    ValueError
        An unknown joint, or a span out of range.

    Examples
    --------
    ::

        from caudal.config.motors import example_motor

        yaw = example_motor("yaw")                # maxon RE 25 on a GP 26 A gearbox
        short = example_motor("yaw", span=0.3)    # the same motor on a 0.3 m fin
        assert (yaw.span, short.span) == (0.6, 0.3)
        assert short.torque_constant == yaw.torque_constant   # N m/A
    """
    from importlib import resources

    if joint not in JOINTS:
        raise ValueError(f"joint must be 'sway' or 'yaw', got {joint!r}")
    text = resources.files("caudal.data").joinpath(f"motors/{joint}.toml").read_text()
    table = tomllib.loads(text)
    if span is not None:
        try:
            table["span"] = float(coerce("span", MOTOR_KEYS["span"], span))
        except CaseError as exc:
            raise ValueError(str(exc)) from None
    return motor_from_dict(table, prefix=f"motors/{joint}.toml:")
