"""Case-file joints: ``[joints.sway]`` / ``[joints.yaw]`` in mode "prescribed" or "free".

A joint in mode ``"free"`` is moved by its drive through springs instead of following
``[motion]`` (the time marching is :mod:`caudal.flow.coupled`, run by
:mod:`caudal.simulation.free`). Every key, its default, allowed values, unit and meaning is
declared once, in :data:`JOINT_SCHEMA` (``docs/case-file.md`` is written from it by
:mod:`caudal.pages.schema`). :func:`caudal.config.case_from_dict` calls :func:`joints_from_dict`
for the ``joints`` section and :func:`motion_values` to resolve ``[motion]`` without the free
coordinates.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from caudal.config.keys import ANY, NON_NEGATIVE, Key, choice, coerce, interval, typename
from caudal.errors import CaseError

__all__ = ["MODES", "JOINT_SCHEMA", "MOTION_KEYS", "JointSpec", "joints_from_dict",
           "motion_values", "check_free_joint_options", "joint_key", "set_joint_value",
           "joint_mode", "not_applying", "drop_inapplicable", "applicable"]

MODES = ("prescribed", "free")


def _joint_schema(name: str) -> dict[str, Key]:
    sway = name == "sway"
    lin, per = ("N/m", "m") if sway else ("N m/rad", "m")
    amp_key = "actuator_amplitude" if sway else "actuator_amplitude_deg"
    return {
        "mode": Key(str, "prescribed", choice(*MODES), "-",
                    "prescribed: the coordinate comes from [motion]; free: it obeys the foil's "
                    "equation of motion under the water's load and its springs."),
        "parallel_stiffness": Key(float, 0.0, NON_NEGATIVE, f"{lin} per {per}",
                                  "Spring from the body to the foil."),
        "damping": Key(float, 0.0, NON_NEGATIVE, f"{lin.replace('/', ' s/')} per {per}",
                       "Damper from the body to the foil."),
        "series_stiffness": Key(float, 0.0, NON_NEGATIVE, f"{lin} per {per}",
                                "Spring from the actuator to the foil (0 = no actuator)."),
        amp_key: Key(float, 0.0, NON_NEGATIVE if sway else interval(0, 90, hi_open=True),
                     "m" if sway else "deg",
                     "Actuator amplitude A, x_a = A cos(w t + phase) at the motion frequency "
                     "(0 = a passive joint)."),
        "actuator_phase_deg": Key(float, 0.0, ANY, "deg",
                                  "Actuator phase against the sway reference cos(w t)."),
    }


JOINT_SCHEMA: dict[str, dict[str, Key]] = {name: _joint_schema(name) for name in ("sway", "yaw")}
"""joint -> key -> :class:`caudal.config.keys.Key`: the single source of truth of ``[joints.*]``."""


MOTION_KEYS = {"sway": ("h_star", "h0"), "yaw": ("alpha0_deg", "theta0_deg", "phase_deg")}
"""``[motion]`` keys that set each joint's prescribed motion (errors when the joint is free)."""


@dataclass(frozen=True)
class JointSpec:
    """A free joint as the case gives it (SI units).

    Attributes
    ----------
    name : str
        ``"sway"`` or ``"yaw"``.
    parallel_stiffness, damping, series_stiffness : float
        k, c, k_s per unit span ([N/m, N s/m, N/m] per m for sway; [N m/rad, N m s/rad,
        N m/rad] per m for yaw).
    actuator_amplitude : float
        A [m] or [rad].
    actuator_phase : float
        Phase [rad].
    specified : tuple of (str, object)
        The keys as the case gave them (defaults filled in), for :meth:`to_dict`.
    """

    name: str
    parallel_stiffness: float
    damping: float
    series_stiffness: float
    actuator_amplitude: float
    actuator_phase: float
    specified: tuple[tuple[str, Any], ...]

    def to_dict(self) -> dict[str, Any]:
        return dict(self.specified)


def _joint_values(name: str, given: Any) -> dict[str, Any]:
    if not isinstance(given, Mapping):
        raise CaseError(f"joints.{name}", f"must be a table [joints.{name}] "
                        f"(got {typename(given)})")
    schema = JOINT_SCHEMA[name]
    values: dict[str, Any] = {}
    for key, raw in given.items():
        dotted = f"joints.{name}.{key}"
        if key not in schema:
            raise CaseError(dotted, f"unknown key; allowed in [joints.{name}]: "
                            + ", ".join(schema))
        values[key] = coerce(dotted, schema[key], raw)
    mode = values.get("mode", "prescribed")
    if mode == "prescribed":
        for key in values:
            if key != "mode":
                raise CaseError(f"joints.{name}.{key}",
                                f'applies only with joints.{name}.mode = "free"')
    return {key: values.get(key, spec.default) for key, spec in schema.items()}


