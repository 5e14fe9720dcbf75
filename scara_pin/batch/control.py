"""Control laws for B SCARA plants at once, for the numpy engine: the single-run laws' own arithmetic.

Each batched law is built from a single-run controller (:func:`batched_controller`, through
the controller's registered law and its batch form, :data:`BATCH_FORMS`), reading its gains
and nominal model, so the law has one set of parameters and one arithmetic: the law module's
(:mod:`scara_pin.control.laws`), run plant by plant in compiled loops (:mod:`scara_pin.batch.laws`), on the
batch's vectorised closed-form model (:mod:`scara_pin.batch.dynamics`) and joint-major arrays
(4, B):

* :class:`BatchedComputedTorque`: τ = M̂ a + Ĉ q̇ + Ĝ with a = q̈_d + K_v ė + K_p e + K_i ∫e
  (:func:`scara_pin.control.laws.ctc.command`), M̂, Ĉ q̇ + Ĝ in closed form on θ̂ = θ(nominal).
* :class:`BatchedTerminalSliding`: Eqs. 5–12 (:mod:`scara_pin.control.laws.tsm`): the surface,
  the batched regressor Y, the robust term and the reaching term.
* :class:`~scara_pin.batch.adaptive.BatchedAdaptiveSliding`: the adaptive TSM, this TSM
  on a per-plant estimate θ̂ (11, B) with its clipped update (:mod:`scara_pin.control.laws.atsm`).
* :class:`~scara_pin.batch.implicit.BatchedImplicitSliding` (its own module): the implicit
  TSM on this surface, its compiled step plant by plant (:mod:`scara_pin.control.laws.implicit`).

The compiled engine (:mod:`scara_pin.batch.numba_engine`) inlines the same law functions into
its kernel. The controller's nominal robot must be the SCARA with the nominal arm lengths d2,
d3 (the closed form's geometry). Every method is unchecked: the simulator passes finite
float64 arrays of shape (4, B).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from ..control import registry
from ..control.acceleration import AccelerationLaw
from ..control.adaptive_sliding import AdaptiveTerminalSlidingController
from ..control.computed_torque import ComputedTorqueController
from ..control.implicit_sliding import ImplicitTerminalSlidingController
from ..control.terminal_sliding import TerminalSlidingController, _band_coefficients
from ..exceptions import InvalidInputError
from ..model.parameters import D2, D3
from ..model.robot import Robot, as_robot
from ..model.scara import scara_geometry
from ..model.scara_regressor import regressor, theta
from . import laws
from .adaptive import BatchedAdaptiveSliding
from .dynamics import batch_regressor, inverse_dynamics
from .implicit import BatchedImplicitSliding
from .laws import rows


def nominal_theta(robot: Robot, name: str = "controller") -> np.ndarray:
    """θ (11, 1) [kg·m², kg·m, kg] of a SCARA with the closed form's arm lengths.

    Raises InvalidInputError naming ``name`` for another geometry (NotAScaraError for another robot).
    """
    as_robot("robot", robot)
    d2, d3 = scara_geometry(robot)
    if abs(d2 - D2) > 1e-12 or abs(d3 - D3) > 1e-12:
        raise InvalidInputError(name, robot.name, f"a SCARA with d2 = {D2} m, d3 = {D3} m (the closed form's)")
    return theta(robot.parameters)[:, None]


def _diagonal(gain: np.ndarray) -> bool:
    return bool(np.array_equal(gain, np.diag(np.diag(gain))))


def _apply(gain: np.ndarray, x: np.ndarray) -> np.ndarray:
    """K x for a (4, 4) gain and x (4, B): element-wise when K is diagonal (the same bits as K·x)."""
    d = np.diag(gain)
    if np.array_equal(gain, np.diag(d)):
        return d[:, None] * x
    return gain @ x


class BatchedComputedTorque:
    """:class:`~scara_pin.control.computed_torque.ComputedTorqueController` for B plants.

    Args:
        controller: the single-run CTC whose nominal robot and gains are used.

    Attributes:
        name: "CTC"; ``theta0``: θ̂ (11, 1) of the nominal robot; ``integrates``: K_i ≠ 0.
    """

    #: The compiled kernel's number for this law (:mod:`scara_pin.batch.numba_engine`).
    KERNEL_LAW = 0

    def __init__(self, controller: ComputedTorqueController) -> None:
        self.name = controller.name
        self.theta0 = nominal_theta(controller.robot)
        self.kp, self.kv, self.ki = (np.ascontiguousarray(g) for g in (controller.kp, controller.kv, controller.ki))
        self.dt = controller.dt
        self.integrates = bool(np.any(self.ki != 0))
        self._diagonal = all(_diagonal(g) for g in (self.kp, self.kv, self.ki))
        self._integral = None

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: every CTC (any gains, with or without K_i)."""
        return True

    def reset(self, batch: int) -> None:
        """Zero the integral of the error of ``batch`` plants."""
        self._integral = np.zeros((batch, 4))  # plant-major, as the compiled command takes it

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ (4, B) [N·m | N] at measured q (4, B) [rad | m], q̇ (4, B) and the reference (4, 1) or (4, B).

        The command a is the single-run law's (:func:`scara_pin.control.laws.ctc.command`), plant by
        plant; τ = M̂ a + Ĉ q̇ + Ĝ in the batch's closed form.
        """
        b = q.shape[1]
        a_cmd = np.empty((b, 4))
        e = rows(q_d - q, b)
        args = (self.kp, self.kv, self.ki, self._integral, self.dt, self.integrates, self._diagonal, a_cmd)
        laws.ctc_command(e, rows(v, b), rows(v_d, b), rows(a_d, b), *args)
        return inverse_dynamics(q, v, np.ascontiguousarray(a_cmd.T), self.theta0)


class BatchedTerminalSliding:
    """:class:`~scara_pin.control.terminal_sliding.TerminalSlidingController` for B plants.

    Its regressor must be :func:`scara_pin.model.scara_regressor.regressor` (or none, when the
    nominal term comes from the nominal model: here its closed form, the same M̂ q̈r + Ĉ q̇r + Ĝ).

    Args:
        controller: the single-run TSM (or SMC, GFTSM) whose gains and nominal model are used.

    Attributes:
        name: the controller's name; ``sliding_variable``: the last s, (4, B) [rad/s | m/s].
    """

    #: The compiled kernel's number for this law (:mod:`scara_pin.batch.numba_engine`).
    KERNEL_LAW = 1

    def __init__(self, controller: TerminalSlidingController) -> None:
        c = controller
        if c.regressor is not None and c.regressor is not regressor:
            raise InvalidInputError("controller", c.regressor, "a TSM on scara_regressor.regressor (the closed form)")
        self.name = c.name
        self.theta0 = (nominal_theta(c.robot) if c.theta0 is None else c.theta0[:, None]).copy()
        self.p, self.r, self.epsilon = c.p, c.r, c.epsilon
        self.band = _band_coefficients(c.p, c.epsilon)
        self.lam = c.lam_diag[:, None].copy()
        self.alpha = c.alpha_diag[:, None].copy()
        self.k = c.k
        self.k_linear = c.k_linear
        self._linear = bool(np.any(c.k_linear != 0))
        self.rho, self.boundary_layer = c.rho, c.boundary_layer
        self.mask = None
        if c.robust_columns is not None:
            self.mask = np.zeros((11, 1))
            self.mask[list(c.robust_columns)] = 1.0
        self._mask = np.ones(11) if self.mask is None else self.mask[:, 0].copy()
        self._alpha, self._lam = self.alpha[:, 0].copy(), self.lam[:, 0].copy()
        self.sliding_variable = None

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: diagonal K and K_l."""
        return _diagonal(self.k) and _diagonal(self.k_linear)

    def reset(self, batch: int) -> None:
        """Forget the last sliding variable of ``batch`` plants."""
        self.sliding_variable = np.zeros((4, batch))

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ = Y θ0 + w − K s^r − K_l s, (4, B) [N·m | N] (Eqs. 11–12), reference (4, 1) or (4, B)."""
        return self._torque(q, v, q_d, v_d, a_d, self.theta0)[0]

    def references(
        self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, q̇r, q̈r), each (4, B): the single-run law's surface (:func:`scara_pin.control.laws.tsm.surface`)."""
        b = q.shape[1]
        s, v_r, a_r = np.empty((b, 4)), np.empty((b, 4)), np.empty((b, 4))
        band = tuple(float(x) for x in self.band)
        args = (self._alpha, self._lam, self.p, self.epsilon, *band, s, v_r, a_r)
        laws.tsm_surface(rows(q - q_d, b), rows(v, b), rows(v_d, b), rows(a_d, b), *args)
        return np.ascontiguousarray(s.T), np.ascontiguousarray(v_r.T), np.ascontiguousarray(a_r.T)

    def _torque(self, q, v, q_d, v_d, a_d, th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
        """(τ, Y (4, 11, B)) of :meth:`torque` on the parameters ``th``, (11, 1) or (11, B).

        The law's one implementation, shared with
        :class:`~scara_pin.batch.adaptive.BatchedAdaptiveSliding`, which passes its θ̂: the
        single-run law's robust term and reaching law (:mod:`scara_pin.control.laws.tsm`) plant
        by plant on the batch's Y.
        """
        s, v_r, a_r = self.references(q, v, q_d, v_d, a_d)
        self.sliding_variable = s
        y = batch_regressor(q, v, v_r, a_r)
        b = q.shape[1]
        model, sig = np.empty((b, 4)), np.empty((b, 4))
        laws.tsm_model(np.ascontiguousarray(y.transpose(2, 0, 1)), rows(th, b), rows(s, b), self._mask, self.rho,
                       self.boundary_layer, self.r, model, sig)  # fmt: skip
        tau = model.T - _apply(self.k, sig.T)
        if self._linear:
            tau = tau - _apply(self.k_linear, s)
        return tau, y


class BatchedAccelerationLaw:
    """An acceleration-form law (:class:`~scara_pin.control.acceleration.AccelerationLaw`) for B plants.

    The law's own compiled step (its ``STEP``) runs plant by plant on (B, 4) rows and a (B, ns, 4)
    state, τ = M̂ a + Ĉ q̇ + Ĝ in the batch's closed form on θ̂ = θ(nominal); the compiled kernel
    calls the same step through its C function (``c_address``).

    Args:
        controller: the single-run law whose nominal robot, period, parameters and initial state are used.

    Attributes:
        name: the controller's name; ``params`` (k, 4), ``state0`` (ns, 4): the law's arrays;
        ``sliding_variable``: the last s, (4, B), for a sliding law.
    """

    #: The compiled kernel's number for this form (:mod:`scara_pin.batch.numba_engine`).
    KERNEL_LAW = 4

    def __init__(self, controller: AccelerationLaw) -> None:
        self.name = controller.name
        self.theta0 = nominal_theta(controller.robot)
        self.dt = controller.dt
        self.params = np.ascontiguousarray(controller.params)
        self.state0 = np.ascontiguousarray(controller._state0)
        self.law_type = type(controller)
        self._step = self.law_type.STEP
        self.sliding = self.law_type.SLIDING
        self._state = None
        self.sliding_variable = None

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: every acceleration-form law (by its C step)."""
        return True

    def c_address(self) -> int:
        """The address of the law's C step (built once a process)."""
        return self.law_type.c_address()

    def reset(self, batch: int) -> None:
        """The initial state for ``batch`` plants, (B, ns, 4)."""
        self._state = np.broadcast_to(self.state0, (batch, *self.state0.shape)).copy()  # C order, writable
        self.sliding_variable = np.zeros((4, batch)) if self.sliding else None

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ (4, B) [N·m | N] at measured q, q̇ (4, B), the reference (4, 1) or (4, B): the law's a, then the model."""
        b = q.shape[1]
        a_cmd = np.empty((b, 4))
        e, vv, vd, ad = rows(q - q_d, b), rows(v, b), rows(v_d, b), rows(a_d, b)
        for k in range(b):
            self._step(e[k], vv[k], vd[k], ad[k], self.params, self._state[k], self.dt, a_cmd[k])
        if self.sliding:
            self.sliding_variable = np.ascontiguousarray(self._state[:, 0, :].T)
        return inverse_dynamics(q, v, np.ascontiguousarray(a_cmd.T), self.theta0)


def _implicit(controller: ImplicitTerminalSlidingController) -> BatchedImplicitSliding:
    return BatchedImplicitSliding(controller, BatchedTerminalSliding(controller._surface))  # ρ = 0 there


def _adaptive(controller: AdaptiveTerminalSlidingController) -> BatchedAdaptiveSliding:
    return BatchedAdaptiveSliding(controller, BatchedTerminalSliding(controller))  # the TSM part on θ̂


#: The batch forms of the registry's laws (:attr:`scara_pin.control.registry.Law.batch`): the
#: key a law names → the batched law built from one of its single-run controllers.
BATCH_FORMS: Mapping[str, Callable[[Any], object]] = MappingProxyType(
    {
        "ctc": BatchedComputedTorque,
        "tsm": BatchedTerminalSliding,
        "itsm": _implicit,
        "atsm": _adaptive,
        "acceleration": BatchedAccelerationLaw,
    }
)


def batched_controller(
    controller: object,
) -> (
    BatchedComputedTorque
    | BatchedTerminalSliding
    | BatchedImplicitSliding
    | BatchedAdaptiveSliding
    | BatchedAccelerationLaw
):
    """The batched form of a single-run controller, found through its registered law (module docstring).

    Raises:
        InvalidInputError: a controller of no registered law or of a law without a batch form
            (named ``controller``: run it with ``simulate``), or a nominal robot that is not the
            closed form's SCARA.
    """
    law = registry.law_of(controller)
    form = None if law is None or law.batch is None else BATCH_FORMS.get(law.batch)
    if form is None:
        what = "no registered law" if law is None else f"the law {law.family}, which has no batch form"
        raise InvalidInputError(
            "controller",
            controller,
            f"a controller of a law with a batch form ({', '.join(sorted(BATCH_FORMS))}); run it with simulate",
            what,
        )
    return form(controller)
