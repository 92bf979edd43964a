"""Two Kalman filters per tracked object: constant velocity, and at rest.

The constant-velocity model (state ``[p, v]``, white acceleration of power spectral density
``q``, m^2/s^3):

    F = [[I, dt I], [0, I]]      Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]

The model at rest (state ``p``) lets the position drift as a random walk of density ``q_s``
(m^2/s): what a seen part of a large object does as more of it comes into view. Both take the
same position measurement ``z = p + w``, ``w ~ N(0, R)``; the log-likelihoods of each
measurement under the two models say which one explains the object (see
:mod:`~fluidnav.sensing.tracks`).

The filters of every track are updated in place in stacked arrays by compiled kernels; the
functions :func:`cv_predict` and :func:`cv_update` do the same for one state, for tests and
for users.

Examples
--------
>>> x, P = np.array([0.0, 0.0, 1.0, 0.0]), np.eye(4)
>>> x, P = cv_predict(x, P, 1.0, 0.0)
>>> x.tolist()
[1.0, 0.0, 1.0, 0.0]
>>> x, P, nis = cv_update(x, P, np.array([1.0, 0.0]), 0.01 * np.eye(2))
>>> round(float(nis), 6)
0.0
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray

__all__ = ["cv_predict", "cv_update"]


@njit(cache=True, nogil=True)
def _inv_small(S: FloatArray, out: FloatArray) -> float:  # pragma: no cover - compiled
    """Inverse of a symmetric 2x2 or 3x3 matrix into ``out``; returns the determinant."""
    if S.shape[0] == 2:
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        out[0, 0] = S[1, 1] / det
        out[1, 1] = S[0, 0] / det
        out[0, 1] = -S[0, 1] / det
        out[1, 0] = -S[1, 0] / det
        return det
    a, b, c = S[0, 0], S[0, 1], S[0, 2]
    e, f, i = S[1, 1], S[1, 2], S[2, 2]
    c00 = e * i - f * f
    c01 = c * f - b * i
    c02 = b * f - c * e
    det = a * c00 + b * c01 + c * c02
    out[0, 0] = c00 / det
    out[0, 1] = out[1, 0] = c01 / det
    out[0, 2] = out[2, 0] = c02 / det
    out[1, 1] = (a * i - c * c) / det
    out[1, 2] = out[2, 1] = (b * c - a * f) / det
    out[2, 2] = (a * e - b * b) / det
    return det


@njit(cache=True, nogil=True)
def predict_cv(x: FloatArray, P: FloatArray, dt: float, q: float,
               d: int) -> None:  # pragma: no cover - compiled
    """Constant-velocity prediction of ``x`` (2d,) and ``P`` (2d, 2d) over ``dt``, in place."""
    if dt <= 0.0:
        return
    for i in range(d):
        x[i] += dt * x[d + i]
    n = 2 * d
    # P <- F P F^T: rows then columns of the position block take dt times the velocity ones
    for r in range(n):
        for i in range(d):
            P[r, i] += dt * P[r, d + i]
    for c in range(n):
        for i in range(d):
            P[i, c] += dt * P[d + i, c]
    q3, q2, q1 = q * dt**3 / 3.0, q * dt**2 / 2.0, q * dt
    for i in range(d):
        P[i, i] += q3
        P[i, d + i] += q2
        P[d + i, i] += q2
        P[d + i, d + i] += q1


@njit(cache=True, nogil=True)
def update_cv(x: FloatArray, P: FloatArray, z: FloatArray, R: FloatArray,
              d: int) -> tuple[float, float]:  # pragma: no cover - compiled
    """Kalman update of the constant-velocity state with a position ``z``, in place.

    Returns the normalised innovation squared and the log-likelihood of ``z``.
    """
    n = 2 * d
    S = np.empty((d, d))
    Si = np.empty((d, d))
    y = np.empty(d)
    for i in range(d):
        y[i] = z[i] - x[i]
        for j in range(d):
            S[i, j] = P[i, j] + R[i, j]
    det = _inv_small(S, Si)
    K = np.zeros((n, d))
    for r in range(n):
        for j in range(d):
            acc = 0.0
            for m in range(d):
                acc += P[r, m] * Si[m, j]
            K[r, j] = acc
    nis = 0.0
    for i in range(d):
        for j in range(d):
            nis += y[i] * Si[i, j] * y[j]
    for r in range(n):
        for j in range(d):
            x[r] += K[r, j] * y[j]
    # P <- P - K H P (H P: the position rows of P), then symmetrised
    HP = P[:d, :].copy()
    for r in range(n):
        for c in range(n):
            acc = 0.0
            for j in range(d):
                acc += K[r, j] * HP[j, c]
            P[r, c] -= acc
    for r in range(n):
        for c in range(r + 1, n):
            m = 0.5 * (P[r, c] + P[c, r])
            P[r, c] = m
            P[c, r] = m
    ll = -0.5 * (nis + math.log(max(det, 1e-300)) + d * math.log(2.0 * math.pi))
    return nis, ll


@njit(cache=True, nogil=True)
def update_static(x: FloatArray, P: FloatArray, z: FloatArray, R: FloatArray,
                  d: int) -> float:  # pragma: no cover - compiled
    """Kalman update of the state at rest (``x`` (d,), ``P`` (d, d)) with ``z``, in place.

    Returns the log-likelihood of ``z``.
    """
    S = np.empty((d, d))
    Si = np.empty((d, d))
    y = np.empty(d)
    for i in range(d):
        y[i] = z[i] - x[i]
        for j in range(d):
            S[i, j] = P[i, j] + R[i, j]
    det = _inv_small(S, Si)
    K = np.empty((d, d))
    for r in range(d):
        for j in range(d):
            acc = 0.0
            for m in range(d):
                acc += P[r, m] * Si[m, j]
            K[r, j] = acc
    nis = 0.0
    for i in range(d):
        for j in range(d):
            nis += y[i] * Si[i, j] * y[j]
    Pc = P.copy()
    for r in range(d):
        for j in range(d):
            x[r] += K[r, j] * y[j]
        for c in range(d):
            acc = 0.0
            for j in range(d):
                acc += K[r, j] * Pc[j, c]
            P[r, c] -= acc
    for r in range(d):
        for c in range(r + 1, d):
            m = 0.5 * (P[r, c] + P[c, r])
            P[r, c] = m
            P[c, r] = m
    return -0.5 * (nis + math.log(max(det, 1e-300)) + d * math.log(2.0 * math.pi))


@njit(cache=True, nogil=True)
def cap_velocity(P: FloatArray, d: int, cap: FloatArray) -> None:  # pragma: no cover
    """Scale the rows and columns of velocity components whose variance exceeds ``cap`` (d,)
    down to it (the covariance stays positive semi-definite): what is never observed (a
    vertical velocity the fan never measures) stays within the prior."""
    n = 2 * d
    for i in range(d, n):
        if P[i, i] > cap[i - d]:
            f = math.sqrt(cap[i - d] / P[i, i])
            for j in range(n):
                P[i, j] *= f
                P[j, i] *= f


@njit(cache=True, nogil=True)
def update_many(X: FloatArray, P: FloatArray, XS: FloatArray, PS: FloatArray,
                logodds: FloatArray, nis_avg: FloatArray, ks: np.ndarray, z: FloatArray,
                var: FloatArray, evidence: np.ndarray, d: int, bound: float,
                step: float) -> None:  # pragma: no cover - compiled
    """Update both filters of tracks ``ks`` with their position measurements ``z[k]``
    (variances ``var[k]`` per component); where ``evidence[k]``, add the log-likelihood ratio
    (constant velocity over at rest), clipped to ``+-step`` (one odd measurement must not
    decide), to ``logodds[k]``, bounded to ``+-bound``; in place.

    The measurement noise adapts: ``nis_avg[k]``, a running mean of the normalised
    innovation squared per component, scales it up by ``nis_avg / 1.5`` when it exceeds 1.5
    (the centroid of what is seen of a large object jumps more than the returns' noise says).
    """
    R = np.zeros((d, d))
    for m in range(ks.shape[0]):
        k = ks[m]
        scale = max(1.0, nis_avg[k] / 1.5)
        for i in range(d):
            R[i, i] = var[k, i] * scale
        nis, ll_cv = update_cv(X[k], P[k], z[k], R, d)
        nis_avg[k] = 0.9 * nis_avg[k] + 0.1 * min(nis * scale / d, 100.0)
        ll_s = update_static(XS[k], PS[k], z[k], R, d)
        if evidence[k]:
            lr = max(-step, min(step, ll_cv - ll_s))
            logodds[k] = max(-bound, min(bound, logodds[k] + lr))


def cv_predict(x: FloatArray, P: FloatArray, dt: float, q: float) -> tuple[FloatArray,
                                                                            FloatArray]:
    """Constant-velocity prediction (copies): state ``[p, v]`` (2D,), covariance (2D, 2D)."""
    x2 = np.array(x, dtype=np.float64)
    P2 = np.array(P, dtype=np.float64)
    predict_cv(x2, P2, float(dt), float(q), x2.shape[0] // 2)
    return x2, P2


def cv_update(x: FloatArray, P: FloatArray, z: FloatArray,
              R: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """Kalman update with a position measurement (copies); returns ``(x, P, nis)``."""
    x2 = np.array(x, dtype=np.float64)
    P2 = np.array(P, dtype=np.float64)
    nis, _ = update_cv(x2, P2, np.asarray(z, dtype=np.float64),
                       np.asarray(R, dtype=np.float64), x2.shape[0] // 2)
    return x2, P2, float(nis)
