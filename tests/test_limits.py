"""Limits before work (caudal.limits): the estimate against measured runs, refusal with exit 2,
and --force (issue 12)."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import pytest

from caudal.cli import main
from caudal.config import limits
from caudal.config.load import load_case
from caudal.errors import CaseError
from caudal.simulation import simulate

SHORT = ["numerics.cycles=2", "numerics.steps_per_cycle=20", "numerics.average_cycles=1"]


def sets(items: list[str]) -> list[str]:
    return [a for s in items for a in ("--set", s)]


@pytest.mark.parametrize("overrides", [
    ["numerics.cycles=3", "numerics.steps_per_cycle=64", "numerics.average_cycles=1"],
    ["numerics.cycles=2", "numerics.steps_per_cycle=128", "numerics.average_cycles=1",
     "numerics.wake_merge=false"],
])
def test_estimate_bounds_the_measured_run_from_above(overrides: list[str]) -> None:
    case = load_case(None, overrides)
    est = limits.estimate_case(case)
    tracemalloc.start()
    try:
        result = simulate(case)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert est.steps == result.flow.time.size - 1
    vortices = result.flow.n_vortices
    assert vortices <= est.vortices <= 4 * vortices
    assert peak <= est.memory_bytes <= limits.BASE_BYTES + 20 * peak


def test_issue_reproductions_are_refused_naming_the_key_and_the_estimate() -> None:
    for override, key in (("numerics.steps_per_cycle=1000000000", "numerics.steps_per_cycle"),
                          ("numerics.time_step=1e-9", "numerics.time_step"),
                          ("numerics.cycles=100000000", "numerics.cycles")):
        case = load_case(None, [override])
        with pytest.raises(CaseError) as info:
            limits.check_limits(case)
        assert info.value.key == key
        assert "steps" in info.value.message and "--force" in info.value.message
    assert limits.check_limits(load_case()).steps == 6 * 256


def test_cli_refuses_before_computing_and_force_overrides(tmp_path: Path, capsys,
                                                          monkeypatch) -> None:
    out = tmp_path / "run"
    code = main(["run", "--out", str(out), "--no-progress",
                 *sets([*SHORT, "numerics.steps_per_cycle=1000000000"])])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "numerics.steps_per_cycle" in err[0] and "TB" in err[0]
    assert list(tmp_path.iterdir()) == []
    # a small case beyond lowered limits: refused, then run with --force
    monkeypatch.setattr(limits, "LIMITS", limits.Limits(steps=10))
    assert main(["run", "--out", str(out), "--no-progress", *sets(SHORT)]) == 2
    assert "40 steps > 10" in capsys.readouterr().err
    assert main(["run", "--out", str(out), "--no-progress", "--force", *sets(SHORT)]) == 0
    assert (out / "summary.json").is_file()


@pytest.mark.parametrize(("override", "key"), [("foil.mass=1e300", "foil.mass"),
                                               ("fluid.speed=1e300", "fluid.speed"),
                                               ("foil.thickness=1e-12", "foil.thickness")])
def test_absurd_magnitudes_are_blamed_on_their_key(tmp_path: Path, capsys, override: str,
                                                   key: str) -> None:
    code = main(["run", "--out", str(tmp_path / "run"), "--no-progress",
                 *sets([*SHORT, override])])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith(f"caudal: error: {key}: "), err
    assert "Errno" not in err[0] and "(34" not in err[0]
    assert list(tmp_path.iterdir()) == []


# a chord of 1e6 m overflowed a^n in the map's series (caudal/flow/body.py, terms dropped
# anyway) and printed numpy's RuntimeWarnings (issue 22, low): now none is raised
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_scale_bounds_keep_results_scale_free() -> None:
    """At the ends of the accepted magnitudes, C_T and St_TE stay those of the default scale."""
    base = simulate(load_case(None, SHORT)).metrics.as_dict()
    for scale in (["fluid.speed=1e-6"], ["fluid.speed=1e6"], ["foil.chord=1e6"],
                  ["foil.chord=1e-6"]):
        m = simulate(load_case(None, [*SHORT, *scale])).metrics.as_dict()
        assert m["C_T"] == pytest.approx(base["C_T"], rel=1e-3)
        assert m["St_TE"] == pytest.approx(base["St_TE"], rel=1e-3)
    # the NACA map's series scales by chord^n: up to 1e4 m (caudal.config.schema.NACA_MAX_CHORD)
    naca = simulate(load_case(None, [*SHORT, "foil.profile=naca"])).metrics.as_dict()
    for chord in ("1e-6", "1e4"):
        m = simulate(load_case(None, [*SHORT, "foil.profile=naca", f"foil.chord={chord}"]))
        assert m.metrics.C_T == pytest.approx(naca["C_T"], rel=2e-3)


# ---------------------------------------------------------------------------------------------
# issue 22: the same limits everywhere, before any work; --force cannot start the impossible
# ---------------------------------------------------------------------------------------------

HUGE = {"steps_per_cycle": 10**9, "cycles": 2, "average_cycles": 1}


@pytest.fixture
def big_machine(monkeypatch):
    """A machine with 1 PB of memory: only the limits refuse (the test does not depend on the
    memory of the machine it runs on)."""
    monkeypatch.setattr(limits, "machine_memory", lambda: 1e15)


@pytest.fixture
def small_machine(monkeypatch):
    """A machine with 16 GB of memory."""
    monkeypatch.setattr(limits, "machine_memory", lambda: 16e9)


@pytest.fixture
def no_flow(monkeypatch):
    """Any attempt to compute is a failure: the limits come first."""
    import caudal.simulation.free as free_module
    import caudal.simulation.run as run_module

    def flow(*args, **kwargs):
        raise AssertionError("the flow must not start")

    monkeypatch.setattr(run_module, "simulate_flow", flow)
    # imported by the run where a case has free joints: patched where it is found
    monkeypatch.setattr(free_module, "simulate_free_joints", flow)


def test_the_python_api_applies_the_limits(no_flow, big_machine) -> None:
    """Issue 22, severe 2: caudal.run(steps_per_cycle=10**9, ...) grew to 24 GB and was killed."""
    import caudal

    with pytest.raises(CaseError, match="too large to start") as info:
        caudal.run(**HUGE)
    assert info.value.key == "numerics.steps_per_cycle" and "force=True" in info.value.message
    with pytest.raises(CaseError, match="too large to start"):
        simulate(load_case(None, [f"numerics.{k}={v}" for k, v in HUGE.items()]))


def test_force_cannot_start_a_case_beyond_the_machine(no_flow, small_machine, capsys,
                                                      tmp_path: Path) -> None:
    import caudal

    with pytest.raises(CaseError, match="cannot run here") as info:
        caudal.run(force=True, **HUGE)
    assert "memory" in info.value.message and "--force does not lift" in info.value.message
    code = main(["run", "--out", str(tmp_path / "run"), "--no-progress", "--force",
                 *sets([f"numerics.{k}={v}" for k, v in HUGE.items()])])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "cannot run here" in err[0], err
    assert list(tmp_path.iterdir()) == []
    code = main(["run", "--out", str(tmp_path / "run"), "--no-progress",
                 *sets([f"numerics.{k}={v}" for k, v in HUGE.items()])])
    err = capsys.readouterr().err.strip().splitlines()  # not told to use --force
    assert code == 2 and len(err) == 1 and "cannot run here" in err[0], err


def test_force_starts_a_case_beyond_the_limits_but_within_the_machine(monkeypatch) -> None:
    import caudal

    monkeypatch.setattr(limits, "LIMITS", limits.Limits(steps=10))
    with pytest.raises(CaseError, match="40 steps > 10"):
        caudal.run(cycles=2, steps_per_cycle=20, average_cycles=1)
    result = caudal.run(cycles=2, steps_per_cycle=20, average_cycles=1, force=True)
    assert result.simulation.flow.time.size == 41


def test_running_out_of_memory_is_one_line(monkeypatch, capsys, tmp_path: Path) -> None:
    import caudal.simulation

    def simulate(case, progress=None, force=False):
        raise MemoryError

    monkeypatch.setattr(caudal.simulation, "simulate", simulate)
    code = main(["run", "--out", str(tmp_path / "run"), "--no-progress", *sets(SHORT)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "out of memory" in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_applies_the_limits_to_every_point_before_its_pool(no_flow, big_machine, capsys,
                                                                   monkeypatch,
                                                                   tmp_path: Path) -> None:
    """Issue 22, severe 2: a sweep whose base has steps_per_cycle = 1e9 tried 14.9 GiB a point."""
    from caudal.sweep import load_sweep, run_cases

    path = tmp_path / "sweep.toml"
    path.write_text('[base.numerics]\nsteps_per_cycle = 1000000000\n'
                    '[axes]\n"motion.st_te" = [0.2, 0.3]\n', encoding="utf-8")
    out = tmp_path / "map"
    code = main(["sweep", str(path), "--out", str(out), "--jobs", "2", "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "numerics.steps_per_cycle" in err[0] and "motion.st_te = 0.2" in err[0]
    assert "too large to start" in err[0] and not out.exists()
    monkeypatch.setattr(limits, "machine_memory", lambda: 16e9)
    code = main(["sweep", str(path), "--out", str(out), "--force", "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "cannot run here" in err[0], err
    monkeypatch.setattr(limits, "machine_memory", lambda: 1e15)
    with pytest.raises(CaseError, match="too large to start"):
        run_cases(load_sweep(path).cases(), out)
    assert not out.exists()
    # only one point too large: still refused before any case runs
    mixed = tmp_path / "mixed.toml"
    mixed.write_text('[base.numerics]\ncycles = 2\naverage_cycles = 1\n'
                     '[axes]\n"numerics.steps_per_cycle" = [20, 100000000]\n', encoding="utf-8")
    with pytest.raises(CaseError, match="numerics.steps_per_cycle = 100000000"):
        run_cases(load_sweep(mixed).cases(), out)
    assert not out.exists()


def test_the_estimate_counts_a_fins_strips_and_bounds_the_run() -> None:
    """Issue 29: the estimate ignored numerics.span_stations (16 stations measured 5.5 times the
    time and 1.7 times the memory of 1, with the same estimate). A fin's estimate grows with its
    stations and bounds the measured wake and memory from above."""
    base = [*SHORT, "foil.span=0.6"]
    one, eight = (load_case(None, [*base, f"numerics.span_stations={n}"]) for n in (1, 8))
    est_one, est_eight = limits.estimate_case(one), limits.estimate_case(eight)
    assert est_eight.seconds > est_one.seconds and est_eight.memory_bytes > est_one.memory_bytes
    tracemalloc.start()
    try:
        result = simulate(eight)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert result.fin is not None and result.fin.strips is not None
    wake = sum(strip.n_vortices for strip in result.fin.strips.strips)
    assert wake <= est_eight.vortices
    assert peak <= est_eight.memory_bytes
