"""Dynamical-system modulation (Khansari-Zadeh & Billard 2012; Huber, Billard & Slotine 2019):
a baseline, written here (the public package does not install).

The nominal dynamics head for the goal at cruise speed, ``f(x) = -U (x - G) / |x - G|``. Each
obstacle ``k`` modulates them with

    M_k = E_k D_k E_k^-1,   E_k = [r_k, e_k1, e_k2],
    D_k = diag(1 - w_k / Gamma_k^(1/rho), 1 + w_k / Gamma_k^(1/rho), ...)

where ``r_k`` is the unit direction from the obstacle's centre (Huber et al.'s reference
direction), ``e_k1, e_k2`` span the tangent plane of its envelope (normal to the gradient of
``Gamma_k``, the superquadric function of its planning envelope, 1 on the surface) and ``w_k``
are Khansari-Zadeh & Billard's weights ``prod_{i != k} (Gamma_i - 1) / ((Gamma_k - 1) +
(Gamma_i - 1))``. The obstacles' modulations multiply, ``M = prod_k M_k``, and moving
obstacles are handled in their weighted frame, ``xdot = M (f - v) + v`` with ``v = sum_k w_k
v_k``. An obstacle the flow moves away from leaves it unchanged unless ``tail_effect`` (the
"tail effect" of the 2012 paper). The radial eigenvalue vanishes on the surface, so the flow
never enters an envelope; it has a saddle point (a stall) straight in front of each obstacle,
where the vehicle then keeps its last direction.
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
from ._common import row_gamma_normal, steer, unit_or_last
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["ModulationOptions", "ModulationPlanner"]


@dataclass(frozen=True, slots=True, kw_only=True)
class ModulationOptions:
    """The modulation's keys under ``planner.options`` (tuned: ``benchmarks/tune.py``)."""

    rho: float = field(default=8.0, metadata={
        "doc": "Reactivity: the modulation fades as Gamma^(-1/rho).", "gt": 0})
    tail_effect: bool = field(default=False, metadata={
        "doc": "Also modulate behind an obstacle (the flow moving away from it)."})


@njit(cache=True, nogil=True)
def _tangents(n: FloatArray, e: FloatArray) -> None:  # pragma: no cover - compiled
    """Columns 1.. of ``e``: an orthonormal basis of the plane normal to unit ``n``."""
    d = n.shape[0]
    if d == 2:
        e[0, 1], e[1, 1] = -n[1], n[0]
        return
    # the axis least aligned with n, made normal to it
    a = 0
    for i in range(1, 3):
        if abs(n[i]) < abs(n[a]):
            a = i
    t = np.zeros(3)
    t[a] = 1.0
    dot = t[0] * n[0] + t[1] * n[1] + t[2] * n[2]
    for i in range(3):
        t[i] -= dot * n[i]
    tn = math.sqrt(t[0] ** 2 + t[1] ** 2 + t[2] ** 2)
    for i in range(3):
        t[i] /= tn
    e[0, 1], e[1, 1], e[2, 1] = t[0], t[1], t[2]
    e[0, 2] = n[1] * t[2] - n[2] * t[1]
    e[1, 2] = n[2] * t[0] - n[0] * t[2]
    e[2, 2] = n[0] * t[1] - n[1] * t[0]


