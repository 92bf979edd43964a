"""Superquadric geometry: the envelope function, its gradient, rotations (SPEC 1.1).

A superquadric with semi-axes ``s`` and exponents ``e`` is, in its own frame,

    Gamma(X) = sum_i |X_i / s_i|^(2 e_i)

(less than 1 inside, 1 on the surface). Points carry their coordinate on the last axis, of
length 3 (or 2 in planar mode), and every function broadcasts over leading axes.

The scalar kernels (``_spow``, ``gamma_grad_local``) are numba functions shared by the flow
field, the distance computation and the planners.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .errors import ObstacleError

FloatArray = NDArray[np.float64]

__all__ = [
    "FloatArray",
    "rotation_matrix",
    "rotation_matrix_2d",
    "gamma_local",
    "gradient_local",
    "distance_local_one",
    "surface_distance",
    "grown_semi_axes",
    "bounding_radius",
]


def rotation_matrix(yaw: float, pitch: float, roll: float) -> FloatArray:
    """Rotation from a body frame to the world (NED) frame, z-y-x (yaw, pitch, roll).

    Parameters
    ----------
    yaw, pitch, roll : float
        Angles in radians (SNAME convention: yaw about down, pitch about east, roll about north).

    Returns
    -------
    ndarray, shape (3, 3)
        ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``; ``world = R @ body``.

    Examples
    --------
    >>> R = rotation_matrix(np.pi / 2, 0.0, 0.0)
    >>> np.round(R @ [1.0, 0.0, 0.0], 12).tolist()
    [0.0, 1.0, 0.0]
    """
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def rotation_matrix_2d(yaw: float) -> FloatArray:
    """Planar rotation by ``yaw`` (radians), from the obstacle frame to the world frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


@njit(cache=True)
def _ipow(x: float, n: int) -> float:  # pragma: no cover - compiled
    """``x**n`` for a non-negative integer ``n`` by repeated squaring."""
    r = 1.0
    b = x
    while n > 0:
        if n & 1:
            r *= b
        b *= b
        n >>= 1
    return r


@njit(cache=True)
def _apow(x: float, p: float) -> float:  # pragma: no cover - compiled
    """``|x|**p`` for ``p >= 0``; integer ``p`` by multiplication (several times faster)."""
    ax = abs(x)
    ip = int(p)
    if ip == p and ip <= 64:
        return _ipow(ax, ip)
    if ax == 0.0:
        return 0.0 if p > 0.0 else 1.0
    return math.exp(p * math.log(ax))


@njit(cache=True)
def _spow(x: float, p: float) -> float:  # pragma: no cover - compiled
    """Signed power ``sign(x) |x|**p``."""
    if x == 0.0:
        return 0.0
    v = _apow(x, p)
    return v if x > 0.0 else -v


@njit(cache=True)
def gamma_grad_local(
    x: FloatArray, axes: FloatArray, exps: FloatArray, grad: FloatArray
) -> float:  # pragma: no cover - compiled
    """Gamma at ``x`` (obstacle frame) and, into ``grad``, its gradient in the same frame."""
    g = 0.0
    for i in range(x.shape[0]):
        ui = x[i] / axes[i]
        e2 = 2.0 * exps[i]
        # |u|^(2e) and d/dx = 2e sign(u)|u|^(2e-1) / s
        p1 = _spow(ui, e2 - 1.0)
        g += p1 * ui
        grad[i] = e2 * p1 / axes[i]
    return g


def _as_points(points: object, dim: int) -> FloatArray:
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != dim:
        from .errors import FlowError

        raise FlowError(f"points: last axis must have length {dim}, got shape {arr.shape}")
    return arr


def gamma_local(x: FloatArray, axes: FloatArray, exps: FloatArray) -> FloatArray:
    """Gamma for points ``x`` already in the obstacle frame; ``x``: (..., D) -> (...)."""
    x = np.asarray(x, dtype=np.float64)
    return np.sum(np.abs(x / axes) ** (2.0 * np.asarray(exps)), axis=-1)


