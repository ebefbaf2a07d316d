"""Figures, the written report and the outputs of the paper study (:mod:`caudal.paper.study`).

Figures use matplotlib's object API (no pyplot), imported only when a figure is drawn. Every
number in ``report.md`` is formatted from the :class:`~caudal.paper.study.Study`;
``tests/test_reproduce.py`` checks that the report's table equals ``sweep.csv``.
"""

from __future__ import annotations

import platform
from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from caudal.config.model import Case
from caudal.config.paper import PAPER_CASE
from caudal.paper.claims import (
    Claim,
    combined_savable,
    combined_saving,
    evaluate_claims,
    saving_bound,
)
from caudal.paper.files import STUDY_OUTPUTS
from caudal.paper.measured import experiment_section, measured_points, tables
from caudal.paper.savings import JOINTS, recommendation_section, savings_section
from caudal.paper.span import span_curves, span_section
from caudal.paper.study import (
    MASS_FACTORS,
    Study,
    post_process,
    run_study,
    run_study_cases,
    study_case,
    write_dataset,
    write_table,
)
from caudal.paper.text import percent
from caudal.plots import paper as figures
from caudal.version import __version__

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr

__all__ = [
    "CAPTION",
    "TABLE_COLUMNS",
    "markdown_table",
    "write_report",
    "write_outputs",
    "reproduce",
    "check_study_folder",
    "STUDY_MARKER",
    "STUDY_FILES",
    "STUDY_OUTPUTS",
]

_QUICK = "QUICK smoke-test numerics, not converged"




def _caption() -> str:
    fluid, foil, motion = PAPER_CASE["fluid"], PAPER_CASE["foil"], PAPER_CASE["motion"]
    return (f"NACA 0012 stand-in ({100 * foil['thickness']:g} % Joukowski), "
            f"c = {foil['chord']:g} m, U = {fluid['speed']:g} m/s, h* = {motion['h_star']:g}, "
            f"alpha0 = {motion['alpha0_deg']:g} deg, phi = {motion['phase_deg']:g} deg, "
            f"pivot at c/{1 / foil['pivot']:.3g}")


CAPTION = _caption()
"""Figure caption naming the paper's case (:data:`caudal.config.paper.PAPER_CASE`)."""


_pct = percent


TABLE_COLUMNS = (
    ("St_TE", "St_TE", "{:.2f}"), ("St", "St", "{:.3f}"), ("theta0_deg", "theta0 [deg]", "{:.2f}"),
    ("frequency_hz", "f [Hz]", "{:.4f}"), ("C_T", "C_T", "{:.4f}"), ("C_P", "C_P", "{:.4f}"),
    ("efficiency", "eta", "{:.4f}"), ("alpha_max_deg", "alpha_max [deg]", "{:.2f}"),
    ("lesp_max", "LESP_max", "{:.3f}"),
    ("lateral_savable_fraction", "lat. savable", "{:.4f}"),
    ("lateral_constant_saved_fraction", "lat. const", "{:.4f}"),
    ("lateral_variable_saved_fraction", "lat. var", "{:.4f}"),
    ("lateral_optimal_saved_fraction", "lat. opt", "{:.4f}"),
    ("lateral_compliance_opt", "C_lop [m/(N/m)]", "{:.4g}"),
    ("rotational_savable_fraction", "rot. savable", "{:.4f}"),
    ("rotational_constant_saved_fraction", "rot. const", "{:.4f}"),
    ("rotational_variable_saved_fraction", "rot. var", "{:.4f}"),
    ("rotational_optimal_saved_fraction", "rot. opt", "{:.4f}"),
    ("rotational_compliance_opt", "C_rop [rad/(N m/m)]", "{:.4g}"),
    ("lateral_load_higher_harmonic_share", "lat. HH share", "{:.3f}"),
    ("rotational_load_higher_harmonic_share", "rot. HH share", "{:.3f}"),
)


def markdown_table(table: xr.Dataset) -> list[str]:
    """The sweep table as markdown (the test compares it with sweep.csv)."""
    head = "| " + " | ".join(h for _, h, _ in TABLE_COLUMNS) + " |"
    lines = [head, "|" + "---|" * len(TABLE_COLUMNS)]
    for i in range(len(table["St_TE"].values)):
        cells = (fmt.format(table[k].values[i]) for k, _, fmt in TABLE_COLUMNS)
        lines.append("| " + " | ".join(cells)
                     + " |")
    return lines


