"""Rolling optimisation of the response coefficients (SPEC 5)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fluidnav.errors import PlannerError
from fluidnav.flow import FlowParams, integrate_point_model, ubar_numpy
from fluidnav.obstacles import (
    Obstacle,
    ObstacleSet,
    circle,
    cuboid,
    cylinder,
    ellipsoid,
    sphere,
)
from fluidnav.rolling import (
    RollingConfig,
    RollingOptimizer,
    _evaluate_batch,
    evaluate_candidates,
)
from fluidnav.rolling.segment import segment_gamma
from fluidnav.vehicles import VehicleParams

U = 1.5
R_MAX = math.radians(15.0)
Q_MAX = math.radians(10.0)
THETA_MAX = math.radians(30.0)
VEH = VehicleParams(max_yaw_rate=R_MAX, max_pitch_rate=Q_MAX, max_pitch=THETA_MAX)
START = np.array([0.0, 0.0, 10.0])
GOAL = np.array([100.0, 0.0, 10.0])
BASE = FlowParams(speed=U)
SETTINGS = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,  # the same examples in every CI run
)


def optimizer(dims: int = 3, **config: Any) -> RollingOptimizer:
    depth = config.pop("depth_limits", None)
    config.setdefault("horizon_steps", 10)  # the prediction of scores() below
    config.setdefault("step_s", 1.0)
    return RollingOptimizer(
        RollingConfig(**config), base=BASE, dims=dims, vehicle=VEH, depth_limits=depth,
    )


def scores(cands: Any, obstacles: ObstacleSet, r_max: float = R_MAX, **kw: Any) -> Any:
    args: dict[str, Any] = dict(
        position=START, heading=0.0, pitch=0.0, goal=GOAL, obstacles=obstacles, base=BASE,
        horizon_steps=10, step_s=1.0, vehicle=replace(VEH, max_yaw_rate=r_max),
    )
    args.update(kw)
    return evaluate_candidates(cands, **args)


# -- the slow path: the same definitions, written plainly ------------------------------------


def wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def slow_score(
    path: np.ndarray, obstacles: ObstacleSet, *, heading: float, pitch: float, goal: np.ndarray,
    dt: float, depth: tuple[float, float] | None = None, w_s: float = 1.0, swept: bool = False,
) -> tuple[float, float]:
    """Cost and violation of a predicted path (N+1, D), from SPEC 5 directly; ``swept``: the
    envelopes checked all along each step (``swept_check``), else at the step ends."""
    steps = np.diff(path, axis=0)
    psi = np.arctan2(steps[:, 1], steps[:, 0])
    dpsi = np.abs(wrap(psi - np.r_[heading, psi[:-1]]))
    viol = np.sum(np.maximum(dpsi - R_MAX * dt, 0.0))
    turn = np.sum(dpsi)
    if path.shape[1] == 3:
        th = np.arctan2(-steps[:, 2], np.hypot(steps[:, 0], steps[:, 1]))
        dth = np.abs(th - np.r_[pitch, th[:-1]])
        turn += np.sum(dth)
        viol += np.sum(np.maximum(dth - Q_MAX * dt, 0.0))
        viol += np.sum(np.maximum(np.abs(th) - THETA_MAX, 0.0))
        if depth is not None:
            z = path[1:, 2]
            viol += np.sum(np.maximum(depth[0] - z, 0.0) + np.maximum(z - depth[1], 0.0))
    if len(obstacles) and swept:
        viol += 10.0 * np.sum(np.maximum(1.0 - least_gamma_along(path, obstacles, dt), 0.0))
    elif len(obstacles):
        for j in range(1, len(path)):
            gam = obstacles.moved(j * dt).gamma(path[j])
            viol += 10.0 * np.sum(np.maximum(1.0 - gam, 0.0))
    length = np.sum(np.linalg.norm(steps, axis=1))
    cost = length + np.linalg.norm(path[-1] - goal) + w_s * turn
    return float(cost), float(viol)


def least_gamma_along(path: np.ndarray, obstacles: ObstacleSet, dt: float) -> np.ndarray:
    """(N, K): the least Gamma of every obstacle along every straight step of ``path``, the
    centres moving over the step; a step that starts inside is judged by its end.

    Gamma along a straight step is convex in its fraction f: a ternary search finds the least
    (another algorithm than the kernel's cutting planes)."""
    a, b = path[:-1, None, :], path[1:, None, :]
    t0 = (np.arange(len(path) - 1) * dt)[:, None]
    s, e2 = obstacles.semi_axes, 2.0 * obstacles.exponents

    def gam(f: np.ndarray) -> np.ndarray:
        p = a + f[..., None] * (b - a)
        c = obstacles.centers + obstacles.velocities * (t0 + f * dt)[..., None]
        local = np.einsum("nkj,kji->nki", p - c, obstacles.rotations)
        return np.sum(np.abs(local / s) ** e2, axis=-1)

    shape = (len(path) - 1, len(obstacles))
    lo, hi = np.zeros(shape), np.ones(shape)
    for _ in range(120):
        m1, m2 = lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0
        left = gam(m1) < gam(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    g0, g1 = gam(np.zeros(shape)), gam(np.ones(shape))
    least = np.minimum(np.minimum(g0, g1), gam(0.5 * (lo + hi)))
    return np.where(g0 < 1.0, g1, least)


def slow_cruise_path(
    start: np.ndarray, goal: np.ndarray, obstacles: ObstacleSet, params: FlowParams, dt: float,
    n: int,
) -> np.ndarray:
    """Fly the flow's direction at the cruise speed with ``ubar_numpy``, one step at a time."""
    path = [np.asarray(start, dtype=float)]
    for j in range(n):
        v = ubar_numpy(path[-1], goal, obstacles.moved(j * dt), params)
        path.append(path[-1] + params.speed * dt * v / np.linalg.norm(v))
    return np.array(path)


# -- strategies -----------------------------------------------------------------------------


def _obstacle(kind: int, c: tuple[float, float, float], r: float, v: tuple[float, ...],
              yaw: float) -> Obstacle:
    if kind == 0:
        return sphere(c, r, velocity=v)
    if kind == 1:
        return ellipsoid(c, (r, 0.7 * r, 0.5 * r), velocity=v, orientation=(yaw, 0.0, 0.0))
    if kind == 2:
        return cuboid(c, (r, 0.6 * r, 0.6 * r), velocity=v, orientation=(yaw, 0.0, 0.0))
    return cylinder(c, 0.7 * r, 2.0 * r, velocity=v, orientation=(yaw, 0.3, 0.0))


obstacle_3d = st.builds(
    _obstacle,
    st.integers(0, 3),
    st.tuples(st.floats(8.0, 30.0), st.floats(-8.0, 8.0), st.floats(2.0, 18.0)),
    st.floats(2.0, 5.0),
    st.tuples(*[st.floats(-0.8, 0.8)] * 3),
    st.floats(-math.pi, math.pi),
)


@st.composite
def scenes(draw: st.DrawFn, max_obstacles: int = 3) -> ObstacleSet:
    obs = draw(st.lists(obstacle_3d, min_size=1, max_size=max_obstacles))
    oset = ObstacleSet.from_obstacles(obs)
    # the vehicle starts outside every envelope
    return oset.take(oset.gamma(START) > 1.2)


candidates_3d = st.lists(
    st.tuples(st.floats(0.1, 3.0), st.floats(0.05, 3.0), st.floats(-math.pi, math.pi)),
    min_size=1, max_size=4,
)


# -- the batch kernel against the slow path --------------------------------------------------


@SETTINGS
@given(scenes(), candidates_3d, st.floats(-0.3, 0.3), st.floats(-0.2, 0.2))
# found by Hypothesis: the plain Euler step enters the sphere where the point model guards it
@example(ObstacleSet.from_obstacles([sphere((8.0, 0.0, 9.0), 2.0)]), [(0.25, 0.125, 0.0)],
         0.0, 0.0)
def test_flow_prediction_matches_point_model(
    oset: ObstacleSet, cands: list[tuple[float, float, float]], heading: float, pitch: float
) -> None:
    s = scores(cands, oset, heading=heading, pitch=pitch, prediction="flow")
    for i, (rho0, sigma0, theta) in enumerate(cands):
        params = BASE.replace(rho0=rho0, sigma0=sigma0, theta=theta)
        ref = integrate_point_model(START, GOAL, oset, params, dt=1.0, tol=1e-9, max_steps=10)
        assert ref.steps == 10
        # 1e-4 m: both are compiled, but the rolling kernel's inlined Gamma and the point
        # model's round differently; ten steps beside a steep face amplify that to 4e-9 m, and
        # the moving-away switch flipped by rounding to 4e-7 m (Hypothesis; see below)
        np.testing.assert_allclose(s.paths[i], ref.positions, rtol=0, atol=1e-4)
        cost, viol = slow_score(ref.positions, oset, heading=heading, pitch=pitch, goal=GOAL,
                                dt=1.0)
        assert s.cost[i] == pytest.approx(cost, rel=1e-9)
        assert s.violation[i] == pytest.approx(viol, rel=1e-7, abs=1e-9)
        if viol > 1e-7 or viol == 0.0:
            assert s.feasible[i] == (viol == 0.0)


@SETTINGS
@given(scenes(), candidates_3d, st.floats(-0.3, 0.3), st.floats(-0.2, 0.2),
       st.sampled_from([None, (5.0, 14.0)]))
def test_cruise_prediction_matches_slow_path(
    oset: ObstacleSet, cands: list[tuple[float, float, float]], heading: float, pitch: float,
    depth: tuple[float, float] | None,
) -> None:
    s = scores(cands, oset, heading=heading, pitch=pitch, depth_limits=depth,
               smoothness_weight=2.5)
    for i, (rho0, sigma0, theta) in enumerate(cands):
        params = BASE.replace(rho0=rho0, sigma0=sigma0, theta=theta)
        ref = slow_cruise_path(START, GOAL, oset, params, 1.0, 10)
        # 1e-4 m over a 15 m path: the numba and numpy paths round |x|^8 differently
        # (multiplication against pow), and ten steps amplify that: ~3e-8 m along a cuboid's
        # face, 1.5e-6 m in the crevice of two overlapping envelopes; and where n . u is 0 to
        # rounding the flow's moving-away switch (M = I) drops the tangential term in one path
        # and not the other: 5e-5 m behind a rotated cuboid with sigma0 = 3 (all found by
        # Hypothesis). A different algorithm moves the path by centimetres.
        np.testing.assert_allclose(s.paths[i], ref, rtol=0, atol=1e-4)
        cost, viol = slow_score(ref, oset, heading=heading, pitch=pitch, goal=GOAL, dt=1.0,
                                depth=depth, w_s=2.5)
        assert s.cost[i] == pytest.approx(cost, rel=1e-5)
        assert s.violation[i] == pytest.approx(viol, rel=1e-6, abs=1e-8)
        if viol > 1e-6 or viol == 0.0:
            assert s.feasible[i] == (viol == 0.0)


@SETTINGS
@given(scenes(), candidates_3d, st.floats(-0.3, 0.3), st.floats(-0.2, 0.2))
def test_swept_check_matches_slow_path(
    oset: ObstacleSet, cands: list[tuple[float, float, float]], heading: float, pitch: float,
) -> None:
    s = scores(cands, oset, heading=heading, pitch=pitch, swept_check=True)
    end = scores(cands, oset, heading=heading, pitch=pitch)
    np.testing.assert_array_equal(s.paths, end.paths)  # the same predictions, checked more
    assert np.all(s.violation >= end.violation - 1e-9)
    for i in range(len(cands)):
        cost, viol = slow_score(s.paths[i], oset, heading=heading, pitch=pitch, goal=GOAL,
                                dt=1.0, swept=True)
        assert s.cost[i] == pytest.approx(cost, rel=1e-9)
        assert s.violation[i] == pytest.approx(viol, rel=1e-6, abs=1e-8)


def test_the_swept_check_rejects_a_cut_the_end_check_lets_pass() -> None:
    # a thin plate across the straight path (left out of the flow: n_flow = 0), between the
    # step ends at x = 9 and 10.5 m: invisible at the ends
    plate = cuboid((9.75, 0.0, 10.0), (0.2, 6.0, 6.0), exponent=8.0)
    data = np.ascontiguousarray(ObstacleSet.from_obstacles([plate]).data)

    def violation(swept: bool) -> float:
        paths = np.empty((1, 11, 3))
        cost, viol = np.empty(1), np.empty(1)
        _evaluate_batch(START, 0.0, 0.0, GOAL, data, 0, 0.0, BASE.array,
                        np.array([[1.0, 1.0, 0.0]]), 1.0, R_MAX, Q_MAX, THETA_MAX, -np.inf,
                        np.inf, 1.0, True, swept, False, np.inf, paths, cost, viol,
                        np.zeros(3), False)
        np.testing.assert_allclose(paths[0, :, 0], 1.5 * np.arange(11))  # straight through
        return float(viol[0])

    assert violation(False) == 0.0
    assert violation(True) == pytest.approx(10.0)  # Gamma = 0 at the plate's middle plane


def test_cruise_steps_have_the_cruise_speed() -> None:
    oset = ObstacleSet.from_obstacles([sphere((18.0, 1.0, 10.0), 5.0)])
    s = scores([[3.0, 0.05, 0.0], [0.3, 1.0, 1.0]], oset)
    np.testing.assert_allclose(np.linalg.norm(np.diff(s.paths, axis=1), axis=2), U * 1.0)


def test_prediction_ends_at_a_goal_within_the_horizon() -> None:
    goal = START + np.array([7.0, 2.0, 0.0])
    s = scores([[1.0, 1.0, 0.0]], ObstacleSet.empty(3), goal=goal,
               heading=math.atan2(2.0, 7.0))
    path = s.paths[0]
    np.testing.assert_allclose(path[5:], np.broadcast_to(goal, (6, 3)))  # 7.3 m: 5 steps
    assert s.feasible[0]
    assert s.cost[0] == pytest.approx(math.hypot(7.0, 2.0))


# -- feasibility ----------------------------------------------------------------------------


def test_rejects_turning_faster_than_r_max() -> None:
    empty = ObstacleSet.empty(3)
    # heading 40 deg off the goal: the first step turns 40 deg in 1 s, more than 15 deg
    s = scores([[1.0, 1.0, 0.0]], empty, heading=math.radians(40.0))
    assert not s.feasible[0]
    assert s.violation[0] == pytest.approx(math.radians(40.0) - R_MAX)
    # a vehicle that can turn 45 deg/s may
    assert scores([[1.0, 1.0, 0.0]], empty, heading=math.radians(40.0),
                  r_max=math.radians(45.0)).feasible[0]


def test_rejects_a_sharp_turn_inside_the_horizon() -> None:
    # a strong tangential term near an obstacle swings the path round faster than r_max
    oset = ObstacleSet.from_obstacles([sphere((12.0, 0.0, 10.0), 4.0)])
    first = scores([[3.0, 3.0, 0.0]], oset).paths[0]
    heading = math.atan2(first[1, 1] - first[0, 1], first[1, 0] - first[0, 0])
    # already on the first step's heading: only the turns inside the horizon can break r_max
    r_max = math.radians(5.0)
    s = scores([[3.0, 3.0, 0.0]], oset, heading=heading, r_max=r_max)
    steps = np.diff(s.paths[0], axis=0)
    assert np.allclose(steps[:, 2], 0.0)  # beside the obstacle, in the horizontal plane
    dpsi = np.abs(wrap(np.diff(np.arctan2(steps[:, 1], steps[:, 0]))))
    assert dpsi.max() > r_max
    assert not s.feasible[0]
    assert s.violation[0] == pytest.approx(np.sum(np.maximum(dpsi - r_max, 0.0)))
    assert scores([[3.0, 3.0, 0.0]], oset, heading=heading,
                  r_max=dpsi.max() * (1 + 1e-9)).feasible[0]


def test_rejects_leaving_the_depth_limits() -> None:
    goal = np.array([100.0, 0.0, 30.0])
    pitch = -math.atan2(20.0, 100.0)  # already pitched down towards the goal
    kw = dict(goal=goal, pitch=pitch)
    # 10 steps of 1.5 m at 11.3 deg down: 2.9 m deeper, past the limit at 12 m
    s = scores([[1.0, 1.0, 0.0]], ObstacleSet.empty(3), depth_limits=(0.0, 12.0), **kw)
    assert not s.feasible[0]
    assert s.violation[0] == pytest.approx(np.sum(np.maximum(s.paths[0][1:, 2] - 12.0, 0.0)))
    assert scores([[1.0, 1.0, 0.0]], ObstacleSet.empty(3), depth_limits=(0.0, 50.0),
                  **kw).feasible[0]


def test_rejects_pitch_beyond_theta_max() -> None:
    goal = np.array([20.0, 0.0, 10.0 - 20.0])  # 45 deg up
    s = scores([[1.0, 1.0, 0.0]], ObstacleSet.empty(3), goal=goal, pitch=math.radians(45.0))
    assert not s.feasible[0]
    assert s.violation[0] == pytest.approx(10 * (math.radians(45.0) - THETA_MAX))


def _segment(oset: ObstacleSet, start: Any, end: Any, t: float = 0.0, dt: float = 1.0
             ) -> float:
    d = oset.dim
    scratch = [np.empty(d) for _ in range(3)]
    p, q = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    return float(segment_gamma(p, q - p, np.ascontiguousarray(oset.data), 0, t, dt, d,
                               *scratch))


def test_a_step_that_cuts_a_corner_between_its_ends_is_caught() -> None:
    # both ends outside the box's envelope, the straight step between them through its corner
    box = ObstacleSet.from_obstacles([cuboid((0.0, 0.0, 0.0), (2.0, 2.0, 2.0), exponent=8.0)])
    start, end = np.array([2.3, 1.0, 0.0]), np.array([1.0, 2.3, 0.0])
    assert box.gamma(start).min() > 1.0 and box.gamma(end).min() > 1.0
    dense = box.gamma(start + np.linspace(0.0, 1.0, 10001)[:, None] * (end - start)).min()
    assert dense < 0.05  # 0.49 m inside the corner
    assert _segment(box, start, end) == pytest.approx(dense, rel=1e-6)


@SETTINGS
@given(scenes(), st.tuples(*[st.floats(-6.0, 6.0)] * 3), st.floats(0.0, 8.0))
def test_least_gamma_along_a_step_matches_a_ternary_search(
    oset: ObstacleSet, step: tuple[float, float, float], t: float
) -> None:
    # steps through every envelope's neighbourhood, the centres moving
    for k in range(len(oset)):
        one = oset.take([k])
        start = one.centers[0] + one.velocities[0] * t - 0.6 * np.asarray(step)
        end = start + np.asarray(step)
        got = _segment(one, start, end, t=t)
        path = np.array([start, end])
        ref = float(least_gamma_along(path, one.moved(t), 1.0)[0, 0])
        if ref >= 1.0:
            assert got >= 1.0 - 1e-9  # clear, or within rounding of touching
        else:
            assert got == pytest.approx(ref, rel=1e-7, abs=1e-9)


def test_rejects_entering_an_envelope() -> None:
    # at cruise speed the weakest coefficients cannot turn in time for a sphere 4 m ahead
    oset = ObstacleSet.from_obstacles([sphere((9.0, 0.0, 10.0), 5.0)])
    s = scores([[0.1, 0.05, 0.0]], oset)
    gam = oset.gamma(s.paths[0][1:])[:, 0]
    assert gam.min() < 1.0
    assert not s.feasible[0]
    assert s.violation[0] >= 10.0 * (1.0 - gam.min())


def test_rejects_an_obstacle_that_moves_into_the_path() -> None:
    # the obstacle crosses the path later: Gamma is checked where it is at each step
    crossing = sphere((12.0, -16.0, 10.0), 3.0, velocity=(0.0, 2.0, 0.0))
    oset = ObstacleSet.from_obstacles([crossing])
    static_copy = ObstacleSet.from_obstacles([replace(crossing, velocity=(0.0, 0.0, 0.0))])
    s = scores([[0.1, 0.05, 0.0]], oset)
    assert not s.feasible[0]
    assert scores([[0.1, 0.05, 0.0]], static_copy).feasible[0]


def test_far_rows_are_checked_only_outside_the_reach() -> None:
    # one obstacle on the straight path, left out of the flow (n_flow = 0)
    data = np.ascontiguousarray(ObstacleSet.from_obstacles([sphere((12.0, 0.0, 10.0), 3.0)]).data)

    def run(reach: float) -> float:
        paths = np.empty((1, 11, 3))
        cost, viol = np.empty(1), np.empty(1)
        _evaluate_batch(START, 0.0, 0.0, GOAL, data, 0, reach, BASE.array,
                        np.array([[1.0, 1.0, 0.0]]), 1.0, R_MAX, Q_MAX, THETA_MAX, -np.inf,
                        np.inf, 1.0, True, True, False, np.inf, paths, cost, viol,
                        np.zeros(3), False)
        np.testing.assert_allclose(paths[0, :, 0], 1.5 * np.arange(11))  # straight through
        return float(viol[0])

    assert run(0.0) > 0.0  # beyond the reach every row is checked
    assert run(math.inf) == 0.0  # within it the rows past n_flow are not


# -- the optimiser --------------------------------------------------------------------------


@SETTINGS
@given(scenes(max_obstacles=4), st.floats(-math.pi, math.pi), st.sampled_from([None, 20.0]))
def test_chosen_is_the_best_evaluated(oset: ObstacleSet, heading: float,
                                      margin: float | None) -> None:
    opt = optimizer(cull_margin_m=margin)
    res = opt.optimize(START, heading, 0.0, GOAL, oset)
    assert res.candidates == len(res.evaluated) == len(res.costs) == len(res.violations)
    feasible = res.violations <= 0.0
    chosen = np.flatnonzero(
        (res.evaluated == [res.params.rho0, res.params.sigma0, res.params.theta]).all(axis=1)
    )
    assert len(chosen) >= 1
    if feasible.any():
        assert res.feasible
        assert res.violation == 0.0
        assert res.cost == np.min(res.costs[feasible])
    else:
        assert not res.feasible
        assert res.violation == np.min(res.violations)
    # the bookkeeping agrees with a fresh evaluation (exact when nothing was culled)
    if res.obstacles_used == len(oset):
        s = scores(res.evaluated, oset, heading=heading)
        done = np.isfinite(res.costs)
        np.testing.assert_allclose(s.cost[done], res.costs[done], rtol=1e-12)
        np.testing.assert_allclose(s.violation[done], res.violations[done], rtol=1e-12,
                                   atol=1e-15)
        np.testing.assert_allclose(s.paths[chosen[0]], res.predicted, rtol=1e-12)
        # an abandoned candidate could not have been chosen: infeasible with a feasible one
        # found, or costlier; or, with none feasible, of no less violation
        if res.feasible:
            assert np.all(~s.feasible[~done] | (s.cost[~done] >= res.cost * (1 - 1e-9)))
        else:
            assert np.all(s.violation[~done] >= res.violation)
        assert np.all(np.isinf(res.violations[~done]))
    # and every candidate lies within the bounds
    c = opt.config
    assert np.all((res.evaluated[:, 0] >= c.rho0_bounds[0])
                  & (res.evaluated[:, 0] <= c.rho0_bounds[1]))
    assert np.all((res.evaluated[:, 1] >= c.sigma0_bounds[0])
                  & (res.evaluated[:, 1] <= c.sigma0_bounds[1]))
    assert np.all((res.evaluated[:, 2] > -math.pi) & (res.evaluated[:, 2] <= math.pi))


@SETTINGS
@given(scenes(max_obstacles=4), st.floats(-math.pi, math.pi), st.floats(0.0, 3.0))
def test_pruning_does_not_change_the_answer(oset: ObstacleSet, heading: float,
                                            w_s: float) -> None:
    fast = optimizer(smoothness_weight=w_s).optimize(START, heading, 0.0, GOAL, oset)
    full = optimizer(smoothness_weight=w_s, prune=False).optimize(START, heading, 0.0, GOAL,
                                                                  oset)
    assert fast.params == full.params
    assert (fast.cost, fast.feasible, fast.violation) == (full.cost, full.feasible,
                                                          full.violation)
    np.testing.assert_array_equal(fast.predicted, full.predicted)
    np.testing.assert_array_equal(fast.evaluated, full.evaluated)
    done = np.isfinite(fast.costs)
    np.testing.assert_array_equal(fast.costs[done], full.costs[done])
    assert np.all(np.isfinite(full.costs))


def test_pruning_without_a_feasible_candidate() -> None:
    # the goal behind the vehicle: no candidate can turn that fast, every one violates; those
    # whose violation reaches the least known are abandoned, and the answer is the same
    behind = START - np.array([40.0, 0.0, 0.0])
    oset = ObstacleSet.from_obstacles([sphere((-20.0, 3.0, 10.0), 6.0)])
    fast = optimizer().optimize(START, 0.0, 0.0, behind, oset)
    full = optimizer(prune=False).optimize(START, 0.0, 0.0, behind, oset)
    assert not full.feasible and not fast.feasible
    assert (fast.params, fast.cost, fast.violation) == (full.params, full.cost, full.violation)
    np.testing.assert_array_equal(fast.predicted, full.predicted)
    done = np.isfinite(fast.violations)
    np.testing.assert_array_equal(fast.violations[done], full.violations[done])
    assert np.mean(~done) > 0.3
    assert np.all(full.violations[~done] >= fast.violation)


def test_pruning_abandons_most_candidates_here() -> None:
    oset = ObstacleSet.from_obstacles([sphere((20.0, 1.0, 11.0), 5.0),
                                       sphere((30.0, -8.0, 10.0), 4.0)])
    opt = optimizer()
    opt.optimize(START, 0.0, 0.0, GOAL, oset)
    res = opt.optimize(START, 0.0, 0.0, GOAL, oset)  # warm: the answer is known at once
    assert res.feasible
    assert np.mean(np.isinf(res.costs)) > 0.5


def test_refinement_improves_on_the_grid() -> None:
    oset = ObstacleSet.from_obstacles([sphere((20.0, 1.0, 11.0), 5.0)])
    coarse = optimizer(refine_iterations=0).optimize(START, 0.0, 0.0, GOAL, oset)
    fine = optimizer(refine_iterations=3).optimize(START, 0.0, 0.0, GOAL, oset)
    assert coarse.candidates == 1 + 3 * 3 * 4
    assert fine.candidates > coarse.candidates
    assert fine.feasible and coarse.feasible
    assert fine.cost < coarse.cost


@SETTINGS
@given(scenes(max_obstacles=4), st.floats(-math.pi, math.pi))
def test_warm_start_never_loses(oset: ObstacleSet, heading: float) -> None:
    opt = optimizer()
    first = opt.optimize(START, heading, 0.0, GOAL, oset)
    second = opt.optimize(START, heading, 0.0, GOAL, oset)
    np.testing.assert_array_equal(second.evaluated[0], first.evaluated[
        np.flatnonzero((first.evaluated == [first.params.rho0, first.params.sigma0,
                                            first.params.theta]).all(axis=1))[0]])
    if first.feasible:
        assert second.feasible
        assert second.cost <= first.cost
    else:
        assert second.feasible or second.violation <= first.violation


def test_reset_restarts_from_the_base_coefficients() -> None:
    opt = RollingOptimizer(RollingConfig(), base=BASE.replace(rho0=9.0, sigma0=0.5, theta=0.2),
                           dims=3, vehicle=VEH)
    oset = ObstacleSet.from_obstacles([sphere((20.0, 1.0, 11.0), 5.0)])
    first = opt.optimize(START, 0.0, 0.0, GOAL, oset)
    np.testing.assert_allclose(first.evaluated[0], [3.0, 0.5, 0.2])  # rho0 clipped to 3
    opt.optimize(START + 1.0, 0.0, 0.0, GOAL, oset)
    opt.reset()
    np.testing.assert_allclose(opt.optimize(START, 0.0, 0.0, GOAL, oset).evaluated[0],
                               [3.0, 0.5, 0.2])


def test_infeasible_everywhere_is_flagged() -> None:
    # heading away from the goal: every candidate must turn 180 deg in the first second
    oset = ObstacleSet.from_obstacles([sphere((20.0, 3.0, 10.0), 4.0)])
    res = optimizer().optimize(START, math.pi, 0.0, GOAL, oset)
    assert not res.feasible
    assert res.violation > 0.0
    assert np.all(res.violations > 0.0)
    assert res.violation == np.min(res.violations)
    assert res.cost == res.costs[np.argmin(res.violations)]


def test_far_obstacles_are_left_out_of_the_flow() -> None:
    near = sphere((20.0, 1.0, 11.0), 5.0)
    far = sphere((-60.0, 40.0, 10.0), 5.0, velocity=(0.5, 0.0, 0.0))  # 72 m away
    both = ObstacleSet.from_obstacles([near, far])
    res = optimizer().optimize(START, 0.0, 0.0, GOAL, both)
    alone = optimizer().optimize(START, 0.0, 0.0, GOAL, ObstacleSet.from_obstacles([near]))
    assert res.obstacles_used == 1
    assert res.cost == alone.cost and res.params == alone.params
    assert optimizer(cull_margin_m=None).optimize(
        START, 0.0, 0.0, GOAL, both).obstacles_used == 2
    # an obstacle whose motion brings it within reach of the horizon is kept
    coming = sphere((60.0, 0.0, 10.0), 5.0, velocity=(-2.0, 0.0, 0.0))
    res = optimizer().optimize(START, 0.0, 0.0, GOAL, ObstacleSet.from_obstacles([coming]))
    assert res.obstacles_used == 1


def test_obstacle_list_is_stacked_at_t0() -> None:
    moving = sphere((10.0, 30.0, 10.0), 4.0, velocity=(0.0, -1.0, 0.0))
    late = sphere((15.0, 0.0, 10.0), 3.0, appear_at=100.0)
    opt = optimizer()
    res = opt.optimize(START, 0.0, 0.0, GOAL, [moving, late], t0=20.0)
    opt.reset()
    ref = opt.optimize(START, 0.0, 0.0, GOAL, ObstacleSet.from_obstacles([moving], 20.0))
    assert res.cost == ref.cost
    np.testing.assert_array_equal(res.predicted, ref.predicted)


def test_two_dimensional() -> None:
    opt = RollingOptimizer(RollingConfig(), base=BASE, dims=2, vehicle=VEH)
    start, goal = np.zeros(2), np.array([100.0, 0.0])
    oset = ObstacleSet.from_obstacles([circle((20.0, 0.0), 5.0)])
    res = opt.optimize(start, 0.0, 0.0, goal, oset)
    assert res.predicted.shape == (RollingConfig().horizon_steps + 1, 2)
    assert res.params.tau in (-1.0, 1.0)
    assert set(np.unique(res.evaluated[:, 2])) == {-1.0, 1.0}
    # both sides; refined in rho0 and sigma0 only (steps off the bounds are not taken)
    assert 1 + 3 * 3 * 2 < res.candidates <= 1 + 3 * 3 * 2 + 2 * 2 * 2
    assert res.feasible
    # head-on the two sides mirror each other
    kw: dict[str, Any] = dict(position=start, heading=0.0, pitch=0.0, goal=goal,
                              obstacles=oset, base=BASE, horizon_steps=10, step_s=1.0,
                              vehicle=VEH)
    s = evaluate_candidates([[1.0, 0.5, 1.0], [1.0, 0.5, -1.0]], **kw)
    np.testing.assert_allclose(s.paths[0, :, 1], -s.paths[1, :, 1], atol=1e-12)
    assert s.paths[0, 5, 1] != 0.0
    assert s.cost[0] == pytest.approx(s.cost[1], rel=1e-12)
    # and against the slow path
    ref = slow_cruise_path(start, goal, oset, BASE.replace(rho0=1.0, sigma0=0.5, tau=-1.0),
                           1.0, 10)
    np.testing.assert_allclose(s.paths[1], ref, atol=1e-8)
    cost, viol = slow_score(ref, oset, heading=0.0, pitch=0.0, goal=goal, dt=1.0)
    assert s.cost[1] == pytest.approx(cost, rel=1e-9)
    assert s.violation[1] == pytest.approx(viol, abs=1e-9)


def fly(opt: RollingOptimizer, start: np.ndarray, goal: np.ndarray, oset: ObstacleSet,
        cycles: int) -> tuple[np.ndarray, list[bool]]:
    """Run the optimiser every step_s, moving to the first predicted step each cycle."""
    p, heading, pitch = start.copy(), 0.0, 0.0
    flown, feasible = [p], []
    for _ in range(cycles):
        res = opt.optimize(p, heading, pitch, goal, oset)
        feasible.append(res.feasible)
        step = res.predicted[1] - res.predicted[0]
        heading = math.atan2(step[1], step[0])
        if len(p) == 3:
            pitch = math.atan2(-step[2], math.hypot(step[0], step[1]))
        p = res.predicted[1].copy()
        flown.append(p)
        if np.linalg.norm(p - goal) < 1e-9:
            break
    return np.array(flown), feasible


def test_standing_point_is_passed() -> None:
    oset = ObstacleSet.from_obstacles([sphere((50.0, 0.0, 10.0), 10.0)])
    # with sigma0 = 0 the point model stalls on the surface, head-on
    stalled = integrate_point_model(START, GOAL, oset, BASE.replace(sigma0=0.0), dt=1.0,
                                    tol=1.0, max_steps=1000)
    assert not stalled.reached
    assert stalled.positions[-1][0] == pytest.approx(40.0, abs=0.5)
    assert np.allclose(stalled.positions[:, 1:], [0.0, 10.0])
    # choosing the coefficients every cycle goes round and reaches the goal
    flown, feasible = fly(optimizer(), START, GOAL, oset, 100)
    assert np.linalg.norm(flown[-1] - GOAL) < 1e-9
    assert all(feasible)
    assert len(flown) - 1 < 75  # the straight line is 67 steps
    assert oset.gamma(flown).min() >= 1.0
    steps = np.diff(flown, axis=0)
    psi = np.arctan2(steps[:, 1], steps[:, 0])
    assert np.max(np.abs(wrap(np.diff(psi)))) <= R_MAX + 1e-12


def test_standing_point_is_passed_in_2d() -> None:
    opt = RollingOptimizer(RollingConfig(), base=BASE, dims=2, vehicle=VEH)
    oset = ObstacleSet.from_obstacles([circle((50.0, 0.0), 10.0)])
    goal = np.array([100.0, 0.0])
    flown, feasible = fly(opt, np.zeros(2), goal, oset, 250)  # 0.75-m steps
    assert np.linalg.norm(flown[-1] - goal) < 1e-9
    assert all(feasible)
    assert oset.gamma(flown).min() >= 1.0


# -- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("horizon_steps", 0, "rolling.horizon_steps: must be a whole number >= 1, got 0"),
        ("step_s", -1.0, "rolling.step_s: must be > 0, got -1.0"),
        ("grid", (3, 0, 4), "rolling.grid: must be three whole numbers >= 1, got (3, 0, 4)"),
        ("rho0_bounds", (0.0, 3.0),
         "rolling.rho0_bounds: must be (low, high) with low <= high and low > 0, got (0.0, 3.0)"),
        ("smoothness_weight", -1.0, "rolling.smoothness_weight: must be >= 0, got -1.0"),
        ("refine_iterations", -1, "rolling.refine_iterations: must be a whole number >= 0, "
         "got -1"),
        ("prediction", "fast", "rolling.prediction: must be 'cruise' or 'flow', got 'fast'"),
        ("cull_margin_m", math.nan, "rolling.cull_margin_m: must be >= 0 or None, got nan"),
    ],
)
def test_config_errors(field: str, value: Any, message: str) -> None:
    with pytest.raises(PlannerError) as err:
        RollingConfig(**{field: value})
    assert str(err.value) == message


