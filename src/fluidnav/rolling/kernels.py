"""The compiled kernels of the rolling optimiser: batch evaluation, culling, the search.

Arrays in, arrays out, no input checks: :mod:`fluidnav.rolling.optimizer` validates and calls
them. What a candidate's prediction, feasibility, violation and cost are is described in
:mod:`fluidnav.rolling`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..flow import (
    P_RHO0,
    P_SIGMA0,
    P_TAU,
    P_THETA,
    P_U,
    point_step_into,
)
from ..flow.kernel import _ubar_ws, ubar_scratch
from ..geometry import FloatArray
from ..obstacles import (
    C_AXES,
    C_CENTER,
    C_EXPS,
    C_VEL,
    NCOL,
    gamma_row,
)
from .config import TWO_PI
from .segment import far_squared, segment_clear_of, segment_gamma

W_ENVELOPE = 10.0  # weight of an envelope deficit (1 - Gamma) in the violation


@njit(cache=True, inline="always")
def _wrap(a: float) -> float:  # pragma: no cover - compiled
    """Angle into (-pi, pi]."""
    a -= TWO_PI * math.floor((a + math.pi) / TWO_PI)
    return math.pi if a <= -math.pi else a


# One function on purpose: this is the innermost loop of the planner (candidates x steps x
# obstacles). The prediction, the feasibility checks, the violation and the pruning bound all
# update one running state per candidate (position, heading, pitch, length, turn, violation);
# split into calls, that state would travel through arguments in the hottest loop, and the
# operations (whose order fixes every trajectory bit for bit) could no longer be read in order.
@njit(cache=True)
def _evaluate_batch(
    p0: FloatArray,
    psi0: float,
    th0: float,
    goal: FloatArray,
    obs: FloatArray,
    n_flow: int,
    reach: float,
    prm0: FloatArray,
    cands: FloatArray,
    dt: float,
    dpsi_max: float,
    dth_max: float,
    theta_max: float,
    z_lo: float,
    z_hi: float,
    w_s: float,
    cruise: bool,
    swept: bool,
    prune: bool,
    bound: float,
    paths: FloatArray,
    cost: FloatArray,
    viol: FloatArray,
    cur: FloatArray,
    has_cur: bool,
) -> float:  # pragma: no cover - compiled
    """Predict, check and score every candidate; no input checks (the hot path).

    ``obs`` (K, NCOL): the first ``n_flow`` rows shape the flow and are always checked; the
    rest are checked only where the path is farther than ``reach`` from ``p0``. ``cands``
    (M, 3): rho0, sigma0, theta (3-D) or tau (2-D). Writes ``paths`` (M, N+1, D), ``cost`` and
    ``viol`` (M,).

    With ``prune``, ``bound`` is the cost of a feasible candidate already known (inf for none),
    lowered by each feasible candidate of the batch, and a candidate that can no longer beat it
    is abandoned (cost and violation inf, the rest of its path
    NaN): at its first violation, or once ``length_j + w_s turn_j + ||P_j - G||``, which never
    decreases along the path and ends at the cost, exceeds it. Returns the least cost known.

    With ``has_cur``, the water moves at ``cur`` (D,): a cruising step goes along the flow at
    the ground speed ``s = c.d + sqrt(U^2 - |c|^2 + (c.d)^2)`` of a vehicle that holds that
    course (a course it cannot hold, ``U`` below the cross-current, is a violation), and the
    flow's own step drifts by ``c dt``.
    """
    obs_t = _over_horizon(obs, n_flow, paths.shape[1] - 1, dt, p0.shape[0])
    return _evaluate_moved(
        p0, psi0, th0, goal, obs, obs_t, n_flow, reach, prm0, cands, dt, dpsi_max, dth_max,
        theta_max, z_lo, z_hi, w_s, cruise, swept, prune, bound, math.inf, paths, cost, viol,
        cur, has_cur,
    )[0]


@njit(cache=True)
def _over_horizon(obs: FloatArray, n_flow: int, n: int, dt: float, d: int
                  ) -> FloatArray:  # pragma: no cover - compiled
    """The first ``n_flow`` rows of ``obs`` at every step ``j * dt`` of the horizon,
    ``(n + 1, n_flow, NCOL)``: computed once for every candidate of a search."""
    obs_t = np.empty((n + 1, n_flow, NCOL))
    for j in range(n + 1):
        for k in range(n_flow):
            for col in range(NCOL):
                obs_t[j, k, col] = obs[k, col]
            for i in range(d):
                obs_t[j, k, C_CENTER + i] = obs[k, C_CENTER + i] + obs[k, C_VEL + i] * (j * dt)
    return obs_t


# Long, for the reasons of _evaluate_batch (whose body it is, the moved rows given).
@njit(cache=True)
def _evaluate_moved(
    p0: FloatArray,
    psi0: float,
    th0: float,
    goal: FloatArray,
    obs: FloatArray,
    obs_t: FloatArray,
    n_flow: int,
    reach: float,
    prm0: FloatArray,
    cands: FloatArray,
    dt: float,
    dpsi_max: float,
    dth_max: float,
    theta_max: float,
    z_lo: float,
    z_hi: float,
    w_s: float,
    cruise: bool,
    swept: bool,
    prune: bool,
    bound: float,
    vbound: float,
    paths: FloatArray,
    cost: FloatArray,
    viol: FloatArray,
    cur: FloatArray,
    has_cur: bool,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """:func:`_evaluate_batch` with the flow rows over the horizon, ``obs_t``, given, and
    ``vbound``, the least violation known while no candidate is feasible (inf for none):
    with ``prune`` and no feasible candidate known, a candidate whose violation (which never
    decreases along the path) reaches it is abandoned too. Returns the least cost of a
    feasible candidate and the least violation of an infeasible one known."""
    d = p0.shape[0]
    m = cands.shape[0]
    n = paths.shape[1] - 1
    nk = obs.shape[0]
    speed = prm0[P_U]
    prm = prm0.copy()
    scr = ubar_scratch(n_flow, d)  # the flow's scratch, once for every step of every candidate
    far2 = far_squared(obs, d)
    v = np.empty(d)
    pos = np.empty(d)
    start = np.empty(d)
    sa = np.empty(d)  # scratch of segment_gamma
    sb = np.empty(d)
    se = np.empty(d)
    for c in range(m):
        prm[P_RHO0] = cands[c, 0]
        prm[P_SIGMA0] = cands[c, 1]
        if d == 3:
            prm[P_THETA] = cands[c, 2]
        else:
            prm[P_TAU] = 1.0 if cands[c, 2] >= 0.0 else -1.0
        for i in range(d):
            pos[i] = p0[i]
            paths[c, 0, i] = p0[i]
        length = 0.0
        turn = 0.0
        vio = 0.0
        psi_prev = psi0
        th_prev = th0
        arrived = False
        abandoned = False
        e_prev = 0.0
        for j in range(n):
            if abandoned:
                for i in range(d):
                    paths[c, j + 1, i] = math.nan
                continue
            if arrived:
                for i in range(d):
                    paths[c, j + 1, i] = goal[i]
                continue
            if cruise:
                _ubar_ws(pos, goal, obs_t[j], prm, v, scr)
                for i in range(d):
                    v[i] *= dt
            else:
                # the point model's own (guarded) step, exactly as integrate_point_model
                point_step_into(pos, goal, obs_t[j], prm, dt, v)
                for i in range(d):
                    v[i] -= pos[i]
            ln = 0.0
            dg = 0.0
            for i in range(d):
                ln += v[i] * v[i]
                dg += (goal[i] - pos[i]) ** 2
            ln = math.sqrt(ln)
            dg = math.sqrt(dg)
            if cruise and ln > 0.0:
                if has_cur:
                    gs = _ground_speed(v, ln, cur, speed)
                    if gs <= 0.0:
                        vio += 1.0  # the cross-current is faster than the vehicle
                        gs = 1e-9 * speed
                    for i in range(d):
                        v[i] *= gs * dt / ln
                    ln = gs * dt
                else:
                    for i in range(d):
                        v[i] *= speed * dt / ln
                    ln = speed * dt
            elif cruise and dg > 0.0:
                vio += 1.0  # no direction to fly: a cruising vehicle cannot stand still
            elif has_cur:
                ln = 0.0
                for i in range(d):
                    v[i] += cur[i] * dt
                    ln += v[i] * v[i]
                ln = math.sqrt(ln)
            if ln >= dg:
                # the goal is reached within this step: the prediction ends there
                for i in range(d):
                    v[i] = goal[i] - pos[i]
                ln = dg
                arrived = True
            e = 0.0
            for i in range(d):
                start[i] = pos[i]
                pos[i] += v[i]
                paths[c, j + 1, i] = pos[i]
                e += (pos[i] - p0[i]) ** 2
            length += ln
            # heading and pitch of the step (kept when the step has no direction)
            psi = psi_prev
            th = th_prev
            h = math.sqrt(v[0] * v[0] + v[1] * v[1])
            if h > 0.0:
                psi = math.atan2(v[1], v[0])
            if d == 3 and ln > 0.0:
                th = math.atan2(-v[2], h)
            dpsi = abs(_wrap(psi - psi_prev))
            dth = abs(th - th_prev) if d == 3 else 0.0
            turn += dpsi + dth
            if dpsi > dpsi_max:
                vio += dpsi - dpsi_max
            if d == 3:
                if dth > dth_max:
                    vio += dth - dth_max
                if abs(th) > theta_max:
                    vio += abs(th) - theta_max
                if pos[2] < z_lo:
                    vio += z_lo - pos[2]
                elif pos[2] > z_hi:
                    vio += pos[2] - z_hi
            psi_prev = psi
            th_prev = th
            # Gamma >= 1 for every obstacle where it is at the end of the step (``swept``: all
            # along the step, segment_gamma); the rows past n_flow cannot be reached while the
            # step stays within ``reach`` of p0 (both its ends within it)
            e = math.sqrt(e)
            n_check = nk if (n_flow < nk and max(e, e_prev if swept else e) > reach) else n_flow
            e_prev = e
            t = (j + 1) * dt
            for k in range(n_check):
                if swept:
                    if segment_clear_of(start, v, obs, k, j * dt, dt, d, far2[k]):
                        continue
                    gk = segment_gamma(start, v, obs, k, j * dt, dt, d, sa, sb, se)
                else:
                    dd = 0.0  # beyond 1.01 ||s|| of the centre Gamma > 1: nothing to add (exact)
                    for i in range(d):
                        q = pos[i] - obs[k, C_CENTER + i] - obs[k, C_VEL + i] * t
                        dd += q * q
                    if dd > far2[k]:
                        continue
                    gk = gamma_row(pos, obs, k, t, d)
                if gk < 1.0:
                    vio += W_ENVELOPE * (1.0 - gk)
            if prune and bound < math.inf:
                if vio > 0.0:
                    abandoned = True
                else:
                    dn = 0.0
                    for i in range(d):
                        dn += (pos[i] - goal[i]) ** 2
                    # a relative slack keeps rounding from abandoning a tie
                    abandoned = length + w_s * turn + math.sqrt(dn) > bound * (1.0 + 1e-9)
            elif prune and vio >= vbound:
                abandoned = True  # an earlier candidate wins a tie: this one cannot win
        if abandoned:
            cost[c] = math.inf
            viol[c] = math.inf
            continue
        dn = 0.0
        for i in range(d):
            dn += (pos[i] - goal[i]) ** 2
        cost[c] = length + math.sqrt(dn) + w_s * turn
        viol[c] = vio
        if vio <= 0.0:
            if cost[c] < bound:
                bound = cost[c]
        elif vio < vbound:
            vbound = vio
    return bound, vbound


@njit(cache=True, inline="always")
def _ground_speed(v: FloatArray, ln: float, cur: FloatArray, speed: float
                  ) -> float:  # pragma: no cover - compiled
    """Ground speed along ``v / ln`` of a vehicle at ``speed`` through water moving at ``cur``
    that holds that course (<= 0: it cannot)."""
    cd = 0.0
    c2 = 0.0
    for i in range(v.shape[0]):
        cd += cur[i] * v[i] / ln
        c2 += cur[i] * cur[i]
    disc = speed * speed - c2 + cd * cd
    if disc < 0.0:
        return -1.0
    return cd + math.sqrt(disc)


@njit(cache=True)
def _cull(
    p0: FloatArray, obs_in: FloatArray, reach: float, t_h: float
) -> tuple[FloatArray, int]:  # pragma: no cover - compiled
    """Rows that can come within ``reach`` of ``p0`` in ``t_h`` s first; returns (rows, count).

    Every point of an envelope has ``|X_i| <= s_i``, so ``||s||`` bounds it; with every
    exponent <= 1 even ``max s_i`` does.
    """
    d = p0.shape[0]
    nk = obs_in.shape[0]
    near = np.empty(nk, dtype=np.bool_)
    count = 0
    for k in range(nk):
        r2 = 0.0
        rmax = 0.0
        ell = True
        v2 = 0.0
        d2 = 0.0
        for i in range(d):
            s = obs_in[k, C_AXES + i]
            r2 += s * s
            rmax = max(rmax, s)
            ell = ell and obs_in[k, C_EXPS + i] <= 1.0
            v2 += obs_in[k, C_VEL + i] ** 2
            d2 += (obs_in[k, C_CENTER + i] - p0[i]) ** 2
        radius = rmax if ell else math.sqrt(r2)
        near[k] = math.sqrt(d2) - radius - math.sqrt(v2) * t_h <= reach
        if near[k]:
            count += 1
    out = np.empty_like(obs_in)
    a = 0
    b = count
    for k in range(nk):
        if near[k]:
            out[a] = obs_in[k]
            a += 1
        else:
            out[b] = obs_in[k]
            b += 1
    return out, count


@njit(cache=True, inline="always")
def _better(fa: bool, ca: float, va: float, fb: bool, cb: float, vb: float) -> bool:
    """Whether a beats b: feasible first, then the least cost; else the least violation."""
    if fa:
        return (not fb) or ca < cb
    return (not fb) and va < vb


# One function on purpose: the whole search of a planning cycle (cull, warm start + grid,
# pattern refinement, the running best) is a single compiled call, so a cycle pays for one
# dispatch from Python; its stages share the candidate buffers, the pruning bound and the best
# path, and the argument list is long because the caller unpacks its dataclasses to floats here.
@njit(cache=True)
def _search(
    p0: FloatArray,
    psi0: float,
    th0: float,
    goal: FloatArray,
    obs_in: FloatArray,
    cull_reach: float,
    t_h: float,
    prm: FloatArray,
    warm: FloatArray,
    grid: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    bounds: FloatArray,
    steps0: FloatArray,
    n_coord: int,
    periodic: bool,
    iters: int,
    dt: float,
    dpsi_max: float,
    dth_max: float,
    theta_max: float,
    z_lo: float,
    z_hi: float,
    w_s: float,
    cruise: bool,
    swept: bool,
    prune: bool,
    cands: FloatArray,
    cost: FloatArray,
    viol: FloatArray,
    best_path: FloatArray,
    cur: FloatArray,
    has_cur: bool,
) -> tuple[int, int, int]:  # pragma: no cover - compiled
    """Warm start + grid, then pattern search; returns (evaluated, best index, flow rows).

    ``z = (log rho0, log sigma0, theta)`` are the search coordinates, ``lo``/``hi`` their box
    (``bounds`` the rho0 and sigma0 bounds themselves, (2, 2)) and ``steps0`` the first
    pattern steps; only the first ``n_coord`` are searched.
    """
    d = p0.shape[0]
    n = best_path.shape[0] - 1
    nk = obs_in.shape[0]
    if nk > 0 and cull_reach < math.inf:
        obs, n_flow = _cull(p0, obs_in, cull_reach, t_h)
    else:
        obs, n_flow = obs_in, nk
    reach = cull_reach if n_flow < nk else math.inf
    g = grid.shape[0] + 1
    paths = np.empty((max(g, 2 * n_coord), n + 1, d))
    for i in range(3):
        cands[0, i] = warm[i]
    cands[1:g] = grid
    obs_t = _over_horizon(obs, n_flow, n, dt, d)
    bound, vbound = _evaluate_moved(
        p0, psi0, th0, goal, obs, obs_t, n_flow, reach, prm, cands[:g], dt, dpsi_max, dth_max,
        theta_max, z_lo, z_hi, w_s, cruise, swept, prune, math.inf, math.inf, paths[:g],
        cost[:g], viol[:g], cur, has_cur,
    )
    best = 0
    for c in range(1, g):
        if _better(viol[c] <= 0.0, cost[c], viol[c], viol[best] <= 0.0, cost[best], viol[best]):
            best = c
    best_path[:] = paths[best]
    z = np.array([math.log(cands[best, 0]), math.log(cands[best, 1]), cands[best, 2]])
    step = steps0.copy()
    zs = np.empty((2 * n_coord, 3))
    m = g
    for _ in range(iters):
        cnt = 0
        for a in range(n_coord):
            for sgn in (1.0, -1.0):
                zn = z.copy()
                zn[a] += sgn * step[a]
                if a == 2 and periodic:
                    zn[a] = _wrap(zn[a])
                else:
                    zn[a] = min(max(zn[a], lo[a]), hi[a])
                if zn[a] != z[a]:
                    zs[cnt] = zn
                    # exactly within the bounds, whatever exp(log(bound)) rounds to
                    cands[m + cnt, 0] = min(max(math.exp(zn[0]), bounds[0, 0]), bounds[0, 1])
                    cands[m + cnt, 1] = min(max(math.exp(zn[1]), bounds[1, 0]), bounds[1, 1])
                    cands[m + cnt, 2] = zn[2]
                    cnt += 1
        for a in range(n_coord):
            step[a] *= 0.5
        if cnt == 0:
            continue
        # the bounds come back lowered by the batch's candidates
        bound, vbound = _evaluate_moved(
            p0, psi0, th0, goal, obs, obs_t, n_flow, reach, prm, cands[m : m + cnt], dt, dpsi_max,
            dth_max, theta_max, z_lo, z_hi, w_s, cruise, swept, prune, bound, vbound,
            paths[:cnt], cost[m : m + cnt], viol[m : m + cnt], cur, has_cur,
        )
        for c in range(cnt):
            i = m + c
            if _better(viol[i] <= 0.0, cost[i], viol[i], viol[best] <= 0.0, cost[best],
                       viol[best]):
                best = i
                z = zs[c].copy()
                best_path[:] = paths[c]
        m += cnt
    return m, best, n_flow
