"""The sensor protocol, what a sensor reports, and the registry of sensor models.

A sensor model is a class registered by name (``@SENSORS.register("sonar")``) in one file of
:mod:`fluidnav.sensing`, with a parameter dataclass ``Params`` (a subclass of
:class:`SensorParams`) from which the scenario file's ``sensor`` section is generated, as the
vehicle models' are. Every planning cycle the episode loop asks it what the vehicle knows
(:meth:`Sensor.sense`) and hands the answer, planning envelopes as an
:class:`~fluidnav.obstacles.ObstacleSet`, to the planner.

The sensor sees the truth through a :class:`WorldView` that the loop passes in (the
simulator's :class:`~fluidnav.sim.world.World` is one); nothing here imports the simulator.

Examples
--------
>>> SENSORS.names()
['ideal', 'sonar']
>>> make_sensor(SENSORS.get("ideal").Params(), dims=3, grow_m=1.5).name
'ideal'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from ..errors import ScenarioError
from ..geometry import FloatArray
from ..obstacles import ObstacleSet
from ..registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicles.base import Navigation

__all__ = ["SensorParams", "WorldView", "Sensed", "Sensor", "SENSORS", "make_sensor"]


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorParams:
    """What every sensor model has (SPEC 10).

    Parameters
    ----------
    model : str
        The registered sensor model (``ideal``, ``sonar``, ...).
    range_m : float
        How far it sees, m.
    """

    model: str = "ideal"
    range_m: float = 60.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.range_m) and self.range_m > 0.0):
            raise ScenarioError(f"sensor.range_m: must be > 0, got {self.range_m}")


@runtime_checkable
class WorldView(Protocol):
    """The truth as a sensor may look at it (the simulator's ``World`` is one).

    Attributes
    ----------
    dims : int
    grow_m : float
        Growth of the planning envelopes (the vehicle's radius plus the safety margin), m.
    known : ndarray of int
        The charted obstacles (``known: true``): static, given to the planner from the start.
    ids : tuple of str
        One name per obstacle.
    """

    dims: int
    grow_m: float
    known: np.ndarray
    ids: tuple[str, ...]

    def within(self, position: FloatArray, t: float, range_m: float) -> np.ndarray:
        """Obstacles that exist at ``t`` with a part of their planning envelope within
        ``range_m`` of ``position``, in increasing index order."""
        ...

    def planning_set(self, index: np.ndarray, t: float) -> ObstacleSet:
        """The planning envelopes ``index`` at ``t``."""
        ...

    def true_set(self, index: np.ndarray, t: float) -> ObstacleSet:
        """The true envelopes ``index`` at ``t`` (what a sonar's pulse is reflected by)."""
        ...


@dataclass(frozen=True, slots=True)
class Sensed:
    """What a sensor reports at one instant.

    Attributes
    ----------
    obstacles : ObstacleSet
        The planning envelopes the planner avoids, with their velocities (zero: static).
    index : (K,) int
        For each row, the obstacle of the scenario it stands for (-1: none the simulator can
        name, e.g. a track of clutter). The planner never sees it: it is for the record.
    """

    obstacles: ObstacleSet
    index: np.ndarray


@runtime_checkable
class Sensor(Protocol):
    """A sensor model: what the vehicle knows of the obstacles at each planning cycle.

    Attributes
    ----------
    name : str
        The registered model name.
    Params : type
        Its parameter dataclass (a :class:`SensorParams` subclass).
    params : SensorParams
    """

    name: ClassVar[str]
    Params: ClassVar[type[SensorParams]]
    params: SensorParams

    def reset(self) -> None:
        """Forget everything seen (a new episode)."""
        ...

    def sense(self, world: WorldView, nav: Navigation, t: float,
              rng: np.random.Generator) -> Sensed:
        """What the vehicle at ``nav`` knows at ``t``; random draws come from ``rng``."""
        ...

    def record(self) -> Any:
        """What the sensing recorded over the episode (None when nothing)."""
        ...


SENSORS = Registry("sensor.model", package="fluidnav.sensing",
                   skip=("base", "config", "raycast", "cluster", "envelope", "kalman",
                         "measure", "tracks", "record", "sonar"))
"""Sensor model name -> class (``cls(params, dims=..., grow_m=...)``)."""


def make_sensor(params: SensorParams, *, dims: int, grow_m: float) -> Sensor:
    """The sensor ``params.model`` names, for a ``dims``-dimensional scene whose planning
    envelopes are grown by ``grow_m`` (m)."""
    cls = SENSORS.get(params.model)
    sensor: Sensor = cls(params, dims=dims, grow_m=grow_m)
    return sensor
