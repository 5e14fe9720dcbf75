"""Delay compensation by prediction: any controller, fed the state it will act on.

With ``delay_ticks = d`` (:mod:`scara_pin.sim.actuators`) the torque τ_k computed at t_k acts
over [t_{k+d}, t_{k+d+1}). :class:`Predictive` wraps a controller so that it computes τ_k for
the state at t_{k+d} instead of t_k: it integrates its *nominal* model from the measurement
x_k over the d periods [t_k, t_{k+d}) under the torques already in flight (its own outputs
τ_{k−d}, …, τ_{k−1}, held as the simulator's delay line holds them: τ_0 for the first d), with
the simulator's integrator (``substeps`` classical RK4 steps a period on ABA), and calls

    τ_k = controller.compute(t_{k+d}, x̂_{k+d}, reference(t_{k+d})).

This is the discrete state predictor of a known input delay (the rule behind a Smith
predictor). On the nominal plant with the exact state it restores the undelayed loop's
stability; its error is the model's (an uncertain plant) and the sensor's. The wrapper is the
same rule for every law (CTC, TSM, ITSM, ATSM), so no gain is retuned. Before the first
output exists, the in-flight torque is taken as the nominal inverse dynamics of the reference
at t_0 (RNEA(q_d, q̇_d, q̈_d)); it matters only for τ_0.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ..control.controller import Controller, ReferencePoint
from ..control.references import as_reference_point, reference_function
from ..exceptions import InvalidInputError
from ..model.dynamics import aba, rnea
from ..model.robot import Robot, as_robot


class Predictive:
    """A controller acting on its nominal prediction of the state ``delay`` periods ahead.

    Args:
        controller: the wrapped controller (its ``name`` gets the suffix ``"+pred"``).
        nominal: the controller's nominal robot (nq = nv), whose model predicts.
        reference: the run's reference (t [s] → ReferencePoint or (q_d, q̇_d, q̈_d)), evaluated
            at t_{k+d}; beyond its last time it is held at that time.
        dt: the controller period T [s], the simulator's.
        delay: d ≥ 1 [periods], the simulator's ``delay_ticks``.
        substeps: RK4 steps a period of the prediction (the simulator's default, 2).
        horizon: the last time [s] at which ``reference`` may be evaluated (default: no bound).
    """

    def __init__(
        self,
        controller: Controller,
        nominal: Robot,
        reference: object,
        *,
        dt: float,
        delay: int = 1,
        substeps: int = 2,
        horizon: float | None = None,
    ) -> None:
        as_robot("nominal", nominal)
        if nominal.model.nq != nominal.model.nv:
            raise InvalidInputError("nominal", nominal.name, "a robot with nq = nv (vector configurations)")
        if isinstance(delay, bool) or not isinstance(delay, int) or delay < 1:
            raise InvalidInputError("delay", delay, "an integer ≥ 1 [controller periods]")
        self.controller, self.nominal = controller, nominal
        self.name = f"{controller.name}+pred"
        self._ref = reference_function(reference)
        self.dt, self.delay, self.substeps, self.horizon = float(dt), delay, substeps, horizon
        self._line: deque[np.ndarray] | None = None

    @property
    def sliding_variable(self) -> np.ndarray | None:
        """The wrapped controller's sliding variable (at the predicted state), or None."""
        return getattr(self.controller, "sliding_variable", None)

    def reset(self) -> None:
        """Reset the wrapped controller and forget the torques in flight."""
        self.controller.reset()
        self._line = None

    def _reference(self, t: float) -> ReferencePoint:
        if self.horizon is not None:
            t = min(t, self.horizon)
        nq, nv = self.nominal.model.nq, self.nominal.model.nv
        return as_reference_point(self._ref(t), nq, nv, t)

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """τ_k for the predicted state at t + d·T, (nv,) [N·m | N] (module docstring).

        Args:
            t: time t_k [s].
            q: measured configuration (nq,) [rad | m].
            v: measured velocity (nv,) [rad/s | m/s].
            reference: the reference at t_k (unused: the wrapper evaluates its own at t_{k+d}).
        """
        model, data, nq = self.nominal.model, self.nominal.data, self.nominal.model.nq
        first = self._line is None
        if first:  # before any output: the reference's inverse dynamics at t_0
            ref0 = self._reference(t)
            in_flight = [rnea(model, data, ref0.q, ref0.v, ref0.a)] * self.delay
        else:
            in_flight = self._line
        h = self.dt / self.substeps
        x = np.concatenate((q, v))
        for tau in in_flight:  # the torques that act over [t_k, t_{k+d}), oldest first
            for _ in range(self.substeps):
                k1 = np.concatenate((x[nq:], aba(model, data, x[:nq], x[nq:], tau)))
                x2 = x + 0.5 * h * k1
                k2 = np.concatenate((x2[nq:], aba(model, data, x2[:nq], x2[nq:], tau)))
                x3 = x + 0.5 * h * k2
                k3 = np.concatenate((x3[nq:], aba(model, data, x3[:nq], x3[nq:], tau)))
                x4 = x + h * k3
                k4 = np.concatenate((x4[nq:], aba(model, data, x4[:nq], x4[nq:], tau)))
                x = x + (h / 6.0) * (k1 + k4 + 2.0 * (k2 + k3))
        t_ahead = t + self.delay * self.dt
        out = self.controller.compute(t_ahead, x[:nq], x[nq:], self._reference(t_ahead))
        if first:  # the simulator holds τ_0 for the first d periods
            self._line = deque([out] * self.delay)
        else:
            self._line.append(out)
            self._line.popleft()
        return out
