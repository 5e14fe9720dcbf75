"""The stated procedure that chose the retuned sliding gains, on the paper's circle alone.

:func:`tune_itsm` runs the implicit terminal sliding controller
(:class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController`) on the
scenario ``circle/main`` only (nominal plant, left elbow, 3 s, T = 1 ms, recorded at 10 kHz),
over a coarse grid, and returns the chosen constructor keyword arguments. Every other paper
scenario (the polyline's corner, ±35 % plants, the kicks, the right elbow) is the test, not
the training set (``benchmarks/targets.py``). The result is frozen as
:data:`scara_pin.control.gains.ITSM_TUNED`; ``tests/test_tuning.py`` checks that this search
still returns it.

The grid (:data:`K_FACTORS` × :data:`LAMBDA_FLOORS`): K = c × the paper's K, Λ_i = max(the
paper's Λ_i, L); ρ = the paper's 0.045, the robust term without gravity's column
(:data:`~scara_pin.control.gains.ROBUST_COLUMNS_NO_GRAVITY`); p, r, ε the paper's. Raising a
*floor* of Λ speeds the slow joints' surfaces (the paper's Λ3 = 15 s⁻¹) without raising the
fast ones: the surface term is explicit, and joint 1's Λ1 = 120 s⁻¹ already gives
T (2 − p) ε^(p−1) Λ1 ≈ 0.76 in the ε band, near the explicit limit (docs/controllers.md).

A candidate is *admissible* on the circle when, measured between the ticks (``result.fine``):

1. the torque increment never changes sign in the stationary window 0.5–3 s on any joint
   (:func:`~scara_pin.sim.chatter.increment_sign_change_rate` = 0, threshold 0.01 N·m);
2. its stationary error is ≤ 10 × CTC's on the same run;
3. its settling time to 1e-5 m is ≤ CTC's.

Among the admissible candidates the one with the smallest integral of the Cartesian error
∫ ‖e‖ dt over the run (trapezoid on the 10 kHz record) wins, compared at three significant
digits so that a last-bit difference cannot change the choice; a tie goes to the earlier
candidate of the grid (the smaller gains).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..control import registry
from ..control.gains import ROBUST_COLUMNS_NO_GRAVITY
from ..control.terminal_sliding import PAPER_K, PAPER_LAMBDA, PAPER_RHO
from ..model.robot import Robot, as_robot
from ..model.scara import load_scara
from ..sim.chatter import increment_sign_change_rate
from ..sim.metrics import corner_error, recovery_time, settling_time, stationary_error
from ..sim.results import SimulationResult
from .scenarios import Scenario, run_scenario

#: The grid's factors c of the paper's K [dimensionless].
K_FACTORS: tuple[float, ...] = (1.0, 3.0, 10.0)
#: The grid's floors L of Λ (0: the paper's Λ) [1/s · rad^(1−p)].
LAMBDA_FLOORS: tuple[float, ...] = (0.0, 60.0, 120.0)
#: The circle's stationary window [s] and the settling tolerance [m] of the criteria.
STATIONARY = (0.5, 3.0)
SETTLING_TOLERANCE = 1e-5
#: Stationary error allowed, as a multiple of CTC's [dimensionless].
ERROR_RATIO = 10.0

#: The training scenario: the paper's circle, main reading (``circle/main``).
CIRCLE = Scenario(experiment="circle", controller="TSM")


@dataclass(frozen=True, kw_only=True)
class Candidate:
    """One point of the grid, measured on the circle between the ticks.

    Attributes:
        k_factor: c, K = c × the paper's K; lambda_floor: L, Λ_i = max(Λ_i, L).
        stationary: stationary error [m]; settling: settling time to 1e-5 m [s];
        sign_changes: the largest increment sign-change rate over the joints; iae: ∫‖e‖ dt [m·s].
        admissible: the three criteria of the module docstring hold.
    """

    k_factor: float
    lambda_floor: float
    stationary: float
    settling: float
    sign_changes: float
    iae: float
    admissible: bool


def candidate_gains(k_factor: float, lambda_floor: float) -> dict[str, object]:
    """The constructor keyword arguments of one grid point (module docstring).

    Args:
        k_factor: c > 0, K = c × the paper's K [dimensionless].
        lambda_floor: L ≥ 0, Λ_i = max(the paper's Λ_i, L) [1/s · rad^(1−p)].

    Returns:
        ``k``, ``lam`` (tuples of four floats), ``rho`` and ``robust_columns``.
    """
    return {
        "k": tuple(k_factor * k for k in PAPER_K),
        "lam": tuple(max(lam, lambda_floor) for lam in PAPER_LAMBDA),
        "rho": PAPER_RHO,
        "robust_columns": ROBUST_COLUMNS_NO_GRAVITY,
    }


def _iae(fine: SimulationResult) -> float:
    """∫ ‖e‖ dt over the fine record, trapezoid [m·s]."""
    e, t = fine.task_error, fine.t
    return float(np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(t)))


def _three_digits(x: float) -> float:
    return float(f"{x:.3g}")


def evaluate(nominal: Robot, k_factor: float, lambda_floor: float, ctc: SimulationResult) -> Candidate:
    """Run one grid point on the circle and score it against CTC's run ``ctc`` (module docstring).

    Args:
        nominal: the controller's nominal SCARA (the circle's plant is its copy).
        k_factor: c of the grid [dimensionless].
        lambda_floor: L of the grid [1/s · rad^(1−p)].
        ctc: CTC's run of the circle with ``output_rate=10_000``.

    Returns:
        The :class:`Candidate`.
    """
    as_robot("nominal", nominal)
    ctrl = registry.build("ITSM", nominal, dt=CIRCLE.dt, **candidate_gains(k_factor, lambda_floor))
    res = run_scenario(CIRCLE, nominal, controller=ctrl, output_rate=10_000)
    stat = stationary_error(res.fine, STATIONARY)
    settle = settling_time(res.fine, SETTLING_TOLERANCE)
    flips = float(increment_sign_change_rate(res, window=STATIONARY).max())
    ok = (
        flips == 0
        and stat <= ERROR_RATIO * stationary_error(ctc.fine, STATIONARY)
        and settle <= settling_time(ctc.fine, SETTLING_TOLERANCE)
    )
    return Candidate(
        k_factor=k_factor,
        lambda_floor=lambda_floor,
        stationary=stat,
        settling=settle,
        sign_changes=flips,
        iae=_iae(res.fine),
        admissible=ok,
    )


def tune_itsm(
    nominal: Robot | None = None,
    k_factors: tuple[float, ...] = K_FACTORS,
    lambda_floors: tuple[float, ...] = LAMBDA_FLOORS,
) -> tuple[dict[str, object], list[Candidate]]:
    """The retuned ITSM gains by the search of the module docstring, on ``circle/main`` alone.

    Args:
        nominal: the controller's nominal SCARA (default :func:`~scara_pin.model.scara.load_scara`).
        k_factors: the grid's factors of the paper's K [dimensionless].
        lambda_floors: the grid's floors of Λ [1/s · rad^(1−p)].

    Returns:
        (the chosen keyword arguments of
        :class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController`, every
        :class:`Candidate` in grid order). With the defaults the first equals
        :data:`scara_pin.control.gains.ITSM_TUNED`.

    Raises:
        RuntimeError: no candidate is admissible.
    """
    nominal = nominal or load_scara()
    ctc = run_scenario(CIRCLE, nominal, controller=registry.build("CTC", nominal, dt=CIRCLE.dt), output_rate=10_000)
    table = [evaluate(nominal, c, floor, ctc) for c in k_factors for floor in lambda_floors]
    admissible = [cand for cand in table if cand.admissible]
    if not admissible:
        raise RuntimeError("no admissible candidate on the circle: widen the grid")
    best = min(admissible, key=lambda cand: _three_digits(cand.iae))  # min keeps the first of a tie
    return candidate_gains(best.k_factor, best.lambda_floor), table


def gains_table(table: list[Candidate]) -> Mapping[tuple[float, float], Candidate]:
    """The candidates by (k_factor, lambda_floor).

    Args:
        table: the second value of :func:`tune_itsm`.
    """
    return {(c.k_factor, c.lambda_floor): c for c in table}


#: Steady-state windows of the sign-change criterion per experiment [s]: after the start's
#: transient; the polyline's before and after its corner; the hold's after the kick's recovery.
STEADY_WINDOWS: Mapping[str, tuple[tuple[float, float], ...]] = {
    "circle": (STATIONARY,),
    "uncertainty": (STATIONARY,),
    "polyline": ((0.5, 1.4), (2.0, 3.0)),
    "disturbance": ((0.5, 1.0),),
}
#: The recovery tolerance after a kick: the joint's error stays below it [rad].
RECOVERY_TOLERANCE = 1e-4


def scenario_metrics(scenario: Scenario, result: SimulationResult) -> dict[str, float]:
    """The metrics of the targets for one run, between the ticks (``result.fine``).

    ``sign changes`` (the largest :func:`~scara_pin.sim.chatter.increment_sign_change_rate`
    over the joints and the :data:`STEADY_WINDOWS`) always; ``stationary [m]`` and
    ``settling [s]`` (to 1e-5 m) on the circle and under uncertainty; ``corner [m]`` on the
    polyline; ``recovery [s]`` (the kicked joint's error below 1e-4 rad) after a kick.

    Args:
        scenario: the scenario that was run.
        result: its result, with ``output_rate`` set (``result.fine``).

    Returns:
        The metrics by name.
    """
    fine = result.fine
    out = {
        "sign changes": max(
            float(increment_sign_change_rate(result, window=w).max()) for w in STEADY_WINDOWS[scenario.experiment]
        )
    }
    if scenario.experiment in ("circle", "uncertainty"):
        out["stationary [m]"] = stationary_error(fine, STATIONARY)
        out["settling [s]"] = settling_time(fine, SETTLING_TOLERANCE)
    elif scenario.experiment == "polyline":
        out["corner [m]"] = corner_error(fine)
    else:
        kick = scenario.kick
        out["recovery [s]"] = recovery_time(fine, kick.joint, start=kick.time, tolerance=RECOVERY_TOLERANCE)
    return out
