"""Limits before work: what a case will cost, estimated before it starts, and refused beyond limits.

The flow solver takes one step per time step and sheds one vortex per step; it keeps the motion
and load histories of every step (about :data:`BYTES_PER_STEP` with the output tables), and
each step costs a fixed part plus the wake sums, which grow with the square of the number of
vortices up to the tree code's crossover and about linearly beyond.  With far-wake merging the
wake holds about the vortices shed while the foil travels ``MERGE_FREE_CHORDS`` chords (merging
starts 3 chords from the pivot), without it every vortex ever shed.

A finite-span fin marches its strips together (:data:`STRIP_TIME_SHARE`), and a self-propelled
robot runs the case once per speed its search tries (:data:`SELF_PROPELLED_RUNS`).

The constants were measured on the default case (1536 steps, 104 vortices at the end with
merging, 0.5 s; 1537 vortices without merging, 2.6 s; 3073 vortices, 12 s) on a 2-core machine;
the estimate errs on the high side (vortices and time within a factor of about three, memory
within about five), enough to refuse a case that would run for days or exhaust the memory
(``steps_per_cycle = 1e9`` would need tens of TB).

:func:`estimate_case` gives the estimate; :func:`check_limits` raises
:class:`caudal.errors.CaseError` naming the key that makes the case too large. Every road to the
solver applies it before any work: :func:`caudal.simulation.simulate` (and so ``caudal run``,
``caudal.run`` and the study's cases) unless given ``force=True`` (``--force``), and a sweep for
every point before its pool starts (``caudal sweep --force``). A case whose memory exceeds the
machine's (:func:`check_possible`) is refused also with ``force``: it could only end in a
``MemoryError`` or the kernel's out-of-memory killer.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass

from caudal.config.model import Case
from caudal.config.schema import SCHEMA
from caudal.errors import CaseError

__all__ = ["CaseEstimate", "Limits", "LIMITS", "estimate_case", "check_limits", "check_possible",
           "machine_memory"]

BASE_BYTES = 200e6
"""Memory of the process before the first step [B]: interpreter, numpy, numba, plotting."""
BYTES_PER_STEP = 3000.0
"""Memory per time step [B]: motion, load and impulse histories, poses, output tables."""
BYTES_PER_VORTEX = 20000.0
"""Memory per wake vortex [B]: wake arrays, tree code, the run checks' surface samples."""
SECONDS_PER_STEP = 4e-4
"""Fixed cost of one step [s] (body, shedding, impulse, merging, with the spring design)."""
SECONDS_PER_PAIR = 2.2e-9
"""Cost of one vortex-vortex interaction of the wake sums, per step [s]."""
TREE_CROSSOVER = 2000
"""Wake size beyond which the sums grow about linearly (the tree code)."""
MERGE_FREE_CHORDS = 6.0
"""With merging, the wake holds about the vortices shed over this many chords of travel."""
STRIP_TIME_SHARE = 0.3
"""Time of each further strip of a finite-span fin, as a share of the first's: 16 stations
measured 5.5 times the time of 1 (issue 29), 1 + 0.3 x 15; a strip's histories and wake are
counted in full in the memory (measured 1.7 times, estimated higher)."""
SELF_PROPELLED_RUNS = 8
"""Runs a self-propulsion search makes, as estimated: the bracket and Brent's method take 3 to 8
at the default tolerance, the last run at the found speed included, and each run is kept."""


@dataclass(frozen=True)
class CaseEstimate:
    """Cost of one case, estimated before running it.

    Attributes
    ----------
    steps : int
        Time steps.
    vortices : int
        Wake vortices at the end.
    memory_bytes : float
        Peak memory of the run [B].
    seconds : float
        Wall time on one core [s].
    """

    steps: int
    vortices: int
    memory_bytes: float
    seconds: float

    def describe(self) -> str:
        """One line, e.g. ``"1536 steps, 288 vortices, 5 MB, 0.6 s"``."""
        return (f"{self.steps:.4g} steps, {self.vortices:.4g} vortices, "
                f"{_bytes(self.memory_bytes)}, {_duration(self.seconds)}")


@dataclass(frozen=True)
class Limits:
    """Largest case ``caudal run`` starts without ``--force``."""

    steps: int = 10_000_000
    memory_bytes: float = 4e9
    seconds: float = 6 * 3600.0


LIMITS = Limits()
"""The default limits."""


