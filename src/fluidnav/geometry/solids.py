"""The exact signed distance to the SOLID an obstacle names (not to its envelope).

Each named shape's envelope contains its solid (SPEC 1.2); clearance and collision are measured
to the solid (SPEC 1.4). The solids, in the obstacle frame (the envelope's centre and axes):

====================  ==========================  ==========================================
kind                  shapes                      distance
====================  ==========================  ==========================================
``SOLID_ENVELOPE``    sphere, ellipsoid,          the envelope is the solid:
                      superquadric, circle,       :func:`~fluidnav.geometry.distance_local_one`
                      ellipse, superellipse       (closed form for spheres, a root solve else)
``SOLID_CYLINDER``    cylinder                    closed form in ``(rho, z)``: the rectangle
                                                  ``rho <= R``, ``|z| <= H/2``
``SOLID_CONE``        cone (with its base)        closed form in the meridian plane: the
                                                  triangle base centre, rim, apex
                                                  (``z`` from ``-H``, the apex, to 0, the base)
``SOLID_BOX``         cuboid, rectangle           closed form: the box ``|x_i| <= h_i``
====================  ==========================  ==========================================

A solid is packed as one row of :data:`SOLID_NCOL` numbers (:func:`solid_row`): its kind and
up to three parameters; the envelope kind reads the envelope's semi-axes and exponents, which
every caller has beside it. :func:`solid_distance_local_one` is the compiled function for one
point (callable from other numba code), :func:`solid_distance` the checked one for any number.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from ..errors import ObstacleError
from .distance import distance_local_one
from .superquadric import FloatArray, _shape

__all__ = [
    "SOLID_ENVELOPE",
    "SOLID_CYLINDER",
    "SOLID_CONE",
    "SOLID_BOX",
    "SOLID_NCOL",
    "solid_row",
    "solid_distance_local_one",
    "solid_distance",
]

SOLID_ENVELOPE, SOLID_CYLINDER, SOLID_CONE, SOLID_BOX = 0, 1, 2, 3
SOLID_NCOL = 4
"""Length of a packed solid: ``[kind, p0, p1, p2]``."""

_ENVELOPE_SHAPES = ("sphere", "ellipsoid", "superquadric", "circle", "ellipse", "superellipse")


def solid_row(shape: str, solid: Sequence[tuple[str, Any]], dim: int) -> FloatArray:
    """The packed solid ``[kind, p0, p1, p2]`` of a named shape and its user parameters.

    Parameters
    ----------
    shape : str
        The shape's name (``Obstacle.shape``).
    solid : sequence of (name, value)
        Its user parameters (``Obstacle.solid``): ``radius_m`` and ``height_m`` of a cylinder
        or cone, ``half_extents_m`` of a cuboid or rectangle; ignored for the shapes whose
        envelope is the solid.
    dim : int
        2 or 3.

    Returns
    -------
    ndarray, shape (SOLID_NCOL,)
        Cylinder ``[1, R, H/2, 0]``, cone ``[2, R, H, 0]``, box ``[3, hx, hy, hz]`` (2-D:
        ``hz = 0``), envelope ``[0, 0, 0, 0]``.

    Examples
    --------
    >>> solid_row("cylinder", (("radius_m", 1.0), ("height_m", 4.0)), 3).tolist()
    [1.0, 1.0, 2.0, 0.0]
    >>> solid_row("sphere", (("radius_m", 2.0),), 3).tolist()
    [0.0, 0.0, 0.0, 0.0]
    """
    row = np.zeros(SOLID_NCOL)
    params = dict(solid)
    if shape in _ENVELOPE_SHAPES:
        return row
    try:
        if shape == "cylinder" and dim == 3:
            row[:3] = (SOLID_CYLINDER, float(params["radius_m"]), 0.5 * float(params["height_m"]))
        elif shape == "cone" and dim == 3:
            row[:3] = (SOLID_CONE, float(params["radius_m"]), float(params["height_m"]))
        elif shape in ("cuboid", "rectangle") and dim == (3 if shape == "cuboid" else 2):
            he = [float(x) for x in params["half_extents_m"]]
            if len(he) != dim:
                raise ObstacleError(f"{shape}: half_extents_m must have {dim} components, got "
                                    f"{len(he)}")
            row[0] = SOLID_BOX
            row[1 : 1 + dim] = he
        else:
            raise ObstacleError(f"shape: no {dim}-D solid named {shape!r}")
    except KeyError as exc:
        raise ObstacleError(f"{shape}: the solid's parameter {exc.args[0]} is missing") from None
    if not (np.all(np.isfinite(row)) and np.all(row[1 : 1 + (dim if row[0] == 3 else 2)] > 0)):
        raise ObstacleError(f"{shape}: the solid's parameters must be > 0, got {dict(solid)}")
    return row


@njit(cache=True, nogil=True)
def _segment(px: float, pz: float, ax: float, az: float, bx: float,
             bz: float) -> float:  # pragma: no cover - compiled
    """Distance from ``(px, pz)`` to the segment ``a b`` in a plane."""
    ex, ez = bx - ax, bz - az
    s = ((px - ax) * ex + (pz - az) * ez) / (ex * ex + ez * ez)
    s = min(1.0, max(0.0, s))
    return math.hypot(px - ax - s * ex, pz - az - s * ez)


@njit(cache=True, nogil=True)
def _rect2(u: float, v: float, hu: float, hv: float) -> float:  # pragma: no cover - compiled
    """Signed distance from ``(u, v)`` to the rectangle ``|u| <= hu``, ``|v| <= hv``."""
    qu, qv = abs(u) - hu, abs(v) - hv
    out = math.hypot(max(qu, 0.0), max(qv, 0.0))
    return out + min(max(qu, qv), 0.0)


@njit(cache=True, nogil=True)
def solid_distance_local_one(
    x: FloatArray, solid: FloatArray, axes: FloatArray, exps: FloatArray
) -> float:  # pragma: no cover - compiled
    """Signed distance from one obstacle-frame point ``x`` (D,) to a packed solid.

    Positive outside, negative inside. ``axes`` and ``exps`` are the envelope's (read only
    for :data:`SOLID_ENVELOPE`). A numba function, callable from other numba code.
    """
    kind = int(solid[0])
    if kind == SOLID_CYLINDER:
        return _rect2(math.hypot(x[0], x[1]), x[2], solid[1], solid[2])
    if kind == SOLID_CONE:
        r, h = solid[1], solid[2]
        rho, z = math.hypot(x[0], x[1]), x[2]
        d = min(_segment(rho, z, 0.0, 0.0, r, 0.0), _segment(rho, z, r, 0.0, 0.0, -h))
        inside = -h <= z <= 0.0 and rho * h <= r * (h + z)
        return -d if inside else d
    if kind == SOLID_BOX:
        n = x.shape[0]
        out = 0.0
        qmax = -math.inf
        for i in range(n):
            q = abs(x[i]) - solid[1 + i]
            out += max(q, 0.0) ** 2
            qmax = max(qmax, q)
        return math.sqrt(out) + min(qmax, 0.0)
    return distance_local_one(x, axes, exps)


@njit(cache=True)
def _solid_many(x: FloatArray, solid: FloatArray, axes: FloatArray, exps: FloatArray,
                out: FloatArray) -> int:  # pragma: no cover - compiled
    bad = 0
    for i in range(x.shape[0]):
        ok = True
        for c in range(x.shape[1]):
            if not math.isfinite(x[i, c]):
                ok = False
        if ok:
            out[i] = solid_distance_local_one(x[i], solid, axes, exps)
        else:
            out[i] = math.nan
            bad += 1
    return bad


def solid_distance(x: object, solid: object, axes: object, exps: object) -> FloatArray:
    """Signed Euclidean distance from obstacle-frame points to a packed solid.

    Parameters
    ----------
    x : array_like, shape (..., D)
        Points in the obstacle frame (D = 2 or 3).
    solid : array_like, shape (SOLID_NCOL,)
        The packed solid (:func:`solid_row`).
    axes, exps : array_like, shape (D,)
        The envelope's semi-axes and exponents (the solid of the envelope kinds).

    Returns
    -------
    ndarray, shape (...)
        Positive outside, negative inside, 0 on the surface; exact up to rounding.

    Raises
    ------
    ObstacleError
        Bad semi-axes, exponents or packed solid; a last axis of the wrong length; points
        not finite.

    Examples
    --------
    >>> cyl = solid_row("cylinder", (("radius_m", 1.0), ("height_m", 4.0)), 3)
    >>> env = ([1.2, 1.2, 2.4], [1.0, 1.0, 4.0])
    >>> solid_distance([[3.0, 0.0, 0.0], [0.0, 0.0, 5.0], [0.0, 0.0, 0.0]], cyl, *env).tolist()
    [2.0, 3.0, -1.0]
    >>> cone = solid_row("cone", (("radius_m", 3.0), ("height_m", 4.0)), 3)
    >>> float(solid_distance([0.0, 0.0, 2.0], cone, [3.0, 3.0, 4.0], [1.0, 1.0, 0.5]))
    2.0
    """
    a, e = _shape(axes, exps)
    s = np.ascontiguousarray(solid, dtype=np.float64).reshape(-1)
    if s.shape != (SOLID_NCOL,) or s[0] not in (SOLID_ENVELOPE, SOLID_CYLINDER, SOLID_CONE,
                                                SOLID_BOX):
        raise ObstacleError(f"solid: must be a packed solid of {SOLID_NCOL} numbers, got "
                            f"{s.tolist()}")
    if s[0] in (SOLID_CYLINDER, SOLID_CONE) and a.shape[0] != 3:
        raise ObstacleError("solid: a cylinder or cone is 3-D, got 2-D semi-axes")
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != a.shape[0]:
        raise ObstacleError(
            f"points: last axis must have length {a.shape[0]}, got shape {arr.shape}"
        )
    flat = np.ascontiguousarray(arr.reshape(-1, a.shape[0]))
    out = np.empty(flat.shape[0])
    if _solid_many(flat, s, a, e, out):
        raise ObstacleError("points: must be finite, got a NaN or an infinity")
    return out.reshape(arr.shape[:-1])
