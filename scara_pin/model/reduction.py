"""Base parameters of any robot by numerical reduction, and least-squares identification.

:func:`base_parameters` stacks regressors (torque and/or Slotine–Li) at seeded random samples,
W (N nv × n), and reduces it with :func:`column_basis`:

1. **Rank** from scipy's Householder QR with column pivoting (LAPACK ``dgeqp3``,
   ``scipy.linalg.qr(W, mode="economic", pivoting=True)``): W P = Q R, and the rank r counts
   |R_kk| > tolerance · |R_11| (default 1e-8: for the SCARA, UR5, panda and solo12 the
   dependent columns sit below 1e-15, the weakest independent ones above 1e-2).
2. **Names** by a rule that does not depend on how LAPACK breaks ties between columns of
   equal norm (it does so by position, and positions move with every swap), nor on the
   samples: a standard parameter is independent when its column is not a combination of the
   columns *before* it, in standard-parameter order (body by body m, mx, …, Izz, then the
   rotor inertias). This is the lexicographically first basis of W's columns, Gautier's
   convention and Khalil–Dombre's (a parameter is grouped into earlier ones: M2 into ZZ1R,
   ZZ4 into ZZ3R). It is computed on C = Q₁ᵀ W (r × n, the coordinates of W's columns in
   the range of the pivoted QR) by Gram–Schmidt in column order, with the same tolerance; the
   count must equal r. For those four robots the names are the same for every seed tried.
3. **Grouping**: with C_ind K = C_dep, W_dep = W_ind K, so Y π = Y_ind θ with
   θ = π_ind + K π_dep = β π.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, finite_product, finite_result, integer_at_least, real_in
from ..exceptions import InvalidInputError
from .regressor import _bodies, slotine_li_regressor, standard_parameter_names, standard_parameters, torque_regressor
from .robot import Robot, as_robot

#: Default relative rank tolerance of :func:`base_parameters`.
DEFAULT_TOLERANCE = 1e-8
#: The tolerances :func:`base_parameters` accepts: the dependent columns sit below 1e-15, the
#: weakest independent ones above 1e-2 (SCARA, UR5, solo12); below 1e-12 round-off counts as
#: rank (1e-300: rank 17 for the SCARA, not 11), above 1e-3 real parameters come near.
TOLERANCE_RANGE = (1e-12, 1e-3)


def column_basis(
    a: ArrayLike, tolerance: float = DEFAULT_TOLERANCE
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The lexicographically first basis of a matrix's columns, and the others in it.

    The rank comes from scipy's pivoted QR, A P = Q R (``scipy.linalg.qr`` with
    ``pivoting=True``); the basis is chosen in column order on C = Q₁ᵀ A (module docstring),
    so equal-norm columns cannot swap names: of two equal columns the first is independent.

    Args:
        a: matrix (m, n).
        tolerance: relative rank tolerance, in (0, 1).

    Returns:
        (independent, k, diagonal, residuals): ``independent`` the indices of the basis
        columns, increasing, shape (r,); ``k`` (r, n − r) with
        ``a[:, dependent] ≈ a[:, independent] @ k`` (``dependent`` the other indices,
        increasing); ``diagonal`` |R_kk| / |R_11| of the pivoted QR in its pivot order, (p,)
        with p = min(m, n), non-increasing; ``residuals`` (n,), each column's distance from
        the span of the basis columns before it, relative to |R_11| (> tolerance exactly for
        the basis columns).

    Raises:
        InvalidInputError: the rank of the pivoted QR and the number of columns the ordered
            selection finds disagree (the tolerance lies inside neither gap).
    """
    import scipy.linalg  # ~0.15 s to import; only the reduction needs it

    w = as_array("a", a, (None, None))
    n = w.shape[1]
    _, r_mat, perm = scipy.linalg.qr(w, mode="economic", pivoting=True)
    diag = np.abs(np.diag(r_mat))
    scale = diag[0] if diag.size and diag[0] > 0 else 1.0
    diag = diag / scale
    rank = int(np.count_nonzero(diag > tolerance))
    coords = np.empty((rank, n))
    coords[:, perm] = r_mat[:rank]  # A ≈ Q₁ coords: the columns in the range's coordinates
    basis = np.zeros((rank, 0))
    residuals = np.empty(n)
    independent = []
    for j in range(n):
        x = coords[:, j].copy()
        for _ in range(2):  # Gram–Schmidt twice is enough (Giraud et al. 2005)
            x -= basis @ (basis.T @ x)
        norm = float(np.linalg.norm(x))
        residuals[j] = norm / scale
        if residuals[j] > tolerance:
            independent.append(j)
            basis = np.column_stack([basis, x / norm])
    if len(independent) != rank:
        raise InvalidInputError(
            "tolerance",
            tolerance,
            "a tolerance inside the rank gap",
            f"the pivoted QR has rank {rank}, the ordered selection finds {len(independent)} columns",
        )
    ind = np.array(independent, dtype=int)
    dep = np.setdiff1d(np.arange(n), ind)
    k = np.linalg.solve(coords[:, ind], coords[:, dep]) if rank else np.zeros((0, dep.size))
    return ind, k, diag, residuals