def _readings_section(study: Study) -> list[str]:
    lines = ["## Which reading of the paper reproduces which claim", "",
             "Each reading is a post-process of the same load histories (the flow does not "
             "depend on the springs). Lateral / rotational energy saved relative to the rigid "
             "drive's positive work.", "",
             "| St_TE | reading | lat. C_op | lat. savable | lat. const | lat. var | lat. opt "
             "| rot. C_op | rot. savable | rot. const | rot. var | rot. opt |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for st, readings in sorted(study.readings.items()):
        for name, joints in readings.items():
            la, ro = joints["lateral"], joints["rotational"]
            lines.append(
                f"| {st:.2f} | {name} | {la['compliance_opt']:.3g} | {_pct(la['savable'])} | "
                f"{_pct(la['constant'])} | {_pct(la['variable'])} | {_pct(la['optimal'])} | "
                f"{ro['compliance_opt']:.3g} | {_pct(ro['savable'])} | {_pct(ro['constant'])} | "
                f"{_pct(ro['variable'])} | {_pct(ro['optimal'])} |")
    lines += ["", *_large_percentages(study),
              "- **baseline**: caudal's model (Y is the load on the foil, Eq. 20; mass per "
              "unit span; the tuner cannot regenerate).",
              "- **free_tuning**: the tuning mechanism costs nothing. The linear programme then "
              "lets the tuner drive the foil and 'saves' nearly everything: free tuning is not a "
              "physical yardstick, and the paper's law still does not save lateral energy.",
              "- **load_sign**: Eq. 20 read with Y, M exerted *by* the foil. Positive constant "
              "springs then exist and recover most of the (now large) negative work, which "
              "matches claim 3, but this reading makes the water do work on a foil that "
              "propels it: it violates the energy balance (the rigid drive's net work becomes "
              "minus the hydrodynamic power).", ""]
    if study.literal_phase is not None:
        lp = study.literal_phase
        lines += ["### The literal sign of phi (yaw adding to the angle of attack)", "",
                  "| St_TE | theta0 [deg] | alpha_max [deg] | C_T | eta | lat. C_op | "
                  "lat. savable | rot. savable |", "|---|---|---|---|---|---|---|---|"]
        for i in range(len(lp["St_TE"].values)):
            lines.append(f"| {lp['St_TE'].values[i]:.2f} | {lp['theta0_deg'].values[i]:.2f} | "
                         f"{lp['alpha_max_deg'].values[i]:.1f} | {lp['C_T'].values[i]:.3f} | "
                         f"{lp['efficiency'].values[i]:.3f} | "
                         f"{lp['lateral_compliance_opt'].values[i]:.3g} | "
                         f"{_pct(lp['lateral_savable_fraction'].values[i])} | "
                         f"{_pct(lp['rotational_savable_fraction'].values[i])} |")
        lines += ["", "With phi = -90 deg the realised maximum angle of attack is far above the "
                  "nominal 15 deg, so this reading does not describe Anderson et al.'s case; "
                  "caudal's phi = +90 deg gives alpha_max = 15 deg (table above).", ""]
    lines += ["### Where springs pay off: foil mass", "",
              "| St_TE | k_water, simulated [N/m per m] | k_water, Theodorsen | m w^2 [N/m per m] "
              "| mass factor for C_lop > 0 |",
              "|---|---|---|---|---|"]
    for st, (kw, mw2, klin) in sorted(study.stiffness.items()):
        rows = study.mass.get(st, {})
        ok = [f for f in MASS_FACTORS if rows.get(f, {}).get("lateral_feasible", 0) > 0.5]
        lines.append(f"| {st:.2f} | {kw:.1f} | {klin:.1f} | {mw2:.1f} | "
                     f"{'>= ' + format(min(ok), 'g') if ok else 'none tested'} |")
    lines += ["", "The lateral drive load is mass-like (a positive constant spring exists, "
              "Eq. 36) only when the foil's inertia term m w^2 exceeds the in-phase stiffness "
              "with which the water resists the sway; at the paper's mass it is several times "
              "smaller (fig_readings.png). " + _linear_sentence(study), ""]
    return lines


def _large_percentages(study: Study) -> list[str]:
    """Sentences saying what a savable fraction above 100 % or a saving below -100 % means,
    when the table holds one."""
    values = [(name, j, key, v) for readings in study.readings.values()
              for name, joints in readings.items() for j, d in joints.items()
              for key, v in d.items() if key != "compliance_opt" and np.isfinite(v)]
    out = []
    if any(key == "savable" and v > 1.0 for _, _, key, v in values):
        out.append("A savable fraction above 100 % is no error: 2 |W-| / (W+ + |W-|) exceeds 1 "
                   "when the water does more work on the joint than the drive does (|W-| > W+, "
                   "docs/energy.md, section 2); the most any spring saves a drive that cannot "
                   "regenerate is |W-| / W+, at most 100 %.")
    low = [v for _, _, key, v in values if key != "savable" and v < -1.0]
    if low:
        out.append(f"A saving below -100 % (down to {percent(min(low))}) means the scheme costs "
                   "more than twice the rigid drive: the percentages are of the rigid drive's "
                   "positive work, which is small there, while the paper's law makes its tuner "
                   "do large work at the load's zeros.")
    return [*out, ""] if out else []


def _linear_sentence(study: Study) -> str:
    """What linear theory says about the sign, from the numbers."""
    agree = [st for st, (kw, mw2, kl) in study.stiffness.items() if (kl > mw2) == (kw > mw2)]
    differ = sorted(set(study.stiffness) - set(agree))
    text = ("Linear (Theodorsen) theory for the same motion, an independent estimate of the water "
            "stiffness, agrees on the sign of C_lop at "
            + (", ".join(f"{s:.2f}" for s in sorted(agree)) or "no St_TE"))
    if differ:
        text += (" but not at " + ", ".join(f"{s:.2f}" for s in differ)
                 + ", where the large amplitude makes the simulated water much stiffer than "
                 "linear theory predicts")
    return text + "."


def write_report(study: Study, claims: list[Claim], folder: Path,
                 numerics: dict[str, object]) -> Path:
    """``report.md`` in ``folder`` (written atomically)."""
    from caudal.files import atomic_write_text

    t = study.table
    var = combined_saving(t, "variable")
    lines = ["# The founding paper's study, redone", "",
             f"caudal {__version__}, Python {platform.python_version()}, numpy {np.__version__}; "
             f"{_QUICK if study.quick else 'converged default numerics'}: "
             + ", ".join(f"{k} = {v}" for k, v in numerics.items())
             + f". Wall time of this run (cases computed or loaded, post-processing): "
             f"{study.wall_seconds:.1f} s.", "",
             CAPTION + f". Mass {PAPER_CASE['foil']['mass']:g} kg/m and I_zz = "
             f"{PAPER_CASE['foil']['inertia']:g} kg m^2/m about the pivot, x_G = "
             f"{PAPER_CASE['foil']['x_cg']:g} m. Drive and tuner cannot regenerate: saved "
             "fractions are relative to the rigid drive's positive work and charge the tuner's "
             "positive work (docs/energy.md).", "",
             "![Fig. 3](fig3.png)", "", "![Fig. 4](fig4.png)", "",
             "## Claims", "", "| # | paper's claim | caudal | verdict | why |",
             "|---|---|---|---|---|"]
    lines += [f"| {c.number} | {c.text} | {c.ours} | **{c.verdict}** | {c.reason} |"
              for c in claims]
    lines += ["", f"Combined savable energy of the rigid drives (both joints): "
              f"{_pct(float(np.nanmin(combined_savable(t))))} to "
              f"{_pct(float(np.nanmax(combined_savable(t))))}; the paper's law changes the "
              f"combined actuator energy by {_pct(float(np.nanmin(var)))} to "
              f"{_pct(float(np.nanmax(var)))}.", "",
              ]
    lines += experiment_section(t, study.drag)
    lines += _readings_section(study)
    lines += ["![where springs pay off](fig_readings.png)", ""]
    lines += savings_section(study.savings)
    lines += span_section(study.kept)
    lines += ["## Wake at St_TE = 0.3", "", "![wake](wake.png)", "",
              "## Table (the numbers of sweep.csv)", ""]
    lines += markdown_table(t)
    lines += ["", *recommendation_section(study.savings)]
    path = folder / "report.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def write_outputs(study: Study, out_dir: str | Path, numerics: dict[str, object],
                  wake_case: Case | None = None, executor: Executor | None = None) -> list[Path]:
    """sweep.csv, sweep.nc, fig3.png, fig4.png, fig_readings.png, fig_savings.png,
    fig_experiment.png, fig_span.png, wake.png, wake.gif, report.md and numbers.json (the
    headline figures, :func:`caudal.paper.headline.study_numbers`), into a folder that passes
    :func:`check_study_folder` (marked as a study folder if it is not yet). ``executor``: where
    the figures are drawn while the tables are written here (here, in turn, if None)."""
    import json

    from caudal import plots as plot
    from caudal.files import atomic_write_text
    from caudal.output.runfolder import has_marker, write_marker
    from caudal.paper.headline import study_numbers
    from caudal.sweep.executors import SerialExecutor

    folder = check_study_folder(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    if not has_marker(folder, STUDY_MARKER, STUDY_TEXT):
        write_marker(folder, STUDY_MARKER, STUDY_TEXT)
    pool = executor or SerialExecutor()
    drawn = [pool.submit(draw_figure, name, args, str(folder / f"{name}.png"))
             for name, args in _figures(study)]
    write_table(study.table, folder / "sweep.csv")
    write_dataset(study.table, folder / "sweep.nc")
    written = [folder / "sweep.csv", folder / "sweep.nc"]
    written += [Path(future.result()) for future in drawn]
    if wake_case is not None:
        written += _write_wake(wake_case, folder, plot)
    written.append(write_report(study, evaluate_claims(study), folder, numerics))
    numbers = {"section": "study", "quick": study.quick, "values": study_numbers(study)}
    atomic_write_text(folder / "numbers.json", json.dumps(numbers, indent=1) + "\n")
    return written + [folder / "numbers.json"]


def _figures(study: Study) -> list[tuple[str, tuple[Any, ...]]]:
    """(name, arguments) of each figure of the study: ``caudal.plots.paper.<name>(*arguments)``
    draws ``<name>.png``."""
    points = measured_points()
    bounds = {joint: saving_bound(study.table, joint) for joint in ("lateral", "rotational")}
    out: list[tuple[str, tuple[Any, ...]]] = [
        ("fig3", (study.table, points, CAPTION)), ("fig4", (study.table, bounds, CAPTION)),
        ("fig_readings", (study.mass, CAPTION))]
    if study.savings:
        out.append(("fig_savings", (study.savings, JOINTS)))
    out.append(("fig_experiment", (tables(study.table, study.drag), points)))
    if study.span:
        out.append(("fig_span", (span_curves(study.span, study.table), study.kept)))
    return out


def draw_figure(name: str, args: tuple[Any, ...], path: str) -> str:
    """Draw ``caudal.plots.paper.<name>(*args)`` into ``path`` (a pool worker's job in
    :func:`write_outputs`); returns ``path``."""
    _save(getattr(figures, name)(*args), Path(path))
    return path


def _write_wake(case: Case, folder: Path, plot: Any) -> list[Path]:
    """wake.png and wake.gif of ``case``; skipped when they exist for the same resolved case."""
    from caudal.files import atomic_path, atomic_write_text
    from caudal.simulation import simulate
    from caudal.sweep.store import case_key

    key = case_key(case)
    stamp = folder / ".wake.key"
    paths = [folder / "wake.png", folder / "wake.gif"]
    if stamp.exists() and stamp.read_text() == key and all(p.exists() for p in paths):
        return paths
    snaps = simulate(case).flow.snapshots
    _save(plot.plot_wake(snaps[-1], case.foil.chord, case=case), paths[0])
    with atomic_path(paths[1]) as tmp:
        plot.animate_wake(snaps, tmp, chord=case.foil.chord, case=case)
    atomic_write_text(stamp, key)
    return paths


def _save(fig: Any, path: Path) -> None:
    from caudal.files import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)


