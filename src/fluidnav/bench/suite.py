"""Compare methods on many scenarios: the table of issue 4, and batch runs.

A *method* is a function that rewrites a scenario's planner (and tracker). The built-in methods
are the three steps of the paper's argument: IFDS with fixed coefficients, IFDS with the
rolling optimiser, and the hybrid with the collision cone.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..metrics import episode_metrics
from ..planners.base import PLANNERS
from ..sim.config import Scenario
from ..sim.episode import run_episode

__all__ = ["METHODS", "with_method", "run_one", "compare", "markdown_table", "summary_table"]


def _ifds_fixed(sc: Scenario) -> Scenario:
    p = sc.planner
    return replace(sc, planner=replace(p, name="ifds", rolling=replace(p.rolling, enabled=False)))


def _ifds_rolling(sc: Scenario) -> Scenario:
    p = sc.planner
    return replace(sc, planner=replace(p, name="ifds", rolling=replace(p.rolling, enabled=True)))


def _hybrid(sc: Scenario) -> Scenario:
    p = sc.planner
    return replace(sc, planner=replace(p, name="hybrid", rolling=replace(p.rolling, enabled=True)))


METHODS: dict[str, Callable[[Scenario], Scenario]] = {
    "ifds": _ifds_fixed,
    "ifds+rolling": _ifds_rolling,
    "hybrid": _hybrid,
}
"""Method name -> scenario rewrite."""


def with_method(scenario: Scenario, method: str) -> Scenario:
    """The scenario run by ``method``: a key of :data:`METHODS`, or any registered planner
    (:data:`~fluidnav.planners.base.PLANNERS`), which then replaces the scenario's planner."""
    if method in METHODS:
        return METHODS[method](scenario)
    if method in PLANNERS:
        return replace(scenario, planner=replace(scenario.planner, name=method, options=None))
    raise ScenarioError(f"method: must be one of {', '.join(_methods())}, got {method!r}")


def _methods() -> list[str]:
    return list(METHODS) + [n for n in PLANNERS.names() if n not in METHODS]


def run_one(job: tuple[str, Scenario, str]) -> dict[str, Any]:
    """Run one (name, scenario, method) and return its row of metrics."""
    name, scenario, method = job
    sc = with_method(scenario, method)
    m = episode_metrics(run_episode(sc))
    v = sc.vehicle
    return {
        "scenario": name,
        "method": method,
        **m,
        "yaw_rate_limit_dps": math.degrees(v.max_yaw_rate),
        "pitch_rate_limit_dps": math.degrees(v.max_pitch_rate) if sc.dims == 3 else None,
    }


def compare(
    scenarios: Sequence[tuple[str, Scenario]],
    methods: Sequence[str] = tuple(METHODS),
    *,
    workers: int = 1,
) -> list[dict[str, Any]]:
    """Run every scenario with every method; rows in the order scenario, method.

    ``workers > 1`` runs them in that many local processes (the results are the same).
    """
    unknown = [m for m in methods if m not in METHODS and m not in PLANNERS]
    if unknown:
        raise ScenarioError(f"method: must be one of {', '.join(_methods())}, got "
                            f"{unknown[0]!r}")
    jobs = [(name, sc, m) for name, sc in scenarios for m in methods]
    if workers <= 1:
        return [run_one(j) for j in jobs]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run_one, jobs))


def _fmt(x: Any, nd: int = 2) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}f}"
    return str(x)


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """The comparison as a Markdown table (one row per scenario and method).

    ``min clearance`` is to the solids the obstacles name, ``envelope`` to their envelopes
    (which contain the solids; the planner keeps its margin from them).
    """
    head = ("| scenario | method | status | min clearance (m) | envelope (m) "
            "| max yaw rate / limit (deg/s) | max pitch rate / limit (deg/s) | path (m) "
            "| evade (s) |")
    lines = [head, "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in rows:
        pitch = (f"{r['max_abs_pitch_rate_dps']:.1f} / {r['pitch_rate_limit_dps']:.0f}"
                 if r["pitch_rate_limit_dps"] is not None else "–")
        status = r["status"] if r["status"] == "reached" else f"**{r['status']}**"
        lines.append(
            f"| {r['scenario']} | {r['method']} | {status} | {_fmt(r['min_clearance_m'])} "
            f"| {_fmt(r.get('min_envelope_clearance_m'))} "
            f"| {r['max_abs_yaw_rate_dps']:.1f} / {r['yaw_rate_limit_dps']:.0f} | {pitch} "
            f"| {_fmt(r['path_length_m'], 1)} | {_fmt(r['evade_time_s'], 1)} |"
        )
    return "\n".join(lines) + "\n"


def summary_table(rows: Sequence[dict[str, Any]]) -> str:
    """Many scenes per method in one row each: outcomes, clearance, path, the scenes that failed.

    ``min clearance`` is the least over the scenes, to the solids (and ``p5`` the 5th
    percentile of each scene's minimum), ``min envelope`` the least to the envelopes;
    ``path ratio`` is the median of path length over the straight line, of the scenes reached.
    """
    head = ("| method | scenes | reached | collided | stalled | timeout | min clearance (m) "
            "| p5 clearance (m) | min envelope (m) | median path ratio | not reached |")
    lines = [head, "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for method in dict.fromkeys(r["method"] for r in rows):
        rr = [r for r in rows if r["method"] == method]
        status = [r["status"] for r in rr]
        clear = np.array([r["min_clearance_m"] for r in rr
                          if r["min_clearance_m"] is not None], dtype=float)
        env = np.array([r["min_envelope_clearance_m"] for r in rr
                        if r.get("min_envelope_clearance_m") is not None], dtype=float)
        ratios = [r["path_length_ratio"] for r in rr
                  if r["status"] == "reached" and r["path_length_ratio"] is not None]
        bad = [str(r["scenario"]) for r in rr if r["status"] != "reached"]
        shown = ", ".join(bad[:10]) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
        lines.append(
            f"| {method} | {len(rr)} | {status.count('reached')} | {status.count('collided')} "
            f"| {status.count('stalled')} | {status.count('timeout')} "
            f"| {_fmt(float(clear.min()) if clear.size else None)} "
            f"| {_fmt(float(np.percentile(clear, 5)) if clear.size else None)} "
            f"| {_fmt(float(env.min()) if env.size else None)} "
            f"| {_fmt(float(np.median(ratios)) if ratios else None, 3)} | {shown or '–'} |"
        )
    return "\n".join(lines) + "\n"
