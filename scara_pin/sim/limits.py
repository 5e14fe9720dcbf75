"""Joint position limits in the simulator: the policy, the per-substep check, the hard stop.

The plant's position limits are the URDF's (``model.lowerPositionLimit``,
``upperPositionLimit``) of its bounded one-dof joints (revolute and prismatic with
lower < upper; free-flyers, continuous joints and the URDF's default 0/0 are unbounded).
:func:`~scara_pin.sim.simulator.simulate` checks them at the end of every RK4 substep and after
every kick; ``joint_limits`` (:class:`JointLimits`) says what happens at a joint beyond one:

* :attr:`JointLimits.RAISE` (the default): the run stops with
  :class:`~scara_pin.exceptions.JointLimitError`, naming the joint, its position, the limit and
  the time (the end of the substep at which it was first found beyond).
* :attr:`JointLimits.HARD_STOP`: a rigid, perfectly inelastic stop (restitution 0, no
  friction): the joint's position is projected back onto the limit and its velocity into the
  stop, if any, is set to 0 (velocity away from the stop is kept); the other joints are left as
  they are. The stop's reaction is this projection, not a force: the recorded τ is what the
  controller commanded (clipped by ``torque_limit``), including any torque pushing into the
  stop. A joint held against a stop rests on it to the last bit, with zero velocity at every
  substep's end.
* :attr:`JointLimits.IGNORE`: no check (the behaviour before limits were enforced).

The initial configuration must be within the limits unless they are ignored. The paper's
scenarios stay inside the limits, so the default changes none of them.

Cost: the check is two comparisons a joint on the state as Python floats (the list the
simulator's finite check then sums), computed bounds once per run; the joint at fault is looked
for only after the check failed.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..exceptions import InvalidInputError, JointLimitError


class JointLimits(enum.Enum):
    """What :func:`simulate` does at a joint beyond its position limit (module docstring)."""

    #: Stop with :class:`~scara_pin.exceptions.JointLimitError` naming the joint and the time.
    RAISE = "raise"
    #: A rigid inelastic stop: position projected onto the limit, velocity into it set to 0.
    HARD_STOP = "hard-stop"
    #: No check.
    IGNORE = "ignore"


@dataclass(frozen=True)
class PositionLimits:
    """The bounded one-dof joints of a model: their indices, names and limits (module docstring)."""

    #: (index in q, index in q̇, name, lower, upper) per bounded joint.
    joints: tuple[tuple[int, int, str, float, float], ...]
    #: lower limits as floats over all of q (−inf where unbounded), for the per-substep check.
    lower: list[float]
    #: upper limits as floats over all of q (+inf where unbounded).
    upper: list[float]
    nq: int

    def beyond(self, x: np.ndarray) -> tuple[int, int, str, float, float, str] | None:
        """The first bounded joint beyond a limit in state x: (iq, iv, name, q_i, bound, side), or None."""
        for iq, iv, name, lo, hi in self.joints:
            qi = float(x[iq])
            if qi < lo:
                return iq, iv, name, qi, lo, "lower"
            if qi > hi:
                return iq, iv, name, qi, hi, "upper"
        return None  # within the limits, or non-finite (the finite check reports it)

    def raise_at(self, x: np.ndarray, time: float) -> np.ndarray:
        """The state x itself if within the limits, else JointLimitError at ``time`` [s]."""
        found = self.beyond(x)
        if found is not None:
            _, iv, name, qi, bound, side = found
            raise JointLimitError(time, iv, name, qi, bound, side)
        return x

    def hard_stop(self, x: np.ndarray, time: float) -> np.ndarray:
        """The state x with each joint beyond a limit projected onto it, its velocity into the stop zeroed."""
        out = None
        for iq, iv, _, lo, hi in self.joints:
            qi = float(x[iq])
            if lo <= qi <= hi or qi != qi:  # inside, or NaN (the finite check reports it)
                continue
            if out is None:
                out = x.copy()
            iv_x = self.nq + iv
            if qi < lo:
                out[iq] = lo
                out[iv_x] = max(out[iv_x], 0.0)
            else:
                out[iq] = hi
                out[iv_x] = min(out[iv_x], 0.0)
        return x if out is None else out


#: Limits at or beyond this magnitude are Pinocchio's "none" (it fills in ±max double).
_UNBOUNDED = 1e300


def position_limits(model: pin.Model) -> PositionLimits | None:
    """The position limits of the model's bounded one-dof joints, or None if it has none."""
    lower_all, upper_all = np.asarray(model.lowerPositionLimit), np.asarray(model.upperPositionLimit)
    joints = []
    lower, upper = [-math.inf] * model.nq, [math.inf] * model.nq
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        if joint.nq != 1 or joint.nv != 1:
            continue
        lo, hi = float(lower_all[joint.idx_q]), float(upper_all[joint.idx_q])
        if not (-_UNBOUNDED < lo < hi < _UNBOUNDED):  # no limit, or the URDF's default 0/0
            continue
        joints.append((joint.idx_q, joint.idx_v, str(model.names[jid]), lo, hi))
        lower[joint.idx_q], upper[joint.idx_q] = lo, hi
    if not joints:
        return None
    return PositionLimits(joints=tuple(joints), lower=lower, upper=upper, nq=model.nq)


def check_start(name: str, q: np.ndarray, model: pin.Model, stops: PositionLimits) -> None:
    """InvalidInputError naming ``name`` unless q is within the position limits (inclusive)."""
    found = stops.beyond(np.concatenate((q, np.zeros(model.nv))))
    if found is not None:
        _, iv, joint, qi, bound, side = found
        raise InvalidInputError(
            name,
            q,
            "a configuration within the joint limits (or joint_limits=JointLimits.IGNORE)",
            f"joint {joint!r} (index {iv}) at {qi:.9g}, beyond its {side} limit {bound:.9g} [rad | m]",
        )
