"""The batched simulator's compiled engine (numba): CTC, TSM, ITSM and ATSM, plant by plant over the cores.

Why numba: the numpy engine (:mod:`scara_pin.batch.simulate`) runs each operation over B plants
but makes a temporary array of B floats for each of the several hundred operations of a tick (8
RK4 stages, the law, 10 dense-output points with their kinematics), and is bound by that memory
traffic at about 3·10⁵ plant-ticks/s (``benchmarks/bench_batched.py``, docs/batched.md).
Compiled, one plant's whole run stays in registers and a few 8-float scratch arrays, and the
plants are split over the cores (``numba.prange``).

The same formulas as the numpy engine, in the same order: the closed form of
:mod:`scara_pin.batch.dynamics` (M by its adjugate, C q̇ + G, friction), RK4 with the
torque held, the Hermite weights of :class:`~scara_pin.batch.metrics.MetricAccumulator`
and its window rules. Two differences of rounding: sin and cos from one reduction and two
Taylor polynomials (``_numba_kernels.sincos``, within 1.1e-16 of libm) and fused multiply-adds;
so the two engines agree to rounding (``tests/test_batched.py``), not bit for bit. Laws: every CTC
(any gains, with or without integral action) and the explicit TSM with diagonal K and
K_l (the variants of :class:`~scara_pin.batch.control.BatchedTerminalSliding`, libm's
``pow``), and the adaptive TSM on the same terms (its θ̂ per plant, :mod:`scara_pin.control.laws.atsm`);
the implicit TSM (every variant of
:class:`~scara_pin.batch.implicit.BatchedImplicitSliding`; its step in
:mod:`scara_pin.control.laws.implicit`, compiled apart as a C function that the kernel calls by
address (:func:`implicit_address`), a plant whose step does not converge recorded with
reason 5); anything else runs on the numpy engine.

Numba is imported on the first call of :func:`run_kernel`, which compiles the kernel or loads it
from numba's disk cache (docs/batched.md gives both times); ``import scara_pin.batch.numba_engine``
needs no numba.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .._optional import require
from ..control.laws import _jit as laws_jit
from ..exceptions import InvalidInputError
from ..model.friction import VELOCITY_SCALE
from ..model.parameters import D2, D3, GRAVITY
from ..model.scara_ik import ScaraKinematics
from .control import BatchedComputedTorque, BatchedTerminalSliding
from .implicit import BatchedImplicitSliding
from .metrics import MetricAccumulator

#: Divergence codes of the kernel, in the order of the reasons of :mod:`scara_pin.batch.simulate`.
REASONS = (
    "",
    "joint error beyond max_error",
    "non-finite torque",
    "joint beyond its position limit",
    "non-finite plant state",
    "implicit step did not converge",
)


#: What the compiled kernel depends on besides its own file: numba keys its disk cache on
#: ``_numba_kernels.py`` alone, so an edit of a sibling kernel module, of a law it inlines or of
#: a constant the kernels read (arm lengths, g, the friction's velocity scale) would load stale
#: machine code.
_STAMP = "_numba_kernels.sources.sha256"


def sources_digest() -> str:
    """SHA-256 of every ``_numba_*.py`` beside this module, of the laws it inlines, the constants, numba's version.

    The laws' arithmetic (:mod:`scara_pin.control.laws`) is inlined into the kernel, so an edit
    of a law module must flush the kernel's cache too.
    """
    files = sorted(Path(__file__).parent.glob("_numba_*.py")) + laws_jit.sources()
    return laws_jit.digest(files, (D2, D3, GRAVITY, VELOCITY_SCALE))


def refresh_cache(dispatcher: object) -> None:
    """Empty the compiled engine's disk cache if what it was compiled from has changed (:data:`_STAMP`).

    Once a process, before the kernel or the implicit step's C function is compiled or loaded:
    :func:`scara_pin.control.laws._jit.refresh_cache` on every ``_numba_*`` function's index in
    ``dispatcher``'s cache directory, against :func:`sources_digest`.
    """
    laws_jit.refresh_cache(dispatcher, _STAMP, "_numba_*.nbi", sources_digest())


def _kernels() -> object:
    """The kernel module (numba imported), its disk cache checked against the sources (:func:`refresh_cache`)."""
    require("numba", "fast", purpose="the batched simulator's compiled engine (engine='numba')")
    kernels = require("scara_pin.batch._numba_kernels", "fast", purpose="the batched simulator's compiled engine")
    refresh_cache(kernels.run)
    return kernels


def implicit_address() -> int:
    """The address of the implicit step's C function (``_numba_implicit_c``), compiled or loaded from the cache.

    The first call in a process imports that module, which compiles the step (about 26 s,
    docs/batched.md) unless numba's cache holds it; the kernel's own compilation does not
    need it, so a cold study compiles the two on two workers at once
    (:func:`scara_pin.study.robustness.batched.warm_up`).
    """
    _kernels()  # the cache refreshed before the C function loads from it
    step = require("scara_pin.batch._numba_implicit_c", "fast", purpose="the implicit TSM's compiled step")
    return int(step.implicit_c.address)


def run_kernel(
    plants: tuple,
    x0: np.ndarray,
    refs: tuple,
    fine: tuple,
    gains: tuple,
    geometry: tuple,
    spans: tuple,
    hermite: tuple,
    ints: tuple,
    dt: float,
    tsm: tuple,
    adaptation: tuple,
    extras: tuple,
    b: int,
    law_step: tuple | None = None,
) -> tuple:
    """Run the compiled kernel, CTC, TSM, ITSM, ATSM or an acceleration-form law by ``ints[4]`` = 0 … 4.

    Arguments prepared by :func:`run`; ``law_step``: ((parameters (k, 4), initial state (ns, 4)),
    the C step's address) of an acceleration-form law, None for the others.

    Returns (continuous (W, B) [m], ticks (W, B) [m], max joint error (4, B) [rad | m], final
    state (8, B), divergence time (B,) [s], codes (2, B): reason index of :data:`REASONS`, joint,
    the ATSM's final θ̂ (11, B) or None for another law, the tick torques (B, N', 4) [N·m | N]
    or None, the last fine sample above the settling tolerance (B,), −1 for none).
    """
    kernels = _kernels()
    address = implicit_address() if ints[4] == 2 else 0
    accel, law_address = law_step or ((np.zeros((1, 4)), np.zeros((1, 4))), 0)
    nw = len(spans[0])
    noise, first, tolerance, limit = extras
    n = len(refs[0])
    out = (np.empty((nw, b)), np.empty((nw, b)), np.empty((4, b)), np.empty((8, b)), np.empty(b))
    codes = np.zeros((2, b), np.int64)
    taus = np.empty((b, n - first, 4)) if first is not None else np.empty((1, 1, 4))
    last = np.full(b, -1, np.int64)
    noisy = noise is not None
    options = (
        np.ascontiguousarray(noise) if noisy else np.zeros((1, 1, 8)),
        np.full(4, np.inf) if limit is None else np.asarray(limit, float).copy(),
        math.inf if tolerance is None else float(tolerance),
        n if first is None else int(first),
        int(noisy),
    )
    adaptive = ints[4] == 3
    theta_out = np.empty((11, b if adaptive else 1))
    args = (plants, x0, refs, fine, gains, geometry, spans, hermite, ints, dt, tsm, adaptation, options)
    kernels.run(*args, *out, codes, theta_out, taus, last, address, accel, law_address)
    return (*out, codes, theta_out if adaptive else None, taus if first is not None else None, last)


#: The kernel's law numbers (each batched law's ``KERNEL_LAW``): 4, every acceleration-form law by its C step.
CTC_LAW, TSM_LAW, ITSM_LAW, ATSM_LAW, ACCELERATION_LAW = 0, 1, 2, 3, 4


def check_law(law: object, record: bool) -> None:
    """InvalidInputError naming ``engine`` (or ``record``) unless the numba engine runs this law.

    A batched law says so itself: its ``KERNEL_LAW`` number and its ``compiled()`` (every
    CTC, TSM and ATSM with diagonal K and K_l, every ITSM).
    """
    if record:
        raise InvalidInputError("record", record, "False with engine='numba' (the numpy engine records)")
    compiled = getattr(law, "compiled", None)
    if (
        getattr(law, "KERNEL_LAW", None) not in (CTC_LAW, TSM_LAW, ITSM_LAW, ATSM_LAW, ACCELERATION_LAW)
        or not compiled()
    ):
        raise InvalidInputError(
            "engine",
            "numba",
            "'numpy' for this law (numba runs every CTC, TSM and ATSM with diagonal K, K_l, every ITSM)",
        )


def tsm_parameters(law: object) -> tuple:
    """The TSM's parameters as the kernel takes them (dummies for CTC)."""
    if law.KERNEL_LAW != TSM_LAW:
        return (np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), np.ones(11), np.zeros(11)), (1.0,) * 7 + (False,)
    mask = np.ones(11) if law.mask is None else law.mask[:, 0].copy()
    arrays = (law.lam[:, 0].copy(), law.alpha[:, 0].copy(), np.diag(law.k).copy(), np.diag(law.k_linear).copy())
    arrays += (mask, law.theta0[:, 0].copy())
    scalars = (law.p, law.r, law.epsilon, *map(float, law.band), law.rho, law.boundary_layer)
    return arrays, tuple(map(float, scalars)) + (bool(np.any(law.k_linear != 0)),)


