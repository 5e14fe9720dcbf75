"""Control laws for B SCARA plants at once: CTC and the paper's explicit TSM, vectorised over B.

Each batched law is built from a single-run controller (:func:`batched_controller`), reading its
gains and nominal model, so the law has one set of parameters; what changes is the
arithmetic, on joint-major arrays (4, B) (:mod:`scara_pin.batch.dynamics`):

* :class:`BatchedComputedTorque`: τ = M̂ (q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) + K_i ∫) + Ĉ q̇ + Ĝ
  (:mod:`scara_pin.control.computed_torque`), M̂, Ĉ q̇ + Ĝ in closed form on θ̂ = θ(nominal).
* :class:`BatchedTerminalSliding`: Eqs. 5–12 (:mod:`scara_pin.control.terminal_sliding`):
  φ with its ε band, q̇r, q̈r, s, the batched regressor Y, the robust term and the reaching
  term, with numpy's ``power`` in place of libm's ``pow`` (the last bit may differ: the law
  agrees to rounding, ``tests/test_batched.py`` checks 1e-12 N·m a tick).
* :class:`~scara_pin.batch.adaptive.BatchedAdaptiveSliding`: the adaptive TSM, this TSM
  on a per-plant estimate θ̂ (11, B) with its clipped Slotine–Li update.
* :class:`~scara_pin.batch.implicit.BatchedImplicitSliding` (its own module): the implicit
  TSM (:mod:`scara_pin.control.implicit_sliding`) on this surface, its step plant by plant.

The controller's nominal robot must be the SCARA with the nominal arm lengths d2, d3
(the closed form's geometry). Every method is unchecked: the simulator passes finite float64
arrays of shape (4, B).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from ..control import registry
from ..control.adaptive_sliding import AdaptiveTerminalSlidingController
from ..control.computed_torque import ComputedTorqueController
from ..control.implicit_sliding import ImplicitTerminalSlidingController
from ..control.terminal_sliding import TerminalSlidingController, _band_coefficients
from ..exceptions import InvalidInputError
from ..model.parameters import D2, D3
from ..model.robot import Robot
from ..model.scara import scara_geometry
from ..model.scara_regressor import regressor, theta
from .adaptive import BatchedAdaptiveSliding
from .dynamics import batch_regressor, inverse_dynamics
from .implicit import BatchedImplicitSliding


def nominal_theta(robot: Robot, name: str = "controller") -> np.ndarray:
    """θ (11, 1) [kg·m², kg·m, kg] of a SCARA with the closed form's arm lengths.

    Raises InvalidInputError naming ``name`` for another geometry (NotAScaraError for another robot).
    """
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


# The contractions of the law over the joints or the columns of Y, as sums of element-wise
# products in a fixed order: each plant's bits then do not depend on the batch around it (a
# reduction such as einsum may group its terms by the array's size), so a robustness study's
# rows do not depend on its chunks.
def _transpose_times(y: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Yᵀ s, (11, B): Σ_i Y[i, k] s[i], i = 0 … 3 in order."""
    out = y[0] * s[0]
    for i in range(1, y.shape[0]):
        out = out + y[i] * s[i]
    return out


def _squares(x: np.ndarray) -> np.ndarray:
    """Σ_k x[k]², (B,), k in order."""
    out = x[0] * x[0]
    for k in range(1, x.shape[0]):
        out = out + x[k] * x[k]
    return out


