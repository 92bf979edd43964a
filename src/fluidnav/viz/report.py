"""One self-contained HTML report of a run: metrics, pictures and an interactive 3-D view.

``report.html`` opens with no network: the pictures are embedded as base64 data URIs and
plotly.js is embedded inline (no CDN), so the file is about 5 MB. The interactive view (plotly,
extra ``[viz]``) shows the path coloured by mode and the obstacles' envelope surfaces (at their
closest approach, moving ones with their tracks); a 2-D run gets an interactive plan view.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import FluidnavError, OutputError
from ..runs import load_run, read_metrics
from .shapes import (
    _summary,
    closest_approach_times,
    envelope_outline,
    envelope_surface,
    obstacle_centers,
    obstacle_exists,
    obstacle_names,
)
from .style import MODE_COLORS, MOVING_COLOR, OBSTACLE_COLOR, _agg

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = ["write_report", "interactive_figure", "PLOTLY_HINT"]

PLOTLY_HINT = "pip install 'fluidnav[viz]'"

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 2em auto;
       max-width: 1250px; color: #222; padding: 0 1em; }
h1 { margin-bottom: 0.1em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ddd; }
.status { font-weight: bold; padding: 0.1em 0.5em; border-radius: 0.3em; color: white; }
.reached { background: #2ca02c; } .collided { background: #d62728; }
.timeout { background: #ff7f0e; }
table { border-collapse: collapse; font-size: 0.92em; }
td, th { border: 1px solid #ddd; padding: 0.25em 0.8em; text-align: left; }
td.num { text-align: right; font-family: ui-monospace, monospace; }
img { max-width: 100%; border: 1px solid #eee; }
.muted { color: #666; }
.cols { display: flex; gap: 2em; flex-wrap: wrap; align-items: flex-start; }
"""


def _require_plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise FluidnavError(f"report.html needs plotly: {PLOTLY_HINT}") from None
    return go


def _mode_traces(go: Any, pts: Any, mode: np.ndarray, three: bool) -> list[Any]:
    """One line trace per mode (NaN breaks elsewhere; each run joined to the next sample)."""
    traces = []
    for m, color in MODE_COLORS.items():
        mine = mode == m
        if not np.any(mine):
            continue
        keep = mine | np.concatenate([[False], mine[:-1]])
        p = np.where(keep[:, None], pts, np.nan)
        kw = {"x": p[:, 1], "y": p[:, 0], "mode": "lines", "name": m,
              "line": {"color": color, "width": 5 if three else 3}, "connectgaps": False}
        if three:
            traces.append(go.Scatter3d(z=p[:, 2], **kw))
        else:
            traces.append(go.Scatter(**kw))
    return traces


