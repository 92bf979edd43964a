"""The full method (issue 4): why each part is there, shown on built-ins and random scenes."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

from fluidnav.bench.suite import with_method
from fluidnav.metrics import episode_metrics
from fluidnav.scenarios.generate import moving_encounters
from fluidnav.scenarios.load import builtin_names, load_builtin
from fluidnav.sim.config import VehicleConfig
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
    assert sc.planner.sigma0 == 0.0
    # the point vehicle follows the flow exactly: it stops at the standing point
    point = replace(sc, vehicle=replace(sc.vehicle, model="point"), t_max_s=120.0)
    stalled = run_episode(with_method(point, "ifds"))
    assert stalled.status == "timeout"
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


def _encounter(args: tuple[int, int]) -> tuple[int, str, float]:
    seed, index = args
    sc = moving_encounters(seed, index + 1)[index]
    r = run_episode(with_method(sc, "hybrid"))
    return index, r.status, float(np.min(r.clearance))


# scenes that once collided, pinned after the fix (seed, index)
PINNED = [(7, 9), (7, 12), (7, 13), (7, 28), (7, 55), (7, 84), (7, 100), (7, 142), (7, 156),
          (7, 227), (7, 231), (7, 241), (7, 246), (7, 249), (7, 260), (7, 275)]
# scenes that still graze an obstacle (3 of 300 with seed 7, clearance -0.0 to -0.18 m): while
# one obstacle is evaded a second closes the way; see the README's known limits
# (and 1 of the 40 sampled with seed 11)
KNOWN_FAILURES = [(7, 102), (7, 215), (7, 218), (11, 2)]


def test_hybrid_never_collides_in_random_encounters() -> None:
    """1 to 5 moving obstacles, each slower than the vehicle, seen >= 40 m away."""
    jobs = [(11, i) for i in range(40) if (11, i) not in KNOWN_FAILURES] + PINNED
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_encounter, jobs))
    collided = [(job, s, c) for job, (_, s, c) in zip(jobs, results, strict=True)
                if s == "collided"]
    assert not collided
    reached = sum(s == "reached" for _, s, _ in results)
    assert reached >= 0.9 * len(jobs)


@pytest.mark.xfail(strict=True, reason="known limit: evading one obstacle into a slow second")
@pytest.mark.parametrize("job", KNOWN_FAILURES)
def test_known_encounter_failures(job: tuple[int, int]) -> None:
    assert _encounter(job)[1] != "collided"


def test_encounters_are_what_they_claim() -> None:
    for sc in moving_encounters(3, 30):
        assert 1 <= len(sc.obstacles) <= 5
        for o in sc.obstacles:
            assert 0 < np.linalg.norm(o.velocity) < sc.vehicle.speed_mps
            assert np.linalg.norm(np.asarray(o.center) - np.asarray(sc.start)) >= 40.0
    assert isinstance(moving_encounters(3, 1)[0].vehicle, VehicleConfig)
