"""A small table of the optics formulas: reflection, refraction, Fresnel and TIR.

For a few angles of incidence, and for the relative index n = n2 / n1 = 1.5
(air into glass) and 1 / 1.5 (glass into air), it prints the reflected and
refracted directions, the refraction angle, the exact Fresnel reflectance and
Schlick's approximation of it, and whether the ray is totally internally
reflected; and where total internal reflection begins.

The ray travels in the xy plane onto the surface y = 0 from above, with the
normal n = (0, 1, 0): ``d = (sin theta_i, -cos theta_i, 0)``.

Run it as ``rtref optics`` or ``python -m rtref.cli.optics_table``.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from rtref import optics

DEFAULT_ANGLES = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 89.0)
DEFAULT_INDICES = (1.5, 1 / 1.5)


def _vector(v: np.ndarray) -> str:
    """A direction as ``(+0.7071, -0.7071, +0.0000)``, or a note where there is no ray (NaN)."""
    if np.isnan(v).any():
        return f"{'(no refracted ray)':^25}"
    return "(" + ", ".join(f"{x:+.4f}" for x in v + 0.0) + ")"  # + 0.0 turns -0.0 into 0.0


def angles_of_interest(n1: float, n2: float, angles=DEFAULT_ANGLES) -> list[float]:
    """The given angles (degrees), and where there is TIR, angles just around the critical angle."""
    theta_c = optics.critical_angle(n1, n2)
    if np.isnan(theta_c):
        return sorted(angles)
    c = math.degrees(float(theta_c))
    return sorted({*angles, c - 1.0, c - 1e-6, c, c + 1e-6, c + 1.0})


def table(n1: float, n2: float, angles=DEFAULT_ANGLES) -> str:
    """The table for a ray going from index ``n1`` into ``n2``, as text."""
    thetas = np.radians(angles_of_interest(n1, n2, angles))
    d = np.stack([np.sin(thetas), -np.cos(thetas), np.zeros_like(thetas)], axis=-1)
    normal = np.array([0.0, 1.0, 0.0])
    cos_i = np.clip(-(d @ normal), 0.0, 1.0)

    r = optics.reflect(d, normal)
    t, tir = optics.refract(d, normal, n1, n2)
    fresnel = optics.fresnel_dielectric(cos_i, n1, n2)
    approx = optics.schlick(cos_i, n1, n2)
    # refraction angle from the tangential and normal parts of T (no arcsin of a rounded sine)
    theta_t = np.degrees(np.arctan2(np.hypot(t[:, 0], t[:, 2]), -t[:, 1]))

    lines = [
        f"From n1 = {n1:.4g} into n2 = {n2:.4g} (relative index n2/n1 = {n2 / n1:.4g}), "
        "normal (0, 1, 0), d = (sin theta_i, -cos theta_i, 0)",
        f"{'theta_i':>12}  {'reflected R':^25}  {'refracted T':^25}  {'theta_t':>8}  {'F exact':>8}  "
        f"{'Schlick':>8}  TIR",
    ]
    for k in range(len(thetas)):
        tt = "---" if tir[k] else f"{theta_t[k]:8.4f}"
        lines.append(
            f"{math.degrees(thetas[k]):12.6f}  {_vector(r[k])}  {_vector(t[k])}  {tt:>8}  "
            f"{fresnel[k]:8.5f}  {approx[k]:8.5f}  {'yes' if tir[k] else 'no'}"
        )
    theta_c = optics.critical_angle(n1, n2)
    if np.isnan(theta_c):
        lines.append("No total internal reflection: n1 <= n2, every ray is refracted.")
    else:
        lines.append(
            f"Total internal reflection begins at the critical angle arcsin(n2/n1) = "
            f"{math.degrees(float(theta_c)):.6f} deg: beyond it F = 1 and there is no refracted ray."
        )
    return "\n".join(lines)


def media_table() -> str:
    """The named dispersive media of the scene format's ``ior``: n at the C, d and F lines, the Abbe number, the source."""
    from rtref.spectral.media import LINE_C, LINE_D, LINE_F, MEDIA

    lines = [f"{'name':<14}{'n_C':>9}{'n_d':>9}{'n_F':>9}{'V_d':>7}  {'formula':<10}description; source",
             f"{'(nm)':<14}{LINE_C:>9.2f}{LINE_D:>9.2f}{LINE_F:>9.2f}"]
    for name, medium in MEDIA.items():
        n_c, n_d, n_f = optics.refractive_index(name, [LINE_C, LINE_D, LINE_F])
        lines.append(f"{name:<14}{n_c:9.5f}{n_d:9.5f}{n_f:9.5f}{optics.abbe_number(name):7.2f}  "
                     f"{type(medium.formula).__name__:<10}{medium.description}; {medium.source}")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The flags ``--index``, ``--angles`` and ``--media`` (``rtref optics`` and ``python -m rtref.cli.optics_table``)."""
    parser.add_argument("--media", action="store_true",
                        help="list the named dispersive media a material's ior may name, with n and V_d")
    parser.add_argument(
        "--index",
        "-n",
        type=float,
        nargs="+",
        default=list(DEFAULT_INDICES),
        metavar="N",
        help="relative refractive indices n2/n1 (ray from n1 = 1 into n2 = N); default: 1.5 0.6667",
    )
    parser.add_argument(
        "--angles",
        type=float,
        nargs="+",
        default=list(DEFAULT_ANGLES),
        metavar="DEG",
        help="angles of incidence in degrees, in [0, 90]; default: " + " ".join(f"{a:g}" for a in DEFAULT_ANGLES),
    )


def run(args) -> int:
    """Print the tables for parsed flags; bad values raise ``ValueError`` (one line)."""
    if getattr(args, "media", False):
        print(media_table())
        return 0
    if any(not (0 <= a <= 90) for a in args.angles):
        raise ValueError(f"--angles: expected degrees in [0, 90], got {args.angles}")
    if any(not (math.isfinite(n) and n > 0) for n in args.index):
        raise ValueError(f"--index: expected positive finite refractive indices, got {args.index}")
    print("\n\n".join(table(1.0, n, args.angles) for n in args.index))
    return 0


def main(argv=None) -> int:
    """Print the tables; ``argv`` as for the command line (``None``: ``sys.argv[1:]``)."""
    parser = argparse.ArgumentParser(
        prog="rtref optics",
        description="Print reflection, refraction and Fresnel reflectance for a few angles of incidence.",
    )
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except ValueError as exc:
        parser.error(str(exc))


if __name__ == "__main__":
    sys.exit(main())
