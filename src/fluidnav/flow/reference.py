"""The interfered flow written plainly in numpy, one obstacle at a time (SPEC 2-3).

The slow, obviously correct path that :func:`fluidnav.flow.kernel.ubar_point_into` is tested
against, and its building blocks: the initial flow, the response coefficients, the weights, the
influence taper, the tangent direction and the modulation matrix.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..geometry.superquadric import FloatArray
from ..obstacles import ObstacleSet
from .params import COEF_MAX, G_FLOOR, VERTICAL, FlowParams

__all__ = [
    "initial_flow",
    "response_coefficients",
    "weights",
    "influence_taper",
    "tangent_direction",
    "modulation_matrix",
    "ubar_numpy",
]

# -- the same field, plainly (the slow path and the building blocks) --------------------------


def initial_flow(points: ArrayLike, goal: ArrayLike, speed: float) -> FloatArray:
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


def ubar_numpy(point: ArrayLike, goal: ArrayLike, obstacles: ObstacleSet,
               params: FlowParams) -> FloatArray:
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
