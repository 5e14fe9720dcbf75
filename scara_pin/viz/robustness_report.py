"""The robustness study's report: error distributions per controller, the worst plants, the failures.

:func:`write_report` writes ``report.png`` (the empirical CDF of each controller's error between
the ticks, and of its torque's total variation, one curve per controller, log scales) and
``report.md`` (per controller: runs, ok, failed, median, 90th percentile and worst error; the
worst plants with their parameters; every failure with its error). It is the ``report``
callback of :func:`~scara_pin.study.robustness.run_study`, which ``scara-pin robustness``
(:mod:`scara_pin.cli.robustness`) passes it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._optional import require
from .._outputs import write_file
from ..study.robustness.runs import PARAMETERS
from .plots import savefig

if TYPE_CHECKING:
    import pyarrow as pa
    from matplotlib.axes import Axes

#: How many worst plants and failures the Markdown lists.
WORST = 10
#: The chattering column of the figure's right panel.
CHATTER_COLUMN = "total_variation"


def error_column(table: pa.Table) -> str:
    """The error the report ranks by: the stationary (or corner, or peak-to-peak) error, else the transient one."""
    for name in ("stationary_error_m", "corner_error_m", "peak_to_peak_rad", "transient_error_m"):
        values = np.asarray(table.column(name).to_numpy(zero_copy_only=False), float)
        if values.size and np.isfinite(values).any():
            return name
    return "transient_error_m"


def _rows(table: pa.Table) -> list[dict[str, Any]]:
    return table.to_pylist()


def plot_cdf(table: pa.Table, column: str, ax: Axes) -> list[Any]:
    """Empirical CDF of ``column`` per controller (finite values of the runs that are ``ok``) on ``ax``."""
    lines = []
    rows = _rows(table)
    for name in dict.fromkeys(r["controller"] for r in rows):
        values = np.sort([r[column] for r in rows if r["controller"] == name and r["status"] == "ok"])
        values = values[np.isfinite(values)]
        if values.size:
            (line,) = ax.step(values, np.arange(1, values.size + 1) / values.size, where="post", label=name)
            lines.append(line)
    if lines:
        ax.set_xscale("log")
        ax.legend(loc="lower right")
    ax.set_xlabel(column.replace("_", " "))
    ax.set_ylabel("fraction of plants")
    ax.grid(True, which="both", alpha=0.3)
    return lines


def _fmt(x: float) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def report_markdown(table: pa.Table, column: str) -> str:
    """The Markdown report (module docstring)."""
    rows = _rows(table)
    lines = [f"# Robustness study: {len(rows)} rows, ranked by {column}\n"]
    lines += ["| controller | runs | ok | failed | median | 90 % | worst |", "|---|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["controller"] for r in rows):
        mine = [r for r in rows if r["controller"] == name]
        values = np.array([r[column] for r in mine if r["status"] == "ok"], float)
        values = values[np.isfinite(values)]
        stats = [float(np.percentile(values, p)) if values.size else math.nan for p in (50, 90, 100)]
        ok = sum(r["status"] == "ok" for r in mine)
        lines.append(f"| {name} | {len(mine)} | {ok} | {len(mine) - ok} | " + " | ".join(map(_fmt, stats)) + " |")
    ranked = sorted((r for r in rows if r["status"] == "ok" and np.isfinite(r[column])), key=lambda r: -r[column])
    head = "| run | controller | error | payload [kg] | " + " | ".join(PARAMETERS) + " |"
    lines += ["", f"## The {WORST} worst plants\n", head]
    lines.append("|" + "---|" * (4 + len(PARAMETERS)))
    for r in ranked[:WORST]:
        fracs = " | ".join(f"{r[f'frac_{p}']:+.1%}" for p in PARAMETERS)
        lines.append(f"| {r['run']} | {r['controller']} | {_fmt(r[column])} | {r['payload_kg']:.3f} | {fracs} |")
    failed = [r for r in rows if r["status"] != "ok"]
    lines += ["", f"## Failures: {len(failed)}\n"]
    for r in failed[:100]:
        lines.append(f"- run {r['run']}, {r['controller']}: {r['status']}: {' '.join(r['error'].split())}")
    if len(failed) > 100:
        lines.append(f"- … and {len(failed) - 100} more (status column of the Parquet files)")
    return "\n".join(lines) + "\n"


def write_report(table: pa.Table, out: str | Path, *, written: Callable[[Path], object] | None = None) -> list[Path]:
    """Write ``report.png`` and ``report.md`` of a study's rows into ``out``; returns the paths.

    Args:
        table: the rows (:func:`~scara_pin.study.robustness.load_results`).
        out: the directory (it exists).
        written: called with each path once its file is in place (``Manifest.add``).

    Raises:
        MissingDependencyError: matplotlib is not installed (extra ``plots``).
    """
    Figure = require("matplotlib.figure", "plots", purpose="the robustness report's figure").Figure
    out = Path(out)
    column = error_column(table)
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    plot_cdf(table, column, left)
    plot_cdf(table, CHATTER_COLUMN, right)
    left.set_xlabel(f"{column.replace('_', ' ')} (between the ticks)")
    right.set_xlabel("torque total variation, worst joint, from 0.5 s [N·m | N]")
    runs = len(set(table.column("run").to_pylist()))
    fig.suptitle(f"{runs} plants: the error (left) and the chattering (right), empirical CDF per controller")
    paths = [out / "report.png", out / "report.md"]
    savefig(fig, paths[0])
    write_file(paths[1], report_markdown(table, column))
    for path in paths:
        if written is not None:
            written(path)
    return paths


__all__ = ["WORST", "error_column", "plot_cdf", "report_markdown", "write_report"]
