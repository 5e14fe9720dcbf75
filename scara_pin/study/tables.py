"""The reproduction's two tables, from the scored runs, and the chattering summary they print.

* :func:`render_table`, the paper's table: one row per (experiment, variant, metric), the
  paper's and our values for CTC and the paper's TSM (its variants: the printed Eq. 15, ρ = 0,
  the fast TSM), and their ratios. Our values are **between the ticks** (the continuous signal,
  :mod:`scara_pin.sim.metrics`); where the value at the ticks (what a 1 kHz logger records)
  prints differently, it stands beside it: ``1.8e-05 (ticks 8.3e-07)``.
* :func:`render_controllers_table`, every controller on every setup: the experiment's headline
  metric between and at the ticks, the settling (or recovery) time, and the chattering
  columns of :mod:`scara_pin.sim.chatter` over the steady state :data:`CHATTER_START` … end.

Each chattering column prints the largest value over the joints and the joint it is on
(``j2`` = joint 2), so a column mixes N·m (joints 1–3) and N (joint 4) only through that label;
``results.json`` has every joint's value. Numbers are printed with two significant digits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..sim import chatter
from ..sim.metrics import recovery_time, settling_time
from ..sim.results import SimulationResult
from .scenarios import PAPER_FIGURES, PAPER_RESULTS, Scenario

#: The metric each experiment is summed up by in the controllers' table.
HEADLINE = {
    "circle": "stationary error [m]",
    "uncertainty": "stationary error [m]",
    "polyline": "corner error [m]",
    "disturbance": "peak-to-peak joint error [rad]",
}
#: Start of the steady state the chattering columns read, to the run's end [s]: after the
#: circle's transient (the paper's stationary window starts there) and 0.2 s after the kick.
CHATTER_START = 0.5
#: Tolerances of the settling time (Cartesian error [m]) and of the kicked joint's recovery
#: (|q̃_j| [rad | m]).
SETTLING_TOLERANCE = 1e-5
RECOVERY_TOLERANCE = 1e-4
#: The variants the README's controllers table shows (results.md has them all).
README_VARIANTS = ("main", "-35%")


@dataclass(frozen=True, kw_only=True)
class Record:
    """One scenario's run and its scores.

    Attributes:
        scenario: the scenario.
        result: its run (with the plant between the ticks, ``result.fine``).
        scores: the paper's metrics between the ticks, by name [m | rad].
        tick_scores: the same metrics at the controller's ticks (empty if not computed).
    """

    scenario: Scenario
    result: SimulationResult
    scores: dict[str, float]
    tick_scores: dict[str, float] = field(default_factory=dict)


def _fmt(x: float | None) -> str:
    return "—" if x is None else f"{x:.2g}"


def _ratio(ours: float | None, paper: float | None) -> str:
    return "—" if ours is None or paper is None else f"{ours / paper:.2g}"


def _cell(between: float | None, ticks: float | None) -> str:
    """``between``, and the tick value beside it where it prints differently."""
    text = _fmt(between)
    return text if ticks is None or _fmt(ticks) == text else f"{text} (ticks {_fmt(ticks)})"


def paper_column(controller: str) -> str | None:
    """The paper's column (and figure) a controller's runs belong in, or None.

    CTC; TSM for the paper's TSM and its variants (the printed Eq. 15, the fast TSM); None for
    the controllers beyond the paper's laws (ITSM, ATSM).
    """
    if controller == "CTC":
        return "CTC"
    return "TSM" if controller in ("TSM", "TSM-printed", "GFTSM") else None


def table_rows(records: Sequence[Record]) -> list[dict]:
    """One row per (experiment, variant, metric): the paper's and our values for CTC and TSM.

    Each row has ``CTC``, ``TSM`` (between the ticks), ``CTC ticks``, ``TSM ticks``, the
    paper's values and the figures' numbers; the other controllers are not in it.
    """
    rows: dict[tuple[str, str, str], dict] = {}
    for rec in records:
        sc = rec.scenario
        family = paper_column(sc.controller)
        if family is None:
            continue
        for metric, value in rec.scores.items():
            row = rows.setdefault(
                (sc.experiment, sc.variant, metric),
                {"experiment": sc.experiment, "variant": sc.variant, "metric": metric}
                | dict.fromkeys(("CTC", "TSM", "CTC ticks", "TSM ticks")),
            )
            row[family], row[f"{family} ticks"] = value, rec.tick_scores.get(metric)
    for row in rows.values():
        paper = PAPER_RESULTS[row["experiment"]][row["metric"]]
        row["paper CTC"], row["paper TSM"] = paper["CTC"], paper["TSM"]
        figs = PAPER_FIGURES[(row["experiment"], row["metric"])]
        row["figures"] = f"{figs[0]}, {figs[1]}"
    return list(rows.values())


def render_table(records: Sequence[Record]) -> str:
    """The paper's Markdown table (module docstring): paper and ours for CTC and TSM, ratios."""
    head = "| experiment | variant | metric | figs | paper CTC | ours CTC | ratio | paper TSM | ours TSM | ratio |"
    lines = [head, "|" + "---|" * 10]
    for r in table_rows(records):
        lines.append(
            f"| {r['experiment']} | {r['variant']} | {r['metric']} | {r['figures']} | {_fmt(r['paper CTC'])} | "
            f"{_cell(r['CTC'], r['CTC ticks'])} | {_ratio(r['CTC'], r['paper CTC'])} | {_fmt(r['paper TSM'])} | "
            f"{_cell(r['TSM'], r['TSM ticks'])} | {_ratio(r['TSM'], r['paper TSM'])} |"
        )
    return "\n".join(lines) + "\n"


