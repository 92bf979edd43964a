"""The rolling optimiser (:class:`RollingOptimizer`) and the pure batch scoring.

:func:`evaluate_candidates` scores a batch of candidates in full (the function to hold against
a slow path); :class:`RollingOptimizer` runs the whole search of a planning cycle in one
compiled call. The method is described in :mod:`fluidnav.rolling`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import PlannerError
from ..flow import FlowParams
from ..geometry import FloatArray
from ..obstacles import Obstacle, ObstacleSet
from ..vehicles.params import VehicleParams
from .config import TWO_PI, RollingConfig
from .kernels import _evaluate_batch, _search

__all__ = ["CandidateScores", "RollingOptimizer", "RollingResult", "evaluate_candidates"]


# -- the pure batch function ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CandidateScores:
    """What :func:`evaluate_candidates` finds for each of ``M`` candidates.

    Attributes
    ----------
    cost : ndarray, shape (M,)
        Path length + distance left to the goal + ``w_s`` * summed turning, m.
    violation : ndarray, shape (M,)
        Summed excess over the limits (0 when feasible).
    feasible : ndarray of bool, shape (M,)
        ``violation == 0``.
    paths : ndarray, shape (M, N + 1, D)
        Predicted positions, the start first.
    """

    cost: FloatArray
    violation: FloatArray
    feasible: NDArray[np.bool_]
    paths: FloatArray


def _finite_vec(name: str, value: Any, dim: int) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (dim,):
        raise PlannerError(f"{name}: must have shape ({dim},), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise PlannerError(f"{name}: must be finite, got {arr.tolist()}")
    return arr


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise PlannerError(f"{name}: must be finite, got {value}")
    return v


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise PlannerError(f"{name}: must be > 0, got {value}")
    return v


def _depth_window(depth_limits: tuple[float, float] | None) -> tuple[float, float]:
    if depth_limits is None:
        return -math.inf, math.inf
    lo, hi = (float(x) for x in depth_limits)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise PlannerError(f"depth_limits: must be (shallowest, deepest) with shallowest < "
                           f"deepest, got {depth_limits}")
    return lo, hi


def _current(current: Any, dim: int) -> tuple[FloatArray, bool]:
    """The current as the kernels take it: ``(vector, whether there is one)``."""
    if current is None:
        return np.zeros(dim), False
    return _finite_vec("current", current, dim), True


def _as_set(obstacles: ObstacleSet | Sequence[Obstacle], dim: int, t0: float) -> ObstacleSet:
    oset = (
        obstacles
        if isinstance(obstacles, ObstacleSet)
        else ObstacleSet.from_obstacles(obstacles, t0, dim=dim)
    )
    if oset.dim != dim:
        raise PlannerError(f"obstacles: must be {dim}-D, got a {oset.dim}-D set")
    return oset


def evaluate_candidates(
    candidates: Any,
    *,
    position: ArrayLike,
    heading: float,
    pitch: float,
    goal: ArrayLike,
    obstacles: ObstacleSet,
    base: FlowParams,
    horizon_steps: int,
    step_s: float,
    vehicle: VehicleParams,
    depth_limits: tuple[float, float] | None = None,
    smoothness_weight: float = 1.0,
    prediction: Literal["cruise", "flow"] = "cruise",
    current: Any = None,
    swept_check: bool = False,
) -> CandidateScores:
    """Predict, check and score a batch of candidate coefficients in one numba call.

    Every obstacle shapes the predicted flow (no culling) and every candidate is scored in
    full (no pruning): this is the function to compare with a slow path. The scoring is
    described in :mod:`fluidnav.rolling`.

    Parameters
    ----------
    candidates : array_like, shape (M, 3)
        Rows ``(rho0, sigma0, theta)``; in 2-D ``(rho0, sigma0, tau)`` with ``tau`` in {-1, +1}.
    position, goal : array_like, shape (D,)
        Where the prediction starts, and the goal, m (NED).
    heading, pitch : float
        The vehicle's heading and pitch now, rad (the pitch is ignored in 2-D).
    obstacles : ObstacleSet
        Planning envelopes at the start time, moved at their velocities.
    base : FlowParams
        The other flow parameters; ``base.speed`` is the cruise speed ``U``.
    horizon_steps : int
        ``N`` (>= 1).
    step_s : float
        Prediction step, s.
    vehicle : VehicleParams
        Its yaw and pitch rate limits and its pitch limit bound every predicted turn.
    depth_limits : (float, float), optional
        Shallowest and deepest allowed depth ``z``, m.
    smoothness_weight : float
        ``w_s``, m per rad.
    prediction : {"cruise", "flow"}
        Step at the cruise speed along the flow, or with the flow's own velocity.
    current : array_like, shape (D,), optional
        The water's velocity, m/s (NED): a cruising step goes along the flow at the ground
        speed of a vehicle holding that course, the flow's step drifts with it.
    swept_check : bool
        Check the envelopes all along each straight step, not only at its end
        (``RollingConfig.swept_check``).

    Returns
    -------
    CandidateScores

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> obs = ObstacleSet.from_obstacles([sphere((20.0, 0.0, 10.0), 5.0)])
    >>> s = evaluate_candidates(
    ...     [[1.0, 0.39, 0.0], [3.0, 3.0, 0.0]], position=[0.0, 0.0, 10.0], heading=0.0,
    ...     pitch=0.0, goal=[100.0, 0.0, 10.0], obstacles=obs, base=FlowParams(speed=1.5),
    ...     horizon_steps=10, step_s=1.0,
    ...     vehicle=VehicleParams(max_yaw_rate=0.26, max_pitch_rate=0.17, max_pitch=0.5))
    >>> s.paths.shape, s.feasible.tolist()  # the second turns 68 deg at once
    ((2, 11, 3), [True, False])
    """
    dim = obstacles.dim
    cands = np.ascontiguousarray(np.asarray(candidates, dtype=np.float64))
    if cands.ndim != 2 or cands.shape[1] != 3:
        raise PlannerError(f"candidates: must have shape (M, 3), got {cands.shape}")
    if not np.all(np.isfinite(cands)):
        raise PlannerError("candidates: must be finite, got a NaN or infinite value")
    if np.any(cands[:, 0] <= 0.0):
        raise PlannerError(f"candidates: rho0 must be > 0, got {cands[:, 0].min()}")
    if np.any(cands[:, 1] < 0.0):
        raise PlannerError(f"candidates: sigma0 must be >= 0, got {cands[:, 1].min()}")
    if dim == 2 and not np.all(np.abs(cands[:, 2]) == 1.0):
        raise PlannerError("candidates: tau must be +1 or -1 in 2-D, got "
                           f"{cands[np.abs(cands[:, 2]) != 1.0, 2][0]}")
    p0 = _finite_vec("position", position, dim)
    g = _finite_vec("goal", goal, dim)
    if int(horizon_steps) != horizon_steps or horizon_steps < 1:
        raise PlannerError(f"horizon_steps: must be a whole number >= 1, got {horizon_steps}")
    dt = _positive("step_s", step_s)
    z_lo, z_hi = _depth_window(depth_limits)
    if prediction not in ("cruise", "flow"):
        raise PlannerError(f"prediction: must be 'cruise' or 'flow', got {prediction!r}")
    data = np.ascontiguousarray(obstacles.data)
    return _run(
        cands, p0, _finite("heading", heading), _finite("pitch", pitch), g, data, len(data),
        math.inf, base.array, int(horizon_steps), dt, vehicle.max_yaw_rate * dt,
        vehicle.max_pitch_rate * dt, vehicle.max_pitch, z_lo, z_hi,
        float(smoothness_weight), prediction == "cruise", bool(swept_check),
        *_current(current, dim),
    )


def _run(
    cands: FloatArray,
    p0: FloatArray,
    psi0: float,
    th0: float,
    goal: FloatArray,
    data: FloatArray,
    n_flow: int,
    reach: float,
    prm: FloatArray,
    n: int,
    dt: float,
    dpsi_max: float,
    dth_max: float,
    theta_max: float,
    z_lo: float,
    z_hi: float,
    w_s: float,
    cruise: bool,
    swept: bool,
    cur: FloatArray,
    has_cur: bool,
) -> CandidateScores:
    m = cands.shape[0]
    paths = np.empty((m, n + 1, p0.shape[0]))
    cost = np.empty(m)
    viol = np.empty(m)
    _evaluate_batch(
        p0, psi0, th0, goal, data, n_flow, reach, prm, cands, dt, dpsi_max, dth_max, theta_max,
        z_lo, z_hi, w_s, cruise, swept, False, math.inf, paths, cost, viol, cur, has_cur,
    )
    if not (np.all(np.isfinite(cost)) and np.all(np.isfinite(viol))):
        raise PlannerError("rolling: a prediction is not finite (check the obstacles and goal)")
    return CandidateScores(cost, viol, viol <= 0.0, paths)


# -- the optimiser --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RollingResult:
    """One planning cycle of the rolling optimiser.

    Attributes
    ----------
    params : FlowParams
        The base parameters with the chosen ``rho0``, ``sigma0`` and ``theta`` (2-D: ``tau``).
    cost : float
        Cost of the chosen candidate.
    feasible : bool
        False when no candidate was feasible; the least-violation one is returned.
    violation : float
        Violation of the chosen candidate (0 when feasible).
    candidates : int
        How many candidates were evaluated.
    predicted : ndarray, shape (N + 1, D)
        The chosen candidate's prediction, the vehicle's position first.
    evaluated : ndarray, shape (candidates, 3)
        Every candidate evaluated, in order (the warm start first).
    costs, violations : ndarray, shape (candidates,)
        Their costs and violations; both inf for a candidate abandoned because it could no
        longer beat the best feasible one (``RollingConfig.prune``).
    obstacles_used : int
        Obstacles that shaped the predicted flow (after culling).
    """

    params: FlowParams
    cost: float
    feasible: bool
    violation: float
    candidates: int
    predicted: FloatArray
    evaluated: FloatArray
    costs: FloatArray
    violations: FloatArray
    obstacles_used: int


class RollingOptimizer:
    """Choose the response coefficients every planning cycle (SPEC 5).

    Parameters
    ----------
    config : RollingConfig
    base : FlowParams
        The flow's other parameters; ``base.speed`` is the cruise speed ``U``. Its coefficients
        (clipped into the bounds) are the warm start of the first cycle.
    dims : {2, 3}
    vehicle : VehicleParams
        Its yaw and pitch rate limits (the pitch rate unused in 2-D) and pitch limit (unused
        in 2-D) bound every predicted turn.
    depth_limits : (float, float), optional
        Shallowest and deepest allowed depth, m (3-D).

    Examples
    --------
    >>> import math
    >>> from fluidnav.obstacles import sphere
    >>> opt = RollingOptimizer(RollingConfig(), base=FlowParams(speed=1.5), dims=3,
    ...                        vehicle=VehicleParams())
    >>> obs = ObstacleSet.from_obstacles([sphere((50.0, 0.0, 10.0), 10.0)])
    >>> res = opt.optimize([30.0, 0.0, 10.0], 0.0, 0.0, [100.0, 0.0, 10.0], obs)
    >>> res.feasible, res.predicted.shape
    (True, (11, 3))
    >>> bool(res.params.sigma0 >= 0.05)
    True
    """

    def __init__(
        self,
        config: RollingConfig,
        *,
        base: FlowParams,
        dims: int,
        vehicle: VehicleParams,
        depth_limits: tuple[float, float] | None = None,
    ) -> None:
        if not isinstance(config, RollingConfig):
            raise PlannerError(f"config: must be a RollingConfig, got {type(config).__name__}")
        if not isinstance(base, FlowParams):
            raise PlannerError(f"base: must be a FlowParams, got {type(base).__name__}")
        if dims not in (2, 3):
            raise PlannerError(f"dims: must be 2 or 3, got {dims}")
        self.config = config
        self.base = base
        self.dims = int(dims)
        self.vehicle = vehicle
        self.depth_limits = depth_limits
        self._z_lo, self._z_hi = _depth_window(depth_limits)
        dt = config.step_s
        self._dpsi_max = vehicle.max_yaw_rate * dt
        self._dth_max = vehicle.max_pitch_rate * dt
        self._prm = base.array
        self._cruise = config.prediction == "cruise"
        self._horizon_m = config.horizon_steps * dt * base.speed
        self._lo, self._hi = self._box()
        self._bounds = np.array([config.rho0_bounds, config.sigma0_bounds], dtype=np.float64)
        self._grid = self._make_grid()
        self._steps0 = self._initial_steps()
        # the fixed coefficients may lie outside the search box (sigma0 = 0: no tangential term)
        first = np.array([
            min(max(base.rho0, config.rho0_bounds[0]), config.rho0_bounds[1]),
            min(max(base.sigma0, config.sigma0_bounds[0]), config.sigma0_bounds[1]),
            base.theta if dims == 3 else base.tau,
        ])
        self._initial = self._to_pi(self._clip(self._to_z(first)))
        self._previous: FloatArray | None = None  # the previous answer, (rho0, sigma0, theta)
        self._since_grid = 0  # cycles since the coarse grid was last searched
        self._last_feasible = False
        n_coord = 3 if dims == 3 else 2
        self._max_candidates = 1 + len(self._grid) + 2 * n_coord * config.refine_iterations
        margin = config.cull_margin_m
        self._cull_reach = math.inf if margin is None else self._horizon_m + margin

    # -- coordinates: z = (log rho0, log sigma0, theta or tau) ---------------------------------
    def _box(self) -> tuple[FloatArray, FloatArray]:
        c = self.config
        lo = np.array([math.log(c.rho0_bounds[0]), math.log(c.sigma0_bounds[0]),
                       c.theta_bounds[0] if self.dims == 3 else -1.0])
        hi = np.array([math.log(c.rho0_bounds[1]), math.log(c.sigma0_bounds[1]),
                       c.theta_bounds[1] if self.dims == 3 else 1.0])
        return lo, hi

    @staticmethod
    def _to_z(pi: FloatArray) -> FloatArray:
        return np.array([math.log(pi[0]), math.log(pi[1]), pi[2]])

    def _to_pi(self, z: FloatArray) -> FloatArray:
        out = np.exp(z)
        out[..., :2] = np.clip(out[..., :2], self._bounds[:, 0], self._bounds[:, 1])
        out[..., 2] = z[..., 2]
        return out

    def _periodic(self) -> bool:
        return self.dims == 3 and self.config.theta_periodic

    def _clip(self, z: FloatArray) -> FloatArray:
        out = np.clip(z, self._lo, self._hi)
        if self._periodic():
            out[..., 2] = np.pi - np.mod(np.pi - z[..., 2], TWO_PI)  # into (-pi, pi]
        elif self.dims == 2:
            out[..., 2] = np.where(z[..., 2] >= 0.0, 1.0, -1.0)
        return out

    def _make_grid(self) -> FloatArray:
        n_r, n_s, n_t = self.config.grid
        axes = []
        for i, count in enumerate((n_r, n_s)):
            lo, hi = self._lo[i], self._hi[i]
            axes.append(np.linspace(lo, hi, count) if count > 1 else np.array([(lo + hi) / 2]))
        if self.dims == 2:
            axes.append(np.array([1.0, -1.0]))
        elif self._periodic():
            axes.append(np.pi - np.mod(np.pi - TWO_PI * np.arange(n_t) / n_t, TWO_PI))
        else:
            lo, hi = self._lo[2], self._hi[2]
            axes.append(np.linspace(lo, hi, n_t) if n_t > 1 else np.array([(lo + hi) / 2]))
        mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        _, first = np.unique(mesh, axis=0, return_index=True)  # fixed coefficients collapse
        return np.ascontiguousarray(self._to_pi(mesh[np.sort(first)]))

    def _initial_steps(self) -> FloatArray:
        steps = np.zeros(3)
        for i, count in enumerate(self.config.grid[:2]):
            span = self._hi[i] - self._lo[i]
            steps[i] = span / (count - 1) / 2.0 if count > 1 else span / 4.0
        if self.dims == 3:
            n_t = self.config.grid[2]
            if self._periodic():
                steps[2] = math.pi / n_t
            else:
                span = self._hi[2] - self._lo[2]
                steps[2] = span / (n_t - 1) / 2.0 if n_t > 1 else span / 4.0
        return steps

    # -- the cycle ------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the previous cycle's answer (the next warm start is ``base``'s coefficients)."""
        self._previous = None
        self._since_grid = 0
        self._last_feasible = False

    def optimize(
        self,
        position: ArrayLike,
        heading: float,
        pitch: float,
        goal: ArrayLike,
        obstacles: ObstacleSet | Sequence[Obstacle],
        t0: float = 0.0,
        current: Any = None,
    ) -> RollingResult:
        """One planning cycle: choose the coefficients for the flow from ``position``.

        Parameters
        ----------
        position, goal : array_like, shape (D,)
            The vehicle's position and the current goal, m (NED).
        heading, pitch : float
            The vehicle's heading and pitch, rad (the pitch is ignored in 2-D).
        obstacles : ObstacleSet or sequence of Obstacle
            The planning envelopes the planner knows. An ``ObstacleSet`` is their snapshot at
            ``t0``; obstacles are stacked at ``t0`` (those that exist then, at their velocity
            then). Either is predicted at constant velocity.
        t0 : float
            Time of ``position`` and of the snapshot, s; the prediction covers
            ``t0 + j * step_s``.
        current : array_like, shape (D,), optional
            The water's velocity now, m/s (NED), held over the horizon (see
            :func:`evaluate_candidates`).

        Returns
        -------
        RollingResult
        """
        d = self.dims
        c = self.config
        p0 = _finite_vec("position", position, d)
        g = _finite_vec("goal", goal, d)
        psi0 = _finite("heading", heading)
        th0 = _finite("pitch", pitch) if d == 3 else 0.0
        oset = _as_set(obstacles, d, _finite("t0", t0))
        data = oset.data if oset.data.flags.c_contiguous else np.ascontiguousarray(oset.data)
        warm = self._previous if self._previous is not None else self._initial
        regrid = (self._previous is None or not self._last_feasible
                  or self._since_grid + 1 >= c.regrid_every)
        self._since_grid = 0 if regrid else self._since_grid + 1
        grid = self._grid if regrid else self._grid[:0]
        cands = np.empty((self._max_candidates, 3))
        cost = np.empty(self._max_candidates)
        viol = np.empty(self._max_candidates)
        path = np.empty((c.horizon_steps + 1, d))
        m, b, n_flow = _search(
            p0, psi0, th0, g, data, self._cull_reach, c.horizon_steps * c.step_s, self._prm,
            warm, grid, self._lo, self._hi, self._bounds, self._steps0, 3 if d == 3 else 2,
            self._periodic(), c.refine_iterations, c.step_s, self._dpsi_max, self._dth_max,
            self.vehicle.max_pitch, self._z_lo, self._z_hi, c.smoothness_weight, self._cruise,
            c.swept_check, c.prune,
            cands, cost, viol, path, *_current(current, d),
        )
        if np.isnan(cost[:m]).any() or np.isnan(viol[:m]).any():
            raise PlannerError("rolling: a prediction is not finite (check the obstacles and goal)")
        pi = cands[b].copy()
        self._previous = pi
        self._last_feasible = bool(viol[b] <= 0.0)
        if d == 3:
            params = self.base.replace(rho0=float(pi[0]), sigma0=float(pi[1]), theta=float(pi[2]))
        else:
            params = self.base.replace(rho0=float(pi[0]), sigma0=float(pi[1]), tau=float(pi[2]))
        return RollingResult(
            params=params,
            cost=float(cost[b]),
            feasible=bool(viol[b] <= 0.0),
            violation=float(viol[b]),
            candidates=m,
            predicted=path,
            evaluated=cands[:m],
            costs=cost[:m],
            violations=viol[:m],
            obstacles_used=n_flow,
        )
