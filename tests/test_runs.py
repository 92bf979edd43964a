"""A run directory read back (``fluidnav.runs``), from synthetic runs (:mod:`viz_runs`)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fluidnav import numbers, runs
from fluidnav.errors import OutputError
from fluidnav.runs import write_trajectory
from fluidnav.sim.result import EpisodeResult
from viz_runs import scene_2d, scene_3d, synthetic, write_run_with_metrics


@pytest.fixture(scope="module")
def run3() -> EpisodeResult:
    return synthetic(scene_3d())


@pytest.fixture(scope="module")
def run2() -> EpisodeResult:
    return synthetic(scene_2d())


# -- run directory ------------------------------------------------------------------------------


def test_load_run_round_trip(tmp_path: Path, run3: EpisodeResult) -> None:
    d = write_run_with_metrics(tmp_path / "run", run3)
    back = runs.load_run(d, scenario=run3.scenario)
    np.testing.assert_allclose(back.t, run3.t, rtol=5e-12, atol=0)
    np.testing.assert_allclose(back.position, run3.position, rtol=5e-12, atol=1e-12)
    np.testing.assert_allclose(back.psi, run3.psi, atol=1e-12)
    np.testing.assert_allclose(back.q, run3.q, atol=1e-12)
    np.testing.assert_array_equal(back.mode, run3.mode)
    np.testing.assert_array_equal(back.threat, run3.threat)
    np.testing.assert_allclose(back.target, run3.target, atol=1e-12)
    assert np.all(np.isnan(back.target[run3.threat < 0]))
    assert back.status == "reached"


def test_load_run_2d_and_status_without_metrics(tmp_path: Path, run2: EpisodeResult) -> None:
    d = tmp_path / "run2"
    d.mkdir()
    write_trajectory(run2, d)
    back = runs.load_run(d, scenario=run2.scenario)
    assert back.dims == 2 and back.status == "reached"
    np.testing.assert_allclose(back.target, run2.target, atol=1e-12)


def _one_line_error(exc_type: type, fn, *args, **kw) -> str:
    with pytest.raises(exc_type) as err:
        fn(*args, **kw)
    msg = str(err.value)
    assert "\n" not in msg
    return msg


def test_load_run_errors(tmp_path: Path, run2: EpisodeResult) -> None:
    sc = run2.scenario
    msg = _one_line_error(OutputError, runs.load_run, tmp_path / "nope", scenario=sc)
    assert "not a run directory" in msg
    d = tmp_path / "r"
    d.mkdir()
    msg = _one_line_error(OutputError, runs.load_run, d, scenario=sc)
    assert "trajectory.csv: not found" in msg
    msg = _one_line_error(OutputError, runs.load_run, d)
    assert "scenario.yaml: not found" in msg
    write_trajectory(run2, d)
    good = (d / "trajectory.csv").read_text().splitlines()

    def bad_traj(lines: list[str]) -> str:
        (d / "trajectory.csv").write_text("\n".join(lines) + "\n")
        return _one_line_error(OutputError, runs.load_run, d, scenario=sc)

    assert "empty file" in bad_traj([])
    assert "no samples" in bad_traj(good[:1])
    assert "line 1: expected the header" in bad_traj(["a,b"] + good[1:])
    row = good[3].split(",")
    row[1] = "abc"
    assert "line 4: column x_m: expected a number, got 'abc'" in bad_traj(
        good[:3] + [",".join(row)] + good[4:])
    row = good[3].split(",")
    row[9] = "cruise"
    assert "line 4: column mode: expected one of track, evade, recover" in bad_traj(
        good[:3] + [",".join(row)] + good[4:])
    assert "line 3: expected 12 values, got 3" in bad_traj(good[:2] + ["1,2,3"] + good[3:])
    assert "times must increase" in bad_traj(good[:3] + [good[2]] + good[4:])
    (d / "trajectory.csv").write_text("\n".join(good) + "\n")
    g = (d / "guidance.csv").read_text().splitlines()
    (d / "guidance.csv").write_text("\n".join(g[:2] + [g[2].replace("boat", "ghost")]) + "\n")
    assert "no obstacle 'ghost'" in _one_line_error(OutputError, runs.load_run, d, scenario=sc)
    (d / "guidance.csv").write_text("\n".join(g[:1] + ["0.05,1,2,3,boat"]) + "\n")
    assert "is not a time of trajectory.csv" in _one_line_error(OutputError, runs.load_run, d,
                                                                 scenario=sc)
    (d / "guidance.csv").write_text("\n".join(g) + "\n")
    (d / "metrics.json").write_text("{not json")
    assert "metrics.json: not valid JSON" in _one_line_error(OutputError, runs.load_run, d,
                                                             scenario=sc)
    (d / "metrics.json").write_text('{"status": "won"}')
    assert "status: expected one of" in _one_line_error(OutputError, runs.load_run, d,
                                                        scenario=sc)


def test_a_simulated_run_round_trips_every_column_and_file(tmp_path: Path) -> None:
    """write_run then load_run: the arrays back to within half a unit in the 12th
    significant digit (the files hold 12 digits: no float noise), the vehicle model's own
    columns too, and the scenario.yaml that loads to the same scenario."""
    import dataclasses

    from fluidnav.metrics import episode_metrics
    from fluidnav.scenarios import as_run_dict, load_scenario
    from fluidnav.sim.episode import run_episode

    loaded = load_scenario("crossing")
    res = run_episode(loaded.scenario)
    res = dataclasses.replace(res, extra={"rpm": np.linspace(0.0, 1525.0, len(res))})
    files = runs.write_run(res, as_run_dict(loaded.model), tmp_path / "run")
    assert [f.name for f in files] == list(runs.RUN_FILES)
    back = runs.load_run(tmp_path / "run")
    assert back.scenario == loaded.scenario
    assert back.status == res.status
    for name in ("t", "position", "speed", "clearance"):
        np.testing.assert_allclose(getattr(back, name), getattr(res, name), rtol=5e-12,
                                   atol=0, err_msg=name)
    for name in ("psi", "theta", "r", "q"):  # radians -> degrees (12 digits) -> radians
        np.testing.assert_allclose(getattr(back, name), getattr(res, name), rtol=5.1e-12,
                                   atol=1e-300, err_msg=name)
    assert not np.array_equal(back.position, res.position)  # rounded: the noise has gone
    np.testing.assert_array_equal(back.mode, res.mode)
    np.testing.assert_array_equal(back.threat, res.threat)
    evading = res.threat >= 0
    assert evading.any()
    np.testing.assert_allclose(back.target[evading], res.target[evading], rtol=5e-12, atol=0)
    np.testing.assert_allclose(back.extra["rpm"], res.extra["rpm"], rtol=5e-12, atol=0)
    assert runs.read_metrics(tmp_path / "run") == runs.jsonable(episode_metrics(res))
    assert runs.written_by_fluidnav(tmp_path / "run")
    header = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0]
    assert header == ",".join((*runs.TRAJECTORY_COLUMNS, "rpm"))


# -- numbers without float noise ----------------------------------------------------------------


def _digits(text: str) -> int:
    """Significant digits of a float's text (``1.25e-05`` -> 3)."""
    mantissa = text.split("e")[0].lstrip("-").replace(".", "").strip("0")
    return len(mantissa)


