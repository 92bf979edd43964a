"""The dynamic window approach (Fox, Burgard & Thrun 1997) for a constant-speed AUV: a baseline.

The vehicle's speed is fixed, so the window is over its turn: every cycle the planner tries a
grid of yaw-rate commands (and pitch-rate commands in 3-D) within the vehicle's rate limits,
each held for ``horizon_s`` while the rates follow their commands through the vehicle's
first-order lags (its ``yaw_time_constant_s`` and ``pitch_time_constant_s``) and the pitch
stays within its limit. Every obstacle moves on at its constant velocity. A rollout that
enters a planning envelope is inadmissible; of the others the one of best score wins,

    G = w_heading (1 - angle to the goal at the end / pi) + w_clearance min(c, c_max) / c_max
        + w_progress (distance to the goal gained) / (speed horizon_s)

with ``c`` the least distance to an envelope along the rollout (a radial estimate from the
superquadric's Gamma, ``|p - c_k| (1 - Gamma^(-1/(2 e)))``). If none is admissible, the one
whose contact is latest. The guidance target is the rollout's point ``lookahead_m`` along it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..obstacles import C_CENTER, C_EXPS, C_VEL, gamma_row
from ..vehicles.params import VehicleParams
from ._common import goal_in_turn_circle, path_angles, row_bound, steer
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["DWAOptions", "DWAPlanner"]


@dataclass(frozen=True, slots=True, kw_only=True)
class DWAOptions:
    """The dynamic window's keys under ``planner.options`` (tuned: ``benchmarks/tune.py``)."""

    horizon_s: float = field(default=8.0, metadata={"doc": "Rollout length, s.", "gt": 0})
    step_s: float = field(default=0.25, metadata={"doc": "Rollout time step, s.", "gt": 0})
    yaw_rates: int = field(default=11, metadata={"doc": "Yaw-rate commands in the window.",
                                                 "ge": 3, "le": 101})
    pitch_rates: int = field(default=5, metadata={
        "doc": "Pitch-rate commands in the window (3-D).", "ge": 1, "le": 51})
    w_heading: float = field(default=1.0, metadata={"doc": "Weight of the heading term.",
                                                    "ge": 0})
    w_clearance: float = field(default=2.0, metadata={"doc": "Weight of the clearance term.",
                                                      "ge": 0})
    w_progress: float = field(default=1.0, metadata={"doc": "Weight of the progress term.",
                                                     "ge": 0})
    clearance_cap_m: float = field(default=5.0, metadata={
        "doc": "Clearance beyond this counts no more, m.", "gt": 0})


@njit(cache=True, nogil=True)
def _gap(q: FloatArray, data: FloatArray, k: int, t: float,
         d: int) -> float:  # pragma: no cover - compiled
    """Radial estimate of the distance from ``q`` to row ``k`` at ``t``; negative inside."""
    g = gamma_row(q, data, k, t, d)
    e = 1.0
    c2 = 0.0
    for i in range(d):
        e = max(e, data[k, C_EXPS + i])
        c2 += (q[i] - data[k, C_CENTER + i] - data[k, C_VEL + i] * t) ** 2
    if g <= 0.0:
        return -math.sqrt(c2)
    return math.sqrt(c2) * (1.0 - g ** (-0.5 / e))


