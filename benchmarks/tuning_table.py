"""The fair tuning's records as one table: each law's winner, its training numbers, its constraints.

Run ``.venv/bin/python benchmarks/tuning_table.py DIR`` on the directory that
``scara-pin tune --all --out DIR`` wrote (docs/tuning.md quotes it). For each law: whether a
trial met every constraint, the winner's 99th-percentile stationary error between the ticks on
the circle and the polyline [m], its flip rate and TV ratio to the paper's CTC on each path (the
99th percentiles), its peak torque as a fraction of the drives' limits, the tuned values, and the
tuning's wall time.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from scara_pin.study.fair_tuning import training_set


def _fmt(value: object) -> str:
    if isinstance(value, list):
        return "(" + ", ".join(f"{v:.3g}" for v in value) + ")"
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="the records' directory (scara-pin tune --out)")
    args = parser.parse_args()
    records = sorted(args.directory.glob("*.json"))
    if not records:
        parser.error(f"no *.json records in {args.directory}")
    print("| law | feasible | p99 error circle / polyline [m] | p99 flips circle / polyline | "
          "p99 TV / CTC's, circle / polyline | peak / limit | tuned | time [s] |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    first = json.loads(records[0].read_text())
    # the TV baseline: the paper's CTC on the same training plants (rebuilt from the budget, ~5 s)
    baseline = training_set(plants=first["budget"]["plants"], seed=first["seed"]).ctc_tv
    for path in records:
        r = json.loads(path.read_text())
        best = min(r["trials"], key=lambda t: (t["penalty"], t["objective"]))
        p = best.get("paths")
        if p is None:
            print(f"| {r['name']} | no trial ran | | | | | | {r['seconds']:.0f} |")
            continue
        c, y = p["circle"], p["polyline"]
        ratio = f"{c['tv'] / baseline['circle']:.2f} / {y['tv'] / baseline['polyline']:.2f}"
        tuned = ", ".join(f"{k} = {_fmt(v)}" for k, v in r["overrides"].items())
        print(
            f"| {r['name']} | {'yes' if r['feasible'] else 'no'} | {c['error']:.2e} / {y['error']:.2e} | "
            f"{c['flips']:.4f} / {y['flips']:.4f} | {ratio} | {max(c['peak'], y['peak']):.2f} | {tuned} | "
            f"{r['seconds']:.0f} |"
        )


if __name__ == "__main__":
    main()
