"""The flow planners' guidance target with ``straight`` (issue 13; the hybrid planner's
``planner.options.straight_target``): a point of the streamline seen in a straight line from
the vehicle, and the path the line to it.

Where the streamline rounds a box's corner within the look-ahead, the flow's direction at a
target 5 m on can be 50-60 deg past the vehicle's: a line of sight laid through the target at
that angle turned the vehicle onto the far face while it was still on the near one, and it cut
into the planning envelope (dense clutter scene 13/30: 0.96 m in). With ``straight`` the path
is the line to the target, and the target the farthest look-ahead point whose line stays out
of every envelope.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fluidnav import FlowParams
from fluidnav.flow import ubar
from fluidnav.obstacles import ObstacleSet, cuboid, sphere
from fluidnav.planners.hybrid import HybridOptions
from fluidnav.planners.ifds import flow_lookahead
from fluidnav.scenarios.generate import clutter_scenes
from fluidnav.sim.episode import run_episode

BOX = ObstacleSet.from_obstacles([cuboid((10.0, 0.0, 10.0), (4.0, 4.0, 4.0)).grown(1.5)])
ROUND = FlowParams(speed=1.5, rho0=3.0, sigma0=3.0)


def _least_gamma_along(oset: ObstacleSet, a: np.ndarray, b: np.ndarray) -> float:
    f = np.linspace(0.0, 1.0, 4001)[:, None]
    return float(oset.gamma(a + f * (b - a)).min())


def _walk(p: np.ndarray, goal: np.ndarray, oset: ObstacleSet, params: FlowParams,
          steps: int, h: float = 1.25) -> list[np.ndarray]:
    """The look-ahead's Euler walk along the flow, by the public ``ubar`` (a slow path)."""
    points = [p]
    for _ in range(steps):
        v = ubar(points[-1], goal, oset, params)
        points.append(points[-1] + h * v / np.linalg.norm(v))
    return points


def test_in_open_water_the_target_is_5_m_on_along_the_flow() -> None:
    p, goal = np.array([0.0, 0.0, 10.0]), np.array([100.0, 30.0, 10.0])
    far = ObstacleSet.from_obstacles([sphere((-50.0, 0.0, 10.0), 3.0)])
    flow, target, direction = flow_lookahead(p, goal, np.ascontiguousarray(far.data),
                                             FlowParams(speed=1.5).array, 5.0,
                                             straight=True)
    np.testing.assert_allclose(np.linalg.norm(target - p), 5.0, rtol=1e-3)
    np.testing.assert_allclose(direction, (target - p) / np.linalg.norm(target - p))


def test_round_a_box_corner_the_target_stops_where_the_line_to_it_would_cut_in() -> None:
    p, goal = np.array([13.0, -6.25, 10.0]), np.array([22.0, 4.0, 10.0])
    walk = _walk(p, goal, BOX, ROUND, 4)
    # the streamline itself stays out, but the line to its third and fourth points cuts in
    assert min(float(BOX.gamma(q[None]).min()) for q in walk) > 1.0
    assert _least_gamma_along(BOX, p, walk[3]) < 1.0
    assert _least_gamma_along(BOX, p, walk[4]) < 1.0
    _, target, direction = flow_lookahead(p, goal, np.ascontiguousarray(BOX.data),
                                          ROUND.array, 5.0, straight=True)
    np.testing.assert_allclose(target, walk[2], atol=1e-9)  # the last point seen straight
    assert _least_gamma_along(BOX, p, target) >= 1.0
    np.testing.assert_allclose(direction, (target - p) / np.linalg.norm(target - p))


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-12.0, 12.0), y=st.floats(-12.0, 12.0), z=st.floats(4.0, 16.0),
    half=st.floats(1.0, 4.0), yaw=st.floats(-3.1, 3.1), rho0=st.floats(0.1, 3.0),
    sigma0=st.floats(0.05, 3.0),
)
def test_the_line_to_a_target_past_the_first_step_stays_out_of_every_envelope(
        x: float, y: float, z: float, half: float, yaw: float, rho0: float,
        sigma0: float) -> None:
    obs = ObstacleSet.from_obstacles([
        cuboid((0.0, 0.0, 10.0), (half, 2.0, 1.5), orientation=(yaw, 0.0, 0.0)).grown(1.5),
        sphere((6.0, 5.0, 10.0), 2.0).grown(1.5),
    ])
    p, goal = np.array([x, y, z]), np.array([25.0, -3.0, 10.0])
    if obs.gamma(p[None]).min() <= 1.0:
        return
    params = FlowParams(speed=1.5, rho0=rho0, sigma0=sigma0)
    _, target, direction = flow_lookahead(p, goal, np.ascontiguousarray(obs.data),
                                          params.array, 5.0, straight=True)
    length = float(np.linalg.norm(target - p))
    assert length <= 5.0 + 1e-9
    if length > 1.25 + 1e-9:  # past the first step (always taken, its line unchecked)
        assert _least_gamma_along(obs, p, target) >= 1.0 - 1e-9
    if length > 1e-9:
        np.testing.assert_allclose(direction, (target - p) / length, atol=1e-12)


def test_the_dense_clutter_scene_that_lost_the_margin_keeps_it_with_the_straight_target() -> None:
    sc = clutter_scenes(13, 1, first=30, length_m=(40.0, 60.0))[0]  # tests/test_clutter.py's
    sc = replace(sc, planner=replace(sc.planner, options=HybridOptions(straight_target=True)))
    r = run_episode(sc)
    assert r.status == "reached" and r.envelope_clearance is not None
    # the line of sight along the flow at the target: 0.54 m (0.46 m of the 1-m margin lost)
    assert float(np.min(r.envelope_clearance)) > sc.planner.safety_margin_m
