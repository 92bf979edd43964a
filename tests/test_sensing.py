"""The sensors: the ideal one as it always was, the sonar's fan and pings, the scenario's
``sensor`` section, charted obstacles, and a hidden obstacle that stays hidden."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fluidnav.errors import ObstacleError, ScenarioError
from fluidnav.obstacles import ObstacleSet, cuboid, sphere
from fluidnav.scenarios import load_scenario
from fluidnav.scenarios.load import scenario_from_data
from fluidnav.sensing import SENSORS, SensorConfig, SonarConfig, make_sensor
from fluidnav.sensing.ideal import IdealSensor
from fluidnav.sensing.perception import SonarSensor
from fluidnav.sensing.sonar import Fan
from fluidnav.sim.episode import observe
from fluidnav.sim.world import World
from fluidnav.vehicles import Navigation


def _nav(x: float = 0.0, y: float = 0.0, z: float = 20.0, psi: float = 0.0,
         theta: float = 0.0) -> Navigation:
    return Navigation(np.array([x, y, z]), np.zeros(3), psi, theta, 0.0, 0.0, 1.5)


def _data(**sensor: object) -> dict[str, object]:
    return {"schema_version": 1, "start": {"position_m": [0, 0, 20]},
            "goal": {"position_m": [100, 0, 20]}, "sensor": sensor}


# -- the ideal sensor ---------------------------------------------------------------------


def test_ideal_sensor_is_the_observe_it_replaced() -> None:
    """Same rows, same indices, same draws from the generator as ``sim.episode.observe``."""
    sc = load_scenario("harbour").scenario
    sc = replace(sc, sensor=SensorConfig(velocity_noise_mps=0.2, position_noise_m=0.3))
    world = World(sc.obstacles, 3, grow_m=1.5)
    ideal = make_sensor(sc.sensor, dims=3, grow_m=1.5)
    assert isinstance(ideal, IdealSensor) and ideal.record() is None
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    for t in (0.0, 30.0, 61.3):
        nav = _nav(40.0, -15.0, 8.0)
        got = ideal.sense(world, nav, t, r1)
        want, idx = observe(world, nav.position, t, sc, r2)
        np.testing.assert_array_equal(got.obstacles.data, want.data)
        np.testing.assert_array_equal(got.index, idx)
    assert r1.random() == r2.random()


def test_charted_obstacles_are_given_by_every_sensor() -> None:
    far = sphere((500.0, 0.0, 20.0), 5.0, id="chart", known=True)
    world = World([far, sphere((30.0, 0.0, 20.0), 3.0, id="near")], 3, grow_m=1.5)
    rng = np.random.default_rng(0)
    seen = IdealSensor(SensorConfig(), dims=3).sense(world, _nav(), 0.0, rng)
    assert seen.obstacles.ids == ("chart", "near") and seen.index.tolist() == [0, 1]
    with pytest.raises(ObstacleError, match=r"known: only a static obstacle"):
        sphere((50.0, 0.0, 20.0), 2.0, velocity=(0.0, 1.0, 0.0), known=True)


# -- the scenario file ----------------------------------------------------------------------


def test_sensor_section_is_a_tagged_union_of_the_sensors() -> None:
    assert SENSORS.names() == ["ideal", "sonar"]
    ideal = scenario_from_data(_data(range_m=80)).scenario.sensor
    assert ideal == SensorConfig(range_m=80.0)
    sonar = scenario_from_data(_data(model="sonar", horizontal_fov_deg=90,
                                     perception={"confirm_hits": 4})).scenario.sensor
    assert isinstance(sonar, SonarConfig)
    assert sonar.horizontal_fov == pytest.approx(math.radians(90.0))
    assert sonar.perception.confirm_hits == 4
    assert sonar.vertical_fov == SonarConfig().vertical_fov  # defaults to the bit


@pytest.mark.parametrize(("sensor", "message"), [
    ({"model": "radar"}, "sensor.model: unknown model 'radar' (one of ideal, sonar)"),
    ({"model": "sonar", "velocity_noise_mps": 0.1},
     "sensor: unknown key 'velocity_noise_mps'"),
    ({"model": "sonar", "horizontal_fov_deg": -5}, "sensor.horizontal_fov_deg: must be > 0"),
    ({"model": "sonar", "perception": {"confirm_hitz": 2}},
     "sensor.perception: unknown key 'confirm_hitz' (did you mean 'confirm_hits'?)"),
    ({"range_m": 50, "horizontal_fov_deg": 90}, "sensor: unknown key 'horizontal_fov_deg'"),
])
def test_sensor_section_errors_are_one_line(sensor: dict[str, object], message: str) -> None:
    with pytest.raises(ScenarioError) as err:
        scenario_from_data(_data(**sensor))
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


def test_known_key_of_an_obstacle() -> None:
    data = _data()
    data["obstacles"] = [{"shape": "sphere", "center_m": [50, 0, 20], "radius_m": 3,
                          "known": True}]
    assert scenario_from_data(data).scenario.obstacles[0].known
    data["obstacles"][0]["velocity_mps"] = [0, 1, 0]  # type: ignore[index]
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]: .*known: only a static"):
        scenario_from_data(data)


# -- the sonar's pings ----------------------------------------------------------------------


def test_returns_lie_on_the_surfaces_hit_in_the_body_frame() -> None:
    world = World([sphere((30.0, 5.0, 18.0), 4.0), cuboid((25.0, -15.0, 20.0), (3, 3, 3))], 3)
    cfg = SonarConfig(range_noise_m=0.0, bearing_noise=0.0, clutter_per_ping=0.0)
    fan = Fan(cfg, 3)
    nav = _nav(2.0, 1.0, 20.0, psi=0.3, theta=0.1)
    ping = fan.ping(world, nav, 0.0, np.random.default_rng(1))
    assert len(ping.ranges) > 100 and set(ping.obstacle.tolist()) == {0, 1}
    rot = fan.rotation(nav)
    np.testing.assert_allclose(ping.world, nav.position + ping.body @ rot.T, atol=1e-9)
    true = world.true_set(np.arange(2), 0.0)
    g = true.gamma(ping.world)[np.arange(len(ping.obstacle)), ping.obstacle]
    assert np.all(np.abs(g - 1.0) < 5e-3)  # on the surface it came from (to 1 mm)
    az = np.arctan2(ping.body[:, 1], ping.body[:, 0])
    el = np.arctan2(-ping.body[:, 2], np.hypot(ping.body[:, 0], ping.body[:, 1]))
    assert np.all(np.abs(az) <= cfg.horizontal_fov / 2 + 1e-9)
    assert np.all(np.abs(el) <= cfg.vertical_fov / 2 + 1e-9)


def test_detection_probability_falls_with_range_and_clutter_has_its_rate() -> None:
    wall = cuboid((0.0, 0.0, 20.0), (0.5, 200.0, 200.0))
    cfg = SonarConfig(clutter_per_ping=7.0)
    fan = Fan(cfg, 3)
    rng = np.random.default_rng(2)
    for dist in (10.0, 30.0, 50.0):
        world = World([replace(wall, center=(dist + 0.5 * 3 ** 0.125, 0.0, 20.0))], 3)
        hits = clutter = 0
        pings = 40
        for _ in range(pings):
            ping = fan.ping(world, _nav(), 0.0, rng)
            hits += int(np.sum(ping.obstacle == 0))
            clutter += int(np.sum(ping.obstacle == -1))
        r = dist / np.cos(fan.beam_az) / np.cos(fan.beam_el)
        inside = r < cfg.range_m
        p = cfg.detection_probability + (cfg.far_detection_probability
                                         - cfg.detection_probability) * (r / cfg.range_m) ** 2
        expected = pings * float(np.sum(p[inside]))
        assert abs(hits - expected) < 4.0 * math.sqrt(expected), (dist, hits, expected)
        assert abs(clutter - 7.0 * pings) < 4.0 * math.sqrt(7.0 * pings)


def test_pings_at_the_update_rate_and_the_same_seed_gives_the_same_returns() -> None:
    world = World([sphere((30.0, 0.0, 20.0), 3.0)], 3, 1.5)
    cfg = SonarConfig(update_rate_hz=5.0)

    def run(seed: int) -> list[tuple[float, int]]:
        sonar = SonarSensor(cfg, dims=3, grow_m=1.5)
        rng = np.random.default_rng(seed)
        out = []
        for j in range(20):
            sonar.sense(world, _nav(), 0.1 * j, rng)
            if sonar.last_ping is not None and sonar.last_ping.t == pytest.approx(0.1 * j):
                out.append((round(0.1 * j, 6), len(sonar.last_ping.ranges)))
        return out

    a = run(3)
    assert [t for t, _ in a] == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8]
    assert a == run(3) and a != run(4)


def test_a_hidden_obstacle_is_not_reported_until_it_leaves_the_shadow() -> None:
    """A small vessel crosses behind a large rock: while the rock hides it no beam returns
    from it and no track stands for it; out of the shadow it is tracked within a second."""
    rock = sphere((25.0, 0.0, 20.0), 6.0, id="rock")
    vessel = sphere((50.0, -4.0, 20.0), 1.5, velocity=(0.0, 0.5, 0.0), id="vessel")
    world = World([rock, vessel], 3, grow_m=1.5)
    sonar = SonarSensor(SonarConfig(), dims=3, grow_m=1.5)
    rng = np.random.default_rng(7)
    shadow = 50.0 * math.tan(math.asin(6.0 / 25.0))  # half-width of the shadow at 50 m
    reported = []
    for j in range(450):
        t = 0.1 * j
        seen = sonar.sense(world, _nav(), t, rng)
        y = float(vessel.position_at(t)[1])
        ping = sonar.last_ping
        assert ping is not None
        if abs(y) + 1.5 < shadow - 0.5:  # wholly in the shadow
            assert not np.any(ping.obstacle == 1), t
            assert 1 not in seen.index.tolist(), t
        reported.append((t, 1 in seen.index.tolist(), abs(y) - 1.5 > shadow + 0.3))
    first_out = min(t for t, _, out in reported if out)
    assert not any(r for t, r, _ in reported if t < first_out - 3.0)
    first_seen = min(t for t, r, _ in reported if r)
    assert first_seen - first_out <= 1.0


def test_sonar_sensor_reports_planning_envelopes_of_tracks() -> None:
    world = World([sphere((30.0, 0.0, 20.0), 3.0, id="rock")], 3, grow_m=1.5)
    sonar = SonarSensor(SonarConfig(clutter_per_ping=0.0), dims=3, grow_m=1.5)
    rng = np.random.default_rng(0)
    for j in range(10):
        seen = sonar.sense(world, _nav(), 0.1 * j, rng)
    assert seen.obstacles.ids == ("track-0",) and seen.index.tolist() == [0]
    assert not np.any(seen.obstacles.velocities)  # at rest
    # the planning envelope contains the rock's seen face grown by the vehicle and margin
    face = np.array([[27.0, 0.0, 20.0], [27.5, 1.5, 20.0], [27.5, -1.5, 20.0]])
    grown = face - np.array([1.5, 0.0, 0.0])
    assert np.all(seen.obstacles.gamma(grown) <= 1.0)
    rec = sonar.record()
    assert len(rec) == 8 and np.all(rec.obstacle == 0)
    assert isinstance(seen.obstacles, ObstacleSet)


# -- every built-in with the sonar ---------------------------------------------------------


def _builtins() -> list[str]:
    from fluidnav.scenarios.load import builtin_names

    return builtin_names()


@pytest.mark.parametrize("name", _builtins())
def test_every_builtin_is_reached_with_the_sonar(name: str) -> None:
    """``sensor: {model: sonar}`` at its defaults in each built-in: the goal is reached,
    never nearer than 0 m to the truth (the planner saw only the tracks), and the record
    holds tracks of the scenario's obstacles."""
    from fluidnav.sim.episode import run_episode

    sc = replace(load_scenario(name).scenario, sensor=SonarConfig())
    res = run_episode(sc)
    assert res.status == "reached", (name, res.status)
    assert float(np.nanmin(res.clearance)) > 0.0
    assert res.sensing is not None and np.any(res.sensing.obstacle >= 0)


