"""The validated scene: plain, frozen dataclasses.

:func:`rtref.load_scene` builds a :class:`Scene` from a TOML file or a dict
(see ``rtref.scenefile``); the tracer reads nothing else. Every field has
the meaning of the key of the same name in the scene format
(``docs/scene_format.md``). Vectors are tuples of three floats here; the
tracer turns them into arrays of the render's dtype.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

Vec3 = tuple[float, float, float]

__all__ = [
    "RenderSettings", "Camera", "Checker", "Material", "Light",
    "Sphere", "Plane", "Rect", "Disk", "Shape", "Scene", "replace",
]


@dataclass(frozen=True)
class RenderSettings:
    """The ``[render]`` table."""

    width: int = 320
    height: int = 240
    spp: int = 1
    sampler: str = "center"          # center | regular | random | jittered | adaptive
    max_depth: int = 5
    background: Vec3 = (0.0, 0.0, 0.0)
    ambient: Vec3 = (0.1, 0.1, 0.1)  # Ia
    seed: int = 0
    weight_cutoff: float = 1.0 / 256.0  # rays whose weight falls below this are not traced; 0: off
    dtype: str = "float64"           # float64 | float32
    adaptive_threshold: float = 0.1  # adaptive: subdivide where samples differ by more than this
    adaptive_min_level: int = 0      # adaptive: subdivide every pixel at least this often
    adaptive_max_level: int = 2      # adaptive: never subdivide more often than this
    adaptive_jitter: bool = False    # adaptive: jitter the sample positions within their cells
    importance: bool = True          # area lights and glossy lobes: importance sampling (False: uniform)


@dataclass(frozen=True)
class Camera:
    """The ``[camera]`` table."""

    type: str = "perspective"        # perspective | orthographic
    position: Vec3 = (0.0, 1.0, 5.0)
    look_at: Vec3 = (0.0, 1.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov: float = 45.0                # vertical field of view, degrees (perspective)
    view_height: float = 4.0         # world units (orthographic)
    aperture: float = 0.0            # lens radius (depth of field when > 0)
    focus_distance: float = 5.0
    shutter: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Checker:
    """A second colour in a 3D checkerboard of cubes of edge ``size``."""

    color: Vec3 = (0.1, 0.1, 0.1)
    size: float = 1.0


@dataclass(frozen=True)
class Material:
    """A Whitted/Phong material (``[materials.NAME]``)."""

    name: str = "default"
    color: Vec3 = (0.8, 0.8, 0.8)    # C, the diffuse colour
    ambient: float = 0.1             # ka
    diffuse: float = 0.7             # kd
    specular: float = 0.2            # ks
    shininess: float = 50.0          # Phong exponent n
    reflection: float = 0.0          # kr
    transmission: float = 0.0        # kt
    ior: float = 1.0
    fresnel: bool = False
    roughness: float = 0.0
    checker: Checker | None = None


@dataclass(frozen=True)
class Light:
    """A light (``[[lights]]``). Fields that a type does not use keep their defaults."""

    type: str = "point"              # point | directional | rect | disk | sphere
    position: Vec3 = (0.0, 10.0, 0.0)
    direction: Vec3 = (0.0, -1.0, 0.0)  # directional: the direction the light travels
    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    falloff: str = "none"            # none | inverse_square
    size: tuple[float, float] = (1.0, 1.0)   # rect: width, height
    normal: Vec3 = (0.0, -1.0, 0.0)  # rect, disk: the side that emits
    up: Vec3 = (0.0, 0.0, 1.0)       # rect: the direction of its height
    radius: float = 0.5              # disk, sphere
    samples: int = 1                 # area lights: shadow rays per shading point


@dataclass(frozen=True)
class Sphere:
    center: Vec3
    radius: float
    material: str
    velocity: Vec3 = (0.0, 0.0, 0.0)
    type: str = field(default="sphere", init=False)


@dataclass(frozen=True)
class Plane:
    point: Vec3
    normal: Vec3
    material: str
    velocity: Vec3 = (0.0, 0.0, 0.0)
    type: str = field(default="plane", init=False)


@dataclass(frozen=True)
class Rect:
    """A rectangle centred at ``center``, facing ``normal``, ``size[1]`` tall along ``up``."""

    center: Vec3
    normal: Vec3
    up: Vec3
    size: tuple[float, float]
    material: str
    velocity: Vec3 = (0.0, 0.0, 0.0)
    type: str = field(default="rect", init=False)


@dataclass(frozen=True)
class Disk:
    center: Vec3
    normal: Vec3
    radius: float
    material: str
    velocity: Vec3 = (0.0, 0.0, 0.0)
    type: str = field(default="disk", init=False)


Shape = Sphere | Plane | Rect | Disk


@dataclass(frozen=True)
class Scene:
    """A whole validated scene. ``source`` is the file it came from, if any."""

    render: RenderSettings = field(default_factory=RenderSettings)
    camera: Camera = field(default_factory=Camera)
    materials: dict[str, Material] = field(default_factory=dict)
    lights: tuple[Light, ...] = ()
    objects: tuple[Shape, ...] = ()
    source: str | None = None
