"""The vortex lattice's convergence on the paper's motion (caudal.validation.lattice): the time
step alone, the chordwise panels alone, the AR 20 fin against the lifting line on the same
flat section, and PteraSoftware's runs read back from the package data."""

from __future__ import annotations

import pytest

from caudal.config.paper import paper_case
from caudal.validation.lattice import lattice_coefficients, lattice_convergence, panel_run


@pytest.mark.slow
def test_the_time_step_alone_moves_the_answer_by_less_than_one_percent() -> None:
    """With the wake started 0.35 U dt behind the trailing edge, 40, 44 (the case's default
    step, U dt = c / 8), 80 and 160 steps per cycle at 6 chordwise panels give C_T and C_P
    within 1 % of the 160-step run (AR 2, 8 spanwise panels); the earlier rule (the wake a
    quarter panel behind) moves C_T by more than 10 % over the same steps."""
    rows = lattice_convergence(2.0, ((6, 8, 40), (6, 8, 44), (6, 8, 80), (6, 8, 160)))
    for name in ("C_T", "C_P"):
        finest = getattr(rows[-1], name)
        assert all(getattr(r, name) == pytest.approx(finest, rel=0.01) for r in rows[:-1])
    coarse, fine = (lattice_coefficients(2.0, 6, 8, n, shed_fraction=None) for n in (40, 160))
    assert fine.C_T > 1.1 * coarse.C_T


@pytest.mark.slow
def test_chordwise_refinement_alone_converges_at_first_order() -> None:
    """Chordwise panels doubled at a fixed time step (4 -> 8 -> 16, 40 steps per cycle, AR 2):
    each change of C_T and C_P between 0.3 and 0.7 of the one before (first order: 1/2), so
    that the table's extrapolated limit is a limit."""
    rows = lattice_convergence(2.0, ((4, 8, 40), (8, 8, 40), (16, 8, 40)))
    for name in ("C_T", "C_P"):
        a, b, c = (getattr(r, name) for r in rows)
        assert 0.3 * abs(b - a) < abs(c - b) < 0.7 * abs(b - a)


@pytest.mark.slow
def test_high_aspect_ratio_fin_matches_the_lifting_line() -> None:
    """AR 20 on the paper's motion: the lattice's chordwise limit (Richardson from 6 and 12
    panels, 16 spanwise, 44 steps per cycle) within 3 % of caudal's lifting line on a flat
    section (foil.thickness = 0, the same thin fin), C_T and C_P (0.7 % and 0.5 % above it;
    the lifting line is itself 0.9 % and 1.1 % below the 2-D flat plate)."""
    coarse, fine = (lattice_coefficients(20.0, nc, 16, 44) for nc in (6, 12))
    chord = float(paper_case(0.3).foil.chord)
    from caudal.simulation import HarmonicMetrics, simulate
    result = simulate(paper_case(0.3, {"foil.span": 20 * chord, "foil.thickness": 0.0,
                                       "physics.finite_span": "lifting_line"}))
    assert isinstance(result.metrics, HarmonicMetrics)
    for name in ("C_T", "C_P"):
        limit = 2 * getattr(fine, name) - getattr(coarse, name)
        assert limit == pytest.approx(getattr(result.metrics, name), rel=0.03)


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


def test_the_convergence_table_has_a_row_per_mesh_and_a_column_pair_per_fin() -> None:
    from caudal.pages.lattice import convergence_lines
    meshes = ((2, 4, 20), (3, 4, 20))
    fins = [lattice_convergence(ar, meshes, cycles=2) for ar in (2.0, 4.0)]
    lines, figures = convergence_lines(fins)
    assert len(lines) == 2 + len(meshes) and lines[0].count("C_T") == 2
    assert f"{fins[1][1].C_P:.4f}" in lines[-1]
    expected = max(abs(getattr(f[0], q) / getattr(f[1], q) - 1) for f in fins
                   for q in ("C_T", "C_P"))
    assert figures["lattice_default_error"] == pytest.approx(expected, rel=1e-12)
