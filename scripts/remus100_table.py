"""Every built-in with the kinematic vehicle and with Fossen's REMUS 100, as a Markdown table.

Both run the default method (hybrid + rolling optimiser + turn-aware check); the REMUS rows are
the built-in with ``vehicle: {model: remus100}`` and nothing else changed (its own ``dt_s``;
the model sub-steps at 0.02 s). The last rows put a 0.5 m/s cross-current (towards east,
across the northbound legs) on ``sphere`` and ``crossing``, with plain LOS and with ILOS.

    python scripts/remus100_table.py [workers]      # the README's REMUS 100 table
"""

from __future__ import annotations

import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from fluidnav.metrics import episode_metrics
from fluidnav.scenarios.load import builtin_names, builtin_text, parse_text, scenario_from_data
from fluidnav.sim.episode import run_episode

CROSS = ("sphere", "crossing")


def _run(job: tuple[str, str, str, float]) -> dict[str, Any]:
    name, vehicle, guidance, current = job
    data = parse_text(builtin_text(name))
    if vehicle == "remus100":
        data["vehicle"] = {"model": "remus100"}
    if current:
        data["current"] = {"kind": "constant", "velocity_mps": [0.0, current, 0.0][: data["dims"]]}
        data["tracker"] = {**data.get("tracker", {}), "guidance": guidance}
    res = run_episode(scenario_from_data(data).scenario)
    m = episode_metrics(res)
    fins = (max(np.abs(res.extra["delta_r_deg"]).max(), np.abs(res.extra["delta_s_deg"]).max())
            if "delta_r_deg" in res.extra else None)
    return {"name": name, "vehicle": vehicle, "guidance": guidance, "current": current,
            "status": res.status, "clear": m["min_clearance_m"], "time": m["time_s"],
            "path": m["path_length_m"], "r": m["max_abs_yaw_rate_dps"], "fins": fins,
            "rpm": float(res.extra["rpm"].max()) if "rpm" in res.extra else None}


def _cell(r: dict[str, Any]) -> str:
    status = r["status"] if r["status"] == "reached" else f"**{r['status']}**"
    clear = "–" if r["clear"] is None else f"{r['clear']:.2f}"
    return f"{status} | {clear} | {r['time']:.1f} | {r['path']:.1f}"


def main() -> None:
    workers = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    jobs = [(n, v, "los", 0.0) for n in builtin_names() for v in ("kinematic", "remus100")]
    jobs += [(n, v, g, 0.5) for n in CROSS for v in ("kinematic", "remus100")
             for g in ("los", "ilos")]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        rows = list(pool.map(_run, jobs))
    print("| scenario | kinematic: status | min clearance (m) | time (s) | path (m) "
          "| remus100: status | min clearance (m) | time (s) | path (m) | max fin (deg) "
          "| max yaw rate (deg/s) |")
    print("| --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: |")
    by = {(r["name"], r["vehicle"], r["guidance"], r["current"]): r for r in rows}
    for name in builtin_names():
        k, m = by[(name, "kinematic", "los", 0.0)], by[(name, "remus100", "los", 0.0)]
        print(f"| {name} | {_cell(k)} | {_cell(m)} | {m['fins']:.1f} | {m['r']:.1f} |")
    for name in CROSS:
        for g in ("los", "ilos"):
            k, m = by[(name, "kinematic", g, 0.5)], by[(name, "remus100", g, 0.5)]
            print(f"| {name}, 0.5 m/s cross-current, {g.upper()} | {_cell(k)} | {_cell(m)} "
                  f"| {m['fins']:.1f} | {m['r']:.1f} |")


if __name__ == "__main__":
    main()
