"""The Gymnasium environments: Gymnasium's own checker, seeded resets that reproduce a run, the
observation the planner sees, and the actions."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the [gym] extra (gymnasium) is not installed")
env_checker = pytest.importorskip("gymnasium.utils.env_checker", reason="gymnasium's checker")

from fluidnav.errors import ScenarioError  # noqa: E402
from fluidnav.export import gym as fgym  # noqa: E402
from fluidnav.obstacles import sphere  # noqa: E402
from fluidnav.sim.config import Scenario  # noqa: E402
from fluidnav.sim.episode import run_episode  # noqa: E402


@pytest.mark.parametrize(("env_id", "kwargs"), [
    ("fluidnav/Scenario-v0", {"scenario": "crossing"}),
    ("fluidnav/Scenario-v0", {"scenario": "planar", "action": "heading"}),
    ("fluidnav/Encounter-v0", {"planner": "hybrid", "max_obstacles": 4}),
    ("fluidnav/Encounter-v0", {"dims": 2, "rocks": 2, "action": "heading"}),
])
def test_gymnasiums_checker_passes(env_id: str, kwargs: dict) -> None:
    """check_env: spaces, reset and step, seeding, determinism; any warning it gives fails the
    test (pytest turns warnings into errors)."""
    env = gym.make(env_id, **kwargs)
    env_checker.check_env(env.unwrapped)
    assert env.unwrapped.observation_space.shape == (len(env.unwrapped.observation_names),)


def _encode_flow(sc: Scenario) -> np.ndarray:
    """The action that stands for the scenario's own coefficients (rho0, sigma0, theta)."""
    b, f = sc.planner.rolling, sc.planner.flow
    return np.array([
        2 * (f.rho0 - b.rho0_bounds[0]) / (b.rho0_bounds[1] - b.rho0_bounds[0]) - 1,
        2 * (f.sigma0 - b.sigma0_bounds[0]) / (b.sigma0_bounds[1] - b.sigma0_bounds[0]) - 1,
        f.theta / math.pi,
    ], dtype=np.float32)


def _episode(env, seed: int, actions) -> tuple:
    obs, _ = env.reset(seed=seed)
    observations, rewards, done, k = [obs], [], False, 0
    while not done:
        obs, reward, terminated, truncated, _ = env.step(actions(k, obs))
        observations.append(obs)
        rewards.append(reward)
        done, k = terminated or truncated, k + 1
    return env.unwrapped.result, np.array(observations), np.array(rewards)


def test_a_seeded_reset_reproduces_the_run_of_fluidnav_itself() -> None:
    """Holding the scenario's own coefficients, the environment's episode is run_episode of
    the same scenario (the flow alone, those coefficients) and seed, to the bit; the same
    seed and actions give the same episode again."""
    env = gym.make("fluidnav/Scenario-v0", scenario="crossing")
    u = env.unwrapped
    u.reset(seed=3)
    action = _encode_flow(u.scenario)
    result, obs, rewards = _episode(env, 3, lambda k, o: action)
    assert u.episode_seed == 3 and result.status == "reached"
    held = u.decode(action)
    assert held.rho0 == pytest.approx(1.0, abs=1e-6) and held.sigma0 == pytest.approx(1.0,
                                                                                      abs=1e-6)
    sc = replace(u.scenario, planner=replace(u.scenario.planner, flow=held))
    assert sc.planner.name == "ifds" and not sc.planner.rolling.enabled
    alone = run_episode(sc, seed=3)
    for name in ("t", "position", "psi", "theta", "r", "q", "mode", "threat"):
        np.testing.assert_array_equal(getattr(result, name), getattr(alone, name), err_msg=name)
    assert len(obs) == len(result)  # one step per planning cycle (every sample here)
    again, obs2, rewards2 = _episode(env, 3, lambda k, o: action)
    np.testing.assert_array_equal(again.position, result.position)
    np.testing.assert_array_equal(obs2, obs)
    np.testing.assert_array_equal(rewards2, rewards)
    assert rewards[-1] > 100.0  # the goal's reward at the end
    # progress, in cruise steps: it adds up to the distance made good towards the goal
    sc = u.scenario
    made_good = float(np.linalg.norm(np.subtract(sc.goal, sc.start)) - np.linalg.norm(
        np.subtract(sc.goal, result.position[-1])))
    assert float(np.sum(rewards)) - 100.0 == pytest.approx(
        made_good / (sc.vehicle.speed_mps * sc.dt_s), rel=1e-9)
    assert np.all(rewards[:-1] <= 1.0 + 1e-9)


