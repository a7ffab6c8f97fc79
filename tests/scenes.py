"""Small scene dicts for the tests, built from a few keyword arguments."""

from __future__ import annotations

import copy


def scene_dict(objects=(), lights=(), materials=None, camera=None, **render):
    """A scene dict: black background, no ambient light, 32x24, center sampler, unless given."""
    settings = {"width": 32, "height": 24, "background": [0.0, 0.0, 0.0], "ambient": [0.0, 0.0, 0.0]}
    settings.update(render)
    return {
        "render": settings,
        "camera": camera or {"position": [0.0, 0.0, 5.0], "look_at": [0.0, 0.0, 0.0], "fov": 40.0},
        "materials": copy.deepcopy(materials or {"white": {"color": [1.0, 1.0, 1.0], "ambient": 0.0,
                                                           "diffuse": 1.0, "specular": 0.0}}),
        "lights": list(lights),
        "objects": list(objects),
    }


def sphere(center=(0.0, 0.0, 0.0), radius=1.0, material="white", **extra):
    return {"type": "sphere", "center": list(center), "radius": radius, "material": material, **extra}


def plane(point=(0.0, 0.0, 0.0), normal=(0.0, 1.0, 0.0), material="white"):
    return {"type": "plane", "point": list(point), "normal": list(normal), "material": material}


def point_light(position, intensity=1.0, **extra):
    return {"type": "point", "position": list(position), "intensity": intensity, **extra}


def directional_light(direction, intensity=1.0):
    return {"type": "directional", "direction": list(direction), "intensity": intensity}


def ortho_camera(position=(0.0, 0.0, 5.0), look_at=(0.0, 0.0, 0.0), view_height=2.5):
    return {"type": "orthographic", "position": list(position), "look_at": list(look_at),
            "view_height": view_height}
