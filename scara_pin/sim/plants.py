"""Plants for the uncertainty study: the SCARA with other base parameters or a payload.

A plant is a separate :class:`~scara_pin.model.robot.Robot` (own model and data); the controller
keeps its nominal one. Every plant is built from rigid bodies (positive masses, positive
definite central inertias obeying the triangle inequality); base parameters that no rigid SCARA
has are refused with :class:`~scara_pin.exceptions.PhysicalConsistencyError`.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .._validation import real_mapping, real_scalar
from ..exceptions import InvalidInputError, PhysicalConsistencyError
from ..model.parameters import NOMINAL_BASE, TABLE1, Payload, fit_free_choices, perturb, scara_link_inertias
from ..model.robot import Robot, as_robot
from ..model.scara import scara_base_parameters, scara_geometry


def _integer(value: object) -> bool:
    """Whether ``value`` is an integer (Python or numpy), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


def scara_plant(
    nominal: Robot,
    base: Mapping[str, float] | None = None,
    *,
    payload: Payload | None = None,
    name: str = "plant",
) -> Robot:
    """A SCARA plant with the given base parameters and optional payload at the tool.

    Args:
        nominal: the nominal SCARA (its geometry, limits and tool frame are kept).
        base: base parameters by name; missing names keep their nominal values.
        payload: a :class:`~scara_pin.model.parameters.Payload` rigidly attached to the tool frame.
        name: the plant's name.

    Returns:
        A new Robot whose ``parameters`` are its base parameters, derived from its model at
        each access (so a payload shows up in them).

    Raises:
        NotAScaraError: ``nominal`` is not a SCARA.
        PhysicalConsistencyError: no rigid SCARA has these base parameters.
    """
    as_robot("nominal", nominal)
    scara_geometry(nominal)
    given = {} if base is None else real_mapping("base", base, known=tuple(NOMINAL_BASE))
    values = {**NOMINAL_BASE, **given}
    links, armature = scara_link_inertias(values, fit_free_choices(values))
    plant = dataclasses.replace(nominal.copy(name=name), parameters_fn=scara_base_parameters)
    model = plant.model
    for j, link in enumerate(links, start=1):
        model.inertias[j] = pin.Inertia(link.mass, np.asarray(link.com, float), np.asarray(link.inertia_com, float))
    model.armature = armature
    if payload is not None:
        if not isinstance(payload, Payload):
            raise InvalidInputError("payload", payload, "None or a Payload")
        frame = model.frames[plant.tool_frame_id]
        r = payload.radius
        sphere = pin.Inertia(payload.mass, np.asarray(payload.offset, float), np.eye(3) * 0.4 * payload.mass * r * r)
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + frame.placement.act(sphere)
    return plant


def perturbed_plant(nominal: Robot, fractions: Mapping[str, float], *, name: str = "plant") -> Robot:
    """A plant whose base parameters are the nominal ones scaled by (1 + fraction).

    The nominal ones are those of ``nominal``'s model (see
    :func:`~scara_pin.model.scara.scara_base_parameters`).

    Args:
        nominal: the controller's nominal SCARA (not modified).
        fractions: relative changes of base parameters by name, each > −1
            (e.g. ``{"ZZ1R": 0.35}``).
        name: the plant's name.

    Returns:
        A new SCARA :class:`~scara_pin.model.robot.Robot`.

    Raises:
        InvalidInputError: an unknown name or a fraction ≤ −1.
        PhysicalConsistencyError: no rigid SCARA has the perturbed base parameters.
    """
    as_robot("nominal", nominal)
    return scara_plant(nominal, perturb(scara_base_parameters(nominal), fractions), name=name)


#: Most plants one :func:`random_plants` call builds (each is a model, ~1 ms to make): a bound,
#: so that a count of 10**400 is an error, not a run that never ends.
MAX_PLANTS = 1_000_000
#: Most draws per plant :func:`random_plants` allows.
MAX_TRIES = 10_000


def random_plants(
    nominal: Robot,
    count: int,
    *,
    max_fraction: float = 0.35,
    names: Sequence[str] = tuple(TABLE1),
    seed: int = 0,
    max_tries: int = 100,
) -> list[tuple[dict[str, float], Robot]]:
    """``count`` plants, each named base parameter off by a uniform fraction.

    The fractions are drawn in [−max_fraction, max_fraction]; draws that no rigid SCARA
    realises are redrawn.

    Args:
        nominal: the controller's nominal SCARA (not modified).
        count: number of plants, 0 … :data:`MAX_PLANTS`.
        max_fraction: bound of the relative changes, in [0, 1).
        names: the base parameters to perturb (default Table 1's eight).
        seed: seed of the numpy generator.
        max_tries: draws allowed per plant before giving up, 1 … :data:`MAX_TRIES`.

    Returns:
        (fractions, plant) pairs, reproducible for a given seed.

    Raises:
        PhysicalConsistencyError: ``max_tries`` draws in a row were infeasible.
    """
    as_robot("nominal", nominal)
    if not _integer(count) or not 0 <= count <= MAX_PLANTS:
        raise InvalidInputError("count", count, f"an integer in [0, {MAX_PLANTS}]")
    if not _integer(max_tries) or not 1 <= max_tries <= MAX_TRIES:
        raise InvalidInputError("max_tries", max_tries, f"an integer in [1, {MAX_TRIES}]")
    if not _integer(seed) or seed < 0:
        raise InvalidInputError("seed", seed, "a generator seed, an integer ≥ 0")
    if not (0 <= real_scalar("max_fraction", max_fraction, "a fraction in [0, 1)") < 1):
        raise InvalidInputError("max_fraction", max_fraction, "a fraction in [0, 1)")
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise InvalidInputError("names", names, "a sequence of base-parameter names")
    gen = np.random.default_rng(int(seed))
    out = []
    for i in range(count):
        for _ in range(max_tries):
            fractions = {n: float(gen.uniform(-max_fraction, max_fraction)) for n in names}
            try:
                out.append((fractions, perturbed_plant(nominal, fractions, name=f"plant{i}")))
                break
            except PhysicalConsistencyError:
                continue
        else:
            raise PhysicalConsistencyError(
                "<parameters>",
                None,
                f"{max_tries} draws in a row gave no rigid SCARA (max_fraction {max_fraction}, last draw {fractions})",
                value=fractions,
            )
    return out
