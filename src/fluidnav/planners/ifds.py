"""The IFDS planner: follow the interfered flow, optionally with rolling optimisation."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from ..flow import FlowParams
from ..flow.kernel import ubar_point_into
from ..geometry import FloatArray
from ..rolling import RollingConfig, RollingOptimizer
from ..rolling.segment import far_squared, segment_clear_of, segment_gamma
from ..vehicles.params import VehicleParams
from ._common import goal_in_turn_circle
from .base import Command, Observation, register

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["IFDSPlanner", "flow_lookahead"]


# The look-ahead's walk (long only by its three ways out: the goal, a stalled flow, a line that
# would cut an envelope); kept as one loop so that the point reached and its path are read in
# the order they are made.
@njit(cache=True)
def _lookahead(
    position: FloatArray, goal: FloatArray, data: FloatArray, prm: FloatArray,
    distance: float, substeps: int, here: FloatArray, target: FloatArray, direction: FloatArray,
    straight: bool,
) -> None:  # pragma: no cover - compiled
    d = position.shape[0]
    ubar_point_into(position, goal, data, prm, here)
    v = here.copy()
    for i in range(d):
        target[i] = position[i]
    h = distance / substeps
    prev = np.empty(d)
    chord = np.empty(d)
    scratch = np.empty((3, d))
    far2 = far_squared(data, d) if straight else np.empty(0)
    for it in range(substeps):
        n = 0.0
        to_goal = 0.0
        for i in range(d):
            n += v[i] * v[i]
            to_goal += (goal[i] - target[i]) ** 2
        n = math.sqrt(n)
        to_goal = math.sqrt(to_goal)
        if n <= 1e-12 or to_goal <= 1e-9:
            break
        step = min(h, to_goal)
        for i in range(d):
            prev[i] = target[i]
            target[i] += v[i] / n * step
        if straight and it > 0 and _line_enters(position, target, data, far2, chord, scratch):
            # the streamline rounds an envelope that the straight line to this point would
            # cut: the target is the last point seen in a straight line
            for i in range(d):
                target[i] = prev[i]
            break
        if step >= to_goal:
            # the target is the goal, where the flow has no direction (0/0 in the attraction:
            # what ubar returns there is rounding): the path arrives along its last step
            for i in range(d):
                direction[i] = v[i] / n
                target[i] = goal[i]
            return
        ubar_point_into(target, goal, data, prm, v)
    if straight:
        # the path is the straight line to the target (what a line of sight to it flies), or
        # the flow here where the target is where the vehicle is
        nc = 0.0
        for i in range(d):
            chord[i] = target[i] - position[i]
            nc += chord[i] * chord[i]
        for i in range(d):
            v[i] = chord[i] if math.sqrt(nc) > 1e-9 else here[i]
    # the path is the direction of v: the flow's at the target, or the line's
    n = 0.0
    for i in range(d):
        n += v[i] * v[i]
    n = math.sqrt(n)
    if n > 1e-12:
        for i in range(d):
            direction[i] = v[i] / n
        return
    ng = 0.0
    for i in range(d):
        ng += (goal[i] - position[i]) ** 2
    ng = math.sqrt(ng)
    for i in range(d):
        direction[i] = (goal[i] - position[i]) / ng if ng > 0 else (1.0 if i == 0 else 0.0)


@njit(cache=True)
def _line_enters(p: FloatArray, q: FloatArray, data: FloatArray, far2: FloatArray,
                 line: FloatArray, scratch: FloatArray) -> bool:  # pragma: no cover - compiled
    """Whether the straight line from ``p`` to ``q`` enters a row's envelope, exactly
    (:func:`~fluidnav.rolling.segment.segment_gamma`; from inside one, by its end); ``far2``
    is :func:`~fluidnav.rolling.segment.far_squared` of ``data``."""
    d = p.shape[0]
    for i in range(d):
        line[i] = q[i] - p[i]
    for k in range(data.shape[0]):
        if segment_clear_of(p, line, data, k, 0.0, 0.0, d, far2[k]):
            continue
        if segment_gamma(p, line, data, k, 0.0, 0.0, d, scratch[0], scratch[1],
                         scratch[2]) < 1.0:
            return True
    return False


def flow_lookahead(
    position: FloatArray,
    goal: FloatArray,
    data: FloatArray,
    prm: FloatArray,
    distance: float,
    substeps: int = 4,
    *,
    straight: bool = False,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Follow the flow ``distance`` metres from ``position`` (in ``substeps`` steps).

    The guidance target is the point reached, and the path handed to the line of sight the
    flow's direction there. With ``straight`` the path is the straight line from ``position``
    to the target instead, and the walk stops at the last point whose straight line from
    ``position`` stays out of every envelope (the first step is always taken): a line of sight
    laid through the target along the flow's direction THERE turns the vehicle early onto
    whatever the streamline does by then. Round a box's corner the flow turns 50 to 60 deg
    within the 5-m look-ahead, and that line turned the vehicle onto the far face while it was
    still beside the near one: it cut into the planning envelope (dense clutter,
    ``benchmarks/bench_clutter.py``'s scenes of 40-60 m: up to 0.46 m of the 1-m margin;
    ``planner.options.straight_target`` of the hybrid planner).

    Returns
    -------
    flow : (D,) the flow at ``position``
    target : (D,) the point reached (never beyond the goal)
    direction : (D,) unit direction of the flow at ``target`` (with ``straight``, of the
        straight line from ``position`` to ``target``); where the target is the goal, the
        direction of the last step onto it

    Examples
    --------
    >>> from fluidnav.flow import FlowParams
    >>> from fluidnav.obstacles import ObstacleSet, cuboid
    >>> box = ObstacleSet.from_obstacles([cuboid((10.0, 0.0, 10.0), (4.0, 4.0, 4.0)).grown(1.5)])
    >>> p, goal = np.array([13.0, -6.25, 10.0]), np.array([22.0, 4.0, 10.0])
    >>> prm = FlowParams(speed=1.5, rho0=3.0, sigma0=3.0).array
    >>> _, far, _ = flow_lookahead(p, goal, box.data, prm, 5.0)
    >>> _, near, _ = flow_lookahead(p, goal, box.data, prm, 5.0, straight=True)
    >>> round(float(np.linalg.norm(near - p)), 2)  # two of the four steps seen straight
    2.5
    """
    d = position.shape[0]
    here, target, direction = np.empty(d), np.empty(d), np.empty(d)
    _lookahead(position, goal, data, prm, float(distance), int(substeps), here, target,
               direction, bool(straight))
    return here, target, direction


