"""The ideal sensor (SPEC 10): every obstacle within range, as it is, optionally with noise.

The planner is handed the true planning envelope and the true velocity of every obstacle that
exists and lies within ``range_m`` (and of every charted one, ``known: true``), with Gaussian
noise on the centres and on the moving obstacles' velocities when asked. This is what fluidnav
did before it had a sonar, draw for draw, so its trajectories are unchanged.

Examples
--------
>>> from fluidnav.obstacles import sphere
>>> from fluidnav.sim.world import World
>>> from fluidnav.vehicles import Navigation
>>> world = World([sphere((30.0, 0.0, 10.0), 2.0), sphere((300.0, 0.0, 10.0), 2.0)], 3)
>>> nav = Navigation(np.array([0.0, 0.0, 10.0]), np.array([1.5, 0.0, 0.0]), 0.0, 0.0,
...                  0.0, 0.0, 1.5)
>>> seen = IdealSensor(SensorConfig(), dims=3).sense(world, nav, 0.0, np.random.default_rng(0))
>>> seen.index.tolist()
[0]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..errors import ScenarioError
from ..obstacles import C_CENTER, C_VEL, ObstacleSet
from .base import SENSORS, Sensed, SensorParams, WorldView

if TYPE_CHECKING:  # pragma: no cover
    from ..geometry import FloatArray
    from ..vehicles.base import Navigation

__all__ = ["SensorConfig", "IdealSensor", "observe"]


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorConfig(SensorParams):
    """The ideal sensor (``sensor.model: ideal``, the default): what the planner can see.

    Parameters
    ----------
    range_m : float
        The planner knows an obstacle once it exists and a part of its planning envelope lies
        within this distance, m.
    velocity_noise_mps : float
        Standard deviation of the noise on each velocity component of a moving obstacle, m/s.
    position_noise_m : float
        Standard deviation of the noise on each component of an obstacle's centre, m.
    """

    model: str = "ideal"
    velocity_noise_mps: float = 0.0
    position_noise_m: float = 0.0

    def __post_init__(self) -> None:
        SensorParams.__post_init__(self)
        for name in ("velocity_noise_mps", "position_noise_m"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise ScenarioError(f"sensor.{name}: must be >= 0, got {v}")


def observe(
    world: WorldView, position: FloatArray, t: float, params: SensorConfig, dims: int,
    rng: np.random.Generator,
) -> tuple[ObstacleSet, np.ndarray]:
    """What the ideal sensor reports at ``t`` (SPEC 10): planning envelopes within range (and
    the charted ones), with noise.

    Returns the set and, for each of its rows, the obstacle's index in the scenario.
    """
    idx = world.within(position, t, params.range_m)
    known = world.known
    if known.size:
        idx = np.union1d(idx, known).astype(np.int64)
    oset = world.planning_set(idx, t)
    pn, vn = params.position_noise_m, params.velocity_noise_mps
    if len(idx) and (pn > 0 or vn > 0):
        d = dims
        data = oset.data
        if pn > 0:
            data[:, C_CENTER : C_CENTER + d] += rng.normal(0.0, pn, (len(idx), d))
        if vn > 0:
            moving = np.any(data[:, C_VEL : C_VEL + d] != 0.0, axis=1)
            noise = rng.normal(0.0, vn, (len(idx), d))
            data[moving, C_VEL : C_VEL + d] += noise[moving]
    return oset, idx


@SENSORS.register("ideal")
class IdealSensor:
    """Every obstacle within range as it is (SPEC 10), optionally with noise."""

    name: ClassVar[str] = "ideal"
    Params: ClassVar[type[SensorParams]] = SensorConfig

    def __init__(self, params: SensorParams, *, dims: int, grow_m: float = 0.0) -> None:
        if not isinstance(params, SensorConfig):
            params = SensorConfig(range_m=params.range_m)
        self.params: SensorConfig = params
        self.dims = dims

    def reset(self) -> None:
        """Nothing to forget."""

    def sense(self, world: WorldView, nav: Navigation, t: float,
              rng: np.random.Generator) -> Sensed:
        """The planning envelopes within range at ``t`` (see :func:`observe`)."""
        oset, idx = observe(world, nav.position, t, self.params, self.dims, rng)
        return Sensed(oset, idx)

    def record(self) -> Any:
        """The ideal sensor records nothing."""
        return None
