"""The episode loop (SPEC 11): sense, plan, guide, track, move, record, until an end.

Everything random draws from one ``numpy.random.Generator`` seeded by the scenario (or the
``seed`` argument), so the same scenario and seed give the same trajectory to the bit. Only
``planning_s`` (wall time) differs between runs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from .. import tracking
from ..errors import PlannerError, ScenarioError
from ..flow import FlowParams
from ..geometry import FloatArray
from ..guidance import TurnCommitment, los_angles_fast
from ..obstacles import C_CENTER, C_VEL, ObstacleSet
from ..planners.base import Command, Observation, Planner
from ..planners.ifds import IFDSPlanner
from ..tracking import MPCTracker, RateTracker
from ..vehicles import kinematic_step, point_step, state_from
from ..vehicles.state import PSI, THETA, Q, R
from .config import Scenario
from .result import EpisodeResult
from .world import World

__all__ = ["run_episode", "make_planner", "make_tracker", "observe"]


def flow_params(scenario: Scenario) -> FlowParams:
    """The flow coefficients of the scenario's planner at the vehicle's cruise speed."""
    p = scenario.planner
    return FlowParams(
        speed=scenario.vehicle.speed_mps, rho0=p.rho0, sigma0=p.sigma0, theta=p.theta,
        tau=p.tau, lam=p.lam, dynamic=p.dynamic, tail_effect=p.tail_effect,
    )


def make_planner(scenario: Scenario) -> Planner:
    """The planner the scenario names, configured for its vehicle."""
    v, p = scenario.vehicle, scenario.planner
    base = IFDSPlanner(
        flow_params(scenario), scenario.dims, lookahead_m=scenario.tracker.lookahead_m,
        rolling=p.rolling, r_max=v.max_yaw_rate, q_max=v.max_pitch_rate,
        theta_max=v.max_pitch, depth_limits=scenario.depth_limits_m,
    )
    if p.name == "ifds":
        return base
    if p.name == "hybrid":
        from ..planners.hybrid import HybridPlanner

        return HybridPlanner(
            base, p.cone, speed=v.speed_mps,
            omega_max=min(v.max_yaw_rate, v.max_pitch_rate) if scenario.dims == 3
            else v.max_yaw_rate,
            r_max=v.max_yaw_rate, q_max=v.max_pitch_rate, theta_max=v.max_pitch,
            tau_yaw_s=v.yaw_time_constant_s, tau_pitch_s=v.pitch_time_constant_s,
        )
    raise ScenarioError(f"planner.name: must be 'ifds' or 'hybrid', got {p.name!r}")


def make_tracker(scenario: Scenario) -> RateTracker | MPCTracker:
    """The tracker the scenario names, with the vehicle's limits."""
    v = scenario.vehicle
    return tracking.make_tracker(
        scenario.tracker, scenario.dt_s, v.yaw_time_constant_s, v.pitch_time_constant_s,
        v.max_yaw_rate, v.max_pitch_rate, v.max_pitch, dims=scenario.dims,
    )


def observe(
    world: World, position: FloatArray, t: float, scenario: Scenario, rng: np.random.Generator
) -> tuple[ObstacleSet, np.ndarray]:
    """What the sensor reports at ``t`` (SPEC 10): planning envelopes within range, with noise.

    Returns the set and, for each of its rows, the obstacle's index in the scenario.
    """
    s = scenario.sensor
    idx = world.within(position, t, s.range_m)
    oset = world.planning_set(idx, t)
    if len(idx) and (s.position_noise_m > 0 or s.velocity_noise_mps > 0):
        d = scenario.dims
        data = oset.data
        if s.position_noise_m > 0:
            data[:, C_CENTER : C_CENTER + d] += rng.normal(0.0, s.position_noise_m, (len(idx), d))
        if s.velocity_noise_mps > 0:
            moving = np.any(data[:, C_VEL : C_VEL + d] != 0.0, axis=1)
            noise = rng.normal(0.0, s.velocity_noise_mps, (len(idx), d))
            data[moving, C_VEL : C_VEL + d] += noise[moving]
    return oset, idx


def _depth_guard(theta_d: float, z: float, limits: tuple[float, float] | None) -> float:
    """Keep the commanded pitch from leaving the depth band (NED: nose-up raises the vehicle)."""
    if limits is None:
        return theta_d
    zmin, zmax = limits
    band = 0.1 * (zmax - zmin)
    if z <= zmin + band and theta_d > 0.0:
        return theta_d * max(0.0, (z - zmin) / band)
    if z >= zmax - band and theta_d < 0.0:
        return theta_d * max(0.0, (zmax - z) / band)
    return theta_d


