"""The interfered fluid flow (IFDS): initial flow, modulation, weights, relative flow (SPEC 2-4).

The hot path is the numba kernel :func:`ubar_point_into`, which evaluates the flow at one point
for an :class:`~fluidnav.obstacles.ObstacleSet` in about a microsecond; :func:`ubar` wraps it
for any number of points with checks. :func:`ubar_numpy` is the same field written plainly with
one numpy step per obstacle: the slow, obviously correct path the kernel is tested against.

Inside an envelope (where the planner must never be) the repulsion and tangential coefficients
``|Gamma|^(-1/rho)`` and ``|Gamma|^(-1/sigma)`` saturate at 2, which reflects the inward part
of the flow outward and keeps the field bounded; at an obstacle's exact centre, where no normal
exists, the flow is turned back along itself. Outside every envelope nothing is clipped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numba import njit

from .errors import FlowError
from .geometry import FloatArray, _as_points, gamma_grad_local
from .obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, Obstacle, ObstacleSet

__all__ = [
    "FlowParams",
    "PointPath",
    "initial_flow",
    "response_coefficients",
    "weights",
    "influence_taper",
    "tangent_direction",
    "modulation_matrix",
    "ubar",
    "ubar_numpy",
    "ubar_point_into",
    "ubar_many_into",
    "point_step_into",
    "integrate_point_model",
]

# Layout of the parameter vector the kernels read.
P_U, P_RHO0, P_SIGMA0, P_THETA, P_TAU, P_LAM, P_DYN, P_TAIL, P_INF = range(9)
NPRM = 9
G_FLOOR = 1e-12  # floor of Gamma - 1 in the weights (P 7)
COEF_MAX = 2.0  # saturation of the coefficients inside an envelope
# a normal whose horizontal part is below this fraction of it counts as vertical: t1 (the
# horizontal perpendicular of n) turns abruptly as n_h -> 0, and below 1e-6 its direction
# would be set by the rounding of n (1e-16) rather than by the geometry
VERTICAL = 1e-6


@dataclass(frozen=True, slots=True, kw_only=True)
class FlowParams:
    """Parameters of the interfered flow.

    Parameters
    ----------
    speed : float
        Cruise speed ``U`` of the initial flow, m/s (> 0).
    rho0 : float
        Repulsive response coefficient (> 0); larger turns earlier.
    sigma0 : float
        Tangential response coefficient (>= 0); 0 switches the tangential term off.
    theta : float
        Tangent direction in 3-D, radians: 0 passes beside, +-pi/2 over or under.
    tau : float
        Side in 2-D, +1 or -1.
    lam : float
        Fading length ``lambda`` (> 0) of a moving obstacle's reference velocity.
    dynamic : {"priority", "weighted"}
        Reference velocity: the most dangerous obstacle's, or the weighted sum.
    tail_effect : bool
        Keep modulating behind obstacles the flow moves away from (classic IFDS).
    influence_m : float
        Range of an obstacle's influence (> 0), m, measured from the obstacle's bounding
        sphere: beyond ``influence_m`` its weight and corrections fade smoothly (C1) to exactly
        zero at ``2 influence_m``. The paper's power-law repulsion never vanishes (a lone
        obstacle 1e6 m away would still bend the flow by ~1e-4 U); the default, 1 km, is far
        beyond any sensor range, so nothing a planner sees is changed.
    """

    speed: float = 1.0
    rho0: float = 1.0
    sigma0: float = 1.0
    theta: float = 0.0
    tau: float = 1.0
    lam: float = 8.0
    dynamic: Literal["priority", "weighted"] = "priority"
    tail_effect: bool = False
    influence_m: float = 1000.0
    _array: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        checks = (
            ("speed", self.speed, lambda v: v > 0, "> 0"),
            ("rho0", self.rho0, lambda v: v > 0, "> 0"),
            ("sigma0", self.sigma0, lambda v: v >= 0, ">= 0"),
            ("theta", self.theta, lambda v: True, "finite"),
            ("tau", self.tau, lambda v: v in (-1.0, 1.0), "+1 or -1"),
            ("lam", self.lam, lambda v: v > 0, "> 0"),
            ("influence_m", self.influence_m, lambda v: v > 0, "> 0"),
        )
        for name, value, ok, what in checks:
            v = float(value)
            if not (math.isfinite(v) and ok(v)):
                raise FlowError(f"{name}: must be {what}, got {value}")
        if self.dynamic not in ("priority", "weighted"):
            raise FlowError(f"dynamic: must be 'priority' or 'weighted', got {self.dynamic!r}")
        arr = np.array(
            [
                self.speed,
                self.rho0,
                self.sigma0,
                self.theta,
                self.tau,
                self.lam,
                1.0 if self.dynamic == "weighted" else 0.0,
                1.0 if self.tail_effect else 0.0,
                self.influence_m,
            ]
        )
        arr.setflags(write=False)
        object.__setattr__(self, "_array", arr)

    @property
    def array(self) -> FloatArray:
        """The parameters as the kernels read them, (NPRM,)."""
        return self._array

    def replace(self, **changes: Any) -> FlowParams:
        """A copy with some fields changed."""
        kw = {k: getattr(self, k) for k in (
            "speed", "rho0", "sigma0", "theta", "tau", "lam", "dynamic", "tail_effect",
            "influence_m")}
        kw.update(changes)
        return FlowParams(**kw)


# -- the kernel -----------------------------------------------------------------------------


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
    d = p.shape[0]
    nk = obs.shape[0]
    big_u = prm[P_U]
    # initial flow u = -U (P - G)/||P - G||
    u = np.empty(d)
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

    # pass 1: Gamma, gradient (world), distance to centre, per obstacle
    gam = np.empty(nk)
    nrm = np.empty((nk, d))
    dk = np.empty(nk)
    tp = np.empty(nk)
    x = np.empty(d)
    gl = np.empty(d)
    reach = prm[P_INF]
    n_active = 0
    for k in range(nk):
        dd = 0.0
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += (p[j] - obs[k, C_CENTER + j]) * obs[k, C_ROT + j * d + i]
            x[i] = acc
            dd += acc * acc
        dk[k] = math.sqrt(dd)
        size = 0.0
        for i in range(d):
            size += obs[k, C_AXES + i] * obs[k, C_AXES + i]
        tp[k] = _taper(dk[k] - math.sqrt(size), reach)
        if tp[k] == 0.0:
            gam[k] = math.inf
            continue
        n_active += 1
        gam[k] = gamma_grad_local(x, obs[k, C_AXES : C_AXES + d], obs[k, C_EXPS : C_EXPS + d], gl)
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += obs[k, C_ROT + i * d + j] * gl[j]
            nrm[k, i] = acc

    if n_active == 0:
        for i in range(d):
            out[i] = u[i]
        return

    # weights (P 7): w_k = taper_k / prod_{i != k} (1 + taper_i g_k / g_i)
    w = np.zeros(nk)
    if nk == 1:
        w[0] = 1.0
    else:
        ginv = np.empty(nk)
        for k in range(nk):
            g = gam[k] - 1.0
            ginv[k] = tp[k] / (g if g > G_FLOOR else G_FLOOR) if tp[k] > 0.0 else 0.0
        wsum = 0.0
        for k in range(nk):
            if tp[k] == 0.0:
                continue
            g = gam[k] - 1.0
            gk = g if g > G_FLOOR else G_FLOOR
            prod = 1.0
            for i in range(nk):
                if i != k:
                    prod *= 1.0 + gk * ginv[i]
            w[k] = tp[k] / prod
            wsum += w[k]
        if not (wsum > 0.0 and wsum < math.inf):
            # many obstacles: the products under- or overflow; take logarithms
            lw = np.empty(nk)
            lmax = -math.inf
            for k in range(nk):
                lw[k] = -math.inf
                if tp[k] == 0.0:
                    continue
                g = gam[k] - 1.0
                gk = g if g > G_FLOOR else G_FLOOR
                s = math.log(tp[k])
                for i in range(nk):
                    if i != k:
                        s -= math.log1p(gk * ginv[i])
                lw[k] = s
                if s > lmax:
                    lmax = s
            wsum = 0.0
            for k in range(nk):
                w[k] = math.exp(lw[k] - lmax) if tp[k] > 0.0 else 0.0
                wsum += w[k]
        for k in range(nk):
            w[k] /= wsum

    # reference velocity of the moving obstacles (P 9)
    lam = prm[P_LAM]
    v = np.zeros(d)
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
    a = np.empty(d)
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
    n = np.empty(d)
    t = np.empty(d)
    for k in range(nk):
        if w[k] == 0.0:
            continue
        # scale n by its largest component (every term is invariant to the scale of n, and
        # a gradient of 1e-160 near a centre would underflow n.n)
        scale = 0.0
        for i in range(d):
            scale = max(scale, abs(nrm[k, i]))
        nn = 0.0
        if scale > 0.0:
            for i in range(d):
                n[i] = nrm[k, i] / scale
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
        prod = dk[k] * dg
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


def _check_inputs(points: Any, goal: Any, obstacles: ObstacleSet) -> tuple[FloatArray, FloatArray]:
    d = obstacles.dim
    pts = _as_points(points, d)
    g = np.asarray(goal, dtype=np.float64)
    if g.shape != (d,):
        raise FlowError(f"goal: must have shape ({d},), got {g.shape}")
    if not np.all(np.isfinite(pts)):
        raise FlowError("points: must be finite, got a NaN or infinite coordinate")
    if not np.all(np.isfinite(g)):
        raise FlowError(f"goal: must be finite, got {g.tolist()}")
    return pts, g


def ubar(points: Any, goal: Any, obstacles: ObstacleSet, params: FlowParams) -> FloatArray:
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
    pts, g = _check_inputs(points, goal, obstacles)
    flat = np.ascontiguousarray(pts.reshape(-1, obstacles.dim))
    out = np.empty_like(flat)
    ubar_many_into(flat, g, np.ascontiguousarray(obstacles.data), params.array, out)
    if not np.all(np.isfinite(out)):
        raise FlowError("flow: not finite at some point (check the obstacles and the goal)")
    return out.reshape(pts.shape)


# -- the same field, plainly (the slow path and the building blocks) --------------------------


def initial_flow(points: Any, goal: Any, speed: float) -> FloatArray:
    """``u = -U (P - G)/||P - G||`` (zero at the goal); (..., D) -> (..., D)."""
    p = np.asarray(points, dtype=np.float64)
    r = p - np.asarray(goal, dtype=np.float64)
    dist = np.linalg.norm(r, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(dist > 0, -speed * r / np.where(dist > 0, dist, 1.0), 0.0)
    return u


def response_coefficients(
    d_center: Any, d_goal: Any, rho0: float, sigma0: float
) -> tuple[FloatArray, FloatArray]:
    """``rho_k, sigma_k = (rho0, sigma0) exp(1 - 1/(d_k d_G))`` (0 where ``d_k d_G = 0``)."""
    prod = np.asarray(d_center, dtype=np.float64) * np.asarray(d_goal, dtype=np.float64)
    with np.errstate(divide="ignore"):
        f = np.where(prod > 1e-300, np.exp(1.0 - 1.0 / np.where(prod > 0, prod, 1.0)), 0.0)
    return rho0 * f, sigma0 * f


def weights(gammas: Any, tapers: Any | None = None) -> FloatArray:
    """Normalised weights ``w~_k`` (P 7) from Gamma of every obstacle; (..., K) -> (..., K).

    ``w_k = prod_{i != k} g_i / (g_i + g_k)`` with ``g = max(Gamma - 1, 1e-12)``; with
    ``tapers`` (the influence fade of each obstacle, 1 near), ``w_k = taper_k /
    prod_{i != k} (1 + taper_i g_k / g_i)``.
    """
    gam = np.asarray(gammas, dtype=np.float64)
    tp = np.ones_like(gam) if tapers is None else np.asarray(tapers, dtype=np.float64)
    g = np.maximum(gam - 1.0, G_FLOOR)
    with np.errstate(invalid="ignore"):
        ratio = np.where(tp[..., None, :] > 0, tp[..., None, :] * g[..., :, None]
                         / np.where(np.isfinite(g), g, 1.0)[..., None, :], 0.0)
    logs = np.log1p(ratio)
    k = g.shape[-1]
    logs[..., np.arange(k), np.arange(k)] = 0.0
    with np.errstate(divide="ignore"):
        lw = np.log(tp) - np.sum(logs, axis=-1)
    lw -= np.max(lw, axis=-1, keepdims=True)
    w = np.exp(lw)
    return w / np.sum(w, axis=-1, keepdims=True)


def influence_taper(gap: Any, reach: float) -> FloatArray:
    """1 up to ``reach``, C1 smoothstep to exactly 0 at ``2 reach`` (see FlowParams)."""
    s = np.clip((np.asarray(gap, dtype=np.float64) - reach) / reach, 0.0, 1.0)
    return np.asarray(1.0 - s * s * (3.0 - 2.0 * s))


def tangent_direction(n: Any, u: Any, theta: float = 0.0, tau: float = 1.0) -> FloatArray:
    """Unit tangential direction ``t`` for one normal ``n`` (3-D: by ``theta``; 2-D: ``tau``)."""
    n = np.asarray(n, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    if n.shape[-1] == 2:
        t = np.sign(tau) * np.array([n[1], -n[0]])
        return t / np.linalg.norm(t)
    t1 = np.array([n[1], -n[0], 0.0])
    if np.linalg.norm(t1) <= VERTICAL * np.linalg.norm(n):
        t1 = np.array([-u[1], u[0], 0.0])
        if np.linalg.norm(t1) == 0.0:
            t1 = np.array([0.0, 1.0, 0.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    t2 /= np.linalg.norm(t2)
    return math.cos(theta) * t1 + math.sin(theta) * t2


def _coef_np(gam: float, r: float) -> float:
    """``|Gamma|^(-1/r)`` saturated at COEF_MAX (the kernel's ``_coef``, in Python)."""
    if gam <= 0.0:
        return COEF_MAX
    if r <= 0.0:
        return 0.0 if gam > 1.0 else (1.0 if gam == 1.0 else COEF_MAX)
    x = -math.log(gam) / r
    return COEF_MAX if x >= math.log(COEF_MAX) else math.exp(x)


def modulation_matrix(
    n: Any, gamma: float, rho: float, sigma: float, t: Any | None
) -> FloatArray:
    """``M_k = I - n n^T/(|Gamma|^(1/rho) n^T n) + t n^T/(|Gamma|^(1/sigma) ||t|| ||n||)``.

    ``t = None`` leaves the tangential term out (``sigma0 = 0``).
    """
    n = np.asarray(n, dtype=np.float64)
    m = np.eye(n.shape[0]) - np.outer(n, n) * _coef_np(gamma, rho) / (n @ n)
    if t is not None:
        t = np.asarray(t, dtype=np.float64)
        m = m + np.outer(t, n) * _coef_np(gamma, sigma) / (
            np.linalg.norm(t) * np.linalg.norm(n)
        )
    return m


def ubar_numpy(point: Any, goal: Any, obstacles: ObstacleSet, params: FlowParams) -> FloatArray:
    """The flow at one point, one obstacle at a time in plain numpy (the slow path)."""
    p = np.asarray(point, dtype=np.float64)
    g = np.asarray(goal, dtype=np.float64)
    u = initial_flow(p, g, params.speed)
    k_count = len(obstacles)
    if k_count == 0:
        return u
    d_goal = float(np.linalg.norm(p - g))
    gams, normals, mats = [], [], []
    tapers = influence_taper(
        np.linalg.norm(p - obstacles.centers, axis=1)
        - np.linalg.norm(obstacles.semi_axes, axis=1),
        params.influence_m,
    )
    if not np.any(tapers > 0):
        return u
    for k in range(k_count):
        rot = obstacles.rotations[k]
        x = rot.T @ (p - obstacles.centers[k])
        s, e = obstacles.semi_axes[k], obstacles.exponents[k]
        gams.append(float(np.sum(np.abs(x / s) ** (2 * e))) if tapers[k] > 0 else np.inf)
        normals.append(rot @ (2 * e * np.sign(x) * np.abs(x / s) ** (2 * e - 1) / s))
    w = weights(np.array(gams), tapers) if k_count > 1 else np.ones(1)
    with np.errstate(invalid="ignore"):
        fade = np.where(tapers > 0, tapers * np.exp(-(np.array(gams) - 1.0) / params.lam), 0.0)
    fades = fade[:, None] * obstacles.velocities
    if params.dynamic == "weighted":
        v = np.sum(w[:, None] * fades, axis=0)
    else:
        norms = np.linalg.norm(fades, axis=1)
        v = fades[int(np.argmax(norms))] if np.max(norms) > 0 else np.zeros_like(u)
    a = u - v
    for k in range(k_count):
        if tapers[k] == 0.0:
            mats.append(np.eye(len(p)))
            continue
        n = normals[k]
        scale = float(np.max(np.abs(n)))
        if scale == 0.0:
            if a @ a == 0.0:
                mats.append(np.eye(len(p)))
                continue
            n = -a
        else:
            n = n / scale  # every term is invariant to the scale of n
        if not params.tail_effect and n @ (u - obstacles.velocities[k]) >= 0:
            mats.append(np.eye(len(p)))
            continue
        d_center = float(np.linalg.norm(p - obstacles.centers[k]))
        rho, sigma = response_coefficients(d_center, d_goal, params.rho0, params.sigma0)
        t = tangent_direction(n, u, params.theta, params.tau) if params.sigma0 > 0 else None
        m_k = modulation_matrix(n, gams[k], float(rho), float(sigma), t)
        mats.append(np.eye(len(p)) + tapers[k] * (m_k - np.eye(len(p))))
    m = sum(w[k] * mats[k] for k in range(k_count))
    return np.asarray(m @ a + v)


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
    start: Any,
    goal: Any,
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
