"""The compiled march (caudal.flow.compiled) against its slow twin, the Python march.

Both run the same algorithm; over the first 100 steps (before the rolled-up sheet amplifies
round-off, tests/test_march_reference.py) every history agrees to 1e-9 of its largest value and
every count exactly.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from caudal.flow import compiled
from caudal.flow.checks import CheckRecorder, sample_steps
from caudal.flow.geometry import joukowski_foil
from caudal.flow.kinematics import HarmonicMotion, ImpulsiveStart, Pose, pose_arrays, pose_at
from caudal.flow.march import FlowSettings, Foil, WakeState, locate
from caudal.flow.naca import naca_foil
from caudal.flow.solver import FlowResult, simulate_flow
from caudal.flow.wake import MergeSettings

CHORD = 0.1
STEPS = 100


def _foil(thickness: float = 0.12, pivot: float = 1 / 3) -> Foil:
    cmap = joukowski_foil(CHORD, thickness)
    le = float(np.real(cmap.z(np.array([-cmap.zeta_trailing_edge]))[0]))
    return Foil.from_map(cmap, le - pivot * CHORD, CHORD)


def _settings(**kw: object) -> FlowSettings:
    base = dict(speed=0.4, density=1000.0, time_step=1.0 / (0.74 * 64), n_steps=STEPS,
                core_radius=0.02 * CHORD, release_fraction=0.3,
                merge=MergeSettings(3.0, 1e-4, 0.4))
    base.update(kw)
    return FlowSettings(**base)  # type: ignore[arg-type]


MOTION = HarmonicMotion(0.075, 0.26, 0.74)
CASES = {
    "default": (_foil(), MOTION, _settings()),
    "flat_plate_pivot_quarter": (_foil(0.0, 0.25), HarmonicMotion(0.05, 0.4, 0.9, 1.2),
                                 _settings(time_step=1.0 / (0.9 * 64))),
    "early_merging": (_foil(), MOTION, _settings(merge=MergeSettings(0.3, 1e-2, 0.4))),
    "no_merging_body_release": (_foil(), MOTION, _settings(merge=None, release_rule="body")),
    "impulsive_origin": (_foil(), ImpulsiveStart(0.1), _settings(origin=3.0 - 2.0j)),
}


def _both(foil: Foil, motion: object, settings: FlowSettings) -> tuple[FlowResult, FlowResult]:
    py = simulate_flow(foil, motion, settings, compiled_march=False)  # type: ignore[arg-type]
    fast = simulate_flow(foil, motion, settings)  # type: ignore[arg-type]
    return py, fast


@pytest.mark.parametrize("name", list(CASES))
def test_compiled_march_equals_the_python_march(name: str) -> None:
    foil, motion, settings = CASES[name]
    assert compiled.compilable(foil, settings)
    py, fast = _both(foil, motion, settings)
    for key in ("impulse", "angular_impulse", "shed_gamma", "lesp", "force_x", "force_y",
                "moment"):
        a, b = np.asarray(getattr(py, key)), np.asarray(getattr(fast, key))
        assert a.shape == b.shape
        assert float(np.max(np.abs(a - b))) <= 1e-9 * float(np.max(np.abs(a))), key
    assert (py.n_vortices, py.merged, py.body_hits) == (fast.n_vortices, fast.merged,
                                                        fast.body_hits)
    if name == "early_merging":
        assert fast.merged > 10  # the merging's impulse bookkeeping is exercised


def test_the_observer_sees_the_same_flow() -> None:
    foil, motion, settings = CASES["default"]
    recorders = [CheckRecorder(foil, sample_steps(STEPS, 64), settings.core_radius)
                 for _ in range(2)]
    simulate_flow(foil, motion, settings, observer=recorders[0], compiled_march=False)
    simulate_flow(foil, motion, settings, observer=recorders[1],
                  observe_steps=recorders[1].steps)
    a, b = recorders
    assert a.circulation.keys() == b.circulation.keys()
    assert np.allclose(list(a.circulation.values()), list(b.circulation.values()),
                       rtol=0, atol=1e-15)
    assert np.allclose(a.speed_ratio, b.speed_ratio, rtol=1e-9)
    assert np.allclose(a.kutta, b.kutta, rtol=0, atol=1e-12)


def test_snapshots_and_progress() -> None:
    foil, motion, settings = CASES["default"]
    settings = dataclasses.replace(settings, snapshot_steps=(10, 55, STEPS))
    seen: list[float] = []
    py = simulate_flow(foil, motion, settings, compiled_march=False)
    fast = simulate_flow(foil, motion, settings, progress=seen.append)
    assert [s.time for s in py.snapshots] == [s.time for s in fast.snapshots]
    for s, t in zip(py.snapshots, fast.snapshots, strict=True):
        assert np.allclose(s.vortex_z, t.vortex_z, rtol=0, atol=1e-12)
        assert np.array_equal(s.body_z, t.body_z)
    assert seen == sorted(seen) and seen[-1] == 1.0


def test_a_wake_beyond_the_direct_sums_runs_on_the_python_march(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Under wake_method "auto" the Python march takes the tree code from TREE_CROSSOVER
    vortices; the compiled march hands such a run back whole, so it is the Python march's."""
    foil, motion, settings = CASES["no_merging_body_release"]
    monkeypatch.setattr(compiled, "TREE_CROSSOVER", 40)
    fast = simulate_flow(foil, motion, settings)
    py = simulate_flow(foil, motion, settings, compiled_march=False)
    assert np.array_equal(fast.impulse, py.impulse)