def test_compare_and_run_with_the_sonar(tmp_path: object, monkeypatch: pytest.MonkeyPatch) -> None:
    """``compare --sensor sonar`` replaces each scenario's sensor; an unknown model is one
    line; ``run`` with the sonar writes tracks.csv, returns.csv and perception.png, and the
    run reads back with its record."""
    from typer.testing import CliRunner

    from fluidnav import cli
    from fluidnav.runs import load_run

    monkeypatch.chdir(tmp_path)  # type: ignore[arg-type]
    runner = CliRunner()
    res = runner.invoke(cli.app, ["compare", "sphere", "--methods", "hybrid", "--sensor",
                                  "sonar", "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert "| sphere | hybrid | reached |" in res.output
    bad = runner.invoke(cli.app, ["compare", "sphere", "--sensor", "radar"])
    assert bad.exit_code != 0 and "radar" in bad.output and len(bad.output.splitlines()) == 1
    (Path("s.yaml")).write_text(
        "schema_version: 1\nstart: {position_m: [0, 0, 20]}\ngoal: {position_m: [60, 0, 20]}\n"
        "sensor: {model: sonar}\nobstacles:\n"
        "  - {shape: sphere, center_m: [30, 2, 20], radius_m: 3}\n")
    res = runner.invoke(cli.app, ["run", "s.yaml", "--out", "r"])
    assert res.exit_code == 0, res.output
    for name in ("tracks.csv", "returns.csv", "perception.png"):
        assert (Path("r") / name).exists()
    back = load_run("r")
    assert back.sensing is not None and len(back.sensing) > 0
