"""Every law of the catalogue on the paper's circle at T = 1 ms: between and at the ticks, chatter, T*.

Run ``.venv/bin/python benchmarks/sliding_laws.py`` (about 2 min on one core): for each law with
its default gains, the paper's circle for 3 s (``run_scenario``: the plant between the ticks at
10 kHz) on four plants, the nominal one, the ±35 % plants of the scenarios "uncertainty/main"
and "uncertainty/-35%", and the nominal plant with a 0.5 kg payload at the tool; over the
stationary window 0.5–3 s it prints

* the largest tool error between the ticks and at the ticks [m];
* flips: the rate of sign changes of the torque's tick-to-tick increments, the worst joint
  (:func:`scara_pin.sim.chatter.increment_sign_change_rate`, |Δτ| ≥ 0.01 N·m);
* TV: the torque's total variation, the worst joint [N·m | N];

and, on the nominal plant, T*: the largest period at which the law's sampled loop, linearised
at the hold, is stable (:func:`scara_pin.study.sampled_loop.stability_limit`, 0.05–5 ms), or
why the law has no linearisation. ``--figure PATH`` also draws the tool error between the ticks
on the nominal and the −35 % circle, one line a law (written to a temporary name, then renamed).
The table is quoted in docs/sliding_laws.md; a law that diverges or leaves its joint limits says so
in its row.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import time

import numpy as np

import scara_pin as sp
import scara_pin.study  # noqa: F401  (registers TSM-printed)
from scara_pin._io import write_with
from scara_pin.control import build, catalogue
from scara_pin.exceptions import InvalidInputError, ScaraPinError
from scara_pin.model.parameters import Payload
from scara_pin.sim.chatter import increment_sign_change_rate, torque_total_variation
from scara_pin.sim.metrics import STATIONARY_WINDOW, stationary_error
from scara_pin.sim.plants import scara_plant
from scara_pin.study.sampled_loop import linearised_law, stability_limit
from scara_pin.study.scenarios import MINUS_35, PLUS_35, Scenario, run_scenario

#: The issue's catalogue, in the order of the docs (baselines, the paper's laws, the field's).
ORDER = (
    "CTC", "CTC-I", "DOB-CTC", "TSM", "ITSM", "ITSM-tuned", "ATSM", "ITSM-I", "SMC", "SMC-implicit", "SMC-BL",
    "STA", "STA-implicit", "NFTSM", "NFTSM-implicit", "ISMC", "ISMC-implicit", "GAO",
)  # fmt: skip


def setups(nominal: sp.Robot) -> dict[str, tuple[Scenario, sp.Robot | None]]:
    """The four plants of the table: (scenario, plant or None for the scenario's own)."""
    payload = scara_plant(nominal, payload=Payload(mass=0.5))
    return {
        "nominal": (Scenario(experiment="circle", controller="CTC"), None),
        "+35 %": (Scenario(experiment="uncertainty", controller="CTC", plant_fractions=PLUS_35), None),
        "−35 %": (
            Scenario(experiment="uncertainty", variant="-35%", controller="CTC", plant_fractions=MINUS_35),
            None,
        ),
        "payload 0.5 kg": (Scenario(experiment="circle", controller="CTC"), payload),
    }  # fmt: skip


def measure(nominal: sp.Robot, name: str, scenario: Scenario, plant: sp.Robot | None) -> tuple[dict, object]:
    """The row's four numbers (or the error that stopped the run) and the result."""
    try:
        result = run_scenario(scenario, nominal, controller=build(name, nominal, dt=scenario.dt), plant=plant)
    except ScaraPinError as exc:
        return {"error": type(exc).__name__}, None
    w = STATIONARY_WINDOW
    return {
        "between": stationary_error(result, w),
        "ticks": stationary_error(result, w, signal="ticks"),
        "flips": float(increment_sign_change_rate(result, window=w).max()),
        "tv": float(torque_total_variation(result, window=w).max()),
    }, result


def period(nominal: sp.Robot, name: str) -> str:
    """T* [ms] of the linearised loop at the hold, or why there is none."""
    try:
        law, how = linearised_law(build(name, nominal), nominal)
    except InvalidInputError as exc:  # CTC-I: the integral is state its linearisation refuses
        return f"none: {exc.expected}"
    if law is None:
        return f"none: {how}"
    limit = stability_limit(lambda robot, dt: build(name, robot, dt=dt), nominal)
    if limit.period == 0:
        return "0 (unstable at 0.05 ms)"
    return f"{1e3 * limit.period:.3g}" + ("" if limit.bounded else " (≥, stable to 5 ms)")


def cell(row: dict) -> str:
    if "error" in row:
        return f"stopped: {row['error']}"
    return f"{row['between']:.1e} / {row['ticks']:.1e}, {row['flips']:.3f}, {row['tv']:.2g}"


def figure(path: str, traces: dict[str, dict[str, object]]) -> None:
    """Tool error between the ticks on the nominal and −35 % circle, one line a law (log scale)."""
    import matplotlib  # noqa: PLC0415  (optional: only for --figure)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    groups = (("CTC", "CTC-I", "DOB-CTC", "TSM", "ITSM", "ITSM-tuned", "ATSM"),
              ("ITSM-I", "SMC", "SMC-implicit", "SMC-BL", "GAO"),
              ("STA", "STA-implicit", "NFTSM", "NFTSM-implicit", "ISMC", "ISMC-implicit"))  # fmt: skip
    fig, axes = plt.subplots(2, 3, figsize=(15, 7.5), sharex=True, sharey=True, constrained_layout=True)
    for r, plant in enumerate(("nominal", "−35 %")):
        for c, group in enumerate(groups):
            ax = axes[r, c]
            for name in group:
                result = traces[plant].get(name)
                if result is None:
                    continue
                fine = result.fine
                ax.semilogy(fine.t, np.maximum(fine.task_error, 1e-16), lw=0.6, label=name)
            ax.set_title(f"{plant} plant")
            ax.axvspan(0.5, 3.0, color="0.93", zorder=0)
            ax.grid(True, which="major", lw=0.3)
            if r == 1:
                ax.set_xlabel("t [s]")
            if c == 0:
                ax.set_ylabel("tool error between the ticks [m]")
            ax.legend(fontsize=7, loc="upper right", ncol=2)
    fig.suptitle("The paper's circle at T = 1 ms, default gains (shaded: the stationary window)")
    write_with(path, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laws", default=",".join(ORDER), help="comma-separated names [the catalogue above]")
    parser.add_argument("--figure", default=None, help="also write the figure here (PNG)")
    parser.add_argument("--no-period", action="store_true", help="skip T* (the linearised loop's scan)")
    args = parser.parse_args()
    names = [n.strip() for n in args.laws.split(",") if n.strip()]
    unknown = [n for n in names if n not in catalogue()]
    if unknown:
        parser.error(f"--laws: unknown {unknown}; known {list(catalogue())}")
    nominal = sp.load_scara()
    plants = setups(nominal)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    start = time.perf_counter()
    print(f"# benchmarks/sliding_laws.py, {datetime.date.today()}, scara-pin {sp.__version__}, load {load:.2f}")
    print("# each cell: stationary error between / at the ticks [m], flip rate, TV [N·m] (0.5–3 s)")
    print()
    print("| law | " + " | ".join(plants) + " | T* [ms] |")
    print("|---|" + "---|" * (len(plants) + 1))
    traces: dict[str, dict[str, object]] = {label: {} for label in plants}
    for name in names:
        cells = []
        for label, (scenario, plant) in plants.items():
            row, result = measure(nominal, name, scenario, plant)
            cells.append(cell(row))
            if label in ("nominal", "−35 %") and result is not None:
                traces[label][name] = result
        t_star = "—" if args.no_period else period(nominal, name)
        print(f"| {name} | " + " | ".join(cells) + f" | {t_star} |", flush=True)
    print(f"\n# {time.perf_counter() - start:.0f} s")
    if args.figure:
        figure(args.figure, traces)
        print(f"# figure: {args.figure}")


if __name__ == "__main__":
    main()
