"""Checks of a scenario that need its geometry: points the planner cannot reach, narrow gaps.

:func:`check_reachable` refuses a goal or waypoint inside a static obstacle's PLANNING
envelope (the obstacle grown by the vehicle's radius and the planner's safety margin): the
planner keeps out of it, so the run could only end short of it. :func:`gap_notes` says where
two static obstacles leave a gap the vehicle cannot pass (narrower than the vehicle) or the
planner will not (narrower than two planning margins: their planning envelopes overlap).
:func:`solid_gap` is the distance between two solids.

Examples
--------
>>> from fluidnav.obstacles import sphere
>>> from fluidnav.sim.config import Scenario
>>> sc = Scenario(obstacles=(sphere((50.0, 4.7, 10.0), 4.0, id="a"),
...                          sphere((50.0, -4.7, 10.0), 4.0, id="b")))
>>> gap_notes(sc)
["the gap between 'a' and 'b' is 1.40 m: the vehicle (1.00 m) fits, but the planner keeps \
1.50 m from each (their planning envelopes overlap) and will not pass between them"]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import ScenarioError
from ..obstacles import Obstacle
from ..sim.config import Scenario

__all__ = ["check_reachable", "gap_notes", "solid_gap"]


def _label(k: int, o: Obstacle) -> str:
    return f"obstacle {o.id!r} (obstacles[{k}])" if o.id else f"obstacles[{k}] ({o.shape})"


def _name(k: int, o: Obstacle) -> str:
    return repr(o.id) if o.id else f"obstacles[{k}]"


def check_reachable(scenario: Scenario) -> None:
    """Refuse a goal or waypoint inside a static obstacle's planning envelope.

    Raises
    ------
    ScenarioError
        ``goal.position_m: inside the planning envelope of obstacle 'rock' ...``, naming the
        obstacle, the growth and how deep the point lies.
    """
    sc = scenario
    r, margin = sc.vehicle.radius_m, sc.planner.safety_margin_m
    points = [("goal.position_m", sc.goal)] + [
        (f"waypoints_m[{i}]", w) for i, w in enumerate(sc.waypoints)]
    for k, o in enumerate(sc.obstacles):
        if o.is_moving:
            continue
        planning = o.grown(r + margin)
        for where, point in points:
            if float(planning.gamma(point)) < 1.0:
                depth = -float(planning.distance(point))
                raise ScenarioError(
                    f"{where}: inside the planning envelope of static {_label(k, o)} (the "
                    f"obstacle grown by the vehicle radius {r:g} m and planner.safety_margin_m "
                    f"{margin:g} m), {depth:.2f} m deep: the planner keeps out of it, so it "
                    "cannot be reached; move it out or lower the margin")


def _project(o: Obstacle, x: np.ndarray) -> tuple[np.ndarray, float]:
    """The point of solid ``o`` nearest ``x`` (outside it) and the distance to it."""
    h = 1e-6 * max(1.0, float(np.max(np.abs(x))))
    d = x.shape[0]
    probes = np.concatenate([x[None, :], x + h * np.eye(d), x - h * np.eye(d)])
    dist = o.solid_distance(probes)
    grad = (dist[1 : 1 + d] - dist[1 + d :]) / (2.0 * h)
    n = float(np.linalg.norm(grad))
    return x - dist[0] * grad / max(n, 1e-300), float(dist[0])


def solid_gap(a: Obstacle, b: Obstacle, *, tol_m: float = 1e-6) -> float:
    """The distance between the solids of two static obstacles (0 when they touch or overlap).

    Alternating projections onto the two solids (which are convex) converge to a nearest pair
    of their points.

    Examples
    --------
    >>> from fluidnav.obstacles import cuboid, sphere
    >>> round(solid_gap(sphere((0.0, 0.0, 0.0), 1.0), cuboid((4.0, 0.0, 0.0), (1.0, 1.0, 1.0))), 9)
    2.0
    """
    return _nearest_pair(a, b, tol_m)[0]


def _nearest_pair(a: Obstacle, b: Obstacle, tol_m: float = 1e-6
                  ) -> tuple[float, np.ndarray, np.ndarray]:
    """The gap between two solids and a nearest pair of their points (on ``a``, on ``b``)."""
    x = np.asarray(a.center, dtype=np.float64)
    y = x
    gap = math.inf
    for _ in range(500):
        y, dx = _project(b, x)
        if dx <= 0.0:
            return 0.0, x, x
        x_new, dy = _project(a, y)
        if dy <= 0.0:
            return 0.0, y, y
        gap = min(gap, dy)
        if float(np.linalg.norm(x_new - x)) < tol_m:
            return gap, x_new, y
        x = x_new
    return gap, x, y


def gap_notes(scenario: Scenario, obstacles: Sequence[Obstacle] | None = None) -> list[str]:
    """One line for each pair of static obstacles whose solids leave a gap (> 0) that the
    vehicle cannot pass (narrower than it) or the planner will not (narrower than the vehicle
    and its safety margin on both sides). A gap that a third solid fills (it crosses the line
    between the pair's nearest points) is no gap and is not said.
    """
    sc = scenario
    obs = [(k, o) for k, o in enumerate(obstacles if obstacles is not None else sc.obstacles)
           if not o.is_moving]
    r, margin = sc.vehicle.radius_m, sc.planner.safety_margin_m
    width, planning = 2.0 * r, 2.0 * (r + margin)
    notes = []
    for i, (ka, a) in enumerate(obs):
        for kb, b in obs[i + 1 :]:
            apart = math.dist(a.position_at(0.0), b.position_at(0.0))
            if apart - a.bounding_radius - b.bounding_radius >= planning:
                continue
            gap, x, y = _nearest_pair(a, b)
            if not 0.0 < gap < planning:
                continue
            line = x + np.linspace(0.0, 1.0, 9)[:, None] * (y - x)
            if any(np.any(o.solid_distance(line) <= 0.0) for k, o in obs if k not in (ka, kb)):
                continue
            names = f"{_name(ka, a)} and {_name(kb, b)}"
            if gap < width:
                notes.append(f"the gap between {names} is {gap:.2f} m, narrower than the "
                             f"vehicle ({width:.2f} m): it cannot pass between them")
            else:
                notes.append(f"the gap between {names} is {gap:.2f} m: the vehicle "
                             f"({width:.2f} m) fits, but the planner keeps {r + margin:.2f} m "
                             "from each (their planning envelopes overlap) and will not pass "
                             "between them")
    return notes
