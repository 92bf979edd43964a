"""The planning envelope: the semi-axes that contain an envelope grown by a distance (SPEC 1.4).

:func:`grown_semi_axes` adds a vehicle's size (or a safety distance) to an obstacle's envelope,
keeping its exponents, by a rigorous branch-and-bound over the offset surface.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import ObstacleError
from .superquadric import FloatArray, _apow, _shape

__all__ = ["grown_semi_axes"]

# -- the planning envelope: growth -----------------------------------------------------------
#
# The grown set A = K + B(d) is bounded by the offset surface y + d n(y), y on the envelope
# (at a crease, every unit normal of its cone). The first-orthant surface is covered by
# patches (j, Z): the coordinates in Z (each with e_i = 1/2) are 0, a crease, whose normal cone
# is parametrised by its gradient component g_i in [0, 1/s_i]; every other coordinate i != j is
# the ratio r_i = u_i / u_j in [0, 1] (u_j is the largest) and u_j follows from sum u^(2e) = 1.
# A box of parameters maps into a box of coordinates, gradients and offset points, since each
# is monotone in the parameters. The offset points of a cell also lie below the tangent plane
# of A at the offset point of the cell's centre (that point is A's support point for its
# normal), so Gamma' (convex, increasing in every |x_i|) is at most its largest value over the
# vertices of that box cut by that plane: a bound that is second order near a contact.


@njit(cache=True, error_model="numpy")
def _uj_solve(rr: FloatArray, e: FloatArray, zm: np.ndarray) -> float:  # pragma: no cover
    """``u`` with ``sum_{i not in Z} (rr_i u)^(2 e_i) = 1`` (Newton from above; rr_j = 1)."""
    u = 1.0
    for _ in range(200):
        f = -1.0
        df = 0.0
        for i in range(rr.shape[0]):
            if zm[i] or rr[i] == 0.0:
                continue
            t = rr[i] * u
            p = _apow(t, 2.0 * e[i] - 1.0)
            f += p * t
            df += 2.0 * e[i] * p * rr[i]
        if f <= 0.0:
            break
        du = f / df
        u -= du
        if du <= 1e-16 * u:
            break
    return u


@njit(cache=True, error_model="numpy")
def _cell_eval(
    j: int,
    zm: np.ndarray,
    lo: FloatArray,
    hi: FloatArray,
    s: FloatArray,
    e: FloatArray,
    kap: FloatArray,
    d: float,
    exact: bool,
    w: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Bounds over a parameter box of patch (j, Z), into the rows of ``w`` (10, D).

    Rows: 0, 1 ratios at ``lo`` and ``hi``; 2, 3 least and greatest ``u``; 4, 5 least and
    greatest gradient components; 6, 7 least and greatest unit-normal components; 8, 9 least
    and greatest offset point ``s u + d n``. With ``exact`` (``lo == hi``): the values.
    """
    n = s.shape[0]
    for i in range(n):
        if i == j:
            w[0, i] = 1.0
            w[1, i] = 1.0
        elif zm[i]:
            w[0, i] = 0.0
            w[1, i] = 0.0
        else:
            w[0, i] = _apow(lo[i], kap[i])
            w[1, i] = _apow(hi[i], kap[i])
    if exact:
        ujhi = _uj_solve(w[0], e, zm)
        ujlo = ujhi
        pad = 0.0
    else:
        ujhi = _uj_solve(w[0], e, zm) * (1.0 + 1e-13)
        ujlo = _uj_solve(w[1], e, zm) * (1.0 - 1e-13)
        pad = 1e-13
    for i in range(n):
        if zm[i]:
            w[2, i] = 0.0
            w[3, i] = 0.0
            w[4, i] = lo[i] / s[i]
            w[5, i] = hi[i] / s[i]
            continue
        if i == j:
            w[2, i] = ujlo
            w[3, i] = min(ujhi, 1.0)
        else:
            w[2, i] = w[0, i] * ujlo
            w[3, i] = min(w[1, i] * ujhi, 1.0)
        if e[i] == 0.5:
            w[4, i] = 1.0 / s[i]
            w[5, i] = 1.0 / s[i]
        else:
            c = 2.0 * e[i] / s[i]
            w[4, i] = c * _apow(w[2, i], 2.0 * e[i] - 1.0)
            w[5, i] = c * _apow(w[3, i], 2.0 * e[i] - 1.0)
    for i in range(n):
        rlo = 0.0
        rhi = 0.0
        for q in range(n):
            if q != i:
                rlo += w[4, q] * w[4, q]
                rhi += w[5, q] * w[5, q]
        den = math.sqrt(w[5, i] * w[5, i] + rlo)
        nh = w[5, i] / den if den > 0.0 else 1.0
        den = math.sqrt(w[4, i] * w[4, i] + rhi)
        nl = w[4, i] / den if den > 0.0 else 0.0
        w[6, i] = max(nl * (1.0 - pad), 0.0)
        w[7, i] = min(nh * (1.0 + pad), 1.0)
        w[8, i] = s[i] * w[2, i] + d * w[6, i]
        w[9, i] = s[i] * w[3, i] + d * w[7, i]


