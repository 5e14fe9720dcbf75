"""The paper's Eq. (15), the SCARA's Slotine–Li regressor, as printed and as it should read.

Notation: q = (q1, q2, q3, q4) [rad, rad, rad, m], q̇ its velocity, q̇r, q̈r the reference
velocity and acceleration of the sliding controller; C_i = cos q_i, S_i = sin q_i,
C23 = cos(q2 + q3), S23 = sin(q2 + q3); d2 = 0.5 m, d3 = 0.3 m; g = 9.81 m/s². Entry y_ij is
row i (joint i), column j. Expressions are kept as text in a small ASCII notation (``ddqr1`` =
q̈r1, ``dqr1`` = q̇r1, ``dq1`` = q̇1, ``dq12`` = q̇1 + q̇2, ``dq123`` = q̇1 + q̇2 + q̇3, same for
``dqr12``, ``dqr123``) that the tests parse with sympy and compare with the functions here.

As printed (:func:`regressor_as_printed`)
-----------------------------------------
Eleven columns, :data:`PRINTED_COLUMNS`: ZZ1R, ZZ2R, ZZ3, ZZ4, MX2R, MX3R, MY2R, MY3R, Ia2,
Ia3, Ia4. Columns 3 and 4 are read as ZZ3 and ZZ4: both multiply q̈r1 + q̈r2 + q̈r3 in row 3,
and only links 3 and 4 (which turn together) have that. The transcription lost every overdot;
the readings (:data:`PRINTED`, raw text in :data:`TRANSCRIPTION`) follow three rules:

1. Every printed term has exactly one factor "qr k", which is read as q̈r_k. A Slotine–Li
   entry is a sum of (geometry)·q̈r_k and (geometry)·q̇_j·q̇r_k terms, so a term with a single
   q-factor is an acceleration term; the ZZ columns must be [rad/s²], and the rotor-inertia
   entries y29, y310, y411 are accelerations. Hence Eq. (15) has no velocity term at all.
2. A digit before a symbol is a coefficient; subscripts follow their symbol ("qr 2", "C 2").
   The recurring factors 2 form a consistent pattern (doubled cross terms), so they are not
   stray subscripts.
3. Text of Figures 2 and 3, which the transcription interleaves with Eq. (15) (block labels,
   summing-junction signs, "q"), is dropped; see :data:`READING_NOTES`.

As it should read (:func:`~scara_pin.model.scara_regressor.regressor`)
----------------------------------------------------------------------
Derived with sympy from the links' standard parameters (``tools/derive_scara_regressor.py``),
with the Christoffel-symbol C, which equals Pinocchio's C for the SCARA (tested). Columns
:data:`~scara_pin.model.scara_regressor.COLUMNS`: the paper's order with ZZ3 and ZZ4 merged
into ZZ3R = ZZ3 + ZZ4 (they are not separately identifiable) and the column the paper lacks
appended: M4, the tool slide's mass, through which joint 4 carries gravity.
``regressor(q, v, v_ref, a_ref) @ theta(base)`` = M(q) q̈r + C(q, q̇) q̇r + G(q); it is plain
numpy (about 5 µs a call, ~7× pin.rnea), the function the terminal sliding controller calls
every 1 ms.

:func:`erratum` lists every printed entry that disagrees, and what is missing or redundant;
``docs/regressor.md`` shows it as a table (:func:`erratum_markdown`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import InvalidInputError
from ..model.parameters import D2, D3, scara_link_inertias
from ..model.scara_regressor import _state, _theta

#: The printed columns of Eq. (15), in the paper's order (columns 3 and 4: ZZ3 and ZZ4).
PRINTED_COLUMNS: tuple[str, ...] = (
    "ZZ1R",
    "ZZ2R",
    "ZZ3",
    "ZZ4",
    "MX2R",
    "MX3R",
    "MY2R",
    "MY3R",
    "Ia2",
    "Ia3",
    "Ia4",
)

#: The base parameter whose correct column a printed column should equal.
PRINTED_TO_BASE: Mapping[str, str] = {name: ("ZZ3R" if name in ("ZZ3", "ZZ4") else name) for name in PRINTED_COLUMNS}

_ZERO = "0"

#: Eq. (15) as we read it, entry id (as in the paper) → expression (notation: module docstring).
PRINTED: Mapping[str, str] = {
    "y11": "ddqr1",
    "y12": "ddqr1 + 2*ddqr2",
    "y13": "ddqr1 + 2*ddqr2 + ddqr3",
    "y14": "ddqr1 + ddqr2 + ddqr3",
    "y15": "2*C2*d2*(ddqr1 + ddqr2)",
    "y16": "(d3*C3 + d2*C3*C2 - d2*S3*S2)*(2*ddqr1 + 2*ddqr2 + ddqr3) + d3*C3*ddqr2",
    "y17": "2*d2*S2*(ddqr1 - ddqr2)",
    "y18": "-(d3*S3 + d2*S3*C2 + d2*C3*S2)*(2*ddqr1 + 2*ddqr2 + ddqr3) - d3*S3*ddqr2",
    "y19": _ZERO,
    "y110": _ZERO,
    "y111": _ZERO,
    "y21": _ZERO,
    "y22": "2*ddqr1 + ddqr2",
    "y23": "2*ddqr1 + ddqr2 + ddqr3",
    "y24": "ddqr1 + ddqr2 + ddqr3",
    "y25": "2*C2*d2*ddqr1",
    "y26": "2*(d3*C3 + d2*C3*C2 - d2*S3*S2 + d3*C3)*ddqr1 + 2*d3*C3*ddqr2 + d3*C3*ddqr3",
    "y27": "-2*d2*S2*ddqr1",
    "y28": "-2*(d3*S3 + d2*S3*C2 + d2*C3*S2 + d3*S3)*ddqr1 - 2*d3*S3*ddqr2 - 2*d3*S3*ddqr3",
    "y29": "ddqr2",
    "y210": _ZERO,
    "y211": _ZERO,
    "y31": _ZERO,
    "y32": _ZERO,
    "y33": "ddqr1 + ddqr2 + ddqr3",
    "y34": "ddqr1 + ddqr2 + ddqr3",
    "y35": _ZERO,
    "y36": "(d3*C3 + d2*C3*C2 - d2*S3*S2 + d3*C3)*ddqr1 + d3*C3*ddqr2",
    "y37": _ZERO,
    "y38": "-2*(d3*S3 + d2*S3*C2 + d2*C3*S2)*ddqr1 - 2*d3*S3*ddqr2",
    "y39": _ZERO,
    "y310": "ddqr3",
    "y311": _ZERO,
    **{f"y4{j}": _ZERO for j in range(1, 11)},
    "y411": "ddqr4",
}

#: The transcription's text of each non-trivial entry (the paper's text file beside NOTES.md), verbatim.
TRANSCRIPTION: Mapping[str, str] = {
    "y11": "y11 = qr1",
    "y12": "y12 = qr1 + 2 qr 2",
    "y13": "y13 = qr1 + 2qr 2 + qr 3",
    "y14": "y14 = qr1 + qr 2 + qr 3",
    "y15": "y15 = 2C 2 d 2 ( qr1 + qr 2 )",
    "y16": "y16 = ( d 3C 3 + d 2 C 3C 2 − d 2 S 3S 2 )( 2qr1 [Figure 2 text] + +2 qr 2 + qr 3 ) + d 3C 3qr 2",
    "y17": "y17 = 2 d 2 S 2 ( qr1 − qr 2 )",
    "y18": "y18 = − ( d 3 S 3 + d 2 S 3C 2 + d 2 C 3S 2 )( 2 qr1 q +2qr 2 + qr 3 ) − d 3 S 3qr 2",
    "y19": "y19 = y110 = y111 = 0",
    "y21": "y21 = 0",
    "y22": "y22 = 2 qr1 + qr 2",
    "y23": "y23 = 2 qr1 + qr 2 + qr 3",
    "y24": "y24 = qr1 + qr 2 + qr 3",
    "y25": "y25 = 2C 2 d 2 qr1 + q Hˆ(q,q) q Stabilizing linear control",
    "y26": "y26 = 2 ( d 3C 3 + d 2 C 3C 2 − d 2 S 3S 2 + d 3C 3 ) qr1 + 2 d 3 C 3qr 2 + d 3 C 3qr 3",
    "y27": "y27 = −2d 2 S 2 qr1",
    "y28": "y28 = −2 ( d 3 S 3 + d 2 S 3C 2 + d 2 C 3S 2 + d 3 S 3 ) qr1 [caption, paragraph]"
    " − 2 d 3 S 3qr 2 − 2 d 3 S 3qr 3",
    "y29": "y29 = qr 2 ; y210 = y211 = 0",
    "y31": "y31 = y32 = 0",
    "y33": "y33 = y34 = qr1 + qr 2 + qr 3",
    "y34": "y33 = y34 = qr1 + qr 2 + qr 3",
    "y35": "y35 = 0",
    "y36": "y36 = ( d 3 C 3 + d 2 C 3C 2 − d 2 S 3S 2 + d 3 C 3 ) qr1 + d 3C 3; qr 2 ;",
    "y37": "y37 = 0",
    "y38": "y38 = −2 ( d 3 S 3 + d 2 S 3C 2 + d 2 C 3S 2 ) qr1 − 2 d 3 S 3qr 2",
    "y39": "y39 = 0; y310 = qr 3",
    "y310": "y39 = 0; y310 = qr 3",
    "y311": "y311 = 0",
    "y41": "y41 = y42 = y43 = y44 = 0",
    "y45": "y45 = y46 = y47 = y48 = y49 = y410 = 0; y411 = qr 4",
    "y411": "y45 = y46 = y47 = y48 = y49 = y410 = 0; y411 = qr 4",
}

#: Readings that needed more than the three rules of the module docstring.
READING_NOTES: Mapping[str, str] = {
    "y16": "Figure 2's labels interrupt the second factor; '+ +2 qr 2' is one plus: (2q̈r1 + 2q̈r2 + q̈r3).",
    "y18": "The 'q' inside the second factor is Figure 2's signal label: (2q̈r1 + 2q̈r2 + q̈r3).",
    "y25": "The trailing '+ q Hˆ(q,q) q Stabilizing linear control' is Figure 2 (a summing junction, "
    "the block Ĥ(q, q̇) and its label): y25 = 2 C2 d2 q̈r1.",
    "y28": "Figure 2's caption and the next paragraph interrupt the entry after 'qr1'; the last two terms continue it.",
    "y36": "The semicolon after 'd3C3' is misplaced: '+ d3 C3 q̈r2' is the last term of y36.",
}

#: The correct non-zero entries, (row, column name in :data:`~scara_pin.model.scara_regressor.COLUMNS`) → expression.
CORRECT: Mapping[tuple[int, str], str] = {
    (1, "ZZ1R"): "ddqr1",
    (1, "ZZ2R"): "ddqr1 + ddqr2",
    (2, "ZZ2R"): "ddqr1 + ddqr2",
    (1, "ZZ3R"): "ddqr1 + ddqr2 + ddqr3",
    (2, "ZZ3R"): "ddqr1 + ddqr2 + ddqr3",
    (3, "ZZ3R"): "ddqr1 + ddqr2 + ddqr3",
    (1, "MX2R"): "d2*C2*(2*ddqr1 + ddqr2) - d2*S2*(dq12*dqr12 - dq1*dqr1)",
    (2, "MX2R"): "d2*C2*ddqr1 + d2*S2*dq1*dqr1",
    (1, "MX3R"): "d2*C23*(2*ddqr1 + ddqr2 + ddqr3) + d3*C3*(2*ddqr1 + 2*ddqr2 + ddqr3)"
    " - d2*S23*(dq123*dqr123 - dq1*dqr1) - d3*S3*(dq123*dqr123 - dq12*dqr12)",
    (2, "MX3R"): "d2*C23*ddqr1 + d2*S23*dq1*dqr1 + d3*C3*(2*ddqr1 + 2*ddqr2 + ddqr3)"
    " - d3*S3*(dq123*dqr123 - dq12*dqr12)",
    (3, "MX3R"): "d2*C23*ddqr1 + d2*S23*dq1*dqr1 + d3*C3*(ddqr1 + ddqr2) + d3*S3*dq12*dqr12",
    (1, "MY2R"): "-d2*S2*(2*ddqr1 + ddqr2) - d2*C2*(dq12*dqr12 - dq1*dqr1)",
    (2, "MY2R"): "-d2*S2*ddqr1 + d2*C2*dq1*dqr1",
    (1, "MY3R"): "-d2*S23*(2*ddqr1 + ddqr2 + ddqr3) - d3*S3*(2*ddqr1 + 2*ddqr2 + ddqr3)"
    " - d2*C23*(dq123*dqr123 - dq1*dqr1) - d3*C3*(dq123*dqr123 - dq12*dqr12)",
    (2, "MY3R"): "-d2*S23*ddqr1 + d2*C23*dq1*dqr1 - d3*S3*(2*ddqr1 + 2*ddqr2 + ddqr3)"
    " - d3*C3*(dq123*dqr123 - dq12*dqr12)",
    (3, "MY3R"): "-d2*S23*ddqr1 + d2*C23*dq1*dqr1 - d3*S3*(ddqr1 + ddqr2) + d3*C3*dq12*dqr12",
    (2, "Ia2"): "ddqr2",
    (3, "Ia3"): "ddqr3",
    (4, "Ia4"): "ddqr4",
    (4, "M4"): "ddqr4 + g",
}


def entry_id(row: int, column: int) -> str:
    """The paper's name of entry (row, column), 1-based: ``entry_id(1, 11) == "y111"``."""
    return f"y{row}{column}"


