"""The look-up of an output name in the registry: its entry, unit, long name and label.

A name is looked up as given first, then with its joint, drive scheme and group prefixes
split off, most specific context first (:mod:`caudal.quantities`, section Names); and whether
it is per unit span in a 2-D run and the whole fin's with a span (:data:`PER_SPAN`). Also the
one flattener of caudal's summaries (:func:`flatten`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from caudal.quantities.registry import (
    _GROUPS,
    _SCHEMES_LONGEST_FIRST,
    _SUBTABLES,
    JOINTS,
    QUANTITIES,
    Quantity,
)

__all__ = ["quantity", "unit", "long_name", "label", "units_of", "flatten", "PER_SPAN",
           "per_span", "whole_fin_unit", "whole_fin_of", "units_for"]


# --------------------------------------------------------------------------------------------
# a fin with a span: the run's own loads are the whole fin's
# --------------------------------------------------------------------------------------------

PER_SPAN = frozenset({
    "thrust", "power", "Y_mean", "M_mean", "Y1_amplitude", "M1_amplitude",
    "X", "Y", "M", "F_i", "M_i", "F_a", "M_a", "P_al_rigid", "P_ar_rigid", "P_al_constant",
    "P_ar_constant"})
"""The run's loads, powers and their summary figures: per unit span [N/m, N m/m, W/m] for a
2-D section, the whole fin's [N, N m, W] when the case has a span (``foil.span``)."""
PER_SPAN = PER_SPAN | {f"free_joints{_s}{_j}{_s}{_n}" for _s in (".", "_") for _j in ("sway", "yaw")
                       for _n in ("actuator_power", "actuator_work_per_cycle",
                                  "actuator_positive_work_per_cycle", "series_load_amplitude")}
"""... and the free joints' drive energies and series-spring loads (the whole fin's with a
span, :mod:`caudal.simulation.free_fin`)..."""
PER_SPAN = PER_SPAN | {
    "foil_work", "positive_work", "negative_work", "net_work", "tuning_work",
    "tuning_positive_work", "scheme.cost", "best.cost", "scheme.power", "scheme.tuning_power",
    *(f"{_j}.{_n}" for _j in JOINTS for _n in (
        "compliance_opt", "compliance_constant", "compliance_direct", "load",
        "scheme.compliance", "scheme.rms_load", "scheme.stiffness", "stiffness_opt",
        "stiffness_rms", "electrical.stiffness", "electrical.compliance"))}
"""... and the spring designs of both joints (``lateral.*``, ``rotational.*``, ``cycle.csv``):
their works, loads, compliances and stiffnesses, designed on the run's own loads
(:mod:`caudal.simulation.run`). A name is per span when the registry entry it resolves to
(:func:`quantity`) is one of these, so ``lateral.constant.positive_work`` and the flattened
``lateral_constant_positive_work`` of a sweep are per span alike; the battery's energies
(``electrical.*``, ``best.energy``, ``best.power``) are the whole span's in every run."""
_WHOLE = {"N/m": "N", "N m/m": "N m", "W/m": "W", "J/m": "J", "m/(N/m)": "m/N",
          "rad/(N m/m)": "rad/(N m)", "(N/m)/m": "N/m", "(N m/m)/rad": "N m/rad"}
"""A per-span unit -> the whole fin's."""


def whole_fin_of(summary: Mapping[str, Any]) -> bool:
    """Whether a summary's loads are the whole fin's: its ``whole_fin`` entry, which the result
    sets once (:attr:`caudal.simulation.CaseResult.whole_fin`); a summary written before that
    entry existed is a fin's when it has an ``aspect_ratio``. Every reader of a summary (the
    ``units`` table, the printout, ``design.md``, ``caudal compare``) decides here."""
    if "whole_fin" in summary:
        return bool(summary["whole_fin"])
    return "aspect_ratio" in summary


def units_for(names: Iterable[str], whole_fin: bool) -> dict[str, str]:
    """``{name: unit}`` of a run whose loads are the whole fin's (``whole_fin``) or per metre
    of span (KeyError on the first unknown name)."""
    return {name: unit(name, whole_fin) for name in names}


def whole_fin_unit(name: str, unit_of_name: str) -> str:
    """The unit of ``name`` in a run with a span: that of the whole fin for :data:`PER_SPAN`
    quantities (``N/m`` -> ``N``, ``(N m/m)/rad`` -> ``N m/rad``, ...), else ``unit_of_name``
    unchanged."""
    return _WHOLE.get(unit_of_name, unit_of_name) if per_span(name) else unit_of_name


def per_span(name: str) -> bool:
    """Whether ``name`` is per unit span in a 2-D run and the whole fin's with a span: the
    registry entry it resolves to is in :data:`PER_SPAN` (False for an unknown name)."""
    try:
        return _lookup(name)[0].name in PER_SPAN
    except KeyError:
        return False


