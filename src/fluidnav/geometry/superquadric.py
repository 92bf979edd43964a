"""Superquadric geometry: the envelope function, its gradient, rotations (SPEC 1.1).

A superquadric with semi-axes ``s`` and exponents ``e`` is, in its own frame,

    Gamma(X) = sum_i |X_i / s_i|^(2 e_i)

(less than 1 inside, 1 on the surface). Points carry their coordinate on the last axis, of
length 3 (or 2 in planar mode), and every function broadcasts over leading axes.

The scalar kernels (``_apow``, ``_spow``, ``gamma_grad_local``) are numba functions shared by the
flow field, the distance computation, the envelope growth and the planners; ``_shape`` is the one
check of semi-axes and exponents that the rest of the package uses.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ..errors import FlowError, ObstacleError

FloatArray = NDArray[np.float64]

__all__ = [
    "FloatArray",
    "rotation_matrix",
    "rotation_matrix_2d",
    "gamma_grad_local",
    "gamma_pow_local",
    "grad_component",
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
    """``|x|**p`` for ``p >= 0``; integer ``p`` by repeated multiplication, not ``exp``/``log``."""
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


@njit(cache=True, inline="always")
def gamma_pow_local(
    x: FloatArray, axes: FloatArray, exps: FloatArray, pw: FloatArray
) -> float:  # pragma: no cover - compiled
    """Gamma at ``x`` (obstacle frame) and, into ``pw``, ``sign(u_i) |u_i|^(2 e_i - 1)``
    (``u = x / s``): the gradient is ``2 e_i pw_i / s_i`` (:func:`grad_component`), left to
    the caller that needs it (the flow needs it only for the weights it keeps)."""
    g = 0.0
    for i in range(x.shape[0]):
        ui = x[i] / axes[i]
        # |u|^(2e) = sign(u)|u|^(2e-1) u
        p1 = _spow(ui, 2.0 * exps[i] - 1.0)
        g += p1 * ui
        pw[i] = p1
    return g


@njit(cache=True, inline="always")
def grad_component(pw: float, axis: float, exp: float) -> float:  # pragma: no cover - compiled
    """One component of Gamma's gradient (obstacle frame) from :func:`gamma_pow_local`'s
    ``pw``: ``d/dx_i = 2 e_i sign(u_i) |u_i|^(2 e_i - 1) / s_i``."""
    return 2.0 * exp * pw / axis


@njit(cache=True)
def gamma_grad_local(
    x: FloatArray, axes: FloatArray, exps: FloatArray, grad: FloatArray
) -> float:  # pragma: no cover - compiled
    """Gamma at ``x`` (obstacle frame) and, into ``grad``, its gradient in the same frame."""
    g = gamma_pow_local(x, axes, exps, grad)
    for i in range(x.shape[0]):
        grad[i] = grad_component(grad[i], axes[i], exps[i])
    return g


def _as_points(points: object, dim: int) -> FloatArray:
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != dim:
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
