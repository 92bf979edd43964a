"""Feasible by construction: a witness path for every generated episode.

An episode of the suite is kept only if a *witness* exists: a path that the vehicle itself can
fly (its cruise speed, its yaw- and pitch-rate limits and lags, its pitch limit, the current)
from the start to the goal well within the time limit, staying at least ``need_m`` from every
obstacle's envelope at every instant (the true distance minus the vehicle's radius, checked
every ``dt_s``; ``need_m`` is the planning margin), inside the depth limits, and that does not
react to an obstacle before the vehicle could know of it: it runs straight at the goal until
``react_s`` after the first obstacle it would hit comes into sensor range (or appears).

The witnesses tried are manoeuvres a pilot would fly: straight at the goal; or, from a start
time on, a heading offset from the bearing of the goal (and in 3-D a pitch offset) held for
a while, then straight at the goal again. The first one that keeps clear is the witness; a
draw with none is drawn again (:mod:`fluidnav.bench.standard`).

Examples
--------
>>> from fluidnav.obstacles import sphere
>>> from fluidnav.sim.config import Scenario
>>> sc = Scenario(goal=(100.0, 0.0, 10.0), obstacles=(sphere((50.0, 0.0, 10.0), 5.0),))
>>> w = find_witness(sc, need_m=1.0)
>>> w is not None and w.label != "straight"
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from ..geometry import FloatArray, distance_local_one
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, ObstacleSet
from ..sim.config import Scenario

__all__ = ["Witness", "find_witness", "fly", "witness_clearance"]

GAIN = 2.0
"""1/s: the witness's rate command is this times its heading (pitch) error, saturated."""


@dataclass(frozen=True, slots=True)
class Witness:
    """A path that shows an episode can be flown.

    Attributes
    ----------
    label : str
        ``straight``, or ``turn <dpsi> deg, pitch <dtheta> deg at <t0> s for <dur> s``.
    clearance_m : float
        Its least clearance (true distance minus the vehicle radius), m.
    time_s : float
        When it reaches the goal, s.
    """

    label: str
    clearance_m: float
    time_s: float


@njit(cache=True, nogil=True)
def fly(start: FloatArray, heading: float, goal: FloatArray, speed: float, lim: FloatArray,
        current: FloatArray, t0: float, dpsi: float, dtheta: float, dur: float, dt: float,
        tol: float, out: FloatArray) -> int:  # pragma: no cover - compiled
    """Fly one manoeuvre; positions every ``dt`` into ``out`` (n_max, D); returns how many
    samples (negative when the goal is not reached in ``n_max``).

    ``lim``: r_max, q_max, theta_max, tau_yaw, tau_pitch. Straight at the goal before ``t0``
    and after ``t0 + dur``; in between the heading of the goal at ``t0`` plus ``dpsi`` and
    the pitch ``dtheta`` (in 2-D the pitch is ignored).
    """
    d = start.shape[0]
    n_max = out.shape[0]
    x = np.zeros(3)
    for i in range(d):
        x[i] = start[i]
    g = np.zeros(3)
    for i in range(d):
        g[i] = goal[i]
    psi, theta, r, q = heading, 0.0, 0.0, 0.0
    held = math.nan
    for s in range(n_max):
        for i in range(d):
            out[s, i] = x[i]
        dist = math.sqrt((g[0] - x[0]) ** 2 + (g[1] - x[1]) ** 2 + (g[2] - x[2]) ** 2)
        if dist < tol:
            return s + 1
        t = s * dt
        if t0 <= t < t0 + dur:
            if math.isnan(held):
                held = math.atan2(g[1] - x[1], g[0] - x[0])
            psi_d, theta_d = held + dpsi, dtheta
        else:
            psi_d = math.atan2(g[1] - x[1], g[0] - x[0])
            theta_d = math.atan2(-(g[2] - x[2]), math.hypot(g[0] - x[0], g[1] - x[1]))
        if d == 2:
            theta_d = 0.0
        theta_d = max(-lim[2], min(lim[2], theta_d))
        err = (psi_d - psi + math.pi) % (2.0 * math.pi) - math.pi
        r_c = max(-lim[0], min(lim[0], GAIN * err))
        q_c = max(-lim[1], min(lim[1], GAIN * (theta_d - theta)))
        r += (r_c - r) * min(1.0, dt / lim[3])
        q += (q_c - q) * min(1.0, dt / lim[4])
        psi += r * dt
        theta = max(-lim[2], min(lim[2], theta + q * dt))
        ct = math.cos(theta)
        x[0] += (speed * ct * math.cos(psi) + current[0]) * dt
        x[1] += (speed * ct * math.sin(psi) + current[1]) * dt
        if d == 3:
            x[2] += (-speed * math.sin(theta) + current[2]) * dt
    return -n_max


@njit(cache=True, nogil=True)
def witness_clearance(path: FloatArray, n: int, dt: float, data: FloatArray,
                      appear: FloatArray, radius: float,
                      stop_below: float) -> float:  # pragma: no cover - compiled
    """Least clearance of ``path[:n]`` (sample ``s`` at ``s dt``) to the rows of ``data``
    (true envelopes, moving with their velocities, existing from ``appear``), exact where it
    is below ``stop_below`` (and returned as soon as it is); otherwise a value at least
    ``stop_below`` (pass ``inf`` for the exact least clearance)."""
    d = path.shape[1]
    kk = data.shape[0]
    best = math.inf
    x = np.empty(d)
    for s in range(n):
        t = s * dt
        p = path[s]
        for k in range(kk):
            if t < appear[k]:
                continue
            # the envelope lies in the box |X_i| <= s_i of its frame: a lower bound
            box = 0.0
            for i in range(d):
                acc = 0.0
                for j in range(d):
                    acc += (p[j] - data[k, C_CENTER + j] - data[k, C_VEL + j] * t) * (
                        data[k, C_ROT + j * d + i])
                x[i] = acc
                out = abs(acc) - data[k, C_AXES + i]
                if out > 0.0:
                    box += out * out
            lower = math.sqrt(box) - radius
            if lower >= best or lower >= stop_below:
                continue
            c = distance_local_one(x, data[k, C_AXES:C_AXES + d],
                                   data[k, C_EXPS:C_EXPS + d]) - radius
            if c < best:
                best = c
                if best < stop_below and stop_below < math.inf:
                    return best
    return best


