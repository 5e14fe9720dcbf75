"""Print the ``CALLEES`` line of scara_pin/sim/_numba_kernels.py for the callees' current sources.

Numba's disk cache keys the compiled kernel on the text of ``_numba_kernels.py`` alone; its
callees in other files are named there with a digest of their source, so that an edit of a
callee changes the kernel file and the cache is rebuilt. Run after editing a callee:
``.venv/bin/python tools/numba_callees.py --write`` (without ``--write``: print the line).
"""

from __future__ import annotations

import hashlib
import re
import sys
from pathlib import Path

SIM = Path(__file__).resolve().parent.parent / "scara_pin" / "sim"
FILES = ("_numba_implicit.py", "_numba_newton.py")


def digests() -> dict[str, str]:
    """{file name: first 16 hex digits of the SHA-256 of its bytes}."""
    return {name: hashlib.sha256((SIM / name).read_bytes()).hexdigest()[:16] for name in FILES}


def line() -> str:
    """The ``CALLEES = {...}`` line for the current sources."""
    return "CALLEES = {" + ", ".join(f'"{k}": "{v}"' for k, v in digests().items()) + "}"


if __name__ == "__main__":
    if "--write" in sys.argv[1:]:
        kernels = SIM / "_numba_kernels.py"
        text, count = re.subn(r"^CALLEES = \{.*\}$", line(), kernels.read_text(), flags=re.M)
        if count != 1:
            raise SystemExit(f"{kernels}: no single CALLEES line")
        kernels.write_text(text)
    print(line())
