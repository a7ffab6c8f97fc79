"""The notebooks in a real browser: JupyterLab driven by headless Chromium (``@pytest.mark.browser``).

One JupyterLab (on a free local port, with a token, configured as ``make lab`` configures it:
the lectures' helpers on the path, the trame view through jupyter-server-proxy) and one
Chromium (Debian's ``/usr/bin/chromium``, driven by Playwright; no browser is downloaded)
serve all the tests of the session. Each test opens a notebook, runs all its cells from
the Run menu and checks screenshots of the page:

- the viewer notebook: the 3D view is not blank and shows the ray colours, "next step"
  adds ray segments to it, and the HTML panel shows the selected ray's numbers;
- lecture 1: its figures appear in the page.

The screenshots are kept in ``out/browser-tests/`` (or ``$RTREF_BROWSER_ARTEFACTS``), which
the session prints. Without Chromium (no root to install it) or Playwright the tests skip
with a one-line reason; under ``CI=true`` that is a failure.
"""

import io
import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from test_notebooks import LECTURES, ROOT, _ray_pixels, make_notebooks

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]   # one JupyterLab and one Chromium, on one worker

CHROMIUM = Path(os.environ.get("RTREF_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", "--disable-quic"]
ARTEFACTS = Path(os.environ.get("RTREF_BROWSER_ARTEFACTS", ROOT / "out" / "browser-tests"))


def _unavailable(reason: str):
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"{reason} (CI=true: the browser tests must run; see the README's set-up)")
    pytest.skip(reason)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Lab:
    """A running JupyterLab and a Chromium, shared by the session's tests."""

    def __init__(self, root: Path, port: int, token: str, browser):
        self.root, self.port, self.token, self.browser = root, port, token, browser
        self.base = f"http://127.0.0.1:{port}"

    def api(self, path: str, method: str = "GET"):
        req = urllib.request.Request(f"{self.base}/api/{path}", method=method,
                                     headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(req, timeout=10) as r:
            body = r.read()
        return json.loads(body) if body else None

    def sessions(self, name: str) -> list:
        return [s for s in self.api("sessions") if s["path"].endswith(name)]

    def open_and_run_all(self, name: str, timeout: float = 120):
        """Open notebook ``name`` in a new page, wait for one stable idle kernel, run all cells."""
        page = self.browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(f"{self.base}/lab/tree/{name}?reset&token={self.token}")
        page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=timeout * 1000)
        self._wait_for_stable_kernel(name, timeout)
        page.click(".lm-MenuBar-itemLabel:text-is('Run')")
        page.click("li[data-command='runmenu:run-all']")
        return page

    def _wait_for_stable_kernel(self, name: str, timeout: float) -> None:
        end, stable_since = time.monotonic() + timeout, None
        while time.monotonic() < end:
            sessions = self.sessions(name)
            ok = len(sessions) == 1 and sessions[0]["kernel"]["execution_state"] == "idle"
            if ok and stable_since is None:
                stable_since = time.monotonic()
            elif not ok:
                stable_since = None
            if stable_since is not None and time.monotonic() - stable_since > 1.5:
                return
            time.sleep(0.3)
        raise AssertionError(f"no stable idle kernel for {name} after {timeout} s: {self.sessions(name)}")

    def close_session(self, name: str) -> None:
        for s in self.sessions(name):
            self.api(f"sessions/{s['id']}", method="DELETE")


def _print_outside_capture(config, text: str) -> None:
    capture = config.pluginmanager.getplugin("capturemanager")
    with capture.global_and_fixture_disabled():
        print(text, flush=True)