def test_encounters_are_drawn_from_the_seed() -> None:
    env = gym.make("fluidnav/Encounter-v0", action="heading", dt_plan_s=0.5)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, size=(2000, 2)).astype(np.float32)
    first, obs1, _ = _episode(env, 11, lambda k, o: actions[k])
    scene = env.unwrapped.scenario
    second, obs2, _ = _episode(env, 11, lambda k, o: actions[k])
    assert env.unwrapped.scenario == scene
    np.testing.assert_array_equal(second.position, first.position)
    np.testing.assert_array_equal(obs2, obs1)
    env.reset(seed=12)
    assert env.unwrapped.scenario.obstacles != scene.obstacles
    assert scene.plan_every == 5 and len(obs1) - 1 == math.ceil((len(first) - 1) / 5)


def test_heading_zero_steers_straight_at_the_goal() -> None:
    env = fgym.ScenarioEnv(scenario=Scenario(t_max_s=100.0, goal=(60.0, 30.0, 20.0)),
                           action="heading")
    result, _, rewards = _episode(env, 0, lambda k, o: np.zeros(2, np.float32))
    assert result.status == "reached"
    bearing = math.atan2(30.0, 60.0)
    assert abs(result.psi[-1] - bearing) < math.radians(3)
    assert result.theta.min() < -math.radians(5)  # it dives towards the deeper goal
    assert rewards[-1] > 100.0


def test_the_observation_is_what_the_planner_sees() -> None:
    rocks = (sphere((40.0, 0.0, 10.0), 3.0, id="far"), sphere((20.0, 5.0, 10.0), 2.0, id="near"),
             sphere((30.0, -3.0, 12.0), 2.0, velocity=(0.0, 0.5, 0.0), id="boat"))
    sc = Scenario(obstacles=rocks, depth_limits_m=(2.0, 50.0), t_max_s=50.0)
    env = fgym.ScenarioEnv(scenario=sc, max_obstacles=4)
    obs, info = env.reset(seed=0)
    names = env.observation_names
    value = dict(zip(names, obs.tolist(), strict=True))
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert [value[f"goal_{a}_m"] for a in "xyz"] == [100.0, 0.0, 0.0]
    assert [value[f"v_{a}_mps"] for a in "xyz"] == [1.5, 0.0, 0.0]
    assert (value["depth_m"], value["above_min_depth_m"], value["below_max_depth_m"]) == (
        10.0, 8.0, 40.0)
    margin = sc.vehicle.radius_m + sc.planner.safety_margin_m
    grown = [o.grown(margin) for o in rocks]
    # nearest first by the distance to the bounding sphere of the planning envelope
    order = sorted(range(3), key=lambda i: np.linalg.norm(np.subtract(grown[i].center,
                                                                     sc.start))
                   - grown[i].bounding_radius)
    assert [rocks[i].id for i in order] == ["near", "boat", "far"]
    for j, i in enumerate(order):
        assert value[f"obs{j}_present"] == 1.0
        np.testing.assert_allclose([value[f"obs{j}_{a}_m"] for a in "xyz"],
                                   np.subtract(grown[i].center, sc.start), rtol=1e-6)
        np.testing.assert_allclose([value[f"obs{j}_axis_{a}_m"] for a in "xyz"],
                                   grown[i].semi_axes, rtol=1e-6)
        assert value[f"obs{j}_radius_m"] == pytest.approx(grown[i].bounding_radius, rel=1e-6)
    assert value["obs1_v_y_mps"] == 0.5
    assert all(value[n] == 0.0 for n in names if n.startswith("obs3_"))  # an empty slot
    true = min(float(np.linalg.norm(np.subtract(o.center, sc.start))) - o.semi_axes[0]
               for o in rocks) - sc.vehicle.radius_m
    assert info["clearance_m"] == pytest.approx(true, rel=1e-9)  # the true clearance


def test_bad_arguments_are_one_line_errors() -> None:
    with pytest.raises(ScenarioError, match="action: must be one of flow, heading, got 'x'"):
        fgym.EncounterEnv(action="x")
    env = fgym.ScenarioEnv(scenario="sphere", planner="straight")
    with pytest.raises(ScenarioError, match="'straight' has no flow coefficients"):
        env.reset(seed=0)
    with pytest.raises(ScenarioError, match="all must have the same dims"):
        fgym.ScenarioEnv(scenario=["sphere", "planar"])
    env = fgym.ScenarioEnv(scenario="sphere")
    env.reset(seed=0)
    with pytest.raises(ScenarioError, match=r"action: must have shape \(3,\), got \(2,\)"):
        env.step(np.zeros(2))