def _readonly(a: np.ndarray) -> np.ndarray:
    (a := np.array(a, dtype=float)).setflags(write=False)
    return a


@dataclass(frozen=True, kw_only=True, eq=False)
class BaseParameters:
    """A base-parameter set: θ = β π, and Y π = Y_base θ for every state.

    Attributes:
        rank: number of base parameters r.
        independent: indices (into the standard parameters) of the independent columns,
            increasing, shape (r,): the first columns that span the regressor (module docstring).
        independent_names: their standard names.
        names: the base parameters' names (by default ``independent_names``).
        standard_names: names of the standard parameters, (n,).
        grouping: β, (r, n): θ = β π. For the numerical reduction β[:, independent] = 1 and
            the dependent columns hold K (each dependent column of Y = Y_ind K).
        regressor_map: R, (n, r): Y_base = Y R (a column selection, or a selection followed
            by a change of basis, see :meth:`expressed_in`).
        tolerance: the relative rank tolerance used.
        diagonal: |R_kk| / |R_11| of the pivoted QR, in pivot order, (n,) (zero-padded; the
            rank gap is between entries r − 1 and r).
        residuals: each standard column's distance from the span of the independent columns
            before it, relative to |R_11|, (n,) (the ordered selection's gap: above the
            tolerance exactly at ``independent``).
    """

    rank: int
    independent: tuple[int, ...]
    independent_names: tuple[str, ...]
    names: tuple[str, ...]
    standard_names: tuple[str, ...]
    grouping: np.ndarray = field(repr=False)
    regressor_map: np.ndarray = field(repr=False)
    tolerance: float
    diagonal: np.ndarray = field(repr=False)
    residuals: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        n, r = len(self.standard_names), self.rank
        if self.grouping.shape != (r, n) or self.regressor_map.shape != (n, r) or len(self.names) != r:
            raise InvalidInputError(
                "grouping", self.grouping.shape, f"shape ({r}, {n}) with regressor_map ({n}, {r}) and {r} names"
            )
        object.__setattr__(self, "grouping", _readonly(self.grouping))
        object.__setattr__(self, "regressor_map", _readonly(self.regressor_map))
        object.__setattr__(self, "diagonal", _readonly(self.diagonal))
        object.__setattr__(self, "residuals", _readonly(self.residuals))

    @property
    def gap(self) -> tuple[float, float]:
        """(weakest independent, strongest dependent), relative to |R_11|.

        The narrower of the pivoted QR's gap (|R_rr|, |R_r+1,r+1|) and the ordered selection's
        (``residuals``).
        """
        n, r = len(self.standard_names), self.rank
        dependent_mask = np.ones(n, dtype=bool)
        dependent_mask[list(self.independent)] = False
        weakest = min(
            float(self.diagonal[r - 1]) if r else math.inf,
            float(self.residuals[list(self.independent)].min()) if r else math.inf,
        )
        dependent = max(
            float(self.diagonal[r]) if r < len(self.diagonal) else 0.0,
            float(self.residuals[dependent_mask].max()) if r < n else 0.0,
        )
        return weakest, dependent

    def regressor(self, y_standard: ArrayLike) -> np.ndarray:
        """Y_base = Y R, (nv, r), from a standard regressor Y (nv, n) (or stacked (N, n)).

        Args:
            y_standard: the standard regressor Y, (nv, n) or stacked (N, n).

        Returns:
            Y_base = Y R, (nv, r) or (N, r).
        """
        y = as_array("y_standard", y_standard, (None, len(self.standard_names)))
        return finite_product("BaseParameters.regressor", y, self.regressor_map, "y_standard", y)

    def parameters(self, standard: ArrayLike) -> np.ndarray:
        """θ = β π, (r,), from standard parameters π (n,) [SI units of each entry].

        Args:
            standard: the standard parameters π, (n,), in ``standard_names`` order.

        Returns:
            The base parameters θ = β π, (r,), in ``names`` order.
        """
        pi = as_vector("standard", standard, len(self.standard_names))
        return finite_product("BaseParameters.parameters", self.grouping, pi, "standard", pi)

    def expressed_in(self, grouping: ArrayLike, names: Sequence[str], *, rtol: float = 1e-9) -> BaseParameters:
        """The same reduction in another basis θ' = β' π (e.g. a closed-form grouping).

        β' must describe the same base parameters: β' = T β for an invertible T (then
        T = β'[:, independent], and Y π = Y_base' θ' with Y_base' = Y_ind T⁻¹).

        Args:
            grouping: β', shape (r, n).
            names: the r names of θ'.
            rtol: tolerance of β' = T β, relative to max |β'|.

        Raises:
            InvalidInputError: wrong shape, or β' is not T β with T invertible (the message
                gives the residual and the condition number of T).
        """
        r, n = self.rank, len(self.standard_names)
        new = as_array("grouping", grouping, (r, n))
        names = tuple(names)
        if len(names) != r:
            raise InvalidInputError("names", names, f"{r} names")
        t = new[:, list(self.independent)]
        residual = float(np.abs(new - t @ self.grouping).max())
        scale = max(float(np.abs(new).max()), 1e-300)
        cond = float(np.linalg.cond(t))
        if residual > rtol * scale or not cond < 1e12:
            raise InvalidInputError(
                "grouping",
                new,
                "a grouping T β of the same base parameters (T invertible)",
                f"max |β' − T β| = {residual:.3g}, cond(T) = {cond:.3g}",
            )
        select = np.zeros((n, r))
        select[list(self.independent), range(r)] = 1.0
        return BaseParameters(
            rank=r,
            independent=self.independent,
            independent_names=self.independent_names,
            names=names,
            standard_names=self.standard_names,
            grouping=new,
            regressor_map=select @ np.linalg.inv(t),
            tolerance=self.tolerance,
            diagonal=self.diagonal,
            residuals=self.residuals,
        )

    def describe(self, threshold: float = 1e-9) -> list[str]:
        """One line per base parameter, ``"name = π_a + c·π_b + …"`` (terms above threshold)."""
        lines = []
        for name, row in zip(self.names, self.grouping):
            terms = []
            for coef, std in zip(row, self.standard_names):
                if abs(coef) > threshold:
                    c = float(coef)
                    terms.append(std if abs(c - 1.0) < 1e-12 else f"{c:.6g}·{std}")
            lines.append(f"{name} = " + " + ".join(terms).replace("+ -", "− "))
        return lines


