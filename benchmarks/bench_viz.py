"""Speed and size of the pictures of a 300 s run (issue 5). Prints one line per figure.

Targets: ``trajectory.png`` under 3 s, ``animation.gif`` under 30 s and under 10 MB.

Run: .venv/bin/python benchmarks/bench_viz.py [--scenario NAME]

By default the run is synthetic: the point model through a 450 m scene with 20 obstacles (two of
them moving) for 300 s at dt = 0.1 s (3001 samples), with two made-up evade intervals, so the
benchmark does not depend on the simulator. ``--scenario NAME`` times a real run of a built-in
scenario instead (its own length).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fluidnav import FlowParams, integrate_point_model
from fluidnav.obstacles import cuboid, cylinder, ellipsoid, sphere
from fluidnav.sim.config import Scenario
from fluidnav.sim.result import EpisodeResult

T_PNG, T_GIF, MAX_GIF_BYTES = 3.0, 30.0, 10_000_000


def synthetic_run(duration_s: float = 300.0, dt: float = 0.1) -> EpisodeResult:
    """A 300 s run of the point model through 20 obstacles, with fake evade intervals."""
    rng = np.random.default_rng(5)
    obs = [cylinder((x, rng.uniform(-25, 25), 20.0), 2.5, 40.0, id=f"pile{i}")
           for i, x in enumerate(np.linspace(40, 400, 14))]
    obs += [sphere((150.0, 18.0, 24.0), 6.0, id="rock"),
            cuboid((300.0, -20.0, 25.0), (8.0, 4.0, 5.0), orientation=(0.5, 0, 0), id="wreck"),
            ellipsoid((100.0, 60.0, 20.0), (6.0, 2.0, 2.0), velocity=(0.0, -0.6, 0.0), id="v1"),
            ellipsoid((330.0, -50.0, 22.0), (6.0, 2.0, 2.0), velocity=(0.0, 0.5, 0.0), id="v2"),
            sphere((220.0, -30.0, 30.0), 5.0, id="mound"),
            sphere((380.0, 30.0, 15.0), 4.0, appear_at=120.0, id="late")]
    sc = Scenario(name="bench-300s", dims=3, start=(0.0, 0.0, 20.0), goal=(460.0, 0.0, 20.0),
                  obstacles=tuple(obs), depth_limits_m=(2.0, 80.0), t_max_s=duration_s)
    n_steps = int(round(duration_s / dt))
    path = integrate_point_model(sc.start, sc.goal, [o.grown(1.5) for o in obs],
                                 FlowParams(speed=1.5), dt=dt, tol=0.5, max_steps=n_steps)
    p, t = path.positions, path.times
    n = len(t)
    d = np.diff(p, axis=0)
    d = np.vstack([d, d[-1:]])
    psi = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    theta = -np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))
    mode = np.full(n, "track", dtype=object)
    ev = ((t > 50) & (t < 75)) | ((t > 200) & (t < 220))
    mode[ev] = "evade"
    mode[((t >= 75) & (t < 85)) | ((t >= 220) & (t < 230))] = "recover"
    dist = np.stack([np.linalg.norm(p - np.array([o.position_at(x) for x in t]), axis=1)
                     - o.bounding_radius for o in obs], axis=1)
    thr = np.where(ev, np.where(t < 100, 16, 17), -1)
    target = np.where(ev[:, None], p + 5.0 * d / np.linalg.norm(d, axis=1, keepdims=True),
                      np.nan)
    return EpisodeResult(
        scenario=sc, status="reached" if path.reached else "timeout", t=t, position=p,
        psi=(psi + math.pi) % (2 * math.pi) - math.pi, theta=theta, r=np.gradient(psi, dt),
        q=np.gradient(theta, dt), speed=np.full(n, 1.5), mode=mode.astype(str),
        clearance=dist.min(axis=1) - 0.5, nearest=dist.argmin(axis=1), target=target,
        threat=thr, planning_s=np.full(n, 1e-4))


def real_run(name: str) -> EpisodeResult:
    from fluidnav.scenarios.load import load_scenario
    from fluidnav.sim.episode import run_episode

    return run_episode(load_scenario(name).scenario)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", help="time a real run of this built-in scenario")
    ap.add_argument("--keep", type=Path, help="write the pictures here instead of a temp dir")
    args = ap.parse_args()
    from fluidnav.viz.animate import animate_run, mp4_available
    from fluidnav.viz.plots import save_trajectory_png
    from fluidnav.viz.report import write_report

    res = real_run(args.scenario) if args.scenario else synthetic_run()
    print(f"viz: run {res.scenario.name!r}, {res.t[-1]:.0f} s, {len(res)} samples, "
          f"{len(res.scenario.obstacles)} obstacles")
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        out = args.keep or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        save_trajectory_png(res, out / "warmup.png")  # imports, font cache
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            png = save_trajectory_png(res, out / "trajectory.png")
            times.append(time.perf_counter() - t0)
        t_png = float(np.median(times))
        ok &= t_png < T_PNG
        print(f"  trajectory.png: {t_png:.2f} s (target < {T_PNG:.0f} s), "
              f"{png.stat().st_size / 1e3:.0f} kB")
        t0 = time.perf_counter()
        (gif,) = animate_run(res, out, mp4=False)
        t_gif = time.perf_counter() - t0
        size = gif.stat().st_size
        ok &= t_gif < T_GIF and size < MAX_GIF_BYTES
        print(f"  animation.gif: {t_gif:.2f} s (target < {T_GIF:.0f} s), {size / 1e6:.2f} MB "
              f"(limit {MAX_GIF_BYTES / 1e6:.0f} MB)")
        if mp4_available():
            t0 = time.perf_counter()
            files = animate_run(res, out, mp4=True)
            t_both = time.perf_counter() - t0
            print(f"  animation.gif + animation.mp4: {t_both:.2f} s, mp4 "
                  f"{files[1].stat().st_size / 1e6:.2f} MB")
        (out / "metrics.json").write_text(json.dumps({"status": res.status}))
        t0 = time.perf_counter()
        rep = write_report(out, result=res)
        print(f"  report.html: {time.perf_counter() - t0:.2f} s, "
              f"{rep.stat().st_size / 1e6:.2f} MB")
        (out / "warmup.png").unlink()
    print("  all targets met" if ok else "  TARGET MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
