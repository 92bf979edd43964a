"""Gymnasium environments: an agent in place of fluidnav's rolling optimiser or planner.

Importing this module registers two environments (``pip install 'fluidnav[gym]'``)::

    import gymnasium as gym
    import fluidnav.export.gym  # noqa: F401  (registers the environments)

    env = gym.make("fluidnav/Encounter-v0")                    # a random encounter per reset
    env = gym.make("fluidnav/Scenario-v0", scenario="harbour", action="heading")

(or in one line, ``gym.make("fluidnav.export.gym:fluidnav/Encounter-v0")``).

Each environment steps the episode loop itself (:class:`~fluidnav.sim.episode.EpisodeStepper`):
one step is one planning cycle (``dt_plan_s``, by default the scenario's: every 0.1 s). The
agent answers the observation the planner would have been given:

- ``action="flow"`` (default): the agent retunes the flow's coefficients every cycle, as the
  rolling optimiser does (the IIFDS-with-reinforcement-learning set-up); the action in
  ``[-1, 1]^3`` maps linearly onto ``rho0`` and ``sigma0`` within the scenario's
  ``planner.rolling`` bounds and onto ``theta`` in ``[-pi, pi]`` (in 2-D, the side ``tau`` is
  the sign of the third component, + for >= 0). The planner (``planner="ifds"``, the flow
  alone, or ``"hybrid"`` with the cone layer and turn check) then plans with them, rolling
  optimiser off.
- ``action="heading"``: the agent is the planner: ``[-1, 1]^2`` (``[-1, 1]`` in 2-D) commands
  the heading ``bearing to the goal + pi a0`` and the pitch ``elevation to the goal +
  max_pitch a1`` (clipped to the vehicle's pitch limit), which line of sight and the tracker
  follow; zero steers straight at the goal.

The observation (a float32 Box of fixed size, :attr:`FluidnavEnv.observation_names`) is what
the planner sees, relative to the vehicle, NED: the goal, the vehicle's velocity, heading,
pitch and body rates, its depth and the room to the depth limits (3-D), then the
``max_obstacles`` nearest obstacles the sensor reports (nearest first by the distance to their
bounding spheres), each as present (1 or 0), centre, velocity, semi-axes and bounding radius
of its planning envelope; unused slots are zeros. Values are clipped to the Box.

The reward of a step is the progress towards the goal divided by the distance the vehicle
covers in a cycle at cruise speed (at most about 1), plus ``reached_reward`` on reaching the
goal and minus ``collision_penalty`` on a collision (both end the episode: ``terminated``);
``t_max_s`` ends it as ``truncated``.

A seeded reset reproduces a run: the same seed gives the same scenario (an encounter is drawn
from the environment's generator) and the same episode seed, and the same actions then give
the same trajectory to the bit; :attr:`FluidnavEnv.result` is the episode's
:class:`~fluidnav.sim.result.EpisodeResult` once it ends, and :attr:`FluidnavEnv.scenario`
what was run, so ``fluidnav.run_episode(env.unwrapped.scenario, seed=env.unwrapped.episode_seed)``
runs the same episode with the scenario's own planner deciding.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FluidnavError, ScenarioError
from ..flow import FlowParams
from ..numbers import clean_float
from ..planners.base import Command, Observation
from ..sim.config import Scenario
from ..sim.episode import EpisodeStepper
from ..sim.result import EpisodeResult

try:
    import gymnasium
    from gymnasium import spaces
except ModuleNotFoundError:  # pragma: no cover - the extra is missing
    raise FluidnavError("fluidnav.export.gym needs gymnasium: pip install "
                        "'fluidnav[gym]'") from None

__all__ = ["FluidnavEnv", "ScenarioEnv", "EncounterEnv", "ENV_IDS", "register_envs"]

ENV_IDS = ("fluidnav/Scenario-v0", "fluidnav/Encounter-v0")
"""The registered environments."""

_POS, _VEL, _RATE, _SIZE = 1e4, 100.0, 10.0, 1e4  # the Box's bounds: m, m/s, rad/s, m
_ACTIONS = ("flow", "heading")


def _flow_planner(planner: Any) -> Any:
    """The planner (or the one it wraps) that holds the flow's coefficients (``.flow``)."""
    p = planner
    while not isinstance(getattr(p, "flow", None), FlowParams):
        p = getattr(p, "base", None)
        if p is None:
            raise ScenarioError(f"planner: {planner.name!r} has no flow coefficients for the "
                                "agent to retune (use ifds or hybrid, or action='heading')")
    return p