def gradient_local(x: FloatArray, axes: FloatArray, exps: FloatArray) -> FloatArray:
    """Gradient of Gamma in the obstacle frame; ``x``: (..., D) -> (..., D)."""
    x = np.asarray(x, dtype=np.float64)
    e2 = 2.0 * np.asarray(exps, dtype=np.float64)
    u = x / axes
    return e2 * np.sign(u) * np.abs(u) ** (e2 - 1.0) / axes


# -- true Euclidean distance to the surface ------------------------------------------------
#
# Work in normalised coordinates u_i = |x_i| / s_i of the first orthant (the envelope is
# symmetric in every coordinate plane, so the closest point lies in the orthant of the query
# point). A point y of the surface is a stationary point of |y - p| iff, for some lambda,
#
#     u_i - m_i u_i^k_i = P_i,    m_i = 2 e_i lambda / s_i^2,   k_i = 2 e_i - 1,
#
# in every coordinate (y - p = lambda grad F(y)); lambda < 0 outside, > 0 inside. Every
# coordinate is a one-dimensional root of a monotone (or, inside, unimodal) function, and
# G(lambda) = sum u_i^(k_i + 1) is increasing along the branch through lambda = 0, so
#
# * outside: the projection onto the convex envelope is the unique root of G(lambda) = 1 with
#   lambda < 0 (a convex problem: no local minima, however far or elongated);
# * inside: every local minimum of the distance either lies on that same branch (lambda > 0,
#   every coordinate on its rising part 1 - m k u^(k-1) > 0; G is still increasing: one root)
#   or has exactly one coordinate j on its falling part (two would violate the second-order
#   condition). Those are the branches F_j, parametrised by u_j, with lambda explicit; their
#   minima are the upward crossings of G = 1, found by a scan and refined. The least of all
#   candidates (and of the axis-parallel hits, which are surface points) is the distance.

_UCAP = 4.0  # inside: a coordinate beyond 4 semi-axes is simply "outside" (G > 1)
_PZERO = 1e-9  # inside: |x_i| / s_i below this is taken as 0 when e_i = 1 (moves x by < 1e-9 s_i)
_NSCAN = 24  # samples of each branch F_j


@njit(cache=True, error_model="numpy")
def _u_root(P: float, m: float, k: float) -> float:  # pragma: no cover - compiled
    """Root ``u >= 0`` of ``u - m u**k = P`` for ``P >= 0``.

    For ``m <= 0`` the unique root (in ``[0, P]``); for ``m > 0`` the root on the rising
    branch (``u >= P``). Returns -1.0 when ``m > 0`` and no rising root exists, and ``inf``
    when the rising root exceeds ``_UCAP``.
    """
    if k == 0.0:  # e = 1/2: soft threshold
        u = P + m
        if u <= 0.0:
            return 0.0
        return math.inf if u > _UCAP else u
    if k == 1.0:  # e = 1: linear
        if P == 0.0:  # (at m = 1 any u is a root; 0 is the one on the branch)
            return 0.0 if m <= 1.0 else -1.0
        if m >= 1.0:
            return -1.0
        u = P / (1.0 - m)
        return math.inf if u > _UCAP else u
    if m == 0.0:
        return P
    if k > 1.0:
        if P == 0.0:
            return 0.0
        if m < 0.0:
            a = -m
            u = P
            t = math.exp(math.log(P / a) / k)
            if t < u:
                u = t
            for _ in range(80):
                uk1 = _apow(u, k - 1.0)
                phi = u + a * uk1 * u - P
                if phi <= 0.0:
                    break
                du = phi / (1.0 + a * k * uk1)
                u -= du
                if du <= 1e-16 * u:
                    break
            return u
        # m > 0: rising branch up to the merge point uh (where 1 - m k u^(k-1) = 0)
        uh = P * k / (k - 1.0)
        mstar = math.exp(-math.log(k) - (k - 1.0) * math.log(uh))
        if m > mstar:
            return -1.0
        if m >= mstar * (1.0 - 1e-12):
            return math.inf if uh > _UCAP else uh
        u = P
        for _ in range(200):
            uk1 = _apow(u, k - 1.0)
            h = u - m * uk1 * u - P
            if h >= 0.0:
                break
            du = -h / (1.0 - m * k * uk1)
            u += du
            if u > _UCAP:
                return math.inf
            if du <= 1e-16 * u:
                break
        return u
    # 0 < k < 1  (1/2 < e < 1)
    if m < 0.0:
        if P == 0.0:
            return 0.0
        a = -m
        ik = 1.0 / k
        w = math.exp(k * math.log(P))
        t = P / a
        if t < w:
            w = t
        if w == 0.0:
            return 0.0
        for _ in range(80):
            wi = _apow(w, ik)
            psi = wi + a * w - P
            if psi <= 0.0:
                break
            dw = psi / (ik * wi / w + a)
            w -= dw
            if dw <= 1e-16 * w:
                break
        return _apow(w, ik)
    # m > 0: h(u) = u - m u^k - P is convex; Newton from an upper bound
    u = 2.0 * P
    t = math.exp(math.log(2.0 * m) / (1.0 - k)) if m < 1e300 else math.inf
    if t > u:
        u = t
    if u > _UCAP:
        u = _UCAP
        if u - m * _apow(u, k) - P < 0.0:
            return math.inf
    for _ in range(80):
        uk1 = _apow(u, k - 1.0)
        h = u - m * uk1 * u - P
        if h <= 0.0:
            break
        du = h / (1.0 - m * k * uk1)
        u -= du
        if du <= 1e-16 * u:
            break
    return u


