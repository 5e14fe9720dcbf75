"""The regressor cross-validation behind ``scara-pin check-regressor``.

:func:`regressor_report` runs every check on seeded random states and returns plain data;
:func:`format_report` renders it as the PASS/FAIL table. Each check has an expected outcome:
the project's own identities must PASS; the paper's printed Eq. (15) is expected to FAIL
where :func:`scara_pin.study.eq15.erratum` says so. The command exits with 0 when every outcome is
the expected one.

States: q uniform within the joint limits (free flyer: on the Lie group), q̇, q̇r, q̈r ~ N(0, 1)
in SI units (:func:`scara_pin.model.reduction.random_sample`).
"""

from __future__ import annotations

import dataclasses
import logging
import unicodedata
from typing import TextIO

import numpy as np

from ..model import dynamics as dy
from ..model import scara_regressor as sr
from ..model.reduction import base_parameters, identify, random_sample
from ..model.regressor import christoffel_coriolis_matrix, slotine_li_regressor, standard_parameters, torque_regressor
from ..model.robot import Robot, as_robot, load_example_robot
from ..model.scara import load_scara
from . import eq15

log = logging.getLogger(__name__)

#: Tolerance of the identities (relative to the largest torque of the sample).
IDENTITY_RTOL = 1e-10
#: Noise of the identification experiment: this fraction of each joint's RMS torque.
NOISE_FRACTION = 0.01
#: Bound on |θ̂ − θ| in standard errors predicted by the least-squares covariance.
NOISE_SIGMAS = 5.0


def _relative(err: np.ndarray, ref: np.ndarray) -> float:
    return float(np.abs(err).max() / max(float(np.abs(ref).max()), 1e-300))


def with_random_armature(robot: Robot, gen: np.random.Generator) -> Robot:
    """A copy with rotor inertias U(0.01, 0.1) on every dof, so that the armature columns count."""
    as_robot("robot", robot)
    other = robot.copy()
    other.model.armature = 0.01 + 0.09 * gen.random(robot.nv)
    return other


def printed_error(robot: Robot, *, samples: int = 200, seed: int = 7) -> dict:
    """Eq. (15) as printed with the robot's base parameters against Pinocchio's M q̈r + C q̇r + G.

    The base parameters are Table 1's for the nominal SCARA.

    Args:
        robot: the SCARA whose base parameters and dynamics are compared.
        samples: number of seeded random states.
        seed: seed of the states.

    Returns:
        ``relative`` per joint ‖e_i‖ / ‖τ_i‖ over the samples, ``overall`` ‖e‖ / ‖τ‖,
        ``max_abs`` per joint [N·m, N·m, N·m, N], and ``inertia_only`` the relative errors
        at q̇ = q̇r = 0 against M q̈r alone (no gravity), which isolate the inertia blocks.
    """
    as_robot("robot", robot)
    gen = np.random.default_rng(seed)
    th = eq15.theta_as_printed(robot.parameters)
    err, ref, err_m, ref_m = [], [], [], []
    zero = np.zeros(4)
    for _ in range(samples):
        q, v, v_ref, a_ref = random_sample(robot, gen)
        tau = dy.reference_torque(robot.model, robot.data, q, v, v_ref, a_ref)
        err.append(eq15.regressor_as_printed(q, v, v_ref, a_ref) @ th - tau)
        ref.append(tau)
        tau_m = dy.mass(robot.model, robot.data, q) @ a_ref
        err_m.append(eq15.regressor_as_printed(q, zero, zero, a_ref) @ th - tau_m)
        ref_m.append(tau_m)
    err, ref, err_m, ref_m = map(np.array, (err, ref, err_m, ref_m))
    return {
        "samples": samples,
        "relative": (np.linalg.norm(err, axis=0) / np.linalg.norm(ref, axis=0)).tolist(),
        "overall": float(np.linalg.norm(err) / np.linalg.norm(ref)),
        "max_abs": np.abs(err).max(axis=0).tolist(),
        "inertia_only": (np.linalg.norm(err_m, axis=0) / np.linalg.norm(ref_m, axis=0)).tolist(),
    }


