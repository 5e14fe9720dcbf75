"""meshcat, imported on first use through :func:`scara_pin._optional.require` (extra ``viz``)."""

from __future__ import annotations

import warnings
from types import ModuleType

from .._optional import require

#: The scene node under which meshcat.Visualizer draws (meshcat's default root).
SCENE_ROOT = "meshcat"

_PURPOSE = "the meshcat viewer"


def import_meshcat() -> ModuleType:
    """Import meshcat with the submodules the viewer uses, and Pinocchio's MeshcatVisualizer.

    Returns:
        The ``meshcat`` package.

    Raises:
        MissingDependencyError: meshcat is not installed (``pip install 'scara-pin[viz]'``).
    """
    with warnings.catch_warnings():
        # meshcat 0.3.2's server module imports zmq.eventloop.ioloop, which pyzmq ≥ 17
        # deprecates at import; nothing a caller can act on, so it is silenced here only.
        warnings.filterwarnings("ignore", message=r"zmq\.eventloop\.ioloop is deprecated", category=DeprecationWarning)
        meshcat = require("meshcat", "viz", purpose=_PURPOSE)
        for name in ("meshcat.animation", "meshcat.geometry", "meshcat.path", "meshcat.servers.tree"):
            require(name, "viz", purpose=_PURPOSE)
        require("pinocchio.visualize", "viz", purpose=_PURPOSE)  # imports meshcat in turn
    return meshcat


def import_module(name: str) -> ModuleType:
    """One of meshcat's own dependencies (``umsgpack``, ``zmq``), installed with the extra ``viz``.

    Args:
        name: the module's name.

    Returns:
        The imported module.

    Raises:
        MissingDependencyError: the module is not installed (``pip install 'scara-pin[viz]'``).
    """
    return require(name, "viz", purpose=_PURPOSE)
