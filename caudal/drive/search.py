"""The best drive of one joint by battery energy: springs, gear ratio and motor together.

Each scheme of :func:`caudal.drive.design_joint` gives the actuator a motion ``x_a = x + d`` and
a load ``G = F + k x``. With a :class:`~caudal.drive.motor.Motor` this module prices each of them
in battery energy:

* constant schemes (series C, parallel k, both) have their spring re-optimised for the battery
  together with the gear ratio, by coordinate descent that starts from the rigid drive at its
  own best ratio and accepts only improvements: the spring that minimises mechanical work is
  not the one that minimises copper loss;
* variable schemes keep the schedule that minimises the charged mechanical cost (the linear
  programmes, or the paper's law), priced at their best ratio, their tuning mechanism charged
  its positive work divided by the rigid drive's efficiency (a tuner driven no better than
  the joint's motor); the linear-programme schemes fall back on a special case when that costs
  the battery less (a variable mechanism can hold a constant value), which ``schedule``
  records.

So every scheme costs the battery no more than its special cases, as the tests assert: in
battery energy, optimal <= constant <= rigid, parallel_variable <= parallel <= rigid,
series_parallel <= constant and parallel, and series_parallel_variable <= series_parallel,
parallel_variable and optimal.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.drive.motor.battery import ElectricalEnergy, electrical_energy
from caudal.drive.motor.gearbox import optimal_gear_ratio
from caudal.drive.motor.model import (
    JointMotion,
    Motor,
    battery_energies,
    battery_power,
    joint_motion,
)

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ElectricalDesign:
    """One scheme priced in battery energy.

    Attributes
    ----------
    energy : ElectricalEnergy
        Accounting at the chosen gear ratio.
    stiffness, compliance : float or None
        Constant parallel stiffness and series compliance used (None: not part of the scheme,
        or a schedule).
    schedule : str
        "constant", or "optimal" for the mechanical linear-programme schedule, or "law" for the
        paper's variable-compliance law, or "none" for the rigid drive.
    gear_ratio_at_bound : bool
        The optimal ratio is a limit of the search
        (:data:`caudal.drive.motor.GEAR_RATIO_LIMITS`): nothing in the motor model (rotor
        inertia, friction) bounds it, and the energy is no optimum.

    Examples
    --------
    Every scheme of a design with a motor::

        import numpy as np
        from caudal.config.motors import example_motor
        from caudal.drive import SCHEMES, design_joint

        t = np.linspace(0.0, 1.0, 257)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        design = design_joint(t, x, 60.0 * x + 8.0 * np.sin(2 * np.pi * t),
                              motor=example_motor("sway"))
        for name in SCHEMES:
            d = design.electrical[name]
            print(name, d.energy.energy, "J per cycle at ratio", d.energy.gear_ratio, "rad/m")
        print(design.electrical["parallel"])   # its spring, the search, the accounting
    """

    energy: ElectricalEnergy
    stiffness: float | None
    compliance: float | None
    schedule: str
    gear_ratio_at_bound: bool = False

    def __str__(self) -> str:
        """The spring and its schedule, the gear ratio's search, and the accounting."""
        springs = [f"k = {self.stiffness:.4g}" if self.stiffness is not None else "",
                   f"C = {self.compliance:.4g}" if self.compliance is not None else ""]
        spring = ", ".join(s for s in springs if s) or "no constant spring"
        bound = " (gear ratio AT THE BOUND of its search: no optimum)" \
            if self.gear_ratio_at_bound else ""
        return f"{self.schedule} ({spring}){bound}: {self.energy}"

    def to_dict(self) -> dict[str, object]:
        """JSON-able dict: the energy accounting plus the spring parameters."""
        out: dict[str, object] = dict(self.energy.to_dict())
        out.update(stiffness=self.stiffness, compliance=self.compliance,
                   schedule=self.schedule, gear_ratio_at_bound=self.gear_ratio_at_bound)
        return out