def identification(robot: Robot, *, samples: int = 500, seed: int = 11, noise_fraction: float = NOISE_FRACTION) -> dict:
    """Least squares on the closed-form base regressor from simulated torques (q̇r = q̇, q̈r = q̈).

    τ = RNEA(q, q̇, q̈) from Pinocchio, without noise and with Gaussian noise of
    ``noise_fraction`` times each joint's RMS torque. The predicted standard errors are
    sqrt(diag(cov)), cov = (WᵀW)⁻¹ Wᵀ Σ W (WᵀW)⁻¹.

    Returns:
        ``theta`` (true, :data:`scara_pin.model.scara_regressor.COLUMNS` order), ``noiseless_error``
        max |θ̂ − θ| / max |θ|, ``noise_std`` per joint [N·m | N], ``estimate``, ``abs_error``,
        ``rel_error`` (None where θ = 0), ``std_error`` (predicted), and ``sigmas`` =
        max |θ̂ − θ| / standard error.
    """
    as_robot("robot", robot)
    gen = np.random.default_rng(seed)
    ys, taus = [], []
    for _ in range(samples):
        q, v, _, a = random_sample(robot, gen)
        ys.append(sr.regressor(q, v, v, a))
        taus.append(dy.rnea(robot.model, robot.data, q, v, a))
    y, tau = np.array(ys), np.array(taus)
    th = sr.theta(robot.parameters)
    noiseless = identify(y, tau)
    std = noise_fraction * np.sqrt(np.mean(tau**2, axis=0))
    noisy = identify(y, tau + gen.standard_normal(tau.shape) * std)
    w = y.reshape(-1, y.shape[-1])
    sigma = np.tile(std, samples) ** 2
    inv = np.linalg.inv(w.T @ w)
    cov = inv @ (w.T * sigma) @ w @ inv
    se = np.sqrt(np.diag(cov))
    err = noisy - th
    rel = [abs(e) / abs(t) if t != 0 else None for e, t in zip(err.tolist(), th.tolist())]
    return {
        "samples": samples,
        "columns": list(sr.COLUMNS),
        "theta": th.tolist(),
        "noiseless_error": float(np.abs(noiseless - th).max() / np.abs(th).max()),
        "noise_fraction": noise_fraction,
        "noise_std": std.tolist(),
        "estimate": noisy.tolist(),
        "abs_error": np.abs(err).tolist(),
        "rel_error": rel,
        "std_error": se.tolist(),
        "sigmas": float(np.max(np.abs(err) / se)),
    }


def _check(name: str, robot: str, value: float, tolerance: float, expected: str = "PASS", detail: str = "") -> dict:
    status = "PASS" if value <= tolerance else "FAIL"
    return {
        "check": name,
        "robot": robot,
        "value": float(value),
        "tolerance": float(tolerance),
        "status": status,
        "expected": expected,
        "detail": detail,
    }


