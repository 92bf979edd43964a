"""The collision cones in vectorised numpy: the slow path :mod:`fluidnav.cones.kernel` is
tested against (same operations, same order), and what :func:`fluidnav.cones.cone._cones`
falls back to for shapes the kernel does not take.

The geometry is described in :mod:`fluidnav.cones.cone`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..geometry import FloatArray
from .kernel import D_EPS as _D_EPS
from .kernel import PERP_EPS as _PERP_EPS
from .kernel import V_EPS as _V_EPS

if TYPE_CHECKING:  # pragma: no cover
    from .cone import _Cones

__all__ = ["cones_numpy"]


def _norm(v: FloatArray) -> FloatArray:
    return np.sqrt(np.einsum("...i,...i->...", v, v))


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.einsum("...i,...i->...", a, b)


def _angle_between(a: FloatArray, b: FloatArray) -> FloatArray:
    """Angle between vectors along the last axis, accurate near 0 and pi; 0 if one is zero."""
    na = _norm(a)[..., None]
    nb = _norm(b)[..., None]
    u = a * nb
    w = b * na
    return 2.0 * np.arctan2(_norm(u - w), _norm(u + w))


def _horizontal_perp(r_hat: FloatArray) -> FloatArray:
    """A unit vector perpendicular to ``r_hat``: horizontal first, east for a vertical one."""
    if r_hat.shape[-1] == 2:
        return np.stack([-r_hat[..., 1], r_hat[..., 0]], axis=-1)
    h = np.stack([-r_hat[..., 1], r_hat[..., 0], np.zeros_like(r_hat[..., 0])], axis=-1)
    hn = _norm(h)
    ok = hn > 1e-12
    east = np.zeros_like(h)
    east[..., 1] = 1.0
    return np.where(ok[..., None], h / np.where(ok, hn, 1.0)[..., None], east)


def cones_numpy(
    pa: FloatArray,
    va: FloatArray,
    pb: FloatArray,
    vb: FloatArray,
    radius: FloatArray,
    v_ref: FloatArray | None = None,
) -> _Cones:
    """The collision cone of every (A, B) pair, broadcasting over leading axes.

    ``pa, va, pb, vb``: (..., D); ``radius``: (...). ``v_ref`` (..., D) is the velocity from
    which the edge turns are measured (default ``va``).
    """
    r = pb - pa
    vab = va - vb
    d = _norm(r)
    s = _norm(vab)
    rel = s > _V_EPS * (1.0 + _norm(va) + _norm(vb))  # relative motion beyond rounding
    far = d > _D_EPS
    # r^: along r, or along V_AB (then north) for coincident centres
    first = np.zeros_like(r)
    first[..., 0] = 1.0
    vab_dir = np.where(rel[..., None], vab / np.where(rel, s, 1.0)[..., None], first)
    r_hat = np.where(far[..., None], r / np.where(far, d, 1.0)[..., None], vab_dir)
    closing = _dot(vab, r_hat)
    perp = vab - closing[..., None] * r_hat
    pn = _norm(perp)
    has_perp = pn > _PERP_EPS * s
    e_perp = np.where(
        has_perp[..., None], perp / np.where(has_perp, pn, 1.0)[..., None], _horizontal_perp(r_hat)
    )
    # treated as parallel (the fallback e_perp) exactly when alpha is 0 or pi
    alpha = np.where(has_perp, np.arctan2(pn, closing), np.where(closing >= 0.0, 0.0, math.pi))
    alpha = np.where(rel, alpha, 0.5 * math.pi)
    inside = d <= radius
    ratio = np.minimum(radius / np.where(far, d, 1.0), 1.0)
    beta = np.where(inside, 0.5 * math.pi, np.arcsin(ratio))
    on_course = rel & (closing > 0.0) & (alpha < beta)
    # closest point of approach of the relative straight line, in the future (t >= 0)
    s2 = np.where(rel, s * s, 1.0)
    t_cpa = np.where(rel, np.maximum(d * closing, 0.0) / s2, 0.0)
    d_cpa = _norm(r - vab * t_cpa[..., None])
    # first contact with the sphere: |r - V_AB t| = R, the smaller root, in a stable form
    c0 = d * d - radius * radius
    # dc * dc, not dc ** 2: on a 0-d array ``**`` calls libm's pow, which can be 1 ulp off
    # the product (arrays of one or more dimensions square), and disc cancels
    dc = d * closing
    disc = dc * dc - s * s * c0
    hits = rel & (closing > 0.0) & (disc >= 0.0)
    den = dc + np.sqrt(np.maximum(disc, 0.0))
    # (den is 0 only with d = 0 = R, when c0 is 0 too: contact now)
    t_hit = np.maximum(c0, 0.0) / np.where(hits & (den > 0.0), den, 1.0)
    t_contact = np.where(inside, 0.0, np.where(hits, t_hit, math.inf))
    # edges and the velocity triangle
    cb = np.cos(beta)[..., None, None]
    sb = np.sin(beta)[..., None, None]
    sign = np.array([1.0, -1.0])[:, None]
    edges = cb * r_hat[..., None, :] + sign * sb * e_perp[..., None, :]
    vb2 = vb[..., None, :]
    vbc = _dot(vb2, edges)
    disc_k = vbc * vbc - _dot(vb, vb)[..., None] + _dot(va, va)[..., None]
    k = -vbc + np.sqrt(np.maximum(disc_k, 0.0))
    # k = 0 puts V_A' = V_B: no relative motion, so no direction on the edge; and with equal
    # speeds k is 0 up to rounding, whose sign must not decide (it flipped under rotations)
    k_tol = 1e-9 * (np.sqrt(_dot(va, va)) + np.sqrt(_dot(vb, vb)))[..., None]
    feasible = (disc_k >= 0.0) & (k > k_tol)
    vel = vb2 + k[..., None] * edges
    ref = va if v_ref is None else v_ref
    turn = _angle_between(ref[..., None, :], vel)
    edge_vel = np.where(feasible[..., None], vel, math.nan)
    turn = np.where(feasible, turn, math.nan)
    from .cone import _Cones

    return _Cones(
        r_hat, d, np.zeros_like(d) + radius, s, closing, alpha, beta, inside, on_course,
        t_cpa, d_cpa, t_contact, edges, edge_vel, feasible, turn,
    )
