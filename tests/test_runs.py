"""A run directory read back (``fluidnav.runs``), from synthetic runs (:mod:`viz_runs`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from fluidnav import runs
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
    np.testing.assert_array_equal(back.t, run3.t)
    np.testing.assert_allclose(back.position, run3.position, rtol=0, atol=1e-12)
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
    """write_run then load_run: the arrays back to the bit (CSV holds repr; angles to the
    rounding of degrees and back), the vehicle model's own columns too, and the scenario.yaml
    that loads to the same scenario."""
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
        np.testing.assert_array_equal(getattr(back, name), getattr(res, name), err_msg=name)
    for name in ("psi", "theta", "r", "q"):  # radians -> degrees -> radians
        np.testing.assert_allclose(getattr(back, name), getattr(res, name), rtol=1e-15,
                                   atol=1e-17, err_msg=name)
    np.testing.assert_array_equal(back.mode, res.mode)
    np.testing.assert_array_equal(back.threat, res.threat)
    evading = res.threat >= 0
    assert evading.any()
    np.testing.assert_array_equal(back.target[evading], res.target[evading])
    np.testing.assert_array_equal(back.extra["rpm"], res.extra["rpm"])
    assert runs.read_metrics(tmp_path / "run") == runs.jsonable(episode_metrics(res))
    assert runs.written_by_fluidnav(tmp_path / "run")
    header = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0]
    assert header == ",".join((*runs.TRAJECTORY_COLUMNS, "rpm"))
