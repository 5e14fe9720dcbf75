"""The paper and the studies built on the model, the controllers and the simulator.

:mod:`~scara_pin.study.eq15` (Eq. 15 as printed, the erratum), :mod:`~scara_pin.study.scenarios`
(the paper's experiments and their variants), :mod:`~scara_pin.study.reproduction` (running and
tabulating them, on the worker processes of :mod:`~scara_pin.study.parallel`),
:mod:`~scara_pin.study.regressor_report` (the regressor cross-validation) and
:mod:`~scara_pin.study.identification` (base parameters from a closed-loop run).
"""

from .scenarios import RhoChoice, Scenario, paper_scenarios, run_scenario

__all__ = ["RhoChoice", "Scenario", "paper_scenarios", "run_scenario"]
