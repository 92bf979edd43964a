"""One planning cycle with 20 known obstacles (issue 4): rolling optimisation (default grid and
horizon), the collision-cone layer and the MPC step, timed cycle by cycle along a real run.

Run: .venv/bin/python benchmarks/bench_planning.py
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from fluidnav.scenarios.load import load_file
from fluidnav.sim.config import SensorConfig
from fluidnav.sim.episode import run_episode

HERE = Path(__file__).resolve().parent


def main() -> None:
    sc = load_file(HERE / "scenarios" / "planning-20.yaml").scenario
    sc = replace(sc, sensor=SensorConfig(range_m=1000.0))  # all 20 known in every cycle
    run_episode(replace(sc, t_max_s=5.0))  # compile and warm the caches
    cpu0 = time.process_time()
    r = run_episode(sc)
    cpu = time.process_time() - cpu0
    ms = r.planning_s[np.isfinite(r.planning_s)] * 1e3
    print(f"planning cycle, 20 known obstacles ({len(sc.obstacles)} in the scene, "
          f"{sum(o.is_moving for o in sc.obstacles)} moving), hybrid + rolling + MPC,"
          f" {len(ms)} cycles ({r.status}):")
    print(f"  median {np.median(ms):.3f} ms, p95 {np.percentile(ms, 95):.3f} ms, "
          f"max {np.max(ms):.3f} ms (wall, each cycle: sensing, rolling, cone, LOS, MPC)")
    evade = r.mode == "evade"
    if evade.any():
        print(f"  while evading ({int(evade.sum())} cycles): median "
              f"{np.median(r.planning_s[evade] * 1e3):.3f} ms")
    print(f"  whole episode {cpu:.2f} s CPU for {r.t[-1]:.0f} s simulated")


if __name__ == "__main__":
    main()
