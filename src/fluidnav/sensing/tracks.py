"""Multi-target tracking of the objects a sonar sees: clusters to tracks, tracks to envelopes.

Each ping, :meth:`ObstacleTracker.update` clusters the returns
(:func:`~fluidnav.sensing.cluster.cluster_returns`), gives each cluster to a track
(:func:`~fluidnav.sensing.measure.associate`: the nearest within a Mahalanobis gate, else one
whose envelope it touches; several clusters may feed one track, as an extended object seen in
pieces does), starts a tentative track for every other cluster of at least ``min_points``
returns, and updates each track's two filters (:mod:`~fluidnav.sensing.kalman`: constant
velocity, and at rest) with the assumed centre of its returns. The log-likelihood ratio of
the two models, accumulated and bounded, says whether the object moves; it must also be
faster than ``moving_speed_mps``. A track whose free-space test
(:meth:`ObstacleTracker._free_space`) has ever had enough of its returns in view to decide,
or a wide one, must also have left free space behind it: a large object at rest seen from a
moving vehicle has a centroid that wanders as more of it comes into view (or as neighbouring
objects join and leave its cluster), and that wander alone made the filters call pillars, a
shoal and a caisson moving at up to 1 m/s, which set the cone layer off in front of them.

A track is confirmed after ``confirm_hits`` pings with returns (within ``confirm_hits + 1``
pings of its first), and deleted after ``delete_misses`` pings (``static_delete_misses`` for
one at rest seen in at least :data:`SETTLED_HITS` pings) in which it was in the fan, not
hidden behind a nearer tracked return, and gave nothing; a tentative one after
``tentative_misses``. A moving track out of view coasts, for ``coast_s``, and while it is
within half the sonar's range for up to :data:`COAST_NEAR` times that.

What the planner gets (:meth:`ObstacleTracker.report`): every confirmed track, a resting one
as its box, a moving one as its sphere moving at the estimated velocity, grown by the
vehicle's radius and safety margin and, for a moving one, by

    margin = min(max_margin_m, margin_sigmas * (sigma_p + sigma_v * margin_time_s))

where ``sigma_p`` and ``sigma_v`` are the square roots of the traces of the position and
velocity blocks of its covariance: the margin covers the estimate's position error and the
error its velocity error makes over ``margin_time_s``, so it is large for a fresh track and
shrinks as the velocity is learnt. The collision cone and the turn-aware check read these
rows, the estimate, as they read the truth from the ideal sensor.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..geometry import FloatArray
from ..obstacles import NCOL, ObstacleSet
from .cluster import cluster_returns
from .config import PerceptionConfig
from .envelope import box_of, principal_yaw, report_rows
from .kalman import cap_velocity, predict_cv, update_many
from .measure import (
    MAX_DEPTH_M,
    associate,
    box_gaps,
    centres,
    expected_tracks,
    free_space,
    grow_envelopes,
    measure_tracks,
    unsupported,
)

__all__ = ["PerceptionConfig", "View", "ObstacleTracker"]


class View(NamedTuple):
    """Where the fan looked from, at one ping.

    Attributes
    ----------
    origin : (D,) m, the sonar
    rotation : (D, D), body to world
    half_h, half_v : float, rad, half the fan's width and height
    r_max : float, m
    az_step, el_step : float, rad, the beams' spacing
    n_az, n_el : int, beams across and rows
    var_floor : float, m^2, least variance of a measured centre
    kappa : float, variance of a centre per metre of the object's size, squared
    """

    origin: FloatArray
    rotation: FloatArray
    half_h: float
    half_v: float
    r_max: float
    az_step: float
    el_step: float
    n_az: int
    n_el: int
    var_floor: float = 0.01
    kappa: float = 0.1


LOGODDS_MAX = 8.0
"""Bound of the accumulated log-likelihood ratio (moving over at rest): the evidence of a
model switch is at most this much behind."""

WIDE = 0.25
"""An object whose half-width is this fraction of its range (14 deg) or more is wide."""

LOGODDS_STEP = 1.0
"""Largest change of the log-likelihood ratio by one position measurement."""

LOGODDS_PRIOR = -2.0
"""Where a new track starts: most of what a sonar sees is at rest."""

SETTLED_HITS = 10
"""A track seen in fewer pings than this is not settled: at rest, it is dropped after
``delete_misses`` (clutter that chance confirmed does not last), not
``static_delete_misses``; moving, it coasts out of view for a second, not ``coast_s``."""

COAST_NEAR = 3.0
"""A settled moving track within half the sonar's range coasts out of view this many times
``coast_s`` (a vessel abeam of a forward-looking sonar is unseen while it matters most)."""

MOVING_SIGMAS = 2.0
"""A track starts to move only when its horizontal speed is this many standard deviations of
its estimate (a fresh track's velocity is mostly noise)."""

RHO_KEEP = 0.9
"""A moving track's sphere shrinks by at most this factor a ping: it contains the latest
returns about the estimate, and follows a good estimate down from a poor one."""

SUPPORT_GAP_M = 0.5
"""A return outside a resting track's box is given to it only with :data:`SUPPORT_RETURNS`
others of the ping within this plus 1.5 beam spacings of it, m
(:func:`~fluidnav.sensing.measure.unsupported`)."""

SUPPORT_RETURNS = 2
"""See :data:`SUPPORT_GAP_M` (count)."""

MODEL_POINTS = 64
"""Returns of a track kept for the free-space test of its motion."""

FREE_SPACE_MOVING = 3.0
"""What one window's free-space test adds to a track's log-likelihood ratio when it finds
the space the track's returns were in free now."""

FREE_SPACE_LEAST = 4
"""Least number of changed points (vacated plus appeared) of a window's free-space test that
says a track moves (and 15 % of the points checked): a pillar's edge returns, their beams
passing by it, give a few by chance (one window in a hundred, on the built-ins and the
encounters that collided under the sonar, against one in fifty with three points
of the vacated test alone; a mover not yet classified, one in nine against one in eighteen)."""

FREE_SPACE_RESTING = 1.0
"""What it takes from it when it finds the surface still there (weaker: an object moving
along its own length, seen from the side, leaves little free space behind)."""


class ObstacleTracker:
    """Tracks of the objects a sonar sees (see the module's docstring).

    Parameters
    ----------
    config : PerceptionConfig
    dims : int
        2 or 3.

    Attributes
    ----------
    alive, confirmed, moving : (capacity,) bool
    tid : (capacity,) int, a track's number (never reused in an episode)
    X, P : constant-velocity state ``[p, v]`` and covariance of each track
    XS, PS : the model at rest: position and covariance
    logodds : (capacity,) log-likelihood ratio of the two models, bounded
    yaw, lo, hi : the box of each track (frame turned by ``yaw``; corners ``lo``, ``hi``)
    rho : the radius about ``X[:, :D]`` of every return of a moving track
    vacated : (capacity,) bool, the last free-space test found the track's space free
    testable : (capacity,) bool, a free-space test has had enough returns in view to decide
    """

    def __init__(self, config: PerceptionConfig, dims: int, *, capacity: int = 32) -> None:
        self.config = config
        self.dims = dims
        self._alloc(capacity)
        self.t = 0.0
        self.next_id = 0
        self._views: dict[float, tuple[View, FloatArray]] = {}

    def _alloc(self, cap: int) -> None:
        d = self.dims
        self.alive = np.zeros(cap, dtype=bool)
        self.confirmed = np.zeros(cap, dtype=bool)
        self.moving = np.zeros(cap, dtype=bool)
        self.tid = np.full(cap, -1, dtype=np.int64)
        self.hits = np.zeros(cap, dtype=np.int64)
        self.age = np.zeros(cap, dtype=np.int64)
        self.misses = np.zeros(cap, dtype=np.int64)
        self.last_hit = np.zeros(cap)
        self.X = np.zeros((cap, 2 * d))
        self.P = np.tile(np.eye(2 * d), (cap, 1, 1))
        self.XS = np.zeros((cap, d))
        self.PS = np.tile(np.eye(d), (cap, 1, 1))
        self.logodds = np.zeros(cap)
        self.nis = np.ones(cap)
        self.wide = np.zeros(cap, dtype=bool)
        self.vacated = np.zeros(cap, dtype=bool)
        self.testable = np.zeros(cap, dtype=bool)
        self.yaw = np.zeros(cap)
        self.lo = np.zeros((cap, d))
        self.hi = np.zeros((cap, d))
        self.rho = np.zeros(cap)
        self.depth = np.zeros(cap)
        self.model = np.zeros((cap, MODEL_POINTS, d))
        self.model_n = np.zeros(cap, dtype=np.int64)
        self.model_t = np.zeros(cap)

    def _grow_capacity(self) -> None:
        old = {name: getattr(self, name) for name in (
            "alive", "confirmed", "moving", "tid", "hits", "age", "misses", "last_hit", "X", "P",
            "XS", "PS", "logodds", "nis", "wide", "vacated",
            "testable", "yaw", "lo", "hi", "rho", "depth",
            "model", "model_n", "model_t")}
        n = len(self.alive)
        self._alloc(2 * n)
        for name, arr in old.items():
            getattr(self, name)[:n] = arr

    @property
    def capacity(self) -> int:
        """Slots allocated."""
        return int(self.alive.shape[0])

    def reset(self) -> None:
        """No tracks."""
        self._alloc(self.capacity)
        self.t = 0.0
        self.next_id = 0
        self._views.clear()

    def predict(self, t: float) -> None:
        """Every track's filters moved forward to ``t``."""
        dt = t - self.t
        if dt > 0.0:
            cfg = self.config
            ks = np.flatnonzero(self.alive)
            _predict_many(self.X, self.P, self.PS, ks, dt, cfg.process_noise,
                          cfg.static_drift, self.dims)
        self.t = max(self.t, t)

    def _new_track(self, t: float) -> int:
        free = np.flatnonzero(~self.alive)
        if not free.size:
            self._grow_capacity()
            free = np.flatnonzero(~self.alive)
        k = int(free[0])
        self.alive[k], self.confirmed[k], self.moving[k] = True, False, False
        self.tid[k] = self.next_id
        self.next_id += 1
        self.hits[k], self.misses[k], self.last_hit[k], self.age[k] = 0, 0, t, 0
        self.logodds[k] = LOGODDS_PRIOR
        self.nis[k] = 1.0
        self.wide[k] = False
        self.vacated[k] = False
        self.testable[k] = False
        self.model_n[k] = 0
        return k

    def _speed_var(self) -> FloatArray:
        """The prior variance of each velocity component."""
        cfg = self.config
        v = np.full(self.dims, cfg.initial_speed_sigma_mps**2)
        if self.dims == 3:
            v[2] = cfg.vertical_speed_sigma_mps**2
        return v

    def _start(self, k: int, pts: FloatArray, z: FloatArray, var: FloatArray,
               cut: bool) -> None:
        """Initialise track ``k`` from its first returns ``pts``."""
        d = self.dims
        spread = float(np.max(np.linalg.norm(pts - pts.mean(axis=0), axis=1)))
        pvar = var + (spread**2 if cut else 0.0)
        self.X[k] = 0.0
        self.X[k, :d] = z
        self.P[k] = np.diag(np.concatenate([pvar, self._speed_var()]))
        self.XS[k] = z
        self.PS[k] = np.diag(pvar)
        self.yaw[k] = principal_yaw(pts)
        self.lo[k], self.hi[k] = box_of(pts, float(self.yaw[k]))
        self.rho[k] = 0.0
        self.depth[k] = 0.0

    def update(self, t: float, points: FloatArray, ranges: FloatArray, ia: np.ndarray,
               ie: np.ndarray, var_point: FloatArray, view: View) -> np.ndarray:
        """One ping's returns (world frame) into the tracks.

        Parameters
        ----------
        t : float, s
        points : (n, D) m, the returns in the world frame
        ranges : (n,) m, their ranges
        ia, ie : (n,) int, their beams across and rows
        var_point : (n,) m^2, the variance of each return's position (per component)
        view : View

        Returns
        -------
        (n,) int, the track slot each return went to (-1: none)
        """
        cfg = self.config
        d = self.dims
        self.predict(t)
        n = points.shape[0]
        slot = np.full(n, -1, dtype=np.int64)
        new: list[int] = []
        beam_min = np.full(view.n_az * view.n_el, math.inf)
        if n:
            labels, n_c, beam_min = cluster_returns(
                points, view.origin, ia, ie, view.n_az, view.n_el, view.az_step,
                view.el_step, cfg.link_gap_m)
            slot = self._associate(t, points, labels, n_c, var_point, view, new)
        beam_all = beam_min  # every return: what the free-space test sees (a return it did
        # not give to a track, in front of where a track was, is no sign that it moved)
        cap = self.capacity
        if n:  # what hides what: the nearest return of a track in each beam (not clutter)
            beam_min = np.full(view.n_az * view.n_el, math.inf)
            taken = slot >= 0
            np.minimum.at(beam_min, (ie * view.n_az + ia)[taken], ranges[taken])
        cnt, z, var, cut, spread, half, tall, zr = measure_tracks(
            points, ranges, ia, ie, slot, cap, view.origin, view.n_az, view.n_el,
            view.r_max, var_point, view.kappa, view.var_floor)
        order = np.argsort(slot, kind="stable")
        bounds = np.searchsorted(slot[order], np.arange(cap + 1))
        for k in new:
            self._start(k, points[order[bounds[k]:bounds[k + 1]]], z[k], var[k],
                        bool(cut[k]))
        is_new = np.zeros(cap, dtype=bool)
        is_new[new] = True
        seen = self.alive & (cnt > 0)
        self.age[self.alive] += 1
        size = half.copy()  # an object is taken to be as deep as it is wide or tall
        if d == 3:
            tall_seen = var[:, d - 1] < 1e3
            size = np.where(tall_seen, np.minimum(half, 0.5 * (zr[:, 1] - zr[:, 0])), half)
        self.depth[seen] = np.maximum(self.depth[seen], np.minimum(size[seen], MAX_DEPTH_M))
        self.hits[seen] += 1
        self.misses[seen] = 0
        self.last_hit[seen] = t
        # a moving object the view cuts is measured, loosely (its centroid is off by up to the
        # returns' spread), when its estimate has left its returns' spread: not measured, it
        # would run on a stale velocity while its returns keep it alive, and its sphere grow to
        # hold them far from it; nearer, the centroid's drift as it leaves the fan would bias it
        stale = np.linalg.norm(z - self.X[:, :d], axis=1) > spread
        loose = seen & ~is_new & (cut != 0) & self.moving & stale
        var_u = var.copy()
        var_u[loose] += (spread[loose] ** 2)[:, None]
        upd = np.flatnonzero(seen & ~is_new & ((cut == 0) | loose))
        update_many(self.X, self.P, self.XS, self.PS, self.logodds, self.nis, upd, z, var_u,
                    cut == 0, d, LOGODDS_MAX, LOGODDS_STEP)
        caps = self._speed_var()
        for kk in np.flatnonzero(seen):
            k = int(kk)
            cap_velocity(self.P[k], d, caps)
            self.wide[k] = half[k] >= WIDE * np.linalg.norm(z[k] - view.origin)
            self._free_space(t, k, points[order[bounds[k]:bounds[k + 1]]], view,
                             beam_all, bool(self.wide[k]))
        self._keep_view(t, view, beam_all)
        self._classify()
        touched = np.zeros(cap, dtype=bool)
        shadow = np.where(self.moving, 0.0, cfg.shadow_m)
        fresh = seen & self.moving
        prev_rho = self.rho[fresh].copy()
        self.rho[fresh] = 0.0
        grow_envelopes(points, slot, self.alive, self.moving, self.X, self.yaw, self.lo,
                       self.hi, self.rho, view.origin, shadow, z, 0.5, touched)
        self.rho[fresh] = np.maximum(self.rho[fresh], RHO_KEEP * prev_rho)
        if d == 3 and cfg.cut_extension_m > 0:
            ext = np.flatnonzero(seen & tall)
            self.lo[ext, 2] = np.minimum(self.lo[ext, 2], zr[ext, 0] - cfg.cut_extension_m)
            self.hi[ext, 2] = np.maximum(self.hi[ext, 2], zr[ext, 1] + cfg.cut_extension_m)
        self.confirmed |= self.alive & (self.hits >= cfg.confirm_hits)
        expected = expected_tracks(self.alive, self.moving, self.X, self.yaw, self.lo, self.hi,
                             self.rho, view.origin, view.rotation, view.half_h, view.half_v,
                             view.r_max, view.az_step, view.el_step, view.n_az, view.n_el,
                             beam_min)
        self.misses[self.alive & ~touched & expected] += 1
        self._prune(t, view.origin, view.r_max)
        return slot

    def _associate(self, t: float, points: FloatArray, labels: np.ndarray, n_c: int,
                   var_point: FloatArray, view: View, new: list[int]) -> np.ndarray:
        """The track slot of each return (-1: none); new tentative tracks go into ``new``.

        Clusters of fewer than ``min_points`` returns are dropped (clutter). A confirmed
        track at rest takes only the returns within ``gate_m`` of its box (the rest of a
        cluster that touches it starts a track of its own), and of those outside its box only
        the ones other returns of the ping support (:data:`SUPPORT_GAP_M`).
        """
        cfg = self.config
        count, cen, rad, _ = centres(points, labels, n_c, view.origin)
        vbar = np.bincount(labels, var_point, n_c) / count
        var_c = vbar / count + (view.kappa * rad) ** 2 + view.var_floor
        assign = associate(cen, rad, var_c, count, 2 * cfg.min_points, self.alive,
                           self.confirmed, self.moving, self.X,
                           self.P, self.XS,
                           self.PS, self.yaw, self.lo, self.hi, self.rho, cfg.gate_sigmas**2,
                           cfg.gate_m)
        small = count < cfg.min_points
        assign[small] = -1
        slot = assign[labels]
        resting = self.alive & self.confirmed & ~self.moving
        gaps = box_gaps(points, slot, resting, self.yaw, self.lo, self.hi)
        far = gaps > cfg.gate_m
        slot[far] = -1
        outside = (slot >= 0) & (gaps > 0.0)
        if outside.any():
            slot[unsupported(points, slot, outside, view.origin, view.az_step,
                             SUPPORT_GAP_M, SUPPORT_RETURNS)] = -1
        left = np.bincount(labels[far], minlength=n_c)
        for c in np.flatnonzero(~small & ((assign < 0) | (left >= cfg.min_points))):
            k = self._new_track(t)
            new.append(k)
            mine = labels == c
            slot[mine if assign[c] < 0 else (mine & far)] = k
        return slot

    def _free_space(self, t: float, k: int, pts: FloatArray, view: View,
                    beam_min: FloatArray, wide: bool) -> None:
        """Once a window: track ``k``'s motion tested both ways against the last window (see
        :func:`~fluidnav.sensing.measure.free_space`), and these returns kept for the next.

        Vacated: the beams of this ping towards the track's returns of the last window find
        that space free now. Appeared: the beams of the last window's ping towards this
        ping's returns had found that space free then. An object at rest does neither; one
        moving along its own length, seen from the side, leaves little free space behind it
        but fills as much in front, and one coming at the sonar leaves none behind it but
        fills what was free. Only a ``wide`` object (in view, half as wide as it is far) gets
        evidence of rest: its centroid wanders as the vehicle passes."""
        cfg = self.config
        due = self.model_n[k] == 0 or t - self.model_t[k] >= cfg.motion_window_s - 1e-9
        if not due:
            return
        sub = pts[np.linspace(0, len(pts) - 1, min(len(pts), MODEL_POINTS)).astype(np.int64)]
        if self.model_n[k]:
            checked, conf, vac = free_space(
                self.model[k, : self.model_n[k]], view.origin, view.rotation, view.half_h,
                view.half_v, view.r_max, view.az_step, view.el_step, view.n_az, view.n_el,
                beam_min)
            if checked < 8:
                checked = conf = vac = 0
            then = self._views.get(float(self.model_t[k]))
            if then is not None:  # the same test of this ping's returns against that ping
                old, old_beams = then
                c2, f2, v2 = free_space(
                    sub, old.origin, old.rotation, old.half_h, old.half_v, old.r_max,
                    old.az_step, old.el_step, old.n_az, old.n_el, old_beams)
                if c2 >= 8:  # the two ways pooled: a mover shows one at each end
                    checked, conf, vac = checked + c2, conf + f2, vac + v2
            moved = checked >= 8 and vac >= max(FREE_SPACE_LEAST, 0.15 * checked)
            self.vacated[k] = moved
            self.testable[k] |= checked >= 8
            if moved:
                self.logodds[k] = min(LOGODDS_MAX, self.logodds[k] + FREE_SPACE_MOVING)
            elif wide and checked >= 8 and vac <= 0.05 * checked and conf >= 0.5 * checked:
                self.logodds[k] = max(-LOGODDS_MAX, self.logodds[k] - FREE_SPACE_RESTING)
        self.model[k, : len(sub)] = sub
        self.model_n[k] = len(sub)
        self.model_t[k] = t

    def _keep_view(self, t: float, view: View, beams: FloatArray) -> None:
        """This ping's view and the nearest return of each beam, while a track's free-space
        test of the next window needs them."""
        self._views[float(t)] = (view, beams)
        need = set(self.model_t[self.alive & (self.model_n > 0)].tolist())
        for key in [key for key in self._views if key not in need]:
            del self._views[key]

    def _classify(self) -> None:
        """Moving or at rest, with hysteresis; a track that starts to move gets a new sphere."""
        cfg = self.config
        d = self.dims
        speed = np.linalg.norm(self.X[:, d:], axis=1)
        sig = np.sqrt(self.P[:, d, d] + self.P[:, d + 1, d + 1])  # horizontal velocity
        start = self.alive & ~self.moving & (self.logodds > 1.0) & (
            speed >= np.maximum(cfg.moving_speed_mps, MOVING_SIGMAS * sig)) & (
            ~(self.wide | self.testable) | self.vacated)
        stop = self.alive & self.moving & ((self.logodds < -1.0) | (
            speed < 0.5 * cfg.moving_speed_mps))
        self.moving[start] = True
        self.rho[start] = 0.0
        self.moving[stop] = False
        for k in np.flatnonzero(stop):  # a fresh box about where it is now
            c, sn = math.cos(self.yaw[k]), math.sin(self.yaw[k])
            x, y = self.X[k, 0], self.X[k, 1]
            mid = np.array([c * x + sn * y, -sn * x + c * y, *self.X[k, 2:d]])
            r = self.rho[k] + self.depth[k]
            self.lo[k], self.hi[k] = mid - r, mid + r
        fast = speed > cfg.max_speed_mps
        self.X[fast, d:] *= (cfg.max_speed_mps / speed[fast])[:, None]

    def _prune(self, t: float, origin: FloatArray, r_max: float) -> None:
        cfg = self.config
        a, c, m = self.alive, self.confirmed, self.moving
        far = np.linalg.norm(self.XS - origin, axis=1) > 2.0 * r_max + 50.0
        # a settled moving track out of view (a vessel passing abeam of a forward-looking
        # sonar) coasts coast_s, and on while it is within half the range, up to 3 coast_s:
        # its misses count only where the fan covers it, and dropped near it would come back
        # from where the sonar cannot see it
        near = np.linalg.norm(self.X[:, : self.dims] - origin, axis=1) <= 0.5 * r_max
        coast = np.where(self.hits >= SETTLED_HITS,
                         np.where(near, COAST_NEAR * cfg.coast_s, cfg.coast_s), 1.0)
        dead = a & (
            (~c & ((self.misses >= cfg.tentative_misses) | (t - self.last_hit > 1.0)
                   | (self.age > cfg.confirm_hits + 1)))
            | (c & m & ((self.misses >= cfg.delete_misses) | (t - self.last_hit > coast)))
            | (c & ~m & (self.misses >= np.where(self.hits >= SETTLED_HITS,
                                                  cfg.static_delete_misses, cfg.delete_misses)))
            | far
        )
        self.alive[dead] = False
        self.confirmed[dead] = False

    def fitted(self, ks: np.ndarray) -> tuple[FloatArray, FloatArray]:
        """The envelopes fitted to tracks ``ks``, before any growth: half-widths (K, D) about
        their centres (a resting track's box along its axes, a moving one's sphere: its
        radius in every column) and yaws (K,) (0 for a moving one)."""
        moving = self.moving[ks]
        radius = np.maximum.reduce([self.rho[ks], 5.0 * self.depth[ks] / 3.0,
                                    np.full(len(ks), 0.25)])
        half = np.where(moving[:, None], radius[:, None], 0.5 * (self.hi[ks] - self.lo[ks]))
        return half, np.where(moving, 0.0, self.yaw[ks])

    def margins(self, ks: np.ndarray) -> FloatArray:
        """The planning margin of tracks ``ks`` (0 for one at rest), m."""
        rows = np.empty((len(ks), NCOL))
        margin = np.empty(len(ks))
        cfg = self.config
        report_rows(np.asarray(ks, dtype=np.int64), self.moving, self.X, self.P, self.yaw,
                     self.lo, self.hi, self.rho, self.depth, 0.0, 0.0, cfg.margin_sigmas,
                     cfg.margin_time_s, cfg.max_margin_m, self.dims, rows, margin)
        return margin

    def report(self, t: float, position: FloatArray, range_m: float,
               grow: float) -> tuple[ObstacleSet, np.ndarray]:
        """The planning envelopes of the confirmed tracks within ``range_m`` of ``position``
        at ``t`` (moving ones moved on from the last ping), and their slots."""
        cfg = self.config
        d = self.dims
        ks = np.flatnonzero(self.alive & self.confirmed)
        rows = np.empty((len(ks), NCOL))
        margin = np.empty(len(ks))
        report_rows(ks, self.moving, self.X, self.P, self.yaw, self.lo, self.hi, self.rho,
                     self.depth, t - self.t, grow, cfg.margin_sigmas, cfg.margin_time_s,
                     cfg.max_margin_m, d, rows, margin)
        if len(ks):
            reach = np.sqrt(3.0) * np.max(rows[:, 3 : 3 + d], axis=1)
            near = np.linalg.norm(rows[:, :d] - position, axis=1) - reach <= range_m
            ks, rows = ks[near], rows[near]
        ids = tuple(f"track-{int(self.tid[k])}" for k in ks)
        return ObstacleSet(np.ascontiguousarray(rows), d, ids), ks


@njit(cache=True, nogil=True)
def _predict_many(X: FloatArray, P: FloatArray, PS: FloatArray, ks: np.ndarray, dt: float,
                  q: float, q_s: float, d: int) -> None:  # pragma: no cover - compiled
    for m in range(ks.shape[0]):
        k = ks[m]
        predict_cv(X[k], P[k], dt, q, d)
        for i in range(d):
            PS[k, i, i] += q_s * dt
