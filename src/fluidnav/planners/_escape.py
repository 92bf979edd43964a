"""The default planner's way out of a stall: a subgoal beside the pocket the flow is caught in.

The interfered flow has its standing points (where it vanishes) and, among several envelopes,
pockets it leads into and cannot leave; a vehicle that cannot stop circles there. The rolling
optimiser looks 10 s ahead, too short to see past a pocket. :class:`Escape` watches the
progress towards the goal; when the vehicle has come no nearer (by :data:`PROGRESS_M`) for
``after_s``, it looks for a subgoal round the vehicle (three distances, twelve bearings, and
three elevations in 3-D) that the vehicle, following the flow within its turn limits (not the
flow itself: a way the vehicle cannot fly is no way out), reaches from here AND from which it
gets nearer the goal than it has ever been, preferring the shortest way. The planner then plans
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
from ..vehicles.params import VehicleParams
from .base import Observation

__all__ = ["Escape", "PROGRESS_M", "trace"]

PROGRESS_M = 1.0
"""Progress: coming this much nearer to the goal than ever before, m."""

_DISTANCES_M = (10.0, 20.0, 30.0)
_BEARINGS_DEG = tuple(range(-150, 181, 30))  # off the goal's bearing; 0 is the way blocked
_ELEVATIONS_DEG = (0.0, 30.0, -30.0)
_REACH_M = 3.0  # a subgoal the vehicle passes within this of is reachable
_AHEAD_S = 80.0  # how long the flow is followed from a subgoal towards the goal
_STEP_S = 0.5


@njit(cache=True)
def _wrap(a: float) -> float:  # pragma: no cover - compiled
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _trace(p0: FloatArray, psi0: float, th0: float, goal: FloatArray, data: FloatArray,
           prm: FloatArray, speed: float, r_max: float, q_max: float, pitch_max: float,
           h: float, n_steps: int) -> float:  # pragma: no cover - compiled
    """Fly the flow towards ``goal`` as the vehicle can: at cruise speed, the heading and pitch
    turned towards the flow's by at most ``r_max h`` and ``q_max h`` a step, the pitch within
    ``pitch_max``. Returns the least distance to the goal on the way, inf when the way enters
    an envelope it did not start in."""
    d = p0.shape[0]
    x = p0.copy()
    v = np.empty(d)
    psi, th = psi0, th0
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
        if dist <= speed * h:
            return 0.0
        ubar_point_into(x, goal, data, prm, v)
        psi_f = math.atan2(v[1], v[0])
        psi += min(r_max * h, max(-r_max * h, _wrap(psi_f - psi)))
        if d == 3:
            th_f = math.atan2(-v[2], math.hypot(v[0], v[1]))
            th += min(q_max * h, max(-q_max * h, th_f - th))
            th = min(pitch_max, max(-pitch_max, th))
        step = speed * h
        x[0] += step * math.cos(th) * math.cos(psi)
        x[1] += step * math.cos(th) * math.sin(psi)
        if d == 3:
            x[2] -= step * math.sin(th)
        for k in range(data.shape[0]):
            now = gamma_row(x, data, k, 0.0, d) < 1.0
            if now and not inside[k]:
                return math.inf
            inside[k] = now
    return least


def trace(start: FloatArray, heading: float, pitch: float, goal: FloatArray,
          obstacles: ObstacleSet, params: FlowParams, vehicle: VehicleParams,
          seconds: float, step_s: float = _STEP_S) -> float:
    """Least distance to ``goal`` on the way a vehicle following the flow flies from ``start``
    (heading and pitch in rad) in ``seconds``; inf when the way enters a planning envelope.

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> rock = ObstacleSet.from_obstacles([sphere((50.0, 0.0, 10.0), 8.0)])
    >>> trace(np.array([0.0, 0.0, 10.0]), 0.0, 0.0, np.array([100.0, 0.0, 10.0]), rock,
    ...       FlowParams(speed=1.5), VehicleParams(), 100.0)
    0.0
    """
    return float(_trace(np.asarray(start, dtype=np.float64), float(heading), float(pitch),
                        np.asarray(goal, dtype=np.float64), np.ascontiguousarray(obstacles.data),
                        params.array, vehicle.speed_mps, vehicle.max_yaw_rate,
                        vehicle.max_pitch_rate, vehicle.max_pitch, float(step_s),
                        int(math.ceil(seconds / step_s))))


class Escape:
    """Watch the progress towards the goal; after ``after_s`` without any, plan for a subgoal.

    Parameters
    ----------
    after_s : float
        Time without progress before a subgoal is sought (0: never).
    vehicle : VehicleParams
        Its cruise speed (how long a subgoal should take) and turn limits (which ways it can
        fly).
    dims : int
    depth_limits : (min, max) or None
        Subgoals stay within them (and 2 m inside).
    reach_m : float
        The subgoal is reached within this distance (the tracker's look-ahead).
    """

    def __init__(self, after_s: float, vehicle: VehicleParams, dims: int,
                 depth_limits: tuple[float, float] | None = None, reach_m: float = 5.0) -> None:
        self.after_s = float(after_s)
        self.vehicle = vehicle
        self.speed = vehicle.speed_mps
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
            sub = self._choose(ob, p, g, params)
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

    def _choose(self, ob: Observation, p: FloatArray, g: FloatArray,
                params: FlowParams) -> FloatArray | None:
        """The subgoal that leads nearest the goal (nearer than ever), the shortest way."""
        data = np.ascontiguousarray(ob.obstacles.data)
        prm = params.array
        v = self.vehicle
        lim = (v.speed_mps, v.max_yaw_rate, v.max_pitch_rate, v.max_pitch, _STEP_S)
        best: tuple[float, FloatArray] | None = None
        for dist, s in self._candidates(p, g):
            if any(gamma_row(s, data, k, 0.0, self.dims) < 1.0 for k in range(len(data))):
                continue
            way = 2.0 * dist / v.speed_mps + 10.0
            if _trace(p, ob.heading, ob.pitch, s, data, prm, *lim,
                      int(way / _STEP_S)) > _REACH_M:
                continue
            # onwards from the subgoal, arriving on the bearing from here
            u = s - p
            psi = math.atan2(float(u[1]), float(u[0]))
            th = math.atan2(-float(u[2]), math.hypot(float(u[0]), float(u[1]))) if (
                self.dims == 3) else 0.0
            after = _trace(s, psi, th, g, data, prm, *lim, int(_AHEAD_S / _STEP_S))
            if not after < self._best - 2.0 * PROGRESS_M:
                continue
            score = dist + after
            if best is None or score < best[0]:
                best = (score, s)
        return None if best is None else best[1]
