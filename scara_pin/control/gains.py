"""The retuned gain sets of the sliding controllers, as constructor keyword arguments.

The numbers are the output of :func:`scara_pin.study.tuning.tune_itsm` (tuned on the paper's
circle alone, ``circle/main``, at T = 1 ms; docs/controllers.md, "Retuned gains and targets"):
``tests/test_tuning.py`` checks that the procedure returns exactly these. They live here, in the
control layer, so that the study can build the tuned controllers without running the search::

    ImplicitTerminalSlidingController(nominal, regressor=sr.regressor, theta0=sr.theta(nominal.parameters),
                                      dt=1e-3, **ITSM_TUNED)
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from .terminal_sliding import PAPER_K, PAPER_LAMBDA, PAPER_RHO

#: The robust term's columns of the retuned set: every column of
#: :data:`scara_pin.model.scara_regressor.COLUMNS` but gravity's, M4 (docs/controllers.md,
#: "The robust term's columns").
ROBUST_COLUMNS_NO_GRAVITY: tuple[str, ...] = (
    "ZZ1R", "ZZ2R", "ZZ3R", "MX2R", "MX3R", "MY2R", "MY3R", "Ia2", "Ia3", "Ia4",
)  # fmt: skip

#: The K factor and Λ floor :func:`scara_pin.study.tuning.tune_itsm` chose: K = factor × the
#: paper's K, Λ_i = max(the paper's Λ_i, floor) [dimensionless, 1/s · rad^(1−p)].
ITSM_TUNED_K_FACTOR = 10.0
ITSM_TUNED_LAMBDA_FLOOR = 120.0

#: The retuned ITSM: keyword arguments of
#: :class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController` (K [N·m/(rad/s)^r],
#: Λ [1/s · rad^(1−p)], ρ [units of θ], the robust columns); p, r, ε stay the paper's defaults.
ITSM_TUNED: Mapping[str, object] = MappingProxyType(
    {
        "k": tuple(ITSM_TUNED_K_FACTOR * k for k in PAPER_K),
        "lam": tuple(max(lam, ITSM_TUNED_LAMBDA_FLOOR) for lam in PAPER_LAMBDA),
        "rho": PAPER_RHO,
        "robust_columns": ROBUST_COLUMNS_NO_GRAVITY,
    }
)

#: The fair tuning's winners (:mod:`scara_pin.study.fair_tuning`, docs/tuning.md): for each tuned
#: catalogue name its ``overrides`` (the factory's keyword arguments), whether a trial met every
#: constraint (``feasible``), the training's ``seed``, ``trials`` and ``plants``, the command that
#: regenerates it, and the objectives of its first trials (``first``), which
#: ``tests/test_fair_tuning.py`` reruns. Filled from ``scara-pin tune --all`` by hand, never at import.
TUNED: Mapping[str, Mapping[str, object]] = MappingProxyType({})


def tuned(name: str, family: str | None = None) -> dict[str, object]:
    """The tuned overrides of catalogue name ``name`` (or, when it has none, of ``family``'s tuned name), or {}.

    The explicit twin of an implicit law takes its twin's tuned gains (``family``): the two are one
    law in two discretisations, compared at the same gains (docs/sliding_laws.md).
    """
    for key in (name, family):
        if key is not None and key in TUNED:
            return dict(TUNED[key]["overrides"])
    return {}


__all__ = [
    "ITSM_TUNED",
    "ITSM_TUNED_K_FACTOR",
    "ITSM_TUNED_LAMBDA_FLOOR",
    "ROBUST_COLUMNS_NO_GRAVITY",
    "TUNED",
    "tuned",
]
