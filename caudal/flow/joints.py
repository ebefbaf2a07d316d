"""Free joints: the drive of a joint whose coordinate the foil's equation of motion decides.

A joint (sway h or yaw theta) in mode *free* is driven through a parallel spring ``k`` and damper
``c`` to the body and a series spring ``k_s`` to an actuator whose position ``x_a(t)`` is
prescribed (the founding paper's Eqs. 18-21). The records here say what drives it; the coupled
foil-spring-water march that solves it is :func:`caudal.flow.coupled.simulate_coupled`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["SWAY", "YAW", "JOINT_NAMES", "ActuatorMotion", "FreeJoint", "FoilInertia",
           "CoupledSettings", "joint_records"]

FloatArray = NDArray[np.float64]
SWAY, YAW = 0, 1
JOINT_NAMES = ("sway", "yaw")


@dataclass(frozen=True)
class ActuatorMotion:
    """Periodic actuator position ``x_a(t) = Re sum_k coefficients[k] exp(i k w t)``.

    Parameters
    ----------
    frequency : float
        f [Hz], ``w = 2 pi f``.
    coefficients : tuple of complex
        ``coefficients[0]`` is the mean, ``coefficients[k]`` the complex amplitude of harmonic k;
        [m] for the sway actuator, [rad] for the yaw actuator.
    """

    frequency: float
    coefficients: tuple[complex, ...]

    @classmethod
    def harmonic(cls, amplitude: float, frequency: float, phase: float = 0.0) -> ActuatorMotion:
        """``x_a = amplitude cos(w t + phase)`` (amplitude [m] or [rad], phase [rad])."""
        return cls(frequency, (0j, amplitude * complex(math.cos(phase), math.sin(phase))))

    @classmethod
    def from_cycle(cls, time: FloatArray, values: FloatArray, frequency: float,
                   n_harmonics: int | None = None) -> ActuatorMotion:
        """Fourier series of one cycle sampled uniformly (``time`` spans one period, end excluded).

        Used to drive a free joint with an actuator motion that a spring design computed
        (``caudal.drive.actuator_position``, Eqs. 18-19).
        """
        x = np.asarray(values, float)
        n = x.size
        spec = np.fft.fft(x) / n
        keep = n // 2 - 1 if n_harmonics is None else min(n_harmonics, n // 2 - 1)
        k = np.arange(1, keep + 1)
        shift = np.exp(-1j * k * 2.0 * np.pi * frequency * float(time[0]))
        coef = np.concatenate(([spec[0]], 2.0 * spec[1:keep + 1] * shift))
        return cls(frequency, tuple(complex(c) for c in coef))

    def _series(self, t: FloatArray | float, derivative: int) -> FloatArray:
        w = 2.0 * np.pi * self.frequency
        tt = np.asarray(t, float)
        out = np.zeros_like(tt)
        for k, c in enumerate(self.coefficients):
            if derivative and k == 0:
                continue
            out = out + np.real(c * (1j * k * w) ** derivative * np.exp(1j * k * w * tt))
        return out

    def position(self, t: FloatArray | float) -> FloatArray:
        """x_a(t) [m] or [rad]."""
        return self._series(t, 0)

    def velocity(self, t: FloatArray | float) -> FloatArray:
        """dx_a/dt [m/s] or [rad/s]."""
        return self._series(t, 1)


@dataclass(frozen=True)
class FreeJoint:
    """A free joint: parallel spring and damper to the body, series spring to an actuator.

    Parameters
    ----------
    parallel_stiffness : float
        k [N/m per m] (sway) or [N m/rad per m] (yaw), body to foil.
    damping : float
        c [N s/m per m] or [N m s/rad per m], body to foil.
    series_stiffness : float
        k_s, actuator to foil (0 = no actuator connected).
    actuator : ActuatorMotion or None
        Actuator position; None holds it at 0.
    initial_position, initial_velocity : float
        Coordinate [m or rad] and its rate [m/s or rad/s] at t = 0.
    """

    parallel_stiffness: float = 0.0
    damping: float = 0.0
    series_stiffness: float = 0.0
    actuator: ActuatorMotion | None = None
    initial_position: float = 0.0
    initial_velocity: float = 0.0

    def actuator_position(self, t: FloatArray | float) -> FloatArray:
        """x_a(t) [m or rad]."""
        return (self.actuator.position(t) if self.actuator is not None
                else np.zeros_like(np.asarray(t, float)))

    def actuator_velocity(self, t: FloatArray | float) -> FloatArray:
        """dx_a/dt [m/s or rad/s]."""
        return (self.actuator.velocity(t) if self.actuator is not None
                else np.zeros_like(np.asarray(t, float)))

    def series_load(self, t: FloatArray | float, x: FloatArray | float) -> FloatArray:
        """Load of the series spring on the foil, ``k_s (x_a - x)`` [N/m or N m/m]."""
        return self.series_stiffness * (self.actuator_position(t) - np.asarray(x, float))

    def load(self, t: FloatArray | float, x: FloatArray | float,
             rate: FloatArray | float) -> FloatArray:
        """Drive load on the foil, ``F_a = -k x - c xdot + k_s (x_a - x)`` [N/m or N m/m]."""
        return (-self.parallel_stiffness * np.asarray(x, float)
                - self.damping * np.asarray(rate, float) + self.series_load(t, x))


@dataclass(frozen=True)
class FoilInertia:
    """Foil mass m [kg/m], moment of inertia I_zz about the pivot [kg m^2/m], x_G [m] (Eq. 14)."""

    mass: float
    inertia: float
    x_cg: float = 0.0


@dataclass(frozen=True)
class CoupledSettings:
    """Free joints and the tolerance of the strong coupling.

    ``sway`` / ``yaw``: a :class:`FreeJoint`, or None when that coordinate is prescribed by the
    motion.  ``tolerance``: Newton converges when the update of every free coordinate is below
    ``tolerance`` chords (sway) or radians (yaw).
    """

    inertia: FoilInertia
    sway: FreeJoint | None = None
    yaw: FreeJoint | None = None
    tolerance: float = 1e-9
    max_iterations: int = 30

    @property
    def joints(self) -> tuple[FreeJoint | None, FreeJoint | None]:
        return (self.sway, self.yaw)

    @property
    def free(self) -> tuple[int, ...]:
        """Indices (0 = sway, 1 = yaw) of the free coordinates."""
        return tuple(j for j, joint in enumerate(self.joints) if joint is not None)


def joint_records(coupled: CoupledSettings, time: FloatArray, x: FloatArray, v: FloatArray,
                  force_y: FloatArray, moment: FloatArray, residual: FloatArray
                  ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, float]:
    """What a coupled march's free joints did, from its record.

    Parameters
    ----------
    coupled : CoupledSettings
    time : ndarray, shape (n,)
        t [s].
    x, v : ndarray, shape (n, 2)
        The joints' coordinates and rates (sway [m], [m/s]; yaw [rad], [rad/s]).
    force_y, moment : ndarray, shape (n,)
        The fluid's side force and moment the march used [N (/m), N m (/m)].
    residual : ndarray, shape (n, number of free joints)
        The joint equations' residuals, in the units of the loads.

    Returns
    -------
    actuator_position, actuator_velocity, series_load, drive_load : ndarray, shape (2, n)
        Of each joint (zero rows for a prescribed one).
    relative_residual : float
        The largest residual after the first step over the RMS of its joint's fluid load.
    """
    xa, va, series, drive = (np.zeros((2, time.size)) for _ in range(4))
    rel = 0.0
    for k, j in enumerate(coupled.free):
        joint = coupled.joints[j]
        assert joint is not None
        xa[j], va[j] = joint.actuator_position(time), joint.actuator_velocity(time)
        series[j] = joint.series_load(time, x[:, j])
        drive[j] = joint.load(time, x[:, j], v[:, j])
        fluid = force_y if j == SWAY else moment
        rms = float(np.sqrt(np.mean(fluid**2))) or 1.0
        rel = max(rel, float(np.max(residual[1:, k])) / rms)
    return xa, va, series, drive, rel
