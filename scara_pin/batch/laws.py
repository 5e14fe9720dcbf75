"""The laws' one arithmetic (:mod:`scara_pin.control.laws`) over B plants, for the numpy engine.

The numpy engine integrates B plants with numpy on joint-major (4, B) arrays; its laws are
not written again for it: each phase of a law runs the law module's own function plant by
plant, in a compiled loop over rows (plant-major, (B, n) contiguous copies of the engine's
arrays), with the single-run compilation's options (``exact``: no fast-math), so a batched
law's torque is, bit for bit, the single-run controller's from the same inputs. The model
quantities between the phases (Y, M̂, Ĉ q̇ + Ĝ) stay the engine's vectorised closed form.
"""

# ruff: noqa: ANN001, ANN201, ANN202  (compiled: numba types the arguments and results at the call)
from __future__ import annotations

import numba as nb
import numpy as np

from ..control.laws import atsm, ctc, tsm
from ..control.laws._jit import EXACT


def rows(x: np.ndarray, b: int) -> np.ndarray:
    """A joint-major (n, 1) or (n, B) array as a plant-major, C-contiguous and writable (B, n) copy."""
    return np.array(np.broadcast_to(x, (x.shape[0], b)).T, order="C")


@nb.njit(**EXACT)
def ctc_command(e, v, vd, ad, kp, kv, ki, integral, dt, integrates, diagonal, out):
    """:func:`scara_pin.control.laws.ctc.command` for each plant (rows of (B, 4) arrays)."""
    for k in range(e.shape[0]):
        ctc.command(e[k], v[k], vd[k], ad[k], kp, kv, ki, integral[k], dt, integrates, diagonal, out[k])


@nb.njit(**EXACT)
def tsm_surface(e, v, vd, ad, alpha, lam, p, eps, band_a, band_b, s, v_r, a_r):
    """:func:`scara_pin.control.laws.tsm.surface` for each plant (rows of (B, 4) arrays)."""
    for k in range(e.shape[0]):
        tsm.surface(e[k], v[k], vd[k], ad[k], alpha, lam, p, eps, band_a, band_b, s[k], v_r[k], a_r[k])


@nb.njit(**EXACT)
def tsm_model(y, theta, s, mask, rho, layer, r, out, sig):
    """:func:`~scara_pin.control.laws.tsm.robust_model` (Y (B, 4, m), θ (B, m)) and sig(s)^r, each plant."""
    yts = np.empty(y.shape[2])
    for k in range(y.shape[0]):
        tsm.robust_model(y[k], theta[k], s[k], mask, rho, layer, yts, out[k])
        tsm.reaching(s[k], r, sig[k])


@nb.njit(**EXACT)
def atsm_adapt(s, y, step, lower, upper, theta_hat):
    """:func:`scara_pin.control.laws.atsm.adapt` for each plant: θ̂ (B, m) in place."""
    for k in range(s.shape[0]):
        atsm.adapt(s[k], y[k], step, lower, upper, theta_hat[k])