STUDY_MARKER = ".caudal-study"
"""The file that makes a folder a caudal study folder, which ``caudal reproduce`` writes into."""

STUDY_TEXT = "caudal study folder"
"""First words of :data:`STUDY_MARKER`."""

STUDY_FILES = (STUDY_MARKER, ".wake.key", *(name.rstrip("/") for name in STUDY_OUTPUTS))
"""Every entry of a study folder (``cases`` the only folder); one holding anything else, or no
marker, is not written into."""


def check_study_folder(path: str | Path) -> Path:
    """Check, before any work, that the study may write into ``path``: a path that does not
    exist, an empty folder, or a study folder (:data:`STUDY_MARKER`, nothing but
    :data:`STUDY_FILES` and caudal's temporary files).

    Raises
    ------
    caudal.errors.InputError
        Otherwise (a user's folder that happens to hold ``report.md`` or ``sweep.csv`` is never
        written into).
    """
    from caudal.files import check_target_folder

    return check_target_folder(path, _check_study)


def _check_study(path: Path) -> None:
    from caudal.errors import InputError
    from caudal.output.runfolder import has_marker

    entries = {p.name: p for p in path.iterdir()}
    if not entries:
        return
    if not has_marker(path, STUDY_MARKER, STUDY_TEXT):
        old = "report.md" in entries and "cases" in entries
        what = ("looks like a study folder of an older caudal, but it has" if old
                else "is not empty and has")
        raise InputError(f"output folder {path} {what} no {STUDY_MARKER} marker, so caudal does "
                         "not write into it; choose another --out, or empty it")
    foreign = sorted(name for name, p in entries.items()
                     if not _study_entry(name, p) and not _temporary(name))
    if foreign:
        raise InputError(f"output folder {path} holds files caudal did not write "
                         f"({', '.join(foreign[:3])}{' ...' if len(foreign) > 3 else ''}); "
                         "it is not written into: choose another --out or move them")


