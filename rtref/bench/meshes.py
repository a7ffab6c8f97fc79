"""``rtref bench --meshes``: the cost of ray-mesh intersection against the triangle count, and against other libraries.

Meshes: tori of ``n`` triangles (``trimesh.creation.torus``, ``n = 2 rings sides``) at about
1k, 10k, 100k and 1M triangles. Rays: from random points of a sphere of radius 3 around the
mesh, aimed at random points of its bounding box (some miss). Reported:

- **scaling**: seconds per ray of rtref's BVH (float64 and float32) at each size, and of
  brute force (every ray against every triangle) at the small sizes; the slope of a straight
  line fitted to ``log(seconds per ray)`` against ``log(n)`` (brute force: about 1; a BVH: far
  below);
- **side by side** on one mesh of about 100k triangles and the same rays: rtref's BVH,
  trimesh's ``RayMeshIntersector`` with embree (the ``embreex`` package) and without it (pure
  Python and NumPy), VTK's ``vtkStaticCellLocator`` and ``vtkOBBTree`` (``IntersectWithLine``,
  one call per ray, as a Python user calls them): rays per second, build seconds, and the
  nearest hits' agreement with rtref's; rtref's rows give their ratio to the fastest peer.

Fair to every peer: imports and builds happen outside the timed region, each is called once
to warm up, then all are timed in alternation, ``repeat`` rounds (:func:`time_rays`: the
best run, and the median);
VTK gets Python lists and segments that end just past the mesh's bounding box. trimesh's
intersector needs ``rtree``, VTK needs ``vtk`` (the ``viewer`` extra installs it), embree
``embreex``; a library that cannot be imported is reported as such. They are imported here only.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

from rtref.bench.timing import Runs

__all__ = ["run_mesh_bench", "torus", "rays_at", "time_rays", "peer_rows", "box_span"]

SIZES = (1_000, 10_000, 100_000, 1_000_000)
REPEAT = 5      # timed runs of each, after a warm-up
CELLS_PER_NODE = 4     # vtkStaticCellLocator's buckets: of 1, 2, 4 and 10 (its default), 4 the fastest here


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


def time_rays(casts: dict, repeat: int = REPEAT) -> dict:
    """Rays per second of each ``cast(o, d) -> t`` of ``casts`` (``{name: (cast, o, d)}``), timed in alternation.

    Each is called once to warm up (on its first 100 rays: whatever a first call does once,
    caches, lazy arrays), then ``repeat`` rounds call each once, so that a drift of a shared
    machine's speed slows all alike. The best run is the speed a function reaches, the
    median how steady it is. Returns ``{name: {"rays", "rays_per_second",
    "rays_per_second_median", "t"}}``.
    """
    for cast, o, d in casts.values():
        cast(o[:100], d[:100])
    runs = {name: Runs() for name in casts}
    for _ in range(max(1, repeat)):
        for name, (cast, o, d) in casts.items():
            runs[name].add(lambda: cast(o, d))
    return {name: {"rays": len(casts[name][1]), "rays_per_second": len(casts[name][1]) / r.min,
                   "rays_per_second_median": len(casts[name][1]) / r.median, "t": r.result}
            for name, r in runs.items()}


def _trimesh(v, f, embree: bool):
    """trimesh's ray intersector (``embree``: the embreex one, else pure Python and NumPy): ``(build seconds, cast)``."""
    from trimesh import Trimesh

    if embree:
        from trimesh.ray.ray_pyembree import RayMeshIntersector      # ImportError without embreex
    else:
        from trimesh.ray.ray_triangle import RayMeshIntersector
    mesh = Trimesh(v, f, process=False)
    start = time.perf_counter()
    intersector = RayMeshIntersector(mesh)
    if embree:
        intersector._scene                 # embree's scene, built on first use
    else:
        mesh.triangles_tree                # its r-tree
    build = time.perf_counter() - start

    def cast(o, d):
        tri, ray, locations = intersector.intersects_id(o, d, multiple_hits=False, return_locations=True)
        t = np.full(len(o), np.inf)
        t[ray] = np.linalg.norm(locations - o[ray], axis=1)
        return t
    return build, cast


