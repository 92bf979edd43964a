"""The kinematic vehicle (SPEC 9): constant surge speed, lagged and saturated turn rates."""

from __future__ import annotations

import math
from typing import Any, ClassVar

from ..geometry import FloatArray
from ..tracking import TrackerConfig, make_tracker
from .attitude import step_attitude
from .base import VEHICLES, Navigation
from .params import VehicleParams
from .state import PSI, THETA, AttitudeStateModel, Q, R

__all__ = ["KinematicVehicle", "RateCommandController", "kinematic_step"]


def kinematic_step(
    state: FloatArray,
    r_cmd: float,
    q_cmd: float,
    dt: float,
    params: VehicleParams,
    *,
    dims: int = 3,
    current: FloatArray | None = None,
) -> FloatArray:
    """One step of the kinematic vehicle.

    The yaw and pitch rates follow their commands through first-order lags
    (``params.yaw_time_constant_s``, ``params.pitch_time_constant_s``) and saturate at
    ``params.max_yaw_rate``, ``params.max_pitch_rate``; the pitch saturates at
    ``params.max_pitch`` (see :func:`~fluidnav.vehicles.attitude.step_attitude`). The position
    moves at ``params.speed_mps`` along the new heading and pitch (NED: ``dz = -U sin(theta)``),
    plus the current.

    Parameters
    ----------
    state : (7,) array, ``[x, y, z, psi, theta, r, q]``
    r_cmd, q_cmd : float
        Commanded yaw and pitch rates, rad/s.
    dt : float
        Step, s.
    params : VehicleParams
    dims : int
        2 or 3 (in 2-D the pitch stays 0).
    current : (D,) array or None
        Water current, m/s, NED.

    Returns
    -------
    (7,) array, the new state.

    Examples
    --------
    >>> from fluidnav.vehicles import state_from
    >>> s = kinematic_step(state_from((0.0, 0.0, 10.0), 0.0, 0.0), 0.0, 0.0, 1.0,
    ...                    VehicleParams(speed_mps=2.0))
    >>> s[:3].tolist()
    [2.0, 0.0, 10.0]
    """
    p = params
    new = state.copy()
    if dims == 2:
        psi, _, r, _ = step_attitude(
            state[PSI], 0.0, state[R], 0.0, r_cmd, 0.0, dt, p.yaw_time_constant_s,
            p.pitch_time_constant_s, p.max_yaw_rate, p.max_pitch_rate, p.max_pitch,
        )
        theta, q = 0.0, 0.0
    else:
        psi, theta, r, q = step_attitude(
            state[PSI], state[THETA], state[R], state[Q], r_cmd, q_cmd, dt,
            p.yaw_time_constant_s, p.pitch_time_constant_s, p.max_yaw_rate, p.max_pitch_rate,
            p.max_pitch,
        )
    speed = p.speed_mps
    ct = math.cos(theta)
    new[0] = state[0] + dt * speed * ct * math.cos(psi)
    new[1] = state[1] + dt * speed * ct * math.sin(psi)
    if dims == 3:
        new[2] = state[2] - dt * speed * math.sin(theta)
    if current is not None:
        new[:dims] += dt * current[:dims]
    new[PSI], new[THETA], new[R], new[Q] = psi, theta, r, q
    return new


class RateCommandController:
    """A rate tracker (:mod:`fluidnav.tracking`) behind the controller protocol: the command
    is the pair ``(r_cmd, q_cmd)`` of body-rate commands, rad/s."""

    def __init__(self, tracker: Any) -> None:
        self.tracker = tracker

    def reset(self) -> None:
        """Forget the tracker's warm start."""
        self.tracker.reset()

    def step(self, nav: Navigation, psi_d: float, theta_d: float,
             command: Any) -> tuple[float, float]:
        """``(r_cmd, q_cmd)`` towards ``psi_d``, ``theta_d`` (rad)."""
        r_cmd, q_cmd = self.tracker.step(
            float(nav.heading), float(nav.pitch), float(nav.yaw_rate), float(nav.pitch_rate),
            float(psi_d), float(theta_d),
        )
        return float(r_cmd), float(q_cmd)


@VEHICLES.register("kinematic")
class KinematicVehicle(AttitudeStateModel):
    """Constant surge speed; yaw and pitch rates follow their commands with lags (SPEC 9).

    State ``[x, y, z, psi, theta, r, q]`` (:mod:`fluidnav.vehicles.state`); command
    ``(r_cmd, q_cmd)`` in rad/s.

    Examples
    --------
    >>> veh = KinematicVehicle(VehicleParams(), dims=3)
    >>> s = veh.step(veh.initial_state((0.0, 0.0, 10.0), 0.0, 0.0), (0.0, 0.0), 0.1, None)
    >>> round(float(s[0]), 3), veh.navigation(s).speed
    (0.15, 1.5)
    """

    name: ClassVar[str] = "kinematic"
    Params: ClassVar[type[VehicleParams]] = VehicleParams
    follows_flow: ClassVar[bool] = False

    def step(self, state: FloatArray, command: Any, dt: float,
             current: FloatArray | None) -> FloatArray:
        """:func:`kinematic_step` with ``command = (r_cmd, q_cmd)``."""
        return kinematic_step(state, command[0], command[1], dt, self.params, dims=self.dims,
                              current=current)

    def controller(self, tracker: TrackerConfig, dt: float) -> RateCommandController:
        """The tracker ``tracker.name`` names (MPC or the rate law), stepping every ``dt``."""
        return RateCommandController(make_tracker(tracker, dt, self.params, dims=self.dims))
