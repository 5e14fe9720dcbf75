"""Regressors built from Pinocchio (scara_pin.model.regressor) on random seeded states, three robots.

Identities: Y π = RNEA with rotor inertias; the Slotine–Li Y π = M q̈r + C q̇r + G with q̇r ≠ q̇
(two independent constructions); Pinocchio's C against the Christoffel C; the pivoted QR; the
numerical base reduction against the SCARA's closed-form grouping.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numerics import random_state, rng

import scara_pin as sp
from scara_pin.exceptions import NonFiniteError, ShapeError
from scara_pin.model import BASE_PARAMETER_NAMES
from scara_pin.model import reduction as bp
from scara_pin.model import regressor as rg
from scara_pin.model import scara_regressor as sr
from scara_pin.model.dynamics import reference_torque
from scara_pin.study.regressor_report import with_random_armature

N_STATES = 15
RTOL = 1e-10


@pytest.fixture(params=["scara", "ur5", "solo12"])
def robot(request, scara, example_robots):
    """Each robot with random rotor inertias on every dof (so the armature columns count)."""
    base = scara if request.param == "scara" else example_robots[request.param]
    return with_random_armature(base, rng(100 + len(request.param)))


def _states(robot, offset):
    """(q, q̇, q̇r, q̈r) with q inside the limits (numerics.random_state) and q̇r ≠ q̇."""
    gen = rng(offset)
    for _ in range(N_STATES):
        q, v, a = random_state(robot, gen)
        yield q, v, gen.standard_normal(robot.nv), a


def _close(actual, expected, rtol=RTOL):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale)


def test_standard_parameters_layout(robot):
    pi = rg.standard_parameters(robot)
    names = rg.standard_parameter_names(robot)
    nb = robot.model.njoints - 1
    assert pi.shape == (10 * nb + robot.nv,) == (len(names),)
    assert len(set(names)) == len(names)
    np.testing.assert_array_equal(pi[10 * nb :], robot.model.armature)
    for b in range(1, nb + 1):
        inertia = robot.model.inertias[b]
        p = pi[10 * (b - 1) : 10 * b]
        assert p[0] == inertia.mass
        np.testing.assert_allclose(p[1:4], inertia.mass * inertia.lever, rtol=1e-15, atol=0)
        assert names[10 * (b - 1)] == f"{robot.model.names[b]}.m"
        assert names[10 * b - 1] == f"{robot.model.names[b]}.Izz"


def test_scara_standard_names(scara):
    names = rg.standard_parameter_names(scara)
    assert names[:10] == tuple(f"joint1.{p}" for p in rg.BODY_PARAMETER_NAMES)
    assert names[40:] == ("joint1.Ia", "joint2.Ia", "joint3.Ia", "joint4.Ia")


def test_torque_regressor_is_rnea_with_armature(robot):
    pi = rg.standard_parameters(robot)
    assert np.any(robot.model.armature > 0)
    for q, v, _, a in _states(robot, 1):
        y = rg.torque_regressor(robot, q, v, a)
        assert y.shape == (robot.nv, pi.size)
        _close(y @ pi, pin.rnea(robot.model, robot.data, q, v, a))


def test_pinocchio_regressor_leaves_armature_out(robot):
    """Why the armature columns exist: Pinocchio's own regressor misses diag(Ia) q̈ exactly."""
    pi = rg.standard_parameters(robot)
    nb10 = 10 * (robot.model.njoints - 1)
    for q, v, _, a in _states(robot, 2):
        y = pin.computeJointTorqueRegressor(robot.model, robot.data, q, v, a)
        _close(pin.rnea(robot.model, robot.data, q, v, a) - y @ pi[:nb10], robot.model.armature * a)


@pytest.mark.parametrize("method", ["recursive", "linearity"])
def test_slotine_li_identity(robot, method):
    pi = rg.standard_parameters(robot)
    for q, v, v_ref, a_ref in _states(robot, 3):
        assert np.abs(v_ref - v).min() > 0
        y = rg.slotine_li_regressor(robot, q, v, v_ref, a_ref, method=method)
        _close(y @ pi, reference_torque(robot.model, robot.data, q, v, v_ref, a_ref))


