"""What the fuzz tests share: their example counts and the child process that may crash.

Example counts. Every hypothesis fuzz test runs a bounded, derandomised number of examples in
``make test``; ``make fuzz`` sets ``SCARA_PIN_FUZZ_EXAMPLES`` to run more. The variable is the
number of examples of the standard fuzz test (:data:`STANDARD`, 200 in ``make test``); each test
scales its own count by the same ratio (:func:`examples`), so a slow test stays proportionally
short. Examples are derived from the test's name (``derandomize=True``): the same on every
machine and every run, and no example database is written.

The child. A crafted file that could crash the process (a URDF past Pinocchio's recursion, a
corrupt archive) is loaded in a ``python -I`` child (nothing imported from the working
directory, no core file): a crash is its exit status, not the test run's (:func:`run_in_child`).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

from hypothesis import HealthCheck, settings

#: The examples of the standard fuzz test in ``make test``.
STANDARD = 200


def examples(default: int) -> int:
    """``default`` in ``make test``; scaled by SCARA_PIN_FUZZ_EXAMPLES / :data:`STANDARD` under ``make fuzz``."""
    wanted = os.environ.get("SCARA_PIN_FUZZ_EXAMPLES", "")
    if not wanted:
        return default
    return max(default, round(default * int(wanted) / STANDARD))


def fuzz_settings(default: int, **more: object) -> settings:
    """Bounded, derandomised hypothesis settings with ``examples(default)`` examples."""
    return settings(
        max_examples=examples(default),
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
        **more,
    )


def run_in_child(cases, *, timeout: float = 120):
    """Load crafted files in one ``python -I`` child; (exit status, [outcome of each case]).

    Each case is (path, call, thread stack [kB] or None): ``call`` is evaluated with ``path``
    and ``sp`` bound, in a thread with that stack if one is given. An outcome is ``{"ok": nv}``
    (None when the value has no ``nv``), ``{"error": class name, "message": ...}`` for a
    ScaraPinError, or ``{"raw": class name, "message": ...}`` for any other exception; a crash
    leaves the outcomes printed before it, and a negative status.
    """
    code = textwrap.dedent(
        f"""
        import json, resource, sys, threading
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # a crash leaves no core file
        import scara_pin as sp
        for path, call, stack_kb in {[(str(p), c, k) for p, c, k in cases]!r}:
            out = {{}}
            def run():
                try:
                    value = eval(call, {{"sp": sp, "path": path}})
                    out["ok"] = getattr(value, "nv", None)
                except sp.ScaraPinError as exc:
                    out["error"] = type(exc).__name__
                    out["message"] = str(exc)
                except BaseException as exc:
                    out["raw"] = type(exc).__name__
                    out["message"] = str(exc)[:300]
            if stack_kb is None:
                run()
            else:
                threading.stack_size(stack_kb * 1024)
                t = threading.Thread(target=run)
                t.start()
                t.join()
            print(json.dumps(out), flush=True)
        """
    )
    proc = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, timeout=timeout)
    return proc.returncode, [json.loads(line) for line in proc.stdout.splitlines()]
