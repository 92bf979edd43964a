"""The actuators of a hydrodynamic vehicle against their limits: fins and propeller.

A vehicle model that records its fins (``delta_r_deg``, ``delta_s_deg``) and propeller
(``rpm``) among its own ``trajectory.csv`` columns (REMUS 100) gets two more time-series
panels in ``trajectory.png``: rudder and stern plane against their limits, and rpm against
its limit, dashed. Models without these columns get none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .shapes import evade_intervals
from .style import EVADE_ALPHA, EVADE_SHADE, GID_EVADE, GID_LIMIT

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = ["ACTUATOR_COLUMNS", "has_actuators", "plot_actuators"]

ACTUATOR_COLUMNS = ("delta_r_deg", "delta_s_deg", "rpm")
LIMIT_COLOR = "#d62728"


def has_actuators(result: EpisodeResult) -> bool:
    """Whether the run recorded fins and propeller (so the picture gets their panels).

    Examples
    --------
    >>> from fluidnav.sim.config import Scenario
    >>> from fluidnav.sim.episode import run_episode
    >>> has_actuators(run_episode(Scenario(t_max_s=1.0)))
    False
    """
    return all(c in result.extra for c in ACTUATOR_COLUMNS)


def plot_actuators(axes: Sequence[Any], result: EpisodeResult) -> dict[str, list[Any]]:
    """Fin angles (deg) and propeller speed (rpm) against time, limits dashed, evasions
    shaded; two axes. The limits are the vehicle's ``max_rudder``, ``max_stern_plane`` and
    ``max_rpm`` (when it has them).

    Returns
    -------
    dict
        ``lines`` (rudder, stern plane, rpm), ``limits`` (the dashed limit lines).
    """
    if len(axes) != 2:
        raise ValueError(f"plot_actuators: needs 2 axes, got {len(axes)}")
    veh = result.scenario.vehicle
    t, ex = result.t, result.extra
    ax_f, ax_n = axes
    out: dict[str, list[Any]] = {"lines": [], "limits": []}
    out["lines"] += ax_f.plot(t, ex["delta_r_deg"], lw=1.1, color="k", label="rudder δr")
    out["lines"] += ax_f.plot(t, ex["delta_s_deg"], lw=1.1, color="#2ca02c",
                              label="stern plane δs")
    out["lines"] += ax_n.plot(t, ex["rpm"], lw=1.2, color="k")
    fin = max(getattr(veh, "max_rudder", 0.0), getattr(veh, "max_stern_plane", 0.0))
    lims = [(ax_f, math.degrees(fin), (1.0, -1.0)),
            (ax_n, float(getattr(veh, "max_rpm", 0.0)), (1.0,))]
    for ax, lim, signs in lims:
        if lim <= 0.0:
            continue
        for sgn in signs:
            ln = ax.axhline(sgn * lim, ls="--", lw=0.9, color=LIMIT_COLOR)
            ln.set_gid(GID_LIMIT)
            out["limits"].append(ln)
    if fin > 0.0:
        ax_f.set_ylim(-1.15 * math.degrees(fin), 1.15 * math.degrees(fin))
    rpm_max = float(getattr(veh, "max_rpm", np.nanmax(ex["rpm"])))
    ax_n.set_ylim(min(0.0, float(np.nanmin(ex["rpm"]))), 1.12 * max(rpm_max, 1.0))
    ax_f.legend(fontsize=6.5, loc="upper right", ncol=2, framealpha=0.8)
    for ax, label in ((ax_f, "fins (deg)"), (ax_n, "propeller (rpm)")):
        for a, b in evade_intervals(result):
            sh = ax.axvspan(a, b, color=EVADE_SHADE, alpha=EVADE_ALPHA, lw=0)
            sh.set_gid(GID_EVADE)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3, alpha=0.5)
    ax_f.tick_params(labelbottom=False)
    ax_n.set_xlabel("time (s)")
    return out
