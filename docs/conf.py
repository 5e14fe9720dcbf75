"""Sphinx configuration of the scara-pin site (``make docs``): the guide, the notebooks, the API.

The site is ``docs/``: the guide's Markdown pages (MyST), the six notebooks as pages (myst-nb)
and the API reference (``api/``), with one search across them. Warnings are errors.

**The notebooks execute once per CI run.** ``tests/test_notebooks.py`` executes each notebook
in ``make test`` and, once its checks pass, writes the executed copy to ``build/notebooks/``.
:func:`_stage_notebooks` copies each notebook into ``notebooks/`` here (generated, gitignored):
the executed copy when it is current (same cells as the source, written after the last change
to the source, the package and the URDF), else the source, marked for myst-nb to execute
(``execution_mode: force`` in the notebook's metadata). myst-nb's global mode is ``off``, so a
current copy is rendered as it is, and ``make docs`` alone still builds a complete site.

**The API reference.** One page per module of scara_pin, written by :func:`_write_module_pages`
into ``api/_generated/`` (gitignored) on every build, so a new module needs no edit here. A
module's page documents what the module itself defines (``ignore-module-all``), so a name
re-exported by a package (``scara_pin.load_scara`` is ``scara_pin.model.scara.load_scara``) is
described once, where it is defined; a package's page lists its curated ``__all__`` with links
there. :func:`_public_api` follows the ``from .x import name`` chain of each ``__init__.py`` to
find the definitions, so the lists cannot drift from the code.

The pages are written here rather than by autosummary's ``:recursive:`` because autosummary
resolves ``scara_pin.sim.simulator`` to the function the package re-exports, not to the module
of the same name (and likewise ``scara_pin.model.scara_ik``), and would lose the module.

No network, so no intersphinx. The docs env has the real optional extras (matplotlib, meshcat):
nothing is mocked.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import json
import pkgutil
import re
import sys
from pathlib import Path

from docutils import nodes
from latex2mathml.converter import convert as latex_to_mathml
from sphinx.ext import viewcode
from sphinx.util import logging as sphinx_logging

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))  # the checkout, also when the package is not installed editable

import scara_pin  # noqa: E402
from scara_pin._io import write_text  # noqa: E402

project = "scara-pin"
author = "scara-pin contributors"
copyright = "scara-pin contributors"  # noqa: A001 (Sphinx's name)
release = version = scara_pin.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "myst_nb",  # Markdown (MyST, myst-parser) and notebooks, executed or not
]

root_doc = "index"
exclude_patterns = ["_build", "requirements.txt", "**/.ipynb_checkpoints"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}

# MyST: "#heading" links within and across pages resolve to the heading's slug (h1–h3).
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]  # the notebooks' $…$ and $$…$$ maths
myst_update_mathjax = False

# Maths as MathML, written at build time (latex2mathml) and drawn by the browser itself: the
# site works offline, where Sphinx's default, MathJax, is a script from a CDN.
html_math_renderer = "mathml"

# myst-nb: render the staged notebooks as they are; a stale one carries execution_mode "force"
# in its metadata (_stage_notebooks). An error in a cell fails the build; each runs in a
# temporary directory (notebook 04 writes its HTML file into the working directory).
nb_execution_mode = "off"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_in_temp = True
nb_merge_streams = True

autosummary_generate = False  # the tables only; _write_module_pages writes the pages

autodoc_default_options = {
    "members": True,
    "show-inheritance": True,
    "ignore-module-all": True,  # a module documents what it defines, not what it re-exports
}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
autodoc_class_signature = "mixed"

napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_attr_annotations = True

try:
    import furo  # noqa: F401
except ImportError:  # the fallback the requirements do not need, but a bare Sphinx has
    html_theme = "alabaster"
else:
    html_theme = "furo"
html_title = f"scara-pin {release}"
html_static_path: list[str] = []


def _defining_module(module: str, name: str) -> str:
    """The module that defines ``name``, following ``from .x import name`` re-exports.

    Args:
        module: dotted name of the module where the lookup starts.
        name: the public name.

    Returns:
        The dotted name of the module whose source binds ``name`` other than by an import.
    """
    mod = importlib.import_module(module)
    source = Path(mod.__file__).read_text(encoding="utf-8")
    package = module if Path(mod.__file__).name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.parse(source).body:
        if isinstance(node, ast.ImportFrom) and any((a.asname or a.name) == name for a in node.names):
            base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)
            return _defining_module(base, name)
    return module


def _public_api() -> dict[str, list[str]]:
    """For each package of scara_pin, the fully qualified definitions of its ``__all__``.

    Returns:
        ``{package: ["scara_pin.model.scara.load_scara", ...]}``, submodules and dunders left
        out (the page lists its submodules separately).
    """
    packages = [scara_pin.__name__] + [
        info.name for info in pkgutil.walk_packages(scara_pin.__path__, "scara_pin.") if info.ispkg
    ]
    api: dict[str, list[str]] = {}
    for package in packages:
        mod = importlib.import_module(package)
        names = [n for n in getattr(mod, "__all__", []) if not n.startswith("__")]
        names = [n for n in names if not isinstance(getattr(mod, n), type(sys))]
        if names:
            api[package] = [f"{_defining_module(package, n)}.{n}" for n in names]
    return api


def _summary(module: str) -> str:
    """The first line of a module's docstring, for the table of a package's modules."""
    doc = importlib.import_module(module).__doc__ or ""
    return _escape_bars(doc.strip().splitlines()[0]) if doc.strip() else ""


def _write_module_pages(out: Path) -> None:
    """Write ``out/<module>.rst`` for scara_pin and each of its public modules.

    Args:
        out: the directory of the generated pages (replaced as a whole).

    A package's page holds its docstring, its re-exported names (an autosummary table of their
    definitions) and a table of its modules with a hidden toctree to their pages.
    """
    if out.exists():
        for old in out.glob("*.rst"):
            old.unlink()
    out.mkdir(exist_ok=True)
    modules = [scara_pin.__name__] + [
        info.name
        for info in pkgutil.walk_packages(scara_pin.__path__, "scara_pin.")
        if not any(part.startswith("_") for part in info.name.split("."))
        and importlib.util.find_spec(info.name).origin.endswith(".py")  # not the urdf data package
    ]
    for name in modules:
        title = name.replace("_", r"\_")
        lines = [title, "=" * len(title), "", f".. automodule:: {name}", ""]
        if name in _PUBLIC_API:
            lines += [".. rubric:: Public API", "", "Re-exported here; each is documented where it is defined.", ""]
            lines += [".. autosummary::", "   :nosignatures:", ""]
            lines += [f"   ~{item.removeprefix(name + '.')}" for item in _PUBLIC_API[name]] + [""]
        children = [m for m in modules if m.rpartition(".")[0] == name]
        if children:
            lines += [".. rubric:: Modules", "", ".. list-table::", "   :widths: 30 70", ""]
            for child in children:
                lines += [f"   * - :mod:`~{child}`", f"     - {_summary(child)}"]
            lines += ["", ".. toctree::", "   :hidden:", ""] + [f"   {child}" for child in children] + [""]
        (out / f"{name}.rst").write_text("\n".join(lines), encoding="utf-8")


# The docstrings write plain-text maths, where |x| is an absolute value or a norm; to docutils
# "|x|" is a substitution reference (an error when undefined). Escape every bar outside inline
# literals and roles (``…``, :math:`…`, `…`), where a backslash would be shown or change the
# LaTeX. The docstrings have no RST tables or line blocks, the only other use of a bar.
_CODE_SPAN = re.compile(r"``.+?``|(?::[\w:.+-]+:)?`[^`]+`_{0,2}")


def _escape_bars(line: str) -> str:
    r"""``line`` with each ``|`` outside code spans and roles escaped as ``\|``."""
    out, last = [], 0
    for span in _CODE_SPAN.finditer(line):
        out.append(line[last : span.start()].replace("|", "\\|"))
        out.append(span.group())
        last = span.end()
    out.append(line[last:].replace("|", "\\|"))
    return "".join(out)


# napoleon reads the first line of an attribute's docstring as "type: description" (Google's
# inline attribute type), so "#: Centre of the paths (x, y, z, φ) [m]: radius …" would render
# "Centre of the paths (x, y, z, φ) [m]" as a type. The house writes the type as an annotation
# and never inline, so an attribute's docstring is kept as written (napoleon gives it nothing else).
_ATTRIBUTE_KINDS = {"attribute", "data", "property"}
_as_written: dict[tuple[str, str], list[str]] = {}


def _keep_attribute_docstring(app, what, name, obj, options, lines: list[str]) -> None:  # noqa: ANN001
    """autodoc-process-docstring, before napoleon: remember an attribute's docstring."""
    if what in _ATTRIBUTE_KINDS:
        _as_written[what, name] = list(lines)


