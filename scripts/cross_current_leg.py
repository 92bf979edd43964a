"""A 400 m straight leg in a 0.5 m/s cross-current: plain LOS against ILOS and ALOS.

Both vehicles (the kinematic one at dt 0.1 s; the REMUS 100 at dt 0.02 s with its autopilots
and guidance at 50 Hz), the planner at 10 Hz, the water moving east across the northbound leg.
Prints the largest distance from the line between 100 and 350 m along it (the README's table).

    python scripts/cross_current_leg.py
"""

from __future__ import annotations

import numpy as np

from fluidnav.scenarios.load import scenario_from_data
from fluidnav.sim.episode import run_episode


def main() -> None:
    print("| guidance | kinematic (1.5 m/s) | remus100 (2.5 m/s) |")
    print("| --- | ---: | ---: |")
    for g in ("los", "ilos", "alos"):
        cells = []
        for veh in ("kinematic", "remus100"):
            remus = veh == "remus100"
            d = {"schema_version": 1, "name": "leg", "dt_s": 0.02 if remus else 0.1,
                 "dt_plan_s": 0.1, "dt_control_s": 0.02 if remus else None, "t_max_s": 400,
                 "vehicle": {"model": veh}, "start": {"position_m": [0, 0, 20]},
                 "goal": {"position_m": [400, 0, 20]}, "tracker": {"guidance": g},
                 "current": {"kind": "constant", "velocity_mps": [0, 0.5, 0]}}
            res = run_episode(scenario_from_data(d).scenario)
            x, y = res.position[:, 0], res.position[:, 1]
            leg = (x > 100.0) & (x < 350.0)
            cells.append(f"{np.abs(y[leg]).max():.2f} m")
        print(f"| {g.upper()} | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()
