"""The truth: every obstacle of a scenario, where it is at any time, and the true clearance
to the solid each one names, at an instant and along a step of the motion.

Static obstacles sit in a k-d tree of their centres, so asking which obstacles lie within a
sensor's range costs ``O(log N + k)`` whatever the number ``N`` in the world; moving obstacles
(usually few) are checked one by one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import NamedTuple

import numpy as np
from numba import njit

from ..errors import ObstacleError
from ..geometry import FloatArray
from ..geometry.solids import SOLID_NCOL, solid_distance_local_one, solid_row
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, Obstacle, ObstacleSet

__all__ = ["World", "Sweep", "SWEEP_TOL_M", "obstacle_tracks"]

SWEEP_TOL_M = 1e-3
"""Resolution of the swept check along each step, m."""

TREE_MIN = 256  # static obstacles above which within() queries a k-d tree


@njit(cache=True, nogil=True)
def _nearest_surface(
    p: FloatArray, tau: float, data: FloatArray, bound: FloatArray, rows: np.ndarray,
    solid: FloatArray,
) -> tuple[float, int]:  # pragma: no cover - compiled
    """Least signed distance from ``p`` to the solids ``solid[rows]`` (of the obstacles
    ``data[rows]``, their centres moved by ``velocity * tau``) and its row (-1: none).

    Obstacles whose bounding sphere (of the envelope, which contains the solid) is farther than
    the best distance found are skipped.
    """
    d = p.shape[0]
    n = rows.shape[0]
    lb = np.empty(n)
    for m in range(n):
        k = rows[m]
        s = 0.0
        for i in range(d):
            s += (p[i] - data[k, C_CENTER + i] - data[k, C_VEL + i] * tau) ** 2
        lb[m] = math.sqrt(s) - bound[k]
    order = np.argsort(lb)
    best = math.inf
    best_k = -1
    x = np.empty(d)
    for mm in range(n):
        m = order[mm]
        if lb[m] >= best:
            break
        k = rows[m]
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += (p[j] - data[k, C_CENTER + j] - data[k, C_VEL + j] * tau) * data[
                    k, C_ROT + j * d + i]
            x[i] = acc
        dist = solid_distance_local_one(x, solid[k], data[k, C_AXES : C_AXES + d],
                                        data[k, C_EXPS : C_EXPS + d])
        if dist < best:
            best = dist
            best_k = k
    return best, best_k


@njit(cache=True)
def _move(true: FloatArray, grown: FloatArray, rows: np.ndarray, c0: FloatArray, v: FloatArray,
          t: float) -> None:  # pragma: no cover - compiled
    """Rows ``rows`` of both arrays to ``c0 + v t`` at velocity ``v`` (constant velocity)."""
    for m in range(rows.shape[0]):
        k = rows[m]
        for i in range(c0.shape[1]):
            p = c0[m, i] + v[m, i] * t
            true[k, C_CENTER + i] = p
            grown[k, C_CENTER + i] = p
            true[k, C_VEL + i] = v[m, i]
            grown[k, C_VEL + i] = v[m, i]


@njit(cache=True)
def _interp(x: float, pts: FloatArray, col: int) -> float:  # pragma: no cover - compiled
    """``np.interp(x, pts[:, 0], pts[:, col])`` for one ``x``, operation for operation as
    numpy does it (the end values outside, the left point's value on it)."""
    n = pts.shape[0]
    if x < pts[0, 0]:
        return pts[0, col]
    if x >= pts[n - 1, 0]:
        return pts[n - 1, col]
    j = 0
    while pts[j + 1, 0] <= x:
        j += 1
    if pts[j, 0] == x:
        return pts[j, col]
    slope = (pts[j + 1, col] - pts[j, col]) / (pts[j + 1, 0] - pts[j, 0])
    v = slope * (x - pts[j, 0]) + pts[j, col]
    if math.isnan(v):
        v = slope * (x - pts[j + 1, 0]) + pts[j + 1, col]
        if math.isnan(v) and pts[j, col] == pts[j + 1, col]:
            v = pts[j, col]
    return v


@njit(cache=True)
def _move_on_trajectories(true: FloatArray, grown: FloatArray, rows: np.ndarray,
                          off: np.ndarray, pts: FloatArray, t: float,
                          d: int) -> None:  # pragma: no cover - compiled
    """Rows ``rows`` of both arrays to their trajectories at ``t`` (``pts[off[m]:off[m + 1]]``
    the rows ``(t_s, x, y[, z])`` of the m-th): :meth:`Obstacle.position_at` and
    :meth:`Obstacle.velocity_at`, number for number."""
    for m in range(rows.shape[0]):
        k = rows[m]
        tr = pts[off[m]:off[m + 1]]
        n = tr.shape[0]
        moving = not (t < tr[0, 0] or t >= tr[n - 1, 0])
        j = 0
        if moving:
            while tr[j + 1, 0] <= t:
                j += 1
        for i in range(d):
            p = _interp(t, tr, 1 + i)
            v = (tr[j + 1, 1 + i] - tr[j, 1 + i]) / (tr[j + 1, 0] - tr[j, 0]) if moving else 0.0
            true[k, C_CENTER + i] = p
            grown[k, C_CENTER + i] = p
            true[k, C_VEL + i] = v
            grown[k, C_VEL + i] = v


# Long for a kernel: the earliest-contact search and the least-clearance search share the
# evaluations, the Lipschitz bound and one explicit stack (numba has no recursion worth using).
@njit(cache=True, nogil=True)
def _sweep(
    a: FloatArray, b: FloatArray, dt: float, fa: float, fb: float, radius: float,
    data: FloatArray, bound: FloatArray, rows: np.ndarray, solid: FloatArray, tol_m: float,
    rel: float,
) -> tuple[float, float, int, float]:  # pragma: no cover - compiled
    """The motion from ``a`` (at ``t1 - dt``) to ``b`` (at ``t1``; ``data`` holds the rows at
    ``t1``), distance ``fa`` and ``fb`` at its ends: returns ``(least distance, its fraction
    of the step, its row, fraction of the first contact or -1)``.

    Relative to obstacle ``k`` the vehicle moves by ``(b - a) - v_k dt``, so the distance to
    the nearest solid is Lipschitz in the fraction ``s`` with ``L = max_k |(b - a) - v_k dt|``
    (the distance to a set is 1-Lipschitz). On ``[s0, s1]`` it is at least
    ``(f(s0) + f(s1) - L (s1 - s0)) / 2``: a piece where that is above the vehicle's radius
    cannot touch, and one where it is within ``max(tol_m, rel * clearance)`` of the least
    distance found cannot hide a smaller one; the others are halved (down to ``L ds <
    tol_m``).
    """
    d = a.shape[0]
    lip = 0.0
    for m in range(rows.shape[0]):
        k = rows[m]
        acc = 0.0
        for i in range(d):
            acc += (b[i] - a[i] - data[k, C_VEL + i] * dt) ** 2
        lip = max(lip, math.sqrt(acc))
    p = np.empty(d)
    stack = np.empty((128, 4))
    best, best_s, best_k = fb, 1.0, -1
    if fa < fb:
        best, best_s = fa, 0.0
    contact = 0.0 if fa < radius else (1.0 if fb < radius else -1.0)
    if contact == 0.0 or lip == 0.0:
        return best, best_s, best_k, contact
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = 0.0, 1.0, fa, fb
    top = 1
    while top > 0:
        top -= 1
        s0, s1, f0, f1 = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        lb = 0.5 * (f0 + f1 - lip * (s1 - s0))
        slack = max(tol_m, rel * (best - radius))
        if lb >= radius and lb >= best - slack:
            continue
        if lip * (s1 - s0) < tol_m or top + 2 > stack.shape[0]:
            continue
        sm = 0.5 * (s0 + s1)
        for i in range(d):
            p[i] = a[i] + sm * (b[i] - a[i])
        fm, km = _nearest_surface(p, (sm - 1.0) * dt, data, bound, rows, solid)
        if fm < best:
            best, best_s, best_k = fm, sm, km
        if fm < radius and (contact < 0.0 or sm < contact):
            contact = sm
            top = 0  # everything on the stack lies after this contact: search before it only
            stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = s0, sm, f0, fm
            top = 1
            continue
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = sm, s1, fm, f1
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = s0, sm, f0, fm
        top += 2  # the earlier half on top: searched first
    return best, best_s, best_k, contact


@njit(cache=True)
def sweep_between(
    rows: np.ndarray, a: FloatArray, b: FloatArray, t0: float, t1: float, radius: float,
    ca: float, cb: float, ka: int, kb: int, data: FloatArray, bound: FloatArray,
    solid: FloatArray,
) -> tuple[float, int, float, float]:  # pragma: no cover - compiled
    """:meth:`World.sweep` from ``a`` at ``t0`` (clearance ``ca`` to obstacle ``ka``) to ``b``
    at ``t1`` (``cb``, ``kb``) over the existing ``rows`` of ``data``, moved to ``t1``: the
    fields of its :class:`Sweep` (least clearance, its obstacle, when, first contact or
    NaN)."""
    if rows.shape[0] == 0 or not (math.isfinite(ca) and math.isfinite(cb)):
        return cb, kb, t1, (t1 if cb < 0.0 else math.nan)
    best, s, k, contact = _sweep(a, b, t1 - t0, ca + radius, cb + radius, radius, data, bound,
                                 rows, solid, SWEEP_TOL_M, 0.01)
    if k < 0:
        k = ka if s == 0.0 else kb
    return (best - radius, k, t0 + s * (t1 - t0),
            t0 + contact * (t1 - t0) if contact >= 0.0 else math.nan)


class Sweep(NamedTuple):
    """What :meth:`World.sweep` finds along one step."""

    clearance: float
    """Least clearance along the step (m), its ends included."""
    obstacle: int
    """Index of the obstacle that sets it (-1: none exists)."""
    t: float
    """When (s)."""
    contact_t: float
    """When the vehicle first touches a solid (s), NaN when it does not."""


class World:
    """Every obstacle of a scenario, true and grown, at any time.

    Parameters
    ----------
    obstacles : sequence of Obstacle
        The true envelopes.
    dims : int
        2 or 3.
    grow_m : float
        Growth of the planning envelopes (vehicle radius + safety margin), m.

    Attributes
    ----------
    obstacles : tuple of Obstacle
    planning : tuple of Obstacle
        The planning envelopes, each containing every point within ``grow_m`` of its obstacle.
    known : ndarray of int
        The charted obstacles (``known: true``), in increasing index order.

    A World is the :class:`~fluidnav.sensing.WorldView` the episode loop hands its sensor.
    """

    def __init__(self, obstacles: Sequence[Obstacle], dims: int, grow_m: float = 0.0) -> None:
        self.obstacles = tuple(obstacles)
        self.dims = dims
        self.grow_m = float(grow_m)
        self.planning = tuple(o.grown(self.grow_m) for o in self.obstacles)
        n = len(self.obstacles)
        # one row per obstacle whether it exists yet or not; ``appear`` says when it does
        self._true = _stack(self.obstacles, dims)
        self._grown = _stack(self.planning, dims)
        self._solid = np.zeros((n, SOLID_NCOL))  # the solids the obstacles name
        for k, o in enumerate(self.obstacles):
            self._solid[k] = solid_row(o.shape, o.solid, dims)
        self._envelope = np.zeros((n, SOLID_NCOL))  # the envelopes themselves
        self.ids = tuple(o.id or f"obstacle{k}" for k, o in enumerate(self.obstacles))
        self.bound_true = np.array([o.bounding_radius for o in self.obstacles], dtype=np.float64)
        self.bound_grown = np.array([o.bounding_radius for o in self.planning], dtype=np.float64)
        bad = np.flatnonzero(~(np.isfinite(self.bound_true) & np.isfinite(self.bound_grown)))
        if bad.size:  # a NaN bound would hide the obstacle from the sensor and the clearance
            raise ObstacleError(f"obstacle {self.ids[bad[0]]!r}: its bounding radius is not "
                                f"finite (semi-axes {list(self.obstacles[bad[0]].semi_axes)}, "
                                f"exponents {list(self.obstacles[bad[0]].exponents)})")
        self.appear = np.array(
            [-math.inf if o.appear_at is None else o.appear_at for o in self.obstacles]
        )
        moving = [k for k, o in enumerate(self.obstacles) if o.is_moving]
        self.moving = np.array(moving, dtype=np.int64)
        self.static = np.setdiff1d(np.arange(n), self.moving).astype(np.int64)
        self.known = np.array([k for k, o in enumerate(self.obstacles) if o.known],
                              dtype=np.int64)
        self._tree = None
        if len(self.static) > TREE_MIN:
            # imported on use: scipy.spatial costs 0.1-0.4 s to load, and below TREE_MIN static
            # obstacles one array operation over every row is faster than the tree's query
            from scipy.spatial import cKDTree

            self._tree = cKDTree(self._true[self.static, :dims])
        self._max_static_bound = (
            float(np.max(self.bound_grown[self.static])) if len(self.static) else 0.0
        )
        # the constant-velocity ones move as one array operation (the loop runs every step)
        cv = [k for k in moving if self.obstacles[k].trajectory is None]
        self._cv_rows = np.array(cv, dtype=np.int64)
        self._cv_c0 = np.array([self.obstacles[k].center for k in cv],
                               dtype=np.float64).reshape(len(cv), dims)
        self._cv_v = np.array([self.obstacles[k].velocity for k in cv],
                              dtype=np.float64).reshape(len(cv), dims)
        # those on a trajectory: its rows (t_s, x, y[, z]) one after another, and where each
        # one's start
        tracks = [k for k in moving if self.obstacles[k].trajectory is not None]
        pts = [np.asarray(self.obstacles[k].trajectory, dtype=np.float64) for k in tracks]
        self._tr_rows = np.array(tracks, dtype=np.int64)
        self._tr_off = np.cumsum([0] + [len(p) for p in pts]).astype(np.int64)
        self._tr_pts = (np.ascontiguousarray(np.concatenate(pts)) if pts
                        else np.zeros((0, dims + 1)))
        self._t_cached = math.nan
        self._all = np.arange(n, dtype=np.int64)  # from the last appearance on, all exist
        self._all_from = float(np.max(self.appear)) if n else -math.inf

    def __len__(self) -> int:
        return len(self.obstacles)

    # -- time -----------------------------------------------------------------------------
    def _update(self, t: float) -> None:
        """Move the moving obstacles' rows to time ``t``."""
        if t == self._t_cached or not len(self.moving):
            self._t_cached = t
            return
        if len(self._cv_rows):
            _move(self._true, self._grown, self._cv_rows, self._cv_c0, self._cv_v, t)
        if len(self._tr_rows):
            _move_on_trajectories(self._true, self._grown, self._tr_rows, self._tr_off,
                                  self._tr_pts, t, self.dims)
        self._t_cached = t

    def existing(self, t: float) -> np.ndarray:
        """Indices of the obstacles that exist at ``t``."""
        if t >= self._all_from:
            return self._all
        return np.flatnonzero(self.appear <= t)

    def positions(self, t: float) -> FloatArray:
        """Centres of every obstacle at ``t``, (N, D)."""
        self._update(t)
        return self._true[:, C_CENTER : C_CENTER + self.dims].copy()

    # -- queries --------------------------------------------------------------------------
    def within(self, position: FloatArray, t: float, range_m: float) -> np.ndarray:
        """Indices of obstacles existing at ``t`` with a part of their planning envelope
        within ``range_m`` of ``position``, in increasing index order."""
        self._update(t)
        d = self.dims
        p = np.asarray(position, dtype=np.float64)
        if self._tree is None:  # every row at once (the same distances as the tree's rows)
            dist = np.linalg.norm(self._grown[:, :d] - p, axis=1)
            return np.flatnonzero((dist - self.bound_grown <= range_m) & (self.appear <= t))
        found: list[np.ndarray] = []
        if self._tree is not None:
            cand = self.static[
                np.asarray(self._tree.query_ball_point(p, range_m + self._max_static_bound),
                           dtype=np.int64)
            ]
            if cand.size:
                dist = np.linalg.norm(self._grown[cand, :d] - p, axis=1)
                found.append(cand[dist - self.bound_grown[cand] <= range_m])
        if len(self.moving):
            dist = np.linalg.norm(self._grown[self.moving, :d] - p, axis=1)
            found.append(self.moving[dist - self.bound_grown[self.moving] <= range_m])
        if not found:
            return np.zeros(0, dtype=np.int64)
        idx = np.sort(np.concatenate(found))
        return idx[self.appear[idx] <= t]

    def planning_set(self, index: np.ndarray, t: float) -> ObstacleSet:
        """The planning envelopes ``index`` at time ``t`` as an ObstacleSet."""
        self._update(t)
        return ObstacleSet(
            np.ascontiguousarray(self._grown[index]), self.dims,
            tuple(self.ids[i] for i in index),
        )

    def true_set(self, index: np.ndarray, t: float) -> ObstacleSet:
        """The true envelopes ``index`` at time ``t`` as an ObstacleSet."""
        self._update(t)
        return ObstacleSet(
            np.ascontiguousarray(self._true[index]), self.dims,
            tuple(self.ids[i] for i in index),
        )

    def clearance(self, position: FloatArray, t: float, radius: float) -> tuple[float, int]:
        """True distance from ``position`` to the nearest existing SOLID minus ``radius``.

        The solid each obstacle names (a cylinder, a cone with its base, a box ...; see
        :mod:`fluidnav.geometry.solids`), not its envelope. Returns ``(clearance_m, index)``;
        ``(inf, -1)`` when no obstacle exists.
        """
        return self._nearest(position, t, radius, self._solid)

    def envelope_clearance(self, position: FloatArray, t: float,
                           radius: float) -> tuple[float, int]:
        """As :meth:`clearance`, to the nearest obstacle's envelope (which contains its solid):
        what the planner plans round, before the growth by radius and margin."""
        return self._nearest(position, t, radius, self._envelope)

    def _nearest(self, position: FloatArray, t: float, radius: float,
                 solid: FloatArray) -> tuple[float, int]:
        self._update(t)
        rows = self.existing(t)
        if rows.size == 0:
            return math.inf, -1
        dist, k = _nearest_surface(
            np.asarray(position, dtype=np.float64), 0.0, self._true, self.bound_true, rows,
            solid,
        )
        return dist - radius, int(k)

    def sweep(self, a: FloatArray, b: FloatArray, t0: float, t1: float, radius: float,
              ends: tuple[float, float, int, int]) -> Sweep:
        """Clearance along the straight motion from ``a`` at ``t0`` to ``b`` at ``t1``.

        ``ends`` are :meth:`clearance` and its obstacle at both ends. Every moving obstacle
        moves on at its velocity at ``t1`` (exact for constant velocities, and for a trajectory
        unless a corner of it falls within the step). The distance to the nearest solid is
        Lipschitz along the step, so pieces of the step that cannot come nearer than the
        vehicle's radius, or nearer than the least clearance found (to within
        :data:`SWEEP_TOL_M` near the solids, 1 % of the clearance farther off), are passed
        over; the rest are halved down to :data:`SWEEP_TOL_M`. Nothing thicker than that can be
        crossed unseen, however long the step.
        """
        self._update(t1)
        return self._swept(self.existing(t1), a, b, t0, t1, radius, ends)

    def _swept(self, rows: np.ndarray, a: FloatArray, b: FloatArray, t0: float, t1: float,
               radius: float, ends: tuple[float, float, int, int]) -> Sweep:
        """:meth:`sweep` over the existing ``rows``, the obstacles already moved to ``t1``."""
        ca, cb, ka, kb = ends
        c, k, t, contact = sweep_between(
            np.asarray(rows, dtype=np.int64), np.asarray(a, dtype=np.float64),
            np.asarray(b, dtype=np.float64), t0, t1, radius, ca, cb, ka, kb, self._true,
            self.bound_true, self._solid)
        return Sweep(c, int(k), t, contact)

    def sample(self, position: FloatArray, t: float, radius: float,
               last: tuple[FloatArray, float, float, int] | None
               ) -> tuple[float, int, float, Sweep | None]:
        """:meth:`clearance`, :meth:`envelope_clearance` and, from ``last = (position, t,
        clearance, obstacle)`` of the sample before, :meth:`sweep` to this one, at one go:
        the episode loop's every step (the same numbers, with the obstacles moved and the
        existing ones found once). Returns ``(clearance, obstacle, envelope clearance, sweep or
        None)``.
        """
        self._update(t)
        rows = self.existing(t)
        if rows.size == 0:
            sw = None if last is None else Sweep(math.inf, -1, t, math.nan)
            return math.inf, -1, math.inf, sw
        p = np.asarray(position, dtype=np.float64)
        dist, k = _nearest_surface(p, 0.0, self._true, self.bound_true, rows, self._solid)
        env, _ = _nearest_surface(p, 0.0, self._true, self.bound_true, rows, self._envelope)
        clear, k = dist - radius, int(k)
        if last is None:
            return clear, k, env - radius, None
        a, t0, ca, ka = last
        return clear, k, env - radius, self._swept(rows, a, p, t0, t, radius, (ca, clear, ka, k))


def _stack(obstacles: Sequence[Obstacle], dims: int) -> FloatArray:
    """Rows for every obstacle at ``t = 0`` (appearance ignored)."""
    return ObstacleSet.from_obstacles(
        [o if o.appear_at is None else _always(o) for o in obstacles], 0.0, dim=dims
    ).data.copy()


def _always(o: Obstacle) -> Obstacle:
    return replace(o, appear_at=None)


def obstacle_tracks(
    obstacles: Sequence[Obstacle], dims: int, t: FloatArray
) -> tuple[FloatArray, np.ndarray]:
    """Where every obstacle is at the times ``t``, and whether it exists then.

    Parameters
    ----------
    obstacles : sequence of Obstacle
    dims : int
        2 or 3.
    t : (n,) s

    Returns
    -------
    centers : (K, n, D) m, NED, the centre of obstacle ``k`` at ``t[j]`` (as the simulation
        moves it: ``center + velocity t``, or its trajectory interpolated, held at its ends)
    exists : (K, n) bool, False before the obstacle's ``appear_at``

    Examples
    --------
    >>> from fluidnav.obstacles import sphere
    >>> boat = sphere((0.0, 0.0, 5.0), 2.0, velocity=(1.0, 0.0, 0.0), appear_at=1.0)
    >>> centers, exists = obstacle_tracks([boat], 3, np.array([0.0, 1.0, 2.5]))
    >>> centers[0, :, 0].tolist(), exists[0].tolist()
    ([0.0, 1.0, 2.5], [False, True, True])
    """
    t = np.asarray(t, dtype=np.float64)
    obs = obstacles
    centers = np.empty((len(obs), t.shape[0], dims))
    exists = np.ones((len(obs), t.shape[0]), dtype=bool)
    for k, o in enumerate(obs):
        if o.trajectory is None:
            centers[k] = np.asarray(o.center) + np.asarray(o.velocity) * t[:, None]
        else:
            tr = np.asarray(o.trajectory)
            for i in range(o.dim):
                centers[k, :, i] = np.interp(t, tr[:, 0], tr[:, 1 + i])
        if o.appear_at is not None:
            exists[k] = t >= o.appear_at
    return centers, exists
