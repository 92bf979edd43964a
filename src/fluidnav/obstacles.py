"""Obstacles: superquadric envelopes with motion (SPEC 1), and stacked arrays for the kernels.

An :class:`Obstacle` is a frozen value. The named constructors (:func:`sphere`,
:func:`cylinder`, :func:`cone`, :func:`cuboid`, ...) build the envelope that contains the solid
they name. :class:`ObstacleSet` stacks the obstacles that exist at one instant into one array
``data`` of shape ``(K, NCOL)`` that the numba kernels read.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from . import geometry
from ._inputs import Vec
from ._inputs import points as _points
from ._inputs import positive as _positive
from ._inputs import shape_center as _center
from ._inputs import vector as _vec
from .errors import ObstacleError
from .geometry import FloatArray
from .geometry.superquadric import _apow

__all__ = [
    "Obstacle", "ObstacleSet", "NCOL", "gamma_row", "sphere", "ellipsoid", "cylinder", "cone",
    "cuboid", "superquadric", "circle", "ellipse", "rectangle", "superellipse", "SHAPES_3D",
    "SHAPES_2D",
]

# Column layout of ObstacleSet.data (the same for 2-D and 3-D; unused slots are zero):
# centre 0:3, semi-axes 3:6, exponents 6:9, rotation (row-major D x D) 9:18, velocity 18:21.
C_CENTER, C_AXES, C_EXPS, C_ROT, C_VEL = 0, 3, 6, 9, 18


@njit(cache=True, nogil=True, inline="always")
def gamma_row(
    p: FloatArray, obs: FloatArray, k: int, t: float, d: int
) -> float:  # pragma: no cover - compiled
    """Gamma of packed row ``k`` of ``obs`` at ``p`` (its first ``d`` components), the centre
    moved by the row's velocity for ``t`` s (compiled; no slices, no allocation)."""
    g = 0.0
    for i in range(d):
        acc = 0.0
        for q in range(d):
            acc += (p[q] - obs[k, C_CENTER + q] - obs[k, C_VEL + q] * t) * obs[k, C_ROT + q * d + i]
        g += _apow(acc / obs[k, C_AXES + i], 2.0 * obs[k, C_EXPS + i])
    return g
NCOL = 21