def _plain_text_maths(app, what, name, obj, options, lines: list[str]) -> None:  # noqa: ANN001
    """autodoc-process-docstring, after napoleon: restore attributes, escape absolute-value bars."""
    if what in _ATTRIBUTE_KINDS and (what, name) in _as_written:
        lines[:] = _as_written.pop((what, name))
    lines[:] = [_escape_bars(line) for line in lines]


def _resolve_reexport(app, env, node, contnode):  # noqa: ANN001, ANN202
    """missing-reference: send a reference to a re-exported name to the name's definition."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"]
    canonical = _REEXPORTS.get(target) or _REEXPORTS.get(f"{node.get('py:module')}.{target}")
    if canonical is None:
        return None
    domain = env.get_domain("py")
    return domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], canonical, node, contnode)


_PUBLIC_API = _public_api()
_write_module_pages(DOCS / "api" / "_generated")
# "scara_pin.load_scara" (and "load_scara" written in scara_pin's own docstring) → its definition.
_REEXPORTS = {f"{package}.{item.rpartition('.')[2]}": item for package, items in _PUBLIC_API.items() for item in items}


# --- the notebooks ------------------------------------------------------------------------------

NOTEBOOKS = ROOT / "notebooks"
EXECUTED = ROOT / "build" / "notebooks"  # tests/test_notebooks.py writes the executed copies here
STAGED = DOCS / "notebooks"  # the pages' sources (gitignored)


def _cells(book: dict) -> list[tuple[str, str]]:
    """A notebook's cells as (type, source): what an executed copy must share with its source."""
    return [
        (c["cell_type"], "".join(c["source"]) if isinstance(c["source"], list) else c["source"]) for c in book["cells"]
    ]


