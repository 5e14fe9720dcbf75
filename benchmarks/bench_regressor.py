"""Regressor evaluation: the paper's closed form against the Pinocchio-based regressors.

Run ``.venv/bin/python benchmarks/bench_regressor.py``. Every time is reported as a ratio to
``pin.rnea`` on the SCARA measured in the same process (machines differ; ratios travel better),
plus the absolute baseline. Each figure is the best of several repeats of many calls on one
seeded random state. Not part of the test suite: tests never assert timings.
"""

from __future__ import annotations

import argparse
import timeit
import unicodedata

import numpy as np
import pinocchio as pin

from scara_pin import load_scara
from scara_pin.model import dynamics as dy
from scara_pin.model import reduction as bp
from scara_pin.model import regressor as rg
from scara_pin.model import scara_regressor as sr
from scara_pin.study import eq15


def best_time(func, number: int, repeat: int = 7) -> float:
    """Best mean time of one call over ``repeat`` runs of ``number`` calls [s]."""
    return min(timeit.repeat(func, number=number, repeat=repeat)) / number


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=2000, help="calls per repeat of the fast functions")
    args = parser.parse_args(argv)
    n = args.number

    robot = load_scara()
    model, data = robot.model, robot.data
    q, v, v_ref, a_ref = bp.random_sample(robot, np.random.default_rng(0))
    lists = (q.tolist(), v.tolist(), v_ref.tolist(), a_ref.tolist())
    base = bp.base_parameters(robot).expressed_in(sr.scara_grouping(robot), sr.COLUMNS)

    cases = [
        ("pin.rnea (baseline)", lambda: pin.rnea(model, data, q, v, a_ref), n),
        (
            "reference_torque: M q̈r + C q̇r + G (crba, Coriolis, gravity)",
            lambda: dy.reference_torque(model, data, q, v, v_ref, a_ref),
            n,
        ),
        ("sr.regressor (closed form, numpy)", lambda: sr.regressor(q, v, v_ref, a_ref), n),
        ("sr.regressor.unchecked (lists, no checks)", lambda: sr.regressor.unchecked(*lists), n),
        ("eq15.regressor_as_printed", lambda: eq15.regressor_as_printed(q, v, v_ref, a_ref), n),
        ("pin.computeJointTorqueRegressor", lambda: pin.computeJointTorqueRegressor(model, data, q, v, a_ref), n),
        ("torque_regressor (+ armature columns)", lambda: rg.torque_regressor(robot, q, v, a_ref), n),
        ("slotine_li_regressor, recursive", lambda: rg.slotine_li_regressor(robot, q, v, v_ref, a_ref), n // 10),
        (
            "slotine_li_regressor, recursive → base (11 columns)",
            lambda: base.regressor(rg.slotine_li_regressor(robot, q, v, v_ref, a_ref)),
            n // 10,
        ),
        (
            "slotine_li_regressor, linearity",
            lambda: rg.slotine_li_regressor(robot, q, v, v_ref, a_ref, method="linearity"),
            n // 100,
        ),
    ]
    times = [(name, best_time(f, max(number, 10))) for name, f, number in cases]
    baseline = times[0][1]
    width = max(_width(name) for name, _ in times)
    print(f"SCARA, one state; baseline pin.rnea = {baseline * 1e6:.2f} µs per call")
    print(f"{'function'.ljust(width)}  {'µs/call':>9}  {'× rnea':>8}")
    for name, t in times:
        print(f"{name + ' ' * (width - _width(name))}  {t * 1e6:9.2f}  {t / baseline:8.1f}")
    closed = dict(times)["sr.regressor (closed form, numpy)"]
    pinoc = dict(times)["slotine_li_regressor, recursive → base (11 columns)"]
    print(f"\nPinocchio-based base regressor / closed form = {pinoc / closed:.1f}")
    return 0


def _width(text: str) -> int:
    return sum(not unicodedata.combining(ch) for ch in text)


if __name__ == "__main__":
    raise SystemExit(main())
