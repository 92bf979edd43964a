"""The configuration of the rolling optimiser: :class:`RollingConfig` and its validation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ..errors import PlannerError

__all__ = ["RollingConfig"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, slots=True, kw_only=True)
class RollingConfig:
    """Rolling optimisation of ``(rho0, sigma0, theta)`` (SPEC 5).

    Parameters
    ----------
    enabled : bool
        Whether the planner runs the optimiser (otherwise it keeps its fixed coefficients).
    horizon_steps : int
        Steps ``N`` of the prediction (>= 1).
    step_s : float
        Prediction step, s (> 0). The default 1 s with N = 10 looks 10 s and ``10 U`` ahead
        (15 m at 1.5 m/s): more than twice the turning radius ``U / r_max`` (5.7 m at 15 deg/s),
        so an obstacle is in view while there is still room to turn away from it, and 25 m of
        closing distance for a head-on obstacle at 1 m/s. A step of ``U * step_s`` (1.5 m, or
        2.5 m relative to an obstacle at 1 m/s) is less than the diameter of any planning
        envelope (at least 3 m once grown by the default 0.5-m radius and 1-m margin), so a
        step cannot jump over one, and the per-step turn limit ``r_max * step_s`` (15 deg) is
        coarse enough to be meaningful for a 1-s Euler step. A smaller step costs
        proportionally more steps for the same look-ahead. In dense static clutter
        (``benchmarks/bench_clutter.py``'s scenes, 300 of 40-60 m, seed 13) every candidate's
        prediction is often infeasible for 10-20 s at a time, because the flow rounds a box's
        corner faster than the vehicle can turn (4 to 8 steps ahead), and the least violation
        wins. That is not what costs 6 of those scenes up to 0.46 m of the 1-m planning margin:
        the guidance's line of sight, laid along the flow's direction 5 m on, turns the
        vehicle round the corner early (:func:`fluidnav.planners.ifds.flow_lookahead`). With
        the line of sight along the straight line to the target (the hybrid planner's
        ``straight_target`` option) all 300 keep the margin to within 0.04 m, the step
        unchanged. (Tried before that was found: ``step_s=0.5,
        horizon_steps=20`` kept it, but made the vehicle circle its goal in 1 of 300 random
        encounters; a prediction that turns no faster than the vehicle fixed the worst scene
        and lost more elsewhere.)
    rho0_bounds, sigma0_bounds : (float, float)
        Bounds of the repulsive and tangential coefficients (0 < low <= high).
    theta_bounds : (float, float)
        Bounds of the tangent direction, rad. A span of 2 pi (the default) is the whole circle,
        searched periodically; a narrower span is searched as an interval.
    grid : (int, int, int)
        Grid points in ``rho0``, ``sigma0`` and ``theta`` (in 2-D the third is ignored: both
        sides ``tau = +-1`` are taken). The default ``(3, 3, 4)``: three scales of each
        coefficient (``0.1, 0.55, 3`` and ``0.05, 0.39, 3``) and the four ways round (beside on
        either side, over, under); the pattern search fills in between. Against an exhaustive
        ``(6, 6, 12)`` grid with 4 refinements (450 candidates) it came within 0.02 m of cost on
        average (``(3, 3, 6)``: 0.01 m) over 80 scenes, with 47 candidates instead of 65.
    smoothness_weight : float
        ``w_s`` of the cost, m per rad (>= 0).
    refine_iterations : int
        Pattern-search iterations after the grid (>= 0).
    prediction : {"cruise", "flow"}
        Fly the flow's direction at the cruise speed (default), or the flow's own velocity.
    swept_check : bool
        Check ``Gamma >= 1`` all along each straight predicted step, the obstacles moving over
        it (:mod:`fluidnav.rolling.segment`: exact, no sampling), instead of at the step ends
        only (the default). Off by default: in dense static clutter it changed nothing
        (``benchmarks/bench_clutter.py``, 300 scenes of 40-60 m: least envelope clearance
        0.54 m with it as without it, before the guidance was found to lose the margin; see
        ``step_s``).
    cull_margin_m : float or None
        Obstacles farther than ``N * step_s * U + cull_margin_m`` over the whole horizon are left
        out of the predicted flow; None keeps all. The default 30 m (45 m in all at 1.5 m/s)
        keeps the predicted path within about 0.1 m of the full flow's (:mod:`fluidnav.rolling`).
    regrid_every : int
        Search the coarse grid every this many cycles (>= 1), and whenever the last answer
        was infeasible or there is none; in between, only the warm start and its pattern
        refinement are evaluated. The prediction spans ``N * step_s`` (10 s) while cycles come
        every 0.1 s, so the answer moves little from one cycle to the next; the default 5
        searches the grid every 0.5 s at dt 0.1 s.
    prune : bool
        Abandon a candidate's prediction as soon as it can no longer beat the best feasible
        candidate found, or, while none is feasible, the least violation found (a violation
        never decreases along the path). It does not change the answer, only the work done
        (``benchmarks/bench_rolling.py --no-prune`` measures the difference). Off, every
        candidate is scored in full (for diagnostics).

    Examples
    --------
    >>> RollingConfig(grid=(2, 2, 4)).grid
    (2, 2, 4)
    >>> RollingConfig(step_s=0.0)
    Traceback (most recent call last):
    ...
    fluidnav.errors.PlannerError: rolling.step_s: must be > 0, got 0.0
    """

    enabled: bool = True
    horizon_steps: int = 10
    step_s: float = 1.0
    rho0_bounds: tuple[float, float] = (0.1, 3.0)
    sigma0_bounds: tuple[float, float] = (0.05, 3.0)
    theta_bounds: tuple[float, float] = (-math.pi, math.pi)
    grid: tuple[int, int, int] = (3, 3, 4)
    smoothness_weight: float = 1.0
    refine_iterations: int = 2
    prediction: Literal["cruise", "flow"] = "cruise"
    swept_check: bool = False
    cull_margin_m: float | None = 30.0
    regrid_every: int = 5
    prune: bool = True

    def __post_init__(self) -> None:
        def whole(name: str, value: Any, least: int) -> None:
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
                raise PlannerError(
                    f"rolling.{name}: must be a whole number >= {least}, got {value}"
                )

        whole("horizon_steps", self.horizon_steps, 1)
        whole("refine_iterations", self.refine_iterations, 0)
        whole("regrid_every", self.regrid_every, 1)
        if not (math.isfinite(self.step_s) and self.step_s > 0.0):
            raise PlannerError(f"rolling.step_s: must be > 0, got {self.step_s}")
        if not (math.isfinite(self.smoothness_weight) and self.smoothness_weight >= 0.0):
            raise PlannerError(
                f"rolling.smoothness_weight: must be >= 0, got {self.smoothness_weight}"
            )
        for name in ("rho0_bounds", "sigma0_bounds", "theta_bounds"):
            b = getattr(self, name)
            ok = len(b) == 2 and all(math.isfinite(float(x)) for x in b) and b[0] <= b[1]
            if ok and name != "theta_bounds":
                ok = b[0] > 0.0
            if ok and name == "theta_bounds":
                ok = b[1] - b[0] <= TWO_PI + 1e-9
            if not ok:
                what = "(low, high) with low <= high" + (
                    ", a span of at most 2 pi" if name == "theta_bounds" else " and low > 0"
                )
                raise PlannerError(f"rolling.{name}: must be {what}, got {b}")
        if len(self.grid) != 3 or any(
            isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1 for n in self.grid
        ):
            raise PlannerError(f"rolling.grid: must be three whole numbers >= 1, got {self.grid}")
        if self.prediction not in ("cruise", "flow"):
            raise PlannerError(
                f"rolling.prediction: must be 'cruise' or 'flow', got {self.prediction!r}"
            )
        m = self.cull_margin_m
        if m is not None and not (math.isfinite(m) and m >= 0.0):
            raise PlannerError(f"rolling.cull_margin_m: must be >= 0 or None, got {m}")

    @property
    def theta_periodic(self) -> bool:
        """Whether ``theta_bounds`` span the whole circle."""
        return self.theta_bounds[1] - self.theta_bounds[0] >= TWO_PI - 1e-9
