"""The steps between two planning cycles, compiled: measure, check, guide, steer, integrate.

A REMUS 100 episode at ``dt_s: 0.02`` with its planner at 10 Hz runs four steps of the loop of
:mod:`fluidnav.sim.episode` between two planning cycles, each some twenty Python calls round
compiled kernels (the clearance to the solids and to the envelopes and the swept check, the
checks for reaching, stalling and passing a waypoint, the line of sight, the turn commitment,
the fin autopilots, the RK4 step): about 60 us of a step's 75 us. :func:`run_steps` runs those
steps as one compiled call, from one cycle to the next, with the same kernels in the same
order on the same numbers, so that the episode is the same to the bit (``tests/test_steps.py``
runs both ways and compares every file). The loop uses it where every part of a step has a
compiled form (:func:`fast_steps`): a vehicle whose controller is :class:`FinAutopilot`'s and
a constant current or none (obstacles at constant velocity or on trajectories); elsewhere it
runs the Python steps.

The planning cycles themselves (sensing and the planner) stay in Python: :func:`run_steps`
starts with the rest of a step that planned (its control and RK4 step) and returns at the next
that plans, with that step measured and checked.
"""

from __future__ import annotations

import math
import typing

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..guidance import _path_step, commit_heading, los_angles_fast
from ..tracking.autopilot import FinController, autopilot_step
from ..vehicles.remus100 import S_NU, Remus100Vehicle, _navigation, remus100_step
from .config import STALL_PROGRESS_M
from .world import _move, _move_on_trajectories, _nearest_surface, sweep_between

if typing.TYPE_CHECKING:  # the loop's episode (its module imports this one)
    from .episode import _Episode, _Record

__all__ = ["FastSteps", "depth_guard", "fast_steps", "run_steps", "stall_update"]

# what run_steps stopped at, step j measured and checked
PLAN, COLLIDED, REACHED, STALLED, END = 0, 1, 2, 3, 4
_KINDS = {"los": 0, "ilos": 1, "alos": 2}


@njit(cache=True)
def depth_guard(theta_d: float, z: float, zmin: float,
                zmax: float) -> float:  # pragma: no cover - compiled
    """Keep the commanded pitch from leaving the depth band ``[zmin, zmax]`` (NED: nose-up
    raises the vehicle): scaled to 0 over the band's outer tenth."""
    band = 0.1 * (zmax - zmin)
    if z <= zmin + band and theta_d > 0.0:
        return theta_d * max(0.0, (z - zmin) / band)
    if z >= zmax - band and theta_d < 0.0:
        return theta_d * max(0.0, (zmax - z) / band)
    return theta_d


@njit(cache=True)
def stall_update(stall: FloatArray, dist: float, t: float, wp: int, progress_m: float,
                 stall_s: float) -> bool:  # pragma: no cover - compiled
    """:meth:`_Episode.stalled` at distance ``dist`` from waypoint ``wp`` at ``t``:
    ``stall`` (``[distance, since, waypoint, least]``) updated in place; whether the run has
    come no ``progress_m`` nearer to that waypoint than ever for ``stall_s``."""
    if stall[2] != wp or dist < stall[0] - progress_m:
        stall[3] = dist if stall[2] != wp else (dist if dist < stall[3] else stall[3])
        stall[0], stall[1], stall[2] = dist, t, wp
        return False
    stall[3] = dist if dist < stall[3] else stall[3]
    return t - stall[1] >= stall_s


@njit(cache=True, inline="always")
def _dist(a: FloatArray, b: FloatArray, d: int) -> float:  # pragma: no cover - compiled
    """The loop's ``_dist`` (``sqrt(x . x)``, summed in order as numpy's dot of a short
    vector is)."""
    s = 0.0
    for i in range(d):
        x = a[i] - b[i]
        s += x * x
    return math.sqrt(s)


