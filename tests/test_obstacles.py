"""Obstacles: the named shapes contain their solids, validation, motion, stacked arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fluidnav.errors import ObstacleError
from fluidnav.geometry import rotation_matrix, rotation_matrix_2d
from fluidnav.obstacles import (
    C_AXES,
    C_CENTER,
    C_EXPS,
    C_ROT,
    C_VEL,
    NCOL,
    Obstacle,
    ObstacleSet,
    circle,
    cone,
    cuboid,
    cylinder,
    ellipse,
    ellipsoid,
    rectangle,
    sphere,
    superquadric,
)

SETTINGS = settings(deadline=None, max_examples=25)
ANGLE = st.floats(-math.pi, math.pi)
LENGTH = st.floats(0.05, 30.0)
TOL = 1.0 + 1e-9


def _rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


def _unit(n: int, dim: int, rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=(n, dim))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _world(ob: Obstacle, local: np.ndarray) -> np.ndarray:
    return local @ ob.rotation.T + np.asarray(ob.center)


def _assert_contains(ob: Obstacle, local: np.ndarray) -> np.ndarray:
    g = ob.gamma(_world(ob, local))
    assert np.max(g) <= TOL, (ob.shape, float(np.max(g)))
    return g


# -- every named shape contains the solid it names -------------------------------------------


@SETTINGS
@given(r=LENGTH, yaw=ANGLE, pitch=ANGLE, roll=ANGLE)
def test_sphere_contains_its_ball(r: float, yaw: float, pitch: float, roll: float) -> None:
    ob = sphere((3.0, -2.0, 7.0), r, orientation=(yaw, pitch, roll))
    g = _assert_contains(ob, r * _unit(500, 3, _rng()))
    np.testing.assert_allclose(g, 1.0, rtol=1e-9)


@SETTINGS
@given(a=LENGTH, b=LENGTH, c=LENGTH, yaw=ANGLE, pitch=ANGLE, roll=ANGLE)
def test_ellipsoid_contains_its_solid(a: float, b: float, c: float, yaw: float, pitch: float,
                                      roll: float) -> None:
    ob = ellipsoid((0.0, 1.0, 2.0), (a, b, c), orientation=(yaw, pitch, roll))
    g = _assert_contains(ob, _unit(500, 3, _rng()) * [a, b, c])
    np.testing.assert_allclose(g, 1.0, rtol=1e-9)


@SETTINGS
@given(r=LENGTH, h=LENGTH, expo=st.sampled_from([1.5, 4.0, 8.0]), yaw=ANGLE, pitch=ANGLE,
       roll=ANGLE)
def test_cylinder_contains_side_caps_and_rims(r: float, h: float, expo: float, yaw: float,
                                              pitch: float, roll: float) -> None:
    ob = cylinder((5.0, 0.0, -3.0), r, h, exponent=expo, orientation=(yaw, pitch, roll))
    rng = _rng(1)
    phi = rng.uniform(0.0, 2 * math.pi, 400)
    z = rng.uniform(-h / 2, h / 2, 400)
    rho = r * np.sqrt(rng.random(400))
    side = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    caps = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.sign(z) * h / 2], axis=1)
    rims = np.stack([r * np.cos(phi), r * np.sin(phi), np.sign(z) * h / 2], axis=1)
    _assert_contains(ob, np.concatenate([side, caps]))
    # the rim circles lie on the envelope: the least scale
    np.testing.assert_allclose(_assert_contains(ob, rims), 1.0, rtol=1e-9)


@SETTINGS
@given(r=LENGTH, h=LENGTH, yaw=ANGLE, pitch=ANGLE, roll=ANGLE)
def test_cone_contains_base_lateral_surface_and_apex(r: float, h: float, yaw: float,
                                                     pitch: float, roll: float) -> None:
    centre = (1.0, 2.0, 3.0)
    ob = cone(centre, r, h, orientation=(yaw, pitch, roll))
    rng = _rng(2)
    phi = rng.uniform(0.0, 2 * math.pi, 400)
    rho = r * np.sqrt(rng.random(400))
    base = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.zeros(400)], axis=1)
    z = -h * rng.random(400)  # the apex is along the obstacle's -z axis, the base at the centre
    lat = np.stack([r * (1 + z / h) * np.cos(phi), r * (1 + z / h) * np.sin(phi), z], axis=1)
    _assert_contains(ob, np.concatenate([base, lat]))
    apex = np.array([[0.0, 0.0, -h]])
    assert float(ob.gamma(_world(ob, apex))[0]) == pytest.approx(1.0)
    rim = np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros(400)], axis=1)
    np.testing.assert_allclose(_assert_contains(ob, rim), 1.0, rtol=1e-9)
    # the apex is where the world frame says: up in NED (z decreasing) for an unrotated cone
    up = cone(centre, r, h)
    assert float(up.gamma((1.0, 2.0, 3.0 - h))) == pytest.approx(1.0)
    assert float(up.gamma((1.0, 2.0, 3.0 + 0.999 * h))) < 1.0  # the dome is symmetric


@SETTINGS
@given(hx=LENGTH, hy=LENGTH, hz=LENGTH, expo=st.sampled_from([1.5, 4.0, 8.0]), yaw=ANGLE,
       pitch=ANGLE, roll=ANGLE)
def test_cuboid_contains_faces_and_corners(hx: float, hy: float, hz: float, expo: float,
                                           yaw: float, pitch: float, roll: float) -> None:
    he = np.array([hx, hy, hz])
    ob = cuboid((0.0, 0.0, 0.0), tuple(he), exponent=expo, orientation=(yaw, pitch, roll))
    rng = _rng(3)
    faces = []
    for i in range(3):
        f = rng.uniform(-1.0, 1.0, (200, 3)) * he
        f[:, i] = np.where(rng.random(200) < 0.5, -he[i], he[i])
        faces.append(f)
    _assert_contains(ob, np.concatenate(faces))
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * he
    np.testing.assert_allclose(_assert_contains(ob, corners), 1.0, rtol=1e-9)


@SETTINGS
@given(a=LENGTH, b=LENGTH, yaw=ANGLE)
def test_planar_shapes_contain_their_solids(a: float, b: float, yaw: float) -> None:
    rng = _rng(4)
    phi = rng.uniform(0.0, 2 * math.pi, 300)
    ring = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    ob = circle((1.0, -1.0), a, orientation=(yaw, 0.0, 0.0))
    np.testing.assert_allclose(_assert_contains(ob, a * ring), 1.0, rtol=1e-9)
    ob = ellipse((1.0, -1.0), (a, b), orientation=(yaw, 0.0, 0.0))
    np.testing.assert_allclose(_assert_contains(ob, ring * [a, b]), 1.0, rtol=1e-9)
    ob = rectangle((1.0, -1.0), (a, b), orientation=(yaw, 0.0, 0.0))
    t = rng.uniform(-1.0, 1.0, 300)
    one = np.ones(300)
    edges = np.concatenate([np.stack([a * one, b * t], 1), np.stack([-a * one, b * t], 1),
                            np.stack([a * t, b * one], 1), np.stack([a * t, -b * one], 1)])
    _assert_contains(ob, edges)
    corners = np.array([[a, b], [-a, b], [a, -b], [-a, -b]])
    np.testing.assert_allclose(_assert_contains(ob, corners), 1.0, rtol=1e-9)


def test_orientation_is_applied_in_the_world_frame() -> None:
    ob = ellipsoid((10.0, 0.0, 0.0), (4.0, 1.0, 1.0), orientation=(math.pi / 2, 0.0, 0.0))
    np.testing.assert_allclose(ob.rotation, rotation_matrix(math.pi / 2, 0.0, 0.0))
    assert float(ob.gamma((10.0, 4.0, 0.0))) == pytest.approx(1.0)  # long axis along east
    assert float(ob.gamma((14.0, 0.0, 0.0))) == pytest.approx(16.0)
    flat = ellipse((0.0, 0.0), (4.0, 1.0), orientation=(math.pi / 2, 0.0, 0.0))
    np.testing.assert_allclose(flat.rotation, rotation_matrix_2d(math.pi / 2))
    assert float(flat.gamma((0.0, -4.0))) == pytest.approx(1.0)


# -- validation ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: sphere((0, 0, 0), -1.0), "radius_m: must be > 0, got -1.0"),
        (lambda: cylinder((0, 0, 0), 1.0, 0.0), "height_m: must be > 0, got 0.0"),
        (lambda: cylinder((0, 0, 0), 1.0, 2.0, exponent=1.0),
         "exponent: must be > 1 for a cylinder, got 1.0"),
        (lambda: cuboid((0, 0, 0), (1.0, -2.0, 1.0)),
         "half_extents_m: must be > 0, got [1.0, -2.0, 1.0]"),
        (lambda: rectangle((0, 0), (1.0, 2.0, 3.0)),
         "half_extents_m: must have 2 components, got 3"),
        (lambda: Obstacle(center=(math.nan, 0.0, 0.0), semi_axes=(1, 1, 1)),
         "obstacle.center: must be finite, got [nan, 0.0, 0.0]"),
        (lambda: Obstacle(center=(0, 0, 0, 0), semi_axes=(1, 1, 1)),
         "obstacle.center: must have 2 or 3 components, got 4"),
        (lambda: Obstacle(center=(0, 0, 0), semi_axes=(1, 1), id="rock"),
         "obstacle 'rock'.semi_axes: must have 3 components, got 2"),
        (lambda: Obstacle(center=(0, 0, 0), semi_axes=(1, 0, 1)),
         "obstacle.semi_axes: must be > 0, got [1.0, 0.0, 1.0]"),
        (lambda: Obstacle(center=(0, 0, 0), semi_axes=(1, 1, 1), exponents=(0.4, 1, 1)),
         "obstacle.exponents: must be >= 0.5, got [0.4, 1.0, 1.0]"),
        (lambda: Obstacle(center=(0, 0), semi_axes=(1, 1), exponents=(1, 40)),
         "obstacle.exponents: must be <= 32, got [1.0, 40.0]"),
        (lambda: Obstacle(center=(0, 0), semi_axes=(1, 1), trajectory=((0, 0, 0), (2, 1, 1),
                                                                        (1, 2, 2)), id="b"),
         "obstacle 'b'.trajectory: times must increase, got [0.0, 2.0, 1.0]"),
        (lambda: Obstacle(center=(0, 0), semi_axes=(1, 1), trajectory=((0, 0, 0),)),
         "obstacle.trajectory: needs at least 2 points, got 1"),
        (lambda: Obstacle(center=(0, 0), semi_axes=(1, 1), trajectory=((0, 0, 0), (1, 2))),
         "obstacle.trajectory[1]: must have 3 components, got 2"),
        (lambda: Obstacle(center=(0, 0), semi_axes=(1, 1), appear_at=-1.0),
         "obstacle.appear_at: must be finite and >= 0, got -1.0"),
        (lambda: Obstacle(center=(0, 0), semi_axes=(1, 1), velocity=(1.0, "x")),  # type: ignore[arg-type]
         "obstacle.velocity: must be a list of numbers, got (1.0, 'x')"),
        (lambda: sphere((0, 0, 0), 1.0).grown(-0.5),
         "grow distance: must be finite and >= 0, got -0.5"),
        (lambda: sphere((0, 0, 0), 1.0).gamma((1.0, 2.0)),
         "points: last axis must have length 3, got shape (2,)"),
        (lambda: sphere((0, 0, 0), 1.0).distance((1.0, math.inf, 0.0)),
         "points: must be finite, got a NaN or an infinity"),
    ],
)
def test_validation_messages(make: object, message: str) -> None:
    with pytest.raises(ObstacleError) as err:
        make()  # type: ignore[operator]
    assert str(err.value) == message
    assert isinstance(err.value, ValueError)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: sphere((1.0, 2.0), 3.0),
         "sphere: center must have 3 components (a sphere is 3-D; in the plane use fn.circle), "
         "got [1.0, 2.0]"),
        (lambda: cuboid((1.0, 2.0), (1.0, 1.0, 1.0)),
         "cuboid: center must have 3 components (a cuboid is 3-D; in the plane use "
         "fn.rectangle), got [1.0, 2.0]"),
        (lambda: circle((1.0, 2.0, 3.0), 1.0),
         "circle: center must have 2 components (a circle is 2-D; in 3-D use fn.sphere), got "
         "[1.0, 2.0, 3.0]"),
        (lambda: ObstacleSet.from_obstacles((1.0, 2.0, 3.0)),  # type: ignore[arg-type]
         "obstacles[0]: must be an Obstacle (fn.sphere(...), fn.circle(...), ...), got float 1.0"),
        (lambda: ObstacleSet.from_obstacles(sphere((0, 0, 0), 1.0)),  # type: ignore[arg-type]
         "obstacles: must be a list of obstacles, got one (write [it])"),
        (lambda: ObstacleSet.from_obstacles([{"shape": "sphere"}]),  # type: ignore[list-item]
         "obstacles[0]: must be an Obstacle (fn.sphere(...), fn.circle(...), ...), got dict "
         "{'shape': 'sphere'}"),
    ],
)
def test_the_wrong_kind_of_input_says_what_to_give(make: object, message: str) -> None:
    with pytest.raises(ObstacleError) as err:
        make()  # type: ignore[operator]
    assert str(err.value) == message


def test_a_tuple_of_obstacles_and_an_array_velocity_are_fine() -> None:
    rock = sphere(np.array([1.0, 2.0, 3.0]), 1.0, velocity=np.array([0.5, 0.0, 0.0]))
    assert rock.velocity == (0.5, 0.0, 0.0) and rock.is_moving
    assert len(ObstacleSet.from_obstacles((rock, rock.grown(1.0)))) == 2


def test_mixed_dimensions_in_a_set_are_refused_naming_the_shape_to_use() -> None:
    with pytest.raises(ObstacleError, match=r"obstacle 'flat': is a 2-D circle in a 3-D set "
                       r"\(in 3-D use fn.sphere or fn.cylinder\)"):
        ObstacleSet.from_obstacles([sphere((0, 0, 0), 1.0), circle((0, 0), 1.0, id="flat")])
    with pytest.raises(ObstacleError, match=r"obstacle 0: is a 3-D sphere in a 2-D set "
                       r"\(in the plane use fn.circle\)"):
        ObstacleSet.from_obstacles([sphere((5.0, 0.0, 0.0), 1.0)], dim=2)


# -- motion ----------------------------------------------------------------------------------


def test_constant_velocity_motion() -> None:
    ob = sphere((1.0, 2.0, 3.0), 1.0, velocity=(0.5, -1.0, 0.0))
    assert ob.is_moving
    np.testing.assert_allclose(ob.position_at(4.0), [3.0, -2.0, 3.0])
    np.testing.assert_allclose(ob.velocity_at(123.0), [0.5, -1.0, 0.0])
    assert float(ob.gamma((3.0, -2.0, 4.0), t=4.0)) == pytest.approx(1.0)
    assert float(ob.distance((3.0, -2.0, 6.0), t=4.0)) == pytest.approx(2.0)
    assert not sphere((0, 0, 0), 1.0).is_moving


def test_piecewise_trajectory_is_held_at_its_ends() -> None:
    traj = ((2.0, 0.0, 0.0), (4.0, 10.0, 0.0), (8.0, 10.0, 20.0))
    ob = circle((99.0, 99.0), 1.0, trajectory=traj)
    assert ob.center == (0.0, 0.0)  # the first trajectory point
    assert ob.is_moving
    np.testing.assert_allclose(ob.position_at(0.0), [0.0, 0.0])
    np.testing.assert_allclose(ob.position_at(3.0), [5.0, 0.0])
    np.testing.assert_allclose(ob.position_at(4.0), [10.0, 0.0])
    np.testing.assert_allclose(ob.position_at(6.0), [10.0, 10.0])
    np.testing.assert_allclose(ob.position_at(50.0), [10.0, 20.0])
    np.testing.assert_allclose(ob.velocity_at(1.0), [0.0, 0.0])
    np.testing.assert_allclose(ob.velocity_at(2.0), [5.0, 0.0])
    np.testing.assert_allclose(ob.velocity_at(3.9), [5.0, 0.0])
    np.testing.assert_allclose(ob.velocity_at(4.0), [0.0, 5.0])
    np.testing.assert_allclose(ob.velocity_at(8.0), [0.0, 0.0])
    np.testing.assert_allclose(ob.velocity_at(9.0), [0.0, 0.0])


def test_appearance_and_snapshot() -> None:
    ob = sphere((0.0, 0.0, 0.0), 2.0, velocity=(1.0, 0.0, 0.0), appear_at=5.0, id="late")
    assert not ob.exists_at(4.999)
    assert ob.exists_at(5.0)
    assert sphere((0, 0, 0), 1.0).exists_at(0.0)
    snap = ob.at(7.0)
    assert snap.center == (7.0, 0.0, 0.0)
    assert snap.velocity == (1.0, 0.0, 0.0)
    assert snap.trajectory is None and snap.appear_at == 5.0 and snap.id == "late"
    pts = np.random.default_rng(0).normal(size=(20, 3)) * 5.0
    np.testing.assert_allclose(snap.gamma(pts, 2.0), ob.gamma(pts, 9.0))
    traj = circle((0, 0), 1.0, trajectory=((0.0, 0.0, 0.0), (10.0, 10.0, 0.0))).at(2.0)
    assert traj.center == (2.0, 0.0) and traj.velocity == (1.0, 0.0)


def test_grown_obstacle() -> None:
    ob = cylinder((0.0, 0.0, 0.0), 1.0, 4.0, orientation=(0.3, 0.2, 0.1), id="pile")
    assert ob.grown(0.0) is ob
    g = ob.grown(0.5)
    assert g.id == "pile" and g.exponents == ob.exponents and g.orientation == ob.orientation
    assert all(b >= a + 0.5 for a, b in zip(ob.semi_axes, g.semi_axes, strict=True))
    # a point 0.5 beyond the rim, along the rim's outward diagonal, is inside the grown one
    rim = np.array([1.0, 0.0, 2.0])
    out = rim + 0.5 * np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0)
    assert float(g.gamma(_world(ob, out[None]))[0]) <= 1.0
    assert g.bounding_radius >= ob.bounding_radius + 0.5


# -- stacked arrays --------------------------------------------------------------------------


def _mixed_obstacles() -> list[Obstacle]:
    return [
        sphere((0.0, 0.0, 0.0), 2.0, id="a"),
        cuboid((10.0, 0.0, 5.0), (1.0, 2.0, 3.0), orientation=(0.4, -0.3, 0.2),
               velocity=(1.0, 0.0, -1.0), id="b"),
        cone((0.0, 20.0, 0.0), 3.0, 4.0, appear_at=10.0, id="late"),
        superquadric((5.0, 5.0, 5.0), (1.0, 2.0, 3.0), (0.7, 1.5, 3.0),
                     trajectory=((0.0, 5.0, 5.0, 5.0), (4.0, 9.0, 5.0, 1.0)), id="d"),
    ]


def test_set_stacks_the_existing_obstacles() -> None:
    obs = _mixed_obstacles()
    s = ObstacleSet.from_obstacles(obs, t=2.0)
    assert s.ids == ("a", "b", "d") and len(s) == 3 and s.dim == 3
    assert s.data.shape == (3, NCOL)
    live = [obs[0], obs[1], obs[3]]
    for k, o in enumerate(live):
        np.testing.assert_allclose(s.data[k, C_CENTER:C_CENTER + 3], o.position_at(2.0))
        np.testing.assert_allclose(s.data[k, C_AXES:C_AXES + 3], o.semi_axes)
        np.testing.assert_allclose(s.data[k, C_EXPS:C_EXPS + 3], o.exponents)
        np.testing.assert_allclose(s.data[k, C_ROT:C_ROT + 9], o.rotation.reshape(-1))
        np.testing.assert_allclose(s.data[k, C_VEL:C_VEL + 3], o.velocity_at(2.0))
    np.testing.assert_allclose(s.rotations[1], obs[1].rotation)
    np.testing.assert_allclose(s.velocities[2], [1.0, 0.0, -1.0])
    assert ObstacleSet.from_obstacles(obs, t=10.0).ids == ("a", "b", "late", "d")
    sub = s.take(np.array([2, 0]))
    assert sub.ids == ("d", "a")
    np.testing.assert_allclose(sub.data, s.data[[2, 0]])
    moved = s.moved(3.0)
    np.testing.assert_allclose(moved.centers, s.centers + 3.0 * s.velocities)
    empty = ObstacleSet.empty(2)
    assert len(empty) == 0 and empty.dim == 2 and empty.data.shape == (0, NCOL)
    assert ObstacleSet.from_obstacles([], t=0.0).dim == 3


def test_set_gamma_matches_each_obstacle() -> None:
    obs = _mixed_obstacles()
    pts = np.random.default_rng(5).normal(size=(7, 4, 3)) * 8.0
    for t in (0.0, 3.0, 12.0):
        s = ObstacleSet.from_obstacles(obs, t=t)
        g = s.gamma(pts)
        assert g.shape == (7, 4, len(s))
        live = [o for o in obs if o.exists_at(t)]
        for k, o in enumerate(live):
            np.testing.assert_allclose(g[..., k], o.gamma(pts, t), rtol=1e-12)
    planar = [circle((0.0, 0.0), 1.0), rectangle((4.0, 1.0), (1.0, 2.0), orientation=(0.5, 0, 0))]
    s2 = ObstacleSet.from_obstacles(planar)
    p2 = np.random.default_rng(6).normal(size=(10, 2)) * 3.0
    for k, o in enumerate(planar):
        np.testing.assert_allclose(s2.gamma(p2)[:, k], o.gamma(p2), rtol=1e-12)
