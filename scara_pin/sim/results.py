"""SimulationResult: the raw, time-major arrays of one run, with save and load.

:meth:`SimulationResult.save` writes atomically (a temporary name renamed into place); a file
saved into a run's output directory is recorded in its manifest by the run
(:mod:`scara_pin._outputs`). :meth:`SimulationResult.load` checks that manifest when the file
has one beside it: a file of an incomplete run, not listed, or with another hash is refused.
"""

from __future__ import annotations

import dataclasses
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _json as strict_json
from .. import _outputs
from ..exceptions import InvalidInputError

_ARRAYS = ("t", "q", "v", "tau", "q_ref", "v_ref", "a_ref", "x", "x_ref", "sliding")


@dataclass(frozen=True, kw_only=True, eq=False)
class SimulationResult:
    """One simulation, sampled at the controller's ticks (k = 0 … N−1, t_k = k·dt).

    Attributes:
        t: times, shape (N,) [s].
        q: plant configuration, (N, nq) [rad | m].
        v: plant velocity, (N, nv) [rad/s | m/s].
        tau: torque applied over [t_k, t_k+1) (after saturation), (N, nv) [N·m | N].
        q_ref, v_ref, a_ref: the joint reference, (N, nq), (N, nv), (N, nv).
        x: tool position of the plant, (N, 3) [m].
        x_ref: tool position of the reference, (N, 3) [m] (forward kinematics of q_ref).
        sliding: the controller's sliding variable s, (N, nv), or None if it has none.
        dt: controller sampling period [s]; substeps: plant RK4 steps per period.
        meta: plain data describing the run (controller, plant, options).
        fine: the plant between the ticks, or None (the default; :func:`~scara_pin.sim.simulator.simulate`
            with ``output_rate``): a SimulationResult on t_fine = j·dt/m (m points a tick, the
            ticks included) with q, v, the held τ, x and the reference at those times
            (:mod:`scara_pin.sim.dense`); its ``sliding`` and ``fine`` are None, its ``meta``
            the run's plus ``record = "fine"`` and ``output_rate`` [Hz].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    v_ref: np.ndarray
    a_ref: np.ndarray
    x: np.ndarray
    x_ref: np.ndarray
    sliding: np.ndarray | None = None
    dt: float = 1e-3
    substeps: int = 1
    meta: dict[str, Any] = field(default_factory=dict)
    fine: SimulationResult | None = None

    @property
    def joint_error(self) -> np.ndarray:
        """Joint error q − q_ref, (N, nv) [rad | m] (plain difference: valid for nq = nv robots)."""
        return self.q - self.q_ref

    @property
    def task_error(self) -> np.ndarray:
        """Cartesian tracking error ‖x − x_ref‖, (N,) [m]."""
        return np.linalg.norm(self.x - self.x_ref, axis=1)

    @property
    def x_desired(self) -> np.ndarray:
        """Alias of ``x_ref`` (the desired tool path), (N, 3) [m]."""
        return self.x_ref

    def window(self, start: float, stop: float) -> SimulationResult:
        """The samples with start ≤ t ≤ stop [s]."""
        keep = (self.t >= start - 1e-12) & (self.t <= stop + 1e-12)
        kw = {name: (None if getattr(self, name) is None else getattr(self, name)[keep]) for name in _ARRAYS}
        return dataclasses.replace(self, **kw, fine=None if self.fine is None else self.fine.window(start, stop))

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write to a ``.npz`` file (arrays, plus meta as strict JSON), atomically; returns the path.

        ``".npz"`` is appended to ``path`` unless it ends so (as :func:`numpy.savez` does). The
        file is written to a temporary name and renamed into place: a crash or a full disk leaves
        the old file or the new one, never a truncated one.

        Args:
            path: the file to write.

        Raises:
            InvalidInputError: ``meta`` holds a NaN, an infinity or a value JSON cannot hold
                (the message gives its key); nothing is written.
            OSError: the file cannot be written (``filename`` names it); nothing is written.
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        arrays = {n: getattr(self, n) for n in _ARRAYS if getattr(self, n) is not None}
        if self.fine is not None:  # the record between the ticks, as fine_t, fine_q, …
            arrays.update({f"fine_{n}": getattr(self.fine, n) for n in _ARRAYS if n != "sliding"})
            arrays["_fine_rate"] = np.array(float(self.fine.meta["output_rate"]))
        meta = np.array(strict_json.dumps(self.meta, name="meta"))
        scalars = np.array([self.dt, self.substeps], dtype=float)
        _outputs.write_file(path, lambda handle: np.savez_compressed(handle, **arrays, _scalars=scalars, _meta=meta))
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, verify: bool = True) -> SimulationResult:
        """Read a file written by :meth:`save`.

        Args:
            path: the ``.npz`` file.
            verify: if the file lies in an output directory (a ``manifest.json`` beside it),
                refuse it unless that run is complete and lists the file with its SHA-256
                (:func:`scara_pin._outputs.check_file`). A file with no manifest beside it is
                read as it is. ``False`` reads without the check (a run still going).

        Raises:
            InvalidInputError: ``argument`` is ``"path"``: the manifest does not vouch for the
                file, or it is not a file :meth:`save` wrote (truncated, another format, an
                array missing).
            OSError: the file cannot be read.
        """
        if verify:
            _outputs.check_file(path)
        try:
            # An open file, not the path: np.load leaks its own handle when the zip is bad.
            with open(path, "rb") as handle, np.load(handle, allow_pickle=False) as data:
                arrays = {n: (data[n] if n in data else None) for n in _ARRAYS}
                dt, substeps = data["_scalars"]
                meta = strict_json.loads(str(data["_meta"]))
                fine = {n: data[f"fine_{n}"] for n in _ARRAYS if f"fine_{n}" in data}
                rate = float(data["_fine_rate"]) if fine else None
        except (zipfile.BadZipFile, EOFError, KeyError, ValueError, TypeError) as exc:
            raise InvalidInputError(
                "path", str(path), "a .npz file written by SimulationResult.save", f"{type(exc).__name__}: {exc}"
            ) from None
        if any(arrays[n] is None for n in _ARRAYS if n != "sliding"):
            missing = [n for n in _ARRAYS if n != "sliding" and arrays[n] is None]
            raise InvalidInputError("path", str(path), "a .npz file written by SimulationResult.save", f"no {missing}")
        kw = dict(dt=float(dt), substeps=int(substeps))
        if fine and len(fine) != len(_ARRAYS) - 1:
            raise InvalidInputError("path", str(path), "a .npz file written by SimulationResult.save", "fine_* partial")
        if fine:
            fine = cls(**fine, **kw, meta=dict(meta, record="fine", output_rate=rate))
        return cls(**arrays, **kw, meta=meta, fine=fine or None)