def joints_from_dict(data: Any, kind: str) -> tuple[JointSpec, ...]:
    """Validate the ``joints`` section; return the free joints (prescribed ones need nothing).

    Raises
    ------
    caudal.errors.CaseError
        Naming the dotted key: an unknown joint or key, a bad value, a key that applies only to a
        free joint, an actuator without a series spring, a free joint under an impulsive start.
    """
    if not isinstance(data, Mapping):
        raise CaseError("joints", f"must be a table of joints (got {typename(data)})")
    out = []
    for name, given in data.items():
        if name not in JOINT_SCHEMA:
            raise CaseError(f"joints.{name}", "unknown joint; allowed: [joints.sway], "
                            "[joints.yaw]")
        values = _joint_values(name, given)
        if values["mode"] != "free":
            continue
        if kind != "harmonic":
            raise CaseError(f"joints.{name}.mode", f'"free" needs motion.kind = "harmonic" '
                            f'(the actuator moves at the motion frequency; got "{kind}")')
        amp_key = "actuator_amplitude" if name == "sway" else "actuator_amplitude_deg"
        if values[amp_key] != 0 and values["series_stiffness"] == 0:
            raise CaseError(f"joints.{name}.{amp_key}",
                            f"needs joints.{name}.series_stiffness > 0: the actuator drives the "
                            f"foil through the series spring (got {values[amp_key]!r})")
        amp = values[amp_key] if name == "sway" else math.radians(values[amp_key])
        out.append(JointSpec(name, values["parallel_stiffness"], values["damping"],
                             values["series_stiffness"], float(amp),
                             math.radians(values["actuator_phase_deg"]),
                             tuple(values.items())))
    return tuple(out)