def random_sample(robot: Robot, gen: np.random.Generator) -> tuple[np.ndarray, ...]:
    """A random state (q, q̇, q̇r, q̈r) for the reduction's samples.

    q uniform within finite limits (scalar joints), else pin.integrate of a N(0, 1) tangent from
    the neutral configuration, normalised; velocities and accelerations N(0, 1) [SI].

    Args:
        robot: the robot.
        gen: the numpy generator the samples are drawn from (advanced in place).

    Returns:
        (q, v, v_ref, a_ref): q (nq,) [rad | m], the others (nv,) [rad/s | m/s, rad/s² | m/s²].
    """
    as_robot("robot", robot)
    model = robot.model
    q = pin.integrate(model, pin.neutral(model), gen.standard_normal(model.nv))
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for b in _bodies(model):
        joint = model.joints[b]
        for k in range(joint.idx_q, joint.idx_q + joint.nq):
            if joint.nq == joint.nv and np.isfinite(lo[k]) and np.isfinite(hi[k]) and hi[k] - lo[k] < 1e6:
                q[k] = lo[k] + (hi[k] - lo[k]) * gen.random()
    q = pin.normalize(model, q)
    return q, *(gen.standard_normal(model.nv) for _ in range(3))


#: Which regressors :func:`base_parameters` stacks.
KINDS = ("both", "torque", "slotine_li")


