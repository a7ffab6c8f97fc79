"""``rtref bench --meshes``: the cost of ray-mesh intersection against the triangle count, and against other libraries.

Meshes: tori of ``n`` triangles (``trimesh.creation.torus``, ``n = 2 rings sides``) at about
1k, 10k, 100k and 1M triangles. Rays: from random points of a sphere of radius 3 around the
mesh, aimed at random points of its bounding box (some miss). Reported:

- **scaling**: seconds per ray of rtref's BVH (float64 and float32) at each size, and of
  brute force (every ray against every triangle) at the small sizes; the slope of a straight
  line fitted to ``log(seconds per ray)`` against ``log(n)`` (brute force: about 1; a BVH: far
  below);
- **side by side** on one mesh of about 100k triangles and the same rays: rtref's BVH,
  trimesh's ``RayMeshIntersector`` (pure Python and NumPy, without embree), VTK's
  ``vtkStaticCellLocator`` and ``vtkOBBTree`` (``IntersectWithLine``, one call per ray, as a
  Python user calls them): rays per second, build seconds, peak memory (tracemalloc for
  NumPy and Python; VTK's own allocations are not seen by it), and the nearest hits' agreement
  with rtref's.

trimesh's intersector needs ``rtree``, VTK needs ``vtk`` (the ``viewer`` extra installs it);
a library that cannot be imported is reported as such. They are imported here only.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

__all__ = ["run_mesh_bench", "torus", "rays_at"]

SIZES = (1_000, 10_000, 100_000, 1_000_000)


def torus(n: int):
    """A torus of about ``n`` triangles: ``(vertices, faces)``."""
    import trimesh

    sides = max(8, int(round(np.sqrt(n / 8))))
    rings = max(8, int(round(n / (2 * sides))))
    m = trimesh.creation.torus(major_radius=1.0, minor_radius=0.35, major_sections=rings, minor_sections=sides)
    return np.asarray(m.vertices), np.asarray(m.faces)


def rays_at(vertices, n: int, seed: int = 0):
    """``n`` rays from a sphere of radius 3 about the mesh towards random points of its bounding box."""
    rng = np.random.default_rng(seed)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    centre, size = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    o = rng.normal(size=(n, 3))
    o = centre + 3 * size * o / np.linalg.norm(o, axis=1, keepdims=True)
    d = rng.uniform(lo, hi, (n, 3)) - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def _peak(run):
    """``(result, seconds, peak MiB)`` of one call under tracemalloc (timed apart from the peak)."""
    start = time.perf_counter()
    result = run()
    seconds = time.perf_counter() - start
    tracemalloc.start()
    run()
    peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return result, seconds, peak


def _bvh(v, f):
    from rtref.shapes.bvh import BVH

    return BVH(v[f[:, 0]], v[f[:, 1]], v[f[:, 2]])


def _brute(v, f, o, d):
    from rtref.shapes.triangle import Shear, watertight_pairs

    shear, t = Shear(d), np.full(len(o), np.inf)
    for block in range(0, len(f), 4096):          # a loop over blocks of triangles, to bound memory
        tri = np.arange(block, min(block + 4096, len(f)))
        ray, k = np.repeat(np.arange(len(o)), len(tri)), np.tile(tri, len(o))
        tt, _, _ = watertight_pairs(o, shear, ray, v[f[k, 0]], v[f[k, 1]], v[f[k, 2]])
        t = np.minimum(t, tt.reshape(len(o), len(tri)).min(axis=1))
    return t


def scaling(sizes=SIZES, rays: int = 100_000, echo: bool = True) -> dict:
    """Seconds per ray of the BVH (float64, float32) and brute force at each size; fitted slopes."""
    rows = []
    for n in sizes:
        v, f = torus(n)
        o, d = rays_at(v, rays)
        bvh, build, build_peak = _peak(lambda: _bvh(v, f))
        row = {"triangles": len(f), "build_seconds": build, "build_peak_mib": build_peak}
        for name, dtype in (("bvh_f64", np.float64), ("bvh_f32", np.float32)):
            oo, dd = o.astype(dtype), d.astype(dtype)
            bvh.traverse(oo[:1000], dd[:1000])                    # the per-dtype arrays, built once
            (t, _), seconds, peak = _peak(lambda: bvh.traverse(oo, dd))
            row[name] = {"seconds_per_ray": seconds / rays, "rays_per_second": rays / seconds, "peak_mib": peak}
        if len(f) <= 20_000:
            m = max(50, int(2e7 // len(f)) // 10)
            start = time.perf_counter()
            tb = _brute(v, f, o[:m], d[:m])
            seconds = time.perf_counter() - start
            row["brute"] = {"seconds_per_ray": seconds / m, "rays_per_second": m / seconds,
                            "agrees": bool(np.array_equal(tb, bvh.traverse(o[:m], d[:m])[0]))}
        rows.append(row)
        if echo:
            _print_scaling(row)
    slopes = {name: _slope([r["triangles"] for r in rows if name in r],
                           [r[name]["seconds_per_ray"] for r in rows if name in r])
              for name in ("bvh_f64", "bvh_f32", "brute")}
    if echo:
        print("log-log slope of seconds per ray against triangles: "
              + ", ".join(f"{k} {s:.3f}" for k, s in slopes.items() if s is not None), flush=True)
    return {"rows": rows, "slopes": slopes}


def _slope(n, seconds):
    if len(n) < 2:
        return None
    return float(np.polyfit(np.log(n), np.log(seconds), 1)[0])


def _print_scaling(row):
    parts = [f"{row['triangles']:>9,} triangles  build {row['build_seconds']:7.3f} s"]
    for name in ("bvh_f64", "bvh_f32", "brute"):
        if name in row:
            parts.append(f"{name} {row[name]['rays_per_second'] / 1e3:8.1f}k rays/s")
    print("  ".join(parts), flush=True)


def _trimesh(v, f, o, d):
    from trimesh import Trimesh
    from trimesh.ray.ray_triangle import RayMeshIntersector

    mesh = Trimesh(v, f, process=False)
    intersector = RayMeshIntersector(mesh)
    start = time.perf_counter()
    mesh.triangles_tree        # its r-tree: the build
    build = time.perf_counter() - start
    locations, ray, tri = intersector.intersects_location(o, d, multiple_hits=False)
    t = np.full(len(o), np.inf)
    t[ray] = np.linalg.norm(locations - o[ray], axis=1)
    return t, build


def _vtk(v, f, o, d, kind: str):
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray

    points = vtk.vtkPoints()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(v), deep=True))
    cells = vtk.vtkCellArray()
    ids = np.hstack([np.full((len(f), 1), 3), f]).astype(np.int64).ravel()
    cells.SetCells(len(f), numpy_to_vtkIdTypeArray(ids, deep=True))
    poly = vtk.vtkPolyData()
    poly.SetPoints(points)
    poly.SetPolys(cells)
    start = time.perf_counter()
    locator = vtk.vtkStaticCellLocator() if kind == "locator" else vtk.vtkOBBTree()
    locator.SetDataSet(poly)
    locator.BuildLocator()
    build = time.perf_counter() - start
    reach = 8 * np.linalg.norm(v.max(axis=0) - v.min(axis=0))    # past the far side of the mesh
    far = o + reach * d
    t = np.full(len(o), np.inf)
    if kind == "locator":
        tt, x, pc = vtk.mutable(0.0), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        sub, cell = vtk.mutable(0), vtk.mutable(0)
        for i in range(len(o)):                  # VTK is called once per ray, as from Python
            if locator.IntersectWithLine(o[i], far[i], 0.0, tt, x, pc, sub, cell):
                t[i] = reach * float(tt)
    else:
        hits = vtk.vtkPoints()
        for i in range(len(o)):
            if locator.IntersectWithLine(o[i], far[i], hits, None) and hits.GetNumberOfPoints():
                t[i] = np.linalg.norm(np.asarray(hits.GetPoint(0)) - o[i])
    return t, build


def side_by_side(n: int = 100_000, rays: int = 100_000, echo: bool = True) -> dict:
    """rtref's BVH, trimesh and VTK on one mesh and the same rays (fewer for the slow ones)."""
    v, f = torus(n)
    o, d = rays_at(v, rays, seed=1)
    report = {"triangles": len(f)}
    bvh, build, build_peak = _peak(lambda: _bvh(v, f))
    bvh.traverse(o[:100], d[:100])
    (t_ref, _), seconds, peak = _peak(lambda: bvh.traverse(o, d))
    report["rtref_bvh_f64"] = {"rays": rays, "rays_per_second": rays / seconds, "build_seconds": build,
                               "peak_mib": max(peak, build_peak)}
    o32, d32 = o.astype(np.float32), d.astype(np.float32)
    bvh.traverse(o32[:100], d32[:100])
    (_, _), seconds, peak = _peak(lambda: bvh.traverse(o32, d32))
    report["rtref_bvh_f32"] = {"rays": rays, "rays_per_second": rays / seconds, "build_seconds": build,
                               "peak_mib": max(peak, build_peak)}
    others = {"trimesh (no embree)": (lambda oo, dd: _trimesh(v, f, oo, dd), 200),
              "vtkStaticCellLocator": (lambda oo, dd: _vtk(v, f, oo, dd, "locator"), 20_000),
              "vtkOBBTree": (lambda oo, dd: _vtk(v, f, oo, dd, "obb"), 2_000)}
    for name, (run, m) in others.items():
        try:
            (t, other_build), seconds, peak = _peak(lambda: run(o[:m], d[:m]))
        except ImportError as err:
            report[name] = {"unavailable": str(err)}
            continue
        both = np.isfinite(t) & np.isfinite(t_ref[:m])
        agree = np.mean(np.isfinite(t) == np.isfinite(t_ref[:m]))
        close = np.mean(np.abs(t[both] - t_ref[:m][both]) <= 1e-6 * (1 + t_ref[:m][both])) if both.any() else 1.0
        report[name] = {"rays": m, "rays_per_second": m / (seconds - other_build), "build_seconds": other_build,
                        "peak_mib": peak, "same_hit_or_miss": float(agree), "same_t_1e-6": float(close)}
    if echo:
        print(f"side by side on a torus of {len(f):,} triangles, the same rays:", flush=True)
        for name, row in report.items():
            if name == "triangles":
                continue
            if "unavailable" in row:
                print(f"  {name:<24} unavailable: {row['unavailable']}", flush=True)
                continue
            extra = (f"  hit/miss as rtref {row['same_hit_or_miss']:.4f}, t within 1e-6 {row['same_t_1e-6']:.4f}"
                     if "same_hit_or_miss" in row else "")
            print(f"  {name:<24} {row['rays_per_second'] / 1e3:9.2f}k rays/s ({row['rays']} rays)  "
                  f"build {row['build_seconds']:7.3f} s  peak {row['peak_mib']:8.1f} MiB{extra}", flush=True)
    return report


def run_mesh_bench(quick: bool = False, echo: bool = True) -> dict:
    """Both parts; ``quick``: sizes up to 100k and 20k rays."""
    sizes = SIZES[:3] if quick else SIZES
    rays = 20_000 if quick else 100_000
    return {"scaling": scaling(sizes, rays, echo), "side_by_side": side_by_side(rays=rays, echo=echo)}
