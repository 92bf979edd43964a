"""The panels of the picture of one run: 3-D view, plan view, depth profile, time series.

Each takes the matplotlib axes to draw into and returns what it drew; :func:`.plots.plot_episode`
composes them into one figure. matplotlib is imported inside the functions only. The conventions
(chart-like plan view, depth downwards, equal scales) are in :mod:`fluidnav.viz.plots`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..geometry import FloatArray
from ..obstacles import Obstacle
from .currents import CURRENT_COLOR, draw_current
from .marks import (
    Pass,
    depth_span,
    draw_clearance_marks,
    draw_time_marks,
    label_passes,
    obstacle_passes,
)
from .shapes import (
    _grow_distance,
    _heading_deg,
    _mode_segments,
    _scene_box,
    _section_gamma,
    along_track,
    closest_approach_times,
    envelope_outline,
    envelope_surface,
    evade_intervals,
    obstacle_centers,
    obstacle_exists,
    obstacle_names,
)
from .style import (
    EVADE_ALPHA,
    EVADE_SHADE,
    GID_EVADE,
    GID_LIMIT,
    GID_OBSTACLE,
    GID_ZERO,
    MODE_COLORS,
    MOVING_COLOR,
    OBSTACLE_COLOR,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = [
    "draw_obstacles_3d",
    "draw_obstacles_plan",
    "plot_3d",
    "plot_plan",
    "plot_depth",
    "plot_timeseries",
]


# -- the 3-D view ---------------------------------------------------------------------------


def draw_obstacles_3d(
    ax: Any, obstacles: Sequence[Obstacle], t: float | Sequence[float] | FloatArray = 0.0, *,
    alpha: float = 0.28, n_u: int = 36, n_v: int = 19,
) -> list[Any]:
    """Draw the obstacles as translucent envelope surfaces in a 3-D axes.

    The axes show (east, north, depth), as :func:`plot_3d` sets them up.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    obstacles : sequence of Obstacle
        3-D obstacles.
    t : float or sequence of float
        Time (s) at which each obstacle is drawn (one for all, or one per obstacle).
    alpha : float
        Opacity of the surfaces.
    n_u, n_v : int
        Mesh resolution.

    Returns
    -------
    list of mpl_toolkits.mplot3d.art3d.Poly3DCollection
        One surface per obstacle.
    """
    times = np.broadcast_to(np.asarray(t, dtype=np.float64), (len(obstacles),))
    out = []
    for o, tk in zip(obstacles, times, strict=True):
        x, y, z = envelope_surface(o, obstacle_centers(o, [tk])[0], n_u=n_u, n_v=n_v)
        color = MOVING_COLOR if o.is_moving else OBSTACLE_COLOR
        surf = ax.plot_surface(
            y, x, z, color=color, alpha=alpha, linewidth=0.0, edgecolor="none",
            antialiased=True, shade=True, rstride=1, cstride=1,
        )
        surf.set_gid(GID_OBSTACLE)
        out.append(surf)
    return out


def _set_equal_3d(ax: Any, lo: FloatArray, hi: FloatArray) -> None:
    """Equal scales on a 3-D axes showing (east, north, depth) within ``lo``..``hi``."""
    span = np.maximum(hi - lo, 1e-6)
    # a flat scene (little depth change) keeps a readable box: pad the smallest spans
    pad = np.maximum(0.0, 0.12 * span.max() - span) / 2.0
    lo, hi = lo - pad, hi + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(hi[2], lo[2])  # depth grows downwards
    ax.set_box_aspect(tuple(hi - lo), zoom=1.1)


def plot_3d(ax: Any, result: EpisodeResult, *, times: FloatArray | None = None) -> dict[str, Any]:
    """The 3-D view: obstacle surfaces, moving obstacles' tracks, the path coloured by mode.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    result : EpisodeResult
        A 3-D run.
    times : (K,) array, optional
        When to draw each obstacle (default: :func:`closest_approach_times`).

    Returns
    -------
    dict
        ``surfaces`` (list of Poly3DCollection), ``path`` (Line3DCollection), ``tracks``
        (list of Line3D), ``markers`` (list of artists).
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    sc = result.scenario
    obstacles = sc.obstacles
    if times is None:
        times = closest_approach_times(result)
    p = result.position
    enu = p[:, [1, 0, 2]]
    surfaces = draw_obstacles_3d(ax, obstacles, times)
    tracks = []
    t = result.t
    for o in obstacles:
        if not o.is_moving:
            continue
        ex = obstacle_exists(o, t)
        if not np.any(ex):
            continue
        c = obstacle_centers(o, t[ex])
        (ln,) = ax.plot(c[:, 1], c[:, 0], c[:, 2], ls=":", lw=1.2, color=MOVING_COLOR)
        tracks.append(ln)
    segs, colors = _mode_segments(enu, np.asarray(result.mode))
    path = Line3DCollection(segs, colors=colors, linewidths=2.0, capstyle="round",
                            joinstyle="round")
    ax.add_collection3d(path)
    start, goal = np.asarray(sc.start), np.asarray(sc.goal)
    markers = [
        ax.scatter([start[1]], [start[0]], [start[2]], color="k", marker="o", s=30),
        ax.scatter([goal[1]], [goal[0]], [goal[2]], color="gold", edgecolor="k", marker="*",
                   s=140),
    ]
    if sc.waypoints:
        w = np.asarray(sc.waypoints)
        markers.append(ax.scatter(w[:, 1], w[:, 0], w[:, 2], color="w", edgecolor="k",
                                  marker="D", s=22))
    lo, hi = _scene_box(result, times)
    _set_equal_3d(ax, lo[[1, 0, 2]], hi[[1, 0, 2]])
    ax.set_xlabel("east y (m)", labelpad=2)
    ax.set_ylabel("north x (m)", labelpad=2)
    ax.set_zlabel("depth z (m)", labelpad=2)
    ax.tick_params(labelsize=7, pad=0)
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax.view_init(elev=24, azim=-115)
    ax.set_title("3-D view (obstacles at closest approach)", fontsize=9)
    return {"surfaces": surfaces, "path": path, "tracks": tracks, "markers": markers}


