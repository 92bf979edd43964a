"""The hybrid planner (SPEC 7): the flow proposes, the collision cone disposes.

Every cycle the wrapped IFDS planner proposes a direction. The cone layer checks that proposal
against every moving obstacle the vehicle knows; while one is a threat, the guidance target
switches from the flow's look-ahead point to the cone's guidance point (``evade``). When no
threat remains the vehicle ``recover``s: it tracks the flow again from where it is, until its
heading agrees with the flow's, and then it is back to ``track``.
"""

from __future__ import annotations

import math

import numpy as np

from ..cone import ConeConfig, assess
from ..geometry import bounding_radius
from .base import Command, Observation, Planner, register
from .ifds import IFDSPlanner

__all__ = ["HybridPlanner"]


@register("hybrid")
class HybridPlanner:
    """IFDS with a collision-cone override for moving obstacles.

    Parameters
    ----------
    base : Planner
        The flow planner that proposes (usually :class:`IFDSPlanner`, rolling or not).
    cone : ConeConfig
    speed : float
        Cruise speed, m/s (places the guidance point).
    omega_max : float
        The slower of the yaw and pitch rate limits (rad/s); the yaw limit in 2-D.
    recover_angle : float
        ``recover`` ends when the vehicle's heading is within this angle (rad) of the flow's.
    """

    name = "hybrid"

    def __init__(
        self,
        base: Planner | None = None,
        cone: ConeConfig | None = None,
        *,
        speed: float = 1.5,
        omega_max: float = math.radians(10.0),
        recover_angle: float = math.radians(10.0),
        dims: int | None = None,
    ) -> None:
        if base is None:
            from ..flow import FlowParams

            base = IFDSPlanner(FlowParams(speed=speed), dims or 3)
        self.base = base
        self.dims = base.dims
        self.cone = cone if cone is not None else ConeConfig()
        self.speed = speed
        self.omega_max = omega_max
        self.recover_angle = recover_angle
        self._mode = "track"

    def reset(self, seed: int | None = None) -> None:
        """Back to ``track``; resets the base planner."""
        self.base.reset(seed)
        self._mode = "track"

    def plan(self, observation: Observation) -> Command:
        """The flow's proposal, overridden by the cone layer while a threat holds."""
        ob = observation
        proposal = self.base.plan(ob)
        oset = ob.obstacles
        evasion = None
        if self.cone.enabled and len(oset):
            vel = oset.velocities
            moving = np.any(vel != 0.0, axis=1)
            if moving.any():
                radii = np.zeros(len(oset))
                for k in np.flatnonzero(moving):
                    radii[k] = bounding_radius(oset.semi_axes[k], oset.exponents[k])
                evasion = assess(
                    ob.position, ob.velocity, oset, radii, config=self.cone,
                    omega_max=self.omega_max, speed=self.speed,
                    desired_velocity=proposal.direction * ob.speed,
                )
        if evasion is not None:
            self._mode = "evade"
            v = evasion.velocity
            n = float(np.linalg.norm(v))
            direction = v / n if n > 0 else proposal.direction
            psi_t = math.atan2(direction[1], direction[0])
            theta_t = (
                math.atan2(-direction[2], math.hypot(direction[0], direction[1]))
                if self.dims == 3 else 0.0
            )
            return Command(
                direction=direction, target=np.asarray(evasion.guidance_point, dtype=np.float64),
                path_psi=psi_t, path_theta=theta_t, mode="evade", threat=evasion.threat,
                params=proposal.params, feasible=proposal.feasible, flow=proposal.flow,
            )
        if self._mode in ("evade", "recover"):
            heading = np.asarray(ob.velocity, dtype=np.float64)
            hn = float(np.linalg.norm(heading))
            cos_err = float(heading @ proposal.direction) / hn if hn > 0 else 1.0
            aligned = math.acos(max(-1.0, min(1.0, cos_err))) <= self.recover_angle
            self._mode = "track" if aligned else "recover"
        return Command(
            direction=proposal.direction, target=proposal.target, path_psi=proposal.path_psi,
            path_theta=proposal.path_theta, mode=self._mode, params=proposal.params,
            feasible=proposal.feasible, flow=proposal.flow,
        )