def _inputs_changed() -> float:
    """When the package or the URDF last changed [s since the epoch]: the notebooks' other inputs."""
    files = [*(ROOT / "scara_pin").rglob("*.py"), *(ROOT / "urdf").rglob("*")]
    return max(f.stat().st_mtime for f in files if f.is_file() and "__pycache__" not in f.parts)


def _current_copy(source: Path, since: float) -> dict | None:
    """The executed copy of ``source`` in :data:`EXECUTED`, if it is current; else None.

    Current: written after the last change to ``source`` and to the package (``since``), with
    the same cells as ``source``.
    """
    executed = EXECUTED / source.name
    if not executed.is_file() or executed.stat().st_mtime <= max(source.stat().st_mtime, since):
        return None
    book = json.loads(executed.read_text(encoding="utf-8"))
    return book if _cells(book) == _cells(json.loads(source.read_text(encoding="utf-8"))) else None


def _stage_notebooks(app) -> None:  # noqa: ANN001
    """builder-inited: write each notebook's page source into :data:`STAGED` (module docstring)."""
    log = sphinx_logging.getLogger(__name__)
    STAGED.mkdir(exist_ok=True)
    since = _inputs_changed()
    sources = sorted(NOTEBOOKS.glob("*.ipynb"))
    for old in STAGED.glob("*.ipynb"):
        if old.name not in {s.name for s in sources}:
            old.unlink()
    for source in sources:
        book = _current_copy(source, since)
        if book is None:
            book = json.loads(source.read_text(encoding="utf-8"))
            book["metadata"]["mystnb"] = {"execution_mode": "force"}
            log.info("notebooks: %s has no current executed copy in %s; myst-nb executes it", source.name, EXECUTED)
        else:
            log.info("notebooks: %s rendered from its executed copy in %s", source.name, EXECUTED)
        text = json.dumps(book, ensure_ascii=False, indent=1) + "\n"
        page = STAGED / source.name
        if not page.is_file() or page.read_text(encoding="utf-8") != text:
            write_text(page, text)


# --- maths -----------------------------------------------------------------------------------


def _inline_math(self, node) -> None:  # noqa: ANN001
    """HTML visitor of an inline math node: its MathML."""
    self.body.append(latex_to_mathml(node.astext(), display="inline"))
    raise nodes.SkipNode


def _display_math(self, node) -> None:  # noqa: ANN001
    """HTML visitor of a display math node: its MathML, centred as Sphinx centres its maths."""
    self.body.append(f'<div class="math">{latex_to_mathml(node["latex"], display="block")}</div>')
    raise nodes.SkipNode


# Sphinx 9.0's viewcode lists on _modules/index.html every module it followed a name into, the
# ones without Python source too (pinocchio's compiled module, reached from the type of
# Robot.model), and links each to a page it never writes. Follow no name out of scara_pin.
def _stay_in_scara_pin(app, modname: str, attribute: str) -> str | None:  # noqa: ANN001
    """viewcode-follow-imported: the defining module, if it is scara_pin's; else ``modname``."""
    followed = viewcode._get_full_modname(modname, attribute)
    return followed if followed and followed.split(".")[0] == "scara_pin" else modname


def setup(app):  # noqa: ANN001, ANN201
    """Stage the notebooks; MathML; viewcode inside scara_pin; the docstring hooks (around 500)."""
    app.connect("builder-inited", _stage_notebooks)
    app.connect("viewcode-follow-imported", _stay_in_scara_pin)
    app.add_html_math_renderer("mathml", (_inline_math, None), (_display_math, None))
    app.connect("autodoc-process-docstring", _keep_attribute_docstring, priority=400)
    app.connect("autodoc-process-docstring", _plain_text_maths, priority=600)
    app.connect("missing-reference", _resolve_reexport)