def test_slotine_li_constructions_agree_column_by_column(robot):
    for q, v, v_ref, a_ref in _states(robot, 4):
        fast = rg.slotine_li_regressor(robot, q, v, v_ref, a_ref)
        slow = rg.slotine_li_regressor(robot, q, v, v_ref, a_ref, method="linearity")
        _close(fast, slow)


def test_slotine_li_at_equal_velocities_is_the_torque_regressor(robot):
    for q, v, _, a in _states(robot, 5):
        _close(rg.slotine_li_regressor(robot, q, v, v, a), rg.torque_regressor(robot, q, v, a))


def test_slotine_li_depends_on_the_reference_velocity(scara):
    """q̇r ≠ q̇ matters: with q̇r = q̇ the identity would hold for any factorisation of C."""
    pi = rg.standard_parameters(scara)
    for q, v, v_ref, a_ref in _states(scara, 6):
        y_ref = rg.slotine_li_regressor(scara, q, v, v_ref, a_ref) @ pi
        y_same = rg.slotine_li_regressor(scara, q, v, v, a_ref) @ pi
        assert np.abs(y_ref - y_same).max() > 1e-6


@pytest.mark.parametrize("name", ["scara", "ur5"])
def test_pinocchio_coriolis_is_the_christoffel_matrix(name, scara, example_robots):
    """Fixed base, scalar joints: Pinocchio's computeCoriolisMatrix is the Christoffel C."""
    robot = scara if name == "scara" else example_robots[name]
    for q, v, _, _ in _states(robot, 7):
        c = pin.computeCoriolisMatrix(robot.model, robot.data, q, v).copy()
        _close(rg.christoffel_coriolis_matrix(robot, q, v), c)


def test_free_flyer_coriolis_is_not_torsion_free(example_robots):
    """solo12: C(q̇) w ≠ C(w) q̇, so no Christoffel C (that would be symmetric) is Pinocchio's."""
    solo = example_robots["solo12"]
    with pytest.raises(sp.InvalidInputError, match=r"^robot: .*nq = 19, nv = 18"):
        rg.christoffel_coriolis_matrix(solo, pin.neutral(solo.model), np.zeros(solo.nv))
    for q, v, w, _ in _states(solo, 8):
        cv = pin.computeCoriolisMatrix(solo.model, solo.data, q, v).copy()
        cw = pin.computeCoriolisMatrix(solo.model, solo.data, q, w).copy()
        assert np.abs(cv @ w - cw @ v).max() > 1e-3 * np.abs(cv @ w).max()


@pytest.mark.parametrize("shape, rank", [((30, 12), 7), ((8, 12), 5), ((40, 7), 6)])
def test_column_basis(shape, rank):
    gen = rng(9)
    m, n = shape
    a = gen.standard_normal((m, rank)) @ gen.standard_normal((rank, n))
    a[:, 3] = a[:, 1]  # an exactly repeated column: the first one must be independent
    ind, k, diag, residuals = bp.column_basis(a)
    dep = np.setdiff1d(np.arange(n), ind)
    # the lexicographically first basis: generic columns are independent until the rank is
    # reached, except the repeat of column 1
    expected = [j for j in range(n) if j != 3][:rank]
    assert ind.tolist() == expected and 3 not in ind
    assert k.shape == (rank, n - rank)
    np.testing.assert_allclose(a[:, dep], a[:, ind] @ k, atol=1e-12 * np.abs(a).max())
    assert diag.shape == (min(m, n),) and np.all(diag[1:] <= diag[:-1] * (1 + 1e-9))
    assert np.count_nonzero(diag > bp.DEFAULT_TOLERANCE) == rank
    assert np.all(residuals[ind] > 1e-3) and np.all(residuals[dep] < 1e-12)


def test_column_basis_ignores_how_lapack_breaks_ties():
    """Equal-norm columns in any order: the first of each equal pair is independent, however
    the pivoted QR orders them (the reason for the ordered selection)."""
    gen = rng(15)
    base = gen.standard_normal((20, 4))
    for order in ([0, 1, 2, 3, 0, 1, 2, 3], [3, 2, 1, 0, 3, 2, 1, 0], [0, 0, 1, 1, 2, 2, 3, 3]):
        a = base[:, order]
        ind, k, _, _ = bp.column_basis(a)
        firsts = sorted({c: i for i, c in reversed(list(enumerate(order)))}.values())
        assert ind.tolist() == firsts


