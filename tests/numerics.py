"""Numerical helpers shared by the property tests: seeded random states, finite differences."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from scara_pin.study.reproduction import README_BLOCKS

SEED = 20070528  # CIM'07 opened on 2007-05-28


def rng(offset: int = 0) -> np.random.Generator:
    """A seeded generator (``offset`` gives independent streams)."""
    return np.random.default_rng(SEED + offset)


def random_configuration(robot, gen: np.random.Generator, margin: float = 0.05) -> np.ndarray:
    """A configuration inside the joint limits (shrunk by ``margin`` of the range), or on the
    Lie group for unbounded joints (free flyers), shape (nq,)."""
    model = robot.model
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    bounded = (np.abs(lo) < 1e3) & (np.abs(hi) < 1e3)
    lo = np.where(bounded, lo, -1.0)
    hi = np.where(bounded, hi, 1.0)
    span = hi - lo
    lo, hi = lo + margin * span, hi - margin * span
    q = lo + (hi - lo) * gen.random(model.nq)
    return pin.normalize(model, q)


def random_state(robot, gen: np.random.Generator, scale: float = 1.0):
    """(q, v, a) with q inside the limits and v, a ~ N(0, scale²)."""
    q = random_configuration(robot, gen)
    v = scale * gen.standard_normal(robot.nv)
    a = scale * gen.standard_normal(robot.nv)
    return q, v, a


def derivative(f: Callable[[float], np.ndarray], t: float = 0.0, h: float = 1e-6) -> np.ndarray:
    """Central difference df/dt at t (error O(h²))."""
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2.0 * h)


def jacobian_fd(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of f at x, shape (len(f(x)), len(x))."""
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        cols.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.stack(cols, axis=-1)


class ZeroTorque:
    """A controller that commands no torque (free motion, falls, limit tests)."""

    name = "zero"

    def reset(self) -> None:
        """Nothing to forget."""

    def compute(self, t, q, v, reference) -> np.ndarray:
        """τ = 0, shape (nv,) [N·m | N]."""
        return np.zeros(len(v))


def readme_blocks(body: str = "old") -> str:
    """README text holding every generated block of the reproduction, each with ``body``."""
    return "".join(f"{start}\n{body}\n{end}\n" for start, end in README_BLOCKS.values())


def paper_circle(robot, duration: float):  # noqa: ANN001, ANN201 - a test helper
    """The paper's circle for ``robot``: (its reference tabulated over ``duration`` s, q0, v0)."""
    return circle_scenario(robot, duration, "CTC")[:3]


def circle_scenario(robot, duration: float, controller: str):  # noqa: ANN001, ANN201 - a test helper
    """(reference tabulated over ``duration`` s, q0, v0, scenario) of the circle's main scenario of ``controller``."""
    from scara_pin.control.references import JointReference, TabulatedReference
    from scara_pin.study.scenarios import initial_state, paper_scenarios

    sc = {s.name: s for s in paper_scenarios()}[f"circle/main/{controller}"]
    ref = JointReference(robot=robot, path=sc.path, elbow=sc.elbow)
    q0, v0 = initial_state(robot, sc, ref)
    return TabulatedReference(ref, duration, sc.dt), q0, v0, sc


def assert_engines_agree(fast, slow, windows) -> None:  # noqa: ANN001 - a test helper
    """Two BatchResults' window maxima (between and at the ticks) and joint errors to 1e-12."""
    for name in windows:
        np.testing.assert_allclose(fast.continuous[name], slow.continuous[name], rtol=0, atol=1e-12)
        np.testing.assert_allclose(fast.ticks[name], slow.ticks[name], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.max_joint_error, slow.max_joint_error, rtol=0, atol=1e-12)
