"""The retuned gain sets of the sliding controllers, as constructor keyword arguments.

The numbers are the output of :func:`scara_pin.study.tuning.tune_itsm` (tuned on the paper's
circle alone, ``circle/main``, at T = 1 ms; docs/controllers.md, "Retuned gains and targets"):
``tests/test_tuning.py`` checks that the procedure returns exactly these. They live here, in the
control layer, so that the study can build the tuned controllers without running the search::

    ImplicitTerminalSlidingController(nominal, regressor=sr.regressor, theta0=sr.theta(nominal.parameters),
                                      dt=1e-3, **ITSM_TUNED)
"""

from __future__ import annotations

import math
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
#: ``tests/test_fair_tuning.py`` reruns. Written by ``python tools/tuned_sets.py DIR`` from the
#: records of ``scara-pin tune --all --out DIR`` (2026-12-22, 50 min on 2 cores), never at import.
TUNED: Mapping[str, Mapping[str, object]] = MappingProxyType(
    {
        "ATSM": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {"k": (60.215396018193815, 30.107698009096907, 12.043079203638761, 60.215396018193815)}
                ),
                "feasible": False,
                "error": 0.00021622712757683507,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune ATSM --trials 120 --plants 256 --seed 20261222",
                "first": (
                    19.945165580750135,
                    16.20581440377095,
                    25.41011591785288,
                ),
            }
        ),
        "CTC-I": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {"kp": 109668.5271567, "kv": 345.5402777094137, "ki": 148632.14102389597}
                ),
                "feasible": True,
                "error": 0.00016497978557233203,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune CTC-I --trials 120 --plants 256 --seed 20261222",
                "first": (
                    -1.9054522156868483,
                    math.inf,
                    -3.1685980558074,
                ),
            }
        ),
        "CTC": MappingProxyType(
            {
                "overrides": MappingProxyType({"kp": 204657.0652589582, "kv": 685.5686635343803}),
                "feasible": True,
                "error": 0.00016920544581490197,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune CTC --trials 120 --plants 256 --seed 20261222",
                "first": (
                    -2.764384750377638,
                    0.2722149890723782,
                    33507.90119090443,
                ),
            }
        ),
        "DOB-CTC": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {"kp": 169750.91773139907, "kv": 612.1248439861057, "omega": 52.81728928866913}
                ),
                "feasible": True,
                "error": 6.688093630641984e-05,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune DOB-CTC --trials 120 --plants 256 --seed 20261222",
                "first": (
                    -1.9426539019132871,
                    math.inf,
                    -3.4798910418962934,
                ),
            }
        ),
        "GAO": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {"lam": 82.91159517563972, "q": 5.644119822200364, "epsilon": 0.010110839227936487}
                ),
                "feasible": False,
                "error": 0.07173829379505964,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune GAO --trials 120 --plants 256 --seed 20261222",
                "first": (
                    123.65899881496348,
                    161.03867377289836,
                    93.1302827845565,
                ),
            }
        ),
        "ISMC-implicit": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {"kp": 4667.810879157493, "kv": 26.195290873156527, "k": 47.13654897355451}
                ),
                "feasible": False,
                "error": 0.00014385188178543193,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune ISMC-implicit --trials 120 --plants 256 --seed 20261222",
                "first": (
                    8.066623174998465,
                    math.inf,
                    121.60052739917312,
                ),
            }
        ),
        "ITSM-I": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {
                        "alpha": 10.0028059598728,
                        "beta": 46.7444741116579,
                        "k_linear": 653.9481683380061,
                        "k": 0.10157839172180073,
                    }
                ),
                "feasible": True,
                "error": 0.002734444560379246,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune ITSM-I --trials 120 --plants 256 --seed 20261222",
                "first": (
                    9.18606422768866,
                    math.inf,
                    3.436912963161641,
                ),
            }
        ),
        "ITSM": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {
                        "k": (48.271332237759765, 24.135666118879882, 9.654266447551953, 48.271332237759765),
                        "rho": 0.048220512736294255,
                    }
                ),
                "feasible": False,
                "error": 0.0003049109241783196,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune ITSM --trials 120 --plants 256 --seed 20261222",
                "first": (
                    -0.7909245901584692,
                    8.881609450356677,
                    80.61517786796286,
                ),
            }
        ),
        "NFTSM-implicit": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {
                        "k1": 2.8513519564001877,
                        "k2": 0.0003372892326313609,
                        "gamma2": 1.0569290445366084,
                        "k": 2564.6250248613746,
                    }
                ),
                "feasible": False,
                "error": 4.6655879873478804e-05,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune NFTSM-implicit --trials 120 --plants 256 --seed 20261222",
                "first": (
                    0.1628910570080775,
                    4.9205817446948,
                    199.19143483188125,
                ),
            }
        ),
        "SMC-BL": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {
                        "lam": 439.0699297690434,
                        "k": 1.825445144234411,
                        "kd": 276.82820592791995,
                        "phi": 0.07122166321481431,
                    }
                ),
                "feasible": True,
                "error": 0.00026924048178241487,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune SMC-BL --trials 120 --plants 256 --seed 20261222",
                "first": (
                    -3.1015354707852545,
                    184.45158599871277,
                    1.1636447268700292,
                ),
            }
        ),
        "SMC-implicit": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {"lam": 20.993029416733656, "k": 0.10074022210897218, "kd": 713.1424548853229}
                ),
                "feasible": True,
                "error": 0.003955318720476751,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune SMC-implicit --trials 120 --plants 256 --seed 20261222",
                "first": (
                    13.23439220294862,
                    91.21578707891213,
                    4.645743373277989,
                ),
            }
        ),
        "STA-implicit": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {
                        "perturbation_rate": 295.5552360772054,
                        "lam": 46.72623575394155,
                        "k1": 81.23671346490997,
                        "k2": 424.55645797941696,
                    }
                ),
                "feasible": False,
                "error": 0.0007713513580282298,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune STA-implicit --trials 120 --plants 256 --seed 20261222",
                "first": (
                    6.107568922684026,
                    155.89852485852472,
                    4.036844018527243,
                ),
            }
        ),
        "TSM": MappingProxyType(
            {
                "overrides": MappingProxyType(
                    {
                        "k": (25.48009165019291, 12.740045825096455, 5.096018330038582, 25.48009165019291),
                        "rho": 0.0005885924500931321,
                    }
                ),
                "feasible": False,
                "error": 0.00040085835534259365,
                "seed": 20261222,
                "trials": 120,
                "plants": 256,
                "command": "scara-pin tune TSM --trials 120 --plants 256 --seed 20261222",
                "first": (
                    136.08895659795655,
                    190.8122300483366,
                    214.91661334174967,
                ),
            }
        ),
    }
)


#: The tuned sets that are their laws' defaults in :func:`scara_pin.control.build`: none yet. The
#: first run's feasible sets traded millimetres of error for the polyline's flip constraint, and
#: its accurate ones broke it (docs/tuning.md, "What the first run found"); a set becomes a default
#: only once the procedure's constraints are settled. :data:`TUNED` keeps every record meanwhile.
APPLIED: frozenset[str] = frozenset()


def tuned(name: str, family: str | None = None) -> dict[str, object]:
    """The tuned overrides that are ``name``'s defaults (its own set, or ``family``'s), or {} (:data:`APPLIED`).

    The explicit twin of an implicit law takes its twin's tuned gains (``family``): the two are one
    law in two discretisations, compared at the same gains (docs/sliding_laws.md).
    """
    for key in (name, family):
        if key is not None and key in TUNED and key in APPLIED:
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
