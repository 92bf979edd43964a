"""The planner protocol and its checker (after Gymnasium's ``env_checker``).

A planner turns an :class:`Observation` (what the vehicle knows at one instant) into a
:class:`Command` (where to head). Every planner registered in :data:`PLANNERS` passes
:func:`check_planner`: finite output of the right shapes, deterministic for a seed, inputs
left untouched.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import PlannerError
from ..flow import FlowParams
from ..geometry import FloatArray
from ..obstacles import ObstacleSet, sphere

__all__ = ["Observation", "Command", "Planner", "check_planner", "PLANNERS", "register"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Observation:
    """What the vehicle knows at time ``t``.

    Attributes
    ----------
    t : float, s
    position : (D,) m, NED
    velocity : (D,) m/s, the vehicle's velocity through the water
    heading, pitch : float, rad
    speed : float, m/s, the cruise speed
    goal : (D,) m, the current goal (next waypoint or the final goal)
    obstacles : ObstacleSet
        The planning envelopes of the obstacles the sensor sees, with their velocities.
    depth_limits : (min, max) m or None
    yaw_rate, pitch_rate : float, rad/s, the body rates now (0 when unknown)
    """

    t: float
    position: FloatArray
    velocity: FloatArray
    heading: float
    pitch: float
    speed: float
    goal: FloatArray
    obstacles: ObstacleSet
    depth_limits: tuple[float, float] | None = None
    yaw_rate: float = 0.0
    pitch_rate: float = 0.0

    @property
    def dims(self) -> int:
        """2 or 3."""
        return int(self.position.shape[0])


@dataclass(frozen=True, slots=True, kw_only=True)
class Command:
    """A planner's answer.

    Attributes
    ----------
    direction : (D,) unit vector, the desired direction of travel now
    target : (D,) m, the point guidance steers to (look-ahead point or guidance point)
    path_psi, path_theta : float, rad, the path angles at the target (for line of sight)
    mode : {"track", "evade", "recover"}
    threat : int, row in ``observation.obstacles`` being evaded (-1: none)
    params : FlowParams or None, the flow coefficients used
    feasible : bool, False when the rolling optimiser found no feasible candidate
    flow : (D,) m/s or None, the interfered flow at the position (the point vehicle follows it)
    """

    direction: FloatArray
    target: FloatArray
    path_psi: float
    path_theta: float = 0.0
    mode: str = "track"
    threat: int = -1
    params: FlowParams | None = None
    feasible: bool = True
    flow: FloatArray | None = None


@runtime_checkable
class Planner(Protocol):
    """``plan(observation) -> Command``; ``reset(seed)`` clears any warm start."""

    name: str
    dims: int

    def reset(self, seed: int | None = None) -> None:
        """Forget everything learnt in earlier cycles."""
        ...

    def plan(self, observation: Observation) -> Command:
        """The command for this instant."""
        ...


PLANNERS: dict[str, Callable[..., Planner]] = {}


def register(name: str) -> Callable[[Callable[..., Planner]], Callable[..., Planner]]:
    """Class decorator: make a planner constructible by name (and checked in the tests)."""

    def deco(factory: Callable[..., Planner]) -> Callable[..., Planner]:
        PLANNERS[name] = factory
        return factory

    return deco


def _sample_observations(dims: int) -> list[Observation]:
    """A few situations every planner must answer: open water, a rock ahead, a crossing."""
    if dims == 3:
        rock = sphere((30.0, 1.0, 10.0), 6.0)
        vessel = sphere((40.0, -25.0, 10.0), 3.0, velocity=(0.0, 1.0, 0.0))
        start, goal = np.array([0.0, 0.0, 10.0]), np.array([100.0, 0.0, 10.0])
    else:
        from ..obstacles import circle

        rock = circle((30.0, 1.0), 6.0)
        vessel = circle((40.0, -25.0), 3.0, velocity=(0.0, 1.0))
        start, goal = np.array([0.0, 0.0]), np.array([100.0, 0.0])
    out = []
    for obs in ([], [rock], [rock, vessel]):
        out.append(
            Observation(
                t=0.0, position=start.copy(), velocity=np.eye(dims)[0] * 1.5, heading=0.0,
                pitch=0.0, speed=1.5, goal=goal.copy(),
                obstacles=ObstacleSet.from_obstacles(obs, dim=dims) if obs
                else ObstacleSet.empty(dims),
            )
        )
    return out


def check_planner(planner: Planner, observations: list[Observation] | None = None) -> None:
    """Check a planner against the protocol; raise :class:`PlannerError` on the first fault.

    Checks: it is a :class:`Planner`; each command has a finite unit ``direction`` and finite
    ``target`` of the observation's dimension and a known mode; the same seed gives the same
    commands; the observation is not mutated.
    """
    if not isinstance(planner, Planner):
        raise PlannerError(f"planner: {type(planner).__name__} does not implement Planner")
    cases = observations if observations is not None else _sample_observations(planner.dims)
    first: list[Command] = []
    for run in range(2):
        planner.reset(seed=0)
        for k, ob in enumerate(cases):
            before = copy.deepcopy(ob)
            cmd = planner.plan(ob)
            d = ob.dims
            where = f"{planner.name}: case {k}"
            for name in ("position", "velocity", "goal"):
                if not np.array_equal(getattr(ob, name), getattr(before, name)):
                    raise PlannerError(f"{where}: plan() mutated observation.{name}")
            if not np.array_equal(ob.obstacles.data, before.obstacles.data):
                raise PlannerError(f"{where}: plan() mutated observation.obstacles")
            for name in ("direction", "target"):
                v = np.asarray(getattr(cmd, name))
                if v.shape != (d,):
                    raise PlannerError(f"{where}: {name} has shape {v.shape}, expected ({d},)")
                if not np.all(np.isfinite(v)):
                    raise PlannerError(f"{where}: {name} is not finite: {v.tolist()}")
            if not math.isclose(float(np.linalg.norm(cmd.direction)), 1.0, abs_tol=1e-9):
                raise PlannerError(f"{where}: direction is not a unit vector")
            if cmd.mode not in ("track", "evade", "recover"):
                raise PlannerError(f"{where}: unknown mode {cmd.mode!r}")
            if not (math.isfinite(cmd.path_psi) and math.isfinite(cmd.path_theta)):
                raise PlannerError(f"{where}: path angles are not finite")
            if run == 0:
                first.append(cmd)
            else:
                prev = first[k]
                if not (np.array_equal(prev.direction, cmd.direction)
                        and np.array_equal(prev.target, cmd.target) and prev.mode == cmd.mode):
                    raise PlannerError(f"{where}: not deterministic for the same seed")