# -- the plan view --------------------------------------------------------------------------


def draw_obstacles_plan(
    ax: Any, obstacles: Sequence[Obstacle], t: float | Sequence[float] | FloatArray = 0.0, *,
    grow_m: float = 0.0, labels: bool = True, label_min_m: float = 0.0, alpha: float = 0.45,
) -> list[Any]:
    """Draw the obstacles' horizontal outlines in a plan view (east right, north up).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    obstacles : sequence of Obstacle
    t : float or sequence of float
        Time (s) at which each obstacle is drawn.
    grow_m : float
        When > 0, also draw each planning envelope (grown by ``grow_m``) dashed.
    labels : bool
        Write each obstacle's name at its centre...
    label_min_m : float
        ...when its outline is at least this wide (m), so small ones stay readable.
    alpha : float
        Opacity of the fill.

    Returns
    -------
    list of matplotlib.patches.Polygon
        One filled outline per obstacle (the dashed planning outlines are not in the list).
    """
    from matplotlib.patches import Polygon

    times = np.broadcast_to(np.asarray(t, dtype=np.float64), (len(obstacles),))
    names = obstacle_names(obstacles)
    out = []
    for o, tk, name in zip(obstacles, times, names, strict=True):
        c = obstacle_centers(o, [tk])[0]
        ring = envelope_outline(o, c)
        color = MOVING_COLOR if o.is_moving else OBSTACLE_COLOR
        patch = Polygon(ring[:, ::-1], closed=True, facecolor=color, edgecolor=color,
                        alpha=alpha, lw=1.0, zorder=2)
        patch.set_gid(GID_OBSTACLE)
        ax.add_patch(patch)
        out.append(patch)
        if grow_m > 0:
            g = envelope_outline(o.grown(grow_m), c)
            ax.plot(g[:, 1], g[:, 0], ls="--", lw=0.7, color=color, zorder=2)
        if labels and float(np.max(np.ptp(ring, axis=0))) >= label_min_m:
            ax.text(c[1], c[0], name, ha="center", va="center", fontsize=6.5, zorder=5,
                    color="k", clip_on=True)
    return out