@pytest.fixture(scope="session")
def lab(tmp_path_factory, pytestconfig):
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        _unavailable(f"no Chromium at {CHROMIUM} (as root: apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
        import jupyterlab  # noqa: F401
    except ImportError as exc:
        _unavailable(f"the notebook extra is not installed ({exc.name}): pip install '.[notebook]'")
    started = time.monotonic()
    work = tmp_path_factory.mktemp("lab")
    root, out, empty = work / "notebooks", work / "figures", work / "no-vtk-wasm"
    empty.mkdir()
    for source in (LECTURES / "01_recursive_ray_tracing.py", LECTURES / "viewer.py"):
        make_notebooks.write_notebook(source, root)
    settings = work / "lab-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True)
    (settings / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}')
    port, token = _free_port(), secrets.token_hex(16)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(LECTURES), os.environ.get("PYTHONPATH", "")]),
           "RTREF_QUICK": "1", "RTREF_LECTURE_OUT": str(out),
           "PYVISTA_TRAME_SERVER_PROXY_PREFIX": "/proxy/", "VTK_WASM_DIR_OVERRIDE": str(empty),
           "VTK_DEFAULT_OPENGL_WINDOW": "vtkEGLRenderWindow",
           "JUPYTER_RUNTIME_DIR": str(work / "runtime"), "TMPDIR": str(work),
           "JUPYTERLAB_SETTINGS_DIR": str(work / "lab-settings")}
    log = open(work / "jupyterlab.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
         f"--port={port}", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
         "--LabApp.news_url=None", "--ServerApp.disable_check_xsrf=False"],
        env=env, stdout=log, stderr=subprocess.STDOUT)
    pw = browser = None
    try:
        probe = Lab(root, port, token, None)
        for _ in range(240):
            try:
                probe.api("status")
                break
            except OSError:
                if server.poll() is not None:
                    raise AssertionError(f"JupyterLab exited: {(work / 'jupyterlab.log').read_text()[-2000:]}")
                time.sleep(0.25)
        lab_seconds = time.monotonic() - started
        pw = sync_playwright().start()
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        ARTEFACTS.mkdir(parents=True, exist_ok=True)
        _print_outside_capture(pytestconfig, f"\nbrowser tests: JupyterLab up in {lab_seconds:.1f} s, "
                                             f"Chromium in {time.monotonic() - started - lab_seconds:.1f} s; "
                                             f"screenshots in {ARTEFACTS}")
        yield Lab(root, port, token, browser)
    finally:
        if browser is not None:
            browser.close()
        if pw is not None:
            pw.stop()
        server.terminate()
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
        log.close()


def _png(data: bytes) -> np.ndarray:
    import imageio.v3 as iio
    return iio.imread(io.BytesIO(data), extension=".png")


def _poll(shoot, ok, timeout: float, what: str):
    """Take screenshots with ``shoot()`` until ``ok(image)``; returns the last image."""
    end = time.monotonic() + timeout
    while True:
        img = _png(shoot())
        if ok(img):
            return img
        if time.monotonic() > end:
            raise AssertionError(f"{what} after {timeout} s (last screenshot in {ARTEFACTS})")
        time.sleep(0.5)


