"""Design maps: N-dimensional sweeps over case keys, run locally or on Dask, resumable.

A *sweep file* (TOML) gives a base case and axes of dotted case keys::

    base = "case.toml"               # a case file, relative to the sweep file; or inline:
    # [base.numerics]                # [base.<section>] tables with the keys of a case file
    # cycles = 4
    zip = [["motion.h_star", "motion.phase_deg"]]   # optional: axes that advance together

    [axes]
    "motion.st_te" = {start = 0.1, stop = 0.5, num = 21}       # inclusive, like numpy.linspace
    "motion.alpha0_deg" = {start = 5.0, stop = 35.0, step = 5.0}  # inclusive of stop
    "motion.h_star" = [0.5, 0.75, 1.0]
    "motion.phase_deg" = [80.0, 90.0, 100.0]

Axes combine as a full grid in the order they are written (the last varies fastest); each
``zip`` group forms one dimension, named after its first key. Generated range values are rounded
to 12 significant digits (0.30000000000000004 -> 0.3), so they read and hash cleanly.

Validation happens before any work: an unknown entry or case key, an empty axis, an axis value of
the wrong type or out of its range (the case schema's check), two axes of one exclusive group, or
a sweep none of whose points resolves, raises :class:`caudal.errors.CaseError` naming the key
(``caudal sweep`` exits 2, having computed and written nothing). A *combination* of valid axis
values that cannot be resolved (e.g. a Strouhal number the other motion values cannot meet) is not
an error of the file: that point is recorded as failed, and the map shows a hole there.

Running (one code path for every executor; see :func:`run_cases`):

- :class:`LocalPool` (default): a process pool with one worker per core (``jobs=1`` runs the cases
  in this process, one after the other);
- :class:`DaskCluster`: a ``dask.distributed.LocalCluster`` on 127.0.0.1 (processes, one thread
  each); :class:`DaskScheduler`: an existing Dask cluster. Dask is an optional extra,
  ``pip install caudal[cluster]``;
- or any :class:`concurrent.futures.Executor` (e.g. ``client.get_executor()``), which the caller
  owns.

Each worker calls :func:`run_one` on a plain case dict (picklable) and returns the summary; the
calling process writes every finished case to the results store (:mod:`caudal.sweep.store`) as
soon as it arrives, so an interrupted sweep (Ctrl-C, ``kill -9``, a lost cluster) resumes where
it stopped and a rerun computes only what is missing. A case that fails (diverges, or any
exception) is recorded with its error and does not stop the sweep.

Outputs under the sweep folder ``DIR``, assembled from the store once every case is done (so an
interrupted and resumed sweep writes the same bytes as an uninterrupted one):

- ``sweep.nc``: an :class:`xarray.Dataset` whose dimensions are the axes; every scalar of the case
  summaries (nested spring designs flattened, e.g. ``lateral_constant_saved_fraction``) is a
  variable with a ``units`` attribute; ``status`` (``"ok"``, ``"failed"``, ``"missing"``),
  ``error`` and ``case_key`` too. Wall times are left out (they live in ``DIR/runlog.jsonl``).
- ``sweep.csv``: one row per point: the axis values, ``status``, ``case_key``, the metrics and
  ``error``; header cells ``name [unit]`` as in ``timeseries.csv`` (the three text columns
  without), read back by :func:`read_sweep_csv`.
- ``failures.json``: the failed points with their errors.

Library use (``caudal reproduce`` uses the same API)::

    from caudal.sweep import load_sweep, run_sweep, run_cases, load_table, DaskCluster

    table = run_sweep(load_sweep("examples/map_st_alpha.toml"), "results/map", jobs=2)
    base = caudal.load_case()
    cases = [({"motion.st_te": s}, update_case(base, {"motion.st_te": s})) for s in (0.2, 0.3)]
    table = run_cases(cases, "results/st", executor=DaskCluster(workers=2))
    table.records[0].summary["efficiency"], table.dataset()["C_T"], table.timeseries(0)
    table = load_table("results/st")            # the same table, from the folder

:func:`run_cases` takes ``(axis values, Case)`` pairs; if the values form a full grid (in C
order) its axes become the dimensions, otherwise the points lie along one dimension ``case``.

The package, one module per job (each imports only those above it):

- :mod:`caudal.sweep.spec`: the sweep file (:class:`Dim`, :class:`Sweep`, :func:`parse_sweep`);
- :mod:`caudal.sweep.store`: the results store, one folder per case, and the folder's lock;
- :mod:`caudal.sweep.worker`: :func:`run_one`, what a worker runs;
- :mod:`caudal.sweep.executors`: :class:`LocalPool`, :class:`DaskCluster`, :class:`DaskScheduler`;
- :mod:`caudal.sweep.table`: :class:`SweepTable` and its files;
- :mod:`caudal.sweep.runner`: :func:`run_cases` and :func:`run_sweep`, with progress.
"""

from caudal.sweep.executors import (
    DaskCluster,
    DaskScheduler,
    ExecutorSpec,
    LocalPool,
    SerialExecutor,
    default_jobs,
    require_distributed,
)
from caudal.sweep.runner import Progress, SweepProgress, run_cases, run_sweep
from caudal.sweep.spec import Dim, Sweep, load_sweep, parse_sweep
from caudal.sweep.table import (
    Record,
    SweepTable,
    flatten_summary,
    load_table,
    metric_unit,
    read_sweep_csv,
    write_table,
)
from caudal.sweep.worker import run_one

__all__ = [
    "Dim",
    "Sweep",
    "SweepProgress",
    "Progress",
    "Record",
    "SweepTable",
    "SerialExecutor",
    "LocalPool",
    "DaskCluster",
    "DaskScheduler",
    "ExecutorSpec",
    "parse_sweep",
    "load_sweep",
    "run_one",
    "run_sweep",
    "run_cases",
    "load_table",
    "write_table",
    "require_distributed",
    "default_jobs",
    "metric_unit",
    "flatten_summary",
    "read_sweep_csv",
]
