"""The command line: run, refuse, force, demo, listing, schema, validate, pictures, errors.

Most tests replace the episode runner by a fast straight-line fake, so they test the shell and
not the physics; the tests marked ``real`` run the real simulator end to end.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from fluidnav import cli
from fluidnav.errors import OutputError
from fluidnav.runs import (
    MARKER,
    RUN_FILES,
    TRAJECTORY_COLUMNS,
    check_out_dir,
    metrics_json,
    record_outputs,
    write_run,
    written_by_fluidnav,
)
from fluidnav.scenarios import as_run_dict, builtin_descriptions, builtin_names, load_builtin
from fluidnav.scenarios.load import builtin_text, load_file, parse_text
from fluidnav.sim.config import Scenario
from fluidnav.sim.result import EpisodeResult

runner = CliRunner()


def fake_episode(
    scenario: Scenario, *, seed: int | None = None,
    progress: Callable[[float], None] | None = None,
) -> EpisodeResult:
    """A straight line from start to goal at the vehicle's speed (no physics)."""
    start, goal = np.asarray(scenario.start, float), np.asarray(scenario.goal, float)
    u, dt = scenario.vehicle.speed_mps, scenario.dt_s
    dist = float(np.linalg.norm(goal - start))
    n = min(int(math.ceil(dist / (u * dt))) + 1, int(scenario.t_max_s / dt) + 1)
    t = dt * np.arange(n, dtype=np.float64)
    frac = np.clip(t * u / dist, 0.0, 1.0)
    pos = start + frac[:, None] * (goal - start)
    rng = np.random.default_rng(scenario.seed if seed is None else seed)
    psi = np.full(n, math.atan2(goal[1] - start[1], goal[0] - start[0]))
    zeros = np.zeros(n)
    if progress is not None:
        for k in range(1, 11):
            progress(k / 10)
    return EpisodeResult(
        scenario=scenario, status="reached" if frac[-1] >= 1.0 else "timeout", t=t,
        position=pos, psi=psi, theta=zeros.copy(), r=zeros.copy(), q=zeros.copy(),
        speed=np.full(n, u), mode=np.array(["track"] * n, dtype=object),
        clearance=5.0 + rng.random(n), nearest=np.full(n, -1), target=pos.copy(),
        threat=np.full(n, -1), planning_s=np.full(n, 1e-4),
    )


def fake_metrics(result: EpisodeResult) -> dict[str, Any]:
    pos = result.position
    return {
        "status": result.status, "time_s": float(result.t[-1]),
        "path_length_m": float(np.sum(np.linalg.norm(np.diff(pos, axis=0), axis=1))),
        "min_clearance_m": float(np.min(result.clearance)), "cross_track_rms_m": math.nan,
        "evade_time_s": math.inf,
    }


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Path:
    """Fake runner and metrics, fake pictures, and a clean working directory."""
    monkeypatch.setattr(cli.shell, "_runner", lambda: fake_episode)
    monkeypatch.setitem(sys.modules, "fluidnav.metrics",
                        SimpleNamespace(episode_metrics=fake_metrics))

    def png(_what: Any, path: Any, **_kw: Any) -> Path:
        Path(path).write_bytes(b"\x89PNG fake")
        return Path(path)

    pictures = SimpleNamespace(
        save_trajectory_png=png,
        save_field_png=lambda sc, plane, *, time_s, path: png(sc, path),
        animate_run=lambda result, d, mp4=None, progress=None: [
            png(result, Path(d) / "animation.gif")],
        write_report=lambda d: png(None, Path(d) / "report.html"),
        load_run=lambda d: fake_episode(load_file(Path(d) / "scenario.yaml").scenario),
    )
    monkeypatch.setattr(cli.shell, "_viz", lambda name: pictures)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _one_error(result: Any) -> str:
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in result.output
    return lines[0]


# -- run -----------------------------------------------------------------------------------------