class FluidnavEnv(gymnasium.Env):
    """An avoidance episode stepped one planning cycle at a time (see the module).

    Parameters
    ----------
    action : {"flow", "heading"}
        Retune the flow's coefficients, or command heading and pitch.
    planner : str
        With ``action="flow"``: the planner that flies the coefficients (``ifds``: the flow
        alone; ``hybrid``: with the cone layer). Its rolling optimiser is off.
    max_obstacles : int
        Obstacle slots in the observation.
    dt_plan_s : float, optional
        The planning cycle (one step), s; default the scenario's.
    reached_reward, collision_penalty : float
        Added to, and taken from, the last step's reward.

    Attributes
    ----------
    scenario : Scenario
        What the current episode runs (the planner as the environment flies it).
    episode_seed : int
        The current episode's seed (sensor noise, planner): the seed given to ``reset``, or
        one drawn from the environment's generator.
    result : EpisodeResult or None
        The episode once it has ended.
    observation_names : list of str
        What each entry of an observation is.

    Examples
    --------
    >>> import gymnasium as gym
    >>> env = gym.make("fluidnav/Encounter-v0", dims=2)
    >>> obs, info = env.reset(seed=1)
    >>> obs.shape, env.action_space.shape, info["status"]
    ((70,), (3,), 'running')
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> info["t_s"], terminated, truncated
    (0.1, False, False)
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, *, action: str = "flow", planner: str = "ifds", max_obstacles: int = 8,
                 dt_plan_s: float | None = None, reached_reward: float = 100.0,
                 collision_penalty: float = 100.0, dims: int = 3) -> None:
        if action not in _ACTIONS:
            raise ScenarioError(f"action: must be one of {', '.join(_ACTIONS)}, got {action!r}")
        if not (isinstance(max_obstacles, int) and 0 <= max_obstacles <= 100):
            raise ScenarioError(f"max_obstacles: must be an integer from 0 to 100, got "
                                f"{max_obstacles!r}")
        self.action, self.planner_name, self.max_obstacles = action, planner, max_obstacles
        self.dt_plan_s, self.dims = dt_plan_s, dims
        self.reached_reward, self.collision_penalty = reached_reward, collision_penalty
        n_act = 3 if action == "flow" else dims - 1
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
        self.observation_names, low, high = _layout(dims, max_obstacles)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._low, self._high = low.astype(np.float64), high.astype(np.float64)
        self.scenario: Scenario | None = None
        self.episode_seed: int | None = None
        self.result: EpisodeResult | None = None
        self._stepper: EpisodeStepper | None = None
        self._obs: Observation | None = None

    # -- what an episode runs (the subclasses choose) -----------------------------------------

    def _draw(self, rng: np.random.Generator) -> Scenario:  # pragma: no cover - abstract
        raise NotImplementedError

    def _prepare(self, sc: Scenario) -> Scenario:
        """The scenario as the environment runs it: its planning cycle, and in ``flow`` mode
        the chosen planner with the rolling optimiser off."""
        if sc.dims != self.dims:
            raise ScenarioError(f"dims: the environment is {self.dims}-D, the scenario "
                                f"{sc.name!r} is {sc.dims}-D")
        if self.dt_plan_s is not None:
            sc = replace(sc, dt_plan_s=self.dt_plan_s)
        if self.action == "flow":
            p = sc.planner
            sc = replace(sc, planner=replace(p, name=self.planner_name, options=None,
                                             rolling=replace(p.rolling, enabled=False)))
        return sc

    # -- the Gymnasium API --------------------------------------------------------------------

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; with ``seed``, the same episode every time."""
        super().reset(seed=seed)
        rng = self.np_random
        self.scenario = self._prepare(self._draw(rng))
        self.episode_seed = int(rng.integers(2**31 - 1)) if seed is None else int(seed)
        self.result = None
        self._stepper = EpisodeStepper(self.scenario, seed=self.episode_seed)
        if self.action == "flow":
            _flow_planner(self._stepper.planner)  # fails early for a planner without one
        self._obs = self._stepper.observation
        if self._obs is None:  # over before the first cycle (started at the goal)
            self.result = self._stepper.result
        return self._vector(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One planning cycle answered by ``action``."""
        if self._stepper is None or self._obs is None:
            raise FluidnavError("step: call reset() first (the episode has ended)")
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), -1.0, 1.0)
        if a.shape != self.action_space.shape:
            raise ScenarioError(f"action: must have shape {self.action_space.shape}, got "
                                f"{np.shape(action)}")
        ob, sc = self._obs, self.scenario
        assert sc is not None  # (set by reset)
        if self.action == "flow":
            base = _flow_planner(self._stepper.planner)
            base.flow = self.decode(a)
            cmd = self._stepper.planner.plan(ob)
        else:
            cmd = self._heading_command(ob, a)
        before = float(np.linalg.norm(ob.goal - ob.position))
        self._obs = self._stepper.step(cmd)
        if self._obs is None:
            self.result = self._stepper.result
        pos = self._position()
        reward = (before - float(np.linalg.norm(ob.goal - pos))) / (
            sc.vehicle.speed_mps * sc.dt_s * sc.plan_every)
        status = "running" if self.result is None else self.result.status
        if status == "reached":
            reward += self.reached_reward
        elif status == "collided":
            reward -= self.collision_penalty
        terminated = status in ("reached", "collided")
        truncated = status in ("timeout", "stalled")  # ended by a time rule, not by the state
        return self._vector(), float(reward), terminated, truncated, self._info(cmd.mode)

    # -- actions --------------------------------------------------------------------------------

    def decode(self, action: Any) -> FlowParams:
        """The flow's coefficients an action in ``flow`` mode stands for."""
        assert self.scenario is not None and self._stepper is not None
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), -1.0, 1.0)
        b = self.scenario.planner.rolling
        u = 0.5 * (a + 1.0)
        rho0 = b.rho0_bounds[0] + float(u[0]) * (b.rho0_bounds[1] - b.rho0_bounds[0])
        sigma0 = b.sigma0_bounds[0] + float(u[1]) * (b.sigma0_bounds[1] - b.sigma0_bounds[0])
        base = _flow_planner(self._stepper.planner).flow
        if self.dims == 2:
            return base.replace(rho0=rho0, sigma0=sigma0, tau=1.0 if a[2] >= 0.0 else -1.0)
        return base.replace(rho0=rho0, sigma0=sigma0, theta=math.pi * float(a[2]))

    def _heading_command(self, ob: Observation, a: np.ndarray) -> Command:
        """Heading (and pitch) relative to the line to the goal, as a command to track."""
        sc = self.scenario
        assert sc is not None
        rel = np.asarray(ob.goal, dtype=np.float64) - ob.position
        psi = math.atan2(rel[1], rel[0]) + math.pi * float(a[0])
        psi = math.atan2(math.sin(psi), math.cos(psi))
        theta = 0.0
        if self.dims == 3:
            lim = sc.vehicle.max_pitch
            elevation = math.atan2(-rel[2], math.hypot(rel[0], rel[1]))
            theta = min(lim, max(-lim, elevation + lim * float(a[1])))
            direction = np.array([math.cos(theta) * math.cos(psi),
                                  math.cos(theta) * math.sin(psi), -math.sin(theta)])
        else:
            direction = np.array([math.cos(psi), math.sin(psi)])
        target = ob.position + sc.tracker.lookahead_m * direction
        return Command(direction=direction, target=target, path_psi=psi, path_theta=theta,
                       mode="track", flow=ob.speed * direction)

    # -- observations ---------------------------------------------------------------------------

    def _position(self) -> np.ndarray:
        if self._obs is not None:
            return np.asarray(self._obs.position, dtype=np.float64)
        assert self.result is not None
        return np.asarray(self.result.position[-1], dtype=np.float64)

    def _final_observation(self) -> Observation:
        """What the sensor reports at the episode's last sample (for the last step's obs)."""
        assert self._stepper is not None and self.result is not None
        ep = self._stepper.episode
        return ep.observation(float(self.result.t[-1]), ep.vehicle.navigation(ep.state))

    def _vector(self) -> np.ndarray:
        ob = self._obs if self._obs is not None else self._final_observation()
        return _encode(ob, self.dims, self.max_obstacles, self._low, self._high)

    def _info(self, mode: str = "track") -> dict[str, Any]:
        """Plain values only (they are compared for determinism): time (12 significant
        digits), status, the mode of the last command, clearance."""
        assert self._stepper is not None and self.scenario is not None
        if self.result is not None:
            r = self.result
            return {"t_s": clean_float(r.t[-1]), "status": r.status, "mode": str(r.mode[-1]),
                    "clearance_m": float(r.clearance[-1])}
        ob = self._obs
        assert ob is not None
        clearance, _ = self._stepper.world.clearance(ob.position, ob.t,
                                                     self.scenario.vehicle.radius_m)
        return {"t_s": clean_float(ob.t), "status": "running", "mode": mode,
                "clearance_m": float(clearance)}


