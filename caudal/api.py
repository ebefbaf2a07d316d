"""The Python API: build a case from keywords or a dict, run it, read a typed result.

    import caudal
    result = caudal.run(st_te=0.25, cycles=3)   # a case from keywords, simulated
    result.C_T, result.C_T.unit                 # a metric and its unit ("1": a pure number)
    result.timeseries["Y"].attrs["units"]       # "N/m" (per metre: a 2-D section)
    caudal.run(span=0.3, cycles=3).thrust.unit  # "N": a fin's loads are the whole fin's

:func:`make_case` validates a case exactly as a case file is validated (``docs/case-file.md``);
:func:`run` simulates it (:func:`caudal.simulation.simulate`) and wraps the outcome in a
:class:`Result`: metrics as attributes that carry their unit (:class:`Value`), the time series
as an :class:`xarray.Dataset`, the spring design of each joint, ``.write(folder)`` for a run
folder and ``.plot(kind)`` for the figures of :mod:`caudal.plots`. Units and long names come from
:mod:`caudal.quantities`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr
    from matplotlib.figure import Figure

    from caudal.config.model import Case
    from caudal.drive import JointDesign
    from caudal.simulation import CaseResult
    from caudal.simulation.metrics import Metrics

__all__ = ["make_case", "run", "Result", "Value",
           "PLOT_KINDS"]

PLOT_KINDS = ("forces", "actuator_power", "wake")
"""Figures :meth:`Result.plot` draws."""


# --------------------------------------------------------------------------------------------
# building a case
# --------------------------------------------------------------------------------------------


def _sections() -> dict[str, Mapping[str, Any]]:
    """Every section whose keys may be given by name: the schema's and ``robot``."""
    from caudal.config.robot import ROBOT_KEYS
    from caudal.config.schema import SCHEMA

    return {**SCHEMA, "robot": ROBOT_KEYS}


def _section_of(name: str) -> str:
    """The case section of a key name; a name two sections share (``mass``: foil and robot) is
    refused, listing its dotted names."""
    from caudal.errors import CaseError

    sections = [s for s, keys in _sections().items() if name in keys]
    if not sections:
        known = ", ".join(sorted({k for keys in _sections().values() for k in keys}))
        raise CaseError(name, f"unknown case key; known keys: {known}")
    if len(sections) > 1:
        raise CaseError(name, "ambiguous case key: give "
                        + " or ".join(f"{s}.{name}" for s in sections))
    return sections[0]


def make_case(data: Mapping[str, Any] | str | Path | Case | None = None, /,
              **keywords: Any) -> Case:
    """Build and validate a case from a dict, a case file or keywords.

    Parameters
    ----------
    data : mapping, str, Path, Case or None
        Nested sections as in a case file (``{"motion": {"st_te": 0.25}}``), the path of a
        TOML case file, an existing case, or None for the embedded default case.
    **keywords
        Case keys by name (``st_te=0.25``, ``cycles=3``, ``drag_area=1e-3``; a name two
        sections share, ``mass`` of ``foil`` and ``robot``, is refused: give it dotted), by
        dotted name (``**{"motion.st_te": 0.25}``), or whole sections (``motion={...}``,
        ``robot={...}``, ``joints={"yaw": {"mode": "free"}}``, ``drive={"sway": {...}}``). A
        relative ``robot.drag_table`` of a case file is read next to the file, as ``caudal run``
        reads it.
        A key of an exclusive group replaces the other keys of its group, as ``--set`` does
        (``frequency=1.0`` replaces a ``st_te`` given in ``data``).

    Returns
    -------
    caudal.config.Case

    Raises
    ------
    caudal.errors.CaseError
        For an unknown section or key, an invalid value (the message names the key), or
        ``data`` of another type.
    """
    from caudal.config.keys import typename
    from caudal.config.load import read_case_file
    from caudal.config.model import Case
    from caudal.config.overrides import apply_values
    from caudal.config.parse import case_from_dict
    from caudal.errors import CaseError

    folder = None  # where a relative robot.drag_table is read, as caudal run reads it
    if isinstance(data, Case):
        base: dict[str, Any] = data.to_dict()
    elif isinstance(data, str | Path):
        base = read_case_file(data)
        folder = Path(data).parent
    elif data is None or isinstance(data, Mapping):
        base = {k: dict(v) if isinstance(v, Mapping) else v for k, v in (data or {}).items()}
    else:
        raise CaseError("<case>", "must be a dict of sections, the path of a case file or a "
                        f"Case (got {typename(data)})")
    values: dict[str, Any] = {}
    for name, value in keywords.items():
        values.update(_keyword_values(name, value))
    return case_from_dict(apply_values(base, values), folder)