def base_parameters(
    robot: Robot,
    *,
    kind: str = "both",
    samples: int | None = None,
    seed: int = 0,
    tolerance: float = DEFAULT_TOLERANCE,
    friction: bool = False,
) -> BaseParameters:
    """Base parameters by numerical reduction (QR with column pivoting over random samples).

    Stacks, at each seeded random sample (:func:`random_sample`), the torque regressor
    Y(q, q̇, q̈) (q̈ = q̈r) and/or the Slotine–Li regressor Y(q, q̇, q̇r, q̈r) into W; then
    :func:`column_basis` (W): the rank from scipy's pivoted QR, the independent standard
    parameters the first ones whose columns span W (the same for every seed).

    The two kinds agree for fixed-base robots (the SCARA: 11, UR5: 40). With a free flyer
    Pinocchio's C sees one combination that RNEA does not (solo12: 112 against 111; equal rotor
    inertias on the three angular base dofs act in RNEA like an isotropic inertia of the base
    body, ω × αω = 0, but not in C): ``"both"`` gives base parameters valid for both
    regressors (a controller's), ``"torque"`` those identifiable from torque measurements.

    Args:
        robot: the robot.
        kind: ``"both"``, ``"torque"`` or ``"slotine_li"``.
        samples: number of random states (default max(20, ⌈2 n / nv⌉), at least twice as many
            rows per regressor kind as standard parameters); at least ⌈n / (k nv)⌉, k = 2 for
            ``"both"``, else 1, so that W has as many rows as columns.
        seed: seed of the numpy generator.
        tolerance: relative rank tolerance (module docstring), in :data:`TOLERANCE_RANGE`.
        friction: with the 2 nv friction parameters (F_v, F_c) and columns of
            :mod:`scara_pin.model.friction` at the sampled q̇ (each independent: SCARA 11 + 8).

    Raises:
        InvalidInputError: an unknown ``kind``, too few ``samples``, a ``tolerance`` outside
            :data:`TOLERANCE_RANGE`.

    Returns:
        The reduction; for the SCARA, rank 11 (``tests/test_regressor.py`` shows it equals the
        Khalil–Dombre grouping of :mod:`scara_pin.model.parameters`).
    """
    as_robot("robot", robot)
    names = standard_parameter_names(robot, friction=bool(friction))
    n = len(names)
    if not (isinstance(kind, str) and kind in KINDS):
        raise InvalidInputError("kind", kind, f"one of {KINDS}")
    rows_per_sample = robot.nv * (2 if kind == "both" else 1)
    fewest = math.ceil(n / rows_per_sample)
    if samples is None:
        samples = max(20, math.ceil(2 * n / robot.nv))
    why = f"W needs as many rows ({rows_per_sample} a sample for kind={kind!r}) as the {n} standard parameters"
    samples = integer_at_least("samples", samples, fewest, why + ", or its rank is capped by the row count")
    why = "the rank gap lies between 1e-15 (dependent columns) and 1e-2 (the weakest independent ones)"
    tolerance = real_in("tolerance", tolerance, *TOLERANCE_RANGE, why)
    gen = np.random.default_rng(seed)
    rows = []
    for _ in range(samples):
        q, v, v_ref, a_ref = random_sample(robot, gen)
        if kind != "slotine_li":
            rows.append(torque_regressor(robot, q, v, a_ref, friction=bool(friction)))
        if kind != "torque":
            rows.append(slotine_li_regressor(robot, q, v, v_ref, a_ref, friction=bool(friction)))
    w = np.vstack(rows)
    ind, k, diag, residuals = column_basis(w, tolerance)
    rank, dep = ind.size, np.setdiff1d(np.arange(n), ind)
    full = np.zeros(n)
    full[: diag.size] = diag
    beta = np.zeros((rank, n))
    beta[range(rank), ind] = 1.0
    beta[:, dep] = k
    select = np.zeros((n, rank))
    select[ind, range(rank)] = 1.0
    ind_names = tuple(names[i] for i in ind)
    return BaseParameters(
        rank=rank,
        independent=tuple(int(i) for i in ind),
        independent_names=ind_names,
        names=ind_names,
        standard_names=names,
        grouping=beta,
        regressor_map=select,
        tolerance=tolerance,
        diagonal=full,
        residuals=residuals,
    )


