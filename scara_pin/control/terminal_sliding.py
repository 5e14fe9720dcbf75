"""Terminal sliding mode control (the paper's Eqs. 5–12, after Tang 1998, its ref. [6]).

With the tracking error q̃ = q − q_d and the odd-ratio power x^p := sign(x)|x|^p:

    s    = q̃̇ + Λ φ(q̃)                          sliding variable (Eq. 5, φ(x) = x^p)
    q̇r  = q̇_d − Λ φ(q̃)                        so that s = q̇ − q̇r
    q̈r  = q̈_d − Λ φ'(q̃) q̃̇                    (φ'(x) = p |x|^(p−1))
    τ    = Y(q, q̇, q̇r, q̈r) θ0 + w − K s^r       (Eq. 11)
    w    = −ρ Y Yᵀs / ‖Yᵀs‖  if ‖Yᵀs‖ > 0, else 0  (Eq. 12, Spong's robust term)

with Y θ0 = M̂(q) q̈r + Ĉ(q, q̇) q̇r + Ĝ(q) on the controller's nominal model. p = r = 1 is the
linear sliding mode. ρ ≥ ‖θ0 − θ‖ makes V = ½ sᵀ M s decrease: V̇ ≤ −sᵀ K s^r.

Beyond the paper, its named future work: the global fast terminal sliding mode of Yu & Man
(2002, its ref. [12]) adds a linear term to the surface and to the reaching law,

    s = q̃̇ + α q̃ + Λ q̃^p,     τ = Y θ0 + w − K s^r − K_l s,

so that far from the surface (and from q̃ = 0) the linear terms dominate and convergence is
exponential, near it the power terms, and on the surface each error reaches zero at
t_s = ln((α |q̃(0)|^(1−p) + λ)/λ) / (α (1 − p)), faster than Eq. (8)'s |q̃(0)|^(1−p)/(λ(1 − p)).
``alpha = k_linear = 0`` is the paper's law.

The singularity of q̈r
---------------------
For 1/2 < p < 1, φ'(x) = p|x|^(p−1) is unbounded as x → 0: q̈r blows up when an error
crosses zero with non-zero velocity. Rule used here (documented in docs/controllers.md): inside
|q̃_i| < ε the power is replaced by the odd polynomial that meets it with equal value and
slope at ε,

    φ(x) = (2 − p) ε^(p−1) x + (p − 1) ε^(p−2) x|x|,     |x| < ε,

so φ is C¹, φ' is bounded by (2 − p) ε^(p−1) and q̈r stays the exact time derivative of q̇r
(the sliding manifold s = 0 is still invariant, with linear convergence inside the ε band).
ε = 0 gives the pure law: at q̃_i = 0 with q̃̇_i = 0 the term is taken as 0 (the limit on the
manifold q̃_i ≡ 0); at q̃_i = 0 with q̃̇_i ≠ 0 it is infinite, the torque is non-finite and the
simulator stops with an error saying when and which joint.

The robust term is discontinuous at Yᵀs = 0; ``boundary_layer`` > 0 replaces Yᵀs/‖Yᵀs‖ by
Yᵀs / max(‖Yᵀs‖, boundary_layer) (default 0: the paper's law).

Which columns the robust term carries: ``robust_columns`` (indices, or names of
:data:`scara_pin.model.scara_regressor.COLUMNS`) keeps only the columns c of Y in it,
w = −ρ Y_c Y_cᵀs / ‖Y_cᵀs‖ (Y_c the columns c; ρ then bounds ‖θ0,c − θ_c‖ only). Default None:
every column, the paper's law, bit for bit (docs/controllers.md, "The robust term's columns").

Cost of a step
--------------
:meth:`TerminalSlidingController.compute` is the simulator's 1 kHz hot path
(``benchmarks/bench_core.py`` measures it against one ``pin.rnea`` call). It does not
re-validate its inputs (the contract of :class:`~scara_pin.control.controller.Controller`);
the joint-wise part of the law (the errors, φ, φ', q̇r, q̈r, s, K s^r for a diagonal K) runs
on Python floats, which for a handful of joints is several times cheaper than a dozen numpy
calls on 4-vectors, and a regressor with an ``unchecked`` attribute (as
:func:`scara_pin.model.scara_regressor.regressor` has) is called through it, on lists. The
powers |q̃|^p, |q̃|^(p−1), |s|^r are libm's ``pow`` (:func:`_phi`), which differs
from numpy's SIMD ``power`` in the last bit for some arguments; every other operation is the
same IEEE operation as the element-wise numpy law. The chattering reproduction runs amplify
such a last-bit difference into their printed digits (docs/controllers.md, "Cost").
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import real_array
from ..exceptions import GainError, NonFiniteError, NotAScaraError
from ..model import scara_regressor
from ..model.dynamics import reference_torque
from ..model.parameters import D2, D3
from ..model.reduction import base_regressor_function
from ..model.robot import Robot, as_robot
from ..model.scara import load_scara, scara_geometry
from ..model.scara_regressor import COLUMNS
from .controller import (
    CheckedCall,
    Controller,
    ReferencePoint,
    diagonal_gain,
    exponent,
    memoryless,
    nominal_robot,
    nonnegative,
)
from .laws import tsm
from .registry import Law, StateLaw, register

#: The paper's reaching gain K per joint (Section 4) [N·m/(rad/s)^r for joints 1–3, N/(m/s)^r for joint 4].
PAPER_K = (100.0, 50.0, 20.0, 100.0)
#: The paper's surface gain Λ per joint (Section 4) [rad^(1−p)/s for joints 1–3, m^(1−p)/s for joint 4].
PAPER_LAMBDA = (120.0, 30.0, 15.0, 100.0)
#: The paper's robust gain ρ (Section 4), the bound on ‖θ0 − θ‖ [units of θ: kg·m², kg·m, kg].
PAPER_RHO = 0.045
#: The paper's exponent p of the sliding surface (Section 4), 1/2 < p ≤ 1 [dimensionless].
PAPER_P = 9.0 / 11.0
#: The paper's exponent r of the reaching term (Section 4), 0 < r ≤ 1 [dimensionless].
PAPER_R = 9.0 / 11.0

#: α of the global fast terminal surface (Yu & Man 2002) of the catalogue's "GFTSM" [1/s];
#: chosen by a sweep (docs/reproduction.md): larger α lowers the circle's stationary error
#: slowly (8.3e-7 m at 0, 6.4e-7 m at 20, 4.7e-7 m at 50) and raises the peak torque.
GFTSM_ALPHA = 20.0

#: Default half-width of the band around q̃_i = 0 where the power law is replaced [rad | m].
DEFAULT_EPSILON = 1e-4

RegressorFn = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def _is_diagonal(gain: np.ndarray) -> bool:
    return bool(np.array_equal(gain, np.diag(np.diag(gain))))


def _band_coefficients(p: float, epsilon: float) -> tuple[float, float]:
    """(a, b) of the band polynomial φ(x) = a x + b x|x| for |x| < ε (module docstring)."""
    if p == 1.0:  # the linear law: φ(x) = x everywhere, no band needed
        return 1.0, 0.0
    if epsilon > 0:
        try:
            return (2.0 - p) * epsilon ** (p - 1.0), (p - 1.0) * epsilon ** (p - 2.0)
        except OverflowError:  # ε^(p−2) beyond float64 for a tiny ε
            raise GainError(
                "epsilon", epsilon, f"a band half-width whose polynomial is finite in float64 for p = {p:g}"
            ) from None
    return 0.0, 0.0


def terminal_power(x: np.ndarray, p: float, epsilon: float) -> tuple[np.ndarray, np.ndarray]:
    """(φ(x), φ'(x)) element-wise: sign(x)|x|^p outside |x| < ε, the C¹ polynomial inside.

    Args:
        x: errors, any shape [rad | m].
        p: exponent in (1/2, 1].
        epsilon: half-width of the band ≥ 0 [rad | m]; 0 gives the pure power (φ'(0) = ∞).

    Returns:
        (φ, φ'), each of x's shape.

    Raises:
        ~scara_pin.exceptions.InvalidInputError: ``x`` not finite reals (NonFiniteError for NaN
            or ±inf); ``p`` or ``epsilon`` out of range (GainError).
    """
    arr = real_array("x", x, "finite errors [rad | m]")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError("x", x, "finite errors [rad | m]")
    p = exponent("p", p, 0.5, 1.0)
    epsilon = nonnegative("epsilon", epsilon)
    band = _band_coefficients(p, epsilon)
    flat = np.ascontiguousarray(arr, dtype=float).ravel()
    phi, dphi = np.empty_like(flat), np.empty_like(flat)
    tsm.powers_exact(flat, p, epsilon, *band, phi, dphi)  # the law's own φ (laws.tsm.power)
    return phi.reshape(arr.shape), dphi.reshape(arr.shape)


def _theta0(robot: Robot, regressor: RegressorFn, theta0: object) -> np.ndarray:
    """θ0 as a new finite (m,) array, m the number of columns of Y at the neutral state, or GainError."""
    expected = "finite base parameters θ0, shape (m,) for the regressor's m columns"
    theta = real_array("theta0", theta0, expected, error=GainError)
    zero = np.zeros(robot.nv)
    y = np.asarray(regressor(pin.neutral(robot.model), zero, zero, zero))
    if y.ndim != 2 or y.shape[0] != robot.nv:
        raise GainError("regressor", regressor, f"a regressor returning (nv, m) = ({robot.nv}, m)", f"shape {y.shape}")
    m = y.shape[1]
    if theta.shape != (m,):
        raise GainError("theta0", theta0, expected, f"shape {theta.shape}, the regressor has {m} columns")
    if not np.all(np.isfinite(theta)):
        raise GainError("theta0", theta0, expected, "non-finite entries")
    return theta


def robust_column_indices(value: object, m: int) -> tuple[int, ...]:
    """The columns the robust term carries (module docstring), as sorted unique indices in [0, m).

    Args:
        value: a non-empty sequence of column indices in [0, m), or of names of
            :data:`scara_pin.model.scara_regressor.COLUMNS` (names only for a regressor with
            those ``len(COLUMNS)`` columns); no repeats.
        m: the regressor's number of columns.

    Returns:
        The indices, ascending.

    Raises:
        ~scara_pin.exceptions.GainError: anything else, naming ``robust_columns``.
    """
    expected = f"a non-empty sequence of distinct column indices in [0, {m}) or names of {list(COLUMNS)}"
    if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
        raise GainError("robust_columns", value, expected)
    out = []
    for item in value:
        if isinstance(item, str):
            if m != len(COLUMNS) or item not in COLUMNS:
                raise GainError("robust_columns", value, expected, f"{item!r} is not a column of the regressor")
            out.append(COLUMNS.index(item))
        elif isinstance(item, int | np.integer) and not isinstance(item, bool | np.bool_) and 0 <= item < m:
            out.append(int(item))
        else:
            raise GainError("robust_columns", value, expected, f"bad entry {item!r}")
    if not out or len(set(out)) != len(out):
        raise GainError("robust_columns", value, expected, "empty" if not out else "a column repeated")
    return tuple(sorted(out))


class TerminalSlidingController(CheckedCall):
    """Terminal sliding control on a nominal model.

    Args:
        robot: the controller's nominal Robot (never the plant).
        k: K, positive definite (scalar, (nv,) or (nv, nv)) [N·m/(rad/s)^r].
        lam: Λ, positive definite [1/s · rad^(1−p)].
        rho: ρ ≥ 0, the bound on ‖θ0 − θ‖ [units of θ].
        p: exponent of the sliding surface, 1/2 < p ≤ 1.
        r: exponent of the reaching term, 0 < r ≤ 1.
        regressor: Y(q, q̇, q̇r, q̈r) → (nv, m), the base-parameter Slotine–Li regressor; needed
            when ρ > 0. With ``theta0`` it also gives the nominal term Y θ0; without it the
            nominal term comes from Pinocchio (M̂ q̈r + Ĉ q̇r + Ĝ,
            :func:`~scara_pin.model.dynamics.reference_torque`). It is called with float64
            (nv,) arrays; if it has an ``unchecked`` attribute, that is called instead, with
            the same four arguments as lists of floats (no checks, no conversions).
        theta0: nominal base parameters θ0, shape (m,), in the regressor's column order.
        epsilon: the singularity band of q̈r (module docstring) [rad | m].
        boundary_layer: smoothing of the robust term, ≥ 0 [units of Yᵀs].
        alpha: α, diagonal positive semi-definite [1/s]: the linear term of the *global fast*
            terminal surface s = q̃̇ + α q̃ + Λ q̃^p (Yu & Man 2002, the paper's ref. [12] and
            its future work); default 0, the paper's surface.
        k_linear: K_l, positive semi-definite [N·m·s/rad]: the linear reaching term
            −K_l s − K s^r of the fast terminal reaching law; default 0.
        robust_columns: the columns of Y the robust term carries (:func:`robust_column_indices`);
            default None, all of them (the paper's law). Needs the regressor.

    Attributes:
        robot: the nominal robot; ``sliding_variable``: the last s, (nv,);
        ``robust_columns``: the robust term's column indices, or None for all.
    """

    def __init__(
        self,
        robot: Robot,
        k: ArrayLike = PAPER_K,
        lam: ArrayLike = PAPER_LAMBDA,
        rho: float = PAPER_RHO,
        p: float = PAPER_P,
        r: float = PAPER_R,
        *,
        regressor: RegressorFn | None = None,
        theta0: ArrayLike | None = None,
        epsilon: float = DEFAULT_EPSILON,
        boundary_layer: float = 0.0,
        alpha: ArrayLike = 0.0,
        k_linear: ArrayLike = 0.0,
        robust_columns: object = None,
    ) -> None:
        n = nominal_robot(robot).nv
        self.robot = robot
        # the exponents first: the controller's name depends on them
        self.p = exponent("p", p, 0.5, 1.0)
        self.r = exponent("r", r, 0.0, 1.0)
        self.alpha = diagonal_gain("alpha", alpha, n, allow_zero=True)
        self.k_linear = diagonal_gain("k_linear", k_linear, n, allow_zero=True)
        if not np.allclose(self.alpha, np.diag(np.diag(self.alpha))):
            raise GainError("alpha", self.alpha, "a diagonal α (the surface acts joint by joint)")
        self.alpha_diag = np.diag(self.alpha).copy()
        fast = bool(np.any(self.alpha_diag > 0) or np.any(self.k_linear != 0))
        self.name = ("GFTSM" if fast else "TSM") if self.p < 1 or self.r < 1 else "SMC"
        self.k = diagonal_gain("k", k, n)
        self.lam = diagonal_gain("lam", lam, n)
        if not np.allclose(self.lam, np.diag(np.diag(self.lam))):
            raise GainError("lam", self.lam, "a diagonal Λ (the power acts joint by joint)")
        self.lam_diag = np.diag(self.lam).copy()
        self.rho = nonnegative("rho", rho)
        self.epsilon = nonnegative("epsilon", epsilon)
        self.boundary_layer = nonnegative("boundary_layer", boundary_layer)
        if (regressor is None) != (theta0 is None):
            raise GainError("theta0", theta0, "given together with regressor (both or neither)")
        if self.rho > 0 and regressor is None:
            raise GainError("rho", rho, "0 when no regressor is given (the robust term needs Y)")
        if regressor is not None and not callable(regressor):
            raise GainError("regressor", regressor, "a callable Y(q, q̇, q̇r, q̈r) → (nv, m)")
        self.regressor = regressor
        self.theta0 = None if theta0 is None else _theta0(robot, regressor, theta0)
        self.robust_columns = None
        self._robust_mask = None  # 1 on the robust term's columns, 0 elsewhere; None: all
        if robust_columns is not None:
            if self.theta0 is None:
                raise GainError("robust_columns", robust_columns, "None when no regressor is given")
            m = self.theta0.shape[0]
            self.robust_columns = robust_column_indices(robust_columns, m)
            self._robust_mask = np.zeros(m)
            self._robust_mask[list(self.robust_columns)] = 1.0
        self.sliding_variable = np.zeros(n)
        # per-tick constants of the compiled law (laws.tsm): the band's coefficients, the
        # diagonals of K and K_l when they are diagonal (else K s^r and K_l s are applied here)
        self._band = _band_coefficients(self.p, self.epsilon)
        self._k_diag = np.ascontiguousarray(np.diag(self.k)) if _is_diagonal(self.k) else None
        self._kl_diag = np.ascontiguousarray(np.diag(self.k_linear)) if _is_diagonal(self.k_linear) else None
        self._alpha = np.ascontiguousarray(self.alpha_diag)
        self._lam = np.ascontiguousarray(self.lam_diag)
        # the regressor's unchecked form takes lists of floats; a plain callable gets float64 arrays
        self._y_lists = getattr(regressor, "unchecked", None)
        self._linear = bool(np.any(self.k_linear != 0))
        self._mask = None if self.theta0 is None else (
            np.ones(self.theta0.shape[0]) if self._robust_mask is None else self._robust_mask
        )  # fmt: skip

    def reset(self) -> None:
        """Forget the last sliding variable."""
        self.sliding_variable = np.zeros(self.robot.nv)

    def references(
        self, q: np.ndarray, v: np.ndarray, reference: ReferencePoint
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, q̇r, q̈r), each (nv,), for the measured state and the reference (module docstring).

        Same contract as :meth:`compute`: float64 arrays of the right shapes, not re-checked.
        The law's one arithmetic, :func:`scara_pin.control.laws.tsm.surface`.

        Args:
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d.

        Returns:
            s [rad/s | m/s], q̇r [rad/s | m/s] and q̈r [rad/s² | m/s²], each of shape (nv,).
        """
        n = self.robot.nv
        e = pin.difference(self.robot.model, reference.q, q)  # q̃ = q − q_d
        s, v_r, a_r = np.empty(n), np.empty(n), np.empty(n)
        a, b = self._band
        ref = (reference.v, reference.a)
        tsm.surface_exact(e, v, *ref, self._alpha, self._lam, self.p, self.epsilon, a, b, s, v_r, a_r)
        return s, v_r, a_r

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """τ = Y θ0 + w − K s^r − K_l s, shape (nv,) [N·m | N] (Eqs. 11–12; module docstring).

        The hot path: q (nq,), v (nv,) and the reference's arrays must be finite float64
        arrays (the simulator checks them once; see
        :class:`~scara_pin.control.controller.Controller`).

        Args:
            t: time [s] (unused: the law is time-invariant given the reference).
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d at ``t``.
        """
        return self._torque(q, v, reference, self.theta0)[0]

    def _torque(
        self, q: np.ndarray, v: np.ndarray, reference: ReferencePoint, theta: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """(τ, Y) of :meth:`compute` with the model parameters ``theta`` in place of θ0.

        The law's one implementation, shared with the adaptive controller
        (:mod:`scara_pin.control.adaptive_sliding`), which passes its estimate θ̂ and needs Y
        for its update. Y is None without a regressor (then ``theta`` is unused).
        """
        s, v_r, a_r = self.references(q, v, reference)
        self.sliding_variable = s
        n = s.shape[0]
        if self.regressor is None:
            y = None
            tau = reference_torque(self.robot.model, self.robot.data, q, v, v_r, a_r) - self._reach(s)
        else:
            if self._y_lists is not None:
                y = self._y_lists(q.tolist(), v.tolist(), v_r.tolist(), a_r.tolist())
            else:
                y = np.ascontiguousarray(self.regressor(q, v, v_r, a_r), dtype=float)
            tau, yts = np.empty(n), np.empty(y.shape[1])
            if self._k_diag is not None and self._kl_diag is not None:  # the whole law compiled
                args = (self.r, self._k_diag, self._kl_diag, self._linear, yts, tau)
                tsm.torque_exact(y, theta, s, self._mask, self.rho, self.boundary_layer, *args)
                return tau, y
            tsm.robust_model_exact(y, theta, s, self._mask, self.rho, self.boundary_layer, yts, tau)
            tau = tau - self._reach(s)
        if self._linear:
            tau = tau - self.k_linear.dot(s)
        return tau, y

    def _reach(self, s: np.ndarray) -> np.ndarray:
        """K sig(s)^r, (nv,) [N·m | N]."""
        sig = np.empty(s.shape[0])
        tsm.reaching_exact(s, self.r, sig)
        return self._k_diag * sig if self._k_diag is not None else self.k.dot(sig)


def closed_form(robot: Robot) -> tuple[RegressorFn | None, np.ndarray | None]:
    """The closed-form regressor and θ0 of ``robot`` when it is the paper's SCARA, else (None, None).

    (:func:`scara_pin.model.scara_regressor.regressor`, its θ (11,) [kg·m², kg·m, kg] from
    the robot's parameters) for a SCARA with the closed form's arm lengths d2, d3; for any
    other robot the laws' nominal term comes from Pinocchio and their robust term, which
    needs Y, is off unless a regressor is given.

    Args:
        robot: the controller's nominal robot.
    """
    as_robot("robot", robot)
    try:
        d2, d3 = scara_geometry(robot)
    except NotAScaraError:
        return None, None
    if abs(d2 - D2) > 1e-12 or abs(d3 - D3) > 1e-12:
        return None, None
    return scara_regressor.regressor, scara_regressor.theta(robot.parameters)


def _inertia_scale(robot: Robot) -> np.ndarray:
    """The ratios diag M̂(q₀) / M̂₁₁ of the SCARA at q₀ (nv,): the paper's joint-1 torque gain carried to each joint.

    q₀ the robot's neutral configuration; the SCARA's M̂₁₁ at its own, from :func:`load_scara`
    (its closed form's M₁₁ = ZZ1R + ZZ2R + ZZ3R + 2 d2 MX2R + …, about 0.49 kg·m²): a joint of
    the other robot with a tenth of that inertia gets a tenth of K, so the reaching law's
    acceleration K/M is the paper's.
    """
    m = pin.crba(robot.model, robot.data, pin.neutral(robot.model))
    return np.ascontiguousarray(np.diag(m) / _scara_m11())


@functools.cache
def _scara_m11() -> float:
    scara = load_scara()
    return float(pin.crba(scara.model, scara.data, pin.neutral(scara.model))[0, 0])


#: The per-joint gains of the TSM family whose defaults are the SCARA's four joints' values.
JOINT_GAINS = ("k", "lam", "k_linear")


def with_closed_form(robot: Robot, options: dict[str, object]) -> dict[str, object]:
    """``options`` completed for ``robot``: its regressor and θ0, and gains sized to its joints.

    * The paper's SCARA: the closed form's ``regressor`` and ``theta0`` (:func:`closed_form`).
    * Any other robot: Pinocchio's Slotine–Li base regressor and base parameters
      (:func:`scara_pin.model.reduction.base_regressor_function`: the standard regressor reduced
      to the robot's base parameters by pivoted QR), so the robust term runs there too; a
      per-joint gain given for four joints (the paper's defaults, :data:`JOINT_GAINS`) becomes
      its joint 1's value on every joint, a torque gain (K, K_l) scaled by the robot's inertia
      (:func:`_inertia_scale`), and SCARA column names (``robust_columns``) are
      dropped: the robust term then spans every base column (docs/sliding_laws.md).

    A ``regressor`` or ``theta0`` in ``options`` is kept as given.
    """
    as_robot("robot", robot)
    if "regressor" in options or "theta0" in options:
        return options
    y, th = closed_form(robot)
    if y is not None:
        return {"regressor": y, "theta0": th, **options}
    out = {"k": PAPER_K, "lam": PAPER_LAMBDA, **options}
    scale = _inertia_scale(robot)
    for name in JOINT_GAINS:
        value = out.get(name)
        if isinstance(value, tuple | list) and len(value) == 4 and robot.nv != 4:
            out[name] = float(value[0]) * (1.0 if name == "lam" else scale)
    out.pop("robust_columns", None)
    regressor, theta0 = base_regressor_function(robot)
    return {"regressor": regressor, "theta0": theta0, **out}


def linearisation(controller: TerminalSlidingController, nominal: Robot) -> tuple[StateLaw | None, str]:
    """The explicit TSM's linearisation at s = 0, or why it has none (:mod:`scara_pin.control.registry`).

    Args:
        controller: the TSM (or GFTSM, SMC; the adaptive TSM's sliding part).
        nominal: its nominal robot (unused: the law is its own).

    Returns:
        (the law, how) when r = 1, no discontinuous robust term and a finite surface slope;
        else (None, the reason: ρ(J) = ∞).
    """
    as_robot("nominal", nominal)
    if controller.r < 1:
        return None, f"infinite slope of K sig(s)^r at s = 0 (r = {controller.r:.4g} < 1)"
    if controller.rho > 0 and controller.boundary_layer == 0:
        return None, "the robust term −ρ Y Yᵀs/‖Yᵀs‖ is discontinuous at s = 0 (ρ > 0)"
    if controller.p < 1 and controller.epsilon == 0:
        return None, "infinite slope of the surface q̃^p at q̃ = 0 (ε = 0)"
    return memoryless(controller), "the explicit law (r = 1, ρ = 0, slope (2 − p) ε^(p−1) Λ in the band)"


def _tsm(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:  # noqa: ARG001 (no period)
    return TerminalSlidingController(nominal, **with_closed_form(nominal, options))


def _gftsm(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:  # noqa: ARG001 (no period)
    return TerminalSlidingController(nominal, **with_closed_form(nominal, {"alpha": GFTSM_ALPHA, **options}))


#: The explicit terminal sliding law in the registry: the batch engines' form "tsm".
LAW = Law(family="TSM", controller_type=TerminalSlidingController, batch="tsm", linearise=linearisation)
register("TSM", _tsm, law=LAW, summary="terminal sliding control, the paper's Eqs. 5-12 and gains")
register("GFTSM", _gftsm, law=LAW, summary="global fast terminal sliding (Yu & Man 2002), the paper's future work")
