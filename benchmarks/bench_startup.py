"""Start-up and per-call costs (issue 14): what a new user waits for before anything happens.

- ``fluidnav --help`` and ``python -c "import fluidnav"``: the whole process's CPU time (least
  of 7 after a warm-up) and wall clock (median); target < 0.3 s each;
- ``fluidnav.ubar`` at one point, 10 obstacles, against its compiled kernel (target: within
  3x);
- the flow with 100 obstacles in view against 20 (target: at most 3x): obstacles of 1 to 4 m
  spread within 60 m of the point (the sensor's range), half spheres, half boxes; the weights
  that cannot move the flow by 1e-9 of its speed are left out (``flow.weighting.weights_into``).

Timings are the least of repeated runs of thread CPU time (a shared machine slows a process
down more than it lengthens its CPU time); the wall-clock medians are printed beside them.

Run: .venv/bin/python benchmarks/bench_startup.py
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

import fluidnav as fn  # noqa: E402
from _timing import command_times, target  # noqa: E402
from fluidnav.flow import ubar_point_into  # noqa: E402
from fluidnav.flow.weighting import weights_into  # noqa: E402

EXE = Path(sys.executable).with_name("fluidnav")
STARTUP_S = 0.3  # the target of each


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
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    h_wall, h_cpu = command_times([str(EXE), "--help"], repeat=7)
    print(f"CLI start-up, fluidnav --help: {h_cpu:.3f} s CPU (least), {h_wall:.3f} s wall "
          "(median)")
    i_wall, i_cpu = command_times([sys.executable, "-c", "import fluidnav"], repeat=7)
    p_wall, p_cpu = command_times([sys.executable, "-c", "pass"], repeat=7)
    print(f"import fluidnav: {i_cpu:.3f} s CPU, {i_wall:.3f} s wall (python itself {p_cpu:.3f} s"
          f" CPU, {p_wall:.3f} s wall)")
    for label, cpu, wl in (("fluidnav --help", h_cpu, h_wall),
                           ("import fluidnav", i_cpu, i_wall)):
        print(target(f"{label} (CPU)", cpu, STARTUP_S))
        print(target(f"{label} (wall)", wl, STARTUP_S))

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

    # the two sizes measured in turn, round after round, so that a change of the machine's
    # speed during the run (a shared machine's) falls on both: the least of each over the
    # rounds, per scene, then the median over 5 scenes
    p0 = np.zeros(3)
    per: dict[int, list[float]] = {20: [], 100: []}
    kept: dict[int, list[int]] = {20: [], 100: []}
    for seed in range(5):
        calls = {}
        for k in (20, 100):
            s = in_view(k, np.random.default_rng(seed))
            d = np.ascontiguousarray(s.data)
            calls[k] = lambda d=d: ubar_point_into(p0, g, d, prm, out)
            kept[k].append(weights_into(s.gamma(p0), np.ones(k), 1.5, 0.0, np.empty(k)))
        best = {20: np.inf, 100: np.inf}
        for _ in range(9):
            for k in (20, 100):
                best[k] = min(best[k], least(calls[k], number=1000, repeat=1)[0])
        for k in (20, 100):
            per[k].append(best[k])
    cost = {k: statistics.median(v) for k, v in per.items()}
    for k in (20, 100):
        print(f"flow at one point, {k} obstacles in view (60 m): {cost[k] * 1e6:.2f} us "
              f"(median of 5 scenes), weights kept {kept[k]}")
    print(f"100 obstacles against 20: {cost[100] / cost[20]:.2f}x (the two measured in turn)")
    print(target("100 obstacles against 20 (ratio)", cost[100] / cost[20], 3.0, unit="x"))


if __name__ == "__main__":
    main()