def _first_seen(sc: Scenario, path: FloatArray, n: int, dt: float, data: FloatArray,
                appear: FloatArray, need_m: float) -> float:
    """When the first obstacle that the straight run comes within ``need_m`` of is first
    sensed on that run (exists and its centre is within sensor range plus its size)."""
    d = sc.dims
    t = dt * np.arange(n)
    first = math.inf
    for k in range(data.shape[0]):
        one = np.ascontiguousarray(data[k:k + 1])
        if witness_clearance(path, n, dt, one, appear[k:k + 1], sc.vehicle.radius_m,
                             need_m) >= need_m:
            continue
        centres = data[k, C_CENTER:C_CENTER + d] + t[:, None] * data[k, C_VEL:C_VEL + d]
        far = np.linalg.norm(path[:n] - centres, axis=1) - float(np.linalg.norm(
            data[k, 3:3 + d]))
        seen = (far <= sc.sensor.range_m) & (t >= appear[k])
        if seen.any():
            first = min(first, float(t[np.argmax(seen)]))
    return first


def _manoeuvres(dims: int, t_seen: float, react_s: float) -> list[tuple[float, float, float,
                                                                       float]]:
    """(t0, dpsi, dtheta, dur) to try, the gentlest first."""
    out = []
    starts = [t_seen + react_s + dt for dt in (0.0, 3.0, 8.0, 15.0)]
    pitches = [0.0] if dims == 2 else [0.0, 15.0, -15.0, 25.0, -25.0]
    for dur in (8.0, 15.0, 25.0, 40.0):
        for yaw in (20.0, 40.0, 60.0, 90.0, 120.0):
            for t0 in starts:
                for sign in (1.0, -1.0):
                    for pitch in pitches:
                        out.append((t0, math.radians(sign * yaw), math.radians(pitch), dur))
    if dims == 3:
        for dur in (8.0, 15.0, 25.0):
            for t0 in starts:
                for pitch in (15.0, -15.0, 25.0, -25.0):
                    out.append((t0, 0.0, math.radians(pitch), dur))
    out.sort(key=lambda m: (abs(m[1]) + abs(m[2])) * m[3])
    return out


def find_witness(sc: Scenario, *, need_m: float, react_s: float = 1.0, dt_s: float = 0.25,
                 time_share: float = 0.6) -> Witness | None:
    """The first witness of the scenario (see the module docstring), or None.

    Parameters
    ----------
    sc : Scenario
    need_m : float
        Least clearance the witness keeps, m.
    react_s : float
        It reacts this long after the first obstacle in its way is sensed, s.
    dt_s : float
        Its time step (and that of the clearance check), s.
    time_share : float
        It reaches the goal within this share of ``sc.t_max_s``.
    """
    d = sc.dims
    v = sc.vehicle
    lim = np.array([v.max_yaw_rate, v.max_pitch_rate, v.max_pitch, v.yaw_time_constant_s,
                    v.pitch_time_constant_s])
    current = np.zeros(3)
    if sc.current_mps is not None:
        current[:d] = sc.current_mps
    # every obstacle as a row, whether it exists at t = 0 or not (``appear`` says when)
    data = np.ascontiguousarray(ObstacleSet.from_obstacles(
        [replace(o, appear_at=None) for o in sc.obstacles], 0.0, dim=d).data) if (
        sc.obstacles) else np.zeros((0, 21))
    appear = np.array([-math.inf if o.appear_at is None else o.appear_at
                       for o in sc.obstacles], dtype=np.float64)
    start, goal = np.asarray(sc.start, dtype=np.float64), np.asarray(sc.goal, dtype=np.float64)
    n_max = int(time_share * sc.t_max_s / dt_s)
    path = np.empty((n_max, d))
    tol = sc.goal_tolerance_m
    zlim = sc.depth_limits_m

    def clear(n: int, below: float = need_m) -> float:
        if zlim is not None and d == 3 and (np.any(path[:n, 2] < zlim[0])
                                            or np.any(path[:n, 2] > zlim[1])):
            return -math.inf
        return float(witness_clearance(path, n, dt_s, data, appear, v.radius_m, below))

    n = fly(start, sc.heading, goal, v.speed_mps, lim, current, math.inf, 0.0, 0.0, 0.0,
            dt_s, tol, path)
    if n > 0:
        c = clear(n)
        if c >= need_m:
            return Witness("straight", clear(n, math.inf), n * dt_s)
    t_seen = _first_seen(sc, path, abs(n), dt_s, data, appear, need_m)
    if not math.isfinite(t_seen):
        t_seen = 0.0
    for t0, dpsi, dtheta, dur in _manoeuvres(d, t_seen, react_s):
        n = fly(start, sc.heading, goal, v.speed_mps, lim, current, t0, dpsi, dtheta, dur,
                dt_s, tol, path)
        if n <= 0:
            continue
        c = clear(n)
        if c >= need_m:
            label = (f"turn {math.degrees(dpsi):+.0f} deg, pitch {math.degrees(dtheta):+.0f} "
                     f"deg at {t0:.1f} s for {dur:.0f} s")
            return Witness(label, clear(n, math.inf), n * dt_s)
    return None