def plot_plan(ax: Any, result: EpisodeResult, *, times: FloatArray | None = None,
              legend: bool = True) -> dict[str, Any]:
    """The plan view: east to the right, north up, equal scales.

    Obstacle outlines (moving ones at their closest approach, their tracks dotted, the planning
    envelopes dashed), the path coloured by mode, start, goal and waypoints, and the ocean
    current (arrows at the start depth, t = 0) when the scenario has one.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    result : EpisodeResult
    times : (K,) array, optional
        When to draw each obstacle (default: :func:`closest_approach_times`).
    legend : bool
        Add a legend of the modes and markers.

    Returns
    -------
    dict
        ``obstacles`` (list of Polygon), ``path`` (LineCollection), ``tracks`` (list of Line2D),
        ``markers`` (list of artists), ``time_marks`` (the dots and labels of
        :func:`~fluidnav.viz.marks.draw_time_marks`: the same times on the path and on every
        moving obstacle's track),
        ``current`` (Quiver or None).
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    sc = result.scenario
    if times is None:
        times = closest_approach_times(result)
    k = len(sc.obstacles)
    lo, hi = _scene_box(result, times)
    patches = draw_obstacles_plan(ax, sc.obstacles, times, grow_m=_grow_distance(result),
                                  labels=k <= 12,
                                  label_min_m=0.045 * float(np.max(hi[:2] - lo[:2])))
    tracks = []
    t = result.t
    for o in sc.obstacles:
        if not o.is_moving:
            continue
        ex = obstacle_exists(o, t)
        if not np.any(ex):
            continue
        c = obstacle_centers(o, t[ex])
        (ln,) = ax.plot(c[:, 1], c[:, 0], ls=":", lw=1.2, color=MOVING_COLOR, zorder=3)
        tracks.append(ln)
        if len(c) > 1 and np.linalg.norm(c[-1] - c[-2]) > 0:
            ax.annotate("", xy=(c[-1, 1], c[-1, 0]), xytext=(c[-2, 1], c[-2, 0]),
                        arrowprops={"arrowstyle": "->", "color": MOVING_COLOR, "lw": 1.2})
    p = result.position
    segs, colors = _mode_segments(p[:, [1, 0]], np.asarray(result.mode))
    path = LineCollection(list(segs), colors=colors, linewidths=2.0, zorder=4,
                          capstyle="round", joinstyle="round")
    ax.add_collection(path)
    time_marks = draw_time_marks(ax, result,
                                 label_min_m=0.045 * float(np.max(hi[:2] - lo[:2])))
    start, goal = np.asarray(sc.start), np.asarray(sc.goal)
    markers = [
        ax.plot(start[1], start[0], "o", color="k", ms=5, zorder=6)[0],
        ax.plot(goal[1], goal[0], "*", color="gold", mec="k", ms=12, zorder=6)[0],
    ]
    if sc.waypoints:
        w = np.asarray(sc.waypoints)
        markers.append(ax.plot(w[:, 1], w[:, 0], "D", color="w", mec="k", ms=5, zorder=6)[0])
    lo, hi = _scene_box(result, times)
    arrows = draw_current(ax, sc, 1, 0, (lo[1], lo[0]), (hi[1], hi[0]),
                          {2: float(sc.start[2]) if sc.dims == 3 else 0.0})
    ax.update_datalim([(lo[1], lo[0]), (hi[1], hi[0])])
    ax.margins(0.04)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y (m)")
    ax.set_ylabel("north x (m)")
    ax.set_title("plan view (north up)", fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    if legend:
        modes_seen = [m for m in MODE_COLORS if np.any(np.asarray(result.mode) == m)]
        handles = [Line2D([], [], color=MODE_COLORS[m], lw=2, label=m) for m in modes_seen]
        handles += [
            Line2D([], [], marker="o", color="k", ls="", ms=5, label="start"),
            Line2D([], [], marker="*", color="gold", mec="k", ls="", ms=10, label="goal"),
            Line2D([], [], color=OBSTACLE_COLOR, ls="--", lw=0.8, label="planning envelope"),
        ]
        if tracks:
            handles.append(Line2D([], [], color=MOVING_COLOR, ls=":", lw=1.2,
                                  label="moving obstacle track"))
        if arrows is not None:
            handles.append(Line2D([], [], color=CURRENT_COLOR, marker=">", lw=1.0,
                                  label="current at the start depth"))
        ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.8)
    return {"obstacles": patches, "path": path, "tracks": tracks, "markers": markers,
            "time_marks": time_marks,
            "current": arrows}


# -- the depth profile ----------------------------------------------------------------------


def _depth_section(
    ax: Any, result: EpisodeResult, s: FloatArray, z: FloatArray, max_columns: int, rows: int,
    total: float,
) -> tuple[Any, Any, list[Pass]]:
    """The obstacles and the planning envelopes cut by the section along the track.

    Filled grey with a solid outline, and dashed; returns the two contour sets (or None each)
    and the obstacles cut, with the side the vehicle passed them on.
    """
    sc = result.scenario
    zc = 0.5 * (float(z.min()) + float(z.max()))
    half = max(0.5 * total, 0.5 * float(np.ptp(z)) + 5.0, 10.0)
    depth = np.linspace(zc - half, zc + half, rows)
    step = max(1, int(math.ceil(len(s) / max_columns)))
    idx = np.arange(0, len(s), step)
    if idx[-1] != len(s) - 1:
        idx = np.append(idx, len(s) - 1)
    gam = _section_gamma(sc.obstacles, result.position[idx, 0], result.position[idx, 1],
                         result.t[idx], depth)
    section = None
    if gam is not None and np.any(gam < 1.0):
        section = ax.contourf(s[idx], depth, np.minimum(gam, 2.0), levels=[0.0, 1.0],
                              colors=[OBSTACLE_COLOR], alpha=0.45, zorder=1)
        ax.contour(s[idx], depth, gam, levels=[1.0], colors=[OBSTACLE_COLOR], linewidths=0.8,
                   zorder=1)
    grow = _grow_distance(result)
    planning = None
    if grow > 0:
        gam_p = _section_gamma([o.grown(grow) for o in sc.obstacles], result.position[idx, 0],
                               result.position[idx, 1], result.t[idx], depth)
        if gam_p is not None and np.any(gam_p < 1.0):
            planning = ax.contour(s[idx], depth, gam_p, levels=[1.0], colors=[OBSTACLE_COLOR],
                                  linewidths=0.8, linestyles="--", zorder=1)
    passes = obstacle_passes(result, s, idx, depth) if section is not None else []
    return section, planning, passes


def _depth_marks(ax: Any, result: EpisodeResult, s: FloatArray) -> list[Any]:
    """Start, goal (when reached), depth limits, the sea surface and the waypoints.

    Returns the depth-limit lines.
    """
    sc = result.scenario
    ax.plot([0.0], [sc.start[2]], "o", color="k", ms=5, zorder=6)
    if result.status == "reached":
        ax.plot([s[-1]], [sc.goal[2]], "*", color="gold", mec="k", ms=11, zorder=6)
    limits = []
    if sc.depth_limits_m is not None:
        for zl in sc.depth_limits_m:
            ln = ax.axhline(zl, ls="--", lw=0.9, color="k")
            ln.set_gid(GID_LIMIT)
            limits.append(ln)
    surface = ax.axhline(0.0, lw=0.8, color="#1f77b4", alpha=0.6)
    surface.set_gid("sea-surface")
    if sc.waypoints:
        # each waypoint where the track came closest to it
        w = np.asarray(sc.waypoints)
        near = np.argmin(np.linalg.norm(result.position[None, :, :] - w[:, None, :], axis=-1),
                         axis=1)
        ax.plot(s[near], w[:, 2], "D", color="w", mec="k", ms=5, zorder=6)
    return limits


def _depth_view(ax: Any, result: EpisodeResult, z: FloatArray, total: float) -> bool:
    """The view: the path's depths and both depth limits, depth down; equal scales unless that
    would leave the path a thin line (then the depth is compressed: returns True)."""
    ax.ignore_existing_data_limits = True  # the section grid is larger than the view
    zlo, zhi = depth_span(result, z)
    ax.update_datalim([(0.0, zlo), (total, zhi)])
    ax.use_sticky_edges = False  # contour sets would pin the limits to the section grid
    ax.margins(x=0.02, y=0.0)
    ax.autoscale_view()
    ax.invert_yaxis()
    box = ax.get_position()
    fw, fh = ax.figure.get_size_inches()
    ratio = (box.width * fw) / max(box.height * fh, 1e-9)  # the panel's width / height
    compressed = (zhi - zlo) * ratio > 1.6 * 1.04 * total
    ax.set_aspect("auto" if compressed else "equal", adjustable="datalim")
    return compressed


def _depth_legend(ax: Any, result: EpisodeResult, section: Any, planning: Any) -> None:
    """A legend of what the profile shows besides the path (when it shows anything)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    sc = result.scenario
    handles: list[Any] = []
    if section is not None:
        handles.append(Patch(color=OBSTACLE_COLOR, alpha=0.45, label="obstacle section"))
    if planning is not None:
        handles.append(Line2D([], [], color=OBSTACLE_COLOR, ls="--", lw=0.8,
                              label="planning envelope"))
    if sc.depth_limits_m is not None:
        a, b = sc.depth_limits_m
        handles.append(Line2D([], [], color="k", ls="--", lw=0.9,
                              label=f"depth limits {a:g} to {b:g} m"))
    if handles:
        ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.8)