def motion_values(values: dict[str, Any], given: Mapping[str, Any],
                  joints: tuple[JointSpec, ...]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``[motion]`` values to resolve, and to write back, when some joints are free.

    A free joint's coordinate is an outcome: its keys in ``[motion]`` are errors, its prescribed
    amplitude is resolved as 0, and neither the frequency nor the yaw amplitude may depend on it
    (``st_te`` needs the yaw and sway amplitudes, ``st`` the sway amplitude, and ``alpha0_deg``,
    the default of the yaw amplitude, the sway amplitude: with a free sway it would silently
    give a yaw of -alpha0).

    Returns
    -------
    resolve : dict
        Values for :func:`caudal.config.parse.resolve_harmonic`.
    specified : dict
        The same without the free joints' keys (what
        :meth:`caudal.config.model.Case.to_dict` writes).
    """
    free = {j.name for j in joints}
    if not free:
        return values, values
    for name in sorted(free):
        for key in MOTION_KEYS[name]:
            if key in given:
                raise CaseError(f"motion.{key}", f'does not apply when joints.{name}.mode = '
                                f'"free" (the {name} is an outcome of the drive); remove it')
    # keys resolved from a prescribed amplitude: (joints that block them, what to give instead)
    needs = {"st_te": (free, "frequency"), "st": (free & {"sway"}, "frequency"),
             "alpha0_deg": (free & {"sway"} if "yaw" not in free else set(), "theta0_deg")}
    for key, (blocking, instead) in needs.items():
        if key in values and blocking:
            what = " and ".join(sorted(blocking))
            target = f"motion.{key}" if key in given else f"motion.{instead}"
            raise CaseError(target, f"must be given (as motion.{instead}) when the {what} "
                            f"joint is free: {key} depends on the prescribed amplitude")
    specified = {k: v for k, v in values.items()
                 if not any(k in MOTION_KEYS[name] for name in free)}
    resolve = dict(specified)
    if "sway" in free:
        resolve["h0"] = 0.0
    if "yaw" in free:
        resolve.update(theta0_deg=0.0, phase_deg=0.0)
    return resolve, specified


def check_free_joint_options(joints: tuple[JointSpec, ...], profile: str, viscous_drag: bool,
                             leading_edge_shedding: bool) -> None:
    """Refuse the options the coupled foil-spring-water scheme does not have.

    Raises
    ------
    caudal.errors.CaseError
        With free joints: ``foil.profile = "naca"`` (its trailing edge releases vortices by the
        rule of the body's motion; the coupled scheme has the cusp's local rule only),
        ``physics.viscous_drag`` (the joint dynamics would not feel the drag) and
        ``physics.leading_edge_shedding`` (the coupled scheme sheds at the trailing edge only).
    """
    if not joints:
        return
    where = " and ".join(f"joints.{j.name}" for j in joints)
    if profile == "naca":
        raise CaseError("foil.profile", f'"naca" is not available with a free joint ({where}) '
                        'yet: the coupled scheme releases vortices by the Joukowski cusp\'s rule '
                        'only; use profile = "joukowski"')
    if viscous_drag:
        raise CaseError("physics.viscous_drag", f"is not available with a free joint ({where}) "
                        "yet: the joint dynamics would not feel the drag")
    if leading_edge_shedding:
        raise CaseError("physics.leading_edge_shedding", f"is not available with a free joint "
                        f"({where}): the coupled scheme sheds at the trailing edge only")


def joint_key(dotted: str) -> Key:
    """The :class:`caudal.config.keys.Key` of ``joints.<joint>.<key>`` (for ``--set`` overrides)."""
    parts = dotted.split(".")
    if len(parts) != 3 or parts[1] not in JOINT_SCHEMA:
        raise CaseError(dotted, "expected joints.sway.KEY or joints.yaw.KEY")
    schema = JOINT_SCHEMA[parts[1]]
    if parts[2] not in schema:
        raise CaseError(dotted, f"unknown key; allowed in [joints.{parts[1]}]: "
                        + ", ".join(schema))
    return schema[parts[2]]


def joint_mode(data: Mapping[str, Any], name: str) -> str:
    """The mode of joint ``name`` in a case dict (``"prescribed"`` when it gives none)."""
    joints = data.get("joints", {})
    table = joints.get(name, {}) if isinstance(joints, Mapping) else {}
    return str(table.get("mode", "prescribed")) if isinstance(table, Mapping) else "prescribed"


def not_applying(name: str, mode: str) -> frozenset[str]:
    """Every dotted key that does not apply to joint ``name`` in ``mode``: a free joint's
    ``[motion]`` keys (:data:`MOTION_KEYS`: its motion is an outcome), and a prescribed joint's
    ``[joints.<name>]`` keys other than ``mode`` (its springs act only when free)."""
    if mode == "free":
        return frozenset(f"motion.{k}" for k in MOTION_KEYS[name])
    return frozenset(f"joints.{name}.{k}" for k in JOINT_SCHEMA[name] if k != "mode")


def drop_inapplicable(data: dict[str, Any], name: str, mode: str,
                      keep: Iterable[str] = ()) -> None:
    """Remove from a case dict the keys that do not apply to joint ``name`` in ``mode``
    (:func:`not_applying`), except those in ``keep``: a mode set by an override replaces the
    base's description of the other mode, as a key of an exclusive group replaces the group's
    others."""
    for dotted in not_applying(name, mode) - set(keep):
        section, _, key = dotted.partition(".")
        table = data.get(section, {})
        if section == "joints":
            table = table.get(name, {}) if isinstance(table, Mapping) else {}
            key = key.partition(".")[2]
        if isinstance(table, dict):
            table.pop(key, None)


def applicable(data: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` (``{"section.key": value}``) less the keys that do not apply to the joints'
    modes (:func:`not_applying`), as ``values`` set them or the case dict ``data`` gives them: a
    design's variable of the prescribed yaw (``motion.theta0_deg``) at a point where the yaw is
    free, or of the free yaw's spring where it is prescribed."""
    dropped = frozenset().union(*(
        not_applying(name, str(values.get(f"joints.{name}.mode", joint_mode(data, name))))
        for name in JOINT_SCHEMA))
    return {dotted: value for dotted, value in values.items() if dotted not in dropped}


def set_joint_value(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``joints.<joint>.<key>`` in a case dict (validated later, by case_from_dict)."""
    joint_key(dotted)
    _, joint, key = dotted.split(".")
    joints = data.setdefault("joints", {})
    if not isinstance(joints, dict):
        raise CaseError("joints", f"must be a table of joints (got {typename(joints)})")
    table = joints.setdefault(joint, {})
    if not isinstance(table, dict):
        raise CaseError(f"joints.{joint}", f"must be a table [joints.{joint}] "
                        f"(got {typename(table)})")
    table[key] = value
