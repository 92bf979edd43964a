"""The plain velocity obstacle (Fiorini & Shiller 1998), non-reciprocal: a baseline.

Every cycle the planner tries a grid of own velocities at cruise speed: headings within what
the vehicle can turn in ``window_s`` at its yaw-rate limit, pitches within what it can pitch
in that time at its pitch-rate limit and inside its pitch limit (3-D). A velocity is in the
velocity obstacle of an envelope when, keeping it while the obstacle keeps its own velocity,
the vehicle would enter the envelope within ``horizon_s`` (the truncated VO, tested exactly on
the superquadric by stepping the relative motion every ``step_s``; static envelopes are VOs
of zero velocity). Of the velocities outside every VO the one nearest the preferred velocity
(straight at the goal) wins; if none is free, the one whose first contact is latest, ties
to the preferred one.

No reciprocity (the other vessels do not avoid), no prediction of the vehicle's own turn: the
method as a user would write it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..obstacles import C_CENTER, C_VEL, gamma_row
from ..vehicles.params import VehicleParams
from ._common import path_angles, row_bound, steer
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["VOOptions", "VOPlanner"]


@dataclass(frozen=True, slots=True, kw_only=True)
class VOOptions:
    """The velocity obstacle's keys under ``planner.options`` (tuned: ``benchmarks/tune.py``)."""

    horizon_s: float = field(default=12.0, metadata={
        "doc": "Truncation of the velocity obstacles: contacts later than this are ignored, s.",
        "gt": 0})
    window_s: float = field(default=8.0, metadata={
        "doc": "The heading (and pitch) grid spans what the vehicle can turn in this time, s.",
        "gt": 0})
    headings: int = field(default=25, metadata={"doc": "Headings in the grid.", "ge": 3,
                                                "le": 361})
    pitches: int = field(default=5, metadata={"doc": "Pitches in the grid (3-D).", "ge": 1,
                                              "le": 61})
    step_s: float = field(default=0.25, metadata={
        "doc": "Time step of the contact test along the relative motion, s.", "gt": 0})


@njit(cache=True, nogil=True)
def _first_contact(p: FloatArray, vel: FloatArray, data: FloatArray, rows: np.ndarray,
                   horizon: float, step: float) -> float:  # pragma: no cover - compiled
    """Earliest time in [0, horizon] at which ``p + vel t`` enters an envelope (moving with
    its velocity); ``inf`` if none. Already inside one, contact means going deeper."""
    d = p.shape[0]
    q = np.empty(d)
    n = int(math.ceil(horizon / step))
    best = math.inf
    for m in range(rows.shape[0]):
        k = rows[m]
        g0 = gamma_row(p, data, k, 0.0, d)
        prev = g0
        for s in range(1, n + 1):
            t = s * step
            if t >= best:
                break
            for i in range(d):
                q[i] = p[i] + vel[i] * t
            g = gamma_row(q, data, k, t, d)
            if (g0 >= 1.0 and g < 1.0) or (g0 < 1.0 and g < prev):
                best = t
                break
            if g0 < 1.0:
                break  # inside and leaving: not a contact
            prev = g
    return best


@njit(cache=True, nogil=True)
def _choose(p: FloatArray, speed: float, cand_psi: FloatArray, cand_theta: FloatArray,
            pref: FloatArray, data: FloatArray, horizon: float, step: float,
            out: FloatArray) -> int:  # pragma: no cover - compiled
    """Write the chosen unit direction into ``out``; return the candidate's index."""
    d = p.shape[0]
    reach = np.empty(data.shape[0], dtype=np.bool_)
    for k in range(data.shape[0]):
        c2 = 0.0
        vk = 0.0
        for i in range(d):
            c2 += (p[i] - data[k, C_CENTER + i]) ** 2
            vk += data[k, C_VEL + i] ** 2
        reach[k] = math.sqrt(c2) - row_bound(data, k, d) <= (speed + math.sqrt(vk)) * horizon
    rows = np.flatnonzero(reach)
    vel = np.empty(d)
    best, best_free = -1, False
    best_t, best_cos = -1.0, -2.0
    for c in range(cand_psi.shape[0]):
        ct = math.cos(cand_theta[c])
        vel[0] = speed * ct * math.cos(cand_psi[c])
        vel[1] = speed * ct * math.sin(cand_psi[c])
        if d == 3:
            vel[2] = -speed * math.sin(cand_theta[c])
        cos = 0.0
        for i in range(d):
            cos += vel[i] * pref[i] / speed
        t = _first_contact(p, vel, data, rows, horizon, step)
        free = t == math.inf
        if free:
            if not best_free or cos > best_cos:
                best, best_free, best_cos = c, True, cos
        elif not best_free and (t > best_t or (t == best_t and cos > best_cos)):
            best, best_t, best_cos = c, t, cos
    ct = math.cos(cand_theta[best])
    out[0] = ct * math.cos(cand_psi[best])
    out[1] = ct * math.sin(cand_psi[best])
    if d == 3:
        out[2] = -math.sin(cand_theta[best])
    return best