def correct_entry(row: int, column: int) -> str:
    """The correct expression of printed entry (row, column) (1-based, :data:`PRINTED_COLUMNS`).

    Printed columns 3 and 4 (ZZ3, ZZ4) both should equal the ZZ3R column.
    """
    return CORRECT.get((row, PRINTED_TO_BASE[PRINTED_COLUMNS[column - 1]]), _ZERO)


def regressor_as_printed(q: ArrayLike, v: ArrayLike, v_ref: ArrayLike, a_ref: ArrayLike) -> np.ndarray:
    """Eq. (15) as printed (our reading, :data:`PRINTED`), shape (4, 11), :data:`PRINTED_COLUMNS`.

    Y θ should be M(q) q̈r + C(q, q̇) q̇r + G(q); the printed entries have no velocity terms,
    so ``v`` and ``v_ref`` only pass validation.

    Args:
        q: configuration (4,) [rad, rad, rad, m].
        v: velocity q̇ (4,) [rad/s, rad/s, rad/s, m/s] (unused by the printed entries).
        v_ref: reference velocity q̇r (4,) [same] (unused by the printed entries).
        a_ref: reference acceleration q̈r (4,) [rad/s², …, m/s²].

    Returns:
        Y [rad/s² (ZZ, Ia columns), m·rad/s² (MX, MY columns), m/s² (Ia4)].
    """
    (_, q2, q3, _), _, _, (a1, a2, a3, a4) = _state(q, v, v_ref, a_ref)
    c2, s2, c3, s3 = math.cos(q2), math.sin(q2), math.cos(q3), math.sin(q3)
    d2, d3 = D2, D3
    mx3 = d3 * c3 + d2 * c3 * c2 - d2 * s3 * s2
    my3 = d3 * s3 + d2 * s3 * c2 + d2 * c3 * s2
    s12 = a1 + a2 + a3
    # fmt: off
    y = [
        a1, a1 + 2 * a2, a1 + 2 * a2 + a3, s12, 2 * c2 * d2 * (a1 + a2),
        mx3 * (2 * a1 + 2 * a2 + a3) + d3 * c3 * a2, 2 * d2 * s2 * (a1 - a2),
        -my3 * (2 * a1 + 2 * a2 + a3) - d3 * s3 * a2, 0.0, 0.0, 0.0,
        0.0, 2 * a1 + a2, 2 * a1 + a2 + a3, s12, 2 * c2 * d2 * a1,
        2 * (mx3 + d3 * c3) * a1 + 2 * d3 * c3 * a2 + d3 * c3 * a3, -2 * d2 * s2 * a1,
        -2 * (my3 + d3 * s3) * a1 - 2 * d3 * s3 * a2 - 2 * d3 * s3 * a3, a2, 0.0, 0.0,
        0.0, 0.0, s12, s12, 0.0, (mx3 + d3 * c3) * a1 + d3 * c3 * a2, 0.0,
        -2 * my3 * a1 - 2 * d3 * s3 * a2, 0.0, a3, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, a4,
    ]
    # fmt: on
    return np.array(y).reshape(4, 11)


