"""The singularity band ε of the terminal sliding controller: stationary error and peak torque.

The paper's gains at T = 1 ms, a 2 rad/s joint-space sine around q = (0.2, 1.5, 1.5, 0)
(where the sampled loop is stable, see docs/controllers.md), start 1e-4 rad off on every joint,
1 s. Prints the largest Cartesian error after 0.5 s [m] and the peak |τ| [N·m | N].

Run:  .venv/bin/python benchmarks/sweep_epsilon.py
"""

from __future__ import annotations

import numpy as np
from bench_integrator import reference

import scara_pin as sp
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.sim.simulator import simulate


def main() -> None:
    robot = sp.load_scara()
    print(f"{'epsilon':>8} {'stationary error [m]':>21} {'peak |tau|':>11}")
    for eps in (0.0, 1e-5, 1e-4, 1e-3):
        ctrl = TerminalSlidingController(robot, rho=0.0, epsilon=eps)
        res = simulate(robot.copy(), ctrl, reference, duration=1.0, q0=reference(0.0)[0] + 1e-4)
        print(f"{eps:8.0e} {res.task_error[res.t > 0.5].max():21.2e} {np.abs(res.tau).max():11.2f}")


if __name__ == "__main__":
    main()
