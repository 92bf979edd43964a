"""What the run's picture says beyond its lines (``viz.marks``): time marks, the obstacles
passed over or under, the safety margin and the nearest obstacle, the depth limits in view."""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure

from fluidnav.obstacles import ellipsoid, sphere
from fluidnav.sim.result import EpisodeResult
from fluidnav.viz import marks, plots, shapes
from fluidnav.viz.style import MOVING_COLOR
from viz_runs import scene_3d, synthetic


@pytest.fixture(scope="module")
def run3() -> EpisodeResult:
    return synthetic(scene_3d())


def _axes(fig: Figure, title: str) -> object:
    (ax,) = [a for a in fig.axes if a.get_title().startswith(title)]
    return ax


def test_time_marks_at_the_same_times_on_the_path_and_the_moving_tracks(
    run3: EpisodeResult,
) -> None:
    ax = Figure().add_subplot(1, 1, 1)
    drawn = marks.draw_time_marks(ax, run3, every_s=20.0)
    labels = [a for a in drawn if hasattr(a, "get_text")]
    times = np.arange(20.0, float(run3.t[-1]) - 5.0, 20.0)
    path_labels = [a.get_text() for a in labels if a.get_color() == "k"]
    assert path_labels == [f"{t:g} s" for t in times]
    # each mark sits on the path at its time (east, north)
    for a, t in zip([a for a in labels if a.get_color() == "k"], times, strict=True):
        j = int(np.searchsorted(run3.t, t))
        np.testing.assert_allclose(a.xy, run3.position[j, [1, 0]])
    # and the moving obstacle ("sub") has the same times at its centres then
    sub = run3.scenario.obstacles[2]
    on_track = [a for a in labels if a.get_color() == MOVING_COLOR]
    assert [a.get_text() for a in on_track] == path_labels
    np.testing.assert_allclose([a.xy for a in on_track],
                               shapes.obstacle_centers(sub, times)[:, [1, 0]])
    assert marks.mark_interval(float(run3.t[-1])) in (10.0, 15.0, 20.0)


def test_a_slow_tracks_time_labels_are_spaced_and_every_dot_is_kept(
    run3: EpisodeResult,
) -> None:
    """Along one track a label nearer than ``label_min_m`` to the last labelled one is left
    out (a slow obstacle's "15 s", "30 s" ... would print on top of one another); the dots
    stay, one per time."""
    sub = run3.scenario.obstacles[2]
    times = np.arange(20.0, float(run3.t[-1]) - 5.0, 20.0)
    centres = shapes.obstacle_centers(sub, times)[:, :2]
    step = float(np.linalg.norm(centres[1] - centres[0]))  # the sub moves steadily
    path = run3.position[np.searchsorted(run3.t, times), :2]
    assert float(np.min(np.linalg.norm(np.diff(path, axis=0), axis=1))) > 2.2 * step
    ax = Figure().add_subplot(1, 1, 1)
    drawn = marks.draw_time_marks(ax, run3, every_s=20.0, label_min_m=1.5 * step)
    on_track = [a.get_text() for a in drawn
                if hasattr(a, "get_text") and a.get_color() == MOVING_COLOR]
    assert on_track == [f"{t:g} s" for t in times[::2]]  # every other one: 2 steps >= 1.5
    path_labels = [a.get_text() for a in drawn if hasattr(a, "get_text") and a.get_color() == "k"]
    assert path_labels == [f"{t:g} s" for t in times]  # the faster path keeps them all
    dots = [a for a in drawn if not hasattr(a, "get_text")]
    assert [len(d.get_offsets()) for d in dots] == [len(times), len(times)]


def test_the_plan_view_has_time_marks(run3: EpisodeResult) -> None:
    out = plots.plot_plan(Figure().add_subplot(1, 1, 1), run3)
    assert any(getattr(a, "get_text", lambda: "")().endswith(" s") for a in out["time_marks"])


def _under_and_over(depth_over: float) -> EpisodeResult:
    """A straight run at 20 m below a hull at 8 m (passed under) and over a rock at 35 m."""
    sc = dataclasses.replace(
        scene_3d(), obstacles=(ellipsoid((40.0, 0.0, 8.0), (6.0, 3.0, 2.0), id="hull"),
                               sphere((70.0, 0.0, 35.0), 5.0, id="rock")),
        start=(0.0, 0.0, depth_over), goal=(100.0, 0.0, depth_over), depth_limits_m=None)
    res = synthetic(sc, evade=None)
    return dataclasses.replace(res, position=np.column_stack(
        [np.linspace(0, 100, len(res.t)), np.zeros(len(res.t)), np.full(len(res.t), 20.0)]))


def test_the_depth_profile_names_what_was_passed_over_and_under() -> None:
    res = _under_and_over(20.0)
    fig = plots.plot_episode(res)
    out = plots.plot_depth(Figure().add_subplot(1, 1, 1), res)
    sides = {p.name: p.side for p in out["passes"]}
    assert sides == {"hull": "under", "rock": "over"}
    hull = next(p for p in out["passes"] if p.name == "hull")
    assert hull.top_m == pytest.approx(6.0, abs=0.5) and hull.bottom_m == pytest.approx(10.0,
                                                                                        abs=0.5)
    assert [a.get_text() for a in out["labels"]] == ["hull: passed under", "rock: passed over"]
    assert "hull: passed under" in [t.get_text() for t in _axes(fig, "depth profile").texts]


def test_the_clearance_plot_shows_the_margin_and_names_the_nearest(run3: EpisodeResult) -> None:
    fig = plots.plot_episode(run3)
    (ax,) = [a for a in fig.axes if a.get_ylabel().startswith("clearance")]
    margin = run3.scenario.planner.safety_margin_m
    (line,) = [ln for ln in ax.get_lines() if ln.get_gid() == "safety-margin"]
    assert line.get_ydata()[0] == margin and line.get_linestyle() == "--"
    texts = [t.get_text() for t in ax.texts]
    assert f"safety margin {margin:g} m" in texts
    j = int(np.nanargmin(run3.clearance))
    name = shapes.obstacle_names(run3.scenario.obstacles)[run3.nearest[j]]
    assert f"{name} {run3.clearance[j]:.2f} m" in texts
    assert ax.get_ylim()[1] >= margin


def test_the_nearest_obstacle_is_measured_again_for_a_run_read_from_files(
    run3: EpisodeResult,
) -> None:
    read = dataclasses.replace(run3, nearest=np.full(len(run3), -1))
    again = marks._nearest(read)
    assert again.shape == run3.nearest.shape and np.all(again >= 0)


def test_the_depth_axis_covers_the_depth_limits(run3: EpisodeResult) -> None:
    fig = plots.plot_episode(run3)  # limits 2 and 60 m, the path at about 10 m
    ax = _axes(fig, "depth profile")
    lo, hi = sorted(ax.get_ylim())
    assert lo <= 2.0 and hi >= 60.0 and ax.yaxis_inverted()
    # 60 m of depth beside a 100 m track: equal scales would leave the path a thin line
    assert ax.get_aspect() == "auto" and "depth compressed" in ax.get_title()
    near = plots.plot_episode(synthetic(dataclasses.replace(scene_3d(),
                                                            depth_limits_m=(5.0, 16.0))))
    ax = _axes(near, "depth profile")
    assert ax.get_aspect() == 1.0 and sorted(ax.get_ylim())[1] >= 16.0