def nominal_zz4() -> float:
    """ZZ4 of the nominal tool slide about the joint-4 axis [kg·m²] (a free choice, docs/model.md)."""
    links, _ = scara_link_inertias()
    return float(links[3].inertia_origin()[2, 2])


def theta_as_printed(base: Mapping[str, float], zz4: float | None = None) -> np.ndarray:
    """θ for :func:`regressor_as_printed` (:data:`PRINTED_COLUMNS` order), shape (11,).

    Table 1 gives only ZZG3 = ZZ3 + ZZ4; the split is ours: ZZ4 = ``zz4`` (default
    :func:`nominal_zz4`, 1.1e-5 kg·m²), ZZ3 = ZZ3R − ZZ4.

    Args:
        base: base parameters by name (needs ZZ1R … Ia4 except M4) [SI].
        zz4: ZZ4 [kg·m²].
    """
    names = tuple(PRINTED_TO_BASE[c] for c in PRINTED_COLUMNS if c != "ZZ4")
    values = dict(zip(names, _theta(base, names)))
    z4 = nominal_zz4() if zz4 is None else float(zz4)
    if not math.isfinite(z4):
        raise InvalidInputError("zz4", zz4, "a finite number")
    values["ZZ3"] = values.pop("ZZ3R") - z4
    values["ZZ4"] = z4
    return np.array([values[c] for c in PRINTED_COLUMNS])