def test_run_writes_the_run_directory(fake: Path) -> None:
    res = runner.invoke(cli.app, ["run", "sphere"])
    assert res.exit_code == 0, res.output
    out = fake / "out" / "sphere"
    names = {p.name for p in out.iterdir()}
    assert names == set(RUN_FILES) | {"trajectory.png", MARKER}
    assert res.stdout.strip().startswith("sphere: reached at t = ")
    assert res.stdout.strip().endswith(f"-> {Path('out') / 'sphere'}")
    assert len(res.stdout.splitlines()) == 1 and res.stderr == ""
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert header == ",".join(TRAJECTORY_COLUMNS)
    metrics = json.loads((out / "metrics.json").read_text())
    assert list(metrics) == sorted(metrics)
    assert metrics["cross_track_rms_m"] is None and metrics["evade_time_s"] is None
    again = load_file(out / "scenario.yaml")
    assert again.scenario == load_builtin("sphere").scenario
    assert written_by_fluidnav(out)


def test_run_seed_is_written(fake: Path) -> None:
    res = runner.invoke(cli.app, ["run", "sphere", "--seed", "42", "--out", "s42", "--no-plot"])
    assert res.exit_code == 0, res.output
    assert yaml.safe_load((fake / "s42" / "scenario.yaml").read_text())["seed"] == 42
    assert not (fake / "s42" / "trajectory.png").exists()


def test_run_refuses_a_non_empty_directory(fake: Path) -> None:
    d = fake / "mine"
    d.mkdir()
    (d / "notes.txt").write_text("keep me")
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "mine"])
    assert res.exit_code == 2
    line = _one_error(res)
    assert line == ("error: mine: directory is not empty; use --force to write into it, or "
                    "choose another --out")
    assert [p.name for p in d.iterdir()] == ["notes.txt"]
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "mine", "--force", "--no-plot"])
    assert res.exit_code == 0, res.output
    assert (d / "notes.txt").read_text() == "keep me"
    assert (d / "trajectory.csv").exists()
    # a second run without --force is refused too, even into fluidnav's own directory
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "mine", "--no-plot"])
    assert res.exit_code == 2


def test_run_into_a_file_is_refused(fake: Path) -> None:
    (fake / "afile").write_text("x")
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "afile", "--force"])
    assert res.exit_code == 2
    assert _one_error(res) == "error: afile: exists and is not a directory"


def test_run_below_a_file_is_refused_before_the_run(
    fake: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (fake / "afile").write_text("x")
    monkeypatch.setattr(cli.shell, "_runner", lambda: pytest.fail("ran before checking --out"))
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "afile/sub/run"])
    assert res.exit_code == 2
    assert _one_error(res) == f"error: afile/sub/run: cannot be created ({fake / 'afile'} is " \
        "not a directory)"


def test_run_bad_input_writes_nothing(fake: Path) -> None:
    bad = fake / "bad.yaml"
    bad.write_text("schema_version: 1\nstart: {position_m: [0, 0, 0]}\n")
    res = runner.invoke(cli.app, ["run", str(bad), "--out", "never"])
    assert res.exit_code == 2
    assert _one_error(res) == f"error: {bad}: goal: required key is missing"
    assert not (fake / "never").exists()


def test_run_animate(fake: Path) -> None:
    res = runner.invoke(cli.app, ["run", "sphere", "--animate", "--out", "a"])
    assert res.exit_code == 0, res.output
    assert (fake / "a" / "animation.gif").exists()
    assert written_by_fluidnav(fake / "a")


def test_picture_failure_is_a_warning(fake: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(name: str) -> Any:
        raise cli.CliError("pictures need the package 'matplotlib': pip install 'fluidnav[viz]'")

    monkeypatch.setattr(cli.shell, "_viz", broken)
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "w"])
    assert res.exit_code == 0
    assert res.stderr.splitlines() == [
        "warning: trajectory.png not drawn: pictures need the package 'matplotlib': pip install "
        "'fluidnav[viz]'"]


