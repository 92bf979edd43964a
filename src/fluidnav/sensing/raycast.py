"""Rays against superquadric envelopes: where a sonar's beams first meet a surface.

Every envelope is convex (exponents >= 0.5), so along a ray ``Gamma - 1`` is a convex function
of the distance ``s`` and the ray is inside the envelope on one interval: its entry is the first
root. :func:`cast_rays` finds, for every ray, the nearest entry over all envelopes (what is
behind a nearer surface is not seen: occlusion), culling by bounding sphere and by the box of
the semi-axes first. An ellipsoid's entry is a quadratic's root; any other is found by a golden
search for a point inside followed by bisection to :data:`TOL_M`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..geometry.superquadric import _apow
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT

__all__ = ["cast_rays", "TOL_M"]

TOL_M = 1e-3
"""Accuracy of a hit's range, m."""

_GOLD = 0.5 * (math.sqrt(5.0) - 1.0)


@njit(cache=True, nogil=True)
def _gamma_at(o: FloatArray, u: FloatArray, s: float, a: FloatArray, e: FloatArray,
              d: int) -> float:  # pragma: no cover - compiled
    g = 0.0
    for i in range(d):
        g += _apow((o[i] + s * u[i]) / a[i], 2.0 * e[i])
    return g


@njit(cache=True, nogil=True)
def _entry(o: FloatArray, u: FloatArray, a: FloatArray, e: FloatArray, d: int, s0: float,
           s1: float) -> float:  # pragma: no cover - compiled
    """First ``s`` in ``[s0, s1]`` where the ray ``o + s u`` (obstacle frame) enters the
    envelope, or inf; ``s0`` itself when it is already inside."""
    ellipsoid = True
    for i in range(d):
        if e[i] != 1.0:
            ellipsoid = False
    if ellipsoid:
        qa = qb = qc = 0.0
        for i in range(d):
            qa += (u[i] / a[i]) ** 2
            qb += o[i] * u[i] / (a[i] * a[i])
            qc += (o[i] / a[i]) ** 2
        disc = qb * qb - qa * (qc - 1.0)
        if disc < 0.0 or qa == 0.0:
            return math.inf
        r = math.sqrt(disc)
        lo, hi = (-qb - r) / qa, (-qb + r) / qa
        if hi < s0 or lo > s1:
            return math.inf
        return max(lo, s0)
    if _gamma_at(o, u, s0, a, e, d) <= 1.0:
        return s0
    # a point inside: golden-section search for the minimum of the convex Gamma, stopped as
    # soon as it is below 1
    x0, x3 = s0, s1
    x1 = x3 - _GOLD * (x3 - x0)
    x2 = x0 + _GOLD * (x3 - x0)
    f1 = _gamma_at(o, u, x1, a, e, d)
    f2 = _gamma_at(o, u, x2, a, e, d)
    inside = math.inf
    for _ in range(60):
        if f1 <= 1.0:
            inside = x1
            break
        if f2 <= 1.0:
            inside = x2
            break
        if x3 - x0 < TOL_M:
            break
        if f1 < f2:
            x3, x2, f2 = x2, x1, f1
            x1 = x3 - _GOLD * (x3 - x0)
            f1 = _gamma_at(o, u, x1, a, e, d)
        else:
            x0, x1, f1 = x1, x2, f2
            x2 = x0 + _GOLD * (x3 - x0)
            f2 = _gamma_at(o, u, x2, a, e, d)
    if inside == math.inf:
        return math.inf
    lo, hi = s0, inside  # Gamma(lo) > 1 >= Gamma(hi): bisect
    while hi - lo > TOL_M:
        mid = 0.5 * (lo + hi)
        if _gamma_at(o, u, mid, a, e, d) <= 1.0:
            hi = mid
        else:
            lo = mid
    return hi


