"""The cone layer over many obstacles: :func:`assess` and the :class:`Evasion` it asks for."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import PlannerError
from ..geometry import FloatArray
from ..obstacles import ObstacleSet
from .cone import _Cones, _cones, _norm, _positive, _threats, _vector
from .config import ConeConfig
from .kernel import any_maybe_on_course, any_threat

__all__ = ["Evasion", "assess", "CROSSING"]

CROSSING = 0.5
"""A moving obstacle whose velocity ACROSS the line of sight is at least this fraction of the
vehicle's speed is *crossing*: the evasion passes behind it (its stern side) when that edge is
feasible, whatever the turn. Passing ahead of a vessel that crosses at nearly the vehicle's own
speed means racing it: the vehicle ends up running alongside at the cone's margin, its bow
closing (standard suite: ``late-fast-3d-0070``, 18 s abreast at 4 m)."""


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
    edge of smaller turn is chosen (for an obstacle crossing at :data:`CROSSING` times the
    speed or more, the edge that passes behind it, unless ``config.pass_behind`` is False),
    unless its velocity makes another moving obstacle a threat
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
    rad = _checked_radii(obstacles, radii, dim)
    if not config.enabled or len(obstacles) == 0:
        return None
    vel_all = obstacles.velocities
    moving = np.flatnonzero((vel_all != 0.0).any(axis=-1))
    if moving.size == 0:
        return None
    pb = obstacles.centers[moving]
    vb = vel_all[moving]
    big_r = rad[moving] + config.margin_m
    pa_c, vd_c, pb_c, vb_c = (np.ascontiguousarray(x) for x in (pa, vd, pb, vb))
    if not any_maybe_on_course(pa_c, vd_c, pb_c, vb_c, big_r):
        return None  # a threat is on a collision course first: skip the cones (exact)
    if not any_threat(pa_c, vd_c, np.ascontiguousarray(va), pb_c, vb_c, big_r, omega,
                      config.kappa, config.turn_measure == "edge"):
        return None  # the same cones and test compiled, without their arrays (exact)
    # at least one threat from here (any_threat is _threats(...).any(), tested bit for bit)
    c = _cones(pa, vd, pb, vb, big_r, v_ref=va)
    cand = np.flatnonzero(_threats(c, omega, config.kappa, config.turn_measure))
    order = cand[np.argsort(c.t_contact[cand], kind="stable")]
    i = int(order[0])
    v_new, edge, intrusion = _evasive_velocity(c, i, pa, va, vd, pb, vb, big_r, omega, config)
    vn = float(_norm(v_new))
    direction = v_new / vn if vn > 0.0 else -c.r_hat[i]
    target = pa + direction * spd * config.lookahead_s
    row = int(moving[i])
    ids = obstacles.ids
    return Evasion(
        threat=row, threat_id=ids[row] if row < len(ids) else "", velocity=v_new,
        guidance_point=target, edge=edge, threats=tuple(int(moving[j]) for j in order),
        t_first_contact_s=float(c.t_contact[i]), intrusion=intrusion,
    )


def _checked_radii(obstacles: ObstacleSet, radii: ArrayLike, dim: int) -> FloatArray:
    """``radii`` as an array, one finite radius >= 0 for each obstacle of a ``dim``-D set."""
    if obstacles.dim != dim:
        raise PlannerError(f"obstacles: are {obstacles.dim}-D for a {dim}-D vehicle")
    n = len(obstacles)
    rad = np.asarray(radii, dtype=np.float64)
    if rad.shape != (n,):
        raise PlannerError(f"radii: must have shape ({n},), got {rad.shape}")
    if not (np.isfinite(rad) & (rad >= 0.0)).all():
        raise PlannerError(f"radii: must be finite and >= 0, got {rad.tolist()}")
    return rad


def _evasive_velocity(
    c: _Cones,
    i: int,
    pa: FloatArray,
    va: FloatArray,
    vd: FloatArray,
    pb: FloatArray,
    vb: FloatArray,
    big_r: FloatArray,
    omega: float,
    config: ConeConfig,
) -> tuple[FloatArray, int | None, float]:
    """The own velocity that leaves threat ``i``'s cone: ``(velocity, edge, intrusion)``.

    ``c`` are the cones of every moving obstacle (``pb``, ``vb``, ``big_r``) for the analysed
    velocity ``vd``, their turns measured from ``va``. The candidates are threat ``i``'s
    feasible edges by increasing turn, or the flee fallback ``-|vd| r^`` (edge None); the first
    that makes no other moving obstacle a threat wins, else the one of least intrusion.
    """
    # candidate velocities for the most urgent threat: feasible edges by increasing turn,
    # or the flee fallback
    feas = c.feasible[i]
    if feas.any():
        edges_idx = [int(e) for e in np.argsort(np.where(feas, c.turn[i], math.inf), kind="stable")
                     if feas[e]]
        if config.pass_behind:
            edges_idx = _behind_first(edges_idx, c.edges[i], pb[i] - pa, vb[i],
                                      float(_norm(vd)))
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
    return v_new, edge, float(intrusion[best])


def _behind_first(edges_idx: list[int], edges: FloatArray, r: FloatArray, vb: FloatArray,
                  speed: float) -> list[int]:
    """``edges_idx`` with the edge that passes behind a crossing obstacle first.

    ``edges`` (2, D) are the cone's edges (relative directions), ``r`` the line of sight and
    ``vb`` the obstacle's velocity. Along edge ``c`` the vehicle passes the obstacle at the
    offset ``m = (r . c) c - r`` (from the obstacle to the vehicle at the closest approach);
    it passes behind where ``m . vb < 0``. Unchanged unless the obstacle crosses the line of
    sight at ``CROSSING * speed`` or more and exactly one of the edges passes behind.
    """
    d = float(_norm(r))
    if len(edges_idx) < 2 or d <= 0.0:
        return edges_idx
    r_hat = r / d
    across = vb - float(vb @ r_hat) * r_hat
    if float(_norm(across)) < CROSSING * speed:
        return edges_idx
    behind = [float((float(r @ edges[e]) * edges[e] - r) @ vb) < 0.0 for e in edges_idx]
    if sum(behind) != 1:
        return edges_idx
    return ([e for e, b in zip(edges_idx, behind, strict=True) if b]
            + [e for e, b in zip(edges_idx, behind, strict=True) if not b])