@dataclass(frozen=True, kw_only=True)
class ErratumRecord:
    """One disagreement between Eq. (15) as printed and the correct regressor.

    Attributes:
        entry: the entry's id as in the paper (``"y12"``), or a column's (``"y412"`` for the
            appended column 12, ``"column 4"``).
        row, column: 1-based position (column in the printed numbering; 12 = appended).
        parameter: the parameter of that column.
        kind: ``"entry"`` (printed ≠ correct), ``"missing column"`` or ``"redundant column"``.
        printed: the printed expression (our reading; notation of the module docstring).
        correct: the correct expression.
        reason: why the printed one is wrong, in words.
    """

    entry: str
    row: int
    column: int
    parameter: str
    kind: str
    printed: str
    correct: str
    reason: str


_MISSING_VEL = "Coriolis and centrifugal terms (q̇·q̇r products) missing"

_REASONS: Mapping[str, str] = {
    "y12": "indefinite ZZ column: with y22 the q̈r block of column 2 is [[1, 2], [2, 1]] (eigenvalues 3 and −1), "
    "i.e. kinetic energy ½ ZZ2R (q̇1² + 4 q̇1q̇2 + q̇2²) < 0 at q̇1 = −q̇2; link 2 turns at q̇1 + q̇2, "
    "block [[1, 1], [1, 1]]: the cross term is doubled",
    "y22": "indefinite ZZ column (see y12): the q̈r1 coefficient is doubled",
    "y13": "indefinite ZZ column: with y23, y33 the q̈r block of column 3 is [[1, 2, 1], [2, 1, 1], [1, 1, 1]] "
    "(determinant −1); link 3 turns at q̇1 + q̇2 + q̇3, a block of ones: the q̇1q̇2 cross term is doubled",
    "y23": "indefinite ZZ column (see y13): the q̈r1 coefficient is doubled",
    "y15": "doubled coupling: the q̈r2 coefficient 2 d2 C2 is twice M12 = d2 C2 of the energy "
    f"MX2R d2 C2 q̇1 (q̇1 + q̇2); {_MISSING_VEL}",
    "y25": f"doubled coupling: M21 is d2 C2, printed 2 d2 C2 (as is M12 in y15); {_MISSING_VEL}",
    "y16": "asymmetric inertia block: the q̈r2 coefficient 2 d2 C23 + 3 d3 C3 differs from the printed M21 of "
    f"y26, 2 d2 C23 + 4 d3 C3; both should be d2 C23 + 2 d3 C3 (q̈r1, q̈r3 coefficients right); {_MISSING_VEL}",
    "y26": "asymmetric inertia block: the q̈r1 coefficient 2 (d2 C23 + 2 d3 C3) is twice M21 and differs from "
    f"the printed M12 of y16 (q̈r2, q̈r3 coefficients right); {_MISSING_VEL}",
    "y36": "asymmetric inertia block: the q̈r1 coefficient d2 C23 + 2 d3 C3 differs from the printed M13 of y16, "
    f"d2 C23 + d3 C3, which is right (q̈r2 coefficient right); {_MISSING_VEL}",
    "y17": "sign error and doubled coupling: M11 is −2 d2 S2 (printed +2 d2 S2, the opposite of the sign y27 "
    f"uses), M12 is −d2 S2 (printed −2 d2 S2); {_MISSING_VEL}",
    "y27": f"doubled coupling: M21 is −d2 S2, printed −2 d2 S2; {_MISSING_VEL}",
    "y18": "asymmetric inertia block: the q̈r2 coefficient −(2 d2 S23 + 3 d3 S3) differs from the printed M21 of "
    f"y28, −2 (d2 S23 + 2 d3 S3); both should be −(d2 S23 + 2 d3 S3) (q̈r1, q̈r3 coefficients right); {_MISSING_VEL}",
    "y28": "asymmetric inertia block: the q̈r1 coefficient −2 (d2 S23 + 2 d3 S3) is twice M21 (≠ printed M12 of "
    f"y18) and the q̈r3 coefficient −2 d3 S3 twice M23 = −d3 S3 (q̈r2 coefficient right); {_MISSING_VEL}",
    "y38": "asymmetric inertia block: the q̈r1 coefficient −2 (d2 S23 + d3 S3) is twice M31 (≠ the printed M13 of "
    f"y18, which is right) and the q̈r2 coefficient −2 d3 S3 twice M32 = −d3 S3; {_MISSING_VEL}",
}