@njit(cache=True, error_model="numpy")
def _need(
    q: FloatArray, sp: FloatArray, e: FloatArray, start: float = 0.0
) -> float:  # pragma: no cover - compiled
    """Least ``delta >= start`` with ``sum (q_i / (sp_i + delta))^(2 e_i) <= 1``.

    Returns ``start`` when ``start`` already suffices and, for ``start = 0``, the score
    ``Gamma' - 1 <= 0`` when no growth is needed. The root is an upper bound despite rounding.
    """
    n = q.shape[0]
    f = -1.0
    for i in range(n):
        f += _apow(q[i] / (sp[i] + start), 2.0 * e[i])
    if f <= 0.0:
        return f if start == 0.0 else start
    dl = start
    scale = sp[0]
    for _ in range(200):  # Newton from below on a convex decreasing function
        f = -1.0
        df = 0.0
        for i in range(n):
            p = _apow(q[i] / (sp[i] + dl), 2.0 * e[i])
            f += p
            df -= 2.0 * e[i] * p / (sp[i] + dl)
        if f <= 0.0:
            break
        step = -f / df
        dl += step
        if step <= 1e-15 * (dl + scale):
            break
    dl = dl * (1.0 + 1e-12) + 1e-15 * scale
    for _ in range(100):
        f = -1.0
        for i in range(n):
            f += _apow(q[i] / (sp[i] + dl), 2.0 * e[i])
        if f <= 0.0:
            break
        dl = dl * (1.0 + 1e-10) + 1e-14 * scale
    return dl


@njit(cache=True, error_model="numpy")
def _cell_need(
    wb: FloatArray, wp: FloatArray, sp: FloatArray, e: FloatArray, x: FloatArray
) -> float:  # pragma: no cover - compiled
    """Growth that contains every offset point of a cell: box ``wb`` cut by the tangent plane
    at the exact centre point ``wp`` (see the section comment). <= 0: none needed."""
    n = sp.shape[0]
    c = 0.0
    top = 0.0
    for i in range(n):
        c += wp[7, i] * wp[9, i]
        top += wp[7, i] * max(wb[9, i], wp[9, i])
    c = c * (1.0 + 1e-13) + 1e-300
    if top <= c:
        for i in range(n):
            x[i] = max(wb[9, i], wp[9, i])
        return _need(x, sp, e)
    best = -math.inf
    for f in range(n):
        nf = wp[7, f]
        if nf <= 0.0:
            continue
        lof = min(wb[8, f], wp[9, f])
        hif = max(wb[9, f], wp[9, f])
        for mask in range(1 << (n - 1)):
            acc = 0.0
            bit = 0
            for i in range(n):
                if i == f:
                    continue
                if (mask >> bit) & 1:
                    x[i] = max(wb[9, i], wp[9, i])
                else:
                    x[i] = min(wb[8, i], wp[9, i])
                acc += wp[7, i] * x[i]
                bit += 1
            xf = (c - acc) / nf
            if xf < lof:
                continue
            x[f] = min(xf, hif)
            if best <= 0.0:
                best = max(best, _need(x, sp, e))
            else:
                best = _need(x, sp, e, best)  # one evaluation when this vertex needs less
    return best


@njit(cache=True, error_model="numpy")
def _heap_push(keys: FloatArray, heap: np.ndarray, size: int, idx: int) -> int:  # pragma: no cover
    heap[size] = idx
    c = size
    while c > 0:
        p = (c - 1) // 2
        if keys[heap[p]] >= keys[heap[c]]:
            break
        heap[p], heap[c] = heap[c], heap[p]
        c = p
    return size + 1


@njit(cache=True, error_model="numpy")
def _heap_pop(keys: FloatArray, heap: np.ndarray, size: int) -> int:  # pragma: no cover
    """Remove the top (``heap[0]`` before the call); returns the new size."""
    size -= 1
    heap[0] = heap[size]
    c = 0
    while True:
        a = 2 * c + 1
        if a >= size:
            break
        b = a + 1
        m = a
        if b < size and keys[heap[b]] > keys[heap[a]]:
            m = b
        if keys[heap[c]] >= keys[heap[m]]:
            break
        heap[c], heap[m] = heap[m], heap[c]
        c = m
    return size


