"""The founding paper's study (Section 4, Figs. 3-4): its case, its cases, and its table.

The paper's case is defined once, in :mod:`caudal.config.paper` (the schema's defaults are the
paper's foil and motion); the study, the report and :mod:`caudal.validation` build their cases
from there.

The study runs the paper's case over St_TE = 0.10 ... 0.50 in steps of 0.02 at the converged
default numerics, plus the cases the readings need (the literal sign of phi), through the sweep
machinery (:mod:`caudal.sweep`): cases run on a process pool, each finished case is stored at
once, and a rerun computes only what is missing. Everything else (spring designs under other
readings, the claims of :mod:`caudal.paper.claims`) is a post-process of the stored load
histories.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from caudal.config.model import Case
from caudal.config.paper import paper_case
from caudal.paper.measured import drag_shift
from caudal.paper.readings import LoadHistory, evaluate_readings, lateral_stiffness, mass_study
from caudal.paper.savings import drive_savings
from caudal.paper.span import (
    QUICK_SPAN_ST_TE,
    SPAN_ASPECT_RATIOS,
    SPAN_ST_TE,
    Kept,
    fin_span,
    kept,
)

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr

__all__ = [
    "ST_TE_GRID",
    "QUICK_GRID",
    "READING_ST_TE",
    "QUICK_READING_ST_TE",
    "MASS_FACTORS",
    "QUICK_NUMERICS",
    "Study",
    "study_case",
    "study_cases",
    "study_table",
    "post_process",
    "run_study_cases",
    "linear_stiffness",
    "run_study",
    "write_table",
    "read_table",
    "write_dataset",
]


ST_TE_GRID = tuple(round(0.10 + 0.02 * i, 2) for i in range(21))
QUICK_GRID = (0.10, 0.20, 0.30, 0.40, 0.50)
READING_ST_TE = (0.10, 0.20, 0.30, 0.40, 0.50)
QUICK_READING_ST_TE = (0.10, 0.30, 0.50)
MASS_FACTORS = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0)
QUICK_NUMERICS = {"cycles": 3, "steps_per_cycle": 64, "average_cycles": 1}
"""Coarse numerics of ``--quick`` (a smoke test of the pipeline, not converged)."""


def study_case(st_te: float, *, quick: bool = False, phase_deg: float = 90.0,
               span: float | None = None) -> Case:
    """The paper's case (:mod:`caudal.config.paper`) at one trailing-edge Strouhal number (a
    rectangular fin of ``span`` [m] if given)."""
    values: dict[str, Any] = {"motion.phase_deg": float(phase_deg)}
    if span is not None:
        values["foil.span"] = float(span)
    if quick:
        values |= {f"numerics.{k}": v for k, v in QUICK_NUMERICS.items()}
    return paper_case(st_te, values)


def study_cases(quick: bool = False) -> list[tuple[dict[str, object], Case]]:
    """Labelled cases of the study: the St_TE grid, then the phi = -90 deg reading."""
    grid = QUICK_GRID if quick else ST_TE_GRID
    reading = QUICK_READING_ST_TE if quick else READING_ST_TE
    cases: list[tuple[dict[str, object], Case]] = [
        ({"motion.st_te": s, "motion.phase_deg": 90.0}, study_case(s, quick=quick))
        for s in grid]
    cases += [({"motion.st_te": s, "motion.phase_deg": -90.0},
               study_case(s, quick=quick, phase_deg=-90.0)) for s in reading]
    span_grid = QUICK_SPAN_ST_TE if quick else SPAN_ST_TE
    cases += [({"motion.st_te": s, "motion.phase_deg": 90.0, "foil.span": fin_span(ar)},
               study_case(s, quick=quick, span=fin_span(ar)))
              for ar in SPAN_ASPECT_RATIOS for s in span_grid]
    return cases


@dataclass
class Study:
    """Numbers of the study (all derived from the stored case results).

    ``table``: the study table, an :class:`xarray.Dataset` over the simulated St_TE (phi = +90
    deg; :func:`study_table`); ``literal_phase``: the same for phi = -90 deg at fewer St_TE (None
    without); ``readings``: St_TE -> reading -> joint -> numbers;
    ``mass``: St_TE -> factor -> numbers; ``stiffness``: St_TE -> (k_hydro, m w^2, k_hydro of
    linear theory), the in-phase lateral stiffnesses [N/m per m]; ``savings``: St_TE -> the
    series, parallel and battery savings of :func:`caudal.paper.savings.drive_savings`;
    ``drag``: St_TE -> (dC_T, dC_P) of profile drag (:func:`caudal.paper.measured.drag_shift`);
    ``span``: aspect ratio -> the study table of the rectangular fin (:mod:`caudal.paper.span`);
    ``kept``: what each fin keeps of the 2-D thrust and battery power, per St_TE.
    """

    table: xr.Dataset
    literal_phase: xr.Dataset | None
    readings: dict[float, dict[str, dict[str, dict[str, float]]]] = field(default_factory=dict)
    mass: dict[float, dict[float, dict[str, float]]] = field(default_factory=dict)
    stiffness: dict[float, tuple[float, float, float]] = field(default_factory=dict)
    savings: dict[float, Any] = field(default_factory=dict)
    drag: dict[float, tuple[float, float]] = field(default_factory=dict)
    span: dict[float, xr.Dataset] = field(default_factory=dict)
    kept: list[Kept] = field(default_factory=list)
    wall_seconds: float = 0.0
    quick: bool = False


# ----------------------------------------------------------------------------------------------
# the study table: the sweep's flattened summaries over St_TE
# ----------------------------------------------------------------------------------------------

SCHEMES = ("constant", "variable", "optimal")
"""The series-spring schemes of the paper (Section 3)."""


def study_table(summaries: Sequence[Mapping[str, Any]]) -> xr.Dataset:
    """The study table of case summaries: every scalar the sweep table has
    (:func:`caudal.sweep.flatten_summary`, the one flattener), with the units and long names of
    :mod:`caudal.quantities`, over the simulated ``St_TE`` (sorted), plus each joint's charged
    cost of the paper's schemes, ``<joint>_<scheme>_cost`` = positive actuator work + positive
    tuning work [J/m]."""
    import xarray as xr

    from caudal.sweep import flatten_summary, metric_unit
    from caudal.sweep.table import long_name

    rows = [flatten_summary(s) for s in summaries]
    names = list(dict.fromkeys(name for row in rows for name in row))
    order = np.argsort([float(row["St_TE"] or np.nan) for row in rows], kind="stable")

    def column(name: str) -> np.ndarray:
        return np.array([np.nan if rows[i].get(name) is None else float(rows[i][name])
                         for i in order])

    data = {name: column(name) for name in names}
    for joint in ("lateral", "rotational"):
        for scheme in SCHEMES:
            tuning = data.get(f"{joint}_{scheme}_tuning_positive_work")
            data[f"{joint}_{scheme}_cost"] = (data[f"{joint}_{scheme}_positive_work"]
                                              + (0.0 if tuning is None else tuning))
    st = data.pop("St_TE")
    variables = {name: ("St_TE", values, {"units": metric_unit(name),
                                          "long_name": long_name(name)})
                 for name, values in data.items()}
    coord = {"units": metric_unit("St_TE"), "long_name": long_name("St_TE")}
    return xr.Dataset(variables, coords={"St_TE": ("St_TE", st, coord)})


# ----------------------------------------------------------------------------------------------
# running
# ----------------------------------------------------------------------------------------------


def _phase(labels: Mapping[str, object]) -> float:
    return float(labels["motion.phase_deg"])  # type: ignore[arg-type]


def _group(labels: Mapping[str, object]) -> str:
    """Which part of the study a case belongs to: "main", "literal_phase" or "span"."""
    if "foil.span" in labels:
        return "span"
    return "main" if _phase(labels) > 0 else "literal_phase"


def post_process(results: Sequence[tuple[dict[str, object], dict[str, Any],
                                         dict[str, np.ndarray] | None]],
                 quick: bool = False, executor: Executor | None = None) -> Study:
    """Build the :class:`Study` from (labels, summary, time-series columns) of each case.

    ``executor``: where the drive savings of each load history
    (:func:`caudal.paper.savings.drive_savings`, most of the work) are computed while the rest
    is computed here; here, in turn, if None. The numbers are the same either way.
    """
    from caudal.sweep.executors import SerialExecutor

    main = [(lab, s, ts) for lab, s, ts in results if _group(lab) == "main"]
    literal = [(lab, s, ts) for lab, s, ts in results if _group(lab) == "literal_phase"]
    study = Study(study_table([s for _, s, _ in main]),
                  study_table([s for _, s, _ in literal]) if literal else None, quick=quick)
    reading_st = QUICK_READING_ST_TE if quick else READING_ST_TE
    savings: dict[float, Future[Any]] = {}
    for lab, s, ts in main:
        st = float(lab["motion.st_te"])  # type: ignore[arg-type]
        if ts is None:
            continue
        hist = LoadHistory.from_columns(ts, float(s["period"]))
        savings[st] = (executor or SerialExecutor()).submit(
            drive_savings, hist, speed=float(s["case"]["fluid"]["speed"]))
        study.drag[st] = drag_shift(ts, s)
        if not any(math.isclose(st, r) for r in reading_st):
            continue
        study.readings[st] = evaluate_readings(hist)
        study.mass[st] = mass_study(hist, MASS_FACTORS, baseline=study.readings[st]["baseline"])
        study.stiffness[st] = (*lateral_stiffness(hist), linear_stiffness(s))
    _fins(study, main, [(lab, s, ts) for lab, s, ts in results if _group(lab) == "span"])
    study.savings = {st: future.result() for st, future in savings.items()}
    return study


Result = tuple[Mapping[str, object], Mapping[str, Any], Mapping[str, np.ndarray] | None]


def _fins(study: Study, main: Sequence[Result], fins: Sequence[Result]) -> None:
    """The fins' tables and what they keep of the 2-D section (:mod:`caudal.paper.span`)."""
    chord = float(study_case(0.3).foil.chord)

    def last_cycle(summary: Mapping[str, Any], ts: Mapping[str, np.ndarray]) -> LoadHistory:
        return LoadHistory.from_columns(ts, float(summary["period"]))

    two = {round(float(lab["motion.st_te"]), 6): (s, ts)  # type: ignore[arg-type]
           for lab, s, ts in main if ts is not None}
    by_ar: dict[float, list[Mapping[str, Any]]] = {}
    for lab, s, ts in fins:
        ar = round(float(lab["foil.span"]) / chord, 6)  # type: ignore[arg-type]
        st = round(float(lab["motion.st_te"]), 6)  # type: ignore[arg-type]
        by_ar.setdefault(ar, []).append(s)
        if ts is not None and st in two and two[st][1] is not None:
            s2, ts2 = two[st]
            study.kept.append(kept(ar, st, (s, last_cycle(s, ts)),
                                   (s2, last_cycle(s2, ts2))))
    study.span = {ar: study_table(rows) for ar, rows in sorted(by_ar.items())}


