"""The vortex lattice (caudal.flow.lattice) against a numpy twin, exact far fields, the steady
3-D panel values in the package data, Helmbold's formula, the elliptic fin's induced drag and
its own steady solver as the long-time limit of the unsteady march."""

from __future__ import annotations

import csv
import math
from importlib import resources

import numpy as np
import pytest

from caudal.flow.kinematics import ImpulsiveStart
from caudal.flow.lattice.kernels import grid_velocity, ring_velocities, wake_velocity
from caudal.flow.lattice.mesh import build_lattice, with_wake_start
from caudal.flow.lattice.steady import steady_lattice
from caudal.flow.lattice.unsteady import simulate_lattice
from caudal.flow.planform import Planform

CHORD = 0.1


def _segment_twin(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Biot-Savart of a unit filament a -> b at points p (plain numpy, no cut-off)."""
    r1, r2, r0 = p - a, p - b, b - a
    cross = np.cross(r1, r2)
    dot = (r0 * (r1 / np.linalg.norm(r1, axis=-1, keepdims=True)
                 - r2 / np.linalg.norm(r2, axis=-1, keepdims=True))).sum(-1)
    return cross * (dot / (4 * np.pi * (cross**2).sum(-1)))[..., None]


def _ring_twin(p: np.ndarray, f0, b0, b1, f1) -> np.ndarray:
    return sum(_segment_twin(p, a, b) for a, b in ((f0, b0), (b0, b1), (b1, f1), (f1, f0)))


def _grid(rng: np.random.Generator, rows: int = 3, cols: int = 4) -> np.ndarray:
    x, z = np.meshgrid(-np.arange(rows + 1.0), np.arange(cols + 1.0), indexing="ij")
    g = np.stack([x, np.zeros_like(x), z], axis=-1)
    return g + 0.1 * rng.standard_normal(g.shape)


def test_ring_velocities_match_numpy_twin() -> None:
    rng = np.random.default_rng(1)
    grid = _grid(rng)
    points = rng.uniform(-3, 3, (7, 3)) + np.array([0.0, 0.5, 2.0])
    got = ring_velocities(points, grid)
    for i in range(3):
        for j in range(4):
            want = _ring_twin(points, grid[i, j], grid[i + 1, j], grid[i + 1, j + 1],
                              grid[i, j + 1])
            np.testing.assert_allclose(got[:, i * 4 + j], want, rtol=1e-12, atol=1e-14)


def test_grid_sum_over_segments_equals_sum_over_rings() -> None:
    rng = np.random.default_rng(2)
    grid = _grid(rng)
    gamma = rng.standard_normal((3, 4))
    points = rng.uniform(-3, 3, (9, 3)) + np.array([0.0, 0.7, 2.0])
    by_rings = np.einsum("prk,r->pk", ring_velocities(points, grid), gamma.ravel())
    np.testing.assert_allclose(grid_velocity(points, grid, gamma, 3), by_rings, rtol=1e-11,
                               atol=1e-14)
    np.testing.assert_allclose(grid_velocity(points, grid, gamma, 2),
                               np.einsum("prk,r->pk", ring_velocities(points, grid[:3]),
                                         gamma[:2].ravel()), rtol=1e-11, atol=1e-14)


def test_wake_sum_in_one_pass_matches_the_grid_sum() -> None:
    """The march's wake kernel (corner distances shared, rows oldest first) is the grid sum
    over the rows read newest first, to round-off, for every number of rings shed."""
    rng = np.random.default_rng(3)
    wake = np.ascontiguousarray(_grid(rng, rows=5, cols=4))
    gamma = rng.standard_normal((5, 4))
    points = rng.uniform(-3, 3, (8, 3)) + np.array([0.0, 0.6, 2.0])
    for rings in range(6):
        want = grid_velocity(points, wake[rings::-1], gamma[rings - 1::-1] if rings else gamma,
                             rings)
        np.testing.assert_allclose(wake_velocity(points, wake, gamma, rings), want,
                                   rtol=1e-11, atol=1e-14)


def test_small_ring_far_field_is_a_dipole() -> None:
    """A ring of area A far away is a dipole of moment Gamma A n (n right-handed)."""
    h = 1e-3
    grid = np.array([[[0, 0, 0], [0, 0, h]], [[-h, 0, 0], [-h, 0, h]]], dtype=float)
    moment = np.array([0.0, h * h, 0.0])  # the traversal F0 -> B0 -> B1 -> F1 turns about +y
    points = np.array([[0.3, 0.4, -0.2], [-0.1, -0.5, 0.6], [0.0, 1.0, 0.0]])
    r = points - np.array([-h / 2, 0, h / 2])
    d = np.linalg.norm(r, axis=1, keepdims=True)
    dipole = (3 * r * (r @ moment)[:, None] / d**2 - moment) / (4 * np.pi * d**3)
    np.testing.assert_allclose(ring_velocities(points, grid)[:, 0], dipole, rtol=1e-5)


@pytest.mark.parametrize("shape,taper", [("rectangular", 1.0), ("tapered", 0.4),
                                         ("elliptic", 1.0)])
def test_lattice_lies_on_the_planform(shape: str, taper: float) -> None:
    planform = Planform(0.3, CHORD, shape, taper)
    lattice = build_lattice(planform, 1 / 3, 5, 12)
    x, z = lattice.collocation[:, 0], lattice.collocation[:, 2]
    chord = planform.chord(z)
    assert np.all(x < chord / 3) and np.all(x > -2 * chord / 3)
    assert np.all(np.abs(z) < planform.span / 2)
    spacing = np.diff(lattice.grid[0, :, 2])
    assert spacing[0] < spacing[len(spacing) // 2] / 5  # cosine spacing: fine at the tips
    if shape == "rectangular":  # the rings are the panels shifted a quarter panel aft
        assert lattice.area[:, 1].sum() == pytest.approx(planform.area, rel=1e-12)


def test_wake_start_moves_only_the_trailing_edge_rings_back_legs() -> None:
    """``wake_start`` puts the last row of corners that far behind the trailing edge, keeps
    every other row and the collocation points, and leaves those legs out of the bound
    segments (they belong to the wake); the steady lattice, whose back legs carry no strength,
    moves only by where its wake (along the stream, at alpha to the chord) leaves the chord's
    line, 0.04 chords further aft: less than 0.1 %."""
    planform = Planform(0.3, CHORD, "elliptic")
    base = build_lattice(planform, 1 / 3, 4, 8)
    moved = with_wake_start(base, 0.004)
    chord = planform.chord(base.grid[-1, :, 2])
    np.testing.assert_allclose(moved.grid[-1, :, 0], -2 / 3 * chord - 0.004, atol=1e-15)
    np.testing.assert_array_equal(moved.grid[:-1], base.grid[:-1])
    np.testing.assert_array_equal(moved.collocation, base.collocation)
    assert len(moved.legs) == len(base.legs) - base.spanwise and np.all(moved.leg_te < 0)
    alpha = math.radians(3)
    assert steady_lattice(moved, alpha).lift_coefficient == pytest.approx(
        steady_lattice(base, alpha).lift_coefficient, rel=1e-3)
    with pytest.raises(ValueError, match="wake_start"):
        with_wake_start(base, -1e-3)
    with pytest.raises(ValueError, match="shed_fraction"):
        simulate_lattice(base, ImpulsiveStart(alpha), 0.4, 1000.0, 0.01, 3, shed_fraction=0.0)


def _steady_panels() -> list[tuple[float, float]]:
    text = resources.files("caudal").joinpath("data/pterasoftware/steady.csv").read_text()
    return [(float(r["aspect_ratio"]), float(r["lift_slope_alpha2"]))
            for r in csv.DictReader(text.splitlines())]


def _slope(aspect_ratio: float, nc: int = 12, ns: int = 24, shape: str = "rectangular",
           collocation: str = "angular") -> float:
    planform = Planform(aspect_ratio * CHORD, CHORD, shape)
    planform = Planform(aspect_ratio * planform.area / planform.span, CHORD, shape)
    lattice = build_lattice(planform, 1 / 3, nc, ns, collocation)
    return steady_lattice(lattice, math.radians(2)).lift_slope


@pytest.mark.parametrize("aspect_ratio,panels", _steady_panels())
def test_steady_lift_slope_matches_3d_panels(aspect_ratio: float, panels: float) -> None:
    """Within 2 % of PteraSoftware's steady flat rectangular fins on the same 12 x 24 mesh
    with the same (span midpoint) collocation rule: the same scheme, another code."""
    assert _slope(aspect_ratio, collocation="midpoint") == pytest.approx(panels, rel=0.02)


@pytest.mark.parametrize("aspect_ratio", [1.0, 2.0, 4.0])
def test_angular_collocation_is_the_converged_limit(aspect_ratio: float) -> None:
    """The angular rule's lift slope does not move with the spanwise panels (12 -> 48, within
    0.1 %) and is the limit of the midpoint rule, whose error falls as 1 / n_s: Richardson's
    2 a(96) - a(48) of the midpoint rule within 0.2 % of the angular rule at 12 panels."""
    angular = _slope(aspect_ratio, ns=12)
    assert _slope(aspect_ratio, ns=48) == pytest.approx(angular, rel=1e-3)
    limit = 2 * _slope(aspect_ratio, ns=96, collocation="midpoint") - _slope(
        aspect_ratio, ns=48, collocation="midpoint")
    assert limit == pytest.approx(angular, rel=2e-3)


def _helmbold(aspect_ratio: float) -> float:
    """Helmbold's lift slope [1/rad], a = 2 pi AR / (2 + sqrt(AR^2 + 4)) (elliptic loading)."""
    return 2 * math.pi * aspect_ratio / (2 + math.sqrt(aspect_ratio**2 + 4))