TABLES_OF_TABLES = ("joints", "drive")
"""Sections whose entries are tables themselves (``joints={"yaw": {...}}``)."""


def _keyword_values(name: str, value: Any) -> dict[str, Any]:
    """``{"section.key": value}`` of one keyword of :func:`make_case`."""
    from caudal.config.keys import typename
    from caudal.errors import CaseError

    sections = _sections()
    if name in sections or name in TABLES_OF_TABLES:
        if not isinstance(value, Mapping):
            raise CaseError(name, f"must be a table of keys (got {typename(value)})")
        if name in sections:
            return {f"{name}.{k}": v for k, v in value.items()}
        out: dict[str, Any] = {}
        for joint, table in value.items():
            if not isinstance(table, Mapping):
                raise CaseError(f"{name}.{joint}", f"must be a table of keys (got "
                                f"{typename(table)})")
            out.update({f"{name}.{joint}.{k}": v for k, v in table.items()})
        return out
    if "." in name:
        return {name: value}
    return {f"{_section_of(name)}.{name}": value}


def run(case: Mapping[str, Any] | str | Path | Case | None = None, /, *,
        progress: Callable[[float], None] | None = None, force: bool = False,
        **keywords: Any) -> Result:
    """Simulate one case: flow, metrics and the spring design of both joints.

    Parameters
    ----------
    case : mapping, str, Path, Case or None
        As for :func:`make_case` (None: the embedded default case).
    progress : callable, optional
        Receives the completed fraction of the flow simulation.
    force : bool
        Start a case beyond the size limits of ``caudal run`` (10 million steps, 4 GB, 6 h;
        :mod:`caudal.config.limits`), as ``caudal run --force`` does; a case beyond the
        machine's memory is refused all the same.
    **keywords
        Case keys, as for :func:`make_case`.

    Returns
    -------
    Result

    Raises
    ------
    caudal.errors.CaseError
        For an invalid case, or one beyond the size limits (before any work).
    caudal.errors.DivergenceError
        If the flow diverges or a run check fails.
    """
    from caudal.simulation import simulate

    resolved = make_case(case, **keywords)
    return Result(simulate(resolved, progress=progress, force=force))


# --------------------------------------------------------------------------------------------
# typed values and metrics
# --------------------------------------------------------------------------------------------


class Value(float):
    """A float that knows its name and unit (from :mod:`caudal.quantities`).

    Arithmetic gives plain floats; ``value.unit`` is a UDUNITS string (``"1"`` for a pure
    number), ``value.long_name`` the quantity's description.
    """

    __slots__ = ("name", "unit")
    name: str
    unit: str

    def __new__(cls, value: float, name: str, unit: str) -> Value:
        obj = super().__new__(cls, value)
        obj.name = name
        obj.unit = unit
        return obj

    def __reduce__(self) -> tuple[Any, ...]:
        return (Value, (float(self), self.name, self.unit))

    @property
    def long_name(self) -> str:
        """Description of the quantity, with the paper's equation."""
        from caudal.quantities import long_name, unit

        return long_name(self.name, whole_fin=self.unit != unit(self.name))

    def __repr__(self) -> str:
        unit = "" if self.unit in ("", "1") else f" {self.unit}"
        return f"{self.name} = {float(self)!r}{unit}"


def _value(name: str, number: Any, whole_fin: bool) -> Value:
    """``number`` as a :class:`Value` with the unit of ``name`` in a run whose loads are the
    whole fin's (``whole_fin``) or per metre of span (:func:`caudal.quantities.unit`)."""
    from caudal.quantities import unit

    return Value(float("nan") if number is None else float(number), name,
                 unit(name, whole_fin))