def _identity_checks(name: str, robot: Robot, gen: np.random.Generator, samples: int) -> list[dict]:
    arm = with_random_armature(robot, gen)
    pi = standard_parameters(arm)
    rnea_err = sl_err = torsion = christoffel = 0.0
    for _ in range(samples):
        q, v, v_ref, a_ref = random_sample(arm, gen)
        tau = dy.rnea(arm.model, arm.data, q, v, a_ref)
        rnea_err = max(rnea_err, _relative(torque_regressor(arm, q, v, a_ref) @ pi - tau, tau))
        ref = dy.reference_torque(arm.model, arm.data, q, v, v_ref, a_ref)
        sl_err = max(sl_err, _relative(slotine_li_regressor(arm, q, v, v_ref, a_ref) @ pi - ref, ref))
        c_v = dy.coriolis(arm.model, arm.data, q, v)
        c_w = dy.coriolis(arm.model, arm.data, q, v_ref)
        torsion = max(torsion, _relative(c_v @ v_ref - c_w @ v, c_v @ v_ref))
        if arm.nq == arm.nv:
            christoffel = max(christoffel, _relative(christoffel_coriolis_matrix(arm, q, v) - c_v, c_v))
    free = arm.nq != arm.nv
    out = [
        _check("Y π = RNEA (rotor inertias included)", name, rnea_err, IDENTITY_RTOL),
        _check("Slotine–Li Y π = M q̈r + C q̇r + G, q̇r ≠ q̇", name, sl_err, IDENTITY_RTOL),
        _check(
            "Pinocchio's C torsion-free: C(q̇) q̇r = C(q̇r) q̇",
            name,
            torsion,
            IDENTITY_RTOL,
            expected="FAIL" if free else "PASS",
            detail="free flyer: velocities are twists, no Christoffel C exists" if free else "",
        ),
    ]
    if not free:
        out.append(_check("Pinocchio's C = Christoffel-symbol C", name, christoffel, IDENTITY_RTOL))
    base = base_parameters(arm)
    fresh = 0.0
    for _ in range(samples):
        q, v, v_ref, a_ref = random_sample(arm, gen)
        y = slotine_li_regressor(arm, q, v, v_ref, a_ref)
        fresh = max(fresh, _relative(base.regressor(y) @ base.parameters(pi) - y @ pi, y @ pi))
    weakest, dependent = base.gap
    out.append(
        _check(
            f"base reduction: rank {base.rank}, Y_base θ = Y π on fresh states",
            name,
            fresh,
            IDENTITY_RTOL,
            detail=f"|R_kk|/|R_11|: weakest kept {weakest:.2g}, largest dropped {dependent:.2g}",
        )
    )
    return out


def regressor_report(*, samples: int = 20, seed: int = 2007, example_robots: bool = True) -> dict:
    """Every check of the regressor cross-validation, as plain data (JSON-serialisable).

    Args:
        samples: random states per identity check.
        seed: seed of the numpy generator.
        example_robots: also check ur5 and solo12 (example-robot-data).

    Returns:
        ``checks`` (list of dicts: check, robot, value, tolerance, status, expected, detail),
        ``ok`` (every status equals its expectation), ``printed_error``
        (:func:`printed_error`), ``identification`` (:func:`identification`), ``erratum``,
        ``base_parameters`` (the numerical grouping of the SCARA, one line each).
    """
    gen = np.random.default_rng(seed)
    scara = load_scara()
    robots = {"scara": scara}
    if example_robots:
        for name in ("ur5", "solo12"):
            log.info("loading %s", name)
            robots[name] = load_example_robot(name)
    checks = []
    for name, robot in robots.items():
        checks += _identity_checks(name, robot, gen, samples)

    base = base_parameters(scara)
    closed = sr.scara_grouping(scara)
    checks.append(_check("numerical base rank = closed form (11)", "scara", abs(base.rank - len(sr.COLUMNS)), 0.0))
    t = closed[:, list(base.independent)]
    grouping_residual = float(np.abs(closed - t @ base.grouping).max())
    checks.append(
        _check(
            "closed-form grouping = T · numerical grouping",
            "scara",
            grouping_residual,
            1e-9,
            detail=f"cond(T) = {np.linalg.cond(t):.3g}",
        )
    )
    in_closed = base.expressed_in(closed, sr.COLUMNS)
    col_err = ident_err = 0.0
    for _ in range(samples):
        q, v, v_ref, a_ref = random_sample(scara, gen)
        y = sr.regressor(q, v, v_ref, a_ref)
        col_err = max(col_err, _relative(y - in_closed.regressor(slotine_li_regressor(scara, q, v, v_ref, a_ref)), y))
        ref = dy.reference_torque(scara.model, scara.data, q, v, v_ref, a_ref)
        ident_err = max(ident_err, _relative(y @ sr.theta(scara.parameters) - ref, ref))
    checks.append(_check("sr.regressor = Pinocchio base regressor, column by column", "scara", col_err, 1e-10))
    checks.append(_check("sr.regressor θ = M q̈r + C q̇r + G", "scara", ident_err, IDENTITY_RTOL))

    printed = printed_error(scara)
    checks.append(
        _check(
            "Eq. (15) as printed, Table 1 θ, vs M q̈r + C q̇r + G",
            "scara",
            printed["overall"],
            IDENTITY_RTOL,
            expected="FAIL",
            detail="relative error per joint " + ", ".join(f"{x:.2g}" for x in printed["relative"]),
        )
    )
    wrong = disagreeing_entries(scara, gen, samples)
    claimed = sorted(r.entry for r in eq15.erratum() if r.kind == "entry")
    checks.append(
        {
            "check": "Eq. (15) entries that disagree with Pinocchio = erratum",
            "robot": "scara",
            "value": float(len(wrong)),
            "tolerance": 0.0,
            "status": "FAIL" if wrong else "PASS",
            "expected": "FAIL" if claimed else "PASS",
            "detail": f"{len(wrong)} of 44 disagree: {', '.join(wrong)}",
        }
    )
    if wrong != claimed:
        checks[-1]["expected"] = "erratum lists " + ", ".join(claimed)

    ident = identification(scara)
    checks.append(_check("least squares, no noise: θ̂ = θ", "scara", ident["noiseless_error"], 1e-10))
    checks.append(
        _check(
            f"least squares, {ident['noise_fraction']:.0%} torque noise: |θ̂ − θ| within {NOISE_SIGMAS:g} σ",
            "scara",
            ident["sigmas"],
            NOISE_SIGMAS,
            detail=f"max error {ident['sigmas']:.2g} predicted standard errors",
        )
    )
    ok = all(c["status"] == c["expected"] for c in checks)
    return {
        "checks": checks,
        "ok": ok,
        "printed_error": printed,
        "identification": ident,
        "erratum": [dataclasses.asdict(r) for r in eq15.erratum()],
        "base_parameters": base.describe(),
    }