@pytest.mark.parametrize(("x", "text"), [
    (1.5000000000000002, "1.5"), (0.1 + 0.2, "0.3"), (14.999999999999998, "15.0"),
    (-0.0, "0.0"), (100.0, "100.0"), (1e-05, "1e-05"), (123456789012345.0, "123456789012000.0"),
    (-7.273825419728996e-10, "-7.27382541973e-10"), (math.inf, "inf"), (-math.inf, "-inf"),
])
def test_number_text_drops_the_noise_and_keeps_12_digits(x: float, text: str) -> None:
    assert numbers.number_text(x) == text


@settings(max_examples=500, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False))
def test_clean_float_moves_no_value_by_more_than_5e_12_of_itself(x: float) -> None:
    c = numbers.clean_float(x)
    assert abs(c - x) <= 5e-12 * abs(x) + 5e-324  # (the last term: subnormals)
    assert numbers.clean_float(c) == c  # idempotent: rounding a written number changes nothing
    assert _digits(repr(c)) <= numbers.SIGNIFICANT_DIGITS
    assert float(numbers.number_text(x)) == c


@settings(max_examples=2000, deadline=None)
@given(st.lists(st.floats() | st.integers(-10**13, 10**13).map(float)
                | st.tuples(st.floats(-1e6, 1e6), st.integers(0, 13)).map(lambda a: round(*a)),
                min_size=1, max_size=8))