@pytest.mark.parametrize("aspect_ratio", [0.5, 1.0])
def test_rectangular_lift_slope_matches_helmbold_at_low_aspect_ratio(aspect_ratio: float) -> None:
    """Helmbold's formula within 3 % for rectangular fins of AR 1 and below (converged
    lattice), where the planform matters little. At AR 1.5, 2, 4 and 8 the converged
    rectangular fin is 3.5 %, 5 %, 7 % and 6.5 % below it: the formula rests on elliptic
    loading (docs/theory.md, section 11)."""
    assert _slope(aspect_ratio) == pytest.approx(_helmbold(aspect_ratio), rel=0.03)


@pytest.mark.parametrize("aspect_ratio", [1.5, 2.0, 4.0, 8.0])
def test_elliptic_lift_slope_matches_helmbold(aspect_ratio: float) -> None:
    """The elliptic fin, whose loading Helmbold's formula assumes: within 3 % of it from AR
    1.5 to 8 (12 x 48 panels; +2.3 %, -0.8 %, -2.9 %, -2.2 %)."""
    slope = _slope(aspect_ratio, ns=48, shape="elliptic")
    assert slope == pytest.approx(_helmbold(aspect_ratio), rel=0.03)


@pytest.mark.xfail(strict=True, reason="the elliptic lattice is +5.6 % above Helmbold at AR 1 "
                   "and does not settle with the spanwise panels (docs/theory.md, section 11)")