# One function, long: the seeding of the cells and the best-first splitting share the cell
# arrays and the heap (keys, cpatch, clo, chi, heap), allocated once for a growth, and the
# running bounds ``lower`` and ``done``. It is kept whole and unchanged so that every grown
# envelope (and every trajectory) stays the same bit for bit.
@njit(cache=True, error_model="numpy")
def _grow_margin(
    pj: np.ndarray,
    pz: np.ndarray,
    s: FloatArray,
    e: FloatArray,
    kap: FloatArray,
    d: float,
    sp: FloatArray,
    grid: int,
    tol: float,
    budget: int,
) -> tuple[float, float, int]:  # pragma: no cover - compiled
    """Least ``delta`` (rigorous) such that ``sp + delta`` contains every offset point.

    Best-first branch-and-bound over the cells of every patch. Returns ``(upper, lower,
    evaluations)``: ``upper`` is safe for every offset point, ``lower`` is what the worst
    evaluated offset point needs. Splitting stops when ``upper <= lower + tol`` or after
    ``budget`` cell evaluations (``upper`` is then still safe, only less tight).
    """
    n = s.shape[0]
    npar = n - 1
    ncell0 = pj.shape[0] * grid**npar
    cap = ncell0 + 2 * budget + 16
    keys = np.empty(cap)
    cpatch = np.empty(cap, dtype=np.int64)
    clo = np.empty((cap, n))
    chi = np.empty((cap, n))
    heap = np.empty(cap, dtype=np.int64)
    wb = np.empty((10, n))
    wp = np.empty((10, n))
    wq = np.empty((n, 2, 10, n))
    mid = np.empty(n)
    x = np.empty(n)
    size = 0
    used = 0
    lower = 0.0
    done = 0.0  # greatest need of the cells accepted without splitting
    evals = 0
    for p in range(pj.shape[0]):
        j = pj[p]
        for cidx in range(grid**npar):
            rem = cidx
            for i in range(n):
                if i == j:
                    clo[used, i] = 0.0
                    chi[used, i] = 0.0
                    continue
                a = rem % grid
                rem //= grid
                clo[used, i] = a / grid
                chi[used, i] = (a + 1.0) / grid
                mid[i] = (a + 0.5) / grid
            _cell_eval(j, pz[p], clo[used], chi[used], s, e, kap, d, False, wb)
            _cell_eval(j, pz[p], mid, mid, s, e, kap, d, True, wp)
            lower = max(lower, _need(wp[9], sp, e))
            sc = _cell_need(wb, wp, sp, e, x)
            evals += 1
            if sc <= 0.0:
                continue
            keys[used] = sc
            cpatch[used] = p
            size = _heap_push(keys, heap, size, used)
            used += 1
    while size > 0:
        top = keys[heap[0]]
        if top <= lower + tol or evals >= budget or used + 2 > cap:
            break
        c = heap[0]
        size = _heap_pop(keys, heap, size)
        p = cpatch[c]
        j = pj[p]
        # split in two along the parameter over which the offset point moves most, judged from
        # the exact points at the centres of the candidate children
        best_sd = -1
        best_mv = -1.0
        for sd in range(n):
            if sd == j or chi[c, sd] - clo[c, sd] <= 1e-14:
                continue
            q4 = 0.25 * (chi[c, sd] - clo[c, sd])
            for side in range(2):
                for i in range(n):
                    mid[i] = 0.5 * (clo[c, i] + chi[c, i])
                mid[sd] += q4 if side else -q4
                _cell_eval(j, pz[p], mid, mid, s, e, kap, d, True, wq[sd, side])
            mv = 0.0
            for i in range(n):
                t = wq[sd, 1, 9, i] - wq[sd, 0, 9, i]
                mv += t * t
            if mv > best_mv:
                best_mv = mv
                best_sd = sd
        if best_sd < 0:
            done = max(done, top)
            continue
        sd = best_sd
        half = 0.5 * (clo[c, sd] + chi[c, sd])
        for side in range(2):
            slot = used
            for i in range(n):
                clo[slot, i] = clo[c, i]
                chi[slot, i] = chi[c, i]
            if side == 0:
                chi[slot, sd] = half
            else:
                clo[slot, sd] = half
            _cell_eval(j, pz[p], clo[slot], chi[slot], s, e, kap, d, False, wb)
            lower = max(lower, _need(wq[sd, side, 9], sp, e))
            sc = min(_cell_need(wb, wq[sd, side], sp, e, x), top)
            evals += 1
            if sc <= 0.0:
                continue
            keys[slot] = sc
            cpatch[slot] = p
            size = _heap_push(keys, heap, size, slot)
            used += 1
    upper = done
    if size > 0:
        upper = max(upper, keys[heap[0]])
    return max(upper, lower), lower, evals


_GROW_BUDGET = 2000  # cell evaluations of one growth: bounds its cost (see bench_geometry.py)