def run_episode(
    scenario: Scenario,
    *,
    seed: int | None = None,
    progress: Callable[[float], None] | None = None,
) -> EpisodeResult:
    """Simulate one episode.

    Parameters
    ----------
    scenario : Scenario
    seed : int, optional
        Overrides ``scenario.seed``.
    progress : callable, optional
        Called with the fraction of ``t_max_s`` simulated, about every 1 %.

    Returns
    -------
    EpisodeResult
        Ends ``reached`` within ``goal_tolerance_m`` of the goal, ``collided`` when the true
        clearance drops below zero, or ``timeout`` at ``t_max_s``.
    """
    sc = scenario
    rng = np.random.default_rng(sc.seed if seed is None else seed)
    dims, dt, veh = sc.dims, sc.dt_s, sc.vehicle
    world = World(sc.obstacles, dims, grow_m=veh.radius_m + sc.planner.safety_margin_m)
    planner = make_planner(sc)
    planner.reset(seed=sc.seed if seed is None else seed)
    tracker = make_tracker(sc)
    tracker.reset()
    commit = TurnCommitment()
    route = [np.asarray(p, dtype=np.float64) for p in sc.route]
    final_goal = route[-1]
    accept = max(sc.goal_tolerance_m, sc.tracker.lookahead_m)
    wp = 0
    current = None if sc.current_mps is None else np.asarray(sc.current_mps, dtype=np.float64)
    n_steps = int(math.floor(sc.t_max_s / dt + 1e-9))
    n = n_steps + 1
    t_arr = dt * np.arange(n, dtype=np.float64)
    states = np.empty((n, 7))
    mode = np.empty(n, dtype=object)
    clearance = np.empty(n)
    nearest = np.empty(n, dtype=np.int64)
    target = np.full((n, dims), np.nan)
    threat = np.full(n, -1, dtype=np.int64)
    planning = np.full(n, np.nan)
    state = state_from(sc.start, sc.heading, sc.pitch)
    cmd: Command | None = None
    known_idx = np.zeros(0, dtype=np.int64)
    r_cmd = q_cmd = 0.0
    infeasible = 0
    status = "timeout"
    every = max(1, n_steps // 100)
    plan_every = sc.plan_every
    j = 0
    while True:
        t = float(t_arr[j])
        pos = state[:dims]
        states[j] = state
        clearance[j], nearest[j] = world.clearance(pos, t, veh.radius_m)
        if cmd is not None:
            mode[j], target[j] = cmd.mode, cmd.target
            threat[j] = known_idx[cmd.threat] if cmd.threat >= 0 else -1
        else:
            mode[j] = "track"
        if float(np.linalg.norm(pos - final_goal)) < sc.goal_tolerance_m:
            status = "reached"
            break
        if clearance[j] < 0.0:
            status = "collided"
            break
        if j == n_steps:
            break
        while wp < len(route) - 1 and float(np.linalg.norm(pos - route[wp])) < accept:
            wp += 1
        if j % plan_every == 0 or cmd is None:
            tic = time.perf_counter()
            oset, known_idx = observe(world, pos, t, sc, rng)
            ct = math.cos(state[THETA])
            vel = veh.speed_mps * np.array(
                [ct * math.cos(state[PSI]), ct * math.sin(state[PSI]), -math.sin(state[THETA])]
            )[:dims]
            cmd = planner.plan(Observation(
                t=t, position=pos.copy(), velocity=vel, heading=float(state[PSI]),
                pitch=float(state[THETA]), speed=veh.speed_mps, goal=route[wp],
                obstacles=oset, depth_limits=sc.depth_limits_m,
                yaw_rate=float(state[R]), pitch_rate=float(state[Q]),
            ))
            if not cmd.feasible:
                infeasible += 1
            if veh.model != "point":
                psi_d, theta_d = los_angles_fast(
                    pos, np.asarray(cmd.target, dtype=np.float64), cmd.path_psi,
                    cmd.path_theta, sc.tracker.lookahead_m, sc.tracker.lookahead_m,
                )
                theta_d = _depth_guard(theta_d, float(state[2]) if dims == 3 else 0.0,
                                       sc.depth_limits_m)
                psi_d = commit.heading(float(state[PSI]), float(psi_d))
                r_cmd, q_cmd = tracker.step(
                    float(state[PSI]), float(state[THETA]), float(state[R]), float(state[Q]),
                    float(psi_d), float(theta_d),
                )
            planning[j] = time.perf_counter() - tic
            mode[j], target[j] = cmd.mode, cmd.target
            threat[j] = known_idx[cmd.threat] if cmd.threat >= 0 else -1
        if veh.model == "point":
            if cmd.flow is None:
                raise PlannerError(f"{planner.name}: the point vehicle needs Command.flow")
            state = point_step(state, cmd.flow if current is None else cmd.flow + current, dt)
            cmd = None  # the point vehicle re-reads the flow every step
        else:
            state = kinematic_step(
                state, r_cmd, q_cmd, dt, speed=veh.speed_mps, t_yaw=veh.yaw_time_constant_s,
                t_pitch=veh.pitch_time_constant_s, r_max=veh.max_yaw_rate,
                q_max=veh.max_pitch_rate, theta_max=veh.max_pitch, dims=dims, current=current,
            )
        j += 1
        if progress is not None and j % every == 0:
            progress(min(1.0, j / n_steps))
    if progress is not None:
        progress(1.0)
    m = j + 1
    pos_all = states[:m, :dims].copy()
    speed = np.zeros(m)
    if m > 1:
        speed[1:] = np.linalg.norm(np.diff(pos_all, axis=0), axis=1) / dt
        speed[0] = speed[1]
    return EpisodeResult(
        scenario=sc, status=status,  # type: ignore[arg-type]
        t=t_arr[:m].copy(), position=pos_all, psi=states[:m, PSI].copy(),
        theta=states[:m, THETA].copy(), r=states[:m, R].copy(), q=states[:m, Q].copy(),
        speed=speed, mode=mode[:m].astype(str), clearance=clearance[:m].copy(),
        nearest=nearest[:m].copy(), target=target[:m].copy(), threat=threat[:m].copy(),
        planning_s=planning[:m].copy(), infeasible_cycles=infeasible,
    )
