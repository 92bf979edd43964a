"""The state layout ``[x, y, z, psi, theta, r, q]`` the kinematic and point models share, and
what they share of the vehicle protocol on it (:class:`AttitudeStateModel`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..geometry import FloatArray
from .base import Navigation, Poses
from .params import VehicleParams

__all__ = ["state_from", "AttitudeStateModel", "X", "Y", "Z", "PSI", "THETA", "R", "Q"]

X, Y, Z, PSI, THETA, R, Q = range(7)


def state_from(position: Sequence[float], heading: float, pitch: float) -> FloatArray:
    """A state at rest in rate, from a 2-D or 3-D position, heading and pitch (rad)."""
    s = np.zeros(7)
    p = np.asarray(position, dtype=np.float64)
    s[: p.shape[0]] = p
    s[PSI] = heading
    s[THETA] = pitch if p.shape[0] == 3 else 0.0
    return s


class AttitudeStateModel:
    """The protocol's state side for models whose state is ``[x, y, z, psi, theta, r, q]``
    moving at the cruise speed along heading and pitch."""

    params: VehicleParams
    dims: int

    def __init__(self, params: VehicleParams, dims: int = 3) -> None:
        self.params = params
        self.dims = dims

    def initial_state(self, position: Any, heading: float, pitch: float) -> FloatArray:
        """``[x, y, z, psi, theta, 0, 0]`` (2-D: ``z = theta = 0``)."""
        return state_from(position, heading, pitch)

    def navigation(self, state: FloatArray) -> Navigation:
        """Position, velocity through the water (cruise speed along heading and pitch)."""
        d = self.dims
        speed = self.params.speed_mps
        ct = math.cos(state[THETA])
        vel = speed * np.array(
            [ct * math.cos(state[PSI]), ct * math.sin(state[PSI]), -math.sin(state[THETA])]
        )[:d]
        return Navigation(
            position=state[:d], velocity=vel, heading=float(state[PSI]),
            pitch=float(state[THETA]), yaw_rate=float(state[R]), pitch_rate=float(state[Q]),
            speed=speed,
        )

    def poses(self, states: FloatArray) -> Poses:
        """The columns of the state array."""
        return Poses(states[:, : self.dims].copy(), states[:, PSI].copy(),
                     states[:, THETA].copy(), states[:, R].copy(), states[:, Q].copy())

    def columns(self, states: FloatArray) -> dict[str, FloatArray]:
        """No extra columns."""
        return {}
