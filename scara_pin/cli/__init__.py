"""The ``scara-pin`` command line: a parser builder and ``main(argv=None)``, testable in-process.

Subcommands:
    summary     the model: joints, limits, base parameters, M(0), G(0)
    reproduce   the paper's study; writes its results to --out
    check-regressor  the regressor cross-validation as a PASS/FAIL table (--json)
    urdf        regenerate (or --check) urdf/scara.urdf from the parameters
    robustness  a Monte Carlo study of many plants on Dask, Parquet results, resumable
    tune        the fair tuning of a law (or --all) by CMA-ES on training plants, JSON records
    verify      check an output directory against its manifest (exit 1 if not complete and intact)
    view        the robot in meshcat: a live viewer (prints its URL), or --html FILE

One module a command group, each adding its parser and delegating to the library:
:mod:`~scara_pin.cli.robot` (summary, urdf), :mod:`~scara_pin.cli.reproduce`,
:mod:`~scara_pin.cli.robustness`, :mod:`~scara_pin.cli.tune`, :mod:`~scara_pin.cli.checks` (verify, check-regressor) and
:mod:`~scara_pin.cli.view`.

Errors are one line on stderr, never a traceback: an argument error (argparse's, without its
usage block), a :class:`~scara_pin.exceptions.ScaraPinError` or an :class:`OSError` (naming the
path) exit with status 2; Ctrl-C exits with 130 and ``scara-pin: interrupted``. Exit status 1
is a negative answer (``urdf --check`` differs, ``verify`` finds a problem).

A command module imports what its command runs inside the command, so that ``scara-pin`` starts
fast; tests/test_architecture.py exempts the modules of this package, and only them, from the
rule against function-level imports.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Sequence

from .. import __version__
from . import checks, reproduce, robot, robustness, tune, view
from ._common import Parser, one_line, os_error


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``scara-pin``."""
    parser = Parser(prog="scara-pin", description="SCARA terminal sliding control on Pinocchio.")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    parser.add_argument("--version", action="version", version=f"scara-pin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    robot.add_summary(sub)
    robot.add_laws(sub)
    reproduce.add_reproduce(sub)
    robustness.add_robustness(sub)
    tune.add_tune(sub)
    checks.add_verify(sub)
    view.add_view(sub)
    checks.add_check_regressor(sub)
    robot.add_urdf(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``scara-pin``; returns the exit status.

    Args:
        argv: the arguments (default ``sys.argv[1:]``).

    Returns:
        0 on success; 1 for a negative answer (``urdf --check`` differs, ``verify`` finds a
        problem); 2 for an error, reported in one line on stderr (a bad argument, a
        :class:`~scara_pin.exceptions.ScaraPinError`, an :class:`OSError` naming its path);
        130 after Ctrl-C (``scara-pin: interrupted``).
    """
    from ..exceptions import ScaraPinError

    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help (0) or an argument error (2), already printed
            return exc.code if isinstance(exc.code, int) else 2
        logging.basicConfig(
            level=logging.DEBUG if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
        )
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("scara-pin: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`scara-pin laws | head`): stop quietly, as Unix tools do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the interpreter's last flush does not fail again
        return 141
    except ScaraPinError as exc:
        print(f"scara-pin: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"scara-pin: error: {os_error(exc)}", file=sys.stderr)
        return 2


__all__ = ["build_parser", "main"]
