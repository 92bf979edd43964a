"""The configuration of the cone layer: :class:`ConeConfig` (``planner.cone`` in a file)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from ..errors import PlannerError

__all__ = ["ConeConfig", "TurnMeasure"]

TurnMeasure = Literal["edge", "relative"]


@dataclass(frozen=True, slots=True, kw_only=True)
class ConeConfig:
    """Collision-cone layer (SPEC 6).

    Parameters
    ----------
    enabled : bool
        When False, :func:`~fluidnav.cones.assess` always returns None.
    kappa : float
        Not-too-early factor (P 15): act when the turning time is at least ``kappa`` times the
        time to reach the obstacle.
    margin_m : float
        Added by :func:`~fluidnav.cones.assess` to every radius it is given.
    lookahead_s : float
        The guidance point lies ``speed * lookahead_s`` ahead along the chosen velocity.
    horizon_s : float
        How far ahead the turn-aware check (:func:`~fluidnav.cones.predict_gaps`) of the
        hybrid planner looks.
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
    pass_behind : bool
        Pass behind (astern of) an obstacle that crosses the line of sight at
        :data:`~fluidnav.cones.evasion.CROSSING` times the vehicle's speed or more, when that
        edge is feasible, instead of taking the edge of smaller turn (False: the paper's rule
        for every obstacle). Passing ahead of a vessel nearly as fast as the vehicle means
        racing it along its bow at the margin.
    """

    enabled: bool = True
    kappa: float = 1.0 / 3.0
    margin_m: float = 3.0
    lookahead_s: float = 5.0
    horizon_s: float = 20.0
    static_horizon_s: float = 8.0
    gap_m: float = 1.0
    turn_measure: TurnMeasure = "edge"
    pass_behind: bool = True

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
