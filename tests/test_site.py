"""The documentation site, opened in headless Chromium as a reader would open it (issue 26, item 3).

The module builds the site once (``docs/``, Sphinx with warnings as errors, as ``make docs``
does) into pytest's temporary directory, serves it from 127.0.0.1 on a free port (the search
page fetches the pages it summarises, which a browser refuses for ``file://``), and checks:

1. every page (the guide, the notebooks, the API reference and its highlighted sources, the
   indices): it loads with no error in the browser's console, every ``<img>`` is decoded with a
   nonzero size, and every link to a page or an anchor of the site resolves (the page exists,
   the anchor is an id on it; a link to a file, such as a page's source, names one that exists);
2. the meshcat scene of notebook 04: it is inside the page (an iframe's ``srcdoc``, so the site
   works offline) and it draws the robot: pixels differ from the scene without the robot around
   the screen projection of every geometry;
3. the search page finds the guide's and the API's pages on terminal sliding.

The notebooks are rendered from ``make test``'s executed copies in ``build/notebooks/``
(``tests/test_notebooks.py``; ``docs/conf.py`` executes a notebook without a current copy), so
``tests/conftest.py`` runs this module after the notebooks, on the same worker.
"""

from __future__ import annotations

import functools
import http.server
import subprocess
import sys
import threading
import time
import urllib.parse
from pathlib import Path

import chromium
import numpy as np
import pytest
from chromium import NODES_READY_JS, SCENE_JS, console_errors, flush_logs, screenshot, set_visible, wait_for

from scara_pin.viz import viewer as vis

pytestmark = pytest.mark.browser

BUILD_TIMEOUT = 600.0  # [s]: a build that executes the six notebooks itself takes ~4 min here

# After the load event: wait for every image to be decoded, then report the images, the links
# (resolved by the browser) and the anchors of the page.
PAGE_JS = """
const done = arguments[arguments.length - 1];
const images = Array.from(document.images);
Promise.all(images.map((img) => img.decode().catch(() => null))).then(() => done({
  images: images.map((img) => [img.getAttribute("src"), img.naturalWidth, img.naturalHeight]),
  links: Array.from(document.querySelectorAll("a[href]"), (a) => a.href),
  ids: Array.from(document.querySelectorAll("[id], a[name]"), (e) => e.id || e.getAttribute("name")),
}));
"""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    """The standard library's file server, without a log line a request on stderr."""

    def log_message(self, format: str, *args: object) -> None:  # noqa: A002 (the base class's name)
        pass


@pytest.fixture(scope="module")
def site(repo, tmp_path_factory) -> Path:
    """The site, built as ``make docs`` builds it (warnings are errors), in a temporary directory."""
    out = tmp_path_factory.mktemp("site") / "html"
    start = time.perf_counter()
    build = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "docs", str(out)],
        cwd=repo,
        capture_output=True,
        text=True,
        timeout=BUILD_TIMEOUT,
    )
    assert build.returncode == 0, f"the site's build failed:\n{build.stderr[-4000:]}"
    (out.parent / "build-time.txt").write_text(f"{time.perf_counter() - start:.1f} s\n")
    return out


@pytest.fixture(scope="module")
def base_url(site):
    """The site served from 127.0.0.1 on a free port, for the module; always shut down."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_QuietHandler, directory=site))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_port}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium for the module (tests/chromium.py); always quit."""
    with chromium.session() as driver:
        yield driver


@pytest.fixture(scope="module")
def pages(site, base_url, browser) -> dict[str, dict]:
    """Every page of the site, opened in turn: ``{path: {"errors", "images", "links", "ids"}}``."""
    found = {}
    flush_logs(browser)
    for page in sorted(site.rglob("*.html")):
        path = page.relative_to(site).as_posix()
        browser.get(base_url + path)  # returns after the load event
        found[path] = browser.execute_async_script(PAGE_JS)
        found[path]["errors"] = console_errors(browser)
    return found


def test_the_site_has_the_guide_the_notebooks_and_the_api(pages):
    guide = {"model", "regressor", "controllers", "laws", "sampling", "real_plant", "robustness"}
    assert {f"{name}.html" for name in guide} <= set(pages)
    assert len([p for p in pages if p.startswith("notebooks/")]) == 6
    assert "api/_generated/scara_pin.control.terminal_sliding.html" in pages
    assert {"index.html", "search.html", "genindex.html", "py-modindex.html"} <= set(pages)


def test_every_page_loads_without_a_console_error(pages):
    assert {path: found["errors"] for path, found in pages.items() if found["errors"]} == {}