def _vtk(v, f, kind: str = "locator"):
    """VTK's ``vtkStaticCellLocator`` (``kind = "locator"``) or ``vtkOBBTree``: ``(build seconds, cast)``.

    Called as a knowledgeable Python user calls it: one ``IntersectWithLine`` per ray, with
    the signature that returns only the nearest hit (``t``, point, parametric coordinates,
    sub-id, cell id) for the locator, built with ``CELLS_PER_NODE`` cells per bucket, Python
    lists for the points, and each segment from the
    ray's origin to just past the mesh's bounding box (a ray that misses the box is not
    sent: VTK's cost grows with the segment's length).
    """
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import mutable, vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData, vtkStaticCellLocator
    from vtkmodules.vtkFiltersGeneral import vtkOBBTree

    points = vtkPoints()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(v, dtype=np.float64), deep=True))
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(f) + 1, 3, dtype=np.int64), deep=True),
                  numpy_to_vtkIdTypeArray(np.ascontiguousarray(f, dtype=np.int64).ravel(), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetPolys(cells)
    start = time.perf_counter()
    locator = vtkStaticCellLocator() if kind == "locator" else vtkOBBTree()
    if kind == "locator":
        locator.SetNumberOfCellsPerNode(CELLS_PER_NODE)
    locator.SetDataSet(poly)
    locator.BuildLocator()
    build = time.perf_counter() - start
    lo, hi = v.min(axis=0), v.max(axis=0)
    margin = 1e-6 * (1 + np.linalg.norm(hi - lo))

    def cast(o, d):
        t_in, t_out = box_span(o, d, lo, hi)
        sent = np.flatnonzero(t_in <= t_out)
        reach = t_out[sent] + margin
        ends = (o[sent] + reach[:, None] * d[sent]).tolist()
        starts = o[sent].tolist()
        t = np.full(len(o), np.inf)
        if kind == "locator":
            tt, x, pc, sub, cell = mutable(0.0), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], mutable(0), mutable(0)
            for j, a, b in zip(sent.tolist(), starts, ends):
                if locator.IntersectWithLine(a, b, 0.0, tt, x, pc, sub, cell):
                    t[j] = float(tt)
            t[sent] *= reach
        else:
            hits = vtkPoints()
            for j, a, b in zip(sent.tolist(), starts, ends):
                if locator.IntersectWithLine(a, b, hits, None) and hits.GetNumberOfPoints():
                    t[j] = np.linalg.norm(np.subtract(hits.GetPoint(0), a))
        return t
    return build, cast


