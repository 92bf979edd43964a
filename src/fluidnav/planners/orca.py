"""ORCA, optimal reciprocal collision avoidance (van den Berg et al. 2011): a baseline through
the RVO2 libraries, ``pyrvo`` in the plane and ``jt-pyrvo23d`` (module ``rvo23d``) in 3-D.

Install them with ``pip install 'fluidnav[baselines]'``. Every cycle the planner builds a
one-step ORCA simulation: the vehicle is an agent at its position with its velocity, its
preferred velocity straight at the goal at cruise speed, its radius the vehicle's radius plus
the planning margin plus ``radius_pad_m``; every obstacle it sees is an agent that keeps its
own velocity (the other vessels do not cooperate; ORCA still assumes they take half of the
avoidance, as a user running ORCA against them would get). RVO2-3D has no static obstacles,
so in both dimensions a static envelope is an agent of zero velocity too: the sphere that
bounds it, or, for an elongated one (a pillar), the sphere of its cross-section slid along
its long axis to the point nearest the vehicle. The new velocity's direction is the command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import FluidnavError
from ..geometry import FloatArray, bounding_radius
from ..obstacles import ObstacleSet
from ..vehicles.params import VehicleParams
from ._common import steer
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["ORCAOptions", "ORCAPlanner", "agent_spheres"]

EXTRA = "baselines"
"""The extra that installs the RVO2 bindings."""


@dataclass(frozen=True, slots=True, kw_only=True)
class ORCAOptions:
    """ORCA's keys under ``planner.options`` (tuned: ``benchmarks/tune.py``)."""

    time_horizon_s: float = field(default=20.0, metadata={
        "doc": "ORCA's time horizon for the other agents, s.", "gt": 0})
    neighbor_dist_m: float = field(default=60.0, metadata={
        "doc": "Agents farther than this are ignored, m.", "gt": 0})
    max_neighbors: int = field(default=20, metadata={"doc": "Most agents considered.", "ge": 1,
                                                     "le": 1000})
    radius_pad_m: float = field(default=3.0, metadata={
        "doc": "Added to the vehicle's agent radius (beyond the planning envelopes), m.",
        "ge": 0})
    step_s: float = field(default=0.5, metadata={"doc": "ORCA's time step, s.", "gt": 0})


def _module(dims: int) -> Any:
    try:
        if dims == 2:
            import pyrvo

            return pyrvo
        import rvo23d

        return rvo23d
    except ImportError:
        raise FluidnavError(f"planner 'orca' needs the RVO2 bindings: pip install "
                            f"'fluidnav[{EXTRA}]'") from None


def agent_spheres(position: FloatArray, obstacles: ObstacleSet) -> tuple[FloatArray, FloatArray]:
    """Centres (K, D) and radii (K,) of the spheres standing for the envelopes.

    A compact envelope is its bounding sphere; one whose longest semi-axis exceeds 1.5 times
    the next is the bounding sphere of its mid-section, slid along the long axis (within the
    envelope's length) to the point nearest ``position``.

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, cylinder
    >>> pillar = ObstacleSet.from_obstacles([cylinder((0.0, 0.0, 20.0), 2.0, 40.0)])
    >>> c, r = agent_spheres(np.array([10.0, 0.0, 5.0]), pillar)
    >>> c[0].tolist(), bool(2.0 < r[0] < 3.0)
    ([0.0, 0.0, 5.0], True)
    """
    centers = np.array(obstacles.centers, dtype=np.float64)
    radii = np.empty(len(obstacles))
    for k in range(len(obstacles)):
        axes, exps = obstacles.semi_axes[k], obstacles.exponents[k]
        order = np.argsort(axes)[::-1]
        long_ax, mid = float(axes[order[0]]), float(axes[order[1]])
        if long_ax <= 1.5 * mid:
            radii[k] = bounding_radius(axes, exps)
            continue
        flat = axes.copy()
        flat[order[0]] = mid
        radii[k] = bounding_radius(flat, exps)
        along = obstacles.rotations[k][:, order[0]]
        s = float((position - centers[k]) @ along)
        slide = long_ax - mid
        centers[k] = centers[k] + along * max(-slide, min(slide, s))
    return centers, radii


