"""``scara-pin robustness``: a Monte Carlo study of many plants on Dask, Parquet results, resumable.

Its options (:func:`add_arguments`), checked into the study's
:class:`~scara_pin.study.robustness.options.Settings` (:func:`settings_from_args`); then the study
run or resumed (:func:`scara_pin.study.robustness.run_study`) with the report drawn by
:func:`scara_pin.viz.robustness_report.write_report`.
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..study.robustness.options import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``scara-pin robustness`` options to ``parser`` (checked later, by :func:`settings_from_args`)."""
    from ..study.robustness.options import ENGINES, MAX_RUNS, SCENARIOS

    a = parser.add_argument
    a("--runs", type=int, required=True, help=f"number of plants, at most {MAX_RUNS}")
    a("--spread", type=float, default=0.35, help="each base parameter uniform within ±spread of nominal [0.35]")
    a("--payload", default="0:0", metavar="LO:HI", help="payload mass range at the tool [kg] [0:0]")
    a("--noise", nargs=2, type=float, default=(0.0, 0.0), metavar=("Q", "V"), help="noise std on q, q̇ [0 0]")
    a("--controllers", default="ctc,tsm,itsm,atsm", help="comma-separated registered laws, e.g. ctc,tsm,itsm,atsm")
    a("--scenario", default="circle", choices=SCENARIOS, help="the setup [circle]")
    a("--duration", type=float, help="simulated time [s] [the scenario's]")
    a("--out", required=True, help="output directory (a restart with the same one resumes)")
    a("--workers", type=int, default=2, help="local worker processes [2]")
    a("--scheduler", metavar="ADDR", help="a Dask scheduler's address (tcp://host:8786) instead of local workers")
    a("--chunk-size", type=int, help="runs per task and per Parquet file [250 batched, 25 with simulate]")
    a("--seed", type=int, default=0, help="the study's seed [0]")
    a("--max-redraws", type=int, default=100, help="draws per run before the spread is refused [100]")
    a("--friction", default="0:0", metavar="LO:HI", help="friction scale range, × the real SCARA's [0:0]")
    a("--saturate", action="store_true", help="clip the torque to the drives' effort limits")
    a("--engine", default="numba", choices=ENGINES, help="numba (batched, compiled), numpy (batched), simulate [numba]")
    a("--quiet", action="store_true", help="no progress bar")


def settings_from_args(args: argparse.Namespace) -> Settings:
    """The :class:`~scara_pin.study.robustness.options.Settings` of parsed ``scara-pin robustness`` arguments.

    Errors name the option (``--payload``, ``--chunk-size``, …).
    """
    from ..exceptions import InvalidInputError
    from ..study.robustness.options import Settings, parse_controllers, parse_friction, parse_payload

    payload = parse_payload(args.payload)
    controllers = parse_controllers(args.controllers)
    try:
        return Settings(
            runs=args.runs,
            spread=args.spread,
            payload=payload,
            noise=tuple(args.noise),
            controllers=controllers,
            scenario=args.scenario,
            duration=args.duration,
            seed=args.seed,
            chunk_size=args.chunk_size,
            max_redraws=args.max_redraws,
            friction=parse_friction(args.friction),
            saturate=args.saturate,
            engine=args.engine,
        )
    except InvalidInputError as exc:
        flag = "--" + exc.argument.replace("_", "-")
        raise InvalidInputError(flag, exc.value, exc.expected, exc.detail) from None


def _cmd_robustness(args: argparse.Namespace) -> int:
    """``scara-pin robustness``: check every option, run (or resume) the study, write the report."""
    from .._optional import require
    from ..exceptions import InvalidInputError
    from ..study import robustness
    from ..viz.robustness_report import write_report

    settings = settings_from_args(args)
    if not isinstance(args.out, str) or not args.out or "\0" in args.out or Path(args.out).is_file():
        raise InvalidInputError("--out", args.out, "a directory to write (or to resume)")
    if args.scheduler is None and not 0 <= args.workers <= robustness.MAX_WORKERS:
        raise InvalidInputError("--workers", args.workers, f"an integer in [0, {robustness.MAX_WORKERS}]")
    require("matplotlib.figure", "plots", purpose="scara-pin robustness (the report)")
    progress = None
    if not args.quiet:
        tqdm = require("tqdm", "progress", purpose="scara-pin robustness's progress bar (or pass --quiet)").tqdm
        progress = functools.partial(tqdm, desc="chunks", unit="chunk")
    fields: dict[str, Any] = dict(settings.as_dict())
    fields.update({k: getattr(settings, k) for k in ("payload", "noise", "friction")})
    result = robustness.run_study(
        args.out, workers=args.workers, scheduler=args.scheduler, progress=progress, report=write_report, **fields
    )
    print(
        f"{args.out}: {result.rows} rows; {result.computed} chunks run, {result.kept} kept from before; "
        f"report in {args.out}/report.md and report.png"
    )
    return 0


def add_robustness(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin robustness`` to the subcommands ``sub``."""
    p = sub.add_parser("robustness", help="many plants, payloads, noise and controllers on Dask (resumable)")
    add_arguments(p)
    p.set_defaults(func=_cmd_robustness)