def _times(y: np.ndarray, th: np.ndarray) -> np.ndarray:
    """Y θ, (4, B): Σ_k Y[:, k] θ[k], k = 0 … 10 in order (θ (11, 1) or (11, B))."""
    out = y[:, 0] * th[0]
    for k in range(1, y.shape[1]):
        out = out + y[:, k] * th[k]
    return out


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
        self.kp, self.kv, self.ki, self.dt = controller.kp, controller.kv, controller.ki, controller.dt
        self.integrates = bool(np.any(self.ki != 0))
        self._integral = None

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: every CTC (any gains, with or without K_i)."""
        return True

    def reset(self, batch: int) -> None:
        """Zero the integral of the error of ``batch`` plants."""
        self._integral = np.zeros((4, batch))

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ (4, B) [N·m | N] at measured q (4, B) [rad | m], q̇ (4, B) and the reference (4, 1) or (4, B)."""
        e = q_d - q
        a_cmd = a_d + _apply(self.kv, v_d - v) + _apply(self.kp, e)
        if self.integrates:
            self._integral = self._integral + e * self.dt
            a_cmd = a_cmd + _apply(self.ki, self._integral)
        return inverse_dynamics(q, v, a_cmd, self.theta0)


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
        self.sliding_variable = None

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: diagonal K and K_l."""
        return _diagonal(self.k) and _diagonal(self.k_linear)

    def reset(self, batch: int) -> None:
        """Forget the last sliding variable of ``batch`` plants."""
        self.sliding_variable = np.zeros((4, batch))

    def _phi(self, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(φ(q̃), φ'(q̃)), each (4, B): the power outside the ε band, the C¹ polynomial inside."""
        p = self.p
        if p == 1.0:
            return e, np.ones_like(e)
        ax = np.abs(e)
        a, b = self.band
        power = ax**p
        with np.errstate(divide="ignore"):
            slope = np.where(ax > 0, p * ax ** (p - 1.0), np.inf)
        phi = np.sign(e) * power
        inside = ax < self.epsilon
        if inside.any():
            phi = np.where(inside, a * e + b * e * ax, phi)
            slope = np.where(inside, a + 2.0 * b * ax, slope)
        return phi, slope

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ = Y θ0 + w − K s^r − K_l s, (4, B) [N·m | N] (Eqs. 11–12), reference (4, 1) or (4, B)."""
        return self._torque(q, v, q_d, v_d, a_d, self.theta0)[0]

    def references(
        self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, q̇r, q̈r), each (4, B): the explicit surface of TSM (Eqs. 5–10, the ε band)."""
        e = q - q_d
        ed = v - v_d
        phi, dphi = self._phi(e)
        v_r = v_d - self.alpha * e - self.lam * phi
        with np.errstate(invalid="ignore"):
            term = np.where((e == 0) & (ed == 0), 0.0, dphi * ed)
        a_r = a_d - self.alpha * ed - self.lam * term
        return v - v_r, v_r, a_r

    def _torque(self, q, v, q_d, v_d, a_d, th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
        """(τ, Y (4, 11, B)) of :meth:`torque` on the parameters ``th``, (11, 1) or (11, B).

        The law's one implementation, shared with
        :class:`~scara_pin.batch.adaptive.BatchedAdaptiveSliding`, which passes its θ̂.
        """
        s, v_r, a_r = self.references(q, v, q_d, v_d, a_d)
        self.sliding_variable = s
        mag = np.abs(s) if self.r == 1.0 else np.abs(s) ** self.r
        reach = _apply(self.k, np.sign(s) * mag)
        y = batch_regressor(q, v, v_r, a_r)
        if self.rho > 0:
            yts = _transpose_times(y, s)  # Yᵀs, (11, B)
            if self.mask is not None:
                yts = yts * self.mask
            denom = np.maximum(np.sqrt(_squares(yts)), self.boundary_layer)
            scale = np.divide(self.rho, denom, out=np.zeros_like(denom), where=denom > 0)
            th = th - yts * scale
        tau = _times(y, th) - reach
        if self._linear:
            tau = tau - _apply(self.k_linear, s)
        return tau, y


def _implicit(controller: ImplicitTerminalSlidingController) -> BatchedImplicitSliding:
    return BatchedImplicitSliding(controller, BatchedTerminalSliding(controller._surface))  # ρ = 0 there


def _adaptive(controller: AdaptiveTerminalSlidingController) -> BatchedAdaptiveSliding:
    return BatchedAdaptiveSliding(controller, BatchedTerminalSliding(controller))  # the TSM part on θ̂


#: The batch forms of the registry's laws (:attr:`scara_pin.control.registry.Law.batch`): the
#: key a law names → the batched law built from one of its single-run controllers.
BATCH_FORMS: Mapping[str, Callable[[Any], object]] = MappingProxyType(
    {"ctc": BatchedComputedTorque, "tsm": BatchedTerminalSliding, "itsm": _implicit, "atsm": _adaptive}
)


def batched_controller(
    controller: object,
) -> BatchedComputedTorque | BatchedTerminalSliding | BatchedImplicitSliding | BatchedAdaptiveSliding:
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
