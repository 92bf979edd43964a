"""The summary of a suite's rows: planner by category, as CSV and Markdown.

For each planner and category (and dimension): the episodes, the success (``reached``),
collision and timeout rates (an episode ended ``stalled``, no progress for ``stall_s``,
counts as a timeout: it did not reach its goal in time and touched nothing), the median
path-length ratio of the episodes reached, the 5th percentile of the episodes' least
clearance, the median smoothness (deg of turn per m) and the median and 95th percentile of
the planning time over every planning cycle (from the histogram each row keeps).

Examples
--------
>>> from fluidnav.bench.store import Key, Row
>>> rows = [Row(key=Key("s", f"crossing-3d-{i:04d}", "hybrid", "c", i), category="crossing",
...             dims=3, status="reached" if i else "timeout",
...             metrics={"path_length_ratio": 1.1, "min_clearance_m": 2.0,
...                      "smoothness_deg_per_m": 1.0, "plan_hist": [[60, 3]]})
...         for i in range(4)]
>>> cell = summarize(rows)[("hybrid", "crossing", 3)]
>>> cell.episodes, cell.success, cell.timeout, round(cell.plan_ms_median, 3)
(4, 0.75, 0.25, 1.059)
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from .runner import PLAN_BINS_MS
from .standard import CATEGORIES, MOVING
from .store import Row

__all__ = ["Cell", "summarize", "summary_csv", "summary_markdown", "ALL"]

ALL = "all"
"""The category (and dimension 0) of a planner's rows over every category."""


@dataclass(frozen=True, slots=True)
class Cell:
    """The summary of one planner on one category and dimension (0: both)."""

    planner: str
    category: str
    dims: int
    episodes: int
    success: float
    collision: float
    timeout: float
    path_ratio: float
    clearance_p5_m: float
    smoothness_deg_per_m: float
    plan_ms_median: float
    plan_ms_p95: float


def _hist_quantiles(hists: Iterable[list[list[int]]], qs: Sequence[float]) -> list[float]:
    counts = np.zeros(len(PLAN_BINS_MS) - 1)
    for h in hists:
        for i, c in h:
            counts[int(i)] += c
    total = counts.sum()
    if total == 0:
        return [float("nan")] * len(qs)
    cum = np.cumsum(counts) / total
    mids = np.sqrt(PLAN_BINS_MS[:-1] * PLAN_BINS_MS[1:])
    return [float(mids[int(np.searchsorted(cum, q))]) for q in qs]


def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else float("nan")


def _cell(planner: str, category: str, dims: int, rows: list[Row]) -> Cell:
    n = len(rows)
    status = [r.status for r in rows]
    m = [r.metrics for r in rows]
    clear = [x["min_clearance_m"] for x in m if x.get("min_clearance_m") is not None]
    ratios = [x["path_length_ratio"] for x, s in zip(m, status, strict=True)
              if s == "reached" and x.get("path_length_ratio") is not None]
    smooth = [x["smoothness_deg_per_m"] for x in m if x.get("smoothness_deg_per_m") is not None]
    p50, p95 = _hist_quantiles((x.get("plan_hist", []) for x in m), (0.5, 0.95))
    return Cell(planner, category, dims, n, status.count("reached") / n,
                status.count("collided") / n,
                (status.count("timeout") + status.count("stalled")) / n, _median(ratios),
                float(np.percentile(clear, 5)) if clear else float("nan"), _median(smooth),
                p50, p95)


def summarize(rows: Sequence[Row]) -> dict[tuple[str, str, int], Cell]:
    """Cells keyed by (planner, category, dims); category :data:`ALL` and dims 0 pool."""
    groups: dict[tuple[str, str, int], list[Row]] = {}
    for r in rows:
        p = r.key.planner
        for key in ((p, r.category, r.dims), (p, r.category, 0), (p, ALL, r.dims),
                    (p, ALL, 0)):
            groups.setdefault(key, []).append(r)
    return {k: _cell(*k, v) for k, v in groups.items()}


