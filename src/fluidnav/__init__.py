"""fluidnav: dynamic obstacle avoidance for AUVs by interfered fluid flow and collision cones.

Importing fluidnav loads numpy and numba only: no matplotlib, typer, pydantic or dask.
"""

from __future__ import annotations

from .errors import (
    FlowError,
    FluidnavError,
    ObstacleError,
    OutputError,
    PlannerError,
    ScenarioError,
)
from .flow import FlowParams, PointPath, integrate_point_model, ubar
from .obstacles import (
    Obstacle,
    ObstacleSet,
    circle,
    cone,
    cuboid,
    cylinder,
    ellipse,
    ellipsoid,
    rectangle,
    sphere,
    superellipse,
    superquadric,
)

__version__ = "0.1.0"

__all__ = [
    "FlowError",
    "FlowParams",
    "FluidnavError",
    "Obstacle",
    "ObstacleError",
    "ObstacleSet",
    "OutputError",
    "PlannerError",
    "PointPath",
    "ScenarioError",
    "circle",
    "cone",
    "cuboid",
    "cylinder",
    "ellipse",
    "ellipsoid",
    "integrate_point_model",
    "rectangle",
    "sphere",
    "superellipse",
    "superquadric",
    "ubar",
    "__version__",
]