@dataclass(frozen=True, slots=True, kw_only=True)
class Obstacle:
    """A superquadric envelope, its motion and its appearance time.

    Parameters
    ----------
    center : sequence of float, length 3 (or 2)
        Centre of the envelope at ``t = 0`` (or the first trajectory point), metres, NED.
    semi_axes : sequence of float
        Semi-axes ``s > 0`` in the obstacle frame, metres.
    exponents : sequence of float
        Exponents ``e >= 0.5`` (``Gamma = sum |X_i/s_i|^(2 e_i)``).
    orientation : (yaw, pitch, roll), radians
        Rotation from the obstacle frame to the world frame (z-y-x). In 2-D only yaw is used.
    velocity : sequence of float, optional
        Constant velocity, m/s. Ignored when ``trajectory`` is given.
    trajectory : sequence of rows ``(t_s, x, y[, z])``, optional
        Piecewise-linear path of the centre; held at its ends.
    appear_at : float, optional
        Time (s) before which the obstacle does not exist (a sudden obstacle).
    shape : str
        The name of the solid (``sphere``, ``cylinder``, ...), for drawing and reports.
    solid : tuple of (name, value) pairs
        The user's parameters of the solid (radius, height, ...).
    id : str
        A name for messages, plots and metrics.
    known : bool
        Charted (``known: true``): static, given to the planner from the start by any sensor.

    Examples
    --------
    >>> rock = sphere((50.0, 0.0, 10.0), 8.0, id="rock")
    >>> float(rock.gamma((58.0, 0.0, 10.0)))
    1.0
    """

    center: Vec
    semi_axes: Vec
    exponents: Vec = ()
    orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    velocity: Vec = ()
    trajectory: tuple[Vec, ...] | None = None
    appear_at: float | None = None
    shape: str = "superquadric"
    solid: tuple[tuple[str, Any], ...] = ()
    id: str = ""
    known: bool = False
    _rot: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        where = f"obstacle {self.id!r}" if self.id else "obstacle"
        center = _vec(f"{where}.center", self.center)
        dim = len(center)
        if dim not in (2, 3):
            raise ObstacleError(f"{where}.center: must have 2 or 3 components, got {dim}")
        axes = _vec(f"{where}.semi_axes", self.semi_axes, dim)
        if min(axes) <= 0.0:
            raise ObstacleError(f"{where}.semi_axes: must be > 0, got {list(axes)}")
        exps = _vec(f"{where}.exponents", self.exponents or (1.0,) * dim, dim)
        if min(exps) < 0.5:
            raise ObstacleError(f"{where}.exponents: must be >= 0.5, got {list(exps)}")
        if max(exps) > 32.0:
            raise ObstacleError(f"{where}.exponents: must be <= 32, got {list(exps)}")
        orient = _vec(f"{where}.orientation", self.orientation, 3)
        vel = _vec(f"{where}.velocity", (0.0,) * dim if len(self.velocity) == 0 else
                   self.velocity, dim)
        traj: tuple[Vec, ...] | None = None
        if self.trajectory is not None:
            rows = [
                _vec(f"{where}.trajectory[{i}]", r, dim + 1)
                for i, r in enumerate(self.trajectory)
            ]
            if len(rows) < 2:
                raise ObstacleError(f"{where}.trajectory: needs at least 2 points, got {len(rows)}")
            times = [r[0] for r in rows]
            if any(b <= a for a, b in zip(times, times[1:], strict=False)):
                raise ObstacleError(f"{where}.trajectory: times must increase, got {times}")
            traj = tuple(rows)
            center = rows[0][1:]
        if self.appear_at is not None and not (
            math.isfinite(self.appear_at) and self.appear_at >= 0.0
        ):
            raise ObstacleError(f"{where}.appear_at: must be finite and >= 0, got {self.appear_at}")
        if self.known and (traj is not None or any(vel) or self.appear_at is not None):
            raise ObstacleError(f"{where}.known: only a static obstacle that exists from the "
                                "start can be charted (no velocity, trajectory or appear_at)")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "semi_axes", axes)
        object.__setattr__(self, "exponents", exps)
        object.__setattr__(self, "orientation", orient)
        object.__setattr__(self, "velocity", vel)
        object.__setattr__(self, "trajectory", traj)
        if dim == 3:
            rot = geometry.rotation_matrix(*orient)
        else:
            rot = geometry.rotation_matrix_2d(orient[0])
        rot.setflags(write=False)
        object.__setattr__(self, "_rot", rot)

    # -- derived values -------------------------------------------------------------------
    @property
    def dim(self) -> int:
        """2 or 3."""
        return len(self.center)

    @property
    def rotation(self) -> FloatArray:
        """Rotation matrix from the obstacle frame to the world frame, (D, D)."""
        return self._rot

    @property
    def is_moving(self) -> bool:
        """Whether the obstacle ever moves."""
        return self.trajectory is not None or any(v != 0.0 for v in self.velocity)

    @property
    def bounding_radius(self) -> float:
        """Radius of a sphere about the centre that contains the envelope (tight)."""
        return geometry.bounding_radius(np.array(self.semi_axes), np.array(self.exponents))

    # -- motion ---------------------------------------------------------------------------
    def exists_at(self, t: float) -> bool:
        """False before ``appear_at``."""
        return self.appear_at is None or t >= self.appear_at

    def position_at(self, t: float) -> FloatArray:
        """Centre at time ``t`` (s), (D,)."""
        if self.trajectory is None:
            return np.asarray(self.center) + np.asarray(self.velocity) * t
        tr = np.asarray(self.trajectory)
        return np.array([np.interp(t, tr[:, 0], tr[:, 1 + i]) for i in range(self.dim)])

    def velocity_at(self, t: float) -> FloatArray:
        """Velocity at time ``t`` (s), (D,); zero outside a trajectory's time span."""
        if self.trajectory is None:
            return np.asarray(self.velocity, dtype=np.float64)
        tr = np.asarray(self.trajectory)
        times = tr[:, 0]
        if t < times[0] or t >= times[-1]:
            return np.zeros(self.dim)
        j = int(np.searchsorted(times, t, side="right")) - 1
        return (tr[j + 1, 1:] - tr[j, 1:]) / (times[j + 1] - times[j])

    def at(self, t: float) -> Obstacle:
        """This obstacle moved to time ``t``, as a constant-velocity obstacle."""
        return replace(self, center=tuple(self.position_at(t)),
                       velocity=tuple(self.velocity_at(t)), trajectory=None)

    def grown(self, distance: float) -> Obstacle:
        """The planning envelope: contains every point within ``distance`` of this envelope."""
        if not (math.isfinite(distance) and distance >= 0.0):
            raise ObstacleError(f"grow distance: must be finite and >= 0, got {distance}")
        if distance == 0.0:
            return self
        axes = geometry.grown_semi_axes(np.array(self.semi_axes), np.array(self.exponents),
                                        distance)
        return replace(self, semi_axes=tuple(float(a) for a in axes))

    # -- geometry -------------------------------------------------------------------------
    def to_local(self, points: ArrayLike, t: float = 0.0) -> FloatArray:
        """World points (..., D) into the obstacle frame at time ``t``."""
        p = _points(points, self.dim)
        return (p - self.position_at(t)) @ self._rot

    def gamma(self, points: ArrayLike, t: float = 0.0) -> FloatArray:
        """Gamma at world points (..., D) -> (...)."""
        return geometry.gamma_local(self.to_local(points, t), np.array(self.semi_axes),
                                    np.array(self.exponents))

    def normal(self, points: ArrayLike, t: float = 0.0) -> FloatArray:
        """World-frame gradient of Gamma (outward, not normalised), (..., D)."""
        g = geometry.gradient_local(self.to_local(points, t), np.array(self.semi_axes),
                                    np.array(self.exponents))
        return g @ self._rot.T

    def distance(self, points: ArrayLike, t: float = 0.0) -> FloatArray:
        """Signed Euclidean distance from points (..., D) to the surface (negative inside).

        The true distance (see :func:`fluidnav.geometry.surface_distance`), not a function of
        Gamma; the obstacle's position and orientation at time ``t`` are applied first.

        Examples
        --------
        >>> bar = ellipsoid((0.0, 0.0, 0.0), (20.0, 0.3, 0.3), orientation=(math.pi / 2, 0, 0))
        >>> round(float(bar.distance((0.0, 25.0, 0.0))), 9)
        5.0
        """
        return geometry.surface_distance(self.to_local(points, t), np.array(self.semi_axes),
                                         np.array(self.exponents))