def linear_stiffness(summary: dict[str, Any]) -> float:
    """In-phase lateral water stiffness ``-Re(Y1/h1)`` [N/m per m] of Theodorsen's theory for
    the case's motion (an independent check of the sign the simulation finds)."""
    from caudal.flow.linear import garrick

    case = summary["case"]
    fluid, foil = case["fluid"], case["foil"]
    h0 = float(summary["h0"])
    theta0 = math.radians(float(summary["theta0_deg"]))
    phase = math.radians(float(case["motion"].get("phase_deg", 90.0)))
    lin = garrick(density=fluid["density"], speed=fluid["speed"], chord=foil["chord"],
                  pivot=foil["pivot"], frequency=float(summary["frequency_hz"]), heave=h0,
                  pitch=theta0 * complex(math.cos(phase), math.sin(phase)))
    return float(-(lin.lift / h0).real)


def write_table(table: xr.Dataset, path: Path) -> None:
    """The study table as CSV (one row per St_TE, every column), written atomically; header
    cells ``name [unit]`` with each variable's ``units`` (the registry's, :func:`study_table`)."""
    from caudal.files import atomic_write_text
    from caudal.output.columns import header_cell

    keys = ["St_TE", *(str(k) for k in table.data_vars)]
    columns = [np.asarray(table[k].values, dtype=float) for k in keys]
    lines = [",".join(header_cell(k, str(table[k].attrs["units"])) for k in keys)]
    for i in range(table.sizes["St_TE"]):
        lines.append(",".join(repr(float(c[i])) for c in columns))
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_table(path: Path) -> dict[str, np.ndarray]:
    """The columns of :func:`write_table`'s CSV (:func:`caudal.output.columns.read_csv_columns`,
    units dropped)."""
    from caudal.output.columns import read_csv_columns

    return {name: values for name, (values, _) in read_csv_columns(path).items()}


