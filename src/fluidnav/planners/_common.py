"""What every planner shares: the goal-in-the-turning-circle rule, path angles, the command,
and compiled helpers over the rows of an :class:`~fluidnav.obstacles.ObstacleSet`.

The baselines (``apf``, ``vo``, ``dwa``, ``modulation``, ``orca``, ``straight``) and the flow
planners see the same vehicle, the same sensing and the same planning envelopes; they also
share one rule for a goal inside the vehicle's turning circle (:func:`goal_in_turn_circle`):
steering straight at such a goal circles it for ever, so every planner runs on straight until
it can turn onto it (:func:`steer`).

Examples
--------
>>> goal_in_turn_circle(np.zeros(2), 0.0, np.array([0.0, 5.0]), 1.5, math.radians(15.0))
True
>>> goal_in_turn_circle(np.zeros(2), 0.0, np.array([20.0, 0.0]), 1.5, math.radians(15.0))
False
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray, distance_local_one, gamma_grad_local
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL
from ..vehicles.params import VehicleParams
from .base import Command, Observation

__all__ = ["goal_in_turn_circle", "path_angles", "steer", "row_distance", "row_gamma_normal",
           "row_bound"]


TURN_SLACK = 1.0
"""The turning circle's radius in units of U / r_max (the vehicle's rate lags, so it turns a
little wider; 1.25 was tried with issue 13's finer rolling step and withdrawn with it)."""


def goal_in_turn_circle(position: FloatArray, heading: float, goal: FloatArray, speed: float,
                        max_yaw_rate: float) -> bool:
    """Is the goal, seen from above, inside one of the vehicle's two turning circles?

    The circles have the radius ``TURN_SLACK * speed / max_yaw_rate`` and touch the vehicle's
    track on either side; a goal inside one cannot be reached by turning towards it.
    """
    rel = np.asarray(goal, dtype=np.float64)[:2] - np.asarray(position, dtype=np.float64)[:2]
    radius = TURN_SLACK * speed / max_yaw_rate
    if float(rel @ rel) > 4.0 * radius * radius:
        return False
    c, s = math.cos(heading), math.sin(heading)
    side = -s * rel[0] + c * rel[1]  # to starboard (+) or port (-)
    ahead = c * rel[0] + s * rel[1]
    return bool(ahead * ahead + (abs(side) - radius) ** 2 < radius * radius)


def path_angles(direction: FloatArray, dims: int, max_pitch: float) -> tuple[float, float]:
    """Heading and pitch (rad) of a direction, the pitch within ``+-max_pitch`` (0 in 2-D)."""
    psi = math.atan2(float(direction[1]), float(direction[0]))
    if dims == 2:
        return psi, 0.0
    theta = math.atan2(-float(direction[2]), math.hypot(float(direction[0]),
                                                        float(direction[1])))
    return psi, max(-max_pitch, min(max_pitch, theta))


def unit_or_last(vector: FloatArray, floor: float, last: FloatArray | None,
                 ob: Observation) -> FloatArray:
    """``vector`` made unit; where it vanishes (norm <= ``floor``: a local minimum of a field,
    the saddle point of a flow), the ``last`` direction, or at first the vehicle's own."""
    n = float(np.linalg.norm(vector))
    if n > floor:
        return vector / n
    if last is not None:
        return last
    return np.asarray(ob.velocity, dtype=np.float64) / max(ob.speed, 1e-12)


def steer(ob: Observation, direction: FloatArray, vehicle: VehicleParams, lookahead_m: float,
          *, mode: str = "track", threat: int = -1) -> Command:
    """The command that heads along ``direction`` (unit), with the shared turning-circle rule.

    The target lies ``lookahead_m`` ahead along ``direction``; while the goal is inside the
    turning circle the vehicle runs on along its own velocity instead.
    """
    dims = ob.dims
    p = np.asarray(ob.position, dtype=np.float64)
    path = direction
    if goal_in_turn_circle(p, ob.heading, ob.goal, ob.speed, vehicle.max_yaw_rate):
        ahead = np.asarray(ob.velocity, dtype=np.float64)
        path = ahead / max(float(np.linalg.norm(ahead)), 1e-12)
    psi, theta = path_angles(path, dims, vehicle.max_pitch)
    return Command(direction=direction, target=p + path * lookahead_m, path_psi=psi,
                   path_theta=theta, mode=mode, threat=threat)


@njit(cache=True, nogil=True)
def row_bound(data: FloatArray, k: int, d: int) -> float:  # pragma: no cover - compiled
    """A radius about row ``k``'s centre that contains its envelope (``|s|``: every point of
    a superquadric has ``|X_i| <= s_i``)."""
    acc = 0.0
    for i in range(d):
        acc += data[k, C_AXES + i] ** 2
    return math.sqrt(acc)


@njit(cache=True, nogil=True)
def _local(p: FloatArray, data: FloatArray, k: int, t: float, d: int,
           x: FloatArray) -> None:  # pragma: no cover - compiled
    """``x = R^T (p - c(t))``: ``p`` in row ``k``'s frame, its centre moved for ``t`` s."""
    for i in range(d):
        acc = 0.0
        for j in range(d):
            acc += (p[j] - data[k, C_CENTER + j] - data[k, C_VEL + j] * t) * (
                data[k, C_ROT + j * d + i])
        x[i] = acc


@njit(cache=True, nogil=True)
def row_distance(p: FloatArray, data: FloatArray, k: int, t: float,
                 d: int) -> float:  # pragma: no cover - compiled
    """Signed true distance from ``p`` to row ``k``'s envelope ``t`` s ahead (negative
    inside)."""
    x = np.empty(d)
    _local(p, data, k, t, d, x)
    return distance_local_one(x, data[k, C_AXES:C_AXES + d], data[k, C_EXPS:C_EXPS + d])


@njit(cache=True, nogil=True)
def row_gamma_normal(p: FloatArray, data: FloatArray, k: int, t: float, d: int,
                     normal: FloatArray) -> float:  # pragma: no cover - compiled
    """Gamma of row ``k`` at ``p`` (``t`` s ahead) and, into ``normal``, the unit outward
    normal ``R grad Gamma / |.|`` in the world frame (the direction from the centre where the
    gradient vanishes)."""
    x = np.empty(d)
    grad = np.empty(d)
    _local(p, data, k, t, d, x)
    g = gamma_grad_local(x, data[k, C_AXES:C_AXES + d], data[k, C_EXPS:C_EXPS + d], grad)
    n2 = 0.0
    for i in range(d):
        acc = 0.0
        for j in range(d):
            acc += data[k, C_ROT + i * d + j] * grad[j]
        normal[i] = acc
        n2 += acc * acc
    if n2 > 1e-24:
        nn = math.sqrt(n2)
        for i in range(d):
            normal[i] /= nn
        return g
    r2 = 0.0
    for i in range(d):
        normal[i] = p[i] - data[k, C_CENTER + i] - data[k, C_VEL + i] * t
        r2 += normal[i] ** 2
    rn = math.sqrt(r2)
    for i in range(d):
        normal[i] = normal[i] / rn if rn > 0.0 else (1.0 if i == 0 else 0.0)
    return g