def test_column_basis_refuses_a_tolerance_inside_no_gap():
    """e1, e1 + 0.9e-3 e2, e1 − 0.9e-3 e2 at tolerance 1e-3: the pivoted QR sees rank 2 (the
    last two differ by 1.8e-3), the ordered selection one column (each is 0.9e-3 from e1)."""
    e1, e2 = np.linalg.qr(rng(16).standard_normal((10, 2)))[0].T
    a = np.column_stack([e1, e1 + 0.9e-3 * e2, e1 - 0.9e-3 * e2])
    with pytest.raises(sp.InvalidInputError, match=r"^tolerance: .*rank gap.*rank 2, the ordered selection finds 1"):
        bp.column_basis(a, tolerance=1e-3)


@pytest.mark.parametrize("name", ["scara", "ur5", "solo12"])
def test_base_parameter_names_do_not_depend_on_the_seed(name, scara, example_robots):
    robot = scara if name == "scara" else example_robots[name]
    names = {bp.base_parameters(robot, seed=seed).independent_names for seed in range(3)}
    assert len(names) == 1


def _fresh_check(robot, base, offset):
    pi = rg.standard_parameters(robot)
    theta = base.parameters(pi)
    for q, v, v_ref, a_ref in _states(robot, offset):
        for y in (rg.torque_regressor(robot, q, v, a_ref), rg.slotine_li_regressor(robot, q, v, v_ref, a_ref)):
            yb = base.regressor(y)
            assert yb.shape == (robot.nv, base.rank)
            _close(yb @ theta, y @ pi)
            _close(yb @ base.grouping, y)


def test_base_reduction_on_fresh_states(robot):
    """The reduction (seeded samples) holds at states it never saw, for every parameter vector."""
    base = bp.base_parameters(robot)
    weakest, dependent = base.gap
    assert weakest > 1e3 * base.tolerance > 1e3 * dependent
    np.testing.assert_array_equal(base.grouping[:, list(base.independent)], np.eye(base.rank))
    _fresh_check(robot, base, 10)


def test_scara_base_rank_and_grouping_equal_the_closed_form(scara):
    base = bp.base_parameters(scara)
    assert base.rank == len(BASE_PARAMETER_NAMES) == 11
    closed = sr.scara_grouping(scara)
    # same base parameters: closed = T · numerical with T invertible (expressed_in checks it)
    in_closed = base.expressed_in(closed, sr.COLUMNS)
    t = closed[:, list(base.independent)]
    np.testing.assert_allclose(closed, t @ base.grouping, atol=1e-12)
    assert np.linalg.cond(t) < 10
    # the standard parameters with no effect are the same: zero columns of both groupings
    np.testing.assert_array_equal(np.all(closed == 0, axis=0), np.all(np.abs(base.grouping) < 1e-12, axis=0))
    # and the grouped values are those of scara_pin.model.parameters
    pi = rg.standard_parameters(scara)
    np.testing.assert_allclose(in_closed.parameters(pi), sr.theta(sp.scara_base_parameters(scara)), atol=1e-15)
    _fresh_check(scara, in_closed, 11)


def test_scara_numerical_grouping_reads_like_khalil_dombre(scara):
    """Every numerical base parameter is one Khalil–Dombre group, up to the M4 terms the
    closed form puts in ZZ1R, ZZ2R, MX2R (T's only off-diagonal entries: d2², d3², d3)."""
    base = bp.base_parameters(scara)
    closed = sr.scara_grouping(scara)
    t = closed[:, list(base.independent)]
    m4 = base.independent_names.index("joint4.m")
    off = t.copy()
    off[:, m4] = 0
    rows, cols = np.nonzero(off)
    assert sorted(rows.tolist()) == list(range(10)) and np.allclose(off[rows, cols], 1)
    expected = {"ZZ1R": 0.25, "ZZ2R": 0.09, "MX2R": 0.3, "M4": 1.0}
    col = {sr.COLUMNS[i]: t[i, m4] for i in np.flatnonzero(t[:, m4])}
    assert col == pytest.approx(expected, rel=1e-12)