def erratum() -> list[ErratumRecord]:
    """The erratum of Eq. (15): the printed entries that are wrong, then the column errors.

    Every printed entry that disagrees with the correct one, then the columns that are missing
    (M4: gravity) or redundant (ZZ4). Each record is backed by a test in ``tests/test_paper.py``
    (disagreeing entries are strict xfails there).
    """
    records = []
    for row in range(1, 5):
        for col in range(1, 12):
            eid = entry_id(row, col)
            if eid in _REASONS:
                records.append(
                    ErratumRecord(
                        entry=eid,
                        row=row,
                        column=col,
                        parameter=PRINTED_COLUMNS[col - 1],
                        kind="entry",
                        printed=PRINTED[eid],
                        correct=correct_entry(row, col),
                        reason=_REASONS[eid],
                    )
                )
    records.append(
        ErratumRecord(
            entry="y412",
            row=4,
            column=12,
            parameter="M4",
            kind="missing column",
            printed="(no column)",
            correct=CORRECT[(4, "M4")],
            reason="missing gravity and slide mass: joint 4 lifts the tool slide, τ4 = (Ia4 + M4) q̈r4 + M4 g, "
            "so G(q) = (0, 0, 0, M4 g) (0.981 N with M4 = 0.1 kg); the printed Y has no M4 column, so Y θ "
            "has no gravity term at all and joint 4's inertia is Ia4 alone",
        )
    )
    records.append(
        ErratumRecord(
            entry="column 4",
            row=0,
            column=4,
            parameter="ZZ4",
            kind="redundant column",
            printed="y14 = y24 = y34 = ddqr1 + ddqr2 + ddqr3 (ZZ4) beside column 3 (ZZ3)",
            correct="one column ZZ3R = ZZ3 + ZZ4",
            reason="not identifiable: links 3 and 4 turn together (joint 4 is prismatic), so the correct columns "
            "of ZZ3 and ZZ4 are the same function; only ZZ3R = ZZ3 + ZZ4 (Table 1's ZZG3) is a base "
            "parameter, and Y with both columns is rank-deficient once column 3 is corrected",
        )
    )
    return records