def plot_depth(ax: Any, result: EpisodeResult, *, max_columns: int = 400,
               rows: int = 240) -> dict[str, Any]:
    """Depth profile along the track: depth increasing downwards, equal scales.

    Behind the path, in grey, the obstacles cut by the vertical section that follows the
    vehicle's track, each where it was when the vehicle passed (so a moving obstacle appears
    where the vehicle met it), and dashed the planning envelopes it cuts (an obstacle passed
    beside within the safety distance shows only as its dashed outline). Depth limits are
    dashed black; the sea surface is the blue line at 0.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    result : EpisodeResult
        A 3-D run.
    max_columns, rows : int
        Resolution of the obstacle section.

    Returns
    -------
    dict
        ``path`` (LineCollection), ``section`` (the obstacles cut, a filled QuadContourSet, or
        None), ``planning`` (the planning envelopes cut, dashed, or None), ``limits`` (list of
        Line2D), ``passes`` (:class:`~fluidnav.viz.marks.Pass`: each obstacle cut, and
        whether the vehicle passed over or under it) and ``labels`` (their names).
    """
    from matplotlib.collections import LineCollection

    s = along_track(result)
    z = result.position[:, 2]
    total = max(float(s[-1]), 1.0)
    section, planning, passes = _depth_section(ax, result, s, z, max_columns, rows, total)
    pts = np.stack([s, z], axis=-1)
    segs, colors = _mode_segments(pts, np.asarray(result.mode))
    path = LineCollection(list(segs), colors=colors, linewidths=2.0, zorder=4,
                          capstyle="round", joinstyle="round")
    ax.add_collection(path)
    limits = _depth_marks(ax, result, s)
    compressed = _depth_view(ax, result, z, total)
    labels = label_passes(ax, passes)
    _depth_legend(ax, result, section, planning)
    ax.set_xlabel("distance along track (m)")
    ax.set_ylabel("depth z (m)")
    ax.set_title("depth profile (vertical section along the track" +
                 ("; depth compressed to show the depth limits)" if compressed else ")"),
                 fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    return {"path": path, "section": section, "planning": planning, "limits": limits,
            "passes": passes, "labels": labels}


# -- the time series ------------------------------------------------------------------------


def plot_timeseries(axes: Sequence[Any], result: EpisodeResult) -> dict[str, list[Any]]:
    """Heading, pitch, yaw rate, pitch rate and clearance against time.

    The vehicle's limits are dashed at +-limit, the clearance has its zero line, and every
    ``evade`` interval is shaded in every panel.

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes
        Five axes for a 3-D run (heading, pitch, yaw rate, pitch rate, clearance), three for a
        2-D run (heading, yaw rate, clearance).
    result : EpisodeResult

    Returns
    -------
    dict
        ``lines`` (the data lines), ``limits`` (dashed limit lines), ``shading`` (one
        axvspan per evade interval per panel), ``zero`` (the clearance zero line),
        ``clearance`` (:func:`~fluidnav.viz.marks.draw_clearance_marks`: the safety margin
        and the nearest obstacle's name).
    """
    veh = result.scenario.vehicle
    t = result.t
    clear = np.where(np.isfinite(result.clearance), result.clearance, np.nan)
    panels: list[tuple[str, Any, Any, float | None]] = [
        ("heading ψ (deg)", *_heading_deg(t, result.psi), None),
    ]
    if result.dims == 3:
        panels.append(("pitch θ (deg)", t, np.degrees(result.theta), math.degrees(veh.max_pitch)))
    panels.append(("yaw rate r (deg/s)", t, np.degrees(result.r),
                   math.degrees(veh.max_yaw_rate)))
    if result.dims == 3:
        panels.append(("pitch rate q (deg/s)", t, np.degrees(result.q),
                       math.degrees(veh.max_pitch_rate)))
    panels.append(("clearance (m)", t, clear, None))
    if len(axes) != len(panels):
        raise ValueError(f"plot_timeseries: needs {len(panels)} axes for a {result.dims}-D run,"
                         f" got {len(axes)}")
    out: dict[str, list[Any]] = {"lines": [], "limits": [], "shading": [], "zero": []}
    intervals = evade_intervals(result)
    for ax, (label, x, y, lim) in zip(axes, panels, strict=True):
        (ln,) = ax.plot(x, y, lw=1.2, color="k")
        out["lines"].append(ln)
        if lim is not None:
            for sgn in (1.0, -1.0):
                lline = ax.axhline(sgn * lim, ls="--", lw=0.9, color="#d62728")
                lline.set_gid(GID_LIMIT)
                out["limits"].append(lline)
            ymax = max(1.15 * lim, float(np.nanmax(np.abs(y))) * 1.05 if np.any(
                np.isfinite(y)) else 0.0)
            ax.set_ylim(-ymax, ymax)
        if label.startswith("clearance"):
            z = ax.axhline(0.0, lw=1.0, color="#d62728")
            z.set_gid(GID_ZERO)
            out["zero"].append(z)
            out["clearance"] = draw_clearance_marks(ax, result)  # type: ignore[assignment]
            if np.any(np.isfinite(clear)):
                top = max(float(np.nanmax(clear)), result.scenario.planner.safety_margin_m)
                ax.set_ylim(min(0.0, float(np.nanmin(clear))) - 0.1 * max(top, 1.0),
                            1.05 * max(top, 1.0))
        for a, b in intervals:
            sh = ax.axvspan(a, b, color=EVADE_SHADE, alpha=EVADE_ALPHA, lw=0)
            sh.set_gid(GID_EVADE)
            out["shading"].append(sh)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3, alpha=0.5)
        t0, t1 = float(t[0]), float(t[-1])
        ax.set_xlim(t0, t1) if t1 > t0 else ax.set_xlim(t0 - 0.5, t0 + 0.5)
    axes[-1].set_xlabel("time (s)")
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    return out
