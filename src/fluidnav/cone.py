"""Collision cone: threat test, critical edges, guidance point (SPEC 6; paper section 4.1-4.2).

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from .errors import PlannerError
from .geometry import FloatArray
from .obstacles import ObstacleSet, gamma_row

__all__ = [
    "ConeConfig",
    "ConeGeometry",
    "Evasion",
    "cone_geometry",
    "is_threat",
    "assess",
    "predict_gaps",
    "TurnPrediction",
]

BoolArray = NDArray[np.bool_]

_D_EPS = 1e-9  # centres closer than this (m) are coincident
_V_EPS = 1e-12  # relative speeds below this (x the speeds) are zero
_PERP_EPS = 1e-10  # relative size of V_AB's perpendicular part below which r and V_AB are parallel
TurnMeasure = Literal["edge", "relative"]


@dataclass(frozen=True, slots=True, kw_only=True)
class ConeConfig:
    """Collision-cone layer (SPEC 6).

    Parameters
    ----------
    enabled : bool
        When False, :func:`assess` always returns None.
    kappa : float
        Not-too-early factor (P 15): act when the turning time is at least ``kappa`` times the
        time to reach the obstacle.
    margin_m : float
        Added by :func:`assess` to every radius it is given.
    lookahead_s : float
        The guidance point lies ``speed * lookahead_s`` ahead along the chosen velocity.
    horizon_s : float
        How far ahead the turn-aware check (:func:`predict_gaps`) of the hybrid planner looks.
    static_horizon_s : float
        How far ahead the same check looks for entering a static planning envelope (0: not).
    gap_m : float
        The least predicted gap (m) between the vehicle and a moving obstacle's bounding
        sphere that the hybrid planner accepts for its command; 0 switches the check off.
    turn_measure : {"edge", "relative"}
        What "the time the vehicle needs to turn out of the cone" measures. ``"edge"``
        (default): the turn of the vehicle's OWN velocity onto the nearest feasible cone edge
        (``min(edge_turn)``). ``"relative"``: the turn of the relative velocity,
        ``beta - alpha``, as SPEC 6 writes it; exact only for a static obstacle, which the
        cone layer never sees (it underestimates the turn for a head-on moving obstacle).
    """

    enabled: bool = True
    kappa: float = 1.0 / 3.0
    margin_m: float = 3.0
    lookahead_s: float = 5.0
    horizon_s: float = 20.0
    static_horizon_s: float = 8.0
    gap_m: float = 1.0
    turn_measure: TurnMeasure = "edge"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.kappa) and self.kappa >= 0.0):
            raise PlannerError(f"cone.kappa: must be finite and >= 0, got {self.kappa}")
        if not (math.isfinite(self.margin_m) and self.margin_m >= 0.0):
            raise PlannerError(f"cone.margin_m: must be finite and >= 0, got {self.margin_m}")
        if not (math.isfinite(self.lookahead_s) and self.lookahead_s > 0.0):
            raise PlannerError(f"cone.lookahead_s: must be finite and > 0, got {self.lookahead_s}")
        if not (math.isfinite(self.horizon_s) and self.horizon_s > 0.0):
            raise PlannerError(f"cone.horizon_s: must be finite and > 0, got {self.horizon_s}")
        if not (math.isfinite(self.static_horizon_s) and self.static_horizon_s >= 0.0):
            raise PlannerError(
                f"cone.static_horizon_s: must be finite and >= 0, got {self.static_horizon_s}"
            )
        if not (math.isfinite(self.gap_m) and self.gap_m >= 0.0):
            raise PlannerError(f"cone.gap_m: must be finite and >= 0, got {self.gap_m}")
        if self.turn_measure not in ("edge", "relative"):
            raise PlannerError(
                f"cone.turn_measure: must be 'edge' or 'relative', got {self.turn_measure!r}"
            )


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


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.einsum("...i,...i->...", a, b)


def _angle_between(a: FloatArray, b: FloatArray) -> FloatArray:
    """Angle between vectors along the last axis, accurate near 0 and pi; 0 if one is zero."""
    na = _norm(a)[..., None]
    nb = _norm(b)[..., None]
    u = a * nb
    w = b * na
    return 2.0 * np.arctan2(_norm(u - w), _norm(u + w))


def _horizontal_perp(r_hat: FloatArray) -> FloatArray:
    """A unit vector perpendicular to ``r_hat``: horizontal first, east for a vertical one."""
    if r_hat.shape[-1] == 2:
        return np.stack([-r_hat[..., 1], r_hat[..., 0]], axis=-1)
    h = np.stack([-r_hat[..., 1], r_hat[..., 0], np.zeros_like(r_hat[..., 0])], axis=-1)
    hn = _norm(h)
    ok = hn > 1e-12
    east = np.zeros_like(h)
    east[..., 1] = 1.0
    return np.where(ok[..., None], h / np.where(ok, hn, 1.0)[..., None], east)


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
    """
    r = pb - pa
    vab = va - vb
    d = _norm(r)
    s = _norm(vab)
    rel = s > _V_EPS * (1.0 + _norm(va) + _norm(vb))  # relative motion beyond rounding
    far = d > _D_EPS
    # r^: along r, or along V_AB (then north) for coincident centres
    first = np.zeros_like(r)
    first[..., 0] = 1.0
    vab_dir = np.where(rel[..., None], vab / np.where(rel, s, 1.0)[..., None], first)
    r_hat = np.where(far[..., None], r / np.where(far, d, 1.0)[..., None], vab_dir)
    closing = _dot(vab, r_hat)
    perp = vab - closing[..., None] * r_hat
    pn = _norm(perp)
    has_perp = pn > _PERP_EPS * s
    e_perp = np.where(
        has_perp[..., None], perp / np.where(has_perp, pn, 1.0)[..., None], _horizontal_perp(r_hat)
    )
    # treated as parallel (the fallback e_perp) exactly when alpha is 0 or pi
    alpha = np.where(has_perp, np.arctan2(pn, closing), np.where(closing >= 0.0, 0.0, math.pi))
    alpha = np.where(rel, alpha, 0.5 * math.pi)
    inside = d <= radius
    ratio = np.minimum(radius / np.where(far, d, 1.0), 1.0)
    beta = np.where(inside, 0.5 * math.pi, np.arcsin(ratio))
    on_course = rel & (closing > 0.0) & (alpha < beta)
    # closest point of approach of the relative straight line, in the future (t >= 0)
    s2 = np.where(rel, s * s, 1.0)
    t_cpa = np.where(rel, np.maximum(d * closing, 0.0) / s2, 0.0)
    d_cpa = _norm(r - vab * t_cpa[..., None])
    # first contact with the sphere: |r - V_AB t| = R, the smaller root, in a stable form
    c0 = d * d - radius * radius
    disc = (d * closing) ** 2 - s * s * c0
    hits = rel & (closing > 0.0) & (disc >= 0.0)
    den = d * closing + np.sqrt(np.maximum(disc, 0.0))
    # (den is 0 only with d = 0 = R, when c0 is 0 too: contact now)
    t_hit = np.maximum(c0, 0.0) / np.where(hits & (den > 0.0), den, 1.0)
    t_contact = np.where(inside, 0.0, np.where(hits, t_hit, math.inf))
    # edges and the velocity triangle
    cb = np.cos(beta)[..., None, None]
    sb = np.sin(beta)[..., None, None]
    sign = np.array([1.0, -1.0])[:, None]
    edges = cb * r_hat[..., None, :] + sign * sb * e_perp[..., None, :]
    vb2 = vb[..., None, :]
    vbc = _dot(vb2, edges)
    disc_k = vbc * vbc - _dot(vb, vb)[..., None] + _dot(va, va)[..., None]
    k = -vbc + np.sqrt(np.maximum(disc_k, 0.0))
    # k = 0 puts V_A' = V_B: no relative motion, so no direction on the edge; and with equal
    # speeds k is 0 up to rounding, whose sign must not decide (it flipped under rotations)
    k_tol = 1e-9 * (np.sqrt(_dot(va, va)) + np.sqrt(_dot(vb, vb)))[..., None]
    feasible = (disc_k >= 0.0) & (k > k_tol)
    vel = vb2 + k[..., None] * edges
    ref = va if v_ref is None else v_ref
    turn = _angle_between(ref[..., None, :], vel)
    edge_vel = np.where(feasible[..., None], vel, math.nan)
    turn = np.where(feasible, turn, math.nan)
    return _Cones(
        r_hat, d, np.zeros_like(d) + radius, s, closing, alpha, beta, inside, on_course,
        t_cpa, d_cpa, t_contact, edges, edge_vel, feasible, turn,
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
    if not np.all(np.isfinite(arr)):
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
    chosen = _chosen(c.feasible, c.turn)
    if chosen is None:
        chosen_vel = -_norm(v_a) * c.r_hat
    else:
        chosen_vel = c.edge_vel[chosen].copy()
    return ConeGeometry(
        alpha=float(c.alpha),
        beta=float(c.beta),
        on_collision_course=bool(c.on_course),
        t_cpa_s=float(c.t_cpa),
        d_cpa_m=float(c.d_cpa),
        t_first_contact_s=float(c.t_contact),
        edge_directions=c.edges,
        edge_velocities=c.edge_vel,
        edge_feasible=c.feasible,
        edge_turn=c.turn,
        chosen_edge=chosen,
        chosen_velocity=chosen_vel,
        distance_m=float(c.d),
        radius_m=rad,
        relative_speed_mps=float(c.rel_speed),
        inside=bool(c.inside),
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


# -- many obstacles ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Evasion:
    """What the cone layer asks for while a threat holds (SPEC 6-7).

    Attributes
    ----------
    threat : int
        Row in the :class:`~fluidnav.obstacles.ObstacleSet` of the most urgent threat.
    threat_id : str
        Its id (``""`` when the set has none).
    velocity : ndarray, (D,)
        The chosen own velocity ``V_A'``.
    guidance_point : ndarray, (D,)
        ``T = position + V_A'/|V_A'| * speed * lookahead_s``.
    edge : int or None
        The edge of the most urgent threat (0 near, 1 far) or None for the flee fallback.
    threats : tuple of int
        Every threat, most urgent (least time to first contact) first.
    t_first_contact_s : float
        Of the most urgent threat.
    intrusion : float
        Sum of ``beta - alpha`` (rad) of the chosen velocity over the other threats' cones it
        enters; 0 when it is clear of all of them.
    """

    threat: int
    threat_id: str
    velocity: FloatArray
    guidance_point: FloatArray
    edge: int | None
    threats: tuple[int, ...]
    t_first_contact_s: float
    intrusion: float


def assess(
    position: ArrayLike,
    velocity: ArrayLike,
    obstacles: ObstacleSet,
    radii: ArrayLike,
    *,
    config: ConeConfig,
    omega_max: float,
    speed: float,
    desired_velocity: ArrayLike | None = None,
) -> Evasion | None:
    """Check every moving obstacle and, if any is a threat, choose the evasive velocity.

    Each obstacle ``k`` is the sphere of radius ``radii[k] + config.margin_m`` about its centre.
    Static obstacles (``|v| = 0``) are never threats: the flow field handles them. The threat
    test is :func:`is_threat` with ``config.kappa`` and ``config.turn_measure``.

    Threats are sorted by time to first contact (ties by row). For the most urgent one the
    edge of smaller turn is chosen, unless its velocity makes another moving obstacle a threat
    (it enters that obstacle's cone, with the same timing rule); then the other edge; if both
    do, the one of least total intrusion ``sum(beta - alpha)``. With no feasible edge the
    vehicle flees (``-|V_A| r^``).

    ``desired_velocity`` (the flow's proposed direction times the speed) turns the question
    into "does the proposal avoid every cone?": the analysis (cones, threat test, edges) is
    made for ``V_A = desired_velocity`` instead of ``velocity``, so None means the proposal is
    safe to follow; the edge turns are still measured from the current ``velocity`` (the turn
    the vehicle has to make, which also keeps it on the side it is already evading to).

    Parameters
    ----------
    position, velocity : array_like, (D,)
        The vehicle's position (m) and velocity (m/s).
    obstacles : ObstacleSet
        The obstacles the planner knows, at the current instant.
    radii : array_like, (K,)
        Radius of a sphere containing each planning envelope (m), without the margin.
    config : ConeConfig
    omega_max : float
        ``min(r_max, q_max)`` in 3-D, ``r_max`` in 2-D (rad/s).
    speed : float
        Cruise speed (m/s) that places the guidance point.
    desired_velocity : array_like, (D,), optional

    Returns
    -------
    Evasion or None
        None when the layer is disabled or no threat holds.

    Raises
    ------
    PlannerError
        On a wrong shape or a non-finite value.

    Examples
    --------
    >>> from fluidnav.obstacles import ObstacleSet, sphere
    >>> obs = ObstacleSet.from_obstacles([sphere((12.0, 0.0, 0.0), 2.0, velocity=(-1.0, 0, 0))])
    >>> ev = assess([0, 0, 0], [1.5, 0, 0], obs, [2.0], config=ConeConfig(),
    ...             omega_max=0.17, speed=1.5)
    >>> ev.threat, ev.edge, bool(ev.guidance_point[1] > 0)
    (0, 0, True)
    >>> assess([0, 0, 0], [1.5, 0, 0], obs, [2.0], config=ConeConfig(), omega_max=0.17,
    ...        speed=1.5, desired_velocity=[0.0, 1.5, 0.0]) is None  # going east avoids it
    True
    """
    pa = _vector("position", position)
    dim = pa.shape[0]
    va = _vector("velocity", velocity, dim)
    vd = va if desired_velocity is None else _vector("desired_velocity", desired_velocity, dim)
    omega = _positive("omega_max", omega_max)
    spd = _positive("speed", speed)
    if obstacles.dim != dim:
        raise PlannerError(f"obstacles: are {obstacles.dim}-D for a {dim}-D vehicle")
    n = len(obstacles)
    rad = np.asarray(radii, dtype=np.float64)
    if rad.shape != (n,):
        raise PlannerError(f"radii: must have shape ({n},), got {rad.shape}")
    if not np.all(np.isfinite(rad) & (rad >= 0.0)):
        raise PlannerError(f"radii: must be finite and >= 0, got {rad.tolist()}")
    if not config.enabled or n == 0:
        return None
    vel_all = obstacles.velocities
    moving = np.flatnonzero(np.any(vel_all != 0.0, axis=-1))
    if moving.size == 0:
        return None
    pb = obstacles.centers[moving]
    vb = vel_all[moving]
    big_r = rad[moving] + config.margin_m
    if not _maybe_on_course(pa, vd, pb, vb, big_r).any():
        return None  # a threat is on a collision course first: skip the cones (exact)

    c = _cones(pa, vd, pb, vb, big_r, v_ref=va)
    threat = _threats(c, omega, config.kappa, config.turn_measure)
    if not threat.any():
        return None
    cand = np.flatnonzero(threat)
    order = cand[np.argsort(c.t_contact[cand], kind="stable")]
    i = int(order[0])

    # candidate velocities for the most urgent threat: feasible edges by increasing turn,
    # or the flee fallback
    feas = c.feasible[i]
    if feas.any():
        edges_idx = [int(e) for e in np.argsort(np.where(feas, c.turn[i], math.inf), kind="stable")
                     if feas[e]]
        cands = c.edge_vel[i, edges_idx]
    else:
        edges_idx = []
        cands = (-_norm(vd) * c.r_hat[i])[None, :]
    # does each candidate make any other moving obstacle a threat? (C, K) in one call
    cc = _cones(pa, cands[:, None, :], pb, vb, big_r, v_ref=va)
    blocked = _threats(cc, omega, config.kappa, config.turn_measure)
    blocked[:, i] = False
    intrusion = np.sum(np.where(blocked, cc.beta - cc.alpha, 0.0), axis=-1)
    best = int(np.argmin(intrusion))  # the first clean candidate, else the least intrusion
    v_new = cands[best].copy()
    edge = edges_idx[best] if edges_idx else None

    vn = float(_norm(v_new))
    direction = v_new / vn if vn > 0.0 else -c.r_hat[i]
    target = pa + direction * spd * config.lookahead_s
    row = int(moving[i])
    ids = obstacles.ids
    return Evasion(
        threat=row,
        threat_id=ids[row] if row < len(ids) else "",
        velocity=v_new,
        guidance_point=target,
        edge=edge,
        threats=tuple(int(moving[j]) for j in order),
        t_first_contact_s=float(c.t_contact[i]),
        intrusion=float(intrusion[best]),
    )


# -- turn-aware prediction -----------------------------------------------------------------


@njit(cache=True, nogil=True)
def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def _predict_gaps(
    p0: FloatArray, psi0: float, theta0: float, r0: float, q0: float, speed: float,
    cand_psi: FloatArray, cand_theta: FloatArray, r_max: float, q_max: float,
    tau_yaw: float, tau_pitch: float, centers: FloatArray, vels: FloatArray,
    radii: FloatArray, horizon_s: float, dt: float, stop_below: float,
    static: FloatArray, static_dims: int, static_horizon_s: float, out_gap: FloatArray,
    out_k: np.ndarray, out_t: FloatArray, out_enter: np.ndarray,
) -> None:
    n_steps = int(math.ceil(max(horizon_s, static_horizon_s) / dt))
    gain = 2.0  # 1/s: the commanded rate is gain * heading error, saturated
    m = static.shape[0]
    prev = np.empty(m)
    here = np.empty(3)
    for c in range(cand_psi.shape[0]):
        x, y, z = p0[0], p0[1], p0[2]
        psi, theta, r, q = psi0, theta0, r0, q0
        best = math.inf
        best_k = -1
        best_t = 0.0
        enter = -1
        for s in range(n_steps + 1):
            t = s * dt
            if enter < 0 and t <= static_horizon_s:
                here[0], here[1], here[2] = x, y, z
                for k in range(m):  # entering a static envelope: Gamma < 1 and falling
                    g = gamma_row(here, static, k, 0.0, static_dims)
                    if s > 0 and g < 1.0 and g < prev[k]:
                        enter = k
                        break
                    prev[k] = g
            if t <= horizon_s:
                for k in range(centers.shape[0]):
                    dx = x - (centers[k, 0] + vels[k, 0] * t)
                    dy = y - (centers[k, 1] + vels[k, 1] * t)
                    dz = z - (centers[k, 2] + vels[k, 2] * t)
                    g = math.sqrt(dx * dx + dy * dy + dz * dz) - radii[k]
                    if g < best:
                        best, best_k, best_t = g, k, t
            if best < stop_below or (enter >= 0 and stop_below > -math.inf):
                break  # this candidate has failed; how badly does not matter
            # the vehicle: rates lag their saturated commands, as in the kinematic model
            r_c = min(r_max, max(-r_max, gain * _wrap(cand_psi[c] - psi)))
            r += (r_c - r) * min(1.0, dt / tau_yaw)
            psi += r * dt
            q_c = min(q_max, max(-q_max, gain * (cand_theta[c] - theta)))
            q += (q_c - q) * min(1.0, dt / tau_pitch)
            theta += q * dt
            ct = math.cos(theta)
            x += speed * ct * math.cos(psi) * dt
            y += speed * ct * math.sin(psi) * dt
            z -= speed * math.sin(theta) * dt
        out_gap[c] = best
        out_k[c] = best_k
        out_t[c] = best_t
        out_enter[c] = enter


def predict_gaps(
    position: ArrayLike,
    heading: float,
    pitch: float,
    speed: float,
    cand_heading: ArrayLike,
    cand_pitch: ArrayLike,
    centers: ArrayLike,
    velocities: ArrayLike,
    radii: ArrayLike,
    *,
    r_max: float,
    q_max: float,
    yaw_rate: float = 0.0,
    pitch_rate: float = 0.0,
    tau_yaw_s: float = 0.5,
    tau_pitch_s: float = 0.5,
    horizon_s: float = 20.0,
    dt_s: float = 0.5,
    stop_below: float = -math.inf,
    static: ObstacleSet | None = None,
    static_horizon_s: float = 0.0,
) -> TurnPrediction:
    """How close the vehicle comes to moving spheres if it turns onto each candidate heading.

    For each candidate ``(cand_heading[c], cand_pitch[c])`` the vehicle turns towards it at
    its rate limits (a saturated proportional command, lagged with the vehicle's time
    constants) and holds it at constant ``speed``, while every obstacle keeps its velocity.
    The gap is ``||p_A(t) - p_B(t)|| - radius``; its minimum over ``[0, horizon_s]`` and over
    the obstacles is returned with the obstacle that sets it and when.

    This is what the cone test alone does not see: a velocity outside every cone is safe only
    if the vehicle gets onto it before the cone's obstacle arrives.

    With ``static`` obstacles (their planning envelopes, taken as they are now) the same
    predicted path is also checked, for the first ``static_horizon_s``, for entering one of
    them (Gamma below 1 and falling: a path that starts inside an envelope and leaves it does
    not count).

    Parameters
    ----------
    position : array_like, (D,)
    heading, pitch, speed : float
        Now (rad, rad, m/s); ``pitch`` is ignored in 2-D.
    cand_heading, cand_pitch : array_like, (C,)
        Candidate headings and pitches (rad).
    centers, velocities : array_like, (K, D)
    radii : array_like, (K,)
        Radii of the spheres (m).
    r_max, q_max : float
        Yaw and pitch rate limits (rad/s).
    yaw_rate, pitch_rate : float
        The rates now (rad/s).
    tau_yaw_s, tau_pitch_s : float
        First-order lag of the rates (s).
    horizon_s, dt_s : float
    stop_below : float
        A candidate's prediction stops as soon as its gap is below this (m): its gap is then
        some value below ``stop_below``, not the minimum (faster when only the candidates
        that keep a gap matter); and once it enters a static envelope.
    static : ObstacleSet, optional
        Obstacles checked for entering rather than by gap.
    static_horizon_s : float
        How long they are checked (s; 0: not at all).

    Returns
    -------
    TurnPrediction
        ``gap`` (C,): minimum gap (m), ``inf`` with no obstacle; ``obstacle`` (C,): row of the
        obstacle that sets it (-1 with none); ``t_s`` (C,): when (s from now); ``entered``
        (C,): row in ``static`` of the envelope the path enters first, -1 for none.

    Examples
    --------
    >>> gap, k, t, _ = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [0.0, 1.2], [0.0, 0.0],
    ...                          [[30.0, 0, 0]], [[-0.5, 0, 0]], [4.0], r_max=0.26, q_max=0.17)
    >>> bool(gap[0] < 0), bool(gap[1] > 0)  # straight on hits it; turning 70 deg clears it
    (True, True)
    """
    p = _vector("position", position)
    dim = p.shape[0]
    ch = np.ascontiguousarray(cand_heading, dtype=np.float64).ravel()
    cp = np.ascontiguousarray(cand_pitch, dtype=np.float64).ravel()
    if ch.shape != cp.shape:
        raise PlannerError(f"cand_pitch: must have shape {ch.shape}, got {cp.shape}")
    ctr = np.ascontiguousarray(centers, dtype=np.float64).reshape(-1, dim)
    vel = np.ascontiguousarray(velocities, dtype=np.float64).reshape(-1, dim)
    rad = np.ascontiguousarray(radii, dtype=np.float64).ravel()
    if vel.shape != ctr.shape or rad.shape != (ctr.shape[0],):
        raise PlannerError(
            f"velocities, radii: must match centers {ctr.shape}, got {vel.shape}, {rad.shape}"
        )
    if dim == 2:
        p = np.append(p, 0.0)
        ctr = np.hstack([ctr, np.zeros((ctr.shape[0], 1))])
        vel = np.hstack([vel, np.zeros((vel.shape[0], 1))])
    if static is not None and len(static):
        if static.dim != dim:
            raise PlannerError(f"static: are {static.dim}-D for a {dim}-D vehicle")
        rows = np.ascontiguousarray(static.data, dtype=np.float64)
    else:
        rows = np.zeros((0, 21))
    sh = float(static_horizon_s)
    if not (math.isfinite(sh) and sh >= 0.0):
        raise PlannerError(f"static_horizon_s: must be finite and >= 0, got {static_horizon_s}")
    gap = np.empty(ch.shape[0])
    k = np.empty(ch.shape[0], dtype=np.int64)
    t = np.empty(ch.shape[0])
    entered = np.empty(ch.shape[0], dtype=np.int64)
    _predict_gaps(p, float(heading), float(pitch) if dim == 3 else 0.0, float(yaw_rate),
                  float(pitch_rate) if dim == 3 else 0.0, _positive("speed", speed), ch,
                  cp if dim == 3 else np.zeros_like(cp), _positive("r_max", r_max),
                  _positive("q_max", q_max), _positive("tau_yaw_s", tau_yaw_s),
                  _positive("tau_pitch_s", tau_pitch_s), ctr, vel, rad,
                  _positive("horizon_s", horizon_s), _positive("dt_s", dt_s),
                  float(stop_below), rows, dim, sh, gap, k, t, entered)
    return TurnPrediction(gap, k, t, entered)


class TurnPrediction(NamedTuple):
    """What :func:`predict_gaps` returns, per candidate."""

    gap: FloatArray
    obstacle: np.ndarray
    t_s: FloatArray
    entered: np.ndarray