@register("vo")
class VOPlanner:
    """Plain velocity obstacle, non-reciprocal, on a heading grid within the turn limits.

    Parameters
    ----------
    dims : int
        2 or 3.
    options : Options, optional
    vehicle : VehicleParams, optional
    lookahead_m : float
        The guidance target lies this far along the chosen velocity.

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, sphere
    >>> vessel = sphere((20.0, 0.0, 10.0), 2.0, velocity=(-1.0, 0.0, 0.0)).grown(1.5)
    >>> p = VOPlanner(dims=3)
    >>> cmd = p.plan(Observation(t=0.0, position=np.array([0.0, 0.0, 10.0]),
    ...     velocity=np.array([1.5, 0.0, 0.0]), heading=0.0, pitch=0.0, speed=1.5,
    ...     goal=np.array([50.0, 0.0, 10.0]), obstacles=ObstacleSet.from_obstacles([vessel])))
    >>> bool(abs(cmd.direction[1]) + abs(cmd.direction[2]) > 0.2)  # off the vessel's line
    True
    """

    name = "vo"
    Options = VOOptions

    def __init__(self, dims: int = 3, options: VOOptions | None = None, *,
                 vehicle: VehicleParams | None = None, lookahead_m: float = 5.0) -> None:
        self.dims = dims
        self.options = options if options is not None else VOOptions()
        self.vehicle = vehicle if vehicle is not None else VehicleParams()
        self.lookahead_m = lookahead_m

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> VOPlanner:
        """The planner for the scenario's vehicle, with its ``planner.options``."""
        return cls(scenario.dims, scenario.planner.options, vehicle=scenario.vehicle,
                   lookahead_m=scenario.tracker.lookahead_m)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to forget."""

    def candidates(self, heading: float, pitch: float, want: tuple[float, float]
                   ) -> tuple[FloatArray, FloatArray]:
        """The heading and pitch grid (rad) reachable in ``window_s`` from the attitude, and,
        first, the wanted angles ``want`` brought into it (the goal direction, when it lies
        inside the window, is tried as it is)."""
        o, v = self.options, self.vehicle
        span = min(math.pi, v.max_yaw_rate * o.window_s)
        off = (want[0] - heading + math.pi) % (2.0 * math.pi) - math.pi
        psi = np.concatenate([[heading + max(-span, min(span, off))],
                              heading + np.linspace(-span, span, o.headings)])
        if self.dims == 2:
            return psi, np.zeros_like(psi)
        lim = v.max_pitch
        lo = max(-lim, pitch - v.max_pitch_rate * o.window_s)
        hi = min(lim, pitch + v.max_pitch_rate * o.window_s)
        theta = np.linspace(lo, hi, o.pitches) if o.pitches > 1 else np.array([pitch])
        mesh_p, mesh_t = np.meshgrid(psi[1:], theta)
        return (np.concatenate([psi[:1], mesh_p.ravel()]),
                np.concatenate([[max(lo, min(hi, want[1]))], mesh_t.ravel()]))

    def plan(self, observation: Observation) -> Command:
        """The free velocity nearest the goal direction."""
        ob = observation
        p = np.asarray(ob.position, dtype=np.float64)
        to_goal = np.asarray(ob.goal, dtype=np.float64) - p
        pref = to_goal / max(float(np.linalg.norm(to_goal)), 1e-12)
        if not len(ob.obstacles):
            return steer(ob, pref, self.vehicle, self.lookahead_m)
        psi, theta = self.candidates(ob.heading, ob.pitch,
                                     path_angles(pref, self.dims, math.pi / 2.0))
        direction = np.empty(self.dims)
        best = _choose(p, ob.speed, psi, theta, pref, np.ascontiguousarray(ob.obstacles.data),
                       self.options.horizon_s, self.options.step_s, direction)
        return steer(ob, direction, self.vehicle, self.lookahead_m,
                     mode="track" if best == 0 else "evade")