def test_every_image_is_decoded(pages):
    images = [(path, *image) for path, found in pages.items() for image in found["images"]]
    assert len({src for _, src, *_ in images if "_images/" in src}) >= 10  # the notebooks' figures
    assert [image for image in images if image[2] == 0 or image[3] == 0] == []


def test_every_internal_link_resolves(site, base_url, pages):
    broken = []
    for path, found in pages.items():
        for href in found["links"]:
            if not href.startswith(base_url):
                continue  # another site (Pinocchio's), not checked offline
            url = urllib.parse.urlsplit(href)
            target = urllib.parse.unquote(url.path.removeprefix(urllib.parse.urlsplit(base_url).path))
            target = target + "index.html" if target.endswith("/") or not target else target
            anchor = urllib.parse.unquote(url.fragment)
            if not (site / target).is_file():
                broken.append((path, href, "no such file"))
            elif anchor and target.endswith(".html") and anchor not in pages[target]["ids"]:
                broken.append((path, href, "no such anchor"))
    assert broken == []


def test_the_notebook_page_draws_the_robot_offline(scara, site, base_url, browser, tmp_path):
    from selenium.webdriver.common.by import By

    page = (site / "notebooks" / "04_meshcat.html").read_text(encoding="utf-8")
    assert page.count("<iframe srcdoc=") == 1, "the scene is not inside the page"
    nodes = list(vis.RobotViewer(scara).node_paths)
    flush_logs(browser)
    browser.get(base_url + "notebooks/04_meshcat.html")
    frame = browser.find_element(By.CSS_SELECTOR, "iframe[srcdoc]")
    left, top = browser.execute_script(
        "const f = arguments[0]; f.scrollIntoView({block: 'center', behavior: 'instant'});"
        "const r = f.getBoundingClientRect(); return [r.left + f.clientLeft, r.top + f.clientTop];",
        frame,
    )
    browser.switch_to.frame(frame)  # slow with a 1.3 MB srcdoc: once, and screenshots from inside
    try:
        wait_for(browser, "return window.scaraPin !== undefined && window.scaraPin.ready === true;")
        wait_for(browser, NODES_READY_JS, nodes)
        browser.execute_async_script(  # a still frame: the animation paused at 1 s
            "const done = arguments[0]; viewer.animator.pause(); viewer.animator.seek(1.0);"
            "requestAnimationFrame(() => requestAnimationFrame(() => done(true)));"
        )
        scene = browser.execute_script(SCENE_JS, scara.name, nodes)
        shown = screenshot(browser, tmp_path / "robot.png")  # the top-level viewport, the frame in it
        set_visible(browser, f"/meshcat/{scara.name}", False)
        bare = screenshot(browser, tmp_path / "without-robot.png")
    finally:
        browser.switch_to.default_content()
    assert "SwiftShader" in scene["webgl"], scene["webgl"]  # WebGL works, in software
    changed = np.abs(shown - bare).max(axis=2) > 24
    height, width = changed.shape
    ratio = scene["ratio"]
    _, _, canvas_width, canvas_height = scene["canvas"]
    assert canvas_width >= 400 and canvas_height >= 300, scene["canvas"]
    for path in nodes:
        node = scene["nodes"][path]
        x, y = round((left + node["x"]) * ratio), round((top + node["y"]) * ratio)
        inside = left * ratio + 3 <= x < (left + canvas_width) * ratio - 3 and 3 <= y < height - 3
        assert inside and top * ratio + 3 <= y < (top + canvas_height) * ratio - 3, f"{path} is out of frame"
        patch = changed[y - 3 : y + 4, x - 3 : x + 4]
        assert patch.mean() >= 0.5, f"{path}: no robot drawn at ({x}, {y}); {patch.mean():.0%} of pixels changed"
    assert console_errors(browser) == []


def test_search_finds_terminal_sliding(base_url, browser):
    flush_logs(browser)
    browser.get(base_url + "search.html?q=terminal+sliding")
    wait_for(browser, "const s = document.querySelector('.search-summary'); return s && s.innerText.length > 0;")
    summary = browser.execute_script("return document.querySelector('.search-summary').innerText;")
    assert summary.startswith("Search finished"), summary
    found = browser.execute_script(
        "return Array.from(document.querySelectorAll('#search-results ul.search li a'), (a) => a.href);"
    )
    pages = {urllib.parse.urlsplit(href).path.removeprefix("/") for href in found}
    assert "controllers.html" in pages, found  # the guide: "Terminal sliding control"
    assert "api/_generated/scara_pin.control.terminal_sliding.html" in pages, found
    assert console_errors(browser) == []
