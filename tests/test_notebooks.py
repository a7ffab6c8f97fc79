"""rtref in a notebook: renders that show themselves, the notebook viewer, the lectures as notebooks.

- ``RenderResult`` shows its sRGB image (``_repr_png_``) and a caption (``_repr_html_``);
- the notebook viewer (static back end, no front end needed) steps, traces, writes
  screenshots and fills its HTML numbers panel;
- every lecture ``lectures/NN_*.py`` and ``lectures/viewer.py``, made into a notebook with
  jupytext, runs top to bottom in quick mode in a real Jupyter kernel (nbclient,
  ``@pytest.mark.notebook``) and shows its figures inline.

The browser tests are in ``tests/test_notebooks_browser.py``.
"""

import base64
import importlib.util
import io
import os
import re
from pathlib import Path

import numpy as np
import pytest

import rtref

ROOT = Path(__file__).resolve().parent.parent
LECTURES = ROOT / "lectures"
SCENE = ROOT / "scenes" / "whitted.toml"
GLASS_PIXEL = (80, 60)         # at 160 x 120, its eye ray hits the glass sphere


def _load(name):
    spec = importlib.util.spec_from_file_location(f"lectures_{name}", LECTURES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_notebooks = _load("make_notebooks")
common = _load("_common")


def _png(data: bytes) -> np.ndarray:
    import imageio.v3 as iio
    return iio.imread(io.BytesIO(data), extension=".png")


def _ray_pixels(img, color, tol=40) -> int:
    """How many pixels of ``img`` are within ``tol`` (per channel) of ``color`` (0..1 RGB)."""
    target = np.round(255 * np.asarray(color)).astype(int)
    return int(np.all(np.abs(img[..., :3].astype(int) - target) <= tol, axis=-1).sum())


# -- renders show themselves -----------------------------------------------------

@pytest.fixture(scope="module")
def small_render():
    return rtref.render(SCENE, width=32, height=24)


def test_a_render_shows_itself_as_its_srgb_image(small_render):
    from rtref.film import encode_srgb

    shown = _png(small_render._repr_png_())
    assert shown.shape == (24, 32, 3)
    np.testing.assert_array_equal(shown, encode_srgb(small_render.image))


def test_a_render_s_html_caption_says_size_spp_seconds_and_rays(small_render):
    text = small_render._repr_html_()
    caption = re.search(r"<figcaption[^>]*>(.*)</figcaption>", text).group(1)
    rays = small_render.stats["rays"]
    assert caption.startswith("32 x 24 · 1 spp (center) · ")
    assert re.search(r" · [0-9.e-]+ s · ", caption)
    assert f"eye {rays['eye']:,}" in caption and f"shadow {rays['shadow']:,}" in caption
    png = re.search(r'src="data:image/png;base64,([^"]+)"', text).group(1)
    np.testing.assert_array_equal(_png(base64.b64decode(png)), _png(small_render._repr_png_()))


def test_progress_bars_are_off_without_a_terminal_or_a_notebook(monkeypatch):
    from rtref.display import in_notebook, progress_bar

    monkeypatch.setattr("sys.stderr", io.StringIO())
    assert not in_notebook()
    assert progress_bar(3, "render", "tile") is None


# -- the notebook viewer, static -------------------------------------------------

@pytest.fixture(scope="module")
def viewer():
    pytest.importorskip("pyvista")
    pytest.importorskip("ipywidgets")
    v = rtref.view(SCENE, pixel=GLASS_PIXEL, step=0, backend="static", window=(320, 240))
    yield v
    v.close()


def test_rtref_view_returns_a_viewer_of_the_glass_pixel(viewer):
    from rtref.viewer.notebook import NotebookViewer

    assert isinstance(viewer, NotebookViewer) and viewer.backend == "static"
    glass = next(i for i, o in enumerate(viewer.viewer.scene.objects) if o.material == "glass")
    assert (viewer.tree.x, viewer.tree.y) == GLASS_PIXEL
    assert viewer.tree.nodes[0].object_index == glass
    assert viewer.viewer.scene.render.width == 160 and viewer.viewer.scene.render.height == 120


def test_steps_reveal_more_rays_and_the_controls_follow(viewer):
    viewer.set_mode("level")
    assert viewer.set_step(0) == 0 and viewer.state.visible().sum() == 1
    assert viewer._prev.disabled and not viewer._next.disabled
    frame0 = _png(viewer._view.value)
    assert viewer.next_step() == 1
    assert viewer.state.visible().sum() > 1 and viewer._slider.value == 1
    frame1 = _png(viewer._view.value)
    from rtref.viewer.ray_layers import STYLES
    transmission = STYLES["transmission"].color
    assert _ray_pixels(frame1, transmission) > _ray_pixels(frame0, transmission) + 20
    assert viewer.prev_step() == 0 and viewer.prev_step() == 0
    viewer._slider.value = 2                       # the slider drives the viewer
    assert viewer.step == 2
    viewer.set_step(10 ** 6)
    assert viewer.step == viewer.n_steps - 1 and viewer._next.disabled


def test_the_mode_control_and_set_mode_agree(viewer):
    viewer.set_mode("node")
    assert viewer._modes.value == "node" and viewer.n_steps == len(viewer.tree.nodes)
    viewer._modes.value = "level"
    assert viewer.mode == "level" and viewer.n_steps < len(viewer.tree.nodes)


def test_the_numbers_panel_shows_the_selected_ray(viewer):
    from rtref.viewer.panel import fmt_vec

    viewer.set_mode("node")
    t_ray = next(n for n in viewer.tree.nodes if n.kind == "transmission")
    viewer.set_step(int(viewer.state.plan.step_of_node[t_ray.index]))
    panel = viewer._panel.value
    assert panel == viewer.panel_html
    assert f"{t_ray.index}: transmission" in panel
    assert fmt_vec(t_ray.direction) in panel and fmt_vec(t_ray.origin) in panel
    hit = viewer.tree.nodes[t_ray.parent]
    theta_t = np.degrees(np.arccos(abs(np.dot(t_ray.direction, hit.normal))))
    assert f"{theta_t:.4f} deg from N" in panel
    viewer.set_mode("level")


def test_the_table_shows_the_step_s_ray_that_brings_the_most_light_and_the_menu_picks_another(viewer):
    viewer.set_mode("level")
    viewer.set_step(0)
    assert "<code>0: eye</code>" in viewer._panel.value
    viewer.set_step(1)
    at = viewer.state.plan.nodes_at(1).tolist()
    shadow = next(i for i in at if viewer.tree.nodes[i].kind == "shadow")
    into_glass = next(i for i in at if viewer.tree.nodes[i].kind == "transmission")
    assert f"<code>{into_glass}: transmission</code>" in viewer._panel.value   # not the shadow ray
    assert viewer._ray.value == into_glass
    assert [i for _, i in viewer._ray.options] == np.flatnonzero(viewer.state.visible()).tolist()
    viewer._ray.value = shadow                          # the menu, as a click on the ray would
    assert viewer.state.current == shadow and f"<code>{shadow}: shadow (lit)</code>" in viewer._panel.value
    assert "its light is in ray 0&#x27;s" in viewer._panel.value


def test_pick_pixel_traces_another_pixel_and_the_boxes_follow(viewer):
    tree = viewer.pick_pixel(10, 100)
    assert (tree.x, tree.y) == (10, 100) and (viewer._x.value, viewer._y.value) == (10, 100)
    assert viewer.step == viewer.n_steps - 1
    viewer._x.value, viewer._y.value = GLASS_PIXEL
    viewer._trace.click()
    assert (viewer.tree.x, viewer.tree.y) == GLASS_PIXEL
    with pytest.raises(ValueError, match=r"pixel: expected 0 <= x < 160 and 0 <= y < 120, got \(160, 0\)"):
        viewer.pick_pixel(160, 0)


def test_the_view_control_moves_the_camera_and_rays_frames_the_tree(viewer):
    from rtref.viewer.picking import project
    from rtref.viewer.views import tree_points

    v = viewer.viewer
    viewer._look.value = "camera"
    np.testing.assert_allclose(viewer.plotter.camera.position, v.image_plane.eye)
    for pixel in (GLASS_PIXEL, (80, 110)):           # the glass sphere; the floor
        viewer.pick_pixel(*pixel)
        viewer.look("rays")
        assert viewer._look.value == "rays"
        renderer = viewer.plotter.renderer
        width, height = renderer.GetSize()
        m = renderer.GetActiveCamera().GetCompositeProjectionTransformMatrix(width / height, -1, 1)
        world_to_clip = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
        points = tree_points(v.tree, v.scene, v.lengths, v.extent)
        xy, in_front = project(points, world_to_clip, (width, height))
        assert in_front.all() and (xy >= 0).all() and (xy <= (width, height)).all(), pixel
        spread = np.ptp(xy, axis=0) / (width, height)
        assert spread.max() > 0.75, pixel                   # framed close, not a dot in the middle
    assert np.linalg.norm(np.subtract(viewer.plotter.camera.position, v.image_plane.eye)) > 0.5
    viewer.pick_pixel(*GLASS_PIXEL)
    with pytest.raises(ValueError, match=r"view: expected one of \('rays', 'overview', 'camera'\), got 'top'"):
        viewer.look("top")


def test_screenshot_writes_the_view_with_the_ray_colours(viewer, tmp_path):
    from rtref.viewer.ray_layers import STYLES

    path = viewer.screenshot(tmp_path / "tree.png", step=viewer.n_steps - 1)
    img = _png(Path(path).read_bytes())
    assert img.shape[:2] == (240, 320)
    for kind in ("eye", "reflection", "transmission"):
        assert _ray_pixels(img, STYLES[kind].color) > 20, kind


def test_the_output_carries_a_png_for_front_ends_without_widgets(viewer):
    bundle = viewer._repr_mimebundle_()
    assert {"application/vnd.jupyter.widget-view+json", "image/png"} <= set(bundle)
    assert _png(bundle["image/png"]).shape[:2] == (240, 320)
    assert "rtref viewer" not in bundle.get("text/plain", "")


def test_a_cell_ending_in_the_viewer_shows_it_once_and_no_text_beside_it(tmp_path):
    """In a real IPython shell: ``rtref.view(...)`` as a cell's last line displays the viewer
    (``view`` shows it) and adds no ``<rtref viewer: ...>`` text; ``v`` in a later cell shows it again."""
    pytest.importorskip("pyvista")
    pytest.importorskip("ipywidgets")
    from IPython.core.interactiveshell import InteractiveShell

    shell = InteractiveShell.instance()
    shown = []
    publisher = shell.display_pub
    publish = publisher.publish
    publisher.publish = lambda data, *a, **k: shown.append(("display", data))
    hook = shell.displayhook
    write = hook.write_format_data
    hook.write_format_data = lambda data, *a, **k: shown.append(("result", data))
    from unittest import mock
    try:
        with mock.patch("rtref.display.in_notebook", return_value=True):
            shell.run_cell(f"import rtref\nrtref.view({str(SCENE)!r}, pixel=(3, 2), size=(8, 6), "
                           f"backend='static', window=(64, 48))", store_history=True)
            first = list(shown)
            shown.clear()
            # the cell's value from the output cache: ``_`` is left alone where ``builtins._``
            # exists, as it does after a doctest ran in this process
            shell.run_cell("v = Out[max(Out)]\nv", store_history=True)
    finally:
        publisher.publish, hook.write_format_data = publish, write
        shell.run_cell("if Out: Out[max(Out)].close()")
        InteractiveShell.clear_instance()
    assert [kind for kind, _ in first] == ["display"]
    assert "application/vnd.jupyter.widget-view+json" in first[0][1]
    assert not any("rtref viewer" in str(data.get("text/plain", "")) for _, data in first)
    assert [kind for kind, _ in shown] == ["display"]          # a later cell shows it again


def test_the_server_view_has_no_menu_and_a_step_renders_once_and_sends_its_frame_when_encoded(monkeypatch):
    """The trame view, faked at its edges: ``Plotter.show`` returns a widget whose viewer counts
    the frames asked for, and an image delivery whose frame is ready at the third look."""
    import time
    from types import SimpleNamespace

    pv = pytest.importorskip("pyvista")
    w = pytest.importorskip("ipywidgets")
    from rtref.viewer import notebook

    class Delivery:            # trame's image delivery: a frame is being encoded until the 3rd look
        tracking_views = {"1": {}}
        last_stale_time = {"1": 0}
        looks = 0

        def push_render(self, view_id):
            self.looks += 1
            if self.looks >= 3:
                self.last_stale_time[view_id] = 0          # encoded and sent

    delivery, shown = Delivery(), {}

    class TrameViewer:
        server = SimpleNamespace(protocol=SimpleNamespace(getLinkProtocols=lambda: [delivery]))
        frames = 0

        def update(self):      # trame renders the window and starts encoding
            self.frames += 1
            delivery.last_stale_time["1"] = time.time()
            delivery.looks = 0

    def show(plotter, **kwargs):
        shown.update(kwargs)
        view = w.HTML()
        view.viewer = TrameViewer()
        return view

    monkeypatch.setattr(pv.Plotter, "show", show)
    monkeypatch.setattr(notebook, "_has_trame", lambda: True)
    scene = rtref.load_scene(SCENE)
    from dataclasses import replace
    scene = replace(scene, render=replace(scene.render, width=16, height=12))
    nv = notebook.NotebookViewer(scene, pixel=(8, 6), step=0, backend="server", window=(64, 48))
    try:
        assert shown["jupyter_backend"] == "server" and shown["jupyter_kwargs"] == {"add_menu": False}
        renders = []
        monkeypatch.setattr(nv.plotter, "render", lambda: renders.append(1))
        trame = nv._view.viewer
        frames, t0 = trame.frames, time.perf_counter()
        nv.next_step()
        elapsed = time.perf_counter() - t0
        assert trame.frames == frames + 1 and renders == []         # one render, trame's own
        assert delivery.looks == 3 and delivery.last_stale_time["1"] == 0
        assert elapsed < notebook.FRAME_WAIT                        # not trame's half-second wait
    finally:
        nv.close()
    frames = trame.frames
    nv.viewer.render()                                              # nothing is sent after close
    assert trame.frames == frames and nv._view.value == ""


def test_bad_backend_and_size_are_one_line_errors():
    from rtref.viewer.notebook import choose_backend

    with pytest.raises(ValueError, match=r"backend: expected one of \('server', 'static'\), got 'vtkjs'"):
        choose_backend("vtkjs")
    with pytest.raises(ValueError, match=r"size: expected \(width, height\) in pixels, got 'big'"):
        rtref.view(SCENE, size="big", backend="static")


# -- the lectures as notebooks, in a real kernel ---------------------------------

NOTEBOOK_SOURCES = make_notebooks.sources()


def test_every_lecture_becomes_a_notebook(tmp_path):
    lectures = sorted(LECTURES.glob("[0-9][0-9]_*.py"))
    assert NOTEBOOK_SOURCES[:-1] == lectures and NOTEBOOK_SOURCES[-1].name == "viewer.py"
    paths = make_notebooks.write_notebooks(tmp_path)
    assert [p.name for p in paths] == [f"{s.stem}.ipynb" for s in NOTEBOOK_SOURCES]
    import nbformat
    nb = nbformat.read(paths[0], as_version=4)
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("# Lecture 1:")
    assert any(c.cell_type == "code" and "rtref.view(" in c.source for c in nb.cells)


def notebook_env(out: Path) -> dict:
    """The kernel's environment: quick mode, figures into ``out``, the lectures' helpers on the path."""
    return {**os.environ, "RTREF_QUICK": "1", "RTREF_LECTURE_OUT": str(out),
            "PYTHONPATH": os.pathsep.join([str(LECTURES), os.environ.get("PYTHONPATH", "")]),
            "MPLBACKEND": "module://matplotlib_inline.backend_inline"}


KERNELS_AT_ONCE = 2     # one a core: the notebooks run two at a time


def _selected_sources(session) -> list[Path]:
    """The notebook sources of the kernel-run tests selected in this session."""
    name = "test_the_notebook_runs_in_a_kernel_and_shows_its_figures"
    return [item.callspec.params["source"] for item in session.items
            if getattr(item, "originalname", None) == name and hasattr(item, "callspec")]


@pytest.fixture(scope="module")
def executed(request, tmp_path_factory):
    """Every selected notebook run top to bottom, ``KERNELS_AT_ONCE`` kernels at a time.

    Returns ``{stem: (notebook, figures folder, error or None)}``.
    """
    import asyncio

    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    gate = asyncio.Semaphore(KERNELS_AT_ONCE)

    async def run(source):
        work = tmp_path_factory.mktemp(source.stem)
        nb = nbformat.read(make_notebooks.write_notebook(source, work / "nb"), as_version=4)
        client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                         resources={"metadata": {"path": str(work)}})
        async with gate:
            try:
                await client.async_execute(env=notebook_env(work / "out"))
                return source.stem, (nb, work / "out", None)
            except Exception as exc:              # reported by the notebook's own test
                return source.stem, (nb, work / "out", exc)

    async def run_all(sources):
        return dict(await asyncio.gather(*(run(s) for s in sources)))

    return asyncio.run(run_all(_selected_sources(request.session)))


@pytest.mark.notebook
@pytest.mark.xdist_group("notebooks")   # the kernels of `executed` run once, on one worker
@pytest.mark.parametrize("source", NOTEBOOK_SOURCES, ids=lambda p: p.stem)
def test_the_notebook_runs_in_a_kernel_and_shows_its_figures(source, executed):
    nb, out, error = executed[source.stem]
    if error is not None:
        raise error                                # CellExecutionError: the cell and its traceback
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    figures = common.declared(source, "FIGURES")
    assert set(figures) <= {p.name for p in out.iterdir()}
    assert len(images) >= len(figures), f"{len(images)} inline images for {len(figures)} figures"
    results = [o.data.get("text/plain", "") for o in outputs if o.output_type == "execute_result"]
    stray = [r for r in results if r.startswith(("PosixPath(", "WindowsPath(", "<rtref viewer"))]
    assert not stray, f"cells that show a value nobody asked for: {stray}"
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "[quick mode" in text and f"[{len(figures)} figures in" in text
    views = [o for o in outputs if "application/vnd.jupyter.widget-view+json" in o.get("data", {})]
    if source.name.startswith(("01_", "02_")) or source.stem == "viewer":
        assert views, "the lecture should show the ray-tree viewer"