def interactive_figure(result: EpisodeResult, *, max_points: int = 2000) -> Any:
    """The interactive plotly view of a run (3-D: path and envelope surfaces; 2-D: plan).

    Parameters
    ----------
    result : EpisodeResult
    max_points : int
        The path is subsampled to at most this many points.

    Returns
    -------
    plotly.graph_objects.Figure
    """
    go = _require_plotly()
    sc = result.scenario
    three = result.dims == 3
    step = max(1, int(math.ceil(len(result) / max_points)))
    idx = np.arange(0, len(result), step)
    if idx[-1] != len(result) - 1:
        idx = np.append(idx, len(result) - 1)
    pts = result.position[idx]
    mode = np.asarray(result.mode)[idx]
    times = closest_approach_times(result)
    names = obstacle_names(sc.obstacles)
    traces: list[Any] = []
    for o, tk, name in zip(sc.obstacles, times, names, strict=True):
        c = obstacle_centers(o, [tk])[0]
        color = MOVING_COLOR if o.is_moving else OBSTACLE_COLOR
        when = f", at t = {tk:.1f} s" if o.is_moving else ""
        label = f"{name} ({o.shape}{when})"
        if three:
            x, y, z = envelope_surface(o, c, n_u=36, n_v=19)
            traces.append(go.Surface(
                x=y, y=x, z=z, opacity=0.45, showscale=False, name=label, showlegend=False,
                colorscale=[[0.0, color], [1.0, color]], hovertext=label, hoverinfo="text",
            ))
        else:
            ring = envelope_outline(o, c)
            traces.append(go.Scatter(x=ring[:, 1], y=ring[:, 0], fill="toself", mode="lines",
                                     line={"color": color}, opacity=0.6, name=label,
                                     showlegend=False, hoverinfo="text", hovertext=label))
        if o.is_moving:
            ex = obstacle_exists(o, result.t[idx])
            if np.any(ex):
                tr = obstacle_centers(o, result.t[idx][ex])
                kw = {"x": tr[:, 1], "y": tr[:, 0], "mode": "lines", "showlegend": False,
                      "line": {"color": color, "dash": "dot", "width": 3},
                      "name": f"{name} track", "hoverinfo": "name"}
                traces.append(go.Scatter3d(z=tr[:, 2], **kw) if three else go.Scatter(**kw))
    traces += _mode_traces(go, pts, mode, three)
    marks = [("start", sc.start, "circle", "black"), ("goal", sc.goal, "diamond", "gold")]
    for label, p, symbol, color in marks:
        kw = {"x": [p[1]], "y": [p[0]], "mode": "markers", "name": label,
              "marker": {"size": 7 if three else 11, "color": color, "symbol": symbol,
                         "line": {"color": "black", "width": 1}}}
        traces.append(go.Scatter3d(z=[p[2]], **kw) if three else go.Scatter(**kw))
    fig = go.Figure(data=traces)
    title = f"{sc.name}: {result.status}"
    if three:
        fig.update_layout(scene={
            "xaxis": {"title": {"text": "east y (m)"}},
            "yaxis": {"title": {"text": "north x (m)"}},
            "zaxis": {"title": {"text": "depth z (m)"}, "autorange": "reversed"},
            "aspectmode": "data",
            # farther out than plotly's default eye (1.25, 1.25, 1.25), so that the axis
            # titles and tick labels of a long or deep scene stay inside the view, and
            # looking a little below the scene's centre, which lifts it into the free space
            "camera": {"eye": {"x": 1.55, "y": 1.55, "z": 1.05},
                       "center": {"x": 0.0, "y": 0.0, "z": -0.18}},
        })
    else:
        fig.update_layout(xaxis={"title": {"text": "east y (m)"}},
                          yaxis={"title": {"text": "north x (m)"}, "scaleanchor": "x",
                                 "scaleratio": 1})
    fig.update_layout(title={"text": title}, height=720, margin={"l": 10, "r": 10, "t": 40,
                                                                  "b": 10},
                      legend={"itemsizing": "constant"}, template="plotly_white")
    return fig


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return "—" if value is None else str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "—"
        return f"{value:.4g}" if abs(value) < 1e6 else f"{value:.4e}"
    if isinstance(value, str):
        return value
    return json.dumps(value)


