"""The picture of one episode: 3-D view, plan view, depth profile and time series.

Every function here draws with matplotlib, which is imported inside the functions only (importing
:mod:`fluidnav` never loads it). The library functions take the axes to draw into and return what
they drew; :func:`plot_episode` composes them into one figure and :func:`save_trajectory_png`
writes it with the Agg backend. None of them calls ``show()``.

Conventions of every picture (NED world frame, SPEC 0):

- the plan view is drawn as a chart: EAST (``y``) to the right, NORTH (``x``) up;
- depth (``z``) grows downwards: every depth axis is inverted;
- the 3-D view plots (east, north, depth) with the depth axis inverted, so up is up;
- geometry is drawn with equal scales on its axes.

The helpers that build obstacle outlines and surfaces (:func:`envelope_surface`,
:func:`envelope_outline`, :func:`obstacle_centers`) are pure numpy and are shared by the
animation, the flow-field picture and the report.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..geometry import FloatArray
from ..obstacles import Obstacle

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = [
    "MODE_COLORS",
    "envelope_surface",
    "envelope_outline",
    "envelope_extent",
    "obstacle_centers",
    "obstacle_exists",
    "obstacle_names",
    "closest_approach_times",
    "evade_intervals",
    "along_track",
    "draw_obstacles_3d",
    "draw_obstacles_plan",
    "plot_3d",
    "plot_plan",
    "plot_depth",
    "plot_timeseries",
    "plot_episode",
    "save_trajectory_png",
]

#: Colour of the path in each guidance mode.
MODE_COLORS = {"track": "#1f77b4", "evade": "#d62728", "recover": "#2ca02c"}
OBSTACLE_COLOR = "#7f7f7f"
MOVING_COLOR = "#9467bd"
EVADE_SHADE = "#d62728"
EVADE_ALPHA = 0.13
GID_EVADE = "evade"
GID_LIMIT = "limit"
GID_ZERO = "zero"
GID_OBSTACLE = "obstacle"


def _agg() -> Any:
    """Select the Agg backend (no window) and return ``matplotlib.pyplot``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# -- geometry of the obstacles (numpy only) -------------------------------------------------


def _spow(x: FloatArray, p: FloatArray | float) -> FloatArray:
    """Signed power ``sign(x) |x|^p``."""
    return np.sign(x) * np.abs(x) ** p


