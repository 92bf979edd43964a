"""A 300 s episode with 20 obstacles at dt 0.1 s, through the CLI, start-up included (issue 3).

Times `fluidnav run benchmarks/scenarios/long-transit.yaml --no-plot` as a user runs it, with
the default method (hybrid + rolling + MPC) and with the flow alone (ifds, fixed coefficients,
rate tracker: the configuration of issue 3): the wall clock of the whole process (median of 3
after one warm-up that fills numba's cache) and its CPU time (user + system, the least of the
3: the steadier figure on a shared machine). Also the same command with a 0.2-s episode, which
is the start-up alone (imports, numba loading its cached kernels, the envelopes). Target (issue
14): the default method under 1.5 s.

Run: .venv/bin/python benchmarks/bench_episode.py
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import yaml

sys.path.insert(0, os.path.dirname(__file__))

from _timing import KernelClock, command_times, target  # noqa: E402

HERE = Path(__file__).resolve().parent
EXE = Path(sys.executable).with_name("fluidnav")
EPISODE_S = 1.5  # the target for the default method


def main() -> None:
    scene = HERE / "scenarios" / "long-transit.yaml"
    with tempfile.TemporaryDirectory() as tmp:
        data = yaml.safe_load(scene.read_text())
        data["name"] = "long-transit-ifds"
        data["planner"] = {"name": "ifds", "rolling": {"enabled": False}}
        data["tracker"] = {"name": "rate"}
        flow_only = Path(tmp) / "long-transit-ifds.yaml"
        flow_only.write_text(yaml.safe_dump(data))
        out = os.path.join(tmp, "out")
        data = yaml.safe_load(scene.read_text())
        data["name"] = "long-transit-start"
        data["t_max_s"] = 0.2
        short = Path(tmp) / "long-transit-start.yaml"
        short.write_text(yaml.safe_dump(data))
        print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
        start_cpu = 0.0
        for label, path in (("start-up alone (a 0.2 s episode)", short),
                            ("ifds, fixed coefficients, rate tracker", flow_only),
                            ("hybrid + rolling + MPC (the default)", scene)):
            wall, cpu = command_times([str(EXE), "run", str(path), "--out", out, "--force",
                                       "--no-plot"], repeat=3)
            start_cpu = start_cpu or cpu
            print(f"long-transit (300 s, 20 obstacles, dt 0.1 s), {label}: {wall:.2f} s wall, "
                  f"{cpu:.2f} s CPU (CLI start-up included)")
        kernels = kernel_time(scene)
        print(f"  of the default's episode, the compiled kernels alone: {kernels:.2f} s CPU (in "
              f"this process); with the start-up, the least the command could cost with no "
              f"Python round the kernels: {start_cpu + kernels:.2f} s")
        print(target("default-method episode, CLI included (CPU)", cpu, EPISODE_S))
        print(target("default-method episode, CLI included (wall)", wall, EPISODE_S))


def kernel_time(scene: Path) -> float:
    """CPU seconds the episode of ``scene`` spends inside the compiled kernels (the least of
    3 runs in this process, after one that loads them)."""
    from fluidnav.scenarios.load import load_file
    from fluidnav.sim.episode import run_episode

    sc = load_file(scene).scenario
    run_episode(sc)
    best = float("inf")
    for _ in range(3):
        with KernelClock() as kc:
            run_episode(sc)
            best = min(best, kc.read())
    return best


if __name__ == "__main__":
    main()
