"""The interfered flow: reference values, fast path against slow path, properties."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fluidnav import FlowError, FlowParams, Obstacle, ObstacleSet, integrate_point_model, ubar
from fluidnav.flow import ubar_numpy, weights
from fluidnav.obstacles import cone, cuboid, cylinder, ellipsoid, sphere, superquadric

REFERENCE = Path(__file__).resolve().parent / "reference"


def _reference_cases() -> dict:
    return json.loads((REFERENCE / "ifds_point_cases.json").read_text())


def _case_inputs(case: dict) -> tuple[list[Obstacle], FlowParams]:
    p = case["params"]
    obstacles = [
        Obstacle(
            center=o["center"], semi_axes=o["semi_axes"], exponents=o["exponents"],
            orientation=(math.radians(o["yaw_deg"]), 0.0, 0.0), velocity=o["velocity"],
        )
        for o in case["obstacles"]
    ]
    params = FlowParams(
        speed=p["U"], rho0=p["rho0"], sigma0=p["sigma0"], theta=p.get("theta_rad", 0.0),
        tau=p.get("tau", 1.0), lam=p["lam"], dynamic=p["dynamic"], tail_effect=p["tail_effect"],
    )
    return obstacles, params


@pytest.mark.parametrize("name", sorted(_reference_cases()["cases"]))
def test_reference_point_cases(name: str) -> None:
    ref = _reference_cases()
    tol = ref["tolerance"]
    case = ref["cases"][name]
    obstacles, params = _case_inputs(case)
    p = case["params"]
    path = integrate_point_model(
        case["start"], case["goal"], obstacles, params, dt=p["dt"], tol=p["tol"],
        max_steps=p["max_steps"],
    )
    exp = case["expected"]
    assert path.reached == exp["reached"]
    assert abs(path.steps - exp["steps"]) <= tol["steps_abs"]
    assert path.length == pytest.approx(exp["length"], rel=tol["length_rel"])
    assert path.min_gamma == pytest.approx(exp["min_gamma"], rel=tol["min_gamma_rel"])
    if path.steps == exp["steps"]:
        np.testing.assert_allclose(path.positions[-1], exp["end"], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("name", sorted(_reference_cases()["cases"]))
def test_general_integrator_matches_fast_one(name: str) -> None:
    """The per-step ObstacleSet path (trajectories, appearance) equals the numba path."""
    case = _reference_cases()["cases"][name]
    obstacles, params = _case_inputs(case)
    p = case["params"]
    fast = integrate_point_model(case["start"], case["goal"], obstacles, params, dt=p["dt"],
                                 tol=p["tol"], max_steps=p["max_steps"])
    # the same motion written as a two-point trajectory takes the general path
    horizon = p["dt"] * p["max_steps"]
    as_traj = [
        Obstacle(center=o.center, semi_axes=o.semi_axes, exponents=o.exponents,
                 orientation=o.orientation,
                 trajectory=((0.0, *o.center),
                             (horizon, *(np.array(o.center) + np.array(o.velocity) * horizon))))
        for o in obstacles
    ]
    slow = integrate_point_model(case["start"], case["goal"], as_traj, params, dt=p["dt"],
                                 tol=p["tol"], max_steps=p["max_steps"])
    assert slow.steps == fast.steps
    np.testing.assert_allclose(slow.positions, fast.positions, rtol=1e-9, atol=1e-9)


# -- random scenes ------------------------------------------------------------------------

SHAPES = ("sphere", "ellipsoid", "cylinder", "cone", "cuboid", "superquadric")


@st.composite
def obstacles_3d(draw: st.DrawFn, moving: bool = True, max_size: int = 6) -> list[Obstacle]:
    n = draw(st.integers(1, max_size))
    out = []
    for _ in range(n):
        shape = draw(st.sampled_from(SHAPES))
        c = tuple(draw(st.floats(-30, 30)) for _ in range(3))
        size = [draw(st.floats(0.5, 8.0)) for _ in range(3)]
        orient = tuple(draw(st.floats(-math.pi, math.pi)) for _ in range(3))
        vel = tuple(draw(st.floats(-1.5, 1.5)) for _ in range(3)) if moving and draw(
            st.booleans()) else (0.0, 0.0, 0.0)
        kw = {"orientation": orient, "velocity": vel}
        if shape == "sphere":
            out.append(sphere(c, size[0], **kw))
        elif shape == "ellipsoid":
            out.append(ellipsoid(c, size, **kw))
        elif shape == "cylinder":
            out.append(cylinder(c, size[0], 2 * size[1], **kw))
        elif shape == "cone":
            out.append(cone(c, size[0], size[1], **kw))
        elif shape == "cuboid":
            out.append(cuboid(c, size, **kw))
        else:
            exps = [draw(st.floats(0.5, 4.0)) for _ in range(3)]
            out.append(superquadric(c, size, exps, **kw))
    return out


params_strategy = st.builds(
    FlowParams,
    speed=st.floats(0.2, 3.0),
    rho0=st.floats(0.1, 3.0),
    sigma0=st.one_of(st.just(0.0), st.floats(0.05, 3.0)),
    theta=st.floats(-math.pi, math.pi),
    tau=st.sampled_from([-1.0, 1.0]),
    lam=st.floats(1.0, 20.0),
    dynamic=st.sampled_from(["priority", "weighted"]),
    tail_effect=st.booleans(),
)


@settings(max_examples=300, deadline=None)
@example(  # a nearly vertical normal on two coincident spheres, one rolled (found by Hypothesis)
    [sphere((0, 0, 0), 1.0, orientation=(0, 0, 1.0)), sphere((0, 0, 0), 1.0)],
    FlowParams(rho0=1.0, sigma0=1.0, tau=-1.0, lam=1.0), [1e-10, 0.0, 1.0], [0.0, 0.0, 0.0],
)
@given(obstacles_3d(), params_strategy,
       st.lists(st.floats(-60, 60), min_size=3, max_size=3),
       st.lists(st.floats(-60, 60), min_size=3, max_size=3))
def test_kernel_matches_numpy_3d(obs: list[Obstacle], params: FlowParams, p: list[float],
                                 g: list[float]) -> None:
    oset = ObstacleSet.from_obstacles(obs)
    fast = ubar(p, g, oset, params)
    slow = ubar_numpy(p, g, oset, params)
    np.testing.assert_allclose(fast, slow, rtol=1e-8, atol=1e-10 * params.speed)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(0.5, 6),
                          st.floats(0.5, 6), st.floats(0.5, 4), st.floats(-3, 3),
                          st.floats(-1, 1), st.floats(-1, 1)), min_size=1, max_size=6),
       params_strategy,
       st.lists(st.floats(-40, 40), min_size=2, max_size=2),
       st.lists(st.floats(-40, 40), min_size=2, max_size=2))
def test_kernel_matches_numpy_2d(rows: list[tuple[float, ...]], params: FlowParams,
                                 p: list[float], g: list[float]) -> None:
    obs = [Obstacle(center=(x, y), semi_axes=(a, b), exponents=(e, e), orientation=(yaw, 0, 0),
                    velocity=(vx, vy)) for x, y, a, b, e, yaw, vx, vy in rows]
    oset = ObstacleSet.from_obstacles(obs)
    np.testing.assert_allclose(ubar(p, g, oset, params), ubar_numpy(p, g, oset, params),
                               rtol=1e-8, atol=1e-10 * params.speed)


def test_many_points_any_leading_shape() -> None:
    oset = ObstacleSet.from_obstacles([sphere((5, 0, 0), 2), cuboid((0, 6, 1), (1, 2, 1))])
    pts = np.random.default_rng(1).uniform(-10, 10, (4, 5, 3))
    params = FlowParams()
    got = ubar(pts, (20, 0, 0), oset, params)
    assert got.shape == (4, 5, 3)
    for idx in np.ndindex(4, 5):
        np.testing.assert_allclose(got[idx], ubar_numpy(pts[idx], (20, 0, 0), oset, params),
                                   rtol=1e-9, atol=1e-12)


def _surface_point(o: Obstacle, direction: np.ndarray) -> np.ndarray:
    """The point of the envelope along ``direction`` (obstacle frame) from the centre."""
    d = direction / np.linalg.norm(direction)
    lo, hi = 0.0, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if o.gamma(np.asarray(o.center) + o.rotation @ (mid * d)) < 1.0:
            lo = mid
        else:
            hi = mid
    return np.asarray(o.center) + o.rotation @ (0.5 * (lo + hi) * d)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(obstacles_3d(moving=False, max_size=4), params_strategy,
       st.lists(st.floats(-1, 1), min_size=3, max_size=3),
       st.lists(st.floats(-80, 80), min_size=3, max_size=3))
def test_flow_tangent_on_every_static_surface(obs: list[Obstacle], params: FlowParams,
                                              direction: list[float], goal: list[float]) -> None:
    """At Gamma = 1 the flow never points into the envelope; it is tangent where u enters."""
    if np.linalg.norm(direction) < 1e-3:
        return
    target = obs[0]
    p = _surface_point(target, np.array(direction))
    others = ObstacleSet.from_obstacles(obs[1:]) if len(obs) > 1 else None
    if others is not None and np.min(others.gamma(p)) < 1.5:
        return  # inside or touching another envelope: the union's surface is elsewhere
    if np.linalg.norm(p - np.array(goal)) < 1e-6:
        return
    local = target.to_local(p) / np.array(target.semi_axes)
    if np.any((np.array(target.exponents) < 1.0) & (np.abs(local) < 1e-6)):
        # e = 0.5 has a crease at X_i = 0 (the cone's rim) where no normal exists; for
        # 0.5 < e < 1 the normal exists but is not Lipschitz there (|X|^(2e - 1)), so the
        # rounding of X_i ~ 1e-17 alone moves it by 1e-2
        return
    n = target.normal(p)
    n /= np.linalg.norm(n)
    v = ubar(p, goal, ObstacleSet.from_obstacles(obs), params)
    u_enters = float(n @ (np.array(goal) - p)) < 0.0
    nv = float(n @ v)
    # the other obstacles' share of the flow is ~1e-12 on this surface
    assert nv >= -1e-6 * params.speed
    if u_enters or params.tail_effect:
        assert abs(nv) <= 1e-6 * params.speed


@settings(max_examples=200, deadline=None)
@given(obstacles_3d(max_size=5), params_strategy,
       st.lists(st.floats(-50, 50), min_size=3, max_size=3),
       st.lists(st.floats(-50, 50), min_size=3, max_size=3),
       st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_far_obstacle_changes_nothing(obs: list[Obstacle], params: FlowParams, p: list[float],
                                      g: list[float], where: list[float]) -> None:
    if np.linalg.norm(where) < 1e-3:
        return
    far_c = np.array(p) + 1e6 * np.array(where) / np.linalg.norm(where)
    far = sphere(far_c, 20.0, velocity=(1.0, 0.5, 0.0))
    near = ObstacleSet.from_obstacles(obs)
    both = ObstacleSet.from_obstacles([*obs, far])
    diff = np.linalg.norm(ubar(p, g, both, params) - ubar(p, g, near, params))
    assert diff < 1e-9
    alone = ObstacleSet.from_obstacles([far])
    assert np.linalg.norm(ubar(p, g, alone, params) - ubar(p, g, ObstacleSet.empty(3),
                                                          params)) < 1e-9


def test_straight_line_without_obstacles() -> None:
    path = integrate_point_model([0, 0, 0], [30, 40, -10], [], FlowParams(speed=1.3), dt=0.1,
                                 tol=0.2, max_steps=10000)
    assert path.reached
    d = np.array([30, 40, -10]) / np.linalg.norm([30, 40, -10])
    off = path.positions - np.outer(path.positions @ d, d)
    assert np.max(np.linalg.norm(off, axis=1)) < 1e-9
    assert path.length == pytest.approx(np.linalg.norm([30, 40, -10]) - 0.2, abs=0.13)


def _random_static_scene(rng: np.random.Generator) -> tuple[list[Obstacle], np.ndarray,
                                                            np.ndarray]:
    k = int(rng.integers(1, 21))
    obs: list[Obstacle] = []
    for _ in range(k):
        shape = SHAPES[int(rng.integers(len(SHAPES)))]
        c = rng.uniform([10, -20, -20], [90, 20, 20])
        s = rng.uniform(1.0, 7.0, 3)
        orient = rng.uniform(-math.pi, math.pi, 3)
        if shape == "sphere":
            obs.append(sphere(c, s[0], orientation=orient))
        elif shape == "ellipsoid":
            obs.append(ellipsoid(c, s, orientation=orient))
        elif shape == "cylinder":
            obs.append(cylinder(c, s[0], 2 * s[1], orientation=orient))
        elif shape == "cone":
            obs.append(cone(c, s[0], s[1], orientation=orient))
        elif shape == "cuboid":
            obs.append(cuboid(c, s, orientation=orient))
        else:
            obs.append(superquadric(c, s, rng.uniform(0.5, 3.0, 3), orientation=orient))
    oset = ObstacleSet.from_obstacles(obs)
    while True:
        start = rng.uniform([-5, -25, -25], [0, 25, 25])
        goal = rng.uniform([100, -25, -25], [105, 25, 25])
        if np.min(oset.gamma(start)) > 1.2 and np.min(oset.gamma(goal)) > 1.2:
            return obs, start, goal


def test_point_path_never_enters_a_static_envelope() -> None:
    """500 random scenes of 1 to 20 mixed obstacles: the path stays outside every envelope."""
    rng = np.random.default_rng(20261213)
    reached = guarded = 0
    for scene in range(500):
        obs, start, goal = _random_static_scene(rng)
        params = FlowParams(
            speed=1.0, rho0=float(rng.uniform(0.3, 2.0)), sigma0=float(rng.uniform(0.1, 1.5)),
            theta=float(rng.uniform(-math.pi, math.pi)),
        )
        path = integrate_point_model(start, goal, obs, params, dt=0.1, tol=0.5, max_steps=3000)
        gam = ObstacleSet.from_obstacles(obs).gamma(path.positions)
        # (1e-12: numpy and the kernel round Gamma differently in the last bits)
        assert np.min(gam) >= 1.0 - 1e-12, f"scene {scene} entered: min Gamma {gam.min()}"
        reached += path.reached
        guarded += path.guarded_steps > 0
    # the guard is a rare last resort, not how paths get around obstacles
    assert reached >= 480
    assert guarded <= 15


def test_sigma_zero_stalls_head_on_and_sigma_positive_passes() -> None:
    rock = [sphere((50, 0, 0), 10)]
    stall = integrate_point_model([0, 0, 0], [100, 0, 0], rock, FlowParams(speed=2.0, sigma0=0.0),
                                  dt=0.5, tol=1.0, max_steps=400)
    assert not stall.reached
    assert np.linalg.norm(stall.positions[-1] - stall.positions[-2]) < 1e-6
    ok = integrate_point_model([0, 0, 0], [100, 0, 0], rock, FlowParams(speed=2.0, sigma0=1.0),
                               dt=0.5, tol=1.0, max_steps=400)
    assert ok.reached


# -- finite everywhere --------------------------------------------------------------------


@pytest.mark.parametrize(
    "point",
    [
        (10.0, 0.0, 0.0),  # the centre
        (14.0, 0.0, 0.0),  # exactly on the surface
        (30.0, 0.0, 0.0),  # the goal
        (10.0, 0.0, -4.0),  # on the surface where the normal is vertical
        (10.0, 0.0, -9.0),  # above, normal vertical, u horizontal
    ],
)
@pytest.mark.parametrize("sigma0", [0.0, 1.0])
def test_finite_at_special_points(point: tuple[float, ...], sigma0: float) -> None:
    obs = ObstacleSet.from_obstacles([sphere((10, 0, 0), 4.0), sphere((10, 0, 0), 4.0),
                                      cuboid((10, 0, 0), (1, 1, 1), velocity=(0.0, 0.5, 0.0))])
    v = ubar(point, (30, 0, 0), obs, FlowParams(sigma0=sigma0))
    assert np.all(np.isfinite(v))
    assert np.linalg.norm(v) < 10.0


def test_vertical_normal_uses_horizontal_perpendicular_of_u() -> None:
    rock = ObstacleSet.from_obstacles([sphere((0, 0, 0), 5.0)])
    v = ubar((0, 0, -5.0), (0, 0, -100.0), rock, FlowParams(sigma0=0.0, tail_effect=True))
    assert np.all(np.isfinite(v))
    # head-on from above with the goal straight through: u points along -z, tangent exists
    head_on = ubar((0, 0, 5.0), (0, 0, -100.0), rock, FlowParams(sigma0=1.0))
    assert np.all(np.isfinite(head_on))
    assert np.linalg.norm(head_on[:2]) > 0.1  # the tangential term turns it aside


def test_weights_sum_to_one_and_favour_the_nearest() -> None:
    w = weights([1.5, 3.0, 100.0])
    assert w.sum() == pytest.approx(1.0)
    assert w[0] > w[1] > w[2]
    assert weights([1.0, 1.0]) == pytest.approx([0.5, 0.5])


def test_many_obstacles_weights_do_not_underflow() -> None:
    rng = np.random.default_rng(3)
    obs = [sphere(c, 0.5) for c in rng.uniform(-500, 500, (1500, 3))]
    oset = ObstacleSet.from_obstacles(obs)
    v = ubar((0.0, 0.0, 0.0), (600, 0, 0), oset, FlowParams())
    assert np.all(np.isfinite(v))
    np.testing.assert_allclose(v, ubar_numpy((0.0, 0.0, 0.0), (600, 0, 0), oset, FlowParams()),
                               rtol=1e-7, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"speed": 0.0}, "speed: must be > 0, got 0.0"),
        ({"rho0": -1.0}, "rho0: must be > 0, got -1.0"),
        ({"sigma0": float("nan")}, "sigma0: must be >= 0, got nan"),
        ({"tau": 0.5}, "tau: must be +1 or -1, got 0.5"),
        ({"lam": 0.0}, "lam: must be > 0, got 0.0"),
        ({"dynamic": "nearest"}, "dynamic: must be 'priority' or 'weighted', got 'nearest'"),
    ],
)
def test_params_errors(kwargs: dict, message: str) -> None:
    with pytest.raises(FlowError) as err:
        FlowParams(**kwargs)
    assert str(err.value) == message


def test_bad_points_are_errors() -> None:
    oset = ObstacleSet.from_obstacles([sphere((5, 0, 0), 1)])
    with pytest.raises(FlowError, match=r"points: last axis must have length 3, got shape \(2,\)"):
        ubar((1.0, 2.0), (0, 0, 0), oset, FlowParams())
    with pytest.raises(FlowError, match="points: must be finite"):
        ubar((np.nan, 0, 0), (0, 0, 0), oset, FlowParams())
    with pytest.raises(FlowError, match=r"goal: must have shape \(3,\)"):
        ubar((0, 0, 0), (0, 0), oset, FlowParams())
    with pytest.raises(FlowError, match="dt: must be > 0, got 0"):
        integrate_point_model((0, 0, 0), (1, 0, 0), [], FlowParams(), dt=0, tol=1, max_steps=3)


# -- the weights left out (weighting.weights_into) ---------------------------------------------


def _crowd(k: int, rng: np.random.Generator, radius: float = 60.0) -> list[Obstacle]:
    """``k`` obstacles of every shape within ``radius`` of the origin, some moving."""
    out: list[Obstacle] = []
    makers = (
        lambda c, s: sphere(c, s),
        lambda c, s: cuboid(c, (s, 0.6 * s, 0.8 * s), orientation=rng.uniform(-1, 1, 3)),
        lambda c, s: cylinder(c, s, 4 * s),
        lambda c, s: superquadric(c, (s, s, 0.7 * s), rng.uniform(0.5, 3.0, 3)),
        lambda c, s: ellipsoid(c, (s, 0.5 * s, s), velocity=tuple(rng.uniform(-1.5, 1.5, 3))),
    )
    while len(out) < k:
        c = rng.uniform(-radius, radius, 3)
        s = rng.uniform(0.5, 4.0)
        if np.linalg.norm(c) <= radius and np.linalg.norm(c) > 3 * s + 1.0:
            out.append(makers[len(out) % len(makers)](c, s))
    return out


@settings(max_examples=40, deadline=None)
@given(st.integers(9, 120), st.integers(0, 2**32 - 1), params_strategy)
def test_weights_left_out_move_the_flow_by_at_most_1e_9_of_its_speed(
    k: int, seed: int, params: FlowParams
) -> None:
    from fluidnav.flow.params import WEIGHT_TOL
    from fluidnav.flow.weighting import weights_into

    rng = np.random.default_rng(seed)
    oset = ObstacleSet.from_obstacles(_crowd(k, rng))
    pts = rng.uniform(-40.0, 40.0, (30, 3))
    pts = pts[np.min(oset.gamma(pts), axis=-1) > 1.01]  # outside every envelope
    goal = rng.uniform(-80.0, 80.0, 3)
    fast = ubar(pts, goal, oset, params)
    slow = np.array([ubar_numpy(p, goal, oset, params) for p in pts]).reshape(fast.shape)
    assert np.max(np.abs(fast - slow), initial=0.0) <= (WEIGHT_TOL + 1e-12) * params.speed
    # and some weights were left out
    vmax = float(np.max(np.linalg.norm(oset.velocities, axis=1)))
    kept = [weights_into(g, np.ones(k), params.speed, vmax, np.empty(k))
            for g in oset.gamma(pts)]
    assert not kept or min(kept) < k


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(1.0, 1e12), min_size=2, max_size=200),
       st.floats(0.2, 3.0), st.floats(0.0, 3.0))
def test_weights_left_out_add_up_to_less_than_the_bound(
    gammas: list[float], speed: float, vmax: float
) -> None:
    from fluidnav.flow.params import WEIGHT_NEAR, WEIGHT_TOL
    from fluidnav.flow.weighting import weights_into

    gam = np.array(gammas)
    w = np.empty(len(gam))
    kept = weights_into(gam, np.ones(len(gam)), speed, vmax, w)
    exact = weights(gam)
    out = w == 0.0
    assert kept == np.count_nonzero(~out)
    if len(gam) <= WEIGHT_NEAR:
        assert kept == len(gam)
    # what was left out weighs less than the bound of the flow's move (WEIGHT_TOL U)
    assert float(np.sum(exact[out])) <= WEIGHT_TOL * speed / (8.0 * (speed + 2.0 * vmax))
    assert w.sum() == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(w[~out], exact[~out] / exact[~out].sum(), rtol=1e-9)


def test_few_weights_are_all_computed_as_before() -> None:
    """Up to WEIGHT_NEAR active obstacles, weights_into is the plain loop, bit for bit."""
    from fluidnav.flow.weighting import _weights_all, weights_into

    rng = np.random.default_rng(5)
    for k in range(2, 9):
        gam = 1.0 + rng.uniform(0.0, 50.0, k) ** 3
        tp = np.where(rng.random(k) < 0.2, 0.0, 1.0)
        tp[0] = 1.0
        a, b = np.empty(k), np.empty(k)
        weights_into(gam, tp, 1.5, 0.5, a)
        _weights_all(gam, tp, b)
        assert np.array_equal(a, b)