def _columns(dataset: Any) -> dict[str, np.ndarray]:
    """Time-series columns of a stored case (xarray Dataset -> plain arrays)."""
    cols = {name: np.asarray(dataset[name].values, dtype=float) for name in dataset.data_vars}
    cols["t"] = np.asarray(dataset["t"].values if "t" in dataset else dataset.coords["t"].values,
                           dtype=float)
    return cols


def _stored_columns(table: Any, index: int) -> dict[str, np.ndarray]:
    """:func:`_columns` of the stored case ``index`` of a sweep table, read from its
    ``timeseries.nc`` with h5netcdf (the same arrays, in the same order, without building an
    xarray Dataset: a third of the time); through :meth:`SweepTable.timeseries`, which says
    what is missing, when there is no such file."""
    import h5netcdf

    record = table.records[index]
    path = None if record.path is None else record.path / "timeseries.nc"
    if path is None or not path.exists():
        return _columns(table.timeseries(index))
    with h5netcdf.File(path, "r") as nc:
        cols = {name: np.asarray(v[...], dtype=float) for name, v in nc.variables.items()
                if name != "t"}
        cols["t"] = np.asarray(nc.variables["t"][...], dtype=float)
    return cols


def run_study(out_dir: str | Path, *, jobs: int | None = None, quick: bool = False,
              executor: Any = None, progress: Any = None) -> Study:
    """Run (or resume) every case of the study under ``out_dir/cases`` and post-process it.

    Finished cases are kept in the results store; a rerun computes only the missing ones.
    """
    import time

    start = time.perf_counter()
    study = post_process(run_study_cases(out_dir, jobs=jobs, quick=quick, executor=executor,
                                         progress=progress), quick=quick)
    study.wall_seconds = time.perf_counter() - start
    return study