_DISPLAY = (
    (re.compile(r"ddqr(\d+)"), r"q̈r\1"),
    (re.compile(r"dqr(\d+)"), r"q̇r\1"),
    (re.compile(r"dq(\d+)"), r"q̇\1"),
)


def pretty(expr: str) -> str:
    """An expression of the ASCII notation in the paper's typography (q̈r1, q̇1, ·, −)."""
    for pattern, repl in _DISPLAY:
        expr = pattern.sub(repl, expr)
    expr = expr.replace("*(", " (").replace(")*", ") ").replace("*", " ")
    return expr.replace("-", "−")


def erratum_markdown() -> str:
    """The erratum as a Markdown table (``docs/regressor.md`` embeds it; a test compares)."""
    lines = [
        "| entry | column | kind | printed (our reading) | correct | reason |",
        "|---|---|---|---|---|---|",
    ]
    for r in erratum():
        lines.append(
            f"| {r.entry} | {r.column} ({r.parameter}) | {r.kind} | {pretty(r.printed)} | {pretty(r.correct)} "
            f"| {r.reason} |"
        )
    return "\n".join(lines) + "\n"


def reading_markdown() -> str:
    """The transcription → reading table of every non-zero printed entry (for the docs)."""
    lines = ["| entry | transcription | our reading | note |", "|---|---|---|---|"]
    for eid, expr in PRINTED.items():
        if expr == _ZERO:
            continue
        raw = TRANSCRIPTION.get(eid, "")
        lines.append(f"| {eid} | `{raw}` | {pretty(expr)} | {READING_NOTES.get(eid, '')} |")
    return "\n".join(lines) + "\n"
