"""Line-of-sight guidance (SPEC 8; paper P 23-24).

Towards a target ``T`` on a path with angles ``psi_T`` (heading of the path) and ``theta_T``
(its climb angle, positive upwards, i.e. towards ``-z``), with look-ahead distances
``Delta_h`` and ``Delta_v``:

    e_y     = -(x - x_T) sin(psi_T) + (y - y_T) cos(psi_T)
    psi_d   = psi_T + atan(-e_y / Delta_h)
    e_z     = (x - x_T) sin(theta_T) cos(psi_T) + (y - y_T) sin(theta_T) sin(psi_T)
              + (z - z_T) cos(theta_T)
    theta_d = theta_T + atan(e_z / Delta_v)

``e_y > 0`` means the vehicle is to starboard of the path (it then steers to port); ``e_z > 0``
means it is below the path (it then pitches nose-up). The paper's ``arcsin(-e/sqrt(Delta^2 +
e^2))`` is the same angle as ``atan(-e/Delta)``.

In a current the vehicle crabs: plain LOS then leaves a standing cross-track error (or, with
a path redrawn through the vehicle every cycle, as the planners here draw it, a drift off the
path). :class:`PathGuidance` adds Fossen's integral (ILOS) and adaptive (ALOS) line of sight
for heading and pitch, which remove it.

Every function broadcasts over leading axes of the points (coordinate on the last axis) and
over the angles; single points give NumPy float scalars (which are Python floats).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from .errors import PlannerError
from .geometry import FloatArray

__all__ = [
    "PathGuidance",
    "TurnCommitment",
    "los_angles_fast",
    "wrap_angle",
    "path_angles",
    "path_heading",
    "los_angles",
    "los_to_point",
    "los_angles_2d",
    "los_to_point_2d",
]

Angle = Any  # a float (NumPy scalar) for one point, an ndarray for many


def _points(name: str, value: ArrayLike, dim: int) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != dim:
        raise PlannerError(f"{name}: last axis must have length {dim}, got shape {arr.shape}")
    return arr


def _look_ahead(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise PlannerError(f"{name}: must be finite and > 0, got {value}")
    return v


def _out(x: Any) -> Angle:
    a = np.asarray(x, dtype=np.float64)
    return a[()] if a.ndim == 0 else a


def wrap_angle(a: ArrayLike) -> Angle:
    """Wrap angles into ``(-pi, pi]``.

    Parameters
    ----------
    a : float or array_like
        Angles (rad).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2)), float(wrap_angle(-np.pi))
    (-1.5707963267948966, 3.141592653589793)
    """
    return _out(math.pi - np.remainder(math.pi - np.asarray(a, dtype=np.float64), 2.0 * math.pi))


def path_angles(p_from: ArrayLike, p_to: ArrayLike) -> tuple[Angle, Angle]:
    """Heading and climb angle of the segment ``p_from -> p_to`` (3-D, NED).

    ``psi_T = atan2(dy, dx)``, ``theta_T = atan2(-dz, hypot(dx, dy))``. A zero-length segment
    gives ``(0, 0)`` (north, level).

    Parameters
    ----------
    p_from, p_to : array_like, (..., 3)

    Returns
    -------
    psi_T, theta_T : float or ndarray

    Examples
    --------
    >>> psi, theta = path_angles([0, 0, 10], [10, 10, 10 - 10 * np.sqrt(2)])
    >>> round(float(np.degrees(psi)), 9), round(float(np.degrees(theta)), 9)
    (45.0, 45.0)
    """
    d = _points("p_to", p_to, 3) - _points("p_from", p_from, 3)
    psi = np.arctan2(d[..., 1], d[..., 0])
    theta = np.arctan2(-d[..., 2], np.hypot(d[..., 0], d[..., 1]))
    return _out(psi), _out(theta)


def path_heading(p_from: ArrayLike, p_to: ArrayLike) -> Angle:
    """Heading ``atan2(dy, dx)`` of the segment ``p_from -> p_to`` (2-D or 3-D points).

    Examples
    --------
    >>> round(float(np.degrees(path_heading([0, 0], [0, 5]))), 9)
    90.0
    """
    a = np.asarray(p_from, dtype=np.float64)
    b = np.asarray(p_to, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] not in (2, 3):
        raise PlannerError(f"p_from: last axis must have length 2 or 3, got shape {a.shape}")
    d = _points("p_to", b, a.shape[-1]) - a
    return _out(np.arctan2(d[..., 1], d[..., 0]))


def los_angles(
    position: ArrayLike,
    target: ArrayLike,
    psi_t: ArrayLike,
    theta_t: ArrayLike,
    delta_h: float,
    delta_v: float,
) -> tuple[Angle, Angle]:
    """Desired heading and pitch by line of sight to a path through ``target`` (SPEC 8).

    Parameters
    ----------
    position, target : array_like, (..., 3)
        Vehicle and target positions (m, NED).
    psi_t, theta_t : float or array_like
        Path heading and climb angle (rad).
    delta_h, delta_v : float
        Horizontal and vertical look-ahead distances (m, > 0).

    Returns
    -------
    psi_d, theta_d : float or ndarray
        ``psi_d`` wrapped into ``(-pi, pi]``.

    Examples
    --------
    A vehicle 5 m to starboard of a northbound level path steers 45 degrees to port:

    >>> psi_d, theta_d = los_angles([0, 5, 0], [10, 0, 0], 0.0, 0.0, 5.0, 5.0)
    >>> round(float(np.degrees(psi_d)), 9), float(theta_d)
    (-45.0, 0.0)
    """
    dh = _look_ahead("delta_h", delta_h)
    dv = _look_ahead("delta_v", delta_v)
    d = _points("position", position, 3) - _points("target", target, 3)
    psi_t = np.asarray(psi_t, dtype=np.float64)
    theta_t = np.asarray(theta_t, dtype=np.float64)
    sp, cp = np.sin(psi_t), np.cos(psi_t)
    st, ct = np.sin(theta_t), np.cos(theta_t)
    e_y = -d[..., 0] * sp + d[..., 1] * cp
    e_z = d[..., 0] * st * cp + d[..., 1] * st * sp + d[..., 2] * ct
    psi_d = wrap_angle(psi_t + np.arctan(-e_y / dh))
    theta_d = theta_t + np.arctan(e_z / dv)
    return psi_d, _out(theta_d)


def los_to_point(
    position: ArrayLike, target: ArrayLike, delta_h: float, delta_v: float
) -> tuple[Angle, Angle]:
    """Line of sight with the path taken along ``position -> target``: the bearing to it.

    The cross-track errors are then zero, so this returns :func:`path_angles` of the line
    (``(0, 0)`` when the vehicle is at the target); ``delta_h``, ``delta_v`` are validated for
    symmetry with :func:`los_angles`.

    Examples
    --------
    >>> psi_d, theta_d = los_to_point([0, 0, 10], [0, 10, 0], 5.0, 5.0)
    >>> round(float(np.degrees(psi_d)), 9), round(float(np.degrees(theta_d)), 9)
    (90.0, 45.0)
    """
    _look_ahead("delta_h", delta_h)
    _look_ahead("delta_v", delta_v)
    return path_angles(position, target)


def los_angles_2d(
    position: ArrayLike, target: ArrayLike, psi_t: ArrayLike, delta_h: float
) -> Angle:
    """Desired heading by line of sight in the plane (the ``e_y`` half of SPEC 8).

    Parameters
    ----------
    position, target : array_like, (..., 2)
    psi_t : float or array_like
        Path heading (rad).
    delta_h : float
        Look-ahead distance (m, > 0).

    Returns
    -------
    psi_d : float or ndarray

    Examples
    --------
    >>> round(float(np.degrees(los_angles_2d([0, -5], [10, 0], 0.0, 5.0))), 9)
    45.0
    """
    dh = _look_ahead("delta_h", delta_h)
    d = _points("position", position, 2) - _points("target", target, 2)
    psi_t = np.asarray(psi_t, dtype=np.float64)
    e_y = -d[..., 0] * np.sin(psi_t) + d[..., 1] * np.cos(psi_t)
    return wrap_angle(psi_t + np.arctan(-e_y / dh))


def los_to_point_2d(position: ArrayLike, target: ArrayLike, delta_h: float) -> Angle:
    """Bearing from ``position`` to ``target`` in the plane (0 at the target).

    Examples
    --------
    >>> round(float(np.degrees(los_to_point_2d([0, 0], [-1, -1], 5.0))), 9)
    -135.0
    """
    _look_ahead("delta_h", delta_h)
    d = _points("target", target, 2) - _points("position", position, 2)
    return _out(np.arctan2(d[..., 1], d[..., 0]))


@njit(cache=True)
def los_angles_fast(
    position: FloatArray, target: FloatArray, psi_t: float, theta_t: float, delta_h: float,
    delta_v: float,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """:func:`los_angles` for one 3-D (or 2-D: ``theta_d = 0``) point, unchecked (hot path)."""
    dx = position[0] - target[0]
    dy = position[1] - target[1]
    sp, cp = math.sin(psi_t), math.cos(psi_t)
    e_y = -dx * sp + dy * cp
    psi_d = psi_t + math.atan(-e_y / delta_h)
    psi_d = math.pi - (math.pi - psi_d) % (2.0 * math.pi)
    if position.shape[0] == 2:
        return psi_d, 0.0
    dz = position[2] - target[2]
    st, ct = math.sin(theta_t), math.cos(theta_t)
    e_z = dx * st * cp + dy * st * sp + dz * ct
    return psi_d, theta_t + math.atan(e_z / delta_v)


class TurnCommitment:
    """Keep turning the way the vehicle started when the desired heading is behind it.

    With the desired heading near 180 deg off, the shorter way round flips between left and
    right from one cycle to the next at the least change of the target, and a vehicle that
    obeys turns neither way (a random encounter raced a pursuing obstacle for 115 s like
    this). Once the error is beyond ``threshold`` the turn keeps the side it had: the desired
    heading handed on is ``threshold`` off on that side until the error is below it again.

    Parameters
    ----------
    threshold : float
        Heading error (rad) beyond which the side is kept (default 135 deg).

    Examples
    --------
    >>> c = TurnCommitment()
    >>> round(c.heading(0.0, math.radians(170.0)), 3)  # starts turning to starboard (+)
    2.967
    >>> round(math.degrees(c.heading(0.0, math.radians(-175.0))), 1)  # it flips: keep going
    135.0
    """

    def __init__(self, threshold: float = 0.75 * math.pi) -> None:
        if not (0.0 < threshold < math.pi):
            raise PlannerError(f"threshold: must be in (0, pi), got {threshold}")
        self.threshold = float(threshold)
        self.side = np.zeros(1)
        """The side kept (+1 starboard, -1 port, 0 none), as :func:`commit_heading` keeps it."""

    def reset(self) -> None:
        """Forget the side."""
        self.side[0] = 0.0

    def heading(self, psi: float, psi_d: float) -> float:
        """The desired heading to hand the tracker (rad)."""
        return commit_heading(self.side, self.threshold, psi, psi_d)


@njit(cache=True)
def commit_heading(side: FloatArray, threshold: float, psi: float,
                   psi_d: float) -> float:  # pragma: no cover - compiled
    """:meth:`TurnCommitment.heading` with the side kept in ``side[0]`` (updated in place)."""
    err = math.pi - (math.pi - (psi_d - psi)) % (2.0 * math.pi)  # wrap_angle, floats
    if abs(err) <= threshold:
        side[0] = 0.0
        return psi_d
    if side[0] == 0.0:
        side[0] = 1.0 if err > 0.0 else -1.0
        return psi_d
    if err * side[0] < 0.0:  # the shorter way flipped: keep turning the same way
        a = psi + side[0] * threshold
        return math.pi - (math.pi - a) % (2.0 * math.pi)
    return psi_d


_GUIDANCE = ("los", "ilos", "alos")
_COS_TURN = math.cos(math.radians(45.0))
_STRAIGHT = math.radians(2.0)  # rad/s: the command turns slower than this on a straight leg
_FADE_S = 1.0


class PathGuidance:
    """Line of sight to the planner's path: plain (``los``), integral (``ilos``) or adaptive
    (``alos``), for heading and pitch (Fossen, *Handbook of Marine Craft Hydrodynamics and
    Motion Control*, 2nd ed., 2021, sections 12.4-12.5; Fossen 2023, "An adaptive
    line-of-sight (ALOS) guidance law for path following of aircraft and marine craft").

    ``los`` is :func:`los_angles` (``los_angles_fast``), unchanged. The other two need a
    cross-track error that a current makes grow, but the planners redraw their path through
    the vehicle every cycle (the flow's streamline through it), which hides the drift. So the
    guidance keeps it: ``D``, the vehicle's displacement across the commanded direction of
    travel ``d`` (``D += dp - (dp . d) d`` every control step, then projected normal to the new
    direction), read as ``e_h = D . n_h`` (starboard of the path, ``n_h = (-sin chi, cos chi,
    0)``) and ``e_v = D . n_v`` (below it). For a path that does not move, ``D`` is the change
    of the usual cross-track error. Then, with the look-ahead ``Delta``:

    - ILOS: ``psi_d = psi_LOS - atan((e_h + kappa y) / Delta)``, ``y' = Delta e_h / (Delta^2 +
      (e_h + kappa y)^2)``; pitch alike (``theta_d = theta_LOS + atan((e_v + kappa z) /
      Delta)``);
    - ALOS: ``psi_d = psi_LOS - beta_hat - atan(e_h / Delta)``, ``beta_hat' = gamma_h Delta
      e_h / sqrt(Delta^2 + e_h^2)`` (the crab angle's estimate); pitch alike with
      ``alpha_hat`` and ``gamma_v``.

    Both converge to ``e = 0`` with the heading offset by the crab angle: the vehicle holds
    the path's course over ground. Linearised at speed ``U``, ILOS's damping ratio is
    ``sqrt(U / kappa) / 2`` and ALOS's ``sqrt(U / gamma) / (2 Delta)``; the defaults
    (``kappa = 1``, ``gamma = 0.02``) are near critical at 1.5 to 2.5 m/s with ``Delta = 5`` m.

    Parameters
    ----------
    kind : {"los", "ilos", "alos"}
    lookahead_m : float
        ``Delta`` (both planes), m.
    dt : float
        The period of :meth:`angles`, s.
    kappa, gamma_h, gamma_v : float
        ILOS's integral gain; ALOS's adaptation gains, rad/(m s).
    max_pitch : float
        The vehicle's pitch limit, rad: what the vehicle cannot follow is not integrated.

    A standing cross-track error belongs to a straight leg: while the commanded direction
    turns faster than 2 deg/s (the flow bending round an obstacle), or the course over ground
    is more than 45 deg off it (the vehicle turning onto it), the step adds no drift and the
    drift and the states fade with a 1 s time constant, so that ILOS and ALOS act like LOS
    among obstacles and take over on the legs between them. Nor does a commanded climb
    steeper than ``max_pitch`` add drift; the vertical states stop while the pitch command is
    beyond it. Where the path ends less than half the look-ahead ahead (at the goal or a
    waypoint: the planner's target no longer runs ahead of the vehicle) the states fade too,
    and the last metres are plain line of sight.

    Examples
    --------
    A northbound path; the water pushes the vehicle east at 0.5 m/s while it runs at 1.5 m/s:

    >>> g = PathGuidance("alos", 5.0, dt=0.1)
    >>> p, psi = np.array([0.0, 0.0]), 0.0
    >>> for _ in range(2000):
    ...     psi_d, _ = g.angles(p, p + [5.0, 0.0], 0.0, 0.0, np.array([1.0, 0.0]))
    ...     psi += 0.5 * (psi_d - psi)  # a quick heading loop
    ...     p = p + 0.1 * np.array([1.5 * math.cos(psi), 1.5 * math.sin(psi) + 0.5])
    >>> round(abs(float(g.cross_track[0])), 3), round(math.degrees(psi), 1)  # on it, crabbing
    (0.0, -19.5)
    """

    def __init__(self, kind: str = "los", lookahead_m: float = 5.0, *, dt: float,
                 kappa: float = 1.0, gamma_h: float = 0.02, gamma_v: float = 0.02,
                 max_pitch: float = 0.5 * math.pi) -> None:
        if kind not in _GUIDANCE:
            raise PlannerError(f"tracker.guidance: must be one of {', '.join(_GUIDANCE)}, got "
                               f"{kind!r}")
        self.kind = kind
        self.delta = _look_ahead("tracker.lookahead_m", lookahead_m)
        self.dt = _look_ahead("guidance.dt", dt)
        self.kappa = _look_ahead("tracker.ilos_kappa", kappa)
        self.gamma_h = _look_ahead("tracker.alos_gamma_h", gamma_h)
        self.gamma_v = _look_ahead("tracker.alos_gamma_v", gamma_v)
        self.max_pitch = float(max_pitch)
        self.reset()

    def reset(self) -> None:
        """Forget the drift and the integral or adaptive states."""
        self._mem = np.zeros(10)  # [has a previous step, position (3), direction (3), drift (3)]
        self.states = np.zeros(2)  # ILOS: y, z integrals (m); ALOS: beta_hat, alpha_hat (rad)
        self.cross_track = np.zeros(2)  # e_h, e_v (m)

    def angles(self, position: FloatArray, target: FloatArray, psi_t: float, theta_t: float,
               direction: FloatArray) -> tuple[float, float]:
        """Desired heading and pitch (rad) towards the path through ``target`` with angles
        ``psi_t``, ``theta_t``; ``direction`` is the commanded direction of travel (unit)."""
        look = self.delta
        if self.kind == "los":
            return los_angles_fast(position, target, psi_t, theta_t, look, look)
        return _path_step(
            self.kind == "ilos", position, target, psi_t, theta_t, direction, self._mem,
            self.states, self.cross_track, look, self.dt, self.kappa, self.gamma_h,
            self.gamma_v, self.max_pitch,
        )


# Long on purpose: one control step of ILOS or ALOS in both planes (the kept drift, its
# anti-windup and fading, the two laws), compiled as one call on the 50 Hz path.
@njit(cache=True)
def _path_step(
    ilos: bool, position: FloatArray, target: FloatArray, psi_t: float, theta_t: float,
    direction: FloatArray, mem: FloatArray, st: FloatArray, ct: FloatArray, look: float,
    dt: float, kappa: float, gamma_h: float, gamma_v: float, max_pitch: float,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """:class:`PathGuidance` with ``kind`` ILOS (``ilos``) or ALOS, one step (2-D or 3-D)."""
    d = position.shape[0]
    psi_d, theta_d = los_angles_fast(position, target, psi_t, theta_t, look, look)
    n = 0.0
    end2 = 0.0
    for i in range(d):
        n += direction[i] * direction[i]
        end2 += (target[i] - position[i]) ** 2
    n = max(math.sqrt(n), 1e-12)
    u0, u1 = direction[0] / n, direction[1] / n
    u2 = direction[2] / n if d == 3 else 0.0
    p2 = position[2] if d == 3 else 0.0
    end = math.sqrt(end2) < 0.5 * look  # the path ends (at a goal or waypoint) just ahead
    dr0, dr1, dr2 = mem[7], mem[8], mem[9]
    if mem[0] != 0.0:
        dp0, dp1, dp2 = position[0] - mem[1], position[1] - mem[2], p2 - mem[3]
        along = dp0 * mem[4] + dp1 * mem[5] + dp2 * mem[6]
        dpn = math.sqrt(dp0 * dp0 + dp1 * dp1 + dp2 * dp2)
        cos_turn = u0 * mem[4] + u1 * mem[5] + u2 * mem[6]
        turn = math.acos(max(-1.0, min(1.0, cos_turn)))
        if not end and turn <= _STRAIGHT * dt and along > _COS_TURN * dpn:
            dr0 += dp0 - along * mem[4]
            dr1 += dp1 - along * mem[5]
            dr2 += dp2 - along * mem[6]
        else:
            fade = math.exp(-dt / _FADE_S)
            dr0, dr1, dr2 = dr0 * fade, dr1 * fade, dr2 * fade
            st[0] *= fade
            st[1] *= fade
    on = dr0 * u0 + dr1 * u1 + dr2 * u2  # projected normal to the new direction
    dr0, dr1, dr2 = dr0 - on * u0, dr1 - on * u1, dr2 - on * u2
    if d == 3 and abs(u2) > math.sin(max_pitch):
        dr2 = 0.0  # a climb the vehicle cannot fly is no drift
    mem[0], mem[1], mem[2], mem[3] = 1.0, position[0], position[1], p2
    mem[4], mem[5], mem[6], mem[7], mem[8], mem[9] = u0, u1, u2, dr0, dr1, dr2
    chi = math.atan2(u1, u0)
    e_h = -dr0 * math.sin(chi) + dr1 * math.cos(chi)
    e_v = 0.0
    if d == 3:
        th = math.atan2(-u2, math.hypot(u0, u1))
        e_v = (dr0 * math.sin(th) * math.cos(chi) + dr1 * math.sin(th) * math.sin(chi)
               + dr2 * math.cos(th))
    ct[0], ct[1] = e_h, e_v
    if ilos:
        st[0] += dt * look * e_h / (look * look + (e_h + kappa * st[0]) ** 2)
        psi_d = psi_d - math.atan((e_h + kappa * st[0]) / look)
        if d == 3:
            if abs(theta_d) < max_pitch:
                st[1] += dt * look * e_v / (look * look + (e_v + kappa * st[1]) ** 2)
            theta_d = theta_d + math.atan((e_v + kappa * st[1]) / look)
    else:
        st[0] += dt * gamma_h * look * e_h / math.sqrt(look * look + e_h * e_h)
        psi_d = psi_d - st[0] - math.atan(e_h / look)
        if d == 3:
            if abs(theta_d) < max_pitch:
                st[1] += dt * gamma_v * look * e_v / math.sqrt(look * look + e_v * e_v)
            theta_d = theta_d + st[1] + math.atan(e_v / look)
    psi_d = math.pi - (math.pi - psi_d) % (2.0 * math.pi)
    return psi_d, theta_d
