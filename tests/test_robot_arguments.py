"""Every public function that takes a robot refuses a non-Robot by the argument's name (issue 25, item 2).

Built from the principle, not from a list: every public module of the package is walked, and
every public function or class whose signature has a parameter annotated ``Robot`` (``robot``,
``nominal``, ``plant``, …) is called with None, a string, a path, a bare ``pin.Model``, a list and
a number there (None only where the annotation does not allow it), every other required
argument None. Each call must raise :class:`~scara_pin.exceptions.InvalidInputError` naming that
parameter, before anything reads ``.model`` (which was AttributeError 'model' in
``mass_matrix``, ``JointReference``, ``perturbed_plant``, ``scara_base_parameters``, …).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path

import pinocchio as pin
import pytest

import scara_pin
from scara_pin.exceptions import InvalidInputError

#: Modules not walked: the CLI (its arguments are strings, tested by test_cli_fuzz) and the
#: viewer server's entry point (a process of its own).
_SKIP = ("scara_pin.cli", "scara_pin.viz._server_main")


def _public_modules() -> list:
    names = [m.name for m in pkgutil.walk_packages(scara_pin.__path__, "scara_pin.")]
    keep = [n for n in names if not any(p.startswith("_") for p in n.split(".")[1:]) and not n.startswith(_SKIP)]
    return [importlib.import_module(n) for n in ["scara_pin", *keep]]


def _robot_parameters() -> list[tuple[str, object, str, bool]]:
    """(qualified name, callable, parameter, None allowed) for every public robot parameter."""
    found = []
    for module in _public_modules():
        for name, obj in sorted(vars(module).items()):
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or obj is scara_pin.Robot:
                continue
            if inspect.isclass(obj) and issubclass(obj, tuple):  # a NamedTuple record holds what it is given
                continue
            try:
                sig = inspect.signature(obj)
            except (TypeError, ValueError):
                continue
            for p in sig.parameters.values():
                annotation = str(p.annotation).replace("ForwardRef('Robot')", "Robot")
                if "Robot" in annotation.replace("RobotViewer", ""):
                    found.append((f"{module.__name__}.{name}", obj, p.name, "None" in annotation))
    return found


ROBOT_PARAMETERS = _robot_parameters()
_SCARA = scara_pin.load_scara()


def _not_robots(none_allowed: bool) -> list[object]:
    bad = ["scara", Path("urdf/scara.urdf"), pin.Model(), [1, 2], 5]
    return bad if none_allowed else [None, *bad]


def _call(fn, parameter: str, value: object) -> None:
    """``fn`` with ``value`` for ``parameter``, the SCARA for its other robots and None for the rest."""
    args, kwargs = [], {}
    for p in inspect.signature(fn).parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or (p.name != parameter and p.default is not p.empty):
            continue
        given = value if p.name == parameter else None
        if p.name != parameter and "Robot" in str(p.annotation):
            given = _SCARA
        if p.kind is p.POSITIONAL_ONLY:
            args.append(given)
        else:
            kwargs[p.name] = given
    fn(*args, **kwargs)


def test_the_walk_finds_the_issues_functions():
    names = {n for n, *_ in ROBOT_PARAMETERS}
    for expected in ("model.dynamics.mass_matrix", "control.references.JointReference", "sim.plants.perturbed_plant"):
        assert f"scara_pin.{expected}" in names
    assert "scara_pin.model.scara.scara_base_parameters" in names
    assert len(names) > 80


@pytest.mark.parametrize(
    ("fn", "parameter", "none_allowed"),
    [pytest.param(fn, p, none, id=f"{name}:{p}") for name, fn, p, none in ROBOT_PARAMETERS],
)
def test_a_non_robot_is_refused_by_name(fn, parameter, none_allowed):
    for bad in _not_robots(none_allowed):
        with pytest.raises(InvalidInputError) as info:
            _call(fn, parameter, bad)
        assert info.value.argument == parameter, (bad, str(info.value))
        assert "Robot" in info.value.expected, str(info.value)
