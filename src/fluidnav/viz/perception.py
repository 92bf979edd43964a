"""What the sonar's perception made of the world: ``perception.png`` of a run with the sonar.

Two panels:

- **plan view** (north up): the true centres of the obstacles over the run (grey lines), the
  estimated positions of the confirmed tracks (coloured dots, one colour per track; a moving
  track's dots joined), the vehicle's path, and the sonar's fan with the recorded returns of
  a few pings (every ``fan_every_s``; red crosses: clutter);
- **velocity estimation error against time**: ``|v_estimated - v_true|`` of each track that
  stands for a moving obstacle (solid), with the filter's own standard deviation
  ``sigma_velocity`` (dashed), while the planner was given it as moving.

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
    sc = result.scenario
    for o in sc.obstacles:  # the truth
        live = obstacle_exists(o, result.t)
        c = obstacle_centers(o, result.t[live])
        if len(c):
            ax.plot(c[:, 1], c[:, 0], color="0.55", lw=2.5 if o.is_moving else 0, alpha=0.7,
                    marker=None if o.is_moving else "s", ms=6)
    ax.plot(result.position[:, 1], result.position[:, 0], color="k", lw=1.2, label="vehicle")
    s = sc.sensor
    half = 0.5 * float(getattr(s, "horizontal_fov", math.pi))
    cmap = plt.get_cmap("tab10")
    for n, tid in enumerate(np.unique(rec.track)):
        m = rec.track == tid
        col = cmap(n % 10)
        ax.plot(rec.position[m, 1], rec.position[m, 0], ".", ms=2, color=col)
        mv = m & rec.moving
        if mv.any():
            ax.plot(rec.position[mv, 1], rec.position[mv, 0], "-", lw=0.8, color=col)
    if len(rec.return_t):
        for t in np.arange(0.0, float(result.t[-1]) + 1e-9, fan_every_s):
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
    err = rec.velocity_error()
    moving_truth = np.linalg.norm(np.nan_to_num(rec.true_velocity), axis=1) > 0
    drawn = 0
    for n, tid in enumerate(np.unique(rec.track)):
        m = (rec.track == tid) & rec.moving & moving_truth
        if not m.any():
            continue
        col = cmap(n % 10)
        axv.plot(rec.t[m], err[m], "-", color=col, lw=1.0, label=f"track {tid}")
        axv.plot(rec.t[m], rec.sigma_velocity[m], "--", color=col, lw=0.8)
        drawn += 1
    if drawn:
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
