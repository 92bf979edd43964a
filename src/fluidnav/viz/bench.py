"""Pictures of a benchmark: success by category, clearance and planning-time distributions."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..bench.runner import PLAN_BINS_MS
from ..bench.standard import CATEGORIES
from ..bench.store import Row
from ..bench.summary import Cell
from .style import _agg

__all__ = ["save_bench_plots"]


def _planners(rows: Sequence[Row]) -> list[str]:
    return list(dict.fromkeys(r.key.planner for r in rows))


def _success(cells: dict[tuple[str, str, int], Cell], planners: list[str], dims: list[int],
             path: Path) -> Path:
    plt = _agg()
    cats = [c for c in CATEGORIES if any(k[1] == c for k in cells)]
    fig, axes = plt.subplots(len(dims), 1, figsize=(12, 3.2 * len(dims)), squeeze=False)
    width = 0.8 / max(len(planners), 1)
    x = np.arange(len(cats))
    for ax, d in zip(axes[:, 0], dims, strict=True):
        for j, p in enumerate(planners):
            vals = [100.0 * cells[(p, c, d)].success if (p, c, d) in cells else np.nan
                    for c in cats]
            ax.bar(x + (j - (len(planners) - 1) / 2) * width, vals, width, label=p)
        ax.set_xticks(x, cats, rotation=20, ha="right")
        ax.set_ylabel("success (%)")
        ax.set_ylim(0, 105)
        ax.set_title(f"{d}-D")
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(ncol=min(len(planners), 9), fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _clearance(rows: Sequence[Row], planners: list[str], path: Path) -> Path:
    plt = _agg()
    fig, ax = plt.subplots(figsize=(7, 4))
    for p in planners:
        c = np.sort([r.metrics["min_clearance_m"] for r in rows if r.key.planner == p
                     and r.metrics.get("min_clearance_m") is not None])
        if c.size:
            ax.step(c, np.arange(1, c.size + 1) / c.size, where="post", label=p)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("least clearance of an episode (m)")
    ax.set_ylabel("share of episodes at or below")
    ax.set_xlim(-1.0, 10.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _planning(rows: Sequence[Row], planners: list[str], path: Path) -> Path:
    plt = _agg()
    fig, ax = plt.subplots(figsize=(7, 4))
    mids = np.sqrt(PLAN_BINS_MS[:-1] * PLAN_BINS_MS[1:])
    for p in planners:
        counts = np.zeros(len(mids))
        for r in rows:
            if r.key.planner == p:
                for i, c in r.metrics.get("plan_hist", []):
                    counts[int(i)] += c
        if counts.sum():
            ax.step(mids, np.cumsum(counts) / counts.sum(), where="mid", label=p)
    ax.set_xscale("log")
    ax.set_xlabel("planning time of a cycle (ms)")
    ax.set_ylabel("share of cycles at or below")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def save_bench_plots(cells: dict[tuple[str, str, int], Cell], rows: Sequence[Row],
                     out_dir: Path) -> list[Path]:
    """Write ``success.png`` (success by category, a panel per dimension), ``clearance.png``
    and ``planning.png`` (cumulative distributions per planner) into ``out_dir``."""
    planners = _planners(rows)
    dims = sorted({r.dims for r in rows}, reverse=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [_success(cells, planners, dims, out_dir / "success.png"),
            _clearance(rows, planners, out_dir / "clearance.png"),
            _planning(rows, planners, out_dir / "planning.png")]
