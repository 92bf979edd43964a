"""The interfered flow in a plane through a scene: streamlines and obstacle sections.

This is the picture of the paper's figures 5 to 7: the field ``ubar`` the planner follows
(SPEC 3), evaluated with the scenario's planner parameters around the planning envelopes (the
obstacles grown by the vehicle's radius plus the safety margin) that exist at ``time_s``,
moved to where they are then. In a plane through a 3-D scene the streamlines follow the
in-plane components of the 3-D flow. The ocean current, when the scenario has one, is drawn
over it as arrows (its in-plane components at ``time_s``). Each obstacle's true envelope
(``Gamma = 1``) is drawn solid and filled, its planning envelope dashed.

Planes: ``z=<m>`` (horizontal, at that depth: east right, north up), ``x=<m>`` (vertical, at
that north: east right, depth down), ``y=<m>`` (vertical, at that east: north right, depth
down). A 2-D scene has only its own plane: it is drawn whole, whatever plane is given (the plane
string is still checked).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ScenarioError
from ..flow import ubar
from ..geometry import FloatArray
from ..obstacles import ObstacleSet
from .currents import draw_current
from .shapes import envelope_extent, obstacle_centers, obstacle_names
from .style import MOVING_COLOR, OBSTACLE_COLOR, _agg

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = [
    "Plane", "default_plane", "parse_plane", "field_grid", "plot_field",
    "save_field_png",
]

_PLANE = re.compile(r"^\s*([xyzXYZ])\s*=\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*$")
_AXIS = {"x": 0, "y": 1, "z": 2}
_LABEL = {0: "north x (m)", 1: "east y (m)", 2: "depth z (m)"}
GID_ENVELOPE = "envelope"
GID_PLANNING = "planning-envelope"


@dataclass(frozen=True, slots=True)
class Plane:
    """A plane of constant ``axis`` (0 north, 1 east, 2 depth) at ``value`` metres.

    ``horizontal`` and ``vertical`` are the world axes drawn across and up the picture.
    """

    axis: int
    value: float

    @property
    def horizontal(self) -> int:
        """World axis drawn left to right: east, except in a ``y=`` plane (north)."""
        return 0 if self.axis == 1 else 1

    @property
    def vertical(self) -> int:
        """World axis drawn bottom to top (depth, drawn downwards, in vertical planes)."""
        return 0 if self.axis == 2 else 2

    @property
    def label(self) -> str:
        """``z=10`` and the like."""
        return f"{'xyz'[self.axis]}={self.value:g}"


def default_plane(scenario: Scenario) -> Plane:
    """The horizontal plane through the start (a 2-D scene's own plane)."""
    return Plane(2, float(scenario.start[2]) if scenario.dims == 3 else 0.0)


def parse_plane(plane: str | Plane) -> Plane:
    """Parse ``x=<m>``, ``y=<m>`` or ``z=<m>``.

    Examples
    --------
    >>> parse_plane("z=10")
    Plane(axis=2, value=10.0)
    >>> parse_plane("w=3")
    Traceback (most recent call last):
    ...
    fluidnav.errors.ScenarioError: plane: expected x=<m>, y=<m> or z=<m>, got 'w=3'
    """
    if isinstance(plane, Plane):
        return plane
    m = _PLANE.match(str(plane))
    if m is None:
        raise ScenarioError(f"plane: expected x=<m>, y=<m> or z=<m>, got {str(plane)!r}")
    value = float(m.group(2))
    if not math.isfinite(value):
        raise ScenarioError(f"plane: expected a finite distance, got {str(plane)!r}")
    return Plane(_AXIS[m.group(1).lower()], value)


def _extent(scenario: Scenario, plane: Plane, time_s: float, grow: float) -> tuple[
        FloatArray, FloatArray]:
    """Bounds (D,) of the scene at ``time_s``: start, goal, waypoints, existing obstacles."""
    pts = [np.asarray([scenario.start, scenario.goal], dtype=np.float64)]
    if scenario.waypoints:
        pts.append(np.asarray(scenario.waypoints, dtype=np.float64))
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    for o in scenario.obstacles:
        if not o.exists_at(time_s):
            continue
        c = obstacle_centers(o, [time_s])[0]
        elo, ehi = envelope_extent(o.grown(grow))
        lo, hi = np.minimum(lo, c + elo), np.maximum(hi, c + ehi)
    span = float(np.max((hi - lo)[: min(2, scenario.dims)]))
    pad = 0.08 * max(span, 1.0)
    lo, hi = lo - pad, hi + pad
    if scenario.dims == 3:
        # nothing to see far above the sea surface (an obstacle may stand out of the water)
        lo[2] = max(lo[2], min(0.0, float(allp[:, 2].min())) - 0.04 * max(span, 1.0))
    if scenario.dims == 3 and plane.vertical == 2:
        # a vertical plane: give the depth at least a third of the horizontal span
        h = hi[plane.horizontal] - lo[plane.horizontal]
        need = max(0.0, h / 3.0 - (hi[2] - lo[2]))
        # grow downwards rather than above the sea surface
        up = min(need / 2.0, max(0.0, lo[2] - min(0.0, allp[:, 2].min())))
        lo[2] -= up
        hi[2] += need - up
    return lo, hi


def field_grid(
    scenario: Scenario, plane: str | Plane | None = None, *, time_s: float = 0.0,
    resolution: int = 160,
) -> dict[str, Any]:
    """The flow on an even grid in a plane: what :func:`plot_field` draws.

    Parameters
    ----------
    scenario : Scenario
    plane : str or Plane, optional
        ``x=<m>``, ``y=<m>`` or ``z=<m>`` (2-D scenes: their plane); default
        :func:`default_plane`, the horizontal plane through the start.
    time_s : float
        When (s): obstacles that exist then, where they are then.
    resolution : int
        Grid points along the longer side (>= 8).

    Returns
    -------
    dict
        ``plane`` (Plane), ``h``, ``v`` (1-D grid coordinates, m), ``points`` (nv, nh, D),
        ``flow`` (nv, nh, D) m/s, ``inside`` (nv, nh) bool (in a planning envelope),
        ``planning`` (list of the grown, existing obstacles), ``existing`` (their indices in
        ``scenario.obstacles``).
    """
    if not (isinstance(resolution, int) and resolution >= 8):
        raise ScenarioError(f"resolution: must be a whole number >= 8, got {resolution!r}")
    if not math.isfinite(float(time_s)):
        raise ScenarioError(f"time_s: must be finite, got {time_s}")
    pl = default_plane(scenario) if plane is None else parse_plane(plane)
    if scenario.dims == 2:
        pl = Plane(2, 0.0)  # a 2-D scene has only its own plane: any plane given is ignored
    grow = float(scenario.vehicle.radius_m + scenario.planner.safety_margin_m)
    lo, hi = _extent(scenario, pl, time_s, grow)
    ih, iv = pl.horizontal, pl.vertical
    step = max(hi[ih] - lo[ih], hi[iv] - lo[iv]) / (resolution - 1)
    nh = max(8, int(math.ceil((hi[ih] - lo[ih]) / step)) + 1)
    nv = max(8, int(math.ceil((hi[iv] - lo[iv]) / step)) + 1)
    h = lo[ih] + step * np.arange(nh)
    v = lo[iv] + step * np.arange(nv)
    d = scenario.dims
    pts = np.empty((nv, nh, d))
    pts[..., ih] = h[None, :]
    pts[..., iv] = v[:, None]
    if d == 3:
        pts[..., pl.axis] = pl.value
    existing = [k for k, o in enumerate(scenario.obstacles) if o.exists_at(time_s)]
    planning = [scenario.obstacles[k].grown(grow) for k in existing]
    oset = ObstacleSet.from_obstacles(planning, time_s, dim=d)
    flow = ubar(pts, np.asarray(scenario.goal, dtype=np.float64), oset, scenario.flow_params)
    if len(oset):
        inside = np.min(oset.gamma(pts), axis=-1) < 1.0
    else:
        inside = np.zeros((nv, nh), dtype=bool)
    return {"plane": pl, "h": h, "v": v, "points": pts, "flow": flow, "inside": inside,
            "planning": planning, "existing": existing}


def plot_field(
    scenario: Scenario, plane: str | Plane | None = None, *, time_s: float = 0.0, ax: Any = None,
    resolution: int = 160, density: float = 1.6, colorbar: bool = True,
) -> Any:
    """Streamlines of the interfered flow in a plane, with the obstacle sections.

    Parameters
    ----------
    scenario : Scenario
    plane : str or Plane, optional
        ``x=<m>``, ``y=<m>`` or ``z=<m>``; default: the horizontal plane through the start.
        A 2-D scene is drawn whole.
    time_s : float
        When (s): obstacles that exist then, moved to where they are then.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure's axes).
    resolution : int
        Grid points along the longer side.
    density : float
        Streamline density (matplotlib's ``streamplot``).
    colorbar : bool
        Add a colour bar of the in-plane flow speed.

    Returns
    -------
    matplotlib.axes.Axes
        The axes; its collections hold the streamlines (gid ``streamlines``) and one contour
        set per obstacle cut by the plane for the true envelope (gid ``envelope``, plus its
        fill) and for the planning envelope (gid ``planning-envelope``, dashed); the current's
        arrows are the Quiver of gid ``current``.
    """
    grid = field_grid(scenario, plane, time_s=time_s, resolution=resolution)
    pl: Plane = grid["plane"]
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(9.0, 7.0)).add_subplot(1, 1, 1)
    ih, iv = pl.horizontal, pl.vertical
    h, v, pts, flow = grid["h"], grid["v"], grid["points"], grid["flow"]
    mask = grid["inside"]
    u_h = np.ma.masked_where(mask, flow[..., ih])
    u_v = np.ma.masked_where(mask, flow[..., iv])
    speed = np.ma.masked_where(mask, np.hypot(flow[..., ih], flow[..., iv]))
    sp = ax.streamplot(h, v, u_h, u_v, color=speed, cmap="viridis", density=density,
                       linewidth=0.9, arrowsize=0.9, minlength=0.25, zorder=2)
    sp.lines.set_gid("streamlines")
    if colorbar:
        from mpl_toolkits.axes_grid1 import make_axes_locatable

        cax = make_axes_locatable(ax).append_axes("right", size="3.5%", pad=0.12)
        cb = ax.figure.colorbar(sp.lines, cax=cax)
        cb.set_label("in-plane flow speed (m/s)")
    names = obstacle_names(scenario.obstacles)
    for k, grown in zip(grid["existing"], grid["planning"], strict=True):
        o = scenario.obstacles[k]
        g_true = o.gamma(pts, time_s)
        if not np.any(g_true < 1.0) and not np.any(grown.gamma(pts, time_s) < 1.0):
            continue
        color = MOVING_COLOR if o.is_moving else OBSTACLE_COLOR
        fill = ax.contourf(h, v, np.minimum(g_true, 2.0), levels=[0.0, 1.0], colors=[color],
                           alpha=0.55, zorder=3)
        fill.set_gid(GID_ENVELOPE + "-fill")
        line = ax.contour(h, v, g_true, levels=[1.0], colors=["k"], linewidths=1.2, zorder=4)
        line.set_gid(GID_ENVELOPE)
        dash = ax.contour(h, v, grown.gamma(pts, time_s), levels=[1.0], colors=["k"],
                          linewidths=0.9, linestyles="--", zorder=4)
        dash.set_gid(GID_PLANNING)
        c = obstacle_centers(o, [time_s])[0]
        rows, cols = np.nonzero(g_true < 1.0)
        width = 0.0
        if rows.size:
            width = float(max(np.ptp(h[cols]), np.ptp(v[rows])))
        if width >= 0.035 * float(max(h[-1] - h[0], v[-1] - v[0])):  # room for the name
            ax.text(c[ih], c[iv], names[k], ha="center", va="center", fontsize=7, zorder=6,
                    clip_on=True)
        vel = o.velocity_at(time_s)
        vmag = float(np.hypot(vel[ih], vel[iv]))
        if vmag > 1e-9:
            # the obstacle's velocity: from its planning envelope, 10 s of motion long
            unit = np.array([vel[ih], vel[iv]]) / vmag
            tail = np.array([c[ih], c[iv]]) + unit * grown.bounding_radius
            head = tail + unit * max(10.0 * vmag, 0.04 * float(h[-1] - h[0]))
            ax.annotate("", xy=tuple(head), xytext=tuple(tail), zorder=6,
                        arrowprops={"arrowstyle": "-|>", "color": "#d62728", "lw": 1.8})
    draw_current(ax, scenario, ih, iv, (h[0], v[0]), (h[-1], v[-1]), {pl.axis: pl.value},
                 t=float(time_s))
    if scenario.dims == 3 and iv == 2 and v[0] < 0.0 < v[-1]:
        ax.axhline(0.0, color="#1f77b4", lw=1.0, alpha=0.7, zorder=1)
    _mark(ax, scenario, pl)
    ax.set_xlim(h[0], h[-1])
    ax.set_ylim(v[0], v[-1])
    if scenario.dims == 3 and iv == 2:
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_xlabel(_LABEL[ih])
    ax.set_ylabel(_LABEL[iv])
    where = "" if scenario.dims == 2 else f" in the plane {pl.label} m"
    ax.set_title(f"{scenario.name}: interfered flow{where}, t = {float(time_s):g} s",
                 fontsize=11)
    return ax


