"""What each distributed effect costs: rays and seconds, with the effect and without it.

For each effect, one small scene (three spheres over a floor, a point light) is rendered at
several sample counts twice: with the effect switched on by its scene key and with it off
(the same scene as a Whitted scene). The rays are counted by kind; the time is the minimum
CPU time over ``repeat`` renders (the process's, so other programs on the machine disturb
it less than wall-clock time; :func:`rtref.bench.timing.repeat_timed`). Run::

    python -m rtref.bench.cost            # 1, 4, 16, 64 samples per pixel, 120 x 90
    python -m rtref.bench.cost --spp 1 4 --size 64 48 --repeat 1
"""

from __future__ import annotations

import argparse
import copy

from rtref.bench.timing import repeat_timed

__all__ = ["effect_costs"]


def base_scene(width: int, height: int) -> dict:
    """The scene every effect is measured on, as a dict (the effect off)."""
    return {
        "render": {"width": width, "height": height, "sampler": "jittered", "max_depth": 3,
                   "background": [0.3, 0.4, 0.6]},
        "camera": {"position": [0.0, 1.2, 5.0], "look_at": [0.0, 0.6, 0.0], "fov": 45.0},
        "materials": {
            "floor": {"color": [0.8, 0.8, 0.8], "reflection": 0.3,
                      "checker": {"color": [0.2, 0.2, 0.2], "size": 0.5}},
            "mirror": {"color": [0.2, 0.2, 0.2], "reflection": 0.7},
            "glass": {"color": [1.0, 1.0, 1.0], "diffuse": 0.0, "transmission": 0.9,
                      "ior": 1.5, "fresnel": True},
            "matte": {"color": [0.8, 0.3, 0.2]},
        },
        "lights": [{"type": "point", "position": [-2.0, 4.0, 3.0]}],
        "objects": [
            {"type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "material": "floor"},
            {"type": "sphere", "center": [-1.2, 0.6, 0.0], "radius": 0.6, "material": "mirror"},
            {"type": "sphere", "center": [0.0, 0.6, 0.8], "radius": 0.6, "material": "glass"},
            {"type": "sphere", "center": [1.2, 0.6, 0.0], "radius": 0.6, "material": "matte"},
        ],
    }


def _glossy_reflection(d):
    d["materials"]["floor"]["roughness"] = 0.1
    d["materials"]["mirror"]["roughness"] = 0.1


def _glossy_transmission(d):
    d["materials"]["glass"]["roughness"] = 0.1


def _soft_shadows(d):
    d["lights"] = [{"type": "rect", "position": [-2.0, 4.0, 3.0], "normal": [0.4, -0.8, -0.6],
                    "up": [0.0, 0.6, -0.8], "size": [1.5, 1.5], "samples": 1}]


def _depth_of_field(d):
    d["camera"].update(aperture=0.1, focus_distance=5.0)


def _motion_blur(d):
    d["camera"]["shutter"] = [0.0, 1.0]
    d["objects"][3]["velocity"] = [0.5, 0.0, 0.0]


EFFECTS = {
    "glossy_reflection": _glossy_reflection,
    "glossy_transmission": _glossy_transmission,
    "soft_shadows": _soft_shadows,
    "depth_of_field": _depth_of_field,
    "motion_blur": _motion_blur,
}


def _measure(scene, spp: int, repeat: int):
    import rtref

    runs = repeat_timed(lambda: rtref.render(scene, spp=spp), repeat)
    return runs.min_cpu, runs.result.stats


def effect_costs(spp_list=(1, 4, 16, 64), width: int = 120, height: int = 90, repeat: int = 2,
                 echo: bool = True) -> dict:
    """``{effect: {spp: {"off": (seconds, rays), "on": (seconds, rays)}}}``, printed as a table."""
    import rtref

    report = {}
    off_scene = rtref.load_scene(base_scene(width, height))
    for name, switch in EFFECTS.items():
        d = copy.deepcopy(base_scene(width, height))
        switch(d)
        on_scene = rtref.load_scene(d)
        report[name] = {}
        for spp in spp_list:
            (t_off, off), (t_on, on) = _measure(off_scene, spp, repeat), _measure(on_scene, spp, repeat)
            report[name][spp] = {"off": (t_off, off), "on": (t_on, on)}
            if echo:
                kinds = ", ".join(f"{k} {v}" for k, v in on["rays"].items())
                print(f"{name:<20} spp {spp:>3}  off {t_off:7.2f} s {off['rays_total']:>9} rays   "
                      f"on {t_on:7.2f} s {on['rays_total']:>9} rays  x{t_on / t_off:5.2f} time  "
                      f"x{on['rays_total'] / off['rays_total']:5.2f} rays  "
                      f"lens {on['lens_samples']} time {on['time_samples']}  [{kinds}]", flush=True)
    return report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rtref.bench.cost", description=__doc__.splitlines()[0])
    parser.add_argument("--spp", type=int, nargs="+", default=[1, 4, 16, 64])
    parser.add_argument("--size", type=int, nargs=2, default=[120, 90], metavar=("W", "H"))
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)
    effect_costs(args.spp, *args.size, repeat=args.repeat)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
