"""One planning cycle with 20 known obstacles (issues 4 and 14): rolling optimisation (default
grid and horizon), the collision-cone layer and the MPC step, timed cycle by cycle along a real
run.

Each cycle (sensing, rolling, cone, LOS, MPC) is timed twice over, in two runs of the same
episode: by the wall clock (``EpisodeResult.planning_s``) and by the thread's CPU time (the
episode's clock swapped for ``time.thread_time`` in this process only; on a shared machine a
cycle's CPU time is the steadier figure). Each is the least of ``REPEAT`` runs' medians and 95th
percentiles. Targets (issue 14): median < 0.3 ms, p95 < 1 ms. Last, the same cycles with only
the time spent inside the compiled kernels counted (``_timing.KernelClock``): the least a cycle
could cost if no Python ran round its kernels.

Run: .venv/bin/python benchmarks/bench_planning.py
"""

from __future__ import annotations

import os
import sys
import time
import types
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

import fluidnav.sim.episode as episode  # noqa: E402
from _timing import KernelClock, target  # noqa: E402
from fluidnav.scenarios.load import load_file  # noqa: E402
from fluidnav.sim.config import Scenario, SensorConfig  # noqa: E402
from fluidnav.sim.result import EpisodeResult  # noqa: E402

HERE = Path(__file__).resolve().parent
REPEAT = 3
MEDIAN_MS, P95_MS = 0.3, 1.0  # the targets


def cycles(sc: Scenario, clock: Callable[[], float]
           ) -> tuple[np.ndarray, EpisodeResult, float]:
    """(each cycle's time in s, the result, the episode's CPU time in s) with ``clock``."""
    saved = episode.time
    episode.time = types.SimpleNamespace(perf_counter=clock)  # type: ignore[assignment]
    try:
        cpu0 = time.process_time()
        r = episode.run_episode(sc)
        cpu = time.process_time() - cpu0
    finally:
        episode.time = saved
    return r.planning_s[np.isfinite(r.planning_s)], r, cpu


def figures(sc: Scenario) -> tuple[dict[str, float], np.ndarray, EpisodeResult]:
    """The least over ``REPEAT`` runs of ``sc`` (all its obstacles known in every cycle, the
    caches warm) of each figure, s: the cycles' wall-clock median and p95 (``wmed``,
    ``wp95``), thread CPU (``cmed``, ``cp95``) and compiled kernels alone (``kmed``,
    ``kp95``: the floor of a cycle with no Python), and the episode's CPU (``cpu``); with the
    last run's wall-clock cycles and result."""
    sc = replace(sc, sensor=SensorConfig(range_m=1000.0))
    episode.run_episode(replace(sc, t_max_s=5.0))  # compile and warm the caches
    figs: dict[str, list[float]] = {
        k: [] for k in ("wmed", "wp95", "cmed", "cp95", "cpu", "kmed", "kp95")}
    for _ in range(REPEAT):
        wall, r, _ = cycles(sc, time.perf_counter)
        cpu, _, ep_cpu = cycles(sc, time.thread_time)
        with KernelClock() as kc:
            floor, _, _ = cycles(sc, kc.read)
        for key, times in (("w", wall), ("c", cpu), ("k", floor)):
            figs[key + "med"].append(float(np.median(times)))
            figs[key + "p95"].append(float(np.percentile(times, 95)))
        figs["cpu"].append(ep_cpu)
    return {k: min(v) for k, v in figs.items()}, wall, r


def main() -> None:
    sc = load_file(HERE / "scenarios" / "planning-20.yaml").scenario
    best, wall, r = figures(sc)
    print(f"planning cycle, 20 known obstacles ({len(sc.obstacles)} in the scene, "
          f"{sum(o.is_moving for o in sc.obstacles)} moving), hybrid + rolling + MPC,"
          f" {len(wall)} cycles ({r.status}), least of {REPEAT} runs:")
    print(f"  CPU:  median {best['cmed'] * 1e3:.3f} ms, p95 {best['cp95'] * 1e3:.3f} ms")
    print(f"  wall: median {best['wmed'] * 1e3:.3f} ms, p95 {best['wp95'] * 1e3:.3f} ms "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    evade = r.mode == "evade"
    if evade.any():
        print(f"  while evading ({int(evade.sum())} cycles): median wall "
              f"{np.median(r.planning_s[evade] * 1e3):.3f} ms")
    print(f"  whole episode {best['cpu']:.2f} s CPU for {r.t[-1]:.0f} s simulated")
    print(f"  of a cycle, the compiled kernels alone (CPU, dispatch included; the least a cycle "
          f"with no Python round them could cost): median {best['kmed'] * 1e3:.3f} ms, "
          f"p95 {best['kp95'] * 1e3:.3f} ms")
    print(target("median cycle (CPU)", best["cmed"], MEDIAN_MS * 1e-3, "ms"))
    print(target("p95 cycle (CPU)", best["cp95"], P95_MS * 1e-3, "ms"))
    print(target("median cycle (wall)", best["wmed"], MEDIAN_MS * 1e-3, "ms"))
    print(target("p95 cycle (wall)", best["wp95"], P95_MS * 1e-3, "ms"))


if __name__ == "__main__":
    main()
