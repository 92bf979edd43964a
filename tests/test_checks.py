"""Goals the planner cannot reach are refused; gaps it cannot or will not pass are said."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from fluidnav import cli
from fluidnav.errors import ScenarioError
from fluidnav.obstacles import cone, cuboid, cylinder, sphere
from fluidnav.scenarios.checks import check_reachable, gap_notes, solid_gap
from fluidnav.scenarios.load import scenario_from_data
from fluidnav.sim.config import Scenario

runner = CliRunner()


def _file(tmp_path: Path, **kw: object) -> Path:
    data = {"schema_version": 1, "name": "gap", "start": {"position_m": [0, 0, 10]},
            "goal": {"position_m": [100, 0, 10]}, **kw}
    path = tmp_path / "gap.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_goal_inside_a_planning_envelope_is_refused_naming_the_obstacle() -> None:
    """The issue's case: a goal 1 m from a sphere, inside its 1.5 m planning envelope."""
    rock = sphere((50.0, 0.0, 10.0), 5.0, id="rock")
    sc = Scenario(goal=(56.0, 0.0, 10.0), obstacles=(rock,))
    with pytest.raises(ScenarioError, match=r"goal.position_m: inside the planning envelope of "
                       r"static obstacle 'rock' \(obstacles\[0\]\).*0.50 m deep"):
        check_reachable(sc)
    check_reachable(Scenario(goal=(56.6, 0.0, 10.0), obstacles=(rock,)))  # 1.6 m: fine
    with pytest.raises(ScenarioError, match=r"waypoints_m\[1\]: inside the planning envelope"):
        check_reachable(Scenario(waypoints=((20.0, 0.0, 10.0), (51.0, 0.0, 16.0)),
                                 obstacles=(rock,)))
    # a moving obstacle only passes over the goal: not refused
    check_reachable(Scenario(goal=(56.0, 0.0, 10.0), obstacles=(
        sphere((50.0, 0.0, 10.0), 5.0, velocity=(0.0, 1.0, 0.0)),)))


def test_the_gap_between_two_solids() -> None:
    """Alternating projections against what the geometry says."""
    a = sphere((0.0, 0.0, 0.0), 2.0)
    assert solid_gap(a, sphere((5.0, 0.0, 0.0), 1.0)) == pytest.approx(2.0, abs=1e-6)
    assert solid_gap(a, sphere((2.5, 0.0, 0.0), 1.0)) == 0.0
    box = cuboid((0.0, 0.0, 0.0), (1.0, 2.0, 3.0), orientation=(0.4, 0.0, 0.0))
    # the pile stands beside the box, 0.8 m off its +x face (in the box's frame)
    c, s = math.cos(0.4), math.sin(0.4)
    pile = cylinder((2.3 * c, 2.3 * s, 0.0), 0.5, 10.0)
    assert solid_gap(box, pile) == pytest.approx(0.8, abs=1e-5)
    # a cone's apex 0.3 m above a plate
    plate = cuboid((0.0, 0.0, 0.0), (5.0, 5.0, 0.1))
    seamount = cone((0.0, 0.0, 4.4), 3.0, 4.0)  # base at z = 4.4, apex at z = 0.4
    assert solid_gap(plate, seamount) == pytest.approx(0.3, abs=1e-5)
    assert solid_gap(seamount, plate) == pytest.approx(0.3, abs=1e-5)


def test_narrow_gaps_are_said_by_validate(tmp_path: Path) -> None:
    """0.8 m between two spheres: narrower than the vehicle (1 m)."""
    narrow = _file(tmp_path, obstacles=[
        {"id": "a", "shape": "sphere", "center_m": [50, 4.4, 10], "radius_m": 4},
        {"id": "b", "shape": "sphere", "center_m": [50, -4.4, 10], "radius_m": 4},
        {"id": "far", "shape": "sphere", "center_m": [80, 30, 10], "radius_m": 4},
    ])
    res = runner.invoke(cli.app, ["validate", str(narrow)])
    assert res.exit_code == 0
    assert res.stdout.splitlines() == [
        "ok: gap (3 obstacles)",
        "note: the gap between 'a' and 'b' is 0.80 m, narrower than the vehicle (1.00 m): it "
        "cannot pass between them",
    ]
    sc = scenario_from_data(yaml.safe_load(narrow.read_text())).scenario
    assert len(gap_notes(sc)) == 1
    # overlapping solids and wide gaps say nothing
    sc = Scenario(obstacles=(sphere((50.0, 3.0, 10.0), 4.0), sphere((50.0, -3.0, 10.0), 4.0),
                             sphere((50.0, 14.0, 10.0), 4.0)))
    assert gap_notes(sc) == []


def test_builtins_have_no_gap_notes() -> None:
    from fluidnav.scenarios.load import builtin_names, load_builtin

    for name in builtin_names():
        assert gap_notes(load_builtin(name).scenario) == [], name


def test_gap_notes_cost_little_in_clutter() -> None:
    """Twenty touching and overlapping shapes: every pair settles."""
    from fluidnav.scenarios.generate import clutter_scenes

    for sc in clutter_scenes(5, 3, n_obstacles=20):
        notes = gap_notes(sc)
        assert all(n.startswith("the gap between") for n in notes)
        assert all(np.isfinite(float(n.split(" is ")[1].split(" m")[0])) for n in notes)
