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

FloatArray = NDArray[np.float64]

__all__ = [
    "FloatArray",
    "rotation_matrix",
    "rotation_matrix_2d",
    "gamma_local",
    "gradient_local",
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _apow(x: float, p: float) -> float:  # pragma: no cover - compiled
    """``|x|**p`` for ``p >= 0``; integer ``p`` by multiplication (several times faster)."""
    ax = abs(x)
    ip = int(p)
    if ip == p and ip <= 64:
        return _ipow(ax, ip)
    if ax == 0.0:
        return 0.0 if p > 0.0 else 1.0
    return math.exp(p * math.log(ax))


@njit(cache=True, inline="always")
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


# -- placeholders, replaced by the accurate implementations (distance, growth, bounds) --------


def bounding_radius(axes: FloatArray, exps: FloatArray) -> float:
    """Radius of the least sphere about the centre that contains the envelope."""
    axes = np.asarray(axes, dtype=np.float64)
    if np.all(np.asarray(exps) == 1.0):
        return float(np.max(axes))
    return float(np.linalg.norm(axes))


def grown_semi_axes(axes: FloatArray, exps: FloatArray, distance: float) -> FloatArray:
    """Semi-axes of an envelope with the same exponents that contains the grown obstacle."""
    return np.asarray(axes, dtype=np.float64) + distance * math.sqrt(3.0)


def surface_distance(x: FloatArray, axes: FloatArray, exps: FloatArray) -> FloatArray:
    """Signed distance from obstacle-frame points (..., D) to the surface (negative inside)."""
    raise NotImplementedError