@njit(cache=True, error_model="numpy")
def _branch(
    P: FloatArray, s: FloatArray, k: FloatArray, lam: float, skip: int, u: FloatArray
) -> tuple[float, float]:  # pragma: no cover - compiled
    """``G(lambda)`` and ``dG/dlambda`` on the main branch; the roots go into ``u``.

    Coordinate ``skip`` (or -1 for none) is left out of both sums and of ``u``. Returns
    ``(-1, 0)`` when a coordinate has no root on the branch.
    """
    g = 0.0
    dg = 0.0
    for i in range(P.shape[0]):
        if i == skip:
            continue
        c = (k[i] + 1.0) / (s[i] * s[i])
        m = c * lam
        ui = _u_root(P[i], m, k[i])
        u[i] = ui
        if ui < 0.0:
            return -1.0, 0.0
        if ui == 0.0:
            continue
        if ui == math.inf:
            g = math.inf
            continue
        uk = _apow(ui, k[i])
        g += uk * ui
        den = ui - m * k[i] * uk
        if den > 0.0:
            dg += c * (k[i] + 1.0) * uk * uk * ui / den
    return g, dg


@njit(cache=True, error_model="numpy")
def _gap(P: FloatArray, s: FloatArray, u: FloatArray) -> float:  # pragma: no cover - compiled
    acc = 0.0
    for i in range(P.shape[0]):
        t = s[i] * (u[i] - P[i])
        acc += t * t
    return math.sqrt(acc)


@njit(cache=True, error_model="numpy")
def _snap_gap(
    P: FloatArray, s: FloatArray, k: FloatArray, u: FloatArray
) -> float:  # pragma: no cover - compiled
    """Distance from ``P`` to ``u`` after moving ``u`` exactly onto the surface.

    The coordinate with the largest gradient component is recomputed from the others, so an
    approximately stationary point becomes a surface point whose distance is exact to second
    order (a first-order error along the normal is removed).
    """
    n = P.shape[0]
    c = 0
    gmax = -1.0
    for i in range(n):
        gi = (k[i] + 1.0) * _apow(u[i], k[i]) if u[i] > 0.0 else 0.0
        if gi > gmax:
            gmax = gi
            c = i
    rest = 0.0
    for i in range(n):
        if i != c:
            rest += _apow(u[i], k[i] + 1.0)
    if rest < 1.0:
        u[c] = math.exp(math.log(1.0 - rest) / (k[c] + 1.0))
    return _gap(P, s, u)