def test_what_the_compiled_march_does_not_cover() -> None:
    foil = _foil()
    naca = Foil.from_map(naca_foil(CHORD, 0.12), 0.0, CHORD)
    assert not compiled.compilable(naca, _settings())
    assert not compiled.compilable(foil, _settings(wake_method="tree"))
    assert not compiled.compilable(foil, _settings(threads=2, n_steps=2000))
    assert compiled.compilable(foil, _settings(threads=2))  # fewer vortices than threads need


def test_pose_arrays_are_pose_at_to_the_last_bit() -> None:
    t = np.arange(300) * 0.0071
    state = HarmonicMotion(0.05, 0.3, 0.8, 1.1).state(t)
    arrays = pose_arrays(state, t, 0.4, 0.017, 0.2 - 0.1j)
    for i in (0, 1, 137, 299):
        pose = pose_at(state, float(t[i]), 0.4, 0.017, i, 0.2 - 0.1j)
        fields = [getattr(pose, f.name) for f in dataclasses.fields(Pose)]
        assert fields == [a[i] for a in arrays]


def test_push_out_matches_the_python_locate() -> None:
    """Vortices inside the body are pushed just outside the circle, as march.locate does."""
    foil = _foil()
    cmap = foil.cmap
    rng = np.random.default_rng(3)
    sigma = rng.uniform(0.0, 2.0 * np.pi, 40)
    radius = foil.body.radius * rng.uniform(0.9, 1.3, 40)
    pose = pose_at(MOTION.state(np.array([0.3])), 0.3, 0.4, foil.pivot_x)
    z_body = cmap.z(radius * np.exp(1j * sigma))
    z = pose.origin + pose.rotation * z_body
    wake = WakeState(z.copy(), np.ones(z.size))
    zeta_py, zb_py = locate(foil, wake, pose)
    zeta, zb, zc = (np.zeros(z.size, complex) for _ in range(3))
    zc[:] = z
    assert cmap.__class__.__name__ == "JoukowskiMap"
    hits = compiled._locate(zc, z.size, pose.origin, pose.rotation, cmap.lam, cmap.offset,
                            foil.body.radius, zeta, zb, True)
    assert hits == wake.hits > 0
    assert np.allclose(zeta, zeta_py, rtol=0, atol=1e-15)
    assert np.allclose(zc, wake.z, rtol=0, atol=1e-15)