# -- named shapes ---------------------------------------------------------------------------


# what a shape of the other dimension is written as, for the message of a mixed set
_OTHER_DIM = {
    "sphere": "fn.circle", "cylinder": "fn.circle", "cone": "fn.circle",
    "ellipsoid": "fn.ellipse", "cuboid": "fn.rectangle", "superquadric": "fn.superellipse",
    "circle": "fn.sphere or fn.cylinder", "ellipse": "fn.ellipsoid", "rectangle": "fn.cuboid",
    "superellipse": "fn.superquadric",
}


def sphere(center: ArrayLike, radius: float, **kw: Any) -> Obstacle:
    """Sphere of ``radius`` (m): ``s = (R, R, R)``, ``e = (1, 1, 1)``.

    Examples
    --------
    >>> sphere((0.0, 0.0, 5.0), 2.0).semi_axes
    (2.0, 2.0, 2.0)
    """
    r = _positive("radius_m", radius)
    return Obstacle(
        center=_center("sphere", center, 3), semi_axes=(r, r, r), exponents=(1.0, 1.0, 1.0),
        shape="sphere", solid=(("radius_m", r),), **kw,
    )


def ellipsoid(center: ArrayLike, semi_axes: Sequence[float], **kw: Any) -> Obstacle:
    """Ellipsoid with the given semi-axes (m), ``e = (1, 1, 1)``.

    Examples
    --------
    >>> float(ellipsoid((0.0, 0.0, 0.0), (4.0, 2.0, 1.0)).gamma((4.0, 0.0, 0.0)))
    1.0
    """
    return Obstacle(
        center=_center("ellipsoid", center, 3), semi_axes=tuple(semi_axes),
        exponents=(1.0, 1.0, 1.0), shape="ellipsoid", solid=(("semi_axes_m", tuple(semi_axes)),),
        **kw,
    )