def test_expressed_in_rejects_another_null_space(scara):
    base = bp.base_parameters(scara)
    wrong = sr.scara_grouping(scara)
    names = rg.standard_parameter_names(scara)
    wrong[sr.COLUMNS.index("ZZ3R"), names.index("joint4.Izz")] = 0.0  # ZZ3R without ZZ4
    with pytest.raises(sp.InvalidInputError, match=r"(?s)^grouping: .*max \|β' − T β\|"):
        base.expressed_in(wrong, sr.COLUMNS)
    with pytest.raises(sp.InvalidInputError, match=r"^names:"):
        base.expressed_in(sr.scara_grouping(scara), sr.COLUMNS[:-1])


def test_zz3_and_zz4_columns_are_identical(scara):
    """Backs the erratum's "redundant column": links 3 and 4 turn together."""
    names = rg.standard_parameter_names(scara)
    i3, i4 = names.index("joint3.Izz"), names.index("joint4.Izz")
    for q, v, v_ref, a_ref in _states(scara, 12):
        y = rg.slotine_li_regressor(scara, q, v, v_ref, a_ref)
        np.testing.assert_array_equal(y[:, i3] != 0, y[:, i4] != 0)
        _close(y[:, i3], y[:, i4])
    base = bp.base_parameters(scara)
    row = base.grouping[base.independent_names.index("joint3.Izz")]
    assert row[i4] == pytest.approx(1.0, rel=1e-12)


def test_free_flyer_coriolis_sees_one_more_parameter_than_rnea(example_robots):
    """solo12: the Slotine–Li stack has rank 112, the torque stack 111. Equal rotor inertias on
    the free flyer's three angular dofs act in RNEA like an isotropic inertia added to the base
    (ω × αω = 0) but enter Pinocchio's C differently; base_parameters stacks both."""
    solo = example_robots["solo12"]
    gen = rng(13)
    torque, slotine = [], []
    for _ in range(12):
        q, v, v_ref, a_ref = bp.random_sample(solo, gen)
        torque.append(rg.torque_regressor(solo, q, v, a_ref))
        slotine.append(rg.slotine_li_regressor(solo, q, v, v_ref, a_ref))

    def rank(rows):
        return bp.column_basis(np.vstack(rows))[0].size

    assert (rank(torque), rank(slotine)) == (111, 112)
    ranks = {kind: bp.base_parameters(solo, kind=kind).rank for kind in bp.KINDS}
    assert ranks == {"torque": 111, "slotine_li": 112, "both": 112}


