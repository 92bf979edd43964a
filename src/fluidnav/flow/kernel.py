"""The compiled interfered flow (SPEC 2-3) and the checked public :func:`ubar`.

The hot path is the numba kernel :func:`ubar_point_into`, which evaluates the flow at one point
for an :class:`~fluidnav.obstacles.ObstacleSet`; :func:`ubar` wraps it for any number of points
with checks. :func:`fluidnav.flow.reference.ubar_numpy` is the same field written plainly, the
slow path the kernel is tested against.

Inside an envelope (where the planner must never be) the repulsion and tangential coefficients
``|Gamma|^(-1/rho)`` and ``|Gamma|^(-1/sigma)`` saturate at 2, which reflects the inward part
of the flow outward and keeps the field bounded; at an obstacle's exact centre, where no normal
exists, the flow is turned back along itself. Outside every envelope nothing is clipped.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..errors import FlowError
from ..geometry.superquadric import FloatArray, _as_points, gamma_pow_local, grad_component
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, ObstacleSet
from .params import (
    COEF_MAX,
    P_DYN,
    P_INF,
    P_LAM,
    P_RHO0,
    P_SIGMA0,
    P_TAIL,
    P_TAU,
    P_THETA,
    P_U,
    VERTICAL,
    WEIGHT_NEAR,
    FlowParams,
)
from .weighting import _weights_ws

__all__ = ["ubar", "ubar_point_into", "ubar_many_into"]


@njit(cache=True, inline="always")
def _coef(gam: float, r: float) -> float:  # pragma: no cover - compiled
    """``|Gamma|^(-1/r)``, saturated at COEF_MAX inside; the limit for ``r -> 0``."""
    if gam <= 0.0:
        return COEF_MAX
    if r <= 0.0:
        if gam > 1.0:
            return 0.0
        return 1.0 if gam == 1.0 else COEF_MAX
    x = -math.log(gam) / r
    if x >= 0.6931471805599453:  # log 2
        return COEF_MAX
    return math.exp(x)


@njit(cache=True, inline="always")
def _taper(gap: float, reach: float) -> float:  # pragma: no cover - compiled
    """1 up to ``reach``, a C1 smoothstep down to exactly 0 at ``2 reach``."""
    if gap <= reach:
        return 1.0
    if gap >= 2.0 * reach:
        return 0.0
    s = (gap - reach) / reach
    return 1.0 - s * s * (3.0 - 2.0 * s)


@njit(cache=True)
def ubar_point_into(
    p: FloatArray, goal: FloatArray, obs: FloatArray, prm: FloatArray, out: FloatArray
) -> None:  # pragma: no cover - compiled
    """Interfered flow at one point, written into ``out``; no checks (the hot path).

    Parameters
    ----------
    p, goal : (D,) float64
    obs : (K, NCOL) float64, ``ObstacleSet.data``
    prm : (NPRM,) float64, ``FlowParams.array``
    out : (D,) float64, written
    """
    _ubar_ws(p, goal, obs, prm, out, ubar_scratch(obs.shape[0], p.shape[0]))


@njit(cache=True)
def ubar_scratch(nk: int, d: int) -> tuple[np.ndarray, ...]:  # pragma: no cover - compiled
    """The scratch of :func:`_ubar_ws`, up to ``nk`` obstacles in ``d``-D (for many points)."""
    return (np.empty(nk), np.empty((nk, d)), np.empty(nk), np.empty(nk), np.empty(nk),
            np.empty(nk), np.empty(nk), np.empty(nk, dtype=np.bool_),
            np.empty(WEIGHT_NEAR, dtype=np.int64), np.empty(WEIGHT_NEAR),
            np.empty((2, WEIGHT_NEAR)), np.empty((8, d)))


# One function, long: the hot path (ubar_point_into's body). Its passes (Gamma and normals,
# weights, reference velocity, modulation) share per-obstacle scratch arrays, allocated by the
# caller (once for many points) and read in the order written; it is kept whole, each value
# made by the same operations in the same order, so that the field (and every trajectory) stays
# the same bit for bit.
@njit(cache=True)
def _ubar_ws(
    p: FloatArray, goal: FloatArray, obs: FloatArray, prm: FloatArray, out: FloatArray,
    scr: tuple[np.ndarray, ...],
) -> None:  # pragma: no cover - compiled
    """:func:`ubar_point_into` in the scratch arrays ``scr`` of :func:`ubar_scratch` (for at
    least ``obs``'s rows): the same operations, no allocation."""
    s_gam, s_gl, s_dd2, s_tp, s_w, s_ginv, s_lw, s_keep, s_near, s_near_g, s_f_m, vec = scr
    d = p.shape[0]
    nk = obs.shape[0]
    big_u = prm[P_U]
    # initial flow u = -U (P - G)/||P - G||
    u = vec[0]
    dg2 = 0.0
    for i in range(d):
        u[i] = p[i] - goal[i]
        dg2 += u[i] * u[i]
    dg = math.sqrt(dg2)
    if dg > 0.0:
        for i in range(d):
            u[i] *= -big_u / dg
    else:
        for i in range(d):
            u[i] = 0.0
    if nk == 0:
        for i in range(d):
            out[i] = u[i]
        return

    # pass 1: Gamma, the powers of its gradient (obstacle frame), distance to centre
    gam = s_gam[:nk]
    gl = s_gl[:nk]  # the powers of the gradient, then (pass 2) the gradient, obstacle frame
    dd2 = s_dd2[:nk]  # squared distance to the centre
    tp = s_tp[:nk]
    x = vec[1]
    nrm = vec[2]  # gradient in the world frame, of the obstacle at hand
    reach = prm[P_INF]
    n_active = 0
    dp = vec[7]
    for k in range(nk):
        for j in range(d):
            dp[j] = p[j] - obs[k, C_CENTER + j]
        dd = 0.0
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += dp[j] * obs[k, C_ROT + j * d + i]
            x[i] = acc
            dd += acc * acc
        dd2[k] = dd
        if dd <= reach * reach:  # sqrt(dd) <= reach (sqrt(r * r) == r in IEEE arithmetic)
            tp[k] = 1.0
        else:
            size = 0.0
            for i in range(d):
                size += obs[k, C_AXES + i] * obs[k, C_AXES + i]
            tp[k] = _taper(math.sqrt(dd) - math.sqrt(size), reach)
        if tp[k] == 0.0:
            gam[k] = math.inf
            continue
        n_active += 1
        # the gradient's powers only: pass 2 makes the gradient of the weights kept
        gam[k] = gamma_pow_local(x, obs[k, C_AXES : C_AXES + d], obs[k, C_EXPS : C_EXPS + d],
                                 gl[k])

    if n_active == 0:
        for i in range(d):
            out[i] = u[i]
        return

    # weights (P 7), leaving out those that cannot move the flow by WEIGHT_TOL U
    vmax2 = 0.0
    for k in range(nk):
        if tp[k] > 0.0:
            vn2 = 0.0
            for i in range(d):
                vn2 += obs[k, C_VEL + i] * obs[k, C_VEL + i]
            vmax2 = max(vmax2, vn2)
    w = s_w[:nk]
    for k in range(nk):
        w[k] = 0.0
    _weights_ws(gam, tp, big_u, math.sqrt(vmax2), w, s_ginv[:nk], s_near, s_near_g, s_f_m,
                s_keep[:nk], s_lw[:nk])

    # reference velocity of the moving obstacles (P 9)
    lam = prm[P_LAM]
    v = vec[3]
    for i in range(d):
        v[i] = 0.0
    weighted = prm[P_DYN] != 0.0
    best = 0.0
    for k in range(nk):
        vn2 = 0.0
        for i in range(d):
            vn2 += obs[k, C_VEL + i] * obs[k, C_VEL + i]
        if vn2 == 0.0 or tp[k] == 0.0:
            continue
        fade = tp[k] * math.exp(-(gam[k] - 1.0) / lam)
        if weighted:
            for i in range(d):
                v[i] += w[k] * fade * obs[k, C_VEL + i]
        elif fade * fade * vn2 > best:
            best = fade * fade * vn2
            for i in range(d):
                v[i] = fade * obs[k, C_VEL + i]

    # pass 2: ubar = sum_k w_k M_k (u - v) + v
    a = vec[4]
    for i in range(d):
        a[i] = u[i] - v[i]
        out[i] = v[i]
    rho0 = prm[P_RHO0]
    sigma0 = prm[P_SIGMA0]
    tail = prm[P_TAIL] != 0.0
    th = prm[P_THETA]
    cth = math.cos(th)
    sth = math.sin(th)
    tau = 1.0 if prm[P_TAU] >= 0.0 else -1.0
    n = vec[5]
    t = vec[6]
    for k in range(nk):
        if w[k] == 0.0:
            continue
        for j in range(d):
            gl[k, j] = grad_component(gl[k, j], obs[k, C_AXES + j], obs[k, C_EXPS + j])
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += obs[k, C_ROT + i * d + j] * gl[k, j]
            nrm[i] = acc
        # scale n by its largest component (every term is invariant to the scale of n, and
        # a gradient of 1e-160 near a centre would underflow n.n)
        scale = 0.0
        for i in range(d):
            scale = max(scale, abs(nrm[i]))
        nn = 0.0
        if scale > 0.0:
            for i in range(d):
                n[i] = nrm[i] / scale
                nn += n[i] * n[i]
        if nn == 0.0:
            # no normal at the centre: take the direction against the flow
            an = 0.0
            for i in range(d):
                an += a[i] * a[i]
            if an == 0.0:
                continue
            for i in range(d):
                n[i] = -a[i]
            nn = an
        # moving away from the obstacle (relative to its true velocity): M_k = I
        if not tail:
            s = 0.0
            for i in range(d):
                s += n[i] * (u[i] - obs[k, C_VEL + i])
            if s >= 0.0:
                for i in range(d):
                    out[i] += w[k] * a[i]
                continue
        prod = math.sqrt(dd2[k]) * dg
        f = math.exp(1.0 - 1.0 / prod) if prod > 1e-300 else 0.0
        na = 0.0
        for i in range(d):
            na += n[i] * a[i]
        c_r = tp[k] * _coef(gam[k], rho0 * f) / nn
        for i in range(d):
            out[i] += w[k] * (a[i] - n[i] * na * c_r)
        if sigma0 > 0.0:
            n_len = math.sqrt(nn)
            if d == 3:
                t1x, t1y = n[1], -n[0]
                h = math.sqrt(t1x * t1x + t1y * t1y)
                if h <= VERTICAL * n_len:
                    # vertical normal: the horizontal perpendicular of u
                    t1x, t1y = -u[1], u[0]
                    h = math.sqrt(t1x * t1x + t1y * t1y)
                    if h == 0.0:
                        t1x, t1y, h = 0.0, 1.0, 1.0
                t1x /= h
                t1y /= h
                # t2 = n x t1 (t1 has no z), normalised
                t2x = -n[2] * t1y
                t2y = n[2] * t1x
                t2z = n[0] * t1y - n[1] * t1x
                h2 = math.sqrt(t2x * t2x + t2y * t2y + t2z * t2z)
                t[0] = cth * t1x + sth * t2x / h2
                t[1] = cth * t1y + sth * t2y / h2
                t[2] = sth * t2z / h2
                t_len = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
            else:
                t[0] = tau * n[1]
                t[1] = -tau * n[0]
                t_len = n_len
            c_s = tp[k] * _coef(gam[k], sigma0 * f) * na / (t_len * n_len)
            for i in range(d):
                out[i] += w[k] * t[i] * c_s


@njit(cache=True)
def ubar_many_into(
    points: FloatArray, goal: FloatArray, obs: FloatArray, prm: FloatArray, out: FloatArray
) -> None:  # pragma: no cover - compiled
    """The flow at every row of ``points`` (N, D) into ``out`` (N, D); no checks."""
    for j in range(points.shape[0]):
        ubar_point_into(points[j], goal, obs, prm, out[j])


# -- the public functions -------------------------------------------------------------------


def _check_inputs(points: ArrayLike, goal: ArrayLike,
                  obstacles: ObstacleSet) -> tuple[FloatArray, FloatArray]:
    d = obstacles.dim
    pts = _as_points(points, d)
    g = np.asarray(goal, dtype=np.float64)
    if g.shape != (d,):
        raise FlowError(f"goal: must have shape ({d},), got {g.shape}")
    if not np.isfinite(pts).all():
        raise FlowError("points: must be finite, got a NaN or infinite coordinate")
    if not np.isfinite(g).all():
        raise FlowError(f"goal: must be finite, got {g.tolist()}")
    return pts, g


@njit(cache=True)
def _ubar_checked(
    points: FloatArray, goal: FloatArray, obs: FloatArray, prm: FloatArray, out: FloatArray
) -> int:  # pragma: no cover - compiled
    """:func:`ubar_many_into` with the finiteness checks compiled in: 0, or 1 for a point not
    finite, 2 for the goal, 3 for a flow not finite."""
    for i in range(goal.shape[0]):
        if not math.isfinite(goal[i]):
            return 2
    for j in range(points.shape[0]):
        for i in range(points.shape[1]):
            if not math.isfinite(points[j, i]):
                return 1
    for j in range(points.shape[0]):
        ubar_point_into(points[j], goal, obs, prm, out[j])
        for i in range(out.shape[1]):
            if not math.isfinite(out[j, i]):
                return 3
    return 0


def ubar(
    points: ArrayLike, goal: ArrayLike, obstacles: ObstacleSet, params: FlowParams
) -> FloatArray:
    """The interfered flow ``ubar`` at points.

    Parameters
    ----------
    points : array_like, shape (..., D)
        Where to evaluate, metres (D = ``obstacles.dim``).
    goal : array_like, shape (D,)
        The goal ``G`` the initial flow converges to.
    obstacles : ObstacleSet
        The obstacles the planner knows, at the current instant.
    params : FlowParams

    Returns
    -------
    ndarray, shape (..., D)
        Velocity of the interfered flow, m/s.

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> obs = ObstacleSet.from_obstacles([sphere((50.0, 0.0, 0.0), 10.0)])
    >>> v = ubar([0.0, 0.0, 0.0], [100.0, 0.0, 0.0], obs, FlowParams(speed=2.0))
    >>> v.shape
    (3,)
    """
    d = obstacles.dim
    pts = _as_points(points, d)
    g = np.asarray(goal, dtype=np.float64)
    if g.shape != (d,):
        raise FlowError(f"goal: must have shape ({d},), got {g.shape}")
    flat = pts.reshape(-1, d)
    if not flat.flags.c_contiguous:
        flat = np.ascontiguousarray(flat)
    if not g.flags.c_contiguous:
        g = np.ascontiguousarray(g)
    data = obstacles.data
    if not data.flags.c_contiguous:
        data = np.ascontiguousarray(data)
    out = np.empty(flat.shape)
    code = _ubar_checked(flat, g, data, params.array, out)
    if code == 1:
        raise FlowError("points: must be finite, got a NaN or infinite coordinate")
    if code == 2:
        raise FlowError(f"goal: must be finite, got {g.tolist()}")
    if code == 3:
        raise FlowError("flow: not finite at some point (check the obstacles and the goal)")
    return out.reshape(pts.shape)
