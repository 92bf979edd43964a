"""Stalls: detected, escaped by the default planner, and said when they cannot be escaped."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from fluidnav.bench.suite import with_method
from fluidnav.obstacles import circle, rectangle
from fluidnav.planners.hybrid import HybridOptions
from fluidnav.scenarios.checks import gap_notes
from fluidnav.sim.config import Scenario
from fluidnav.sim.episode import run_episode


def _cup() -> Scenario:
    """A U of three walls open towards the start, the goal behind it (2-D): the flow leads in."""
    walls = (rectangle((50.0, 0.0), (1.0, 16.0), id="back"),
             rectangle((40.0, 15.0), (10.0, 1.0), id="north"),
             rectangle((40.0, -15.0), (10.0, 1.0), id="south"))
    return Scenario(dims=2, start=(0.0, 0.0), goal=(100.0, 0.0), t_max_s=400.0, obstacles=walls)


def _escape_after(sc: Scenario, seconds: float) -> Scenario:
    sc = with_method(sc, "hybrid")
    return replace(sc, planner=replace(sc.planner, options=HybridOptions(escape_after_s=seconds)))


def test_the_default_planner_escapes_the_cup_it_would_stall_in() -> None:
    stuck = run_episode(_escape_after(_cup(), 0.0))
    assert stuck.status == "stalled"
    assert stuck.reason.startswith("no progress towards the goal for 180 s")
    assert "blocked by" in stuck.reason and "'north'" in stuck.reason
    out = run_episode(with_method(_cup(), "hybrid"))  # the default: escape after 20 s
    assert out.status == "reached"
    assert float(np.min(out.clearance)) > 1.0 and float(np.min(out.envelope_clearance)) > 1.0


def test_the_plain_flow_does_not_escape() -> None:
    r = run_episode(with_method(_cup(), "ifds-fixed"))
    assert r.status in ("stalled", "collided")


def _ring() -> Scenario:
    """The goal inside a ring of circles (2-D) whose only opening, towards the start, is a gap
    of 0.8 m between 'a' and 'b': narrower than the vehicle (1 m)."""
    goal = np.array([60.0, 0.0])
    half = math.asin(4.4 / 15.0)  # the two circles by the opening: centres 8.8 m apart
    angles = [math.pi - half, math.pi + half]
    angles += list(np.linspace(math.pi + half, 3 * math.pi - half, 17)[1:-1])
    ids = ["a", "b"] + [f"ring{i}" for i in range(len(angles) - 2)]
    ring = tuple(circle(tuple(goal + 15.0 * np.array([math.cos(a), math.sin(a)])), 4.0, id=i)
                 for a, i in zip(angles, ids, strict=True))
    return Scenario(dims=2, start=(0.0, 0.0), goal=tuple(goal), t_max_s=600.0, obstacles=ring)


def test_a_gap_narrower_than_the_vehicle_is_said_and_ends_stalled() -> None:
    sc = _ring()
    notes = gap_notes(sc)
    assert notes == ["the gap between 'a' and 'b' is 0.80 m, narrower than the vehicle (1.00 m): "
                     "it cannot pass between them"]
    r = run_episode(with_method(sc, "hybrid"))  # escapes are tried, none gets nearer
    assert r.status == "stalled", r.reason
    assert "blocked by" in r.reason
