"""The robustness study end to end, and how its cost grows with runs, with duration and with workers.

Run ``.venv/bin/python benchmarks/bench_study.py`` (``make bench`` runs ``--quick``).

1. **End to end** (the issue's target: 10,000 plants × 4 controllers × 3 s circle in under
   3 minutes on 2 cores, start-up and compilation included): ``scara-pin robustness`` as a
   child process (``python -I``, from a temporary directory), wall-clock from its start to its
   exit, the report included. Two starts: *cold*, numba's kernel cache in a new empty
   directory (``NUMBA_CACHE_DIR``), so that each worker compiles the kernel (what a first run
   after an install costs), and *warm*, the cache left by the first.
2. **Growth** (ratios in this process; ``--figure PATH`` plots them): the same study through
   :func:`~scara_pin.study.robustness.run_study` on a 2-worker LocalCluster (1 worker for the
   workers' curve's first point), its wall time against the number of runs, the simulated
   duration, and the number of workers, each as the cost per plant-tick relative to the
   curve's first point. The warm cache, the default engine (numba) and chunk size (250).

The machine is shared with other jobs: the load average is printed beside the figures.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_SECONDS = 180.0
CONTROLLERS = "ctc,tsm,itsm,atsm"


def machine() -> str:
    """Date, platform, cores and load average."""
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    cpu = platform.processor() or platform.machine()
    return f"{datetime.date.today()} · {cpu} · {os.cpu_count()} cores · load {load}"


def end_to_end(runs: int, controllers: str, duration: float, workers: int, cache: str | None) -> float:
    """Wall seconds of one ``scara-pin robustness`` child process into a new directory."""
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        command = [sys.executable, "-I", "-m", "scara_pin.cli", "robustness", "--runs", str(runs), "--quiet"]
        command += ["--controllers", controllers, "--duration", str(duration), "--workers", str(workers)]
        command += ["--payload", "0:0.5", "--out", str(Path(tmp) / "study")]
        start = time.perf_counter()
        done = subprocess.run(command, cwd=tmp, env=env, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"scara-pin robustness failed ({done.returncode}):\n{done.stderr}")
    return wall


def growth(controllers: tuple[str, ...], quick: bool) -> dict[str, list[tuple[float, float]]]:
    """Per curve, (x, wall seconds) of run_study on the warm cache (module docstring)."""
    from scara_pin.study.robustness import run_study

    def timed(runs: int, duration: float, workers: int) -> float:
        with tempfile.TemporaryDirectory(prefix="bench-growth-") as tmp:
            start = time.perf_counter()
            run_study(tmp, runs=runs, duration=duration, workers=workers, controllers=controllers, payload=(0, 0.5))
            return time.perf_counter() - start

    base = 500 if quick else 1000
    sizes = [base // 2, base, 2 * base] + ([] if quick else [4 * base])
    curves = {
        "runs": [(n, timed(n, 1.0, 2)) for n in sizes],
        "duration [s]": [(d, timed(base // 2, d, 2)) for d in (0.5, 1.0, 2.0, 3.0)],
        "workers": [(w, timed(base, 1.0, w)) for w in (1, 2)],
    }
    return curves


def plant_ticks(curve: str, x: float, base: int) -> float:
    """Plant-ticks of one point of a growth curve (per controller)."""
    if curve == "runs":
        return x * 1000.0
    if curve == "duration [s]":
        return base // 2 * x * 1000.0
    return base * 1000.0


def plot(curves: dict[str, list[tuple[float, float]]], base: int, path: Path) -> None:
    """Three panels: wall time and its cost per plant-tick relative to the first point, per curve."""
    from matplotlib.figure import Figure

    from scara_pin.viz.plots import savefig

    fig = Figure(figsize=(13.0, 3.8), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, (name, points) in zip(axes, curves.items(), strict=True):
        xs = [x for x, _ in points]
        walls = [w for _, w in points]
        unit = [w / plant_ticks(name, x, base) for x, w in points]
        ax.plot(xs, walls, "o-", label="wall time [s]")
        ax.set_xlabel(name)
        ax.set_ylabel("wall time [s]")
        twin = ax.twinx()
        twin.plot(xs, [u / unit[0] for u in unit], "s--", color="tab:orange", label="cost per plant-tick (rel.)")
        twin.set_ylabel("cost per plant-tick, relative")
        twin.set_ylim(bottom=0)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].set_title("more runs (1 s, 2 workers)")
    axes[1].set_title(f"longer runs ({base // 2} plants, 2 workers)")
    axes[2].set_title(f"more workers ({base} plants, 1 s)")
    fig.suptitle(f"scara-pin robustness: cost growth · {machine()}", fontsize=9)
    savefig(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10_000, help="plants of the end-to-end study [10000]")
    parser.add_argument("--controllers", default=CONTROLLERS, help=f"the study's controllers [{CONTROLLERS}]")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time a run [s] [3]")
    parser.add_argument("--workers", type=int, default=2, help="worker processes [2]")
    parser.add_argument("--quick", action="store_true", help="smaller growth curves (both end-to-end starts still run)")
    parser.add_argument("--no-growth", action="store_true", help="skip the growth curves")
    parser.add_argument("--no-end-to-end", action="store_true", help="skip the end-to-end study")
    parser.add_argument("--figure", type=Path, help="write the growth curves' figure here (PNG)")
    args = parser.parse_args()
    print(f"robustness study end to end · {machine()}")
    label = f"{args.runs} plants × {len(args.controllers.split(','))} controllers × {args.duration:g} s"
    ticks = args.runs * len(args.controllers.split(",")) * args.duration * 1000.0
    starts = [] if args.no_end_to_end else [("cold", "new"), ("warm", None)]  # the target includes compilation
    if starts:
        end_to_end(min(args.runs, 50), args.controllers, 0.1, 1, None)  # fills the default cache
    for name, cache in starts:
        with tempfile.TemporaryDirectory(prefix="numba-cache-") as empty:
            wall = end_to_end(args.runs, args.controllers, args.duration, args.workers, empty if cache else None)
        verdict = "met" if wall < TARGET_SECONDS else "NOT met"
        print(
            f"  {label}, {args.workers} workers, {name} numba cache: {wall:.1f} s wall "
            f"({ticks / wall / 1e6:.2f} M plant-ticks/s; target < {TARGET_SECONDS:.0f} s: {verdict})"
        )
    if args.no_growth:
        return
    controllers = tuple(args.controllers.split(","))
    base = 500 if args.quick else 1000
    curves = growth(controllers, args.quick)
    for name, points in curves.items():
        unit0 = points[0][1] / plant_ticks(name, points[0][0], base)
        cells = ", ".join(
            f"{x:g}: {w:.1f} s (×{w / plant_ticks(name, x, base) / unit0:.2f} a plant-tick)" for x, w in points
        )
        print(f"  growth with {name}: {cells}")
    if args.figure is not None:
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        plot(curves, base, args.figure)
        print(f"  figure: {args.figure}")


if __name__ == "__main__":
    main()
