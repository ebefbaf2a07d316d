"""The registry of output quantities: :class:`Quantity`, :data:`QUANTITIES` and :func:`register`.

Also the joints, drive schemes, sub-tables and groups that qualify a registered name
(:mod:`caudal.quantities`, section Names). The entries are in :mod:`caudal.quantities.entries`,
the look-up of a name in :mod:`caudal.quantities.lookup`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Quantity", "QUANTITIES", "JOINTS", "SCHEMES", "register"]

JOINTS = ("lateral", "rotational")
SCHEMES = ("rigid", "constant", "variable", "optimal", "parallel", "parallel_variable",
           "series_parallel", "series_parallel_variable")
_SCHEMES_LONGEST_FIRST = tuple(sorted(SCHEMES, key=len, reverse=True))
_SUBTABLES = ("electrical", "best")
"""Tables nested in a joint's design: a scheme's battery energy, the joint's best drive."""
_GROUPS = ("numerics", "checks", "span", "battery", "self_propulsion", "free_swimming")


@dataclass(frozen=True)
class Quantity:
    """One output quantity.

    Attributes
    ----------
    name : str
        Registry key (possibly qualified by a context, e.g. ``lateral.compliance_opt``).
    unit : str
        UDUNITS unit string; ``"1"`` non-dimensional, ``""`` a text label.
    long_name : str
        CF-style description, without the unit.
    equation : str
        Equation(s) of the founding paper it implements (``"Eq. 5"``), or ``""``.
    symbol : str
        Short symbol for axis labels (defaults to the last part of the name).
    """

    name: str
    unit: str
    long_name: str
    equation: str = ""
    symbol: str = ""

    @property
    def label(self) -> str:
        """Axis label: ``symbol [unit]``, ``[-]`` for a non-dimensional number."""
        unit_text = "-" if self.unit in ("", "1") else self.unit
        return f"{self.symbol or self.name.rpartition('.')[2]} [{unit_text}]"

    @property
    def description(self) -> str:
        """The long name followed by the equation reference, if any."""
        return f"{self.long_name} ({self.equation})" if self.equation else self.long_name


QUANTITIES: dict[str, Quantity] = {}
"""Every registered quantity by name; filled by :func:`register`."""


def register(name: str, unit: str, long_name: str, equation: str = "",
             symbol: str = "") -> Quantity:
    """Add one quantity to :data:`QUANTITIES` and return it.

    Raises
    ------
    ValueError
        If ``name`` is already registered with a different definition.
    """
    entry = Quantity(name, unit, long_name, equation, symbol)
    known = QUANTITIES.get(name)
    if known is not None and known != entry:
        raise ValueError(f"quantity {name!r} is already registered as {known}")
    QUANTITIES[name] = entry
    return entry