@njit(cache=True, nogil=True)
def _rollouts(state: FloatArray, speed: float, goal: FloatArray, data: FloatArray,
              r_cmd: FloatArray, q_cmd: FloatArray, lim: FloatArray, weights: FloatArray,
              horizon: float, step: float, look_s: float,
              out: FloatArray) -> int:  # pragma: no cover - compiled
    """Score every (r, q) command; write the best rollout's point at ``look_s``, its
    direction there and the number of envelopes within reach into ``out`` (2 D + 1 values);
    return the command's index.

    ``state``: x, y, z, psi, theta, r, q; ``lim``: r_max, q_max, theta_max, tau_r, tau_q;
    ``weights``: heading, clearance, progress, clearance cap.
    """
    d = goal.shape[0]
    n = int(math.ceil(horizon / step))
    rows = np.empty(data.shape[0], dtype=np.int64)
    m = 0
    for k in range(data.shape[0]):
        c2 = 0.0
        vk = 0.0
        for i in range(d):
            c2 += (state[i] - data[k, C_CENTER + i]) ** 2
            vk += data[k, C_VEL + i] ** 2
        if math.sqrt(c2) - row_bound(data, k, d) <= (speed + math.sqrt(vk)) * horizon:
            rows[m] = k
            m += 1
    q = np.empty(d)
    d0 = 0.0
    for i in range(d):
        d0 += (goal[i] - state[i]) ** 2
    d0 = math.sqrt(d0)
    best, best_ok, best_score = -1, False, -math.inf
    for c in range(r_cmd.shape[0]):
        x, y, z = state[0], state[1], state[2] if d == 3 else 0.0
        psi, theta, r, qq = state[3], state[4], state[5], state[6]
        clear = math.inf
        hit = math.inf
        for s in range(1, n + 1):
            r += (r_cmd[c] - r) * min(1.0, step / lim[3])
            psi += r * step
            if d == 3:
                qq += (q_cmd[c] - qq) * min(1.0, step / lim[4])
                theta = max(-lim[2], min(lim[2], theta + qq * step))
            ct = math.cos(theta)
            x += speed * ct * math.cos(psi) * step
            y += speed * ct * math.sin(psi) * step
            z -= speed * math.sin(theta) * step
            q[0], q[1] = x, y
            if d == 3:
                q[2] = z
            t = s * step
            for mm in range(m):
                g = _gap(q, data, rows[mm], t, d)
                clear = min(clear, g)
                if g < 0.0:
                    hit = t
                    break
            if hit < math.inf:
                break
        ok = hit == math.inf
        if ok:
            to_g = 0.0
            dot = 0.0
            for i in range(d):
                to_g += (goal[i] - q[i]) ** 2
            to_g = math.sqrt(to_g)
            ct = math.cos(theta)
            dot = ((goal[0] - x) * ct * math.cos(psi) + (goal[1] - y) * ct * math.sin(psi))
            if d == 3:
                dot -= (goal[2] - z) * math.sin(theta)
            ang = math.acos(max(-1.0, min(1.0, dot / to_g))) if to_g > 1e-9 else 0.0
            score = (weights[0] * (1.0 - ang / math.pi)
                     + weights[1] * min(clear, weights[3]) / weights[3]
                     + weights[2] * (d0 - to_g) / (speed * horizon))
        else:
            score = hit  # inadmissible: latest contact first
        if (ok and (not best_ok or score > best_score)) or (
                not ok and not best_ok and score > best_score):
            best, best_ok, best_score = c, ok, score
    # the chosen rollout again, to its point at look_s
    x, y, z = state[0], state[1], state[2] if d == 3 else 0.0
    psi, theta, r, qq = state[3], state[4], state[5], state[6]
    for _ in range(int(math.ceil(look_s / step))):
        r += (r_cmd[best] - r) * min(1.0, step / lim[3])
        psi += r * step
        if d == 3:
            qq += (q_cmd[best] - qq) * min(1.0, step / lim[4])
            theta = max(-lim[2], min(lim[2], theta + qq * step))
        ct = math.cos(theta)
        x += speed * ct * math.cos(psi) * step
        y += speed * ct * math.sin(psi) * step
        z -= speed * math.sin(theta) * step
    out[0], out[1] = x, y
    ct = math.cos(theta)
    out[d], out[d + 1] = ct * math.cos(psi), ct * math.sin(psi)
    if d == 3:
        out[2] = z
        out[d + 2] = -math.sin(theta)
    out[2 * d] = m  # how many envelopes were within reach
    return best