def _mark(ax: Any, scenario: Scenario, pl: Plane) -> None:
    """Start, waypoints and goal, projected on the plane (hollow when off it)."""
    from matplotlib.lines import Line2D

    ih, iv = pl.horizontal, pl.vertical
    handles = []
    items = [("start", scenario.start, "o", "k", 7)]
    items += [("waypoint", w, "D", "w", 6) for w in scenario.waypoints]
    items.append(("goal", scenario.goal, "*", "gold", 15))
    seen = set()
    for name, point, marker, color, size in items:
        p = np.asarray(point, dtype=np.float64)
        off = abs(p[pl.axis] - pl.value) if scenario.dims == 3 else 0.0
        label = name if off < 0.5 else f"{name} ({off:.1f} m off the plane)"
        ax.plot(p[ih], p[iv], marker, color=color if off < 0.5 else "none", mec="k", ms=size,
                mew=1.2, zorder=7)
        if name not in seen:
            seen.add(name)
            handles.append(Line2D([], [], marker=marker, color=color if off < 0.5 else "none",
                                  mec="k", ls="", ms=size * 0.8, label=label))
    handles += [
        Line2D([], [], color="k", lw=1.2, label="obstacle envelope"),
        Line2D([], [], color="k", lw=0.9, ls="--", label="planning envelope"),
    ]
    from matplotlib.transforms import offset_copy

    # below the x label, whatever the height of the axes
    below = offset_copy(ax.transAxes, fig=ax.figure, y=-34.0, units="points")
    ax.legend(handles=handles, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.0),
              bbox_transform=below, ncol=min(len(handles), 4), frameon=False)


def save_field_png(
    scenario: Scenario, plane: str | Plane | None = None, *, time_s: float = 0.0,
    path: str | Path = "field.png", resolution: int = 160, dpi: int = 120,
) -> Path:
    """Draw :func:`plot_field` into a new figure and write it as a PNG (Agg backend).

    Parameters
    ----------
    scenario : Scenario
    plane : str or Plane, optional
        Default: the horizontal plane through the start.
    time_s : float
    path : str or Path
        The file to write.
    resolution : int
    dpi : int

    Returns
    -------
    Path
        ``path``.
    """
    pl = default_plane(scenario) if plane is None else parse_plane(plane)
    _agg()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.5, 7.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    plot_field(scenario, pl, time_s=time_s, ax=ax, resolution=resolution)
    fig.savefig(Path(path), dpi=dpi, bbox_inches="tight")
    return Path(path)
