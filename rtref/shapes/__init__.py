"""The shapes of the scene format, behind one interface (:class:`rtref.base.shape.Shape`).

``SHAPES`` is the registry: the scene format's object ``type`` -> the class that holds all
instances of that type. The scene loader, the world, the viewer and the generated docs read
it; adding a shape is one new module here and one line below.
"""

from rtref.shapes.mesh import Mesh
from rtref.shapes.planar import Disks, Planes, Rects
from rtref.shapes.prism import Prisms
from rtref.shapes.sphere import Spheres

__all__ = ["SHAPES", "Spheres", "Planes", "Rects", "Disks", "Prisms", "Mesh"]

SHAPES = {"sphere": Spheres, "plane": Planes, "rect": Rects, "disk": Disks, "prism": Prisms, "mesh": Mesh}
