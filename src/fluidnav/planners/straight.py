"""The floor of every comparison: head straight for the goal, avoid nothing."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..vehicles.params import VehicleParams
from ._common import steer
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["StraightPlanner"]


@register("straight")
class StraightPlanner:
    """Heads straight for the goal and ignores every obstacle (the no-avoidance floor).

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet
    >>> p = StraightPlanner(dims=2, lookahead_m=5.0)
    >>> cmd = p.plan(Observation(t=0.0, position=np.zeros(2), velocity=np.array([1.5, 0.0]),
    ...     heading=0.0, pitch=0.0, speed=1.5, goal=np.array([30.0, 40.0]),
    ...     obstacles=ObstacleSet.empty(2)))
    >>> cmd.target.tolist(), round(float(np.degrees(cmd.path_psi)), 2)
    ([3.0, 4.0], 53.13)
    """

    name = "straight"

    def __init__(self, dims: int = 3, *, lookahead_m: float = 5.0,
                 vehicle: VehicleParams | None = None) -> None:
        self.dims = dims
        self.lookahead_m = lookahead_m
        self.vehicle = vehicle if vehicle is not None else VehicleParams()

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> StraightPlanner:
        """Steers to a point ``tracker.lookahead_m`` ahead on the line to the goal."""
        return cls(scenario.dims, lookahead_m=scenario.tracker.lookahead_m,
                   vehicle=scenario.vehicle)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to forget."""

    def plan(self, observation: Observation) -> Command:
        """The line from the vehicle to the goal (the turning-circle rule of every planner,
        :func:`~fluidnav.planners._common.steer`, applies)."""
        ob = observation
        p = np.asarray(ob.position, dtype=np.float64)
        to_goal = np.asarray(ob.goal, dtype=np.float64) - p
        dist = float(np.linalg.norm(to_goal))
        direction = to_goal / dist if dist > 0.0 else np.eye(self.dims)[0]
        cmd = steer(ob, direction, self.vehicle, min(dist, self.lookahead_m))
        return cmd
