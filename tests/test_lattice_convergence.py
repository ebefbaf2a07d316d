"""The vortex lattice's convergence on the paper's motion (caudal.validation.lattice): the
order of its convergence when panels and time step are refined together, and PteraSoftware's
runs read back from the package data."""

from __future__ import annotations

import pytest

from caudal.config.paper import paper_case
from caudal.validation.lattice import lattice_coefficients, lattice_convergence, panel_run


@pytest.mark.slow
def test_refinement_at_a_fixed_wake_ratio_converges_at_first_order() -> None:
    """Chordwise panels and steps per cycle doubled together (the shed ring's length over a
    panel's fixed at 0.8): each change of C_T and C_P at most 0.65 of the one before (first
    order tends to 1/2), so that the table's extrapolated limit is a limit (AR 2, 8 spanwise
    panels, 3 -> 6 -> 12 chordwise)."""
    rows = lattice_convergence(2.0, ((3, 8, 20), (6, 8, 40), (12, 8, 80)))
    assert all(r.wake_ratio == pytest.approx(rows[0].wake_ratio) for r in rows)
    for name in ("C_T", "C_P"):
        a, b, c = (getattr(r, name) for r in rows)
        assert abs(c - b) < 0.65 * abs(b - a)


def test_a_row_reports_its_discretisation() -> None:
    row = lattice_coefficients(2.0, 2, 4, 20, cycles=2)
    assert (row.aspect_ratio, row.chordwise, row.spanwise, row.steps_per_cycle) == (2.0, 2, 4, 20)
    case = paper_case(0.3)  # U dt / (c / n_c), 20 steps of the motion's period, 2 panels
    period = 1.0 / case.motion.frequency  # type: ignore[union-attr]
    assert row.wake_ratio == pytest.approx(
        case.fluid.speed * period / 20 / (case.foil.chord / 2), rel=1e-12)
    assert row.C_T > 0 and row.C_P > row.C_T  # a propulsor: efficiency below one


def test_panel_runs_are_read_from_the_package_data() -> None:
    ct, cp, spanwise = panel_run(2.0, 6, 80)
    assert spanwise == 8 and 0 < ct < cp
    with pytest.raises(ValueError, match="no PteraSoftware run"):
        panel_run(3.0, 6, 80)