@njit(cache=True, error_model="numpy")
def _dist_outside(P: FloatArray, s: FloatArray, k: FloatArray) -> float:  # pragma: no cover
    """Distance from an outside point to the envelope (projection onto a convex set)."""
    n = P.shape[0]
    u = np.empty(n)
    # initial guess: near the surface, first order (G ~ F - mu |grad F|^2); farther, the surface
    # point y on the ray to P and mu = |p - y| / |grad F(y)|
    f = 0.0
    gn = 0.0
    for i in range(n):
        if P[i] > 0.0:
            pk = _apow(P[i], k[i])
            f += pk * P[i]
            gn += ((k[i] + 1.0) / s[i] * pk) ** 2
    if f < 1.5:
        mu = (f - 1.0) / gn
    else:
        lmax = -math.inf
        for i in range(n):
            if P[i] > 0.0:
                lmax = max(lmax, math.log(P[i]))
        sr = -lmax  # log of the ray parameter; an upper bound of the root
        for _ in range(6):
            amax = -math.inf
            for i in range(n):
                if P[i] > 0.0:
                    amax = max(amax, (k[i] + 1.0) * (sr + math.log(P[i])))
            ssum = 0.0
            dsum = 0.0
            for i in range(n):
                if P[i] > 0.0:
                    w = math.exp((k[i] + 1.0) * (sr + math.log(P[i])) - amax)
                    ssum += w
                    dsum += (k[i] + 1.0) * w
            phi = amax + math.log(ssum)
            if phi <= 1e-3:
                break
            sr -= phi * ssum / dsum
        t = min(math.exp(sr), 1.0)
        d0 = 0.0
        gn = 0.0
        for i in range(n):
            d0 += (s[i] * P[i] * (1.0 - t)) ** 2
            if P[i] > 0.0:
                gn += ((k[i] + 1.0) / s[i] * _apow(t * P[i], k[i])) ** 2
        mu = math.sqrt(d0 / gn)
    if not (0.0 < mu < math.inf):
        mu = 1.0
    # safeguarded Newton on log G(mu) = 0 in log mu (G decreasing in mu)
    nu = math.log(mu)
    stride = 2.0
    dx = math.inf
    dxold = math.inf
    lo = -math.inf
    hi = math.inf
    for _ in range(200):
        mu = math.exp(nu)
        g, dg = _branch(P, s, k, -mu, -1, u)
        if g == 1.0:
            break
        if g > 1.0:
            lo = nu
        else:
            hi = nu
        new = math.nan
        if 0.0 < g < math.inf and dg > 0.0:
            lg = math.log(g)
            if abs(lg) < 1e-14:
                break
            step = lg * g / (mu * dg)
            new = nu + max(-40.0, min(40.0, step))
        # bisect when Newton leaves the bracket or its step is not half the one before last
        if not (lo < new < hi) or abs(new - nu) > 0.5 * dxold:
            if lo > -math.inf and hi < math.inf:
                new = 0.5 * (lo + hi)
            elif hi < math.inf:
                new = nu - stride
                stride *= 2.0
            else:
                new = nu + stride
                stride *= 2.0
        if hi - lo <= 1e-15 * (1.0 + abs(nu)):
            break
        dxold = dx
        dx = abs(new - nu)
        nu = new
    if not (g < math.inf):
        _branch(P, s, k, -math.exp(hi), -1, u)
    return _snap_gap(P, s, k, u)


@njit(cache=True, error_model="numpy")
def _lam_end(P: float, s: float, k: float) -> float:  # pragma: no cover - compiled
    """The largest ``lambda > 0`` for which coordinate ``i`` has a rising root."""
    if k == 1.0:
        return 0.5 * s * s
    if k > 1.0 and P > 0.0:
        uh = P * k / (k - 1.0)
        mstar = math.exp(-math.log(k) - (k - 1.0) * math.log(uh))
        return mstar * s * s / (k + 1.0)
    return math.inf


@njit(cache=True, error_model="numpy")
def _lam_of_v(c: float, v: float, P: float, k: float) -> float:  # pragma: no cover - compiled
    """``lambda`` on the branch F_j at ``u_j = v``: ``c (v - P) / v**k`` (inf when it overflows)."""
    den = _apow(v, k)
    if den == 0.0:
        return math.inf
    return c * (v - P) / den


