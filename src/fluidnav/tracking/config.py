"""The trackers' configuration and the validation of the limits they are built with."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from ..errors import PlannerError
from .autopilot import AutopilotGains

__all__ = ["TrackerConfig", "check_limits"]


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackerConfig:
    """Guidance and tracking (SPEC 8).

    ``k_psi``, ``k_theta`` are the rate-law gains in 1/s (rad/s of rate per rad of error);
    with a rate time constant ``T`` the heading loop is critically damped at ``k T = 1/4``
    (the defaults with ``T = 0.5`` s). ``max_rate_change`` bounds the change of each MPC rate
    command per step (rad/s). ``horizon_steps`` is the MPC horizon ``N_c``.

    ``guidance`` chooses the line of sight (:class:`fluidnav.guidance.PathGuidance`): plain
    ``los``, integral ``ilos`` (gain ``ilos_kappa``) or adaptive ``alos`` (gains
    ``alos_gamma_h``, ``alos_gamma_v``); the last two remove the standing cross-track error
    of a current. ``autopilot`` holds the gains of the fin and propeller autopilots of a
    hydrodynamic vehicle (REMUS 100); the kinematic vehicle does not use them.
    """

    name: Literal["rate", "mpc"] = "mpc"
    lookahead_m: float = 5.0  # LOS Delta_h and Delta_v
    k_psi: float = 0.5
    k_theta: float = 0.5
    horizon_steps: int = 10
    w_psi: float = 1.0
    w_theta: float = 1.0
    w_r: float = 0.1
    w_q: float = 0.1
    max_rate_change: float = math.radians(5.0)  # per step, rad/s
    guidance: Literal["los", "ilos", "alos"] = "los"
    ilos_kappa: float = 1.0
    alos_gamma_h: float = 0.02
    alos_gamma_v: float = 0.02
    autopilot: AutopilotGains = field(default_factory=AutopilotGains)


def check_limits(dt: float, dims: int) -> None:
    """Raise :class:`~fluidnav.errors.PlannerError` naming a bad step or dimension (both
    trackers; the vehicle's own limits are checked by :class:`VehicleParams`).

    Examples
    --------
    >>> check_limits(0.1, 3)
    >>> check_limits(-0.1, 3)
    Traceback (most recent call last):
    ...
    fluidnav.errors.PlannerError: tracker.dt: must be finite and > 0, got -0.1
    """
    if not (math.isfinite(dt) and dt > 0.0):
        raise PlannerError(f"tracker.dt: must be finite and > 0, got {dt}")
    if dims not in (2, 3):
        raise PlannerError(f"tracker.dims: must be 2 or 3, got {dims}")
