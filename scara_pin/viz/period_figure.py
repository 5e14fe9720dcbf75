"""The sampling-period study seen: error against T (log-log) per controller, stability limits marked.

:func:`plot_period_sweep` draws on a given ``ax`` and returns its artists (like
:mod:`scara_pin.viz.plots`); :func:`write_period_report` writes a sweep's PNG, Markdown table and
JSON, each atomically. The study itself is run by :func:`scara_pin.study.sampling.period_study`;
``scara-pin reproduce`` runs it beside the scenarios and writes its files with
:func:`write_period_report` (:func:`scara_pin.cli.reproduce.full_studies`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._json import dumps
from .._optional import require
from .._outputs import write_file
from ..study.sampled_loop import StabilityLimit
from ..study.sampling import PeriodSweep, as_json, markdown_table
from .plots import FIGURE_SIZE, _axes, savefig, write_outputs

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def plot_period_sweep(
    sweep: PeriodSweep,
    limits: Mapping[str, StabilityLimit] | None = None,
    ax: Axes | None = None,
    *,
    ticks: bool = False,
) -> dict[str, list[Any]]:
    """Stationary error between the ticks [m] against T [ms], log-log, one line per controller.

    Stable runs are joined by a line with dots; a run that stopped is a cross at the top of the
    axes. A controller's linearised stability limit T* is a vertical dashed line in its colour
    (none for T* = 0, said in the legend: unstable at every T).

    Args:
        sweep: the sweep.
        limits: name → :class:`~scara_pin.study.sampled_loop.StabilityLimit`, optional.
        ax: the axes to draw on (default: a new figure).
        ticks: also draw the error at the ticks, dotted.

    Returns:
        name → the artists drawn for that controller.
    """
    ax = _axes(ax)
    out: dict[str, list[Any]] = {}
    top = max([r.error_between for r in sweep.runs if r.stable] + [1e-9]) * 10
    for name in sweep.controllers:
        runs = sweep.of(name)
        stable = [r for r in runs if r.stable]
        t = [1e3 * r.period for r in stable]
        order = sweep.orders(limits)[name]
        label = name + ("" if order != order else f" (order {order:.1f})")
        lim = (limits or {}).get(name)
        if lim is not None and lim.period == 0:
            label += ", T* = 0"
        (line,) = ax.loglog(t, [r.error_between for r in stable], "o-", ms=3, lw=1.2, label=label)
        artists: list[Any] = [line]
        color = line.get_color()
        if ticks:
            artists += ax.loglog(t, [r.error_at_ticks for r in stable], ":", color=color, lw=0.8)
        failed = [1e3 * r.period for r in runs if not r.stable]
        if failed:
            artists += ax.loglog(failed, [top] * len(failed), "x", color=color, ms=6)
        if lim is not None and lim.period > 0:
            artists.append(ax.axvline(1e3 * lim.period, color=color, ls="--", lw=0.9))
        out[name] = artists
    periods = sorted({1e3 * r.period for r in sweep.runs})
    ax.set_xticks(periods, [f"{p:g}" for p in periods])  # the swept periods, in plain numbers
    ax.set_xticks([], minor=True)
    ax.set_xlabel("sampling period T [ms]")
    ax.set_ylabel("stationary error between the ticks [m]")
    ax.set_title(f"{sweep.scenario}, {sweep.window[0]:g}–{sweep.window[1]:g} s; dashed: T*; x: stopped", fontsize=8)
    ax.legend(fontsize=6)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    return out


def write_period_report(
    sweep: PeriodSweep,
    limits: Mapping[str, StabilityLimit],
    out: str | Path,
    *,
    written: Callable[[Path], object] | None = None,
) -> list[Path]:
    """Write a period study's ``period_sweep.png``, ``period_sweep.md`` and ``period_sweep.json`` into ``out``.

    Each file is written atomically: the figure of :func:`plot_period_sweep` (with the errors at
    the ticks), the Markdown table (:func:`~scara_pin.study.sampling.markdown_table`) and the
    JSON (:func:`~scara_pin.study.sampling.as_json`).

    Args:
        sweep: the sweep (:func:`~scara_pin.study.sampling.period_study`).
        limits: name → :class:`~scara_pin.study.sampled_loop.StabilityLimit`.
        out: the directory to write into (it exists).
        written: called with each path as soon as its file is in place (``Manifest.add``).

    Returns:
        The paths written.

    Raises:
        MissingDependencyError: matplotlib is not installed (extra ``plots``).
        OSError: a file cannot be written.
    """
    Figure = require("matplotlib.figure", "plots", purpose="the period study's figure").Figure
    out = Path(out)
    fig = Figure(figsize=FIGURE_SIZE, layout="constrained")
    plot_period_sweep(sweep, limits, fig.add_subplot(), ticks=True)
    targets = (
        (out / "period_sweep.png", lambda path: savefig(fig, path)),
        (out / "period_sweep.md", lambda path: write_file(path, markdown_table(sweep, limits))),
        (out / "period_sweep.json", lambda path: write_file(path, dumps(as_json(sweep, limits), indent=1))),
    )
    return write_outputs(targets, written)


__all__ = ["plot_period_sweep", "write_period_report"]
