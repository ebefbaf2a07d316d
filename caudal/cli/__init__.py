"""The ``caudal`` command line.

Subcommands::

    caudal run [CASE.toml] [--out DIR] [--set section.key=value ...] [--no-progress] [--animate]
    caudal spring LOADS.csv [--dof lateral|rotational] [--motor MOTOR.toml] [--json] ...
    caudal sweep SWEEP.toml --out DIR [--jobs N | --dask-workers N | --scheduler ADDRESS]
    caudal plot map DIR [--x AXIS] [--y AXIS] [--z VARIABLE] [--at AXIS=VALUE] [--out FILE]
    caudal plot run DIR [--dpi N]
    caudal bench [--json FILE] [--quick] [--no-reproduce]

Exit status: 0 on success; 2 for invalid input (a bad case file, override, CSV or output folder),
reported as one line ``caudal: error: ...`` on stderr before any computation, with nothing written;
3 when a simulation diverges or fails a run check (:mod:`caudal.simulation.checks`); 130 when
interrupted (``caudal sweep`` keeps its finished cases), 143 after SIGTERM during ``caudal run``
(its partial folder removed). An operating-system error (a folder that cannot be written) also gives
2. ``caudal run`` and ``caudal sweep`` refuse a case whose estimated steps, memory or time exceed
the limits of :mod:`caudal.config.limits` (exit 2) unless given ``--force``, and one beyond the
machine's memory also with it; running out of memory all the same is exit 2 with one line.
Other subcommands register themselves in :func:`build_parser`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from caudal.cli.batch import add_reproduce, add_sweep
from caudal.cli.bench import add_bench, add_warmup
from caudal.cli.common import (
    EXIT_DIVERGED,
    EXIT_INPUT,
    EXIT_OK,
    EXIT_TERMINATED,
    Handler,
    Parser,
    one_line,
)
from caudal.cli.compare import add_compare
from caudal.cli.design import add_design
from caudal.cli.plot import add_plot
from caudal.cli.run import add_run
from caudal.cli.spring import add_spring
from caudal.errors import (
    CaudalError,
    DivergenceError,
    NoFeasibleDesignError,
    SelfPropulsionError,
)
from caudal.version import __version__

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_INPUT", "EXIT_DIVERGED", "EXIT_TERMINATED"]

def build_parser() -> argparse.ArgumentParser:
    """The argument parser; each subcommand sets ``handler`` (``Namespace -> exit status``)."""
    parser = Parser(prog="caudal", description="Oscillating-foil propulsion, compliant joints.")
    parser.add_argument("--version", action="version", version=f"caudal {__version__}")
    sub = parser.add_subparsers(title="commands", metavar="COMMAND", parser_class=Parser)
    add_run(sub)
    add_spring(sub)
    add_reproduce(sub)
    add_sweep(sub)
    add_design(sub)
    add_compare(sub)
    add_plot(sub)
    add_bench(sub)
    add_warmup(sub)
    # Further subcommands (reproduce, sweep, bench, plot) register here the same way:
    # an _add_<name>(sub) that calls sub.add_parser(...) and set_defaults(handler=...).
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (see the module docstring)."""
    from caudal.processes import end_with_parent_from_environment

    end_with_parent_from_environment()  # started by another caudal command: end with it
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Handler | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_usage(sys.stderr)
        return EXIT_INPUT
    try:
        return handler(args)
    except DivergenceError as exc:
        print(f"caudal: error: simulation diverged: {one_line(exc)}", file=sys.stderr)
        return EXIT_DIVERGED
    except SelfPropulsionError as exc:
        print(f"caudal: error: no self-propelled speed: {one_line(exc)}", file=sys.stderr)
        return EXIT_DIVERGED
    except NoFeasibleDesignError as exc:
        print(f"caudal: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_DIVERGED
    except CaudalError as exc:
        print(f"caudal: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as exc:  # a folder that cannot be written, a full disk, ...
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"caudal: error: {where}{exc.strerror or one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except MemoryError:  # beyond the estimate of caudal.config.limits, or the machine is busy
        print("caudal: error: out of memory: the work needs more memory than is free on this "
              "machine (for a run: lower numerics.steps_per_cycle or the simulated duration)",
              file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("caudal: interrupted; nothing written", file=sys.stderr)
        return 130
