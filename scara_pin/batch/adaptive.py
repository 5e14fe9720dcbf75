"""The adaptive terminal sliding law (ATSM) for B plants: the batched TSM on a per-plant estimate θ̂.

:class:`~scara_pin.control.adaptive_sliding.AdaptiveTerminalSlidingController` in batch. Each
plant b has its own estimate θ̂_b, the column b of an (11, B) array that :meth:`reset` sets to
θ0 (the controller's nominal base parameters); at tick k, as the single-run controller does,

    τ_k      = Y_k θ̂_k − K s_k^r − K_l s_k  (+ w, the robust term around θ̂_k, if ρ > 0)
    θ̂_{k+1} = clip(θ̂_k − T Γ Y_kᵀ s_k, θ_min, θ_max)

(T the controller's period, Γ diagonal, the clip element-wise; the module docstring of
:mod:`scara_pin.control.adaptive_sliding` derives the law and its box). The TSM part (s, q̇r, q̈r,
Y, the reaching and robust terms) is :class:`~scara_pin.batch.control.BatchedTerminalSliding`'s
one implementation, called with θ̂ in place of θ0; this module adds the update. The law is
composed with that object rather than derived from its class because
:func:`~scara_pin.batch.control.batched_controller`, which builds both, lives in that module
(a subclass here would make the two modules import each other).

The compiled engine runs the same law (:mod:`scara_pin.control.laws.atsm`, ``law == 3`` in
the kernel); :meth:`BatchedAdaptiveSliding.kernel_adaptation` gives it Γ's step and the box. Unchecked, as the
other batched laws: the simulator passes finite float64 (4, B) arrays.
"""

from __future__ import annotations

import numpy as np

from ..control.adaptive_sliding import AdaptiveTerminalSlidingController
from . import laws
from .laws import rows


class BatchedAdaptiveSliding:
    """:class:`~scara_pin.control.adaptive_sliding.AdaptiveTerminalSlidingController` for B plants.

    Args:
        controller: the single-run ATSM whose gains, Γ, box, period and θ0 are used (its
            ``record`` is not: the batched law keeps the current θ̂ only).
        sliding: the batched TSM of the same controller (a
            :class:`~scara_pin.batch.control.BatchedTerminalSliding`), whose arithmetic
            computes τ and Y.

    Attributes:
        name: the controller's name ("ATSM"); ``theta0``: θ0, (11, 1) [units of θ];
        ``step``: T diag(Γ), (11, 1) [(units of θ)²·s/J]; ``lower``, ``upper``: the box
        θ_min, θ_max, (11, 1); ``theta_hat``: the current θ̂, (11, B), after :meth:`reset`;
        ``sliding``: the TSM part.
    """

    #: The compiled kernel's number for this law (:mod:`scara_pin.batch.numba_engine`).
    KERNEL_LAW = 3

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: where it runs its TSM part."""
        return self.sliding.compiled()

    def kernel_adaptation(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T diag Γ, θ_min, θ_max), each (11,) and contiguous, as the compiled kernel takes them."""
        return self._box

    def __init__(self, controller: AdaptiveTerminalSlidingController, sliding: object) -> None:
        c = controller
        self.name = c.name
        self.sliding = sliding
        self.theta0 = c.theta0[:, None].copy()
        self.step = (c.dt * np.diag(c.gamma))[:, None]  # the single-run controller's _step, T diag(Γ)
        self.lower = c.theta_min[:, None].copy()
        self.upper = c.theta_max[:, None].copy()
        self._box = (self.step[:, 0].copy(), self.lower[:, 0].copy(), self.upper[:, 0].copy())
        self.theta_hat = None

    @property
    def sliding_variable(self) -> np.ndarray | None:
        """The last s, (4, B) [rad/s | m/s] (the TSM part's)."""
        return self.sliding.sliding_variable

    def reset(self, batch: int) -> None:
        """θ̂ = θ0 for each of ``batch`` plants; forget the last sliding variable."""
        self.sliding.reset(batch)
        self.theta_hat = np.repeat(self.theta0, batch, axis=1)

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ_k (4, B) [N·m | N] on θ̂_k, then θ̂_{k+1} (module docstring); reference (4, 1) or (4, B).

        One call advances θ̂ by one period, as
        :meth:`~scara_pin.control.adaptive_sliding.AdaptiveTerminalSlidingController.compute` does.
        """
        theta = self.theta_hat
        tau, y = self.sliding._torque(q, v, q_d, v_d, a_d, theta)
        b = q.shape[1]
        estimate = rows(theta, b)  # the single-run controller's update, plant by plant (laws.atsm)
        s = rows(self.sliding.sliding_variable, b)
        laws.atsm_adapt(s, np.ascontiguousarray(y.transpose(2, 0, 1)), *self._box, estimate)
        self.theta_hat = np.ascontiguousarray(estimate.T)
        return tau
