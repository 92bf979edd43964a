"""The plain IFDS flow with fixed coefficients (no rolling optimisation): the honest baseline
of the flow itself."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import register
from .ifds import IFDSPlanner

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["IFDSFixedPlanner"]


@register("ifds-fixed")
class IFDSFixedPlanner(IFDSPlanner):
    """The interfered flow with the scenario's fixed coefficients, rolling optimisation off.

    Examples
    --------
    >>> from fluidnav.sim.config import Scenario
    >>> IFDSFixedPlanner.from_scenario(Scenario()).optimizer is None
    True
    """

    name = "ifds-fixed"

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> IFDSFixedPlanner:
        """The flow of the scenario's planner section, its rolling section ignored."""
        return cls(
            scenario.flow_params, scenario.dims, lookahead_m=scenario.tracker.lookahead_m,
            rolling=None, vehicle=scenario.vehicle, depth_limits=scenario.depth_limits_m,
        )