@register("ifds")
class IFDSPlanner:
    """Heads along the interfered flow (SPEC 3), the coefficients fixed or rolling (SPEC 5).

    Parameters
    ----------
    flow : FlowParams
        The coefficients (the start point of the rolling optimiser when it is on).
    dims : int
        2 or 3.
    lookahead_m : float
        How far along the flow the guidance target lies.
    rolling : RollingConfig or None
        Rolling optimisation; off when None or not enabled.
    vehicle : VehicleParams, optional
        The vehicle's limits, for the rolling optimiser and the turning circle.
    depth_limits : (min, max) or None
    straight_target : bool
        The path handed to the line of sight is the straight line to the target, the target
        seen in a straight line (:func:`flow_lookahead`'s ``straight``); off by default.
    """

    name = "ifds"

    def __init__(
        self,
        flow: FlowParams,
        dims: int = 3,
        *,
        lookahead_m: float = 5.0,
        rolling: RollingConfig | None = None,
        vehicle: VehicleParams | None = None,
        depth_limits: tuple[float, float] | None = None,
        straight_target: bool = False,
    ) -> None:
        self.flow = flow
        self.straight_target = bool(straight_target)
        self.dims = dims
        self.lookahead_m = lookahead_m
        self.vehicle = vehicle if vehicle is not None else VehicleParams()
        v = self.vehicle
        self.optimizer: RollingOptimizer | None = None
        if rolling is not None and rolling.enabled:
            self.optimizer = RollingOptimizer(
                rolling, base=flow, dims=dims, vehicle=v, depth_limits=depth_limits,
            )
        self._last_dir: FloatArray | None = None

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> IFDSPlanner:
        """The flow planner of the scenario's planner section, for its vehicle."""
        p, v = scenario.planner, scenario.vehicle
        return cls(
            scenario.flow_params, scenario.dims,
            lookahead_m=scenario.tracker.lookahead_m, rolling=p.rolling, vehicle=v,
            depth_limits=scenario.depth_limits_m,
        )

    def reset(self, seed: int | None = None) -> None:
        """Forget the warm start and the last direction."""
        if self.optimizer is not None:
            self.optimizer.reset()
        self._last_dir = None

    def _goal_in_turn_circle(self, ob: Observation) -> bool:
        """Is the goal, seen from above, inside one of the vehicle's two turning circles?"""
        return goal_in_turn_circle(ob.position, ob.heading, ob.goal, ob.speed,
                                   self.vehicle.max_yaw_rate)

    def plan(self, observation: Observation) -> Command:
        """Head along the flow at the look-ahead point."""
        ob = observation
        params = self.flow.replace(speed=ob.speed) if ob.speed != self.flow.speed else self.flow
        feasible = True
        if self.optimizer is not None and len(ob.obstacles):
            res = self.optimizer.optimize(
                ob.position, ob.heading, ob.pitch, ob.goal, ob.obstacles, t0=ob.t,
                current=ob.current,
            )
            params, feasible = res.params, res.feasible
        data = np.ascontiguousarray(ob.obstacles.data)
        flow, target, path_dir = flow_lookahead(
            np.asarray(ob.position, dtype=np.float64), np.asarray(ob.goal, dtype=np.float64),
            data, params.array, self.lookahead_m, straight=self.straight_target,
        )
        n = float(np.linalg.norm(flow))
        if n > 1e-9 * ob.speed:
            direction = flow / n
        elif self._last_dir is not None:
            direction = self._last_dir  # the flow stalls: keep going as before
        else:
            direction = path_dir
        self._last_dir = direction
        if self._goal_in_turn_circle(ob):
            # a goal inside the turning circle is orbited for ever: run on straight until the
            # vehicle can turn onto it
            ahead = np.asarray(ob.velocity, dtype=np.float64)
            ahead = ahead / max(float(np.linalg.norm(ahead)), 1e-12)
            target = np.asarray(ob.position, dtype=np.float64) + ahead * self.lookahead_m
            path_dir = ahead
        psi_t = math.atan2(path_dir[1], path_dir[0])
        theta_t = (
            math.atan2(-path_dir[2], math.hypot(path_dir[0], path_dir[1]))
            if self.dims == 3 else 0.0
        )
        return Command(
            direction=direction, target=target, path_psi=psi_t, path_theta=theta_t,
            mode="track", params=params, feasible=feasible, flow=flow,
        )