def chattering(result: SimulationResult, start: float = CHATTER_START) -> dict[str, list[float]]:
    """The chattering metrics of :mod:`scara_pin.sim.chatter` over ``start`` … end, per joint.

    Args:
        result: a run (its tick record: the torque is held between the ticks).
        start: start of the window [s].

    Returns:
        ``sign_change_rate`` (of the tick-to-tick torque increment above 0.01 N·m, per
        increment), ``power_above_100_hz`` (fraction), ``total_variation`` [N·m | N],
        ``effort`` ∫τ² dt [N²·m²·s | N²·s] and ``peak_torque`` [N·m | N], each one value a joint.
    """
    window = (start, float(result.t[-1]))
    values = chatter.tick_summary(*chatter.window_ticks(result, window))
    return {name: [float(x) for x in v] for name, v in values.items()}


def timing(rec: Record, signal: str = "continuous") -> tuple[str, float]:
    """(name, value): the kicked joint's recovery time, or the settling time [s] (inf: never).

    Recovery: until |q̃_j| stays below :data:`RECOVERY_TOLERANCE` after the kick; settling:
    until the Cartesian error stays below :data:`SETTLING_TOLERANCE` (:mod:`scara_pin.sim.metrics`).
    """
    kick = rec.scenario.kick
    if kick is not None:
        value = recovery_time(rec.result, kick.joint, start=kick.time, tolerance=RECOVERY_TOLERANCE, signal=signal)
        return "recovery_time_1e-4_s", value
    return "settling_time_1e-5_m_s", settling_time(rec.result, SETTLING_TOLERANCE, signal=signal)


def _worst(values: list[float]) -> str:
    """The largest value and its joint, ``41 (j2)``; ``0`` when every joint's is 0."""
    j = int(np.argmax(values))
    return "0" if values[j] == 0 else f"{values[j]:.2g} (j{j + 1})"


def _seconds(value: float) -> str:
    return "never" if value == np.inf else f"{value:.2g}"


def render_controllers_table(records: Sequence[Record], variants: Sequence[str] | None = None) -> str:
    """Every controller on every setup (module docstring); ``variants`` keeps only those.

    Columns: the experiment's headline metric between the ticks and at the ticks, the settling
    time to 1e-5 m (the recovery time to 1e-4 after a kick) between the ticks, and over the
    steady state the torque increment's sign-change rate, the fraction of the torque's power
    above 100 Hz, its total variation, the effort ∫τ² and the peak |τ|, each the worst joint's.
    """
    head = (
        "| experiment | variant | controller | metric | between the ticks | at the ticks | settling / recovery [s] "
        "| sign changes | power > 100 Hz | TV [N·m \\| N] | ∫τ² [N²·m²·s] | peak τ [N·m \\| N] |"
    )
    lines = [head, "|" + "---|" * 12]
    for rec in records:
        sc = rec.scenario
        if variants is not None and sc.variant not in variants:
            continue
        metric = HEADLINE[sc.experiment]
        ch = chattering(rec.result)
        lines.append(
            f"| {sc.experiment} | {sc.variant} | {sc.controller} | {metric} | {_fmt(rec.scores[metric])} | "
            f"{_fmt(rec.tick_scores.get(metric))} | {_seconds(timing(rec)[1])} | {_worst(ch['sign_change_rate'])} | "
            f"{_worst(ch['power_above_100_hz'])} | {_worst(ch['total_variation'])} | {_worst(ch['effort'])} | "
            f"{_worst(ch['peak_torque'])} |"
        )
    return "\n".join(lines) + "\n"


__all__ = [
    "CHATTER_START",
    "HEADLINE",
    "README_VARIANTS",
    "RECOVERY_TOLERANCE",
    "SETTLING_TOLERANCE",
    "Record",
    "chattering",
    "paper_column",
    "render_controllers_table",
    "render_table",
    "table_rows",
    "timing",
]
