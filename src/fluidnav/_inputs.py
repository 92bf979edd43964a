"""What a user passes for an obstacle, checked: vectors, points, lengths and a named shape's
centre, each refused with a one-line :class:`~fluidnav.errors.ObstacleError` naming the field
and the value.

Examples
--------
>>> vector("velocity", [1, 2, 0])
(1.0, 2.0, 0.0)
>>> try:
...     shape_center("sphere", (1.0, 2.0), 3)
... except ObstacleError as exc:
...     print(str(exc).split("; ")[1])
in the plane use fn.circle), got [1.0, 2.0]
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import ObstacleError
from .geometry import FloatArray

__all__ = ["Vec", "points", "positive", "shape_center", "vector"]

Vec = tuple[float, ...]


def vector(name: str, value: Any, dim: int | None = None) -> Vec:
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ObstacleError(f"{name}: must be a list of numbers, got {value!r}") from None
    if dim is not None and arr.shape[0] != dim:
        raise ObstacleError(f"{name}: must have {dim} components, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ObstacleError(f"{name}: must be finite, got {arr.tolist()}")
    return tuple(float(x) for x in arr)


def points(points: ArrayLike, dim: int) -> FloatArray:
    """Points as a float array whose last axis has length ``dim``, all finite."""
    try:
        arr = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise ObstacleError(f"points: must be numbers, got {points!r}") from None
    if arr.ndim == 0 or arr.shape[-1] != dim:
        raise ObstacleError(f"points: last axis must have length {dim}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ObstacleError("points: must be finite, got a NaN or an infinity")
    return arr


def positive(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ObstacleError(f"{name}: must be > 0, got {value}")
    return v


_PLANE = {"sphere": "circle", "ellipsoid": "ellipse", "cylinder": "circle", "cone": "circle",
          "cuboid": "rectangle"}
_SPACE = {"circle": "sphere", "ellipse": "ellipsoid", "rectangle": "cuboid"}


def shape_center(shape: str, center: ArrayLike, dim: int) -> Vec:
    """A named shape's centre, ``dim`` long (else the other family's shape is named)."""
    c = vector(f"{shape}: center", center)
    if len(c) != dim:
        where, other = ("in the plane", _PLANE[shape]) if dim == 3 else ("in 3-D", _SPACE[shape])
        raise ObstacleError(f"{shape}: center must have {dim} components (a {shape} is "
                            f"{dim}-D; {where} use fn.{other}), got {list(c)}")
    return c
