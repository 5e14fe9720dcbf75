"""How far the batched engine's study rows are from ``simulate``'s, row by row and in distribution.

Run ``.venv/bin/python benchmarks/engine_agreement.py [--runs 100] [--controllers ctc,tsm,itsm,atsm]``.

The same study (±35 %, payload 0–0.5 kg, the 3 s circle, no noise) on ``engine="numba"`` and on
``engine="simulate"``; for each controller and metric: the largest relative difference over the
rows, how many rows differ by more than 1e-6 relative, and the two medians and 90th percentiles.
For CTC and the chatter-free laws the rows agree to rounding. The paper's explicit TSM is
sampled into a limit cycle whose path depends on the last bits of the state (docs/batched.md):
its rows differ plant by plant, and only its distribution can be compared.
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from scara_pin.study.robustness import load_results, run_study

METRICS = ("stationary_error_m", "transient_error_m", "settling_time_s", "total_variation", "peak_torque")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100, help="plants [100]")
    parser.add_argument("--controllers", default="ctc,tsm,itsm,atsm", help="[ctc,tsm,itsm,atsm]")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s] [3]")
    args = parser.parse_args()
    controllers = tuple(args.controllers.split(","))
    rows = {}
    for engine in ("numba", "simulate"):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            run_study(out, runs=args.runs, controllers=controllers, payload=(0.0, 0.5), duration=args.duration,
                      engine=engine, workers=2)  # fmt: skip
            rows[engine] = load_results(out).to_pylist()
            print(f"engine {engine}: {time.perf_counter() - start:.1f} s")
    print(f"{args.runs} plants, ±35 %, payload 0–0.5 kg, {args.duration:g} s circle")
    print("| controller | metric | max rel. diff | rows > 1e-6 | median numba / simulate | 90 % numba / simulate |")
    print("|---|---|---|---|---|---|")
    for name in dict.fromkeys(r["controller"] for r in rows["numba"]):
        a = [r for r in rows["numba"] if r["controller"] == name]
        b = [r for r in rows["simulate"] if r["controller"] == name]
        for metric in METRICS:
            x = np.array([r[metric] for r in a], float)
            y = np.array([r[metric] for r in b], float)
            both = np.isfinite(x) & np.isfinite(y)
            rel = np.abs(x[both] - y[both]) / np.maximum(np.abs(y[both]), 1e-300)
            worst = rel.max() if rel.size else float("nan")
            med = f"{np.median(x[both]):.3g} / {np.median(y[both]):.3g}" if both.any() else "—"
            p90 = f"{np.quantile(x[both], 0.9):.3g} / {np.quantile(y[both], 0.9):.3g}" if both.any() else "—"
            mismatch = int((rel > 1e-6).sum()) + int((np.isfinite(x) != np.isfinite(y)).sum())
            print(f"| {name} | {metric} | {worst:.1e} | {mismatch} / {len(x)} | {med} | {p90} |")


if __name__ == "__main__":
    main()
