"""What an episode needs to run: plain frozen dataclasses, in SI units and radians.

The scenario files (``fluidnav.scenarios``) are validated with pydantic and turned into a
:class:`Scenario`; nothing below this module sees a dict or a pydantic object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..cones import ConeConfig
from ..errors import ScenarioError
from ..flow import FlowParams
from ..obstacles import Obstacle
from ..planners.base import PlannerConfig
from ..rolling import RollingConfig
from ..sensing import SensorConfig, SensorParams
from ..tracking import TrackerConfig
from ..vehicles.params import VehicleParams
from .currents import ConstantCurrent, GriddedCurrent, ProfileCurrent

__all__ = [
    "STALL_PROGRESS_M",
    "VehicleParams",
    "SensorParams",
    "SensorConfig",
    "RollingConfig",
    "ConeConfig",
    "PlannerConfig",
    "TrackerConfig",
    "Scenario",
]


STALL_PROGRESS_M = 1.0
"""Progress, m: coming this much nearer to the current goal than ever before."""


def _require(ok: bool, where: str, what: str, got: object) -> None:
    if not ok:
        raise ScenarioError(f"{where}: must be {what}, got {got}")


def _finite_pos(where: str, value: float) -> None:
    _require(math.isfinite(value) and value > 0, where, "> 0", value)


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """One episode's world, vehicle, mission and methods.

    Positions are NED metres with length ``dims`` (2 or 3). ``heading`` and ``pitch`` in rad.
    The vehicle integrates every ``dt_s``; the planner runs every ``dt_plan_s`` and the
    controller (tracker or autopilots) every ``dt_control_s`` (each None: every step, and the
    controller with the planner). ``sensor`` is the parameters of a registered sensor model
    (:data:`~fluidnav.sensing.SENSORS`: the ideal :class:`~fluidnav.sensing.SensorConfig` by
    default, or :class:`~fluidnav.sensing.SonarConfig`). ``current`` is the ocean current
    (:mod:`fluidnav.sim.currents`); ``current_mps``, a uniform vector, is the older spelling
    of a constant one. The episode ends ``stalled`` when the vehicle has come no
    nearer to its current goal (by :data:`STALL_PROGRESS_M`) for ``stall_s``.
    """

    name: str = "scenario"
    description: str = ""
    dims: int = 3
    dt_s: float = 0.1
    dt_plan_s: float | None = None
    dt_control_s: float | None = None
    t_max_s: float = 300.0
    stall_s: float = 180.0  # twice the escape time: a pocket is escaped first, then declared
    seed: int = 0
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    start: tuple[float, ...] = (0.0, 0.0, 10.0)
    heading: float = 0.0
    pitch: float = 0.0
    goal: tuple[float, ...] = (100.0, 0.0, 10.0)
    goal_tolerance_m: float = 1.0
    waypoints: tuple[tuple[float, ...], ...] = ()
    depth_limits_m: tuple[float, float] | None = None
    sensor: SensorParams = field(default_factory=SensorConfig)
    current_mps: tuple[float, ...] | None = None
    current: ConstantCurrent | ProfileCurrent | GriddedCurrent | None = None
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        _require(self.dims in (2, 3), "dims", "2 or 3", self.dims)
        _require(len(self.start) == self.dims, "start.position_m", f"{self.dims} numbers",
                 list(self.start))
        _require(len(self.goal) == self.dims, "goal.position_m", f"{self.dims} numbers",
                 list(self.goal))
        _finite_pos("dt_s", self.dt_s)
        _finite_pos("t_max_s", self.t_max_s)
        _finite_pos("stall_s", self.stall_s)
        _finite_pos("goal.tolerance_m", self.goal_tolerance_m)
        if self.dims == 3:
            for where, point in (("start.position_m", self.start),
                                 ("goal.position_m", self.goal),
                                 *((f"waypoints_m[{i}]", w) for i, w in enumerate(self.waypoints))):
                z = float(point[2])
                if not z >= 0.0:
                    raise ScenarioError(f"{where}: z is the depth (positive down, 0 at the sea "
                                        f"surface) and must be >= 0, got {z:g} (above the "
                                        "surface)")
        for k, o in enumerate(self.obstacles):
            if o.dim != self.dims:
                use = "circle, ellipse, rectangle or superellipse" if self.dims == 2 else (
                    "sphere, ellipsoid, cylinder, cone, cuboid or superquadric")
                name = f" ({o.shape} {o.id!r})" if o.id else f" ({o.shape})"
                raise ScenarioError(f"obstacles[{k}]{name}: is {o.dim}-D in a {self.dims}-D "
                                    f"scenario (use {use})")
        if self.current is not None and self.current_mps is not None:
            raise ScenarioError(f"current: give either current or current_mps, got both "
                                f"(current_mps {list(self.current_mps)})")
        if isinstance(self.current, ProfileCurrent) and self.dims == 2:
            raise ScenarioError("current.kind: a depth profile needs a 3-D scenario, got "
                                "'profile' with dims 2")

    @property
    def flow_params(self) -> FlowParams:
        """The planner's flow coefficients at the vehicle's cruise speed (before any rolling
        update)."""
        return self.planner.flow.replace(speed=self.vehicle.speed_mps)

    @property
    def route(self) -> tuple[tuple[float, ...], ...]:
        """The waypoints followed by the goal."""
        return tuple(self.waypoints) + (tuple(self.goal),)

    @property
    def plan_every(self) -> int:
        """Steps between planning cycles."""
        if self.dt_plan_s is None:
            return 1
        return max(1, round(self.dt_plan_s / self.dt_s))

    @property
    def control_every(self) -> int:
        """Steps between control steps (the planner's period when ``dt_control_s`` is None)."""
        if self.dt_control_s is None:
            return self.plan_every
        return max(1, round(self.dt_control_s / self.dt_s))