def disagreeing_entries(robot: Robot, gen: np.random.Generator, samples: int = 20) -> list[str]:
    """Ids of the printed entries of Eq. (15) that differ from Pinocchio's (sorted).

    The correct entry of printed column j is the column of its parameter in Pinocchio's base
    regressor expressed in the closed-form base parameters (ZZ3 and ZZ4: the ZZ3R column).
    """
    as_robot("robot", robot)
    closed = base_parameters(robot).expressed_in(sr.scara_grouping(robot), sr.COLUMNS)
    index = [sr.COLUMNS.index(eq15.PRINTED_TO_BASE[c]) for c in eq15.PRINTED_COLUMNS]
    bad = np.zeros((4, 11), dtype=bool)
    for _ in range(samples):
        q, v, v_ref, a_ref = random_sample(robot, gen)
        correct = closed.regressor(slotine_li_regressor(robot, q, v, v_ref, a_ref))[:, index]
        printed = eq15.regressor_as_printed(q, v, v_ref, a_ref)
        bad |= ~np.isclose(printed, correct, rtol=1e-9, atol=1e-9)
    return sorted(eq15.entry_id(i + 1, j + 1) for i, j in zip(*np.nonzero(bad)))


def _width(text: str) -> int:
    """Columns a string takes in a terminal (combining marks such as the dot of q̇ take none)."""
    return sum(not unicodedata.combining(ch) for ch in text)


