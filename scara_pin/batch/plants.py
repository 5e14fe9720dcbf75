"""The batched simulator's inputs and outputs: B plants, their measurement noise, and what a run keeps.

:class:`BatchPlants` holds B SCARA plants joint-major (base parameters θ and friction),
:class:`BatchNoise` the measurement noise of each plant (one seeded generator a plant, drawn as
``simulate`` draws it, so that plant b under ``BatchNoise`` sees the noise a ``simulate`` run with
``MeasurementNoise(q_std, v_std, seeds[b])`` sees), :class:`BatchResult` the metrics and
divergences of a :func:`~scara_pin.batch.simulate.simulate_batch` run.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import real_array
from ..exceptions import InvalidInputError
from ..model.friction import friction_parameters
from ..model.robot import Robot
from ..model.scara_regressor import COLUMNS
from ..sim.disturbances import _std, noise_std
from .control import nominal_theta

#: Most plants one batch may hold (a bound on the working arrays, which grow with B).
MAX_BATCH = 1_000_000


@dataclass(frozen=True, slots=True)
class BatchPlants:
    """B SCARA plants: base parameters and joint friction, joint-major.

    Attributes:
        theta: base parameters θ, (11, B), :data:`~scara_pin.model.scara_regressor.COLUMNS`
            [kg·m² (ZZ*, Ia2, Ia3), kg·m (MX*, MY*), kg (Ia4, M4)].
        viscous: F_v (4, B) [N·m·s/rad ×3, N·s/m].
        coulomb: F_c (4, B) [N·m ×3, N] (the law τ_f = F_v q̇ + F_c tanh(q̇/v_s), :mod:`scara_pin.model.friction`).
    """

    theta: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray

    @property
    def size(self) -> int:
        """B, the number of plants."""
        return self.theta.shape[1]

    @classmethod
    def from_arrays(
        cls, theta: ArrayLike, viscous: ArrayLike | None = None, coulomb: ArrayLike | None = None
    ) -> BatchPlants:
        """Plants from per-plant rows: θ (B, 11), F_v and F_c (B, 4) or None (no friction).

        Units as the attributes. Raises InvalidInputError naming the argument for a wrong shape,
        a non-finite entry, B outside 1 … :data:`MAX_BATCH`, or a negative friction coefficient.
        """
        th = _rows("theta", theta, len(COLUMNS))
        b = th.shape[0]
        fv = np.zeros((b, 4)) if viscous is None else _rows("viscous", viscous, 4, b)
        fc = np.zeros((b, 4)) if coulomb is None else _rows("coulomb", coulomb, 4, b)
        for name, arr in (("viscous", fv), ("coulomb", fc)):
            if np.any(arr < 0):
                raise InvalidInputError(name, arr, "friction coefficients ≥ 0")
        return cls(np.ascontiguousarray(th.T), np.ascontiguousarray(fv.T), np.ascontiguousarray(fc.T))

    @classmethod
    def from_robots(cls, robots: Sequence[Robot]) -> BatchPlants:
        """Plants from SCARA Robots (e.g. :func:`~scara_pin.sim.plants.scara_plant`, payload included).

        θ from each robot's ``parameters``, friction from its ``model.damping`` / ``model.friction``.
        Raises InvalidInputError naming ``robots`` for something that is not a closed-form SCARA.
        """
        if isinstance(robots, Robot) or not isinstance(robots, Sequence) or not robots:
            raise InvalidInputError("robots", robots, "a non-empty sequence of SCARA Robots")
        rows, frictions = [], []
        for i, robot in enumerate(robots):
            if not isinstance(robot, Robot):
                raise InvalidInputError(f"robots[{i}]", robot, "a SCARA Robot")
            rows.append(nominal_theta(robot, f"robots[{i}]")[:, 0])
            frictions.append(friction_parameters(robot))
        f = np.array(frictions)
        return cls.from_arrays(np.array(rows), f[:, :4], f[:, 4:])


@dataclass(frozen=True, slots=True)
class BatchNoise:
    """White Gaussian noise on what the law measures, one generator per plant (module docstring).

    Attributes:
        q_std: standard deviation on q, (4,) [rad | m], finite ≥ 0.
        v_std: standard deviation on q̇, (4,) [rad/s | m/s], finite ≥ 0.
        seeds: each plant's generator seed, (B,) integers ≥ 0 (``numpy.random.default_rng``).

    Plant b's tick k adds ``q_std * z[k, :4]`` to q and ``v_std * z[k, 4:]`` to q̇, z =
    ``default_rng(seeds[b]).standard_normal((N, 8))``: q's four draws, then q̇'s, tick after
    tick, the order of :func:`~scara_pin.sim.sensors.measurement`.
    """

    q_std: np.ndarray
    v_std: np.ndarray
    seeds: tuple[int, ...]

    @classmethod
    def from_std(
        cls, q_std: float | Sequence[float], v_std: float | Sequence[float], seeds: Sequence[int]
    ) -> BatchNoise:
        """Noise of standard deviations ``q_std``, ``v_std`` (scalars or (4,)) and one seed a plant.

        Raises InvalidInputError naming the argument for a negative or non-finite deviation, a
        wrong shape, or a seed that is not an integer ≥ 0.
        """
        q = noise_std("q_std", _std("q_std", q_std), 4)
        v = noise_std("v_std", _std("v_std", v_std), 4)
        if isinstance(seeds, str | bytes) or not isinstance(seeds, Sequence | np.ndarray) or len(seeds) == 0:
            raise InvalidInputError("seeds", seeds, "a non-empty sequence of generator seeds, integers ≥ 0")
        for i, s in enumerate(seeds):
            if isinstance(s, bool) or not isinstance(s, numbers.Integral) or s < 0:
                raise InvalidInputError(f"seeds[{i}]", s, "a generator seed, an integer ≥ 0")
        return cls(np.array(q, float), np.array(v, float), tuple(int(s) for s in seeds))

    @property
    def size(self) -> int:
        """B, the number of plants."""
        return len(self.seeds)

    def samples(self, ticks: int) -> np.ndarray:
        """The noise of ``ticks`` ticks, (B, ticks, 8): q's [rad | m] then q̇'s [rad/s | m/s]."""
        out = np.empty((self.size, ticks, 8))
        for b, seed in enumerate(self.seeds):
            z = np.random.default_rng(seed).standard_normal((ticks, 8))
            out[b, :, :4] = self.q_std * z[:, :4]
            out[b, :, 4:] = self.v_std * z[:, 4:]
        return out


def _rows(name: str, value: object, width: int, count: int | None = None) -> np.ndarray:
    expected = f"a finite ({'B' if count is None else count}, {width}) array"
    arr = real_array(name, value, expected)
    if arr.ndim != 2 or arr.shape[1] != width or (count is not None and arr.shape[0] != count):
        raise InvalidInputError(name, f"shape {arr.shape}", expected)
    if not 1 <= arr.shape[0] <= MAX_BATCH:
        raise InvalidInputError(name, f"{arr.shape[0]} plants", f"1 … {MAX_BATCH} plants")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(name, arr, expected, "non-finite entries")
    return arr


@dataclass(frozen=True, slots=True)
class BatchResult:
    """What :func:`simulate_batch` keeps of B runs: metrics and divergences, per plant.

    Attributes:
        controller: the law's name.
        windows: the metric windows by name, (start, stop) [s].
        continuous: by window name, the largest ‖x − x_ref‖ between the ticks, (B,) [m] (NaN: diverged).
        ticks: the same at the ticks, (B,) [m].
        max_joint_error: the largest |q_j − q_d,j| over the run between the ticks, (B, 4) [rad | m].
        diverged: (B,) bool.
        divergence_time: (B,) [s], NaN where none.
        divergence_joint: (B,) joint index, −1 where none (or unknown).
        divergence_reason: (B,) str, "" where none.
        q_final, v_final: the last tick's state, (B, 4) [rad | m], [rad/s | m/s].
        q_ticks: with ``record=True`` every tick's configuration, (N, B, 4) [rad | m]; else None.
        settling_time: with ``settle_tolerance``, each plant's
            :func:`~scara_pin.sim.metrics.settling_time` of the continuous signal, (B,) [s]
            (inf: never; NaN: diverged); else None.
        tau_ticks: with ``torque_from``, the torque held over each tick from that time on,
            (N', B, 4) [N·m | N] (the tick record the chattering metrics of
            :mod:`scara_pin.sim.chatter` read; NaN after a plant diverged); else None.
        theta_hat: an adaptive law's final estimate θ̂ (after the last tick's update), (B, 11)
            [units of θ], NaN for a diverged plant; None for the other laws.
    """

    controller: str
    windows: dict[str, tuple[float, float]]
    continuous: dict[str, np.ndarray]
    ticks: dict[str, np.ndarray]
    max_joint_error: np.ndarray
    diverged: np.ndarray
    divergence_time: np.ndarray
    divergence_joint: np.ndarray
    divergence_reason: np.ndarray
    q_final: np.ndarray
    v_final: np.ndarray
    q_ticks: np.ndarray | None = None
    settling_time: np.ndarray | None = None
    tau_ticks: np.ndarray | None = None
    theta_hat: np.ndarray | None = None


__all__ = ["MAX_BATCH", "BatchNoise", "BatchPlants", "BatchResult"]