def box_span(o, d, lo, hi):
    """``(t_in, t_out)`` of rays ``O + t D`` (N, 3) through the box ``lo .. hi`` (the slab test; ``t_in > t_out``: a miss)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = (lo - o) / d, (hi - o) / d
    t_in = np.nanmax(np.maximum(np.minimum(a, b), -np.inf), axis=1).clip(0)
    t_out = np.nanmin(np.maximum(a, b), axis=1)
    return t_in, t_out


# name: (the builder, the rays it is timed on at most: the slow ones get fewer)
PEERS = {
    "trimesh (embree)": (lambda v, f: _trimesh(v, f, embree=True), 100_000),
    "trimesh (no embree)": (lambda v, f: _trimesh(v, f, embree=False), 200),
    "vtkStaticCellLocator": (lambda v, f: _vtk(v, f, "locator"), 100_000),
    "vtkOBBTree": (lambda v, f: _vtk(v, f, "obb"), 1_000),
}


def peer_rows(v, f, o, d, repeat: int = REPEAT, peers=PEERS, t_ref=None, beside=None) -> dict:
    """Each peer built (imports and build outside the timed region), then all timed in alternation by :func:`time_rays`.

    ``beside``: more casts ``{name: (cast, o, d)}`` to time in the same alternation (rtref's).
    A peer that cannot be imported is reported ``{"unavailable": reason}``. With ``t_ref``
    (rtref's nearest ``t`` of the same rays), the agreement of hit or miss and of ``t``.
    """
    report, casts, builds = {}, dict(beside or {}), {}
    for name, (build, most) in peers.items():
        try:
            builds[name], cast = build(v, f)
        except ImportError as err:
            report[name] = {"unavailable": str(err)}
            continue
        m = min(most, len(o))
        casts[name] = (cast, o[:m], d[:m])
    for name, row in time_rays(casts, repeat).items():
        t = row.pop("t")
        report[name] = row
        if name not in builds:
            continue
        row["build_seconds"] = builds[name]
        if t_ref is not None:
            ref = t_ref[:len(t)]
            both = np.isfinite(t) & np.isfinite(ref)
            row["same_hit_or_miss"] = float(np.mean(np.isfinite(t) == np.isfinite(ref)))
            row["same_t_1e-6"] = (float(np.mean(np.abs(t[both] - ref[both]) <= 1e-6 * (1 + ref[both])))
                                  if both.any() else 1.0)
    return report


def side_by_side(n: int = 100_000, rays: int = 100_000, repeat: int = REPEAT, echo: bool = True) -> dict:
    """rtref's BVH, trimesh and VTK on one mesh and the same rays (fewer for the slow ones).

    Each is built outside the timed region, and all are timed in alternation by
    :func:`time_rays`; rtref's rows carry their ratio to the fastest peer that ran
    (``over_best_peer``) and to each (``over_peer``).
    """
    v, f = torus(n)
    o, d = rays_at(v, rays, seed=1)
    report = {"triangles": len(f)}
    bvh, build, build_peak = _peak(lambda: _bvh(v, f))
    ours = {}
    for name, dtype in (("rtref_bvh_f64", np.float64), ("rtref_bvh_f32", np.float32)):
        oo, dd = o.astype(dtype), d.astype(dtype)
        (_, _), _, peak = _peak(lambda: bvh.traverse(oo, dd))
        report[name] = {"build_seconds": build, "peak_mib": max(peak, build_peak)}
        ours[name] = (lambda a, b: bvh.traverse(a, b)[0], oo, dd)
    t_ref = bvh.traverse(o, d)[0]
    for name, row in peer_rows(v, f, o, d, repeat, t_ref=t_ref, beside=ours).items():
        report[name] = report.get(name, {}) | row
    ran = {k: r["rays_per_second"] for k, r in report.items() if k in PEERS and "rays_per_second" in r}
    if ran:
        best = max(ran, key=ran.get)
        report["best_peer"] = best
        for name in ("rtref_bvh_f64", "rtref_bvh_f32"):
            ours = report[name]["rays_per_second"]
            report[name]["over_best_peer"] = ours / ran[best]
            report[name]["over_peer"] = {peer: ours / speed for peer, speed in ran.items()}
    if echo:
        _print_side_by_side(report)
    return report


def _print_side_by_side(report):
    print(f"side by side on a torus of {report['triangles']:,} triangles, the same rays "
          f"(timed in alternation after a warm-up: the best run, the median in brackets; builds apart):", flush=True)
    for name, row in report.items():
        if not isinstance(row, dict):
            continue
        if "unavailable" in row:
            print(f"  {name:<24} unavailable: {row['unavailable']}", flush=True)
            continue
        extra = (f"  hit/miss as rtref {row['same_hit_or_miss']:.4f}, t within 1e-6 {row['same_t_1e-6']:.4f}"
                 if "same_hit_or_miss" in row else "")
        if "over_best_peer" in row:
            extra += f"  {row['over_best_peer']:.2f}x the best peer ({report['best_peer']})"
            if "vtkStaticCellLocator" in row["over_peer"] and report["best_peer"] != "vtkStaticCellLocator":
                extra += f", {row['over_peer']['vtkStaticCellLocator']:.2f}x vtkStaticCellLocator"
        print(f"  {name:<24} {row['rays_per_second'] / 1e3:9.2f}k rays/s "
              f"({row['rays_per_second_median'] / 1e3:.2f}k; {row['rays']} rays)  "
              f"build {row['build_seconds']:7.3f} s{extra}", flush=True)


def run_mesh_bench(quick: bool = False, echo: bool = True, repeat: int = REPEAT) -> dict:
    """Both parts; ``quick``: sizes up to 100k and 20k rays."""
    sizes = SIZES[:3] if quick else SIZES
    rays = 20_000 if quick else 100_000
    return {"scaling": scaling(sizes, rays, echo),
            "side_by_side": side_by_side(rays=rays, repeat=repeat, echo=echo)}
