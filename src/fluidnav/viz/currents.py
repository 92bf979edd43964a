"""The ocean current drawn as arrows: in the plan view of a run and in ``fluidnav field``.

The scenario's current field (:mod:`fluidnav.sim.currents`) is sampled on a coarse even grid
of the picture's plane, at one time, and drawn as a quiver with a key giving the scale in m/s.
matplotlib is imported by the caller's axes only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..sim.currents import make_current

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["CURRENT_COLOR", "GID_CURRENT", "current_samples", "draw_current"]

CURRENT_COLOR = "#1f77b4"
GID_CURRENT = "current"


def current_samples(
    scenario: Scenario, ih: int, iv: int, h: Any, v: Any, fixed: dict[int, float],
    t: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """The current's components along world axes ``ih`` and ``iv`` on the grid ``h x v``.

    ``fixed`` gives the other coordinates (the depth of a plan view); returns ``(H, V, U_h,
    U_v)`` as (len(v), len(h)) arrays, or None when the scenario has no current.

    Examples
    --------
    >>> from fluidnav.sim.config import Scenario
    >>> H, V, uh, uv = current_samples(Scenario(current_mps=(0.0, 0.5, 0.0)), 1, 0,
    ...                                [0.0, 10.0], [0.0, 5.0, 9.0], {2: 10.0})
    >>> uh.shape, float(uh[0, 0]), float(uv[0, 0])
    ((3, 2), 0.5, 0.0)
    """
    spec = scenario.current if scenario.current is not None else scenario.current_mps
    field = make_current(spec, scenario.dims)
    if field is None:
        return None
    hh, vv = np.meshgrid(np.asarray(h, dtype=np.float64), np.asarray(v, dtype=np.float64))
    uh, uv = np.empty_like(hh), np.empty_like(hh)
    p = np.zeros(scenario.dims)
    for k, val in fixed.items():
        if k < scenario.dims:
            p[k] = val
    for idx in np.ndindex(hh.shape):
        p[ih], p[iv] = hh[idx], vv[idx]
        w = field.at(p, t)
        uh[idx], uv[idx] = w[ih], w[iv] if iv < len(w) else 0.0
    return hh, vv, uh, uv


def draw_current(
    ax: Any, scenario: Scenario, ih: int, iv: int, lo: tuple[float, float],
    hi: tuple[float, float], fixed: dict[int, float], *, t: float = 0.0, n: int = 7,
    flip_v: bool = False,
) -> Any:
    """Arrows of the current over ``[lo, hi]`` (in the picture's horizontal and vertical
    world axes ``ih``, ``iv``), with a key; None when there is no current.

    ``flip_v``: the picture's vertical axis is depth drawn downwards (a positive depth
    component then points down the page, as the axis already inverts it).
    """
    h = np.linspace(lo[0], hi[0], n + 2)[1:-1]
    v = np.linspace(lo[1], hi[1], n + 2)[1:-1]
    got = current_samples(scenario, ih, iv, h, v, fixed, t)
    if got is None:
        return None
    hh, vv, uh, uv = got
    speed = float(np.max(np.hypot(uh, uv)))
    if speed <= 0.0:
        return None
    span = max(hi[0] - lo[0], hi[1] - lo[1]) / (n + 1)
    q = ax.quiver(hh, vv, uh, uv, color=CURRENT_COLOR, alpha=0.55, angles="xy",
                  scale_units="xy", scale=speed / (0.55 * span), width=0.0035, headwidth=4.0,
                  zorder=1.5)
    q.set_gid(GID_CURRENT)
    ax.quiverkey(q, 0.86, 1.02, speed, f"current {speed:.2g} m/s", labelpos="W",
                 coordinates="axes", fontproperties={"size": 7}, color=CURRENT_COLOR)
    return q