def _metrics_table(metrics: dict[str, Any]) -> str:
    rows = []
    for key, value in metrics.items():
        num = isinstance(value, int | float) and not isinstance(value, bool)
        cls = ' class="num"' if num else ""
        rows.append(f"<tr><th>{html.escape(str(key))}</th><td{cls}>"
                    f"{html.escape(_fmt(value))}</td></tr>")
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _scenario_table(result: EpisodeResult) -> str:
    sc = result.scenario
    v = sc.vehicle
    items = [
        ("dimensions", f"{sc.dims}-D"),
        ("planner / tracker", f"{sc.planner.name} / {sc.tracker.name}"),
        ("vehicle", f"{v.model}, {v.speed_mps:g} m/s, radius {v.radius_m:g} m"),
        ("limits", f"yaw rate {math.degrees(v.max_yaw_rate):.3g} °/s, pitch rate "
                   f"{math.degrees(v.max_pitch_rate):.3g} °/s, pitch "
                   f"{math.degrees(v.max_pitch):.3g}°"),
        ("sensor range", f"{sc.sensor.range_m:g} m"),
        ("obstacles", f"{len(sc.obstacles)} ({sum(o.is_moving for o in sc.obstacles)} moving)"),
        ("start → goal", f"{list(sc.start)} → {list(sc.goal)} m"),
        ("dt / t_max", f"{sc.dt_s:g} s / {sc.t_max_s:g} s"),
    ]
    rows = [f"<tr><th>{html.escape(k)}</th><td>{html.escape(val)}</td></tr>"
            for k, val in items]
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _trajectory_png(run_dir: Path, result: EpisodeResult) -> bytes:
    path = run_dir / "trajectory.png"
    if path.exists():
        return path.read_bytes()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from .plots import plot_episode

    _agg()
    fig = plot_episode(result)
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def write_report(run_dir: str | Path, *, result: EpisodeResult | None = None) -> Path:
    """Write ``report.html`` into a run directory: one file that opens with no network.

    It holds the metrics (``metrics.json``), a summary of the scenario, ``trajectory.png``
    (drawn now if the directory has none), ``animation.gif`` and ``field.png`` when present,
    and the interactive view of :func:`interactive_figure` with plotly.js inline.

    Parameters
    ----------
    run_dir : str or Path
        A run directory (``fluidnav run --out DIR``).
    result : EpisodeResult, optional
        The run, when already in memory (default: :func:`~fluidnav.runs.load_run`).

    Returns
    -------
    Path
        ``run_dir/report.html``.

    Raises
    ------
    FluidnavError
        plotly is not installed (the message names the extra ``[viz]``).
    OutputError
        A file of the run is missing or malformed.
    """
    go = _require_plotly()
    del go
    root = Path(run_dir)
    if result is None:
        result = load_run(root)
    elif not root.is_dir():
        raise OutputError(f"{root}: not a run directory (no such directory)")
    metrics = read_metrics(root)
    sc = result.scenario
    fig = interactive_figure(result)
    view = fig.to_html(full_html=False, include_plotlyjs=True, include_mathjax=False,
                       config={"displaylogo": False, "responsive": True})
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(sc.name)}: {html.escape(result.status)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(sc.name)} <span class=\"status {html.escape(result.status)}\">"
        f"{html.escape(result.status)}</span></h1>",
        f"<p class=\"muted\">{html.escape(_summary(result))}</p>",
    ]
    if sc.description:
        parts.append(f"<p>{html.escape(sc.description)}</p>")
    parts += [
        '<div class="cols"><div><h2>Metrics</h2>', _metrics_table(metrics), "</div>",
        "<div><h2>Scenario</h2>", _scenario_table(result), "</div></div>",
        "<h2>Trajectory</h2>",
        f'<img alt="trajectory" src="{_data_uri(_trajectory_png(root, result), "image/png")}">',
    ]
    gif = root / "animation.gif"
    if gif.exists():
        parts += ["<h2>Animation</h2>",
                  f'<img alt="animation" src="{_data_uri(gif.read_bytes(), "image/gif")}">']
    field = root / "field.png"
    if field.exists():
        parts += ["<h2>Flow field</h2>",
                  f'<img alt="flow field" src="{_data_uri(field.read_bytes(), "image/png")}">']
    if result.dims == 3:
        kind, how = "3-D view", "Drag to turn, scroll to zoom, double-click to reset"
    else:
        kind, how = "plan view", "Drag to zoom into a box, double-click to zoom out again"
    parts += [f"<h2>Interactive {kind}</h2>",
              f'<p class="muted">{how}; hover over an obstacle for its name. Obstacles at '
              "the closest approach, moving ones with their tracks dotted.</p>", view,
              "</body></html>"]
    out = root / "report.html"
    try:
        out.write_text("\n".join(parts), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"{out}: cannot be written ({exc.strerror or exc})") from None
    return out