def _cylinder_scale(r: float) -> float:
    """Least ``k >= 1`` with ``1/k^2 + 1/k^(2r) = 1``: the rim circles lie on the envelope."""
    lo, hi = 1.0, 2.0  # f(k) = 1/k^2 + 1/k^(2r) - 1 falls from 1 at k = 1 and is < 0 at 2
    for _ in range(200):  # bisection to the last bit (scipy.optimize costs 0.3 s to import)
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if mid**-2.0 + mid ** (-2.0 * r) - 1.0 > 0.0:
            lo = mid
        else:
            hi = mid
    return hi


def cylinder(
    center: ArrayLike, radius: float, height: float, *, exponent: float = 4.0, **kw: Any
) -> Obstacle:
    """Cylinder of ``radius`` and ``height`` (m) along the obstacle's z axis, centred.

    Envelope ``e = (1, 1, r)`` with ``r = exponent > 1`` and ``s = k (R, R, H/2)``, where ``k``
    is the least scale that puts the rim circles inside.

    Examples
    --------
    >>> pile = cylinder((0.0, 0.0, 0.0), 1.0, 4.0)
    >>> round(float(pile.gamma((1.0, 0.0, 2.0))), 12)  # a rim point lies on the envelope
    1.0
    """
    rad = _positive("radius_m", radius)
    h = _positive("height_m", height)
    if not exponent > 1.0:
        raise ObstacleError(f"exponent: must be > 1 for a cylinder, got {exponent}")
    k = _cylinder_scale(exponent)
    return Obstacle(
        center=_center("cylinder", center, 3), semi_axes=(k * rad, k * rad, k * h / 2.0),
        exponents=(1.0, 1.0, float(exponent)), shape="cylinder",
        solid=(("radius_m", rad), ("height_m", h)), **kw,
    )


def cone(center: ArrayLike, radius: float, height: float, **kw: Any) -> Obstacle:
    """Cone with base ``radius`` and ``height`` (m); ``center`` is the centre of the base.

    The apex lies along the obstacle's -z axis (up in NED for an unrotated cone). The envelope
    ``rho^2/R^2 + |z|/H <= 1`` (``e = (1, 1, 0.5)``, ``s = (R, R, H)``) contains it.

    Examples
    --------
    >>> seamount = cone((0.0, 0.0, 50.0), 10.0, 20.0)
    >>> float(seamount.gamma((0.0, 0.0, 30.0)))  # the apex, 20 m above the base
    1.0
    """
    rad = _positive("radius_m", radius)
    h = _positive("height_m", height)
    return Obstacle(
        center=_center("cone", center, 3), semi_axes=(rad, rad, h), exponents=(1.0, 1.0, 0.5),
        shape="cone", solid=(("radius_m", rad), ("height_m", h)), **kw,
    )


def cuboid(
    center: ArrayLike, half_extents: Sequence[float], *, exponent: float = 4.0, **kw: Any
) -> Obstacle:
    """Box with ``half_extents`` (m); ``e = exponent > 1``, axes scaled by ``3^(1/(2e))``.

    Examples
    --------
    >>> box = cuboid((0.0, 0.0, 0.0), (2.0, 1.0, 0.5))
    >>> round(float(box.gamma((2.0, 1.0, 0.5))), 12)  # a corner lies on the envelope
    1.0
    """
    he = _vec("half_extents_m", half_extents, 3)
    if min(he) <= 0.0:
        raise ObstacleError(f"half_extents_m: must be > 0, got {list(he)}")
    if not exponent > 1.0:
        raise ObstacleError(f"exponent: must be > 1 for a cuboid, got {exponent}")
    k = 3.0 ** (1.0 / (2.0 * exponent))
    return Obstacle(
        center=_center("cuboid", center, 3), semi_axes=tuple(k * x for x in he),
        exponents=(float(exponent),) * 3, shape="cuboid", solid=(("half_extents_m", he),), **kw,
    )


