"""The fin's planform: span, root chord and the chord along the span (rectangular, elliptic,
tapered), with its area and aspect ratio, and the mass properties of a flat plate of it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["PLANFORMS", "CONTROL_POINTS", "Planform", "PlateInertia"]

FloatArray = NDArray[np.float64]
PLANFORMS = ("rectangular", "elliptic", "tapered")
"""The planforms :class:`Planform` knows."""
CONTROL_POINTS = ("line", "three_quarter")
"""Where the lifting-line model takes its 3-D correction
(:attr:`caudal.flow.lifting_line.SpanSettings.control`)."""


class PlateInertia(NamedTuple):
    """Mass properties of a fin about its pivot axis (:meth:`Planform.plate`)."""

    mass: float
    """The whole fin's mass [kg] (``foil.fin_mass``)."""
    inertia: float
    """Its moment of inertia about the pivot axis [kg m^2] (``foil.fin_inertia``)."""
    x_cg: float
    """Its centre of mass from the pivot axis, positive forward [m] (``foil.x_cg``)."""


_QUADRATURE = np.polynomial.legendre.leggauss(48)
"""Gauss-Legendre nodes and weights on [-1, 1] for the plate's integrals over a half span."""


@dataclass(frozen=True)
class Planform:
    """The fin's shape in its plane: span, root chord and how the chord varies.

    Parameters
    ----------
    span : float
        b [m], tip to tip (the fin is symmetric about mid-span, with two free tips).
    root_chord : float
        c_0 [m], the chord at mid-span.
    shape : str
        ``"rectangular"`` (``c = c_0``), ``"elliptic"`` (``c = c_0 sqrt(1 - (2z/b)^2)``) or
        ``"tapered"`` (straight taper from ``c_0`` to ``taper c_0`` at the tips).
    taper : float
        Tip chord / root chord [-] (``"tapered"`` only).
    """

    span: float
    root_chord: float
    shape: str = "rectangular"
    taper: float = 1.0

    def __post_init__(self) -> None:
        if self.shape not in PLANFORMS:
            raise ValueError(f"shape must be one of {PLANFORMS}, got {self.shape!r}")
        if not (self.span > 0 and self.root_chord > 0 and 0 < self.taper <= 1):
            raise ValueError("span and root chord must be > 0 and taper in (0, 1]")

    def chord(self, z: FloatArray | float) -> FloatArray:
        """Local chord [m] at span position ``z`` [m] from mid-span, ``|z| <= b/2``."""
        eta = np.minimum(np.abs(np.asarray(z, dtype=float)) / (0.5 * self.span), 1.0)
        if self.shape == "elliptic":
            return np.asarray(self.root_chord * np.sqrt(1.0 - eta**2))
        if self.shape == "tapered":
            return np.asarray(self.root_chord * (1.0 - (1.0 - self.taper) * eta))
        return np.full_like(eta, self.root_chord)

    @property
    def area(self) -> float:
        """Planform area S [m^2]."""
        b, c0 = self.span, self.root_chord
        if self.shape == "elliptic":
            return math.pi * b * c0 / 4.0
        if self.shape == "tapered":
            return b * c0 * (1.0 + self.taper) / 2.0
        return b * c0

    @property
    def aspect_ratio(self) -> float:
        """AR = b^2 / S [-]."""
        return self.span**2 / self.area

    def plate(self, thickness: float, density: float, pivot: float) -> PlateInertia:
        """Mass, moment of inertia about the pivot axis and centre of mass of a flat plate of
        this planform: the integrals over the span of the local section's values.

        Parameters
        ----------
        thickness : float
            t [m], uniform.
        density : float
            rho_p [kg/m^3] of the plate's material.
        pivot : float
            b* [-]: the pivot axis lies at this fraction of every local chord behind the local
            leading edge (as the lifting line's strips take it, ``foil.pivot``).

        Returns
        -------
        PlateInertia

        Notes
        -----
        The section at span position z of chord c = c(z) is a rectangle c by t of mass
        m(z) = rho_p t c [kg/m], centre of mass x_G(z) = (b* - 1/2) c ahead of the pivot
        axis, and moment of inertia about the axis I(z) = m (c^2/12 + t^2/12 + (1/2 - b*)^2
        c^2) [kg m^2/m]. The fin's are ``M = int m dz``, ``I = int I dz`` and
        ``x_G = int m x_G dz / M`` over -b/2 <= z <= b/2 (docs/case-file.md gives them in closed
        form for the three planforms). Each half span is integrated by Gauss-Legendre
        quadrature in phi, 2|z|/b = sin(phi), which makes the elliptic chord smooth (exact to
        round-off for the three planforms).

        Examples
        --------
        The example robot's fin (examples/robot.toml): a 1.5 mm plate of 1250 kg/m^3::

            from caudal.flow.planform import Planform

            fin = Planform(0.064, 0.0179, "elliptic").plate(1.5e-3, 1250.0, 0.0)
            print(fin.mass, "kg,", fin.inertia, "kg m^2 about the pivot axis")
        """
        if not (thickness >= 0 and density >= 0 and 0 <= pivot <= 1):
            raise ValueError("thickness and density must be >= 0 and pivot in [0, 1]")
        nodes, weights = _QUADRATURE
        phi = 0.25 * math.pi * (nodes + 1.0)  # [0, pi/2]
        eta = np.sin(phi)
        dz = 0.5 * self.span * np.cos(phi) * 0.25 * math.pi * weights  # dz of one half span
        c = self.chord(0.5 * self.span * eta)
        m = density * thickness * c
        arm = 0.5 - pivot
        mass = 2.0 * float(np.sum(m * dz))
        inertia = 2.0 * float(np.sum(m * (c**2 / 12.0 + thickness**2 / 12.0 + (arm * c)**2) * dz))
        moment = 2.0 * float(np.sum(m * (-arm * c) * dz))
        return PlateInertia(mass, inertia, moment / mass if mass > 0 else 0.0)
