"""``python -m scara_pin``: the ``scara-pin`` command (``python -m scara_pin --version``, say)."""

import sys

from .cli import main

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