def test_optimizer_errors() -> None:
    with pytest.raises(ValueError, match=r"^vehicle.max_yaw_rate: must be > 0, got 0.0$"):
        RollingOptimizer(RollingConfig(), base=BASE, dims=3,
                         vehicle=replace(VEH, max_yaw_rate=0.0))
    with pytest.raises(PlannerError, match=r"^dims: must be 2 or 3, got 4$"):
        RollingOptimizer(RollingConfig(), base=BASE, dims=4, vehicle=VEH)
    with pytest.raises(PlannerError, match=r"^depth_limits: must be"):
        optimizer(depth_limits=(10.0, 5.0))
    opt = optimizer()
    empty = ObstacleSet.empty(3)
    with pytest.raises(PlannerError, match=r"^position: must have shape \(3,\), got \(2,\)$"):
        opt.optimize([0.0, 0.0], 0.0, 0.0, GOAL, empty)
    with pytest.raises(PlannerError, match=r"^goal: must be finite, got \[nan, 0.0, 10.0\]$"):
        opt.optimize(START, 0.0, 0.0, [math.nan, 0.0, 10.0], empty)
    with pytest.raises(PlannerError, match=r"^heading: must be finite, got inf$"):
        opt.optimize(START, math.inf, 0.0, GOAL, empty)
    with pytest.raises(PlannerError, match=r"^obstacles: must be 3-D, got a 2-D set$"):
        opt.optimize(START, 0.0, 0.0, GOAL, ObstacleSet.empty(2))
    with pytest.raises(PlannerError, match=r"^candidates: must have shape \(M, 3\)"):
        scores([[1.0, 1.0]], empty)
    with pytest.raises(PlannerError, match=r"^candidates: tau must be \+1 or -1 in 2-D, got 0.5$"):
        evaluate_candidates([[1.0, 1.0, 0.5]], position=[0.0, 0.0], heading=0.0, pitch=0.0,
                            goal=[1.0, 0.0], obstacles=ObstacleSet.empty(2), base=BASE,
                            horizon_steps=3, step_s=1.0, vehicle=VEH)


def test_base_coefficients_outside_the_bounds_start_at_the_bound() -> None:
    """sigma0 = 0 (no tangential term) as the fixed coefficient: the search starts at 0.05."""
    from fluidnav.obstacles import sphere as _sphere

    opt = RollingOptimizer(RollingConfig(), base=FlowParams(speed=1.5, sigma0=0.0, rho0=9.0),
                           dims=3, vehicle=VehicleParams(max_yaw_rate=0.26, max_pitch_rate=0.17,
                                                         max_pitch=0.52))
    res = opt.optimize([0.0, 0.0, 20.0], 0.0, 0.0, [100.0, 0.0, 20.0],
                       [_sphere((50.0, 0.0, 20.0), 9.5)])
    assert 0.05 <= res.params.sigma0 <= 3.0
    assert 0.1 <= res.params.rho0 <= 3.0
