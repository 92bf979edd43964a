"""What the sonar's perception made of the world: ``perception.png`` of a run with the sonar.

Two panels:

- **plan view** (north up): the true obstacles as their outlines (grey; a moving one at a
  few instants, every ``fan_every_s``, with the track of its centre), the estimated
  positions of the confirmed tracks (coloured dots, one colour per track; a moving track's
  dots joined) and, at the same instants, their fitted envelopes (a static track's box, a
  moving one's sphere, before they are grown for planning), the vehicle's path, and the
  sonar's fan with the recorded returns of those pings (red crosses: clutter);
- **velocity estimation error against time**: ``|v_estimated - v_true|`` of each track that
  stands for a moving obstacle (solid) at the pings that saw it, with the filter's own
  standard deviation ``sigma_velocity`` (dashed), while the planner was given it as moving;
  gaps where the track coasted unseen or was not reported moving.

Examples
--------
>>> from fluidnav.sensing import SonarConfig
>>> from fluidnav.obstacles import sphere
>>> from fluidnav.sim.config import Scenario
>>> from fluidnav.sim.episode import run_episode
>>> sc = Scenario(obstacles=(sphere((40.0, -12.0, 10.0), 2.0, velocity=(0.0, 0.6, 0.0)),),
...               sensor=SonarConfig(), t_max_s=30.0)
>>> fig = plot_perception(run_episode(sc))
>>> [ax.get_title() for ax in fig.axes]
['plan view: truth (grey) and tracks', 'velocity estimation error']
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import OutputError
from ..geometry import FloatArray
from .shapes import obstacle_centers, obstacle_exists
from .style import _agg

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = ["plot_perception", "save_perception_png"]


def _fan(ax: Any, result: EpisodeResult, t: float, half: float, r_max: float) -> None:
    """The fan's outline at time ``t`` (plan view: x east, y north)."""
    j = int(np.clip(np.searchsorted(result.t, t), 0, len(result.t) - 1))
    p = result.position[j]
    psi = float(result.psi[j])
    a = psi + np.linspace(-half, half, 40)
    north = np.concatenate([[p[0]], p[0] + r_max * np.cos(a), [p[0]]])
    east = np.concatenate([[p[1]], p[1] + r_max * np.sin(a), [p[1]]])
    ax.fill(east, north, color="tab:cyan", alpha=0.08, lw=0)
    ax.plot(east, north, color="tab:cyan", lw=0.6, alpha=0.6)


def _truth(ax: Any, result: EpisodeResult, times: FloatArray) -> None:
    """The true obstacles: each static one's outline, each moving one's outline at
    ``times`` (fainter) and the track of its centre (a grey line)."""
    from .panels import draw_obstacles_plan

    sc = result.scenario
    still = [o for o in sc.obstacles if not o.is_moving]
    if still:
        draw_obstacles_plan(ax, still, labels=False, alpha=0.35)
    for o in sc.obstacles:
        if not o.is_moving:
            continue
        live = obstacle_exists(o, result.t)
        c = obstacle_centers(o, result.t[live])
        if len(c):
            ax.plot(c[:, 1], c[:, 0], color="0.55", lw=1.5, alpha=0.7)
        at = times[obstacle_exists(o, times)]
        if len(at):
            draw_obstacles_plan(ax, [o] * len(at), at, labels=False, alpha=0.15)


def _envelope(ax: Any, centre: FloatArray, half: FloatArray, yaw: float, moving: bool,
              color: Any) -> None:
    """A track's fitted envelope in plan view: its box (turned by ``yaw``) or its sphere."""
    if moving:
        a = np.linspace(0.0, 2.0 * math.pi, 49)
        north, east = centre[0] + half[0] * np.cos(a), centre[1] + half[0] * np.sin(a)
    else:
        u = np.array([-1.0, 1.0, 1.0, -1.0, -1.0]) * half[0]
        v = np.array([-1.0, -1.0, 1.0, 1.0, -1.0]) * half[1]
        c, s = math.cos(yaw), math.sin(yaw)
        north, east = centre[0] + c * u - s * v, centre[1] + s * u + c * v
    ax.plot(east, north, "-", color=color, lw=0.9, alpha=0.9, zorder=4)


def _estimates(ax: Any, rec: Any, times: FloatArray, cmap: Any) -> None:
    """The confirmed tracks: their estimated positions (dots; a moving track's joined) and,
    at ``times``, their fitted envelopes."""
    tracks = np.unique(rec.track)
    for n, tid in enumerate(tracks):
        m = rec.track == tid
        col = cmap(n % 10)
        ax.plot(rec.position[m, 1], rec.position[m, 0], ".", ms=2, color=col)
        mv = m & rec.moving
        if mv.any():
            ax.plot(rec.position[mv, 1], rec.position[mv, 0], "-", lw=0.8, color=col)
    if rec.half is None or not len(rec):
        return
    colour = {int(tid): cmap(n % 10) for n, tid in enumerate(tracks)}
    for t in times:
        near = float(rec.t[np.argmin(np.abs(rec.t - t))])
        if abs(near - t) > 0.5:
            continue
        for k in np.flatnonzero(np.abs(rec.t - near) < 1e-9):
            _envelope(ax, rec.position[k], rec.half[k], float(rec.yaw[k]),
                      bool(rec.moving[k]), colour[int(rec.track[k])])


