"""The robustness study: many plants, payloads and noise seeds, several controllers, on Dask (docs/robustness.md).

:mod:`~scara_pin.study.robustness.study` runs it (:func:`run_study`: chunks on Dask, Parquet
files through the manifest, resume, :func:`rerun` of one plant); a chunk's rows come from
:mod:`~scara_pin.study.robustness.runs` (``simulate`` run by run, or the batched engine through
:mod:`~scara_pin.study.robustness.batched`), run i's plant, payload, friction and noise from
:mod:`~scara_pin.study.robustness.draws`, and the checked settings from
:mod:`~scara_pin.study.robustness.options`. The report is drawn by
:mod:`scara_pin.viz.robustness_report`, and ``scara-pin robustness`` joins the two.
"""

from .options import Settings
from .study import (
    CONNECT_TIMEOUT,
    MAX_WORKERS,
    METRICS,
    PREFLIGHT,
    Runner,
    StudyResult,
    chunk_name,
    load_results,
    load_settings,
    rerun,
    run_study,
)

__all__ = [
    "CONNECT_TIMEOUT",
    "MAX_WORKERS",
    "METRICS",
    "PREFLIGHT",
    "Runner",
    "Settings",
    "StudyResult",
    "chunk_name",
    "load_results",
    "load_settings",
    "rerun",
    "run_study",
]