@njit(cache=True, nogil=True)
def _cast(origin: FloatArray, dirs: FloatArray, data: FloatArray, bound: FloatArray,
          r_max: float, out_r: FloatArray, out_k: np.ndarray) -> None:  # pragma: no cover
    d = dirs.shape[1]
    n = dirs.shape[0]
    m = data.shape[0]
    for j in range(n):
        out_r[j] = math.inf
        out_k[j] = -1
    ol = np.empty(d)
    ul = np.empty(d)
    rel = np.empty(d)
    for k in range(m):
        dist2 = 0.0
        for i in range(d):
            rel[i] = data[k, C_CENTER + i] - origin[i]
            dist2 += rel[i] * rel[i]
        if math.sqrt(dist2) - bound[k] > r_max:
            continue
        a = data[k, C_AXES : C_AXES + d]
        e = data[k, C_EXPS : C_EXPS + d]
        for i in range(d):
            acc = 0.0
            for q in range(d):
                acc -= rel[q] * data[k, C_ROT + q * d + i]
            ol[i] = acc
        inside = _gamma_at(ol, ol, 0.0, a, e, d) <= 1.0
        if inside:
            continue  # the sensor inside an envelope sees nothing of it
        for j in range(n):
            b = 0.0
            for i in range(d):
                b += rel[i] * dirs[j, i]
            if b + bound[k] < 0.0:
                continue  # behind
            if dist2 - b * b > bound[k] * bound[k]:
                continue  # misses the bounding sphere
            for i in range(d):
                acc = 0.0
                for q in range(d):
                    acc += dirs[j, q] * data[k, C_ROT + q * d + i]
                ul[i] = acc
            t_in, t_out = 0.0, min(r_max, out_r[j])
            for i in range(d):  # the box of the semi-axes (slab test)
                if ul[i] == 0.0:
                    if abs(ol[i]) > a[i]:
                        t_in, t_out = 1.0, 0.0
                    continue
                t1 = (-a[i] - ol[i]) / ul[i]
                t2 = (a[i] - ol[i]) / ul[i]
                if t1 > t2:
                    t1, t2 = t2, t1
                t_in = max(t_in, t1)
                t_out = min(t_out, t2)
            if t_in >= t_out:
                continue
            s = _entry(ol, ul, a, e, d, t_in, t_out)
            if s < out_r[j] and s <= r_max:
                out_r[j] = s
                out_k[j] = k


def cast_rays(origin: FloatArray, dirs: FloatArray, data: FloatArray, bound: FloatArray,
              r_max: float) -> tuple[FloatArray, np.ndarray]:
    """The nearest surface each ray meets within ``r_max``.

    Parameters
    ----------
    origin : (D,) m
    dirs : (n, D) unit directions
    data : (K, NCOL) envelopes (:attr:`ObstacleSet.data <fluidnav.obstacles.ObstacleSet>`)
    bound : (K,) m, a bounding radius of each
    r_max : float, m

    Returns
    -------
    range : (n,) m, ``inf`` where the ray meets nothing
    index : (n,) int, the row of ``data`` met (-1: none)

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, sphere
    >>> rows = ObstacleSet.from_obstacles([sphere((10.0, 0.0, 0.0), 2.0),
    ...                                    sphere((20.0, 0.0, 0.0), 5.0)]).data
    >>> r, k = cast_rays(np.zeros(3), np.eye(3)[:2], rows, np.array([2.0, 5.0]), 50.0)
    >>> r.round(6).tolist(), k.tolist()  # the far sphere is hidden behind the near one
    ([8.0, inf], [0, -1])
    """
    n = dirs.shape[0]
    out_r = np.empty(n)
    out_k = np.empty(n, dtype=np.int64)
    _cast(np.ascontiguousarray(origin, dtype=np.float64), np.ascontiguousarray(dirs),
          np.ascontiguousarray(data), np.ascontiguousarray(bound, dtype=np.float64),
          float(r_max), out_r, out_k)
    return out_r, out_k