def _gaps(t: FloatArray, y: FloatArray, show: np.ndarray, step: float) -> tuple[FloatArray,
                                                                                  FloatArray]:
    """``t, y`` with NaN where ``show`` is False and between samples farther apart than
    ``step`` (a line drawn through them has gaps there, not flat stretches)."""
    y = np.where(show, y, np.nan)
    jump = np.flatnonzero(np.diff(t) > step)
    return np.insert(t, jump + 1, np.nan), np.insert(y, jump + 1, np.nan)


def _velocity_errors(axv: Any, rec: Any, cmap: Any, step: float) -> int:
    """``|v_est - v_true|`` of each moving track of a moving obstacle where the pings saw it
    (solid; gaps where it coasted more than half a second or was not reported moving) and
    its ``sigma_v`` (dashed); returns how many tracks were drawn."""
    err = rec.velocity_error()
    moving_truth = np.linalg.norm(np.nan_to_num(rec.true_velocity), axis=1) > 0
    seen = rec.seen if rec.seen is not None else np.ones(len(rec), dtype=bool)
    drawn = 0
    for n, tid in enumerate(np.unique(rec.track)):
        m = (rec.track == tid) & rec.moving & moving_truth
        if not m.any():
            continue
        col = cmap(n % 10)
        last = np.maximum.accumulate(np.where(seen[m], rec.t[m], -np.inf))
        t, e = _gaps(rec.t[m], err[m], rec.t[m] - last <= 0.5, step)  # a few misses: seen
        axv.plot(t, e, "-", color=col, lw=1.0, label=f"track {tid}")
        t, sv = _gaps(rec.t[m], rec.sigma_velocity[m], np.ones(int(m.sum()), dtype=bool), step)
        axv.plot(t, sv, "--", color=col, lw=0.8)
        drawn += 1
    return drawn


def plot_perception(result: EpisodeResult, *, fig: Any = None,
                    fan_every_s: float = 20.0) -> Any:
    """The perception's figure of ``result`` (see the module's docstring).

    Raises
    ------
    OutputError
        The run has no perception record (the ideal sensor).
    """
    rec = result.sensing
    if rec is None:
        raise OutputError("perception.png: the run has no perception record (sensor: ideal)")
    plt = _agg()
    if fig is None:
        fig = plt.figure(figsize=(12, 5.5))
    ax, axv = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.3, 1.0]})
    s = result.scenario.sensor
    times = np.arange(0.0, float(result.t[-1]) + 1e-9, fan_every_s)
    _truth(ax, result, times)
    ax.plot(result.position[:, 1], result.position[:, 0], color="k", lw=1.2, label="vehicle")
    half = 0.5 * float(getattr(s, "horizontal_fov", math.pi))
    cmap = plt.get_cmap("tab10")
    _estimates(ax, rec, times, cmap)
    if len(rec.return_t):
        for t in times:
            _fan(ax, result, float(t), half, float(s.range_m))
            k = np.flatnonzero(np.abs(rec.return_t - rec.return_t[
                np.argmin(np.abs(rec.return_t - t))]) < 1e-9)
            pts, clutter = rec.return_position[k], rec.return_obstacle[k] < 0
            ax.plot(pts[~clutter, 1], pts[~clutter, 0], ".", ms=1.5, color="tab:blue")
            ax.plot(pts[clutter, 1], pts[clutter, 0], "x", ms=3, color="tab:red")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y (m)")
    ax.set_ylabel("north x (m)")
    ax.set_title("plan view: truth (grey) and tracks")
    period = float(getattr(s, "period_s", 0.1))
    if _velocity_errors(axv, rec, cmap, 1.5 * period):
        axv.legend(loc="upper right", fontsize=7)
    else:
        axv.text(0.5, 0.5, "no moving obstacle tracked", ha="center", va="center",
                 transform=axv.transAxes)
    axv.set_xlabel("t (s)")
    axv.set_ylabel("|v_est - v_true| (m/s); dashed: sigma_v")
    axv.set_title("velocity estimation error")
    axv.set_ylim(bottom=0.0)
    fig.tight_layout()
    return fig


def save_perception_png(result: EpisodeResult, path: str | Path, *, dpi: int = 100) -> Path:
    """Draw :func:`plot_perception` and write it as a PNG (``perception.png``)."""
    _agg()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    path = Path(path)
    fig = plot_perception(result)
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=dpi)
    return path