# Long on purpose: one step of the episode loop after another until the next planning cycle,
# in the loop's order (episode._steps), so that every number is the loop's to the bit.
@njit(cache=True)
def run_steps(
    j: int, need_u: bool, n_steps: int, plan_every: int, control_every: int,
    t_arr: FloatArray,
    state: FloatArray, rec_states: FloatArray, rec_clear: FloatArray, rec_near: np.ndarray,
    rec_env: FloatArray,
    true: FloatArray, grown: FloatArray, cv_rows: np.ndarray, cv_c0: FloatArray,
    cv_v: FloatArray, tr_rows: np.ndarray, tr_off: np.ndarray, tr_pts: FloatArray,
    appear: FloatArray, all_from: float, bound: FloatArray,
    solid: FloatArray, envelope: FloatArray, radius: float, last: FloatArray,
    last_pos: FloatArray,
    final_goal: FloatArray, goal_tol: float, route: FloatArray, wp: int, accept: float,
    stall: FloatArray, stall_s: float, progress_m: float,
    target: FloatArray, psi_t: float, theta_t: float, direction: FloatArray, kind: int,
    mem: FloatArray, gst: FloatArray, ct: FloatArray, look: float, gdt: float, kappa: float,
    gamma_h: float, gamma_v: float, max_pitch: float,
    has_limits: bool, zmin: float, zmax: float, side: FloatArray, threshold: float,
    ap_k: FloatArray, ap_st: FloatArray, u: FloatArray,
    cur: FloatArray, dt: float, max_step: float, mrb: FloatArray, ma: FloatArray,
    minv: FloatArray, c: FloatArray,
) -> tuple[int, int, float, int, FloatArray]:  # pragma: no cover - compiled
    """The rest of step ``j`` (its control, ``need_u``: whatever ``j``, and its RK4 step),
    then steps ``j + 1, ...`` of the loop until one plans or ends the episode.

    Returns ``(j, what, contact, wp, state)``: the step stopped at (measured, recorded and
    checked; ``what`` is ``PLAN`` or why the episode ends there), when the step to it first
    touched a solid (NaN: it did not), the waypoint and the state at that step. ``last``
    (``[has one, t, clearance, obstacle]``) with ``last_pos``, ``stall`` (``[distance, since,
    waypoint, least]``), the guidance's, the commitment's and the autopilots' states and
    ``u`` are updated in place.
    """
    d = target.shape[0]
    n_all = true.shape[0]
    all_rows = np.arange(n_all)
    need = need_u
    while True:
        # the rest of step j: control (_Episode.control, FinController.step), then RK4
        if need or j % control_every == 0:
            _, theta, psi, vn, ve, vd = _navigation(state)
            pos = state[:d]
            if kind == 0:
                psi_d, theta_d = los_angles_fast(pos, target, psi_t, theta_t, look, look)
            else:
                psi_d, theta_d = _path_step(kind == 1, pos, target, psi_t, theta_t, direction,
                                            mem, gst, ct, look, gdt, kappa, gamma_h, gamma_v,
                                            max_pitch)
            if has_limits:
                theta_d = depth_guard(theta_d, pos[2] if d == 3 else 0.0, zmin, zmax)
            psi_d = commit_heading(side, threshold, psi, psi_d)
            sq = vn * vn + ve * ve
            if d == 3:
                sq += vd * vd
            u[0], u[1], u[2] = autopilot_step(
                ap_k, ap_st, psi, theta if d == 3 else 0.0, state[S_NU + 5], state[S_NU + 4],
                math.sqrt(sq), psi_d, theta_d)
            need = False
        state = remus100_step(state, u, cur, dt, max_step, mrb, ma, minv, c)
        j += 1
        # step j: its sample, measured (World.sample, then _Episode.measure)
        t = t_arr[j]
        rec_states[j, :] = state
        pos = state[:d]
        if cv_rows.shape[0]:
            _move(true, grown, cv_rows, cv_c0, cv_v, t)
        if tr_rows.shape[0]:
            _move_on_trajectories(true, grown, tr_rows, tr_off, tr_pts, t, d)
        rows = all_rows if t >= all_from else np.flatnonzero(appear <= t)
        contact = math.nan
        if rows.shape[0] == 0:
            clear, k, env = math.inf, -1, math.inf
            rec_clear[j], rec_near[j], rec_env[j] = clear, k, env
        else:
            dist, k = _nearest_surface(pos, 0.0, true, bound, rows, solid)
            env, _ = _nearest_surface(pos, 0.0, true, bound, rows, envelope)
            clear = dist - radius
            rec_clear[j], rec_near[j], rec_env[j] = clear, k, env - radius
            if last[0] != 0.0:
                sw_c, sw_k, _when, contact = sweep_between(
                    rows, last_pos, pos, last[1], t, radius, last[2], clear, int(last[3]), k,
                    true, bound, solid)
                if sw_c < clear:
                    rec_clear[j], rec_near[j] = sw_c, sw_k
        last[0], last[1], last[2], last[3] = 1.0, t, clear, k
        last_pos[:] = pos
        # the loop's checks
        if rec_clear[j] < 0.0:
            return j, COLLIDED, contact, wp, state
        if _dist(pos, final_goal, d) < goal_tol:
            return j, REACHED, contact, wp, state
        if stall_update(stall, _dist(pos, route[wp], d), t, wp, progress_m, stall_s):
            return j, STALLED, contact, wp, state
        if j == n_steps:
            return j, END, contact, wp, state
        while wp < route.shape[0] - 1 and _dist(pos, route[wp], d) < accept:
            wp += 1
        if j % plan_every == 0:
            return j, PLAN, contact, wp, state


