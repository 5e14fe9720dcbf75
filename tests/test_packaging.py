"""Packaging: what ``import scara_pin`` loads, the optional extras' errors, and the wheel itself.

The wheel test builds the wheel from a copy of the sources, installs it with ``--no-deps`` into
a fresh virtual environment outside the checkout, and runs ``python -m scara_pin --version``,
``scara-pin view --html``, a small ``reproduce`` and a small ``robustness`` study there. The
environment borrows this one's installed dependencies (pin, meshcat, ...) through a ``.pth``
file, leaving out the editable install's finder, so that the only scara_pin it can import is the
wheel's.
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pinocchio as pin
import pytest

OPTIONAL = ("meshcat", "matplotlib", "example_robot_data", "tqdm")


def run_python(code: str, cwd: Path | None = None, python: str = sys.executable) -> subprocess.CompletedProcess:
    return subprocess.run([python, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_import_scara_pin_loads_no_optional_dependency():
    """The core packages, every module of them, need only pin, numpy, scipy and yourdfpy."""
    code = f"""
import importlib, pkgutil, sys
import scara_pin
for name in ("model", "control", "sim", "study"):
    package = importlib.import_module("scara_pin." + name)
    for module in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
        importlib.import_module(module.name)
loaded = sorted(m for m in sys.modules if m.split(".")[0] in {OPTIONAL!r} or m.startswith("scara_pin.viz"))
print(loaded)
"""
    proc = run_python(code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]", f"importing the core loaded {proc.stdout.strip()}"


BLOCKED = {
    # module blocked: (code that needs it, the extra the error must name)
    "meshcat": ("from scara_pin.viz.viewer import RobotViewer\nRobotViewer(scara_pin.load_scara())", "viz"),
    "matplotlib": ("from scara_pin.viz.paper_figures import write_figures\nwrite_figures([], '.')", "plots"),
    "example_robot_data": ("scara_pin.load_example_robot('ur5')", "examples"),
}


@pytest.mark.parametrize("module", sorted(BLOCKED))
def test_a_missing_extra_raises_an_error_naming_it(module, tmp_path):
    use, extra = BLOCKED[module]
    code = f"""
import sys
sys.modules[{module!r}] = None  # as if it were not installed
import scara_pin
from scara_pin.exceptions import MissingDependencyError, ScaraPinError
try:
    exec({use!r})
except MissingDependencyError as exc:
    assert isinstance(exc, ImportError) and isinstance(exc, ScaraPinError)
    assert exc.extra == {extra!r}, exc.extra
    print(exc)
else:
    raise SystemExit("no MissingDependencyError")
"""
    proc = run_python(code, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"pip install 'scara-pin[{extra}]'" in proc.stdout and module in proc.stdout


def test_reproduce_without_tqdm_names_the_progress_extra_before_running(tmp_path):
    code = f"""
