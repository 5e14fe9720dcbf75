"""Identify the plant's base parameters from a closed-loop run, then control with them.

The plant is Table 1 with every parameter 35 % up (the reproduction's uncertainty case); CTC on
the nominal model tracks a joint-space excitation (JointSine, 4 s, 1 ms); the base parameters
are fitted by least squares (scara_pin.study.identification), with and without torque noise; CTC on
the identified model then tracks the paper's circle. Prints relative errors and stationary
Cartesian errors [m].

Run:  .venv/bin/python benchmarks/identify_then_control.py
"""

from __future__ import annotations

import scara_pin as sp
from scara_pin.sim.metrics import stationary_error
from scara_pin.study.identification import identify_scara, relative_errors
from scara_pin.study.scenarios import PLUS_35

EXCITATION = sp.JointSine(
    centre=[0.0, 1.2, 0.0, 0.0], amplitude=[0.6, 0.5, 1.2, 0.05], angular_velocity=3.0, phase=[0.0, 1.1, 2.3, 0.7]
)


def main() -> None:
    nominal = sp.load_scara()
    plant = sp.perturbed_plant(nominal, PLUS_35)
    run = sp.simulate(plant, sp.ComputedTorqueController(nominal), EXCITATION, duration=4.0)
    for noise in (0.0, 0.01, 0.1):
        errors = relative_errors(identify_scara(run, torque_noise_std=noise, seed=1), plant.parameters)
        print(f"torque noise {noise:g} N·m: " + ", ".join(f"{k} {v:.1e}" for k, v in errors.items()))
    ref = sp.TabulatedReference(sp.JointReference(robot=nominal, path=sp.PAPER_CIRCLE, elbow="left"), 3.0, 1e-3)
    q0 = ref(0.0).q + 1e-4
    for label, model in (("nominal (Table 1)", nominal), ("identified", sp.scara_plant(nominal, identify_scara(run)))):
        res = sp.simulate(plant, sp.ComputedTorqueController(model), ref, duration=3.0, q0=q0)
        print(f"CTC on the {label} model: stationary error {stationary_error(res):.2e} m")


if __name__ == "__main__":
    main()
