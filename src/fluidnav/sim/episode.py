"""The episode loop (SPEC 11): sense, plan, guide, track, move, record, until an end.

Every planning cycle the scenario's sensor (:mod:`fluidnav.sensing`: ``ideal`` or ``sonar``)
says what the vehicle knows, looking at the truth (:class:`~.world.World`), and the planner
plans on that. Everything random draws from one ``numpy.random.Generator`` seeded by the
scenario (or the ``seed`` argument), so the same scenario and seed give the same trajectory to
the bit. Only ``planning_s`` (wall time) differs between runs.
"""

from __future__ import annotations

import math
import time
import typing
from collections.abc import Callable, Generator

import numpy as np

from .. import tracking
from ..geometry import FloatArray
from ..guidance import PathGuidance, TurnCommitment
from ..obstacles import ObstacleSet
from ..planners.base import Command, Observation, Planner, make_planner
from ..sensing import SensorConfig, make_sensor
from ..sensing.ideal import observe as _observe
from ..tracking import MPCTracker, RateTracker
from ..vehicles import Navigation, make_vehicle
from .config import STALL_PROGRESS_M, Scenario
from .currents import make_current
from .result import EpisodeResult
from .steps import COLLIDED, END, PLAN, REACHED, STALLED, depth_guard, fast_steps, stall_update
from .world import World

__all__ = ["run_episode", "EpisodeStepper", "make_planner", "make_tracker", "observe"]


def make_tracker(scenario: Scenario) -> RateTracker | MPCTracker:
    """The rate tracker the scenario names (MPC or the rate law), for its vehicle, stepping
    every control period: what turns a desired heading and pitch into rate commands."""
    return tracking.make_tracker(scenario.tracker, scenario.dt_s * scenario.control_every,
                                 scenario.vehicle, dims=scenario.dims)


def observe(
    world: World, position: FloatArray, t: float, scenario: Scenario, rng: np.random.Generator
) -> tuple[ObstacleSet, np.ndarray]:
    """What the ideal sensor reports at ``t`` (SPEC 10): planning envelopes within range, with
    noise (:func:`fluidnav.sensing.ideal.observe`; the loop asks the scenario's sensor).

    Returns the set and, for each of its rows, the obstacle's index in the scenario.
    """
    params = scenario.sensor
    if not isinstance(params, SensorConfig):
        params = SensorConfig(range_m=params.range_m)
    return _observe(world, position, t, params, scenario.dims, rng)


def _dist(a: FloatArray, b: FloatArray) -> float:
    """``float(np.linalg.norm(a - b))``, bit for bit (it is ``sqrt(x . x)`` for a vector),
    without its checks: the loop asks it three times a step."""
    x = a - b
    return math.sqrt(x.dot(x))


def _depth_guard(theta_d: float, z: float, limits: tuple[float, float] | None) -> float:
    """Keep the commanded pitch from leaving the depth band (NED: nose-up raises the vehicle;
    :func:`~fluidnav.sim.steps.depth_guard`)."""
    if limits is None:
        return theta_d
    return float(depth_guard(theta_d, z, float(limits[0]), float(limits[1])))


class _Record:
    """The per-step arrays of an episode, preallocated for ``n`` samples."""

    def __init__(self, n: int, state_size: int, dims: int) -> None:
        self.states = np.empty((n, state_size))
        self.mode = np.empty(n, dtype=object)
        self.clearance = np.empty(n)
        self.envelope = np.empty(n)
        self.nearest = np.empty(n, dtype=np.int64)
        self.target = np.full((n, dims), np.nan)
        self.threat = np.full(n, -1, dtype=np.int64)
        self.planning = np.full(n, np.nan)

    def command_span(self, a: int, b: int, cmd: Command, known_idx: np.ndarray) -> None:
        """:meth:`command` of samples ``a`` to ``b - 1``, all under ``cmd``."""
        self.mode[a:b] = cmd.mode
        self.target[a:b] = cmd.target
        self.threat[a:b] = known_idx[cmd.threat] if cmd.threat >= 0 else -1

    def command(self, j: int, cmd: Command | None, known_idx: np.ndarray) -> None:
        """The mode, target and evaded obstacle of sample ``j`` under ``cmd``."""
        if cmd is None:
            self.mode[j] = "track"
            return
        self.command_span(j, j + 1, cmd, known_idx)


