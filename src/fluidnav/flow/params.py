"""The parameters of the interfered flow and the vector the kernels read them from."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..errors import FlowError
from ..geometry.superquadric import FloatArray

__all__ = ["FlowParams"]

# Layout of the parameter vector the kernels read.
P_U, P_RHO0, P_SIGMA0, P_THETA, P_TAU, P_LAM, P_DYN, P_TAIL, P_INF = range(9)
NPRM = 9

# Constants of the field, shared by the kernel and the plain numpy path.
G_FLOOR = 1e-12  # floor of Gamma - 1 in the weights (P 7)
COEF_MAX = 2.0  # saturation of the coefficients inside an envelope
# a normal whose horizontal part is below this fraction of it counts as vertical: t1 (the
# horizontal perpendicular of n) turns abruptly as n_h -> 0, and below 1e-6 its direction
# would be set by the rounding of n (1e-16) rather than by the geometry
VERTICAL = 1e-6
# the weights of the obstacles that cannot move the flow by more than this fraction of its
# speed are left out (weighting.weights_into: a bound, not an estimate)
WEIGHT_TOL = 1e-9
WEIGHT_NEAR = 8  # how many of the nearest obstacles that bound uses


@dataclass(frozen=True, slots=True, kw_only=True)
class FlowParams:
    """Parameters of the interfered flow.

    Parameters
    ----------
    speed : float
        Cruise speed ``U`` of the initial flow, m/s (> 0).
    rho0 : float
        Repulsive response coefficient (> 0); larger turns earlier.
    sigma0 : float
        Tangential response coefficient (>= 0); 0 switches the tangential term off.
    theta : float
        Tangent direction in 3-D, radians: 0 passes beside, +-pi/2 over or under.
    tau : float
        Side in 2-D, +1 or -1.
    lam : float
        Fading length ``lambda`` (> 0) of a moving obstacle's reference velocity.
    dynamic : {"priority", "weighted"}
        Reference velocity: the most dangerous obstacle's, or the weighted sum.
    tail_effect : bool
        Keep modulating behind obstacles the flow moves away from (classic IFDS).
    influence_m : float
        Range of an obstacle's influence (> 0), m, measured from the obstacle's bounding
        sphere: beyond ``influence_m`` its weight and corrections fade smoothly (C1) to exactly
        zero at ``2 influence_m``. The paper's power-law repulsion never vanishes (a lone
        obstacle 1e6 m away would still bend the flow by ~1e-4 U); the default, 1 km, is far
        beyond any sensor range, so nothing a planner sees is changed.
    """

    speed: float = 1.0
    rho0: float = 1.0
    sigma0: float = 1.0
    theta: float = 0.0
    tau: float = 1.0
    lam: float = 8.0
    dynamic: Literal["priority", "weighted"] = "priority"
    tail_effect: bool = False
    influence_m: float = 1000.0
    _array: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        checks = (
            ("speed", self.speed, lambda v: v > 0, "> 0"),
            ("rho0", self.rho0, lambda v: v > 0, "> 0"),
            ("sigma0", self.sigma0, lambda v: v >= 0, ">= 0"),
            ("theta", self.theta, lambda v: True, "finite"),
            ("tau", self.tau, lambda v: v in (-1.0, 1.0), "+1 or -1"),
            ("lam", self.lam, lambda v: v > 0, "> 0"),
            ("influence_m", self.influence_m, lambda v: v > 0, "> 0"),
        )
        for name, value, ok, what in checks:
            v = float(value)
            if not (math.isfinite(v) and ok(v)):
                raise FlowError(f"{name}: must be {what}, got {value}")
        if self.dynamic not in ("priority", "weighted"):
            raise FlowError(f"dynamic: must be 'priority' or 'weighted', got {self.dynamic!r}")
        arr = np.array(
            [
                self.speed,
                self.rho0,
                self.sigma0,
                self.theta,
                self.tau,
                self.lam,
                1.0 if self.dynamic == "weighted" else 0.0,
                1.0 if self.tail_effect else 0.0,
                self.influence_m,
            ]
        )
        arr.setflags(write=False)
        object.__setattr__(self, "_array", arr)

    @property
    def array(self) -> FloatArray:
        """The parameters as the kernels read them, (NPRM,)."""
        return self._array

    def replace(self, **changes: Any) -> FlowParams:
        """A copy with some fields changed."""
        kw = {k: getattr(self, k) for k in (
            "speed", "rho0", "sigma0", "theta", "tau", "lam", "dynamic", "tail_effect",
            "influence_m")}
        kw.update(changes)
        return FlowParams(**kw)