@njit(cache=True, error_model="numpy")
def _dist_inside(P: FloatArray, s: FloatArray, k: FloatArray) -> float:  # pragma: no cover
    """Distance from an inside point to the surface (least of all local minima)."""
    n = P.shape[0]
    u = np.empty(n)
    lend = np.empty(n)
    for i in range(n):
        if k[i] == 1.0 and P[i] < _PZERO:
            P[i] = 0.0
    # upper bound: the hits of the axis-parallel lines through the point
    best = math.inf
    for j in range(n):
        so = 0.0
        for i in range(n):
            if i != j:
                so += _apow(P[i], k[i] + 1.0)
        if so < 1.0:
            v = math.exp(math.log(1.0 - so) / (k[j] + 1.0))
            best = min(best, s[j] * (v - P[j]))
    # the main branch, lambda in (0, lam_end)
    lam_end = math.inf
    for i in range(n):
        lend[i] = _lam_end(P[i], s[i], k[i])
        lam_end = min(lam_end, lend[i])
    hi = math.nan
    if lam_end < math.inf:
        hi = lam_end * (1.0 - 1e-12)
        g, _ = _branch(P, s, k, hi, -1, u)
        if not g >= 1.0:
            hi = math.nan
    else:
        smin = s[0]
        for i in range(n):
            smin = min(smin, s[i])
        lam = best * smin
        for _ in range(200):
            g, _ = _branch(P, s, k, lam, -1, u)
            if g >= 1.0:
                hi = lam
                break
            lam *= 4.0
    if hi == hi:  # a root exists: safeguarded Newton on G^(-1/2) - 1 from lambda = 0
        lo = 0.0
        lam = 0.0
        gl = -1.0
        dx = math.inf
        dxold = math.inf
        for _ in range(300):
            g, dg = _branch(P, s, k, lam, -1, u)
            if g < 0.0 or g >= 1.0:
                hi = lam
            else:
                lo = lam
                gl = g
            if abs(g - 1.0) < 1e-13:
                break
            new = math.nan
            if 0.0 < g < math.inf and dg > 0.0:
                new = lam + 2.0 * (1.0 - 1.0 / math.sqrt(g)) * g / dg
            if not (lo < new < hi) or abs(new - lam) > 0.5 * dxold:
                if hi > 1e3 * lo:  # geometric bisection over a wide bracket
                    new = math.sqrt(max(lo, 1e-300) * hi)
                else:
                    new = 0.5 * (lo + hi)
            if hi - lo <= 4e-16 * hi:
                break
            dxold = dx
            dx = abs(new - lam)
            lam = new
        if not (0.0 <= g < math.inf):
            if gl >= 0.0:
                _branch(P, s, k, lo, -1, u)
            else:
                lam = math.nan
        if lam == lam:
            best = min(best, _snap_gap(P, s, k, u))
    # e_i = 1 with x_i = 0: the branch turns into coordinate i at m_i = 1 (lambda = s_i^2/2)
    for i in range(n):
        if k[i] != 1.0 or P[i] != 0.0:
            continue
        lam = 0.5 * s[i] * s[i]
        ok = True
        for q in range(n):
            if q != i and lend[q] < lam:
                ok = False
        if not ok:
            continue
        g, _ = _branch(P, s, k, lam, i, u)
        if 0.0 <= g < 1.0:
            u[i] = math.sqrt(1.0 - g)
            best = min(best, _snap_gap(P, s, k, u))
    # the branches with one coordinate j on its falling part
    vs = np.empty(_NSCAN)
    gs = np.empty(_NSCAN)
    for j in range(n):
        kj = k[j]
        if kj <= 1.0:
            continue
        so = 0.0
        lam_oth = math.inf
        for i in range(n):
            if i != j:
                so += _apow(P[i], k[i] + 1.0)
                lam_oth = min(lam_oth, lend[i])
        vmax = math.exp(math.log(1.0 - so) / (kj + 1.0))
        vhi = min(vmax, P[j] + best / s[j])
        vlo = P[j] * kj / (kj - 1.0)
        if vlo >= vhi:
            continue
        cj = s[j] * s[j] / (kj + 1.0)
        if lam_oth < math.inf:
            if _lam_of_v(cj, vhi, P[j], kj) > lam_oth:
                continue
            if _lam_of_v(cj, vlo, P[j], kj) > lam_oth:
                a = vlo
                b = vhi
                for _ in range(100):
                    c = 0.5 * (a + b)
                    if c <= a or c >= b:
                        break
                    if _lam_of_v(cj, c, P[j], kj) > lam_oth:
                        a = c
                    else:
                        b = c
                vlo = b
        for q in range(_NSCAN):
            v = vlo + (vhi - vlo) * q / (_NSCAN - 1)
            vs[q] = v
            lam = _lam_of_v(cj, v, P[j], kj)
            g, _ = _branch(P, s, k, lam, j, u)
            gs[q] = g + _apow(v, kj + 1.0) if g >= 0.0 else math.nan
        for q in range(_NSCAN - 1):
            if not (gs[q] < 1.0 and gs[q + 1] >= 1.0):
                continue
            a = vs[q]
            b = vs[q + 1]
            fa = gs[q] - 1.0
            fb = gs[q + 1] - 1.0 if gs[q + 1] < math.inf else 1.0
            side = 0
            v = b
            for _ in range(100):  # Illinois regula falsi
                v = (a * fb - b * fa) / (fb - fa)
                if not (a < v < b):
                    v = 0.5 * (a + b)
                lam = _lam_of_v(cj, v, P[j], kj)
                g, _ = _branch(P, s, k, lam, j, u)
                f = g + _apow(v, kj + 1.0) - 1.0 if g >= 0.0 else 1.0
                if f > 1.0:
                    f = 1.0
                if abs(f) < 1e-13 or b - a <= 4e-16 * b:
                    break
                if f < 0.0:
                    a = v
                    fa = f
                    if side == -1:
                        fb *= 0.5
                    side = -1
                else:
                    b = v
                    fb = f
                    if side == 1:
                        fa *= 0.5
                    side = 1
            lam = _lam_of_v(cj, v, P[j], kj)
            g, _ = _branch(P, s, k, lam, j, u)
            if 0.0 <= g < math.inf:
                u[j] = v
                best = min(best, _snap_gap(P, s, k, u))
    return best