def _study_entry(name: str, path: Path) -> bool:
    if name not in STUDY_FILES or path.is_symlink():
        return False
    return path.is_dir() if name == "cases" else path.is_file()


def _temporary(name: str) -> bool:
    """A temporary file of an interrupted atomic write of a study file: ``.NAME.tmp-*``
    (:func:`caudal.files.atomic_write_bytes`) or ``.STEM.tmp-*``
    (:func:`caudal.files.atomic_path`)."""
    return any(name.startswith((f".{f}.tmp-", f".{Path(f).stem}.tmp-")) for f in STUDY_FILES)


def reproduce(out_dir: str | Path = "results/paper", *, jobs: int | None = None,
              quick: bool = False, executor: Any = None, progress: Any = None) -> Study:
    """Run the study and write all its outputs into ``out_dir``.

    ``out_dir`` must pass :func:`check_study_folder` (checked before any work); it is marked as
    a study folder (:data:`STUDY_MARKER`) and locked (:func:`caudal.files.folder_lock`) while
    the study runs.
    """
    from caudal.files import folder_lock
    from caudal.output.runfolder import has_marker, write_marker

    folder = check_study_folder(out_dir)
    with folder_lock(folder):
        folder.mkdir(parents=True, exist_ok=True)
        if not has_marker(folder, STUDY_MARKER, STUDY_TEXT):
            write_marker(folder, STUDY_MARKER, STUDY_TEXT)
        wake = study_case(0.3, quick=quick)
        n = wake.numerics
        numerics: dict[str, object] = {
            "steps per cycle": int(n.steps_per_cycle or 0), "cycles": int(n.cycles or 0),
            "averaged cycles": n.average_cycles, "blob core / c": n.core_radius,
            "release fraction": n.release_fraction, "wake merging": n.wake_merge}
        study = _run_with_wake(folder, wake, jobs, quick, executor, progress, numerics)
    return study


