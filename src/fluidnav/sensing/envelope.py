"""Envelopes fitted to what has been seen of an object, and grown for planning.

Two shapes, each containing every return the object gave:

- a **box** in a frame of the object's own (turned by the yaw of its first view's principal
  axis), the union of the boxes of every return ever seen of it, in the world frame: an object
  at rest. The envelope is the superquadric of exponent :data:`BOX_EXPONENT` through the
  box's corners (semi-axes ``3^(1/(2e))`` times the half-extents in 3-D, ``2^(1/(2e))`` in
  2-D, as :func:`~fluidnav.obstacles.cuboid` builds), which contains the box;
- a **sphere** about the estimated centre of a moving object, of the largest distance from it
  of any return seen since it was found to move.

For planning, each is grown by a distance ``g`` (the vehicle's radius, the safety margin and
the margin of the estimate's uncertainty): the box's half-extents by ``g`` before the
superquadric is taken (the grown box contains every point within ``g`` of the box), the sphere's
radius by ``g``.

Examples
--------
>>> pts = np.array([[10.0, -1.0, 5.0], [11.0, 1.0, 5.5], [10.5, 0.0, 6.0]])
>>> lo, hi = box_of(pts, 0.0)
>>> lo.tolist(), hi.tolist()
([10.0, -1.0, 5.0], [11.0, 1.0, 6.0])
>>> row = box_row(lo, hi, 0.0, 0.0, 3)
>>> from fluidnav.obstacles import ObstacleSet
>>> bool(np.all(ObstacleSet(row[None, :], 3).gamma(pts) <= 1.0 + 1e-12))
True
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, NCOL

__all__ = ["BOX_EXPONENT", "MIN_HALF_M", "box_of", "box_row", "sphere_row", "principal_yaw",
           "report_rows"]

BOX_EXPONENT = 6.0
"""Exponent of a box envelope: its semi-axes are ``3^(1/12) = 1.096`` times the box's
half-extents in 3-D."""

MIN_HALF_M = 0.25
"""Least half-extent of a fitted box, m (a face seen square-on has no depth)."""


@njit(cache=True, nogil=True)
def _rotate_into(p: FloatArray, c: float, s: float, out: FloatArray) -> None:  # pragma: no cover
    """World point into a frame turned by a yaw of cosine ``c``, sine ``s`` (z unchanged)."""
    out[0] = c * p[0] + s * p[1]
    out[1] = -s * p[0] + c * p[1]
    for i in range(2, p.shape[0]):
        out[i] = p[i]


def box_of(points: FloatArray, yaw: float) -> tuple[FloatArray, FloatArray]:
    """The box of ``points`` (n, D) in the frame turned by ``yaw``: its corners ``lo, hi``."""
    c, s = math.cos(yaw), math.sin(yaw)
    p = np.asarray(points, dtype=np.float64)
    local = p.copy()
    local[:, 0] = c * p[:, 0] + s * p[:, 1]
    local[:, 1] = -s * p[:, 0] + c * p[:, 1]
    return local.min(axis=0), local.max(axis=0)


def box_row(lo: FloatArray, hi: FloatArray, yaw: float, grow: float, dims: int) -> FloatArray:
    """The planning envelope of a box (corners ``lo, hi`` in the frame turned by ``yaw``)
    grown by ``grow`` (m): one row of an :class:`~fluidnav.obstacles.ObstacleSet`, at rest."""
    row = np.zeros(NCOL)
    fill_box_row(row, np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64),
                 math.cos(yaw), math.sin(yaw), float(grow), dims)
    return row


@njit(cache=True, nogil=True)
def fill_box_row(row: FloatArray, lo: FloatArray, hi: FloatArray, c: float, s: float,
                 grow: float, d: int) -> None:  # pragma: no cover - compiled
    """:func:`box_row` into ``row`` (compiled; ``c, s`` the cosine and sine of the yaw)."""
    k = (3.0 if d == 3 else 2.0) ** (1.0 / (2.0 * BOX_EXPONENT))
    for i in range(NCOL):
        row[i] = 0.0
    mid = np.empty(d)
    for i in range(d):
        mid[i] = 0.5 * (lo[i] + hi[i])
        half = max(0.5 * (hi[i] - lo[i]), MIN_HALF_M)
        row[C_AXES + i] = k * (half + grow)
        row[C_EXPS + i] = BOX_EXPONENT
    # centre back into the world frame; rotation (row-major) obstacle frame -> world
    row[C_CENTER + 0] = c * mid[0] - s * mid[1]
    row[C_CENTER + 1] = s * mid[0] + c * mid[1]
    for i in range(2, d):
        row[C_CENTER + i] = mid[i]
    row[C_ROT + 0] = c
    row[C_ROT + 1] = -s
    row[C_ROT + d] = s
    row[C_ROT + d + 1] = c
    if d == 3:
        row[C_ROT + 8] = 1.0


def sphere_row(center: FloatArray, radius: float, velocity: FloatArray, dims: int) -> FloatArray:
    """The planning envelope of a sphere (circle in 2-D) moving at ``velocity``: one row."""
    row = np.zeros(NCOL)
    fill_sphere_row(row, np.asarray(center, dtype=np.float64), float(radius),
                    np.asarray(velocity, dtype=np.float64), dims)
    return row


@njit(cache=True, nogil=True)
def fill_sphere_row(row: FloatArray, center: FloatArray, radius: float, velocity: FloatArray,
                    d: int) -> None:  # pragma: no cover - compiled
    """:func:`sphere_row` into ``row`` (compiled)."""
    for i in range(NCOL):
        row[i] = 0.0
    for i in range(d):
        row[C_CENTER + i] = center[i]
        row[C_AXES + i] = radius
        row[C_EXPS + i] = 1.0
        row[C_ROT + i * d + i] = 1.0
        row[C_VEL + i] = velocity[i]


def principal_yaw(points: FloatArray) -> float:
    """The yaw (rad) of the horizontal principal axis of ``points`` (n, D); 0 for fewer than
    three points or a round spread.

    Examples
    --------
    >>> wall = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])
    >>> round(math.degrees(principal_yaw(wall)), 6)
    45.0
    """
    p = np.asarray(points, dtype=np.float64)
    if p.shape[0] < 3:
        return 0.0
    xy = p[:, :2] - p[:, :2].mean(axis=0)
    cxx, cyy, cxy = float(xy[:, 0] @ xy[:, 0]), float(xy[:, 1] @ xy[:, 1]), float(
        xy[:, 0] @ xy[:, 1])
    if abs(cxy) < 1e-12 * max(cxx + cyy, 1e-300) and abs(cxx - cyy) < 1e-12 * max(
            cxx + cyy, 1e-300):
        return 0.0
    return 0.5 * math.atan2(2.0 * cxy, cxx - cyy)


@njit(cache=True, nogil=True)
def report_rows(ks: np.ndarray, moving: np.ndarray, X: FloatArray, P: FloatArray,
                 yaw: FloatArray, lo: FloatArray, hi: FloatArray, rho: FloatArray,
                 depth: FloatArray, dt: float,
                 grow: float, sig: float, t_m: float, max_margin: float, d: int,
                 rows: FloatArray, margin: FloatArray) -> None:  # pragma: no cover - compiled
    """The planning rows of tracks ``ks`` into ``rows`` and their margins into ``margin``
    (see :mod:`~fluidnav.sensing.tracks`): a moving track's sphere about its position moved
    on by ``dt``, grown by ``grow`` and its margin; a resting one's box grown by ``grow``."""
    c = np.empty(d)
    v = np.empty(d)
    for m in range(ks.shape[0]):
        k = ks[m]
        if moving[k]:
            sp = sv = 0.0
            for i in range(d):
                v[i] = X[k, d + i]
                c[i] = X[k, i] + dt * v[i]
                sp += P[k, i, i]
                sv += P[k, d + i, d + i]
            margin[m] = min(max_margin, sig * (math.sqrt(sp) + math.sqrt(sv) * t_m))
            radius = max(rho[k], 5.0 * depth[k] / 3.0, 0.25)
            fill_sphere_row(rows[m], c, radius + grow + margin[m], v, d)
        else:
            margin[m] = 0.0
            fill_box_row(rows[m], lo[k], hi[k], math.cos(yaw[k]), math.sin(yaw[k]), grow, d)
