"""Metrics of an episode (SPEC 12): pure functions of an :class:`EpisodeResult`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .geometry import FloatArray
from .sim.result import EpisodeResult

__all__ = ["episode_metrics", "path_length", "cross_track_rms", "METRIC_KEYS"]

METRIC_KEYS = (
    "status", "reason", "time_s", "path_length_m", "path_length_ratio", "min_clearance_m",
    "mean_clearance_m", "min_envelope_clearance_m", "max_abs_yaw_rate_dps",
    "max_abs_pitch_rate_dps", "max_abs_pitch_deg",
    "constraint_violations", "smoothness_deg_per_m", "cross_track_rms_m", "evade_time_s",
    "evade_activations", "planning_ms_mean", "planning_ms_p95", "planning_ms_max",
    "infeasible_cycles",
)

# a sample counts as beyond a limit only past this relative slack (floating-point noise)
_SLACK = 1e-9


def path_length(position: FloatArray) -> float:
    """Summed step lengths of a path (n, D), m."""
    if len(position) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(position, axis=0), axis=1)))


def _point_segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    ab = b - a
    den = float(ab @ ab)
    s = np.clip(((p - a) @ ab) / den, 0.0, 1.0) if den > 0 else np.zeros(len(p))
    return np.asarray(np.linalg.norm(p - (a + s[:, None] * ab), axis=1))


def cross_track_rms(position: FloatArray, route: FloatArray) -> float:
    """RMS distance from every sample to the polyline ``route`` (m, D), m."""
    dist = np.min(
        np.stack([_point_segment_distance(position, route[i], route[i + 1])
                  for i in range(len(route) - 1)]), axis=0,
    )
    return float(np.sqrt(np.mean(dist**2)))


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray((a + np.pi) % (2 * np.pi) - np.pi)


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def episode_metrics(result: EpisodeResult) -> dict[str, Any]:
    """The SPEC 12 metrics of an episode.

    Returns a dict with the keys of :data:`METRIC_KEYS`. Values that do not exist (no
    obstacle ever existed, no reference path, no planning cycle) are ``None``. Clearance is
    measured to the solid each obstacle names (along the motion, see
    :attr:`EpisodeResult.clearance`); ``min_envelope_clearance_m`` to the envelopes, which
    contain the solids (what the planner grows by its radius and margin), at the samples.
    ``reason`` says why a run that did not reach its goal ended.

    Examples
    --------
    >>> from fluidnav.sim.config import Scenario
    >>> from fluidnav.sim.episode import run_episode
    >>> m = episode_metrics(run_episode(Scenario(t_max_s=100.0)))
    >>> m["status"], round(m["path_length_ratio"], 3)  # the last metre is within tolerance
    ('reached', 0.99)
    """
    r = result
    sc = r.scenario
    v = sc.vehicle
    pos = r.position
    length = path_length(pos)
    straight = float(np.linalg.norm(np.asarray(sc.goal) - np.asarray(sc.start)))
    clear = r.clearance[np.isfinite(r.clearance)]
    env = (r.envelope_clearance[np.isfinite(r.envelope_clearance)]
           if r.envelope_clearance is not None else np.zeros(0))
    dpsi = np.abs(_wrap(np.diff(r.psi)))
    dtheta = np.abs(np.diff(r.theta))
    turn_deg = float(np.degrees(np.sum(dpsi) + np.sum(dtheta)))
    lim = (1.0 + _SLACK)
    violations = int(np.sum(
        (np.abs(r.r) > v.max_yaw_rate * lim)
        | (np.abs(r.q) > v.max_pitch_rate * lim)
        | (np.abs(r.theta) > v.max_pitch * lim)
    )) if v.model != "point" else 0
    if sc.depth_limits_m is not None and r.dims == 3:
        zmin, zmax = sc.depth_limits_m
        violations += int(np.sum((pos[:, 2] < zmin) | (pos[:, 2] > zmax)))
    evading = r.mode == "evade"
    activations = int(np.sum(evading[1:] & ~evading[:-1]) + (1 if evading[:1].any() else 0))
    plan_ms = r.planning_s[np.isfinite(r.planning_s)] * 1e3
    xtrack = None
    if sc.waypoints:
        route = np.asarray((tuple(sc.start),) + tuple(sc.route), dtype=np.float64)
        xtrack = cross_track_rms(pos, route)
    return {
        "status": r.status,
        "reason": r.reason,
        "time_s": float(r.t[-1]),
        "path_length_m": length,
        "path_length_ratio": length / straight if straight > 0 else None,
        "min_clearance_m": _finite_or_none(float(np.min(clear))) if clear.size else None,
        "mean_clearance_m": _finite_or_none(float(np.mean(clear))) if clear.size else None,
        "min_envelope_clearance_m": float(np.min(env)) if env.size else None,
        "max_abs_yaw_rate_dps": float(np.degrees(np.max(np.abs(r.r)))),
        "max_abs_pitch_rate_dps": float(np.degrees(np.max(np.abs(r.q)))),
        "max_abs_pitch_deg": float(np.degrees(np.max(np.abs(r.theta)))),
        "constraint_violations": violations,
        "smoothness_deg_per_m": turn_deg / length if length > 0 else 0.0,
        "cross_track_rms_m": xtrack,
        "evade_time_s": float(np.sum(evading[:-1]) * sc.dt_s) if len(r) > 1 else 0.0,
        "evade_activations": activations,
        "planning_ms_mean": float(np.mean(plan_ms)) if plan_ms.size else None,
        "planning_ms_p95": float(np.percentile(plan_ms, 95)) if plan_ms.size else None,
        "planning_ms_max": float(np.max(plan_ms)) if plan_ms.size else None,
        "infeasible_cycles": int(r.infeasible_cycles),
    }