def test_the_surface_sums_equal_their_numpy_twins() -> None:
    """caudal.flow.pressure.wake_on_surface against pair_angle and the matrix sum it replaced."""
    from caudal.flow.march import TWO_PI_I
    from caudal.flow.pressure import pair_angle, wake_on_surface

    rng = np.random.default_rng(5)
    radius, cut = 0.03, np.pi
    sigma = cut + 2.0 * np.pi * (np.arange(64) + 0.5) / 64
    zeta_s = radius * np.exp(1j * sigma)
    zeta_v = radius * (1.0 + rng.uniform(1e-4, 3.0, 50)) * np.exp(1j * rng.uniform(0, 6.3, 50))
    gamma = rng.normal(size=50)
    img = radius**2 / np.conj(zeta_v)
    phi, dw = wake_on_surface(sigma, zeta_s, zeta_v, gamma, radius, cut)
    want_phi = pair_angle(sigma, zeta_v, radius, cut) @ gamma / (2.0 * np.pi)
    want_dw = (1.0 / (zeta_s[:, None] - zeta_v) - 1.0 / (zeta_s[:, None] - img)) @ gamma / TWO_PI_I
    assert np.allclose(phi, want_phi, rtol=0, atol=1e-12 * np.max(np.abs(want_phi)))
    assert np.allclose(dw, want_dw, rtol=0, atol=1e-12 * np.max(np.abs(want_dw)))


@pytest.mark.parametrize("fin", [{"span": 0.15},
                                 {"span": 0.3, "planform": "tapered", "taper": 0.5}])
def test_compiled_strips_equal_the_python_strips(fin: dict[str, object]) -> None:
    """caudal.flow.compiled_span against the lifting line's Python march: every strip's loads
    and onset velocity over the first 100 steps, and the counts."""
    from caudal.api import make_case
    from caudal.flow import compiled_span
    from caudal.flow.lifting_line import simulate_span
    from caudal.simulation.build import span_inputs

    physics = {"span_control": "three_quarter"} if "taper" in fin else {}
    case = make_case(foil=fin, physics=physics,
                     numerics={"cycles": 2, "steps_per_cycle": 50, "average_cycles": 1})
    inp = span_inputs(case)
    assert compiled_span.compilable(inp.foils, inp.settings)
    runs = [simulate_span(inp.foils, inp.planform, inp.span, inp.motion, inp.settings,
                          compiled_march=flag) for flag in (False, True)]
    py, fast = runs
    for key in ("force_x", "force_y", "moment", "onset", "circulation"):
        a, b = getattr(py, key), getattr(fast, key)
        assert float(np.max(np.abs(a - b))) <= 1e-9 * float(np.max(np.abs(a))), key
    for a, b in zip(py.strips, fast.strips, strict=True):
        assert (a.n_vortices, a.merged, a.body_hits) == (b.n_vortices, b.merged, b.body_hits)
        assert np.allclose(a.lesp, b.lesp, rtol=0, atol=1e-9 * float(np.max(np.abs(a.lesp))))


def test_the_laurent_series_and_the_map_equal_their_numpy_twins() -> None:
    """compiled._laurent against caudal.flow.body.laurent_eval, and the compiled Joukowski map
    and its inverse against caudal.flow.geometry.JoukowskiMap."""
    from caudal.flow.body import laurent_eval

    foil = _foil()
    cmap = foil.cmap
    rng = np.random.default_rng(11)
    zeta = foil.body.radius * (1.0 + rng.uniform(0.0, 3.0, 30)) * np.exp(
        1j * rng.uniform(0.0, 2 * np.pi, 30))
    want = laurent_eval(foil.body.h, zeta)
    got = np.array([compiled._laurent(foil.body.h, complex(q)) for q in zeta])
    assert np.allclose(got, want, rtol=1e-14, atol=0)
    z = cmap.z(zeta)
    assert np.allclose([compiled._z(complex(q), cmap.lam, cmap.offset) for q in zeta], z,
                       rtol=1e-14, atol=0)
    assert np.allclose([compiled._zeta(complex(q), cmap.lam, cmap.offset) for q in z],
                       cmap.zeta(z), rtol=1e-13, atol=0)
    assert np.allclose([compiled._dz(complex(q), cmap.lam, cmap.offset) for q in zeta],
                       cmap.dz(zeta), rtol=1e-13, atol=1e-15)
