"""The SCARA in MuJoCo's MJCF, from the same model: an independent engine to check against.

:func:`scara_mjcf_xml` writes a robot's bodies (Pinocchio's ``model.inertias``: mass, centre
of mass, inertia at the centre of mass, in each joint frame), joint placements
(``model.jointPlacements``; the SCARA's frames are not rotated), rotor inertias
(``model.armature`` → ``armature``) and friction (``model.damping`` → ``damping``,
``model.friction`` → ``frictionloss``) as MJCF text; MuJoCo itself is needed only to load it
(pip ``mujoco``, extra ``mujoco``). Differences that remain by design:

- MuJoCo's ``frictionloss`` is dry friction solved by its constraint solver: set-valued at rest
  (any force in [−F_c, F_c], so a joint sticks) and soft (a regularised constraint), where
  this package's law is F_c tanh(q̇/v_s) (:mod:`scara_pin.model.friction`); the two agree where
  |q̇| ≫ v_s.
- MuJoCo's default Euler integrator treats joint damping implicitly; its forward dynamics
  (``mj_forward``: ``qacc`` from ``qfrc_applied``) have the damping explicit, as here.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import InvalidInputError
from .robot import Robot, as_robot
from .scara import scara_geometry


def _vec(values: np.ndarray) -> str:
    return " ".join(repr(float(x)) for x in values)


def scara_mjcf_xml(robot: Robot, *, timestep: float = 1e-4) -> str:
    """MJCF text of a SCARA robot (module docstring), gravity −9.81 m/s² along z.

    Args:
        robot: a SCARA (:func:`~scara_pin.model.scara.scara_geometry` checks it).
        timestep: MuJoCo's integration step [s], > 0.

    Returns:
        The MJCF text: bodies ``link1`` … ``link4``, joints ``joint1`` … ``joint4`` (three
        hinges and a slide along z, unlimited), no actuators (apply ``qfrc_applied``).

    Raises:
        NotAScaraError: ``robot`` is not a SCARA.
        InvalidInputError: a non-positive timestep.
    """
    as_robot("robot", robot)
    scara_geometry(robot)
    if not (isinstance(timestep, int | float) and not isinstance(timestep, bool) and 0 < timestep < 1):
        raise InvalidInputError("timestep", timestep, "a step in (0, 1) [s]")
    model = robot.model
    lines = [
        f'<mujoco model="{robot.name}">',
        f'  <option timestep="{float(timestep)!r}" gravity="{_vec(model.gravity.linear)}"/>',
        "  <worldbody>",
    ]
    indent = "    "
    for j in range(1, 5):
        inertia = model.inertias[j]
        placement = model.jointPlacements[j]
        kind = "slide" if model.joints[j].shortname() == "JointModelPZ" else "hinge"
        i = inertia.inertia
        full = _vec(np.array([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]))
        lines += [
            f'{indent}<body name="link{j}" pos="{_vec(placement.translation)}">',
            f'{indent}  <joint name="{model.names[j]}" type="{kind}" axis="0 0 1" limited="false" '
            f'armature="{float(model.armature[j - 1])!r}" damping="{float(model.damping[j - 1])!r}" '
            f'frictionloss="{float(model.friction[j - 1])!r}" solreffriction="{5 * float(timestep)!r} 1"/>',
            f'{indent}  <inertial pos="{_vec(inertia.lever)}" mass="{float(inertia.mass)!r}" fullinertia="{full}"/>',
        ]
        indent += "  "
    for _ in range(4):
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    lines += ["  </worldbody>", "</mujoco>", ""]
    return "\n".join(lines)
