"""Optional dependencies: import one, or raise an error that names the extra installing it.

The house pattern (STYLE.md, pattern 4): a function that needs meshcat, matplotlib,
example-robot-data or tqdm imports it when called, through :func:`require`, so that
``import scara_pin`` loads none of them.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .exceptions import MissingDependencyError


def require(module: str, extra: str, *, purpose: str = "") -> ModuleType:
    """Import ``module``, or raise :class:`MissingDependencyError` naming ``extra``.

    Args:
        module: the dotted module name, e.g. ``"matplotlib.figure"``.
        extra: the scara-pin extra that installs it, e.g. ``"plots"``.
        purpose: what needs it, for the message, e.g. ``"the meshcat viewer"``.

    Returns:
        The module.

    Raises:
        MissingDependencyError: the import failed (the ImportError is its ``__cause__``); an
            ImportError raised inside the module (a broken install) is reported the same way,
            since reinstalling the extra is the fix for both.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(module, extra, purpose) from exc


__all__ = ["require"]
