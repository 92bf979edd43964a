"""Planners: the protocol, its checker and the implementations (registered by name)."""

from __future__ import annotations

from .base import PLANNERS, Command, Observation, Planner, check_planner, register
from .hybrid import HybridPlanner
from .ifds import IFDSPlanner

__all__ = [
    "PLANNERS",
    "Command",
    "HybridPlanner",
    "IFDSPlanner",
    "Observation",
    "Planner",
    "check_planner",
    "register",
]
