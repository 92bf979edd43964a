"""Clearance to the SOLID each obstacle names, held against an oracle of this file's own.

Nothing here uses fluidnav's geometry to compute the expected values: the rotations, the
closed forms (sphere, box, rectangle, cylinder, cone), the root solve for ellipsoids and
ellipses, and the dense sampling of superquadric surfaces are written below from the shapes'
definitions. fluidnav is asked only through its public face (``Obstacle.solid_distance`` and
the world's clearance) for rotated obstacles at sampled points, inside and outside, many of
them near the surface; the two agree within 1 mm.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize

from fluidnav.errors import ObstacleError
from fluidnav.geometry.solids import solid_distance, solid_row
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
from fluidnav.sim.world import World

TOL_M = 1e-3

# -- the oracle: rotations and distances in the obstacle frame, from the definitions -----------


def _rot3(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Obstacle frame to world, z-y-x: world = Rz(yaw) Ry(pitch) Rx(roll) body (SNAME)."""
    cy, sy, cp, sp, cr, sr = (math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch),
                              math.cos(roll), math.sin(roll))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def _rot(orientation: tuple[float, float, float], dim: int) -> np.ndarray:
    if dim == 3:
        return _rot3(*orientation)
    c, s = math.cos(orientation[0]), math.sin(orientation[0])
    return np.array([[c, -s], [s, c]])


