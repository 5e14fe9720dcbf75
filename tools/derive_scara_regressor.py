"""Derive the SCARA's Slotine–Li regressor in base parameters with sympy (run once; re-run by a test).

The derivation starts from first principles, not from the grouping it is meant to confirm:

1. Kinematics of the Khalil–Dombre SCARA: joint j + 1 at d_j along x_j (with an arbitrary
   height h_j, which must drop out), joints 1–3 revolute about z, joint 4 prismatic along z on
   the axis of joint 3; R_j = Rz(q1 + … + qj) for j ≤ 3, R_4 = R_3.
2. Each link j carries the full set of standard parameters in its joint frame: mass M_j, first
   moments MS_j = (MX_j, MY_j, MZ_j), the symmetric inertia I_j about the frame origin
   (XX_j … ZZ_j) and the rotor inertia Ia_j. Kinetic and potential energy

       T = Σ_j ½ M_j |ṗ_j|² + ṗ_j · (ω_j × R_j MS_j) + ½ ω_jᵀ R_j I_j R_jᵀ ω_j + ½ Ia_j q̇_j²,
       V = Σ_j g (M_j p_j + R_j MS_j)_z,

   with p_j the origin of frame j and g = 9.81 m/s² along −z.
3. M(q) = ∂²T/∂q̇², G(q) = ∂V/∂q, and the Christoffel-symbol Coriolis matrix
   C_ij = Σ_k Γ_ijk q̇_k,  Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i),
   which ``tests/test_regressor.py`` shows equals Pinocchio's ``computeCoriolisMatrix`` for the
   SCARA.
4. τ_r = M q̈r + C q̇r + G, then the closed-form grouping of ``scara_pin.model.parameters`` is
   substituted (each group's first member solved for: ZZ1 = ZZ1R − Ia1 − d2² (M2 + M3 + M4),
   …). The result must depend on the eleven base parameters only; every other standard
   parameter must cancel (asserted). Y is the Jacobian of τ_r with respect to θ.

Run ``python tools/derive_scara_regressor.py`` to print each entry (the source of the
expressions in ``scara_pin/model/scara_regressor.py``); ``tests/test_paper.py`` calls :func:`derive` and
compares the result with ``scara_pin.model.scara_regressor.regressor`` at random states.
"""

from __future__ import annotations

import sympy as sp

#: Column order of the result (the paper's order; ZZ3 and ZZ4 merged into ZZ3R; M4 appended).
COLUMNS = ("ZZ1R", "ZZ2R", "ZZ3R", "MX2R", "MX3R", "MY2R", "MY3R", "Ia2", "Ia3", "Ia4", "M4")


