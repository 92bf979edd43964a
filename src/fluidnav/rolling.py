"""Rolling optimisation of the response coefficients (SPEC 5)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["RollingConfig"]


@dataclass(frozen=True, slots=True, kw_only=True)
class RollingConfig:
    """Rolling optimisation of ``(rho0, sigma0, theta)`` (SPEC 5)."""

    enabled: bool = False
    horizon_steps: int = 10
    rho0_bounds: tuple[float, float] = (0.1, 3.0)
    sigma0_bounds: tuple[float, float] = (0.05, 3.0)
    theta_bounds: tuple[float, float] = (-math.pi, math.pi)
    grid: tuple[int, int, int] = (3, 3, 6)
    smoothness_weight: float = 1.0
    refine_iterations: int = 2
