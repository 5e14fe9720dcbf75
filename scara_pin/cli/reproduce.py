"""``scara-pin reproduce``: the paper's study, its figures, and (the full run) the sweep over T and the real plant.

The studies run in :mod:`scara_pin.study` and their files are drawn by :mod:`scara_pin.viz`, which
never runs one: :func:`write_period_study` and :func:`write_real_plant_study` join the two for the
full run (this package is the only layer above both).
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ._common import path_argument

if TYPE_CHECKING:
    from ..study.real_plant import RealRun


def write_period_study(
    out: str | Path, *, written: Callable[[Path], object] | None = None, **options: Any
) -> list[Path]:
    """Run the period study and write ``period_sweep.png``, ``period_sweep.md``, ``period_sweep.json``.

    The study is :func:`scara_pin.study.sampling.period_study` (by default its quick study,
    :data:`~scara_pin.study.sampling.QUICK`: the 1.2 s circle, T from 0.25 to 2 ms, the four
    controllers of :func:`~scara_pin.study.sampling.default_controllers`); the files are
    :func:`scara_pin.viz.period_figure.write_period_report`'s, each written atomically.

    Args:
        out: the directory to write into (it exists).
        written: called with each path as soon as its file is in place (``Manifest.add``).
        **options: ``controllers``, ``nominal``, ``periods``, ``duration``, ``window`` of
            :func:`~scara_pin.study.sampling.period_study`.

    Returns:
        The paths written.

    Raises:
        MissingDependencyError: matplotlib is not installed (extra ``plots``), before the run.
        OSError: a file cannot be written.
    """
    from .._optional import require
    from ..study.sampling import period_study
    from ..viz.period_figure import write_period_report

    require("matplotlib.figure", "plots", purpose="the period study's figure")
    sweep, limits = period_study(**options)
    return write_period_report(sweep, limits, out, written=written)


def write_real_plant_study(
    out: str | Path, *, written: Callable[[Path], object] | None = None, runs: Sequence[RealRun] | None = None
) -> list[Path]:
    """Run the real-plant study (or take ``runs``) and write its PNG, Markdown and JSON into ``out``.

    Args:
        out: the directory (it exists).
        written: called with each path as soon as its file is in place (``Manifest.add``).
        runs: the runs (default: :func:`~scara_pin.study.real_plant.run_real_plant`, about a
            minute and a half on 2 cores).

    Returns:
        The paths written (:func:`scara_pin.viz.real_plant_figure.write_real_plant_report`).

    Raises:
        MissingDependencyError: matplotlib is not installed (extra ``plots``), before the run.
        OSError: a file cannot be written.
    """
    from .._optional import require
    from ..study.real_plant import run_real_plant
    from ..viz.real_plant_figure import write_real_plant_report

    require("matplotlib.figure", "plots", purpose="the real-plant study's figure")
    runs = list(run_real_plant() if runs is None else runs)
    return write_real_plant_report(runs, out, written=written)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .._optional import require
    from ..exceptions import InvalidInputError
    from ..study import reproduction
    from ..viz.paper_figures import write_figures

    # Everything that can be checked is checked before the runs, not after them.
    require("matplotlib.figure", "plots", purpose="scara-pin reproduce (the figures)")
    progress = None
    if not args.quiet:
        tqdm = require("tqdm", "progress", purpose="scara-pin reproduce's progress bar (or pass --quiet)").tqdm
        progress = functools.partial(tqdm, desc="scenarios", unit="run")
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

    def figures(records: Sequence, out: Path, *, written: Callable[[Path], object]) -> list[Path]:
        """The paper's figures, explicit against implicit; for the full study the sweep over T and the real plant."""
        paths = write_figures(records, out, written=written)
        if scenarios is None:
            paths += write_period_study(out, written=written)
            paths += write_real_plant_study(out, written=written)
        return paths

    report = reproduction.reproduce(
        args.out,
        progress=progress,
        scenarios=scenarios,
        figures=figures,
        settings={"cli": {"out": args.out, "scenarios": args.scenarios, "update_readme": args.update_readme}},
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
    p.add_argument("--quiet", action="store_true", help="no progress bar")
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
