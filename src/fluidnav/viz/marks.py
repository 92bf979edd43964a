"""What the panels of a run's picture say beyond the lines: time marks, the obstacles passed
over or under, the safety margin and the nearest obstacle.

- :func:`draw_time_marks` (plan view): a dot every few seconds along the vehicle's path and,
  at the same times, along every moving obstacle's track, labelled with the time, so that one
  sees where each was when the other was there;
- :func:`obstacle_passes` and :func:`label_passes` (depth profile): each obstacle cut by the
  vertical section along the track, and whether the vehicle passed over or under it;
- :func:`draw_clearance_marks` (clearance plot): the safety margin, and the name of the nearest
  obstacle at the least clearance of each stretch where it was the nearest.

matplotlib is imported inside the functions only.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..geometry import FloatArray
from .shapes import _section_gamma, obstacle_centers, obstacle_exists, obstacle_names
from .style import MOVING_COLOR

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = ["mark_interval", "draw_time_marks", "Pass", "obstacle_passes", "label_passes",
           "draw_clearance_marks", "depth_span", "MARGIN_COLOR"]

MARGIN_COLOR = "#ff7f0e"
_NICE = (1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1800.0, 3600.0)


def mark_interval(duration_s: float, marks: int = 6) -> float:
    """A round interval (s) that puts about ``marks`` time marks on a run of ``duration_s``.

    Examples
    --------
    >>> mark_interval(100.4), mark_interval(300.0), mark_interval(8.0)
    (15.0, 60.0, 2.0)
    """
    want = max(float(duration_s), 1e-9) / max(marks, 1)
    return next((x for x in _NICE if x >= 0.8 * want), _NICE[-1])


def _spaced(points: FloatArray, min_m: float) -> list[int]:
    """The indices of ``points`` (M, 2) to label: the first, then each one at least ``min_m``
    from the last labelled (all of them for ``min_m`` <= 0)."""
    keep: list[int] = []
    for i, q in enumerate(points):
        if not keep or min_m <= 0.0 or float(np.hypot(*(q - points[keep[-1]]))) >= min_m:
            keep.append(i)
    return keep


def draw_time_marks(ax: Any, result: EpisodeResult, every_s: float | None = None, *,
                    label_min_m: float = 0.0) -> list[Any]:
    """Time marks in the plan view (east right, north up) along the vehicle's path and every
    moving obstacle's track; returns the artists (dots and labels).

    Every mark has its dot; along one track, a mark nearer than ``label_min_m`` (m) to the
    last labelled one has no label (a slow obstacle's labels would print on top of one
    another)."""
    t = result.t
    if len(t) < 2:
        return []
    every = every_s if every_s is not None else mark_interval(float(t[-1] - t[0]))
    times = np.arange(every, float(t[-1]) - 0.25 * every, every)
    if not times.size:
        return []
    idx = np.clip(np.searchsorted(t, times), 0, len(t) - 1)
    p = result.position[idx]
    out = [ax.scatter(p[:, 1], p[:, 0], s=12, color="k", zorder=7, linewidths=0)]
    for i in _spaced(p[:, :2], label_min_m):
        out.append(ax.annotate(f"{times[i]:g} s", (p[i, 1], p[i, 0]), xytext=(4, -3),
                               textcoords="offset points", fontsize=6, color="k", zorder=7,
                               clip_on=True))
    for o in result.scenario.obstacles:
        if not o.is_moving:
            continue
        ex = obstacle_exists(o, times)
        if not np.any(ex):
            continue
        c = obstacle_centers(o, times[ex])
        out.append(ax.scatter(c[:, 1], c[:, 0], s=10, color=MOVING_COLOR, zorder=6,
                              linewidths=0))
        for i in _spaced(c[:, :2], label_min_m):
            out.append(ax.annotate(f"{times[ex][i]:g} s", (c[i, 1], c[i, 0]), xytext=(3, 3),
                                   textcoords="offset points", fontsize=6, color=MOVING_COLOR,
                                   zorder=6, clip_on=True))
    return out


class Pass(NamedTuple):
    """An obstacle cut by the section along the track, and how the vehicle passed it."""

    obstacle: int  # its index in the scenario
    name: str
    s_m: float  # along the track, where the section is thickest
    top_m: float  # the section's least and greatest depth there
    bottom_m: float
    side: str  # "over", "under" or "through" (the track crosses the section: a collision)


def obstacle_passes(result: EpisodeResult, s: FloatArray, idx: np.ndarray,
                    depth: FloatArray) -> list[Pass]:
    """The obstacles the section along the track cuts (columns ``idx`` of the run, along-track
    distances ``s``, depths ``depth``), each with the side the vehicle passed it on."""
    sc = result.scenario
    names = obstacle_names(sc.obstacles)
    pos, t = result.position[idx], result.t[idx]
    out = []
    for k, o in enumerate(sc.obstacles):
        gam = _section_gamma([o], pos[:, 0], pos[:, 1], t, depth)
        if gam is None:
            continue
        inside = gam < 1.0
        thick = inside.sum(axis=0)
        if not thick.any():
            continue
        j = int(np.argmax(thick))
        rows = np.flatnonzero(inside[:, j])
        top, bottom = float(depth[rows[0]]), float(depth[rows[-1]])
        z = float(pos[j, 2])
        side = "over" if z < top else "under" if z > bottom else "through"
        out.append(Pass(k, names[k], float(s[idx[j]]), top, bottom, side))
    return out


def label_passes(ax: Any, passes: list[Pass], *, limit: int = 8) -> list[Any]:
    """The name of each obstacle passed, and the side, beside its section in the profile
    (depth down): above the section when the vehicle passed under it, below when over."""
    out = []
    for p in passes[:limit]:
        text = f"{p.name}: passed {p.side}" if p.side != "through" else f"{p.name}"
        y, va = (p.top_m, "bottom") if p.side == "under" else (p.bottom_m, "top")
        out.append(ax.annotate(text, (p.s_m, y), xytext=(0, 3 if va == "bottom" else -3),
                               textcoords="offset points", ha="center", va=va, fontsize=6.5,
                               zorder=5, clip_on=True))
    return out


def _stretches(nearest: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``[a, b)`` of samples with the same nearest obstacle (none: -1, left out)."""
    cut = np.flatnonzero(np.diff(nearest) != 0) + 1
    bounds = np.concatenate([[0], cut, [len(nearest)]])
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)
            if nearest[a] >= 0]


