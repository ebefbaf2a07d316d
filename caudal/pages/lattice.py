"""Section 8.5 of ``docs/validation.md``: the vortex lattice's convergence on the paper's motion,
written from :func:`caudal.validation.lattice.lattice_convergence` (part of
:func:`caudal.pages.span.span_section`)."""

from __future__ import annotations

from collections.abc import Sequence

from caudal.validation.lattice import CONVERGENCE_MESHES, LatticeRow, lattice_convergence

__all__ = ["lattice_part", "convergence_lines"]

FINS = (2.0, 8.0)
"""The aspect ratios of the table."""


def convergence_lines(fins: Sequence[Sequence[LatticeRow]]) -> tuple[list[str], dict[str, float]]:
    """The table of one row per mesh, one column pair per fin (the same meshes in each), and
    the figures: each fin's largest relative distance of the case defaults (the second last
    mesh) from the finest (the last), ``lattice_default_error``."""
    head = " | ".join(f"AR {rows[0].aspect_ratio:g} C_T | AR {rows[0].aspect_ratio:g} C_P"
                      for rows in fins)
    lines = [f"| n_c | n_s | steps/cycle | U dt / (c / n_c) | {head} |",
             "|---|---|---|---|" + "---|---|" * len(fins)]
    for i, row in enumerate(fins[0]):
        cells = " | ".join(f"{rows[i].C_T:.4f} | {rows[i].C_P:.4f}" for rows in fins)
        lines.append(f"| {row.chordwise} | {row.spanwise} | {row.steps_per_cycle} | "
                     f"{row.wake_ratio:.2f} | {cells} |")
    error = max(abs(getattr(rows[-2], q) / getattr(rows[-1], q) - 1)
                for rows in fins for q in ("C_T", "C_P"))
    return lines, {"lattice_default_error": error}


def lattice_part() -> tuple[list[str], dict[str, float]]:
    """The subsection's lines and figures (runs the table: minutes)."""
    fins = [lattice_convergence(ar, CONVERGENCE_MESHES) for ar in FINS]
    table, figures = convergence_lines(fins)
    lines = ["### 8.5 The vortex lattice's convergence", "",
             "`physics.finite_span = \"vortex_lattice\"` (docs/theory.md, section 11) on the "
             "paper's motion at St_TE = 0.3, rectangular flat fins of the paper's chord, mean "
             "C_T and C_P on the planform area over the last of 4 cycles "
             "(`caudal.validation.lattice.lattice_convergence`): the chordwise panels alone, the "
             "time step alone, the spanwise panels alone, the case defaults (12 x 12 panels, "
             "U dt = c / 8) and the finest run.", "", *table, "",
             f"The defaults are within {100 * figures['lattice_default_error']:.1f} % of the "
             "finest run; the time step alone moves the answer by less than 1 %, the panels "
             "converge at first order (docs/theory.md, section 11).", ""]
    return lines, figures
