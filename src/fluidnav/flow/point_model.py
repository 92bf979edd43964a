"""The point model (SPEC 4): a point that moves with the interfered flow, with a guard.

:func:`point_step_into` is one guarded step (a numba kernel, also used by the rolling
optimisation); :func:`integrate_point_model` integrates a whole path into a :class:`PointPath`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..errors import FlowError
from ..geometry.superquadric import FloatArray, gamma_grad_local
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, Obstacle, ObstacleSet
from .kernel import _check_inputs, ubar_point_into
from .params import FlowParams

__all__ = ["PointPath", "point_step_into", "integrate_point_model"]

# -- the point model (SPEC 4) ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class PointPath:
    """A point-model path.

    Attributes
    ----------
    positions : ndarray, shape (steps + 1, D)
        From the start, one row per step.
    times : ndarray, shape (steps + 1,)
    reached : bool
        Whether ``||P - G|| < tol`` was reached within ``max_steps``.
    steps : int
    length : float
        Summed step lengths, m.
    min_gamma : float
        Least Gamma over the positions after each step (inf with no obstacles).
    guarded_steps : int
        Sub-steps where the plain Euler step would have entered an envelope and the guard
        of :func:`point_step_into` acted (0 on ordinary paths).
    """

    positions: FloatArray
    times: FloatArray
    reached: bool
    steps: int
    length: float
    min_gamma: float
    guarded_steps: int = 0


@njit(cache=True)
def _entered(
    q: FloatArray, obs: FloatArray, h: float, ref: FloatArray, x: FloatArray, gl: FloatArray
) -> int:  # pragma: no cover - compiled
    """Index of an obstacle (moved by ``velocity * h``) that ``q`` has entered, or -1.

    Entered means Gamma < 1 where it was >= 1 before (``ref``), or Gamma decreased inside.
    """
    d = q.shape[0]
    for k in range(obs.shape[0]):
        for i in range(d):
            acc = 0.0
            for j in range(d):
                c = obs[k, C_CENTER + j] + obs[k, C_VEL + j] * h
                acc += (q[j] - c) * obs[k, C_ROT + j * d + i]
            x[i] = acc
        g = gamma_grad_local(x, obs[k, C_AXES : C_AXES + d], obs[k, C_EXPS : C_EXPS + d], gl)
        if g < 1.0 and g < ref[k]:
            return k
    return -1


@njit(cache=True)
def point_step_into(
    p: FloatArray, goal: FloatArray, obs: FloatArray, prm: FloatArray, dt: float,
    out: FloatArray,
) -> int:  # pragma: no cover - compiled
    """One guarded step of the point model from ``p`` over ``dt`` into ``out``.

    The step is ``p + ubar(p) dt`` unless that would enter an envelope (which the continuous
    flow does not do, except in the crevice where two envelopes nearly touch): then the step
    is halved, up to three times, and where even an eighth of it enters, the inward normal
    part of the flow is removed for that sub-step (the point slides along the surface, or
    waits where it cannot). Returns the number of sub-steps that needed the guard (0 normally).
    """
    d = p.shape[0]
    nk = obs.shape[0]
    v = np.empty(d)
    q = p.copy()
    cand = np.empty(d)
    x = np.empty(d)
    gl = np.empty(d)
    ref = np.empty(nk)
    guarded = 0
    done = 0.0
    while done < dt * (1.0 - 1e-12):
        # obstacles at the start of this sub-step
        sub = obs.copy()
        for k in range(nk):
            for i in range(d):
                sub[k, C_CENTER + i] += obs[k, C_VEL + i] * done
        for k in range(nk):
            for i in range(d):
                acc = 0.0
                for j in range(d):
                    acc += (q[j] - sub[k, C_CENTER + j]) * sub[k, C_ROT + j * d + i]
                x[i] = acc
            ref[k] = gamma_grad_local(
                x, sub[k, C_AXES : C_AXES + d], sub[k, C_EXPS : C_EXPS + d], gl)
        ubar_point_into(q, goal, sub, prm, v)
        rest = dt - done
        ok = False
        for m in range(4):
            h = min(rest, dt / (1 << m))
            for i in range(d):
                cand[i] = q[i] + v[i] * h
            if _entered(cand, sub, h, ref, x, gl) < 0:
                ok = True
                break
        if not ok:
            guarded += 1
            # remove the inward normal components of the envelopes entered, then check
            for _ in range(4):
                k = _entered(cand, sub, h, ref, x, gl)
                if k < 0:
                    ok = True
                    break
                for i in range(d):
                    acc = 0.0
                    for j in range(d):
                        acc += (q[j] - sub[k, C_CENTER + j]) * sub[k, C_ROT + j * d + i]
                    x[i] = acc
                gamma_grad_local(x, sub[k, C_AXES : C_AXES + d], sub[k, C_EXPS : C_EXPS + d], gl)
                nn = 0.0
                nv = 0.0
                for i in range(d):
                    acc = 0.0
                    for j in range(d):
                        acc += sub[k, C_ROT + i * d + j] * gl[j]
                    x[i] = acc
                    nn += acc * acc
                for i in range(d):
                    nv += x[i] * (v[i] - sub[k, C_VEL + i])
                if nn > 0.0 and nv < 0.0:
                    for i in range(d):
                        v[i] -= x[i] * nv / nn
                for i in range(d):
                    cand[i] = q[i] + v[i] * h
            if not ok:
                for i in range(d):
                    cand[i] = q[i]  # wait here for this sub-step
        for i in range(d):
            q[i] = cand[i]
        done += h
    for i in range(d):
        out[i] = q[i]
    return guarded


@njit(cache=True)
def _integrate_cv(
    start: FloatArray,
    goal: FloatArray,
    obs0: FloatArray,
    prm: FloatArray,
    t0: float,
    dt: float,
    tol: float,
    max_steps: int,
    out: FloatArray,
) -> tuple[int, float, float, int]:  # pragma: no cover - compiled
    d = start.shape[0]
    obs = obs0.copy()
    nk = obs.shape[0]
    gl = np.empty(d)
    x = np.empty(d)
    v = np.empty(d)
    for i in range(d):
        out[0, i] = start[i]
    length = 0.0
    min_gam = math.inf
    steps = 0
    guarded = 0
    for j in range(max_steps):
        dist = 0.0
        for i in range(d):
            dist += (out[j, i] - goal[i]) ** 2
        if math.sqrt(dist) < tol:
            break
        t = t0 + j * dt
        for k in range(nk):
            for i in range(d):
                obs[k, C_CENTER + i] = obs0[k, C_CENTER + i] + obs0[k, C_VEL + i] * (t - t0)
        guarded += point_step_into(out[j], goal, obs, prm, dt, v)
        step = 0.0
        for i in range(d):
            out[j + 1, i] = v[i]
            step += (v[i] - out[j, i]) ** 2
        length += math.sqrt(step)
        steps = j + 1
        tn = t0 + (j + 1) * dt
        for k in range(nk):
            for i in range(d):
                acc = 0.0
                for m in range(d):
                    c = obs0[k, C_CENTER + m] + obs0[k, C_VEL + m] * (tn - t0)
                    acc += (out[j + 1, m] - c) * obs0[k, C_ROT + m * d + i]
                x[i] = acc
            gk = gamma_grad_local(x, obs0[k, C_AXES : C_AXES + d], obs0[k, C_EXPS : C_EXPS + d], gl)
            if gk < min_gam:
                min_gam = gk
    return steps, length, min_gam, guarded


def integrate_point_model(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Sequence[Obstacle] | ObstacleSet,
    params: FlowParams,
    *,
    dt: float,
    tol: float,
    max_steps: int,
    t0: float = 0.0,
) -> PointPath:
    """Integrate ``P_{j+1} = P_j + ubar(P_j, t_j) dt`` until ``||P - G|| < tol`` (SPEC 4).

    Parameters
    ----------
    start, goal : array_like, shape (D,)
    obstacles : sequence of Obstacle, or ObstacleSet
        Envelopes as the planner avoids them (grow them first for a vehicle's size). An
        ``ObstacleSet`` is moved at its constant velocities; obstacles may also follow
        trajectories and appear late.
    params : FlowParams
    dt : float
        Step, s (> 0).
    tol : float
        Goal tolerance, m (> 0).
    max_steps : int
        At most this many steps.
    t0 : float
        Time of the start, s.

    Returns
    -------
    PointPath

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> path = integrate_point_model([0, 0, 0], [100, 0, 0], [sphere((50, 0, 0), 10)],
    ...                              FlowParams(speed=2.0), dt=0.5, tol=1.0, max_steps=5000)
    >>> path.reached, path.steps
    (True, 113)
    """
    for name, value in (("dt", dt), ("tol", tol)):
        if not (math.isfinite(value) and value > 0):
            raise FlowError(f"{name}: must be > 0, got {value}")
    if int(max_steps) != max_steps or max_steps < 0:
        raise FlowError(f"max_steps: must be a whole number >= 0, got {max_steps}")
    if isinstance(obstacles, ObstacleSet):
        oset: ObstacleSet | None = obstacles
        dim = obstacles.dim
        obs_list: list[Obstacle] = []
    else:
        obs_list = list(obstacles)
        dim = obs_list[0].dim if obs_list else len(np.asarray(start))
        simple = all(o.trajectory is None and o.appear_at is None for o in obs_list)
        oset = ObstacleSet.from_obstacles(obs_list, t0, dim=dim) if simple else None
    p0 = np.asarray(start, dtype=np.float64)
    g = np.asarray(goal, dtype=np.float64)
    _check_inputs(p0, g, oset if oset is not None else ObstacleSet.empty(dim))
    out = np.empty((int(max_steps) + 1, dim))
    if oset is not None:
        steps, length, min_gam, guarded = _integrate_cv(
            p0, g, np.ascontiguousarray(oset.data), params.array, float(t0), float(dt),
            float(tol), int(max_steps), out,
        )
    else:
        steps, length, min_gam, guarded = _integrate_general(
            p0, g, obs_list, params, float(t0), float(dt), float(tol), int(max_steps), out
        )
    pos = out[: steps + 1].copy()
    if not np.all(np.isfinite(pos)):
        raise FlowError("point model: the path is not finite (check the obstacles and the goal)")
    reached = bool(np.linalg.norm(pos[-1] - g) < tol)
    return PointPath(
        positions=pos,
        times=np.asarray(t0 + dt * np.arange(steps + 1), dtype=np.float64),
        reached=reached,
        steps=int(steps),
        length=float(length),
        min_gamma=float(min_gam),
        guarded_steps=int(guarded),
    )


def _integrate_general(
    p0: FloatArray,
    g: FloatArray,
    obstacles: list[Obstacle],
    params: FlowParams,
    t0: float,
    dt: float,
    tol: float,
    max_steps: int,
    out: FloatArray,
) -> tuple[int, float, float, int]:
    """The point model with trajectories and appearance times, one ObstacleSet per step."""
    dim = p0.shape[0]
    out[0] = p0
    v = np.empty(dim)
    length, min_gam, steps, guarded = 0.0, math.inf, 0, 0
    prm = params.array
    for j in range(max_steps):
        if np.linalg.norm(out[j] - g) < tol:
            break
        oset = ObstacleSet.from_obstacles(obstacles, t0 + j * dt, dim=dim)
        guarded += point_step_into(out[j], g, np.ascontiguousarray(oset.data), prm, dt, v)
        out[j + 1] = v
        length += float(np.linalg.norm(out[j + 1] - out[j]))
        steps = j + 1
        after = ObstacleSet.from_obstacles(obstacles, t0 + steps * dt, dim=dim)
        if len(after):
            min_gam = min(min_gam, float(np.min(after.gamma(out[j + 1]))))
    return steps, length, min_gam, guarded
