"""Collision cone: threat test, critical edges, guidance point (SPEC 6)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ConeConfig"]


@dataclass(frozen=True, slots=True, kw_only=True)
class ConeConfig:
    """Collision-cone layer (SPEC 6)."""

    enabled: bool = True
    kappa: float = 1.0 / 3.0
    margin_m: float = 1.0
    lookahead_s: float = 5.0