def identify(y_base: ArrayLike, tau: ArrayLike) -> np.ndarray:
    """Least-squares base parameters from stacked samples: θ̂ = argmin Σ ‖Y_k θ − τ_k‖².

    Args:
        y_base: base regressors, (N, nv, r) or stacked (N·nv, r).
        tau: measured torques, (N, nv) or (N·nv,) [N·m | N].

    Returns:
        θ̂, (r,), in the columns' order of ``y_base``.

    Raises:
        InvalidInputError: mismatched sizes, or a rank-deficient stack (the samples do not
            excite every base parameter).
    """
    y = np.asarray(y_base, dtype=float)
    y = as_array("y_base", y.reshape(-1, y.shape[-1]) if y.ndim == 3 else y, (None, None))
    t = as_vector("tau", np.ravel(np.asarray(tau, dtype=float)), y.shape[0])
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below, named
        theta, _, rank, _ = np.linalg.lstsq(y, t, rcond=None)
    finite_result("identify", theta, ("y_base", "tau"), y, t)
    if rank < y.shape[1]:
        raise InvalidInputError("y_base", y.shape, f"a stack of full column rank {y.shape[1]}", f"rank {rank}")
    return theta


def base_regressor_function(
    robot: Robot, base: BaseParameters | None = None
) -> tuple[Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray], np.ndarray]:
    """A Slotine–Li base regressor for any robot, ready for the terminal sliding controller.

    Args:
        robot: the controller's nominal robot.
        base: a base-parameter set (default :func:`base_parameters` (robot)).

    Returns:
        (regressor, theta0): ``regressor(q, v, v_ref, a_ref)`` → Y_base, (nv, r), with
        Y_base θ = M q̈r + C q̇r + G; and θ0 = the robot's base parameters, (r,).

    Raises:
        InvalidInputError: ``robot`` not a Robot, ``base`` not None or a BaseParameters.
    """
    as_robot("robot", robot)
    if base is not None and not isinstance(base, BaseParameters):
        raise InvalidInputError("base", base, "None or a BaseParameters (base_parameters(robot))")
    base = base_parameters(robot) if base is None else base
    theta0 = base.parameters(standard_parameters(robot))

    def regressor(q: np.ndarray, v: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray) -> np.ndarray:
        return base.regressor(slotine_li_regressor(robot, q, v, v_ref, a_ref))

    return regressor, theta0
