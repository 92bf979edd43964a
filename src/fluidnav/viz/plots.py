"""The picture of one episode: 3-D view, plan view, depth profile and time series.

Every function here draws with matplotlib, which is imported inside the functions only (importing
:mod:`fluidnav` never loads it). The panels (:mod:`.panels`: :func:`plot_3d`, :func:`plot_plan`,
:func:`plot_depth`, :func:`plot_timeseries`) take the axes to draw into and return what they
drew; :func:`plot_episode` composes them into one figure and :func:`save_trajectory_png` writes
it with the Agg backend. None of them calls ``show()``.

Conventions of every picture (NED world frame, SPEC 0):

- the plan view is drawn as a chart: EAST (``y``) to the right, NORTH (``x``) up;
- depth (``z``) grows downwards: every depth axis is inverted;
- the 3-D view plots (east, north, depth) with the depth axis inverted, so up is up;
- geometry is drawn with equal scales on its axes.

The helpers that build obstacle outlines and surfaces (:func:`envelope_surface`,
:func:`envelope_outline`, :func:`obstacle_centers`) are pure numpy, in :mod:`.shapes`, and are
shared by the animation, the flow-field picture and the report; this module re-exports them
with the panels and the colours of :mod:`.style`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from .actuators import has_actuators, plot_actuators
from .panels import (
    draw_obstacles_3d,
    draw_obstacles_plan,
    plot_3d,
    plot_depth,
    plot_plan,
    plot_timeseries,
)
from .shapes import (
    _summary,
    along_track,
    closest_approach_times,
    envelope_extent,
    envelope_outline,
    envelope_surface,
    evade_intervals,
    obstacle_centers,
    obstacle_exists,
    obstacle_names,
)
from .style import MODE_COLORS, _agg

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


def _title(result: EpisodeResult) -> str:
    """The figure's title: the scenario's name and the run's status."""
    return f"{result.scenario.name}: {result.status}"


# -- the figure -----------------------------------------------------------------------------


def plot_episode(result: EpisodeResult, *, fig: Any = None) -> Any:
    """The whole picture of one run, in one figure.

    3-D runs: a 3-D view, a plan view, a depth profile and five time series (heading, pitch, yaw
    rate, pitch rate, clearance). 2-D runs: a plan view and three time series (heading, yaw
    rate, clearance). A vehicle that records its fins and propeller (REMUS 100) adds two
    panels: fin angles and rpm against their limits. The title carries the scenario's name and
    the run's status.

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
    act = 2 if has_actuators(result) else 0
    if fig is None:
        fig = Figure(figsize=(17.0, 10.0 + 1.6 * act) if three else (14.0, 7.5 + 1.6 * act))
    times = closest_approach_times(result)
    n_ts = 5 if three else 3
    if three:
        outer = fig.add_gridspec(1, 2, width_ratios=[2.15, 0.85], left=0.045, right=0.985,
                                 bottom=0.06, top=0.9, wspace=0.12)
        geo = outer[0].subgridspec(2, 2, height_ratios=[3.0, 1.25], hspace=0.22, wspace=0.16)
        right = outer[1].subgridspec(n_ts + act, 1, hspace=0.12)
        ax3 = fig.add_subplot(geo[0, 0], projection="3d")
        axp = fig.add_subplot(geo[0, 1])
        axd = fig.add_subplot(geo[1, :])
        ts0 = fig.add_subplot(right[0])
        ts = [ts0] + [fig.add_subplot(right[i], sharex=ts0) for i in range(1, n_ts + act)]
        plot_3d(ax3, result, times=times)
        plot_plan(axp, result, times=times)
        plot_depth(axd, result)
    else:
        gs = fig.add_gridspec(n_ts + act, 2, width_ratios=[1.25, 1.0], left=0.06, right=0.985,
                              bottom=0.08, top=0.88, wspace=0.2, hspace=0.12)
        axp = fig.add_subplot(gs[:, 0])
        ts0 = fig.add_subplot(gs[0, 1])
        ts = [ts0] + [fig.add_subplot(gs[i, 1], sharex=ts0) for i in range(1, n_ts + act)]
        plot_plan(axp, result, times=times)
    plot_timeseries(ts[:n_ts], result)
    if act:
        ts[n_ts - 1].set_xlabel("")
        ts[n_ts - 1].tick_params(labelbottom=False)
        plot_actuators(ts[n_ts:], result)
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
