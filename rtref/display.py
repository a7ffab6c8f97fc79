"""How rtref shows itself in a Jupyter notebook: the kernel test, progress bars, a render's caption.

Pure Python (IPython and tqdm are looked up only when used), so that the renderer can
ask "am I in a notebook?" without importing anything heavy:

- :func:`in_notebook` is true in a Jupyter kernel (JupyterLab, VS Code, Colab, nbclient);
- :func:`progress_bar` gives a notebook progress bar there (``tqdm.auto``) and a terminal
  bar on a terminal;
- :func:`render_png` and :func:`render_html` are what a :class:`~rtref.renderer.RenderResult`
  shows inline: its image as 8-bit sRGB, and a caption with the size, the samples per pixel,
  the seconds and the rays by kind.
"""

from __future__ import annotations

import base64
import html
import sys

__all__ = ["in_notebook", "progress_bar", "without_monitor", "render_png", "render_html", "rays_caption"]


def in_notebook() -> bool:
    """True inside a Jupyter kernel (an IPython shell that talks to a front end over ZMQ).

    A terminal IPython is not a notebook: its output cannot show widgets or HTML.
    """
    ipython = sys.modules.get("IPython")
    if ipython is None or not hasattr(ipython, "get_ipython"):
        return False
    shell = ipython.get_ipython()
    if shell is None:
        return False
    return "IPKernelApp" in getattr(shell, "config", {}) or \
        type(shell).__name__ == "ZMQInteractiveShell"


def progress_bar(total: int, desc: str, unit: str, enabled: bool = True, **options):
    """A tqdm progress bar: a notebook bar in a notebook, a terminal bar on a terminal.

    Returns None where no bar can be shown (disabled, or stderr is neither a terminal nor a
    notebook's), so that callers write ``if bar: bar.update()``.
    """
    if not enabled:
        return None
    if in_notebook():
        from tqdm.auto import tqdm
        return without_monitor(tqdm)(total=total, desc=desc, unit=unit, **options)
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return without_monitor(tqdm)(total=total, desc=desc, unit=unit, file=sys.stderr, **options)


def without_monitor(bar_class):
    """``bar_class`` (a tqdm class) without its monitor thread (``monitor_interval = 0``).

    The bars of rtref update once per tile, so tqdm's monitor has nothing to correct; and a
    thread left running would make the next pool of workers start through a fork server
    rather than by forking (:func:`rtref.parallel.workers.start_method`).
    """
    return type(bar_class.__name__, (bar_class,), {"monitor_interval": 0})


def render_png(image) -> bytes:
    """PNG bytes of a linear ``(H, W, 3)`` image, encoded to 8-bit sRGB (``rtref.film.encode_srgb``)."""
    import io

    from rtref.film import encode_srgb, write_8bit

    png = io.BytesIO()
    write_8bit(png, encode_srgb(image))
    return png.getvalue()


def rays_caption(rays: dict) -> str:
    """Ray counts by kind, eye rays first: ``eye 19,200 · shadow 25,011 · ...``."""
    order = ["eye", "shadow", "reflection", "transmission"]
    kinds = [k for k in order if k in rays] + sorted(k for k in rays if k not in order)
    return " · ".join(f"{k} {int(rays[k]):,}" for k in kinds)


def render_html(image, stats: dict) -> str:
    """The image inline (a PNG in a data URL) above a one-line caption.

    The caption: ``W x H``, samples per pixel and sampler, seconds, rays by kind.
    """
    h, w = image.shape[:2]
    png = base64.b64encode(render_png(image)).decode("ascii")
    parts = [f"{w} x {h}"]
    if "spp" in stats:
        parts.append(f"{stats['spp']} spp" + (f" ({stats['sampler']})" if "sampler" in stats else ""))
    if "seconds" in stats:
        parts.append(f"{float(stats['seconds']):.3g} s")
    if stats.get("rays"):
        parts.append(rays_caption(stats["rays"]))
    caption = html.escape(" · ".join(parts))
    return (f'<figure class="rtref-render" style="margin:0">'
            f'<img src="data:image/png;base64,{png}" width="{w}" height="{h}" '
            f'style="image-rendering:pixelated" alt="render {w} x {h}"/>'
            f'<figcaption style="font-size:small">{caption}</figcaption></figure>')
