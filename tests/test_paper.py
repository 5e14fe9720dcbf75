"""The paper's Eq. (15) against Pinocchio: as printed (scara_pin.eq15.regressor_as_printed, with
the erratum as strict xfails) and as it should read (scara_pin.sr.regressor, re-derived
with sympy). Random seeded states; the reference is always Pinocchio's M q̈r + C q̇r + G.
"""

from __future__ import annotations

import importlib.util
import json
import re

import numpy as np
import pinocchio as pin
import pytest
import sympy
from numerics import random_state, rng

import scara_pin as sp
from scara_pin.cli import main
from scara_pin.exceptions import NonFiniteError, NonFiniteResultError, ShapeError
from scara_pin.model import reduction as bp
from scara_pin.model import regressor as rg
from scara_pin.model import scara_regressor as sr
from scara_pin.model.dynamics import reference_torque
from scara_pin.model.parameters import D2, D3, GRAVITY, NOMINAL_BASE, TABLE1
from scara_pin.study import eq15
from scara_pin.study import regressor_report as rr

N_STATES = 15

# --- the ASCII notation of scara_pin.study.eq15, parsed by sympy -------------------------------------
_Q = sympy.symbols("q1:5", real=True)
_DQ = sympy.symbols("dq1:5", real=True)
_DQR = sympy.symbols("dqr1:5", real=True)
_DDQR = sympy.symbols("ddqr1:5", real=True)
_ARGS = (*_Q, *_DQ, *_DQR, *_DDQR)
_LOCAL = {
    **{str(s): s for s in _ARGS},
    "C2": sympy.cos(_Q[1]),
    "S2": sympy.sin(_Q[1]),
    "C3": sympy.cos(_Q[2]),
    "S3": sympy.sin(_Q[2]),
    "C23": sympy.cos(_Q[1] + _Q[2]),
    "S23": sympy.sin(_Q[1] + _Q[2]),
    "dq12": _DQ[0] + _DQ[1],
    "dq123": _DQ[0] + _DQ[1] + _DQ[2],
    "dqr12": _DQR[0] + _DQR[1],
    "dqr123": _DQR[0] + _DQR[1] + _DQR[2],
    "d2": sympy.Float(D2),
    "d3": sympy.Float(D3),
    "g": sympy.Float(GRAVITY),
}


def _function(text: str):
    """The expression ``text`` of the paper module's notation as f(q, v, v_ref, a_ref)."""
    expr = sympy.parse_expr(text, local_dict=_LOCAL)
    assert expr.free_symbols <= set(_ARGS), text
    f = sympy.lambdify(_ARGS, expr, "math")
    return lambda q, v, vr, ar: float(f(*q, *v, *vr, *ar))


def _states(offset, n=N_STATES):
    gen = rng(offset)
    scara = sp.load_scara()
    for _ in range(n):
        q, v, a = random_state(scara, gen)
        yield q, v, gen.standard_normal(4), a


@pytest.fixture(scope="module")
def pinocchio_base(scara):
    """Pinocchio's base regressor, expressed in the closed-form base parameters (sr.COLUMNS)."""
    closed = bp.base_parameters(scara).expressed_in(sr.scara_grouping(scara), sr.COLUMNS)
    return lambda q, v, vr, ar: closed.regressor(rg.slotine_li_regressor(scara, q, v, vr, ar))


# --- the correct closed form --------------------------------------------------------------------


