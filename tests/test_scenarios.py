"""Scenario files: the built-in library, the round trip, units, defaults and every check."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Literal

import pytest
import yaml

from fluidnav.errors import ScenarioError
from fluidnav.flow import FlowParams
from fluidnav.obstacles import SHAPES_2D, SHAPES_3D
from fluidnav.planners.base import PLANNERS
from fluidnav.planners.hybrid import HybridOptions
from fluidnav.rolling import RollingConfig
from fluidnav.scenarios import (
    DEFAULT_SCENARIO,
    as_run_dict,
    builtin_descriptions,
    builtin_names,
    dump_yaml,
    load_builtin,
    load_file,
    load_scenario,
    scenario_from_data,
)
from fluidnav.scenarios import schema as S
from fluidnav.scenarios.load import builtin_text, parse_text, to_scenario
from fluidnav.sim.config import (
    ConeConfig,
    PlannerConfig,
    Scenario,
    SensorConfig,
    TrackerConfig,
    VehicleParams,
)

MINIMAL: dict[str, Any] = {
    "schema_version": 1,
    "start": {"position_m": [0, 0, 10]},
    "goal": {"position_m": [100, 0, 10]},
}

BASE: dict[str, Any] = {
    "schema_version": 1,
    "name": "base",
    "start": {"position_m": [0, 0, 20]},
    "goal": {"position_m": [100, 0, 20]},
    "obstacles": [
        {"id": "rock", "shape": "sphere", "center_m": [50, 0, 20], "radius_m": 8},
        {"id": "ship", "shape": "ellipsoid", "semi_axes_m": [6, 2, 2],
         "trajectory": [[0, 60, -40, 20], [80, 60, 40, 20]]},
    ],
}


def _with(**changes: Any) -> dict[str, Any]:
    d = copy.deepcopy(BASE)
    d.update(changes)
    return d


def _error(data: Any) -> str:
    with pytest.raises(ScenarioError) as info:
        scenario_from_data(data)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


# -- the built-in library ------------------------------------------------------------------------

REQUIRED_BUILTINS = (
    "sphere", "cylinder", "cone", "cuboid", "standing-point", "pillars", "narrow-gap",
    "overlapping", "crossing", "head-on", "overtaking", "sudden", "planar", "waypoints-depth",
    DEFAULT_SCENARIO,
)


def test_library_has_every_required_scene() -> None:
    names = builtin_names()
    assert len(names) >= 12
    assert set(REQUIRED_BUILTINS) <= set(names)


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_validates_and_converts(name: str) -> None:
    loaded = load_builtin(name)
    sc = loaded.scenario
    assert isinstance(sc, Scenario)
    assert sc.name == name
    assert loaded.source == f"builtin:{name}"
    desc = loaded.model.description
    assert desc and "\n" not in desc.strip() and len(desc) < 140
    assert sc.vehicle.speed_mps == 1.5 and sc.vehicle.radius_m == 0.5
    assert math.isclose(math.degrees(sc.vehicle.max_yaw_rate), 15.0)
    assert math.isclose(math.degrees(sc.vehicle.max_pitch_rate), 10.0)
    assert math.isclose(math.degrees(sc.vehicle.max_pitch), 30.0)
    assert sc.obstacles
    for o in sc.obstacles:
        assert o.dim == sc.dims
    straight = math.dist(sc.start, sc.goal)
    assert 60 <= straight <= 200
    assert sc.t_max_s >= 1.3 * straight / sc.vehicle.speed_mps


def test_builtin_shapes_cover_the_papers_figures() -> None:
    shapes = {name: {o.shape for o in load_builtin(name).scenario.obstacles}
              for name in ("sphere", "cylinder", "cone", "cuboid")}
    assert shapes == {"sphere": {"sphere"}, "cylinder": {"cylinder"}, "cone": {"cone"},
                      "cuboid": {"cuboid"}}


def test_builtin_features() -> None:
    sp = load_builtin("standing-point").scenario
    (rock,) = sp.obstacles
    assert rock.center[1] == sp.start[1] == sp.goal[1] and rock.center[2] == sp.start[2]
    assert load_builtin("planar").scenario.dims == 2
    wd = load_builtin("waypoints-depth").scenario
    assert wd.waypoints and wd.depth_limits_m is not None
    sudden = load_builtin("sudden").scenario
    assert any(o.appear_at is not None and o.appear_at > 0 for o in sudden.obstacles)
    for name in ("crossing", "head-on", "overtaking"):
        assert any(o.is_moving for o in load_builtin(name).scenario.obstacles), name
    over = load_builtin("overtaking").scenario.obstacles[0]
    assert over.velocity[0] > 0 and math.hypot(*over.velocity) < 1.5
    head = load_builtin("head-on").scenario.obstacles[0]
    assert head.velocity[0] < 0
    pillars = load_builtin("pillars").scenario.obstacles
    assert len(pillars) >= 15 and {o.shape for o in pillars} == {"cylinder"}
    harbour = load_builtin(DEFAULT_SCENARIO).scenario
    assert harbour.dims == 3 and len({o.shape for o in harbour.obstacles}) >= 4
    assert sum(o.is_moving for o in harbour.obstacles) == 1


def _solid_gap(a: Any, b: Any) -> float:
    """Distance between two vertical cylinders' surfaces (or spheres'), horizontally."""
    ra, rb = dict(a.solid)["radius_m"], dict(b.solid)["radius_m"]
    return math.dist(a.center[:2], b.center[:2]) - ra - rb


@pytest.mark.parametrize("name", ["pillars", "narrow-gap"])
def test_gaps_are_fair(name: str) -> None:
    sc = load_builtin(name).scenario
    need = 2 * (sc.vehicle.radius_m + sc.planner.safety_margin_m)
    obs = sc.obstacles
    gaps = [_solid_gap(a, b) for i, a in enumerate(obs) for b in obs[i + 1:]]
    assert min(gaps) > need


def test_descriptions_listing_matches_files() -> None:
    rows = dict(builtin_descriptions())
    assert set(rows) == set(builtin_names())
    for name, desc in rows.items():
        assert desc == load_builtin(name).model.description.strip()


# -- round trip, units, defaults ------------------------------------------------------------------


@pytest.mark.parametrize("name", builtin_names())
def test_run_dict_round_trip(name: str, tmp_path: Path) -> None:
    loaded = load_builtin(name)
    path = tmp_path / "scenario.yaml"
    path.write_text(dump_yaml(as_run_dict(loaded.model, seed=7)))
    again = load_file(path)
    assert again.scenario == dataclasses.replace(loaded.scenario, seed=7)
    assert again.model == loaded.model.model_copy(update={"seed": 7})


def test_run_dict_fills_every_default() -> None:
    d = as_run_dict(scenario_from_data(copy.deepcopy(MINIMAL)).model)
    assert set(d) == {(f.alias or n) for n, f in S.ScenarioModel.model_fields.items()}
    assert set(d["planner"]["rolling"]) == {fk.key for fk in S.file_keys(RollingConfig).values()}
    assert set(d["tracker"]) == {fk.key for fk in S.file_keys(TrackerConfig).values()}
    assert d["vehicle"]["max_yaw_rate_dps"] == 15.0
    assert d["planner"]["lambda"] == PlannerConfig().flow.lam


def test_degrees_in_files_radians_in_dataclasses() -> None:
    data = copy.deepcopy(BASE)
    data["start"] = {"position_m": [0, 0, 20], "heading_deg": 90, "pitch_deg": -10}
    data["vehicle"] = {"max_yaw_rate_dps": 20, "max_pitch_rate_dps": 5, "max_pitch_deg": 45}
    data["planner"] = {"theta_deg": 45, "rolling": {"theta_bounds_deg": [-90, 90]}}
    data["tracker"] = {"max_rate_change_dps": 2}
    data["obstacles"][0]["orientation_deg"] = [30, -20, 10]
    sc = scenario_from_data(data).scenario
    assert sc.heading == pytest.approx(math.pi / 2)
    assert sc.pitch == pytest.approx(math.radians(-10))
    assert sc.vehicle.max_yaw_rate == pytest.approx(math.radians(20))
    assert sc.vehicle.max_pitch_rate == pytest.approx(math.radians(5))
    assert sc.vehicle.max_pitch == pytest.approx(math.pi / 4)
    assert sc.planner.flow.theta == pytest.approx(math.pi / 4)
    assert sc.planner.rolling.theta_bounds == pytest.approx((-math.pi / 2, math.pi / 2))
    assert sc.tracker.max_rate_change == pytest.approx(math.radians(2))
    assert sc.obstacles[0].orientation == pytest.approx(
        (math.radians(30), math.radians(-20), math.radians(10)))


def test_planar_yaw_is_one_number() -> None:
    sc = load_builtin("planar").scenario
    ellipse = next(o for o in sc.obstacles if o.shape == "ellipse")
    assert ellipse.orientation == pytest.approx((math.radians(30), 0.0, 0.0))


def test_defaults_come_from_the_dataclasses() -> None:
    sc = scenario_from_data(copy.deepcopy(MINIMAL)).scenario
    assert sc.vehicle == VehicleParams()
    assert sc.sensor == SensorConfig()
    assert sc.planner == PlannerConfig(options=HybridOptions())  # the default planner's own
    assert sc.planner.rolling == RollingConfig()
    assert sc.planner.cone == ConeConfig()
    assert sc.tracker == TrackerConfig()
    ref = Scenario()
    for f in ("name", "dims", "dt_s", "dt_plan_s", "t_max_s", "seed", "heading", "pitch",
              "goal_tolerance_m", "waypoints", "depth_limits_m", "current_mps"):
        assert getattr(sc, f) == getattr(ref, f), f


def test_a_file_without_a_name_takes_its_stem(tmp_path: Path) -> None:
    p = tmp_path / "my-scene.yaml"
    p.write_text(yaml.safe_dump(MINIMAL))
    assert load_file(p).scenario.name == "my-scene"


def test_new_dataclass_fields_appear_in_the_files() -> None:
    @dataclasses.dataclass(frozen=True, kw_only=True)
    class Extra:
        flag: bool = True
        count: int = 3
        gain: float = 0.5
        pair: tuple[float, float] = (1.0, 2.0)
        kind: Literal["a", "b"] = "a"
        limit_m: float | None = None

    model = S.section_model(Extra, "ExtraModel", "test")
    assert model().model_dump() == {"flag": True, "count": 3, "gain": 0.5, "pair": [1.0, 2.0],
                                     "kind": "a", "limit_m": None}
    props = model.model_json_schema()["properties"]
    assert all(p.get("description") for p in props.values())
    with pytest.raises(ValueError, match="pair"):
        model.model_validate({"pair": [1.0]})


def test_section_tables_name_real_fields() -> None:
    for cls, table in S.KEYS.items():
        names = {f.name for f in dataclasses.fields(cls)}
        assert set(table) <= names, f"{cls.__name__}: stale keys {set(table) - names}"


def test_every_field_of_the_core_is_mapped() -> None:
    d = as_run_dict(scenario_from_data(copy.deepcopy(MINIMAL)).model)
    vehicle = {"model", "speed_mps", "radius_m", "max_yaw_rate_dps", "max_pitch_rate_dps",
               "max_pitch_deg", "yaw_time_constant_s", "pitch_time_constant_s"}
    assert len(dataclasses.fields(VehicleParams)) == len(vehicle) == len(d["vehicle"])
    assert len(dataclasses.fields(SensorConfig)) == len(d["sensor"])
    flow = {f.name for f in dataclasses.fields(FlowParams)} - {"_array", "speed"}
    assert len(dataclasses.fields(PlannerConfig)) - 1 + len(flow) == len(d["planner"])
    mapped = {"name", "description", "dims", "dt_s", "dt_plan_s", "dt_control_s", "t_max_s",
              "stall_s",
              "seed", "vehicle",
              "start", "heading", "pitch", "goal", "goal_tolerance_m", "waypoints",
              "depth_limits_m", "sensor", "current_mps", "current", "planner", "tracker",
              "obstacles"}
    assert {f.name for f in dataclasses.fields(Scenario)} == mapped


def test_schema_describes_every_key() -> None:
    schema = S.json_schema()
    assert schema["$schema"].endswith("2020-12/schema")
    assert set(schema["required"]) == {"schema_version", "start", "goal"}
    missing = []

    def walk(node: Any, where: str) -> None:
        if isinstance(node, dict):
            for key, sub in node.get("properties", {}).items():
                if not described(sub):
                    missing.append(f"{where}.{key}")
            for k, v in node.items():
                walk(v, f"{where}.{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{where}[{i}]")

    def described(sub: dict[str, Any]) -> bool:
        if sub.get("description"):
            return True
        ref = sub.get("$ref", "")
        return bool(ref) and bool(schema["$defs"][ref.rsplit("/", 1)[-1]].get("description"))

    walk(schema, "")
    assert not missing
    json.dumps(schema)


# -- files, formats ------------------------------------------------------------------------------


def test_json_files_load(tmp_path: Path) -> None:
    p = tmp_path / "scene.json"
    p.write_text(json.dumps(BASE))
    assert load_scenario(p).scenario == scenario_from_data(copy.deepcopy(BASE)).scenario
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema_version": 1,')
    with pytest.raises(ScenarioError, match=r"^.*bad\.json: invalid JSON at line 1, column 22"):
        load_scenario(bad)
    dup = tmp_path / "dup.json"
    dup.write_text('{"schema_version": 1, "schema_version": 1}')
    with pytest.raises(ScenarioError, match="duplicate key 'schema_version'"):
        load_scenario(dup)
    nan = tmp_path / "nan.json"
    nan.write_text(json.dumps(_with(dt_s=float("nan"))))
    with pytest.raises(ScenarioError, match="dt_s: must be a finite number, got nan$"):
        load_scenario(nan)


def test_yaml_exponent_floats_are_numbers() -> None:
    assert parse_text("a: 1e-3\nb: 2E5\nc: 1.5\nd: '1e3'") == {
        "a": 1e-3, "b": 2e5, "c": 1.5, "d": "1e3"}


def test_yaml_duplicate_keys_are_errors() -> None:
    with pytest.raises(ScenarioError, match="invalid YAML at line 2, column 1: duplicate key 'a'"):
        parse_text("a: 1\na: 2\n")


def test_yaml_read_by_libyaml_gives_the_data_pure_python_yaml_gives(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # scenarios.load._Loader parses with libyaml where PyYAML has it (the wheels do); its
    # resolvers and constructors are the pure-Python loader's, so every file reads the same
    import fluidnav.scenarios.load as load

    class PurePython(yaml.SafeLoader):
        yaml_implicit_resolvers = load._Loader.yaml_implicit_resolvers
        yaml_constructors = load._Loader.yaml_constructors

    assert issubclass(load._Loader, yaml.CSafeLoader) == yaml.__with_libyaml__
    root = Path(__file__).resolve().parents[1]
    files = sorted((root / "src/fluidnav/scenarios/library").glob("*.yaml"))
    files += sorted((root / "benchmarks/scenarios").glob("*.yaml"))
    assert len(files) >= 18
    texts = [f.read_text() for f in files] + [
        "a: [1e-3, .5, -2E+3, 1_000, 0x10, .inf, -.Inf, yes, ~, 2020-01-01, '1e3', 1.0]\n"
        "b: {c: &x [1, 2], d: *x}\n<<: {f: 1}\n"]
    fast = [parse_text(text) for text in texts]
    monkeypatch.setattr(load, "_Loader", PurePython)  # parse_text itself, in pure Python
    assert fast == [parse_text(text) for text in texts]
    last = fast[-1]
    assert math.isinf(last["a"][5]) and last["b"]["d"] == [1, 2] and last["f"] == 1


def test_the_scenario_as_run_reads_back_with_names_that_look_like_numbers() -> None:
    # a string that reads as a YAML 1.2 float (1e3, .5) is quoted in scenario.yaml; it was
    # written bare, and the run's own scenario.yaml then failed: "name: must be a string"
    from fluidnav.scenarios import as_run_dict, dump_yaml

    data = copy.deepcopy(BASE)
    data["name"] = "1e3"
    data["obstacles"][0]["id"] = "2E5"
    loaded = scenario_from_data(copy.deepcopy(data))
    text = dump_yaml(as_run_dict(loaded.model))
    assert "name: '1e3'" in text and "id: '2E5'" in text
    again = scenario_from_data(parse_text(text))
    assert again.scenario == loaded.scenario and again.scenario.name == "1e3"


def test_yaml_written_by_libyaml_is_the_text_pure_python_yaml_writes(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import fluidnav.scenarios.dump as dump
    from fluidnav.scenarios import as_run_dict, builtin_names, load_builtin

    class PurePython(yaml.SafeDumper):
        yaml_implicit_resolvers = dump._Dumper.yaml_implicit_resolvers
        yaml_representers = dump._Dumper.yaml_representers

    assert issubclass(dump._Dumper, yaml.CSafeDumper) == yaml.__with_libyaml__
    runs = [as_run_dict(load_builtin(name).model, seed=7) for name in builtin_names()]
    runs.append({"name": "x" * 150, "description": "a long sentence " * 20, "s": "1e3",
                 "u": "Ærø — ü", "t": "tab\there", "q": "'q\"", "m": "a: b\nc",
                 "f": [1.5, 1e-20, float("inf"), -0.0], "n": None, "nested": [[1, 2], [3]]})
    fast = [dump.dump_yaml(run) for run in runs]
    monkeypatch.setattr(dump, "_Dumper", PurePython)  # dump_yaml itself, in pure Python
    assert fast == [dump.dump_yaml(run) for run in runs]


def test_source_resolution(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert load_scenario("sphere").source == "builtin:sphere"
    Path("sphere").write_text(yaml.safe_dump(MINIMAL))
    assert load_scenario("sphere").source == "sphere"  # a file wins
    with pytest.raises(ScenarioError, match=r"^nope: no such file or built-in scenario"):
        load_scenario("nope")
    with pytest.raises(ScenarioError, match=r"^missing\.yaml: no such file$"):
        load_scenario("missing.yaml")
    Path("adir").mkdir()
    with pytest.raises(ScenarioError, match=r"^adir: is a directory"):
        load_scenario("adir")


def test_builtin_text_is_the_shipped_file() -> None:
    assert builtin_text("sphere").startswith("schema_version: 1")
    with pytest.raises(ScenarioError, match="no such built-in scenario"):
        builtin_text("nope")


# -- exact messages ------------------------------------------------------------------------------


def _obstacle(k: int, **changes: Any) -> dict[str, Any]:
    d = copy.deepcopy(BASE)
    d["obstacles"][k].update(changes)
    return d


MESSAGES: list[tuple[str, Any, str]] = [
    ("negative radius", _obstacle(0, radius_m=-1), "obstacles[0].radius_m: must be > 0, got -1"),
    ("unknown key", _obstacle(0, radius=1),
     "obstacles[0]: unknown key 'radius' (did you mean 'radius_m'?)"),
    ("string number", _with(dt_s="10"), "dt_s: must be a number, got '10'"),
    ("bool number", _with(t_max_s=True), "t_max_s: must be a number, got true"),
    ("nan", _with(dt_s=float("nan")), "dt_s: must be a finite number, got nan"),
    ("inf", _with(t_max_s=float("inf")), "t_max_s: must be a finite number, got inf"),
    ("huge", _with(start={"position_m": [0, 2e7, 20]}),
     "start.position_m[1]: must be <= 10000000, got 20000000"),
    ("unknown shape", _obstacle(0, shape="blob"),
     "obstacles[0].shape: unknown shape 'blob' (one of sphere, ellipsoid, cylinder, cone, "
     "cuboid, superquadric, circle, ellipse, rectangle, superellipse)"),
    ("missing key", {k: v for k, v in BASE.items() if k != "goal"},
     "goal: required key is missing"),
    ("version", _with(schema_version=2),
     "schema_version: this fluidnav reads schema version 1 only, got 2"),
    ("unknown model", _with(vehicle={"model": "remus600"}),
     "vehicle.model: unknown model 'remus600' (one of kinematic, point, remus100)"),
    ("remus key", _with(vehicle={"model": "remus100", "max_rpm": -5}),
     "vehicle.max_rpm: must be > 0, got -5"),
    ("current kind", _with(current={"kind": "tidal"}),
     "current.kind: unknown kind 'tidal' (one of constant, profile, netcdf)"),
    ("current key", _with(current={"kind": "profile", "depth_m": [0, 10]}),
     "current: unknown key 'depth_m' (did you mean 'depths_m'?)"),
    ("literal", _with(planner={"name": "rrt"}),
     "planner.name: unknown planner 'rrt' (registered: " + ", ".join(PLANNERS.names()) + ")"),
    ("too short", _with(goal={"position_m": [1]}),
     "goal.position_m: must have at least 2 items, got 1"),
    ("several", _with(dt_s="x", t_max_s="y"),
     "dt_s: must be a number, got 'x' (and 1 more error)"),
    ("top-level list", [1, 2],
     "scenario: must be a mapping of keys (schema_version, start, goal, ...), got a list"),
    ("empty", None, "the file is empty (expected a mapping with schema_version, start, goal, ...)"),
    # semantic checks
    ("start inside", _with(start={"position_m": [50, 0, 27]}),
     "start.position_m: inside obstacle 'rock' (obstacles[0]) at t = 0 (grown by the vehicle "
     "radius 0.5 m)"),
    ("start inside grown", _with(start={"position_m": [50, 0, 28.4]}),
     "start.position_m: inside obstacle 'rock' (obstacles[0]) at t = 0 (grown by the vehicle "
     "radius 0.5 m)"),
    ("goal inside", _with(goal={"position_m": [55, 0, 20]}),
     "goal.position_m: inside the planning envelope of static obstacle 'rock' (obstacles[0]) "
     "(the obstacle grown by the vehicle radius 0.5 m and planner.safety_margin_m 1 m), 4.50 m "
     "deep: the planner keeps out of it, so it cannot be reached; move it out or lower the "
     "margin"),
    # 1 m from the rock: clear of the rock and the vehicle, inside the 1.5 m planning envelope
    ("goal in the planning envelope", _with(goal={"position_m": [59, 0, 20]}),
     "goal.position_m: inside the planning envelope of static obstacle 'rock' (obstacles[0]) "
     "(the obstacle grown by the vehicle radius 0.5 m and planner.safety_margin_m 1 m), 0.50 m "
     "deep: the planner keeps out of it, so it cannot be reached; move it out or lower the "
     "margin"),
    ("waypoint inside", _with(waypoints_m=[[50, 1, 20]]),
     "waypoints_m[0]: inside the planning envelope of static obstacle 'rock' (obstacles[0]) "
     "(the obstacle grown by the vehicle radius 0.5 m and planner.safety_margin_m 1 m), 8.50 m "
     "deep: the planner keeps out of it, so it cannot be reached; move it out or lower the "
     "margin"),
    ("dims positions", _with(dims=2),
     "start.position_m: must have 2 items in a 2-D scenario, got 3"),
    ("waypoint length", _with(waypoints_m=[[10, 10]]),
     "waypoints_m[0]: must have 3 items in a 3-D scenario, got 2"),
    ("current length", _with(current_mps=[0.1, 0]),
     "current_mps: must have 3 items in a 3-D scenario, got 2"),
    ("2-D shape in 3-D", _with(obstacles=[{"shape": "circle", "center_m": [50, 30],
                                           "radius_m": 3}]),
     "obstacles[0].shape: 'circle' is a 2-D shape, in a 3-D scenario (use one of sphere, "
     "ellipsoid, cylinder, cone, cuboid, superquadric)"),
    ("3-D shape in 2-D", {"schema_version": 1, "dims": 2, "start": {"position_m": [0, 0]},
                          "goal": {"position_m": [9, 0]},
                          "obstacles": [{"shape": "sphere", "center_m": [5, 5, 0],
                                         "radius_m": 1}]},
     "obstacles[0].shape: 'sphere' is a 3-D shape, in a 2-D scenario (use one of circle, "
     "ellipse, rectangle, superellipse, with [x, y] positions)"),
    ("3-D shape with a 2-D centre", {"schema_version": 1, "dims": 2,
                                     "start": {"position_m": [0, 0]},
                                     "goal": {"position_m": [9, 0]},
                                     "obstacles": [{"shape": "cuboid", "center_m": [5, 5],
                                                    "half_extents_m": [1, 2]}]},
     "obstacles[0].shape: 'cuboid' is a 3-D shape, in a 2-D scenario (use one of circle, "
     "ellipse, rectangle, superellipse, with [x, y] positions)"),
    ("3 angles in 2-D", {"schema_version": 1, "dims": 2, "start": {"position_m": [0, 0]},
                         "goal": {"position_m": [90, 0]},
                         "obstacles": [{"shape": "ellipse", "center_m": [50, 5],
                                        "semi_axes_m": [5, 2], "orientation_deg": [30, 0, 0]}]},
     "obstacles[0].orientation_deg: must be one number in a 2-D scenario (the yaw, deg), got "
     "[30, 0, 0]"),
    ("start above the surface", _with(start={"position_m": [0, 0, -5]}),
     "start.position_m: z is the depth (positive down, 0 at the sea surface) and must be >= 0, "
     "got -5 (above the surface)"),
    ("goal above the surface", _with(goal={"position_m": [100, 0, -0.5]}),
     "goal.position_m: z is the depth (positive down, 0 at the sea surface) and must be >= 0, "
     "got -0.5 (above the surface)"),
    ("waypoint above the surface", _with(waypoints_m=[[50, 30, 10], [60, 30, -1]]),
     "waypoints_m[1]: z is the depth (positive down, 0 at the sea surface) and must be >= 0, "
     "got -1 (above the surface)"),
    ("depth order", _with(depth_limits_m=[30, 10]),
     "depth_limits_m: must be [min, max] with min < max, got [30, 10]"),
    ("depth start", _with(depth_limits_m=[25, 50]),
     "start.position_m: depth 20 is outside depth_limits_m [25, 50]"),
    ("depth in 2-D", {"schema_version": 1, "dims": 2, "start": {"position_m": [0, 0]},
                      "goal": {"position_m": [9, 0]}, "depth_limits_m": [1, 5]},
     "depth_limits_m: only for dims 3, got [1, 5] in a 2-D scenario"),
    ("pitch in 2-D", {"schema_version": 1, "dims": 2,
                      "start": {"position_m": [0, 0], "pitch_deg": 5},
                      "goal": {"position_m": [9, 0]}},
     "start.pitch_deg: must be 0 in a 2-D scenario, got 5"),
    ("pitch limit", _with(start={"position_m": [0, 0, 20], "pitch_deg": 40}),
     "start.pitch_deg: must be within +-30 (vehicle.max_pitch_deg), got 40"),
    ("duplicate id", _obstacle(1, id="rock"),
     "obstacles[1].id: duplicate id 'rock' (also obstacles[0])"),
    ("trajectory times", _obstacle(1, trajectory=[[0, 60, -40, 20], [0, 60, 40, 20]]),
     "obstacles[1].trajectory[1][0]: times must increase, got 0 after 0"),
    ("trajectory and velocity", _obstacle(1, velocity_mps=[1, 0, 0]),
     "obstacles[1].velocity_mps: cannot be given with a trajectory (it sets the velocity)"),
    ("trajectory and centre", _obstacle(1, center_m=[0, 0, 0]),
     "obstacles[1].center_m: must be the first trajectory point [60, -40, 20] or be left out, "
     "got [0, 0, 0]"),
    ("no centre", _obstacle(0, center_m=None),
     "obstacles[0].center_m: required key is missing (or give a trajectory)"),
    ("bounds order", _with(planner={"rolling": {"rho0_bounds": [2, 1]}}),
     "planner.rolling.rho0_bounds: must be [low, high] with low <= high, got [2, 1]"),
    ("tau", _with(planner={"tau": 0.5}), "planner.tau: must be 1 or -1, got 0.5"),
    ("dt_plan", _with(dt_plan_s=0.05), "dt_plan_s: must be >= dt_s (0.1), got 0.05"),
    ("exponent", _obstacle(0, shape="cylinder", radius_m=3, height_m=4, exponent=1),
     "obstacles[0].exponent: must be > 1, got 1"),
    ("name", _with(name="../x"),
     "name: must be letters, digits, '.', '_' or '-' (at most 64, starting with a letter or "
     "digit), got '../x'"),
]


@pytest.mark.parametrize(("data", "message"), [(d, m) for _, d, m in MESSAGES],
                         ids=[c for c, _, _ in MESSAGES])
def test_exact_messages(data: Any, message: str) -> None:
    assert _error(copy.deepcopy(data)) == message


def test_moving_obstacle_may_cross_the_goal() -> None:
    data = _with(goal={"position_m": [60, -40, 20]})  # where the ship starts
    data["obstacles"] = data["obstacles"][1:]
    with pytest.raises(ScenarioError, match="start.position_m"):
        scenario_from_data(_with(start={"position_m": [60, -40, 20]}))
    assert scenario_from_data(data).scenario.goal == (60.0, -40.0, 20.0)


def test_sudden_obstacle_on_the_start_is_allowed() -> None:
    data = _obstacle(0, appear_at_s=30)
    data["start"] = {"position_m": [50, 0, 20]}
    assert scenario_from_data(data).scenario.obstacles[0].appear_at == 30.0


def test_file_errors_name_the_file(tmp_path: Path) -> None:
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(_obstacle(0, radius_m=-1)))
    with pytest.raises(ScenarioError) as info:
        load_file(p)
    assert str(info.value) == f"{p}: obstacles[0].radius_m: must be > 0, got -1"
    latin = tmp_path / "latin.yaml"
    latin.write_bytes(b"schema_version: 1\ndescription: caf\xe9\n")
    with pytest.raises(ScenarioError, match=r"not UTF-8 text \(byte 0xe9 at offset 34\)$"):
        load_file(latin)


def test_to_scenario_is_the_only_way_in() -> None:
    model = S.ScenarioModel.model_validate(copy.deepcopy(BASE))
    assert to_scenario(model) == scenario_from_data(copy.deepcopy(BASE)).scenario


@pytest.mark.parametrize("shape", SHAPES_3D + SHAPES_2D)
def test_every_shape_has_a_model(shape: str) -> None:
    assert shape in S.SHAPE_MODELS
