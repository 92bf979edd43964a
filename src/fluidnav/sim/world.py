"""The truth: every obstacle of a scenario, where it is at any time, and the true clearance.

Static obstacles sit in a k-d tree of their centres, so asking which obstacles lie within a
sensor's range costs ``O(log N + k)`` whatever the number ``N`` in the world; moving obstacles
(usually few) are checked one by one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..geometry.distance import distance_local_one
from ..obstacles import C_AXES, C_CENTER, C_EXPS, C_ROT, C_VEL, Obstacle, ObstacleSet

__all__ = ["World", "obstacle_tracks"]


@njit(cache=True)
def _nearest_surface(
    p: FloatArray, data: FloatArray, bound: FloatArray, rows: np.ndarray
) -> tuple[float, int]:  # pragma: no cover - compiled
    """Least true distance from ``p`` to the envelopes ``data[rows]`` and its row (-1: none).

    Obstacles whose bounding sphere is farther than the best distance found are skipped.
    """
    d = p.shape[0]
    n = rows.shape[0]
    lb = np.empty(n)
    for m in range(n):
        k = rows[m]
        s = 0.0
        for i in range(d):
            s += (p[i] - data[k, C_CENTER + i]) ** 2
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
                acc += (p[j] - data[k, C_CENTER + j]) * data[k, C_ROT + j * d + i]
            x[i] = acc
        dist = distance_local_one(x, data[k, C_AXES : C_AXES + d], data[k, C_EXPS : C_EXPS + d])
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
        self.ids = tuple(o.id or f"obstacle{k}" for k, o in enumerate(self.obstacles))
        self.bound_true = np.array([o.bounding_radius for o in self.obstacles], dtype=np.float64)
        self.bound_grown = np.array([o.bounding_radius for o in self.planning], dtype=np.float64)
        self.appear = np.array(
            [-math.inf if o.appear_at is None else o.appear_at for o in self.obstacles]
        )
        moving = [k for k, o in enumerate(self.obstacles) if o.is_moving]
        self.moving = np.array(moving, dtype=np.int64)
        self.static = np.setdiff1d(np.arange(n), self.moving).astype(np.int64)
        self._tree = None
        if len(self.static):
            from scipy.spatial import cKDTree  # imported on use: scipy costs ~0.2 s to load

            self._tree = cKDTree(self._true[self.static, :dims])
        self._max_static_bound = (
            float(np.max(self.bound_grown[self.static])) if len(self.static) else 0.0
        )
        self._cv = np.array(
            [self.obstacles[k].trajectory is None for k in moving], dtype=bool
        )
        # the constant-velocity ones move as one array operation (the loop runs every step)
        cv = [k for k in moving if self.obstacles[k].trajectory is None]
        self._cv_rows = np.array(cv, dtype=np.int64)
        self._cv_c0 = np.array([self.obstacles[k].center for k in cv],
                               dtype=np.float64).reshape(len(cv), dims)
        self._cv_v = np.array([self.obstacles[k].velocity for k in cv],
                              dtype=np.float64).reshape(len(cv), dims)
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
        d = self.dims
        if len(self._cv_rows):
            _move(self._true, self._grown, self._cv_rows, self._cv_c0, self._cv_v, t)
        for m, k in enumerate(self.moving):
            if self._cv[m]:
                continue
            o = self.obstacles[k]
            pos, vel = o.position_at(t), o.velocity_at(t)
            for arr in (self._true, self._grown):
                arr[k, C_CENTER : C_CENTER + d] = pos
                arr[k, C_VEL : C_VEL + d] = vel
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

    def clearance(self, position: FloatArray, t: float, radius: float) -> tuple[float, int]:
        """True distance from ``position`` to the nearest existing obstacle minus ``radius``.

        Returns ``(clearance_m, index)``; ``(inf, -1)`` when no obstacle exists.
        """
        self._update(t)
        rows = self.existing(t)
        if rows.size == 0:
            return math.inf, -1
        dist, k = _nearest_surface(
            np.asarray(position, dtype=np.float64), self._true, self.bound_true, rows,
        )
        return dist - radius, int(k)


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