def _layout(dims: int, k: int) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Names and bounds of the observation's entries."""
    axes = "xyz"[:dims]
    names: list[str] = [f"goal_{a}_m" for a in axes] + [f"v_{a}_mps" for a in axes]
    lo: list[float] = [-_POS] * dims + [-_VEL] * dims
    hi: list[float] = [_POS] * dims + [_VEL] * dims
    angles = ["heading_rad", "pitch_rad"] if dims == 3 else ["heading_rad"]
    rates = ["yaw_rate_rps", "pitch_rate_rps"] if dims == 3 else ["yaw_rate_rps"]
    names += angles + rates
    lo += [-math.pi] * len(angles) + [-_RATE] * len(rates)
    hi += [math.pi] * len(angles) + [_RATE] * len(rates)
    if dims == 3:
        names += ["depth_m", "above_min_depth_m", "below_max_depth_m"]
        lo += [-_POS] * 3
        hi += [_POS] * 3
    for j in range(k):
        names += [f"obs{j}_present"] + [f"obs{j}_{a}_m" for a in axes] + [
            f"obs{j}_v_{a}_mps" for a in axes] + [f"obs{j}_axis_{a}_m" for a in axes] + [
            f"obs{j}_radius_m"]
        lo += [0.0] + [-_POS] * dims + [-_VEL] * dims + [0.0] * (dims + 1)
        hi += [1.0] + [_POS] * dims + [_VEL] * dims + [_SIZE] * (dims + 1)
    return names, np.array(lo, dtype=np.float32), np.array(hi, dtype=np.float32)