@njit(cache=True, error_model="numpy")
def distance_local_one(
    x: FloatArray, axes: FloatArray, exps: FloatArray
) -> float:  # pragma: no cover - compiled
    """Signed Euclidean distance from one obstacle-frame point ``x`` (D,) to the surface.

    Positive outside, negative inside, zero on the surface. A numba function, callable from
    other numba code; see :func:`surface_distance` for the method.
    """
    n = x.shape[0]
    same = True
    for i in range(n):
        if exps[i] != 1.0 or axes[i] != axes[0]:
            same = False
    if same:  # sphere / circle
        acc = 0.0
        for i in range(n):
            acc += x[i] * x[i]
        return math.sqrt(acc) - axes[0]
    P = np.empty(n)
    s = np.empty(n)
    k = np.empty(n)
    f = 0.0
    for i in range(n):
        P[i] = abs(x[i]) / axes[i]
        s[i] = axes[i]
        k[i] = 2.0 * exps[i] - 1.0
        f += _apow(P[i], 2.0 * exps[i])
    if f == 1.0:
        return 0.0
    if f > 1.0:
        return _dist_outside(P, s, k)
    return -_dist_inside(P, s, k)


@njit(cache=True, error_model="numpy")
def _distance_many(
    x: FloatArray, axes: FloatArray, exps: FloatArray, out: FloatArray
) -> int:  # pragma: no cover - compiled
    """``out[i] = distance_local_one(x[i])``; returns the number of points not finite."""
    bad = 0
    for i in range(x.shape[0]):
        ok = True
        for c in range(x.shape[1]):
            if not math.isfinite(x[i, c]):
                ok = False
        if ok:
            out[i] = distance_local_one(x[i], axes, exps)
        else:
            out[i] = math.nan
            bad += 1
    return bad


@njit(cache=True)
def _shape_code(a: FloatArray, e: FloatArray) -> int:  # pragma: no cover - compiled
    """0, or 1 for bad semi-axes, 2 for bad exponents."""
    for i in range(a.shape[0]):
        if not (math.isfinite(a[i]) and a[i] > 0.0):
            return 1
    for i in range(e.shape[0]):
        if not (0.5 <= e[i] <= 32.0):
            return 2
    return 0


