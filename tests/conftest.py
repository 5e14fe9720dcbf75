from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import scara_pin  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def scara() -> scara_pin.Robot:
    return scara_pin.load_scara()


@pytest.fixture(scope="session")
def example_robots() -> dict[str, scara_pin.Robot]:
    """Two robots of example-robot-data: a fixed-base arm and a free-flyer quadruped (nq ≠ nv)."""
    return {name: scara_pin.load_example_robot(name) for name in ("ur5", "solo12")}


# --- running on several processes (pytest-xdist, `make test`: -n 2 --dist loadgroup) ----------
#
# The tests of a module that use a module-scoped fixture run on one worker, so the fixture (a
# whole reproduction, a 20-plant batch) is built once; every other test is sent on its own. The
# modules whose tests take longest go first, so that no worker is left with a long one at the end.
# The modules that start meshcat servers share one worker: meshcat takes the first free port from
# 6000 and 7000 up, so a server started on another worker just after one of these closed would
# take its port, and a test that checks the closed server is gone would find the other one.
# The site's test (test_site) builds the site from the notebooks that test_notebooks executes and
# writes to build/notebooks/, so the two modules share a worker, the notebooks first: a notebook
# executes once in `make test`, never again in its site builds (nor in `make docs` after it).
SERVERS = frozenset({"test_browser", "test_viewer_security", "test_visualization"})
SITE = frozenset({"test_notebooks", "test_site"})
FIRST = ("test_notebooks", "test_site", "test_reproduction", "test_outputs", "test_batched", "test_adaptive_sliding")


def _uses_a_module_fixture(item: pytest.Item) -> bool:
    info = getattr(item, "_fixtureinfo", None)  # pytest's record of the fixtures a test uses
    defs = info.name2fixturedefs.values() if info is not None else ()
    return any(d.scope == "module" for chain in defs for d in chain)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if not config.pluginmanager.hasplugin("xdist"):
        return
    for item in items:
        module = _module(item)
        if module in SERVERS:
            item.add_marker(pytest.mark.xdist_group("meshcat-servers"))
        elif module in SITE:
            item.add_marker(pytest.mark.xdist_group("notebooks-and-site"))
        elif _uses_a_module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(module))
    rank = {name: i for i, name in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(_module(item), len(FIRST)))


def _module(item: pytest.Item) -> str:
    return item.module.__name__.rpartition(".")[2]
