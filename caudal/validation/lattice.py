"""Convergence of the vortex lattice (:mod:`caudal.flow.lattice`) on the paper's motion: mean
C_T and C_P of rectangular fins of the paper's chord against chordwise panels, spanwise
panels and steps per cycle, and the AR 2 over AR 8 ratios beside PteraSoftware's runs on the
same discretisation (package data, :data:`caudal.validation.span.PANEL_DATA`).

The runs are the lattice's own march (:func:`caudal.flow.lattice.unsteady.simulate_lattice`)
on the case's motion, averaged over the last of ``cycles`` cycles, as PteraSoftware's were
(docs/theory.md, section 11; docs/validation.md).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources

from caudal.config.paper import paper_case
from caudal.flow.kinematics import HarmonicMotion
from caudal.flow.lattice.mesh import build_lattice
from caudal.flow.lattice.unsteady import SHED_FRACTION, simulate_lattice
from caudal.flow.planform import Planform
from caudal.validation.span import PANEL_DATA

__all__ = ["CONVERGENCE_MESHES", "LatticeRow", "lattice_coefficients", "lattice_convergence",
           "panel_run"]


@dataclass(frozen=True)
class LatticeRow:
    """One lattice run: ``aspect_ratio``, ``chordwise`` and ``spanwise`` panels,
    ``steps_per_cycle``, mean ``C_T`` and ``C_P`` on the planform area over the last cycle, and
    ``wake_ratio`` U dt / (c / chordwise), the shed ring's length over a panel's."""

    aspect_ratio: float
    chordwise: int
    spanwise: int
    steps_per_cycle: int
    C_T: float
    C_P: float
    wake_ratio: float


def lattice_coefficients(aspect_ratio: float, chordwise: int, spanwise: int,
                         steps_per_cycle: int, cycles: int = 4, st_te: float = 0.3,
                         shed_fraction: float | None = SHED_FRACTION) -> LatticeRow:
    """Mean C_T and C_P of a rectangular fin of the paper's chord on the paper's motion at
    ``st_te`` (:class:`LatticeRow`), the last of ``cycles`` cycles averaged; ``shed_fraction``
    as :func:`caudal.flow.lattice.unsteady.simulate_lattice` (None: the earlier rule)."""
    chord = float(paper_case(st_te).foil.chord)
    case = paper_case(st_te, {"foil.span": aspect_ratio * chord})
    speed, rho = case.fluid.speed, case.fluid.density
    lattice = build_lattice(Planform(aspect_ratio * chord, chord), case.foil.pivot, chordwise,
                            spanwise)
    motion = case.motion
    assert isinstance(motion, HarmonicMotion)
    period = 1.0 / motion.frequency
    n = steps_per_cycle
    run = simulate_lattice(lattice, case.motion, speed, rho, period / n, cycles * n + 1,
                           shed_fraction)
    q = 0.5 * rho * speed**2 * lattice.planform.area
    last = slice((cycles - 1) * n, cycles * n)
    return LatticeRow(aspect_ratio, chordwise, spanwise, n,
                      float(run.force_x[last].mean() / q),
                      float(run.power[last].mean() / (q * speed)),
                      speed * period / n / (chord / chordwise))


CONVERGENCE_MESHES = ((6, 12, 80), (12, 12, 80), (24, 12, 80), (12, 12, 40), (12, 12, 160),
                      (12, 6, 80), (12, 24, 80), (12, 12, 44), (24, 24, 160))
"""``(chordwise, spanwise, steps_per_cycle)`` of the convergence table: the chordwise panels
alone (6, 12, 24 at 80 steps per cycle), the time step alone (40, 80, 160 at 12 panels), the
spanwise panels alone (6, 12, 24), the case defaults on the paper's motion (12 x 12 panels,
``U dt = c / 8``: 44 steps per cycle) and the finest run."""


def lattice_convergence(aspect_ratio: float = 2.0,
                        meshes: Sequence[tuple[int, int, int]] = CONVERGENCE_MESHES,
                        cycles: int = 4,
                        shed_fraction: float | None = SHED_FRACTION) -> tuple[LatticeRow, ...]:
    """The convergence table of one fin: a :class:`LatticeRow` for each ``(chordwise,
    spanwise, steps_per_cycle)`` of ``meshes``."""
    return tuple(lattice_coefficients(aspect_ratio, nc, ns, n, cycles, shed_fraction=shed_fraction)
                 for nc, ns, n in meshes)


def panel_run(aspect_ratio: float, chordwise: int, steps_per_cycle: int,
              case: str = "paper") -> tuple[float, float, int]:
    """PteraSoftware's C_T, C_P and spanwise panel count of one rectangular fin on the base
    spanwise mesh and the prescribed wake at ``chordwise`` panels and ``steps_per_cycle``."""
    text = resources.files("caudal").joinpath(PANEL_DATA).read_text(encoding="utf-8")
    for row in csv.DictReader(text.splitlines()):
        if (row["case"] == case and float(row["aspect_ratio"]) == aspect_ratio
                and row["wake"] == "prescribed" and row["spanwise_rule"] == "clip(round(2*AR),8,32)"
                and int(row["chordwise_panels"]) == chordwise
                and int(row["steps_per_cycle"]) == steps_per_cycle):
            return float(row["C_T"]), float(row["C_P"]), int(row["spanwise_panels"])
    raise ValueError(f"no PteraSoftware run of {case!r} at AR {aspect_ratio}, "
                     f"{chordwise} chordwise panels, {steps_per_cycle} steps per cycle")
