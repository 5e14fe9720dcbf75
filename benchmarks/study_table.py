"""The README's 10,000-plant table from a finished robustness study, and its ATSM tail checked on ``simulate``.

Run ``.venv/bin/python benchmarks/study_table.py study-10k [--nudge 1e-14]`` on the output of
``scara-pin robustness --runs 10000 --spread 0.35 --payload 0:0.5 --controllers
ctc,tsm,itsm,atsm --out study-10k``.

Prints, from the study's Parquet chunks:

1. per controller, the stationary error (the largest ‖x − x_ref‖ over 0.5–3 s between the
   ticks) at the median, 90th and 99th percentiles (``numpy.quantile``, linear) and its worst,
   and the median of the worst joint's torque total variation from 0.5 s [N·m];
2. the ATSM's tail: how many plants end above 1 mm, their mean ZZ2R and MX3R fractions and
   payload;
3. the worst ATSM plant run again alone on ``simulate`` (Pinocchio) as
   :func:`~scara_pin.study.robustness.rerun` does, then with its start moved outward by
   ``--nudge`` [m] (the scenario's ``start_offset``): how far a change in the last bits of the
   start moves that row.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from scara_pin.model.scara import load_scara
from scara_pin.sim.actuators import TorqueLimit
from scara_pin.study.robustness import load_results, load_settings, rerun
from scara_pin.study.robustness.runs import base_scenario, measurement_noise, run_plant, score
from scara_pin.study.scenarios import make_controller, run_scenario, with_changes

LABELS = {"CTC": "CTC", "TSM": "TSM (the paper's, explicit)", "ITSM": "ITSM (implicit)", "ATSM": "ATSM (adaptive)"}
TAIL = 1e-3  # [m]


def metres(x: float) -> str:
    """3 significant digits, as the README writes them (1.38e-4 m)."""
    return f"{x:.2e}".replace("e-0", "e-") + " m"


def newton_metres(x: float) -> str:
    """A torque variation [N·m]: 3 significant digits with thousands separators, one decimal below 100."""
    return f"{float(f'{x:.3g}'):,.0f}" if x >= 100 else f"{x:.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="the study's output directory")
    parser.add_argument("--nudge", type=float, default=1e-14, help="outward move of the start [m] [1e-14]")
    args = parser.parse_args()
    table = load_results(args.out).to_pydict()
    controller = np.array(table["controller"])
    error = np.array(table["stationary_error_m"], float)
    variation = np.array(table["total_variation"], float)
    print("| law | stationary error, median | 90 % | 99 % | worst | torque TV, median [N·m] |")
    print("|---|---|---|---|---|---|")
    for name in dict.fromkeys(table["controller"]):
        e, v = error[controller == name], variation[controller == name]
        q = np.quantile(e, [0.5, 0.9, 0.99])
        cells = [LABELS.get(name, name), *map(metres, q), metres(e.max()), newton_metres(float(np.median(v)))]
        print("| " + " | ".join(cells) + " |")
    atsm = controller == "ATSM"
    if not atsm.any():
        return
    tail = atsm & (error > TAIL)
    means = {k: float(np.mean(np.array(table[k])[tail])) for k in ("frac_ZZ2R", "frac_MX3R", "payload_kg")}
    zz2, mx3, mass = means["frac_ZZ2R"], means["frac_MX3R"], means["payload_kg"]
    print(f"\nATSM above {TAIL:g} m: {tail.sum()} of {atsm.sum()} plants, up to {error[atsm].max():.3g} m; "
          f"mean ZZ2R {zz2:+.1%}, MX3R {mx3:+.1%}, payload {mass:.3f} kg")  # fmt: skip
    run = int(np.array(table["run"])[atsm][np.argmax(error[atsm])])
    settings = load_settings(args.out)
    scenario = with_changes(base_scenario(settings), controller="ATSM")
    alone = score(scenario, rerun(args.out, run, "ATSM"))["stationary_error_m"]
    nominal = load_scara()
    plant = run_plant(settings, run, nominal).robot
    nudged = with_changes(scenario, start_offset=scenario.start_offset + args.nudge)
    limit = TorqueLimit.MODEL if settings.saturate else None  # the rest as rerun has it
    ctrl = make_controller(nominal, nudged, plant)
    noise = measurement_noise(settings, run)
    moved = run_scenario(nudged, nominal, controller=ctrl, plant=plant, noise=noise, torque_limit=limit)
    shifted = score(nudged, moved)["stationary_error_m"]
    print(f"worst ATSM plant, run {run}: batched {error[atsm].max():.3g} m; simulate {alone:.3g} m; "
          f"simulate with the start {args.nudge:g} m outward {shifted:.3g} m")  # fmt: skip


if __name__ == "__main__":
    main()
