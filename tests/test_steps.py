"""The compiled steps between planning cycles (``fluidnav.sim.steps``) against the Python loop:
the same files to the bit, however the episode ends."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from fluidnav.runs import guidance_csv, obstacles_csv, trajectory_csv
from fluidnav.scenarios.load import builtin_text, parse_text, scenario_from_data
from fluidnav.sim import steps, world
from fluidnav.sim.episode import EpisodeStepper
from fluidnav.sim.result import EpisodeResult


def _scenario(name: str, **edit: Any) -> Any:
    data = parse_text(builtin_text(name))
    data["vehicle"] = {"model": "remus100"}
    data.update(dt_s=0.02, dt_plan_s=0.1)
    data.update(edit)
    return scenario_from_data(data).scenario


def _run(sc: Any, compiled: bool) -> tuple[EpisodeResult, list[float], bool]:
    seen: list[float] = []
    st = EpisodeStepper(sc, progress=seen.append, compiled_steps=compiled)
    used = st.episode.fast and steps.fast_steps(st.episode, None, np.zeros(1), 0) is not None  # type: ignore[arg-type]
    ob = st.observation
    while ob is not None:
        ob = st.step(st.planner.plan(ob))
    assert st.result is not None
    return st.result, seen, used


def _same(sc: Any) -> EpisodeResult:
    slow, seen_slow, used_slow = _run(sc, False)
    fast, seen_fast, used_fast = _run(sc, True)
    assert not used_slow and used_fast  # the compiled steps did run (and not in the check)
    assert (fast.status, fast.reason) == (slow.status, slow.reason)
    for write in (trajectory_csv, guidance_csv, obstacles_csv):
        assert write(fast) == write(slow)
    assert seen_fast == seen_slow  # the progress told at the same steps
    return fast


@pytest.mark.parametrize(("name", "edit", "status"), [
    # ILOS in a cross-current past a crossing vessel
    ("crossing", {"current": {"kind": "constant", "velocity_mps": [0.0, 0.3, 0.0]},
                  "tracker": {"guidance": "ilos"}}, "reached"),
    # ALOS, the autopilots every second step (dt 0.01 s, control 0.02 s), an obstacle that
    # appears on the way
    ("sudden", {"dt_s": 0.01, "dt_control_s": 0.02, "t_max_s": 40.0,
                "tracker": {"guidance": "alos"}}, "reached"),
    # plain LOS in the plane
    ("planar", {"tracker": {"guidance": "los"}}, "reached"),
    # a depth band that guards the pitch, and waypoints
    ("waypoints-depth", {"t_max_s": 60.0}, "timeout"),
    # a ferry on a trajectory (harbour, the default scenario) in a current
    ("harbour", {"current": {"kind": "constant", "velocity_mps": [0.0, 0.2, 0.0]}}, "reached"),
])
def test_the_compiled_steps_give_the_python_loop_s_files(name: str, edit: dict[str, Any],
                                                        status: str) -> None:
    assert _same(_scenario(name, **edit)).status == status


def test_the_compiled_steps_end_a_collision_and_a_stall_as_the_loop_does() -> None:
    # straight at a pillar: the collision is found between samples, at the same time
    hit = _same(_scenario("cylinder", planner={"name": "straight"}, t_max_s=60.0))
    assert hit.status == "collided" and "between samples" in hit.reason
    # turned away from the goal with little patience: no progress for 2 s
    stall = _same(_scenario("sphere", planner={"name": "straight"}, stall_s=2.0,
                            start={"position_m": [0, 0, 20], "heading_deg": 180}))
    assert stall.status == "stalled"


def test_the_loop_runs_the_python_steps_where_a_part_has_no_compiled_form() -> None:
    # a current that varies with depth, the kinematic vehicle: the episode runs, in Python
    for sc in (_scenario("crossing", t_max_s=5.0, current={
                   "kind": "profile", "depths_m": [0.0, 50.0],
                   "velocities_mps": [[0.0, 0.3], [0.0, 0.1]]}),
               scenario_from_data(parse_text(builtin_text("crossing"))).scenario):
        st = EpisodeStepper(sc)
        assert steps.fast_steps(st.episode, None, np.zeros(1), 0) is None  # type: ignore[arg-type]


def test_obstacles_on_trajectories_move_as_the_world_moves_them() -> None:
    # before, on and between the points, at the end and after it, in 3-D and in the plane
    from fluidnav import Obstacle
    from fluidnav.obstacles import C_CENTER, C_VEL, ObstacleSet

    for dim in (3, 2):
        rows = [(2.0, 0.0, 1.0, 5.0), (7.5, 10.0, -3.0, 5.0), (9.0, 10.0, 0.1, 7.0),
                (20.0, -4.0, 2.0, 6.0)]
        o = Obstacle(shape="sphere", center=rows[0][1:1 + dim], semi_axes=(1.0,) * dim,
                     trajectory=tuple(r[:1 + dim] for r in rows))
        pts = np.array([r[:1 + dim] for r in rows])
        data = ObstacleSet.from_obstacles([o], 0.0, dim=dim).data.copy()
        other = data.copy()
        for t in (0.0, 2.0, 3.3, 7.5, 8.0, 9.0, 19.999, 20.0, 25.0):
            world._move_on_trajectories(data, other, np.array([0]), np.array([0, 4]), pts, t,
                                        dim)
            assert data[0, C_CENTER:C_CENTER + dim].tolist() == o.position_at(t).tolist()
            assert data[0, C_VEL:C_VEL + dim].tolist() == o.velocity_at(t).tolist()
            assert other[0, C_CENTER:C_CENTER + dim].tolist() == o.position_at(t).tolist()
