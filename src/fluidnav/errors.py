"""Exceptions raised by fluidnav.

Every error a user can cause derives from :class:`FluidnavError`; the leaves also derive from
the built-in exception they mean, so ``except ValueError`` keeps working.
"""

from __future__ import annotations

__all__ = [
    "FluidnavError",
    "ObstacleError",
    "FlowError",
    "ScenarioError",
    "PlannerError",
    "OutputError",
]


class FluidnavError(Exception):
    """Root of every error fluidnav raises on purpose."""


class ObstacleError(FluidnavError, ValueError):
    """An obstacle was given an impossible geometry or motion."""


class FlowError(FluidnavError, ValueError):
    """The flow field cannot be evaluated for the given input."""


class ScenarioError(FluidnavError, ValueError):
    """A scenario file or value is invalid; the message names the field."""


class PlannerError(FluidnavError, ValueError):
    """A planner, tracker or their parameters are invalid."""


class OutputError(FluidnavError, OSError):
    """Output could not be written without losing what the user had."""
