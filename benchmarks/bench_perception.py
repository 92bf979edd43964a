"""Speed of the sonar's perception: one cycle with 20 objects in view.

Run: ``.venv/bin/python benchmarks/bench_perception.py [--pings 600]``

The scene: 20 spheres (radius 1 to 3 m, half of them moving at up to 1 m/s) spread over the
default fan (130 deg x 20 deg, 60 m) 15 to 55 m ahead of a vehicle cruising at 1.5 m/s with a
slow weave, and the default clutter (5 false returns a ping). The pings are cast first; then
every ping is timed through

- perception: ``ObstacleTracker.update`` (clustering, association, both filters, motion test,
  envelopes, confirmation and deletion) and ``ObstacleTracker.report`` (the planning rows);
- ping: the fan's ray cast and draws (``Fan.ping``), for comparison;

after a warm-up of 3 s of pings that confirms the tracks. Prints the median and 95th
percentile in microseconds, one line each (the perception also in thread CPU time, which a
busy machine disturbs less than the wall clock), and the mean number of returns and confirmed
tracks, on one core.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from fluidnav.obstacles import sphere  # noqa: E402
from fluidnav.sensing import SonarConfig  # noqa: E402
from fluidnav.sensing.perception import SonarSensor  # noqa: E402
from fluidnav.sim.world import World  # noqa: E402
from fluidnav.vehicles import Navigation  # noqa: E402

OBJECTS, DT, WARMUP = 20, 0.1, 30


def scene(rng: np.random.Generator) -> World:
    """20 spheres in the default fan ahead of the start, half of them moving."""
    obs = []
    for k in range(OBJECTS):
        r = rng.uniform(15.0, 55.0)
        az = rng.uniform(-0.45, 0.45) * math.radians(130.0)
        z = 20.0 + rng.uniform(-0.1, 0.1) * r
        vel = (0.0, 0.0, 0.0)
        if k % 2:
            a = rng.uniform(-math.pi, math.pi)
            vel = (math.cos(a) * rng.uniform(0.3, 1.0), math.sin(a) * rng.uniform(0.3, 1.0),
                   0.0)
        obs.append(sphere((r * math.cos(az), r * math.sin(az), z), rng.uniform(1.0, 3.0),
                          velocity=vel, id=f"o{k}"))
    return World(obs, 3, grow_m=1.5)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pings", type=int, default=600)
    args = ap.parse_args()
    rng = np.random.default_rng(12)
    world = scene(rng)
    sonar = SonarSensor(SonarConfig(), dims=3, grow_m=1.5)
    fan, tracker = sonar.fan, sonar.tracker
    n = WARMUP + args.pings
    navs, pings, ping_s = [], [], np.empty(n)
    for j in range(n):
        t = DT * j
        psi = math.radians(3.0) * math.sin(0.3 * t)
        navs.append(Navigation(np.array([0.5 * t, 0.0, 20.0]), np.array([1.5, 0.0, 0.0]),
                               psi, 0.0, 0.0, 0.0, 1.5))
        t0 = time.perf_counter()
        pings.append(fan.ping(world, navs[j], t, rng))
        ping_s[j] = time.perf_counter() - t0
    cycle, cpu = np.empty(n), np.empty(n)
    tracks = np.empty(n)
    for j, (nav, p) in enumerate(zip(navs, pings, strict=True)):
        t0, c0 = time.perf_counter(), time.thread_time()
        tracker.update(p.t, p.world, p.ranges, p.ia, p.ie, p.var, fan.view(nav))
        oset, _ = tracker.report(p.t, nav.position, 60.0, 1.5)
        cycle[j], cpu[j] = time.perf_counter() - t0, time.thread_time() - c0
        tracks[j] = len(oset)
    returns = np.mean([len(p.ranges) for p in pings[WARMUP:]])
    for name, s in (("perception (update + report)", cycle[WARMUP:]),
                    ("perception, thread CPU", cpu[WARMUP:]),
                    ("ping (ray cast + draws)", ping_s[WARMUP:])):
        us = s * 1e6
        print(f"{name:<30} median {np.median(us):8.1f} us   p95 {np.percentile(us, 95):8.1f} us")
    print(f"{'':<30} {returns:.0f} returns and {np.mean(tracks[WARMUP:]):.1f} confirmed tracks "
          f"a ping on average, {OBJECTS} objects in view")


if __name__ == "__main__":
    main()