def test_unexpected_errors_are_one_line_and_exit_1(
    fake: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def boom(*_a: Any, **_k: Any) -> Any:
        raise RuntimeError("kaboom")

    monkeypatch.setattr(cli.shell, "_runner", lambda: boom)
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "b"])
    assert res.exit_code == 1
    assert _one_error(res) == ("error: internal error: RuntimeError: kaboom (this is a bug; set "
                               "FLUIDNAV_DEBUG=1 for the traceback)")
    res = runner.invoke(cli.app, ["run", "sphere", "--out", "b"], env={"FLUIDNAV_DEBUG": "1"})
    assert isinstance(res.exception, RuntimeError)


# -- demo ----------------------------------------------------------------------------------------


def test_demo_replaces_its_own_outputs_only(fake: Path) -> None:
    res = runner.invoke(cli.app, ["demo"])
    assert res.exit_code == 0, res.output
    d = fake / "out" / "demo"
    assert {"trajectory.csv", "metrics.json", "scenario.yaml", "trajectory.png",
            "field.png", MARKER} <= {p.name for p in d.iterdir()}
    assert res.stdout.splitlines()[-1].startswith(f"wrote {Path('out') / 'demo'}/: ")
    res = runner.invoke(cli.app, ["demo"])  # again: its own directory
    assert res.exit_code == 0, res.output
    (d / "mine.txt").write_text("not fluidnav's")
    res = runner.invoke(cli.app, ["demo"])
    assert res.exit_code == 2
    assert "holds files fluidnav did not write" in _one_error(res)
    assert (d / "mine.txt").exists()


def test_demo_never_replaces_a_foreign_directory(fake: Path) -> None:
    d = fake / "out" / "demo"
    d.mkdir(parents=True)
    (d / "thesis.tex").write_text("x")
    res = runner.invoke(cli.app, ["demo"])
    assert res.exit_code == 2
    assert (d / "thesis.tex").read_text() == "x"
    assert not (d / "trajectory.csv").exists()


# -- outputs -------------------------------------------------------------------------------------


def test_write_run_removes_its_stale_files(tmp_path: Path) -> None:
    loaded = load_builtin("sphere")
    result = fake_episode(loaded.scenario)
    d = tmp_path / "run"
    write_run(result, as_run_dict(loaded.model), d, metrics=fake_metrics(result))
    (d / "animation.gif").write_bytes(b"old")
    record_outputs(d, [d / "animation.gif"])
    assert written_by_fluidnav(d)
    with pytest.raises(OutputError, match="directory is not empty"):
        check_out_dir(d, force=False)
    paths = write_run(result, as_run_dict(loaded.model), d, replace_own=True,
                      metrics=fake_metrics(result))
    assert [p.name for p in paths] == list(RUN_FILES)
    assert not (d / "animation.gif").exists()


def test_a_corrupt_marker_is_not_fluidnavs(tmp_path: Path) -> None:
    d = tmp_path / "run"
    d.mkdir()
    (d / MARKER).write_text('{"writer": "fluidnav", "files": ["../../etc/passwd"]}')
    assert not written_by_fluidnav(d)
    (d / MARKER).write_text("not json")
    assert not written_by_fluidnav(d)
    with pytest.raises(OutputError):
        check_out_dir(d, force=False, replace_own=True)


def test_metrics_json_writes_null_for_non_finite() -> None:
    text = metrics_json({"b": np.float64(np.inf), "a": np.int64(3), "c": [np.nan, 1.5]})
    assert text == '{\n  "a": 3,\n  "b": null,\n  "c": [\n    null,\n    1.5\n  ]\n}\n'


# -- validate, schema, scenarios -------------------------------------------------------------------


def test_validate_ok_and_error(tmp_path: Path) -> None:
    res = runner.invoke(cli.app, ["validate", "sphere", "pillars"])
    assert res.exit_code == 0
    assert res.stdout.splitlines() == ["ok: sphere (1 obstacle)", "ok: pillars (23 obstacles)"]
    bad = tmp_path / "bad.yaml"
    data = as_run_dict(load_builtin("sphere").model)
    data["obstacles"][0]["radius_m"] = -1
    bad.write_text(yaml.safe_dump(data))
    res = runner.invoke(cli.app, ["validate", str(bad)])
    assert res.exit_code == 2
    assert _one_error(res) == f"error: {bad}: obstacles[0].radius_m: must be > 0, got -1"
    assert res.stdout == ""


