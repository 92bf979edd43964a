"""The flow's weights (SPEC P 7), compiled: every one, or those that can move the flow.

``w_k = tp_k / prod_{i != k} f_ki`` with ``f_ki = 1 + tp_i g_k / g_i``, normalised: the only
O(K^2) part of the flow. :func:`weights_into` leaves out, with a bound, the weights that cannot
move the flow by more than ``WEIGHT_TOL`` of its speed; :mod:`fluidnav.flow.kernel` calls its
body, :func:`_weights_ws`, in its own scratch arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry.superquadric import FloatArray
from .params import G_FLOOR, WEIGHT_NEAR, WEIGHT_TOL

__all__ = ["weights_into"]


@njit(cache=True, inline="always")
def _gap(gam_k: float) -> float:  # pragma: no cover - compiled
    """``g = max(Gamma - 1, G_FLOOR)``, what the weights are made of."""
    g = gam_k - 1.0
    return g if g > G_FLOOR else G_FLOOR


@njit(cache=True)
def _weights_all(gam: FloatArray, tp: FloatArray, w: FloatArray) -> None:  # pragma: no cover
    """Every normalised weight (P 7) into ``w``: ``w_k = tp_k / prod_{i != k} f_ki``,
    ``f_ki = 1 + tp_i g_k / g_i``, ``g = max(Gamma - 1, G_FLOOR)``; 0 where ``tp_k = 0``."""
    nk = gam.shape[0]
    _weights_all_ws(gam, tp, w, np.empty(nk), np.empty(nk), np.empty(nk, dtype=np.bool_))


@njit(cache=True)
def _weights_all_ws(gam: FloatArray, tp: FloatArray, w: FloatArray, ginv: FloatArray,
                    lw: FloatArray, keep: np.ndarray) -> None:  # pragma: no cover - compiled
    """:func:`_weights_all` in the caller's scratch arrays (each of ``gam``'s length)."""
    nk = gam.shape[0]
    for k in range(nk):
        ginv[k] = tp[k] / _gap(gam[k]) if tp[k] > 0.0 else 0.0
    wsum = 0.0
    for k in range(nk):
        w[k] = 0.0
        if tp[k] == 0.0:
            continue
        gk = _gap(gam[k])
        prod = 1.0
        for i in range(nk):
            if i != k:
                prod *= 1.0 + gk * ginv[i]
        w[k] = tp[k] / prod
        wsum += w[k]
    if not (wsum > 0.0 and wsum < math.inf):
        for k in range(nk):
            keep[k] = tp[k] > 0.0
        _weights_log_ws(gam, tp, ginv, keep, w, lw)
        return
    for k in range(nk):
        w[k] /= wsum


@njit(cache=True)
def _weights_log(gam: FloatArray, tp: FloatArray, ginv: FloatArray, keep: np.ndarray,
                 w: FloatArray) -> None:  # pragma: no cover - compiled
    """The weights of the rows ``keep`` by logarithms (the products under- or overflow)."""
    _weights_log_ws(gam, tp, ginv, keep, w, np.empty(gam.shape[0]))


@njit(cache=True)
def _weights_log_ws(gam: FloatArray, tp: FloatArray, ginv: FloatArray, keep: np.ndarray,
                    w: FloatArray, lw: FloatArray) -> None:  # pragma: no cover - compiled
    """:func:`_weights_log` with the scratch array ``lw`` given."""
    nk = gam.shape[0]
    lmax = -math.inf
    for k in range(nk):
        lw[k] = -math.inf
        if not keep[k]:
            continue
        gk = _gap(gam[k])
        s = math.log(tp[k])
        for i in range(nk):
            if i != k:
                s -= math.log1p(gk * ginv[i])
        lw[k] = s
        if s > lmax:
            lmax = s
    wsum = 0.0
    for k in range(nk):
        w[k] = math.exp(lw[k] - lmax) if keep[k] else 0.0
        wsum += w[k]
    for k in range(nk):
        w[k] /= wsum


@njit(cache=True)
def _product_all(x: float, ginv: FloatArray) -> float:  # pragma: no cover - compiled
    """``prod_i (1 + x ginv_i)`` over every row, in four interleaved running products (the
    multiplications of one chain wait for each other; four chains do not)."""
    n = ginv.shape[0]
    p0 = p1 = p2 = p3 = 1.0
    i = 0
    while i + 4 <= n:
        p0 *= 1.0 + x * ginv[i]
        p1 *= 1.0 + x * ginv[i + 1]
        p2 *= 1.0 + x * ginv[i + 2]
        p3 *= 1.0 + x * ginv[i + 3]
        i += 4
    while i < n:
        p0 *= 1.0 + x * ginv[i]
        i += 1
    return (p0 * p1) * (p2 * p3)


# Long for a kernel: the weights are the only O(K^2) part of the flow; the bound that lets most
# of them out with many obstacles in view and the weights kept share their loops and arrays.
@njit(cache=True)
def weights_into(
    gam: FloatArray, tp: FloatArray, speed: float, vmax: float, w: FloatArray
) -> int:  # pragma: no cover - compiled
    """The normalised weights (P 7) into ``w``, leaving out those that cannot matter.

    ``w_k = tp_k / prod_{i != k} f_ki`` with ``f_ki = 1 + tp_i g_k / g_i`` over the obstacles
    with ``tp_k > 0`` (``g = max(Gamma - 1, G_FLOOR)``, ``tp`` the influence taper), normalised
    to sum 1. That costs O(K^2), but the weights fall off geometrically with the rank of ``g``.
    Leaving out a set F of weights and normalising the rest moves the flow by at most
    ``8 (U + 2 V) sum_F w~_k`` (every ``||M_k - I|| <= 4``, ``||u - v|| <= U + V`` with V the
    fastest obstacle's speed, and the weights move by ``2 sum_F w~_k`` in total, which also
    bounds the change of a weighted reference velocity by ``2 V sum_F w~_k``). So the weights
    left out add up to at most ``T = WEIGHT_TOL U / (8 (U + 2 V))``, and the flow moves by at
    most ``WEIGHT_TOL U``. With K active obstacles, two tests leave a weight out:

    1. with ``m`` the obstacle of least ``g`` and J the ``WEIGHT_NEAR`` of least ``g``,
       ``w~_k <= w_k / w_m <= B_k = (tp_k / tp_m) (f_mk / f_km) prod_{i in J; i != k, m}
       f_mi / f_ki`` (the factors left out, ``f_mi / f_ki``, are <= 1 since ``g_m <= g_k``):
       out when ``B_k <= T / (2 K)``;
    2. of the rest, whose weights are then computed over all K obstacles, out when
       ``w_k / sum_rest w <= T / (2 K)`` (that ratio is at least ``w~_k``).

    With at most ``WEIGHT_NEAR`` active obstacles none is left out and every weight is
    computed as :func:`_weights_all` does, the same bit for bit.

    Returns the number of weights kept.
    """
    nk = gam.shape[0]
    return _weights_ws(gam, tp, speed, vmax, w, np.empty(nk), np.empty(WEIGHT_NEAR, dtype=np.int64),
                       np.empty(WEIGHT_NEAR), np.empty((2, WEIGHT_NEAR)),
                       np.empty(nk, dtype=np.bool_), np.empty(nk))


# Long for a kernel, as weights_into (whose body it is, in the caller's scratch arrays).
@njit(cache=True)
def _weights_ws(
    gam: FloatArray, tp: FloatArray, speed: float, vmax: float, w: FloatArray, ginv: FloatArray,
    near: np.ndarray, near_g: FloatArray, f_m: FloatArray, keep: np.ndarray, lw: FloatArray,
) -> int:  # pragma: no cover - compiled
    """:func:`weights_into` in scratch: ``ginv``, ``keep``, ``lw`` (K,); ``near``, ``near_g``
    (WEIGHT_NEAR,), ``f_m`` (2, WEIGHT_NEAR)."""
    nk = gam.shape[0]
    if nk == 1:
        w[0] = 1.0
        return 1
    n_near = 0  # near: the least g first
    n_active = 0
    for k in range(nk):
        ginv[k] = tp[k] / _gap(gam[k]) if tp[k] > 0.0 else 0.0
        if tp[k] == 0.0:
            continue
        n_active += 1
        gk = _gap(gam[k])
        if n_near < WEIGHT_NEAR or gk < near_g[n_near - 1]:
            j = n_near if n_near < WEIGHT_NEAR else WEIGHT_NEAR - 1
            while j > 0 and near_g[j - 1] > gk:
                near[j], near_g[j] = near[j - 1], near_g[j - 1]
                j -= 1
            near[j], near_g[j] = k, gk
            n_near = min(n_near + 1, WEIGHT_NEAR)
    if n_active <= WEIGHT_NEAR:
        _weights_all_ws(gam, tp, w, ginv, lw, keep)
        return n_active
    m, gm = near[0], near_g[0]
    cut = WEIGHT_TOL * speed / (8.0 * (speed + 2.0 * vmax)) / (2.0 * n_active)
    # B_k = num / den; the factors f_mi of J (i != m) are the same for every k outside J
    f_m_all = 1.0
    ginv_j = f_m[1]  # J's ginv in a row (no gather in the loop over k)
    for j in range(1, n_near):
        f_m[0, j] = 1.0 + gm * ginv[near[j]]
        f_m_all *= f_m[0, j]
        ginv_j[j] = ginv[near[j]]
    g_j = near_g[n_near - 1]
    tp_m = tp[m]
    ginv_m = ginv[m]
    for k in range(nk):
        keep[k] = False
    wsum = 0.0
    for k in range(nk):
        w[k] = 0.0
        if tp[k] == 0.0:
            continue
        gk = _gap(gam[k])
        if k != m:
            num = tp[k] * (1.0 + gm * ginv[k])
            den = tp_m * (1.0 + gk * ginv_m)
            if gk > g_j:  # k is not in J
                num *= f_m_all
                for j in range(1, n_near):
                    den *= 1.0 + gk * ginv_j[j]
            else:
                for j in range(1, n_near):
                    if near[j] != k:
                        num *= f_m[0, j]
                        den *= 1.0 + gk * ginv_j[j]
            if num <= cut * den:
                continue
        keep[k] = True
        # f_kk = 1 + tp_k: the product over every row, divided by it
        w[k] = tp[k] * (1.0 + tp[k]) / _product_all(gk, ginv)
        wsum += w[k]
    if not (wsum > 0.0 and wsum < math.inf):
        _weights_log_ws(gam, tp, ginv, keep, w, lw)
        wsum = 1.0
    n_keep = 0
    total = 0.0
    for k in range(nk):
        if keep[k] and w[k] / wsum <= cut:
            keep[k] = False
            w[k] = 0.0
        if keep[k]:
            n_keep += 1
            total += w[k]
    for k in range(nk):
        w[k] /= total
    return n_keep
