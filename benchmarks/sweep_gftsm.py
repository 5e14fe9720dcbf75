"""The global fast terminal sliding mode (Yu & Man 2002): α of the surface and K_l of the reaching law.

On the paper's circle, nominal plant, 1 ms sampling, ρ = 0.045.

Prints the stationary Cartesian error (0.5–3 s) [m], the time to fall below 1e-5 m [s] and the
peak |τ| [N·m | N] for each (α [1/s], K_l [N·m·s/rad]); (0, 0) is the paper's TSM.

Run:  .venv/bin/python benchmarks/sweep_gftsm.py
"""

from __future__ import annotations

import numpy as np

import scara_pin as sp
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.model import scara_regressor as sr
from scara_pin.sim.metrics import settling_time, stationary_error
from scara_pin.study.scenarios import paper_scenarios, run_scenario


def main() -> None:
    nominal = sp.load_scara()
    scenario = next(s for s in paper_scenarios() if s.name == "circle/main/TSM")
    theta0 = sr.theta(nominal.parameters)
    print(f"{'alpha':>6} {'k_linear':>8} {'stationary [m]':>15} {'to 1e-5 m [s]':>14} {'peak |tau|':>11}")
    for alpha, k_linear in ((0, 0), (5, 0), (20, 0), (50, 0), (20, 10), (20, 30)):
        ctrl = TerminalSlidingController(nominal, regressor=sr.regressor, theta0=theta0, alpha=alpha, k_linear=k_linear)
        res = run_scenario(scenario, nominal, controller=ctrl)
        print(
            f"{alpha:6g} {k_linear:8g} {stationary_error(res):15.2e} {settling_time(res, 1e-5):14.3f} "
            f"{np.abs(res.tau).max():11.3g}"
        )


if __name__ == "__main__":
    main()
