"""A single run of every registered law against CTC's, in one process (issue 21, item 5).

Run ``.venv/bin/python benchmarks/bench_laws.py`` (``--quick`` for one repetition; ``make bench``
runs it). Each law of the catalogue runs the paper's circle for ``--duration`` seconds (3 s by
default, ``run_scenario``'s default output: the plant between the ticks) on ±35 % plants (the
scenarios "uncertainty/main", +35 %, and "uncertainty/-35%") and on the nominal one, interleaved with CTC on the same
setup (CTC, law, CTC, law, …); the printed figure is the median over the repetitions of the
law's wall time divided by CTC's, so that a burst of load on a shared machine moves one
repetition, not the figure. Target: every law ≤ 3× CTC. The first run of each law is a
warm-up (numba loads, or compiles, the law's code) and is not timed. Not part of the test
suite: tests never assert timings.
"""

from __future__ import annotations

import argparse
import datetime
import os
import statistics
import time

import scara_pin as sp
import scara_pin.study  # noqa: F401  (registers the study's variants, "TSM-printed")
from scara_pin.control import catalogue, registry
from scara_pin.study.scenarios import MINUS_35, PLUS_35, Scenario, run_scenario

TARGET = 3.0


def _seconds(scenario: Scenario, nominal: sp.Robot, name: str) -> float:
    controller = registry.build(name, nominal, dt=scenario.dt)
    start = time.perf_counter()
    run_scenario(scenario, nominal, controller=controller)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time a run [s] [3]")
    parser.add_argument("--repeat", type=int, default=3, help="interleaved repetitions [3]")
    parser.add_argument("--quick", action="store_true", help="one repetition")
    args = parser.parse_args()
    repeat = 1 if args.quick else args.repeat
    nominal = sp.load_scara()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# bench_laws {datetime.date.today()} load {load:.2f}, {args.duration:g} s runs, median of {repeat}")
    setups = {
        "nominal": Scenario(experiment="circle", controller="CTC", duration=args.duration),
        "+35 %": Scenario(experiment="uncertainty", controller="CTC", duration=args.duration, plant_fractions=PLUS_35),
        "-35 %": Scenario(
            experiment="uncertainty", variant="-35%", controller="CTC", duration=args.duration, plant_fractions=MINUS_35
        ),
    }
    worst = 0.0
    for label, scenario in setups.items():
        _seconds(scenario, nominal, "CTC")
        base = None
        for name in catalogue():
            _seconds(scenario, nominal, name)  # the warm-up: numba's cache loaded, or the law compiled
            ratios, ctc = [], []
            for _ in range(repeat):
                c = _seconds(scenario, nominal, "CTC")
                law = _seconds(scenario, nominal, name)
                ratios.append(law / c)
                ctc.append(c)
            ratio = statistics.median(ratios)
            base = statistics.median(ctc)
            worst = max(worst, ratio)
            verdict = "PASS" if ratio <= TARGET else "above"
            print(f"{label:8s} {name:12s} {ratio:5.2f}x CTC ({ratio * base:6.3f} s against {base:6.3f} s)  {verdict}")
    print(f"worst ratio {worst:.2f} (target <= {TARGET:g}: {'PASS' if worst <= TARGET else 'MISSED'})")


if __name__ == "__main__":
    main()
