"""The ``fluidnav bench`` commands: export, run, failures, and their --json."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from fluidnav import cli
from fluidnav.bench.standard import SuiteSpec, episode
from fluidnav.metrics import episode_metrics
from fluidnav.scenarios import load_scenario
from fluidnav.sim.episode import run_episode

runner = CliRunner()
SMALL = ["--episodes", "1", "--categories", "crossing,static-sparse", "--dims", "2"]


def test_export_writes_the_suite_as_scenario_files(tmp_path: Path) -> None:
    res = runner.invoke(cli.app, ["bench", "export", "--out", str(tmp_path), *SMALL, "--json"])
    assert res.exit_code == 0, res.output
    listed = json.loads(res.stdout)
    assert [e["episode"] for e in listed] == ["crossing-2d-0000", "static-sparse-2d-0000"]
    for e in listed:
        loaded = load_scenario(e["file"]).scenario
        ep = episode(SuiteSpec(), e["category"], 2, 0)
        assert loaded.obstacles == ep.scenario.obstacles and loaded.goal == ep.scenario.goal
        assert e["witness_clearance_m"] >= 1.0


def test_a_failed_episode_is_written_out_as_one_file_that_reproduces_it(tmp_path: Path) -> None:
    db, out = tmp_path / "b.sqlite", tmp_path / "out"
    res = runner.invoke(cli.app, ["bench", "run", "--db", str(db), "--out", str(out),
                                  "--planners", "straight", "--workers", "1", "--no-plots",
                                  "--json", *SMALL])
    assert res.exit_code == 0, res.output
    cells = {(c["planner"], c["category"], c["dims"]): c for c in json.loads(res.stdout)}
    crossing = cells[("straight", "crossing", 2)]
    assert crossing["episodes"] == 1 and crossing["success"] == 0.0
    assert cells[("straight", "all", 0)]["episodes"] == 2
    assert (out / "summary.md").exists() and (out / "summary.csv").exists()
    res = runner.invoke(cli.app, ["bench", "failures", "--db", str(db), "--out",
                                  str(tmp_path / "failed"), "--json"])
    assert res.exit_code == 0, res.output
    failed = json.loads(res.stdout)
    # straight does not avoid: the vessel and the rock across the track both stop it
    assert [f["episode"] for f in failed] == ["crossing-2d-0000", "static-sparse-2d-0000"]
    for f in failed:
        sc = load_scenario(f["file"]).scenario
        assert sc.planner.name == "straight"
        again = run_episode(sc, seed=sc.seed)
        assert episode_metrics(again)["status"] == f["status"]