@register("orca")
class ORCAPlanner:
    """ORCA through RVO2 (``pyrvo`` 2-D, ``rvo23d`` 3-D); the vessels as non-cooperating agents.

    Parameters
    ----------
    dims : int
        2 or 3.
    options : Options, optional
    vehicle : VehicleParams, optional
    margin_m : float
        The planning margin (the vehicle's agent radius is its radius plus this).
    lookahead_m : float
        The guidance target lies this far along the new velocity.
    """

    name = "orca"
    Options = ORCAOptions
    requires = ("pyrvo", "rvo23d")
    """The modules the planner imports when it plans (the ``[baselines]`` extra)."""

    def __init__(self, dims: int = 3, options: ORCAOptions | None = None, *,
                 vehicle: VehicleParams | None = None, margin_m: float = 1.0,
                 lookahead_m: float = 5.0) -> None:
        self.dims = dims
        self.options = options if options is not None else ORCAOptions()
        self.vehicle = vehicle if vehicle is not None else VehicleParams()
        self.margin_m = margin_m
        self.lookahead_m = lookahead_m
        self._rvo = _module(dims)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> ORCAPlanner:
        """The planner for the scenario's vehicle and margin, with its ``planner.options``."""
        return cls(scenario.dims, scenario.planner.options, vehicle=scenario.vehicle,
                   margin_m=scenario.planner.safety_margin_m,
                   lookahead_m=scenario.tracker.lookahead_m)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to forget: every cycle builds its simulation anew."""

    def _velocity(self, ob: Observation, pref: FloatArray) -> FloatArray:
        o = self.options
        p = np.asarray(ob.position, dtype=np.float64)
        centers, radii = agent_spheres(p, ob.obstacles)
        # the planning envelopes already hold the vehicle's radius and the margin: the agent
        # is a point, padded only by radius_pad_m (RVO2 wants a positive radius)
        own_r = max(o.radius_pad_m, 1e-3)
        args = (o.neighbor_dist_m, o.max_neighbors, o.time_horizon_s)
        if self.dims == 2:
            sim = self._rvo.RVOSimulator()
            sim.set_time_step(o.step_s)
            add = sim.add_agent
            me = add(tuple(p), *args, o.time_horizon_s, own_r, ob.speed, tuple(ob.velocity))
            sim.set_agent_pref_velocity(me, tuple(pref * ob.speed))
            for k in range(len(ob.obstacles)):
                v = tuple(ob.obstacles.velocities[k])
                a = add(tuple(centers[k]), *args, o.time_horizon_s, float(radii[k]),
                        max(math.hypot(*v), 1e-3), v)
                sim.set_agent_pref_velocity(a, v)
            sim.do_step()
            return np.array(sim.get_agent_velocity(me).to_tuple(), dtype=np.float64)
        sim = self._rvo.PyRVOSimulator(o.step_s, *args, own_r, ob.speed, (0.0, 0.0, 0.0))
        me = sim.addAgent(tuple(p), *args, own_r, ob.speed, tuple(ob.velocity))
        sim.setAgentPrefVelocity(me, tuple(pref * ob.speed))
        for k in range(len(ob.obstacles)):
            v = tuple(float(x) for x in ob.obstacles.velocities[k])
            a = sim.addAgent(tuple(centers[k]), *args, float(radii[k]),
                             max(math.sqrt(sum(x * x for x in v)), 1e-3), v)
            sim.setAgentPrefVelocity(a, v)
        sim.doStep()
        return np.array(sim.getAgentVelocity(me), dtype=np.float64)

    def plan(self, observation: Observation) -> Command:
        """The direction of ORCA's new velocity."""
        ob = observation
        p = np.asarray(ob.position, dtype=np.float64)
        to_goal = np.asarray(ob.goal, dtype=np.float64) - p
        pref = to_goal / max(float(np.linalg.norm(to_goal)), 1e-12)
        if not len(ob.obstacles):
            return steer(ob, pref, self.vehicle, self.lookahead_m)
        vel = self._velocity(ob, pref)
        n = float(np.linalg.norm(vel))
        direction = vel / n if n > 1e-6 * ob.speed else np.asarray(ob.velocity) / ob.speed
        mode = "track" if float(direction @ pref) > 1.0 - 1e-6 else "evade"
        return steer(ob, direction, self.vehicle, self.lookahead_m, mode=mode)