# --------------------------------------------------------------------------------------------
# look-up
# --------------------------------------------------------------------------------------------


def _strip(name: str, prefixes: Iterable[str]) -> tuple[str, str]:
    """``(prefix, rest)`` if ``name`` starts with one of ``prefixes`` and ``.`` or ``_``."""
    for prefix in prefixes:
        for sep in (".", "_"):
            if name.startswith(prefix + sep) and len(name) > len(prefix) + 1:
                return prefix, name[len(prefix) + 1:]
    return "", name


def _candidates(name: str) -> tuple[list[str], str, str]:
    """Registry keys to try for ``name``, most specific first; and its joint and scheme."""
    group, rest = _strip(name, _GROUPS)
    if group:
        return [f"{group}.{rest}"], "", ""
    joint, rest = _strip(name, JOINTS)
    scheme, rest = _strip(rest, _SCHEMES_LONGEST_FIRST)
    sub, tail = _strip(rest, _SUBTABLES)
    if sub:  # "electrical_energy" (flattened) and "electrical.energy" (dotted) alike
        rest = f"{sub}.{tail}"
    keys = []
    if joint and scheme:
        keys += [f"{joint}.{scheme}.{rest}", f"{joint}.scheme.{rest}"]
    if joint:
        keys.append(f"{joint}.{rest}")
    if scheme:
        keys.append(f"scheme.{rest}")
    if joint or scheme:
        keys.append(rest)
    return keys, joint, scheme


def _lookup(name: str) -> tuple[Quantity, str, str]:
    if name in QUANTITIES:
        return QUANTITIES[name], "", ""
    keys, joint, scheme = _candidates(name)
    for key in keys:
        if key in QUANTITIES:
            return QUANTITIES[key], joint, scheme
    raise KeyError(f"no registered quantity {name!r} (caudal.quantities)")


def quantity(name: str) -> Quantity:
    """The registry entry of ``name`` (see the module notes on names).

    Raises
    ------
    KeyError
        If no registered entry matches.
    """
    return _lookup(name)[0]


def unit(name: str, whole_fin: bool = False) -> str:
    """Unit of ``name`` (UDUNITS string; ``"1"`` non-dimensional), of the whole fin with
    ``whole_fin`` (a run with a span: :data:`PER_SPAN`). KeyError if unknown."""
    registered = _lookup(name)[0].unit
    return whole_fin_unit(name, registered) if whole_fin else registered


def long_name(name: str, whole_fin: bool = False) -> str:
    """CF-style long name of ``name``, with its joint and drive scheme, and the paper's
    equation; of the whole fin with ``whole_fin`` (:data:`PER_SPAN`). KeyError if unknown.

    Examples
    --------
    A flattened sweep name, its joint and scheme spelled out::

        from caudal import long_name

        text = long_name("lateral_constant_saved_fraction")
        assert text.startswith("lateral joint, constant drive: energy saved against the rigid")
    """
    entry, joint, scheme = _lookup(name)
    if whole_fin and entry.name in PER_SPAN:
        text = entry.description.replace(" per unit span", "")
        if joint and scheme:
            text = f"{joint} joint, {scheme} drive: {text}"
        elif joint or scheme:
            text = f"{joint or scheme} {'joint' if joint else 'drive'}: {text}"
        return f"{text}, whole fin"
    if joint and scheme:
        return f"{joint} joint, {scheme} drive: {entry.description}"
    if joint or scheme:
        return f"{joint} joint: {entry.description}" if joint else \
            f"{scheme} drive: {entry.description}"
    return entry.description


def label(name: str) -> str:
    """Axis label of ``name``: ``symbol [unit]`` (``[-]`` for a pure number)."""
    return _lookup(name)[0].label


def flatten(table: Mapping[str, Any], sep: str = ".") -> dict[str, Any]:
    """Leaves of a nested summary by joined name: ``{"lateral.constant.saved_fraction": ...}``
    with ``sep = "."`` (the ``units`` table of ``summary.json``), or
    ``lateral_constant_saved_fraction`` with ``sep = "_"`` (sweep tables and the paper's study).

    The one flattener of caudal's summaries; ``version``, ``case`` and ``units`` are left out at
    the top, every other leaf is kept whatever its type.
    """
    out: dict[str, Any] = {}

    def walk(prefix: str, node: Mapping[str, Any]) -> None:
        for key, value in node.items():
            if not prefix and key in ("version", "case", "units"):
                continue
            name = f"{prefix}{key}"
            if isinstance(value, Mapping):
                walk(f"{name}{sep}", value)
            else:
                out[name] = value

    walk("", table)
    return out


def units_of(names: Iterable[str]) -> dict[str, str]:
    """``{name: unit}`` for every name (KeyError on the first unknown one)."""
    return {name: unit(name) for name in names}
