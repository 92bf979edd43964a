"""A 300 s REMUS 100 episode at dt 0.02 s through the CLI, start-up included (issue 10).

Times `fluidnav run benchmarks/scenarios/remus-transit.yaml --no-plot` as a user runs it (wall
clock and CPU time of the whole process, the least of 3 after one warm-up that fills numba's
cache): the 6-DOF model integrated every 0.02 s, the planner (hybrid + rolling + turn check, 16
static obstacles and 4 crossing vessels) at 10 Hz, ILOS and the fin and propeller autopilots at
50 Hz, in a 0.3 m/s cross-current. Also the same episode in open water (the obstacles
removed), and the model's RK4 step alone.

Run: .venv/bin/python benchmarks/bench_remus100.py
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from _timing import run_cpu
from bench_episode import EXE

HERE = Path(__file__).resolve().parent


def wall(cmd: list[str], repeats: int = 3) -> tuple[float, float]:
    """Least wall time and least CPU time (user + system) of ``repeats`` runs of ``cmd``, s
    (one run before them warms the caches); on a shared machine the CPU time is the steadier."""
    run_cpu(cmd)
    runs = [run_cpu(cmd) for _ in range(repeats)]
    return min(w for w, _ in runs), min(c for _, c in runs)


def rk4_step_us() -> float:
    from fluidnav.vehicles import make_vehicle
    from fluidnav.vehicles.remus100 import Remus100Params

    veh = make_vehicle(Remus100Params(), 3)
    s = veh.initial_state((0.0, 0.0, 10.0), 0.0, 0.0)
    cur = np.array([0.0, 0.3, 0.0])
    veh.step(s, (0.05, 0.0, 1500.0), 0.02, cur)
    runs = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(2000):
            s = veh.step(s, (0.05, 0.0, 1500.0), 0.02, cur)
        runs.append((time.perf_counter() - t0) / 2000 * 1e6)
    return statistics.median(runs)


def main() -> None:
    scene = HERE / "scenarios" / "remus-transit.yaml"
    with tempfile.TemporaryDirectory() as tmp:
        data = yaml.safe_load(scene.read_text())
        data["name"] = "remus-open-water"
        data["obstacles"] = []
        open_water = Path(tmp) / "remus-open-water.yaml"
        open_water.write_text(yaml.safe_dump(data))
        out = os.path.join(tmp, "out")
        for label, path in (("20 obstacles (16 static, 4 vessels)", scene),
                            ("open water", open_water)):
            t, cpu = wall([str(EXE), "run", str(path), "--out", out, "--force", "--no-plot"])
            print(f"300 s remus100 episode, dt 0.02 s, planner 10 Hz, autopilots 50 Hz, "
                  f"0.3 m/s current, {label}: {t:.2f} s wall, {cpu:.2f} s CPU (CLI start-up "
                  f"included; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    print(f"remus100 RK4 step of 0.02 s (one vehicle.step call): {rk4_step_us():.1f} us")


if __name__ == "__main__":
    main()
