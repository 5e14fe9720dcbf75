"""What the robot is: the Robot, URDF loading and checks, the SCARA, dynamics, regressors, kinematics.

Nothing here knows about controllers or simulation; every other package builds on this one.
"""

from .dynamics import (
    coriolis_matrix,
    forward_dynamics,
    gravity,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    nonlinear_effects,
    potential_energy,
)
from .kinematics import ELBOW_SINGULARITY_THRESHOLD, forward_kinematics, task_jacobian, task_jacobian_derivative
from .parameters import BASE_PARAMETER_NAMES, NOMINAL_BASE, TABLE1, Payload, perturb
from .reduction import BaseParameters, base_parameters, base_regressor_function, identify
from .regressor import slotine_li_regressor, standard_parameter_names, standard_parameters, torque_regressor
from .robot import Robot, load_example_robot, load_urdf
from .scara import load_scara, load_scara_from_xml, scara_base_parameters, scara_geometry
from .scara_ik import ScaraKinematics, inverse_kinematics
from .urdf_check import check_urdf

__all__ = [
    "BASE_PARAMETER_NAMES",
    "ELBOW_SINGULARITY_THRESHOLD",
    "NOMINAL_BASE",
    "TABLE1",
    "BaseParameters",
    "Payload",
    "Robot",
    "ScaraKinematics",
    "base_parameters",
    "base_regressor_function",
    "check_urdf",
    "coriolis_matrix",
    "forward_dynamics",
    "forward_kinematics",
    "gravity",
    "identify",
    "inverse_dynamics",
    "inverse_kinematics",
    "kinetic_energy",
    "load_example_robot",
    "load_scara",
    "load_scara_from_xml",
    "load_urdf",
    "mass_matrix",
    "nonlinear_effects",
    "perturb",
    "potential_energy",
    "scara_base_parameters",
    "scara_geometry",
    "slotine_li_regressor",
    "standard_parameter_names",
    "standard_parameters",
    "task_jacobian",
    "task_jacobian_derivative",
    "torque_regressor",
]