def _run_with_wake(folder: Path, wake: Case, jobs: int | None, quick: bool, executor: Any,
                   progress: Any, numerics: dict[str, object]) -> Study:
    """Run the study and write its outputs; on the local pool, draw the wake figures on one of
    its workers from the start (the figures need no study result: they fill the pool's idle
    time between the study's groups of cases), compute the drive savings on its workers while
    the rest is post-processed here, and draw the study's figures there while its tables are
    written here. With another executor the wake is drawn afterwards, here."""
    if executor is not None:
        study = run_study(folder, jobs=jobs, quick=quick, executor=executor, progress=progress)
        write_outputs(study, folder, numerics, wake_case=wake)
        return study
    import time

    from caudal.sweep import LocalPool, default_jobs

    start = time.perf_counter()
    with LocalPool(jobs).open(max(2, jobs or default_jobs())) as (pool, _):
        pending = pool.submit(draw_wake, wake, str(folder))
        results = run_study_cases(folder, quick=quick, executor=pool, progress=progress)
        study = post_process(results, quick=quick, executor=pool)
        pending.result()
        study.wall_seconds = time.perf_counter() - start
        write_outputs(study, folder, numerics, executor=pool)
    return study


def draw_wake(case: Case, folder: str) -> list[str]:
    """wake.png and wake.gif of ``case`` into the study folder ``folder`` (a pool worker's job
    in :func:`reproduce`)."""
    from caudal import plots

    return [str(p) for p in _write_wake(case, Path(folder), plots)]
