"""The honest baseline: the plain interfered flow with fixed coefficients, nothing added."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import register
from .ifds import IFDSPlanner

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["IFDSFixedPlanner"]


@register("ifds-fixed")
class IFDSFixedPlanner(IFDSPlanner):
    """The plain IFDS (SPEC 3): the flow with the scenario's fixed coefficients, no rolling
    optimisation, no cone layer, no escape from a stall.

    Whatever the scenario's ``planner.rolling`` says, the coefficients are ``planner.rho0``,
    ``planner.sigma0`` and ``planner.theta_deg`` (``tau`` in 2-D) throughout. Where the flow
    stalls (a standing point, a pocket between envelopes) this planner stalls with it: the
    baseline the stall rate of the default planner is measured against.

    Examples
    --------
    >>> from fluidnav.sim.config import Scenario
    >>> planner = IFDSFixedPlanner.from_scenario(Scenario())
    >>> planner.name, planner.optimizer is None
    ('ifds-fixed', True)
    """

    name = "ifds-fixed"

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> IFDSFixedPlanner:
        """The flow of the scenario's planner section at fixed coefficients."""
        return cls(scenario.flow_params, scenario.dims, lookahead_m=scenario.tracker.lookahead_m,
                   rolling=None, vehicle=scenario.vehicle, depth_limits=scenario.depth_limits_m)