def _shape(axes: object, exps: object, dim: int | None = None) -> tuple[FloatArray, FloatArray]:
    """Validated contiguous float arrays of semi-axes and exponents."""
    a = np.ascontiguousarray(axes, dtype=np.float64).reshape(-1)
    e = np.ascontiguousarray(exps, dtype=np.float64).reshape(-1)
    if a.shape[0] not in (2, 3) or (dim is not None and a.shape[0] != dim):
        want = "2 or 3" if dim is None else str(dim)
        raise ObstacleError(f"semi_axes: must have {want} components, got {a.shape[0]}")
    if e.shape[0] != a.shape[0]:
        raise ObstacleError(
            f"exponents: must have {a.shape[0]} components like semi_axes, got {e.shape[0]}"
        )
    code = _shape_code(a, e)
    if code == 1:
        raise ObstacleError(f"semi_axes: must be finite and > 0, got {a.tolist()}")
    if code == 2:
        raise ObstacleError(f"exponents: must be in [0.5, 32], got {e.tolist()}")
    return a, e


def surface_distance(x: object, axes: object, exps: object) -> FloatArray:
    """Signed Euclidean distance from obstacle-frame points to the superquadric surface.

    The surface is ``sum_i |x_i / s_i|^(2 e_i) = 1``. The distance is the true Euclidean one
    (not a function of Gamma): exact up to rounding for every convex envelope
    (``0.5 <= e_i <= 32``), however elongated, near or far.

    Parameters
    ----------
    x : array_like, shape (..., D)
        Points in the obstacle frame (centre at the origin, axes along the semi-axes), D = 2
        or 3.
    axes : array_like, shape (D,)
        Semi-axes ``s > 0``.
    exps : array_like, shape (D,)
        Exponents ``e`` in ``[0.5, 32]``.

    Returns
    -------
    ndarray, shape (...)
        Distance in the units of ``x``: positive outside, negative inside, 0 on the surface.

    Raises
    ------
    ObstacleError
        For bad semi-axes or exponents, a last axis of the wrong length or points that are
        not finite.

    Notes
    -----
    In the orthant of the point and normalised coordinates ``u_i = |y_i| / s_i``, a surface
    point ``y`` is stationary for ``|y - p|`` iff ``u_i - m_i u_i^(2 e_i - 1) = |p_i| / s_i``
    with ``m_i = 2 e_i lambda / s_i^2`` for one ``lambda``, a one-dimensional monotone root
    in each coordinate. Outside, the closest point is the projection onto a convex set: the
    unique root of ``sum u_i^(2 e_i) = 1`` in ``lambda < 0``. Inside, every local minimum
    lies on the branch through ``lambda = 0`` (one root) or has exactly one coordinate past
    its turning point (the second-order condition excludes two); those branches are scanned
    and their crossings refined, and the least candidate wins.

    Examples
    --------
    >>> float(surface_distance([0.0, 0.0, 13.0], [20.0, 3.0, 3.0], [1.0, 1.0, 1.0]))
    10.0
    >>> np.round(surface_distance([[0.0, 0.0], [5.0, 0.0]], [2.0, 1.0], [4.0, 4.0]), 9).tolist()
    [-1.0, 3.0]
    """
    a, e = _shape(axes, exps)
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != a.shape[0]:
        raise ObstacleError(
            f"points: last axis must have length {a.shape[0]}, got shape {arr.shape}"
        )
    flat = np.ascontiguousarray(arr.reshape(-1, a.shape[0]))
    out = np.empty(flat.shape[0])
    if _distance_many(flat, a, e, out):
        raise ObstacleError("points: must be finite, got a NaN or an infinity")
    return out.reshape(arr.shape[:-1])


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
    # here every w_i >= beta; Newton from the left on a convex decreasing function keeps
    # sum w >= beta, and the allocation is then the best one for the budget sum w >= beta
    for _ in range(200):
        f = 0.0
        df = 0.0
        for i in range(n):
            if e[i] > 1.0:
                a = e[i] / (1.0 - e[i])
                wv = math.exp(a * (L + math.log(e[i] / (s[i] * s[i]))))
                f += wv
                df += a * wv
        g = math.log(f) - lb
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


_GROW_BUDGET = 2000  # cell evaluations of one growth (about 2 us each)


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
    pj, pz, kap = _patches(e)
    base = a + d
    tol = max(1e-3 * d, min(1e-2 * d, 1e-3))  # 0.1 % of d, or up to 1 mm when d is small
    upper, _, _ = _grow_margin(pj, pz, a, e, kap, d, base, 8, tol, _GROW_BUDGET)
    return base + upper