def test_least_squares_recovers_base_parameters(robot):
    """Noiseless simulated torques: least squares on the numerical base regressor is exact
    (torque-identifiable base parameters: kind="torque")."""
    base = bp.base_parameters(robot, kind="torque")
    gen = rng(14)
    ys, taus = [], []
    for _ in range(3 * base.rank // robot.nv + 10):
        q, v, _, a = bp.random_sample(robot, gen)
        ys.append(base.regressor(rg.torque_regressor(robot, q, v, a)))
        taus.append(pin.rnea(robot.model, robot.data, q, v, a))
    theta = base.parameters(rg.standard_parameters(robot))
    _close(bp.identify(np.array(ys), np.array(taus)), theta, rtol=1e-9)


def test_base_parameters_object_is_frozen(scara):
    base = bp.base_parameters(scara)
    with pytest.raises(ValueError, match="read-only"):
        base.grouping[0, 0] = 2.0
    with pytest.raises(AttributeError):
        base.rank = 3
    assert len(base.describe()) == base.rank
    assert base.describe()[base.independent_names.index("joint3.Izz")] == "joint3.Izz = joint3.Izz + joint4.Izz"


def test_bad_inputs_name_the_argument(scara, example_robots):
    z = np.zeros(4)
    with pytest.raises(ShapeError, match=r"^v_ref: expected an array of shape \(4,\)"):
        rg.slotine_li_regressor(scara, z, z, np.zeros(3), z)
    with pytest.raises(NonFiniteError, match=r"^a: expected finite entries"):
        rg.torque_regressor(scara, z, z, [0, np.nan, 0, 0])
    solo = example_robots["solo12"]
    with pytest.raises(ShapeError, match=r"^q: .*\(19,\)"):
        rg.torque_regressor(solo, np.zeros(18), np.zeros(18), np.zeros(18))
    with pytest.raises(sp.InvalidInputError, match=r"^method: expected 'recursive' or 'linearity', got 'fast'"):
        rg.slotine_li_regressor(scara, z, z, z, z, method="fast")
    with pytest.raises(sp.InvalidInputError, match=r"^samples:"):
        bp.base_parameters(scara, samples=0)
    with pytest.raises(sp.InvalidInputError, match=r"^kind:"):
        bp.base_parameters(scara, kind="energy")
    with pytest.raises(sp.InvalidInputError, match=r"^tolerance:"):
        bp.base_parameters(scara, tolerance=2.0)
    with pytest.raises(sp.InvalidInputError, match=r"^y_base: .*rank"):
        bp.identify(np.ones((3, 4, 2)), np.ones((3, 4)))
    with pytest.raises(ShapeError, match=r"^tau:"):
        bp.identify(np.ones((3, 4, 2)), np.ones((3, 3)))


# Issue 13, item 11: samples=1 gave rank 6 and tolerance=1e-300 rank 17; the true rank is 11.


def test_too_few_samples_are_refused_with_the_rule(scara):
    with pytest.raises(
        sp.InvalidInputError, match=r"^samples: expected an integer ≥ 6, got 1 \(W needs as many"
    ) as info:
        bp.base_parameters(scara, samples=1)
    assert "8 a sample for kind='both'" in str(info.value) and "44 standard parameters" in str(info.value)
    with pytest.raises(sp.InvalidInputError, match=r"^samples: expected an integer ≥ 11, got 10"):
        bp.base_parameters(scara, kind="torque", samples=10)
    for bad in (True, 6.0, "6"):
        with pytest.raises(sp.InvalidInputError, match=r"^samples:"):
            bp.base_parameters(scara, samples=bad)


def test_the_fewest_samples_allowed_reach_the_true_rank(scara):
    assert bp.base_parameters(scara, samples=6).rank == 11
    assert bp.base_parameters(scara, kind="torque", samples=11).rank == 11


@pytest.mark.parametrize("tolerance", [1e-300, 1e-13, 2e-3, 0.5, float("nan"), True, "1e-8"])
def test_a_tolerance_outside_the_gap_is_refused(scara, tolerance):
    with pytest.raises(sp.InvalidInputError, match=r"^tolerance: expected a number in \[1e-12, 0.001\]"):
        bp.base_parameters(scara, tolerance=tolerance)


@pytest.mark.parametrize("tolerance", bp.TOLERANCE_RANGE)
def test_the_tolerance_range_ends_give_the_true_rank(scara, tolerance):
    assert bp.base_parameters(scara, tolerance=tolerance).rank == 11


def test_regressors_of_finite_inputs_beyond_the_range_raise_a_named_error(scara):
    from scara_pin.exceptions import NonFiniteResultError

    z, big = np.zeros(4), np.full(4, 1e154)
    with pytest.raises(NonFiniteResultError, match=r"^q, v, v_ref, a_ref: .*slotine_li_regressor: finite inputs"):
        rg.slotine_li_regressor(scara, z, big, big, big)
    with pytest.raises(NonFiniteResultError, match=r"^q, v, a: .*torque_regressor: finite inputs"):
        rg.torque_regressor(scara, z, big, big)
    with pytest.raises(NonFiniteResultError, match=r"^q, v, v_ref, a_ref: .*\(regressor: finite inputs"):
        sr.regressor(np.full(4, 1e308), big, big, big)
    base = bp.base_parameters(scara)
    with pytest.raises(NonFiniteResultError, match=r"BaseParameters.parameters: finite inputs"):
        base.parameters(np.full(44, 1e308))
