"""Where the cases of a sweep run: in this process, a local process pool, or Dask.

Every executor spec has a ``name`` and an ``open(tasks)`` context manager yielding
``(concurrent.futures.Executor, workers)``; any :class:`concurrent.futures.Executor` given by
the caller is used as is (:func:`given`).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import os
import signal
import socket
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from multiprocessing import context as mp_context
from multiprocessing import popen_forkserver, spawn
from typing import Any, ParamSpec, TypeVar

from caudal.errors import InputError
from caudal.sweep.worker import one_line

__all__ = [
    "SerialExecutor",
    "LocalPool",
    "DaskCluster",
    "DaskScheduler",
    "ExecutorSpec",
    "default_jobs",
    "require_distributed",
    "given",
    "parse_address",
]


_P = ParamSpec("_P")
_T = TypeVar("_T")


class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process (the ``jobs=1`` executor)."""

    def submit(self, fn: Callable[_P, _T], /, *args: _P.args, **kwargs: _P.kwargs) -> cf.Future[_T]:
        future: cf.Future[_T] = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


def _worker_init(sweep_pid: int) -> None:
    """Pool workers leave Ctrl-C to the parent (which cancels the sweep and stops them), and end
    themselves within :data:`caudal.processes.POLL` seconds if the sweep process dies without
    stopping them (``kill -9``, also while the dead sweep lingers unreaped as a zombie): no
    worker outlives its sweep (:func:`caudal.processes.end_with_parent`).

    Each case runs on the threads its ``[numerics] threads`` asks for (default 1: the pool
    already fills the cores).
    """
    from caudal.processes import end_with_parent, parent_sentinel

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # the parent is the pool's fork server; the sentinel is the sweep process's pipe
    end_with_parent(os.getppid(), sentinel=parent_sentinel(), owner_pid=sweep_pid)


_LAUNCH = threading.Lock()


class _Popen(popen_forkserver.Popen):
    """A fork-server child that is not told the caller's main module.

    multiprocessing's forkserver and spawn children import the parent's ``__main__`` again
    (as ``__mp_main__``) before they unpickle their work, so a script that calls
    :func:`caudal.sweep.run_cases` or :func:`caudal.design.run_design` at its top level,
    without an ``if __name__ == "__main__":`` guard, would run again in every worker (and die
    there, on the folder its parent holds). Every task a caudal pool runs is a function of
    caudal's own modules, so the workers need nothing of ``__main__``: the preparation data
    sent to the child is stripped of it while this process launches.
    """

    def _launch(self, process_obj: Any) -> None:
        prepare = spawn.get_preparation_data

        def without_main(name: str) -> dict[str, Any]:
            data = prepare(name)
            data.pop("init_main_from_path", None)
            data.pop("init_main_from_name", None)
            return data

        with _LAUNCH:
            spawn.get_preparation_data = without_main
            try:
                super()._launch(process_obj)  # type: ignore[misc]
            finally:
                spawn.get_preparation_data = prepare


class _Process(mp_context.ForkServerProcess):
    @staticmethod
    def _Popen(process_obj: Any) -> Any:
        return _Popen(process_obj)


class _Context(mp_context.ForkServerContext):
    """The forkserver context whose workers never import the caller's ``__main__``."""

    Process = _Process


