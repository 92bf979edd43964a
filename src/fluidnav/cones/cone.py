"""The collision cone of one pair: geometry, critical edges, threat test (SPEC 6; paper 4.1-4.2).

For the vehicle A at ``P_A`` with velocity ``V_A`` and a moving obstacle B at ``P_B`` with
velocity ``V_B``, enclosed in a sphere of radius ``R``:

    r = P_B - P_A,  d = ||r||,  V_AB = V_A - V_B
    alpha = angle(V_AB, r)          beta = arcsin(R / d)

B is on a collision course when ``alpha < beta`` and ``V_AB . r > 0``. The two critical
directions are the cone edges in the plane of ``r`` and ``V_AB``,

    c_0 = cos(beta) r^ + sin(beta) e_perp       (the *near* edge)
    c_1 = cos(beta) r^ - sin(beta) e_perp       (the *far* edge)

with ``e_perp`` the unit part of ``V_AB`` perpendicular to ``r``. ``c_0`` lies on the side
towards which ``V_AB`` already points: turning the relative velocity onto it takes
``beta - alpha``, onto ``c_1`` takes ``beta + alpha``. This is the order in which
``shared/reference/collision_cone_cases.json`` lists its edges (its ``chosen_edge`` is
1-based: ``1`` is ``c_0`` here).

For each edge the own velocity that keeps the vehicle's speed and puts the relative velocity on
the edge is ``V_A' = V_B + k c`` with ``k = -(V_B . c) + sqrt((V_B . c)^2 - |V_B|^2 + |V_A|^2)``
(the velocity triangle, P 18). When the obstacle is faster than the vehicle this may have no
real root, or only ``k < 0`` (the relative velocity would point away from the edge ray): the
edge is then *infeasible*, its velocity and turn are NaN and ``edge_feasible`` is False.

Degenerate inputs give finite, documented values:

- ``V_AB = 0``: ``alpha = pi/2``, never on a collision course, ``t_cpa = 0``, ``d_cpa = d``.
- ``r`` parallel to ``V_AB`` (head-on, or dead astern): ``e_perp`` is the horizontal
  perpendicular ``(-r_y, r_x, 0)/|.|`` of ``r`` (in 2-D ``(-r_y, r_x)``); for a vertical ``r``
  it is east ``(0, 1, 0)``. For a head-on encounter this makes ``c_0`` pass the obstacle on
  the vehicle's port side, i.e. the vehicle turns to starboard (as COLREG rule 14 asks), and
  ``c_0`` wins the tie of equal turns.
- Inside the sphere (``d <= R``): ``beta = pi/2`` (the cone is the half-space facing B), the
  edges are ``+-e_perp`` (relative motion tangential), ``t_first_contact = 0``; on a collision
  course whenever ``V_AB . r > 0``.
- Coincident centres (``d < 1e-9`` m): ``r^`` is taken along ``V_AB`` (or north if ``V_AB = 0``).

The vectorised ``_cones`` computes all of this for many pairs at once; :func:`cone_geometry` is
its one-pair face and :func:`fluidnav.cones.assess` (the evasion and its guidance point) its
many-obstacle one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import PlannerError
from ..geometry import FloatArray
from .config import TurnMeasure
from .kernel import D_EPS as _D_EPS
from .kernel import cones_into

__all__ = ["ConeGeometry", "cone_geometry", "cone_geometries_prepared", "is_threat"]

BoolArray = NDArray[np.bool_]



# -- the vectorised kernel -----------------------------------------------------------------


class _Cones(NamedTuple):
    """Every quantity of the cone, broadcast over leading axes (see :func:`_cones`)."""

    r_hat: FloatArray  # (..., D)
    d: FloatArray  # (...)
    radius: FloatArray  # (...)
    rel_speed: FloatArray  # (...) ||V_AB||
    closing: FloatArray  # (...) V_AB . r^
    alpha: FloatArray
    beta: FloatArray
    inside: BoolArray
    on_course: BoolArray
    t_cpa: FloatArray
    d_cpa: FloatArray
    t_contact: FloatArray
    edges: FloatArray  # (..., 2, D)
    edge_vel: FloatArray  # (..., 2, D), NaN where infeasible
    feasible: BoolArray  # (..., 2)
    turn: FloatArray  # (..., 2), NaN where infeasible


def _norm(v: FloatArray) -> FloatArray:
    return np.sqrt(np.einsum("...i,...i->...", v, v))


def _cones(
    pa: FloatArray,
    va: FloatArray,
    pb: FloatArray,
    vb: FloatArray,
    radius: FloatArray,
    v_ref: FloatArray | None = None,
) -> _Cones:
    """The collision cone of every (A, B) pair, broadcasting over leading axes.

    ``pa, va, pb, vb``: (..., D); ``radius``: (...). ``v_ref`` (..., D) is the velocity from
    which the edge turns are measured (default ``va``).

    The shapes of a planning cycle (one position and reference velocity, own velocities
    ``(D,)`` or ``(C, 1, D)``, obstacles ``(K, D)`` or one ``(D,)``) go to the compiled
    :func:`~fluidnav.cones.kernel.cones_into`; any other broadcast to
    :func:`~fluidnav.cones.reference.cones_numpy`. Both give the same values.
    """
    ref = va if v_ref is None else v_ref
    dim = pa.shape[-1]
    one_b = pb.ndim == 1
    fast = (pa.ndim == 1 and ref.shape == (dim,) and pb.ndim <= 2 and vb.shape == pb.shape
            and radius.shape == pb.shape[:-1] and dim in (2, 3)
            and (va.shape == (dim,) or (not one_b and va.ndim == 3 and va.shape[1] == 1
                                        and va.shape[2] == dim)))
    if not fast:
        from .reference import cones_numpy

        return cones_numpy(pa, va, pb, vb, radius, v_ref)
    va2 = np.ascontiguousarray(va, dtype=np.float64).reshape(-1, dim)
    pb2 = np.ascontiguousarray(pb, dtype=np.float64).reshape(-1, dim)
    vb2 = np.ascontiguousarray(vb, dtype=np.float64).reshape(-1, dim)
    rad = np.ascontiguousarray(radius, dtype=np.float64).reshape(-1)
    nc, nk = va2.shape[0], pb2.shape[0]
    scal = np.empty((nc, nk, 8))
    flags = np.empty((nc, nk, 2), dtype=np.bool_)
    r_hat = np.empty((nc, nk, dim))
    edges = np.empty((nc, nk, 2, dim))
    edge_vel = np.empty((nc, nk, 2, dim))
    feasible = np.empty((nc, nk, 2), dtype=np.bool_)
    turn = np.empty((nc, nk, 2))
    cones_into(np.ascontiguousarray(pa, dtype=np.float64),
               va2, np.ascontiguousarray(ref, dtype=np.float64), pb2, vb2, rad, scal, flags,
               r_hat, edges, edge_vel, feasible, turn)
    # back to the broadcast shapes: (K,) for one velocity, (C, K) for C, () for one pair; what
    # depends on the positions only (d, R, inside, beta) is (K,) or () whatever the velocities
    lead_b = () if one_b else (nk,)
    lead = (() if va.ndim == 1 else (nc,)) + lead_b
    sc = scal.reshape(lead + (8,))
    fl = flags.reshape(lead + (2,))
    sb = scal[0].reshape(lead_b + (8,))
    return _Cones(
        r_hat.reshape(lead + (dim,)), sb[..., 0], rad.reshape(lead_b) + 0.0, sc[..., 1],
        sc[..., 2], sc[..., 3], sb[..., 4], flags[0, :, 0].reshape(lead_b), fl[..., 1],
        sc[..., 5], sc[..., 6], sc[..., 7], edges.reshape(lead + (2, dim)),
        edge_vel.reshape(lead + (2, dim)), feasible.reshape(lead + (2,)),
        turn.reshape(lead + (2,)),
    )


def _maybe_on_course(
    pa: FloatArray, va: FloatArray, pb: FloatArray, vb: FloatArray, radius: FloatArray
) -> BoolArray:
    """A cheap superset of ``_cones(...).on_course``: False only where that is False.

    On course means closing (``V_AB . r > 0``) and, outside the sphere, ``sin(alpha) < R / d``,
    i.e. ``s^2 d^2 - (V_AB . r)^2 < R^2 s^2`` with ``s = |V_AB|``; with a relative tolerance so
    that rounding never drops a pair the full test keeps (coincident centres always pass).
    """
    r = pb - pa
    vab = va - vb
    c = np.einsum("...d,...d->...", vab, r)
    d2 = np.einsum("...d,...d->...", r, r)
    s2 = np.einsum("...d,...d->...", vab, vab)
    r2 = radius * radius * (1.0 + 1e-9)
    tiny = 1e-12 * (1.0 + d2 * s2)
    return (d2 < 4.0 * _D_EPS * _D_EPS) | ((c > -tiny) & (
        (d2 <= r2) | (s2 * d2 - c * c <= r2 * s2 + tiny)))


def _threats(
    c: _Cones, omega_max: float, kappa: float, turn_measure: TurnMeasure
) -> BoolArray:
    """The threat test of SPEC 6, elementwise: on course, and timely or urgent."""
    if turn_measure == "edge":
        need = np.min(np.where(c.feasible, c.turn, math.inf), axis=-1)
    else:
        need = c.beta - c.alpha
    t_turn = need / omega_max
    t_reach = np.maximum(c.d - c.radius, 0.0) / np.where(c.rel_speed > 0.0, c.rel_speed, 1.0)
    timely = t_turn >= kappa * t_reach
    urgent = c.t_contact < 0.5 * math.pi / omega_max
    return c.on_course & (timely | urgent)


def _chosen(feasible: BoolArray, turn: FloatArray) -> int | None:
    if not feasible.any():
        return None
    return int(np.argmin(np.where(feasible, turn, math.inf)))


# -- validation ----------------------------------------------------------------------------


def _vector(name: str, value: ArrayLike, dim: int | None = None) -> FloatArray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise PlannerError(f"{name}: must be a vector of numbers, got {value!r}") from None
    if arr.ndim != 1 or arr.shape[0] not in (2, 3):
        raise PlannerError(f"{name}: must have 2 or 3 components, got shape {arr.shape}")
    if dim is not None and arr.shape[0] != dim:
        raise PlannerError(f"{name}: must have {dim} components, got {arr.shape[0]}")
    if not np.isfinite(arr).all():
        raise PlannerError(f"{name}: must be finite, got {arr.tolist()}")
    return arr


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise PlannerError(f"{name}: must be finite and > 0, got {value}")
    return v


# -- one pair ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ConeGeometry:
    """The collision cone of one vehicle-obstacle pair (see the module docstring).

    Attributes
    ----------
    alpha, beta : float
        Angle between ``V_AB`` and ``r``; cone half-angle ``arcsin(R/d)`` (rad).
    on_collision_course : bool
        ``alpha < beta`` and ``V_AB . r > 0``.
    t_cpa_s, d_cpa_m : float
        Time (>= 0: a receding pair has ``t_cpa = 0``) and distance of the closest approach of
        the relative straight-line motion.
    t_first_contact_s : float
        When the relative line first touches the sphere; ``inf`` if never, 0 if inside.
    edge_directions : ndarray, (2, D)
        Unit edges ``c_0`` (near) and ``c_1`` (far).
    edge_velocities : ndarray, (2, D)
        Own velocities ``V_A'`` of speed ``|V_A|`` putting ``V_AB`` on each edge; NaN rows for
        infeasible edges.
    edge_feasible : ndarray of bool, (2,)
    edge_turn : ndarray, (2,)
        Angle between ``V_A`` and each ``V_A'`` (rad); NaN for infeasible edges.
    chosen_edge : int or None
        Index (0-based) of the feasible edge of least turn (0 on a tie); None if neither is.
    chosen_velocity : ndarray, (D,)
        The chosen edge's velocity; with no feasible edge, fleeing: ``-|V_A| r^``
        (it maximises the rate at which the range opens). Always finite.
    distance_m, radius_m, relative_speed_mps : float
        ``d``, ``R`` and ``||V_AB||``.
    inside : bool
        ``d <= R``.
    """

    alpha: float
    beta: float
    on_collision_course: bool
    t_cpa_s: float
    d_cpa_m: float
    t_first_contact_s: float
    edge_directions: FloatArray
    edge_velocities: FloatArray
    edge_feasible: BoolArray
    edge_turn: FloatArray
    chosen_edge: int | None
    chosen_velocity: FloatArray
    distance_m: float
    radius_m: float
    relative_speed_mps: float
    inside: bool


def cone_geometry(
    pa: ArrayLike, va: ArrayLike, pb: ArrayLike, vb: ArrayLike, radius: float
) -> ConeGeometry:
    """The collision cone of vehicle A against obstacle B (SPEC 6, P 12-21).

    Parameters
    ----------
    pa, va : array_like, (D,)
        Vehicle position (m, NED) and velocity (m/s); ``D`` is 3 or 2.
    pb, vb : array_like, (D,)
        Obstacle centre and velocity.
    radius : float
        Radius ``R >= 0`` of a sphere about ``pb`` that contains the obstacle's planning
        envelope (m).

    Returns
    -------
    ConeGeometry

    Raises
    ------
    PlannerError
        On a wrong shape, a non-finite value or a negative radius.

    Examples
    --------
    >>> g = cone_geometry([0, 0, 0], [1.5, 0, 0], [30, 0, 0], [-0.5, 0, 0], 4.0)
    >>> bool(g.on_collision_course), round(g.t_first_contact_s, 6)
    (True, 13.0)
    >>> g.chosen_edge, bool(g.chosen_velocity[1] > 0)  # head-on: turn to starboard (east)
    (0, True)
    """
    a = _vector("pa", pa)
    dim = a.shape[0]
    v_a = _vector("va", va, dim)
    b = _vector("pb", pb, dim)
    v_b = _vector("vb", vb, dim)
    rad = float(radius)
    if not (math.isfinite(rad) and rad >= 0.0):
        raise PlannerError(f"radius: must be finite and >= 0, got {radius}")
    c = _cones(a, v_a, b, v_b, np.asarray(rad))
    return _geometry(v_a, c.r_hat, c.d, rad, c.rel_speed, c.alpha, c.beta, c.inside,
                     c.on_course, c.t_cpa, c.d_cpa, c.t_contact, c.edges, c.edge_vel,
                     c.feasible, c.turn)


def cone_geometries_prepared(
    pa: FloatArray, velocities: FloatArray, pb: FloatArray, vb: FloatArray, radius: float,
    v_ref: FloatArray,
) -> list[ConeGeometry]:
    """:func:`cone_geometry` of each own velocity ``velocities[i]`` (C, D) against one
    obstacle, in one compiled call, for a caller that has checked and laid out its inputs
    (contiguous float arrays; no checks). The edge turns, and so the chosen edge, are measured
    from ``v_ref``: for the row equal to ``v_ref`` every field is what ``cone_geometry`` gives,
    bit for bit; for the others all but ``edge_turn``, ``chosen_edge`` and ``chosen_velocity``.
    """
    c = _cones(pa, velocities[:, None, :], pb[None, :], vb[None, :], np.array([radius]),
               v_ref=v_ref)
    return [_geometry(velocities[i], c.r_hat[i, 0], c.d[0], radius, c.rel_speed[i, 0],
                      c.alpha[i, 0], c.beta[0], c.inside[0], c.on_course[i, 0], c.t_cpa[i, 0],
                      c.d_cpa[i, 0], c.t_contact[i, 0], c.edges[i, 0], c.edge_vel[i, 0],
                      c.feasible[i, 0], c.turn[i, 0])
            for i in range(velocities.shape[0])]


def _geometry(
    v_a: FloatArray, r_hat: FloatArray, d: FloatArray, rad: float, rel_speed: FloatArray,
    alpha: FloatArray, beta: FloatArray, inside: BoolArray, on_course: BoolArray,
    t_cpa: FloatArray, d_cpa: FloatArray, t_contact: FloatArray, edges: FloatArray,
    edge_vel: FloatArray, feasible: BoolArray, turn: FloatArray,
) -> ConeGeometry:
    """One pair's :class:`ConeGeometry` from its values in :func:`_cones`'s arrays (own
    velocity ``v_a``: the flee fallback's speed)."""
    chosen = _chosen(feasible, turn)
    chosen_vel = -_norm(v_a) * r_hat if chosen is None else edge_vel[chosen].copy()
    return ConeGeometry(
        alpha=float(alpha),
        beta=float(beta),
        on_collision_course=bool(on_course),
        t_cpa_s=float(t_cpa),
        d_cpa_m=float(d_cpa),
        t_first_contact_s=float(t_contact),
        edge_directions=edges,
        edge_velocities=edge_vel,
        edge_feasible=feasible,
        edge_turn=turn,
        chosen_edge=chosen,
        chosen_velocity=chosen_vel,
        distance_m=float(d),
        radius_m=rad,
        relative_speed_mps=float(rel_speed),
        inside=bool(inside),
    )


def is_threat(
    geometry: ConeGeometry,
    *,
    omega_max: float,
    kappa: float = 1.0 / 3.0,
    turn_measure: TurnMeasure = "edge",
) -> bool:
    """The threat test of SPEC 6 with the paper's not-too-early rule (P 15).

    A pair is a threat when it is on a collision course and either

    - *timely*: ``t_turn >= kappa * (d - R) / ||V_AB||``, with ``t_turn`` the time to turn out
      of the cone at ``omega_max``: ``min(edge_turn) / omega_max`` (``turn_measure="edge"``,
      infinite when no edge is feasible) or ``(beta - alpha) / omega_max`` ("relative"); or
    - *urgent*: ``t_first_contact < (pi/2) / omega_max``, the time to turn 90 degrees.

    Parameters
    ----------
    geometry : ConeGeometry
    omega_max : float
        The vehicle's slowest turn rate (rad/s): ``min(r_max, q_max)`` in 3-D, ``r_max`` in 2-D.
    kappa : float
    turn_measure : {"edge", "relative"}

    Returns
    -------
    bool

    Examples
    --------
    >>> g = cone_geometry([0, 0, 0], [1.5, 0, 0], [30, 0, 0], [-0.5, 0, 0], 4.0)
    >>> is_threat(g, omega_max=0.26)  # 13 s to contact, 0.5 s to turn: not yet
    False
    >>> is_threat(g, omega_max=0.1)  # a slow turner must act now
    True
    """
    omega = _positive("omega_max", omega_max)
    c = _Cones(
        r_hat=np.zeros(0),
        d=np.asarray(geometry.distance_m),
        radius=np.asarray(geometry.radius_m),
        rel_speed=np.asarray(geometry.relative_speed_mps),
        closing=np.asarray(0.0),
        alpha=np.asarray(geometry.alpha),
        beta=np.asarray(geometry.beta),
        inside=np.asarray(geometry.inside),
        on_course=np.asarray(geometry.on_collision_course),
        t_cpa=np.asarray(geometry.t_cpa_s),
        d_cpa=np.asarray(geometry.d_cpa_m),
        t_contact=np.asarray(geometry.t_first_contact_s),
        edges=geometry.edge_directions,
        edge_vel=geometry.edge_velocities,
        feasible=geometry.edge_feasible,
        turn=geometry.edge_turn,
    )
    return bool(_threats(c, omega, float(kappa), turn_measure))
