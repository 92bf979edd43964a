"""The bounding radius of a superquadric envelope: the least sphere about its centre."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .superquadric import FloatArray, _shape

__all__ = ["bounding_radius"]

# -- the bounding radius -------------------------------------------------------------------
#
# With w_i = u_i^(2 e_i) on the simplex, |x|^2 = sum s_i^2 w_i^(1/e_i): convex terms (e <= 1)
# and concave ones (e > 1). Given the share b of the convex group, its best is a vertex
# (max_i s_i^2 b^(1/e_i)); the concave group's best V(1 - b) has a closed-form allocation up
# to one monotone root. What is left is a one-dimensional maximisation over b, bounded
# rigorously on intervals because both parts are monotone in b.


@njit(cache=True, error_model="numpy")
def _concave_best(
    s: FloatArray, e: FloatArray, beta: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """``V(beta) = max sum_{e_i > 1} s_i^2 w_i^(1/e_i)`` over ``sum w_i = beta``, and ``V'``.

    ``V`` is concave and increasing; the value returned is never below the true one.
    """
    n = s.shape[0]
    cnt = 0
    last = 0
    for i in range(n):
        if e[i] > 1.0:
            cnt += 1
            last = i
    if cnt == 0 or beta <= 0.0:
        return 0.0, math.inf if cnt > 0 else 0.0
    if cnt == 1:
        v = s[last] * s[last] * math.exp(math.log(beta) / e[last])
        return v, v / (e[last] * beta)
    # KKT: w_i = exp(a_i (L + b_i)), a_i = e_i / (1 - e_i) < 0, b_i = log(e_i / s_i^2), L = log V'
    lb = math.log(beta)
    L = math.inf
    for i in range(n):
        if e[i] > 1.0:
            a = e[i] / (1.0 - e[i])
            L = min(L, lb / a - math.log(e[i] / (s[i] * s[i])))
    # here every w_i >= beta; Newton from the left on a convex decreasing function (log sum w,
    # a log-sum-exp of lines in L) keeps sum w >= beta, and the allocation is then the best one
    # for the budget sum w >= beta. The sum is scaled by its largest term: with e_i just above
    # 1 (a_i -> -inf) the first w_i overflow a double.
    for _ in range(200):
        top = -math.inf
        for i in range(n):
            if e[i] > 1.0:
                a = e[i] / (1.0 - e[i])
                top = max(top, a * (L + math.log(e[i] / (s[i] * s[i]))))
        f = 0.0
        df = 0.0
        for i in range(n):
            if e[i] > 1.0:
                a = e[i] / (1.0 - e[i])
                wv = math.exp(a * (L + math.log(e[i] / (s[i] * s[i]))) - top)
                f += wv
                df += a * wv
        g = math.log(f) + top - lb
        if g <= 0.0:
            break
        step = -g * f / df
        L += step
        if step <= 1e-15 * (1.0 + abs(L)):
            break
    val = 0.0
    for i in range(n):
        if e[i] > 1.0:
            a = e[i] / (1.0 - e[i])
            lw = a * (L + math.log(e[i] / (s[i] * s[i])))
            val += s[i] * s[i] * math.exp(lw / e[i])
    return val * (1.0 + 1e-14), math.exp(L)


@njit(cache=True, error_model="numpy")
def _convex_best(s: FloatArray, e: FloatArray, b: float) -> float:  # pragma: no cover
    """``C(b) = max_{e_i <= 1} s_i^2 b^(1/e_i)``: the convex group's best with share ``b``."""
    best = 0.0
    if b <= 0.0:
        return 0.0
    for i in range(s.shape[0]):
        if e[i] <= 1.0:
            best = max(best, s[i] * s[i] * math.exp(math.log(b) / e[i]))
    return best


