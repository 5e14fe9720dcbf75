"""How many RK4 substeps per 1 ms controller period the plant needs.

For each substep count, the plant is simulated under CTC and TSM (the paper's gains, 3 s, an
initial error of 1e-4 rad per joint) and in free motion; we report the largest joint-position
difference from a 32-substep reference run [rad | m], the energy drift of free motion [J], and
the run time as a ratio to the 1-substep run measured in the same process.

Run:  .venv/bin/python benchmarks/bench_integrator.py
"""

from __future__ import annotations

import time

import numpy as np

import scara_pin as sp
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.references import JointSine, hold
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.model import kinetic_energy, potential_energy
from scara_pin.sim import JointLimits
from scara_pin.sim.simulator import simulate

Q_MID = np.array([0.2, 1.5, 1.5, 0.0])


#: The joint-space sine of tests/test_simulation.py around Q_MID.
reference = JointSine(
    centre=Q_MID, amplitude=[0.05, -0.05, 0.05, 0.01], angular_velocity=2.0, phase=[0.0, 0.5, 1.0, 1.5]
)


class _Zero:
    name = "zero"

    def reset(self):
        pass

    def compute(self, t, q, v, ref):
        return np.zeros(4)


def main() -> None:
    robot = sp.load_scara()
    q0 = reference(0.0)[0] + 1e-4
    cases = {
        "CTC": lambda: simulate(
            robot.copy(), ComputedTorqueController(robot), reference, duration=3.0, q0=q0, substeps=n
        ),
        "TSM": lambda: simulate(
            robot.copy(), TerminalSlidingController(robot, rho=0.0), reference, duration=3.0, q0=q0, substeps=n
        ),
        "free": lambda: simulate(
            robot.copy(),
            _Zero(),
            hold(Q_MID),
            duration=3.0,
            v0=np.array([1.0, -1.5, 2.0, 0.05]),
            substeps=n,
            max_error=1e6,
            joint_limits=JointLimits.IGNORE,  # free motion: the slide falls through its stroke
        ),
    }
    print(f"{'case':5} {'substeps':>8} {'max |q - q_ref32|':>18} {'energy drift [J]':>17} {'time ratio':>10}")
    for name, run in cases.items():
        n = 32
        ref = run()
        base_time = None
        for n in (1, 2, 4, 8):
            t0 = time.perf_counter()
            res = run()
            elapsed = time.perf_counter() - t0
            base_time = base_time or elapsed
            dq = np.abs(res.q - ref.q).max()
            drift = ""
            if name == "free":
                e = [kinetic_energy(robot, q, v) + potential_energy(robot, q) for q, v in zip(res.q, res.v)]
                drift = f"{max(abs(x - e[0]) for x in e):.2e}"
            print(f"{name:5} {n:8d} {dq:18.2e} {drift:>17} {elapsed / base_time:10.2f}")


if __name__ == "__main__":
    main()