def estimate_case(case: Case) -> CaseEstimate:
    """Steps, vortices, memory and time of a case (see the module notes for the model).

    Parameters
    ----------
    case : Case
        A validated case.

    Returns
    -------
    CaseEstimate
    """
    n = case.numerics
    steps = int(n.steps)
    vortices = steps + 1
    if n.wake_merge:
        shed_per_chord = case.foil.chord / (case.fluid.speed * n.time_step)
        vortices = min(vortices, int(math.ceil(MERGE_FREE_CHORDS * shed_per_chord)) + 1)
    typical = vortices / math.sqrt(3.0)  # RMS of a wake growing linearly from zero
    per_step = SECONDS_PER_STEP + SECONDS_PER_PAIR * typical * min(typical, TREE_CROSSOVER)
    strips = _strips(case)
    runs = SELF_PROPELLED_RUNS if case.robot is not None and case.robot.self_propelled else 1
    time_factor = 1.0 + STRIP_TIME_SHARE * (strips - 1)
    memory = BASE_BYTES + (BYTES_PER_STEP * steps + BYTES_PER_VORTEX * vortices) * strips * runs
    return CaseEstimate(steps, vortices * strips, memory, steps * per_step * time_factor * runs)


def _strips(case: Case) -> int:
    """Strips marched at once: the lifting line's stations (over half the span, the other half
    its mirror); else one."""
    if case.foil.span is None or case.physics.finite_span == "strip":
        return 1
    return int(case.numerics.span_stations)


def machine_memory() -> float | None:
    """Physical memory of this machine [B], or None where it cannot be read."""
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None
    return float(pages) * float(size) if pages > 0 and size > 0 else None


def check_possible(case: Case, estimate: CaseEstimate | None = None) -> CaseEstimate:
    """Refuse a case that no ``--force`` can run: its estimated memory exceeds this machine's
    physical memory, or what a process can address (:data:`sys.maxsize` bytes).

    Raises
    ------
    caudal.errors.CaseError
        Naming the key that makes the case large, the estimate and the machine's memory.
    """
    est = estimate or estimate_case(case)
    memory = machine_memory()
    if memory is not None and memory <= sys.maxsize:
        bound, what = memory, f"this machine's {_bytes(memory)} of memory"
    else:
        bound, what = float(sys.maxsize), f"what a process can address ({_bytes(sys.maxsize)})"
    if est.memory_bytes > bound:
        raise CaseError(_blamed_key(case),
                        f"the case cannot run here: estimated {est.describe()}, more than "
                        f"{what}; --force does not lift this: lower it")
    return est


def check_limits(case: Case, limits: Limits | None = None, *, force: bool = False
                 ) -> CaseEstimate:
    """Refuse a case whose estimate exceeds ``limits`` (default :data:`LIMITS`), or, also with
    ``force``, that cannot run on this machine at all (:func:`check_possible`); return the
    estimate otherwise.

    Parameters
    ----------
    case : Case
        A validated case.
    limits : Limits, optional
        The limits (default :data:`LIMITS`).
    force : bool
        Skip ``limits`` (``caudal run --force``, ``force=True`` in Python); the machine's
        memory still applies.

    Raises
    ------
    caudal.errors.CaseError
        Naming the ``[numerics]`` key that makes the case large (the time step, or the
        simulated duration), the estimate and the limit.
    """
    est = check_possible(case)
    if force:
        return est
    limits = limits or LIMITS
    over = []
    if est.steps > limits.steps:
        over.append(f"{est.steps:.3g} steps > {limits.steps:.3g}")
    if est.memory_bytes > limits.memory_bytes:
        over.append(f"memory {_bytes(est.memory_bytes)} > {_bytes(limits.memory_bytes)}")
    if est.seconds > limits.seconds:
        over.append(f"time {_duration(est.seconds)} > {_duration(limits.seconds)}")
    if over:
        raise CaseError(_blamed_key(case),
                        f"the case is too large to start: estimated {est.describe()} "
                        f"({'; '.join(over)}); lower it, or run with --force (force=True in "
                        "Python)")
    return est


def _blamed_key(case: Case) -> str:
    """The step key if the case changed it from its default, else the duration key."""
    given = dict(case.numerics.specified)
    step_keys = ("steps_per_cycle", "steps_per_chord", "time_step")
    duration_keys = ("cycles", "chords", "duration")
    step = next((k for k in step_keys if k in given), "time_step")
    duration = next((k for k in duration_keys if k in given), "duration")
    for key in (step, duration):
        if given.get(key) != SCHEMA["numerics"][key].default:
            return f"numerics.{key}"
    return f"numerics.{step}"


def _bytes(value: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if value >= size:
            return f"{value / size:.3g} {unit}"
    return f"{value / 1e3:.3g} kB"


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"
