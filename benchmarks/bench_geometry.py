"""Time the true surface distance, the planning-envelope growth and the bounding radius.

Run: ``.venv/bin/python benchmarks/bench_geometry.py [--points 10000] [--repeats 5]``

Distance: the numba kernel ``distance_local_one`` (what the simulator calls for the few nearest
obstacles every step) looped over ``--points`` obstacle-frame points in numba; printed is the
median over ``--repeats`` batches of the time per point-obstacle pair, for points outside the
envelope within a few of its sizes (the usual case), far away (1e3-1e6 m) and inside. Also the
cost of one call of the Python wrapper ``surface_distance`` on a single point.

Growth and bounding radius: the median time of one call of ``grown_semi_axes`` (by 0.1 m and
1 m) and of ``bounding_radius`` for each shape. Times are wall-clock and CPU (process) time; on
a busy machine the CPU time leaves out the time the process waited.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from fluidnav.geometry import (
    _distance_many,
    bounding_radius,
    grown_semi_axes,
    surface_distance,
)
from fluidnav.obstacles import cone, cuboid, cylinder, ellipsoid, sphere, superquadric

ORIGIN = (0.0, 0.0, 0.0)
SHAPES = {
    "sphere": sphere(ORIGIN, 3.0),
    "cuboid": cuboid(ORIGIN, (3.0, 2.0, 1.0)),
    "cone": cone(ORIGIN, 2.0, 4.0),
    "cylinder": cylinder(ORIGIN, 1.5, 6.0),
    "ellipsoid 20x0.3": ellipsoid(ORIGIN, (20.0, 0.3, 0.3)),
    "superquadric": superquadric(ORIGIN, (3.0, 2.0, 1.0), (0.7, 1.5, 3.0)),
}


def _points(kind: str, axes: np.ndarray, exps: np.ndarray, n: int,
            rng: np.random.Generator) -> np.ndarray:
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    if kind == "near":
        radius = rng.uniform(1.05, 4.0, (n, 1)) * float(np.max(axes)) * 1.2
        pts = dirs * radius
    elif kind == "far":
        pts = dirs * np.exp(rng.uniform(np.log(1e3), np.log(1e6), (n, 1)))
    else:
        pts = rng.uniform(-1.0, 1.0, (n, 3)) * axes * 0.55
    g = np.sum(np.abs(pts / axes) ** (2 * exps), axis=1)
    keep = g < 1.0 if kind == "inside" else g > 1.0
    return np.ascontiguousarray(pts[keep])


def _timed(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``fn()``."""
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return statistics.median(walls), statistics.median(cpus)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)

    print("distance per point-obstacle pair, us (median of batches; wall / cpu)")
    print(f"{'shape':18s} {'near outside':>15s} {'far outside':>15s} {'inside':>15s}")
    for name, ob in SHAPES.items():
        axes, exps = np.array(ob.semi_axes), np.array(ob.exponents)
        cells = []
        for kind in ("near", "far", "inside"):
            pts = _points(kind, axes, exps, args.points, rng)
            out = np.empty(len(pts))
            _distance_many(pts[:10], axes, exps, out[:10])  # compile / load the cache

            def batch(p: np.ndarray = pts, o: np.ndarray = out, a: np.ndarray = axes,
                      e: np.ndarray = exps) -> None:
                _distance_many(p, a, e, o)

            wall, cpu = _timed(batch, args.repeats)
            cells.append(f"{wall / len(pts) * 1e6:6.2f} / {cpu / len(pts) * 1e6:6.2f}")
        print(f"{name:18s} {cells[0]:>15s} {cells[1]:>15s} {cells[2]:>15s}")

    ob = SHAPES["cuboid"]
    one = np.array([5.0, 1.0, 0.5])
    wall, cpu = _timed(lambda: [surface_distance(one, ob.semi_axes, ob.exponents)
                                for _ in range(1000)], args.repeats)
    print(f"\nsurface_distance() on one point (Python wrapper, cuboid): "
          f"{wall * 1e3:.2f} / {cpu * 1e3:.2f} us per call")

    print("\ngrown_semi_axes and bounding_radius, ms per call (median; wall / cpu)")
    print(f"{'shape':18s} {'grow 0.1 m':>15s} {'grow 1 m':>15s} {'bounding_radius':>17s}")
    for name, ob in SHAPES.items():
        axes, exps = np.array(ob.semi_axes), np.array(ob.exponents)
        grown_semi_axes(axes, exps, 0.5)  # compile / load the cache
        bounding_radius(axes, exps)
        cells = []
        for d in (0.1, 1.0):
            wall, cpu = _timed(lambda d=d, a=axes, e=exps: grown_semi_axes(a, e, d),
                               args.repeats)
            cells.append(f"{wall * 1e3:6.2f} / {cpu * 1e3:6.2f}")
        wall, cpu = _timed(lambda a=axes, e=exps: [bounding_radius(a, e) for _ in range(100)],
                           args.repeats)
        cells.append(f"{wall * 10:7.4f} / {cpu * 10:7.4f}")
        print(f"{name:18s} {cells[0]:>15s} {cells[1]:>15s} {cells[2]:>17s}")


if __name__ == "__main__":
    main()