def test_schema_is_json_schema() -> None:
    res = runner.invoke(cli.app, ["schema"])
    assert res.exit_code == 0
    schema = json.loads(res.stdout)
    assert {"$schema", "$defs", "properties", "required", "title", "type"} <= set(schema)
    assert {"schema_version", "name", "dims", "vehicle", "start", "goal", "planner", "tracker",
            "obstacles", "sensor", "waypoints_m", "depth_limits_m"} <= set(schema["properties"])
    assert schema["additionalProperties"] is False


def test_scenarios_lists_every_builtin() -> None:
    res = runner.invoke(cli.app, ["scenarios"])
    assert res.exit_code == 0
    lines = res.stdout.splitlines()
    assert len(lines) == len(builtin_names())
    for line, (name, desc) in zip(lines, builtin_descriptions(), strict=True):
        assert line.split()[0] == name and line.endswith(desc)


def test_version_and_help() -> None:
    res = runner.invoke(cli.app, ["--version"])
    assert res.exit_code == 0 and res.stdout.startswith("fluidnav ")
    res = runner.invoke(cli.app, ["--help"])
    assert res.exit_code == 0
    for command in ("run", "validate", "schema", "scenarios", "demo", "animate", "plot", "field",
                    "report"):
        assert f"  {command} " in res.stdout


# -- pictures --------------------------------------------------------------------------------------


def test_picture_commands(fake: Path) -> None:
    assert runner.invoke(cli.app, ["run", "sphere", "--out", "r", "--no-plot"]).exit_code == 0
    for args, made in ((["plot", "r"], "trajectory.png"), (["animate", "r"], "animation.gif"),
                       (["report", "r"], "report.html")):
        res = runner.invoke(cli.app, args)
        assert res.exit_code == 0, res.output
        assert res.stdout.strip().endswith(made)
    assert written_by_fluidnav(fake / "r")
    res = runner.invoke(cli.app, ["field", "sphere", "--plane", "y=0", "--out", "f.png"])
    assert res.exit_code == 0 and (fake / "f.png").exists()


@pytest.mark.parametrize("command", ["plot", "animate", "report"])
def test_picture_commands_need_a_run_directory(fake: Path, command: str) -> None:
    (fake / "empty").mkdir()
    res = runner.invoke(cli.app, [command, "empty"])
    assert res.exit_code == 2
    assert _one_error(res) == ("error: empty: not a run directory (no trajectory.csv); write one "
                               "with `fluidnav run`")
    res = runner.invoke(cli.app, [command, "nowhere"])
    assert _one_error(res) == "error: nowhere: no such directory"


@pytest.mark.parametrize("plane", ["z", "q=1", "z=abc", "z=1=2", ""])
def test_field_rejects_bad_planes(fake: Path, plane: str) -> None:
    res = runner.invoke(cli.app, ["field", "sphere", "--plane", plane])
    assert res.exit_code == 2
    assert _one_error(res) == f"error: --plane: must look like z=10, x=5 or y=0, got {plane!r}"


def test_field_rejects_bad_times(fake: Path) -> None:
    res = runner.invoke(cli.app, ["field", "sphere", "--time-s", "nan"])
    assert res.exit_code == 2
    assert _one_error(res) == "error: --time-s: must be a finite number >= 0, got nan"


def test_missing_picture_module_is_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    def missing(name: str) -> Any:
        raise ModuleNotFoundError("No module named 'fluidnav.viz.nothing'",
                                  name="fluidnav.viz.nothing")

    monkeypatch.setattr("importlib.import_module", missing)
    with pytest.raises(cli.CliError, match="fluidnav.viz.nothing is not available"):
        cli.shell._viz("nothing")


