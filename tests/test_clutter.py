"""Dense static clutter (issue 13): the default planner reaches every goal, clear of every solid
and outside every envelope; the scenes are what they claim. ``benchmarks/bench_clutter.py``
runs 2000 of them (60-150 m) with the default planner and the plain IFDS; this runs 200
shorter ones (40-60 m: the same shapes closer together, and a quarter of the time)."""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from fluidnav.scenarios.generate import CLUTTER_SHAPES, clutter_scenes
from fluidnav.sim.config import Scenario
from fluidnav.sim.episode import run_episode

SEED, COUNT, LENGTH_M = 13, 200, (40.0, 60.0)


def _run(index: int) -> tuple[int, str, float, float]:
    sc = clutter_scenes(SEED, 1, first=index, length_m=LENGTH_M)[0]
    r = run_episode(sc)  # the default planner and vehicle: hybrid + rolling + MPC
    assert r.envelope_clearance is not None
    return index, r.status, float(np.min(r.clearance)), float(np.min(r.envelope_clearance))


def test_the_default_planner_reaches_every_goal_in_200_clutter_scenes() -> None:
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_run, range(COUNT), chunksize=4))
    failed = [(i, s, round(c, 3), round(e, 3)) for i, s, c, e in results
              if s != "reached" or not c > 0.0 or not e >= 0.0]
    assert not failed
    # and it keeps (nearly) all of its 1-m planning margin: 0.98 m at the least when measured
    assert min(e for _, _, _, e in results) > 0.9


def test_clutter_scenes_are_what_they_claim() -> None:
    scenes = clutter_scenes(SEED, 60)
    counts = [len(sc.obstacles) for sc in scenes]
    assert min(counts) >= 1 and max(counts) <= 20 and len(set(counts)) > 10
    shapes = {o.shape for sc in scenes for o in sc.obstacles}
    assert shapes == set(CLUTTER_SHAPES)
    for sc in scenes:
        assert isinstance(sc, Scenario) and sc.dims == 3 and not any(
            o.is_moving for o in sc.obstacles)
        assert 60.0 <= math.dist(sc.start, sc.goal) <= 151.0
        room = sc.vehicle.speed_mps / sc.vehicle.max_yaw_rate + 2.0
        grow = sc.vehicle.radius_m + sc.planner.safety_margin_m
        for o in sc.obstacles:
            planning = o.grown(grow)
            assert float(planning.distance(sc.start)) >= room
            assert float(planning.distance(sc.goal)) >= room
        assert any(o.orientation != (0.0, 0.0, 0.0) for o in sc.obstacles)
    # the same seed, the same scenes
    assert clutter_scenes(SEED, 3)[2] == scenes[2]
