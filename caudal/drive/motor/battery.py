"""The battery energy of one drive scheme over a cycle: its accounting and the motor's limits.

:func:`electrical_energy` prices one scheme at one gear ratio on the motor model of
:mod:`caudal.drive.motor.model` and splits the battery energy into the mechanical work and each
loss (:class:`ElectricalEnergy`); :func:`limit_flags` and :func:`exceeded_text` compare its
sizing with the datasheet limits the motor gives.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from caudal.drive.motor.model import JointMotion, Motor, _torques

__all__ = ["ElectricalEnergy", "electrical_energy", "LIMIT_MEASURES", "limit_flags",
           "exceeded_text"]


@dataclass(frozen=True)
class ElectricalEnergy:
    """Battery energy of one drive scheme over one cycle, and what sizes its motor.

    Attributes
    ----------
    energy : float
        Battery energy per cycle [J] = drawn - recovered.
    drawn, recovered : float
        Energy the battery delivers, and takes back, per cycle [J].
    mechanical : float
        Net work of the actuator on its joint per cycle, ``s integral G x_a' dt`` [J].
    copper_loss, friction_loss, gear_loss, braking_loss : float
        Losses per cycle [J]: ``R i^2``; Coulomb and viscous friction; gearbox; negative
        electrical energy that is not regenerated.
    tuning : float
        Battery energy drawn by a spring-tuning mechanism per cycle [J].
    gear_ratio : float
        Ratio used [-] or [rad/m].
    rms_torque, peak_torque : float
        Root mean square and peak motor torque [N m].
    peak_speed : float
        Peak motor speed [rad/s].
    rms_current, peak_current : float
        Root mean square and peak winding current [A].
    peak_voltage : float
        Peak terminal voltage [V].
    energy_per_metre : float
        Battery energy per metre travelled [J/m] (nan when the forward speed is unknown).
    saved_fraction : float
        ``1 - energy / energy of the rigid drive`` [-] (nan until compared).
    limits : tuple of (str, bool)
        For each limit the motor gives (:data:`LIMITS`), whether this scheme exceeds it.

    Examples
    --------
    ``str()`` gives the accounting with units; each part is an attribute::

        import numpy as np
        from caudal.config.motors import example_motor
        from caudal.drive import design_joint

        t = np.linspace(0.0, 1.0, 257)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        design = design_joint(t, x, 60.0 * x + 8.0 * np.sin(2 * np.pi * t),
                              motor=example_motor("sway"), speed=0.4)
        rigid = design.electrical["rigid"].energy
        print(rigid)                       # battery J per cycle = mechanical + losses, ...
        print(rigid.energy / design.period, "W;", rigid.energy_per_metre, "J per metre")
        assert abs(rigid.balance_residual) < 1e-9 * rigid.drawn
    """

    energy: float
    drawn: float
    recovered: float
    mechanical: float
    copper_loss: float
    friction_loss: float
    gear_loss: float
    braking_loss: float
    tuning: float
    gear_ratio: float
    rms_torque: float
    peak_torque: float
    peak_speed: float
    rms_current: float
    peak_current: float
    peak_voltage: float
    energy_per_metre: float = float("nan")
    saved_fraction: float = float("nan")
    limits: tuple[tuple[str, bool], ...] = ()

    @property
    def exceeded(self) -> tuple[str, ...]:
        """Names of the motor's limits this scheme exceeds."""
        return tuple(name for name, over in self.limits if over)

    @property
    def balance_residual(self) -> float:
        """``energy - (mechanical + losses + tuning)`` [J]; zero to round-off."""
        parts = (self.mechanical + self.copper_loss + self.friction_loss + self.gear_loss
                 + self.braking_loss + self.tuning)
        return self.energy - parts

    def to_dict(self) -> dict[str, float | bool | None]:
        """JSON-able dict of every number (None for nan), and ``over_<limit>`` for each limit
        the motor gives."""
        out: dict[str, float | bool | None] = {}
        for f in fields(self):
            if f.name == "limits":
                continue
            value = float(getattr(self, f.name))
            out[f.name] = value if np.isfinite(value) else None
        out.update({f"over_{name}": over for name, over in self.limits})
        return out

    def __str__(self) -> str:
        """The accounting in words, with units."""
        text = (f"battery {self.energy:.4g} J per cycle (drawn {self.drawn:.4g} J, recovered "
                f"{self.recovered:.4g} J) = mechanical {self.mechanical:.4g} J + copper "
                f"{self.copper_loss:.4g} J + friction {self.friction_loss:.4g} J + gear "
                f"{self.gear_loss:.4g} J + braking {self.braking_loss:.4g} J + tuning "
                f"{self.tuning:.4g} J; gear ratio {self.gear_ratio:.4g}; torque RMS "
                f"{self.rms_torque:.4g} N m, peak {self.peak_torque:.4g} N m; peak speed "
                f"{self.peak_speed:.4g} rad/s; current RMS {self.rms_current:.4g} A, peak "
                f"{self.peak_current:.4g} A; peak voltage {self.peak_voltage:.4g} V")
        if np.isfinite(self.energy_per_metre):
            text += f"; {self.energy_per_metre:.4g} J per metre travelled"
        if self.exceeded:
            text += f"; exceeds {', '.join(self.exceeded)}"
        return text


