"""The default planner's way out of a stall: a subgoal beside the pocket the flow is caught in.

The interfered flow has its standing points (where it vanishes) and, among several envelopes,
pockets it leads into and cannot leave; a vehicle that cannot stop circles there. The rolling
optimiser looks 10 s ahead, too short to see past a pocket. :class:`Escape` watches the
progress towards the goal; when the vehicle has come no nearer (by :data:`PROGRESS_M`) for
``after_s``, it looks for a subgoal round the vehicle (three distances, twelve bearings, and
three elevations in 3-D) that the flow leads to from here AND from which the flow leads nearer
the goal than the vehicle has ever been, preferring the shortest way. The planner then plans
for the subgoal until the vehicle is near it, or nearer the goal than ever, or the time the
subgoal should take has passed twice over; a subgoal that did not help is not tried again.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..flow import FlowParams
from ..flow.kernel import ubar_point_into
from ..geometry import FloatArray
from ..obstacles import ObstacleSet, gamma_row
from .base import Observation

__all__ = ["Escape", "PROGRESS_M", "trace"]

PROGRESS_M = 1.0
"""Progress: coming this much nearer to the goal than ever before, m."""

_DISTANCES_M = (10.0, 20.0, 30.0)
_BEARINGS_DEG = tuple(range(-150, 181, 30))  # off the goal's bearing; 0 is the way blocked
_ELEVATIONS_DEG = (0.0, 30.0, -30.0)
_REACH_M = 3.0  # a subgoal the flow passes within this of is reachable
_AHEAD_M = 120.0  # how far the flow is followed from a subgoal towards the goal
_STEP_M = 1.0


@njit(cache=True)
def _trace(p0: FloatArray, goal: FloatArray, data: FloatArray, prm: FloatArray, step: float,
           n_steps: int) -> float:  # pragma: no cover - compiled
    """Follow the flow towards ``goal`` at fixed steps; the least distance to it on the way
    (inf when the way enters an envelope it was not in)."""
    d = p0.shape[0]
    x = p0.copy()
    v = np.empty(d)
    least = math.inf
    inside = np.empty(data.shape[0], dtype=np.bool_)
    for k in range(data.shape[0]):
        inside[k] = gamma_row(x, data, k, 0.0, d) < 1.0
    for _ in range(n_steps):
        dist = 0.0
        for i in range(d):
            dist += (goal[i] - x[i]) ** 2
        dist = math.sqrt(dist)
        least = min(least, dist)
        if dist <= step:
            return 0.0
        ubar_point_into(x, goal, data, prm, v)
        n = 0.0
        for i in range(d):
            n += v[i] * v[i]
        n = math.sqrt(n)
        if n <= 1e-9:
            break
        for i in range(d):
            x[i] += v[i] / n * step
        for k in range(data.shape[0]):
            now = gamma_row(x, data, k, 0.0, d) < 1.0
            if now and not inside[k]:
                return math.inf
            inside[k] = now
    return least


def trace(start: FloatArray, goal: FloatArray, obstacles: ObstacleSet, params: FlowParams,
          distance_m: float, step_m: float = _STEP_M) -> float:
    """Least distance to ``goal`` on the flow's way from ``start`` (``distance_m`` long, in steps
    of ``step_m``); inf when the way enters a planning envelope.

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> rock = ObstacleSet.from_obstacles([sphere((50.0, 0.0, 10.0), 8.0)])
    >>> prm = FlowParams(speed=1.5)
    >>> trace(np.array([0.0, 0.0, 10.0]), np.array([100.0, 0.0, 10.0]), rock, prm, 150.0)
    0.0
    """
    return float(_trace(np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64),
                        np.ascontiguousarray(obstacles.data), params.array, float(step_m),
                        int(math.ceil(distance_m / step_m))))


class Escape:
    """Watch the progress towards the goal; after ``after_s`` without any, plan for a subgoal.

    Parameters
    ----------
    after_s : float
        Time without progress before a subgoal is sought (0: never).
    speed : float
        Cruise speed, m/s (how long a subgoal should take).
    dims : int
    depth_limits : (min, max) or None
        Subgoals stay within them (and 2 m inside).
    reach_m : float
        The subgoal is reached within this distance (the tracker's look-ahead).
    """

    def __init__(self, after_s: float, speed: float, dims: int,
                 depth_limits: tuple[float, float] | None = None, reach_m: float = 5.0) -> None:
        self.after_s = float(after_s)
        self.speed = float(speed)
        self.dims = dims
        self.depth_limits = depth_limits
        self.reach_m = float(reach_m)
        self.reset()

    def reset(self) -> None:
        """Forget the goal, the progress and every subgoal tried."""
        self._goal: FloatArray | None = None
        self._best = math.inf  # least distance to the goal so far (on PROGRESS_M steps)
        self._since = 0.0  # when the vehicle last came PROGRESS_M nearer
        self.subgoal: FloatArray | None = None
        self._until = 0.0
        self._tried: list[FloatArray] = []
        self.escapes = 0

    def goal(self, ob: Observation, params: FlowParams) -> FloatArray:
        """The goal to plan for now: the observation's, or a subgoal while escaping."""
        p = np.asarray(ob.position, dtype=np.float64)
        g = np.asarray(ob.goal, dtype=np.float64)
        if self._goal is None or not np.array_equal(g, self._goal):
            self.reset()
            self._goal = g.copy()
            self._since = ob.t
        d = float(np.linalg.norm(p - g))
        progressed = d < self._best - PROGRESS_M
        if progressed:
            self._best, self._since = d, ob.t
        if self.subgoal is not None:
            if (progressed or ob.t > self._until
                    or float(np.linalg.norm(p - self.subgoal)) < self.reach_m):
                self.subgoal = None
                self._since = ob.t  # a fresh window from here
            else:
                return self.subgoal
        if self.after_s > 0.0 and ob.t - self._since >= self.after_s and len(ob.obstacles):
            self._since = ob.t
            sub = self._choose(p, g, ob.obstacles, params)
            if sub is not None:
                self.subgoal = sub
                self._tried.append(sub)
                self.escapes += 1
                way = float(np.linalg.norm(sub - p))
                self._until = ob.t + 2.0 * way / self.speed + 10.0
                return sub
        return g

    def _candidates(self, p: FloatArray, g: FloatArray) -> list[tuple[float, FloatArray]]:
        to_goal = g - p
        bearing = math.atan2(float(to_goal[1]), float(to_goal[0]))
        elevations = _ELEVATIONS_DEG if self.dims == 3 else (0.0,)
        out = []
        for dist in _DISTANCES_M:
            for b in _BEARINGS_DEG:
                for e in elevations:
                    az, el = bearing + math.radians(b), math.radians(e)
                    u = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                                  -math.sin(el)])[: self.dims]
                    s = p + dist * u
                    if self.dims == 3 and self.depth_limits is not None:
                        lo, hi = self.depth_limits
                        if not lo + 2.0 <= s[2] <= hi - 2.0:
                            continue
                    if any(float(np.linalg.norm(s - q)) < 0.5 * dist for q in self._tried):
                        continue
                    out.append((dist, s))
        return out

    def _choose(self, p: FloatArray, g: FloatArray, oset: ObstacleSet,
                params: FlowParams) -> FloatArray | None:
        """The subgoal that leads nearest the goal (nearer than ever), the shortest way."""
        data = np.ascontiguousarray(oset.data)
        prm = params.array
        best: tuple[float, FloatArray] | None = None
        for dist, s in self._candidates(p, g):
            if any(gamma_row(s, data, k, 0.0, self.dims) < 1.0 for k in range(len(data))):
                continue
            if _trace(p, s, data, prm, _STEP_M, int(2.0 * dist / _STEP_M)) > _REACH_M:
                continue
            after = _trace(s, g, data, prm, _STEP_M, int(_AHEAD_M / _STEP_M))
            if not after < self._best - 2.0 * PROGRESS_M:
                continue
            score = dist + after
            if best is None or score < best[0]:
                best = (score, s)
        return None if best is None else best[1]
