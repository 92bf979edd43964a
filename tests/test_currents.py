"""Ocean currents (sim/currents.py): the fields, the file section, the drift, the planner's
prediction in them, and ILOS/ALOS against plain LOS on a straight leg in a cross-current."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fluidnav.cones import predict_gaps
from fluidnav.errors import ScenarioError
from fluidnav.flow import FlowParams
from fluidnav.obstacles import ObstacleSet, sphere
from fluidnav.planners.straight import StraightPlanner
from fluidnav.rolling import evaluate_candidates
from fluidnav.scenarios.dump import as_run_dict, dump_yaml
from fluidnav.scenarios.load import parse_text, scenario_from_data
from fluidnav.sim.currents import (
    EARTH_RADIUS_M,
    GriddedCurrent,
    ProfileCurrent,
    make_current,
)
from fluidnav.sim.episode import run_episode
from fluidnav.vehicles import VehicleParams
from fluidnav.vehicles.kinematic import kinematic_step
from fluidnav.vehicles.state import state_from

BASE: dict[str, Any] = {
    "schema_version": 1, "name": "leg", "t_max_s": 60.0,
    "start": {"position_m": [0, 0, 20]}, "goal": {"position_m": [400, 0, 20]},
}


def _scenario(**over: Any) -> Any:
    d = copy.deepcopy(BASE)
    d.update(over)
    return scenario_from_data(d).scenario


# -- the fields ----------------------------------------------------------------------------------


def test_profile_interpolates_in_depth_and_holds_beyond() -> None:
    f = make_current(ProfileCurrent(depths_m=(0.0, 10.0, 50.0),
                                    velocities_mps=((1.0, 0.0), (0.5, 0.5), (0.0, 0.1))), 3)
    assert f is not None
    at = [f.at(np.array([0.0, 0.0, z]), 0.0).tolist() for z in (-5.0, 5.0, 30.0, 80.0)]
    assert at == [[1.0, 0.0, 0.0], [0.75, 0.25, 0.0], [0.25, 0.3, 0.0], [0.0, 0.1, 0.0]]


def test_constant_current_and_current_mps_are_the_same() -> None:
    a = run_episode(_scenario(current_mps=[0.1, 0.3, 0.0]))
    b = run_episode(_scenario(current={"kind": "constant", "velocity_mps": [0.1, 0.3, 0.0]}))
    np.testing.assert_array_equal(a.position, b.position)
    with pytest.raises(ScenarioError, match="current: give either current or current_mps"):
        _scenario(current_mps=[0, 0, 0], current={"kind": "constant"})
    with pytest.raises(ScenarioError, match="current.kind: a depth profile needs a 3-D"):
        scenario_from_data({**BASE, "dims": 2, "start": {"position_m": [0, 0]},
                            "goal": {"position_m": [9, 0]}, "current": {"kind": "profile"}})


def test_the_section_round_trips_through_scenario_yaml() -> None:
    d = {**BASE, "current": {"kind": "profile", "depths_m": [0, 30],
                             "velocities_mps": [[0.2, 0.0], [0.0, 0.1]]}}
    loaded = scenario_from_data(d)
    again = scenario_from_data(parse_text(dump_yaml(as_run_dict(loaded.model))))
    assert again.scenario == loaded.scenario
    assert loaded.scenario.current == ProfileCurrent(depths_m=(0.0, 30.0),
                                                     velocities_mps=((0.2, 0.0), (0.0, 0.1)))


# -- NetCDF --------------------------------------------------------------------------------------


def _uv(t: Any, z: Any, lat: Any, lon: Any) -> tuple[Any, Any]:
    """A field linear in every coordinate, so linear interpolation is exact."""
    return 0.1 + 0.02 * lon + 0.01 * z + 1e-5 * t, -0.2 + 0.03 * lat - 0.5e-5 * t


def _write(path: Path, *, names: tuple[str, str, str, str] = ("time", "depth", "latitude",
                                                               "longitude")) -> None:
    xr = pytest.importorskip("xarray", reason="the [currents] extra (xarray) is not installed")
    pytest.importorskip("netCDF4", reason="the [currents] extra (netCDF4) is not installed")
    times = np.array(["2024-05-01T00:00", "2024-05-01T06:00", "2024-05-01T12:00"],
                     dtype="datetime64[ns]")
    z = np.array([0.0, 20.0, 100.0])
    lat = np.array([43.0, 43.5, 44.0])
    lon = np.array([5.0, 6.0, 7.0, 8.0])
    ts = (times - times[0]) / np.timedelta64(1, "s")
    T, Z, Y, X = np.meshgrid(ts, z, lat, lon, indexing="ij")
    u, v = _uv(T, Z, Y, X)
    u[1, 2, 0, 0] = np.nan  # land
    dims = list(names)
    ds = xr.Dataset({"uo": (dims, u), "vo": (dims, v)},
                    coords={names[0]: times, names[1]: z, names[2]: lat, names[3]: lon})
    ds.to_netcdf(path)


def test_netcdf_field_is_read_back_and_interpolated(tmp_path: Path) -> None:
    nc = tmp_path / "med.nc"
    _write(nc)
    sc = _scenario(current={"kind": "netcdf", "file": str(nc), "origin_deg": [43.5, 6.0],
                            "start_time": "2024-05-01T03:00"})
    assert isinstance(sc.current, GriddedCurrent)
    f = make_current(sc.current, 3)
    assert f is not None
    lat0 = math.radians(43.5)
    for north, east, depth, t in ((0.0, 0.0, 10.0, 0.0), (20e3, -30e3, 55.0, 3600.0),
                                  (-40e3, 50e3, 3.0, 7200.0)):
        lat = 43.5 + math.degrees(north / EARTH_RADIUS_M)
        lon = 6.0 + math.degrees(east / (EARTH_RADIUS_M * math.cos(lat0)))
        ue, vn = _uv(t + 3 * 3600.0, depth, lat, lon)
        got = f.at(np.array([north, east, depth]), t)
        np.testing.assert_allclose(got, [vn, ue, 0.0], atol=1e-12)
    # beyond the grid the edge holds: deeper than 100 m is the 100 m value
    np.testing.assert_allclose(f.at(np.array([0.0, 0.0, 500.0]), 0.0),
                               f.at(np.array([0.0, 0.0, 100.0]), 0.0), atol=1e-15)
    # a missing value is still water: the NaN at (6 h, 100 m, 43 N, 5 E) reads as 0
    lat = 43.0
    north = math.radians(lat - 43.5) * EARTH_RADIUS_M
    east = math.radians(5.0 - 6.0) * EARTH_RADIUS_M * math.cos(lat0)
    assert f.at(np.array([north, east, 100.0]), 3 * 3600.0)[1] == pytest.approx(0.0, abs=1e-9)


def test_netcdf_other_names_and_bad_files(tmp_path: Path) -> None:
    nc = tmp_path / "hycom.nc"
    _write(nc, names=("time", "depth", "lat", "lon"))
    spec = GriddedCurrent(file=str(nc), origin_deg=(43.0, 5.0))
    f = make_current(spec, 3)
    assert f is not None
    ue, vn = _uv(0.0, 0.0, 43.0, 5.0)
    np.testing.assert_allclose(f.at(np.zeros(3), 0.0), [vn, ue, 0.0], atol=1e-12)
    with pytest.raises(ScenarioError, match="current.eastward: no variable 'water_u' in"):
        make_current(GriddedCurrent(file=str(nc), eastward="water_u"), 3)
    with pytest.raises(ScenarioError, match="current.file: no such file"):
        make_current(GriddedCurrent(file=str(tmp_path / "none.nc")), 3)
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(ScenarioError, match="current.file: cannot read"):
        make_current(GriddedCurrent(file=str(bad)), 3)


# -- drift and the planner's prediction -------------------------------------------------------


def test_kinematic_and_point_vehicles_drift_with_the_current() -> None:
    c = np.array([0.0, 0.5, 0.0])
    s = kinematic_step(state_from((0.0, 0.0, 10.0), 0.0, 0.0), 0.0, 0.0, 2.0,
                       VehicleParams(speed_mps=1.5), current=c)
    np.testing.assert_allclose(s[:3], [3.0, 1.0, 10.0])
    res = run_episode(_scenario(vehicle={"model": "point"}, t_max_s=20.0,
                                current={"kind": "constant", "velocity_mps": [0, 0.4, 0]}))
    np.testing.assert_allclose(res.position[1], [0.15, 0.04, 20.0])  # flow + current, 0.1 s
    assert 7.0 < res.position[-1, 1] < 8.0  # 0.4 m/s for 20 s, the flow pulling it back


def test_the_planner_is_told_the_current(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[Any] = []
    plan = StraightPlanner.plan

    def spy(self: StraightPlanner, ob: Any) -> Any:
        seen.append(ob.current)
        return plan(self, ob)

    monkeypatch.setattr(StraightPlanner, "plan", spy)
    run_episode(_scenario(planner={"name": "straight"}, t_max_s=2.0,
                          current={"kind": "profile", "depths_m": [0, 40],
                                   "velocities_mps": [[0.4, 0.0], [0.0, 0.0]]}))
    np.testing.assert_allclose(seen[0], [0.2, 0.0, 0.0])
    run_episode(_scenario(planner={"name": "straight"}, t_max_s=1.0))
    assert seen[-1] is None


def test_rolling_prediction_goes_at_the_ground_speed_along_the_flow() -> None:
    base = FlowParams(speed=1.5)
    kw: dict[str, Any] = dict(position=[0.0, 0.0, 10.0], heading=0.0, pitch=0.0,
                              goal=[100.0, 0.0, 10.0], base=base, horizon_steps=10, step_s=1.0,
                              vehicle=VehicleParams(),
                              obstacles=ObstacleSet.from_obstacles([sphere((50.0, 900.0, 10.0),
                                                                           3.0)]))
    still = evaluate_candidates([[1.0, 1.0, 0.0]], **kw)
    cross = evaluate_candidates([[1.0, 1.0, 0.0]], current=[0.0, 0.9, 0.0], **kw)
    head = evaluate_candidates([[1.0, 1.0, 0.0]], current=[-0.5, 0.0, 0.0], **kw)
    steps = lambda s: np.linalg.norm(np.diff(s.paths[0], axis=0), axis=1)  # noqa: E731
    np.testing.assert_allclose(steps(still), 1.5, rtol=1e-9)
    np.testing.assert_allclose(steps(cross), math.sqrt(1.5**2 - 0.9**2), rtol=1e-3)
    np.testing.assert_allclose(steps(head), 1.0, rtol=1e-3)
    assert np.abs(cross.paths[0][:, 1]).max() < 0.05  # it holds the course: no sideways drift
    beyond = evaluate_candidates([[1.0, 1.0, 0.0]], current=[0.0, 2.0, 0.0], **kw)
    assert not beyond.feasible[0]  # a cross-current faster than the vehicle


def test_turn_check_drifts_with_the_current() -> None:
    v = VehicleParams()
    args = ([0.0, 0.0, 0.0], 0.0, 0.0, 1.5, [0.0], [0.0], [[20.0, 10.0, 0.0]],
            [[0.0, 0.0, 0.0]], [3.0])
    still = predict_gaps(*args, vehicle=v)
    drift = predict_gaps(*args, vehicle=v, current=[0.0, 0.5, 0.0])
    assert still.gap[0] > 5.0 > drift.gap[0]  # drifted towards the obstacle at 10 m east


# -- ILOS and ALOS against LOS on a straight leg in a cross-current ----------------------------


def _cross_track(vehicle: str, guidance: str) -> float:
    remus = vehicle == "remus100"
    sc = _scenario(vehicle={"model": vehicle}, dt_s=0.02 if remus else 0.1, dt_plan_s=0.1,
                   dt_control_s=0.02 if remus else None, t_max_s=110.0 if remus else 180.0,
                   tracker={"guidance": guidance},
                   current={"kind": "constant", "velocity_mps": [0.0, 0.5, 0.0]})
    res = run_episode(sc)
    x, y = res.position[:, 0], res.position[:, 1]
    steady = (x > 100.0) & (x < 250.0)
    assert steady.sum() > 100
    return float(np.abs(y[steady]).max())


@pytest.mark.parametrize("vehicle", ["kinematic", "remus100"])
def test_ilos_and_alos_hold_the_leg_where_los_drifts_metres(vehicle: str) -> None:
    """0.5 m/s across a 400 m leg: plain LOS (pure pursuit of the goal) drifts metres off the
    line, ILOS and ALOS keep under 0.5 m once past the first 100 m."""
    assert _cross_track(vehicle, "los") > 5.0
    assert _cross_track(vehicle, "ilos") < 0.5
    assert _cross_track(vehicle, "alos") < 0.5
