"""Speed of the interfered flow (issue 2). Prints one line per figure.

Run: .venv/bin/python benchmarks/bench_flow.py
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from _timing import per_call  # noqa: E402
from baseline_numpy import ubar_baseline  # noqa: E402
from fluidnav import FlowParams, ObstacleSet, cuboid, sphere, ubar  # noqa: E402
from fluidnav.flow import ubar_many_into, ubar_point_into  # noqa: E402
from fluidnav.sim.world import World  # noqa: E402


def scene(k: int, rng: np.random.Generator) -> ObstacleSet:
    obs = [
        sphere(rng.uniform(10, 90, 3), rng.uniform(1, 5)) if i % 2
        else cuboid(rng.uniform(10, 90, 3), rng.uniform(1, 4, 3), orientation=rng.uniform(-1, 1, 3))
        for i in range(k)
    ]
    return ObstacleSet.from_obstacles(obs)


def main() -> None:
    rng = np.random.default_rng(0)
    prm = FlowParams(speed=1.5).array
    p = np.array([0.0, 1.0, 2.0])
    g = np.array([100.0, 0.0, 0.0])
    out = np.empty(3)
    print("flow: one point, numba kernel ubar_point_into (median of 7 x 20000 calls)")
    for k in (10, 20, 100):
        data = np.ascontiguousarray(scene(k, rng).data)
        t = per_call(lambda data=data: ubar_point_into(p, g, data, prm, out), number=20000)
        print(f"  ubar one point, {k:3d} obstacles: {np.median(t) * 1e6:7.2f} us")
    params = FlowParams(speed=1.5)
    oset = scene(10, rng)
    t = per_call(lambda: ubar(p, g, oset, params), number=5000)
    print(f"  ubar() public function with checks, 10 obstacles: {np.median(t) * 1e6:.2f} us")

    print("flow: many points, one core")
    pts = rng.uniform(0, 100, (200_000, 3))
    res = np.empty_like(pts)
    for k in (10, 50):
        data = np.ascontiguousarray(scene(k, rng).data)
        t = per_call(lambda data=data: ubar_many_into(pts, g, data, prm, res), number=1, repeat=3)
        rate = len(pts) * k / np.median(t)
        print(f"  {k} obstacles x {len(pts)} points: {rate / 1e6:.1f} M point-obstacle evals/s")

    print("flow: against the plain numpy baseline (benchmarks/baseline_numpy.py), 20 obstacles")
    oset = scene(20, rng)
    data = np.ascontiguousarray(oset.data)
    args = (oset.centers, oset.semi_axes, oset.exponents, oset.rotations, oset.velocities)
    t_base = per_call(lambda: ubar_baseline(p, g, *args, speed=1.5), number=200)
    t_fast = per_call(lambda: ubar_point_into(p, g, data, prm, out), number=20000)
    fast = np.empty(3)
    ubar_point_into(p, g, data, prm, fast)
    agree = np.allclose(fast, ubar_baseline(p, g, *args, speed=1.5), rtol=1e-9)
    print(f"  baseline {np.median(t_base) * 1e6:.0f} us, kernel {np.median(t_fast) * 1e6:.2f} us:"
          f" {np.median(t_base) / np.median(t_fast):.0f}x faster (same answer: {agree})")

    print("flow: cost per point with 10 known obstacles as the world grows (k-d tree culling)")
    for n_world in (10, 1_000, 100_000):
        # the known 10 lie near the vehicle; the rest fill a 20 km square
        near = [sphere((20.0 + 8 * i, (-1) ** i * 6.0, 0.0), 2.0) for i in range(10)]
        far_c = rng.uniform([-10_000, -10_000, -50], [10_000, 10_000, 50], (n_world - 10, 3))
        far_c = far_c[np.linalg.norm(far_c[:, :2], axis=1) > 500]
        far = [sphere(c, 2.0) for c in far_c]
        world = World(near + far, 3)
        pos = np.array([0.0, 0.0, 0.0])

        def cycle(world: World = world, pos: np.ndarray = pos) -> None:
            idx = world.within(pos, 0.0, 120.0)
            known = world.planning_set(idx, 0.0)
            ubar_point_into(pos, g, known.data, prm, out)

        t = per_call(cycle, number=2000)
        known = len(world.within(pos, 0.0, 120.0))
        print(f"  world {len(world):6d} obstacles ({known} known): {np.median(t) * 1e6:6.1f} us"
              " per point (cull + stack + flow)")


if __name__ == "__main__":
    main()