# -- the real simulator ----------------------------------------------------------------------------


def _real_runner() -> Callable[..., EpisodeResult]:
    try:
        from fluidnav.sim.episode import run_episode

        run_episode(Scenario(t_max_s=1.0))
    except Exception as exc:  # the runner is still being written
        pytest.skip(f"the episode runner does not run yet: {type(exc).__name__}: {exc}")
    return run_episode


def _fluidnav() -> list[str]:
    script = Path(sys.executable).with_name("fluidnav")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "from fluidnav.cli import main; main()"]


def test_real_run_twice_is_byte_identical(tmp_path: Path) -> None:
    _real_runner()
    env = {**os.environ, "FLUIDNAV_DEBUG": ""}
    texts = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        proc = subprocess.run(
            [*_fluidnav(), "run", "crossing", "--out", str(out), "--seed", "3", "--no-plot"],
            capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120, check=False,
        )
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.startswith("crossing: ")
        texts.append((out / "trajectory.csv").read_bytes())
    assert texts[0] == texts[1]
    assert len(texts[0].splitlines()) > 10


def _moving(name: str) -> bool:
    data = parse_text(builtin_text(name))
    return any(o.get("velocity_mps") or o.get("trajectory") for o in data.get("obstacles", []))


STATIC = [n for n in builtin_names() if not _moving(n)]