def _patches(exps: FloatArray) -> tuple[np.ndarray, np.ndarray, FloatArray]:
    """Patches ``(j, Z)`` covering the first-orthant surface, and the ratio warps ``kappa``.

    Every set Z of coordinates with ``e = 1/2`` (their coordinate planes are creases) gets its
    own patches, parametrised by the normal cone there. The ratio of a coordinate with
    ``e < 1`` is ``r = rho^kappa``: even steps in ``rho`` are nearly even in the normal.
    """
    n = exps.shape[0]
    subsets: list[list[int]] = [[]]
    for i in range(n):
        if exps[i] == 0.5:
            subsets += [z + [i] for z in subsets]
    pj: list[int] = []
    pz: list[list[int]] = []
    for z in subsets:
        for j in range(n):
            if j not in z:
                pj.append(j)
                pz.append([1 if i in z else 0 for i in range(n)])
    kap = np.where(exps < 1.0, np.clip(1.0 / np.maximum(2.0 * exps - 1.0, 1e-9), 1.0, 4.0), 1.0)
    return np.array(pj, dtype=np.int64), np.array(pz, dtype=np.int64), kap


def grown_semi_axes(axes: object, exps: object, distance: float) -> FloatArray:
    """Semi-axes of the envelope with the same exponents that contains the grown obstacle.

    The result ``s'`` makes ``sum |x_i / s'_i|^(2 e_i) <= 1`` hold at every point within
    ``distance`` of the envelope ``(axes, exps)`` (the planning envelope, SPEC 1.4). Adding
    ``distance`` to each semi-axis is exact for spheres only; an elongated envelope needs more.

    Parameters
    ----------
    axes : array_like, shape (D,)
        Semi-axes ``s > 0`` of the envelope.
    exps : array_like, shape (D,)
        Exponents ``e`` in ``[0.5, 32]``.
    distance : float
        The growth ``d >= 0``, in the units of ``axes``.

    Returns
    -------
    ndarray, shape (D,)
        The grown semi-axes, each at least ``s_i + d``.

    Raises
    ------
    ObstacleError
        For bad shapes or a negative or non-finite distance.

    Notes
    -----
    The grown set is bounded by the offset surface ``y + d n(y)`` (at a crease, every unit
    normal of its cone). The result is ``s + d + delta`` with the least ``delta >= 0`` for
    which it contains that surface (within ``1e-3 d``, or 1 mm if that is under 1 % of ``d``):
    a uniform margin, so the envelope reaches ``delta`` beyond the grown obstacle at the ends
    of every axis (adding ``d`` alone is exact for spheres, where ``delta = 0``). ``delta``
    comes from a branch-and-bound over the surface whose cell bounds are rigorous: each cell's
    offset points lie in a box of coordinates (each is monotone in the cell's parameters) and
    below the tangent plane of the grown set at the offset point of the cell's centre, and
    Gamma' is convex and increasing in every ``|x_i|``, so its largest value over that cut box
    bounds the cell (second order near a contact). Cells are split until the bound is within
    that tolerance of what the worst evaluated offset point needs, or a budget of evaluations
    ends (the result is then still safe, only less tight).

    Examples
    --------
    >>> grown_semi_axes([2.0, 2.0, 2.0], [1.0, 1.0, 1.0], 0.5).tolist()
    [2.5, 2.5, 2.5]
    >>> g = grown_semi_axes([20.0, 0.3, 0.3], [1.0, 1.0, 1.0], 1.0)
    >>> bool(np.all(g > [21.0, 1.3, 1.3]))
    True
    """
    a, e = _shape(axes, exps)
    d = float(distance)
    if not (math.isfinite(d) and d >= 0.0):
        raise ObstacleError(f"grow distance: must be finite and >= 0, got {distance}")
    if d == 0.0:
        return a.copy()
    if np.all(e == 1.0) and np.all(a == a[0]):
        return a + d
    key = (a.tobytes(), e.tobytes(), d)
    grown = _GROWN.get(key)
    if grown is None:
        pj, pz, kap = _patches(e)
        base = a + d
        tol = max(1e-3 * d, min(1e-2 * d, 1e-3))  # 0.1 % of d, or up to 1 mm when d is small
        upper, _, _ = _grow_margin(pj, pz, a, e, kap, d, base, 8, tol, _GROW_BUDGET)
        if len(_GROWN) >= 4096:
            _GROWN.clear()
        grown = _GROWN[key] = base + upper
    return grown.copy()


_GROWN: dict[tuple[bytes, bytes, float], FloatArray] = {}
"""Envelopes already grown in this process (a scenario's checks and its world grow each
obstacle by the same distance): ``(semi-axes, exponents, distance)`` to the grown semi-axes."""