class FastSteps:
    """:func:`run_steps` bound to one episode: its arrays, limits and kernels' states."""

    def __init__(self, ep: _Episode, rec: _Record, t_arr: FloatArray, n_steps: int) -> None:
        sc, w = ep.scenario, ep.world
        veh = typing.cast(Remus100Vehicle, ep.vehicle)
        self.ep, self.rec, self.t_arr, self.n_steps = ep, rec, t_arr, n_steps
        self.last = np.zeros(4)
        self.last_pos = np.zeros(sc.dims)
        self.route = np.ascontiguousarray(np.array(ep.route, dtype=np.float64))
        self.cur = np.zeros(3)
        if ep.current is not None:
            vel = ep.current.at(np.zeros(sc.dims), 0.0)
            self.cur[: len(vel)] = vel
        self.u = np.zeros(3)
        lim = sc.depth_limits_m
        self.limits = (lim is not None, *(float(x) for x in (lim or (0.0, 0.0))))
        self.vehicle = (float(sc.dt_s), float(veh.params.max_step_s), veh._mrb, veh._ma,
                        veh._minv, veh._c)
        self.world = (w._true, w._grown, w._cv_rows, w._cv_c0, w._cv_v, w._tr_rows,
                      w._tr_off, w._tr_pts, w.appear,
                      float(w._all_from), w.bound_true, w._solid, w._envelope)

    def run(self, j: int) -> tuple[int, int, float]:
        """The rest of step ``j`` (planned: its command is the episode's), then the steps to
        the next that plans or ends the episode: ``(j, what, contact)``, the episode's state,
        waypoint, control and records brought up to that step."""
        ep, rec, sc = self.ep, self.rec, self.ep.scenario
        cmd, g, ap = ep.cmd, ep.guide, typing.cast(FinController, ep.controller).autopilot
        assert cmd is not None
        if ep._last is not None:
            self.last_pos[:] = ep._last[0]
            self.last[:] = (1.0, ep._last[1], ep._last[2], ep._last[3])
        else:
            self.last[0] = 0.0
        if ep.u is not None:
            self.u[:] = ep.u
        j0 = j
        kernel: typing.Any = run_steps  # (its arguments are the loop's, spelled out)
        j, what, contact, ep.wp, ep.state = kernel(
            j, ep.u is None, self.n_steps, sc.plan_every, sc.control_every, self.t_arr,
            ep.state, rec.states, rec.clearance, rec.nearest, rec.envelope, *self.world,
            float(sc.vehicle.radius_m), self.last, self.last_pos, self.route[-1],
            float(sc.goal_tolerance_m), self.route, ep.wp, float(ep.accept), ep._stall,
            float(sc.stall_s), STALL_PROGRESS_M,
            np.asarray(cmd.target, dtype=np.float64), float(cmd.path_psi),
            float(cmd.path_theta), np.asarray(cmd.direction, dtype=np.float64),
            _KINDS[g.kind], g._mem, g.states, g.cross_track, g.delta, g.dt, g.kappa, g.gamma_h,
            g.gamma_v, g.max_pitch, *self.limits, ep.commit.side, ep.commit.threshold, ap.k,
            ap.state, self.u, self.cur, *self.vehicle,
        )
        ep.world._t_cached = float(self.t_arr[j])
        ep._last = (self.last_pos.copy(), float(self.last[1]), float(self.last[2]),
                    int(self.last[3]))
        ep.u = (float(self.u[0]), float(self.u[1]), float(self.u[2]))
        rec.command_span(j0 + 1, j + 1, cmd, ep.known_idx)  # the command held over them
        return j, what, contact


def fast_steps(ep: _Episode, rec: _Record, t_arr: FloatArray, n_steps: int) -> FastSteps | None:
    """:class:`FastSteps` for the episode, or None where a part of its steps has no compiled
    form (another vehicle or controller, a current that varies)."""
    from .currents import _Constant

    if type(ep.vehicle) is not Remus100Vehicle or type(ep.controller) is not FinController:
        return None
    if ep.current is not None and type(ep.current) is not _Constant:
        return None
    if ep.guide.kind not in _KINDS:
        return None
    return FastSteps(ep, rec, t_arr, n_steps)
