"""The real-plant study's figure and files (:mod:`scara_pin.study.real_plant`).

:func:`write_real_plant_report` writes the runs' ``real_plant.png``, ``real_plant.md`` and
``real_plant.json``, each atomically. The study itself is run by
:func:`~scara_pin.study.real_plant.run_real_plant`; ``scara-pin reproduce`` (the full run) runs it
beside the scenarios and writes its files with :func:`write_real_plant_report`
(:func:`scara_pin.cli.reproduce.full_studies`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._json import dumps
from .._optional import require
from .._outputs import write_file
from ..study.real_plant import (
    EFFECTS,
    RealRun,
    best_by_effect,
    real_plant_json,
    render_real_plant_table,
)
from .plots import _axes, savefig, write_outputs

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def plot_real_plant(runs: Sequence[RealRun], setup: str, ax: Axes | None = None) -> dict[str, list[Any]]:
    """The setup's metric between the ticks [m] against the effect, one line per controller.

    Solid with dots: the paper's gains; dashed with circles: compensated for the delay (where the
    loop has it); a cross at the top: a run that stopped; a hollow square: a run whose torque
    increment changes sign at more than 10 % of the ticks (chattering).

    Args:
        runs: the study's runs (:func:`~scara_pin.study.real_plant.run_real_plant`).
        setup: "circle" or "polyline".
        ax: the axes (default: a new figure).

    Returns:
        (controller, gains) label → the artists drawn for it.
    """
    ax = _axes(ax)
    effects = [e for e in EFFECTS if any(r.effect == e and r.setup == setup for r in runs)]
    done = [r.error for r in runs if r.setup == setup and r.error is not None]
    top = max(done + [1e-9]) * 10
    out: dict[str, list[Any]] = {}
    colours: dict[str, str] = {}
    for gains, style in (("paper", "o-"), ("compensated", "o--")):
        for controller in dict.fromkeys(r.controller for r in runs):
            mine = {r.effect: r for r in runs if (r.setup, r.controller, r.gains) == (setup, controller, gains)}
            if not mine:
                continue
            xs = [i for i, e in enumerate(effects) if e in mine and mine[e].error is not None]
            ys = [mine[effects[i]].error for i in xs]
            kw = {"color": colours[controller]} if controller in colours else {}
            mfc = {} if gains == "paper" else {"mfc": "none"}
            (line,) = ax.semilogy(xs, ys, style, ms=4, lw=1.0, label=f"{controller} ({gains})", **kw, **mfc)
            colours.setdefault(controller, line.get_color())
            artists: list[Any] = [line]
            stopped = [i for i, e in enumerate(effects) if e in mine and mine[e].error is None]
            if stopped:
                artists += ax.semilogy(stopped, [top] * len(stopped), "x", color=line.get_color(), ms=7)
            noisy = [i for i in xs if max(mine[effects[i]].chattering["sign_change_rate"]) > 0.1]
            if noisy:
                artists += ax.semilogy(
                    noisy, [mine[effects[i]].error for i in noisy], "s", ms=8, mfc="none", color=line.get_color()
                )
            out[f"{controller} ({gains})"] = artists
    metric = "stationary error" if setup == "circle" else "corner error"
    ax.set_xticks(range(len(effects)), effects, rotation=20, fontsize=7)
    ax.set_ylabel(f"{metric} between the ticks [m]")
    ax.set_title(f"{setup}: x stopped, □ chattering (sign changes > 10 %)", fontsize=8)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=5, ncol=2)
    return out


def best_markdown(runs: Sequence[RealRun]) -> str:
    """Markdown list: the best controller under each effect, by how much, and the calm best.

    The calm best is the best that does not chatter, named where it is another controller.
    """

    def say(who: str, error: float, ratio: float) -> str:
        lead = "the only one" if ratio == float("inf") else f"{ratio:.2g}× below the next"
        return f"{who}, {error:.2g} m ({lead})"

    lines = []
    for (setup, effect), best in best_by_effect(runs).items():
        line = f"- {setup}, {effect}: {say(*best['best'])}"
        calm = best["calm"]
        if calm is None:
            line += "; every run chatters (sign changes > 10 %)"
        elif calm[0] != best["best"][0]:
            line += f"; it chatters: the best that does not is {say(*calm)}"
        lines.append(line)
    return "\n".join(lines) + "\n"


def write_real_plant_report(
    runs: Sequence[RealRun], out: str | Path, *, written: Callable[[Path], object] | None = None
) -> list[Path]:
    """Write the real-plant study's PNG, Markdown and JSON of ``runs`` into ``out``.

    Args:
        runs: the runs (:func:`~scara_pin.study.real_plant.run_real_plant`).
        out: the directory (it exists).
        written: called with each path as soon as its file is in place (``Manifest.add``).

    Returns:
        The paths written.

    Raises:
        MissingDependencyError: matplotlib is not installed (extra ``plots``).
        OSError: a file cannot be written.
    """
    Figure = require("matplotlib.figure", "plots", purpose="the real-plant study's figure").Figure
    runs = list(runs)
    out = Path(out)
    fig = Figure(figsize=(10, 3.6), layout="constrained")
    for i, setup in enumerate(dict.fromkeys(r.setup for r in runs)):
        plot_real_plant(runs, setup, fig.add_subplot(1, 2, i + 1))
    text = (
        "# The real plant: one effect at a time (scara_pin.study.real_plant)\n\n"
        + render_real_plant_table(runs)
        + "\nBest under each effect (smallest error between the ticks; and without chattering):\n\n"
        + best_markdown(runs)
    )
    targets = (
        (out / "real_plant.png", lambda path: savefig(fig, path)),
        (out / "real_plant.md", lambda path: write_file(path, text)),
        (out / "real_plant.json", lambda path: write_file(path, dumps(real_plant_json(runs), indent=1) + "\n")),
    )
    return write_outputs(targets, written)


__all__ = ["best_markdown", "plot_real_plant", "write_real_plant_report"]