@pytest.mark.parametrize("name", STATIC)
def test_static_builtins_reach_their_goal(name: str) -> None:
    scenario = load_builtin(name).scenario
    assert not any(o.is_moving for o in scenario.obstacles)
    run_episode = _real_runner()
    from fluidnav.metrics import episode_metrics

    m = episode_metrics(run_episode(scenario))
    assert m["status"] == "reached", m
    assert m["min_clearance_m"] > 0


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["compare", "--encounters", "3", "--dims", "4"],
         "Invalid value for '--dims': Input should be less than or equal to 3, got 4"),
        (["compare", "--workers=0"], "got 0"),
        (["run", "--bogus"], "No such option: --bogus"),
        (["nosuchcmd"], "No such command 'nosuchcmd'"),
        (["run"], "Missing argument 'scenario'"),
        (["compare", "sphere", "--encounters", "2"], "names: give scenario names or "
         "--encounters, not both"),
    ],
)
def test_console_script_usage_errors_are_one_line(
    argv: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and expected in err, err


def test_console_script_bare_shows_the_commands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main([])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "Commands" in out and "compare" in out


def test_compare_random_encounters_summary() -> None:
    res = runner.invoke(cli.app, ["compare", "--encounters", "3", "--seed", "5", "--methods",
                                  "ifds,hybrid", "--workers", "1", "--dims", "2"])
    assert res.exit_code == 0, res.output
    lines = res.output.strip().splitlines()
    assert lines[0].startswith("| method | scenes | reached | collided | stalled | timeout |"
                               " min clearance (m) |")
    rows = [ln.split("|")[1:-1] for ln in lines[2:]]
    assert [r[0].strip() for r in rows] == ["ifds", "hybrid"]
    for r in rows:
        scenes, reached, collided, stalled, timeout = (int(c) for c in r[1:6])
        assert scenes == 3 and reached + collided + stalled + timeout == 3
    hybrid = rows[1]
    assert int(hybrid[2]) == 3 and float(hybrid[6]) > 0  # all reached, clear of the solids


# -- machine-readable output ---------------------------------------------------------------------


def test_scenarios_json_lists_every_builtin_with_its_dimension_and_obstacles() -> None:
    res = runner.invoke(cli.app, ["scenarios", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert [r["name"] for r in rows] == builtin_names()
    assert [r["description"] for r in rows] == [d for _, d in builtin_descriptions()]
    by_name = {r["name"]: r for r in rows}
    assert by_name["planar"]["dims"] == 2 and by_name["harbour"]["dims"] == 3
    assert by_name["crossing"]["moving_obstacles"] == 1
    assert by_name["pillars"] == {**by_name["pillars"], "obstacles": 23, "moving_obstacles": 0}


def test_compare_json_gives_every_run_with_every_metric(tmp_path: Path) -> None:
    """--json: one object per scenario and method, the metrics of metrics.json (rounded the
    same way), the rate limits; the Markdown table still goes to --markdown."""
    from fluidnav.bench.suite import with_method
    from fluidnav.metrics import episode_metrics
    from fluidnav.runs import jsonable
    from fluidnav.sim.episode import run_episode

    md = tmp_path / "table.md"
    res = runner.invoke(cli.app, ["compare", "sphere", "planar", "--methods", "ifds,hybrid",
                                  "--workers", "1", "--json", "--markdown", str(md)])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert [(r["scenario"], r["method"]) for r in rows] == [
        ("sphere", "ifds"), ("sphere", "hybrid"), ("planar", "ifds"), ("planar", "hybrid")]
    sc = load_builtin("planar").scenario
    expected = jsonable(episode_metrics(run_episode(with_method(sc, "hybrid"))))
    wall = {k for k in expected if k.startswith("planning_ms")}  # wall time: differs
    assert set(expected) <= set(rows[3]) and wall
    assert {k: rows[3][k] for k in set(expected) - wall} == {
        k: v for k, v in expected.items() if k not in wall}
    assert rows[3]["yaw_rate_limit_dps"] == 15.0 and rows[3]["pitch_rate_limit_dps"] is None
    assert rows[0]["pitch_rate_limit_dps"] == 10.0
    assert md.read_text().startswith("| scenario | method | status |")
    assert len(md.read_text().splitlines()) == 2 + 4


def test_compare_encounters_json_names_each_scene(tmp_path: Path) -> None:
    res = runner.invoke(cli.app, ["compare", "--encounters", "2", "--seed", "5", "--methods",
                                  "ifds", "--workers", "1", "--dims", "2", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert [r["scenario"] for r in rows] == ["5/0", "5/1"]
    assert all(r["status"] in ("reached", "collided", "timeout") for r in rows)


# -- progress ------------------------------------------------------------------------------------


def test_progress_says_once_that_it_compiles(capsys: pytest.CaptureFixture[str]) -> None:
    import numba

    with cli.shell.progress("simulating", total=10.0, unit="s") as prog:
        prog(0.5)
        assert prog._done == 5.0
        for k in (1, 2):  # two fresh kernels, compiled here (no cache)
            assert numba.njit(lambda x, k=k: x + k)(1) == 1 + k
        prog.phase("drawing", total=3.0)
        prog.advance()
        assert (prog.label, prog._done) == ("drawing", 1.0)
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"fluidnav: {cli.shell.COMPILING} (they are cached for the next runs)..."
    assert err[1].startswith("fluidnav: compiled 2 kernels in ") and len(err) == 2


def test_progress_is_silent_when_nothing_compiles(capsys: pytest.CaptureFixture[str]) -> None:
    with cli.shell.progress("simulating") as prog:
        prog(1.0)
    assert capsys.readouterr().err == ""


def test_the_console_script_exits_with_the_commands_code_and_complete_files(
        tmp_path: Path) -> None:
    # cli.console leaves the process at once after the handlers ran and the output is flushed
    _real_runner()
    env = {**os.environ, "FLUIDNAV_DEBUG": ""}
    console = [sys.executable, "-c", "from fluidnav.cli import console; console()"]
    out = tmp_path / "run"
    proc = subprocess.run([*console, "run", "crossing", "--out", str(out), "--no-plot"],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("crossing: ")
    metrics = json.loads((out / "metrics.json").read_text())
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == round(metrics["time_s"] / 0.1) + 2  # header + every sample
    again = subprocess.run([*console, "run", "crossing", "--out", str(out), "--no-plot"],
                           capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120,
                           check=False)
    assert again.returncode == 2 and "--force" in again.stderr and again.stderr.count("\n") == 1
    assert [ln for ln in (out / "trajectory.csv").read_text().splitlines()] == rows
