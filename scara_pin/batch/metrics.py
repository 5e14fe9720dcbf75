"""On-the-fly metrics of the batched simulator: the window maxima of the Cartesian error, per plant.

The continuous signal is :mod:`scara_pin.sim.dense`'s: on each substep the cubic Hermite
interpolant of the RK4 solution from the states and derivatives at its ends, evaluated at the
fine times t_k + j·dt/m (j = 0 … m − 1, and the last tick), the same weights and the same fine
times as ``simulate``'s ``result.fine``. Each tick's m points are made, turned into tool
positions (:func:`~scara_pin.batch.dynamics.tool_positions`), compared with the
reference's (precomputed once for the whole run, shared by the plants) and folded into running
maxima, then dropped: memory is O(B), not O(B · N · m).

A window (start, stop) [s] keeps the samples with start − 1e-12 ≤ t ≤ stop + 1e-12, as
:mod:`scara_pin.sim.metrics` does; so ``continuous[name]`` is
:func:`~scara_pin.sim.metrics.stationary_error` (or transient, corner) of that plant's
``simulate`` run on the window, and ``ticks[name]`` the same with ``signal="ticks"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .._validation import real_scalar
from ..exceptions import InvalidInputError
from ..model.scara_ik import ScaraKinematics
from .dynamics import tool_positions


def fine_schedule(dt: float, n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """(tick times (n,), fine times ((n − 1) m + 1,)) [s], computed as ``simulate`` computes them."""
    ts = dt * np.arange(n)
    fine = np.append((ts[:-1, None] + (dt / m) * np.arange(m)).ravel(), ts[-1])
    return ts, fine


def _span(t: np.ndarray, start: float, stop: float) -> tuple[int, int]:
    """[lo, hi): the indices of the sorted times t within the window (metrics' tolerance)."""
    keep = np.flatnonzero((t >= start - 1e-12) & (t <= stop + 1e-12))
    return (int(keep[0]), int(keep[-1]) + 1) if keep.size else (0, 0)


def _windows(windows: object, t: np.ndarray) -> dict[str, tuple[float, float]]:
    expected = "a mapping of names to (start, stop) windows [s], start ≤ stop, each overlapping the run"
    if not isinstance(windows, Mapping) or not windows:
        raise InvalidInputError("windows", windows, expected)
    out = {}
    for name, window in windows.items():
        try:
            start, stop = window
            start, stop = real_scalar("windows", start, expected), real_scalar("windows", stop, expected)
        except (TypeError, ValueError):
            raise InvalidInputError(f"windows[{name!r}]", window, expected) from None
        if not (isinstance(name, str) and math.isfinite(start) and math.isfinite(stop) and start <= stop):
            raise InvalidInputError(f"windows[{name!r}]", window, expected)
        if _span(t, start, stop)[1] == 0:
            raise InvalidInputError(f"windows[{name!r}]", window, expected, f"the run is [{t[0]:g}, {t[-1]:g}] s")
        out[name] = (start, stop)
    return out


class MetricAccumulator:
    """Running window maxima of ‖x − x_ref‖ (continuous and at the ticks) and of |q − q_d| (module docstring).

    Args:
        kin: the plants' shared kinematics.
        windows: name → (start, stop) [s].
        ts: tick times (n,) [s]; t_fine: fine times [s] (:func:`fine_schedule`).
        q_ref: the reference at the fine times ((n − 1) m + 1, 4) [rad | m], the ticks' values at j = 0.
        batch: B; m: fine points a tick; substeps: RK4 steps a tick; dt: the period [s].
        tolerance: the settling tolerance [m] (:meth:`settling`), or None.
    """

    def __init__(
        self,
        kin: ScaraKinematics,
        windows: Mapping[str, tuple[float, float]],
        ts: np.ndarray,
        t_fine: np.ndarray,
        q_ref: np.ndarray,
        batch: int,
        m: int,
        substeps: int,
        dt: float,
        tolerance: float | None = None,
    ) -> None:
        self.kin, self.m, self.ts, self.t_fine = kin, m, ts, t_fine
        self.tolerance = tolerance
        #: per plant, the last fine sample whose Cartesian error is above ``tolerance`` (−1: none)
        self.last_above = np.full(batch, -1, np.int64)
        self.windows = _windows(windows, t_fine)
        self._fine_span = {k: _span(t_fine, *w) for k, w in self.windows.items()}
        self._tick_span = {k: _span(ts, *w) for k, w in self.windows.items()}
        self.q_ref = q_ref
        self.x_ref = kin.positions(q_ref)  # (Nf, 3), as simulate's fine x_ref
        self.cont = {k: np.full(batch, -np.inf) for k in self.windows}
        self.tick_max = {k: np.full(batch, -np.inf) for k in self.windows}
        self.joint = np.zeros((4, batch))
        # dense.hermite's weights: the substep i holding j, θ within it
        j = np.arange(m)
        self.index = (j * substeps) // m
        th = (j * substeps - self.index * m) / m
        one = 1.0 - th
        h = dt / substeps
        weights = ((1.0 + 2.0 * th) * one * one, th * th * (3.0 - 2.0 * th), th * one * one, th * th * one)
        self.w = tuple(w[:, None, None] for w in weights)
        self.h = h

    def _fold(self, first: int, q: np.ndarray) -> None:
        """Fold the fine samples first … first + len − 1, q (len, 4, B), into the maxima."""
        count = q.shape[0]
        x, y, z = tool_positions(self.kin, np.moveaxis(q, 1, 0))  # each (len, B)
        ref = self.x_ref[first : first + count]
        dx, dy, dz = x - ref[:, 0:1], y - ref[:, 1:2], z - ref[:, 2:3]
        err = np.sqrt(dx * dx + dy * dy + dz * dz)
        if self.tolerance is not None:
            above = err > self.tolerance
            seen = above.any(axis=0)
            if seen.any():
                last = first + count - 1 - np.argmax(above[::-1], axis=0)
                self.last_above = np.where(seen, last, self.last_above)
        for name, (lo, hi) in self._fine_span.items():
            a, b = max(lo - first, 0), min(hi - first, count)
            if a < b:
                np.maximum(self.cont[name], err[a:b].max(axis=0), out=self.cont[name])
        tick = first // self.m
        for name, (lo, hi) in self._tick_span.items():
            if lo <= tick < hi:
                np.maximum(self.tick_max[name], err[0], out=self.tick_max[name])
        e = np.abs(q - self.q_ref[first : first + count, :, None]).max(axis=0)
        np.maximum(self.joint, e, out=self.joint)

    def tick(self, k: int, nodes_x: np.ndarray, nodes_f: np.ndarray) -> None:
        """Tick k's m fine samples from its RK4 nodes (substeps + 1, 8, B): states and derivatives."""
        i = self.index
        x0, x1 = nodes_x[i, :4], nodes_x[i + 1, :4]
        f0, f1 = nodes_f[i, :4], nodes_f[i + 1, :4]
        w00, w01, w10, w11 = self.w
        q = w00 * x0 + w01 * x1
        q += self.h * w10 * f0 - self.h * w11 * f1
        self._fold(k * self.m, q)

    def last(self, q: np.ndarray) -> None:
        """The last tick's configuration (4, B), the continuous signal's last sample."""
        self._fold(len(self.x_ref) - 1, q[None])

    def spans(self) -> tuple[np.ndarray, ...]:
        """The windows' [lo, hi) index ranges: (fine lo, fine hi, tick lo, tick hi), each (W,) int64."""
        fine = np.array([self._fine_span[k] for k in self.windows], np.int64).reshape(-1, 2)
        tick = np.array([self._tick_span[k] for k in self.windows], np.int64).reshape(-1, 2)
        return fine[:, 0].copy(), fine[:, 1].copy(), tick[:, 0].copy(), tick[:, 1].copy()

    def weights(self) -> tuple[np.ndarray, ...]:
        """The Hermite weights (substep index, w00, w01, h·w10, h·w11), each (m,): the products of :meth:`tick`."""
        w00, w01, w10, w11 = (w[:, 0, 0] for w in self.w)
        return self.index.astype(np.int64), w00.copy(), w01.copy(), self.h * w10, self.h * w11

    def settling(self, alive: np.ndarray, hold: float) -> np.ndarray:
        """Each plant's settling time to ``tolerance`` [s], (B,).

        inf when the error is above it within ``hold`` [s] of the end, NaN where a plant is not
        ``alive`` (:func:`~scara_pin.sim.metrics.settling_time`).
        """
        t = self.t_fine
        last = self.last_above
        out = np.full(last.shape, float(t[0]))
        seen = last >= 0
        nxt = np.minimum(last + 1, len(t) - 1)
        never = seen & ((last == len(t) - 1) | (t[nxt] > t[-1] - hold + 1e-12))
        out[seen] = t[nxt[seen]]
        out[never] = math.inf
        return np.where(alive, out, np.nan)

    def results(self, alive: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
        """(continuous maxima, tick maxima, max |q − q_d| (B, 4)), NaN where a plant is not ``alive``."""
        cont = {k: np.where(alive, v, np.nan) for k, v in self.cont.items()}
        tick = {k: np.where(alive, v, np.nan) for k, v in self.tick_max.items()}
        return cont, tick, np.where(alive[:, None], self.joint.T, np.nan)