import sys
sys.modules["tqdm"] = None
from scara_pin.cli import main
sys.exit(main(["reproduce", "--out", {str(tmp_path / "out")!r}]))
"""
    proc = run_python(code, cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "pip install 'scara-pin[progress]'" in proc.stderr and "--quiet" in proc.stderr
    assert not (tmp_path / "out").exists()  # it stopped before running anything


# --------------------------------------------------------------------------------------------
# The wheel, installed outside the checkout


def borrowed_site_packages(lines_out: list[str]) -> Path:
    """This environment's site-packages as ``.pth`` lines: the directory, and the import lines of
    its ``.pth`` files (cmeel's adds pin's prefix) but for the editable install of scara_pin."""
    site = Path(sysconfig.get_paths()["purelib"])
    lines_out.append(str(site))
    for pth in sorted(site.glob("*.pth")):
        if pth.name.startswith("__editable__") or "scara_pin" in pth.name:
            continue
        for line in pth.read_text().splitlines():
            if line.startswith(("import ", "import\t")):
                lines_out.append(line)
            elif line.strip() and not line.startswith("#"):
                lines_out.append(str((site / line.strip()).resolve()))
    return site


def scene_paths(html: str) -> set[str]:
    import umsgpack

    match = re.search(r"var commands = (\[.*?\]);", html, flags=re.S)
    assert match, "no embedded scene in the page"
    messages = [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(match.group(1))]
    return {m["path"] for m in messages if m["type"] == "set_object"}


@pytest.mark.slow
def test_the_wheel_installed_elsewhere_runs_the_commands(repo, scara, tmp_path):
    # 1. Build the wheel from a copy of what it is made of (the checkout stays clean).
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(repo / name, src / name)
    for name in ("scara_pin", "urdf"):
        shutil.copytree(repo / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    dist = tmp_path / "dist"
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input"]
    build = subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-w", str(dist), str(src)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    (wheel,) = dist.glob("scara_pin-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "scara_pin/urdf/scara.urdf" in names  # the URDF is package data
    assert not any(n.startswith(("tests/", "urdf/")) for n in names)

    # 2. A fresh environment outside the checkout, borrowing this one's dependencies only.
    env = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env)], check=True, timeout=120)
    python = str(env / "bin" / "python")
    purelib = Path(
        run_python("import sysconfig; print(sysconfig.get_paths()['purelib'])", python=python).stdout.strip()
    )
    lines: list[str] = []
    borrowed = borrowed_site_packages(lines)
    (purelib / "_scara_pin_test_borrowed.pth").write_text("\n".join(lines) + "\n")
    install = subprocess.run(
        [*pip, "--python", python, "install", "--no-deps", "--no-index", "--ignore-installed", str(wheel)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert install.returncode == 0, install.stdout + install.stderr

    # 3. Run it from a directory outside the checkout, as a user would.
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    environ = {"PATH": f"{env / 'bin'}:/usr/bin:/bin", "HOME": str(tmp_path), "PYTHONNOUSERSITE": "1"}
    where = subprocess.run(
        [
            python,
            "-c",
            "import json, meshcat, scara_pin; from scara_pin.model.scara_urdf import packaged_urdf_path; "
            "print(json.dumps([scara_pin.__file__, str(packaged_urdf_path()), scara_pin.load_scara().source, "
            "meshcat.__file__]))",
        ],
        cwd=elsewhere,
        env=environ,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert where.returncode == 0, where.stderr
    package, urdf, source, meshcat_file = (Path(p).resolve() for p in json.loads(where.stdout))
    assert package.is_relative_to(purelib.resolve()), f"imported {package}, not the wheel's copy"
    assert urdf == source and urdf.is_relative_to(purelib.resolve()) and urdf.name == "scara.urdf"
    assert meshcat_file.is_relative_to(borrowed.resolve())  # the dependencies are borrowed

    def command(*argv: str) -> subprocess.CompletedProcess:
        done = subprocess.run(argv, cwd=elsewhere, env=environ, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, (argv, done.stdout + done.stderr)
        return done

    version = run_python("import importlib.metadata as m; print(m.version('scara-pin'))", python=python)
    assert command(python, "-m", "scara_pin", "--version").stdout == f"scara-pin {version.stdout.strip()}\n"
    cli = str(env / "bin" / "scara-pin")
    command(cli, "view", "--html", "out.html")
    html = (elsewhere / "out.html").read_text(encoding="utf-8")
    geoms = pin.buildGeomFromUrdf(
        scara.model, scara.source, pin.GeometryType.VISUAL, package_dirs=list(scara.package_dirs)
    ).geometryObjects
    nodes = {f"/meshcat/scara/visuals/{g.name}" for g in geoms}
    assert len(nodes) == 11 and nodes <= scene_paths(html)
    command(cli, "reproduce", "--out", "paper", "--quiet", "--workers", "0", "--scenarios", "disturbance/main/CTC")
    command(cli, "verify", "paper")
    study = ("--runs", "4", "--controllers", "ctc", "--duration", "0.05", "--engine", "simulate", "--workers", "0")
    command(cli, "robustness", *study, "--quiet", "--out", "study")
    command(cli, "verify", "study")