def _box(x: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Signed distance to the box |x_i| <= h_i: outside the distance to the clamped point,
    inside the distance to the nearest face."""
    clamped = np.clip(x, -h, h)
    outside = np.linalg.norm(x - clamped, axis=-1)
    inside = np.min(h - np.abs(x), axis=-1)
    return np.where(outside > 0, outside, -inside)


def _cylinder(x: np.ndarray, radius: float, height: float) -> np.ndarray:
    """A cylinder is a box in the meridian half-plane (rho, z)."""
    rz = np.stack([np.hypot(x[..., 0], x[..., 1]), x[..., 2]], axis=-1)
    return _box(rz, np.array([radius, height / 2.0]))


def _cone(x: np.ndarray, radius: float, height: float) -> np.ndarray:
    """Base disc at z = 0, apex at z = -height. Outside: the nearest of the projections on the
    base disc and on the slant segment rim-apex (meridian plane); inside: the nearer of the
    base plane and the slant's supporting line."""
    rho = np.hypot(x[..., 0], x[..., 1])
    z = x[..., 2]
    base = np.hypot(np.maximum(rho - radius, 0.0), z)  # to the disc z = 0, rho <= R
    length = math.hypot(radius, height)
    ux, uz = -radius / length, -height / length  # unit vector rim -> apex
    s = np.clip((rho - radius) * ux + z * uz, 0.0, length)
    slant = np.hypot(rho - radius - s * ux, z - s * uz)
    # inward normal of the slant line in (rho, z): perpendicular to (ux, uz), towards the axis
    nx, nz = uz, -ux
    if nx * (0.0 - radius) + nz * (-height / 2.0) < 0:
        nx, nz = -nx, -nz
    inward = (rho - radius) * nx + z * nz  # > 0 on the axis side of the slant line
    inside = (z <= 0.0) & (z >= -height) & (inward >= 0.0)
    return np.where(inside, -np.minimum(-z, inward), np.minimum(base, slant))


def _ellipsoid(x: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """Root solve (Eberly): the nearest point is y_i = a_i^2 x_i / (a_i^2 + t) with t the root
    of sum (a_i x_i / (a_i^2 + t))^2 = 1 in (-a_min^2, inf), for points inside and outside
    (for points off every principal plane, which random points are)."""
    out = np.empty(x.shape[:-1])
    flat, res = x.reshape(-1, x.shape[-1]), out.reshape(-1)
    a2 = axes**2
    for i, p in enumerate(flat):
        def f(t: float, p: np.ndarray = p) -> float:
            return float(np.sum((axes * p / (a2 + t)) ** 2) - 1.0)

        lo = -float(a2.min()) * (1.0 - 1e-15)
        hi = float(np.linalg.norm(p) * axes.max()) + 1.0
        t = brentq(f, lo, hi, xtol=1e-14, rtol=1e-15, maxiter=500)
        y = a2 * p / (a2 + t)
        res[i] = math.copysign(float(np.linalg.norm(p - y)), t)
    return out


def _superquadric_surface(axes: np.ndarray, exps: np.ndarray, u: np.ndarray,
                          v: np.ndarray) -> np.ndarray:
    """Points of sum |x_i / a_i|^(2 e_i) = 1 from angles (u, v) (3-D) or u (2-D)."""
    def spow(c: np.ndarray, e: float) -> np.ndarray:
        return np.sign(c) * np.abs(c) ** (1.0 / e)

    if axes.shape[0] == 2:
        return np.stack([axes[0] * spow(np.cos(u), exps[0]), axes[1] * spow(np.sin(u), exps[1])],
                        axis=-1)
    return np.stack([axes[0] * spow(np.cos(v) * np.cos(u), exps[0]),
                     axes[1] * spow(np.cos(v) * np.sin(u), exps[1]),
                     axes[2] * spow(np.sin(v), exps[2])], axis=-1)


def _superquadric(x: np.ndarray, axes: np.ndarray, exps: np.ndarray) -> np.ndarray:
    """Dense sampling of the surface, then the best samples refined by a bounded local
    minimisation over the surface angles; the sign from sum |x_i / a_i|^(2 e_i) < 1."""
    dim = axes.shape[0]
    if dim == 2:
        grid = (np.linspace(-math.pi, math.pi, 2001), None)
    else:
        uu, vv = np.meshgrid(np.linspace(-math.pi, math.pi, 241),
                             np.linspace(-math.pi / 2, math.pi / 2, 121))
        grid = (uu.ravel(), vv.ravel())
    surf = _superquadric_surface(axes, exps, grid[0], grid[1] if dim == 3 else None)
    out = np.empty(x.shape[:-1])
    flat, res = x.reshape(-1, dim), out.reshape(-1)
    bounds = [(-math.pi, math.pi)] + ([(-math.pi / 2, math.pi / 2)] if dim == 3 else [])
    for i, p in enumerate(flat):
        d = np.linalg.norm(surf - p, axis=1)
        best = float(d.min())
        for j in np.argsort(d)[:3]:
            start = [grid[0][j]] + ([grid[1][j]] if dim == 3 else [])

            def dist(a: np.ndarray, p: np.ndarray = p) -> float:
                y = _superquadric_surface(axes, exps, np.array(a[0]),
                                          np.array(a[1]) if dim == 3 else None)
                return float(np.linalg.norm(y - p))

            r = minimize(dist, start, method="L-BFGS-B", bounds=bounds,
                         options={"ftol": 1e-15, "gtol": 1e-12})
            best = min(best, float(r.fun))
        inside = float(np.sum(np.abs(p / axes) ** (2.0 * exps))) < 1.0
        res[i] = -best if inside else best
    return out


def oracle(shape: str, params: dict[str, object], local: np.ndarray) -> np.ndarray:
    """The expected signed distance from obstacle-frame points to the named solid."""
    if shape in ("sphere", "circle"):
        return np.linalg.norm(local, axis=-1) - float(params["radius"])  # type: ignore[arg-type]
    if shape in ("cuboid", "rectangle"):
        return _box(local, np.asarray(params["half_extents"], dtype=float))
    if shape == "cylinder":
        return _cylinder(local, float(params["radius"]), float(params["height"]))  # type: ignore
    if shape == "cone":
        return _cone(local, float(params["radius"]), float(params["height"]))  # type: ignore
    if shape in ("ellipsoid", "ellipse"):
        return _ellipsoid(local, np.asarray(params["semi_axes"], dtype=float))
    return _superquadric(local, np.asarray(params["semi_axes"], dtype=float),
                         np.asarray(params["exponents"], dtype=float))


# -- the cases: every named shape, rotated, at random places --------------------------------

CASES = [
    ("sphere", {"radius": 2.5}),
    ("ellipsoid", {"semi_axes": (4.0, 1.5, 0.8)}),
    ("ellipsoid", {"semi_axes": (12.0, 0.4, 0.4)}),
    ("cylinder", {"radius": 1.5, "height": 6.0}),
    ("cylinder", {"radius": 4.0, "height": 0.6}),
    ("cone", {"radius": 3.0, "height": 4.0}),
    ("cone", {"radius": 0.8, "height": 10.0}),
    ("cuboid", {"half_extents": (3.0, 1.0, 0.4)}),
    ("cuboid", {"half_extents": (0.2, 5.0, 5.0), "exponent": 8.0}),
    ("superquadric", {"semi_axes": (2.0, 1.0, 1.5), "exponents": (0.7, 1.5, 3.0)}),
    ("circle", {"radius": 1.5}),
    ("ellipse", {"semi_axes": (5.0, 0.5)}),
    ("rectangle", {"half_extents": (2.0, 0.7)}),
    ("superellipse", {"semi_axes": (2.0, 1.0), "exponents": (0.6, 2.5)}),
]


def _make(shape: str, params: dict[str, object], center: tuple[float, ...],
          orientation: tuple[float, float, float], ident: str = "") -> object:
    kw = {"orientation": orientation, "id": ident}
    p = params
    if shape == "sphere":
        return sphere(center, p["radius"], **kw)
    if shape == "circle":
        return circle(center, p["radius"], **kw)
    if shape == "ellipsoid":
        return ellipsoid(center, p["semi_axes"], **kw)
    if shape == "ellipse":
        return ellipse(center, p["semi_axes"], **kw)
    if shape == "cylinder":
        return cylinder(center, p["radius"], p["height"], **kw)
    if shape == "cone":
        return cone(center, p["radius"], p["height"], **kw)
    if shape == "cuboid":
        return cuboid(center, p["half_extents"], exponent=p.get("exponent", 4.0), **kw)
    if shape == "rectangle":
        return rectangle(center, p["half_extents"], **kw)
    if shape == "superquadric":
        return superquadric(center, p["semi_axes"], p["exponents"], **kw)
    return superellipse(center, p["semi_axes"], p["exponents"], **kw)


def _extent(shape: str, params: dict[str, object]) -> tuple[np.ndarray, np.ndarray]:
    """The middle and half-sizes of the box round the solid, in the obstacle frame."""
    p = params
    if shape in ("sphere", "circle"):
        dim = 3 if shape == "sphere" else 2
        return np.zeros(dim), np.full(dim, float(p["radius"]))  # type: ignore[arg-type]
    if shape in ("cylinder", "cone"):
        r, h = float(p["radius"]), float(p["height"])  # type: ignore[arg-type]
        return np.array([0.0, 0.0, -h / 2 if shape == "cone" else 0.0]), np.array([r, r, h / 2])
    half = np.asarray(p.get("semi_axes", p.get("half_extents")), dtype=float)
    return np.zeros(half.shape[0]), half


def _points(rng: np.random.Generator, shape: str, params: dict[str, object],
            n: int) -> np.ndarray:
    """Obstacle-frame points: spread over the box round the solid grown by 60 % and 1 m, and
    as many within 10 % of its size of its faces."""
    mid, half = _extent(shape, params)
    dim = half.shape[0]
    far = mid + (1.6 * half + 1.0) * rng.uniform(-1.0, 1.0, (n, dim))
    face = rng.choice([-1.0, 1.0], (n, dim)) * half * rng.uniform(0.9, 1.1, (n, dim))
    near = mid + np.where(rng.random((n, dim)) < 0.5, face,
                          half * rng.uniform(-1.0, 1.0, (n, dim)))
    return np.concatenate([far, near])


@pytest.mark.parametrize("index", range(len(CASES)), ids=[f"{s}-{i}" for i, (s, _) in
                                                          enumerate(CASES)])
def test_solid_distance_equals_the_oracle_for_rotated_obstacles(index: int) -> None:
    shape, params = CASES[index]
    rng = np.random.default_rng(1000 + index)
    dim = 2 if shape in ("circle", "ellipse", "rectangle", "superellipse") else 3
    n = 15 if shape.startswith("super") else 150
    for _ in range(2):
        center = tuple(rng.uniform(-50.0, 50.0, dim))
        orientation = tuple(rng.uniform(-math.pi, math.pi, 3)) if dim == 3 else (
            float(rng.uniform(-math.pi, math.pi)), 0.0, 0.0)
        obstacle = _make(shape, params, center, orientation)
        local = _points(rng, shape, params, n)
        world = np.asarray(center) + local @ _rot(orientation, dim).T
        got = obstacle.solid_distance(world)  # type: ignore[attr-defined]
        want = oracle(shape, params, local)
        assert np.max(np.abs(got - want)) < TOL_M, (shape, float(np.max(np.abs(got - want))))
        assert np.any(want < 0) and np.any(want > 0)  # both sides were sampled


def test_points_near_the_surface_of_a_cone_lying_on_its_side() -> None:
    """Within 5 cm of the solid, on both sides; and the mirrored envelope below its base."""
    params = {"radius": 3.0, "height": 6.0}
    rng = np.random.default_rng(5)
    orientation = (0.3, math.pi / 2, 0.0)  # the axis horizontal
    obstacle = _make("cone", params, (10.0, 0.0, 20.0), orientation)
    local = _points(rng, "cone", params, 3000)
    want = oracle("cone", params, local)
    keep = np.abs(want) < 0.05
    assert keep.sum() > 20
    world = np.asarray((10.0, 0.0, 20.0)) + local[keep] @ _rot(orientation, 3).T
    assert np.max(np.abs(obstacle.solid_distance(world) - want[keep])) < TOL_M
    below = np.asarray((10.0, 0.0, 20.0)) + np.array([0.0, 0.0, 4.0]) @ _rot(orientation, 3).T
    assert obstacle.distance(below) < 0  # the envelope is mirrored below the base
    assert abs(float(obstacle.solid_distance(below)) - 4.0) < 1e-12


@pytest.mark.parametrize("dim", [3, 2])
def test_the_world_clearance_is_the_oracle_to_the_nearest_solid_minus_the_radius(
        dim: int) -> None:
    rng = np.random.default_rng(dim)
    cases = [c for c in CASES if (c[0] in ("circle", "ellipse", "rectangle")) == (dim == 2)
             and not c[0].startswith("super")]
    placed = []
    for k, (shape, params) in enumerate(cases):
        center = tuple(rng.uniform(-25.0, 25.0, dim))
        orientation = tuple(rng.uniform(-math.pi, math.pi, 3)) if dim == 3 else (
            float(rng.uniform(-math.pi, math.pi)), 0.0, 0.0)
        placed.append((shape, params, np.asarray(center), orientation,
                       _make(shape, params, center, orientation, f"o{k}")))
    radius = 0.5
    world = World([p[4] for p in placed], dim, grow_m=1.5)
    points = rng.uniform(-30.0, 30.0, (300, dim))
    want = np.full(len(points), np.inf)
    for shape, params, center, orientation, _ in placed:
        local = (points - center) @ _rot(orientation, dim)
        want = np.minimum(want, oracle(shape, params, local))
    got = np.array([world.clearance(p, 0.0, radius)[0] for p in points])
    assert np.max(np.abs(got - (want - radius))) < TOL_M


def test_solid_rows_are_checked() -> None:
    with pytest.raises(ObstacleError, match="height_m"):
        solid_row("cone", (("radius_m", 1.0),), 3)
    with pytest.raises(ObstacleError, match="no 2-D solid named 'cylinder'"):
        solid_row("cylinder", (("radius_m", 1.0), ("height_m", 2.0)), 2)
    with pytest.raises(ObstacleError, match="packed solid"):
        solid_distance([0.0, 0.0, 0.0], [7.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