def _a_point_on_ray(kind: str, step: int) -> tuple[float, float]:
    """Where the viewer notebook's 640 x 480 view draws the first ray of ``kind`` at ``step``:
    the point of it farthest from every other ray drawn (display pixels, origin lower left)."""
    import rtref
    from rtref.viewer.picking import project

    v = rtref.view(ROOT / "scenes" / "whitted.toml", pixel=(80, 60), step=step, size=(160, 120),
                   backend="static")
    try:
        renderer = v.plotter.renderer
        width, height = renderer.GetSize()
        m = renderer.GetActiveCamera().GetCompositeProjectionTransformMatrix(width / height, -1, 1)
        world_to_clip = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
        starts, ends, nodes = v.viewer.rays.rays_shown()
        k = next(i for i, n in enumerate(nodes) if v.tree.nodes[n].kind == kind)
        t = np.linspace(0.05, 0.95, 50)[:, None]
        xy, _ = project(starts[k] + t * (ends[k] - starts[k]), world_to_clip, (width, height))
        inside = (xy > 20).all(axis=1) & (xy < (width - 20, height - 20)).all(axis=1)
        others = [i for i in range(len(nodes)) if i != k]
        a, _ = project(starts[others], world_to_clip, (width, height))
        b, _ = project(ends[others], world_to_clip, (width, height))
        def clearance(q):
            ab = b - a
            u = np.clip(((q - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0, 1)
            return np.linalg.norm(a + u[:, None] * ab - q, axis=1).min()
        best = max(np.flatnonzero(inside), key=lambda i: clearance(xy[i]))
        return tuple(xy[best])
    finally:
        v.close()


def test_the_viewer_notebook_steps_through_the_glass_pixel_in_the_browser(lab, pytestconfig):
    from rtref.viewer.ray_layers import STYLES

    t0 = time.monotonic()
    eye, shadow = STYLES["eye"].color, STYLES["shadow:lit"].color
    reflection, transmission = STYLES["reflection"].color, STYLES["transmission"].color
    page = lab.open_and_run_all("viewer.ipynb")
    try:
        next_button = page.locator(".rtref-next button, button.rtref-next").first
        next_button.wait_for(timeout=180_000)
        page.wait_for_function("() => [...document.querySelectorAll('.rtref-panel')]"
                               ".some(p => p.textContent.includes('step 0 of'))", timeout=180_000)
        t_controls = time.monotonic()
        view = page.locator(".jp-OutputArea-output iframe").first
        view.wait_for(timeout=60_000)
        assert "/proxy/" in (view.get_attribute("src") or ""), "the view should come through the server proxy"
        view.scroll_into_view_if_needed()
        inside = view.content_frame
        inside.locator("canvas, img").first.wait_for(timeout=60_000)
        assert inside.locator(".v-card").count() == 0, "trame's menu covers the top of the view"
        before = _poll(view.screenshot, lambda img: _ray_pixels(img, eye) > 30, 90,
                       "the 3D view does not show the cyan eye ray")
        (ARTEFACTS / "viewer_step0.png").write_bytes(view.screenshot())
        assert before[..., :3].std() > 10, "the 3D view is blank"
        new = (shadow, reflection, transmission)
        counts0 = [_ray_pixels(before, c) for c in new]
        t_view = time.monotonic()
        next_button.click()
        after = _poll(view.screenshot,
                      lambda img: sum(_ray_pixels(img, c) for c in new) > sum(counts0) + 150, 60,
                      "next step did not add the shadow, reflection and transmission rays")
        (ARTEFACTS / "viewer_step1.png").write_bytes(view.screenshot())
        assert _ray_pixels(after, transmission) > counts0[2] + 30
        t_step = time.monotonic()
        _print_outside_capture(pytestconfig, f"\nviewer notebook: open and run all until the controls "
                                             f"{t_controls - t0:.1f} s, the 3D view {t_view - t_controls:.1f} s, "
                                             f"next step to the new frame {t_step - t_view:.1f} s")
        panel = page.locator(".rtref-panel").first
        page.wait_for_function("() => [...document.querySelectorAll('.rtref-panel')]"
                               ".some(p => p.textContent.includes('step 1 of'))", timeout=30_000)
        text = panel.inner_text()
        assert "pixel (80, 60)" in text and "direction D" in text and "contribution" in text
        assert "origin O" in text and "distance t" in text
        # step 1 selects the ray that brings the most light: the refraction into the glass,
        # not the shadow ray whose light is counted in the eye ray's contribution
        assert "2: transmission" in text and "shadow" not in text.split("parent")[0]
        assert "<rtref viewer" not in page.locator(".jp-OutputArea").first.inner_text()
        # a click on the reflected ray in the 3D view selects it
        x, y = _a_point_on_ray("reflection", step=1)
        box = inside.locator("canvas, img").first.bounding_box()
        page.mouse.click(box["x"] + x * box["width"] / 640, box["y"] + (480 - y) * box["height"] / 480)
        page.wait_for_function("() => [...document.querySelectorAll('.rtref-panel')]"
                               ".some(p => p.textContent.includes(': reflection'))", timeout=30_000)
        page.screenshot(path=str(ARTEFACTS / "viewer_page.png"), full_page=False)
        widget = page.locator(".rtref-viewer").first
        widget.scroll_into_view_if_needed()
        widget.screenshot(path=str(ARTEFACTS / "viewer_widget.png"))
    finally:
        page.screenshot(path=str(ARTEFACTS / "viewer_page_last.png"))
        page.close()
        lab.close_session("viewer.ipynb")


def test_a_lecture_notebook_shows_its_figures_in_the_browser(lab, pytestconfig):
    t0 = time.monotonic()
    page = lab.open_and_run_all("01_recursive_ray_tracing.ipynb")
    t_open = time.monotonic()
    try:
        page.wait_for_function("() => document.body.innerText.includes('[4 figures in')",
                               timeout=240_000)
        images = page.locator(".jp-RenderedImage img")
        page.wait_for_function("() => [...document.querySelectorAll('.jp-RenderedImage img')]"
                               ".filter(i => i.complete && i.naturalWidth > 100).length >= 4",
                               timeout=30_000)
        assert images.count() >= 4
        _print_outside_capture(pytestconfig, f"\nlecture 1: open {t_open - t0:.1f} s, run all until its "
                                             f"figures show {time.monotonic() - t_open:.1f} s")
        shot = _png(images.nth(images.count() - 1).screenshot())
        assert shot[..., :3].std() > 10, "the last figure is blank"
        assert page.locator(".rtref-next").count() >= 1, "lecture 1 should show the ray-tree viewer"
        page.screenshot(path=str(ARTEFACTS / "lecture01_page.png"))
        images.nth(images.count() - 1).screenshot(path=str(ARTEFACTS / "lecture01_last_figure.png"))
    finally:
        page.close()
        lab.close_session("01_recursive_ray_tracing.ipynb")
