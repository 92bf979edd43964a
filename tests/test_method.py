"""The full method (issue 4): why each part is there, shown on built-ins and random scenes."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

from fluidnav.bench.suite import with_method
from fluidnav.errors import ScenarioError
from fluidnav.metrics import episode_metrics
from fluidnav.scenarios.generate import moving_encounters
from fluidnav.scenarios.load import builtin_names, load_builtin
from fluidnav.sim.config import Scenario, VehicleParams
from fluidnav.sim.episode import run_episode

BUILTINS = builtin_names()


@pytest.mark.parametrize("name", BUILTINS)
def test_every_builtin_reaches_within_the_vehicle_limits(name: str) -> None:
    """The default method (hybrid, rolling, MPC) on every built-in: reached, clear, in limits."""
    sc = load_builtin(name).scenario
    r = run_episode(sc)
    m = episode_metrics(r)
    v = sc.vehicle
    assert m["status"] == "reached", m
    assert m["min_clearance_m"] is None or m["min_clearance_m"] > 0
    assert np.max(np.abs(r.r)) <= v.max_yaw_rate * (1 + 1e-12)
    assert np.max(np.abs(r.q)) <= v.max_pitch_rate * (1 + 1e-12)
    assert np.max(np.abs(r.theta)) <= v.max_pitch * (1 + 1e-12)
    assert m["constraint_violations"] == 0


def test_standing_point_stalls_with_fixed_coefficients_and_passes_with_rolling() -> None:
    sc = load_builtin("standing-point").scenario
    assert sc.planner.flow.sigma0 == 0.0
    # the point vehicle follows the flow exactly: it stops at the standing point, and the run
    # ends stalled, naming the rock, after stall_s without progress
    point = replace(sc, vehicle=replace(sc.vehicle, model="point"), t_max_s=300.0)
    for method in ("ifds", "ifds-fixed"):
        stalled = run_episode(with_method(point, method))
        assert stalled.status == "stalled", method
        assert stalled.reason.startswith("no progress towards the goal for 180 s")
        assert stalled.reason.endswith("blocked by 'rock'")
        assert np.linalg.norm(stalled.position[-1] - stalled.position[-100]) < 0.05
        assert stalled.position[-1][0] < 50.0 - 8.0  # in front of the rock
    # the kinematic vehicle cannot stop: it runs on into the rock
    assert run_episode(with_method(sc, "ifds")).status != "reached"
    for method in ("ifds+rolling", "hybrid"):
        r = run_episode(with_method(sc, method))
        assert r.status == "reached", method
        assert float(np.min(r.clearance)) > 0


def test_sudden_obstacle_needs_the_rolling_optimiser() -> None:
    sc = load_builtin("sudden").scenario
    fixed = episode_metrics(run_episode(with_method(sc, "ifds")))
    assert fixed["status"] == "collided"
    full = episode_metrics(run_episode(with_method(sc, "hybrid")))
    assert full["status"] == "reached"
    assert full["min_clearance_m"] > 0


def _encounter(scenario: Scenario) -> tuple[str, float]:
    r = run_episode(with_method(scenario, "hybrid"))
    return r.status, float(np.min(r.clearance))


# the 300 scenes, and scenes of another seed that once went wrong, pinned after the fix
# (seed 11: scene 2 collided before the turn-aware check, scene 17 timed out racing a fast
# crossing obstacle before the evasion stopped bending round moving envelopes)
ENCOUNTERS = (7, 300)
PINNED = [(11, 2), (11, 17)]


def test_hybrid_never_collides_in_300_random_encounters() -> None:
    """1 to 5 moving obstacles, each slower than the vehicle, seen >= 40 m away: all reached.

    With seed 7, 19 of these 300 scenes collided at one time or another while the planner was
    built (9, 12, 13, 28, 55, 84, 100, 102, 142, 156, 215, 218, 227, 231, 241, 246, 249, 260,
    275); all of them are in this run.
    """
    scenes = moving_encounters(*ENCOUNTERS)
    for seed, index in PINNED:
        scenes.append(moving_encounters(seed, index + 1)[index])
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_encounter, scenes, chunksize=8))
    labels = [(ENCOUNTERS[0], i) for i in range(ENCOUNTERS[1])] + PINNED
    failed = [(job, s, round(c, 2)) for job, (s, c) in zip(labels, results, strict=True)
              if s != "reached" or c <= 0.0]
    assert not failed


def test_hybrid_never_collides_in_random_encounters_in_the_plane() -> None:
    """The first 100 of those scenes seen from above (circles and ellipses, 2-D vehicle)."""
    scenes = moving_encounters(ENCOUNTERS[0], 100, dims=2)
    assert all(sc.dims == 2 for sc in scenes)
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_encounter, scenes, chunksize=8))
    failed = [(i, s, round(c, 2)) for i, (s, c) in enumerate(results)
              if s != "reached" or c <= 0.0]
    assert not failed


@pytest.mark.parametrize("dims, count", [(3, 100), (2, 60)])
def test_hybrid_never_collides_in_random_encounters_among_rocks(dims: int, count: int) -> None:
    """The same moving obstacles with four rocks and pillars along the track."""
    scenes = moving_encounters(ENCOUNTERS[0], count, dims=dims, rocks=4)
    assert all(sum(not o.is_moving for o in sc.obstacles) == 4 for sc in scenes)
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_encounter, scenes, chunksize=8))
    failed = [(i, s, round(c, 2)) for i, (s, c) in enumerate(results)
              if s != "reached" or c <= 0.0]
    assert not failed


def test_the_static_part_of_the_turn_check_keeps_this_clear() -> None:
    """Scene 148 among rocks: the default keeps more than 0.5 m from every solid. Until the
    pass-behind rule, the turn check's grid without dead astern and the path at the goal, it
    hit a rock without the static part (static_horizon_s = 0); it no longer does (nor with
    the paper's edge rule), so that no longer shows the static part necessary here."""
    sc = with_method(moving_encounters(7, 149, rocks=4)[148], "hybrid")
    r = run_episode(sc)
    assert r.status == "reached" and float(np.min(r.clearance)) > 0.5


def test_the_turn_aware_check_is_what_keeps_these_clear() -> None:
    """Seed 7, scenes 1, 28 and 179: without the check (gap_m = 0) the cone layer collides."""
    scenes = moving_encounters(7, 180)
    for index in (1, 28, 179):
        sc = with_method(scenes[index], "hybrid")
        off = replace(sc, planner=replace(sc.planner, cone=replace(sc.planner.cone, gap_m=0.0)))
        assert run_episode(off).status == "collided", index
        r = run_episode(sc)
        assert r.status == "reached" and float(np.min(r.clearance)) > 1.0, index


def test_encounters_are_what_they_claim() -> None:
    for sc in moving_encounters(3, 30):
        assert 1 <= len(sc.obstacles) <= 5
        for o in sc.obstacles:
            assert 0 < np.linalg.norm(o.velocity) < sc.vehicle.speed_mps
            assert np.linalg.norm(np.asarray(o.center) - np.asarray(sc.start)) >= 40.0
    assert isinstance(moving_encounters(3, 1)[0].vehicle, VehicleParams)
    # the plane version is the same draw seen from above
    for a, b in zip(moving_encounters(3, 30), moving_encounters(3, 30, dims=2), strict=True):
        assert b.dims == 2 and len(b.start) == 2 and len(a.obstacles) == len(b.obstacles)
        for oa, ob in zip(a.obstacles, b.obstacles, strict=True):
            assert ob.center == oa.center[:2] and ob.velocity == oa.velocity[:2]
    with pytest.raises(ScenarioError, match="dims"):
        moving_encounters(3, 1, dims=4)
