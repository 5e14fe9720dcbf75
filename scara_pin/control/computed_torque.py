"""Computed torque control (the paper's ref. [4], Table 2 gains).

    τ = M̂(q) (q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) + K_i ∫(q_d − q) dt) + Ĉ(q, q̇) q̇ + Ĝ(q)

with M̂, Ĉ, Ĝ from the controller's own nominal robot (evaluated in one RNEA call:
RNEA(q, q̇, a) = M a + C q̇ + G exactly). The paper's Figure 2 draws an integral gain K_i but
gives no value; the default K_i = 0 (documented in docs/controllers.md). With K_i = 0 the
integral is neither accumulated nor added (adding K_i ∫ = 0 would change no bit but the sign of
a zero).

:meth:`ComputedTorqueController.compute` is the simulator's hot path: it does not re-validate
its inputs (the :class:`~scara_pin.control.controller.Controller` contract) and costs about
4× one ``pin.rnea`` call. The command a is the law's one arithmetic,
:func:`scara_pin.control.laws.ctc.command`, which the batch kernel inlines too.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import real_scalar
from ..exceptions import InvalidInputError
from ..model.dynamics import rnea
from ..model.robot import Robot, as_robot
from .controller import CheckedCall, Controller, ReferencePoint, diagonal_gain, memoryless, nominal_robot
from .gains import tuned
from .laws.ctc import command_exact
from .registry import Law, StateLaw, register

#: Table 2 of the paper: the proportional gain K_p per joint [1/s²].
PAPER_KP = (125000.0, 140000.0, 150000.0, 120000.0)
#: Table 2 of the paper: the derivative gain K_v per joint [1/s].
PAPER_KV = (250.0, 200.0, 1000.0, 700.0)
#: CTC-I's integral gain K_i per joint [1/s³]: s³ + K_v s² + K_p s + K_i is Hurwitz with the paper's
#: K_p, K_v on every joint (K_v K_p ≥ 2.8e7 > K_i); "Robust for real" tunes it.
CTC_I_KI = 2e6


def default_gains(nv: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(K_p, K_v) for nv joints: the paper's Table 2 on a 4-joint SCARA, its joint 1's on every joint otherwise."""
    if nv == len(PAPER_KP):
        return PAPER_KP, PAPER_KV
    return (PAPER_KP[0],) * nv, (PAPER_KV[0],) * nv


class ComputedTorqueController(CheckedCall):
    """Computed torque control on a nominal model.

    Args:
        robot: the controller's nominal Robot (never the plant).
        kp: proportional gain K_p, scalar, (nv,) or (nv, nv), positive definite [1/s²].
        kv: derivative gain K_v, positive definite [1/s].
        ki: integral gain K_i, positive semi-definite [1/s³]; default 0.
        dt: sampling period used by the integrator [s]; only needed when ki ≠ 0.

    Attributes:
        robot: the nominal robot; ``kp``, ``kv``, ``ki``: the gains as (nv, nv) matrices.
    """

    def __init__(
        self, robot: Robot, kp: ArrayLike = PAPER_KP, kv: ArrayLike = PAPER_KV, ki: ArrayLike = 0.0, dt: float = 1e-3
    ) -> None:
        n = nominal_robot(robot).nv
        self.name = "CTC"
        self.robot = robot
        self.kp = diagonal_gain("kp", kp, n)
        self.kv = diagonal_gain("kv", kv, n)
        self.ki = diagonal_gain("ki", ki, n, allow_zero=True)
        self.dt = real_scalar("dt", dt, "a sampling period > 0 [s]")
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise InvalidInputError("dt", dt, "a finite sampling period > 0 [s]")
        self._integral = np.zeros(n)
        self._integrates = bool(np.any(self.ki != 0))
        self._diagonal = all(np.array_equal(k, np.diag(np.diag(k))) for k in (self.kp, self.kv, self.ki))
        self.sliding_variable = None

    def reset(self) -> None:
        """Zero the integral of the error."""
        self._integral = np.zeros(self.robot.nv)

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """τ = M̂ (q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) + K_i ∫) + Ĉ q̇ + Ĝ, (nv,) [N·m | N].

        The hot path: q (nq,), v (nv,) and the reference's arrays must be finite float64
        arrays (the simulator checks them once).

        Args:
            t: time [s] (unused: the integral advances by ``dt`` a call).
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d at ``t``.
        """
        model = self.robot.model
        e = pin.difference(model, q, reference.q)  # q_d − q (on the configuration manifold)
        a_cmd = np.empty(model.nv)
        command_exact(
            e, v, reference.v, reference.a, self.kp, self.kv, self.ki, self._integral, self.dt,
            self._integrates, self._diagonal, a_cmd,
        )  # fmt: skip
        return rnea(model, self.robot.data, q, v, a_cmd)


def linearisation(controller: ComputedTorqueController, nominal: Robot) -> tuple[StateLaw, str]:
    """CTC's own law, which is smooth: its linearisation at the hold (:mod:`scara_pin.control.registry`).

    Args:
        controller: the CTC.
        nominal: its nominal robot (unused: the law is its own).

    Raises:
        InvalidInputError: an integral gain K_i ≠ 0 (the integral is state the map (q, q̇) → τ lacks).
    """
    as_robot("nominal", nominal)
    if controller._integrates:
        raise InvalidInputError("controller", controller, "a controller without integral state (K_i = 0)")
    return memoryless(controller), "the controller's own law"


def _ctc(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:
    kp, kv = default_gains(nominal_robot(nominal).nv)
    options.setdefault("kp", kp)
    options.setdefault("kv", kv)
    return ComputedTorqueController(nominal, dt=dt, **options)


def _ctc_i(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:
    options = {"ki": CTC_I_KI, **tuned("CTC-I"), **options}
    return _ctc(nominal, dt=dt, **options)


#: Computed torque control in the registry: the batch engines' form "ctc".
LAW = Law(family="CTC", controller_type=ComputedTorqueController, batch="ctc", linearise=linearisation)
register("CTC", _ctc, law=LAW, summary="computed torque control (the paper's Table 2 gains)")
register("CTC-I", _ctc_i, law=LAW, summary="computed torque control with integral action (the deployed baseline)")