def format_report(report: dict) -> str:
    """The report as a text table (one line per check), then the verdict."""
    rows = [("check", "robot", "value", "tol", "result", "expected")]
    for c in report["checks"]:
        rows.append((c["check"], c["robot"], f"{c['value']:.2g}", f"{c['tolerance']:.0e}", c["status"], c["expected"]))
    widths = [max(_width(r[k]) for r in rows) for k in range(len(rows[0]))]
    lines = ["  ".join(cell + " " * (w - _width(cell)) for cell, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    for c in report["checks"]:
        if c["detail"]:
            lines.append(f"  {c['check']} [{c['robot']}]: {c['detail']}")
    pe = report["printed_error"]
    lines.append(
        "Eq. (15) as printed vs Pinocchio: relative error per joint "
        + ", ".join(f"{x:.2g}" for x in pe["relative"])
        + f" (overall {pe['overall']:.2g}); at q̇ = q̇r = 0 against M q̈r: "
        + ", ".join(f"{x:.2g}" for x in pe["inertia_only"])
    )
    lines.append(f"erratum: {len(report['erratum'])} records (docs/regressor.md)")
    lines.append("all outcomes as expected" if report["ok"] else "UNEXPECTED OUTCOME: see the table")
    return "\n".join(lines) + "\n"


def main_check_regressor(*, json_output: bool = False, out: TextIO | None = None) -> int:
    """``scara-pin check-regressor``: print the report; 0 when every outcome is as expected.

    Args:
        json_output: write the report as JSON instead of the table.
        out: the stream written to; default ``sys.stdout``.

    Returns:
        The exit status: 0 when every outcome is the expected one, else 1.
    """
    import json
    import sys

    report = regressor_report()
    stream = out or sys.stdout
    if json_output:
        stream.write(json.dumps(report, indent=2, allow_nan=False) + "\n")
    else:
        stream.write(format_report(report))
    return 0 if report["ok"] else 1


def measured_markdown(robot: Robot | None = None) -> str:
    """The measured errors of ``docs/regressor.md`` (printed Eq. 15, identification with noise).

    Deterministic (seeded); a test compares the committed block with this text.
    """
    as_robot("robot", robot, optional=True)
    robot = load_scara() if robot is None else robot
    pe = printed_error(robot)
    ident = identification(robot)
    units = ("N·m", "N·m", "N·m", "N")
    lines = [
        f"Eq. (15) as printed with θ from Table 1 (Ia2 = Ia3 = 0, ZZ4 = {eq15.nominal_zz4():.3g} kg·m²) against "
        f"Pinocchio's M q̈r + C q̇r + G, {pe['samples']} seeded states (q uniform within the limits; q̇, q̇r, q̈r "
        "~ N(0, 1) in SI units):",
        "",
        "| joint | ‖error‖ / ‖τ‖ | at q̇ = q̇r = 0, against M q̈r | max abs error |",
        "|---|---|---|---|",
    ]
    for j in range(4):
        lines.append(
            f"| {j + 1} | {pe['relative'][j]:.2g} | {pe['inertia_only'][j]:.2g} | {pe['max_abs'][j]:.2g} {units[j]} |"
        )
    lines.append(f"| all | {pe['overall']:.2g} | | |")
    lines += [
        "",
        f"Least squares on `sr.regressor` (q̇r = q̇, q̈r = q̈) from {ident['samples']} simulated torques: "
        f"without noise the largest error is {ident['noiseless_error']:.1g} of max |θ|; with Gaussian noise of "
        f"{ident['noise_fraction']:.0%} of each joint's RMS torque (σ = "
        + ", ".join(f"{s:.2g}" for s in ident["noise_std"])
        + " N·m, N·m, N·m, N):",
        "",
        "| parameter | θ | θ̂ | abs. error | rel. error | predicted std. error |",
        "|---|---|---|---|---|---|",
    ]
    for k, name in enumerate(ident["columns"]):
        rel = ident["rel_error"][k]
        lines.append(
            f"| {name} | {ident['theta'][k]:.4g} | {ident['estimate'][k]:.4g} | {ident['abs_error'][k]:.2g} | "
            f"{'—' if rel is None else format(rel, '.2g')} | {ident['std_error'][k]:.2g} |"
        )
    lines += ["", f"The largest error is {ident['sigmas']:.2g} predicted standard errors."]
    return "\n".join(lines) + "\n"
