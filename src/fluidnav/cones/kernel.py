"""The compiled collision cones: every (velocity, obstacle) pair of a planning cycle in one call.

:func:`cones_into` computes, pair by pair, what :func:`fluidnav.cones.reference.cones_numpy`
(the vectorised numpy form, kept as the slow path the tests compare against) computes with
broadcast arrays: the same operations in the same order, so the results are the same bit for
bit (``tests/test_cones_kernel.py``). A planning cycle asks for the cones of one or a few own
velocities against every moving obstacle; in numpy that is some 150 small-array calls, here
one compiled call.

The dot products are summed in the order numpy's ``einsum`` sums three products (two SIMD
lanes, checked against it in the tests) and every masked value is selected as ``np.where``
selects it. The geometry itself is described in :mod:`fluidnav.cones.cone`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray

__all__ = ["cones_into", "any_threat", "D_EPS", "V_EPS", "PERP_EPS"]

D_EPS = 1e-9  # centres closer than this (m) are coincident
V_EPS = 1e-12  # relative speeds below this (x the speeds) are zero
PERP_EPS = 1e-10  # relative size of V_AB's perpendicular part below which r and V_AB are parallel

HALF_PI = 0.5 * math.pi


@njit(cache=True, inline="always")
def _dot3(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float
          ) -> float:  # pragma: no cover - compiled
    """``a . b`` summed as numpy's ``einsum`` sums three products, in two lanes:
    ``(a0 b0 + a2 b2) + a1 b1`` (in 2-D, with ``a2 b2 = 0``: ``a0 b0 + a1 b1``)."""
    return ((0.0 + a0 * b0) + a2 * b2) + a1 * b1


@njit(cache=True, inline="always")
def _pos(x: float) -> float:  # pragma: no cover - compiled
    """``np.maximum(x, 0.0)`` (0.0 for -0.0 too) for a finite x."""
    return x if x > 0.0 else 0.0


@njit(cache=True, inline="always")
def _angle(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float
           ) -> float:  # pragma: no cover - compiled
    """Angle between a and b, accurate near 0 and pi (``_angle_between`` of the numpy form)."""
    na = math.sqrt(_dot3(a0, a1, a2, a0, a1, a2))
    nb = math.sqrt(_dot3(b0, b1, b2, b0, b1, b2))
    u0, u1, u2 = a0 * nb, a1 * nb, a2 * nb
    w0, w1, w2 = b0 * na, b1 * na, b2 * na
    m0, m1, m2 = u0 - w0, u1 - w1, u2 - w2
    p0, p1, p2 = u0 + w0, u1 + w1, u2 + w2
    return 2.0 * math.atan2(math.sqrt(_dot3(m0, m1, m2, m0, m1, m2)),
                            math.sqrt(_dot3(p0, p1, p2, p0, p1, p2)))


# Long for a kernel: one pair's whole cone (line of sight, alpha, beta, closest approach, first
# contact, both edges and their velocity triangles) in the order of the numpy form, whose
# operation order fixes every result bit for bit; split, its dozen intermediate values would
# travel through arguments and out-arrays.
@njit(cache=True)
def cones_into(
    pa: FloatArray, va: FloatArray, ref: FloatArray, pb: FloatArray, vb: FloatArray,
    radius: FloatArray, scal: FloatArray, flags: np.ndarray, r_hat: FloatArray,
    edges: FloatArray, edge_vel: FloatArray, feasible: np.ndarray, turn: FloatArray,
) -> None:  # pragma: no cover - compiled
    """The cones of every own velocity ``va[i]`` against every obstacle ``k``; no checks.

    ``pa`` (D,), ``ref`` (D,): the position and the velocity the turns are measured from;
    ``va`` (C, D); ``pb``, ``vb`` (K, D); ``radius`` (K,). D is 2 or 3. Writes, for pair
    ``(i, k)``: ``scal[i, k]`` = (d, rel_speed, closing, alpha, beta, t_cpa, d_cpa, t_contact),
    ``flags[i, k]`` = (inside, on_course), ``r_hat[i, k]`` (D,), ``edges[i, k]`` and
    ``edge_vel[i, k]`` (2, D), ``feasible[i, k]`` and ``turn[i, k]`` (2,).
    """
    dim = pa.shape[0]
    three = dim == 3
    nc = va.shape[0]
    nk = pb.shape[0]
    ra0 = ref[0]
    ra1 = ref[1]
    ra2 = ref[2] if three else 0.0
    for i in range(nc):
        a0 = va[i, 0]
        a1 = va[i, 1]
        a2 = va[i, 2] if three else 0.0
        va2 = _dot3(a0, a1, a2, a0, a1, a2)
        nva = math.sqrt(va2)
        for k in range(nk):
            r0 = pb[k, 0] - pa[0]
            r1 = pb[k, 1] - pa[1]
            r2 = pb[k, 2] - pa[2] if three else 0.0
            b0 = vb[k, 0]
            b1 = vb[k, 1]
            b2 = vb[k, 2] if three else 0.0
            x0, x1, x2 = a0 - b0, a1 - b1, a2 - b2  # V_AB
            d = math.sqrt(_dot3(r0, r1, r2, r0, r1, r2))
            s = math.sqrt(_dot3(x0, x1, x2, x0, x1, x2))
            vb2 = _dot3(b0, b1, b2, b0, b1, b2)
            nvb = math.sqrt(vb2)
            rel = s > V_EPS * ((1.0 + nva) + nvb)
            far = d > D_EPS
            # r^: along r, or along V_AB (then north) for coincident centres
            if far:
                h0, h1, h2 = r0 / d, r1 / d, r2 / d
            elif rel:
                h0, h1, h2 = x0 / s, x1 / s, x2 / s
            else:
                h0, h1, h2 = 1.0, 0.0, 0.0
            closing = _dot3(x0, x1, x2, h0, h1, h2)
            q0, q1, q2 = x0 - closing * h0, x1 - closing * h1, x2 - closing * h2
            pn = math.sqrt(_dot3(q0, q1, q2, q0, q1, q2))
            has_perp = pn > PERP_EPS * s
            if has_perp:
                e0, e1, e2 = q0 / pn, q1 / pn, q2 / pn
            elif not three:
                e0, e1, e2 = -h1, h0, 0.0
            else:
                hn = math.sqrt(_dot3(-h1, h0, 0.0, -h1, h0, 0.0))
                if hn > 1e-12:
                    e0, e1, e2 = -h1 / hn, h0 / hn, 0.0 / hn
                else:
                    e0, e1, e2 = 0.0, 1.0, 0.0
            if not rel:
                alpha = HALF_PI
            elif has_perp:
                alpha = math.atan2(pn, closing)
            else:
                alpha = 0.0 if closing >= 0.0 else math.pi
            rad = radius[k]
            inside = d <= rad
            ratio = min(rad / (d if far else 1.0), 1.0)
            beta = HALF_PI if inside else math.asin(ratio)
            on_course = rel and closing > 0.0 and alpha < beta
            # closest point of approach of the relative straight line, in the future
            dc = d * closing
            t_cpa = _pos(dc) / (s * s) if rel else 0.0
            m0, m1, m2 = r0 - x0 * t_cpa, r1 - x1 * t_cpa, r2 - x2 * t_cpa
            d_cpa = math.sqrt(_dot3(m0, m1, m2, m0, m1, m2))
            # first contact with the sphere: the smaller root, in a stable form
            c0 = d * d - rad * rad
            disc = dc * dc - s * s * c0
            hits = rel and closing > 0.0 and disc >= 0.0
            den = dc + math.sqrt(_pos(disc))
            t_hit = _pos(c0) / (den if (hits and den > 0.0) else 1.0)
            t_contact = 0.0 if inside else (t_hit if hits else math.inf)
            scal[i, k, 0] = d
            scal[i, k, 1] = s
            scal[i, k, 2] = closing
            scal[i, k, 3] = alpha
            scal[i, k, 4] = beta
            scal[i, k, 5] = t_cpa
            scal[i, k, 6] = d_cpa
            scal[i, k, 7] = t_contact
            flags[i, k, 0] = inside
            flags[i, k, 1] = on_course
            r_hat[i, k, 0] = h0
            r_hat[i, k, 1] = h1
            if three:
                r_hat[i, k, 2] = h2
            # edges and the velocity triangle
            cb = math.cos(beta)
            sb = math.sin(beta)
            k_tol = 1e-9 * (math.sqrt(va2) + math.sqrt(vb2))
            for e in range(2):
                ssb = sb if e == 0 else -sb
                g0 = cb * h0 + ssb * e0
                g1 = cb * h1 + ssb * e1
                g2 = cb * h2 + ssb * e2
                vbc = _dot3(b0, b1, b2, g0, g1, g2)
                disc_k = (vbc * vbc - vb2) + va2
                kk = -vbc + math.sqrt(_pos(disc_k))
                ok = disc_k >= 0.0 and kk > k_tol
                w0, w1, w2 = b0 + kk * g0, b1 + kk * g1, b2 + kk * g2
                edges[i, k, e, 0] = g0
                edges[i, k, e, 1] = g1
                feasible[i, k, e] = ok
                if ok:
                    edge_vel[i, k, e, 0] = w0
                    edge_vel[i, k, e, 1] = w1
                    turn[i, k, e] = _angle(ra0, ra1, ra2, w0, w1, w2)
                else:
                    edge_vel[i, k, e, 0] = math.nan
                    edge_vel[i, k, e, 1] = math.nan
                    turn[i, k, e] = math.nan
                if three:
                    edges[i, k, e, 2] = g2
                    edge_vel[i, k, e, 2] = w2 if ok else math.nan


@njit(cache=True)
def any_maybe_on_course(pa: FloatArray, va: FloatArray, pb: FloatArray, vb: FloatArray,
                        radius: FloatArray) -> bool:  # pragma: no cover - compiled
    """``_maybe_on_course(pa, va, pb, vb, radius).any()`` of :mod:`fluidnav.cones.cone` for
    ``pa``, ``va`` (D,) and K obstacles ``pb``, ``vb`` (K, D), ``radius`` (K,): the same
    operations, stopping at the first obstacle that passes."""
    three = pa.shape[0] == 3
    for k in range(pb.shape[0]):
        r0 = pb[k, 0] - pa[0]
        r1 = pb[k, 1] - pa[1]
        r2 = pb[k, 2] - pa[2] if three else 0.0
        x0 = va[0] - vb[k, 0]
        x1 = va[1] - vb[k, 1]
        x2 = va[2] - vb[k, 2] if three else 0.0
        c = _dot3(x0, x1, x2, r0, r1, r2)
        d2 = _dot3(r0, r1, r2, r0, r1, r2)
        s2 = _dot3(x0, x1, x2, x0, x1, x2)
        rr = radius[k] * radius[k] * (1.0 + 1e-9)
        tiny = 1e-12 * (1.0 + d2 * s2)
        if d2 < 4.0 * D_EPS * D_EPS or (c > -tiny and (d2 <= rr or s2 * d2 - c * c
                                                        <= rr * s2 + tiny)):
            return True
    return False


@njit(cache=True)
def any_threat(pa: FloatArray, va: FloatArray, ref: FloatArray, pb: FloatArray, vb: FloatArray,
               radius: FloatArray, omega_max: float, kappa: float,
               edge_measure: bool) -> bool:  # pragma: no cover - compiled
    """``_threats(_cones(pa, va, pb, vb, radius, v_ref=ref), omega_max, kappa, m).any()`` of
    :mod:`fluidnav.cones.cone` (``m`` "edge" where ``edge_measure``, else "relative") for one
    own velocity ``va`` (D,) against K obstacles ``pb``, ``vb`` (K, D), ``radius`` (K,): the
    same cones (:func:`cones_into`) and the same test, stopping at the first threat."""
    dim = pa.shape[0]
    nk = pb.shape[0]
    scal = np.empty((1, nk, 8))
    flags = np.empty((1, nk, 2), dtype=np.bool_)
    r_hat = np.empty((1, nk, dim))
    edges = np.empty((1, nk, 2, dim))
    edge_vel = np.empty((1, nk, 2, dim))
    feasible = np.empty((1, nk, 2), dtype=np.bool_)
    turn = np.empty((1, nk, 2))
    cones_into(pa, va.reshape(1, dim), ref, pb, vb, radius, scal, flags, r_hat, edges,
               edge_vel, feasible, turn)
    urgent_s = 0.5 * math.pi / omega_max
    for k in range(nk):
        if not flags[0, k, 1]:  # on course
            continue
        s = scal[0, k]
        if edge_measure:
            t0 = turn[0, k, 0] if feasible[0, k, 0] else math.inf
            t1 = turn[0, k, 1] if feasible[0, k, 1] else math.inf
            need = t0 if t0 <= t1 else t1
        else:
            need = s[4] - s[3]  # beta - alpha
        t_turn = need / omega_max
        t_reach = _pos(s[0] - radius[k]) / (s[1] if s[1] > 0.0 else 1.0)
        if t_turn >= kappa * t_reach or s[7] < urgent_s:
            return True
    return False
