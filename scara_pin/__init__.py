"""scara-pin: the SCARA of Muñoz, Gaviria & Vivas (CIM'07) on Pinocchio.

The curated API: load the robot (:func:`load_scara`, :func:`load_urdf`), its dynamics
(:func:`mass_matrix`, :func:`coriolis_matrix`, :func:`gravity`, :func:`inverse_dynamics`,
:func:`forward_dynamics`), base parameters and task space; the paper's paths and their joint
references; the two controllers of the paper; :func:`simulate` on a plant into a
:class:`SimulationResult`. Everything else lives in the packages, which show the architecture
(imports point one way, model ← control ← sim ← batch ← study ← viz ← cli):

- :mod:`scara_pin.model`: what the robot is;
- :mod:`scara_pin.control`: what the controller computes from a measurement;
- :mod:`scara_pin.sim`: what the plant does, one run at a time;
- :mod:`scara_pin.batch`: the same plant and laws for many plants at once (numpy or compiled);
- :mod:`scara_pin.study`: the paper and the studies built on the above;
- :mod:`scara_pin.viz`: plots and the meshcat viewer (optional extras).

SI units throughout.
"""

from .control import (
    PAPER_CIRCLE,
    PAPER_HOLD,
    PAPER_POLYLINE,
    ComputedTorqueController,
    JointReference,
    JointSine,
    TabulatedReference,
    TerminalSlidingController,
)
from .exceptions import InvalidInputError, ScaraPinError, SimulationDivergedError
from .model import (
    Payload,
    Robot,
    coriolis_matrix,
    forward_dynamics,
    forward_kinematics,
    gravity,
    inverse_dynamics,
    inverse_kinematics,
    load_example_robot,
    load_scara,
    load_urdf,
    mass_matrix,
    scara_base_parameters,
    task_jacobian,
    task_jacobian_derivative,
)
from .sim import SimulationResult, perturbed_plant, scara_plant, simulate

#: The package's version, in this one place (pyproject.toml reads it; CHANGELOG.md says what changed).
__version__ = "0.1.0"

__all__ = [
    "ComputedTorqueController",
    "InvalidInputError",
    "JointReference",
    "JointSine",
    "PAPER_CIRCLE",
    "PAPER_HOLD",
    "PAPER_POLYLINE",
    "Payload",
    "Robot",
    "ScaraPinError",
    "SimulationDivergedError",
    "SimulationResult",
    "TabulatedReference",
    "TerminalSlidingController",
    "__version__",
    "coriolis_matrix",
    "forward_dynamics",
    "forward_kinematics",
    "gravity",
    "inverse_dynamics",
    "inverse_kinematics",
    "load_example_robot",
    "load_scara",
    "load_urdf",
    "mass_matrix",
    "perturbed_plant",
    "scara_base_parameters",
    "scara_plant",
    "simulate",
    "task_jacobian",
    "task_jacobian_derivative",
]
