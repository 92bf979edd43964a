"""Collision and clearance along the motion between samples (the swept check of the world)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from fluidnav.bench.suite import with_method
from fluidnav.metrics import episode_metrics
from fluidnav.obstacles import cuboid, cylinder, sphere
from fluidnav.sim.config import PlannerConfig, Scenario, VehicleParams
from fluidnav.sim.episode import run_episode
from fluidnav.sim.world import SWEEP_TOL_M, World


def _ends(world: World, a: np.ndarray, b: np.ndarray, t0: float, t1: float,
          radius: float) -> tuple[float, float, int, int]:
    ca, ka = world.clearance(a, t0, radius)
    cb, kb = world.clearance(b, t1, radius)
    return ca, cb, ka, kb


def _brute(world: World, a: np.ndarray, b: np.ndarray, t0: float, t1: float,
           radius: float, n: int = 20001) -> tuple[float, float]:
    """Least clearance on the step sampled densely, and the first time it is below zero."""
    s = np.linspace(0.0, 1.0, n)
    c = np.array([world.clearance(a + x * (b - a), t0 + x * (t1 - t0), radius)[0] for x in s])
    hit = np.flatnonzero(c < 0.0)
    return float(c.min()), float(t0 + s[hit[0]] * (t1 - t0)) if hit.size else math.nan


def test_a_thin_plate_between_two_samples_is_a_contact() -> None:
    """5 m steps, 2.3 m from a 0.4 m plate at both ends: the samples see 1.8 m of clearance."""
    world = World([cuboid((0.0, 0.0, 0.0), (0.2, 6.0, 8.0), id="plate")], 3)
    a, b = np.array([-2.5, 0.3, 1.0]), np.array([2.5, 0.3, 1.0])
    ends = _ends(world, a, b, 10.0, 12.0, 0.5)
    assert ends[0] == pytest.approx(1.8) and ends[1] == pytest.approx(1.8)
    sw = world.sweep(a, b, 10.0, 12.0, 0.5, ends)
    # the vehicle's sphere touches the face x = -0.2 when its centre is at x = -0.7
    assert sw.contact_t == pytest.approx(10.0 + 2.0 * 1.8 / 5.0, abs=2.0 * SWEEP_TOL_M / 5.0)
    assert sw.clearance < 0.0 and sw.obstacle == 0


def test_an_obstacle_crossing_between_two_samples_is_a_contact() -> None:
    """A sphere crossing the vehicle's track at 5 m/s, far at both samples, on it between."""
    world = World([sphere((5.0, -10.0, 0.0), 1.0, velocity=(0.0, 5.0, 0.0))], 3)
    a, b = np.array([0.0, 0.0, 0.0]), np.array([10.0, 0.0, 0.0])
    ends = _ends(world, a, b, 0.0, 4.0, 0.5)
    assert min(ends[:2]) > 9.0
    sw = world.sweep(a, b, 0.0, 4.0, 0.5, ends)
    least, first = _brute(world, a, b, 0.0, 4.0, 0.5)
    assert sw.contact_t == pytest.approx(first, abs=1e-3)
    assert sw.clearance < 0.0
    # a second later it has passed: no contact, the least clearance as sampled densely
    late = World([sphere((5.0, -15.0, 0.0), 1.0, velocity=(0.0, 5.0, 0.0))], 3)
    sw = late.sweep(a, b, 0.0, 4.0, 0.5, _ends(late, a, b, 0.0, 4.0, 0.5))
    least, first = _brute(late, a, b, 0.0, 4.0, 0.5)
    assert math.isnan(sw.contact_t) and math.isnan(first)
    assert sw.clearance == pytest.approx(least, abs=SWEEP_TOL_M)


def test_the_least_clearance_along_random_steps_is_the_densely_sampled_one() -> None:
    rng = np.random.default_rng(3)
    obstacles = [cylinder(tuple(rng.uniform(-10, 10, 3)), 1.0, 6.0,
                          orientation=tuple(rng.uniform(-1, 1, 3))) for _ in range(3)]
    obstacles += [cuboid(tuple(rng.uniform(-10, 10, 3)), (2.0, 0.3, 2.0),
                         orientation=tuple(rng.uniform(-1, 1, 3)),
                         velocity=tuple(rng.uniform(-1, 1, 3)))]
    world = World(obstacles, 3)
    for _ in range(40):
        a = rng.uniform(-12, 12, 3)
        b = a + rng.normal(0.0, 3.0, 3)
        t0 = float(rng.uniform(0, 5))
        sw = world.sweep(a, b, t0, t0 + 2.0, 0.5, _ends(world, a, b, t0, t0 + 2.0, 0.5))
        least, first = _brute(world, a, b, t0, t0 + 2.0, 0.5, n=4001)
        # a value it met on the way, within 1 mm (and 1 % of the clearance) of the least; the
        # dense samples themselves are 1/4000 of the relative motion apart
        res = float(np.linalg.norm(b - a) + 2.0 * np.sqrt(3.0)) / 4000.0
        assert least - res <= sw.clearance <= least + max(SWEEP_TOL_M, 0.01 * least)
        if math.isnan(first):
            assert math.isnan(sw.contact_t)
        else:
            assert sw.contact_t <= first + 1e-9


def _plate(**kw: object) -> Scenario:
    """The 0.4 m plate across a corridor between two rows of pillars, at dt_s 2 and 2.5 m/s."""
    rows = [cylinder((x, y, 10.0), 1.5, 30.0, id=f"p{x:.0f}{'n' if y > 0 else 's'}")
            for x in (30.0, 50.0, 70.0) for y in (8.0, -8.0)]
    sc = Scenario(
        name="plate", dt_s=2.0, t_max_s=200.0, vehicle=VehicleParams(speed_mps=2.5),
        start=(-2.5, 0.0, 10.0), goal=(100.0, 0.0, 10.0),
        obstacles=(cuboid((50.0, 0.0, 10.0), (0.2, 6.0, 8.0), id="plate"), *rows),
    )
    return replace(sc, **kw)  # type: ignore[arg-type]


def test_the_plate_at_two_second_steps_is_a_collision_not_a_pass() -> None:
    """Straight on (no avoidance) the samples fall 2.3 m before and after the plate."""
    r = run_episode(_plate(planner=PlannerConfig(name="straight")))
    assert r.status == "collided"
    assert "touched 'plate'" in r.reason and "between samples" in r.reason
    assert r.position[-2][0] == pytest.approx(47.5) and r.position[-1][0] == pytest.approx(52.5)
    # at the samples themselves nothing is nearer than 1.8 m: only the swept check sees it
    world = World(r.scenario.obstacles, 3)
    at_samples = [world.clearance(p, 0.0, 0.5)[0] for p in r.position]
    assert min(at_samples) == pytest.approx(1.8)
    assert episode_metrics(r)["min_clearance_m"] < 0.0


@pytest.mark.parametrize("method", ["ifds+rolling", "hybrid"])
def test_the_plate_at_two_second_steps_is_avoided_or_reported(method: str) -> None:
    r = run_episode(with_method(_plate(), method))
    world = World(r.scenario.obstacles, 3)
    steps = [world.sweep(r.position[j - 1], r.position[j], r.t[j - 1], r.t[j], 0.5,
                         _ends(world, r.position[j - 1], r.position[j], r.t[j - 1], r.t[j], 0.5))
             for j in range(1, len(r))]
    touched = any(not math.isnan(s.contact_t) for s in steps)
    assert (r.status == "collided") == touched
    if r.status == "reached":
        assert min(s.clearance for s in steps) > 0.0
    else:
        assert r.status == "collided" and "touched" in r.reason
