"""From clusters of returns to measurements of tracked objects (compiled kernels).

What :class:`~fluidnav.sensing.tracks.MultiTracker` does with the returns of one ping, apart
from the bookkeeping:

- :func:`centres`: each cluster's size, centroid, radius and width;
- :func:`associate`: each cluster's track: the nearest by Mahalanobis distance within the
  gate, else one whose envelope it touches (an extended object shows new parts of itself);
- :func:`measure_tracks`: each track's measurement from all the returns given to it: their
  centroid, its covariance, and whether the view cuts the object (then its centroid says
  little of where the object is);
- :func:`grow_envelopes`: the boxes and spheres grown by the new returns, and which tracks'
  envelopes any return fell in.

The returns come from the side of an object that faces the sonar, so their centroid lies in
front of the object's centre, by about a third of its visible width for a round object (a
sphere's cap seen from afar: the centroid of its returns is ``2 R / 3`` in front of the centre).
That offset changes slowly, so the centroid's motion is the object's; the envelope of a moving
track allows for the unseen depth (:data:`MAX_DEPTH_M`).
- :func:`free_space`: what the beams towards a track's earlier returns see now;
- :func:`expected_tracks`: which tracks a ping should have seen (their misses count).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray
from .kalman import _inv_small

__all__ = [
    "MAX_DEPTH_M", "centres", "associate", "measure_tracks", "box_gaps", "unsupported",
    "grow_envelopes",
    "free_space", "expected_tracks",
]

MAX_DEPTH_M = 6.0
"""Largest half-depth taken for a moving object (the smaller of its visible half-width and
half-height, at most this), m: its returns' centroid lies about two thirds of it in front of
its centre, so its sphere about the centroid is at least five thirds of it."""

TRUNC_VAR = 1e4
"""Variance (m^2) of a measurement's component the view cuts (no information)."""


@njit(cache=True, nogil=True)
def centres(points: FloatArray, labels: np.ndarray, n_groups: int, origin: FloatArray
            ) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:  # pragma: no cover
    """Per group of returns (``labels[i]``, -1: none): the number of returns, their centroid
    (G, D), the largest distance of a return from it (G,) and half their horizontal width
    across the line of sight (G,)."""
    n, d = points.shape
    count = np.zeros(n_groups, dtype=np.int64)
    cen = np.zeros((n_groups, d))
    for i in range(n):
        k = labels[i]
        if k < 0:
            continue
        count[k] += 1
        for j in range(d):
            cen[k, j] += points[i, j]
    for k in range(n_groups):
        for j in range(d):
            cen[k, j] /= max(count[k], 1)
    # the horizontal line of sight to each centroid and the widths across it
    los = np.zeros((n_groups, 2))
    for k in range(n_groups):
        dx, dy = cen[k, 0] - origin[0], cen[k, 1] - origin[1]
        h = math.hypot(dx, dy)
        if h > 0.0:
            los[k, 0], los[k, 1] = dx / h, dy / h
    wmin = np.full(n_groups, math.inf)
    wmax = np.full(n_groups, -math.inf)
    rad = np.zeros(n_groups)
    for i in range(n):
        k = labels[i]
        if k < 0:
            continue
        rx, ry = points[i, 0] - cen[k, 0], points[i, 1] - cen[k, 1]
        w = -los[k, 1] * rx + los[k, 0] * ry
        wmin[k] = min(wmin[k], w)
        wmax[k] = max(wmax[k], w)
        s = 0.0
        for j in range(d):
            s += (points[i, j] - cen[k, j]) ** 2
        rad[k] = max(rad[k], math.sqrt(s))
    half = np.zeros(n_groups)
    for k in range(n_groups):
        if count[k]:
            half[k] = 0.5 * (wmax[k] - wmin[k])
    return count, cen, rad, half


