"""Batched CTC throughput: plant-ticks per second, and the ratio to single-run ``simulate``.

Run ``.venv/bin/python benchmarks/bench_batched.py`` (``--quick``: fewer repetitions). A
plant-tick is 1 ms of control of one plant: the law, 2 RK4 substeps, the Hermite dense output
at 10 points and the on-the-fly metrics (transient and stationary windows, between and at the
ticks). The plants are the paper's circle with every base parameter drawn within ±35 % of
nominal (frictionless, as the paper's) and, separately, with the "real" SCARA's friction.

Subjects, each timed in this process, median over interleaved repetitions:

* ``simulate`` (Pinocchio, the default ``output_rate="auto"``) plus the two metrics on
  ``result.fine``: one plant at a time;
* ``simulate_batch(engine="numpy")`` at B plants;
* ``simulate_batch(engine="numba")`` at B plants (numba's threads: all cores unless
  ``NUMBA_NUM_THREADS`` says otherwise); its compilation or cache load, once, is printed apart;
* the paper's explicit TSM (ρ = 0.045, the closed-form regressor) on both engines, paper
  plants (the issue's target for it: ≥ 500,000);
* the study's adaptive TSM (``make_controller``'s ATSM, its defaults) on both engines, paper
  plants, with its ratio to ``simulate`` of the same controller (target ≥ 500,000), and its
  agreement with ``simulate`` (trajectories and the final estimate θ̂).
* the implicit TSM, the study's "ITSM" and "ITSM-tuned" (``make_controller``), on both engines,
  paper plants, beside one ``simulate`` of it (the numpy engine solves the step plant by plant
  with the single-run solver: timed on ``--implicit-batch`` plants, one run; the issue's target
  for the batched law: ≥ 500,000 plant-ticks/s), and its agreement with ``simulate``.

The issue's target: batched CTC ≥ 2,000,000 plant-ticks/s on 2 cores. The machine is shared
with other jobs; the load average is printed beside the figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import os
import platform
import statistics
import time

import numpy as np

from scara_pin.batch.simulate import BatchPlants, simulate_batch
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.references import JointReference, TabulatedReference
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.model.friction import REAL_COULOMB, REAL_VISCOUS
from scara_pin.model.parameters import Payload
from scara_pin.model.scara import load_real_scara, load_scara
from scara_pin.model.scara_regressor import regressor, theta
from scara_pin.sim import metrics, random_plants, scara_plant, simulate
from scara_pin.study.scenarios import initial_state, make_controller, paper_scenarios

TARGET = 2_000_000
TSM_TARGET = 500_000
ATSM_TARGET = 500_000
WINDOWS = {"transient": (0.0, 0.25), "stationary": (0.5, 3.0)}


def agreement(nominal, ctrl, table, q0, v0, duration: float, windows: dict) -> None:
    """Print the largest differences from ``simulate`` over four plants: three ±35 % draws, the real SCARA + 0.5 kg."""
    plants = [p for _, p in random_plants(nominal, 3, seed=7)]
    plants.append(scara_plant(load_real_scara(), payload=Payload(mass=0.5, offset=(0.0, 0.0, -0.05))))
    batch = BatchPlants.from_robots(plants)
    options = dict(duration=duration, nominal=nominal, q0=q0, v0=v0, windows=windows)
    slow = simulate_batch(batch, ctrl, table, record=True, **options)
    fast = simulate_batch(batch, ctrl, table, engine="numba", **options)
    dq = dq_final = dm = dm_fast = dth = 0.0
    for i, plant in enumerate(plants):
        run = simulate(plant, ctrl, table, duration=duration, q0=q0, v0=v0)
        dq = max(dq, np.abs(slow.q_ticks[:, i] - run.q).max())
        dq_final = max(dq_final, np.abs(fast.q_final[i] - run.q[-1]).max())
        if fast.theta_hat is not None:  # an adaptive law: θ̂ of both engines against the controller's
            hat = ctrl.theta_hat
            dth = max(dth, np.abs(slow.theta_hat[i] - hat).max(), np.abs(fast.theta_hat[i] - hat).max())
        for name, w in windows.items():
            for res, signal in ((run.fine, "continuous"), (run, "ticks")):
                value = metrics.stationary_error(res, w, signal=signal)
                got = slow.continuous if signal == "continuous" else slow.ticks
                got_fast = fast.continuous if signal == "continuous" else fast.ticks
                dm = max(dm, abs(got[name][i] - value))
                dm_fast = max(dm_fast, abs(got_fast[name][i] - value))
    print(
        f"  agreement with simulate, {ctrl.name}, 4 plants, {duration:g} s: numpy engine |Δq| ≤ {dq:.1e} rad at "
        f"every tick, metrics |Δ| ≤ {dm:.1e} m; numba engine |Δq(end)| ≤ {dq_final:.1e} rad, metrics ≤ {dm_fast:.1e} m"
        + ("" if slow.theta_hat is None else f"; final θ̂ of both engines |Δ| ≤ {dth:.1e}")
    )


def implicit_rows(nominal, scenario, table, q0, v0, args, th, windows: dict, repeat: int) -> None:
    """Print the implicit TSM's rows: agreement with simulate, then plant-ticks/s on both engines."""
    ticks = round(args.duration / 1e-3)
    for name in ("ITSM", "ITSM-tuned"):
        ctrl = make_controller(nominal, dataclasses.replace(scenario, controller=name))
        agreement(nominal, ctrl, table, q0, v0, args.duration, windows)
        options = dict(duration=args.duration, nominal=nominal, q0=q0, v0=v0, windows=windows)
        start = time.perf_counter()
        r = simulate(nominal.copy(name="plant"), ctrl, table, duration=args.duration, q0=q0, v0=v0)
        for w in windows.values():
            metrics.stationary_error(r.fine, w)
        single = ticks / (time.perf_counter() - start)
        small = BatchPlants.from_arrays(th[: args.implicit_batch])
        start = time.perf_counter()
        simulate_batch(small, ctrl, table, **options)
        slow = small.size * ticks / (time.perf_counter() - start)
        paper = BatchPlants.from_arrays(th)
        rates = []
        for _ in range(repeat):
            start = time.perf_counter()
            out = simulate_batch(paper, ctrl, table, engine="numba", **options)
            rates.append(paper.size * ticks / (time.perf_counter() - start))
        fast = statistics.median(rates)
        verdict = "PASS" if fast >= TSM_TARGET else "MISS"
        print(
            f"  {name} (implicit), paper plants: simulate {single:9,.0f}; numpy engine (B = {small.size}, one run) "
            f"{slow:9,.0f} ({slow / single:4.1f}×); numba engine {fast:12,.0f} plant-ticks/s "
            f"({fast / single:6.1f}× simulate), {int(out.diverged.sum())} of {paper.size} diverged; "
            f"target ≥ {TSM_TARGET:,}: {verdict}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 repetitions instead of 5")
    parser.add_argument("--batch", type=int, default=1000, help="B, plants a batch (default 1000)")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time a run [s] (default 1)")
    parser.add_argument("--implicit-batch", type=int, default=8, help="B of the ITSM numpy-engine row (default 8)")
    args = parser.parse_args()
    repeat = 3 if args.quick else 5
    nominal = load_scara()
    scenario = {s.name: s for s in paper_scenarios()}["circle/main/CTC"]  # its path and offset start
    ref = JointReference(robot=nominal, path=scenario.path, elbow=scenario.elbow)
    table = TabulatedReference(ref, args.duration, 1e-3)
    q0, v0 = initial_state(nominal, scenario, ref)
    ctrl = ComputedTorqueController(nominal)
    ticks = round(args.duration / 1e-3)
    windows = {k: (a, min(b, args.duration)) for k, (a, b) in WINDOWS.items() if a <= args.duration}
    rng = np.random.default_rng(0)
    th = theta(nominal.parameters) * (1.0 + rng.uniform(-0.35, 0.35, (args.batch, 11)))
    plants = {
        "paper (frictionless)": BatchPlants.from_arrays(th),
        "real friction": BatchPlants.from_arrays(
            th, np.tile(REAL_VISCOUS, (args.batch, 1)), np.tile(REAL_COULOMB, (args.batch, 1))
        ),
    }
    single = nominal.copy(name="plant")

    def run_single() -> float:
        start = time.perf_counter()
        r = simulate(single, ctrl, table, duration=args.duration, q0=q0, v0=v0)
        for w in windows.values():
            metrics.stationary_error(r.fine, w)
        return ticks / (time.perf_counter() - start)

    def run_batch(batch: BatchPlants, engine: str) -> float:
        start = time.perf_counter()
        out = simulate_batch(batch, ctrl, table, duration=args.duration, nominal=nominal, q0=q0, v0=v0,
                             windows=windows, engine=engine)  # fmt: skip
        assert not out.diverged.any()
        return batch.size * ticks / (time.perf_counter() - start)

    start = time.perf_counter()
    small = BatchPlants.from_arrays(th[:2])
    simulate_batch(small, ctrl, table, duration=0.01, nominal=nominal, q0=q0, v0=v0,
                   windows={"all": (0.0, 0.01)}, engine="numba")  # fmt: skip
    warm = time.perf_counter() - start
    print(f"bench_batched: {datetime.date.today()}, {platform.machine()} {platform.processor() or ''}".rstrip())
    print(f"  {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}, numba threads "
          f"{os.environ.get('NUMBA_NUM_THREADS', 'all')}; B = {args.batch}, {args.duration:g} s a run, "
          f"median of {repeat}")  # fmt: skip
    print(f"  numba compilation or cache load, once a process: {warm:.1f} s")
    agreement(nominal, ctrl, table, q0, v0, args.duration, windows)
    for label, batch in plants.items():
        rates = {"simulate": [], "numpy": [], "numba": []}
        for _ in range(repeat):
            rates["simulate"].append(run_single())
            rates["numpy"].append(run_batch(batch, "numpy"))
            rates["numba"].append(run_batch(batch, "numba"))
        med = {k: statistics.median(v) for k, v in rates.items()}
        print(f"  {label}:")
        print(f"    simulate (one plant, Pinocchio)  {med['simulate']:12,.0f} plant-ticks/s")
        for engine in ("numpy", "numba"):
            ratio = med[engine] / med["simulate"]
            print(
                f"    simulate_batch engine={engine:6s}   {med[engine]:12,.0f} plant-ticks/s  ({ratio:5.1f}× simulate)"
            )
        verdict = "PASS" if med["numba"] >= TARGET else "MISS"
        print(f"    target ≥ {TARGET:,} plant-ticks/s on 2 cores (numba): {verdict}")
    tsm = TerminalSlidingController(nominal, regressor=regressor, theta0=theta(nominal.parameters))
    paper = plants["paper (frictionless)"]
    for engine in ("numpy", "numba"):
        rates = []
        for _ in range(repeat):
            start = time.perf_counter()
            simulate_batch(paper, tsm, table, duration=args.duration, nominal=nominal, q0=q0, v0=v0,
                           windows=windows, engine=engine)  # fmt: skip
            rates.append(paper.size * ticks / (time.perf_counter() - start))
        rate = statistics.median(rates)
        verdict = "PASS" if rate >= TSM_TARGET else "MISS"
        print(
            f"  paper TSM (explicit), engine={engine}: {rate:12,.0f} plant-ticks/s; target ≥ {TSM_TARGET:,}: {verdict}"
        )
    atsm = make_controller(nominal, dataclasses.replace(scenario, controller="ATSM"))
    agreement(nominal, atsm, table, q0, v0, args.duration, windows)
    rates = {"simulate": [], "numpy": [], "numba": [], "tsm": []}
    for _ in range(repeat):
        start = time.perf_counter()  # the paper TSM beside it, interleaved: the adaptation's cost
        simulate_batch(paper, tsm, table, duration=args.duration, nominal=nominal, q0=q0, v0=v0,
                       windows=windows, engine="numba")  # fmt: skip
        rates["tsm"].append(paper.size * ticks / (time.perf_counter() - start))
        start = time.perf_counter()
        r = simulate(single, atsm, table, duration=args.duration, q0=q0, v0=v0)
        for w in windows.values():
            metrics.stationary_error(r.fine, w)
        rates["simulate"].append(ticks / (time.perf_counter() - start))
        for engine in ("numpy", "numba"):
            start = time.perf_counter()
            simulate_batch(paper, atsm, table, duration=args.duration, nominal=nominal, q0=q0, v0=v0,
                           windows=windows, engine=engine)  # fmt: skip
            rates[engine].append(paper.size * ticks / (time.perf_counter() - start))
    med = {k: statistics.median(v) for k, v in rates.items()}
    print(f"  study ATSM (adaptive), paper plants: simulate {med['simulate']:,.0f} plant-ticks/s")
    for engine in ("numpy", "numba"):
        verdict = "PASS" if med[engine] >= ATSM_TARGET else "MISS"
        print(
            f"    engine={engine:6s} {med[engine]:12,.0f} plant-ticks/s ({med[engine] / med['simulate']:5.1f}× "
            f"simulate); target ≥ {ATSM_TARGET:,}: {verdict}"
        )
    print(f"    numba ATSM / paper TSM timed beside it: {med['numba'] / med['tsm']:.2f}")
    implicit_rows(nominal, scenario, table, q0, v0, args, th, windows, repeat)


if __name__ == "__main__":
    main()
