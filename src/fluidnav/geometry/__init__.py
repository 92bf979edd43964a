"""Superquadric geometry (SPEC 1): the envelope function, true distance, envelope growth.

The rooms:

- :mod:`~fluidnav.geometry.superquadric`: ``FloatArray``, rotations, the power kernels, Gamma
  and its gradient, the check of semi-axes and exponents;
- :mod:`~fluidnav.geometry.stationary`: the stationarity conditions of the distance, one
  coordinate at a time, and the branches of their roots;
- :mod:`~fluidnav.geometry.distance`: the true Euclidean distance to the surface, outside and
  inside;
- :mod:`~fluidnav.geometry.radius`: the bounding radius;
- :mod:`~fluidnav.geometry.growth`: the planning envelope, grown by a distance;
- :mod:`~fluidnav.geometry.solids`: the exact distance to the solid a named shape stands for
  (a cylinder, a cone with its base, a box), which its envelope contains: what clearance is
  measured to.

This package imports nothing of fluidnav but :mod:`fluidnav.errors`. Every name that callers
import from ``fluidnav.geometry`` is re-exported here.
"""

from __future__ import annotations

from .distance import _distance_many as _distance_many
from .distance import distance_local_one, surface_distance
from .growth import grown_semi_axes
from .radius import bounding_radius
from .superquadric import (
    FloatArray,
    gamma_local,
    gradient_local,
    rotation_matrix,
    rotation_matrix_2d,
)
from .superquadric import _apow as _apow
from .superquadric import _as_points as _as_points
from .superquadric import gamma_grad_local as gamma_grad_local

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
