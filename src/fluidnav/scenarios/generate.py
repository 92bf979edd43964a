"""Random scenarios for statistics: encounters with moving obstacles, static fields.

Every generator takes a ``numpy.random.Generator`` and returns a :class:`Scenario`; the same
seed gives the same scenes.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..obstacles import (
    Obstacle,
    circle,
    cone,
    cuboid,
    cylinder,
    ellipse,
    ellipsoid,
    sphere,
    superquadric,
)
from ..sim.config import Scenario, VehicleParams

__all__ = ["moving_encounter", "moving_encounters", "CLUTTER_SHAPES", "clutter_scene",
           "clutter_scenes"]


def moving_encounter(
    rng: np.random.Generator,
    *,
    n_obstacles: int | None = None,
    length_m: float = 120.0,
    detect_m: float = 40.0,
    dims: int = 3,
    rocks: int = 0,
    rock_rng: np.random.Generator | None = None,
    base: Scenario | None = None,
) -> Scenario:
    """A straight transit crossed by one to five moving obstacles on collision courses.

    Each obstacle is slower than the vehicle (0.2 to 0.9 of its speed), aims at a point of the
    straight start-goal line at about the time the vehicle gets there (so that, unavoided,
    most would hit), and is at least ``detect_m`` from the vehicle whenever the sensor first
    sees it (it starts at least that far, and nearer than the sensor range only if it starts
    in view).

    ``dims=2`` gives the same scenes seen from above (circles and ellipses in the plane of
    the start and goal): the random draws are the same, only the depth is dropped.

    ``rocks`` static obstacles (rocks of radius 2 to 6 m and pillars 30 m tall; circles in
    2-D) stand within 12 m of the track, at least their radius plus 8 m from the start and
    the goal. They are drawn from ``rock_rng`` (default ``rng``, after the moving ones);
    :func:`moving_encounters` gives them a stream of their own, so that its scenes have the
    same moving obstacles with or without rocks.
    """
    if dims not in (2, 3):
        raise ScenarioError(f"dims: must be 2 or 3, got {dims}")
    if not (isinstance(rocks, int) and 0 <= rocks <= 100):
        raise ScenarioError(f"rocks: must be an integer from 0 to 100, got {rocks!r}")
    sc = base if base is not None else Scenario(vehicle=VehicleParams())
    u = sc.vehicle.speed_mps
    start = np.array([0.0, 0.0, 20.0])
    goal = np.array([length_m, 0.0, 20.0])
    k = int(rng.integers(1, 6)) if n_obstacles is None else n_obstacles
    obstacles: list[Obstacle] = []
    for i in range(k):
        for _ in range(200):
            s = float(rng.uniform(0.3, 0.85)) * length_m  # where on the line they meet
            t_meet = s / u * float(rng.uniform(0.85, 1.15))
            speed = u * float(rng.uniform(0.2, 0.9))
            # heading of the obstacle: anywhere but along the vehicle's own track from behind
            az = float(rng.uniform(-math.pi, math.pi))
            el = float(rng.uniform(-0.25, 0.25))
            vel = speed * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                                    -math.sin(el)])
            meet = np.array([s, float(rng.uniform(-1.5, 1.5)), 20.0 + float(rng.uniform(-1, 1))])
            c0 = meet - vel * t_meet
            if np.linalg.norm(c0 - start) >= detect_m + 6.0 and 6.0 < c0[2] < 40.0:
                break
        size = float(rng.uniform(1.0, 4.0))
        yaw = math.atan2(vel[1], vel[0])
        if rng.random() < 0.5:
            obstacles.append(
                sphere(tuple(c0), size, velocity=tuple(vel), id=f"m{i}") if dims == 3 else
                circle(tuple(c0[:2]), size, velocity=tuple(vel[:2]), id=f"m{i}"))
        elif dims == 3:
            obstacles.append(ellipsoid(tuple(c0), (2.0 * size, size, size),
                                       orientation=(yaw, 0.0, 0.0), velocity=tuple(vel),
                                       id=f"m{i}"))
        else:
            obstacles.append(ellipse(tuple(c0[:2]), (2.0 * size, size),
                                     orientation=(yaw, 0.0, 0.0), velocity=tuple(vel[:2]),
                                     id=f"m{i}"))
    rr = rng if rock_rng is None else rock_rng
    for j in range(rocks):
        for _ in range(100):
            c = np.array([rr.uniform(0.12, 0.88) * length_m, rr.uniform(-12.0, 12.0),
                          rr.uniform(14.0, 26.0)])
            radius = float(rr.uniform(2.0, 6.0))
            if min(np.linalg.norm(c - start), np.linalg.norm(c - goal)) > radius + 8.0:
                break
        pillar = bool(rr.random() < 0.4)
        if dims == 2:
            obstacles.append(circle(tuple(c[:2]), radius, id=f"s{j}"))
        elif pillar:
            obstacles.append(cylinder(tuple(c), radius, 30.0, id=f"s{j}"))
        else:
            obstacles.append(sphere(tuple(c), radius, id=f"s{j}"))
    if dims == 2:
        start, goal = start[:2], goal[:2]
    return replace(
        sc, name="moving-encounter", dims=dims, start=tuple(start), goal=tuple(goal),
        t_max_s=3.0 * length_m / u, obstacles=tuple(obstacles),
    )


def moving_encounters(seed: int, count: int, **kw: float | int) -> list[Scenario]:
    """``count`` scenes of :func:`moving_encounter` from one seed (rocks from a second stream)."""
    rng = np.random.default_rng(seed)
    rock_rng = np.random.default_rng([seed, 1])
    return [moving_encounter(rng, rock_rng=rock_rng, **kw)  # type: ignore[arg-type]
            for _ in range(count)]


CLUTTER_SHAPES = ("sphere", "ellipsoid", "cylinder", "cone", "cuboid", "superquadric")
"""The shapes of :func:`clutter_scene`, drawn with equal odds."""


def _clutter_obstacle(rng: np.random.Generator, kind: str, center: tuple[float, ...],
                      orientation: tuple[float, float, float], ident: str,
                      size_m: tuple[float, float]) -> Obstacle:
    """One rotated obstacle of ``kind`` and a size in ``size_m`` (plates and pillars among
    them)."""
    size = float(rng.uniform(*size_m))
    kw: dict[str, Any] = {"orientation": orientation, "id": ident}
    if kind == "sphere":
        return sphere(center, size, **kw)
    if kind == "ellipsoid":
        return ellipsoid(center, (size, size * rng.uniform(0.3, 1.0), size * rng.uniform(0.2, 1.0)),
                         **kw)
    if kind == "cylinder":
        return cylinder(center, size * float(rng.uniform(0.1, 0.6)),
                        size * float(rng.uniform(1.0, 5.0)), **kw)
    if kind == "cone":
        return cone(center, size, size * float(rng.uniform(0.5, 2.0)), **kw)
    if kind == "cuboid":
        return cuboid(center, (size, size * rng.uniform(0.05, 1.0), size * rng.uniform(0.1, 1.0)),
                      **kw)
    return superquadric(center, (size, size * rng.uniform(0.3, 1.0), size * rng.uniform(0.3, 1.0)),
                        tuple(float(e) for e in rng.uniform(0.6, 3.0, 3)), **kw)


def clutter_scene(
    rng: np.random.Generator,
    *,
    n_obstacles: int | None = None,
    spread_m: tuple[float, float] = (3.0, 2.0),
    size_m: tuple[float, float] = (1.5, 8.0),
    length_m: tuple[float, float] = (60.0, 150.0),
    base: Scenario | None = None,
) -> Scenario:
    """A static scene of 1 to 20 mixed, rotated shapes between a start and a goal 60-150 m apart.

    The shapes (:data:`CLUTTER_SHAPES`, equal odds; sizes in ``size_m``: the largest semi-axis,
    radius or half extent; thin plates, pillars and elongated ones among them) stand along the
    straight start-goal line: from 10 % to 90 % of the way, and off it normally distributed
    with the standard deviations ``spread_m`` (sideways, up and down), so that they overlap into
    clusters and walls. Each has a random orientation (yaw, pitch and roll uniform). The start
    and the goal are clear: outside every planning envelope (the envelope grown by the
    vehicle's radius and the planner's safety margin) by at least the vehicle's turning radius
    and 2 m, so that it can turn away from whatever it heads for at either end; an obstacle
    that would not leave them so is drawn again. The vehicle starts heading for the goal;
    ``t_max_s`` is four times the straight transit. ``length_m``: the range of the start-goal
    distance (shorter scenes hold the same shapes closer together).

    Examples
    --------
    >>> sc = clutter_scene(np.random.default_rng(1))
    >>> 1 <= len(sc.obstacles) <= 20, 60.0 <= math.dist(sc.start, sc.goal) <= 151.0
    (True, True)
    """
    sc = base if base is not None else Scenario(vehicle=VehicleParams())
    grow = sc.vehicle.radius_m + sc.planner.safety_margin_m
    room = sc.vehicle.speed_mps / sc.vehicle.max_yaw_rate + 2.0  # the turning radius and 2 m
    length = float(rng.uniform(*length_m))
    start = np.array([0.0, 0.0, 20.0])
    goal = np.array([length, 0.0, 20.0 + float(rng.uniform(-5.0, 5.0))])
    k = int(rng.integers(1, 21)) if n_obstacles is None else n_obstacles
    obstacles: list[Obstacle] = []
    for i in range(k):
        for _ in range(100):
            kind = CLUTTER_SHAPES[int(rng.integers(len(CLUTTER_SHAPES)))]
            f = float(rng.uniform(0.1, 0.9))
            center = start + f * (goal - start) + np.array(
                [0.0, float(rng.normal(0.0, spread_m[0])), float(rng.normal(0.0, spread_m[1]))])
            orientation = (float(rng.uniform(-math.pi, math.pi)),
                           float(rng.uniform(-math.pi / 2, math.pi / 2)),
                           float(rng.uniform(-math.pi, math.pi)))
            o = _clutter_obstacle(rng, kind, tuple(float(c) for c in center), orientation,
                                  f"{kind}{i}", size_m)
            planning = o.grown(grow)
            if min(float(planning.distance(start)), float(planning.distance(goal))) >= room:
                obstacles.append(o)
                break
    return replace(
        sc, name="clutter", dims=3, start=tuple(start), goal=tuple(goal), heading=0.0, pitch=0.0,
        t_max_s=4.0 * length / sc.vehicle.speed_mps, obstacles=tuple(obstacles),
    )


def clutter_scenes(seed: int, count: int, *, first: int = 0, **kw: Any) -> list[Scenario]:
    """Scenes ``first`` to ``first + count - 1`` of :func:`clutter_scene` for ``seed``.

    Each scene draws from its own generator, seeded by ``(seed, index)``: scene ``i`` is the
    same whichever scenes are drawn with it, and costs nothing to reach.

    Examples
    --------
    >>> clutter_scenes(13, 1, first=7) == clutter_scenes(13, 8)[7:]
    True
    """
    return [clutter_scene(np.random.default_rng((seed, i)), **kw)
            for i in range(first, first + count)]
