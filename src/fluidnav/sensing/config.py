"""How the sonar's returns become tracked objects: the perception's settings.

Every key sits under ``sensor.perception`` in a scenario file (with ``sensor.model: sonar``);
:mod:`~fluidnav.sensing.tracks` says what each does.

Examples
--------
>>> PerceptionConfig().confirm_hits
3
>>> PerceptionConfig(confirm_hits=0)
Traceback (most recent call last):
    ...
fluidnav.errors.ScenarioError: sensor.perception.confirm_hits: must be an integer >= 1, got 0
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ScenarioError

__all__ = ["PerceptionConfig"]


def _key(doc: str, **bounds: float) -> dict[str, object]:
    return {"doc": doc, **bounds}


@dataclass(frozen=True, slots=True, kw_only=True)
class PerceptionConfig:
    """How the sonar's returns become tracked objects (``sensor.perception`` in a file)."""

    link_gap_m: float = field(default=1.0, metadata=_key(
        "Two returns in neighbouring beams belong to one object when they are nearer than "
        "this plus the beams' spacing at their range, m.", ge=0, le=100))
    min_points: int = field(default=3, metadata=_key(
        "Returns a cluster needs to start a track (count).", ge=1, le=10_000))
    gate_sigmas: float = field(default=4.0, metadata=_key(
        "Association gate: Mahalanobis distance of a cluster from a track's prediction "
        "(dimensionless).", gt=0, le=100))
    gate_m: float = field(default=3.0, metadata=_key(
        "A cluster outside the gate still goes to a track whose envelope it comes within "
        "this distance of, m.", ge=0, le=100))
    shadow_m: float = field(default=8.0, metadata=_key(
        "What lies behind the surface seen of an object at rest is taken to be solid as far "
        "as a round object of its visible width would reach (its chord there), at most "
        "this, m.", ge=0, le=1e3))
    cut_extension_m: float = field(default=10.0, metadata=_key(
        "An object at rest whose returns fill the fan from its top row to its bottom row may "
        "be taller than the fan shows: its box is extended this much above and below what "
        "was seen, m (3-D).", ge=0, le=1e3))
    confirm_hits: int = field(default=3, metadata=_key(
        "Pings with returns after which a track is confirmed and given to the planner "
        "(count).", ge=1, le=1000))
    tentative_misses: int = field(default=2, metadata=_key(
        "Pings in view without returns after which a tentative track is dropped (count).",
        ge=1, le=1000))
    delete_misses: int = field(default=5, metadata=_key(
        "Pings in view without returns after which a confirmed moving track is dropped "
        "(count).", ge=1, le=10_000))
    static_delete_misses: int = field(default=20, metadata=_key(
        "The same for a track at rest (count).", ge=1, le=10_000))
    coast_s: float = field(default=20.0, metadata=_key(
        "A moving track without returns is dropped after this (three times this while it is "
        "within half the sonar's range), s.", gt=0, le=1e4))
    process_noise: float = field(default=0.01, metadata=_key(
        "Power spectral density q of the white acceleration of the constant-velocity model, "
        "m^2/s^3.", gt=0, le=1e3))
    static_drift: float = field(default=0.02, metadata=_key(
        "Power spectral density of the random walk of an object at rest (its seen part "
        "shifts as more of it comes into view), m^2/s.", ge=0, le=1e3))
    motion_window_s: float = field(default=1.0, metadata=_key(
        "Every this long, the beams towards where a track's returns were are checked: free "
        "space there now says it moves, its surface still there says it does not, s.",
        gt=0, le=100))
    initial_speed_sigma_mps: float = field(default=1.0, metadata=_key(
        "Standard deviation of each velocity component of a new track, m/s.", gt=0, le=100))
    vertical_speed_sigma_mps: float = field(default=0.3, metadata=_key(
        "The same for the vertical component, m/s (3-D; it also bounds that component's "
        "uncertainty, which a fan cutting the object never measures).", gt=0, le=100))
    max_speed_mps: float = field(default=3.0, metadata=_key(
        "No object moves faster: an estimate beyond is scaled down to it, m/s.", gt=0,
        le=1e3))
    moving_speed_mps: float = field(default=0.15, metadata=_key(
        "Least estimated speed of a track reported as moving, m/s.", ge=0, le=100))
    margin_sigmas: float = field(default=2.0, metadata=_key(
        "Planning margin of a moving track, in standard deviations (dimensionless).",
        ge=0, le=100))
    margin_time_s: float = field(default=5.0, metadata=_key(
        "Time over which the velocity's uncertainty counts in the margin, s.", ge=0,
        le=1e3))
    max_margin_m: float = field(default=5.0, metadata=_key(
        "Largest planning margin of a moving track, m.", ge=0, le=1e3))

    def __post_init__(self) -> None:
        for name in ("min_points", "confirm_hits", "tentative_misses", "delete_misses",
                     "static_delete_misses"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ScenarioError(f"sensor.perception.{name}: must be an integer >= 1, "
                                    f"got {v!r}")
