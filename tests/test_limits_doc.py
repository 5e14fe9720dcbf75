"""docs/limits.md names every bound of the modules it covers, with its value (issue 25)."""

from __future__ import annotations

import pytest

from scara_pin import _outputs
from scara_pin.batch import simulate as batch_simulate
from scara_pin.model import kinematics, robot, scara_ik, urdf_check
from scara_pin.sim import dense, results, simulator

#: The modules whose bounds the page covers; every MAX_* constant of theirs must be on it.
MODULES = (urdf_check, robot, results, _outputs, simulator, dense, scara_ik, batch_simulate)
#: Bounds not spelled MAX_*.
OTHERS = (
    (results, "INFLATION_FLOOR"),
    (robot, "PARSER_STACK_BYTES"),
    (scara_ik, "LIMIT_SLACK"),
    (kinematics, "_REACH_RTOL"),
    (kinematics, "ELBOW_SINGULARITY_THRESHOLD"),
)


def bounds():
    found = [(m, name) for m in MODULES for name in vars(m) if name.startswith("MAX_")]
    return sorted({(m.__name__, name): (m, name) for m, name in [*found, *OTHERS]}.values(), key=lambda p: p[1])


def spellings(value):
    """How the page may write ``value``: in full, in MiB or GiB, or as a short float."""
    if isinstance(value, float):
        return {f"{value:g}"}
    out = {str(value)}
    for unit, size in (("GiB", 2**30), ("MiB", 2**20)):
        if value >= size and value % size == 0:
            out.add(f"{value // size} {unit}")
    return out


@pytest.fixture(scope="module")
def page(repo):
    return (repo / "docs" / "limits.md").read_text()


@pytest.mark.parametrize(("module", "name"), bounds(), ids=lambda x: getattr(x, "__name__", x))
def test_every_bound_is_on_the_page_with_its_value(page, module, name):
    value = getattr(module, name)
    lines = [line for line in page.splitlines() if f"`{name}`" in line]
    assert lines, f"docs/limits.md does not name {module.__name__}.{name}"
    assert any(s in line for s in spellings(value) for line in lines), (name, value, spellings(value))
