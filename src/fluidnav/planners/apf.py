"""The artificial potential field (Khatib 1986), in 3-D and in the plane: a baseline.

The vehicle heads along the force of an attractive potential towards the goal and a
repulsive potential of every planning envelope it sees:

    F = k_att g^ + sum_k k_rep (1/rho_k - 1/rho_0) / rho_k^2 n_k        (rho_k < rho_0)

with ``g^`` the unit direction to the goal, ``rho_k`` the true distance to envelope ``k``
(at least ``min_distance_m``), ``n_k`` its outward normal and ``rho_0`` the influence
distance. A moving obstacle repels from where it will be ``predict_s`` seconds ahead
(0: where it is, the plain field). The field has the method's known faults on purpose: local
minima where the forces cancel (in front of a wide obstacle, between two), and oscillation in
narrow passages; when the force vanishes the vehicle keeps its last direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..obstacles import C_CENTER, C_VEL
from ..vehicles.params import VehicleParams
from ._common import row_bound, row_distance, row_gamma_normal, steer, unit_or_last
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["APFOptions", "APFPlanner"]


@dataclass(frozen=True, slots=True, kw_only=True)
class APFOptions:
    """The potential field's keys under ``planner.options`` (tuned: ``benchmarks/tune.py``)."""

    k_att: float = field(default=1.0, metadata={"doc": "Attractive gain (weight of the unit "
                                                "goal direction).", "gt": 0})
    k_rep: float = field(default=100.0, metadata={"doc": "Repulsive gain, m.", "ge": 0})
    influence_m: float = field(default=15.0, metadata={
        "doc": "Influence distance rho_0 of an envelope, m.", "gt": 0})
    min_distance_m: float = field(default=0.2, metadata={
        "doc": "Least distance used in the repulsion (caps it), m.", "gt": 0})
    predict_s: float = field(default=6.0, metadata={
        "doc": "A moving obstacle repels from where it will be this far ahead, s.", "ge": 0})


@njit(cache=True, nogil=True)
def _force(p: FloatArray, goal: FloatArray, data: FloatArray, k_att: float, k_rep: float,
           rho0: float, rho_min: float, predict_s: float,
           out: FloatArray) -> None:  # pragma: no cover - compiled
    d = p.shape[0]
    gn = 0.0
    for i in range(d):
        out[i] = goal[i] - p[i]
        gn += out[i] * out[i]
    gn = math.sqrt(gn)
    for i in range(d):
        out[i] = k_att * out[i] / gn if gn > 0.0 else 0.0
    normal = np.empty(d)
    for k in range(data.shape[0]):
        moving = False
        for i in range(d):
            if data[k, C_VEL + i] != 0.0:
                moving = True
        t = predict_s if moving else 0.0
        c2 = 0.0
        for i in range(d):
            c2 += (p[i] - data[k, C_CENTER + i] - data[k, C_VEL + i] * t) ** 2
        if math.sqrt(c2) - row_bound(data, k, d) >= rho0:
            continue  # farther than the influence distance from every point of it
        rho = row_distance(p, data, k, t, d)
        if rho >= rho0:
            continue
        rho = max(rho, rho_min)
        row_gamma_normal(p, data, k, t, d, normal)
        mag = k_rep * (1.0 / rho - 1.0 / rho0) / (rho * rho)
        for i in range(d):
            out[i] += mag * normal[i]


@register("apf")
class APFPlanner:
    """Artificial potential field (Khatib): attraction to the goal, repulsion from envelopes.

    Parameters
    ----------
    dims : int
        2 or 3.
    options : Options, optional
    vehicle : VehicleParams, optional
    lookahead_m : float
        The guidance target lies this far along the force.

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, sphere
    >>> rock = sphere((10.0, 0.5, 10.0), 3.0).grown(1.5)
    >>> p = APFPlanner(dims=3)
    >>> cmd = p.plan(Observation(t=0.0, position=np.array([0.0, 0.0, 10.0]),
    ...     velocity=np.array([1.5, 0.0, 0.0]), heading=0.0, pitch=0.0, speed=1.5,
    ...     goal=np.array([50.0, 0.0, 10.0]), obstacles=ObstacleSet.from_obstacles([rock])))
    >>> bool(cmd.direction[1] < 0.0)  # pushed away from the rock's side
    True
    """

    name = "apf"
    Options = APFOptions

    def __init__(self, dims: int = 3, options: APFOptions | None = None, *,
                 vehicle: VehicleParams | None = None, lookahead_m: float = 5.0) -> None:
        self.dims = dims
        self.options = options if options is not None else APFOptions()
        self.vehicle = vehicle if vehicle is not None else VehicleParams()
        self.lookahead_m = lookahead_m
        self._last: FloatArray | None = None

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> APFPlanner:
        """The field for the scenario's vehicle, with its ``planner.options``."""
        return cls(scenario.dims, scenario.planner.options, vehicle=scenario.vehicle,
                   lookahead_m=scenario.tracker.lookahead_m)

    def reset(self, seed: int | None = None) -> None:
        """Forget the last direction."""
        self._last = None

    def plan(self, observation: Observation) -> Command:
        """Head along the force."""
        ob = observation
        o = self.options
        p = np.asarray(ob.position, dtype=np.float64)
        force = np.empty(self.dims)
        _force(p, np.asarray(ob.goal, dtype=np.float64), np.ascontiguousarray(ob.obstacles.data),
               o.k_att, o.k_rep, o.influence_m, o.min_distance_m, o.predict_s, force)
        direction = self._last = unit_or_last(force, 1e-9, self._last, ob)
        return steer(ob, direction, self.vehicle, self.lookahead_m)
