"""Tune the baselines' options on the TUNING seed family of the standard suite.

Every baseline with options (apf, vo, dwa, modulation, orca) is run with each setting of a
small grid over its main parameters on the tuning family (seed family 1000: other draws of
the same twelve categories, never the evaluation family 0 of the README's table), a few
episodes per category and dimension. The score of a setting is its success rate minus its
collision rate over those episodes (ties: the larger 5th-percentile clearance); the best
setting of each planner is printed as a Markdown table and is what the planner's ``Options``
defaults hold. The results database resumes, so an interrupted tuning goes on where it
stopped.

Run: .venv/bin/python benchmarks/tune.py [--episodes 2] [--workers 2] [--db tune.sqlite]
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path
from typing import Any

from fluidnav.bench.runner import PlannerSpec, run_suite, selected
from fluidnav.bench.standard import SuiteSpec, episode_ids
from fluidnav.bench.store import Store
from fluidnav.bench.summary import ALL, summarize

TUNING_FAMILY = 1000

GRIDS: dict[str, dict[str, list[Any]]] = {
    "apf": {"k_rep": [2.0, 8.0, 30.0], "influence_m": [5.0, 10.0], "predict_s": [0.0, 3.0]},
    "vo": {"horizon_s": [6.0, 12.0, 20.0], "window_s": [2.0, 4.0, 8.0]},
    "dwa": {"horizon_s": [5.0, 8.0, 12.0], "w_clearance": [0.5, 1.0, 2.0]},
    "modulation": {"rho": [0.5, 1.0, 2.0, 4.0], "tail_effect": [False, True]},
    "orca": {"time_horizon_s": [5.0, 10.0, 20.0], "radius_pad_m": [0.0, 0.5, 1.5]},
}
"""Planner -> option -> the values tried (every combination)."""

REFINE: dict[str, list[dict[str, Any]]] = {
    "apf": [{"k_rep": 100.0, "influence_m": 10.0, "predict_s": 3.0},
            {"k_rep": 30.0, "influence_m": 15.0, "predict_s": 3.0},
            {"k_rep": 100.0, "influence_m": 15.0, "predict_s": 3.0},
            {"k_rep": 30.0, "influence_m": 10.0, "predict_s": 6.0},
            {"k_rep": 100.0, "influence_m": 15.0, "predict_s": 6.0}],
    "modulation": [{"rho": 8.0, "tail_effect": False}, {"rho": 16.0, "tail_effect": False}],
    "orca": [{"time_horizon_s": 40.0, "radius_pad_m": 1.5},
             {"time_horizon_s": 20.0, "radius_pad_m": 3.0},
             {"time_horizon_s": 40.0, "radius_pad_m": 3.0}],
}
"""A second round beyond the edge of the grid, where its best setting lay on it (apf: the
largest gain, influence and prediction; modulation: the largest rho; orca: the longest
horizon and the largest pad)."""


def settings(planner: str) -> list[PlannerSpec]:
    """Every combination of a planner's grid, then its second round (``REFINE``)."""
    grid = GRIDS[planner]
    keys = list(grid)
    return [PlannerSpec(planner, tuple(zip(keys, values, strict=True)))
            for values in itertools.product(*(grid[k] for k in keys))] + [
        PlannerSpec(planner, tuple((k, extra[k]) for k in keys))
        for extra in REFINE.get(planner, [])]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2, help="per category and dimension")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--db", type=Path, default=Path("out/tune.sqlite"))
    ap.add_argument("--planners", default=",".join(GRIDS))
    args = ap.parse_args()
    spec = SuiteSpec(seed=TUNING_FAMILY)
    ids = episode_ids(args.episodes)
    lines = ["| planner | tuned options | success % | collision % | p5 clearance (m) | "
             "settings tried |", "| --- | --- | ---: | ---: | ---: | ---: |"]
    t0 = time.perf_counter()
    with Store(args.db) as store:
        for planner in args.planners.split(","):
            scored = []
            for ps in settings(planner):
                # each setting is its own planner name in the store's eyes: run one at a time
                configs = run_suite(spec, ids, [ps], store, workers=args.workers)
                cell = summarize(selected(store, spec, ids, configs))[(planner, ALL, 0)]
                scored.append((cell.success - cell.collision, cell.clearance_p5_m, ps, cell))
                print(f"{planner} {dict(ps.options)}: success {cell.success:.2f}, collision "
                      f"{cell.collision:.2f}, p5 clearance {cell.clearance_p5_m:.2f} m",
                      flush=True)
            scored.sort(key=lambda s: (s[0], s[1]), reverse=True)
            _, _, best, cell = scored[0]
            opts = ", ".join(f"{k}: {v}" for k, v in best.options)
            lines.append(f"| {planner} | {opts} | {100 * cell.success:.0f} | "
                         f"{100 * cell.collision:.0f} | {cell.clearance_p5_m:.2f} | "
                         f"{len(scored)} |")
    print(f"\ntuning family {TUNING_FAMILY}, {len(ids)} episodes per setting "
          f"({args.episodes} per category and dimension), {time.perf_counter() - t0:.0f} s\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