def envelope_surface(
    obstacle: Obstacle, center: Sequence[float] | FloatArray | None = None, *,
    n_u: int = 40, n_v: int = 21,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Points on a 3-D superquadric envelope, as a parametric grid.

    A point ``w`` of the unit sphere maps to ``X_i = s_i sign(w_i) |w_i|^(1/e_i)`` in the
    obstacle frame, which satisfies ``Gamma(X) = sum w_i^2 = 1`` for any exponents; then
    ``P = c + R X``.

    Parameters
    ----------
    obstacle : Obstacle
        A 3-D obstacle.
    center : (3,) array_like, optional
        Where to put the centre (default: its centre at ``t = 0``).
    n_u, n_v : int
        Samples in longitude and latitude.

    Returns
    -------
    x, y, z : ndarray, shape (n_v, n_u)
        North, east and depth of the surface points, m.

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> x, y, z = envelope_surface(sphere((0.0, 0.0, 0.0), 2.0), n_u=8, n_v=5)
    >>> bool(np.allclose(np.sqrt(x**2 + y**2 + z**2), 2.0))
    True
    """
    if obstacle.dim != 3:
        raise ValueError(f"envelope_surface: needs a 3-D obstacle, got {obstacle.dim}-D")
    c = np.asarray(obstacle.center if center is None else center, dtype=np.float64)
    u = np.linspace(-math.pi, math.pi, n_u)
    v = np.linspace(-math.pi / 2, math.pi / 2, n_v)
    uu, vv = np.meshgrid(u, v)
    w = np.stack([np.cos(vv) * np.cos(uu), np.cos(vv) * np.sin(uu), np.sin(vv)], axis=-1)
    axes = np.asarray(obstacle.semi_axes)
    exps = np.asarray(obstacle.exponents)
    local = axes * _spow(w, 1.0 / exps)
    world = local @ obstacle.rotation.T + c
    return world[..., 0], world[..., 1], world[..., 2]


def envelope_outline(
    obstacle: Obstacle, center: Sequence[float] | FloatArray | None = None, *, n: int = 96
) -> FloatArray:
    """Closed outline of an obstacle in the horizontal plane, as (north, east) points.

    In 2-D, the envelope itself (``X_i = s_i sign(w_i)|w_i|^(1/e_i)`` on the unit circle). In
    3-D, the outline of its projection on the horizontal plane (the convex hull of surface
    points: a superquadric with exponents >= 0.5 is convex).

    Parameters
    ----------
    obstacle : Obstacle
    center : (D,) array_like, optional
        Where to put the centre (default: its centre at ``t = 0``).
    n : int
        Samples along the outline (3-D: in longitude).

    Returns
    -------
    ndarray, shape (m, 2)
        North and east of the outline, closed (the last point repeats the first).
    """
    c = np.asarray(obstacle.center if center is None else center, dtype=np.float64)
    if obstacle.dim == 2:
        u = np.linspace(-math.pi, math.pi, n)
        w = np.stack([np.cos(u), np.sin(u)], axis=-1)
        local = np.asarray(obstacle.semi_axes) * _spow(w, 1.0 / np.asarray(obstacle.exponents))
        pts = local @ obstacle.rotation.T + c
        pts[-1] = pts[0]
        return np.asarray(pts)
    from scipy.spatial import ConvexHull

    x, y, _ = envelope_surface(obstacle, c, n_u=n, n_v=max(9, n // 3) | 1)
    pts = np.stack([x.ravel(), y.ravel()], axis=-1)
    hull = ConvexHull(pts)
    ring = pts[hull.vertices]
    return np.asarray(np.vstack([ring, ring[:1]]))


def envelope_extent(obstacle: Obstacle) -> tuple[FloatArray, FloatArray]:
    """Axis-aligned bounds of an envelope about its centre, world axes: ``(lo, hi)``, (D,) each.

    Exact (the semi-axes) for an unrotated envelope; from a dense surface mesh otherwise.
    """
    axes = np.asarray(obstacle.semi_axes, dtype=np.float64)
    if np.allclose(obstacle.rotation, np.eye(obstacle.dim)):
        return -axes, axes.copy()
    if obstacle.dim == 2:
        pts = envelope_outline(obstacle, np.zeros(2), n=256)
    else:
        x, y, z = envelope_surface(obstacle, np.zeros(3), n_u=96, n_v=49)
        pts = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=-1)
    return np.asarray(pts.min(axis=0)), np.asarray(pts.max(axis=0))


def obstacle_centers(obstacle: Obstacle, times: Any) -> FloatArray:
    """Centre of ``obstacle`` at each of ``times`` (s), vectorised: (n,) -> (n, D)."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if obstacle.trajectory is None:
        return np.asarray(obstacle.center) + np.outer(t, np.asarray(obstacle.velocity))
    tr = np.asarray(obstacle.trajectory)
    return np.stack([np.interp(t, tr[:, 0], tr[:, 1 + i]) for i in range(obstacle.dim)], axis=-1)


def obstacle_exists(obstacle: Obstacle, times: Any) -> np.ndarray:
    """Whether ``obstacle`` exists at each of ``times`` (s): (n,) bool."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if obstacle.appear_at is None:
        return np.ones(t.shape, dtype=bool)
    return np.asarray(t >= obstacle.appear_at)


def obstacle_names(obstacles: Sequence[Obstacle]) -> list[str]:
    """The name of each obstacle as files and messages use it (``id`` or ``obstacle<k>``)."""
    return [o.id or f"obstacle{k}" for k, o in enumerate(obstacles)]


def closest_approach_times(result: EpisodeResult) -> FloatArray:
    """For each obstacle of the scenario, the time (s) the vehicle came closest to it.

    Among the samples where the obstacle was the nearest one, the one of least clearance;
    otherwise the sample of least distance to its centre while it existed; an obstacle that
    never existed during the run gets its appearance time.
    """
    obstacles = result.scenario.obstacles
    out = np.empty(len(obstacles))
    t = result.t
    clear = np.where(np.isfinite(result.clearance), result.clearance, np.inf)
    for k, o in enumerate(obstacles):
        mine = np.asarray(result.nearest) == k
        if np.any(mine & np.isfinite(clear)):
            idx = np.flatnonzero(mine)
            out[k] = t[idx[np.argmin(clear[idx])]]
            continue
        exists = obstacle_exists(o, t)
        if not np.any(exists):
            out[k] = float(o.appear_at) if o.appear_at is not None else float(t[-1])
            continue
        d = np.linalg.norm(result.position - obstacle_centers(o, t), axis=-1)
        d = np.where(exists, d, np.inf)
        out[k] = t[int(np.argmin(d))]
    return out


def evade_intervals(result: EpisodeResult) -> list[tuple[float, float]]:
    """Contiguous time intervals (s) in mode ``evade``, as ``(start, end)`` pairs."""
    ev = np.asarray(result.mode) == "evade"
    if not np.any(ev):
        return []
    t = result.t
    d = np.diff(np.concatenate([[False], ev, [False]]).astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    return [(float(t[a]), float(t[b]) + dt) for a, b in zip(starts, ends, strict=True)]


def along_track(result: EpisodeResult) -> FloatArray:
    """Distance travelled along the path at each sample, m (0 at the start)."""
    steps = np.linalg.norm(np.diff(result.position, axis=0), axis=-1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def _mode_segments(points: FloatArray, mode: np.ndarray) -> tuple[FloatArray, list[str]]:
    """Segments between consecutive points and the colour of the mode at their start.

    A single sample gives one segment of zero length (so that there is something to draw).
    """
    if len(points) < 2:
        return np.stack([points[:1], points[:1]], axis=1), [MODE_COLORS.get(str(m), "k")
                                                             for m in mode[:1]]
    segs = np.stack([points[:-1], points[1:]], axis=1)
    colors = [MODE_COLORS.get(str(m), "k") for m in mode[:-1]]
    return segs, colors


def _summary(result: EpisodeResult) -> str:
    """One line: time, path length and least clearance."""
    length = float(along_track(result)[-1])
    clear = result.clearance[np.isfinite(result.clearance)]
    parts = [f"t = {result.t[-1]:.1f} s", f"path {length:.1f} m"]
    if clear.size:
        parts.append(f"min clearance {float(np.min(clear)):.2f} m")
    n_ev = len(evade_intervals(result))
    if n_ev:
        parts.append(f"{n_ev} evasion{'s' if n_ev > 1 else ''}")
    return ", ".join(parts)


def _title(result: EpisodeResult) -> str:
    return f"{result.scenario.name}: {result.status}"


def _grow_distance(result: EpisodeResult) -> float:
    sc = result.scenario
    return float(sc.vehicle.radius_m + sc.planner.safety_margin_m)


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


def _scene_box(result: EpisodeResult, times: FloatArray | None = None) -> tuple[FloatArray,
                                                                                 FloatArray]:
    """North-east(-down) bounds of the path, start, goal, waypoints, the obstacles where they
    are drawn and the tracks of the moving ones."""
    sc = result.scenario
    pts = [result.position, np.asarray([sc.start]), np.asarray([sc.goal])]
    if sc.waypoints:
        pts.append(np.asarray(sc.waypoints))
    if times is None:
        times = closest_approach_times(result)
    for o in sc.obstacles:  # the tracks of moving obstacles
        if o.is_moving:
            ex = obstacle_exists(o, result.t)
            if np.any(ex):
                pts.append(obstacle_centers(o, result.t[ex]))
    lo = np.min(np.vstack(pts), axis=0)
    hi = np.max(np.vstack(pts), axis=0)
    for o, tk in zip(sc.obstacles, times, strict=True):
        c = obstacle_centers(o, [tk])[0]
        elo, ehi = envelope_extent(o)
        lo = np.minimum(lo, c + elo)
        hi = np.maximum(hi, c + ehi)
    return lo, hi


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
    envelopes dashed), the path coloured by mode, start, goal and waypoints.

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
        ``markers`` (list of artists).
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
    start, goal = np.asarray(sc.start), np.asarray(sc.goal)
    markers = [
        ax.plot(start[1], start[0], "o", color="k", ms=5, zorder=6)[0],
        ax.plot(goal[1], goal[0], "*", color="gold", mec="k", ms=12, zorder=6)[0],
    ]
    if sc.waypoints:
        w = np.asarray(sc.waypoints)
        markers.append(ax.plot(w[:, 1], w[:, 0], "D", color="w", mec="k", ms=5, zorder=6)[0])
    lo, hi = _scene_box(result, times)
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
        ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.8)
    return {"obstacles": patches, "path": path, "tracks": tracks, "markers": markers}


# -- the depth profile ----------------------------------------------------------------------


def _section_gamma(
    obstacles: Sequence[Obstacle], north: FloatArray, east: FloatArray, times: FloatArray,
    depth: FloatArray,
) -> FloatArray | None:
    """Least Gamma over the obstacles on the vertical section along a track.

    Column ``j`` is the vertical line through ``(north[j], east[j])`` at time ``times[j]``,
    sampled at ``depth``; returns (len(depth), len(north)) or None when no obstacle reaches it.
    """
    best: FloatArray | None = None
    horiz = np.stack([north, east], axis=-1)
    for o in obstacles:
        c = obstacle_centers(o, times)
        ex = obstacle_exists(o, times)
        near = ex & (np.linalg.norm(horiz - c[:, :2], axis=-1) < o.bounding_radius)
        if not np.any(near):
            continue
        pts = np.empty((depth.size, north.size, 3))
        pts[..., 0] = north - c[:, 0]
        pts[..., 1] = east - c[:, 1]
        pts[..., 2] = depth[:, None] - c[:, 2]
        local = pts @ o.rotation
        gam = np.sum(
            np.abs(local / np.asarray(o.semi_axes)) ** (2.0 * np.asarray(o.exponents)), axis=-1
        )
        gam = np.where(ex[None, :], gam, np.inf)
        best = gam if best is None else np.minimum(best, gam)
    return best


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
        Line2D).
    """
    from matplotlib.collections import LineCollection

    sc = result.scenario
    s = along_track(result)
    z = result.position[:, 2]
    total = max(float(s[-1]), 1.0)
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
    pts = np.stack([s, z], axis=-1)
    segs, colors = _mode_segments(pts, np.asarray(result.mode))
    path = LineCollection(list(segs), colors=colors, linewidths=2.0, zorder=4,
                          capstyle="round", joinstyle="round")
    ax.add_collection(path)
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
    ax.ignore_existing_data_limits = True  # the section grid is larger than the view
    zlo, zhi = float(z.min()) - 3.0, float(z.max()) + 3.0
    reach = max(15.0, 0.5 * float(np.ptp(z)))
    for zl in sc.depth_limits_m or ():
        if zlo - reach <= zl <= zhi + reach:  # near limits in view; the legend names both
            zlo, zhi = min(zlo, zl - 1.0), max(zhi, zl + 1.0)
    ax.update_datalim([(0.0, zlo), (total, zhi)])
    ax.use_sticky_edges = False  # contour sets would pin the limits to the section grid
    ax.margins(x=0.02, y=0.0)
    ax.autoscale_view()
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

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
    ax.set_xlabel("distance along track (m)")
    ax.set_ylabel("depth z (m)")
    ax.set_title("depth profile (vertical section along the track)", fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    return {"path": path, "section": section, "planning": planning, "limits": limits}


# -- the time series ------------------------------------------------------------------------


def _heading_deg(t: FloatArray, psi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Heading in degrees, continuous about its circular mean, with NaN breaks at wraps.

    Returns the times and the headings (each one longer per break).
    """
    mean = math.atan2(float(np.mean(np.sin(psi))), float(np.mean(np.cos(psi))))
    rel = (psi - mean + math.pi) % (2.0 * math.pi) - math.pi
    deg = np.degrees(rel + mean)
    jumps = np.flatnonzero(np.abs(np.diff(deg)) > 180.0)
    if jumps.size:
        deg = np.insert(deg, jumps + 1, np.nan)
        t = np.insert(np.asarray(t, dtype=np.float64), jumps + 1, np.nan)
    return np.asarray(t), np.asarray(deg)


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
        axvspan per evade interval per panel), ``zero`` (the clearance zero line).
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
            if np.any(np.isfinite(clear)):
                top = float(np.nanmax(clear))
                ax.set_ylim(min(0.0, float(np.nanmin(clear))) - 0.05 * max(top, 1.0),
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


# -- the figure -----------------------------------------------------------------------------


def plot_episode(result: EpisodeResult, *, fig: Any = None) -> Any:
    """The whole picture of one run, in one figure.

    3-D runs: a 3-D view, a plan view, a depth profile and five time series (heading, pitch, yaw
    rate, pitch rate, clearance). 2-D runs: a plan view and three time series (heading, yaw
    rate, clearance). The title carries the scenario's name and the run's status.

    Parameters
    ----------
    result : EpisodeResult
    fig : matplotlib.figure.Figure, optional
        Draw into this (empty) figure; by default a new one (not managed by pyplot).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    three = result.dims == 3
    if fig is None:
        fig = Figure(figsize=(17.0, 10.0) if three else (14.0, 7.5))
    times = closest_approach_times(result)
    if three:
        outer = fig.add_gridspec(1, 2, width_ratios=[2.15, 0.85], left=0.045, right=0.985,
                                 bottom=0.06, top=0.9, wspace=0.12)
        geo = outer[0].subgridspec(2, 2, height_ratios=[3.0, 1.25], hspace=0.22, wspace=0.16)
        right = outer[1].subgridspec(5, 1, hspace=0.12)
        ax3 = fig.add_subplot(geo[0, 0], projection="3d")
        axp = fig.add_subplot(geo[0, 1])
        axd = fig.add_subplot(geo[1, :])
        ts0 = fig.add_subplot(right[0])
        ts = [ts0] + [fig.add_subplot(right[i], sharex=ts0) for i in range(1, 5)]
        plot_3d(ax3, result, times=times)
        plot_plan(axp, result, times=times)
        plot_depth(axd, result)
    else:
        gs = fig.add_gridspec(3, 2, width_ratios=[1.25, 1.0], left=0.06, right=0.985,
                              bottom=0.08, top=0.88, wspace=0.2, hspace=0.12)
        axp = fig.add_subplot(gs[:, 0])
        ts0 = fig.add_subplot(gs[0, 1])
        ts = [ts0] + [fig.add_subplot(gs[i, 1], sharex=ts0) for i in range(1, 3)]
        plot_plan(axp, result, times=times)
    plot_timeseries(ts, result)
    ts[0].set_title("evade intervals shaded; vehicle limits dashed" if evade_intervals(result)
                    else "no evasion; vehicle limits dashed", fontsize=9)
    fig.suptitle(_title(result), fontsize=14, fontweight="bold", y=0.985)
    fig.text(0.5, 0.935, _summary(result), ha="center", fontsize=10)
    return fig


def save_trajectory_png(result: EpisodeResult, path: str | Path, *, dpi: int = 100) -> Path:
    """Draw :func:`plot_episode` and write it as a PNG (Agg backend).

    Parameters
    ----------
    result : EpisodeResult
    path : str or Path
        The file to write (``trajectory.png`` in a run directory).
    dpi : int
        Resolution.

    Returns
    -------
    Path
        ``path``.
    """
    _agg()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    path = Path(path)
    fig = plot_episode(result)
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=dpi)
    return path
