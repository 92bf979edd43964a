"""The shared state layout of the vehicle models."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..geometry import FloatArray

__all__ = ["state_from", "X", "Y", "Z", "PSI", "THETA", "R", "Q"]

X, Y, Z, PSI, THETA, R, Q = range(7)


def state_from(position: Sequence[float], heading: float, pitch: float) -> FloatArray:
    """A state at rest in rate, from a 2-D or 3-D position, heading and pitch (rad)."""
    s = np.zeros(7)
    p = np.asarray(position, dtype=np.float64)
    s[: p.shape[0]] = p
    s[PSI] = heading
    s[THETA] = pitch if p.shape[0] == 3 else 0.0
    return s
