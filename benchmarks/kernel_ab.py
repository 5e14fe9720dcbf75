"""The compiled engine against an earlier revision's, in one process: plant-ticks per CPU second, interleaved.

Run ``.venv/bin/python benchmarks/kernel_ab.py --base REV [--laws CTC,TSM,ITSM,ATSM]
[--batch 300] [--repeat 5] [--threads 1]`` from a git checkout.

Why: the machine is shared, and its speed moves by a third within minutes, so two benchmark
runs minutes apart cannot tell a 10 % change of the kernel. Here revision REV's ``scara_pin``
(``git archive``, with the ``urdf/`` it reads) is unpacked into a temporary directory under
another package name and imported beside the working tree's; the two run the same plants (B
draws within ±35 % of Table 1, the paper's circle, 1 s, two metric windows) on
``engine="numba"``, one after the other, ``--repeat`` times, each timed by the process's CPU
time (which the other jobs on the machine do not add to). Printed: the median of each and
their ratio. The earlier revision's kernel compiles first (a few minutes, in the temporary
directory's ``__pycache__``; ``--keep DIR`` keeps that unpacked copy and its cache for the next
comparison), the working tree's is loaded from its cache if it has one.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import io
import os
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
PACKAGE = "scara_pin"


def unpack(rev: str, where: Path) -> str:
    """Revision ``rev``'s package under ``where`` as ``scara_rev_<hash>`` (its imports renamed); its name."""
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short=10", rev], capture_output=True, text=True)
    if commit.returncode != 0:
        raise SystemExit(f"--base {rev!r}: not a revision of {REPO} ({commit.stderr.strip()})")
    name = f"scara_rev_{commit.stdout.strip()}"
    target = where / name
    if target.is_dir():
        return name
    archive = subprocess.run(["git", "-C", str(REPO), "archive", rev, PACKAGE, "urdf"], capture_output=True, check=True)
    staging = where / f".{name}.tmp"
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(staging, filter="data")
    (staging / "urdf" / "__init__.py").write_text("")
    os.replace(staging / "urdf", staging / PACKAGE / "urdf")  # the package data, as the wheel has it
    pattern = re.compile(rf"\b{PACKAGE}\b")
    for path in (staging / PACKAGE).rglob("*.py"):
        path.write_text(pattern.sub(name, path.read_text()))
    os.replace(staging / PACKAGE, target)
    staging.rmdir()
    return name


def batched_module(package: str) -> object:
    """``package``'s batched simulator: ``batch/simulate.py``, or ``sim/batched.py`` before that package existed."""
    try:
        return importlib.import_module(f"{package}.batch.simulate")
    except ModuleNotFoundError as exc:
        if exc.name != f"{package}.batch":
            raise
    return importlib.import_module(f"{package}.sim.batched")


def runner(package: str, laws: list[str], batch: int):  # noqa: ANN201 - a closure over one package's objects
    """A function law → one timed batched run [plant-ticks per CPU second] with ``package``'s engine."""

    def module(name: str) -> object:
        return importlib.import_module(f"{package}.{name}")

    nominal = module("model.scara").load_scara()
    scenarios = module("study.scenarios")
    scenario = {s.name: s for s in scenarios.paper_scenarios()}["circle/main/CTC"]
    references = module("control.references")
    reference = references.JointReference(robot=nominal, path=scenario.path, elbow=scenario.elbow)
    table = references.TabulatedReference(reference, 1.0, 1e-3)
    q0, v0 = scenarios.initial_state(nominal, scenario, reference)
    draw = np.random.default_rng(0).uniform(-0.35, 0.35, (batch, 11))
    theta = module("model.scara_regressor").theta(nominal.parameters) * (1.0 + draw)
    batched = batched_module(package)
    plants = batched.BatchPlants.from_arrays(theta)
    controllers = {
        law: scenarios.make_controller(nominal, dataclasses.replace(scenario, controller=law)) for law in laws
    }
    windows = {"transient": (0.0, 0.25), "stationary": (0.5, 1.0)}

    def run(law: str) -> float:
        start = time.process_time()
        batched.simulate_batch(plants, controllers[law], table, duration=1.0, nominal=nominal, q0=q0, v0=v0,
                               windows=windows, engine="numba")  # fmt: skip
        return batch * 1000 / (time.process_time() - start)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", required=True, help="the earlier revision (a commit, tag or branch)")
    parser.add_argument("--laws", default="CTC,TSM,ITSM,ATSM", help="[CTC,TSM,ITSM,ATSM]")
    parser.add_argument("--batch", type=int, default=300, help="plants a run [300]")
    parser.add_argument("--repeat", type=int, default=5, help="interleaved runs of each [5]")
    parser.add_argument("--threads", type=int, default=1, help="numba threads [1]")
    parser.add_argument("--keep", type=Path, help="unpack the revision here and keep it (and its kernel cache)")
    args = parser.parse_args()
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)  # before numba is imported
    laws = [law.strip() for law in args.laws.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        where = args.keep or Path(tmp)
        where.mkdir(parents=True, exist_ok=True)
        base = unpack(args.base, where)
        sys.path.insert(0, str(where))
        runs = {"base": runner(base, laws, args.batch), "working tree": runner(PACKAGE, laws, args.batch)}
        start = time.perf_counter()
        for law in laws:
            for run in runs.values():
                run(law)  # compile, or load from the cache
        print(f"kernel_ab: {args.base} ({base}) against the working tree; compilation or cache load "
              f"{time.perf_counter() - start:.0f} s; B = {args.batch}, 1 s a run, {args.threads} thread(s), "
              f"median of {args.repeat}, load average {os.getloadavg()[0]:.2f}")  # fmt: skip
        rates = {(who, law): [] for who in runs for law in laws}
        for _ in range(args.repeat):
            for law in laws:
                for who, run in runs.items():
                    rates[who, law].append(run(law))
    for law in laws:
        old, new = statistics.median(rates["base", law]), statistics.median(rates["working tree", law])
        print(f"  {law:6s} base {old:11,.0f}   working tree {new:11,.0f} plant-ticks per CPU second   "
              f"ratio {new / old:.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
