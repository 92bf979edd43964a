"""A 300 s episode with 20 obstacles at dt 0.1 s, through the CLI, start-up included (issue 3).

Times `fluidnav run benchmarks/scenarios/long-transit.yaml --no-plot` as a user runs it (wall
clock of the whole process, the median of 3 after one warm-up that fills numba's cache), with
the default method (hybrid + rolling + MPC) and with the flow alone (ifds, fixed coefficients,
rate tracker: the configuration of issue 3). Also `fluidnav --help` for the start-up alone.

Run: .venv/bin/python benchmarks/bench_episode.py
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
EXE = Path(sys.executable).with_name("fluidnav")


def wall(args: list[str], repeat: int = 3) -> float:
    subprocess.run(args, check=True, capture_output=True)  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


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
        t_help = wall([str(EXE), "--help"])
        print(f"CLI start-up (fluidnav --help): {t_help:.2f} s")
        for label, path in (("ifds, fixed coefficients, rate tracker", flow_only),
                            ("hybrid + rolling + MPC (the default)", scene)):
            t = wall([str(EXE), "run", str(path), "--out", out, "--force", "--no-plot"])
            print(f"300 s episode, 20 obstacles, dt 0.1 s, {label}: {t:.2f} s wall"
                  " (CLI start-up included)")


if __name__ == "__main__":
    main()
