"""The linearised sampled loop: its spectral radius, the largest stable period, a check by simulation.

The loop. The controller runs every T with zero-order hold (:mod:`scara_pin.sim.simulator`):
at tick k it maps the measured x_k = (q_k, q̇_k) to τ_k, and the plant integrates
M q̈ + C q̇ + G = τ_k over [t_k, t_k + T] by ``substeps`` classical RK4 steps (the simulator's
integrator, same formulas). The one-tick map is

    x_{k+1} = Φ_T(x_k, τ(x_k)),

and the loop studied here is that map in **regulation at the workspace centre**
(:data:`~scara_pin.control.paths.PAPER_HOLD`, left elbow: q_d = q*, q̇_d = q̈_d = 0) on the
nominal plant, whose equilibrium is x* = (q*, 0), τ* = G(q*) for every law of the project
(there s = 0 and the error is 0). Its linearisation J = ∂Φ_T/∂x + ∂Φ_T/∂τ · ∂τ/∂x at x* is
taken by central finite differences of the composed map, step ``step`` (default 1e-8 rad,
rad/s: well inside the ε band of the surface, 1e-4, so the band polynomial's quadratic term
costs a relative 1e-5 at most). The loop is *linearly stable* at T when the spectral radius
ρ(J) < 1; the **stability limit** is

    T* = sup {T : ρ(J(T')) < 1 for every T' in [T_low, T]},

the end of the stable interval that starts at small periods: scanned on a geometric grid of
``points`` periods in [T_low, T_high], then bisected between the last stable and the first
unstable grid period to a relative width ``tolerance``. T* = 0 when the loop is unstable at
T_low already; T* = T_high (``bounded`` false) when it is stable over the whole scan.

What "the law's slope" is, law by law (:func:`linearised_law`):

* CTC: differentiable; its own ``compute`` (an integral gain K_i ≠ 0 is refused: the loop
  would have another state).
* Explicit TSM (and GFTSM): inside the band |q̃_i| < ε the surface φ has the finite slope
  (2 − p) ε^(p−1) (6.31 for p = 9/11, ε = 1e-4), but the reaching term −K sig(s)^r with
  r < 1 has an *infinite* slope at s = 0, and the robust term −ρ Y Yᵀs/‖Yᵀs‖ (ρ > 0, no
  boundary layer) is discontinuous there. Such a law has no linearisation: ρ(J) = ∞, the
  equilibrium is unstable under sampling at **every** T > 0 (a period-2 limit cycle whose
  amplitude grows with T; :func:`~scara_pin.study.limit_check.regulation_run` measures it). With r = 1, ρ = 0 and ε > 0
  (e.g. the adaptive TSM's default) the law is differentiable and its ``compute`` is used.
* Implicit TSM (ITSM, :mod:`~scara_pin.control.implicit_sliding`): τ = Y θ0 + M̂ (σ − s_k)/T
  with σ(s_k) the minimiser of F. For r < 1, σ = o(‖s‖): F(σ) ≤ F(0) = ½ sᵀM̂s and
  F(σ) ≥ T Σ k_i |σ_i|^(r+1)/(r+1) give |σ_i| ≤ ((r+1) sᵀM̂s / (2 T k_i))^(1/(r+1)) =
  O(‖s‖^(2/(r+1))), whatever ρ ≥ 0. So dσ/ds = 0 at s = 0 and the linearised ITSM is the
  *deadbeat* law τ = Y θ0 − M̂ s/T (it predicts s_{k+1} = 0), with the explicit surface
  linearised in its ε band. For a unit double integrator with the surface slope λ this gives
  the characteristic polynomial z² − (1 − 3c/2) z − c/2, c = T λ: stable iff T λ < 1. The
  linearisation holds only while σ ≪ s, i.e. |s_i| ≪ s*_i = (T k_i / M̂_ii)^(1/(1−r)); above
  s* the step is close to the explicit law's slow reaching, which is stabilising. So above T*
  the instability saturates in a cycle of size ~ s*, which is tiny for an inertia M̂_ii ≫ T k_i
  (docs/sampling.md gives the numbers). With r = 1 and ρ = 0 the step is linear,
  σ = (M̂ + T (K + K_l))⁻¹ M̂ s, and the controller's own ``compute`` is used; r = 1 with ρ > 0
  is refused (σ(s) is piecewise linear, with no derivative at s = 0).
* Adaptive TSM: the explicit law at θ̂ = θ0 (reset before each evaluation), and the
  estimate is part of the loop's state: θ̂_{k+1} = θ̂_k − T Γ Yᵀ s linearises to
  δθ̂_{k+1} = δθ̂_k − T Γ Y*ᵀ (∂s/∂x) δx and feeds τ through Y* δθ̂, Y* = Y(q*, 0, 0, 0). Only
  the components with a non-zero column of Y* (at the hold: the gravity column) and an
  open box (θ_min,i < θ_max,i, Γ_ii > 0) enter J; the others neither move x nor are moved by
  it at first order (eigenvalues 1 of a decoupled block: a drift of θ̂ that the box bounds),
  so they are left out.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import real_scalar
from ..control import registry
from ..control.controller import Controller, ReferencePoint
from ..control.paths import PAPER_HOLD
from ..control.references import JointReference
from ..exceptions import InvalidInputError
from ..model.dynamics import aba
from ..model.robot import Robot, as_robot
from ..sim.simulator import DEFAULT_SUBSTEPS

#: Finite-difference step of the tick map's Jacobian [rad, rad/s | m, m/s].
DIFFERENCE_STEP = 1e-8

Law = Callable[[np.ndarray, np.ndarray, ReferencePoint], np.ndarray]
ControllerFactory = Callable[[Robot, float], Controller]


def _positive(name: str, value: object, unit: str = "[s]") -> float:
    x = real_scalar(name, value, f"a finite number > 0 {unit}")
    if not (math.isfinite(x) and x > 0):
        raise InvalidInputError(name, value, f"a finite number > 0 {unit}")
    return x


def hold_reference(nominal: Robot, elbow: str = "left") -> ReferencePoint:
    """The regulation reference at the workspace centre: (q*, 0, 0), q* by IK of PAPER_HOLD.

    Args:
        nominal: the nominal SCARA.
        elbow: the IK branch, ``"left"`` (the paper scenarios' main reading) or ``"right"``.

    Returns:
        The :class:`~scara_pin.control.controller.ReferencePoint` (q* (nq,) [rad | m], 0, 0).
    """
    as_robot("nominal", nominal)
    q, v, a = JointReference(robot=nominal, path=PAPER_HOLD, elbow=elbow)(0.0)
    return ReferencePoint(q=np.array(q, float), v=np.zeros_like(v), a=np.zeros_like(a))


def linearised_law(controller: Controller, nominal: Robot) -> tuple[Law | None, str]:
    """The law whose derivative at the equilibrium is the controller's linearisation (module docstring).

    Found through the law registry (:func:`scara_pin.control.registry.law_of`): each law
    states its linearisation at s = 0 where it defines it (e.g.
    :func:`scara_pin.control.terminal_sliding.linearisation`), or that it has none.

    Args:
        controller: the controller (built for the period being studied).
        nominal: its nominal robot.

    Returns:
        (law, how): ``law(q, v, reference)`` → τ (nv,) [N·m | N], or None when the law has no
        linearisation at s = 0 (then ``how`` says why: ρ(J) = ∞).

    Raises:
        InvalidInputError: a controller of no registered law, or one its law cannot linearise
            (a CTC with an integral gain, an ITSM with r = 1 and ρ > 0).
    """
    as_robot("nominal", nominal)
    law = registry.law_of(controller)
    if law is None:
        expected = f"a controller of a registered law {list(registry.catalogue())}"
        raise InvalidInputError("controller", controller, expected)
    if law.linearise is None:
        return None, f"the law {law.family} states no linearisation"
    return law.linearise(controller, nominal)


def _tick(model: pin.Model, data: pin.Data, x: np.ndarray, tau: np.ndarray, dt: float, substeps: int) -> np.ndarray:
    """Φ_T(x, τ): ``substeps`` classical RK4 steps with τ held (the simulator's formulas, nq = nv)."""
    n = model.nq
    h = dt / substeps

    def f(y: np.ndarray) -> np.ndarray:
        return np.concatenate((y[n:], aba(model, data, y[:n], y[n:], tau)))

    for _ in range(substeps):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + (h / 6.0) * (k1 + k4 + 2.0 * (k2 + k3))
    return x


def tick_jacobian(
    controller: Controller,
    nominal: Robot,
    dt: float,
    *,
    reference: ReferencePoint | None = None,
    substeps: int = DEFAULT_SUBSTEPS,
    step: float = DIFFERENCE_STEP,
) -> np.ndarray | None:
    """J, the linearised one-tick map of the sampled loop at the hold (module docstring).

    Args:
        controller: the controller built for period ``dt``.
        nominal: the nominal SCARA, also the plant.
        dt: the period T [s].
        reference: the regulation reference (default :func:`hold_reference`).
        substeps: RK4 steps a tick, as in the simulator.
        step: the finite-difference step [rad, rad/s | m, m/s].

    Returns:
        J, (2 nv + a, 2 nv + a) with a the adapted parameters in the loop (0 but for the
        adaptive TSM), or None when the law has no linearisation (:func:`linearised_law`).

    Raises:
        InvalidInputError: a non-positive ``dt`` or ``step``, a robot with nq ≠ nv.
    """
    as_robot("nominal", nominal)
    dt = _positive("dt", dt)
    step = _positive("step", step, "[rad | m]")
    model, data = nominal.model, nominal.data
    if model.nq != model.nv:
        raise InvalidInputError("nominal", nominal, "a robot with nq = nv (no free-flyer)")
    ref = hold_reference(nominal) if reference is None else reference
    law, _ = linearised_law(controller, nominal)
    if law is None:
        return None
    n = model.nv
    x0 = np.concatenate((ref.q, np.zeros(n)))
    cols, s_cols = [], []
    sliding = registry.law_of(controller).adapts  # θ̂ in the loop's state
    for i in range(2 * n):
        e = np.zeros(2 * n)
        e[i] = step
        xp, xm = x0 + e, x0 - e
        up, um = law(xp[:n], xp[n:], ref), law(xm[:n], xm[n:], ref)
        cols.append((_tick(model, data, xp, up, dt, substeps) - _tick(model, data, xm, um, dt, substeps)) / (2 * step))
        if sliding:
            sp = controller.references(xp[:n], xp[n:], ref)[0]
            sm = controller.references(xm[:n], xm[n:], ref)[0]
            s_cols.append((sp - sm) / (2 * step))
    jac = np.column_stack(cols)
    if not sliding:
        return jac
    return _with_adaptation(controller, nominal, jac, np.column_stack(s_cols), ref, dt, substeps, step)


def _with_adaptation(
    ctrl: Controller,
    nominal: Robot,
    jac: np.ndarray,
    s_x: np.ndarray,
    ref: ReferencePoint,
    dt: float,
    substeps: int,
    step: float,
) -> np.ndarray:
    """J augmented with the adapted parameters that enter the loop at first order (module docstring)."""
    model, data = nominal.model, nominal.data
    n = model.nv
    zero = np.zeros(n)
    y_star = np.asarray(ctrl.regressor(ref.q, zero, zero, zero))
    gamma = np.diag(ctrl.gamma)
    active = np.flatnonzero((np.abs(y_star).max(axis=0) > 0) & (ctrl.theta_max > ctrl.theta_min) & (gamma > 0))
    x0 = np.concatenate((ref.q, zero))
    ctrl.reset()
    tau0 = ctrl.compute(0.0, ref.q, zero, ref)
    cols = []  # ∂Φ/∂τ · Y* e_j for the active columns j
    for j in active:
        d = y_star[:, j] * step
        plus = _tick(model, data, x0, tau0 + d, dt, substeps)
        minus = _tick(model, data, x0, tau0 - d, dt, substeps)
        cols.append((plus - minus) / (2 * step))
    a = len(active)
    top = np.column_stack([jac] + cols) if a else jac
    bottom = np.hstack((-dt * (gamma[active, None] * y_star[:, active].T) @ s_x, np.eye(a)))
    return np.vstack((top, bottom))


def spectral_radius(
    factory: ControllerFactory, nominal: Robot, dt: float, *, substeps: int = DEFAULT_SUBSTEPS
) -> float:
    """ρ(J) of the loop at period ``dt`` (module docstring); ∞ for a law with no linearisation.

    Args:
        factory: (nominal, dt) → the controller for that period.
        nominal: the nominal SCARA, also the plant.
        dt: the period T [s].
        substeps: RK4 steps a tick.
    """
    as_robot("nominal", nominal)
    jac = tick_jacobian(factory(nominal, dt), nominal, dt, substeps=substeps)
    return math.inf if jac is None else float(np.abs(np.linalg.eigvals(jac)).max())


@dataclass(frozen=True, kw_only=True)
class StabilityLimit:
    """The largest stable period of one controller's linearised loop (module docstring).

    Attributes:
        period: T* [s]; 0 when unstable at every period scanned.
        bounded: False when the loop is stable up to the top of the scan (T* is a lower bound).
        radius_below: ρ(J) at T* (< 1 unless T* = 0); radius_above: ρ(J) just above T*.
        joint: the joint whose velocity dominates the unstable mode just above T* (0-based), or None.
        how: what was linearised (:func:`linearised_law`).
    """

    period: float
    bounded: bool
    radius_below: float
    radius_above: float
    joint: int | None
    how: str


def largest_stable_period(
    radius: Callable[[float], float], low: float, high: float, *, points: int = 25, tolerance: float = 1e-3
) -> tuple[float, bool, float, float, float]:
    """The end of the interval [low, T*) on which ``radius`` < 1: a geometric scan, then bisection.

    The scan visits ``points`` periods from ``low`` to ``high`` (geometric); the first with
    radius ≥ 1 and the stable one before it bracket T*, halved until the bracket's width is
    at most ``tolerance`` × its lower end (module docstring).

    Args:
        radius: T [s] → the spectral radius ρ(J(T)) (∞ allowed).
        low: the smallest period [s], > 0.
        high: the largest [s], > low.
        points: scan periods, ≥ 2.
        tolerance: relative width of the final bracket, in (0, 1).

    Returns:
        (T*, bounded, ρ at T*, ρ at the bracket's upper end, the bracket's upper end) [s, -, -, -, s];
        (0, True, ρ(low), ρ(low), low) when unstable at ``low``; (high, False, ρ(high), NaN,
        high) when stable over the whole scan.

    Raises:
        InvalidInputError: non-positive or unordered bounds, ``points`` < 2, ``tolerance`` out of (0, 1).
    """
    low, high = _positive("low", low), _positive("high", high)
    if not high > low:
        raise InvalidInputError("high", high, f"a period above low = {low:g} s")
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise InvalidInputError("points", points, "an integer ≥ 2")
    tolerance = real_scalar("tolerance", tolerance, "a relative width in (0, 1)")
    if not 0 < tolerance < 1:
        raise InvalidInputError("tolerance", tolerance, "a relative width in (0, 1)")
    r_low = radius(low)
    if not r_low < 1:
        return 0.0, True, r_low, r_low, low
    lo, r_lo, hi, r_hi = low, r_low, None, math.nan
    for t in np.geomspace(low, high, points)[1:].tolist():
        r = radius(t)
        if not r < 1:
            hi, r_hi = t, r
            break
        lo, r_lo = t, r
    if hi is None:
        return high, False, r_lo, math.nan, high
    while hi - lo > tolerance * lo:
        mid = 0.5 * (lo + hi)
        r = radius(mid)
        if r < 1:
            lo, r_lo = mid, r
        else:
            hi, r_hi = mid, r
    return lo, True, r_lo, r_hi, hi


def stability_limit(
    factory: ControllerFactory,
    nominal: Robot,
    *,
    low: float = 5e-5,
    high: float = 5e-3,
    points: int = 25,
    tolerance: float = 1e-3,
    substeps: int = DEFAULT_SUBSTEPS,
) -> StabilityLimit:
    """T*, the end of the stable interval of the linearised loop from ``low`` up (module docstring).

    Args:
        factory: (nominal, dt) → the controller for that period.
        nominal: the nominal SCARA, also the plant.
        low: T_low, the smallest period scanned [s].
        high: T_high > T_low, the largest [s].
        points: periods of the geometric scan grid, ≥ 2.
        tolerance: relative width of the final bracket, in (0, 1).
        substeps: RK4 steps a tick.

    Raises:
        InvalidInputError: non-positive or unordered bounds, ``points`` < 2, ``tolerance`` out of (0, 1).
    """
    as_robot("nominal", nominal)
    _, how = linearised_law(factory(nominal, _positive("low", low)), nominal)

    def radius(t: float) -> float:
        return spectral_radius(factory, nominal, t, substeps=substeps)

    period, bounded, r_lo, r_hi, hi = largest_stable_period(radius, low, high, points=points, tolerance=tolerance)
    if period == 0 or not bounded:
        return StabilityLimit(period=period, bounded=bounded, radius_below=r_lo, radius_above=r_hi, joint=None, how=how)
    jac = tick_jacobian(factory(nominal, hi), nominal, hi, substeps=substeps)
    w, vec = np.linalg.eig(jac)
    n = nominal.nv
    joint = int(np.argmax(np.abs(vec[n : 2 * n, int(np.argmax(np.abs(w)))])))
    return StabilityLimit(period=period, bounded=True, radius_below=r_lo, radius_above=r_hi, joint=joint, how=how)


__all__ = [
    "DIFFERENCE_STEP",
    "ControllerFactory",
    "StabilityLimit",
    "hold_reference",
    "largest_stable_period",
    "linearised_law",
    "spectral_radius",
    "stability_limit",
    "tick_jacobian",
]
