"""The implicit terminal sliding law (ITSM) for B SCARA plants: the surface vectorised, the step per plant.

:class:`BatchedImplicitSliding` is
:class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController` on joint-major
(4, B) arrays, built from a single-run controller (its gains, θ0, p, r, ε, ρ, robust columns,
tolerance and iteration limits, so the law has one set of parameters):

    τ = Y θ0 + M̂ (σ − s_k) / T,   σ = argmin F (implicit_sliding, Eqs. 1–2),

with s_k, q̇r, q̈r the explicit surface's (the ε band of
:class:`~scara_pin.batch.control.BatchedTerminalSliding`), Y the batched closed-form
regressor and M̂ the closed form of the nominal model
(:func:`~scara_pin.batch.dynamics.mass_matrix`, Pinocchio's CRBA in the single-run law;
they agree to rounding).

Why the step stays per plant on this engine. σ comes from
:func:`scara_pin.control.implicit_step.solve_unchecked`, the single-run solver itself, called
once per plant and tick: the step branches plant by plant (σ = 0 in closed form on the sliding
set, a reduced problem on the null set of Yᵀ, damped Newton with a line search whose length
differs per plant, the λ-root fallback), so a vectorised Newton would be a second copy of that
logic with masks at every branch, to be kept in step with the first; here the math has one
source and the numba engine (:mod:`scara_pin.control.laws.implicit`, compiled) is the fast path. The cost:
about 10⁴ plant-ticks/s (docs/batched.md).

A plant whose step does not converge (:class:`~scara_pin.exceptions.ImplicitSolverError`) gets
a NaN torque and its flag in :attr:`BatchedImplicitSliding.unconverged`; the simulator records
it as that plant's divergence ("implicit step did not converge") and the others go on.
"""

from __future__ import annotations

import numpy as np

from ..control.implicit_sliding import ImplicitTerminalSlidingController
from ..control.implicit_step import solve_unchecked
from ..control.laws import implicit
from ..exceptions import ImplicitSolverError, InvalidInputError
from ..model.scara_regressor import regressor
from . import laws
from .dynamics import batch_regressor, mass_matrix
from .laws import rows