def _nearest(result: EpisodeResult) -> np.ndarray:
    """The nearest obstacle at every sample (a run read from its files does not record it: it
    is measured again from the scenario, as the simulator did)."""
    nearest = np.asarray(result.nearest)
    sc = result.scenario
    if not sc.obstacles or np.any(nearest >= 0):
        return nearest
    from ..sim.world import World

    world = World(sc.obstacles, sc.dims)
    radius = sc.vehicle.radius_m
    return np.array([world.clearance(p, float(t), radius)[1]
                     for p, t in zip(result.position, result.t, strict=True)], dtype=np.int64)


def draw_clearance_marks(ax: Any, result: EpisodeResult) -> dict[str, list[Any]]:
    """On the clearance plot: the safety margin (dashed) and the nearest obstacle's name.

    The planner keeps the vehicle's centre outside each obstacle grown by the vehicle's radius
    plus ``planner.safety_margin_m``, so a clearance below that margin ate into it (exactly so
    for a sphere). Each stretch of at least a tenth of the run where one obstacle was the
    nearest gets its name at its least clearance; the least clearance of the run is marked.

    Returns
    -------
    dict
        ``margin`` (the line), ``names`` (the labels), ``least`` (the marker).
    """
    t = result.t
    clear = np.where(np.isfinite(result.clearance), result.clearance, np.nan)
    margin = float(result.scenario.planner.safety_margin_m)
    out: dict[str, list[Any]] = {"margin": [], "names": [], "least": []}
    if margin > 0:
        line = ax.axhline(margin, ls="--", lw=0.9, color=MARGIN_COLOR)
        line.set_gid("safety-margin")
        out["margin"].append(line)
        # at the end of the plot where the clearance stays farther above the line
        ends = [np.nanmin(c) if np.any(np.isfinite(c)) else np.inf
                for c in (clear[: max(1, len(clear) // 5)], clear[-max(1, len(clear) // 5):])]
        right = ends[1] > ends[0]
        out["margin"].append(ax.annotate(f"safety margin {margin:g} m", (float(right), margin),
                                         xycoords=("axes fraction", "data"),
                                         xytext=(-3 if right else 3, 2),
                                         textcoords="offset points",
                                         ha="right" if right else "left", va="bottom",
                                         fontsize=6.5, color=MARGIN_COLOR))
    if not np.any(np.isfinite(clear)) or len(t) < 2:
        return out
    names = obstacle_names(result.scenario.obstacles)
    nearest = _nearest(result)
    j_min = int(np.nanargmin(clear))
    span = float(t[-1] - t[0])
    for a, b in _stretches(nearest):
        j = a + int(np.nanargmin(clear[a:b])) if np.any(np.isfinite(clear[a:b])) else -1
        if j < 0 or (float(t[b - 1] - t[a]) < 0.1 * span and not a <= j_min < b):
            continue
        least = j == j_min
        if least:  # beside its marker, on the side with room
            text, side = f"{names[nearest[j]]} {clear[j]:.2f} m", t[j] < t[0] + 0.7 * span
            kw = {"xytext": (5 if side else -5, 0), "ha": "left" if side else "right",
                  "va": "center"}
        else:
            text, kw = names[nearest[j]], {"xytext": (0, 6), "ha": "center", "va": "bottom"}
        out["names"].append(ax.annotate(text, (t[j], clear[j]), textcoords="offset points",
                                        fontsize=6.5, zorder=5, **kw))
        if least:
            out["least"].append(ax.plot([t[j]], [clear[j]], "v", color="k", ms=4,
                                        zorder=5)[0])
    return out


def depth_span(result: EpisodeResult, z: FloatArray) -> tuple[float, float]:
    """The depths the profile shows: the path's, with 3 m around it, and both depth limits."""
    zlo, zhi = float(np.min(z)) - 3.0, float(np.max(z)) + 3.0
    for zl in result.scenario.depth_limits_m or ():
        zlo, zhi = min(zlo, zl - 1.0), max(zhi, zl + 1.0)
    return zlo, zhi if math.isfinite(zhi) else zlo + 1.0
