"""Throughput of the benchmark runner (issue 11): hybrid episodes of the standard suite.

1. 1 000 ``hybrid`` episodes of the standard suite (the first 42 of each category and
   dimension, taken index by index so that every category is in) with 2 local workers, into a
   fresh results database: the wall time (target: under 5 minutes on the 2-core machine).
2. The same first 240 episodes with 1 worker and with 2 workers: the rates and their ratio
   (target: 2 workers at least 1.8 times one). Worker start-up is included in both.

Run: .venv/bin/python benchmarks/bench_suite.py [--episodes 1000] [--scaling 240]
(``--episodes 0``: the scaling only)
"""

from __future__ import annotations

import argparse
import resource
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
    place = {e: i for i, e in enumerate(every)}
    every.sort(key=lambda e: (parse_id(e)[2], place[e]))
    return every[:count]


def _cpu() -> float:
    """CPU seconds of this process and of its children that have ended."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def timed(spec: SuiteSpec, which: list[str], workers: int) -> tuple[float, float]:
    """Wall and CPU seconds of running ``which`` with ``workers`` into a fresh database."""
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "bench.sqlite") as store:
        t0, c0 = time.perf_counter(), _cpu()
        run_suite(spec, which, [PlannerSpec("hybrid")], store, workers=workers)
        return time.perf_counter() - t0, _cpu() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--scaling", type=int, default=240)
    args = ap.parse_args()
    spec = SuiteSpec()
    episode(spec, "crossing", 3, 0)  # compile this process's kernels (the workers' are cached)
    timed(spec, ids(24), 2)  # warm-up: fills numba's cache for the workers
    if args.episodes:
        t, c = timed(spec, ids(args.episodes), 2)
        print(f"{args.episodes} hybrid episodes of the standard suite, 2 workers: {t:.1f} s "
              f"wall ({args.episodes / t:.2f} episodes/s, {60 * args.episodes / t:.0f} per "
              f"minute; target < 300 s), {c / args.episodes * 1e3:.0f} ms CPU per episode")
    small = ids(args.scaling)
    t1, c1 = timed(spec, small, 1)
    t2, c2 = timed(spec, small, 2)
    n = args.scaling
    print(f"{n} hybrid episodes: 1 worker {n / t1:.2f} episodes/s, 2 workers {n / t2:.2f} "
          f"episodes/s: {t1 / t2:.2f}x (target >= 1.8x); CPU per episode {c1 / n * 1e3:.0f} "
          f"and {c2 / n * 1e3:.0f} ms (on a machine shared with other work the wall-clock "
          f"ratio is bounded by the cores left free; the CPU shows what 2 free cores would "
          f"give: {c1 / c2 * 2:.2f}x at most)")


if __name__ == "__main__":
    main()
