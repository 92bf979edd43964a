"""Superquadric geometry: Gamma kernel, true distance, planning-envelope growth, bounding radius.

The fast paths are held against plain numpy and against brute force over densely sampled
surfaces; exact cases (spheres, principal axes, points offset along a normal) pin the rest.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from fluidnav.errors import ObstacleError
from fluidnav.geometry import (
    bounding_radius,
    distance_local_one,
    gamma_grad_local,
    gamma_local,
    gradient_local,
    grown_semi_axes,
    rotation_matrix,
    surface_distance,
)
from fluidnav.obstacles import (
    circle,
    cone,
    cuboid,
    cylinder,
    ellipse,
    ellipsoid,
    rectangle,
    sphere,
    superellipse,
    superquadric,
)

SETTINGS = settings(deadline=None, max_examples=40)
ORIGIN3 = (0.0, 0.0, 0.0)
ORIGIN2 = (0.0, 0.0)

# every named shape, as (name, semi-axes, exponents) in the obstacle frame; long thin ones too
_NAMED = [
    ("sphere", sphere(ORIGIN3, 2.0)),
    ("ellipsoid", ellipsoid(ORIGIN3, (3.0, 1.5, 0.8))),
    ("thin ellipsoid", ellipsoid(ORIGIN3, (20.0, 0.3, 0.3))),
    ("cylinder", cylinder(ORIGIN3, 1.0, 3.0)),
    ("thin cylinder", cylinder(ORIGIN3, 0.3, 40.0)),
    ("cone", cone(ORIGIN3, 2.0, 3.0)),
    ("thin cone", cone(ORIGIN3, 0.3, 20.0)),
    ("cuboid", cuboid(ORIGIN3, (2.0, 1.0, 0.5))),
    ("cuboid e=8", cuboid(ORIGIN3, (1.0, 3.0, 0.4), exponent=8.0)),
    ("superquadric", superquadric(ORIGIN3, (2.0, 1.0, 1.5), (0.7, 1.5, 3.0))),
    ("circle", circle(ORIGIN2, 1.5)),
    ("ellipse", ellipse(ORIGIN2, (5.0, 0.5))),
    ("rectangle", rectangle(ORIGIN2, (2.0, 1.0))),
    ("superellipse", superellipse(ORIGIN2, (1.0, 3.0), (0.6, 2.5))),
]
SHAPES = [(n, np.array(o.semi_axes), np.array(o.exponents)) for n, o in _NAMED]
SHAPE_IDS = [n for n, _, _ in SHAPES]


# -- a slow, obviously correct surface sampler ----------------------------------------------


def surface_points(r: np.ndarray, j: int, axes: np.ndarray, exps: np.ndarray) -> np.ndarray:
    """First-orthant surface points from ratios ``r`` (..., D-1) = u_i / u_j, i != j.

    ``u_j`` is found by bisection of ``sum (r_i u)^(2 e_i) = 1``.
    """
    others = [i for i in range(len(axes)) if i != j]
    lo = np.zeros(r.shape[:-1])
    hi = np.ones(r.shape[:-1])
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        f = mid ** (2 * exps[j])
        for c, i in enumerate(others):
            f = f + (r[..., c] * mid) ** (2 * exps[i])
        big = f > 1.0
        hi = np.where(big, mid, hi)
        lo = np.where(big, lo, mid)
    uj = 0.5 * (lo + hi)
    out = np.empty(r.shape[:-1] + (len(axes),))
    out[..., j] = uj * axes[j]
    for c, i in enumerate(others):
        out[..., i] = r[..., c] * uj * axes[i]
    return out


def _grid(counts: list[int]) -> np.ndarray:
    axes_ = [np.linspace(0.0, 1.0, c) for c in counts]
    return np.stack(np.meshgrid(*axes_, indexing="ij"), -1).reshape(-1, len(counts))


def sample_surface(axes: np.ndarray, exps: np.ndarray, per: int, rng: np.random.Generator,
                   signs: bool = True) -> np.ndarray:
    """About ``per`` surface points per patch, random in every orthant."""
    dim = len(axes)
    out = []
    for j in range(dim):
        r = rng.random((per, dim - 1)) ** rng.choice([1.0, 4.0], (per, 1))
        out.append(surface_points(r, j, axes, exps))
    pts = np.concatenate(out)
    if signs:
        pts *= rng.choice([-1.0, 1.0], pts.shape)
    return pts


def brute_distance(p: np.ndarray, axes: np.ndarray, exps: np.ndarray, h: float = 0.1) -> float:
    """Least distance from ``p`` to a dense sample of the surface, refined by local zooming."""
    dim = len(axes)
    pa = np.abs(p)
    best = math.inf
    for j in range(dim):
        others = [i for i in range(dim) if i != j]
        counts = [int(np.clip(math.ceil((axes[i] + axes[j]) / h), 24, 160)) for i in others]
        r = _grid(counts)
        d = np.linalg.norm(surface_points(r, j, axes, exps) - pa, axis=-1)
        best = min(best, float(d.min()))
        cand = r[np.argsort(d)[:3]]
        width = np.array([2.0 / (c - 1) for c in counts])
        lin = np.linspace(-1.0, 1.0, 9)
        for _ in range(7):
            offs = _grid([9] * (dim - 1)) * 2.0 - 1.0 if dim == 3 else lin[:, None]
            trial = np.clip(cand[:, None, :] + offs[None, :, :] * width, 0.0, 1.0)
            d = np.linalg.norm(surface_points(trial, j, axes, exps) - pa, axis=-1)
            k = np.argmin(d, axis=1)
            cand = trial[np.arange(len(cand)), k]
            best = min(best, float(d.min()))
            width = width / 3.0
    return best


def unit_normals(y: np.ndarray, axes: np.ndarray, exps: np.ndarray) -> np.ndarray:
    g = gradient_local(y, axes, exps)
    return g / np.linalg.norm(g, axis=-1, keepdims=True)


# -- Gamma and its gradient ------------------------------------------------------------------


@SETTINGS
@given(
    x=st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3),
    axes=st.lists(st.floats(0.1, 20.0), min_size=3, max_size=3),
    exps=st.lists(st.floats(0.5, 8.0), min_size=3, max_size=3),
)
def test_gamma_kernel_matches_numpy(x: list[float], axes: list[float], exps: list[float]) -> None:
    xa, aa, ea = np.array(x), np.array(axes), np.array(exps)
    grad = np.empty(3)
    g = gamma_grad_local(xa, aa, ea, grad)
    np.testing.assert_allclose(g, gamma_local(xa, aa, ea), rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(grad, gradient_local(xa, aa, ea), rtol=1e-11, atol=1e-300)


def test_gamma_signed_powers_on_both_sides() -> None:
    axes, exps = np.array([2.0, 1.0]), np.array([0.75, 1.3])
    x = np.array([-1.0, 0.5])
    grad = gradient_local(x, axes, exps)
    # d/dx |x/s|^(2e) = 2e sign(x) |x/s|^(2e-1) / s, odd in x
    assert grad[0] == pytest.approx(-2 * 0.75 * 0.5**0.5 / 2.0)
    assert grad[1] == pytest.approx(2 * 1.3 * 0.5**1.6 / 1.0)
    np.testing.assert_allclose(gradient_local(-x, axes, exps), -grad)
    assert gamma_local(x, axes, exps) == pytest.approx(0.5**1.5 + 0.5**2.6)


# -- true distance: exact cases --------------------------------------------------------------


@SETTINGS
@given(
    p=st.lists(st.floats(-1e6, 1e6), min_size=3, max_size=3),
    radius=st.floats(0.01, 100.0),
)
def test_sphere_distance_is_norm_minus_radius(p: list[float], radius: float) -> None:
    pa = np.array(p)
    d = surface_distance(pa, [radius] * 3, [1.0] * 3)
    assert float(d) == pytest.approx(np.linalg.norm(pa) - radius, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("name, axes, exps", SHAPES, ids=SHAPE_IDS)
def test_distance_on_principal_axes(name: str, axes: np.ndarray, exps: np.ndarray) -> None:
    for i in range(len(axes)):
        for beyond in (1e-9, 1e-3, 0.7, 13.0, 1e6):
            for sign in (-1.0, 1.0):
                x = np.zeros(len(axes))
                x[i] = sign * (axes[i] + beyond)
                d = float(surface_distance(x, axes, exps))
                assert d == pytest.approx(beyond, rel=1e-9, abs=1e-9), (i, beyond)


@pytest.mark.parametrize("name, axes, exps", SHAPES, ids=SHAPE_IDS)
def test_distance_along_normals_is_the_offset(name: str, axes: np.ndarray,
                                              exps: np.ndarray) -> None:
    """From y + t n(y) the closest point is y (convexity), for any t >= 0, however far."""
    rng = np.random.default_rng(1)
    y = sample_surface(axes, exps, 60, rng)
    keep = np.min(np.abs(y) / axes, axis=1) > 1e-6  # off the creases, where n is unique
    y = y[keep]
    t = np.exp(rng.uniform(math.log(1e-9), math.log(1e6), len(y)))
    d = surface_distance(y + t[:, None] * unit_normals(y, axes, exps), axes, exps)
    np.testing.assert_allclose(d, t, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(surface_distance(y, axes, exps), 0.0, atol=1e-9)


def test_distance_from_the_centre() -> None:
    # ellipsoids and boxes: the shortest semi-axis
    assert float(surface_distance(ORIGIN3, [20.0, 0.3, 0.3], [1, 1, 1])) == pytest.approx(-0.3)
    assert float(surface_distance(ORIGIN3, [1.0, 3.0, 0.4], [8, 8, 8])) == pytest.approx(-0.4)
    assert float(surface_distance(ORIGIN2, [5.0, 0.5], [1, 1])) == pytest.approx(-0.5)
    # the cone envelope rho^2/R^2 + |z|/H = 1 from its centre: min rho^2 + z^2 on it, at
    # z = R^2 / (2H) when that is below H: sqrt(R^2 - R^4 / (4 H^2))
    r, h = 2.0, 3.0
    expected = math.sqrt(r**2 - r**4 / (4 * h**2))
    assert float(surface_distance(ORIGIN3, [r, r, h], [1, 1, 0.5])) == pytest.approx(-expected)
    # a flat cone (R^2 / (2H) > H): the closest point is the apex
    assert float(surface_distance(ORIGIN3, [3.0, 3.0, 1.0], [1, 1, 0.5])) == pytest.approx(-1.0)


def test_distance_to_the_cone_crease_and_apex() -> None:
    axes, exps = np.array([2.0, 2.0, 3.0]), np.array([1.0, 1.0, 0.5])
    # beside the rim (z = 0, the crease) the closest point is the rim circle
    assert float(surface_distance([5.0, 0.0, 0.0], axes, exps)) == pytest.approx(3.0)
    assert float(surface_distance([0.0, -4.0, 0.0], axes, exps)) == pytest.approx(2.0)
    # beyond the apex along the axis
    assert float(surface_distance([0.0, 0.0, -7.0], axes, exps)) == pytest.approx(4.0)
    # in the rim's normal cone (between the two sides' normals) the distance is to the rim
    p = np.array([2.0, 0.0, 0.0]) + 1.5 * np.array([math.cos(0.2), 0.0, math.sin(0.2)])
    assert float(surface_distance(p, axes, exps)) == pytest.approx(1.5, rel=1e-12)


# -- true distance against brute force -------------------------------------------------------


@pytest.mark.parametrize("name, axes, exps", SHAPES, ids=SHAPE_IDS)
def test_distance_against_brute_force(name: str, axes: np.ndarray, exps: np.ndarray) -> None:
    rng = np.random.default_rng(zlib.crc32(name.encode()))  # hash() changes every run
    dim = len(axes)
    inside = rng.uniform(-1.0, 1.0, (4, dim)) * axes * 0.6
    near = rng.uniform(-1.3, 1.3, (3, dim)) * axes
    far = rng.normal(size=(2, dim)) * 3.0 * axes.max()
    pts = np.concatenate([inside, near, far, np.zeros((1, dim))])
    d = surface_distance(pts, axes, exps)
    for p, dp in zip(pts, d, strict=True):
        ref = brute_distance(p, axes, exps)
        inside_p = gamma_local(p, axes, exps) < 1.0
        assert (dp < 0.0) == inside_p
        assert abs(dp) <= ref + 1e-9  # never worse than a point of the surface
        assert abs(dp) == pytest.approx(ref, abs=1e-3), (name, p)


def test_distance_to_a_thin_cone_against_its_meridian() -> None:
    """Near the side of a 0.3 x 20 m cone, where the surface sampling is too coarse (it was off
    by up to 5 mm), against the exact meridian distance: the cone is a surface of revolution,
    rho(z) = R sqrt(1 - |z| / H), so the distance is a 1-D minimum over z."""
    r_cone, h_cone = 0.3, 20.0
    axes, exps = np.array([r_cone, r_cone, h_cone]), np.array([1.0, 1.0, 0.5])
    rng = np.random.default_rng(37)
    z = rng.uniform(-h_cone, h_cone, 40)
    rho_s = r_cone * np.sqrt(1.0 - np.abs(z) / h_cone)
    rho = np.abs(rho_s + rng.uniform(-0.02, 0.02, 40))
    phi = rng.uniform(-math.pi, math.pi, 40)
    pts = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
    zz = np.linspace(0.0, h_cone, 2_000_001)
    meridian = r_cone * np.sqrt(1.0 - zz / h_cone)
    d = surface_distance(pts, axes, exps)
    for p, dp, rp in zip(pts, d, rho, strict=True):
        ref = float(np.min(np.hypot(meridian - rp, zz - abs(p[2]))))
        assert abs(float(dp)) == pytest.approx(ref, abs=1e-6)
        assert (dp < 0.0) == (gamma_local(p, axes, exps) < 1.0)


def test_distance_with_many_local_minima_inside() -> None:
    # a flat rounded box: from near a corner the faces compete (three stationary branches)
    axes, exps = np.array([10.0, 10.0, 1.0]), np.array([8.0, 8.0, 8.0])
    for p in ([9.0, 9.5, 0.0], [9.5, 0.0, 0.5], [5.0, 5.0, 0.0], [9.2, 9.2, 0.3]):
        pa = np.array(p)
        assert -float(surface_distance(pa, axes, exps)) == pytest.approx(
            brute_distance(pa, axes, exps), abs=1e-3
        )


@pytest.mark.parametrize("name, axes, exps", SHAPES, ids=SHAPE_IDS)
def test_distance_with_rotations(name: str, axes: np.ndarray, exps: np.ndarray) -> None:
    from fluidnav.obstacles import Obstacle

    rng = np.random.default_rng(7)
    dim = len(axes)
    centre = rng.normal(size=dim) * 10.0
    orient = tuple(rng.uniform(-math.pi, math.pi, 3))
    ob = Obstacle(center=tuple(centre), semi_axes=tuple(axes), exponents=tuple(exps),
                  orientation=orient)
    local = np.concatenate([rng.uniform(-1.5, 1.5, (20, dim)) * axes,
                            sample_surface(axes, exps, 3, rng)])
    world = local @ ob.rotation.T + centre
    np.testing.assert_allclose(ob.distance(world), surface_distance(local, axes, exps),
                               rtol=1e-9, atol=1e-9)
    # and the distance of the rotated principal-axis point is exact
    x = np.zeros(dim)
    x[0] = axes[0] + 2.5
    assert float(ob.distance(ob.rotation @ x + centre)) == pytest.approx(2.5, abs=1e-9)


def test_distance_broadcasts_and_is_callable_from_numba() -> None:
    axes, exps = np.array([2.0, 1.0, 3.0]), np.array([1.0, 1.0, 4.0])
    pts = np.random.default_rng(3).normal(size=(4, 5, 3)) * 4.0
    d = surface_distance(pts, axes, exps)
    assert d.shape == (4, 5)

    @njit
    def nearest(points: np.ndarray, a: np.ndarray, e: np.ndarray) -> float:
        best = np.inf
        for i in range(points.shape[0]):
            best = min(best, distance_local_one(points[i], a, e))
        return best

    assert nearest(pts.reshape(-1, 3), axes, exps) == pytest.approx(d.min(), abs=0.0)


@pytest.mark.parametrize(
    "x, axes, exps, message",
    [
        ([1.0, 2.0], [1, 1, 1], [1, 1, 1], "points: last axis must have length 3, got shape (2,)"),
        ([1.0, math.nan, 0.0], [1, 1, 1], [1, 1, 1],
         "points: must be finite, got a NaN or an infinity"),
        ([1.0, 2.0], [1, -1], [1, 1], "semi_axes: must be finite and > 0, got [1.0, -1.0]"),
        ([1.0, 2.0], [1, 1], [0.4, 1], "exponents: must be in [0.5, 32], got [0.4, 1.0]"),
        ([1.0, 2.0], [1, 1], [1, 1, 1],
         "exponents: must have 2 components like semi_axes, got 3"),
        ([1.0, 2.0, 3.0, 4.0], [1, 1, 1, 1], [1, 1, 1, 1],
         "semi_axes: must have 2 or 3 components, got 4"),
    ],
)
def test_distance_rejects_bad_input(x: list[float], axes: list[float], exps: list[float],
                                    message: str) -> None:
    with pytest.raises(ObstacleError) as err:
        surface_distance(x, axes, exps)
    assert str(err.value) == message


# -- planning envelope -----------------------------------------------------------------------


def _offset_points(axes: np.ndarray, exps: np.ndarray, d: float,
                   rng: np.random.Generator) -> np.ndarray:
    """Boundary of the Minkowski sum (offset along unit normals, every normal of a crease),
    and random points at most ``d`` from the surface."""
    dim = len(axes)
    y = sample_surface(axes, exps, 400, rng)
    pts = [y + d * unit_normals(y, axes, exps)]
    for i in (int(c) for c in np.flatnonzero(exps == 0.5)):  # crease at x_i = 0: its normals
        yc = sample_surface(np.delete(axes, i), np.delete(exps, i), 200, rng)
        yc = np.insert(yc, i, 0.0, axis=1)
        g = gradient_local(yc, axes, exps)
        g[:, i] = rng.uniform(-1.0, 1.0, len(yc)) / axes[i]
        pts.append(yc + d * g / np.linalg.norm(g, axis=1, keepdims=True))
    # axis ends, exactly
    for i in range(dim):
        e_i = np.zeros(dim)
        e_i[i] = axes[i] + d
        pts.append(np.stack([e_i, -e_i]))
    # random points within d of a surface point (so within d of the surface)
    v = rng.normal(size=y.shape)
    v *= (d * rng.random((len(y), 1)) ** (1.0 / dim)) / np.linalg.norm(v, axis=1, keepdims=True)
    pts.append(y + v)
    return np.concatenate(pts)


@pytest.mark.parametrize("name, axes, exps", SHAPES, ids=SHAPE_IDS)
@pytest.mark.parametrize("d", [0.05, 1.0])
def test_grown_envelope_contains_the_grown_obstacle(name: str, axes: np.ndarray,
                                                    exps: np.ndarray, d: float) -> None:
    grown = grown_semi_axes(axes, exps, d)
    assert np.all(grown >= axes + d)
    pts = _offset_points(axes, exps, d, np.random.default_rng(11))
    assert np.max(gamma_local(pts, grown, exps)) <= 1.0 + 1e-9


def test_grown_sphere_and_circle_are_exact() -> None:
    np.testing.assert_array_equal(grown_semi_axes([2.0] * 3, [1.0] * 3, 0.5), [2.5] * 3)
    np.testing.assert_array_equal(grown_semi_axes([2.0] * 2, [1.0] * 2, 0.5), [2.5] * 2)
    np.testing.assert_array_equal(grown_semi_axes([2.0, 1.0], [4.0, 4.0], 0.0), [2.0, 1.0])


def test_adding_the_distance_is_not_enough_for_elongated_shapes() -> None:
    axes, exps, d = np.array([20.0, 0.3, 0.3]), np.ones(3), 1.0
    pts = _offset_points(axes, exps, d, np.random.default_rng(5))
    assert np.max(gamma_local(pts, axes + d, exps)) > 1.1
    grown = grown_semi_axes(axes, exps, d)
    # the least uniform margin: about 1.126 m beyond s + d (pinned; 2-D gives the same)
    assert grown - (axes + d) == pytest.approx([1.1257] * 3, abs=2e-3)
    assert grown_semi_axes(axes[:2], exps[:2], d) - (axes[:2] + d) == pytest.approx(
        [1.1257] * 2, abs=2e-3)


def test_grow_rejects_bad_distance() -> None:
    with pytest.raises(ObstacleError, match="grow distance: must be finite and >= 0, got -1"):
        grown_semi_axes([1, 1, 1], [1, 1, 1], -1)
    with pytest.raises(ObstacleError, match="grow distance: must be finite and >= 0, got nan"):
        grown_semi_axes([1, 1, 1], [1, 1, 1], math.nan)


# -- bounding radius -------------------------------------------------------------------------


def _brute_radius(axes: np.ndarray, exps: np.ndarray) -> float:
    best = 0.0
    for j in range(len(axes)):
        r = _grid([300] * (len(axes) - 1))
        best = max(best, float(np.linalg.norm(surface_points(r, j, axes, exps), axis=1).max()))
    return best


@pytest.mark.parametrize("name, axes, exps", SHAPES, ids=SHAPE_IDS)
def test_bounding_radius_against_brute_force(name: str, axes: np.ndarray,
                                             exps: np.ndarray) -> None:
    r = bounding_radius(axes, exps)
    ref = _brute_radius(axes, exps)
    assert ref * (1.0 - 1e-12) <= r <= ref * (1.0 + 1e-3)
    assert r >= np.max(axes)


@pytest.mark.parametrize(
    "axes, exps",
    [([1.0, 2.0, 3.0], [32.0, 1.0, 0.5]), ([2.0, 1.9, 1.0], [0.5, 1.2, 0.7]),
     ([1.0, 1.0, 1.0], [2.0, 3.0, 4.0]), ([0.3, 0.3, 20.0], [1.0, 1.0, 32.0]),
     # an exponent just above 1 next to two others above 1: NaN before (an overflow), which
     # made the world's sensor cull every obstacle of a random clutter scene
     ([4.9946, 3.3947, 4.2778], [1.0014565, 1.6639, 2.0564]),
     ([3.0, 2.0, 1.0], [1.0 + 1e-9, 1.5, 4.0])],
)
def test_bounding_radius_mixed_exponents(axes: list[float], exps: list[float]) -> None:
    a, e = np.array(axes), np.array(exps)
    r = bounding_radius(a, e)
    ref = _brute_radius(a, e)
    assert ref * (1.0 - 1e-12) <= r <= ref * (1.0 + 1e-3)


def test_bounding_radius_closed_forms() -> None:
    assert bounding_radius([3.0, 1.0, 2.0], [1.0, 1.0, 1.0]) == 3.0
    assert bounding_radius([3.0, 1.0, 2.0], [0.5, 1.0, 0.7]) == 3.0  # every e <= 1
    # one e > 1: the Hoelder norm ||s||_q, q = 2e/(e-1); a cube with e = 2: sqrt(3)^(1/2)
    assert bounding_radius([1.0, 1.0, 1.0], [2.0, 2.0, 2.0]) == pytest.approx(3**0.25)
    # the cylinder envelope reaches past its semi-axes near the rim
    c = cylinder(ORIGIN3, 1.0, 3.0)
    assert c.bounding_radius > max(c.semi_axes)


def test_rotation_matrix_is_a_rotation() -> None:
    r = rotation_matrix(0.3, -0.7, 1.9)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_grown_semi_axes_remembers_a_growth_and_hands_out_copies() -> None:
    # a scenario's checks and its world grow each obstacle by the same distance: the second
    # asks the first's answer, and changing an answer changes nothing remembered
    from fluidnav.geometry import growth

    axes, exps = np.array([2.6, 2.07, 2.89]), np.array([1.0, 1.0, 1.0])
    first = growth.grown_semi_axes(axes, exps, 1.5)
    assert (axes.tobytes(), exps.tobytes(), 1.5) in growth._GROWN
    first[0] = -1.0
    again = growth.grown_semi_axes(axes, exps, 1.5)
    assert again[0] > 2.6 + 1.5 and again is not first
    growth._GROWN.clear()
    assert growth.grown_semi_axes(axes, exps, 1.5).tolist() == again.tolist()
