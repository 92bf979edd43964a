"""Tracking: the MPC and the rate law (SPEC 8)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

__all__ = ["TrackerConfig"]


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackerConfig:
    """Guidance and tracking (SPEC 8)."""

    name: Literal["rate", "mpc"] = "rate"
    lookahead_m: float = 5.0  # LOS Delta_h and Delta_v
    k_psi: float = 0.5
    k_theta: float = 0.5
    horizon_steps: int = 10
    w_psi: float = 1.0
    w_theta: float = 1.0
    w_r: float = 0.1
    w_q: float = 0.1
    max_rate_change: float = math.radians(5.0)  # per step, rad/s
