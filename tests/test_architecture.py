"""The package layout keeps its promises: imports point one way, no cycles, viz only draws.

Layers, upstream first: the shared base (exceptions, _validation, _optional) ← model ← control
← sim ← batch ← study ← viz ← cli. A module may import its own layer and the layers upstream of
it, never downstream; within a layer the module-level imports form no cycle; no function-level
import of a scara_pin module hides one (only the CLI's modules defer their commands' imports, to
start fast); and viz draws results without running a simulation or a study. A module's length
follows its concept (../shared/STYLE.md): there is no line cap.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "scara_pin"
# __main__ (``python -m scara_pin``) is the command line's entry point, above it.
LAYERS = {"_base": 0, "model": 1, "control": 2, "sim": 3, "batch": 4, "study": 5, "viz": 6, "cli": 7, "__main__": 8}


def _modules() -> dict[str, Path]:
    return {
        ".".join(p.relative_to(PACKAGE.parent).with_suffix("").parts): p
        for p in sorted(PACKAGE.rglob("*.py"))
        if p.name != "__init__.py" or p.parent != PACKAGE
    }


def _layer(module: str) -> int:
    parts = module.split(".")
    if len(parts) < 2:
        return LAYERS["_base"]
    return LAYERS.get(parts[1], LAYERS["_base"])


def _imports(module: str, path: Path) -> list[tuple[str, bool, int]]:
    """(imported scara_pin module, at module level?, line) for each import in the file."""
    tree = ast.parse(path.read_text())
    package = module.split(".")[:-1] if path.name != "__init__.py" else module.split(".")
    top_level = {id(node) for node in tree.body}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target] if node.module else [f"{target}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            if name.split(".")[0] == "scara_pin":
                found.append((name, id(node) in top_level, node.lineno))
    return found


MODULES = _modules()


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_upstream_only(module):
    here = _layer(module)
    for target, _, line in _imports(module, MODULES[module]):
        assert _layer(target) <= here, f"{module}:{line} imports {target}, which is downstream of it"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if not m.startswith("scara_pin.cli.")))
def test_no_function_level_import_of_the_package(module):
    hidden = [(t, line) for t, top, line in _imports(module, MODULES[module]) if not top]
    assert hidden == [], f"{module} imports scara_pin modules inside functions: {hidden}"


def test_module_level_imports_have_no_cycle():
    graph = {m: set() for m in MODULES}
    for module, path in MODULES.items():
        for target, top, _ in _imports(module, path):
            for candidate in (target, target.rsplit(".", 1)[0]):
                if candidate in graph and candidate != module and top:
                    graph[module].add(candidate)
                    break
    state: dict[str, int] = {}

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt) :] + [nxt] if nxt in stack else [node, nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])


#: What viz never calls: it draws results, and the studies and the CLI run them (issue 21, item 4):
#: the simulators, the scenarios, the studies (robustness, real plant, the sweep over T and its limits).
RUNNERS = {
    "simulate",
    "simulate_batch",
    "simulate_elastic",
    "run_scenario",
    "run_all",
    "run_study",
    "rerun",
    "run_real_plant",
    "sweep_period",
    "period_study",
    "stability_limit",
}
#: The modules that define a runner, and the packages that re-export one.
RUNNER_MODULES = {
    "scara_pin",
    "scara_pin.batch",
    "scara_pin.batch.simulate",
    "scara_pin.sim",
    "scara_pin.sim.elastic",
    "scara_pin.sim.simulator",
    "scara_pin.study",
    "scara_pin.study.real_plant",
    "scara_pin.study.reproduction",
    "scara_pin.study.robustness",
    "scara_pin.study.robustness.study",
    "scara_pin.study.sampled_loop",
    "scara_pin.study.sampling",
    "scara_pin.study.scenarios",
}


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m.startswith("scara_pin.viz.")))
def test_viz_draws_results_and_runs_nothing(module):
    """No viz module calls a runner, imports one, or imports a module holding one as a whole.

    A viz module may import other names of those modules (a study's constants, result types and
    renderers, e.g. ``EFFECTS`` of study.real_plant); it gets the runs themselves as arguments.
    """
    path = MODULES[module]
    tree = ast.parse(path.read_text())
    package = module.split(".")[:-1] if path.name != "__init__.py" else module.split(".")
    problems = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
            if name in RUNNERS:
                problems.append(f"line {node.lineno} calls {name}")
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            source = ".".join(base + ([node.module] if node.module else []))
            for alias in node.names:
                if alias.name in RUNNERS or f"{source}.{alias.name}" in RUNNER_MODULES:
                    problems.append(f"line {node.lineno} imports {alias.name} from {source}")
        elif isinstance(node, ast.Import):
            problems += [f"line {node.lineno} imports {a.name}" for a in node.names if a.name in RUNNER_MODULES]
    assert problems == [], f"{module} runs what it should be given: {problems}"


def test_readme_map_matches_the_tree():
    """The README's package map lists exactly the modules there are, each in its package."""
    text = (PACKAGE.parent / "README.md").read_text()
    block = text.split("<!-- package-map:start", 1)[1].split("<!-- package-map:end -->", 1)[0]
    block = block.split("```", 2)[1]
    listed, packages = set(), {}  # indent → the package opened at that indent (subpackages nest)
    for line in block.splitlines():
        stripped = line.strip()
        indent = len(line) - len(stripped)
        name = stripped.split(" ", 1)[0]
        if name.endswith("/") and indent >= 2:
            packages = {i: p for i, p in packages.items() if i < indent}
            packages[indent] = name[:-1]
        elif name.endswith(".py"):
            listed.add("/".join([p for i, p in sorted(packages.items()) if i < indent] + [name]))
    actual = {
        str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py") if p.name != "__init__.py" or p.parent == PACKAGE
    }
    assert listed == actual, f"README map: missing {sorted(actual - listed)}, extra {sorted(listed - actual)}"


def test_every_figure_the_readme_shows_is_in_the_repository():
    """The README's images are committed files, PNGs of plausible size (a figure, not a stub)."""
    text = (PACKAGE.parent / "README.md").read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert "docs/figures/robustness_10000.png" in images
    for rel in images:
        path = PACKAGE.parent / rel
        assert path.is_file(), rel
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, rel
