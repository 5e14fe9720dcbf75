"""``scara-pin verify`` and ``scara-pin check-regressor``: an output directory and the regressors, checked."""

from __future__ import annotations

import argparse

from ._common import path_argument


def _cmd_verify(args: argparse.Namespace) -> int:
    from .._outputs import verify

    report = verify(args.directory)
    for problem in report.problems:
        print(problem)
    if report.ok:
        print(f"{args.directory}: complete, {report.files} files intact")
        return 0
    return 1


def _cmd_check_regressor(args: argparse.Namespace) -> int:
    from ..study.regressor_report import main_check_regressor

    return main_check_regressor(json_output=args.json)


def add_verify(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin verify`` to the subcommands ``sub``."""
    p = sub.add_parser("verify", help="check an output directory against its manifest (exit 1 if not intact)")
    p.add_argument("directory", type=path_argument, help="the directory `scara-pin reproduce --out` wrote")
    p.set_defaults(func=_cmd_verify)


def add_check_regressor(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin check-regressor`` to the subcommands ``sub``."""
    p = sub.add_parser("check-regressor", help="cross-validate the regressors (Pinocchio, Eq. 15, closed form)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_check_regressor)
