"""``python -m scara_pin.cli``: the ``scara-pin`` command."""

import sys

from . import main

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