def electrical_energy(
    jm: JointMotion, motor: Motor, gear_ratio: float, travel: float | None = None
) -> ElectricalEnergy:
    """Full accounting of one scheme at one gear ratio.

    Parameters
    ----------
    jm : JointMotion
        From :func:`joint_motion`.
    motor : Motor
    gear_ratio : float
        n [-] or [rad/m].
    travel : float, optional
        Distance travelled per cycle [m] (forward speed times period), for energy per metre.

    Returns
    -------
    ElectricalEnergy
    """
    ratio = float(gear_ratio)
    omega, tau_g, tau, out_power = _torques(jm.velocity, jm.acceleration, jm.load, motor,
                                            np.asarray(ratio))
    current = tau / motor.torque_constant
    voltage = motor.resistance * current + motor.torque_constant * omega
    power = voltage * current
    dt, r = jm.dt, motor.regeneration
    negative = float(np.sum(np.maximum(-power, 0.0))) * dt
    drawn = float(np.sum(np.maximum(power, 0.0))) * dt + motor.span * jm.tuning_work
    friction = motor.friction_torque * np.abs(omega) + motor.viscous_friction * omega**2
    energy = drawn - r * negative
    sizing = {"rms_torque": float(np.sqrt(np.mean(tau**2))),
              "peak_torque": float(np.max(np.abs(tau))),
              "peak_speed": float(np.max(np.abs(omega))),
              "rms_current": float(np.sqrt(np.mean(current**2))),
              "peak_current": float(np.max(np.abs(current))),
              "peak_voltage": float(np.max(np.abs(voltage)))}
    return ElectricalEnergy(
        energy=energy,
        drawn=drawn,
        recovered=r * negative,
        mechanical=float(np.sum(out_power)) * dt,
        copper_loss=float(np.sum(motor.resistance * current**2)) * dt,
        friction_loss=float(np.sum(friction)) * dt,
        gear_loss=float(np.sum(tau_g * omega - out_power)) * dt,
        braking_loss=(1.0 - r) * negative,
        tuning=motor.span * jm.tuning_work,
        gear_ratio=ratio,
        energy_per_metre=energy / travel if travel else float("nan"),
        limits=limit_flags(motor, sizing),
        **sizing,
    )


LIMIT_MEASURES = {"nominal_torque": "rms_torque", "max_speed": "peak_speed",
                  "supply_voltage": "peak_voltage", "max_current": "peak_current"}
"""Motor limit -> the measure of a scheme compared with it: the continuous (thermal) torque
with the RMS torque, the others with peaks."""


def limit_flags(motor: Motor, sizing: dict[str, float]) -> tuple[tuple[str, bool], ...]:
    """``(limit, exceeded)`` for each limit the motor gives (:data:`LIMIT_MEASURES`)."""
    out = []
    for name, measure in LIMIT_MEASURES.items():
        limit = getattr(motor, name)
        if limit is not None:
            out.append((name, bool(sizing[measure] > limit)))
    return tuple(out)


_MEASURE_TEXT = {"rms_torque": ("RMS torque", "N m"), "peak_speed": ("peak speed", "rad/s"),
                 "peak_voltage": ("peak voltage", "V"), "peak_current": ("peak current", "A")}


def exceeded_text(energy: ElectricalEnergy, motor: Motor) -> str:
    """'RMS torque 0.02 N m exceeds nominal_torque 0.01 N m; ...' ('' when none is exceeded)."""
    parts = []
    for name in energy.exceeded:
        measure = LIMIT_MEASURES[name]
        words, unit = _MEASURE_TEXT[measure]
        parts.append(f"{words} {getattr(energy, measure):.4g} {unit} exceeds {name} "
                     f"{getattr(motor, name):.4g} {unit}")
    return "; ".join(parts)
