"""The ray-tree viewer in a Jupyter notebook: the 3D view and its controls in a cell's output.

:class:`NotebookViewer` wraps a :class:`~rtref.viewer.app.RayTreeViewer` drawn off screen
and lays out, with ipywidgets, the 3D view beside its controls: previous / next step, a
step slider, the level or node mode, the pixel (two number boxes and a "trace" button),
where to look from, a menu of the rays shown, and the numbers panel of the selected ray as
an HTML table (:mod:`rtref.viewer.panel_html`). Each step selects its ray that brings the
most light to the pixel; a click on a ray in the 3D view (server back end) or the ray menu
selects another. Every control calls the same methods a lecture cell calls
(:meth:`~NotebookViewer.set_step`, :meth:`~NotebookViewer.next_step`,
:meth:`~NotebookViewer.pick_pixel`, :meth:`~NotebookViewer.select_node`, ...).

The 3D view has two back ends:

``"server"`` (the default)
    pyvista's trame back end in server mode: VTK renders in the kernel, and the browser
    shows its frames in an iframe and sends back the mouse (rotate, zoom, pan). What the
    browser shows is exactly what :meth:`~NotebookViewer.screenshot` writes and what the
    desktop window shows (the unlit ray colours, the legend, the textured image plane),
    it needs no WebGL in the browser, and a step only changes actors in the kernel: trame
    renders the window once and sends the frame as soon as it is encoded (:func:`_send_frame`).
    The trame menu is left out: it would cover the top of the view. With a remote browser
    the iframe must come through jupyter-server-proxy: ``make lab`` sets
    ``PYVISTA_TRAME_SERVER_PROXY_PREFIX=/proxy/``.
``"static"`` (the fallback)
    The frame as a PNG in an ``ipywidgets.Image``, redrawn at every change: works in every
    front end that shows widgets (VS Code, Colab), with no server and no port, but cannot
    be rotated with the mouse. It is used when trame is not installed, and can be asked
    for with ``backend="static"`` or ``RTREF_VIEW_BACKEND=static``.

Where no widget can be shown at all (a notebook converted to HTML, a viewer of ``.ipynb``
files), the cell's output also carries the frame as ``image/png``, which such a front end
shows instead.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os
import tempfile
import time
import warnings

import numpy as np

from rtref.viewer.panel_html import panel_html
from rtref.viewer.steps import MODES, Stepping

__all__ = ["BACKENDS", "NotebookViewer", "choose_backend", "view"]

BACKENDS = ("server", "static")
LOOKS = {"rays": "view_rays", "overview": "overview", "camera": "look_through_camera"}
VIEW_SIZE = (640, 480)
FRAME_WAIT = 0.5        # seconds a step waits at most for the server view's frame to be encoded


def choose_backend(backend: str | None = None) -> str:
    """The back end to use: ``backend``, else ``$RTREF_VIEW_BACKEND``, else ``"server"``.

    ``"server"`` falls back to ``"static"`` (with a warning) when trame's pyvista back end
    is not installed.
    """
    chosen = backend or os.environ.get("RTREF_VIEW_BACKEND") or "server"
    if chosen not in BACKENDS:
        raise ValueError(f"backend: expected one of {BACKENDS}, got {chosen!r}")
    if chosen == "server" and not _has_trame():
        warnings.warn("the interactive 3D view needs pyvista's trame back end "
                      "(pip install 'rtref[notebook]'); showing a static image", stacklevel=3)
        chosen = "static"
    return chosen


def _has_trame() -> bool:
    return all(importlib.util.find_spec(m) is not None for m in ("trame", "trame_vtk")) and \
        (importlib.util.find_spec("trame_pyvista") is not None
         or importlib.util.find_spec("pyvista.trame") is not None)


class NotebookViewer(Stepping):
    """The ray-tree viewer with its controls, in a notebook cell's output.

    Parameters
    ----------
    scene : rtref.scene.Scene
        Its render size is the pixel grid.
    image : ndarray, shape (H, W, 3), optional
        The render of ``scene``, drawn on the image plane.
    pixel : (int, int), optional
        Column and row of the pixel to trace.
    step : int, optional
        Show the tree up to this step (default: the whole tree).
    mode : {"level", "node"}
    backend : {"server", "static"}, optional
        See the module's notes; default :func:`choose_backend`.
    window : (int, int)
        Size of the 3D view in screen pixels.

    Attributes
    ----------
    viewer : rtref.viewer.app.RayTreeViewer
        The drawing (its ``plotter`` renders off screen).
    widget : ipywidgets.Box
        The view and its controls; displaying the viewer displays it.
    backend : str
    """

    def __init__(self, scene, image=None, pixel=None, *, step=None, mode="level", backend=None,
                 window=VIEW_SIZE):
        from rtref.viewer.app import RayTreeViewer, _prefer_egl_without_display, import_pyvista

        pv = import_pyvista()
        self.backend = choose_backend(backend)
        _prefer_egl_without_display()
        plotter = pv.Plotter(notebook=True, off_screen=True, window_size=list(window))
        plotter.render_window.SetMultiSamples(4)
        self.viewer = RayTreeViewer(scene, image=image, plotter=plotter, mode=mode,
                                    interactive=False)
        self.viewer.show_panel(False)            # the numbers are in the HTML table instead
        self.viewer.on_select = lambda _node: self._refresh()
        self._syncing = False
        self._shown_in = None                    # the cell that showed the viewer (see show)
        self._view = None
        self.widget = self._build_widget()
        if self.backend == "server":
            self.viewer.enable_ray_picking()     # a click on a ray in the view selects it
            self.viewer.redraw = self._push_frame
        if pixel is not None:
            self.pick_pixel(*pixel)
        if step is not None:
            self.set_step(step)
        if pixel is None and step is None:
            self._refresh()

    # -- the state, read through ------------------------------------------------

    state = property(lambda self: self.viewer.state, doc="The viewer's ViewerState.")
    tree = property(lambda self: self.viewer.tree, doc="The ray tree shown (or None).")
    step = property(lambda self: self.viewer.step, doc="The current step.")
    mode = property(lambda self: self.viewer.mode, doc='``"level"`` or ``"node"``.')
    n_steps = property(lambda self: self.viewer.n_steps, doc="Steps of the tree in this mode.")
    plotter = property(lambda self: self.viewer.plotter, doc="The pyvista plotter.")

    @property
    def panel_html(self) -> str:
        """The numbers panel (HTML) of the selected ray."""
        return panel_html(self.viewer.state, self.viewer.scene)

    # -- what the controls and a lecture cell call ---------------------------------

    def set_step(self, k: int) -> int:
        """Show step ``k`` (clamped); returns the step."""
        step = self.viewer.set_step(k)
        self._refresh()
        return step

    def set_mode(self, mode: str) -> int:
        """Step by ``"level"`` or ``"node"``; returns the step."""
        self.viewer.set_mode(mode)
        self._refresh()
        return self.step

    def toggle_mode(self) -> int:
        return self.set_mode(MODES[(MODES.index(self.mode) + 1) % len(MODES)])

    def pick_pixel(self, x: int, y: int):
        """Trace pixel ``(x, y)`` and show its tree, whole; returns the tree."""
        tree = self.viewer.pick_pixel(x, y)
        self.look(self._look.value)
        return tree

    def select_node(self, index: int) -> None:
        """Show ray ``index``'s numbers in the table (what a click on it, or the *ray* menu, does)."""
        self.viewer.select_node(index)
        self._refresh()

    def look(self, where: str) -> None:
        """Look at ``"rays"`` (the whole tree and the objects it hits), ``"overview"`` or ``"camera"``."""
        if where not in LOOKS:
            raise ValueError(f"view: expected one of {tuple(LOOKS)}, got {where!r}")
        getattr(self.viewer, LOOKS[where])()
        self._syncing = True
        try:
            self._look.value = where
        finally:
            self._syncing = False
        self._refresh()

    def screenshot(self, path, step=None, window_size=None) -> str:
        """Write the 3D view as a PNG, atomically; returns the path."""
        written = self.viewer.screenshot(path, step=step, window_size=window_size)
        self._refresh()
        return written

    def frame_png(self) -> bytes:
        """The current 3D view as PNG bytes."""
        import io

        from rtref.film import write_8bit

        png = io.BytesIO()
        write_8bit(png, self.plotter.screenshot(None, return_img=True)[..., :3])
        return png.getvalue()

    def close(self) -> None:
        """Close the view: no frame is pushed any more, the browser's view is let go, then the plotter."""
        self.viewer.redraw = lambda: None
        if self.backend == "server":
            self.plotter.clear_on_render_callbacks()     # trame's frame pushes
            self._view.value = ""                        # the iframe goes, and its websocket closes
        self.widget.close()
        self.viewer.close()

    # -- the widgets ------------------------------------------------------------

    def _build_widget(self):
        import ipywidgets as w

        r = self.viewer.scene.render
        button = dict(layout=w.Layout(width="auto"))
        self._prev = w.Button(description="◀ previous step", tooltip="prev_step()", **button)
        self._next = w.Button(description="next step ▶", tooltip="next_step()", **button)
        self._slider = w.IntSlider(description="step", min=0, max=0, value=0,
                                   continuous_update=False)
        self._modes = w.ToggleButtons(options=list(MODES), value=self.mode, description="mode")
        box = dict(layout=w.Layout(width="8em"), style={"description_width": "1.5em"})
        self._x = w.BoundedIntText(description="x", min=0, max=r.width - 1, value=r.width // 2, **box)
        self._y = w.BoundedIntText(description="y", min=0, max=r.height - 1, value=r.height // 2, **box)
        self._look = w.Dropdown(options=list(LOOKS), value="rays", description="view",
                                layout=w.Layout(width="16em"))
        self._trace = w.Button(description="trace pixel", tooltip="pick_pixel(x, y)", **button)
        self._ray = w.Dropdown(description="ray", options=[], layout=w.Layout(width="22em"),
                               tooltip="select_node(i); or click a ray in the view")
        self._panel = w.HTML()
        self._prev.on_click(lambda _: self.prev_step())
        self._next.on_click(lambda _: self.next_step())
        self._trace.on_click(lambda _: self.pick_pixel(self._x.value, self._y.value))
        self._slider.observe(self._on_slider, names="value")
        self._modes.observe(self._on_mode, names="value")
        self._look.observe(self._on_look, names="value")
        self._ray.observe(self._on_ray, names="value")
        for widget, name in ((self._prev, "prev"), (self._next, "next"), (self._slider, "slider"),
                             (self._trace, "trace"), (self._ray, "ray"), (self._panel, "panel")):
            widget.add_class(f"rtref-{name}")
        self._view = self._view_widget(w)
        controls = w.VBox([w.HBox([self._prev, self._next]), self._slider, self._modes,
                           w.HBox([self._x, self._y, self._trace]), self._look, self._ray,
                           self._panel],
                          layout=w.Layout(width="30em", flex="0 0 auto"))
        viewer = w.HBox([self._view, controls],
                        layout=w.Layout(flex_flow="row wrap", align_items="flex-start"))
        viewer.add_class("rtref-viewer")
        return viewer

    def _view_widget(self, w):
        width, height = self.plotter.window_size
        if self.backend == "static":
            return w.Image(format="png", width=width, height=height)
        # trame-vtklocal (installed with pyvista's trame back end, unused in server mode)
        # would download VTK's wasm bundle at each launch: point it at an empty folder.
        if "VTK_WASM_DIR_OVERRIDE" not in os.environ:
            os.environ["VTK_WASM_DIR_OVERRIDE"] = tempfile.mkdtemp(prefix="rtref-no-vtk-wasm-")
        with contextlib.redirect_stdout(io.StringIO()):      # its "Using wasm_dir" line
            # No trame menu: it would cover the top of the view; the controls are beside it.
            view = self.plotter.show(jupyter_backend="server", return_viewer=True,
                                     jupyter_kwargs={"add_menu": False})
        view.layout = w.Layout(width=f"{width + 4}px", height=f"{height + 4}px")
        return view

    def _on_slider(self, change) -> None:
        if not self._syncing:
            self.set_step(change["new"])

    def _on_look(self, change) -> None:
        if not self._syncing:
            self.look(change["new"])

    def _on_ray(self, change) -> None:
        if not self._syncing and change["new"] is not None:
            self.select_node(change["new"])

    def _on_mode(self, change) -> None:
        if not self._syncing:
            self.set_mode(change["new"])

    def _refresh(self) -> None:
        """Bring the widgets in line with the state, and redraw the view."""
        if self._view is None:
            return
        self._syncing = True
        try:
            self._slider.max = max(self.n_steps - 1, 0)
            self._slider.value = self.step
            self._modes.value = self.mode
            if self.tree is not None:
                self._x.value, self._y.value = self.tree.x, self.tree.y
            self._prev.disabled = self.step <= 0
            self._next.disabled = self.step >= self.n_steps - 1
            self._ray.options = options = self._ray_options()
            self._ray.value = self.state.current if self.state.current in dict(options).values() else None
            self._panel.value = self.panel_html
        finally:
            self._syncing = False
        if self.backend == "static":        # the server view got the frame from render()
            self._view.value = self.frame_png()

    def _ray_options(self) -> list[tuple[str, int]]:
        """The *ray* menu: the rays shown, the current step's marked with a dot."""
        if self.tree is None:
            return []
        new = set(self.state.highlighted().tolist())
        return [(f"{'• ' if i in new else ''}{i}: {self.tree.nodes[i].kind}", int(i))
                for i in np.flatnonzero(self.state.visible())]

    def _push_frame(self) -> None:
        """Send the server view a new frame (trame renders the window for it: one render a change)."""
        _send_frame(self._view.viewer)

    # -- display ------------------------------------------------------------------

    def show(self) -> None:
        """Display the view and its controls in the cell's output."""
        from IPython.display import display

        self._shown_in = _cell_number()
        display(self._repr_mimebundle_(), raw=True)

    def _ipython_display_(self) -> None:
        """What a cell ending in the viewer shows: the viewer, unless this cell showed it already.

        :func:`view` shows the viewer it returns, so that ``v = rtref.view(...)`` shows it;
        a cell that ends in ``rtref.view(...)`` then shows it once, with no text beside it,
        and a later cell ending in ``v`` shows it again.
        """
        if self._shown_in is None or self._shown_in != _cell_number():
            self.show()

    def _repr_mimebundle_(self, include=None, exclude=None):
        """The widget, and the frame as PNG for front ends that cannot show widgets."""
        bundle = dict(self.widget._repr_mimebundle_(include=include, exclude=exclude) or {})
        bundle["image/png"] = self.frame_png()
        return bundle

    def __repr__(self) -> str:
        where = f"pixel ({self.tree.x}, {self.tree.y})" if self.tree is not None else "no pixel"
        return (f"<rtref viewer: {where}, step {self.step} of {max(self.n_steps - 1, 0)}, "
                f"mode {self.mode}, backend {self.backend}>")


def _cell_number():
    """The number of the notebook cell running now (None outside IPython)."""
    from IPython import get_ipython

    shell = get_ipython()
    return None if shell is None else shell.execution_count


def _send_frame(trame_viewer) -> None:
    """Render the server view's frame and send it as soon as it is encoded.

    trame's image delivery encodes a frame on other threads; a frame not ready when first
    asked for is looked for again only after ``delta_stale_time_before_render``, 0.5 s (and
    dropped if it is still not ready then), which made each step wait half a second or
    more. Here it is asked for again every few milliseconds, for up to :data:`FRAME_WAIT`.
    (The image delivery exists once the browser has connected.)
    """
    trame_viewer.update()           # renders the window and starts encoding its frame
    protocol = getattr(trame_viewer.server, "protocol", None)
    links = protocol.getLinkProtocols() if protocol is not None else ()
    delivery = next((link for link in links if hasattr(link, "last_stale_time")), None)
    if delivery is None:
        return
    end = time.monotonic() + FRAME_WAIT
    waiting = [v for v in delivery.tracking_views if delivery.last_stale_time.get(v)]
    while waiting and time.monotonic() < end:
        time.sleep(0.005)
        for v in waiting:
            delivery.push_render(v)          # publishes the frame once it is encoded
        waiting = [v for v in waiting if delivery.last_stale_time.get(v)]


# -- one call ------------------------------------------------------------------

def view(scene, pixel=None, step=None, size=(160, 120), *, mode="level", backend=None,
         window=None, screenshot=None):
    """The ray-tree viewer as one call: render ``scene`` at ``size``, trace ``pixel``, show it.

    In a notebook, the cell's output shows the 3D view with its controls
    (:class:`NotebookViewer`); elsewhere the desktop window opens, as ``rtref view`` does.

    Parameters
    ----------
    scene : rtref.scene.Scene, dict, str or os.PathLike
        A scene, a scene table, a scene file, or the name of a bundled scene.
    pixel : (int, int), optional
        Column and row of the pixel whose ray tree is shown.
    step : int, optional
        Show the tree up to this step (default: the whole tree).
    size : (int, int)
        The render on the image plane; pixels are traced at this size.
    mode : {"level", "node"}
    backend : {"server", "static", "window"}, optional
        Default: the notebook view (:func:`choose_backend`) in a notebook, else ``"window"``.
    window : (int, int), optional
        Size of the 3D view in screen pixels.
    screenshot : str or os.PathLike, optional
        Outside a notebook: render off screen to this PNG instead of opening a window.

    Returns
    -------
    NotebookViewer or rtref.viewer.app.RayTreeViewer
        Both have ``set_step``, ``next_step``, ``prev_step``, ``pick_pixel`` and ``screenshot``.
    """
    from dataclasses import replace

    import rtref
    from rtref.display import in_notebook
    from rtref.resources import resolve_scene_path

    if isinstance(scene, (str, os.PathLike)):
        scene = rtref.load_scene(resolve_scene_path(scene))
    elif not hasattr(scene, "objects"):
        scene = rtref.load_scene(scene)
    notebook = in_notebook()
    if backend is None:
        backend = "window" if not notebook or screenshot is not None else None
    if backend == "window":
        from rtref.viewer.app import open_view
        return open_view(scene, size=size, pixel=pixel, step=step, mode=mode,
                         window=window or (1024, 768), screenshot=screenshot)
    width, height = _size(size)
    scene = replace(scene, render=replace(scene.render, width=width, height=height))
    image = rtref.render(scene).image
    nv = NotebookViewer(scene, image=image, pixel=pixel, step=step, mode=mode, backend=backend,
                        window=window or VIEW_SIZE)
    if notebook:
        nv.show()
    return nv


def _size(size) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"size: expected (width, height) in pixels, got {size!r}") from None
    if width < 1 or height < 1:
        raise ValueError(f"size: expected positive (width, height), got {size!r}")
    return width, height