def test_number_texts_writes_each_value_as_number_text(xs: list[float]) -> None:
    # the column writer skips the round trip through a float where .12g is positional
    assert numbers.number_texts(xs) == [numbers.number_text(x) for x in xs]


_cell_values = (st.floats() | st.integers(-10**13, 10**13).map(float)
                | st.tuples(st.floats(-1e6, 1e6), st.integers(0, 13)).map(lambda a: round(*a))
                | st.sampled_from([-0.0, 1e-4, 9.99999999999995e-5, 999999999999.4,
                                   999999999999.6, 7.000000000005, 2.9999999999999996]))


@settings(max_examples=1000, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.lists(
    st.lists(_cell_values, min_size=n, max_size=n)
    | st.lists(st.text("ab,\"", min_size=1, max_size=3), min_size=n, max_size=n),
    min_size=1, max_size=5)))
def test_number_rows_writes_each_row_as_its_cells_number_texts(columns: list[list]) -> None:
    # the table writer formats a row in one operation and rewrites only the cells the format
    # may write differently (whole numbers, exponents, -0, inf, NaN): the same text
    texts = [c if isinstance(c[0], str) else numbers.number_texts(c) for c in columns]
    assert numbers.number_rows(columns) == [",".join(r) for r in zip(*texts, strict=True)]


def test_number_rows_on_long_columns_of_whole_numbers_and_some_noise() -> None:
    # a column mostly of whole numbers is written cell by cell, a few in another row by row,
    # a column of one value once
    rng = np.random.default_rng(3)
    t = 0.02 * np.arange(2000)
    noisy = rng.standard_normal(2000) * 40.0
    noisy[::97] = np.round(noisy[::97])
    whole = np.round(rng.uniform(0, 1525, 2000))
    cols = [t, noisy, whole, np.full(2000, 20.0), np.full(2000, -0.0), ["track"] * 2000]
    texts = [numbers.number_texts(c) for c in cols[:5]] + [cols[5]]
    assert numbers.number_rows(cols) == [",".join(r) for r in zip(*texts, strict=True)]


def test_the_run_files_hold_no_float_noise(tmp_path: Path, run3: EpisodeResult) -> None:
    from fluidnav.metrics import episode_metrics

    d = tmp_path / "run"
    runs.write_run(run3, {}, d, metrics=episode_metrics(run3))
    for name in ("trajectory.csv", "guidance.csv", "obstacles.csv", "metrics.json"):
        text = (d / name).read_text()
        found = re.findall(r"-?\d[\d.]*(?:e[-+]?\d+)?", text)
        assert found, name
        assert max(_digits(m) for m in found) <= numbers.SIGNIFICANT_DIGITS, name
    assert "0.6000000000000001" not in (d / "trajectory.csv").read_text()


# -- obstacles.csv ------------------------------------------------------------------------------