def _rz(angle: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _canonical(expr: sp.Expr) -> sp.Expr:
    """A canonical trigonometric polynomial: single angles only, every sin of degree ≤ 1.

    ``expand_trig`` turns sin/cos of sums into products; then sin(x)^n = sin(x)^(n−2) (1 − cos(x)^2)
    until no power of a sine ≥ 2 is left. In this form equal expressions are identical.
    """
    expr = sp.expand(sp.expand_trig(expr))

    def is_sine_power(e: sp.Expr) -> bool:
        return e.is_Pow and isinstance(e.base, sp.sin) and e.exp.is_Integer and e.exp >= 2

    def lower(e: sp.Expr) -> sp.Expr:
        return e.base ** (e.exp - 2) * (1 - sp.cos(e.base.args[0]) ** 2)

    while expr.has(sp.sin) and any(is_sine_power(a) for a in sp.preorder_traversal(expr)):
        expr = sp.expand(expr.replace(is_sine_power, lower))
    return expr


def derive(d2: sp.Expr | float | None = None, d3: sp.Expr | float | None = None) -> dict:
    """The SCARA's Slotine–Li regressor in base parameters.

    Args:
        d2: arm length d2, joint 1 to joint 2 [m]; the symbol ``d2`` when None.
        d3: arm length d3, joint 2 to joint 3 [m]; the symbol ``d3`` when None.

    Returns:
        A dict with the symbols (``q``, ``dq``, ``dqr``, ``ddqr`` (4 each), ``theta`` (11,
        :data:`COLUMNS` order), ``g``, ``d2``, ``d3``), ``Y`` (4×11 sympy Matrix), ``M``, ``C``,
        ``G`` in base parameters, and ``standard`` (the standard-parameter symbols that the
        substitution eliminated).
    """
    q = sp.symbols("q1:5", real=True)
    dq = sp.symbols("dq1:5", real=True)
    dqr = sp.symbols("dqr1:5", real=True)
    ddqr = sp.symbols("ddqr1:5", real=True)
    g = sp.Symbol("g", positive=True)
    d2 = sp.Symbol("d2", positive=True) if d2 is None else sp.nsimplify(d2)
    d3 = sp.Symbol("d3", positive=True) if d3 is None else sp.nsimplify(d3)
    h2, h3 = sp.symbols("h2 h3", real=True)

    names = ("M", "MX", "MY", "MZ", "XX", "XY", "XZ", "YY", "YZ", "ZZ", "Ia")
    std = {f"{n}{j}": sp.Symbol(f"{n}_{j}", real=True) for j in range(1, 5) for n in names}

    rot = [_rz(q[0]), _rz(q[0] + q[1]), _rz(q[0] + q[1] + q[2])]
    rot.append(rot[2])
    p1 = sp.Matrix([0, 0, 0])
    p2 = p1 + rot[0] * sp.Matrix([d2, 0, h2])
    p3 = p2 + rot[1] * sp.Matrix([d3, 0, h3])
    p4 = p3 + sp.Matrix([0, 0, q[3]])
    pos = [p1, p2, p3, p4]
    omega = [sp.Matrix([0, 0, dq[0]]), sp.Matrix([0, 0, dq[0] + dq[1]]), sp.Matrix([0, 0, dq[0] + dq[1] + dq[2]])]
    omega.append(omega[2])

    def time_derivative(expr: sp.Matrix) -> sp.Matrix:
        return sum((expr.diff(q[k]) * dq[k] for k in range(4)), sp.zeros(*expr.shape))

    kinetic = sp.Integer(0)
    potential = sp.Integer(0)
    for j in range(4):
        s = {n: std[f"{n}{j + 1}"] for n in names}
        ms = rot[j] * sp.Matrix([s["MX"], s["MY"], s["MZ"]])
        inertia = sp.Matrix([[s["XX"], s["XY"], s["XZ"]], [s["XY"], s["YY"], s["YZ"]], [s["XZ"], s["YZ"], s["ZZ"]]])
        v = time_derivative(pos[j])
        w = omega[j]
        kinetic += (
            sp.Rational(1, 2) * s["M"] * v.dot(v)
            + v.dot(w.cross(ms))
            + sp.Rational(1, 2) * (w.T * rot[j] * inertia * rot[j].T * w)[0, 0]
            + sp.Rational(1, 2) * s["Ia"] * dq[j] ** 2
        )
        potential += g * (s["M"] * pos[j][2] + ms[2])

    mass = sp.Matrix(4, 4, lambda i, k: sp.expand(sp.diff(kinetic, dq[i], dq[k])))
    grav = sp.Matrix([sp.diff(potential, q[i]) for i in range(4)])
    dmass = [[[sp.diff(mass[i, k], q[m]) for m in range(4)] for k in range(4)] for i in range(4)]
    cor = sp.zeros(4, 4)
    for i in range(4):
        for j in range(4):
            cor[i, j] = sum(
                sp.Rational(1, 2) * (dmass[i][j][k] + dmass[i][k][j] - dmass[j][k][i]) * dq[k] for k in range(4)
            )
    tau = mass * sp.Matrix(ddqr) + cor * sp.Matrix(dqr) + grav

    theta = sp.symbols(" ".join(COLUMNS), real=True)
    b = dict(zip(COLUMNS, theta))
    m34 = std["M3"] + b["M4"]
    grouping = {
        std["ZZ1"]: b["ZZ1R"] - std["Ia1"] - d2**2 * (std["M2"] + m34),
        std["ZZ2"]: b["ZZ2R"] - d3**2 * m34,
        std["ZZ3"]: b["ZZ3R"] - std["ZZ4"],
        std["MX2"]: b["MX2R"] - d3 * m34,
        std["MX3"]: b["MX3R"] - std["MX4"],
        std["MY2"]: b["MY2R"],
        std["MY3"]: b["MY3R"] - std["MY4"],
        std["Ia2"]: b["Ia2"],
        std["Ia3"]: b["Ia3"],
        std["Ia4"]: b["Ia4"],
        std["M4"]: b["M4"],
    }

    def to_base(expr: sp.Expr) -> sp.Expr:
        return _canonical(sp.expand(expr).subs(grouping, simultaneous=True))

    tau_b = tau.applyfunc(to_base)
    left = set().union(*(e.free_symbols for e in tau_b)) & set(std.values())
    assert not left, f"standard parameters left after grouping: {sorted(map(str, left))}"
    assert not ({h2, h3} & set().union(*(e.free_symbols for e in tau_b))), "heights must not enter the dynamics"
    y = tau_b.jacobian(theta)
    assert (y * sp.Matrix(theta) - tau_b).applyfunc(sp.expand) == sp.zeros(4, 1), "τ_r is not linear in θ"
    return {
        "q": q,
        "dq": dq,
        "dqr": dqr,
        "ddqr": ddqr,
        "theta": theta,
        "g": g,
        "d2": d2,
        "d3": d3,
        "Y": y,
        "M": mass.applyfunc(to_base),
        "C": cor.applyfunc(to_base),
        "G": grav.applyfunc(to_base),
        "standard": tuple(grouping),
    }


def main() -> None:
    """Print every non-zero entry y_ij (row i, column :data:`COLUMNS` [j − 1])."""
    res = derive()
    y = res["Y"].applyfunc(lambda e: sp.factor_terms(sp.trigsimp(e)))
    for i in range(4):
        for j, name in enumerate(COLUMNS):
            if y[i, j] != 0:
                print(f"y{i + 1},{name} = {y[i, j]}")


if __name__ == "__main__":
    main()
