"""The point vehicle: follows the interfered flow exactly (SPEC 9, reference checks)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from ..errors import PlannerError
from ..geometry import FloatArray
from .base import VEHICLES, Navigation
from .params import VehicleParams
from .state import PSI, THETA, AttitudeStateModel

__all__ = ["PointVehicle", "FlowFollower", "point_step"]


def point_step(state: FloatArray, velocity: FloatArray, dt: float) -> FloatArray:
    """Advance ``P <- P + velocity * dt``; heading and pitch follow the velocity.

    Parameters
    ----------
    state : (7,) array, ``[x, y, z, psi, theta, r, q]``
    velocity : (D,) array, m/s (the flow ``ubar`` at the current position)
    dt : float, s

    Returns
    -------
    (7,) array, the new state; ``r`` and ``q`` are the turn rates over the step.

    Examples
    --------
    >>> s = point_step(np.zeros(7), np.array([0.0, 1.0, 0.0]), 2.0)
    >>> s[:3].tolist(), round(math.degrees(s[PSI]), 1)
    ([0.0, 2.0, 0.0], 90.0)
    """
    d = velocity.shape[0]
    new = state.copy()
    new[:d] = state[:d] + velocity * dt
    speed_h = math.hypot(velocity[0], velocity[1])
    psi = math.atan2(velocity[1], velocity[0]) if speed_h > 0 else state[PSI]
    theta = math.atan2(-velocity[2], speed_h) if d == 3 and np.any(velocity) else 0.0
    dpsi = (psi - state[PSI] + math.pi) % (2 * math.pi) - math.pi
    new[PSI] = psi
    new[THETA] = theta
    new[5] = dpsi / dt
    new[6] = (theta - state[THETA]) / dt
    return new


class FlowFollower:
    """The point vehicle's controller: its command is the planner's flow itself."""

    def reset(self) -> None:
        """Nothing to forget."""

    def step(self, nav: Navigation, psi_d: float, theta_d: float, command: Any) -> FloatArray:
        """``command.flow``, the interfered flow at the vehicle (m/s)."""
        if command.flow is None:
            raise PlannerError("vehicle.model point: the planner must return Command.flow")
        return np.asarray(command.flow)


@VEHICLES.register("point")
class PointVehicle(AttitudeStateModel):
    """Follows the planner's flow exactly, re-planned every step (reference checks).

    Examples
    --------
    >>> veh = PointVehicle(VehicleParams(model="point"), dims=2)
    >>> veh.step(veh.initial_state((0.0, 0.0), 0.0, 0.0), np.array([1.0, 0.0]), 0.5, None)[:2]
    array([0.5, 0. ])
    """

    name: ClassVar[str] = "point"
    Params: ClassVar[type[VehicleParams]] = VehicleParams
    follows_flow: ClassVar[bool] = True

    def step(self, state: FloatArray, command: Any, dt: float,
             current: FloatArray | None) -> FloatArray:
        """:func:`point_step` along the flow ``command`` plus the current."""
        return point_step(state, command if current is None else command + current, dt)

    def controller(self, tracker: Any, dt: float) -> FlowFollower:
        """:class:`FlowFollower`: no tracker."""
        return FlowFollower()