@njit(cache=True, nogil=True)
def _modulate(p: FloatArray, goal: FloatArray, data: FloatArray, speed: float, rho: float,
              tail: bool, out: FloatArray) -> None:  # pragma: no cover - compiled
    d = p.shape[0]
    kk = data.shape[0]
    f = np.empty(d)
    gn = 0.0
    for i in range(d):
        f[i] = goal[i] - p[i]
        gn += f[i] * f[i]
    gn = math.sqrt(gn)
    for i in range(d):
        f[i] = speed * f[i] / gn if gn > 0.0 else 0.0
    gam = np.empty(kk)
    normals = np.empty((kk, d))
    for k in range(kk):
        gam[k] = row_gamma_normal(p, data, k, 0.0, d, normals[k])
    w = np.ones(kk)
    for k in range(kk):
        gk = max(gam[k] - 1.0, 1e-12)
        for i in range(kk):
            if i != k:
                gi = max(gam[i] - 1.0, 1e-12)
                w[k] *= gi / (gk + gi)
    vbar = np.zeros(d)
    for k in range(kk):
        for i in range(d):
            vbar[i] += w[k] * data[k, C_VEL + i]
    rel = f - vbar
    x = rel.copy()
    e = np.empty((d, d))
    diag = np.zeros((d, d))
    for k in range(kk):
        n = normals[k]
        vk = np.empty(d)
        for i in range(d):
            vk[i] = f[i] - data[k, C_VEL + i]
        closing = 0.0
        for i in range(d):
            closing += n[i] * vk[i]
        if not tail and closing >= 0.0:
            continue  # moving away from it: no modulation
        rn = 0.0
        for i in range(d):
            e[i, 0] = p[i] - data[k, C_CENTER + i]
            rn += e[i, 0] ** 2
        rn = math.sqrt(rn)
        if rn < 1e-12:
            continue
        for i in range(d):
            e[i, 0] /= rn
        _tangents(n, e)
        fade = w[k] / max(abs(gam[k]), 1e-12) ** (1.0 / rho)
        diag[0, 0] = 1.0 - fade
        for i in range(1, d):
            diag[i, i] = 1.0 + fade
        m = e @ diag @ np.linalg.inv(e)
        x = m @ x
    for i in range(d):
        out[i] = x[i] + vbar[i]


@register("modulation")
class ModulationPlanner:
    """Dynamical-system modulation (Khansari-Zadeh & Billard; Huber et al.'s reference
    direction), moving obstacles in their weighted frame.

    Parameters
    ----------
    dims : int
        2 or 3.
    options : Options, optional
    vehicle : VehicleParams, optional
    lookahead_m : float
        The guidance target lies this far along the modulated direction.

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, circle
    >>> rock = circle((10.0, 0.5), 3.0).grown(1.5)
    >>> p = ModulationPlanner(dims=2)
    >>> cmd = p.plan(Observation(t=0.0, position=np.array([4.0, 0.0]),
    ...     velocity=np.array([1.5, 0.0]), heading=0.0, pitch=0.0, speed=1.5,
    ...     goal=np.array([50.0, 0.0]), obstacles=ObstacleSet.from_obstacles([rock], dim=2)))
    >>> bool(cmd.direction[1] < -0.1)  # round the rock on the far side of its centre
    True
    """

    name = "modulation"
    Options = ModulationOptions

    def __init__(self, dims: int = 3, options: ModulationOptions | None = None, *,
                 vehicle: VehicleParams | None = None, lookahead_m: float = 5.0) -> None:
        self.dims = dims
        self.options = options if options is not None else ModulationOptions()
        self.vehicle = vehicle if vehicle is not None else VehicleParams()
        self.lookahead_m = lookahead_m
        self._last: FloatArray | None = None

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> ModulationPlanner:
        """The planner for the scenario's vehicle, with its ``planner.options``."""
        return cls(scenario.dims, scenario.planner.options, vehicle=scenario.vehicle,
                   lookahead_m=scenario.tracker.lookahead_m)

    def reset(self, seed: int | None = None) -> None:
        """Forget the last direction."""
        self._last = None

    def plan(self, observation: Observation) -> Command:
        """Head along the modulated dynamics."""
        ob = observation
        p = np.asarray(ob.position, dtype=np.float64)
        flow = np.empty(self.dims)
        _modulate(p, np.asarray(ob.goal, dtype=np.float64),
                  np.ascontiguousarray(ob.obstacles.data), ob.speed, self.options.rho,
                  self.options.tail_effect, flow)
        direction = self._last = unit_or_last(flow, 1e-9 * ob.speed, self._last, ob)
        return steer(ob, direction, self.vehicle, self.lookahead_m)
