"""Pictures: what each drawing function draws, checked on the artists (Agg backend).

The runs here are synthetic (the point model through a scene, with a made-up ``evade``
interval, :mod:`viz_runs`) so that every feature appears in a small, fast run;
``test_viz_builtin.py`` draws real built-in runs. This module covers the numpy helpers
(``viz.shapes``) and the picture of one run (``viz.panels``, ``viz.plots``); the animation,
the flow field, the run directory and the report have a module each.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from fluidnav.obstacles import (
    circle,
    cone,
    cuboid,
    cylinder,
    ellipse,
    ellipsoid,
    rectangle,
    sphere,
    superellipse,
    superquadric,
)
from fluidnav.sim.result import EpisodeResult
from fluidnav.viz import animate as anim
from fluidnav.viz import panels, plots, shapes, style
from viz_runs import scene_2d, scene_3d, synthetic


@pytest.fixture(scope="module")
def run3() -> EpisodeResult:
    return synthetic(scene_3d())


@pytest.fixture(scope="module")
def run2() -> EpisodeResult:
    return synthetic(scene_2d())


@pytest.fixture(scope="module")
def fig3(run3: EpisodeResult) -> Figure:
    return plots.plot_episode(run3)


def _ts_axes(fig: Figure) -> list:
    return [a for a in fig.axes if a.name != "3d" and a.get_ylabel().split(" ")[0] in
            ("heading", "pitch", "yaw", "clearance")]


def _by_label(fig: Figure, word: str):
    (ax,) = [a for a in _ts_axes(fig) if a.get_ylabel().startswith(word)]
    return ax


# -- import hygiene -----------------------------------------------------------------------------


def test_importing_fluidnav_and_viz_loads_no_matplotlib_or_plotly() -> None:
    code = ("import sys, fluidnav, fluidnav.viz, fluidnav.viz.plots, fluidnav.viz.panels, "
            "fluidnav.viz.shapes, fluidnav.viz.style, fluidnav.viz.animate, "
            "fluidnav.viz.field, fluidnav.viz.report, fluidnav.runs; "
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
            "('matplotlib', 'plotly', 'PIL', 'imageio_ffmpeg')); print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def test_plots_still_offers_the_helpers_and_panels_it_moved() -> None:
    assert plots.envelope_surface is shapes.envelope_surface
    assert plots.plot_depth is panels.plot_depth
    assert plots.MODE_COLORS is style.MODE_COLORS
    assert all(callable(getattr(plots, n)) for n in plots.__all__ if n != "MODE_COLORS")


# -- geometry helpers ---------------------------------------------------------------------------


@pytest.mark.parametrize("obstacle", [
    sphere((1.0, 2.0, 3.0), 4.0),
    ellipsoid((0.0, 0.0, 0.0), (6.0, 3.0, 2.0), orientation=(0.4, 0.2, -0.3)),
    cylinder((5.0, 0.0, 10.0), 3.0, 12.0, orientation=(0.0, 0.5, 0.0)),
    cone((0.0, 0.0, 20.0), 5.0, 8.0),
    cuboid((0.0, 0.0, 0.0), (4.0, 2.0, 3.0), orientation=(0.5, 0.0, 0.0)),
    superquadric((0.0, 0.0, 0.0), (3.0, 4.0, 5.0), (0.7, 2.5, 1.3)),
], ids=lambda o: o.shape)
def test_envelope_surface_lies_on_gamma_one(obstacle) -> None:
    x, y, z = shapes.envelope_surface(obstacle)
    pts = np.stack([x, y, z], axis=-1)
    np.testing.assert_allclose(obstacle.gamma(pts), 1.0, rtol=1e-9)
    moved = shapes.envelope_surface(obstacle, (10.0, 10.0, 10.0))
    np.testing.assert_allclose(moved[0] - x, 10.0 - obstacle.center[0])


@pytest.mark.parametrize("obstacle", [
    circle((1.0, 2.0), 3.0), ellipse((0.0, 0.0), (5.0, 2.0), orientation=(0.7, 0, 0)),
    rectangle((0.0, 0.0), (4.0, 1.0)), superellipse((0.0, 0.0), (3.0, 2.0), (0.6, 3.0)),
], ids=lambda o: o.shape)
def test_outline_2d_lies_on_gamma_one(obstacle) -> None:
    ring = shapes.envelope_outline(obstacle)
    np.testing.assert_allclose(obstacle.gamma(ring), 1.0, rtol=1e-9)
    np.testing.assert_array_equal(ring[0], ring[-1])


def test_plan_outline_of_a_3d_obstacle_is_its_silhouette() -> None:
    ring = shapes.envelope_outline(sphere((10.0, -5.0, 30.0), 4.0), n=120)
    r = np.hypot(ring[:, 0] - 10.0, ring[:, 1] + 5.0)
    assert r.max() <= 4.0 + 1e-9 and r.min() > 4.0 * 0.995
    box = cuboid((0.0, 0.0, 0.0), (4.0, 1.0, 1.0), orientation=(math.pi / 2, 0, 0))
    ring = shapes.envelope_outline(box)
    # yawed 90 degrees: long along east (column 1)
    assert np.ptp(ring[:, 1]) > 3.0 * np.ptp(ring[:, 0])


def test_evade_intervals_and_along_track(run3: EpisodeResult) -> None:
    iv = shapes.evade_intervals(run3)
    assert len(iv) == 1
    a, b = iv[0]
    assert a == pytest.approx(25.0, abs=0.21) and b == pytest.approx(40.0, abs=0.21)
    s = shapes.along_track(run3)
    assert s[0] == 0.0 and np.all(np.diff(s) >= 0)
    assert s[-1] == pytest.approx(np.sum(np.linalg.norm(np.diff(run3.position, axis=0),
                                                       axis=1)))


def test_closest_approach_of_a_moving_obstacle(run3: EpisodeResult) -> None:
    times = shapes.closest_approach_times(run3)
    k = 2  # the moving "sub"
    sub = run3.scenario.obstacles[k]
    d = np.linalg.norm(run3.position - shapes.obstacle_centers(sub, run3.t), axis=1)
    mine = run3.nearest == k
    if np.any(mine):
        idx = np.flatnonzero(mine)
        expect = run3.t[idx[np.argmin(run3.clearance[idx])]]
    else:
        expect = run3.t[np.argmin(d)]
    assert times[k] == expect


# -- trajectory picture -------------------------------------------------------------------------


def test_3d_figure_layout_labels_and_title(fig3: Figure, run3: EpisodeResult) -> None:
    axes = fig3.axes
    assert len(axes) == 8  # 3-D, plan, depth, five time series
    (ax3,) = [a for a in axes if a.name == "3d"]
    assert "east" in ax3.get_xlabel() and "north" in ax3.get_ylabel()
    assert "depth" in ax3.get_zlabel()
    for a in axes:
        assert re.search(r"\((m|deg|deg/s|s)\)", a.get_ylabel()), a.get_ylabel()
    labelled_x = [a.get_xlabel() for a in axes if a.get_xlabel()]
    assert all(re.search(r"\((m|s)\)", x) for x in labelled_x)
    assert "time (s)" in labelled_x
    title = fig3.get_suptitle()
    assert run3.scenario.name in title and run3.status in title


def test_plan_view_is_a_chart_east_right_north_up(fig3: Figure, run3: EpisodeResult) -> None:
    (axp,) = [a for a in fig3.axes if a.get_title().startswith("plan")]
    assert axp.get_xlabel().startswith("east") and axp.get_ylabel().startswith("north")
    assert axp.get_aspect() == 1.0
    (path,) = [c for c in axp.collections if isinstance(c, LineCollection)
               and len(c.get_segments()) == len(run3) - 1]
    seg = path.get_segments()[0]
    np.testing.assert_allclose(seg[0], run3.position[0, [1, 0]])
    colors = {tuple(np.round(c, 3)) for c in path.get_colors()}
    assert len(colors) == 3  # track, evade, recover
    obst = [p for p in axp.patches if p.get_gid() == style.GID_OBSTACLE]
    assert len(obst) == len(run3.scenario.obstacles)
    assert all(isinstance(p, Polygon) for p in obst)


def test_3d_view_draws_one_surface_per_obstacle(fig3: Figure, run3: EpisodeResult) -> None:
    (ax3,) = [a for a in fig3.axes if a.name == "3d"]
    surfaces = [c for c in ax3.collections if isinstance(c, Poly3DCollection)
                and c.get_gid() == style.GID_OBSTACLE]
    assert len(surfaces) == len(run3.scenario.obstacles)
    assert all(0.0 < s.get_alpha() < 1.0 for s in surfaces)
    zlo, zhi = ax3.get_zlim()
    assert zlo > zhi  # depth grows downwards
    # equal scales: the box's sides are in proportion to the spans shown
    spans = np.array([np.ptp(ax3.get_xlim()), np.ptp(ax3.get_ylim()), np.ptp(ax3.get_zlim())])
    box = ax3.get_box_aspect()
    np.testing.assert_allclose(box / box[0], spans / spans[0], rtol=1e-6)
    # the moving obstacle's track is drawn
    assert any(ln.get_linestyle() == ":" for ln in ax3.get_lines())


def test_depth_profile_is_inverted_with_equal_scales(fig3: Figure) -> None:
    (axd,) = [a for a in fig3.axes if a.get_title().startswith("depth profile")]
    assert axd.yaxis_inverted()
    # depth limits 2 to 60 m beside a 100 m track: the depth is compressed to show them
    # (test_viz_marks.py has one with equal scales)
    assert axd.get_aspect() == "auto" and "depth compressed" in axd.get_title()
    assert axd.get_xlabel() == "distance along track (m)"
    limits = [ln for ln in axd.get_lines() if ln.get_gid() == style.GID_LIMIT]
    assert sorted(ln.get_ydata()[0] for ln in limits) == [2.0, 60.0]


def test_limit_lines_dashed_at_the_vehicle_limits(fig3: Figure, run3: EpisodeResult) -> None:
    veh = run3.scenario.vehicle
    expect = {"pitch": veh.max_pitch, "yaw": veh.max_yaw_rate, "pitch rate": veh.max_pitch_rate}
    for word, lim in expect.items():
        ax = [a for a in _ts_axes(fig3) if a.get_ylabel().startswith(word)
              and (word != "pitch" or "rate" not in a.get_ylabel())][0]
        lines = [ln for ln in ax.get_lines() if ln.get_gid() == style.GID_LIMIT]
        assert len(lines) == 2
        assert all(ln.get_linestyle() == "--" for ln in lines)
        ys = sorted(float(ln.get_ydata()[0]) for ln in lines)
        np.testing.assert_allclose(ys, [-math.degrees(lim), math.degrees(lim)])
        lo, hi = ax.get_ylim()
        assert lo < -math.degrees(lim) and hi > math.degrees(lim)
    clear = _by_label(fig3, "clearance")
    zero = [ln for ln in clear.get_lines() if ln.get_gid() == style.GID_ZERO]
    assert len(zero) == 1 and float(zero[0].get_ydata()[0]) == 0.0


def test_evade_shaded_in_every_time_series(fig3: Figure) -> None:
    ts = _ts_axes(fig3)
    assert len(ts) == 5
    for ax in ts:
        shades = [p for p in ax.patches if p.get_gid() == style.GID_EVADE]
        assert len(shades) == 1
        x0, x1 = shades[0].get_x(), shades[0].get_x() + shades[0].get_width()
        assert x0 == pytest.approx(25.0, abs=0.21) and x1 == pytest.approx(40.0, abs=0.21)


def test_no_shading_without_evasion() -> None:
    fig = plots.plot_episode(synthetic(scene_3d(), dt=0.5, evade=None))
    for ax in _ts_axes(fig):
        assert not [p for p in ax.patches if p.get_gid() == style.GID_EVADE]


def test_2d_figure_has_plan_heading_yaw_rate_clearance(run2: EpisodeResult) -> None:
    fig = plots.plot_episode(run2)
    assert not [a for a in fig.axes if a.name == "3d"]
    assert len(fig.axes) == 4
    words = [a.get_ylabel().split(" ")[0] for a in _ts_axes(fig)]
    assert words == ["heading", "yaw", "clearance"]
    (axp,) = [a for a in fig.axes if a.get_title().startswith("plan")]
    assert axp.get_xlabel().startswith("east") and axp.get_aspect() == 1.0
    assert len([p for p in axp.patches if p.get_gid() == style.GID_OBSTACLE]) == 3


def test_heading_does_not_jump_at_the_wrap() -> None:
    t = np.linspace(0.0, 10.0, 101)
    psi = (math.pi - 0.2 + 0.04 * t + math.pi) % (2 * math.pi) - math.pi  # crosses +-180 deg
    tt, deg = shapes._heading_deg(t, psi)
    ok = np.isfinite(deg)
    assert np.all(np.abs(np.diff(deg[ok])) < 5.0)
    assert tt.shape == deg.shape


def test_plot_episode_into_a_given_figure_and_result_plot(run2: EpisodeResult) -> None:
    fig = Figure()
    assert plots.plot_episode(run2, fig=fig) is fig
    assert len(run2.plot().axes) == 4


def test_save_trajectory_png(tmp_path: Path, run3: EpisodeResult) -> None:
    out = plots.save_trajectory_png(run3, tmp_path / "trajectory.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image

    with Image.open(out) as im:
        assert im.size == (1700, 1000)


def test_timeseries_checks_the_number_of_axes(run3: EpisodeResult) -> None:
    fig = Figure()
    with pytest.raises(ValueError, match="needs 5 axes"):
        panels.plot_timeseries([fig.add_subplot(3, 1, i + 1) for i in range(3)], run3)


def test_png_render_of_the_figure_is_not_blank(run2: EpisodeResult) -> None:
    fig = plots.plot_episode(run2)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[..., :3]
    assert (rgb < 250).mean() > 0.05  # something drawn, not an empty canvas


_ARRAYS = ("t", "position", "psi", "theta", "r", "q", "speed", "mode", "clearance", "nearest",
           "target", "threat", "planning_s")


def test_edge_cases_draw(tmp_path: Path) -> None:
    import dataclasses

    empty = synthetic(scene_3d(obstacles=()), dt=0.5, evade=None)
    fig = plots.plot_episode(empty)
    FigureCanvasAgg(fig).draw()
    (clear,) = [a for a in fig.axes if a.get_ylabel().startswith("clearance")]
    assert not np.any(np.isfinite(empty.clearance))  # inf while no obstacle exists
    for res in (empty, synthetic(scene_2d(), dt=0.5)):
        one = dataclasses.replace(res, **{k: getattr(res, k)[:1] for k in _ARRAYS})
        FigureCanvasAgg(plots.plot_episode(one)).draw()
        assert anim.animate_run(one, tmp_path, mp4=False, dpi=30)[0].exists()
    every = dataclasses.replace(empty, mode=np.full(len(empty), "evade"))
    assert shapes.evade_intervals(every) == [(0.0, float(empty.t[-1]) + 0.5)]


def test_envelope_extent() -> None:
    box = cuboid((0.0, 0.0, 0.0), (4.0, 1.0, 2.0))
    lo, hi = shapes.envelope_extent(box)
    np.testing.assert_allclose(hi, box.semi_axes)
    np.testing.assert_allclose(lo, -np.asarray(box.semi_axes))
    yawed = ellipsoid((0.0, 0.0, 0.0), (6.0, 2.0, 1.0), orientation=(math.pi / 2, 0.0, 0.0))
    lo, hi = shapes.envelope_extent(yawed)
    np.testing.assert_allclose(hi, [2.0, 6.0, 1.0], rtol=2e-3)
    # tighter than the bounding sphere
    assert hi[2] < 0.2 * yawed.bounding_radius
