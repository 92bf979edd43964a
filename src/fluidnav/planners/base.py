"""The planner protocol and its checker (after Gymnasium's ``env_checker``).

A planner turns an :class:`Observation` (what the vehicle knows at one instant) into a
:class:`Command` (where to head). Every planner registered in :data:`PLANNERS` passes
:func:`check_planner`: finite output of the right shapes, deterministic for a seed, inputs
left untouched.

A planner class builds itself from a validated scenario (``from_scenario(scenario)``), so
:func:`make_planner` needs nothing but its name. :data:`PLANNERS` finds the built-in planners
(one file each in :mod:`fluidnav.planners`) and those of other packages, which register a
class under the entry-point group ``fluidnav.planners``; a class that reads its own keys from
the scenario's ``planner.options`` declares them as a frozen dataclass ``Options`` (validated
strictly: an unknown key is an error naming it).

Examples
--------
>>> from fluidnav.sim.config import Scenario
>>> make_planner(Scenario()).name
'hybrid'
>>> "ifds" in PLANNERS
True
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, TypeVar, runtime_checkable

import numpy as np

from ..cones import ConeConfig
from ..errors import PlannerError
from ..flow import FlowParams
from ..geometry import FloatArray
from ..obstacles import ObstacleSet, sphere
from ..registry import Registry
from ..rolling import RollingConfig

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = [
    "Observation",
    "Command",
    "Planner",
    "PlannerConfig",
    "check_planner",
    "make_planner",
    "PLANNERS",
    "register",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class PlannerConfig:
    """The scenario's planner section (SPEC 3-7).

    Attributes
    ----------
    name : str
        A registered planner (:data:`PLANNERS`): ``hybrid`` (default), ``ifds``, ...
    safety_margin_m : float
        Planning envelope = obstacle grown by the vehicle's radius plus this, m.
    flow : FlowParams
        The flow's coefficients (fixed, or the rolling optimiser's warm start); its ``speed``
        is replaced by the vehicle's cruise speed when a planner is built.
    rolling : RollingConfig
        Rolling optimisation of the coefficients (SPEC 5).
    cone : ConeConfig
        Collision-cone layer and turn-aware check (SPEC 6).
    options : object or None
        The planner's own options: an instance of its ``Options`` dataclass, or None.
    """

    name: str = "hybrid"
    safety_margin_m: float = 1.0
    flow: FlowParams = field(default_factory=FlowParams)
    rolling: RollingConfig = field(default_factory=RollingConfig)
    cone: ConeConfig = field(default_factory=ConeConfig)
    options: Any = None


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
    current : (D,) m/s or None, the water's velocity at the vehicle (NED) as the vehicle
        knows it (None: still water, or unknown)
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
    current: FloatArray | None = None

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
    """``plan(observation) -> Command``; ``reset(seed)`` clears any warm start.

    A registered planner class also offers ``from_scenario(scenario)`` (a classmethod) that
    builds it for the scenario's vehicle, dimension and planner section.
    """

    name: str
    dims: int

    def reset(self, seed: int | None = None) -> None:
        """Forget everything learnt in earlier cycles."""
        ...

    def plan(self, observation: Observation) -> Command:
        """The command for this instant."""
        ...


PLANNERS = Registry("planner.name", package="fluidnav.planners", group="fluidnav.planners",
                    skip=("base",))
"""Planner name -> class: the built-ins (one module each in :mod:`fluidnav.planners`) and the
entry points of the group ``fluidnav.planners``."""

P = TypeVar("P")


def register(name: str) -> Callable[[P], P]:
    """Class decorator: make a planner class buildable by name (and checked in the tests)."""
    return PLANNERS.register(name)


def make_planner(scenario: Scenario) -> Planner:
    """The planner ``scenario.planner.name`` names, built for the scenario.

    Raises
    ------
    ScenarioError
        No planner of that name is registered.
    """
    cls = PLANNERS.get(scenario.planner.name)
    planner: Planner = cls.from_scenario(scenario)
    return planner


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
