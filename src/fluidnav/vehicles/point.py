"""The point vehicle: follows the interfered flow exactly (SPEC 9, reference checks)."""

from __future__ import annotations

import math

import numpy as np

from ..geometry import FloatArray
from .state import PSI, THETA

__all__ = ["point_step"]


def point_step(state: FloatArray, velocity: FloatArray, dt: float) -> FloatArray:
    """Advance ``P <- P + velocity * dt``; heading and pitch follow the velocity.

    Parameters
    ----------
    state : (7,) array, ``[x, y, z, psi, theta, r, q]``
    velocity : (D,) array, m/s (the flow ``ubar`` at the current position)
    dt : float, s

    Returns
    -------
    (7,) array, the new state; ``r`` and ``q`` are the turn rates over the step.
    """
    d = velocity.shape[0]
    new = state.copy()
    new[:d] = state[:d] + velocity * dt
    speed_h = math.hypot(velocity[0], velocity[1])
    psi = math.atan2(velocity[1], velocity[0]) if speed_h > 0 else state[PSI]
    theta = math.atan2(-velocity[2], speed_h) if d == 3 and np.any(velocity) else 0.0
    dpsi = (psi - state[PSI] + math.pi) % (2 * math.pi) - math.pi
    new[PSI] = psi
    new[THETA] = theta
    new[5] = dpsi / dt
    new[6] = (theta - state[THETA]) / dt
    return new
