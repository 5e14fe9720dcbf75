"""``scara-pin reproduce``: the paper's study, its figures, and (the full run) the sweep over T and the real plant.

The studies run in :mod:`scara_pin.study` (:func:`scara_pin.study.reproduction.reproduce`, on
``--workers`` processes) and their files are drawn by :mod:`scara_pin.viz`, which never runs
one; this package is the only layer above both, so it hands the drawing functions to the run.
Each phase shows a tqdm bar on stderr (the extra ``progress``; ``--quiet`` shows none): the
scenarios, the figures, the sweep over T and the real plant.
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ._common import integer_at_least, path_argument

if TYPE_CHECKING:
    from ..study.reproduction import Study

#: Worker processes of ``scara-pin reproduce`` by default: the 2 cores the run is timed on.
DEFAULT_WORKERS = 2


def _figures_with_bar(tqdm: Callable | None) -> Callable:
    """The paper's figures (:func:`~scara_pin.viz.paper_figures.write_figures`), a bar advancing by file."""
    from ..study.scenarios import PAPER_FIGURES
    from ..viz.between_ticks import check_records
    from ..viz.paper_figures import write_figures

    def figures(records: Sequence, out: Path, *, written: Callable[[Path], object]) -> list[Path]:
        if tqdm is None:
            return write_figures(records, out, written=written)
        bar = tqdm(total=2 * len(PAPER_FIGURES) + len(check_records(records)), desc="figures", unit="file")

        def done(path: Path) -> None:
            written(path)
            bar.update(1)

        try:
            return write_figures(records, out, written=done)
        finally:
            bar.close()

    return figures


def full_studies() -> list[Study]:
    """The full run's studies beside the scenarios: the sweep over T and the real plant, drawn by viz.

    The sweep is :func:`scara_pin.study.sampling.period_plan`'s quick study
    (:data:`~scara_pin.study.sampling.QUICK`: the 1.2 s circle, T from 0.25 to 2 ms, the
    controllers of :func:`~scara_pin.study.sampling.default_controllers`, and their stability
    limits), written by :func:`scara_pin.viz.period_figure.write_period_report`; the real plant
    is :func:`scara_pin.study.real_plant.real_plant_plan`, its ideal runs the scenarios', written
    by :func:`scara_pin.viz.real_plant_figure.write_real_plant_report`.

    Returns:
        Two :class:`scara_pin.study.reproduction.Study` objects.
    """
    from ..study.real_plant import real_plant_plan
    from ..study.reproduction import Study
    from ..study.sampling import period_plan
    from ..viz.period_figure import write_period_report
    from ..viz.real_plant_figure import write_real_plant_report

    def period_files(result: tuple, out: Path, *, written: Callable[[Path], object]) -> list[Path]:
        return write_period_report(*result, out, written=written)

    return [
        Study(plan=lambda records: period_plan(), write=period_files),
        Study(plan=lambda records: real_plant_plan(known=records), write=write_real_plant_report),
    ]


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .._optional import require
    from ..exceptions import InvalidInputError
    from ..study import parallel, reproduction

    # Everything that can be checked is checked before the runs, not after them.
    require("matplotlib.figure", "plots", purpose="scara-pin reproduce (the figures)")
    tqdm = None
    if not args.quiet:
        tqdm = require("tqdm", "progress", purpose="scara-pin reproduce's progress bars (or pass --quiet)").tqdm
    scenarios = None
    if args.scenarios:
        if args.update_readme:
            raise InvalidInputError(
                "--update-readme", args.update_readme, "no --scenarios (the README's table is the full study's)"
            )
        try:
            scenarios = reproduction.select_scenarios(args.scenarios)
        except InvalidInputError as exc:
            raise InvalidInputError("--scenarios", exc.value, exc.expected, exc.detail) from None
    if args.update_readme:
        try:
            reproduction.check_readme(args.update_readme)
        except InvalidInputError as exc:
            raise InvalidInputError("--update-readme", exc.value, exc.expected, exc.detail) from None
    try:
        parallel.check_workers(args.workers)
    except InvalidInputError as exc:
        raise InvalidInputError("--workers", exc.value, exc.expected) from None

    report = reproduction.reproduce(
        args.out,
        progress=None if tqdm is None else functools.partial(tqdm, unit="run"),
        scenarios=scenarios,
        figures=_figures_with_bar(tqdm),
        studies=full_studies() if scenarios is None else (),  # the full study: the sweep over T, the real plant
        settings={"cli": {"out": args.out, "scenarios": args.scenarios, "update_readme": args.update_readme}},
        workers=args.workers,
    )
    print(report["table"])
    print(report["controllers_table"])
    if args.update_readme:
        changed = reproduction.update_readme(args.update_readme, report["table"], report["controllers_table"])
        print(f"{args.update_readme}: tables {'updated' if changed else 'already up to date'}")
    names = "manifest.json, model.json, results.md, results.json, figures"
    print(f"wrote {len(report['files'])} files to {args.out}/ ({names})")
    return 0


def add_reproduce(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin reproduce`` to the subcommands ``sub``."""
    p = sub.add_parser("reproduce", help="run the paper's study and write its results")
    p.add_argument("--out", default="results", type=path_argument, help="output directory [results]")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--workers",
        type=integer_at_least(0),
        default=DEFAULT_WORKERS,
        metavar="N",
        help=f"worker processes for the runs, 0 for this process only (the same numbers) [{DEFAULT_WORKERS}]",
    )
    p.add_argument(
        "--update-readme",
        metavar="README",
        type=path_argument,
        help="also rewrite the table in this README (checked before the run)",
    )
    p.add_argument(
        "--scenarios",
        nargs="+",
        metavar="NAME",
        help="run only these scenarios: names or shell patterns, e.g. 'circle/*' 'disturbance/main/CTC' [all]",
    )
    p.set_defaults(func=_cmd_reproduce)