def run_study_cases(out_dir: str | Path, *, jobs: int | None = None, quick: bool = False,
                    executor: Any = None, progress: Any = None
                    ) -> list[tuple[dict[str, object], dict[str, Any],
                                    dict[str, np.ndarray] | None]]:
    """The study's cases run (or read from the store under ``out_dir/cases``), a group (a
    sweep folder) at a time: ``(values, summary, time-series columns or None)`` per case, as
    :func:`post_process` takes them."""
    from caudal.sweep import run_cases

    root = Path(out_dir) / "cases"
    groups: dict[str, list[tuple[dict[str, object], Case]]] = {}
    for labels, case in study_cases(quick):
        groups.setdefault(_group(labels), []).append((labels, case))
    results: list[tuple[dict[str, object], dict[str, Any], dict[str, np.ndarray] | None]] = []
    for name, group in groups.items():
        labelled = [({k: v for k, v in lab.items() if k != "motion.phase_deg"}, case)
                    for lab, case in group]
        table = run_cases(labelled, root / name, jobs=jobs, executor=executor,
                          progress=progress, timeseries=(name != "literal_phase"))
        if table.failures():
            bad = table.failures()[0]
            raise RuntimeError(f"study case {bad.values} failed: {bad.error}")
        phase = -90.0 if name == "literal_phase" else 90.0
        for i, rec in enumerate(table.records):
            ts = _stored_columns(table, i) if name != "literal_phase" else None
            results.append(({**rec.values, "motion.phase_deg": phase}, rec.summary or {}, ts))
    return results


def write_dataset(table: xr.Dataset, path: Path) -> None:
    """``sweep.nc``: the study table labelled by St_TE, with units, written atomically."""
    from caudal.files import atomic_path
    from caudal.output.columns import CF_CONVENTIONS

    ds = table.assign_attrs(title="caudal reproduction of the founding paper's Figs. 3-4",
                            Conventions=CF_CONVENTIONS,
                            comment="SI units per unit span; docs/conventions.md")
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