class _Episode:
    """One episode's world, vehicle, planner, controller and state, stepped by the loop."""

    def __init__(self, scenario: Scenario, seed: int, fast: bool = True) -> None:
        self.fast = fast
        sc = self.scenario = scenario
        veh = sc.vehicle
        self.rng = np.random.default_rng(seed)
        self.world = World(sc.obstacles, sc.dims, grow_m=veh.radius_m + sc.planner.safety_margin_m)
        self.sensor = make_sensor(sc.sensor, dims=sc.dims, grow_m=self.world.grow_m)
        self.planner = make_planner(sc)
        self.planner.reset(seed=seed)
        self.vehicle = make_vehicle(veh, sc.dims)
        self.controller = self.vehicle.controller(sc.tracker, sc.dt_s * sc.control_every)
        self.controller.reset()
        self.commit = TurnCommitment()
        tr = sc.tracker
        self.guide = PathGuidance(tr.guidance, tr.lookahead_m, dt=sc.dt_s * sc.control_every,
                                  kappa=tr.ilos_kappa, gamma_h=tr.alos_gamma_h,
                                  gamma_v=tr.alos_gamma_v, max_pitch=veh.max_pitch)
        self.route = [np.asarray(p, dtype=np.float64) for p in sc.route]
        # a waypoint is passed within the look-ahead, or half the tightest turning radius for
        # a vehicle that turns wider (REMUS 100: 10 m; closer, it would circle the waypoint)
        self.accept = max(sc.goal_tolerance_m, sc.tracker.lookahead_m, 0.5 * veh.turn_radius_m)
        self.wp = 0
        self.current = make_current(sc.current if sc.current is not None else sc.current_mps,
                                    sc.dims)
        self.state = self.vehicle.initial_state(sc.start, sc.heading, sc.pitch)
        self.cmd: Command | None = None
        self.known_idx = np.zeros(0, dtype=np.int64)
        self.u: typing.Any = None
        self.infeasible = 0
        self.reason = ""
        self._last: tuple[FloatArray, float, float, int] | None = None  # position, t, clearance
        # the distance to the current goal, since when, which goal, the least distance to it
        self._stall = np.array([math.inf, 0.0, -1.0, math.inf])

    def stalled(self, pos: FloatArray, t: float) -> bool:
        """No progress (:data:`STALL_PROGRESS_M` nearer to the current goal than ever) for
        ``stall_s``?"""
        return bool(stall_update(self._stall, _dist(pos, self.route[self.wp]), t, self.wp,
                                 STALL_PROGRESS_M, self.scenario.stall_s))

    def stall_reason(self, rec: _Record, j: int, pos: FloatArray, t: float) -> str:
        """What blocks a stalled run: the solids it was pressed against while it made no
        progress (or the planning envelope its goal lies in)."""
        sc = self.scenario
        since = float(self._stall[1])
        goal = self.route[self.wp]
        what = "the goal" if self.wp == len(self.route) - 1 else f"waypoint {self.wp}"
        text = (f"no progress towards {what} for {t - since:.0f} s "
                f"({float(np.linalg.norm(pos - goal)):.1f} m from it, at best {self._stall[3]:.1f} "
                "m)")
        ids = self.world.ids
        inside = [ids[k] for k in self.world.existing(t)
                  if float(self.world.planning[k].gamma(goal, t)) < 1.0]
        if inside:
            return text + f"; {what} is inside the planning envelope of {_names(inside)}"
        j0 = max(0, int(round(since / sc.dt_s)))
        near = sc.vehicle.radius_m + sc.planner.safety_margin_m + 3.0
        least: dict[int, float] = {}
        for k, c in zip(rec.nearest[j0 : j + 1], rec.clearance[j0 : j + 1], strict=True):
            if k >= 0 and c < near:
                least[int(k)] = min(least.get(int(k), math.inf), float(c))
        if not least:
            return text + f"; no obstacle within {near:g} m of it: the flow stalls in open water"
        return text + "; blocked by " + _names([ids[k] for k in sorted(least,
                                                                        key=lambda k: least[k])])

    def measure(self, rec: _Record, j: int, t: float, pos: FloatArray) -> float:
        """Clearance of sample ``j`` (to the solids, the least along the step that ends there)
        and to the envelopes (at the sample); returns when the step first touched a solid
        (NaN: it did not)."""
        clear, k, rec.envelope[j], sw = self.world.sample(pos, t, self.scenario.vehicle.radius_m,
                                                          self._last)
        contact = math.nan
        rec.clearance[j], rec.nearest[j] = clear, k
        if sw is not None:
            if sw.clearance < clear:
                rec.clearance[j], rec.nearest[j] = sw.clearance, sw.obstacle
            contact = sw.contact_t
        self._last = (pos.copy(), t, clear, k)
        return contact

    def current_at(self, position: FloatArray, t: float) -> FloatArray | None:
        """The water's velocity at ``position`` and ``t`` (None: still water)."""
        return None if self.current is None else self.current.at(position, t)

    def observation(self, t: float, nav: Navigation,
                    current: FloatArray | None = None) -> Observation:
        """Sense at ``t``: what the planner is given (the rows' scenario indices are kept), told
        the ``current`` at the vehicle."""
        sc = self.scenario
        sensed = self.sensor.sense(self.world, nav, t, self.rng)
        oset, self.known_idx = sensed.obstacles, sensed.index
        return Observation(
            t=t, position=nav.position.copy(), velocity=nav.velocity, heading=nav.heading,
            pitch=nav.pitch, speed=nav.speed, goal=self.route[self.wp], obstacles=oset,
            depth_limits=sc.depth_limits_m, yaw_rate=nav.yaw_rate, pitch_rate=nav.pitch_rate,
            current=None if current is None else current.copy(),
        )

    def planned(self, cmd: Command, rec: _Record, j: int) -> Command:
        """The command answering the last observation, recorded for sample ``j``."""
        if not cmd.feasible:
            self.infeasible += 1
        rec.command(j, cmd, self.known_idx)
        return cmd

    def control(self, nav: Navigation, cmd: Command) -> typing.Any:
        """Line of sight to the command's target, then the controller's actuator command."""
        psi_d = theta_d = 0.0
        if not self.vehicle.follows_flow:
            sc = self.scenario
            pos = nav.position
            psi_d, theta_d = self.guide.angles(
                pos, np.asarray(cmd.target, dtype=np.float64), cmd.path_psi, cmd.path_theta,
                np.asarray(cmd.direction, dtype=np.float64),
            )
            theta_d = _depth_guard(theta_d, float(pos[2]) if sc.dims == 3 else 0.0,
                                   sc.depth_limits_m)
            psi_d = self.commit.heading(nav.heading, float(psi_d))
        return self.controller.step(nav, float(psi_d), float(theta_d), cmd)

    def advance_route(self, pos: FloatArray) -> None:
        """Move to the next waypoint once within acceptance of the current one."""
        route = self.route
        while self.wp < len(route) - 1 and _dist(pos, route[self.wp]) < self.accept:
            self.wp += 1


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
        Ends ``collided`` when the vehicle touches a solid (at a sample or between two: the
        motion between samples is checked, :meth:`World.sweep`), ``reached`` within
        ``goal_tolerance_m`` of the goal, ``stalled`` when it has come no nearer to its current
        goal (by :data:`~fluidnav.sim.config.STALL_PROGRESS_M`) for ``stall_s``, or ``timeout``
        at ``t_max_s``; ``reason`` says why, for all but ``reached``.

    Examples
    --------
    >>> res = run_episode(Scenario(t_max_s=100.0))
    >>> res.status, round(float(res.t[-1]), 1)
    ('reached', 66.0)
    """
    stepper = EpisodeStepper(scenario, seed=seed, progress=progress)
    while (ob := stepper.observation) is not None:
        stepper.step(stepper.planner.plan(ob))
    return typing.cast(EpisodeResult, stepper.result)


class EpisodeStepper:
    """:func:`run_episode` driven from outside, one planning cycle at a time.

    At every planning cycle the episode stops with the :class:`Observation` the planner would
    be given (:attr:`observation`); :meth:`step` answers it with a :class:`Command` and runs
    the simulation on to the next cycle. Answering each with ``stepper.planner.plan`` is
    :func:`run_episode` itself, to the bit (it is how :func:`run_episode` runs); a learning
    environment (:mod:`fluidnav.export.gym`) answers with its agent's command instead.

    Parameters
    ----------
    scenario : Scenario
    seed : int, optional
        Overrides ``scenario.seed``.
    progress : callable, optional
        As for :func:`run_episode`.
    compiled_steps : bool
        Run the steps between two planning cycles as one compiled call where every part of
        them has a compiled form (:mod:`fluidnav.sim.steps`; the same numbers to the bit).
        False runs them in Python, as a check of that.

    Attributes
    ----------
    observation : Observation or None
        What the planner sees now; None once the episode has ended.
    result : EpisodeResult or None
        The episode, once it has ended.

    Examples
    --------
    >>> sc = Scenario(t_max_s=100.0)
    >>> stepper = EpisodeStepper(sc)
    >>> ob = stepper.observation
    >>> ob.t, stepper.planner.name
    (0.0, 'hybrid')
    >>> while ob is not None:
    ...     ob = stepper.step(stepper.planner.plan(ob))
    >>> res = stepper.result
    >>> res.status, bool((res.position == run_episode(sc).position).all())
    ('reached', True)
    """

    def __init__(self, scenario: Scenario, *, seed: int | None = None,
                 progress: Callable[[float], None] | None = None,
                 compiled_steps: bool = True) -> None:
        self.episode = _Episode(scenario, scenario.seed if seed is None else seed,
                                fast=compiled_steps)
        self._steps = _steps(self.episode, progress)
        self.observation: Observation | None = None
        self.result: EpisodeResult | None = None
        self._resume(None)

    @property
    def scenario(self) -> Scenario:
        """What is run."""
        return self.episode.scenario

    @property
    def planner(self) -> Planner:
        """The scenario's planner (reset with the episode's seed)."""
        return self.episode.planner

    @property
    def world(self) -> World:
        """The truth: every obstacle, where it is at any time."""
        return self.episode.world

    def step(self, command: Command) -> Observation | None:
        """Answer :attr:`observation` with ``command``; returns the next observation (None:
        the episode has ended, see :attr:`result`)."""
        if self.observation is None:
            raise RuntimeError("step: the episode has ended")
        self._resume(command)
        return self.observation

    def _resume(self, command: Command | None) -> None:
        try:
            self.observation = (next(self._steps) if command is None
                                else self._steps.send(command))
        except StopIteration as end:
            self.observation, self.result = None, end.value


def _steps(ep: _Episode, progress: Callable[[float], None] | None
           ) -> Generator[Observation, Command, EpisodeResult]:
    """The loop of one episode: yields each planning cycle's observation, is sent the command
    that answers it, and returns the result."""
    sc = ep.scenario
    dt = sc.dt_s
    n_steps = int(math.floor(sc.t_max_s / dt + 1e-9))
    t_arr = dt * np.arange(n_steps + 1, dtype=np.float64)
    rec = _Record(n_steps + 1, ep.state.shape[0], sc.dims)
    final_goal = ep.route[-1]
    status = "timeout"
    every = max(1, n_steps // 100)
    plan_every, control_every = sc.plan_every, sc.control_every
    follows = ep.vehicle.follows_flow
    fast = fast_steps(ep, rec, t_arr, n_steps) if ep.fast else None
    j = 0
    compiled: tuple[int, int, float] | None = None  # where the compiled steps stopped
    while True:
        if compiled is not None:
            j, what, contact = compiled
            compiled = None
            t = float(t_arr[j])
            nav = ep.vehicle.navigation(ep.state)
            pos = nav.position
        else:
            t = float(t_arr[j])
            rec.states[j] = ep.state
            nav = ep.vehicle.navigation(ep.state)
            pos = nav.position
            contact = ep.measure(rec, j, t, pos)
            rec.command(j, ep.cmd, ep.known_idx)
            what = _checked(ep, rec, j, t, pos, final_goal, n_steps)
        if what == COLLIDED:
            status = "collided"
            ep.reason = _contact_reason(sc, rec, j, contact)
            break
        if what == REACHED:
            status = "reached"
            break
        if what == STALLED:
            status = "stalled"
            ep.reason = ep.stall_reason(rec, j, pos, t)
            break
        if what == END:
            break
        planned = j % plan_every == 0 or ep.cmd is None
        current = ep.current_at(pos, t)
        tic = time.perf_counter()
        if planned:
            ep.cmd = ep.planned((yield ep.observation(t, nav, current)), rec, j)
        cmd = typing.cast(Command, ep.cmd)
        if fast is not None:  # this step's control and RK4 step, and on to the next cycle,
            if planned:       # compiled (the same numbers)
                rec.planning[j] = time.perf_counter() - tic
            j0 = j
            compiled = fast.run(j)
            if progress is not None:
                for i in range(j0 + 1, compiled[0] + 1):
                    if i % every == 0:
                        progress(min(1.0, i / n_steps))
            continue
        if j % control_every == 0 or ep.u is None or follows:
            ep.u = ep.control(nav, cmd)
        if planned:
            rec.planning[j] = time.perf_counter() - tic
        ep.state = ep.vehicle.step(ep.state, ep.u, dt, current)
        if follows:
            ep.cmd = None  # the point vehicle re-reads the flow every step
        j += 1
        if progress is not None and j % every == 0:
            progress(min(1.0, j / n_steps))
    if progress is not None:
        progress(1.0)
    if status == "timeout":
        gap = float(np.linalg.norm(ep.vehicle.navigation(ep.state).position - final_goal))
        ep.reason = f"t_max_s ({sc.t_max_s:g} s) passed {gap:.1f} m from the goal"
    return _result(sc, status, ep, rec, t_arr, j + 1)


def _checked(ep: _Episode, rec: _Record, j: int, t: float, pos: FloatArray,
             final_goal: FloatArray, n_steps: int) -> int:
    """The checks of sample ``j``, in order: collided, reached, stalled, the last step
    (:mod:`fluidnav.sim.steps`' codes); else the route moves on (``PLAN``: go on)."""
    if rec.clearance[j] < 0.0:
        return COLLIDED
    if _dist(pos, final_goal) < ep.scenario.goal_tolerance_m:
        return REACHED
    if ep.stalled(pos, t):
        return STALLED
    if j == n_steps:
        return END
    ep.advance_route(pos)
    return PLAN


def _names(ids: list[str], most: int = 4) -> str:
    """``'a', 'b' and 3 more``."""
    shown = ", ".join(repr(i) for i in ids[:most])
    return shown + (f" and {len(ids) - most} more" if len(ids) > most else "")


def _contact_reason(sc: Scenario, rec: _Record, j: int, contact_t: float) -> str:
    """Which solid the vehicle touched, and when."""
    k = int(rec.nearest[j])
    name = (sc.obstacles[k].id or f"obstacle{k}") if k >= 0 else "an obstacle"
    when = contact_t if math.isfinite(contact_t) else float(j * sc.dt_s)
    between = " (between samples)" if math.isfinite(contact_t) and contact_t < j * sc.dt_s else ""
    return f"touched {name!r} at t = {when:.2f} s{between}"


def _result(sc: Scenario, status: str, ep: _Episode, rec: _Record, t_arr: FloatArray,
            m: int) -> EpisodeResult:
    """The first ``m`` samples of ``rec`` as the episode's result."""
    poses = ep.vehicle.poses(rec.states[:m])
    speed = np.zeros(m)
    if m > 1:
        speed[1:] = np.linalg.norm(np.diff(poses.position, axis=0), axis=1) / sc.dt_s
        speed[0] = speed[1]
    return EpisodeResult(
        scenario=sc, status=status,  # type: ignore[arg-type]
        t=t_arr[:m].copy(), position=poses.position, psi=poses.psi, theta=poses.theta,
        r=poses.r, q=poses.q, speed=speed, mode=rec.mode[:m].astype(str),
        clearance=rec.clearance[:m].copy(), envelope_clearance=rec.envelope[:m].copy(),
        nearest=rec.nearest[:m].copy(), reason=ep.reason,
        target=rec.target[:m].copy(), threat=rec.threat[:m].copy(),
        planning_s=rec.planning[:m].copy(), infeasible_cycles=ep.infeasible,
        extra=ep.vehicle.columns(rec.states[:m]), sensing=ep.sensor.record(),
    )
