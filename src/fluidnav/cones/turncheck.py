"""The turn-aware check: the gaps the vehicle keeps while it turns (:func:`predict_gaps`)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..errors import PlannerError
from ..geometry import FloatArray
from ..obstacles import ObstacleSet, gamma_row
from ..vehicles.params import VehicleParams
from .cone import _positive, _vector

__all__ = ["TurnPrediction", "predict_gaps", "predict_gaps_prepared"]


class TurnPrediction(NamedTuple):
    """What :func:`predict_gaps` returns, per candidate."""

    gap: FloatArray
    obstacle: np.ndarray
    t_s: FloatArray
    entered: np.ndarray


@njit(cache=True, nogil=True)
def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def _predict_gaps(
    p0: FloatArray, psi0: float, theta0: float, r0: float, q0: float, speed: float,
    cand_psi: FloatArray, cand_theta: FloatArray, r_max: float, q_max: float,
    tau_yaw: float, tau_pitch: float, centers: FloatArray, vels: FloatArray,
    radii: FloatArray, horizon_s: float, dt: float, stop_below: float, first_clear: bool,
    largest: bool, static: FloatArray, static_dims: int, static_horizon_s: float, cur: FloatArray,
    out_gap: FloatArray, out_k: np.ndarray, out_t: FloatArray, out_enter: np.ndarray,
) -> None:
    n_steps = int(math.ceil(max(horizon_s, static_horizon_s) / dt))
    gain = 2.0  # 1/s: the commanded rate is gain * heading error, saturated
    m = static.shape[0]
    prev = np.empty(m)
    here = np.empty(3)
    lead = -math.inf  # with largest: the largest gap so far of a candidate that enters nothing
    for c in range(cand_psi.shape[0]):
        x, y, z = p0[0], p0[1], p0[2]
        psi, theta, r, q = psi0, theta0, r0, q0
        best = math.inf
        best_k = -1
        best_t = 0.0
        enter = -1
        for s in range(n_steps + 1):
            t = s * dt
            if enter < 0 and t <= static_horizon_s:
                here[0], here[1], here[2] = x, y, z
                for k in range(m):  # entering a static envelope: Gamma < 1 and falling
                    g = gamma_row(here, static, k, 0.0, static_dims)
                    if s > 0 and g < 1.0 and g < prev[k]:
                        enter = k
                        break
                    prev[k] = g
            if t <= horizon_s:
                for k in range(centers.shape[0]):
                    dx = x - (centers[k, 0] + vels[k, 0] * t)
                    dy = y - (centers[k, 1] + vels[k, 1] * t)
                    dz = z - (centers[k, 2] + vels[k, 2] * t)
                    g = math.sqrt(dx * dx + dy * dy + dz * dz) - radii[k]
                    if g < best:
                        best, best_k, best_t = g, k, t
            if best < stop_below or (enter >= 0 and stop_below > -math.inf):
                break  # this candidate has failed; how badly does not matter
            if largest and (best <= lead or enter >= 0):
                break  # it cannot have the largest gap (an earlier one wins a tie)
            # the vehicle: rates lag their saturated commands, as in the kinematic model
            r_c = min(r_max, max(-r_max, gain * _wrap(cand_psi[c] - psi)))
            r += (r_c - r) * min(1.0, dt / tau_yaw)
            psi += r * dt
            q_c = min(q_max, max(-q_max, gain * (cand_theta[c] - theta)))
            q += (q_c - q) * min(1.0, dt / tau_pitch)
            theta += q * dt
            ct = math.cos(theta)
            x += speed * ct * math.cos(psi) * dt
            y += speed * ct * math.sin(psi) * dt
            z -= speed * math.sin(theta) * dt
            x += cur[0] * dt  # the water carries it (exactly nothing in still water)
            y += cur[1] * dt
            z += cur[2] * dt
        if largest and enter < 0:
            if best > lead:
                lead = best
            else:
                best = -math.inf
        out_gap[c] = best
        out_k[c] = best_k
        out_t[c] = best_t
        out_enter[c] = enter
        if first_clear and best >= stop_below and enter < 0:
            for rest in range(c + 1, cand_psi.shape[0]):  # not predicted
                out_gap[rest] = math.nan
                out_k[rest] = -1
                out_t[rest] = math.nan
                out_enter[rest] = -2
            return


def predict_gaps(
    position: ArrayLike,
    heading: float,
    pitch: float,
    speed: float,
    cand_heading: ArrayLike,
    cand_pitch: ArrayLike,
    centers: ArrayLike,
    velocities: ArrayLike,
    radii: ArrayLike,
    *,
    vehicle: VehicleParams,
    yaw_rate: float = 0.0,
    pitch_rate: float = 0.0,
    horizon_s: float = 20.0,
    dt_s: float = 0.5,
    stop_below: float = -math.inf,
    first_clear: bool = False,
    largest: bool = False,
    static: ObstacleSet | None = None,
    static_horizon_s: float = 0.0,
    current: ArrayLike | None = None,
) -> TurnPrediction:
    """How close the vehicle comes to moving spheres if it turns onto each candidate heading.

    For each candidate ``(cand_heading[c], cand_pitch[c])`` the vehicle turns towards it at
    its rate limits (a saturated proportional command, lagged with the vehicle's time
    constants) and holds it at constant ``speed``, while every obstacle keeps its velocity.
    The gap is ``||p_A(t) - p_B(t)|| - radius``; its minimum over ``[0, horizon_s]`` and over
    the obstacles is returned with the obstacle that sets it and when.

    This is what the cone test alone does not see: a velocity outside every cone is safe only
    if the vehicle gets onto it before the cone's obstacle arrives.

    With ``static`` obstacles (their planning envelopes, taken as they are now) the same
    predicted path is also checked, for the first ``static_horizon_s``, for entering one of
    them (Gamma below 1 and falling: a path that starts inside an envelope and leaves it does
    not count).

    Parameters
    ----------
    position : array_like, (D,)
    heading, pitch, speed : float
        Now (rad, rad, m/s); ``pitch`` is ignored in 2-D.
    cand_heading, cand_pitch : array_like, (C,)
        Candidate headings and pitches (rad).
    centers, velocities : array_like, (K, D)
    radii : array_like, (K,)
        Radii of the spheres (m).
    vehicle : VehicleParams
        Its yaw and pitch rate limits and the first-order lags of its rates.
    yaw_rate, pitch_rate : float
        The rates now (rad/s).
    horizon_s, dt_s : float
    stop_below : float
        A candidate's prediction stops as soon as its gap is below this (m): its gap is then
        some value below ``stop_below``, not the minimum (faster when only the candidates
        that keep a gap matter); and once it enters a static envelope.
    first_clear : bool
        Stop at the first candidate, in the order given, that keeps a gap of at least
        ``stop_below`` and enters no static envelope: the best one when the candidates come
        in order of preference. Those after it are not predicted (gap and ``t_s`` NaN,
        ``obstacle`` -1, ``entered`` -2).
    largest : bool
        Only the candidate of largest gap among those that enter no static envelope matters:
        a candidate's prediction stops once its gap is no larger than the largest of those
        before it (the earlier one wins a tie) or once it enters one; such a candidate's gap
        is ``-inf`` (unless it entered), and the first of largest gap has its gap in full.
    static : ObstacleSet, optional
        Obstacles checked for entering rather than by gap.
    static_horizon_s : float
        How long they are checked (s; 0: not at all).
    current : array_like, (D,), optional
        The water's velocity (m/s, NED): the predicted vehicle drifts with it.

    Returns
    -------
    TurnPrediction
        ``gap`` (C,): minimum gap (m), ``inf`` with no obstacle; ``obstacle`` (C,): row of the
        obstacle that sets it (-1 with none); ``t_s`` (C,): when (s from now); ``entered``
        (C,): row in ``static`` of the envelope the path enters first, -1 for none.

    Examples
    --------
    >>> gap, k, t, _ = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [0.0, 1.2], [0.0, 0.0],
    ...                          [[30.0, 0, 0]], [[-0.5, 0, 0]], [4.0],
    ...                          vehicle=VehicleParams(max_yaw_rate=0.26, max_pitch_rate=0.17))
    >>> bool(gap[0] < 0), bool(gap[1] > 0)  # straight on hits it; turning 70 deg clears it
    (True, True)
    """
    p = _vector("position", position)
    dim = p.shape[0]
    ch = np.ascontiguousarray(cand_heading, dtype=np.float64).ravel()
    cp = np.ascontiguousarray(cand_pitch, dtype=np.float64).ravel()
    if ch.shape != cp.shape:
        raise PlannerError(f"cand_pitch: must have shape {ch.shape}, got {cp.shape}")
    ctr, vel, rad = _spheres(centers, velocities, radii, dim)
    if dim == 2:
        p = np.append(p, 0.0)
    rows, sh = _static_rows(static, dim, static_horizon_s)
    return predict_gaps_prepared(
        p, float(heading), float(pitch) if dim == 3 else 0.0, _positive("speed", speed), ch,
        cp if dim == 3 else np.zeros_like(cp), ctr, vel, rad, vehicle, float(yaw_rate),
        float(pitch_rate) if dim == 3 else 0.0, _positive("horizon_s", horizon_s),
        _positive("dt_s", dt_s), float(stop_below), bool(first_clear), bool(largest), rows,
        dim, sh, _drift(current, dim))


def predict_gaps_prepared(
    p3: FloatArray, heading: float, pitch: float, speed: float, cand_heading: FloatArray,
    cand_pitch: FloatArray, centers3: FloatArray, velocities3: FloatArray, radii: FloatArray,
    vehicle: VehicleParams, yaw_rate: float, pitch_rate: float, horizon_s: float, dt_s: float,
    stop_below: float, first_clear: bool, largest: bool, static_rows: FloatArray,
    static_dims: int, static_horizon_s: float, current3: FloatArray,
) -> TurnPrediction:
    """:func:`predict_gaps` on inputs it has checked and laid out, for a caller that predicts
    several times a cycle: ``p3``, ``centers3``, ``velocities3``, ``current3`` with three
    columns (z = 0 in 2-D, as ``pitch``, ``pitch_rate`` and ``cand_pitch``), contiguous float
    arrays; ``static_rows`` the static envelopes' rows (``ObstacleSet.data``, ``(0, 21)`` for
    none) in ``static_dims`` dimensions. No checks."""
    n = cand_heading.shape[0]
    gap = np.empty(n)
    k = np.empty(n, dtype=np.int64)
    t = np.empty(n)
    entered = np.empty(n, dtype=np.int64)
    _predict_gaps(p3, heading, pitch, yaw_rate, pitch_rate, speed, cand_heading, cand_pitch,
                  vehicle.max_yaw_rate, vehicle.max_pitch_rate, vehicle.yaw_time_constant_s,
                  vehicle.pitch_time_constant_s, centers3, velocities3, radii, horizon_s, dt_s,
                  stop_below, first_clear, largest, static_rows, static_dims, static_horizon_s,
                  current3, gap, k, t, entered)
    return TurnPrediction(gap, k, t, entered)


def _drift(current: ArrayLike | None, dim: int) -> FloatArray:
    """The current as a contiguous (3,) vector (zeros for none)."""
    out = np.zeros(3)
    if current is not None:
        c = np.asarray(current, dtype=np.float64).ravel()
        if c.shape != (dim,) or not np.isfinite(c).all():
            raise PlannerError(f"current: must be {dim} finite numbers, got {c.tolist()}")
        out[:dim] = c
    return out


def _spheres(
    centers: ArrayLike, velocities: ArrayLike, radii: ArrayLike, dim: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The moving spheres as contiguous ``(K, 3)``, ``(K, 3)``, ``(K,)`` (2-D: z = 0)."""
    ctr = np.ascontiguousarray(centers, dtype=np.float64).reshape(-1, dim)
    vel = np.ascontiguousarray(velocities, dtype=np.float64).reshape(-1, dim)
    rad = np.ascontiguousarray(radii, dtype=np.float64).ravel()
    if vel.shape != ctr.shape or rad.shape != (ctr.shape[0],):
        raise PlannerError(
            f"velocities, radii: must match centers {ctr.shape}, got {vel.shape}, {rad.shape}"
        )
    if dim == 2:
        ctr = np.hstack([ctr, np.zeros((ctr.shape[0], 1))])
        vel = np.hstack([vel, np.zeros((vel.shape[0], 1))])
    return ctr, vel, rad


def _static_rows(
    static: ObstacleSet | None, dim: int, static_horizon_s: float
) -> tuple[FloatArray, float]:
    """The static envelopes' rows (none: an empty ``(0, 21)``) and the checked horizon, s."""
    if static is not None and len(static):
        if static.dim != dim:
            raise PlannerError(f"static: are {static.dim}-D for a {dim}-D vehicle")
        rows = np.ascontiguousarray(static.data, dtype=np.float64)
    else:
        rows = np.zeros((0, 21))
    sh = float(static_horizon_s)
    if not (math.isfinite(sh) and sh >= 0.0):
        raise PlannerError(f"static_horizon_s: must be finite and >= 0, got {static_horizon_s}")
    return rows, sh
