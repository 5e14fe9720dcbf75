"""How long ``scara-pin reproduce`` takes, and where the time goes (issue 21, item 5).

Run ``.venv/bin/python benchmarks/bench_reproduce.py`` (about 6 minutes on 2 cores). It prints

1. **the phases**, in this process, one after the other, as ``--workers 0`` runs them: the 66
   scenarios, results.md and results.json, the figures, the period study (the sweep over T and
   the stability limits), the real plant (its ideal and unsaturated runs taken from the
   scenarios, as ``reproduce`` does) and their files; wall and CPU seconds of each, and the sum;
2. **end to end**, ``scara-pin reproduce --out DIR`` as a child process, ``--workers 0`` then
   ``--workers 2`` (the default): wall and CPU seconds (the child and its workers), the
   speed-up, and the load average around each, since on a shared machine the wall time moves
   with what else runs; the two output directories are compared file by file (the manifest's
   timestamps aside).

``--phases`` or ``--end-to-end`` runs one part; ``--workers N`` sets the parallel run's workers.
Numbers in docs/reproduction.md ("How long it takes").
"""

from __future__ import annotations

import argparse
import filecmp
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from scara_pin.study import real_plant, reproduction, sampling
from scara_pin.viz.paper_figures import write_figures
from scara_pin.viz.period_figure import write_period_report
from scara_pin.viz.real_plant_figure import write_real_plant_report

CLI = Path(sys.executable).with_name("scara-pin")


def _phases(out: Path) -> None:
    rows: list[tuple[str, float, float]] = []

    def phase(name, fn):
        wall, cpu = time.perf_counter(), time.process_time()
        value = fn()
        rows.append((name, time.perf_counter() - wall, time.process_time() - cpu))
        print(f"  {name}: {rows[-1][1]:.1f} s wall, {rows[-1][2]:.1f} s CPU", flush=True)
        return value

    records = phase("66 scenarios", reproduction.run_all)
    phase(
        "results.md, results.json",
        lambda: (reproduction.render_table(records), reproduction.results_json_text(records)),
    )
    phase("figures (24)", lambda: write_figures(records, out))
    study = phase("period study (30 runs, 5 limits)", sampling.period_study)
    phase("its files", lambda: write_period_report(*study, out))
    plan = real_plant.real_plant_plan(known=records)
    runs = phase(f"real plant ({len(plan.tasks)} runs of 100)", lambda: real_plant.run_real_plant(known=records))
    phase("its files", lambda: write_real_plant_report(runs, out))
    print("| phase | wall [s] | CPU [s] |\n|---|---|---|")
    for name, wall, cpu in rows:
        print(f"| {name} | {wall:.1f} | {cpu:.1f} |")
    print(f"| total | {sum(r[1] for r in rows):.1f} | {sum(r[2] for r in rows):.1f} |")


def _end_to_end(out: Path, workers: int) -> tuple[float, float]:
    before = os.getloadavg()
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    argv = [str(CLI), "reproduce", "--out", str(out), "--quiet", "--workers", str(workers)]
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - wall
    now = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (now.ru_utime - used.ru_utime) + (now.ru_stime - used.ru_stime)
    load = ", ".join(f"{a:.2f}→{b:.2f}" for a, b in zip(before, os.getloadavg()))
    print(f"  --workers {workers}: {wall:.1f} s wall, {cpu:.1f} s CPU (load 1/5/15 min {load})", flush=True)
    return wall, cpu


def main() -> None:
    """Print the measurements (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phases", action="store_true", help="only the phases, in this process")
    parser.add_argument("--end-to-end", action="store_true", help="only scara-pin reproduce, serial and parallel")
    parser.add_argument("--workers", type=int, default=2, help="the parallel run's workers [2]")
    args = parser.parse_args()
    both = not (args.phases or args.end_to_end)
    print(f"{os.cpu_count()} CPUs, Python {sys.version.split()[0]}, {time.strftime('%Y-%m-%d %H:%M')}")
    with tempfile.TemporaryDirectory() as tmp:
        if args.phases or both:
            print("## the phases, in one process")
            (Path(tmp) / "phases").mkdir()
            _phases(Path(tmp) / "phases")
        if args.end_to_end or both:
            print("## scara-pin reproduce")
            serial, spread = Path(tmp) / "serial", Path(tmp) / "spread"
            wall0, cpu0 = _end_to_end(serial, 0)
            wall2, cpu2 = _end_to_end(spread, args.workers)
            print(f"  speed-up {wall0 / wall2:.2f}, CPU ratio {cpu2 / cpu0:.2f}")
            names = sorted(p.name for p in serial.iterdir() if p.name != "manifest.json")
            _, differ, missing = filecmp.cmpfiles(serial, spread, names, shallow=False)
            same = len(names) - len(differ) - len(missing)
            print(f"  {same} of {len(names)} files identical; differ: {differ + missing}")


if __name__ == "__main__":
    main()
