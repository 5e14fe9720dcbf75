"""Two laws on plants, payloads and paths no tuning saw: anywhere in the workspace, on both elbows.

Run ``.venv/bin/python benchmarks/heldout.py --seed S`` (``--cases N``, default 40; about 1 s a
case on one core). Case i draws, from (S, i) alone:

* a plant from the robustness study's distribution (each Table 1 parameter ±35 %, a 0–0.5 kg
  payload, the real SCARA's friction scaled 0–1: :func:`~scara_pin.study.robustness.draws.run_plant`
  with seed S, so a held-out seed is a held-out set of plants);
* a task path anywhere in the reachable workspace: a circle of radius 10–40 mm, or a polyline
  at the paper's speed with a corner of 30–120° at 1.5 s, its centre at 0.3–0.7 m from the base
  and −60° to 60° around it, on the left or the right elbow; a draw the SCARA cannot follow
  (unreachable, or beyond a joint's limits) is drawn again.

Each law (``--laws``, default DOB-CTC and CTC-I: no sliding law is recommended yet, docs/tuning.md;
each with its tuned set from :data:`scara_pin.control.gains.TUNED` when it has one) runs the case for 3 s at T = 1 ms
(``simulate``, the plant between the ticks). Printed: per case, each law's stationary error
between the ticks (0.5–3 s, a polyline's corner inside) and its flip rate; then the median,
99th percentile and worst of each law, how many cases the first law wins, and how many cases
each law chatters (flip rate above 0.001).
"""

from __future__ import annotations

import argparse
import datetime
import math

import numpy as np

import scara_pin as sp
from scara_pin.control import build, catalogue
from scara_pin.control.gains import TUNED
from scara_pin.control.paths import Circle, Polyline
from scara_pin.control.references import JointReference, TabulatedReference
from scara_pin.exceptions import ScaraPinError
from scara_pin.sim.chatter import increment_sign_change_rate
from scara_pin.sim.metrics import stationary_error
from scara_pin.study.robustness.draws import run_plant
from scara_pin.study.robustness.options import Settings

WINDOW = (0.5, 3.0)


def tuned(name: str) -> dict[str, object]:
    """The law's tuned overrides (control.gains.TUNED), or none."""
    entry = TUNED.get(name)
    return {} if entry is None else dict(entry["overrides"])


def draw_path(rng: np.random.Generator, nominal: sp.Robot) -> tuple[object, str, TabulatedReference]:
    """(path, elbow, its reference tabulated over 3 s) of one reachable draw."""
    while True:
        distance, bearing = rng.uniform(0.3, 0.7), math.radians(rng.uniform(-60.0, 60.0))
        centre = (distance * math.cos(bearing), distance * math.sin(bearing), 0.07, 0.0)
        elbow = "left" if rng.random() < 0.5 else "right"
        if rng.random() < 0.5:
            path = Circle(centre=centre, radius=rng.uniform(0.01, 0.04), phase=rng.uniform(0.0, 2 * math.pi))
        else:
            angle = math.radians(rng.uniform(30.0, 120.0))
            path = Polyline.with_corner_at(centre, angle=angle, heading=rng.uniform(-math.pi, math.pi))
        try:
            reference = JointReference(robot=nominal, path=path, elbow=elbow)
            table = TabulatedReference(reference, 3.0, 1e-3)
            q = np.asarray(table.q)
            lo, hi = nominal.model.lowerPositionLimit, nominal.model.upperPositionLimit
            if np.all((q > lo + 0.05) & (q < hi - 0.05)):
                return path, elbow, table
        except ScaraPinError:
            continue


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, required=True, help="the held-out seed (not the tuning's)")
    parser.add_argument("--cases", type=int, default=40, help="cases [40]")
    parser.add_argument(
        "--laws", default="DOB-CTC,CTC-I", help="comma-separated names, the first judged [DOB-CTC,CTC-I]"
    )
    args = parser.parse_args()
    names = [n.strip() for n in args.laws.split(",") if n.strip()]
    for n in names:
        if n not in catalogue():
            parser.error(f"--laws: unknown {n!r}; known {list(catalogue())}")
    nominal = sp.load_scara()
    settings = Settings(runs=args.cases, spread=0.35, payload=(0.0, 0.5), friction=(0.0, 1.0), seed=args.seed)
    print(f"# benchmarks/heldout.py --seed {args.seed}, {datetime.date.today()}, {args.cases} cases")
    print("| case | path | elbow | " + " | ".join(f"{n}: error [m], flips" for n in names) + " |")
    print("|---|---|---|" + "---|" * len(names))
    errors = {n: [] for n in names}
    chatter = dict.fromkeys(names, 0)
    for i in range(args.cases):
        rng = np.random.default_rng([args.seed, i])
        plant = run_plant(settings, i, nominal).robot
        path, elbow, table = draw_path(rng, nominal)
        kind = f"circle r = {1e3 * path.radius:.0f} mm" if isinstance(path, Circle) else "polyline"
        q0, v0 = table.q[0] + 1e-4, table.v[0]
        cells = []
        for n in names:
            try:
                result = sp.simulate(plant, build(n, nominal, **tuned(n)), table, duration=3.0, q0=q0, v0=v0)
                e = stationary_error(result, WINDOW)
                flips = float(increment_sign_change_rate(result, window=WINDOW).max())
            except ScaraPinError as exc:
                e, flips = math.inf, math.nan
                cells.append(f"stopped: {type(exc).__name__}")
                errors[n].append(e)
                continue
            errors[n].append(e)
            chatter[n] += flips > 1e-3
            cells.append(f"{e:.2e}, {flips:.3f}")
        print(f"| {i} | {kind} | {elbow} | " + " | ".join(cells) + " |", flush=True)
    print()
    for n in names:
        e = np.array(errors[n])
        print(f"{n}: median {np.median(e):.3g} m, p99 {np.percentile(e, 99):.3g} m, worst {e.max():.3g} m; "
              f"chatters on {chatter[n]} of {args.cases}")  # fmt: skip
    if len(names) >= 2:
        wins = int(np.sum(np.array(errors[names[0]]) < np.array(errors[names[1]])))
        print(f"{names[0]} below {names[1]} on {wins} of {args.cases} cases")


if __name__ == "__main__":
    main()
