"""What the rolling search's defaults cost and buy (issue 14): the default against cheaper ones.

For the default search (grid ``(3, 3, 4)`` every 5 cycles, 2 refinements) and two cheaper ones
(``refine_iterations: 0, regrid_every: 10``, about one candidate a cycle; ``refine_iterations:
1``), prints

- the planning cycle of ``benchmarks/scenarios/planning-20.yaml`` (as ``bench_planning.py``
  times it: median and p95 of the thread's CPU time, the least of 3 runs) and, of it, the
  compiled kernels alone (``_timing.KernelClock``);
- the outcomes of the first 1 000 ``hybrid`` episodes of the standard suite (the episodes of
  ``bench_suite.py``, evaluation family 0) with the kinematic vehicle: how many reach their goal
  and collide, and the least clearance to a solid over all of them.

Issue 14's planning-cycle targets (median < 0.3 ms, p95 < 1 ms) are below what the default
search's kernels take; the cheaper searches take less, but collide where the default does not.

Run: .venv/bin/python benchmarks/bench_search.py [--episodes 1000] [--workers 2]
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from bench_planning import figures  # noqa: E402
from bench_suite import ids  # noqa: E402
from fluidnav.bench.runner import MARGIN  # noqa: E402
from fluidnav.bench.standard import SuiteSpec, episode, parse_id  # noqa: E402

HERE = Path(__file__).resolve().parent
SEARCHES: dict[str, dict[str, Any]] = {
    "default": {},
    "refine_iterations 0, regrid_every 10": {"refine_iterations": 0, "regrid_every": 10},
    "refine_iterations 1": {"refine_iterations": 1},
}


def _scenario(data: dict[str, Any], rolling: dict[str, Any]) -> Any:
    from fluidnav.scenarios import scenario_from_data

    data = copy.deepcopy(data)
    data["planner"] = {"name": "hybrid", "safety_margin_m": MARGIN, **(
        {"rolling": rolling} if rolling else {})}
    return scenario_from_data(data).scenario


def one(job: tuple[str, dict[str, Any]]) -> tuple[str, str, float]:
    """(episode id, status, least clearance) of one standard-suite episode."""
    from fluidnav.sim.episode import run_episode

    eid, rolling = job
    cat, dims, index = parse_id(eid)
    res = run_episode(_scenario(episode(SuiteSpec(), cat, dims, index).data, rolling),
                      seed=index)
    return eid, res.status, float(np.min(res.clearance))


def cycle_figures(rolling: dict[str, Any]) -> dict[str, float]:
    """Median and p95 (ms) of planning-20's cycles and of their kernels alone."""
    from fluidnav.scenarios.load import parse_text

    sc = _scenario(parse_text((HERE / "scenarios" / "planning-20.yaml").read_text()), rolling)
    best, _, _ = figures(sc)
    return {"med": best["cmed"] * 1e3, "p95": best["cp95"] * 1e3,
            "kmed": best["kmed"] * 1e3, "kp95": best["kp95"] * 1e3}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    todo = ids(args.episodes)
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    for label, rolling in SEARCHES.items():
        f = cycle_figures(rolling)
        t0 = time.perf_counter()
        with ProcessPoolExecutor(args.workers) as ex:
            rows = list(ex.map(one, [(e, rolling) for e in todo], chunksize=8))
        status = [s for _, s, _ in rows]
        bad = [f"{e} {s} ({c:.2f} m)" for e, s, c in rows if s != "reached"]
        print(f"{label}: planning-20 cycle median {f['med']:.3f} ms, p95 {f['p95']:.3f} ms; its "
              f"kernels alone median {f['kmed']:.3f} ms, p95 {f['kp95']:.3f} ms. Standard suite, "
              f"{len(rows)} episodes ({time.perf_counter() - t0:.0f} s): "
              f"{status.count('reached')} reached, {status.count('collided')} collided, least "
              f"clearance {min(c for _, _, c in rows):.2f} m"
              + (f"; not reached: {', '.join(bad)}" if bad else ""), flush=True)


if __name__ == "__main__":
    main()