class BatchedImplicitSliding:
    """:class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController` for B plants.

    Its regressor must be :func:`scara_pin.model.scara_regressor.regressor` (or none: the nominal
    term is then the nominal model's closed form, the same M̂ q̈r + Ĉ q̇r + Ĝ).

    Args:
        controller: the single-run ITSM whose gains, solver settings and nominal model are used.
        surface: the :class:`~scara_pin.batch.control.BatchedTerminalSliding` of the
            controller's surface (K, Λ, α, p, ε; ρ = 0), whose ε band this law uses;
            ``batched_controller`` builds it (this module cannot import that one: it imports this).

    Attributes:
        name: the controller's name ("ITSM", "ITSM-tuned", …).
        theta0: θ0 (11, 1) of the nominal term Y θ0 [kg·m², kg·m, kg].
        theta_model: θ̂ (11, 1) of the nominal robot, for M̂.
        k_diag: K's diagonal (4,) [N·m/(rad/s)^r]; ``k_linear``: K_l (4, 4) [N·m·s/rad].
        columns: the robust columns (indices into the 11 of Y), or None for all of them.
        sliding_variable, predicted: the last s_k and σ, (4, B) [rad/s | m/s].
        iterations: the last tick's Newton iterations per plant, (B,).
        unconverged: the last tick's plants whose step did not converge, (B,) bool.
    """

    #: The compiled kernel's number for this law (:mod:`scara_pin.batch.numba_engine`).
    KERNEL_LAW = 2

    def compiled(self) -> bool:
        """Whether the compiled kernel runs this law: every variant (:mod:`scara_pin.control.laws.implicit`)."""
        return True

    def __init__(self, controller: ImplicitTerminalSlidingController, surface: object) -> None:
        c = controller
        if c.regressor is not None and c.regressor is not regressor:
            raise InvalidInputError("controller", c.regressor, "an ITSM on scara_regressor.regressor (the closed form)")
        self.name = c.name
        self.surface = surface
        self.theta_model = surface.theta0.copy()  # the surface has no θ0 of its own: the nominal robot's
        self.theta0 = (self.theta_model if c.theta0 is None else c.theta0[:, None]).copy()
        self.p, self.r, self.epsilon = c.p, c.r, c.epsilon
        self.k_diag = c.k_diag.copy()
        self.k_linear = c.k_linear.copy()
        self._kl = c.k_linear if np.any(c.k_linear) else None
        self.rho, self.dt = c.rho, c.dt
        self.tolerance, self.max_iterations = c.tolerance, c.max_iterations
        every = c.robust_columns is None or len(c.robust_columns) == self.theta0.shape[0]
        self.columns = None if every else list(c.robust_columns)
        self.mask = np.ones((11, 1))
        if self.columns is not None:
            self.mask[:] = 0.0
            self.mask[self.columns] = 1.0
        self.sliding_variable = self.predicted = None
        self.iterations = self.unconverged = None

    def reset(self, batch: int) -> None:
        """Forget the last step of ``batch`` plants."""
        self.sliding_variable = np.zeros((4, batch))
        self.predicted = np.zeros((4, batch))
        self.iterations = np.zeros(batch, dtype=np.int64)
        self.unconverged = np.zeros(batch, dtype=bool)
        self._work = [implicit.workspace(4, 11) for _ in range(batch)]  # each plant's, its last σ

    def references(
        self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, q̇r, q̈r), each (4, B): the explicit surface of TSM (Eqs. 5–10, the ε band), the surface's."""
        return self.surface.references(q, v, q_d, v_d, a_d)

    def torque(self, q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """τ = Y θ0 + M̂ (σ − s_k)/T, (4, B) [N·m | N]; NaN where the step did not converge.

        Args:
            q: measured configurations (4, B) [rad | m].
            v: measured velocities (4, B) [rad/s | m/s].
            q_d: reference q_d (4, 1) or (4, B) [rad | m].
            v_d: reference q̇_d, as q_d [rad/s | m/s].
            a_d: reference q̈_d, as q_d [rad/s² | m/s²].
        """
        s, v_r, a_r = self.references(q, v, q_d, v_d, a_d)
        y = batch_regressor(q, v, v_r, a_r)
        b = q.shape[1]
        model, sig = np.empty((b, 4)), np.empty((b, 4))  # Y θ0, as the single-run law sums it (laws.tsm)
        y_rows = np.ascontiguousarray(y.transpose(2, 0, 1))
        laws.tsm_model(y_rows, rows(self.theta0, b), rows(s, b), np.ones(11), 0.0, 0.0, 1.0, model, sig)
        tau = np.ascontiguousarray(model.T)
        m11, m12, m13, m22, m23, m33, m44 = (np.broadcast_to(e, (b,)) for e in mass_matrix(q, self.theta_model))
        zero = np.zeros(b)
        mass = np.array([[m11, m12, m13, zero], [m12, m22, m23, zero], [m13, m23, m33, zero], [zero, zero, zero, m44]])
        sigma = np.empty((4, b))
        self.iterations = np.zeros(b, dtype=np.int64)
        self.unconverged = np.zeros(b, dtype=bool)
        robust = self.rho > 0
        for i in range(b):
            yi = None
            if robust:  # Y_c: the robust columns kept, the others zero (as the kernel's)
                yi = y[:, :, i] if self.columns is None else y[:, :, i] * self.mask[:, 0]
            if not np.all(np.isfinite(s[:, i])) or (robust and not np.all(np.isfinite(yi))):
                sigma[:, i] = np.nan  # a non-finite measurement: the simulator reports the torque
                continue
            try:
                step = solve_unchecked(
                    mass[:, :, i], s[:, i], self.dt, self.k_diag, self.r, self._kl, yi, self.rho,
                    self.tolerance, self.max_iterations, self._work[i],
                )  # fmt: skip
            except ImplicitSolverError as err:
                sigma[:, i] = np.nan
                self.unconverged[i] = True
                self.iterations[i] = err.iterations
                continue
            sigma[:, i] = step.sigma
            self.iterations[i] = step.iterations
        self.sliding_variable, self.predicted = s, sigma
        return tau + np.einsum("ijb,jb->ib", mass, sigma - s) / self.dt


__all__ = ["BatchedImplicitSliding"]