def superquadric(
    center: ArrayLike, semi_axes: Sequence[float], exponents: Sequence[float], **kw: Any
) -> Obstacle:
    """Superquadric as given (2-D or 3-D).

    Examples
    --------
    >>> superquadric((0.0, 0.0, 0.0), (1.0, 2.0, 3.0), (0.7, 1.5, 3.0)).shape
    'superquadric'
    """
    shape = "superquadric" if np.size(center) == 3 else "superellipse"
    axes, exps = tuple(semi_axes), tuple(exponents)
    return Obstacle(center=_vec(f"{shape}: center", center), semi_axes=axes, exponents=exps,
                    shape=shape, solid=(("semi_axes_m", axes), ("exponents", exps)), **kw)


def circle(center: ArrayLike, radius: float, **kw: Any) -> Obstacle:
    """Circle (2-D) of ``radius`` (m).

    Examples
    --------
    >>> float(circle((0.0, 0.0), 2.0).distance((5.0, 0.0)))
    3.0
    """
    r = _positive("radius_m", radius)
    return Obstacle(
        center=_center("circle", center, 2), semi_axes=(r, r), exponents=(1.0, 1.0), shape="circle",
        solid=(("radius_m", r),), **kw,
    )


def ellipse(center: ArrayLike, semi_axes: Sequence[float], **kw: Any) -> Obstacle:
    """Ellipse (2-D) with the given semi-axes (m).

    Examples
    --------
    >>> ellipse((0.0, 0.0), (3.0, 1.0)).dim
    2
    """
    return Obstacle(
        center=_center("ellipse", center, 2), semi_axes=tuple(semi_axes), exponents=(1.0, 1.0),
        shape="ellipse", solid=(("semi_axes_m", tuple(semi_axes)),), **kw,
    )


def rectangle(
    center: ArrayLike, half_extents: Sequence[float], *, exponent: float = 4.0, **kw: Any
) -> Obstacle:
    """Rectangle (2-D) with ``half_extents``; axes scaled by ``2^(1/(2e))``.

    Examples
    --------
    >>> round(float(rectangle((0.0, 0.0), (2.0, 1.0)).gamma((2.0, 1.0))), 12)
    1.0
    """
    he = _vec("half_extents_m", half_extents, 2)
    if min(he) <= 0.0:
        raise ObstacleError(f"half_extents_m: must be > 0, got {list(he)}")
    if not exponent > 1.0:
        raise ObstacleError(f"exponent: must be > 1 for a rectangle, got {exponent}")
    k = 2.0 ** (1.0 / (2.0 * exponent))
    return Obstacle(
        center=_center("rectangle", center, 2), semi_axes=tuple(k * x for x in he),
        exponents=(float(exponent),) * 2, shape="rectangle", solid=(("half_extents_m", he),), **kw,
    )


def superellipse(
    center: ArrayLike, semi_axes: Sequence[float], exponents: Sequence[float], **kw: Any
) -> Obstacle:
    """Superellipse (2-D) as given.

    Examples
    --------
    >>> superellipse((0.0, 0.0), (1.0, 2.0), (0.6, 2.5)).shape
    'superellipse'
    """
    return superquadric(center, semi_axes, exponents, **kw)


SHAPES_3D = ("sphere", "ellipsoid", "cylinder", "cone", "cuboid", "superquadric")
SHAPES_2D = ("circle", "ellipse", "rectangle", "superellipse")


