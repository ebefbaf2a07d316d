"""One registry of output quantities: name, unit, long name and the founding paper's equation.

Every scalar of ``summary.json``, every column of ``timeseries.csv`` and ``cycle.csv``, every
variable of the netCDF files and every label of the figures takes its unit and description from
here; nothing guesses a unit from the ending of a name.

Units are SI, per unit span for 2-D quantities, written as UDUNITS strings (``"1"`` for a
non-dimensional number, ``""`` for a text label). Equation numbers refer to the founding paper
(Power reduction by controlling joint compliance for the propulsion of a biomimetic underwater
vehicle, IFAC 2008).

Adding a quantity is one line in :data:`caudal.quantities.entries._ENTRIES` (or one call of
:func:`register` beside the code that computes it)::

    register("P_motor", "W/m", "electrical power drawn by the motor, per unit span", "")

Names
-----
A name is looked up as given first. Names that carry context, such as the flattened sweep names
``lateral_constant_saved_fraction`` or the dotted ``lateral.constant.saved_fraction``, are split
into explicit prefixes (a joint: ``lateral``/``rotational``; a drive scheme:
``rigid``/``constant``/``variable``/``optimal``; a group: ``numerics``, ``checks``), and the
rest is looked up with the most specific context first: ``<joint>.<scheme>.<rest>``,
``<joint>.scheme.<rest>``, ``<joint>.<rest>``, ``scheme.<rest>``, ``<rest>`` (a group's names
only as ``<group>.<rest>``). Only registered entries are ever returned.

Every output is declared here, so that readers of stored results (a resumed sweep, ``caudal plot
map``) find every name without importing the physics; a name that is not registered is an error
wherever an output is written.

The registry itself is :mod:`caudal.quantities.registry`, its entries
:mod:`caudal.quantities.entries` and the look-up of names :mod:`caudal.quantities.lookup`;
their public names are re-exported here.
"""

from __future__ import annotations

from caudal.quantities.entries import CHECKS as CHECKS  # importing it fills the registry
from caudal.quantities.lookup import (
    PER_SPAN,
    flatten,
    label,
    long_name,
    per_span,
    quantity,
    unit,
    units_for,
    units_of,
    whole_fin_of,
    whole_fin_unit,
)
from caudal.quantities.registry import JOINTS, QUANTITIES, SCHEMES, Quantity, register

__all__ = [
    "Quantity",
    "QUANTITIES",
    "JOINTS",
    "SCHEMES",
    "register",
    "quantity",
    "unit",
    "long_name",
    "label",
    "units_of",
    "flatten",
    "PER_SPAN",
    "per_span",
    "whole_fin_unit",
    "whole_fin_of",
    "units_for",
]
