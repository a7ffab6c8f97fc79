"""The rtref ray-tree viewer (pyvista): a scene in 3D and one pixel's rays, step by step.

::

    from viewer import RayTreeViewer
    v = RayTreeViewer(scene, image=result.image, pixel=(80, 60))
    v.next_step(); v.show()

``viewer.main(argv)`` is the ``rtref view`` command. The modules by concept:
``geometry`` (camera and image plane), ``steps`` (the stepping order),
``ray_layers`` (a tree as arrays, one layer per ray kind), ``panel`` (the node's
numbers) need NumPy only; ``scene_meshes`` and ``ray_meshes`` make the pyvista
meshes; ``app`` holds the viewer and the command. pyvista is imported only when a
viewer is built.
"""

from __future__ import annotations

__all__ = ["RayTreeViewer", "main"]


def __getattr__(name):
    if name in __all__:
        from viewer import app
        return getattr(app, name)
    raise AttributeError(f"module 'viewer' has no attribute {name!r}")