def implicit_parameters(law: object) -> tuple:
    """The implicit TSM's parameters as ``_numba_implicit_c.implicit_c`` takes them (dummies for the others).

    (θ̂ of M̂ (11,), T K (4,), T K_l (4, 4), the robust columns' mask (11,), T [s], r, T ρ,
    tolerance, iteration budget, K_l ≠ 0): T K, T K_l, T ρ the single-run solver's products.
    """
    if law.KERNEL_LAW != ITSM_LAW:
        return (np.zeros(11), np.zeros(4), np.zeros((4, 4)), np.ones(11), 1.0, 1.0, 0.0, 0.5, 1, False)
    mask = np.ones(11)
    if law.columns is not None:
        mask[:] = 0.0
        mask[law.columns] = 1.0
    dt = float(law.dt)
    return (
        law.theta_model[:, 0].copy(), np.ascontiguousarray(dt * law.k_diag), np.ascontiguousarray(dt * law.k_linear),
        mask, dt, float(law.r),
        dt * law.rho, float(law.tolerance), int(law.max_iterations), bool(np.any(law.k_linear)),
    )  # fmt: skip


def _law_parameters(law: object) -> tuple:
    """The kernel's ``tsm`` argument: the explicit TSM's arrays and scalars, and the implicit TSM's.

    For the implicit law the explicit part is its surface with K = K_l = 0, r = 1 and ρ = 0
    (the kernel then leaves Y θ0 in τ, with s_k, q̇r, q̈r and Y) and θ0 the controller's.
    """
    if law.KERNEL_LAW != ITSM_LAW:
        return (*tsm_parameters(law), implicit_parameters(law))
    (lam, alpha, _, _, mask, _), scalars = tsm_parameters(law.surface)
    arrays = (lam, alpha, np.zeros(4), np.zeros(4), mask, law.theta0[:, 0].copy())
    # r = 1 there: the reaching term it would raise to r has K = 0 (a pow a joint saved)
    return arrays, (scalars[0], 1.0, *scalars[2:5], 0.0, scalars[6], False), implicit_parameters(law)


