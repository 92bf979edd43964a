"""Dense static clutter (issue 13): outcomes and clearances over random scenes, per planner.

Runs :func:`fluidnav.scenarios.generate.clutter_scenes` (1 to 20 mixed, rotated shapes between
a start and a goal 60-150 m apart) with

- ``default``: the default planner and vehicle (hybrid + rolling + MPC, kinematic vehicle);
- ``ifds-fixed``: the plain IFDS with fixed coefficients (rho0 = sigma0 = 1), no escape, on
  the same kinematic vehicle;
- ``ifds-fixed/point``: the same flow followed exactly by the point vehicle (the plain flow
  itself: where it stalls the point stops dead);

and prints, per method, the counts of reached / collided / stalled / timeout and the least
clearance to the solids and to the envelopes over all scenes (``fluidnav.bench.suite``'s
summary table), then the failed scenes with their reasons.

Run: .venv/bin/python benchmarks/bench_clutter.py [--scenes 2000] [--seed 13] [--workers 2]
[--methods default,ifds-fixed,ifds-fixed/point]. The default planner takes about 1 s of CPU
a scene, the other two less: the 2000 scenes take the better part of an hour on 2 cores.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from typing import Any

from fluidnav.bench.suite import summary_table, with_method
from fluidnav.metrics import episode_metrics
from fluidnav.scenarios.generate import clutter_scenes
from fluidnav.sim.config import Scenario
from fluidnav.sim.episode import run_episode

METHODS = ("default", "ifds-fixed", "ifds-fixed/point")


def scenario_for(sc: Scenario, method: str) -> Scenario:
    """The scene as ``method`` runs it."""
    if method == "default":
        return sc
    if method == "ifds-fixed/point":
        sc = replace(sc, vehicle=replace(sc.vehicle, model="point"))
    return with_method(sc, "ifds-fixed")


def run(job: tuple[int, int, str]) -> dict[str, Any]:
    """One scene (seed, index) with one method: its row of metrics."""
    seed, index, method = job
    sc = clutter_scenes(seed, 1, first=index)[0]
    result = run_episode(scenario_for(sc, method))
    return {"scenario": f"{seed}/{index}", "method": method, **episode_metrics(result)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--methods", default=",".join(METHODS),
                    help=f"comma-separated, of: {', '.join(METHODS)}")
    args = ap.parse_args()
    methods = [m.strip() for m in args.methods.split(",")]
    if unknown := [m for m in methods if m not in METHODS]:
        ap.error(f"--methods: unknown {', '.join(unknown)}")
    jobs = [(args.seed, i, m) for m in methods for i in range(args.scenes)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(run, jobs, chunksize=4))
    wall = time.perf_counter() - t0
    print(f"{args.scenes} clutter scenes (seed {args.seed}), {len(jobs)} episodes in "
          f"{wall / 60:.1f} min on {args.workers} workers\n")
    print(summary_table(rows))
    for r in rows:
        if r["status"] != "reached":
            print(f"{r['method']:18s} {r['scenario']:>9s} {r['status']:9s} "
                  f"clearance {r['min_clearance_m']:.2f} envelope "
                  f"{r['min_envelope_clearance_m']:.2f}: {r['reason']}")


if __name__ == "__main__":
    main()
