"""A planner from another package: found through its entry point, built from the scenario,
its own options validated strictly; the CLI lists and runs it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from fluidnav.errors import ScenarioError
from fluidnav.planners.base import PLANNERS, check_planner, make_planner
from fluidnav.scenarios import scenario_from_data
from fluidnav.sim.episode import run_episode

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "planner-plugin"

SCENE = {
    "schema_version": 1,
    "name": "plugin-scene",
    "t_max_s": 120,
    "start": {"position_m": [0, 0, 10]},
    "goal": {"position_m": [60, 20, 12]},
    "planner": {"name": "straight-demo", "options": {"lookahead_m": 8}},
}


def _install(site: Path) -> Path:
    """The example package as an installed distribution in ``site`` (what pip would leave)."""
    shutil.copytree(EXAMPLE / "src" / "fluidnav_straight_demo", site / "fluidnav_straight_demo")
    info = site / "fluidnav_straight_demo-0.1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fluidnav-straight-demo\n"
                                   "Version: 0.1.0\n")
    (info / "entry_points.txt").write_text(
        "[fluidnav.planners]\nstraight-demo = fluidnav_straight_demo:StraightDemoPlanner\n")
    return site


@pytest.fixture()
def plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    site = _install(tmp_path / "site")
    monkeypatch.syspath_prepend(str(site))
    PLANNERS.refresh()
    yield site
    sys.modules.pop("fluidnav_straight_demo", None)
    monkeypatch.undo()
    PLANNERS.refresh()


def test_the_entry_point_registers_the_planner(plugin: Path) -> None:
    assert "straight-demo" in PLANNERS.names()
    assert PLANNERS.origin("straight-demo") == "fluidnav_straight_demo:StraightDemoPlanner"
    sc = scenario_from_data(SCENE).scenario
    assert sc.planner.options.lookahead_m == 8.0
    planner = make_planner(sc)
    check_planner(planner)
    res = run_episode(sc)
    assert res.status == "reached"


def test_a_misspelt_option_names_the_key(plugin: Path) -> None:
    data = {**SCENE, "planner": {"name": "straight-demo", "options": {"lookahed_m": 8}}}
    with pytest.raises(ScenarioError, match=r"^planner\.options: unknown key 'lookahed_m' "
                       r"\(did you mean 'lookahead_m'\?\)$"):
        scenario_from_data(data)
    bad = {**SCENE, "planner": {"name": "straight-demo", "options": {"lookahead_m": -1}}}
    with pytest.raises(ScenarioError, match=r"^planner\.options\.lookahead_m: must be > 0, "
                       r"got -1$"):
        scenario_from_data(bad)


def test_options_of_a_planner_that_takes_none_are_refused() -> None:
    data = {**SCENE, "planner": {"name": "ifds", "options": {"gain": 1}}}
    with pytest.raises(ScenarioError, match=r"^planner\.options\.gain: unknown key \(planner "
                       r"'ifds' takes no options\)$"):
        scenario_from_data(data)


def test_without_the_plugin_the_name_is_unknown() -> None:
    with pytest.raises(ScenarioError, match=r"planner\.name: unknown planner 'straight-demo'"):
        scenario_from_data(SCENE)


def _cli(args: list[str], site: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(site)}
    return subprocess.run([sys.executable, "-m", "fluidnav", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=300)


def test_the_cli_lists_and_runs_the_plugin(tmp_path: Path) -> None:
    site = _install(tmp_path / "site")
    listed = _cli(["planners"], site, tmp_path)
    assert listed.returncode == 0, listed.stderr
    line = next(ln for ln in listed.stdout.splitlines() if ln.startswith("straight-demo"))
    assert "[fluidnav_straight_demo:StraightDemoPlanner]" in line
    scene = tmp_path / "scene.yaml"
    scene.write_text(yaml.safe_dump(SCENE))
    ran = _cli(["run", str(scene), "--out", "run", "--no-plot"], site, tmp_path)
    assert ran.returncode == 0, ran.stderr
    assert "plugin-scene: reached" in ran.stdout
    scene.write_text(yaml.safe_dump(
        {**SCENE, "planner": {"name": "straight-demo", "options": {"lookahed_m": 8}}}))
    bad = _cli(["run", str(scene), "--out", "run2", "--no-plot"], site, tmp_path)
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        f"error: {scene}: planner.options: unknown key 'lookahed_m' (did you mean "
        "'lookahead_m'?)"]


def test_the_installed_entry_points_are_read_once_for_every_registry(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.metadata

    from fluidnav.sensing import SENSORS
    from fluidnav.vehicles import VEHICLES

    calls: list[object] = []
    own = importlib.metadata.entry_points

    def counted(**params: object) -> object:
        calls.append(params)
        return own(**params)  # type: ignore[arg-type]

    monkeypatch.setattr(importlib.metadata, "entry_points", counted)
    registries = (PLANNERS, VEHICLES, SENSORS)
    try:
        for reg in registries:
            reg.refresh()
        assert all(reg.names() for reg in registries) and "hybrid" in PLANNERS
        assert calls == [{}]  # one scan, not one a registry
    finally:
        monkeypatch.undo()
        for reg in registries:
            reg.refresh()