def test_regressor_identity(scara):
    theta = sr.theta(scara.parameters)
    for q, v, vr, ar in _states(1):
        ref = reference_torque(scara.model, scara.data, q, v, vr, ar)
        np.testing.assert_allclose(sr.regressor(q, v, vr, ar) @ theta, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("column", sr.COLUMNS)
def test_regressor_column_equals_pinocchio(column, pinocchio_base):
    k = sr.COLUMNS.index(column)
    for q, v, vr, ar in _states(2):
        expected = pinocchio_base(q, v, vr, ar)[:, k]
        np.testing.assert_allclose(sr.regressor(q, v, vr, ar)[:, k], expected, rtol=0, atol=1e-10)


def _derivation(repo):
    spec = importlib.util.spec_from_file_location(
        "derive_scara_regressor", repo / "tools" / "derive_scara_regressor.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.derive()


def test_regressor_equals_the_sympy_derivation(repo, scara):
    """Re-derive Y from the links' standard parameters (Lagrange, Christoffel C) and compare;
    the derived C, evaluated with the model's θ, is also Pinocchio's computeCoriolisMatrix."""
    res = _derivation(repo)
    assert tuple(map(str, res["theta"])) == sr.COLUMNS
    values = {res["d2"]: D2, res["d3"]: D3, res["g"]: GRAVITY}
    args = (*res["q"], *res["dq"], *res["dqr"], *res["ddqr"])
    y = sympy.lambdify(args, res["Y"].subs(values), "numpy")
    th = dict(zip(res["theta"], sr.theta(scara.parameters)))
    c = sympy.lambdify((*res["q"], *res["dq"]), res["C"].subs({**values, **th}), "numpy")
    for q, v, vr, ar in _states(3):
        np.testing.assert_allclose(sr.regressor(q, v, vr, ar), np.array(y(*q, *v, *vr, *ar), float), atol=1e-12)
        cp = pin.computeCoriolisMatrix(scara.model, scara.data, q, v)
        np.testing.assert_allclose(np.array(c(*q, *v), float), cp, atol=1e-12)


def test_correct_entries_as_text_equal_the_regressor():
    funcs = {(i, name): _function(eq15.CORRECT.get((i, name), "0")) for i in range(1, 5) for name in sr.COLUMNS}
    for q, v, vr, ar in _states(4, 5):
        y = sr.regressor(q, v, vr, ar)
        for (i, name), f in funcs.items():
            assert y[i - 1, sr.COLUMNS.index(name)] == pytest.approx(f(q, v, vr, ar), abs=1e-12), (i, name)


def test_printed_entries_as_text_equal_regressor_as_printed():
    assert len(eq15.PRINTED) == 44
    funcs = {eid: _function(text) for eid, text in eq15.PRINTED.items()}
    for q, v, vr, ar in _states(5, 5):
        y = eq15.regressor_as_printed(q, v, vr, ar)
        for i in range(1, 5):
            for j in range(1, 12):
                eid = eq15.entry_id(i, j)
                assert y[i - 1, j - 1] == pytest.approx(funcs[eid](q, v, vr, ar), abs=1e-12), eid


def test_theta_order_and_values(scara):
    th = sr.theta(scara.parameters)
    assert th.tolist() == [scara.parameters[k] for k in sr.COLUMNS]
    assert th[sr.COLUMNS.index("MX2R")] == TABLE1["MX2R"]
    printed = eq15.theta_as_printed(NOMINAL_BASE)
    z3, z4 = printed[[eq15.PRINTED_COLUMNS.index("ZZ3"), eq15.PRINTED_COLUMNS.index("ZZ4")]]
    assert z3 + z4 == pytest.approx(TABLE1["ZZ3R"], rel=1e-15)
    assert z4 == pytest.approx(scara.model.inertias[4].toDynamicParameters()[9], rel=1e-12)
    with pytest.raises(sp.InvalidInputError, match=r"^base: .*missing \['M4'\]"):
        sr.theta(TABLE1 | {"Ia2": 0.0, "Ia3": 0.0})
    with pytest.raises(sp.InvalidInputError, match=r"^base\['ZZ1R'\]: expected a finite number"):
        sr.theta(NOMINAL_BASE | {"ZZ1R": float("nan")})
    with pytest.raises(sp.InvalidInputError, match=r"^base: expected a mapping"):
        sr.theta([1.0] * 11)


@pytest.mark.parametrize("func", [sr.regressor, eq15.regressor_as_printed])
def test_bad_inputs_name_the_argument(func):
    good = {"q": np.zeros(4), "v": np.zeros(4), "v_ref": np.zeros(4), "a_ref": np.zeros(4)}
    for name in good:
        for bad, error, pattern in [
            (np.zeros(3), ShapeError, r"expected an array of shape \(4,\)"),
            (np.array([0.0, np.nan, 0.0, 0.0]), NonFiniteError, r"expected finite entries.*index \(1,\)"),
            (np.array([0.0, 0.0, np.inf, 0.0]), NonFiniteError, "expected finite entries"),
            ("four", sp.InvalidInputError, "expected"),
        ]:
            with pytest.raises(error, match=rf"^{name}: {pattern}") as info:
                func(**(good | {name: bad}))
            assert info.value.argument == name


def test_fast_path_equals_generic_inputs():
    for q, v, vr, ar in _states(6, 5):
        lists = [x.tolist() for x in (q, v, vr, ar)]
        np.testing.assert_array_equal(sr.regressor(q, v, vr, ar), sr.regressor(*lists))
    # finite entries whose sum overflows take the generic path, which accepts them (q1 and q4 do
    # not enter Y, so its result stays finite)
    huge = np.array([1e308, 1e308, 0.0, 0.0])
    y = sr.regressor(huge, np.zeros(4), np.zeros(4), np.zeros(4))
    assert y.shape == (4, 11) and np.all(np.isfinite(y))
    # finite inputs with a non-finite result are a named error, not a silent inf
    with pytest.raises(NonFiniteResultError):
        sr.regressor(np.zeros(4), np.full(4, 1e308), np.zeros(4), np.zeros(4))


def test_scara_grouping_needs_a_scara(example_robots):
    with pytest.raises(sp.InvalidInputError, match=r"^robot: expected a SCARA chain"):
        sr.scara_grouping(example_robots["ur5"])


# --- Eq. (15) as printed: one test per entry, the erratum as strict xfails ----------------------

_ERRATUM = {r.entry: r for r in eq15.erratum()}


def _entry_params():
    for i in range(1, 5):
        for j in range(1, 12):
            eid = eq15.entry_id(i, j)
            record = _ERRATUM.get(eid)
            marks = [pytest.mark.xfail(strict=True, reason=f"{eid}: {record.reason}")] if record else []
            yield pytest.param(i, j, id=eid, marks=marks)


@pytest.mark.parametrize("row, column", list(_entry_params()))
def test_printed_entry_equals_pinocchio(row, column, pinocchio_base):
    """Printed y_ij against the same entry of Pinocchio's base regressor (printed columns ZZ3 and
    ZZ4 against the ZZ3R column), at random states with q̇r ≠ q̇."""
    k = sr.COLUMNS.index(eq15.PRINTED_TO_BASE[eq15.PRINTED_COLUMNS[column - 1]])
    for q, v, vr, ar in _states(7):
        printed = eq15.regressor_as_printed(q, v, vr, ar)[row - 1, column - 1]
        expected = pinocchio_base(q, v, vr, ar)[row - 1, k]
        assert printed == pytest.approx(expected, abs=1e-9), eq15.entry_id(row, column)


@pytest.mark.xfail(strict=True, reason="Eq. (15) as printed is wrong: see eq15.erratum()")
def test_printed_regressor_with_table1_equals_pinocchio(scara):
    err = rr.printed_error(scara)
    per_joint = ", ".join(f"{x:.2g}" for x in err["relative"])
    assert err["overall"] < 1e-10, (
        f"Eq. (15) as printed, θ from Table 1: relative error {err['overall']:.2g} "
        f"(per joint {per_joint}; max abs {np.round(err['max_abs'], 3).tolist()} N·m, N)"
    )


@pytest.mark.xfail(strict=True, reason="y412: " + _ERRATUM["y412"].reason)
def test_printed_regressor_carries_gravity(scara):
    z = np.zeros(4)
    for q, _, _, _ in _states(8, 3):
        g = pin.computeGeneralizedGravity(scara.model, scara.data, q)
        np.testing.assert_allclose(eq15.regressor_as_printed(q, z, z, z) @ eq15.theta_as_printed(NOMINAL_BASE), g)


def test_gravity_acts_on_joint_four_through_m4(scara):
    """What the missing column carries: G = (0, 0, 0, M4 g), the M4 column of sr.regressor."""
    z = np.zeros(4)
    for q, _, _, _ in _states(9, 3):
        g = pin.computeGeneralizedGravity(scara.model, scara.data, q)
        np.testing.assert_allclose(g, [0, 0, 0, scara.parameters["M4"] * GRAVITY], atol=1e-12)
        np.testing.assert_allclose(sr.regressor(q, z, z, z) @ sr.theta(scara.parameters), g, atol=1e-12)
        np.testing.assert_array_equal(eq15.regressor_as_printed(q, z, z, z), 0)


def test_printed_regressor_has_no_velocity_terms():
    """Backs "velocity terms missing": the printed Y ignores q̇ and q̇r, the correct entries
    flagged so do not."""
    flagged = [r for r in eq15.erratum() if r.kind == "entry" and "missing" in r.reason]
    assert {r.parameter for r in flagged} == {"MX2R", "MX3R", "MY2R", "MY3R"}
    for q, v, vr, ar in _states(10, 5):
        z = np.zeros(4)
        np.testing.assert_array_equal(eq15.regressor_as_printed(q, v, vr, ar), eq15.regressor_as_printed(q, z, z, ar))
        diff = sr.regressor(q, v, vr, ar) - sr.regressor(q, z, z, ar)
        for r in flagged:
            assert abs(diff[r.row - 1, sr.COLUMNS.index(r.parameter)]) > 1e-6, r.entry


def _printed_blocks(q):
    """The printed q̈r coefficients of each column: blocks[j][:, k] = column j at q̈r = e_k."""
    z = np.zeros(4)
    ys = [eq15.regressor_as_printed(q, z, z, np.eye(4)[k]) for k in range(4)]
    return {name: np.stack([y[:, j] for y in ys], axis=1) for j, name in enumerate(eq15.PRINTED_COLUMNS)}


def test_printed_inertia_blocks_are_not_inertias():
    """Backs the reasons: ZZ2, ZZ3 blocks indefinite; MX3R, MY3R blocks asymmetric; MX2R, MY2R
    symmetric but not the correct coefficients; ZZ4 and the rotor inertias right."""
    z = np.zeros(4)
    for q, _, _, _ in _states(11, 5):
        printed = _printed_blocks(q)
        correct = {
            n: np.stack([sr.regressor(q, z, z, np.eye(4)[k])[:, j] for k in range(4)], axis=1)
            for j, n in enumerate(sr.COLUMNS)
        }
        np.testing.assert_array_equal(np.linalg.eigvalsh(printed["ZZ2R"][:2, :2]), [-1, 3])
        assert np.linalg.det(printed["ZZ3"][:3, :3]) == pytest.approx(-1)
        for name in ("MX3R", "MY3R"):
            assert np.abs(printed[name] - printed[name].T).max() > 1e-3, name
        for name in ("MX2R", "MY2R"):
            np.testing.assert_allclose(printed[name], printed[name].T, atol=1e-15)
            assert np.abs(printed[name] - correct[name]).max() > 1e-3, name
        for name in ("ZZ1R", "ZZ4", "Ia2", "Ia3", "Ia4"):
            np.testing.assert_allclose(printed[name], correct[eq15.PRINTED_TO_BASE[name]], atol=1e-15)
        for name, block in correct.items():
            if name != "M4":
                np.testing.assert_allclose(block, block.T, atol=1e-15)


def test_erratum_lists_exactly_the_disagreeing_entries(scara):
    """No hidden disagreement: the entries that differ from Pinocchio are the erratum's."""
    found = rr.disagreeing_entries(scara, rng(12))
    assert found == sorted(r.entry for r in eq15.erratum() if r.kind == "entry")
    assert len(found) == 14


def test_erratum_records():
    records = eq15.erratum()
    kinds = [r.kind for r in records]
    assert kinds.count("missing column") == 1 and kinds.count("redundant column") == 1
    for r in records:
        assert r.reason
        if r.kind == "entry":
            assert r.entry == eq15.entry_id(r.row, r.column)
            assert r.printed == eq15.PRINTED[r.entry] and r.correct == eq15.correct_entry(r.row, r.column)
            assert r.parameter == eq15.PRINTED_COLUMNS[r.column - 1]
            assert r.printed != r.correct
    with pytest.raises(AttributeError):
        records[0].reason = "fine"


def _generated(text: str, name: str) -> str:
    m = re.search(rf"<!-- BEGIN GENERATED: {name} -->\n(.*?)<!-- END GENERATED: {name} -->", text, re.S)
    assert m, f"docs/regressor.md has no generated block {name!r}"
    return m.group(1)


def test_docs_tables_are_generated(repo):
    text = (repo / "docs" / "regressor.md").read_text()
    assert _generated(text, "erratum") == eq15.erratum_markdown()
    assert _generated(text, "reading") == eq15.reading_markdown()
    assert _generated(text, "measured") == rr.measured_markdown()


# --- identification -----------------------------------------------------------------------------


def test_least_squares_recovers_the_base_parameters(scara):
    """Exactly without noise; with 1 % torque noise within 5 predicted standard errors."""
    ident = rr.identification(scara)
    assert ident["noiseless_error"] < 1e-10
    assert ident["sigmas"] < rr.NOISE_SIGMAS
    assert ident["theta"] == sr.theta(scara.parameters).tolist()


# --- the command line ---------------------------------------------------------------------------


def test_check_regressor_json(capsys):
    assert main(["check-regressor", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ok"]
    by = {(c["check"], c["robot"]): c for c in report["checks"]}
    assert all(c["status"] == c["expected"] for c in report["checks"])
    assert {c["robot"] for c in report["checks"]} == {"scara", "ur5", "solo12"}
    printed = [c for c in report["checks"] if c["check"].startswith("Eq. (15) as printed")]
    assert len(printed) == 1 and printed[0]["status"] == "FAIL"
    assert by[("sr.regressor θ = M q̈r + C q̇r + G", "scara")]["status"] == "PASS"
    assert len(report["erratum"]) == len(eq15.erratum())
    text = rr.format_report(report)
    assert "PASS" in text and "FAIL" in text and "all outcomes as expected" in text


def test_check_regressor_table(capsys):
    assert main(["check-regressor"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:2] == ["check", "robot"]
    assert "14 of 44 disagree" in out
