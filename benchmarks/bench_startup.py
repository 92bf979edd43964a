"""Start-up and per-call costs (issue 14): what a new user waits for before anything happens.

- ``fluidnav --help`` and ``python -c "import fluidnav"``, wall clock of the whole process
  (median of 7 after a warm-up; target < 0.3 s each);
- ``fluidnav.ubar`` at one point, 10 obstacles, against its compiled kernel (target: within
  3x);
- the flow with 100 obstacles in view against 20 (target: at most 3x): obstacles of 1 to 4 m
  spread within 60 m of the point (the sensor's range), half spheres, half boxes; the weights
  that cannot move the flow by 1e-9 of its speed are left out (``flow.kernel.weights_into``).

Timings are the least of repeated runs of thread CPU time (a shared machine slows a process
down more than it lengthens its CPU time); the wall-clock medians are printed beside them.

Run: .venv/bin/python benchmarks/bench_startup.py
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

import fluidnav as fn  # noqa: E402
from fluidnav.flow import ubar_point_into  # noqa: E402
from fluidnav.flow.kernel import weights_into  # noqa: E402

EXE = Path(sys.executable).with_name("fluidnav")


def wall(args: list[str], repeat: int = 7) -> float:
    subprocess.run(args, check=True, capture_output=True)  # warm-up (disk cache, .pyc)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def least(f: object, number: int = 4000, repeat: int = 15) -> tuple[float, float]:
    """(least thread CPU time per call, median wall time per call), s."""
    call = f  # type: ignore[assignment]
    call()  # type: ignore[operator]
    cpu, wl = [], []
    for _ in range(repeat):
        c0, w0 = time.thread_time(), time.perf_counter()
        for _ in range(number):
            call()  # type: ignore[operator]
        cpu.append((time.thread_time() - c0) / number)
        wl.append((time.perf_counter() - w0) / number)
    return min(cpu), statistics.median(wl)


def in_view(k: int, rng: np.random.Generator, radius: float = 60.0) -> fn.ObstacleSet:
    """``k`` obstacles within ``radius`` of the origin (none containing it)."""
    obs: list[fn.Obstacle] = []
    while len(obs) < k:
        c = rng.uniform(-radius, radius, 3)
        size = float(rng.uniform(1.0, 4.0))
        if np.linalg.norm(c) > radius or np.linalg.norm(c) < 2 * size + 2:
            continue
        obs.append(fn.sphere(c, size) if len(obs) % 2 else
                   fn.cuboid(c, rng.uniform(1.0, 3.0, 3), orientation=rng.uniform(-1, 1, 3)))
    return fn.ObstacleSet.from_obstacles(obs)


def main() -> None:
    print(f"CLI start-up, fluidnav --help: {wall([str(EXE), '--help']):.3f} s wall (median)")
    t_import = wall([sys.executable, "-c", "import fluidnav"])
    t_python = wall([sys.executable, "-c", "pass"])
    print(f"import fluidnav: {t_import:.3f} s wall (median; python itself {t_python:.3f} s)")

    rng = np.random.default_rng(0)
    params = fn.FlowParams(speed=1.5)
    prm = params.array
    p, g, out = np.array([0.0, 1.0, 2.0]), np.array([100.0, 0.0, 0.0]), np.empty(3)
    oset = in_view(10, rng)
    data = np.ascontiguousarray(oset.data)
    k_cpu, k_wall = least(lambda: ubar_point_into(p, g, data, prm, out))
    u_cpu, u_wall = least(lambda: fn.ubar(p, g, oset, params))
    print(f"ubar at one point, 10 obstacles: public fluidnav.ubar {u_cpu * 1e6:.2f} us, kernel "
          f"{k_cpu * 1e6:.2f} us: {u_cpu / k_cpu:.2f}x (wall medians {u_wall * 1e6:.2f} / "
          f"{k_wall * 1e6:.2f} us)")

    p0 = np.zeros(3)
    cost = {}
    for k in (20, 100):
        per, kept = [], []
        for seed in range(5):
            s = in_view(k, np.random.default_rng(seed))
            d = np.ascontiguousarray(s.data)
            per.append(least(lambda d=d: ubar_point_into(p0, g, d, prm, out), number=2000,
                             repeat=9)[0])
            kept.append(weights_into(s.gamma(p0), np.ones(k), 1.5, 0.0, np.empty(k)))
        cost[k] = statistics.median(per)
        print(f"flow at one point, {k} obstacles in view (60 m): {cost[k] * 1e6:.2f} us "
              f"(median of 5 scenes), weights kept {kept}")
    print(f"100 obstacles against 20: {cost[100] / cost[20]:.2f}x")


if __name__ == "__main__":
    main()