def run(
    plants: object,
    law: BatchedComputedTorque | BatchedTerminalSliding | BatchedImplicitSliding,
    x: np.ndarray,
    refs: tuple[np.ndarray, ...],
    acc: MetricAccumulator,
    kin: ScaraKinematics,
    bound: np.ndarray,
    limits: tuple[np.ndarray | None, np.ndarray | None],
    steps: tuple[int, int],
    dt: float,
    extras: tuple = (None, None, None, None),
) -> tuple:
    """:func:`~scara_pin.batch.simulate.simulate_batch`'s run on this engine: the kernel's arguments from its state.

    Args:
        plants: the :class:`~scara_pin.batch.simulate.BatchPlants`.
        law: the batched law (checked by :func:`check_law`).
        x: the initial states (8, B) [rad | m, rad/s | m/s].
        refs: (q_d, q̇_d, q̈_d) at the ticks, each (N, 4).
        acc: the metric windows, fine reference and Hermite weights.
        kin: the tool kinematics.
        bound: ``max_error`` (4, 1) [rad | m].
        limits: the position limits (4, 1) each [rad | m], or Nones.
        steps: (substeps, fine points a tick).
        dt: the period [s].
        extras: (noise (B, N, 8) or None, first recorded tick or None, settling tolerance [m]
            or None, torque limits (4,) or None).

    Returns:
        As :func:`run_kernel`.
    """
    lower, upper = limits
    check = lower is not None
    lo = np.full(4, -np.inf) if lower is None else lower[:, 0].copy()
    hi = np.full(4, np.inf) if upper is None else upper[:, 0].copy()
    code = law.KERNEL_LAW
    ctc, adaptive = code == CTC_LAW, code == ATSM_LAW
    kp, kv, ki = (law.kp, law.kv, law.ki) if ctc else (np.zeros((4, 4)),) * 3
    integrates = ctc and law.integrates
    diagonal = not ctc or all(np.array_equal(g, np.diag(np.diag(g))) for g in (kp, kv, ki))
    c = np.ascontiguousarray
    gains = (c(kp), c(kv), c(ki), law.theta0[:, 0].copy(), bound[:, 0].copy(), lo, hi)
    geometry = (*map(float, kin.base_xy), *map(float, kin.tool_xy), float(kin.z0), float(kin.d2), float(kin.d3))
    frictionless = not (plants.viscous.any() or plants.coulomb.any())
    ints = (int(steps[0]), int(steps[1]), int(check), int(frictionless), code, bool(integrates), bool(diagonal))
    return run_kernel(
        (c(plants.theta), c(plants.viscous), c(plants.coulomb)),
        c(x),
        tuple(c(r) for r in refs),
        (c(acc.q_ref), c(acc.x_ref)),
        gains,
        geometry,
        acc.spans(),
        acc.weights(),
        ints,
        float(dt),
        _law_parameters(law.sliding if adaptive else law),
        law.kernel_adaptation() if adaptive else (np.zeros(11), np.zeros(11), np.zeros(11)),
        extras,
        plants.size,
        ((law.params, law.state0), law.c_address()) if code == ACCELERATION_LAW else None,
    )