@njit(cache=True, error_model="numpy")
def _radius_sq(s: FloatArray, e: FloatArray, tol: float) -> float:  # pragma: no cover
    """An upper bound of ``max |x|^2`` over the envelope, within a relative ``tol``.

    Maximises ``C(b) + V(1 - b)`` over ``b`` in [0, 1]: on an interval, ``C`` (convex) lies
    below its chord and ``V(1 - b)`` (concave) below its tangent at the midpoint, so the
    larger endpoint value of their sum bounds the interval (a second-order bound).
    """
    has_convex = False
    for i in range(s.shape[0]):
        if e[i] <= 1.0:
            has_convex = True
    if not has_convex:
        return _concave_best(s, e, 1.0)[0]
    cap = 1 << 12
    a0 = np.empty(cap)
    a1 = np.empty(cap)
    b0 = np.empty(cap)
    b1 = np.empty(cap)
    ub = np.empty(cap)
    m = 8
    for q in range(m):
        a0[q] = q / m
        a1[q] = (q + 1.0) / m
    lower = max(_convex_best(s, e, 1.0), _concave_best(s, e, 1.0)[0])
    upper_done = lower
    for _ in range(200):
        if m == 0:
            break
        for q in range(m):
            mid = 0.5 * (a0[q] + a1[q])
            vm, dvm = _concave_best(s, e, 1.0 - mid)
            c0 = _convex_best(s, e, a0[q])
            c1 = _convex_best(s, e, a1[q])
            lower = max(lower, _convex_best(s, e, mid) + vm)
            h = 0.5 * (a1[q] - a0[q])
            ub[q] = max(c0 + vm + dvm * h, c1 + vm - dvm * h) * (1.0 + 1e-13)
        k = 0
        for q in range(m):
            if ub[q] <= lower * (1.0 + tol) or a1[q] - a0[q] < 1e-15 or 2 * k + 2 > cap:
                upper_done = max(upper_done, ub[q])
                continue
            mid = 0.5 * (a0[q] + a1[q])
            b0[2 * k] = a0[q]
            b1[2 * k] = mid
            b0[2 * k + 1] = mid
            b1[2 * k + 1] = a1[q]
            k += 1
        m = 2 * k
        for q in range(m):
            a0[q] = b0[q]
            a1[q] = b1[q]
    for q in range(m):  # anything left after the iteration limit: the first-order bound
        upper_done = max(
            upper_done, _convex_best(s, e, a1[q]) + _concave_best(s, e, 1.0 - a0[q])[0]
        )
    return max(upper_done, lower)


def bounding_radius(axes: object, exps: object) -> float:
    """Radius of the least sphere about the centre that contains the envelope.

    Parameters
    ----------
    axes : array_like, shape (D,)
        Semi-axes ``s > 0``.
    exps : array_like, shape (D,)
        Exponents ``e`` in ``[0.5, 32]``.

    Returns
    -------
    float
        ``max |x|`` over the envelope; never smaller than the true value and larger by at most
        a relative 1e-7.

    Notes
    -----
    If every ``e_i <= 1`` the farthest points are the ends of the longest axis
    (``|x|^2 <= s_max^2 sum u_i^2 <= s_max^2 (sum u_i^(2e_i))^(1/e_max)``); if all exponents
    are one ``e > 1``, Hoelder's inequality gives ``||s||_q`` with ``q = 2e / (e - 1)``.
    Otherwise ``|x|^2 = sum s_i^2 w_i^(1/e_i)`` on the simplex ``w_i = |x_i / s_i|^(2 e_i)``
    splits into a convex group (best at a vertex) and a concave group (best in closed form up
    to one monotone root), and the share between them is found by a rigorous interval search.

    Examples
    --------
    >>> bounding_radius([3.0, 1.0, 2.0], [1.0, 1.0, 1.0])
    3.0
    >>> round(bounding_radius([1.0, 1.0], [2.0, 2.0]), 12)  # 2^(1/4)
    1.189207115003
    """
    a, e = _shape(axes, exps)
    if np.all(e <= 1.0):
        return float(np.max(a))
    if np.all(e == e[0]):
        q = 2.0 * e[0] / (e[0] - 1.0)
        amax = float(np.max(a))
        return float(amax * float(np.sum((a / amax) ** q)) ** (1.0 / q) * (1.0 + 1e-15))
    return math.sqrt(_radius_sq(a, e, 1e-8)) * (1.0 + 1e-12)