def _encode(ob: Observation, dims: int, k: int, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """An Observation as the fixed-size vector of :func:`_layout`."""
    from ..geometry.radius import bounding_radius

    pos = np.asarray(ob.position, dtype=np.float64)
    v: list[float] = [*(np.asarray(ob.goal) - pos), *np.asarray(ob.velocity), ob.heading]
    if dims == 3:
        v += [ob.pitch, ob.yaw_rate, ob.pitch_rate]
        zmin, zmax = ob.depth_limits if ob.depth_limits is not None else (-_POS, _POS)
        v += [pos[2], pos[2] - zmin, zmax - pos[2]]
    else:
        v += [ob.yaw_rate]
    oset = ob.obstacles
    rows = []
    for i in range(len(oset)):
        radius = float(bounding_radius(oset.semi_axes[i], oset.exponents[i]))
        rel = oset.centers[i] - pos
        rows.append((float(np.linalg.norm(rel)) - radius, i, rel, radius))
    rows.sort(key=lambda r: (r[0], r[1]))
    for _, i, rel, radius in rows[:k]:
        v += [1.0, *rel, *oset.velocities[i], *oset.semi_axes[i], radius]
    v += [0.0] * ((k - min(k, len(rows))) * (3 * dims + 2))
    return np.clip(np.array(v, dtype=np.float64), low, high).astype(np.float32)


class ScenarioEnv(FluidnavEnv):
    """A scenario (or one of several, drawn at each reset) per episode.

    Parameters
    ----------
    scenario : str, Path, Scenario or a sequence of them
        A built-in name, a scenario file, or a Scenario; with several, each reset draws one
        from the environment's generator.
    **kwargs
        See :class:`FluidnavEnv`.
    """

    def __init__(self, scenario: str | Path | Scenario | Sequence[str | Path | Scenario] = (
            "crossing"), **kwargs: Any) -> None:
        from ..scenarios.load import load_scenario

        items = [scenario] if isinstance(scenario, str | Path | Scenario) else list(scenario)
        if not items:
            raise ScenarioError("scenario: give at least one scenario, got none")
        self.scenarios = [s if isinstance(s, Scenario) else load_scenario(s).scenario
                          for s in items]
        dims = {s.dims for s in self.scenarios}
        if len(dims) > 1:
            raise ScenarioError("scenario: all must have the same dims, got 2-D and 3-D ones")
        super().__init__(dims=dims.pop(), **kwargs)

    def _draw(self, rng: np.random.Generator) -> Scenario:
        if len(self.scenarios) == 1:
            return self.scenarios[0]
        return self.scenarios[int(rng.integers(len(self.scenarios)))]


class EncounterEnv(FluidnavEnv):
    """A random encounter per episode (:func:`fluidnav.scenarios.generate.moving_encounter`):
    one to five moving obstacles on collision courses, and ``rocks`` static ones.

    Parameters
    ----------
    dims : int
        2 or 3.
    rocks : int
        Static obstacles along the track.
    **kwargs
        See :class:`FluidnavEnv`.
    """

    def __init__(self, *, dims: int = 3, rocks: int = 0, **kwargs: Any) -> None:
        if dims not in (2, 3):
            raise ScenarioError(f"dims: must be 2 or 3, got {dims!r}")
        self.rocks = rocks
        super().__init__(dims=dims, **kwargs)

    def _draw(self, rng: np.random.Generator) -> Scenario:
        from ..scenarios.generate import moving_encounter

        return moving_encounter(rng, dims=self.dims, rocks=self.rocks)


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (done on import; a second call changes
    nothing)."""
    for env_id, cls in zip(ENV_IDS, ("ScenarioEnv", "EncounterEnv"), strict=True):
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=f"{__name__}:{cls}")


register_envs()
