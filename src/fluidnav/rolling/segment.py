"""The envelope test of one predicted step: the least Gamma along the segment, not at its end.

A prediction step moves the vehicle 1.5 m (``U * step_s``); checked only at the step ends, a
path can pass its samples just outside an envelope and cut in between them (by up to half the
step at a box's corner). Along a straight step ``P(f) = P_j + f v``, ``f`` in ``[0, 1]``, with
the centre moving ``c(t_j + f dt)``, the obstacle-frame point ``X(f) = a + f b`` is linear in
``f``, and ``Gamma(f) = sum |X_i(f) / s_i|^(2 e_i)`` is a sum of convex functions (``2 e_i >=
1``): convex in ``f``. Its least value over the step is found, or bounded from below, from the
values and slopes at a few points (Kelley's cutting planes: a convex function lies above each
of its tangents, so above the larger of the two tangents at the ends of a bracket of its
minimiser), so the test is exact for the straight segment the prediction flies: no sampling.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..geometry.superquadric import _apow
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL

# Cutting-plane iterations at most: the least Gamma is known to SEGMENT_TOL by then, or the step
# is judged by its lower bound (which can only err towards calling a clear step a violation).
SEGMENT_ITERS = 40
SEGMENT_TOL = 1e-10


@njit(cache=True, inline="always")
def _gamma_slope(a: FloatArray, b: FloatArray, e2: FloatArray, f: float, d: int
                 ) -> tuple[float, float]:  # pragma: no cover - compiled
    """``Gamma`` and ``dGamma/df`` at ``X = a + f b`` (``a``, ``b`` already divided by ``s``)."""
    g = 0.0
    dg = 0.0
    for i in range(d):
        u = a[i] + f * b[i]
        p = _apow(u, e2[i] - 1.0)
        g += p * abs(u)
        if u > 0.0:
            dg += e2[i] * p * b[i]
        elif u < 0.0:
            dg -= e2[i] * p * b[i]
    return g, dg


@njit(cache=True)
def far_squared(obs: FloatArray, d: int) -> FloatArray:  # pragma: no cover - compiled
    """``(1.01 ||s_k||)^2`` for every row: farther from its centre, Gamma_k > 1.

    In the obstacle's frame ``||x|| > 1.01 ||s||`` puts some ``|x_i| > 1.01 s_i`` (the
    rotation keeps the length to rounding, far inside the 1 %), so the term
    ``|x_i / s_i|^(2 e_i)`` alone is above 1 (1 for ``e_i = 0``, as is each term then) and
    the check ``Gamma < 1`` cannot hold: skipping it leaves every violation as it was.
    """
    out = np.empty(obs.shape[0])
    for k in range(obs.shape[0]):
        s2 = 0.0
        for i in range(d):
            s2 += obs[k, C_AXES + i] * obs[k, C_AXES + i]
        out[k] = 1.0201 * s2
    return out


@njit(cache=True)
def segment_clear_of(
    start: FloatArray, v: FloatArray, obs: FloatArray, k: int, t: float, dt: float, d: int,
    far2: float,
) -> bool:  # pragma: no cover - compiled
    """Whether the step from ``start`` by ``v`` over ``[t, t + dt]`` stays farther than
    ``sqrt(far2)`` from row ``k``'s moving centre (with ``far2`` the row's
    :func:`far_squared`, ``Gamma > 1`` all along it)."""
    q0 = 0.0
    qw = 0.0
    ww = 0.0
    for i in range(d):
        q = start[i] - obs[k, C_CENTER + i] - obs[k, C_VEL + i] * t
        w = v[i] - obs[k, C_VEL + i] * dt
        q0 += q * q
        qw += q * w
        ww += w * w
    if ww > 0.0 and qw < 0.0:
        f = min(-qw / ww, 1.0)
        q0 += f * (2.0 * qw + f * ww)  # |q + f w|^2
    return q0 > far2


@njit(cache=True)
def segment_gamma(
    start: FloatArray, v: FloatArray, obs: FloatArray, k: int, t: float, dt: float, d: int,
    a: FloatArray, b: FloatArray, e2: FloatArray,
) -> float:  # pragma: no cover - compiled
    """The least ``Gamma`` of row ``k`` along the step from ``start`` by ``v``, the centre
    moved over ``[t, t + dt]``, or a lower bound of it when that is >= 1 (the step is clear).

    A step that starts inside the envelope (``Gamma(0) < 1``: only the first step of a vehicle
    already inside can) is judged by its end, ``Gamma(1)``: a path may leave an envelope it is
    in. ``a``, ``b`` and ``e2`` are scratch of length ``d``.
    """
    for i in range(d):
        ai = 0.0
        bi = 0.0
        for q in range(d):
            r = obs[k, C_ROT + q * d + i]
            ai += (start[q] - obs[k, C_CENTER + q] - obs[k, C_VEL + q] * t) * r
            bi += (v[q] - obs[k, C_VEL + q] * dt) * r
        s = obs[k, C_AXES + i]
        a[i] = ai / s
        b[i] = bi / s
        e2[i] = 2.0 * obs[k, C_EXPS + i]
    ghi, dhi = _gamma_slope(a, b, e2, 1.0, d)
    if dhi <= 0.0:
        return ghi  # still falling at the end: the convex Gamma fell all along (or starts inside)
    glo, dlo = _gamma_slope(a, b, e2, 0.0, d)
    if glo < 1.0:
        return ghi
    best = min(glo, ghi)
    lo = 0.0
    hi = 1.0
    for it in range(SEGMENT_ITERS + 1):
        if dlo >= 0.0 or dhi <= 0.0:
            return best  # the least is at an end of the bracket, evaluated: exact
        # the tangents at lo and hi meet at fx; the convex Gamma is above both there
        fx = (ghi - glo + dlo * lo - dhi * hi) / (dlo - dhi)
        lower = glo + dlo * (fx - lo)
        if lower >= 1.0:
            return lower  # clear all along
        if best - lower <= SEGMENT_TOL or it == SEGMENT_ITERS:
            return lower if best >= 1.0 else best  # undecided: the bound, which errs safe
        span = hi - lo
        fm = min(max(fx, lo + 1e-3 * span), hi - 1e-3 * span)
        gm, dm = _gamma_slope(a, b, e2, fm, d)
        best = min(best, gm)
        if dm < 0.0:
            lo, glo, dlo = fm, gm, dm
        else:
            hi, ghi, dhi = fm, gm, dm
    return best