def default_jobs() -> int:
    """One worker per core available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@dataclass(frozen=True)
class LocalPool:
    """A local process pool of ``jobs`` workers (default: one per core); ``jobs=1`` runs serially.

    Workers are started with the ``forkserver`` method, so they inherit neither the sweep
    folder's lock nor the threads of the calling process, and never import the caller's main
    module (:class:`_Popen`): a script without a ``__main__`` guard works.
    """

    jobs: int | None = None

    def __post_init__(self) -> None:
        if self.jobs is not None and self.jobs < 1:
            raise InputError(f"--jobs must be >= 1 (got {self.jobs})")

    @property
    def name(self) -> str:
        return f"local pool ({self.jobs or default_jobs()} workers)"

    @contextlib.contextmanager
    def open(self, tasks: int) -> Iterator[tuple[cf.Executor, int]]:
        """Yield ``(executor, workers)`` for ``tasks`` cases; shut down on exit."""
        workers = max(1, min(self.jobs or default_jobs(), tasks))
        if workers == 1:
            yield SerialExecutor(), 1
            return
        context = _Context()
        context.set_forkserver_preload(["caudal.sweep.worker", "caudal.simulation"])
        pool = cf.ProcessPoolExecutor(workers, mp_context=context, initializer=_worker_init,
                                      initargs=(os.getpid(),))
        try:
            yield pool, workers
        except BaseException:
            # interrupted: do not wait for the running cases, stop the workers now
            for process in list(getattr(pool, "_processes", {}).values()):
                with contextlib.suppress(Exception):
                    process.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


def require_distributed(option: str) -> Any:
    """``dask.distributed``, or an InputError saying how to install the optional extra."""
    try:
        import distributed
    except ImportError:
        raise InputError(f"{option} needs dask.distributed, an optional extra: "
                         "pip install 'caudal[cluster]'") from None
    return distributed


@dataclass(frozen=True)
class DaskCluster:
    """A ``dask.distributed.LocalCluster`` on 127.0.0.1: ``workers`` processes of one thread."""

    workers: int

    def __post_init__(self) -> None:
        if self.workers < 1:
            raise InputError(f"--dask-workers must be >= 1 (got {self.workers})")

    @property
    def name(self) -> str:
        return f"dask LocalCluster ({self.workers} workers)"

    @contextlib.contextmanager
    def open(self, tasks: int) -> Iterator[tuple[cf.Executor, int]]:
        """Start the cluster, yield ``(executor, workers)``, close the cluster on exit."""
        distributed = require_distributed("--dask-workers")
        cluster = distributed.LocalCluster(
            n_workers=self.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        )
        try:
            client = distributed.Client(cluster)
            try:
                yield client.get_executor(pure=False), self.workers
            finally:
                client.close()
        finally:
            cluster.close()


SCHEDULER_SCHEMES = ("tcp", "tls")
"""Protocols of a Dask scheduler address that ``--scheduler`` accepts."""


def parse_address(address: str) -> tuple[str, str, int]:
    """``(scheme, host, port)`` of a scheduler address ``[tcp|tls]://host:port``.

    Raises
    ------
    caudal.errors.InputError
        If the address is not of that form (before any folder is made or any work done).
    """
    if not isinstance(address, str):
        raise TypeError(f"a scheduler address must be a str, got {type(address).__name__}")
    text = address.strip()
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    ok = (scheme in SCHEDULER_SCHEMES and colon and host and port.isdigit()
          and 0 < int(port) < 65536 and not any(c.isspace() or c in "/?#@" for c in host))
    if not ok:
        raise InputError(f"--scheduler {address!r} is not a Dask scheduler address; expected "
                         "tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786)")
    return scheme, host, int(port)


@dataclass(frozen=True)
class DaskScheduler:
    """An existing Dask cluster, reached through its scheduler ``address`` (tcp://host:port).

    The address is checked when the object is made (:func:`parse_address`); :meth:`open` first
    tries a plain TCP connection (``timeout`` [s]), so an address where nothing listens is
    refused at once.
    """

    address: str
    timeout: float = 10.0

    def __post_init__(self) -> None:
        parse_address(self.address)

    @property
    def name(self) -> str:
        return f"dask scheduler {self.address}"

    def probe(self) -> None:
        """Raise InputError unless something accepts TCP connections at the address."""
        _, host, port = parse_address(self.address)
        try:
            socket.create_connection((host, port), timeout=self.timeout).close()
        except OSError as exc:
            raise InputError(f"cannot reach the Dask scheduler at {self.address}: "
                             f"{one_line(str(exc)) or type(exc).__name__}") from None

    @contextlib.contextmanager
    def open(self, tasks: int) -> Iterator[tuple[cf.Executor, int]]:
        """Connect, yield ``(executor, total worker threads)``; the cluster is left running."""
        distributed = require_distributed("--scheduler")
        self.probe()
        try:
            client = distributed.Client(self.address, timeout=self.timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {self.address}: "
                             f"{one_line(str(exc))}") from exc
        try:
            threads = sum(client.nthreads().values()) or 1
            yield client.get_executor(pure=False), threads
        finally:
            client.close()


ExecutorSpec = LocalPool | DaskCluster | DaskScheduler


@contextlib.contextmanager
def given(executor: cf.Executor) -> Iterator[tuple[cf.Executor, int]]:
    workers = getattr(executor, "_max_workers", None)
    yield executor, int(workers) if workers else default_jobs()