@register("dwa")
class DWAPlanner:
    """Dynamic window over the turn rates, with the vehicle's rate limits and lags.

    Parameters
    ----------
    dims : int
        2 or 3.
    options : Options, optional
    vehicle : VehicleParams, optional
    lookahead_m : float
        The guidance target is the chosen rollout's point this far along it.

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, sphere
    >>> rock = sphere((12.0, 0.0, 10.0), 3.0).grown(1.5)
    >>> p = DWAPlanner(dims=3)
    >>> cmd = p.plan(Observation(t=0.0, position=np.array([0.0, 0.0, 10.0]),
    ...     velocity=np.array([1.5, 0.0, 0.0]), heading=0.0, pitch=0.0, speed=1.5,
    ...     goal=np.array([50.0, 0.0, 10.0]), obstacles=ObstacleSet.from_obstacles([rock])))
    >>> cmd.mode, bool(np.hypot(cmd.target[1], cmd.target[2] - 10.0) > 0.1)
    ('evade', True)
    """

    name = "dwa"
    Options = DWAOptions

    def __init__(self, dims: int = 3, options: DWAOptions | None = None, *,
                 vehicle: VehicleParams | None = None, lookahead_m: float = 5.0) -> None:
        self.dims = dims
        self.options = options if options is not None else DWAOptions()
        self.vehicle = vehicle if vehicle is not None else VehicleParams()
        self.lookahead_m = lookahead_m
        o, v = self.options, self.vehicle
        r = np.linspace(-v.max_yaw_rate, v.max_yaw_rate, o.yaw_rates)
        if dims == 3:
            q = np.linspace(-v.max_pitch_rate, v.max_pitch_rate, o.pitch_rates)
            mesh_r, mesh_q = np.meshgrid(r, q)
            self._r, self._q = mesh_r.ravel(), mesh_q.ravel()
        else:
            self._r, self._q = r, np.zeros_like(r)
        self._lim = np.array([v.max_yaw_rate, v.max_pitch_rate, v.max_pitch,
                              v.yaw_time_constant_s, v.pitch_time_constant_s])
        self._w = np.array([o.w_heading, o.w_clearance, o.w_progress, o.clearance_cap_m])

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> DWAPlanner:
        """The planner for the scenario's vehicle, with its ``planner.options``."""
        return cls(scenario.dims, scenario.planner.options, vehicle=scenario.vehicle,
                   lookahead_m=scenario.tracker.lookahead_m)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to forget."""

    def plan(self, observation: Observation) -> Command:
        """The best admissible turn."""
        ob = observation
        p = np.asarray(ob.position, dtype=np.float64)
        to_goal = np.asarray(ob.goal, dtype=np.float64) - p
        dist = float(np.linalg.norm(to_goal))
        if not len(ob.obstacles) or dist < 1e-9:
            pref = to_goal / max(dist, 1e-12)
            return steer(ob, pref, self.vehicle, min(self.lookahead_m, max(dist, 1e-3)))
        d = self.dims
        state = np.zeros(7)
        state[:d] = p
        state[3:] = ob.heading, ob.pitch, ob.yaw_rate, ob.pitch_rate
        out = np.empty(2 * d + 1)
        _rollouts(state, ob.speed, np.asarray(ob.goal, dtype=np.float64),
                  np.ascontiguousarray(ob.obstacles.data), self._r, self._q, self._lim, self._w,
                  self.options.horizon_s, self.options.step_s, self.lookahead_m / ob.speed, out)
        mode = "evade" if out[2 * d] > 0 else "track"
        if goal_in_turn_circle(p, ob.heading, ob.goal, ob.speed, self.vehicle.max_yaw_rate):
            return steer(ob, to_goal / dist, self.vehicle, self.lookahead_m, mode=mode)
        target, path = out[:d].copy(), out[d:2 * d].copy()
        to_t = target - p
        direction = to_t / max(float(np.linalg.norm(to_t)), 1e-12)
        psi, theta = path_angles(path, d, self.vehicle.max_pitch)
        return Command(direction=direction, target=target, path_psi=psi, path_theta=theta,
                       mode=mode)
