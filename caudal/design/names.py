"""A design's output names checked before any work: known, unambiguous, and made by its base
case.

An objective or constraint names a column of the sweep table (``caudal.sweep.flatten_summary``
of ``summary.json``). Those columns exist only once a case has run, but every one of them is a
registered quantity (:mod:`caudal.quantities`), and the groups a case's summary holds follow
from the case: a battery table needs ``[drive.*]`` tables, a range a battery capacity, the
self-propulsion table a self-propelled robot, and so on. :func:`check_output` resolves a name
against the registry as :func:`caudal.design.spec.resolve_output` does against a table (the
name, its dotted form with ``_``, or the one name ending in ``_<name>``) and refuses an unknown
or ambiguous name, listing what it could mean, or a name the base case cannot make, saying what
it needs. On a free-swimming robot a name both its battery table and its ``free_swimming``
table hold (``range``) is the free body's (:func:`free_reading`). A name of a joint's drive
scheme (``lateral_rigid_electrical_energy``) or of the case (``case_motion_h0``) is looked up
with its context; the run's own resolution still applies.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable

from caudal.config.model import Case
from caudal.errors import CaseError
from caudal.quantities import JOINTS, QUANTITIES, quantity

__all__ = ["check_output", "registered_outputs", "free_reading"]

_TIMESERIES_ONLY = {"t", "h", "theta", "X", "Y", "M", "hdot", "thetadot", "te_y", "shed_gamma",
                    "leading_gamma", "lesp", "F_i", "M_i", "F_a", "M_a", "h_a", "theta_a",
                    "span_circulation", "span_onset", "span_X", "span_Y", "span_M", "station_z",
                    "station_chord"}
"""Registered columns of the time series and the cycle tables, never a summary's scalar."""


def registered_outputs() -> list[str]:
    """Every registered output name, flattened with ``_`` (as the sweep table's columns)."""
    return sorted({name.replace(".", "_") for name in QUANTITIES
                   if name not in _TIMESERIES_ONLY and not name.startswith("P_")
                   and not name.startswith(("I_", "V_"))})


def _free_swimming(case: Case) -> bool:
    return case.robot is not None and case.robot.free_swimming


def free_reading(flat: str, ends: list[str], free: bool) -> list[str]:
    """The readings ``ends`` of the flattened name ``flat`` that a summary's group narrows: on
    a free-swimming robot (``free``) a name both the battery table and the ``free_swimming``
    table hold (``range``, ``endurance``, ``cost_of_transport``, ``energy_per_metre``) is the
    free body's, with its recoil (``battery.range`` names the clamped twin's); without one it
    is never the free body's."""
    mine = f"free_swimming_{flat}"
    if mine not in ends:
        return ends
    if not free:
        return [n for n in ends if n != mine]
    return [mine] if all(n in (mine, f"battery_{flat}") for n in ends) else ends


_NEEDS: tuple[tuple[Callable[[str], bool], Callable[[Case], bool], str], ...] = (
    (lambda n: n.startswith("battery_"), lambda c: bool(c.drive),
     "a battery table: [drive.sway] and [drive.yaw] tables"),
    (lambda n: n in ("battery_range", "battery_endurance"),
     lambda c: c.robot is not None and c.robot.battery_capacity is not None,
     "robot.battery_capacity"),
    (lambda n: n == "battery_cost_of_transport",
     lambda c: c.robot is not None and c.robot.mass is not None, "robot.mass"),
    (lambda n: n.startswith("self_propulsion_"),
     lambda c: c.robot is not None and c.robot.self_propelled, "robot.self_propelled = true"),
    (lambda n: n == "body_drag", lambda c: c.robot is not None and c.robot.has_drag,
     "the robot's drag: robot.drag_area or robot.drag_table"),
    (lambda n: n.startswith("span_") or n in ("aspect_ratio", "planform_area", "thrust_per_span",
                                              "power_per_span"),
     lambda c: c.foil.span is not None, "a fin: foil.span"),
    (lambda n: n.startswith("free_swimming_"), _free_swimming,
     "a free-swimming robot: robot.free_swimming = true"),
    (lambda n: n.startswith(("realised_", "free_joints_")), lambda c: bool(c.joints),
     "a free joint: [joints.sway] or [joints.yaw] with mode = \"free\""),
    (lambda n: "electrical" in n.split("_") or n.startswith(tuple(f"{j}_best" for j in JOINTS)),
     lambda c: bool(c.drive), "[drive.*] tables (a joint's battery energy)"),
)
"""(which names, whether the case makes them, what it takes)."""


def _in_context(name: str) -> str:
    """A registered name as a column: a joint's drive-scheme quantities with their context."""
    if name.startswith(("electrical_", "scheme_")):
        return f"<joint>_<scheme>_{name.removeprefix('scheme_')} (e.g. lateral_rigid_" \
               f"{name.removeprefix('scheme_')})"
    if name.startswith("best_"):
        return f"<joint>_{name} (e.g. lateral_{name})"
    return name


def _resolve(name: str, where: str, names: list[str], free: bool = False) -> str:
    flat = name.replace(".", "_")
    if flat.startswith("case_"):
        return flat
    if flat in names:
        return flat
    try:  # a name with its joint and scheme (lateral_rigid_electrical_energy)
        quantity(flat)
        if flat.startswith(tuple(f"{j}_" for j in JOINTS)):
            return flat
    except KeyError:
        pass
    ends = free_reading(flat, [n for n in names if n.endswith("_" + flat)], free)
    if len(ends) == 1:
        return ends[0]
    if ends:
        shown = [_in_context(n) for n in ends]
        raise CaseError(where, f"{name!r} is ambiguous; it may be any of {', '.join(shown)}")
    close = difflib.get_close_matches(flat, names, n=6, cutoff=0.6)
    close += [n for n in names if flat in n and n not in close][:6]
    hint = f"; did you mean {', '.join(close)}?" if close else (
        " (a name of summary.json, flattened with _, e.g. battery_thrust_per_power, or its "
        "last part)")
    raise CaseError(where, f"no output named {name!r}{hint}")


def check_output(name: object, where: str, case: Case) -> str:
    """The registered output ``name`` means (flattened), checked against the base ``case``.

    Raises
    ------
    caudal.errors.CaseError
        Naming ``where`` (``objectives.maximize``, ``constraints.<name>``): a name that is no
        string, unknown (with the nearest names), ambiguous (with every reading), or one the
        base case does not make (with what it needs).
    """
    if not isinstance(name, str) or not name.strip():
        raise CaseError(where, f"must name an output, as a string (got {name!r})")
    resolved = _resolve(name, where, registered_outputs(), _free_swimming(case))
    missing = [needs for applies, made, needs in _NEEDS if applies(resolved) and not made(case)]
    if missing:
        raise CaseError(where, f"{name!r} ({resolved}) is not made by this base case: it "
                        f"needs {'; and '.join(missing)}")
    return resolved