@njit(cache=True, nogil=True)
def _box_distance(p: FloatArray, yc: float, ys: float, lo: FloatArray, hi: FloatArray,
                  d: int) -> float:  # pragma: no cover - compiled
    """Distance from world point ``p`` to the box ``lo, hi`` of the frame turned by a yaw of
    cosine ``yc``, sine ``ys``."""
    s = 0.0
    for i in range(d):
        if i == 0:
            x = yc * p[0] + ys * p[1]
        elif i == 1:
            x = -ys * p[0] + yc * p[1]
        else:
            x = p[i]
        if x < lo[i]:
            s += (lo[i] - x) ** 2
        elif x > hi[i]:
            s += (x - hi[i]) ** 2
    return math.sqrt(s)


@njit(cache=True, nogil=True)
def associate(cen: FloatArray, rad: FloatArray, var: FloatArray, count: np.ndarray,
              touch_points: int, alive: np.ndarray,
              confirmed: np.ndarray, moving: np.ndarray, X: FloatArray, P: FloatArray,
              XS: FloatArray, PS: FloatArray,
              yaw: FloatArray, lo: FloatArray, hi: FloatArray, rho: FloatArray,
              gate2: float, gate_m: float) -> np.ndarray:  # pragma: no cover - compiled
    """The track of each cluster (-1: none).

    A cluster (centroid ``cen``, radius ``rad``, centroid variance ``var``) goes to the track
    of least Mahalanobis distance squared below ``gate2``; failing that, if it has at least
    ``touch_points`` returns (not a chance cluster of clutter), to a confirmed track at rest
    whose box comes within ``gate_m`` of the cluster (a large object shows new parts of
    itself), or to a moving track whose estimate is within ``gate_m`` plus half its sphere's
    radius of the cluster's centroid.
    """
    n_c, d = cen.shape
    n_t = alive.shape[0]
    out = np.full(n_c, -1, dtype=np.int64)
    S = np.empty((d, d))
    Si = np.empty((d, d))
    y = np.empty(d)
    for c in range(n_c):
        best = math.inf
        for k in range(n_t):
            if not alive[k]:
                continue
            for i in range(d):
                if moving[k]:
                    y[i] = cen[c, i] - X[k, i]
                    for j in range(d):
                        S[i, j] = P[k, i, j]
                else:
                    y[i] = cen[c, i] - XS[k, i]
                    for j in range(d):
                        S[i, j] = PS[k, i, j]
                S[i, i] += var[c]
            _inv_small(S, Si)
            m2 = 0.0
            for i in range(d):
                for j in range(d):
                    m2 += y[i] * Si[i, j] * y[j]
            if m2 <= gate2:
                cost = m2
            else:
                if not confirmed[k] or count[c] < touch_points:
                    continue  # only a confirmed track, and a dense cluster, by touch
                if moving[k]:
                    s = 0.0
                    for i in range(d):
                        s += (cen[c, i] - X[k, i]) ** 2
                    gap = math.sqrt(s) - 0.5 * rho[k]
                    if gap > gate_m:
                        continue
                    cost = gate2 + 1.0 + max(gap, 0.0)
                    if cost < best:
                        best = cost
                        out[c] = k
                    continue
                gap = _box_distance(cen[c], math.cos(yaw[k]), math.sin(yaw[k]), lo[k], hi[k],
                                    d) - rad[c]
                if gap > gate_m:
                    continue
                cost = gate2 + 1.0 + max(gap, 0.0)
            if cost < best:
                best = cost
                out[c] = k
    return out


