"""Case files: TOML in, a validated frozen :class:`caudal.config.model.Case` out.

Layers, applied in this order: the schema's defaults (which reproduce the founding paper's foil
and motion), then the case file, then command-line overrides (:mod:`caudal.config.overrides`).
Unknown sections and keys are errors, types are never guessed, and every problem is reported as
:class:`caudal.errors.CaseError` naming the dotted key and the allowed values. This is the one
place that resolves a motion (``st_te``, ``st`` or ``frequency``; ``alpha0_deg`` or
``theta0_deg``) into a frequency and a yaw amplitude.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from caudal.config.joints import (
    MOTION_KEYS,
    check_free_joint_options,
    joints_from_dict,
    motion_values,
)
from caudal.config.keys import coerce, show, typename
from caudal.config.model import Case, CaseMotion, Fluid, Foil, Numerics, Physics
from caudal.config.motors import drive_from_dict
from caudal.config.robot import (
    SPEED_DEPENDENT_MOTION,
    Robot,
    check_drag_speed,
    check_free_swimming,
    robot_from_dict,
)
from caudal.config.schema import (
    GROUPS,
    MIN_STEPS_PER_CYCLE,
    NACA_MAX_CHORD,
    NACA_MAX_THICKNESS,
    SCHEMA,
    group_of,
)
from caudal.errors import CaseError
from caudal.flow.kinematics import HarmonicMotion, ImpulsiveStart
from caudal.flow.kinematics import resolve_harmonic as resolve_kinematics

__all__ = ["case_from_dict", "default_case", "resolve_harmonic", "unknown_section",
           "unknown_key"]


def unknown_section(name: str) -> CaseError:
    allowed = ", ".join([f"[{s}]" for s in SCHEMA] + ["[drive.sway]", "[drive.yaw]",
                                                       "[joints.sway]", "[joints.yaw]",
                                                       "[robot]"])
    return CaseError(name, f"unknown section; allowed: {allowed}")


def unknown_key(section: str, name: str, kind: str | None) -> CaseError:
    names = [k for k, spec in SCHEMA[section].items() if kind is None or kind in spec.kinds]
    allowed = ", ".join(names)
    return CaseError(f"{section}.{name}", f"unknown key; allowed in [{section}]: {allowed}")


def _kind_of(data: Mapping[str, Any]) -> str:
    motion = data.get("motion", {})
    if not isinstance(motion, Mapping):
        raise CaseError("motion", f"must be a table [motion] (got {typename(motion)})")
    if "kind" not in motion:
        return str(SCHEMA["motion"]["kind"].default)
    return str(coerce("motion.kind", SCHEMA["motion"]["kind"], motion["kind"]))


def _section_values(data: Mapping[str, Any], section: str, kind: str) -> dict[str, Any]:
    """Validate the given keys of one section and fill in the defaults."""
    given = data.get(section, {})
    if not isinstance(given, Mapping):
        raise CaseError(section, f"must be a table [{section}] (got {typename(given)})")
    schema = SCHEMA[section]
    values: dict[str, Any] = {}
    for name, raw in given.items():
        dotted = f"{section}.{name}"
        if name not in schema:
            raise unknown_key(section, name, kind if section in ("motion", "numerics") else None)
        key = schema[name]
        if kind not in key.kinds:
            allowed = [k for k, spec in schema.items() if kind in spec.kinds and k != "kind"]
            raise CaseError(
                dotted,
                f'not allowed when motion.kind = "{kind}" '
                f"(allowed in [{section}] there: {', '.join(allowed)})",
            )
        values[name] = coerce(dotted, key, raw)
    for group in GROUPS:
        if group.section != section or not any(kind in schema[k].kinds for k in group.keys):
            continue
        present = [k for k in group.keys if k in values]
        if len(present) > 1:
            members = [k for k in group.keys if kind in schema[k].kinds]
            raise CaseError(
                f"{section}.{present[0]}",
                f"conflicts with {section}.{present[1]}; give at most one of "
                + " | ".join(f"{section}.{k}" for k in members),
            )
        if not present:
            name = group.default_key(kind)
            values[name] = schema[name].default
    for name, key in schema.items():
        if name not in values and kind in key.kinds and group_of(section, name) is None:
            values[name] = key.default
    # keep the schema's order, so written case files read like the docs
    return {name: values[name] for name in schema if name in values}


def resolve_harmonic(
    fluid: Fluid, foil: Foil, motion: Mapping[str, Any]
) -> tuple[float, float, float, float]:
    """(h0 [m], theta0 [rad], frequency [Hz], phase [rad]) from the ``[motion]`` values."""
    h0 = motion["h0"] if "h0" in motion else motion["h_star"] * foil.chord
    phase = math.radians(math.fmod(motion["phase_deg"], 360.0))  # fmod is exact: 1e300 works
    yaw = {"alpha0": math.radians(motion["alpha0_deg"])} if "alpha0_deg" in motion else {
        "theta0": math.radians(motion["theta0_deg"])
    }
    freq_key = next(k for k in ("st_te", "st", "frequency") if k in motion)
    try:
        frequency, theta0 = resolve_kinematics(
            foil.chord, foil.pivot, fluid.speed, h0, phase=phase, **yaw,
            **{freq_key: motion[freq_key]},
        )
    except CaseError:
        raise
    except (ValueError, ArithmeticError) as exc:
        # math's OverflowError carries (errno, text): show the text only
        why = exc.args[1] if len(exc.args) == 2 and isinstance(exc.args[0], int) else exc
        raise CaseError(
            f"motion.{freq_key}", f"cannot be met with the other [motion] values ({why})"
        ) from exc
    frequency, theta0 = float(frequency), float(theta0)
    if not (math.isfinite(frequency) and frequency > 0):
        raise CaseError(f"motion.{freq_key}", f"gives frequency {frequency!r} Hz; must be > 0")
    if not (math.isfinite(theta0) and abs(theta0) < math.pi / 2):
        yaw_key = "alpha0_deg" if "alpha0" in yaw else "theta0_deg"
        raise CaseError(
            f"motion.{yaw_key}",
            f"gives yaw amplitude {math.degrees(theta0):.4g} deg; allowed: in (-90, 90)",
        )
    return float(h0), theta0, frequency, phase


def _step_count(duration: float, time_step: float) -> int:
    n = duration / time_step
    nearest = round(n)
    return int(nearest) if abs(n - nearest) <= 1e-9 * max(n, 1.0) else math.ceil(n)


def _check_average(num: Mapping[str, Any], cycles: float, cycles_key: str) -> None:
    avg = num["average_cycles"]
    if avg > cycles - 1:
        raise CaseError(
            "numerics.average_cycles",
            f"must be >= 1 and <= cycles - 1 = {cycles - 1:g} (got {avg}); "
            f"lower it or raise numerics.{cycles_key}",
        )


def case_from_dict(data: Mapping[str, Any], base: Path | None = None) -> Case:
    """Validate a case given as nested dicts (as read from TOML) and resolve it.

    Parameters
    ----------
    data : mapping
        ``{"fluid": {...}, "foil": {...}, "motion": {...}, "numerics": {...}}``; any section or
        key may be absent (defaults apply).
    base : Path, optional
        Directory that relative file names in the case (``robot.drag_table``) are read from
        (the case file's; default the working directory).

    Returns
    -------
    Case

    Raises
    ------
    caudal.errors.CaseError
        On the first invalid entry, naming its dotted key and the allowed values.
    """
    if not isinstance(data, Mapping):
        raise CaseError("<case>", f"must be a table of sections (got {typename(data)})")
    drive_data = data.get("drive")
    data = {name: value for name, value in data.items() if name != "drive"}
    joints_data = data.get("joints")
    robot_data = data.get("robot")
    data = {name: value for name, value in data.items() if name not in ("joints", "robot")}
    for section in data:
        if section not in SCHEMA:
            raise unknown_section(str(section))
    kind = _kind_of(data)
    if drive_data is not None and kind != "harmonic":
        first = next(iter(drive_data), "") if isinstance(drive_data, Mapping) else ""
        raise CaseError(f"drive.{first}".rstrip("."), f'applies only with motion.kind = '
                        f'"harmonic" (got "{kind}"): an impulsive start has no joint drive to '
                        "price")
    vals = {section: _section_values(data, section, kind) for section in SCHEMA}
    joints: tuple[Any, ...] = ()
    if joints_data is not None:  # free joints, validated by caudal.config.joints
        joints = joints_from_dict(joints_data, kind)

    fluid = Fluid(**vals["fluid"])
    per_metre: dict[str, Any] = {"mass": None, "inertia": None}  # None: the fin's given whole
    foil = Foil(**(per_metre | vals["foil"]))
    drive: tuple[tuple[str, Any], ...] = ()
    if drive_data is not None:  # motor tables, validated by caudal.config.motors
        drive = drive_from_dict(drive_data, foil.span)
    physics = _span_physics(data, foil, Physics(**vals["physics"]))
    if foil.profile == "naca" and foil.thickness > NACA_MAX_THICKNESS:
        raise CaseError("foil.thickness", f'must be <= {NACA_MAX_THICKNESS:g} with profile = '
                        f'"naca" (got {foil.thickness!r}): the fitted map is not accurate beyond')
    if foil.profile == "naca" and foil.chord > NACA_MAX_CHORD:
        raise CaseError("foil.chord", f'must be <= {NACA_MAX_CHORD:g} m with profile = "naca" '
                        f"(got {foil.chord!r}): the fitted map's series, scaled by chord^n, "
                        "overflows beyond")
    check_free_joint_options(joints, foil.profile, physics.viscous_drag,
                             physics.leading_edge_shedding)
    num = vals["numerics"]
    motion: CaseMotion
    if kind == "harmonic":
        if "cycles" in num:  # static check first: needs no kinematics
            _check_average(num, num["cycles"], "cycles")
        resolve, given_motion = motion_values(vals["motion"], data.get("motion", {}), joints)
        h0, theta0, frequency, phase = resolve_harmonic(fluid, foil, resolve)
        motion = HarmonicMotion(h0, theta0, frequency, phase)
        motion_keys = tuple(given_motion.items())
        period = 1.0 / frequency
        duration = num["cycles"] * period if "cycles" in num else num["duration"]
        if "steps_per_cycle" in num:
            time_step = period / num["steps_per_cycle"]
        else:
            time_step = num["time_step"]
            if period / time_step < MIN_STEPS_PER_CYCLE * (1 - 1e-12):
                raise CaseError(
                    "numerics.time_step",
                    f"gives {period / time_step:.3g} steps per cycle; allowed: "
                    f"<= period / {MIN_STEPS_PER_CYCLE} = {period / MIN_STEPS_PER_CYCLE:.4g} s "
                    f"(got {time_step!r})",
                )
        # the integer the user gave, not duration / period (which may round to 2.9999999999999996)
        cycles: float | None = float(num["cycles"]) if "cycles" in num else duration / period
        assert cycles is not None
        _check_average(num, cycles, "cycles" if "cycles" in num else "duration")
        steps_per_cycle: float | None = period / time_step
    else:
        motion = ImpulsiveStart(math.radians(vals["motion"]["alpha_deg"]))
        motion_keys = tuple(vals["motion"].items())
        travel_time = foil.chord / fluid.speed
        duration = num["chords"] * travel_time if "chords" in num else num["duration"]
        if "steps_per_chord" in num:
            time_step = travel_time / num["steps_per_chord"]
        else:
            time_step = num["time_step"]
        cycles, steps_per_cycle = None, None
    if time_step > duration * (1 + 1e-12):
        raise CaseError(
            "numerics.time_step",
            f"must be <= the simulated time {duration:.4g} s (got {time_step!r})",
        )
    # every [numerics] key outside the exclusive groups is a field of the same name
    # (None where it does not apply to the motion kind)
    plain: dict[str, Any] = {
        name: num.get(name)
        for name in SCHEMA["numerics"]
        if group_of("numerics", name) is None
    }
    numerics = Numerics(
        duration=float(duration),
        time_step=float(time_step),
        steps=_step_count(duration, time_step),
        cycles=cycles,
        steps_per_cycle=steps_per_cycle,
        specified=tuple(num.items()),
        **plain,
    )
    robot = None if robot_data is None else robot_from_dict(robot_data, base)
    if robot is not None:
        _check_robot(robot, foil, kind, data.get("motion", {}), fluid.speed,
                     {j.name for j in joints})
        check_free_swimming(robot, foil, physics, joints)
    return Case(fluid, foil, motion, numerics, motion_keys, drive, joints, physics, robot)


def _check_robot(robot: Robot, foil: Foil, kind: str, given_motion: Mapping[str, Any],
                 speed: float, free: set[str]) -> None:
    """A robot needs the fin's span, a prescribed forward speed ``speed`` [m/s] inside its drag
    table; a self-propelled one a motion that does not depend on the forward speed it is to
    find. A free joint's ``[motion]`` keys do not apply (its motion is an outcome: a passive yaw
    needs neither ``alpha0_deg`` nor ``theta0_deg``)."""
    if foil.span is None:
        raise CaseError("robot", "needs foil.span (the fin's span): the whole fin's thrust is "
                        "what drives the body")
    if not robot.self_propelled:  # (a self-propelled robot's first guess: self_propel checks)
        check_drag_speed(robot, speed)
        return
    if kind != "harmonic":
        raise CaseError("robot.self_propelled", 'needs motion.kind = "harmonic"')
    for key, instead in SPEED_DEPENDENT_MOTION.items():
        if any(key in MOTION_KEYS[name] for name in free):
            continue
        group = group_of("motion", key)
        chosen = [k for k in (group.keys if group else ()) if k in given_motion]
        if key in given_motion or (not chosen and group and group.default_key(kind) == key):
            raise CaseError(f"motion.{key}", "depends on the forward speed, which a "
                            f"self-propelled robot finds (robot.self_propelled): give {instead}")


def _span_physics(data: Mapping[str, Any], foil: Foil, physics: Physics) -> Physics:
    """Check the planform keys against ``foil.span`` and resolve ``physics.finite_span``."""
    given = data.get("foil", {})
    _check_fin_inertia(given, foil)
    if foil.span is None:
        for key in ("planform", "taper"):
            if key in given and not (key == "planform" and given[key] == "rectangular"):
                raise CaseError(f"foil.{key}", "needs foil.span (the fin's span, tip to tip); "
                                "without it the foil is a 2-D section")
        for key in ("finite_span", "span_control"):
            if key in data.get("physics", {}) and not (key == "span_control"
                                                       and physics.span_control == "line"):
                raise CaseError(f"physics.{key}", "needs foil.span (the fin's span, tip to tip)")
        return physics
    if (foil.planform == "tapered") != (foil.taper is not None):
        raise CaseError("foil.taper", 'is required with foil.planform = "tapered" and refused '
                        f"with another planform (planform {show(foil.planform)}, taper "
                        f"{show(foil.taper) if foil.taper is not None else 'absent'})")
    model = physics.finite_span or "lifting_line"
    if model in ("lifting_line", "vortex_lattice"):
        if physics.leading_edge_shedding:
            raise CaseError("physics.finite_span", f'{show(model)} is not available with '
                            'physics.leading_edge_shedding yet; use "strip" (2-D sections, no '
                            "tip losses) or remove it")
    elif foil.planform != "rectangular":
        raise CaseError("physics.finite_span", '"strip" is the root section\'s 2-D loads times '
                        "the span, which is the fin only when every section has the root "
                        'chord: it takes foil.planform = "rectangular", not '
                        f'{show(foil.planform)}; use "lifting_line" (free joints and a '
                        "free-swimming robot included)")
    elif "span_control" in data.get("physics", {}) and physics.span_control != "line":
        raise CaseError("physics.span_control", 'is the lifting line\'s; "strip" sections have '
                        'no 3-D correction to place (remove it, or finite_span = '
                        '"lifting_line")')
    return replace(physics, finite_span=model)


FIN_INERTIA = {"fin_mass": ("mass", "fin_inertia"), "fin_inertia": ("inertia", "fin_mass")}
"""A whole fin's key -> the per-metre key it replaces and the whole fin's key it needs."""


def _check_fin_inertia(given: Mapping[str, Any], foil: Foil) -> None:
    """``foil.fin_mass`` and ``foil.fin_inertia`` (the whole fin's [kg, kg m^2]) need a span and
    each other: a fin's mass and inertia are both the whole fin's or both per metre of span
    (``foil.mass``, ``foil.inertia``), so that no key's unit depends on another key. Giving one
    with its per-metre key is the exclusive group's error (:data:`caudal.config.schema.GROUPS`)."""
    for key, (per_metre, partner) in FIN_INERTIA.items():
        if key not in given:
            continue
        if foil.span is None:
            raise CaseError(f"foil.{key}", f"needs foil.span (the fin's span, tip to tip): a "
                            f"2-D section has foil.{per_metre} per metre of span")
        if partner not in given:
            raise CaseError(f"foil.{key}", f"needs foil.{partner} with it: the fin's mass and "
                            "inertia are both the whole fin's (fin_mass [kg], fin_inertia "
                            "[kg m^2] about the pivot axis) or both per metre of span (mass, "
                            "inertia)")


def default_case() -> Case:
    """The embedded default case: the founding paper's foil and motion at St_TE = 0.30."""
    return case_from_dict({})
