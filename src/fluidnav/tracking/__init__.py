"""Tracking: the rate law and the MPC, controllers only (SPEC 8; paper P 22, P 25).

Two trackers turn a desired heading and pitch into rate commands, with one interface
(:class:`Tracker`): ``reset()`` and ``step(psi, theta, r, q, psi_d, theta_d) -> (r_cmd, q_cmd)``.

- :class:`RateTracker` wraps :func:`rate_law`, the proportional form of P 25 (see there why
  not the paper's literal incremental form); in :mod:`.rate`.
- :class:`MPCTracker` solves, every step, two small quadratic programmes (pitch, then yaw with
  the ``1/cos(theta)`` factor taken along the predicted pitch) with a primal active-set method
  compiled with numba (:mod:`.qp`), warm-started from the shifted previous solution; in
  :mod:`.mpc`.

Both are built for the attitude model of the plant,
:func:`fluidnav.vehicles.attitude.step_attitude` (yaw and pitch rates follow their commands
with first-order lags and saturate; the heading integrates ``r / cos(theta)``), which the MPC
predicts with. The plant lives with the vehicles; this package does not import it.

Hydrodynamic vehicles are steered by fins and a propeller instead: :class:`FinAutopilot`
(:mod:`.autopilot`) turns the same desired heading and pitch, and the cruise speed, into
rudder, stern-plane and rpm commands.

2-D mode (``dims=2``): the pitch axis is off, ``q_cmd`` is always 0 and ``q_max``,
``t_pitch`` and ``theta_max`` are not used (``theta`` is taken as given, normally 0).
"""

from __future__ import annotations

from typing import Protocol

from ..errors import PlannerError
from ..vehicles.params import VehicleParams
from .autopilot import AutopilotGains, AutopilotPlant, FinAutopilot, FinController
from .config import TrackerConfig
from .mpc import MPCTracker
from .rate import RateTracker, rate_law

__all__ = [
    "AutopilotGains",
    "AutopilotPlant",
    "FinAutopilot",
    "FinController",
    "TrackerConfig",
    "Tracker",
    "RateTracker",
    "MPCTracker",
    "make_tracker",
    "rate_law",
]


class Tracker(Protocol):
    """What a tracker offers: rate commands from the attitude and its target."""

    def reset(self) -> None:
        """Forget every internal state (warm starts, last command)."""

    def step(
        self, psi: float, theta: float, r: float, q: float, psi_d: float, theta_d: float
    ) -> tuple[float, float]:
        """Rate commands ``(r_cmd, q_cmd)`` (rad/s) for the next step."""
        ...


def make_tracker(
    config: TrackerConfig,
    dt: float,
    vehicle: VehicleParams,
    *,
    dims: int = 3,
) -> RateTracker | MPCTracker:
    """The tracker ``config.name`` names (``"rate"`` or ``"mpc"``).

    Examples
    --------
    >>> from fluidnav.vehicles import VehicleParams
    >>> type(make_tracker(TrackerConfig(name="mpc"), 0.1, VehicleParams())).__name__
    'MPCTracker'
    """
    if config.name == "mpc":
        return MPCTracker(config, dt, vehicle, dims=dims)
    if config.name == "rate":
        return RateTracker(config, dt, vehicle, dims=dims)
    raise PlannerError(f"tracker.name: must be 'rate' or 'mpc', got {config.name!r}")