def test_elliptic_lift_slope_matches_helmbold_at_aspect_ratio_one() -> None:
    assert _slope(1.0, ns=48, shape="elliptic") == pytest.approx(_helmbold(1.0), rel=0.03)


def _efficiency(shape: str) -> float:
    """Span efficiency C_L^2 / (pi AR C_Di) of an AR 6 fin, 8 x 32 panels, at 3 degrees."""
    span = 6 * CHORD * (math.pi / 4 if shape == "elliptic" else 1.0)
    lattice = build_lattice(Planform(span, CHORD, shape), 0.25, 8, 32)
    s = steady_lattice(lattice, math.radians(3))
    ar = lattice.planform.aspect_ratio
    return s.lift_coefficient**2 / (math.pi * ar * s.drag_coefficient)


def test_rectangular_fin_has_more_induced_drag_than_elliptic() -> None:
    assert _efficiency("rectangular") < _efficiency("elliptic")


@pytest.mark.xfail(strict=True, reason="the near-field (Kutta-Joukowski) induced drag of the "
                   "elliptic fin is 5.8 % below Prandtl's minimum at 8 x 32 panels")
def test_elliptic_fin_induced_drag_is_prandtls_minimum() -> None:
    """The elliptic fin's induced drag is C_L^2 / (pi AR) (e = 1), within 3 %."""
    assert _efficiency("elliptic") == pytest.approx(1.0, abs=0.03)


