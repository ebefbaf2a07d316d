"""Draw a run's figures in a process that imports matplotlib while the case is simulated.

``caudal run`` spends about a third of its time in matplotlib: importing it, then drawing the
figures. :class:`PlotWorker` forks a child process once the case is resolved, which imports
:mod:`caudal.plots` (and so matplotlib) on the second core while the parent simulates the case.
The parent then sends the result through a pipe, and the child, already past the import, draws
the figures into the run's temporary folder (:func:`caudal.output.runfolder.write_plots`) while
the parent writes the data files (:meth:`PlotWorker.begin`). The child draws the wake in a
process of its own, forked once it has imported matplotlib (:func:`_draw`), so that the figures
take both cores while the parent waits. An error in the child is raised in the parent; where
``fork`` is not available, the result cannot be sent, or the child died, the figures are drawn
in the calling process. The child never
outlives its parent (:mod:`caudal.processes`): killed with ``kill -9``, the parent leaves no
process behind holding its memory and the caller's output pipes.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["PlotWorker", "TIMEOUT"]

TIMEOUT = 300.0
"""Seconds to wait for the child's figures before drawing them here instead."""


def _serve(conn: Any, parent_end: Any, parent_pid: int) -> None:
    """Child: import the plotting code, then draw the one job the parent sends.

    The child ends with its parent (:func:`caudal.processes.end_with_parent`), and closes its
    copy of the parent's end of the pipe, so that the parent's death also ends a ``recv``.
    """
    from caudal.processes import end_with_parent, parent_sentinel

    parent_end.close()
    end_with_parent(parent_pid, sentinel=parent_sentinel())
    try:
        from caudal import plots  # noqa: F401  (the import is the point: it overlaps)
        from caudal.output import runfolder

        job = conn.recv()
        if job is None:
            return
        result, folder, animation = pickle.loads(job)
        paths = _draw(runfolder, result, folder, animation)
        conn.send(("ok", [str(p) for p in paths]))
    except BaseException as exc:  # reported to the parent, which raises it
        try:
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
        except (OSError, ValueError):
            pass
    finally:
        conn.close()


def _draw(runfolder: Any, result: Any, folder: Path, animation: bool) -> list[Path]:
    """The run's figures into ``folder``: the wake (and its animation) in a forked process, the
    others here at the same time; all of them here where the fork fails.

    Raises
    ------
    RuntimeError
        If the forked process failed (its error as the message).
    """
    wake = ("wake",)
    rest = tuple(f for f in runfolder.FIGURES if f not in wake)
    try:
        read, write = os.pipe()
        pid = os.fork()
    except OSError:
        return list(runfolder.write_plots(result, folder, animation=animation))
    if pid == 0:  # the forked process: draw the wake, report, end without cleaning up
        os.close(read)
        from caudal.processes import kill_with_parent

        kill_with_parent()
        try:
            drawn = runfolder.write_plots(result, folder, animation=animation, figures=wake)
            message = "ok\n" + "\n".join(str(p) for p in drawn)
        except BaseException as exc:  # reported to the drawing process, which raises it
            message = f"error\n{type(exc).__name__}: {exc}"
        with os.fdopen(write, "w") as fh:
            fh.write(message)
        os._exit(0)
    os.close(write)
    try:
        paths = list(runfolder.write_plots(result, folder, animation=animation, figures=rest))
    finally:
        with os.fdopen(read) as fh:
            status, _, payload = fh.read().partition("\n")
        os.waitpid(pid, 0)
    if status != "ok":
        raise RuntimeError(payload or "the wake's drawing process ended without a word")
    return paths + [Path(p) for p in payload.splitlines() if p]


class PlotWorker:
    """A child process ready to draw one run's figures (see the module notes).

    Use as a context manager; :meth:`write_plots` has the signature of
    :func:`caudal.output.runfolder.write_plots` and can be passed to
    :func:`caudal.output.runfolder.write_run` as ``plotter``.
    """

    def __init__(self, start: bool = True) -> None:
        self._conn: Any = None
        self._process: Any = None
        self._busy = False  # a job sent and not collected
        if not start or "fork" not in multiprocessing.get_all_start_methods():
            return
        context = multiprocessing.get_context("fork")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, self._conn, os.getpid()),
                                        daemon=True)
        self._process.start()
        child.close()

    @classmethod
    def for_run(cls) -> PlotWorker:
        """A worker with a child process only where it saves time: fork is available and this
        process has not imported matplotlib yet (a library caller that has, draws in-process).
        """
        return cls(start="matplotlib" not in sys.modules)

    @property
    def forked(self) -> bool:
        """Whether a child process is waiting to draw."""
        return self._process is not None and self._process.is_alive()

    def write_plots(self, result: Any, folder: str | Path, *, animation: bool = False
                    ) -> list[Path]:
        """Draw the figures of ``result`` into ``folder`` in the child (or here, without one).

        Raises
        ------
        RuntimeError
            If drawing failed in the child (the message is the child's error).
        """
        return self.begin(result, folder, animation)()

    def begin(self, result: Any, folder: str | Path, animation: bool = False
              ) -> Callable[[], list[Path]]:
        """Send the figures of ``result`` to the child and return at once a callable that waits
        for them and returns their paths (:meth:`write_plots` in two halves: the caller works
        in between). Without a child, the callable draws them here.

        The callable raises :class:`RuntimeError` if drawing failed in the child.
        """
        from caudal.output import runfolder

        def here() -> list[Path]:
            return runfolder.write_plots(result, folder, animation=animation)

        if self._process is None or not self._process.is_alive():
            return here
        try:
            job = pickle.dumps((result, Path(folder), animation), protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, AttributeError, TypeError):  # not sendable: draw here
            self.close()
            return here
        try:
            self._conn.send(job)
        except OSError:
            self.close()
            return here
        self._busy = True
        return lambda: self._collect(here)

    def _collect(self, here: Callable[[], list[Path]]) -> list[Path]:
        """Wait for the child's figures (draw them ``here`` if the child is gone)."""
        try:
            if not self._conn.poll(TIMEOUT):
                raise TimeoutError
            status, payload = self._conn.recv()
        except (EOFError, OSError, TimeoutError):
            self._busy = False
            self.close()
            return here()
        finally:
            self._busy = False
            self._join()
        if status != "ok":
            raise RuntimeError(f"drawing the figures failed: {payload}")
        return [Path(p) for p in payload]

    def _join(self) -> None:
        if self._process is not None:
            self._process.join(timeout=10)
            if self._process.is_alive():
                self._process.terminate()
            self._process = None

    def close(self) -> None:
        """Tell an unused child to exit and wait for it; end a child whose figures were not
        collected (the caller failed after :meth:`begin`)."""
        if self._process is not None and self._process.is_alive():
            if self._busy:
                self._process.terminate()
            else:
                try:
                    self._conn.send(None)
                except OSError:
                    pass
        self._busy = False
        self._join()
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def __enter__(self) -> PlotWorker:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
