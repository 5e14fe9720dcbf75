"""The SCARA's inertial parameters: the paper's Table 1, the free choices, the grouping, the perturbations.

Khalil–Dombre grouping for this robot
-------------------------------------
Joints 1–3 are revolute about parallel vertical axes, joint 4 is prismatic along the axis of
joint 3 (the tool lies on that axis). Joint 2 sits at d2 = 0.5 m from joint 1 along x1, joint 3
at d3 = 0.3 m from joint 2 along x2. Every link turns only about z, so of each link's standard
parameters (inertia about the joint-frame origin ``XX … ZZ``, first moments ``MX MY MZ``, mass
``M``, rotor inertia ``Ia``) only ``ZZ``, ``MX``, ``MY`` and ``M`` enter the kinetic energy, and
only ``M4`` the potential energy (the origins of links 1–3 never change height, and ``MZ4``
adds a constant). Writing the kinetic energy link by link and collecting the coefficients of
the independent functions of (q, q̇) gives eleven base parameters:

=========  =====================================================  ===============
name       grouping (standard parameters in joint frames)         unit
=========  =====================================================  ===============
ZZ1R       ZZ1 + Ia1 + d2² (M2 + M3 + M4)                          kg·m²
ZZ2R       ZZ2 + d3² (M3 + M4)                                     kg·m²
ZZ3R       ZZ3 + ZZ4                                               kg·m²
MX2R       MX2 + d3 (M3 + M4)                                      kg·m
MX3R       MX3 + MX4                                               kg·m
MY2R       MY2                                                     kg·m
MY3R       MY3 + MY4                                               kg·m
Ia4        Ia4 (reflected rotor inertia of the prismatic joint)    kg
Ia2        Ia2                                                     kg·m²
Ia3        Ia3                                                     kg·m²
M4         M4 (the only mass gravity acts on through a joint)      kg
=========  =====================================================  ===============

All of link 1's other parameters, ``XX YY XY XZ YZ`` and ``MZ`` of every link, ``MX1 MY1 M1``,
``M2 M3`` (beyond the groups) and ``Ia1`` (beyond ZZ1R) have no effect on the dynamics.

Table 1 and the choices it leaves
---------------------------------
Table 1 gives the first eight. Its "0242" for MX2R is read as **0.242**: the printed string
differs from "0.242" by a single lost character (the point), whereas "0.0242" would have to
lose two; and 0.242/0.063 = 3.8 m⁻¹ lies in the range a 0.3 m arm carrying its distal links
gives (1/d3 = 3.3 m⁻¹ for all mass at joint 3, 5 m⁻¹ for a uniform rod), while 0.0242 would
need link 2's centre of mass behind joint 2. Table 1 has no value for Ia2, Ia3 (the paper's
Y has columns for them, Eq. 15's y29 and y310) and none for M4 (the paper's Y has no gravity
column). We read "grouped or eliminated" as Ia1 = Ia2 = Ia3 = 0. M4 cannot be zero in a
physical model: the tool slide gets M4 = 0.1 kg, so gravity (g = 9.81 m/s², −z) acts on
joint 4 with 0.981 N, which the paper's model lacks (an erratum entry of the Regressors work).

Table 1 also bounds the distal masses. With m34 = M3 + M4, a rigid body needs
ZZ3R ≥ (MX3R² + MY3R²) / m34 (Cauchy–Schwarz over links 3 and 4), so m34 ≥ 0.5 kg; and
ZZ2 = ZZ2R − d3² m34 > 0, so m34 < 0.7 kg. We take M3 = 0.55 kg, M4 = 0.10 kg, M2 = 1.0 kg,
M1 = 12.0 kg, link 4's first moments zero (the slide is on the axis) and put the rest of each
group into the free parameters; see :data:`~scara_pin.model.parameters.FREE_CHOICES` and :func:`scara_link_inertias`.

What makes a plant differ
-------------------------
:func:`perturb` scales base parameters by relative fractions (the paper's ±35 % experiment);
:class:`Payload` is a sphere carried by the tool. :mod:`scara_pin.sim.plants` builds rigid-body
plants from both (and refuses parameter sets no rigid body realises).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._validation import as_vector, real_scalar
from ..exceptions import InvalidInputError, PhysicalConsistencyError

#: Arm length d2 (Khalil–Dombre): joint 1 to joint 2 along x1 [m].
D2 = 0.5
#: Arm length d3 (Khalil–Dombre): joint 2 to joint 3 along x2 [m].
D3 = 0.3
#: Gravity [m/s²] (Pinocchio's default, along −z).
GRAVITY = 9.81

#: Table 1 of the paper, base parameters [kg·m², kg·m, kg (Ia4)]. MX2R's "0242" read as 0.242.
TABLE1: Mapping[str, float] = {
    "ZZ1R": 3.38,
    "ZZ2R": 0.063,
    "ZZ3R": 0.1,
    "MX2R": 0.242,
    "MX3R": 0.2,
    "MY2R": 0.001,
    "MY3R": 0.1,
    "Ia4": 0.045,
}

#: Base parameters the model needs that Table 1 does not list (our choice, see module doc).
EXTRA_BASE: Mapping[str, float] = {"Ia2": 0.0, "Ia3": 0.0, "M4": 0.1}

#: Names of the eleven base parameters, Table 1's eight first, in Table 1's order.
BASE_PARAMETER_NAMES: tuple[str, ...] = (*TABLE1, *EXTRA_BASE)

#: Nominal base parameters: Table 1 plus :data:`~scara_pin.model.parameters.EXTRA_BASE`.
NOMINAL_BASE: Mapping[str, float] = {**TABLE1, **EXTRA_BASE}


@dataclass(frozen=True, kw_only=True)
class FreeChoices:
    """The standard parameters that Table 1 leaves free (SI units).

    Attributes:
        m1, m2, m3: masses of links 1–3 [kg] (m4 is the base parameter ``M4``).
        c1_xy: centre of mass of link 1 in its joint frame, x and y [m].
        com_z: heights of the centres of mass of links 1–4 in their joint frames [m]
            (no effect on the dynamics).
        ia1: rotor inertia of joint 1 [kg·m²] (grouped in ZZ1R).
        tool_radius, tool_length: the tool slide (link 4) as a solid cylinder on the joint-4
            axis [m]; gives ZZ4 and the slide's other inertias.
        xx_fraction, yy_fraction: each of links 1–3 gets central inertias
            XX = xx_fraction·ZZ, YY = yy_fraction·ZZ (an arm elongated along x); any pair with
            XX + YY ≥ ZZ and |XX − YY| ≤ ZZ satisfies the triangle inequality.
    """

    m1: float = 12.0
    m2: float = 1.0
    m3: float = 0.55
    c1_xy: tuple[float, float] = (0.3, 0.0)
    com_z: tuple[float, float, float, float] = (0.0, -0.01, -0.02, -0.125)
    ia1: float = 0.0
    tool_radius: float = 0.015
    tool_length: float = 0.25
    xx_fraction: float = 0.1
    yy_fraction: float = 0.95


#: The free choices this package makes (the defaults of :class:`FreeChoices`).
FREE_CHOICES = FreeChoices()


@dataclass(frozen=True, kw_only=True)
class LinkInertia:
    """A rigid body's inertial parameters in its joint frame.

    Attributes:
        mass: [kg].
        com: centre of mass in the joint frame, shape (3,) [m].
        inertia_com: inertia tensor at the centre of mass, axes of the joint frame, (3, 3) [kg·m²].
    """

    mass: float
    com: np.ndarray
    inertia_com: np.ndarray

    def first_moments(self) -> np.ndarray:
        """(MX, MY, MZ) = mass · com [kg·m]."""
        return self.mass * np.asarray(self.com)

    def inertia_origin(self) -> np.ndarray:
        """Inertia about the joint-frame origin, I_O = I_C + m (|c|² 1 − c cᵀ) [kg·m²]."""
        c = np.asarray(self.com)
        return self.inertia_com + self.mass * (c @ c * np.eye(3) - np.outer(c, c))


def check_rigid_body(
    name: str, mass: float, inertia_com: np.ndarray, *, source: str = "<parameters>", allow_massless: bool = False
) -> None:
    """Raise unless (mass, inertia at COM) is a rigid body's.

    With ``allow_massless``, mass 0 with inertia 0 (a massless frame link, common in URDFs)
    passes. Otherwise the conditions are: mass > 0; inertia symmetric with positive eigenvalues; the eigenvalues
    satisfy the triangle inequality (each ≤ the sum of the other two), with a relative
    tolerance of 1e-12 for round-off in the file.

    Args:
        name: the link (or joint) the parameters belong to, for the error.
        mass: [kg].
        inertia_com: inertia tensor at the centre of mass, (3, 3) [kg·m²].
        source: where the parameters came from: a file, ``"<string>"`` or ``"<parameters>"``.
        allow_massless: accept mass 0 with inertia 0.

    Raises:
        ~scara_pin.exceptions.PhysicalConsistencyError: not a rigid body's (the message names ``name``).
    """
    inertia = np.asarray(inertia_com, dtype=float)
    if allow_massless and mass == 0 and np.all(inertia == 0):
        return
    if not (math.isfinite(mass) and mass > 0):
        raise PhysicalConsistencyError(source, name, f"mass must be finite and > 0 kg, got {mass!r}", value=mass)
    if not np.all(np.isfinite(inertia)):
        raise PhysicalConsistencyError(
            source, name, f"inertia has non-finite entries: {inertia.tolist()}", value=inertia
        )
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, np.abs(inertia).max())):
        raise PhysicalConsistencyError(source, name, f"inertia is not symmetric: {inertia.tolist()}", value=inertia)
    eig = np.linalg.eigvalsh(inertia)
    if eig[0] <= 0:
        raise PhysicalConsistencyError(
            source,
            name,
            f"inertia at the centre of mass is not positive definite (eigenvalues {eig.tolist()} kg·m²)",
            value=eig,
        )
    tol = 1e-12 * eig.sum()
    if eig[2] > eig[0] + eig[1] + tol:
        raise PhysicalConsistencyError(
            source,
            name,
            f"principal inertias {eig.tolist()} kg·m² violate the triangle inequality "
            f"({eig[2]:.6g} > {eig[0]:.6g} + {eig[1]:.6g})",
            value=eig,
        )


def scara_link_inertias(
    base: Mapping[str, float] | None = None, free: FreeChoices = FREE_CHOICES
) -> tuple[list[LinkInertia], np.ndarray]:
    """Standard parameters of links 1–4 that realise the given base parameters.

    Inverts the grouping in the module docstring: the masses and link 1's centre of mass come
    from ``free``; each group's remainder goes into the one free parameter of that group
    (ZZ1, ZZ2, ZZ3 through the central ZZ of links 1–3; MX2, MY2, MX3, MY3 through the centres
    of mass of links 2 and 3).

    Args:
        base: base parameters by name (see :data:`BASE_PARAMETER_NAMES`); missing names take
            their nominal value (:data:`NOMINAL_BASE`).
        free: the free choices.

    Returns:
        (links, armature): four :class:`LinkInertia` and the rotor inertias, shape (4,)
        [kg·m², kg·m², kg·m², kg].

    Raises:
        InvalidInputError: an unknown name or a non-finite value in ``base``.
        PhysicalConsistencyError: the base parameters admit no rigid bodies with these free
            choices (e.g. ZZ2R ≤ d3² (M3 + M4)); the message names the link.
    """
    values = dict(NOMINAL_BASE)
    for key, val in (base or {}).items():
        if key not in NOMINAL_BASE:
            raise InvalidInputError("base", key, f"one of {list(BASE_PARAMETER_NAMES)}")
        if not math.isfinite(float(val)):
            raise InvalidInputError(f"base[{key!r}]", val, "a finite number")
        values[key] = float(val)
    b = values
    m4 = b["M4"]
    m34 = free.m3 + m4
    fx, fy = free.xx_fraction, free.yy_fraction

    def planar_link(name: str, mass: float, mx: float, my: float, zz_origin: float, cz: float) -> LinkInertia:
        cx, cy = mx / mass, my / mass
        zz_c = zz_origin - mass * (cx * cx + cy * cy)
        if not zz_c > 0:
            raise PhysicalConsistencyError(
                "<parameters>",
                name,
                f"the base parameters leave a central inertia ZZ = {zz_c:.6g} kg·m² ≤ 0 "
                f"(mass {mass} kg, first moments ({mx:.6g}, {my:.6g}) kg·m, ZZ about the joint {zz_origin:.6g} kg·m²)",
                value=zz_c,
            )
        inertia = np.diag([fx * zz_c, fy * zz_c, zz_c])
        check_rigid_body(name, mass, inertia)
        return LinkInertia(mass=mass, com=np.array([cx, cy, cz]), inertia_com=inertia)

    if not m4 > 0:
        raise PhysicalConsistencyError("<parameters>", "link4", f"mass M4 must be > 0 kg, got {m4!r}", value=m4)
    r, length = free.tool_radius, free.tool_length
    zz4 = 0.5 * m4 * r * r
    xx4 = m4 * (3 * r * r + length * length) / 12.0
    link4 = LinkInertia(mass=m4, com=np.array([0.0, 0.0, free.com_z[3]]), inertia_com=np.diag([xx4, xx4, zz4]))
    check_rigid_body("link4", m4, link4.inertia_com)

    c1x, c1y = free.c1_xy
    zz1 = b["ZZ1R"] - free.ia1 - D2 * D2 * (free.m2 + m34)
    link1 = planar_link("link1", free.m1, free.m1 * c1x, free.m1 * c1y, zz1, free.com_z[0])
    zz2 = b["ZZ2R"] - D3 * D3 * m34
    link2 = planar_link("link2", free.m2, b["MX2R"] - D3 * m34, b["MY2R"], zz2, free.com_z[1])
    link3 = planar_link("link3", free.m3, b["MX3R"], b["MY3R"], b["ZZ3R"] - zz4, free.com_z[2])
    for key in ("Ia2", "Ia3", "Ia4"):
        if b[key] < 0:
            raise PhysicalConsistencyError(
                "<parameters>", f"joint{key[-1]}", f"rotor inertia {key} must be ≥ 0, got {b[key]}", value=b[key]
            )
    armature = np.array([free.ia1, b["Ia2"], b["Ia3"], b["Ia4"]])
    return [link1, link2, link3, link4], armature


def group_base_parameters(
    mass: np.ndarray, first_moment: np.ndarray, zz: np.ndarray, armature: np.ndarray, d2: float = D2, d3: float = D3
) -> dict[str, float]:
    """Khalil–Dombre base parameters of the SCARA from its standard parameters.

    Args:
        mass: link masses M1..M4, shape (4,) [kg].
        first_moment: (MX, MY) of links 1–4 in their joint frames, shape (4, 2) [kg·m].
        zz: inertia about each joint axis ZZ1..ZZ4 (at the joint-frame origin), shape (4,) [kg·m²].
        armature: rotor inertias Ia1..Ia4, shape (4,) [kg·m², …, kg].
        d2: arm length d2, joint 1 to joint 2 [m].
        d3: arm length d3, joint 2 to joint 3 [m].

    Returns:
        The eleven base parameters by name, in :data:`BASE_PARAMETER_NAMES` order.
    """
    m = np.asarray(mass, dtype=float)
    ms = np.asarray(first_moment, dtype=float)
    zz = np.asarray(zz, dtype=float)
    ia = np.asarray(armature, dtype=float)
    m34 = m[2] + m[3]
    out = {
        "ZZ1R": zz[0] + ia[0] + d2 * d2 * (m[1] + m34),
        "ZZ2R": zz[1] + d3 * d3 * m34,
        "ZZ3R": zz[2] + zz[3],
        "MX2R": ms[1, 0] + d3 * m34,
        "MX3R": ms[2, 0] + ms[3, 0],
        "MY2R": ms[1, 1],
        "MY3R": ms[2, 1] + ms[3, 1],
        "Ia4": ia[3],
        "Ia2": ia[1],
        "Ia3": ia[2],
        "M4": m[3],
    }
    return {k: float(out[k]) for k in BASE_PARAMETER_NAMES}


def replace_free(**changes: float) -> FreeChoices:
    """:data:`FREE_CHOICES` with some fields replaced (see :class:`FreeChoices`).

    Args:
        **changes: new values of fields of :class:`FreeChoices`, by name [SI units].
    """
    return dataclasses.replace(FREE_CHOICES, **changes)


def fit_free_choices(base: Mapping[str, float], free: FreeChoices = FREE_CHOICES) -> FreeChoices:
    """Free choices that realise ``base`` with rigid bodies, starting from ``free``.

    Keeps ``free`` where it works; otherwise moves M3 to the middle of its admissible interval
    (M3 > (MX3R² + MY3R²)/(ZZ3R − ZZ4) from link 3, M3 + M4 < ZZ2R/d3² from link 2), makes M2
    twice the least that holds MX2 and MY2, and shrinks link 1's mass if ZZ1 needs it.

    Args:
        base: base parameters by name; missing names take their nominal value.
        free: the free choices to start from.

    Returns:
        ``free`` itself if it works, else a copy with ``m1``, ``m2``, ``m3`` changed.

    Raises:
        PhysicalConsistencyError: no M3 exists, i.e. (MX3R² + MY3R²)/ZZ3R ≥ ZZ2R/d3² − M4: these
            base parameters belong to no rigid SCARA; the message gives both bounds.
    """
    b = {**NOMINAL_BASE, **base}
    try:
        scara_link_inertias(b, free)
        return free
    except PhysicalConsistencyError:
        pass
    m4 = b["M4"]
    zz4 = 0.5 * m4 * free.tool_radius**2
    room3 = b["ZZ3R"] - zz4
    low = (b["MX3R"] ** 2 + b["MY3R"] ** 2) / room3 if room3 > 0 else math.inf
    high = b["ZZ2R"] / (D3 * D3) - m4
    if not low < high:
        raise PhysicalConsistencyError(
            "<parameters>",
            "link3",
            "no mass M3 realises these base parameters: "
            f"link 3 needs M3 > (MX3R² + MY3R²)/(ZZ3R − ZZ4) = {low:.6g} kg, "
            f"link 2 needs M3 < ZZ2R/d3² − M4 = {high:.6g} kg",
            value=(low, high),
        )
    m3 = 0.5 * (low + high)
    m34 = m3 + m4
    zz2 = b["ZZ2R"] - D3 * D3 * m34
    mx2 = b["MX2R"] - D3 * m34
    m2 = max(free.m2, 2.0 * (mx2 * mx2 + b["MY2R"] ** 2) / zz2)
    zz1 = b["ZZ1R"] - free.ia1 - D2 * D2 * (m2 + m34)
    c1 = math.hypot(*free.c1_xy)
    m1 = free.m1
    if zz1 <= 0:
        raise PhysicalConsistencyError(
            "<parameters>",
            "link1",
            f"ZZ1R = {b['ZZ1R']:.6g} kg·m² is too small for the distal masses (ZZ1 = {zz1:.6g} kg·m² ≤ 0)",
            value=b["ZZ1R"],
        )
    if c1 > 0 and m1 * c1 * c1 >= zz1:
        m1 = 0.5 * zz1 / (c1 * c1)
    return dataclasses.replace(free, m1=m1, m2=m2, m3=m3)


@dataclass(frozen=True, kw_only=True)
class Payload:
    """A solid sphere carried by the tool.

    Attributes:
        mass: [kg], > 0.
        offset: centre of the sphere in the tool frame, (3,) [m].
        radius: [m], ≥ 0 (0: a point mass).
    """

    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.02

    def __post_init__(self) -> None:
        mass = real_scalar("mass", self.mass, "a payload mass > 0 kg")
        if not (math.isfinite(mass) and mass > 0):
            raise InvalidInputError("mass", self.mass, "a payload mass > 0 kg")
        radius = real_scalar("radius", self.radius, "a radius ≥ 0 m")
        if not (math.isfinite(radius) and radius >= 0):
            raise InvalidInputError("radius", self.radius, "a radius ≥ 0 m")
        try:
            offset = as_vector("offset", self.offset, 3)
        except InvalidInputError as exc:  # its kind (shape, finiteness) kept, in the payload's words
            raise type(exc)("offset", self.offset, "three finite coordinates [m]", exc.detail) from None
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "offset", tuple(offset.tolist()))


def perturb(base: Mapping[str, float], fractions: Mapping[str, float]) -> dict[str, float]:
    """Base parameters with some scaled: value · (1 + fraction) (e.g. {"ZZ1R": 0.35}).

    Args:
        base: base parameters by name [SI units of each].
        fractions: relative changes by name, each a real number in (−1, 1e6] (a parameter a
            million times its nominal value is no plausible plant, and squares of larger ones
            overflow the realisability check).

    Raises:
        InvalidInputError: a name not in ``base``, or a fraction not real or out of range.
    """
    if not isinstance(fractions, Mapping):
        raise InvalidInputError("fractions", fractions, "a mapping base-parameter name → fraction, e.g. {'ZZ1R': 0.35}")
    out = dict(base)
    for key, frac in fractions.items():
        if key not in out:
            raise InvalidInputError("fractions", key, f"one of {list(out)}")
        if (
            isinstance(frac, bool)
            or not isinstance(frac, numbers.Real)
            or not (math.isfinite(frac) and -1 < frac <= 1e6)
        ):
            raise InvalidInputError(f"fractions[{key!r}]", frac, "a real fraction in (−1, 1e6]")
        out[key] = out[key] * (1.0 + frac)
    return out