def test_impulsive_start_tends_to_the_steady_lattice() -> None:
    """The march after an impulsive start tends to the steady solver's lift (extrapolated in
    1/s and 1/s^2 over the second half, s the chords travelled)."""
    alpha, speed = math.radians(4), 0.4
    lattice = build_lattice(Planform(3 * CHORD, CHORD), 1 / 3, 4, 10)
    steady = steady_lattice(lattice, alpha)
    dt = CHORD / (4 * speed)
    run = simulate_lattice(lattice, ImpulsiveStart(alpha), speed, 1000.0, dt, 121)
    q = 0.5 * 1000.0 * speed**2 * lattice.planform.area
    lift = (run.force_y * math.cos(alpha) - run.force_x * math.sin(alpha)) / q
    s = speed * run.time / CHORD
    sel = s > s[-1] / 2
    design = np.column_stack([np.ones(sel.sum()), 1 / s[sel], 1 / s[sel] ** 2])
    limit = np.linalg.lstsq(design, lift[sel], rcond=None)[0][0]
    assert limit == pytest.approx(steady.lift_coefficient, rel=0.01)


def _fin_case(**numerics: float) -> object:
    from caudal.config.paper import paper_case
    values = {"foil.span": 2 * CHORD, "physics.finite_span": "vortex_lattice",
              "numerics.cycles": 3, "numerics.average_cycles": 1,
              "numerics.steps_per_cycle": 40,
              "numerics.chordwise_panels": 3, "numerics.spanwise_panels": 8}
    return paper_case(0.3, {**values, **{f"numerics.{k}": v for k, v in numerics.items()}})


def test_a_fin_case_runs_through_the_lattice() -> None:
    """The case's key reaches the lattice: the run's thrust coefficient is the lattice's own
    mean over the last cycle (on the planform area) and the note names the model."""
    from caudal.simulation import HarmonicMetrics, simulate
    case = _fin_case()
    result = simulate(case)  # type: ignore[arg-type]
    assert isinstance(result.metrics, HarmonicMetrics)
    motion = case.motion  # type: ignore[attr-defined]
    from caudal.simulation.lattice import lattice_steps

    lattice = build_lattice(Planform(2 * CHORD, CHORD), 1 / 3, 3, 8)
    dt, steps = lattice_steps(case, CHORD)  # type: ignore[arg-type]
    per_cycle = round(1 / motion.frequency / dt)
    assert steps == 3 * per_cycle and dt * 0.4 <= 0.125 * CHORD * (1 + 1e-12)
    run = simulate_lattice(lattice, motion, 0.4, 1000.0, dt, steps + 1)
    q = 0.5 * 1000.0 * 0.4**2 * lattice.planform.area
    assert result.metrics.C_T == pytest.approx(
        run.force_x[2 * per_cycle:3 * per_cycle].mean() / q, rel=0.02)
    assert any("vortex lattice" in note for note in result.notes)


def test_bad_lattice_keys_name_the_key() -> None:
    from caudal.errors import CaseError
    with pytest.raises(CaseError, match="numerics.chordwise_panels"):
        _fin_case(chordwise_panels=0)
