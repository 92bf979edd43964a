"""fluidnav's frames to ROS's (REP 103 and REP 105), in numpy.

fluidnav works in NED (x north, y east, z down) with an FRD body (x forward, y starboard,
z down) and SNAME angles: heading ``psi`` from north towards east, pitch ``theta`` positive
nose-up, roll ``phi`` positive starboard-down. ROS wants the world frame ``map`` in ENU
(x east, y north, z up) and the body frame ``base_link`` in FLU (x forward, y left, z up).

Both changes of axes are proper rotations (180 deg about the axis between north and east,
and 180 deg about the body's x axis), so a pose converts to a pose: a point ``p`` (NED)
becomes ``(p_y, p_x, -p_z)``, and the attitude ``R_ned_frd = Rz(psi) Ry(theta) Rx(phi)``
becomes ``R_enu_flu = T R_ned_frd T_b = Rz(pi/2 - psi) Ry(-theta) Rx(phi)``: ROS's yaw is
``pi/2 - psi`` (counter-clockwise from east), its pitch ``-theta`` (positive nose-down about
the left axis), its roll ``phi``.

Examples
--------
>>> enu((10.0, 2.0, 5.0)).tolist()  # 10 m north, 2 m east, 5 m deep
[2.0, 10.0, -5.0]
>>> np.round(base_link_quaternion(0.0, 0.0), 6).tolist()  # heading north: yaw 90 deg
[0.0, 0.0, 0.707107, 0.707107]
>>> np.round(base_link_quaternion(np.pi / 2, 0.0), 6).tolist()  # heading east: no rotation
[0.0, 0.0, 0.0, 1.0]
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..geometry import FloatArray

__all__ = [
    "NED_TO_ENU",
    "FRD_TO_FLU",
    "enu",
    "ned_attitude",
    "base_link_rotation",
    "base_link_quaternion",
    "matrix_quaternion",
    "body_velocity",
    "body_rates",
]

NED_TO_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""``T``: NED coordinates of a vector to ENU coordinates (a proper rotation, ``T = T^-1``)."""

FRD_TO_FLU = np.diag([1.0, -1.0, -1.0])
"""``T_b``: FRD body coordinates to FLU (180 deg about x)."""


def enu(points: Any) -> FloatArray:
    """NED points ``(..., 3)`` (or horizontal ``(..., 2)``, at z = 0) in ENU, ``(..., 3)``."""
    p = np.asarray(points, dtype=np.float64)
    if p.shape[-1] == 2:
        p = np.concatenate([p, np.zeros(p.shape[:-1] + (1,))], axis=-1)
    return np.stack([p[..., 1], p[..., 0], -p[..., 2]], axis=-1) + 0.0


def ned_attitude(psi: float, theta: float, phi: float = 0.0) -> FloatArray:
    """``R_ned_frd = Rz(psi) Ry(theta) Rx(phi)``: body FRD coordinates to NED, (3, 3)."""
    cy, sy = math.cos(psi), math.sin(psi)
    cp, sp = math.cos(theta), math.sin(theta)
    cr, sr = math.cos(phi), math.sin(phi)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def base_link_rotation(psi: float, theta: float, phi: float = 0.0) -> FloatArray:
    """``R_enu_flu = T R_ned_frd T_b``: ``base_link`` (FLU) coordinates to ``map`` (ENU)."""
    return NED_TO_ENU @ ned_attitude(psi, theta, phi) @ FRD_TO_FLU


def base_link_quaternion(psi: Any, theta: Any, phi: Any = 0.0) -> FloatArray:
    """The orientation of ``base_link`` in ``map``, ``(..., 4)`` as ROS orders it
    ``(x, y, z, w)``, from SNAME heading, pitch and roll (rad; arrays broadcast).

    ROS yaw ``pi/2 - psi``, pitch ``-theta``, roll ``phi``, composed z-y-x; ``w >= 0``.
    """
    y = 0.5 * (math.pi / 2 - np.asarray(psi, dtype=np.float64))
    p = -0.5 * np.asarray(theta, dtype=np.float64)
    r = 0.5 * np.asarray(phi, dtype=np.float64)
    cy, sy, cp, sp, cr, sr = np.cos(y), np.sin(y), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    q = np.stack(np.broadcast_arrays(
        sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy,
    ), axis=-1)
    return np.where(q[..., 3:] < 0.0, -q, q) + 0.0


def matrix_quaternion(rotation: Any) -> FloatArray:
    """The unit quaternion ``(x, y, z, w)`` (``w >= 0``) of a rotation matrix (3, 3).

    Shepperd's method: the largest of the four squared components is taken first, so the
    result is accurate for any rotation.
    """
    m = np.asarray(rotation, dtype=np.float64)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    k = int(np.argmax([tr, m[0, 0], m[1, 1], m[2, 2]]))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 - m[0, 0] + m[1, 1] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 - m[0, 0] - m[1, 1] + m[2, 2])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
    out = np.array(q)
    out /= np.linalg.norm(out)
    return (-out if out[3] < 0.0 else out) + 0.0


def body_velocity(t: FloatArray, position: FloatArray, psi: FloatArray, theta: FloatArray,
                  phi: FloatArray | None = None) -> FloatArray:
    """The velocity over ground in ``base_link`` (FLU), ``(n, 3)`` m/s: the NED track
    differentiated in time (central differences, one-sided at the ends), rotated into the
    body (what ``nav_msgs/Odometry``'s twist holds)."""
    p = enu(position)
    v = np.gradient(p, np.asarray(t, dtype=np.float64), axis=0) if len(t) > 1 else 0.0 * p
    roll = np.zeros(len(t)) if phi is None else np.asarray(phi, dtype=np.float64)
    out = np.empty_like(v)
    for j in range(len(t)):
        out[j] = base_link_rotation(float(psi[j]), float(theta[j]), float(roll[j])).T @ v[j]
    return out + 0.0


def body_rates(theta: FloatArray, q: FloatArray, r: FloatArray,
               p: FloatArray | None = None) -> FloatArray:
    """The angular velocity in ``base_link`` (FLU), ``(n, 3)`` rad/s, from the body rates
    ``(p, q, r)`` (FRD): ``(p, -q, -r)``. Without a roll rate ``p`` (a vehicle that does not
    roll), ``p = -r tan(theta)``, which keeps the roll at zero: the heading then turns at
    ``r / cos(theta)``, as fluidnav's vehicles integrate it."""
    theta = np.asarray(theta, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    roll_rate = -r * np.tan(theta) if p is None else np.asarray(p, dtype=np.float64)
    return np.stack([roll_rate, -np.asarray(q, dtype=np.float64), -r], axis=-1) + 0.0