def _result_at(sc, t: np.ndarray) -> EpisodeResult:
    """A result of ``sc`` sampled at ``t`` (only the scenario and the times matter here)."""
    n = len(t)
    d = sc.dims
    return EpisodeResult(
        scenario=sc, status="timeout", t=t, position=np.zeros((n, d)), psi=np.zeros(n),
        theta=np.zeros(n), r=np.zeros(n), q=np.zeros(n), speed=np.ones(n),
        mode=np.array(["track"] * n), clearance=np.ones(n), nearest=np.full(n, -1),
        target=np.full((n, d), np.nan), threat=np.full(n, -1), planning_s=np.full(n, np.nan),
    )


def test_obstacles_csv_has_the_obstacles_where_the_simulation_has_them() -> None:
    """A moving obstacle at every sample while it exists (constant velocity, a waypoint
    trajectory, a sudden one), a static one once when it appears; at the centre the simulated
    world has it; time-major."""
    from fluidnav.obstacles import cylinder, sphere
    from fluidnav.sim.config import Scenario
    from fluidnav.sim.world import World

    obstacles = (
        sphere((30.0, 5.0, 10.0), 3.0, id="rock"),
        sphere((60.0, -20.0, 10.0), 2.0, velocity=(0.0, 0.7, -0.1), id="boat"),
        cylinder((45.0, 10.0, 10.0), 2.0, 10.0, trajectory=((0, 45, 10, 10), (4, 45, 2, 12)),
                 id="sub, 2"),
        sphere((80.0, 0.0, 10.0), 2.0, velocity=(-0.5, 0.0, 0.0), appear_at=2.0),
        sphere((90.0, 0.0, 10.0), 2.0, appear_at=3.0, id="sudden"),
    )
    sc = Scenario(obstacles=obstacles, t_max_s=5.0)
    t = np.arange(51) * 0.1
    text = runs.obstacles_csv(_result_at(sc, t))
    import csv

    rows = list(csv.reader(text.splitlines()))
    assert tuple(rows[0]) == runs.OBSTACLE_COLUMNS
    rows = rows[1:]
    assert [r[1] for r in rows[:4]] == ["rock", "boat", "sub, 2", "boat"]
    count = {name: sum(r[1] == name for r in rows) for name in ("rock", "boat", "sub, 2",
                                                               "obstacle3", "sudden")}
    assert count == {"rock": 1, "boat": 51, "sub, 2": 51, "obstacle3": int(np.sum(t >= 2.0)),
                     "sudden": 1}
    times = [float(r[0]) for r in rows]
    assert times == sorted(times)  # time-major
    assert next(float(r[0]) for r in rows if r[1] == "obstacle3") == 2.0
    assert next(float(r[0]) for r in rows if r[1] == "sudden") == 3.0
    world = World(obstacles, 3)
    for row in rows:
        tt = float(row[0])
        k = world.ids.index(row[1])
        assert k in world.existing(tt)
        np.testing.assert_allclose([float(x) for x in row[2:]], world.positions(tt)[k],
                                   rtol=5e-12, atol=1e-12)
    assert "0.30000000000000004" not in text and "\n0.3,boat," in text


def test_obstacles_csv_in_the_plane_and_as_a_dataframe(tmp_path: Path, run2: EpisodeResult) -> None:
    pd = pytest.importorskip("pandas", reason="pandas is the [pandas] extra")
    from fluidnav.metrics import episode_metrics

    runs.write_run(run2, {}, tmp_path / "run", metrics=episode_metrics(run2))
    df = pd.read_csv(tmp_path / "run" / "obstacles.csv")
    assert list(df.columns) == list(runs.OBSTACLE_COLUMNS)
    assert (df["z_m"] == 0.0).all()
    x = df.pivot(index="t_s", columns="obstacle", values="x_m").ffill()
    assert len(x) == len(run2) and x.notna().all().all()
    moving = [o for o in run2.scenario.obstacles if o.is_moving]
    static = [o for o in run2.scenario.obstacles if not o.is_moving]
    assert moving and static
    for o in run2.scenario.obstacles:
        np.testing.assert_allclose(x[o.id].to_numpy(), [o.position_at(t)[0] for t in run2.t],
                                   rtol=5e-12)