@dataclass(frozen=True, eq=False)
class CycleGrid:
    """The closed cycle grid and rigid-drive signals a joint's schemes share.

    Attributes
    ----------
    time : ndarray, shape (n+1,)
        Uniform closed grid [s].
    displacement, load : ndarray, shape (n+1,)
        Joint displacement x [m or rad] and rigid-drive load F [N/m or N m/m].
    travel : float or None
        Distance travelled per cycle [m], for energy per metre.

    Notes
    -----
    With constant k and C the actuator moves with ``x_a = x + C (F + k x)`` and carries
    ``G = F + k x``: both are linear in the rigid signals, so their derivatives are combined
    from the spectral derivatives of x and F, taken once.
    """

    time: FloatArray
    displacement: FloatArray
    load: FloatArray
    travel: float | None = None

    def motion(self, deflection: FloatArray | float = 0.0, stiffness: FloatArray | float = 0.0,
               tuning_work: float = 0.0) -> JointMotion:
        """Actuator motion of the scheme with series deflection d and parallel stiffness k."""
        x = self.displacement
        return joint_motion(self.time, x + deflection, self.load + stiffness * x, tuning_work)

    @cached_property
    def _rigid(self) -> tuple[JointMotion, JointMotion]:
        return (joint_motion(self.time, self.displacement, self.displacement),
                joint_motion(self.time, self.load, self.load))

    def constant_signals(self, k: ArrayLike, c: ArrayLike
                         ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(velocity, acceleration, load) of constant (k, C) designs, shape (m, n) for m pairs."""
        xm, fm = self._rigid
        k_col = np.asarray(k, float).reshape(-1, 1)
        c_col = np.asarray(c, float).reshape(-1, 1)
        gain_x = 1.0 + c_col * k_col  # x_a = (1 + C k) x + C F
        velocity = gain_x * xm.velocity + c_col * fm.velocity
        acceleration = gain_x * xm.acceleration + c_col * fm.acceleration
        load = fm.load + k_col * xm.load
        return velocity, acceleration, load

    @property
    def dt(self) -> float:
        """Node spacing [s]."""
        return float(self.time[-1] - self.time[0]) / (self.time.size - 1)


def _price(grid: CycleGrid, jm: JointMotion, motor: Motor, **spec: object) -> ElectricalDesign:
    if motor.gear_ratio is None:
        ratio, edge = optimal_gear_ratio(jm, motor)
    else:
        ratio, edge = motor.gear_ratio, False
    energy = electrical_energy(jm, motor, ratio, grid.travel)
    return ElectricalDesign(energy, gear_ratio_at_bound=edge, **spec)  # type: ignore[arg-type]


def price_schedule(grid: CycleGrid, motor: Motor, deflection: FloatArray, stiffness: FloatArray,
                   tuning_work: float, schedule: str) -> ElectricalDesign:
    """Battery energy of a fixed schedule at its best (or the given) gear ratio.

    Parameters
    ----------
    grid : CycleGrid
    motor : Motor
    deflection, stiffness : ndarray, shape (n+1,)
        Series deflection [m or rad] and parallel stiffness at the nodes.
    tuning_work : float
        Charged positive tuning work per cycle [J/m].
    schedule : str
        Label recorded in the result.

    Returns
    -------
    ElectricalDesign
    """
    jm = grid.motion(deflection, stiffness, tuning_work)
    return _price(grid, jm, motor, stiffness=None, compliance=None, schedule=schedule)


Params = tuple[float, float]  # (stiffness k, compliance C)


def _energies(grid: CycleGrid, motor: Motor, k: ArrayLike, c: ArrayLike,
              ratio: ArrayLike) -> FloatArray:
    """Battery energy per cycle [J] of constant (k, C) designs at gear ratios (broadcast)."""
    v, a, g = grid.constant_signals(k, c)
    n = np.asarray(ratio, float).reshape(-1, 1)
    return np.asarray(battery_power(v, a, g, motor, n).sum(axis=1) * grid.dt, dtype=float)


def _line_search(objective: Callable[[FloatArray], FloatArray], current: float,
                 span: tuple[float, float], points: int = 17, stages: int = 3) -> float:
    """Least of a vectorised 1-D objective on [lo, hi]: a grid refined around its best point.

    Each stage shrinks the bracket to the two grid cells beside the best point; a last
    parabolic step through the best point and its neighbours makes the result exact for a
    quadratic objective (copper loss in a constant spring). The current value is always a
    candidate, so the result is never worse than it.
    """
    lo, hi = span
    best, best_cost = current, float(objective(np.array([current]))[0])
    a, b, step = lo, hi, 0.0
    for _ in range(stages):
        values = np.linspace(a, b, points)
        costs = objective(values)
        i = int(np.argmin(costs))
        if costs[i] < best_cost:
            best, best_cost = float(values[i]), float(costs[i])
        step = (b - a) / (points - 1)
        a, b = max(lo, best - step), min(hi, best + step)
        if b <= a:
            return best
    if lo < best - step and best + step < hi:
        y0, y1, y2 = objective(np.array([best - step, best, best + step]))
        curvature = y0 - 2.0 * y1 + y2
        if curvature > 0.0:
            vertex = best + 0.5 * step * (y0 - y2) / curvature
            cost = float(objective(np.array([vertex]))[0])
            if cost < best_cost:
                best = float(vertex)
    return best


def _along(grid: CycleGrid, motor: Motor, p: Sequence[float], axis: int,
           ratio: float) -> Callable[[FloatArray], FloatArray]:
    """Battery energy at gear ratio ``ratio`` along one axis from (k, C): 0 = k, 1 = C."""
    k, c = p[0], p[1]

    def objective(v: FloatArray) -> FloatArray:
        if axis == 0:
            return _energies(grid, motor, v, np.full_like(v, c), ratio)
        return _energies(grid, motor, np.full_like(v, k), v, ratio)

    return objective


def optimise_constant(
    grid: CycleGrid,
    motor: Motor,
    spans: Sequence[tuple[float, float] | None],
    start: Params = (0.0, 0.0),
    start_ratio: float | None = None,
    rounds: int = 2,
) -> ElectricalDesign:
    """Constant stiffness and/or compliance, and the gear ratio, minimising battery energy.

    Parameters
    ----------
    grid : CycleGrid
    motor : Motor
    spans : sequence of two (lo, hi) or None
        Search ranges of k [N/m per m or N m/rad per m] and C [m/(N/m) or rad/(N m/m)]; None
        holds that parameter at its start value.
    start : (k, C), optional
        Starting design (a special case already priced: the result is never worse).
    start_ratio : float, optional
        Starting gear ratio; the motor's own when it is fixed.
    rounds : int, optional
        Coordinate-descent sweeps over the parameters and the gear ratio (the gear ratio by
        :func:`~caudal.drive.motor.optimal_gear_ratio`, the search of every scheme).

    Returns
    -------
    ElectricalDesign
    """
    fixed = motor.gear_ratio
    p = [float(start[0]), float(start[1])]
    for i, span in enumerate(spans):  # a start outside the bounds (C_min > 0) is moved in
        if span is not None:
            p[i] = float(np.clip(p[i], span[0], span[1]))
    ratio = float(fixed if fixed is not None else (start_ratio or 1.0))
    at_bound = False
    for _ in range(rounds):
        for i, span in enumerate(spans):
            if span is not None:
                p[i] = _line_search(_along(grid, motor, p, i, ratio), p[i], span)
        if fixed is None:
            ratio, at_bound = _better_ratio(grid, motor, p, ratio, at_bound)
    jm = grid.motion(p[1] * (grid.load + p[0] * grid.displacement), p[0])
    energy = electrical_energy(jm, motor, ratio, grid.travel)
    k = p[0] if spans[0] is not None else None
    c = p[1] if len(spans) > 1 and spans[1] is not None else None
    return ElectricalDesign(energy, k, c, "constant", gear_ratio_at_bound=at_bound)


def _better_ratio(grid: CycleGrid, motor: Motor, p: Sequence[float], ratio: float,
                  at_bound: bool) -> tuple[float, bool]:
    """The gear ratio of :func:`~caudal.drive.motor.optimal_gear_ratio` (the search every scheme
    is priced by) for the constant design ``p``, if it is no worse than the current ``ratio``."""
    jm = grid.motion(p[1] * (grid.load + p[0] * grid.displacement), p[0])
    found, edge = optimal_gear_ratio(jm, motor)
    costs = battery_energies(jm, motor, [ratio, found])
    return (found, edge) if costs[1] <= costs[0] else (ratio, at_bound)