# -- stacked arrays -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ObstacleSet:
    """Obstacles at one instant, stacked for the kernels.

    Attributes
    ----------
    data : ndarray, shape (K, NCOL)
        Centre, semi-axes, exponents, rotation and velocity of each obstacle (see ``C_*``).
    dim : int
        2 or 3.
    ids : tuple of str
        One per row.
    """

    data: FloatArray
    dim: int
    ids: tuple[str, ...] = ()

    @classmethod
    def empty(cls, dim: int) -> ObstacleSet:
        """No obstacles."""
        return cls(np.zeros((0, NCOL)), dim, ())

    @classmethod
    def from_obstacles(
        cls, obstacles: Iterable[Obstacle], t: float = 0.0, *, dim: int | None = None
    ) -> ObstacleSet:
        """Stack the obstacles (an iterable of :class:`Obstacle`) that exist at ``t``, moved to
        where they are at ``t``."""
        if isinstance(obstacles, Obstacle):
            raise ObstacleError("obstacles: must be a list of obstacles, got one (write [it])")
        items = list(obstacles)
        for k, o in enumerate(items):
            if not isinstance(o, Obstacle):
                raise ObstacleError(f"obstacles[{k}]: must be an Obstacle (fn.sphere(...), "
                                    f"fn.circle(...), ...), got {type(o).__name__} {o!r:.40}")
        obs = [o for o in items if o.exists_at(t)]
        if dim is None:
            dim = obs[0].dim if obs else 3
        data = np.zeros((len(obs), NCOL))
        for k, o in enumerate(obs):
            if o.dim != dim:
                other = _OTHER_DIM.get(o.shape)
                hint = f" (in {'the plane' if dim == 2 else '3-D'} use {other})" if other else ""
                raise ObstacleError(f"obstacle {o.id or k!r}: is a {o.dim}-D {o.shape} in a "
                                    f"{dim}-D set{hint}")
            data[k, C_CENTER : C_CENTER + dim] = o.position_at(t)
            data[k, C_AXES : C_AXES + dim] = o.semi_axes
            data[k, C_EXPS : C_EXPS + dim] = o.exponents
            data[k, C_ROT : C_ROT + dim * dim] = o.rotation.reshape(-1)
            data[k, C_VEL : C_VEL + dim] = o.velocity_at(t)
        return cls(data, dim, tuple(o.id for o in obs))

    def __len__(self) -> int:
        return int(self.data.shape[0])

    @property
    def centers(self) -> FloatArray:
        """(K, D) centres."""
        return self.data[:, C_CENTER : C_CENTER + self.dim]

    @property
    def semi_axes(self) -> FloatArray:
        """(K, D) semi-axes."""
        return self.data[:, C_AXES : C_AXES + self.dim]

    @property
    def exponents(self) -> FloatArray:
        """(K, D) exponents."""
        return self.data[:, C_EXPS : C_EXPS + self.dim]

    @property
    def rotations(self) -> FloatArray:
        """(K, D, D) rotations, obstacle frame to world frame."""
        d = self.dim
        return self.data[:, C_ROT : C_ROT + d * d].reshape(-1, d, d)

    @property
    def velocities(self) -> FloatArray:
        """(K, D) velocities."""
        return self.data[:, C_VEL : C_VEL + self.dim]

    def take(self, index: Any) -> ObstacleSet:
        """The rows ``index`` (an integer array or mask)."""
        idx = np.arange(len(self))[index]
        return ObstacleSet(
            np.ascontiguousarray(self.data[idx]), self.dim, tuple(self.ids[i] for i in idx)
        )

    def moved(self, dt: float) -> ObstacleSet:
        """Every centre advanced by ``velocity * dt`` (constant-velocity prediction)."""
        data = self.data.copy()
        d = self.dim
        data[:, C_CENTER : C_CENTER + d] += data[:, C_VEL : C_VEL + d] * dt
        return ObstacleSet(data, d, self.ids)

    def gamma(self, points: ArrayLike) -> FloatArray:
        """Gamma of every obstacle at every point: (..., D) -> (..., K)."""
        p = _points(points, self.dim)
        local = np.einsum("...kj,kji->...ki", p[..., None, :] - self.centers, self.rotations)
        return np.sum(np.abs(local / self.semi_axes) ** (2.0 * self.exponents), axis=-1)
