"""fluidnav: dynamic obstacle avoidance for AUVs by interfered fluid flow and collision cones.

Everything a user needs to run an episode is here, without reaching into submodules::

    import fluidnav as fn

    loaded = fn.load_scenario("harbour")          # a built-in name or a YAML/JSON file
    result = fn.run_episode(loaded.scenario)      # an EpisodeResult
    print(result.status, fn.episode_metrics(result)["min_clearance_m"])

Names are loaded on first use (PEP 562), so ``import fluidnav`` itself imports nothing heavy:
not numba, matplotlib, typer, pydantic or dask.

Examples
--------
>>> import fluidnav as fn
>>> rock = fn.sphere((50.0, 0.0, 10.0), 8.0, id="rock")
>>> rock.shape, fn.Scenario().planner.name
('sphere', 'hybrid')
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._blas import install as _install_blas_check
from ._cache import drop_stale_kernels as _drop_stale_kernels
from ._cache import ensure_cache_dir as _ensure_cache_dir
from ._quickload import install as _install_quickload
from ._version import __version__
from .errors import (
    FlowError,
    FluidnavError,
    ObstacleError,
    OutputError,
    PlannerError,
    ScenarioError,
)

_ensure_cache_dir()  # before any kernel is defined (numba reads NUMBA_CACHE_DIR then)
_drop_stale_kernels()  # a kernel compiled against another module's old kernel goes
_install_blas_check()  # numba's target set-up then does not import scipy.linalg
_install_quickload()  # cached kernels load without setting up numba's compiler

_LAZY: dict[str, str] = {
    # the flow (SPEC 2-4)
    "FlowParams": "flow",
    "PointPath": "flow",
    "integrate_point_model": "flow",
    "ubar": "flow",
    # obstacles and shapes (SPEC 1)
    "Obstacle": "obstacles",
    "ObstacleSet": "obstacles",
    "circle": "obstacles",
    "cone": "obstacles",
    "cuboid": "obstacles",
    "cylinder": "obstacles",
    "ellipse": "obstacles",
    "ellipsoid": "obstacles",
    "rectangle": "obstacles",
    "sphere": "obstacles",
    "superellipse": "obstacles",
    "superquadric": "obstacles",
    # scenarios and episodes
    "Scenario": "sim.config",
    "EpisodeResult": "sim.result",
    "run_episode": "sim.episode",
    "make_tracker": "sim.episode",
    "load_scenario": "scenarios.load",
    "episode_metrics": "metrics",
    # planners and vehicles
    "Observation": "planners.base",
    "Command": "planners.base",
    "Planner": "planners.base",
    "PlannerConfig": "planners.base",
    "PLANNERS": "planners.base",
    "make_planner": "planners.base",
    "check_planner": "planners.base",
    "VehicleParams": "vehicles.params",
    "Remus100Params": "vehicles.remus100",
    "TrackerConfig": "tracking.config",
    "ConstantCurrent": "sim.currents",
    "ProfileCurrent": "sim.currents",
    "GriddedCurrent": "sim.currents",
    "VEHICLES": "vehicles.base",
    "make_vehicle": "vehicles.base",
}

__all__ = [
    "Command",
    "ConstantCurrent",
    "GriddedCurrent",
    "ProfileCurrent",
    "Remus100Params",
    "TrackerConfig",
    "EpisodeResult",
    "FlowError",
    "FlowParams",
    "FluidnavError",
    "Observation",
    "Obstacle",
    "ObstacleError",
    "ObstacleSet",
    "OutputError",
    "PLANNERS",
    "Planner",
    "PlannerConfig",
    "PlannerError",
    "PointPath",
    "Scenario",
    "ScenarioError",
    "VEHICLES",
    "VehicleParams",
    "__version__",
    "check_planner",
    "circle",
    "cone",
    "cuboid",
    "cylinder",
    "ellipse",
    "ellipsoid",
    "episode_metrics",
    "integrate_point_model",
    "load_scenario",
    "make_planner",
    "make_tracker",
    "make_vehicle",
    "rectangle",
    "run_episode",
    "sphere",
    "superellipse",
    "superquadric",
    "ubar",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'fluidnav' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from .flow import FlowParams, PointPath, integrate_point_model, ubar
    from .metrics import episode_metrics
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
    from .planners.base import (
        PLANNERS,
        Command,
        Observation,
        Planner,
        PlannerConfig,
        check_planner,
        make_planner,
    )
    from .scenarios.load import load_scenario
    from .sim.config import Scenario
    from .sim.currents import ConstantCurrent, GriddedCurrent, ProfileCurrent
    from .sim.episode import make_tracker, run_episode
    from .sim.result import EpisodeResult
    from .tracking.config import TrackerConfig
    from .vehicles.base import VEHICLES, make_vehicle
    from .vehicles.params import VehicleParams
    from .vehicles.remus100 import Remus100Params
