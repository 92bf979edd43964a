"""Throughput of the benchmark runner (issue 11): hybrid episodes of the standard suite.

1. 1 000 ``hybrid`` episodes of the standard suite (the first 42 of each category and
   dimension, taken index by index so that every category is in) with 2 local workers, into a
   fresh results database: the wall time (target: under 5 minutes on the 2-core machine).
2. The same first 240 episodes with 1 worker and with 2 workers: the rates and their ratio
   (target: 2 workers at least 1.8 times one). Worker start-up is included in both.

Run: .venv/bin/python benchmarks/bench_suite.py [--episodes 1000] [--scaling 240]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from fluidnav.bench.runner import PlannerSpec, run_suite
from fluidnav.bench.standard import SuiteSpec, episode, episode_ids, parse_id
from fluidnav.bench.store import Store


def ids(count: int) -> list[str]:
    """``count`` episode ids, index by index over every category and dimension."""
    per = -(-count // 24)
    every = episode_ids(per)
    every.sort(key=lambda e: (parse_id(e)[2], every.index(e)))
    return every[:count]


def timed(spec: SuiteSpec, which: list[str], workers: int) -> float:
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "bench.sqlite") as store:
        t0 = time.perf_counter()
        run_suite(spec, which, [PlannerSpec("hybrid")], store, workers=workers)
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--scaling", type=int, default=240)
    args = ap.parse_args()
    spec = SuiteSpec()
    episode(spec, "crossing", 3, 0)  # compile this process's kernels (the workers' are cached)
    timed(spec, ids(24), 2)  # warm-up: fills numba's cache for the workers
    t = timed(spec, ids(args.episodes), 2)
    print(f"{args.episodes} hybrid episodes of the standard suite, 2 workers: {t:.1f} s wall "
          f"({args.episodes / t:.2f} episodes/s; target < 300 s)")
    small = ids(args.scaling)
    t1 = timed(spec, small, 1)
    t2 = timed(spec, small, 2)
    print(f"{args.scaling} hybrid episodes: 1 worker {args.scaling / t1:.2f} episodes/s, "
          f"2 workers {args.scaling / t2:.2f} episodes/s: {t1 / t2:.2f}x (target >= 1.8x)")


if __name__ == "__main__":
    main()
