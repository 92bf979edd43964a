"""The episode loop, the world and the sensor."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fluidnav import Obstacle, sphere
from fluidnav.flow import FlowParams, integrate_point_model
from fluidnav.metrics import episode_metrics
from fluidnav.obstacles import cuboid, cylinder
from fluidnav.planners.base import PLANNERS
from fluidnav.rolling import RollingConfig
from fluidnav.runs import trajectory_csv
from fluidnav.sim.config import PlannerConfig, Scenario, SensorConfig, VehicleParams
from fluidnav.sim.episode import run_episode
from fluidnav.sim.world import World

REFERENCE = Path(__file__).resolve().parent / "reference"


def _reference_scenario(case: dict) -> Scenario:
    p = case["params"]
    dims = len(case["start"])
    obstacles = tuple(
        Obstacle(center=o["center"], semi_axes=o["semi_axes"], exponents=o["exponents"],
                 orientation=(math.radians(o["yaw_deg"]), 0.0, 0.0), velocity=o["velocity"])
        for o in case["obstacles"]
    )
    return Scenario(
        name="reference", dims=dims, dt_s=p["dt"], t_max_s=p["dt"] * p["max_steps"],
        vehicle=VehicleParams(model="point", speed_mps=p["U"], radius_m=0.0),
        start=tuple(case["start"]), goal=tuple(case["goal"]), goal_tolerance_m=p["tol"],
        sensor=SensorConfig(range_m=1e5),
        planner=PlannerConfig(
            name="ifds", safety_margin_m=0.0,
            flow=FlowParams(rho0=p["rho0"], sigma0=p["sigma0"], theta=p.get("theta_rad", 0.0),
                            tau=p.get("tau", 1.0), lam=p["lam"], dynamic=p["dynamic"],
                            tail_effect=p["tail_effect"]),
            rolling=RollingConfig(enabled=False)),
        obstacles=obstacles,
    )


CASES = json.loads((REFERENCE / "ifds_point_cases.json").read_text())["cases"]


@pytest.mark.parametrize("name", sorted(CASES))
def test_point_vehicle_matches_the_point_model(name: str) -> None:
    case = CASES[name]
    sc = _reference_scenario(case)
    result = run_episode(sc)
    path = integrate_point_model(sc.start, sc.goal, sc.obstacles, sc.flow_params, dt=sc.dt_s,
                                 tol=sc.goal_tolerance_m, max_steps=case["params"]["max_steps"])
    m = episode_metrics(result)
    assert m["path_length_m"] == pytest.approx(path.length, rel=0, abs=1e-9)
    assert (m["status"] == "reached") == path.reached
    assert len(result) == path.steps + 1
    np.testing.assert_allclose(result.position, path.positions, rtol=0, atol=1e-9)


def _harbour() -> Scenario:
    return Scenario(
        name="harbour", t_max_s=150.0,
        start=(0.0, 0.0, 10.0), goal=(100.0, 5.0, 12.0),
        obstacles=(
            sphere((35.0, 1.0, 10.0), 6.0, id="rock"),
            cylinder((65.0, 8.0, 10.0), 3.0, 30.0, id="pillar"),
            cuboid((80.0, -6.0, 12.0), (3.0, 2.0, 4.0), orientation=(0.5, 0.0, 0.0), id="box"),
            sphere((60.0, -30.0, 11.0), 2.5, velocity=(0.0, 0.9, 0.0), id="vessel"),
        ),
    )


def test_same_seed_same_trajectory_bit_for_bit() -> None:
    sc = _harbour()
    a, b = run_episode(sc), run_episode(sc)
    assert trajectory_csv(a) == trajectory_csv(b)


def test_noise_draws_from_the_seed() -> None:
    from dataclasses import replace

    sc = replace(_harbour(), sensor=SensorConfig(velocity_noise_mps=0.2, position_noise_m=0.3))
    a, b = run_episode(sc, seed=1), run_episode(sc, seed=1)
    c = run_episode(sc, seed=2)
    assert trajectory_csv(a) == trajectory_csv(b)
    assert trajectory_csv(a) != trajectory_csv(c)


def test_kinematic_vehicle_reaches_and_respects_its_limits() -> None:
    sc = _harbour()
    r = run_episode(sc)
    m = episode_metrics(r)
    assert r.status == "reached", m
    assert m["min_clearance_m"] > 0
    assert np.max(np.abs(r.r)) <= sc.vehicle.max_yaw_rate * (1 + 1e-12)
    assert np.max(np.abs(r.q)) <= sc.vehicle.max_pitch_rate * (1 + 1e-12)
    assert np.max(np.abs(r.theta)) <= sc.vehicle.max_pitch * (1 + 1e-12)
    assert m["constraint_violations"] == 0
    assert np.allclose(r.speed[1:], sc.vehicle.speed_mps, rtol=1e-9)


def test_timeout_and_collision_end_the_episode() -> None:
    from dataclasses import replace

    sc = replace(_harbour(), t_max_s=10.0)
    r = run_episode(sc)
    assert r.status == "timeout"
    assert r.t[-1] == pytest.approx(10.0)
    # a vessel ramming the vehicle from behind at twice its speed (the flow alone cannot flee)
    ram = replace(_harbour(), obstacles=(sphere((-20.0, 0.0, 10.0), 2.0, velocity=(3.0, 0, 0)),))
    ram = replace(ram, planner=PlannerConfig(name="ifds", rolling=RollingConfig(enabled=False)))
    r = run_episode(ram)
    assert r.status == "collided"
    assert r.clearance[-1] < 0 <= r.clearance[-2]


def test_sudden_obstacle_is_unknown_before_it_appears() -> None:
    from dataclasses import replace

    sc = replace(_harbour(), obstacles=(sphere((50.0, 0.0, 10.0), 5.0, appear_at=20.0),))
    r = run_episode(sc)
    before = r.t < 20.0
    assert np.all(np.isinf(r.clearance[before]))
    assert np.all(np.isfinite(r.clearance[~before]))


def test_world_within_matches_brute_force() -> None:
    rng = np.random.default_rng(5)
    obs = [sphere(c, float(rng.uniform(0.5, 4))) for c in rng.uniform(-200, 200, (400, 3))]
    obs += [sphere(c, 2.0, velocity=tuple(rng.uniform(-1, 1, 3)),
                   appear_at=float(rng.uniform(0, 50)))
            for c in rng.uniform(-200, 200, (40, 3))]
    world = World(obs, 3, grow_m=1.0)
    for _ in range(20):
        p = rng.uniform(-150, 150, 3)
        t = float(rng.uniform(0, 60))
        got = world.within(p, t, 60.0)
        want = [k for k, o in enumerate(world.planning)
                if o.exists_at(t) and np.linalg.norm(o.position_at(t) - p) - o.bounding_radius
                <= 60.0]
        assert got.tolist() == want


def test_world_clearance_matches_every_obstacle() -> None:
    """To the solids (the boxes), and to the envelopes that contain them."""
    rng = np.random.default_rng(6)
    obs = [cuboid(c, rng.uniform(1, 4, 3), orientation=tuple(rng.uniform(-1, 1, 3)))
           for c in rng.uniform(-30, 30, (12, 3))]
    world = World(obs, 3)
    for p in rng.uniform(-40, 40, (30, 3)):
        clear, k = world.clearance(p, 0.0, 0.5)
        dists = [float(o.solid_distance(p)) for o in obs]
        assert clear == pytest.approx(min(dists) - 0.5, abs=1e-9)
        assert k == int(np.argmin(dists))
        env, k_env = world.envelope_clearance(p, 0.0, 0.5)
        dists = [float(o.distance(p)) for o in obs]
        assert env == pytest.approx(min(dists) - 0.5, abs=1e-9)
        assert k_env == int(np.argmin(dists)) and env <= clear


def test_every_planner_is_registered() -> None:
    assert {"ifds", "hybrid"} <= set(PLANNERS)


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("name", ["ifds", "hybrid"])
def test_a_goal_inside_the_turning_circle_is_reached_not_orbited(
    name: str, dims: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A goal 4 m abeam, inside the 5.7 m turning circle: run on, turn, arrive."""
    from fluidnav.planners.ifds import IFDSPlanner

    sc = Scenario(dims=dims, start=(0.0, 0.0, 10.0)[:dims], goal=(0.0, 4.0, 10.0)[:dims],
                  t_max_s=120.0, planner=PlannerConfig(name=name))
    r = run_episode(sc)
    assert r.status == "reached"
    assert r.t[-1] < 40.0
    # steering straight at it, the vehicle circles the goal for ever
    monkeypatch.setattr(IFDSPlanner, "_goal_in_turn_circle", lambda self, ob: False)
    assert run_episode(sc).status == "timeout"


def test_the_result_as_a_dataframe() -> None:
    pd = pytest.importorskip("pandas", reason="the [pandas] extra is not installed")
    from fluidnav.runs import trajectory_csv

    res = run_episode(Scenario(t_max_s=20.0))
    df = res.to_dataframe()
    assert isinstance(df, pd.DataFrame) and df.index.name == "t_s" and len(df) == len(res)
    csv_cols = trajectory_csv(res).splitlines()[0].split(",")[1:]
    assert list(df.columns[: len(csv_cols)]) == csv_cols
    np.testing.assert_array_equal(df["x_m"].to_numpy(), res.position[:, 0])
    np.testing.assert_allclose(df["psi_deg"].to_numpy(), np.degrees(res.psi))
    assert set(df["threat"]) == {""}