@njit(cache=True, nogil=True)
def measure_tracks(points: FloatArray, rng_: FloatArray, ia: np.ndarray, ie: np.ndarray,
                   slot: np.ndarray, n_slots: int, origin: FloatArray, n_az: int, n_el: int,
                   r_max: float, var_point: FloatArray, kappa: float,
                   floor2: float) -> tuple[np.ndarray, FloatArray, FloatArray, np.ndarray,
                                           FloatArray, FloatArray, np.ndarray,
                                           FloatArray]:  # pragma: no cover - compiled
    """Each track's measurement from its returns (``slot[i]``: the track of return ``i``, -1:
    none).

    Returns the count of returns per track, their centroid ``z`` (T, D), the variance of
    each of its components (T, D; :data:`TRUNC_VAR` for a vertical component cut by the fan's
    rows), a flag per track: 1 when the fan's sides or its range cut the object (the
    position is then not measured), the largest distance of a return from the centroid,
    half the returns' width across the line of sight, whether they fill the fan from its top
    row to its bottom row (3-D), and their least and greatest depth (T, 2).
    """
    n, d = points.shape
    count, z, spread, half = centres(points, slot, n_slots, origin)
    vsum = np.zeros(n_slots)
    cut = np.zeros(n_slots, dtype=np.int64)
    cut_el = np.zeros(n_slots, dtype=np.int64)
    top = np.zeros(n_slots, dtype=np.bool_)
    bottom = np.zeros(n_slots, dtype=np.bool_)
    zr = np.empty((n_slots, 2))
    zr[:, 0] = math.inf
    zr[:, 1] = -math.inf
    for i in range(n):
        k = slot[i]
        if k < 0:
            continue
        vsum[k] += var_point[i]
        zr[k, 0] = min(zr[k, 0], points[i, d - 1])
        zr[k, 1] = max(zr[k, 1], points[i, d - 1])
        if ie[i] == 0:
            bottom[k] = True
        if ie[i] == n_el - 1:
            top[k] = True
        if ia[i] <= 1 or ia[i] >= n_az - 2 or rng_[i] > 0.97 * r_max:
            cut[k] = 1
        if d == 3 and n_el > 1 and (ie[i] <= 0 or ie[i] >= n_el - 1):
            cut_el[k] = 1
    var = np.zeros((n_slots, d))
    for k in range(n_slots):
        if count[k] == 0:
            continue
        v = vsum[k] / count[k] ** 2 + (kappa * spread[k]) ** 2 + floor2
        for j in range(d):
            var[k, j] = v
        if cut_el[k]:
            var[k, d - 1] = TRUNC_VAR
    tall = top & bottom
    if d < 3 or n_el < 2:
        tall[:] = False
    return count, z, var, cut, spread, half, tall, zr


