"""The perception's motion test and coasting: a vessel moving along its own length is found to
move, and one passing abeam of the forward-looking sonar is kept while it is near."""

from __future__ import annotations

import math

import numpy as np

from fluidnav.obstacles import ellipsoid, sphere
from fluidnav.sensing import SonarConfig
from fluidnav.sensing.perception import SonarSensor
from fluidnav.sim.world import World
from fluidnav.vehicles import Navigation


def _nav(t: float) -> Navigation:
    """The vehicle cruising north at 1.5 m/s at 20 m depth."""
    return Navigation(np.array([1.5 * t, 0.0, 20.0]), np.array([1.5, 0.0, 0.0]), 0.0, 0.0,
                      0.0, 0.0, 1.5)


def _run(world: World, seconds: float, seed: int) -> list[tuple[float, np.ndarray,
                                                               np.ndarray]]:
    """Ping ``world`` from the cruising vehicle; per ping: t, the reported rows' obstacle
    (the truth, for the test) and their velocities."""
    sonar = SonarSensor(SonarConfig(), dims=3, grow_m=1.5)
    rng = np.random.default_rng(seed)
    out = []
    for j in range(int(seconds / 0.1)):
        t = 0.1 * j
        seen = sonar.sense(world, _nav(t), t, rng)
        out.append((t, seen.index, seen.obstacles.velocities))
    return out


def test_a_vessel_moving_along_its_length_on_a_collision_course_is_found_to_move() -> None:
    """A 13 m vessel at 1.15 m/s along its own length, at a constant bearing of about 35 deg
    (it would meet the vehicle 40 s on): seen from the side it leaves little free space
    behind it, but it fills what the sonar saw free in front of it; it is reported moving at
    its speed long before it is near (7/227 of the encounters under the sonar, where it was
    taken to be at rest and hit the vehicle from abeam)."""
    v = np.array([0.21, -1.13, 0.0])
    start = np.array([60.0, 0.0, 20.0]) - 40.0 * v
    vessel = ellipsoid(tuple(start), (6.5, 3.3, 3.3),
                       orientation=(math.atan2(v[1], v[0]), 0.0, 0.0), velocity=tuple(v))
    for seed in (0, 1):
        rows = _run(World([vessel], 3, 1.5), 25.0, seed)
        moving = [t for t, index, vel in rows
                  if np.any((index == 0) & (np.linalg.norm(vel[:, :2], axis=1) > 0.8))]
        assert moving, seed
        assert moving[0] < 15.0, (seed, moving[0])  # more than 25 s before they would meet


def test_a_vessel_passing_abeam_is_kept_while_near() -> None:
    """A vessel overtaken to starboard leaves the 130 deg fan and passes abeam, then astern;
    its track coasts on at its estimated velocity while it is within half the range, longer
    than coast_s (7/126: dropped 21 m off, met again as a new track at rest, hit from the
    side)."""
    start, v = np.array([40.0, 25.0]), np.array([0.7, -0.3])
    vessel = sphere((*start, 20.0), 2.5, velocity=(*v, 0.0))
    rows = _run(World([vessel], 3, 1.5), 80.0, 3)
    seen = []
    for t, index, _vel in rows:
        rel = start + v * t - np.array([1.5 * t, 0.0])
        bearing = math.degrees(math.atan2(rel[1], rel[0]))
        seen.append((t, bearing, float(np.hypot(*rel)), bool(np.any(index == 0))))
    in_fan = [t for t, b, r, rep in seen if rep and b < 60.0]
    assert in_fan
    abeam = [t for t, b, r, rep in seen if rep and b > 100.0 and r < 30.0]
    assert abeam and abeam[-1] - in_fan[-1] > 25.0  # unseen longer than coast_s (20 s)