def _typed(metrics: Metrics, whole_fin: bool) -> Metrics:
    """The same metrics, each a :class:`Value` that carries its unit."""
    return type(metrics)(**{name: _value(name, number, whole_fin)
                            for name, number in metrics.as_dict().items()})


# --------------------------------------------------------------------------------------------
# the result
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Result:
    """One simulated case, typed.

    Attributes
    ----------
    simulation : caudal.simulation.CaseResult
        The underlying result (flow histories, the JSON summary).
    metrics : HarmonicMetrics or SteadyMetrics
        Scalar results with units; each is also an attribute of the result (``result.C_T``).

    Notes
    -----
    ``result.<name>`` gives any metric of the summary as a :class:`Value` (``result.St_TE``,
    ``result.thrust``); an unknown name raises AttributeError.
    """

    simulation: CaseResult

    @cached_property
    def metrics(self) -> Metrics:
        """The metrics (harmonic motion or impulsive start), each a :class:`Value`."""
        return _typed(self.simulation.metrics, self.simulation.whole_fin)

    def __getattr__(self, name: str) -> Value:
        if name.startswith("_") or name == "simulation":
            raise AttributeError(name)
        raw = self.simulation.metrics.as_dict()
        if name in raw:
            return _value(name, raw[name], self.simulation.whole_fin)
        raise AttributeError(f"{type(self).__name__} has no attribute or metric {name!r}; "
                             f"metrics: {', '.join(raw)}")

    @property
    def case(self) -> Case:
        """The resolved case."""
        return self.simulation.case

    @property
    def whole_fin(self) -> bool:
        """Whether the loads, powers and energies are the whole fin's (a case with a span) or
        per metre of span (2-D); every unit of the result follows it."""
        return self.simulation.whole_fin

    @cached_property
    def _robot(self) -> dict[str, Any]:
        """The summary's speed, body drag and battery table (computed once)."""
        s = self.simulation.summary()
        return {"speed": s["speed"], "body_drag": s.get("body_drag"),
                **{f"battery.{k}": v for k, v in s.get("battery", {}).items()}}

    def _robot_value(self, name: str) -> Value | None:
        number = self._robot.get(name)
        return None if number is None else _value(name, number, self.whole_fin)

    @property
    def speed(self) -> Value:
        """Forward speed [m/s]: the prescribed one, or the self-propelled speed when searched."""
        value = self._robot_value("speed")
        assert value is not None
        return value

    @property
    def body_drag(self) -> Value | None:
        """Drag of the robot's body at :attr:`speed` [N]; None without a body's drag."""
        return self._robot_value("body_drag")

    @property
    def battery_power(self) -> Value | None:
        """Battery power [W]: both joints at their recommended drive and the hotel power; None
        without a battery table (``[drive.*]`` motors)."""
        return self._robot_value("battery.power")

    @property
    def sway_battery_power(self) -> Value | None:
        """Battery power of the sway joint at its recommended drive [W]; None without one."""
        return self._robot_value("battery.sway_power")

    @property
    def yaw_battery_power(self) -> Value | None:
        """Battery power of the yaw joint at its recommended drive [W]; None without one."""
        return self._robot_value("battery.yaw_power")

    @property
    def hotel_power(self) -> Value | None:
        """Electrical power drawn whatever the fin does [W]; None without a battery table."""
        return self._robot_value("battery.hotel_power")

    @property
    def energy_per_metre(self) -> Value | None:
        """Battery energy per metre travelled [J/m]; None without a battery table."""
        return self._robot_value("battery.energy_per_metre")

    @property
    def cost_of_transport(self) -> Value | None:
        """Battery power / (mass g speed) [-]; None without a battery table or a mass."""
        return self._robot_value("battery.cost_of_transport")

    @property
    def range(self) -> Value | None:
        """Distance on a full battery [km]; None without a battery capacity."""
        return self._robot_value("battery.range")

    @property
    def endurance(self) -> Value | None:
        """Time on a full battery [h]; None without a battery capacity."""
        return self._robot_value("battery.endurance")

    @property
    def thrust_per_power(self) -> Value | None:
        """The whole fin's mean thrust per battery power [N/W]; None without a battery table."""
        return self._robot_value("battery.thrust_per_power")

    @property
    def self_propulsion(self) -> dict[str, Value]:
        """The self-propulsion search (speed, thrust, drag, residual, runs, bracket) with units;
        empty unless ``robot.self_propelled``."""
        return {k: _value(f"self_propulsion.{k}", v, self.whole_fin)
                for k, v in self.simulation.self_propulsion.items()
                if isinstance(v, int | float) and not isinstance(v, bool)}

    @property
    def realised(self) -> dict[str, Value]:
        """The free joints' realised first harmonics with units: ``h_amplitude`` [m],
        ``h_phase_deg``, ``theta_amplitude_deg``, ``theta_phase_deg`` [deg] against cos(w t)
        (at the self-propelled speed when the robot finds one); empty without free joints."""
        return {k: _value(f"realised.{k}", v, self.whole_fin)
                for k, v in self.simulation.free_joints.get("realised", {}).items()}

    @property
    def lateral(self) -> JointDesign | None:
        """Spring design of the sway joint (None for an impulsive start or a joint at rest)."""
        return self.simulation.lateral

    @property
    def rotational(self) -> JointDesign | None:
        """Spring design of the yaw joint (None for an impulsive start or a joint at rest)."""
        return self.simulation.rotational

    @property
    def notes(self) -> tuple[str, ...]:
        """What a reader must know to read the result (e.g. why the efficiency is NaN)."""
        return tuple(getattr(self.simulation, "notes", ()))

    @cached_property
    def timeseries(self) -> xr.Dataset:
        """Motion, loads, actuator loads and powers over time, with CF units and long names."""
        from caudal.output.columns import columns_dataset, timeseries_columns

        return columns_dataset(timeseries_columns(self.simulation))

    @cached_property
    def cycle(self) -> xr.Dataset | None:
        """One phase-averaged cycle of each joint: load, compliance and power per scheme."""
        from caudal.output.columns import columns_dataset

        columns = self.simulation.cycle_signals()
        return columns_dataset(columns) if columns else None

    def summary(self) -> dict[str, Any]:
        """The JSON summary (the keys of ``summary.json``, without its ``units`` table)."""
        return self.simulation.summary()

    def write(self, folder: str | Path, *, plots: bool = True, animation: bool = False) -> Path:
        """Write a run folder (as ``caudal run --out folder``) and return its path.

        Parameters
        ----------
        folder : str or Path
            Must not exist, be empty or hold an earlier run folder (which is replaced).
        plots, animation : bool
            Whether to draw the PNG figures and the wake GIF.
        """
        from caudal.output.runfolder import write_run

        return write_run(self.simulation, folder, plots=plots, animation=animation)

    def plot(self, kind: str = "forces") -> Figure:
        """A figure of :mod:`caudal.plots`: ``"forces"``, ``"actuator_power"`` or ``"wake"``.

        Raises
        ------
        ValueError
            For another kind, or a figure this result has no data for.
        """
        from caudal import plots as plot

        sim = self.simulation
        if kind == "forces":
            return plot.plot_forces(sim.flow, case=sim.case, whole_fin=sim.whole_fin)
        if kind == "actuator_power" and sim.lateral is not None and sim.rotational is not None:
            return plot.plot_actuator_power(sim)
        if kind == "wake" and sim.flow.snapshots:
            return plot.plot_wake(sim.flow.snapshots[-1], sim.case.foil.chord, case=sim.case)
        if kind in PLOT_KINDS:
            raise ValueError(f"this result has no data for the {kind!r} figure")
        raise ValueError(f"kind must be one of {PLOT_KINDS}, got {kind!r}")

    def __repr__(self) -> str:
        names = [f.name for f in dataclasses.fields(self.metrics)][:5]
        shown = ", ".join(f"{n} = {float(getattr(self.metrics, n)):.4g}" for n in names)
        return f"<caudal Result: {shown}>"