@njit(cache=True, nogil=True)
def box_gaps(points: FloatArray, slot: np.ndarray, which: np.ndarray, yaw: FloatArray,
             lo: FloatArray, hi: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """For each return given to a track ``k`` with ``which[k]``, its distance from that
    track's box (0 for the others)."""
    n, d = points.shape
    out = np.zeros(n)
    for i in range(n):
        k = slot[i]
        if k >= 0 and which[k]:
            out[i] = _box_distance(points[i], math.cos(yaw[k]), math.sin(yaw[k]), lo[k],
                                   hi[k], d)
    return out


@njit(cache=True, nogil=True)
def unsupported(points: FloatArray, slot: np.ndarray, check: np.ndarray, origin: FloatArray,
                az_step: float, gap_m: float, least: int) -> np.ndarray:  # pragma: no cover
    """Which of the returns flagged by ``check`` have fewer than ``least`` other returns of
    their track within ``gap_m`` plus 1.5 beam spacings at their range.

    A return outside a resting track's box grows the box only with that support from the
    same ping: a surface shows itself in neighbouring beams, a false return next to it does
    not; and since the support must come from the surface, a box grown by a false return is
    not grown further by the next one (no ratchet of clutter)."""
    n, d = points.shape
    out = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        if not check[i]:
            continue
        r = 0.0
        for c in range(d):
            r += (points[i, c] - origin[c]) ** 2
        link = gap_m + 1.5 * math.sqrt(r) * az_step
        link2 = link * link
        count = 0
        for j in range(n):
            if j == i or slot[j] != slot[i]:
                continue
            s = 0.0
            for c in range(d):
                s += (points[i, c] - points[j, c]) ** 2
            if s <= link2:
                count += 1
                if count >= least:
                    break
        out[i] = count < least
    return out


@njit(cache=True, nogil=True)
def grow_envelopes(points: FloatArray, slot: np.ndarray, alive: np.ndarray,
                   moving: np.ndarray, X: FloatArray, yaw: FloatArray, lo: FloatArray,
                   hi: FloatArray, rho: FloatArray, origin: FloatArray, shadow: FloatArray,
                   z: FloatArray, touch_m: float,
                   touched: np.ndarray) -> None:  # pragma: no cover
    """Grow each resting track's box (a moving one's sphere) by its returns, in place; mark
    ``touched[k]`` where any return lies within ``touch_m`` of track ``k``'s envelope.

    The box also takes each return's shadow: the point further along the line of sight
    where a round object would end (what lies behind the surface seen is taken to be solid:
    a round object is as deep as it is wide). Of returns spread ``2 h`` across the line of
    sight about ``z[k]``, the one at ``u`` from their middle is given the chord
    ``2 sqrt(h^2 - u^2)``, at most ``shadow[k]``: the far side of a pillar behind its
    middle, nothing behind its edges (a shadow as deep there would reach out beyond the
    pillar, and the union of those seen from everywhere the vehicle passed, close the gaps
    between pillars)."""
    n, d = points.shape
    n_t = alive.shape[0]
    cs = np.empty(n_t)
    sn = np.empty(n_t)
    for k in range(n_t):
        cs[k] = math.cos(yaw[k])
        sn[k] = math.sin(yaw[k])
    # each resting track's returns across the line of sight to their centroid: their middle
    lx = np.zeros(n_t)
    ly = np.zeros(n_t)
    wmin = np.full(n_t, math.inf)
    wmax = np.full(n_t, -math.inf)
    for k in range(n_t):
        dx, dy = z[k, 0] - origin[0], z[k, 1] - origin[1]
        h = math.hypot(dx, dy)
        if h > 0.0:
            lx[k], ly[k] = dx / h, dy / h
    for i in range(n):
        k = slot[i]
        if k >= 0 and shadow[k] > 0.0:
            w = -ly[k] * points[i, 0] + lx[k] * points[i, 1]
            wmin[k] = min(wmin[k], w)
            wmax[k] = max(wmax[k], w)
    loc = np.empty(d)
    sh = np.empty(d)
    for i in range(n):
        k = slot[i]
        p = points[i]
        if k >= 0 and not moving[k]:
            loc[0] = cs[k] * p[0] + sn[k] * p[1]
            loc[1] = -sn[k] * p[0] + cs[k] * p[1]
            for j in range(2, d):
                loc[j] = p[j]
            for j in range(d):
                lo[k, j] = min(lo[k, j], loc[j])
                hi[k, j] = max(hi[k, j], loc[j])
            h2 = (0.5 * (wmax[k] - wmin[k])) ** 2
            u = -ly[k] * p[0] + lx[k] * p[1] - 0.5 * (wmax[k] + wmin[k])
            depth = min(shadow[k], 2.0 * math.sqrt(max(h2 - u * u, 0.0)))
            if depth > 0.0:
                r = 0.0
                for j in range(d):
                    r += (p[j] - origin[j]) ** 2
                f = depth / max(math.sqrt(r), 1e-9)
                for j in range(d):
                    sh[j] = p[j] + f * (p[j] - origin[j])
                loc[0] = cs[k] * sh[0] + sn[k] * sh[1]
                loc[1] = -sn[k] * sh[0] + cs[k] * sh[1]
                for j in range(2, d):
                    loc[j] = sh[j]
                for j in range(d):
                    lo[k, j] = min(lo[k, j], loc[j])
                    hi[k, j] = max(hi[k, j], loc[j])
        if k >= 0 and moving[k]:
            s = 0.0
            for j in range(d):
                s += (p[j] - X[k, j]) ** 2
            rho[k] = max(rho[k], math.sqrt(s))
        if k < 0:
            continue  # a return no track took (clutter) is no sign of anything
        touched[k] = True
        for m in range(n_t):
            if not alive[m] or touched[m] or m == k:
                continue
            if moving[m]:
                s = 0.0
                for j in range(d):
                    s += (p[j] - X[m, j]) ** 2
                if math.sqrt(s) <= rho[m] + touch_m:
                    touched[m] = True
            elif _box_distance(p, cs[m], sn[m], lo[m], hi[m], d) <= touch_m:
                touched[m] = True


@njit(cache=True, nogil=True)
def free_space(model: FloatArray, origin: FloatArray, rot: FloatArray, half_h: float,
               half_v: float, r_max: float, az_step: float, el_step: float, n_az: int,
               n_el: int, beam_min: FloatArray) -> tuple[int, int, int]:  # pragma: no cover
    """Where earlier returns of a track were, what the beams towards them see now.

    For every point of ``model`` (world frame) inside the fan, the nearest return of the (up
    to four) beams around its direction: at its range within a tolerance (``0.5 m`` plus a
    beam's spacing at that range), the surface is still there (confirmed); farther, or
    nothing, the space it occupied is free now (vacated); nearer, something is in front
    (no evidence). Returns ``(checked, confirmed, vacated)``.

    An object at rest cannot vacate space: only missed detections (every beam around a point
    missing it) do. A moving one leaves free space behind it, whatever part of it is in view.
    """
    m, d = model.shape
    checked = conf = vac = 0
    b = np.empty(d)
    for j in range(m):
        r = 0.0
        for i in range(d):
            acc = 0.0
            for q in range(d):
                acc += rot[q, i] * (model[j, q] - origin[q])
            b[i] = acc
            r += acc * acc
        r = math.sqrt(r)
        if r < 1.0 or r > 0.95 * r_max:
            continue
        a = (math.atan2(b[1], b[0]) + half_h) / az_step
        if a < 0.0 or a > n_az - 1:
            continue
        e = 0.0
        if d == 3 and n_el > 1:
            e = (math.atan2(-b[2], math.hypot(b[0], b[1])) + half_v) / el_step
            if e < 0.0 or e > n_el - 1:
                continue
        a0, e0 = int(a), int(e)
        rb = math.inf
        for ie in range(e0, min(e0 + 2, n_el)):
            for ia in range(a0, min(a0 + 2, n_az)):
                rb = min(rb, beam_min[ie * n_az + ia])
        tol = 0.5 + r * az_step
        checked += 1
        if rb > r + tol:
            vac += 1
        elif rb >= r - tol:
            conf += 1
    return checked, conf, vac


@njit(cache=True, nogil=True)
def expected_tracks(alive: np.ndarray, moving: np.ndarray, X: FloatArray, yaw: FloatArray,
              lo: FloatArray, hi: FloatArray, rho: FloatArray, origin: FloatArray,
              rot: FloatArray, half_h: float, half_v: float, r_max: float, az_step: float,
              el_step: float, n_az: int, n_el: int, beam_min: FloatArray
              ) -> np.ndarray:  # pragma: no cover - compiled
    """Which tracks the ping should have seen: in the fan, not hidden behind a nearer return."""
    n_t = alive.shape[0]
    d = origin.shape[0]
    out = np.zeros(n_t, dtype=np.bool_)
    p = np.empty(d)
    b = np.empty(d)
    for k in range(n_t):
        if not alive[k]:
            continue
        if moving[k]:
            for i in range(d):
                p[i] = X[k, i]
            ext = rho[k]
        else:
            c, s = math.cos(yaw[k]), math.sin(yaw[k])
            m0, m1 = 0.5 * (lo[k, 0] + hi[k, 0]), 0.5 * (lo[k, 1] + hi[k, 1])
            p[0], p[1] = c * m0 - s * m1, s * m0 + c * m1
            ext = 0.0
            for i in range(d):
                if i >= 2:
                    p[i] = 0.5 * (lo[k, i] + hi[k, i])
                ext += (0.5 * (hi[k, i] - lo[k, i])) ** 2
            ext = math.sqrt(ext)
        r = 0.0
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += rot[j, i] * (p[j] - origin[j])
            b[i] = acc
            r += acc * acc
        r = math.sqrt(r)
        if r < 1.0 or r > 0.95 * r_max:
            continue
        az = math.atan2(b[1], b[0])
        if abs(az) > half_h - 2.0 * az_step:
            continue
        ie = 0
        if d == 3 and n_el > 1:
            el = math.atan2(-b[2], math.hypot(b[0], b[1]))
            if abs(el) > half_v - el_step:
                continue
            ie = int(round((el + half_v) / el_step))
        ia = int(round((az + half_h) / az_step))
        if beam_min[ie * n_az + ia] < r - ext - 1.0:
            continue  # hidden behind something nearer
        out[k] = True
    return out