def _order(cells: dict[tuple[str, str, int], Cell]) -> tuple[list[str], list[str], list[int]]:
    planners = list(dict.fromkeys(k[0] for k in cells))
    cats = [c for c in CATEGORIES if any(k[1] == c for k in cells)]
    dims = sorted({k[2] for k in cells if k[2]}, reverse=True)
    return planners, cats, dims


def summary_csv(cells: dict[tuple[str, str, int], Cell]) -> str:
    """One line per cell (planner, category, dims), the pooled ones included."""
    planners, cats, dims = _order(cells)
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    names = [f.name for f in fields(Cell)]
    w.writerow(names)
    for p in planners:
        for c in [*cats, ALL]:
            for d in [*dims, 0]:
                cell = cells.get((p, c, d))
                if cell is not None:
                    w.writerow([_csv(getattr(cell, n)) for n in names])
    return out.getvalue()


def _csv(x: object) -> object:
    if isinstance(x, float):
        return "" if np.isnan(x) else f"{x:.6g}"
    return x


def _pct(x: float) -> str:
    return f"{100.0 * x:.0f}"


def _num(x: float, nd: int = 2) -> str:
    return "–" if np.isnan(x) else f"{x:.{nd}f}"


def _row(cell: Cell, label: str) -> str:
    return (f"| {label} | {cell.episodes} | {_pct(cell.success)} | {_pct(cell.collision)} "
            f"| {_pct(cell.timeout)} | {_num(cell.path_ratio, 3)} | {_num(cell.clearance_p5_m)} "
            f"| {_num(cell.smoothness_deg_per_m)} | {_num(cell.plan_ms_median, 3)} "
            f"| {_num(cell.plan_ms_p95, 3)} |")


HEAD = ("| {what} | episodes | success % | collision % | timeout % | path ratio | p5 clearance "
        "(m) | smoothness (deg/m) | plan median (ms) | plan p95 (ms) |\n"
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")


def success_matrix(cells: dict[tuple[str, str, int], Cell], dims: int,
                   what: str = "success") -> str:
    """Category by planner: the success (or ``collision``) rate in %, the best in bold."""
    planners, cats, _ = _order(cells)
    lines = [f"| category ({'2-D' if dims == 2 else '3-D' if dims == 3 else 'both'}) | "
             + " | ".join(planners) + " |", "| --- |" + " ---: |" * len(planners)]
    for c in [*cats, ALL]:
        vals = [getattr(cells[(p, c, dims)], what) if (p, c, dims) in cells else float("nan")
                for p in planners]
        best = np.nanmax(vals) if what == "success" else np.nanmin(vals)
        shown = [("**" + _pct(v) + "**") if v == best else _pct(v) for v in vals]
        label = f"{c} (moving)" if c in MOVING else c
        lines.append(f"| {label} | " + " | ".join(shown) + " |")
    return "\n".join(lines) + "\n"


def summary_markdown(cells: dict[tuple[str, str, int], Cell], *, title: str = "") -> str:
    """The success matrices (3-D, 2-D), each planner over all categories, and the full
    planner-by-category table."""
    planners, cats, dims = _order(cells)
    parts = [f"# {title}\n" if title else ""]
    for d in dims:
        parts.append(f"## Success rate by category, {d}-D (%)\n\n" + success_matrix(cells, d))
        parts.append(f"## Collision rate by category, {d}-D (%)\n\n"
                     + success_matrix(cells, d, "collision"))
    parts.append("## Each planner over every category\n\n" + HEAD.format(what="planner"))
    parts.append("\n".join(_row(cells[(p, ALL, 0)], p) for p in planners) + "\n")
    for d in dims:
        parts.append(f"## Planner by category, {d}-D\n\n" + HEAD.format(what="planner / "
                                                                         "category"))
        lines = [_row(cells[(p, c, d)], f"{p} / {c}") for p in planners for c in cats
                 if (p, c, d) in cells]
        parts.append("\n".join(lines) + "\n")
    return "\n".join(parts)
