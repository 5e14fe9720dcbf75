"""``scara-pin robustness``: a Monte Carlo study of many plants on Dask, Parquet results, resumable."""

from __future__ import annotations

import argparse


def _cmd_robustness(args: argparse.Namespace) -> int:
    from ..viz.robustness_report import main_robustness

    return main_robustness(args)


def add_robustness(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin robustness`` to the subcommands ``sub``."""
    from ..study.robustness.options import add_arguments

    p = sub.add_parser("robustness", help="many plants, payloads, noise and controllers on Dask (resumable)")
    add_arguments(p)
    p.set_defaults(func=_cmd_robustness)
