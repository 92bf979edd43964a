"""The sonar sensor (``sensor.model: sonar``): ping, perceive, report what is tracked.

At its update rate the forward-looking sonar pings (:class:`~fluidnav.sensing.sonar.Fan`);
returns inside a charted obstacle's planning envelope are explained by the chart and dropped;
the rest go to the tracker (:class:`~fluidnav.sensing.tracks.ObstacleTracker`): clustered,
associated, filtered. Every planning cycle the planner gets the confirmed tracks as planning
envelopes (moving ones moved on to the cycle's time), and the charted obstacles as they are.

The truth of each return (which obstacle it came from) is used for the record only
(:mod:`~fluidnav.sensing.record`): which obstacle a track stands for, to draw it and to
measure its estimation error.

Examples
--------
>>> from fluidnav.obstacles import sphere
>>> from fluidnav.sim.world import World
>>> from fluidnav.vehicles import Navigation
>>> world = World([sphere((30.0, 0.0, 10.0), 3.0, velocity=(0.0, -0.5, 0.0))], 3, 1.5)
>>> sonar = SonarSensor(SonarConfig(), dims=3, grow_m=1.5)
>>> rng = np.random.default_rng(0)
>>> for j in range(5):
...     nav = Navigation(np.array([1.5 * j * 0.1, 0.0, 10.0]), np.array([1.5, 0.0, 0.0]),
...                      0.0, 0.0, 0.0, 0.0, 1.5)
...     seen = sonar.sense(world, nav, 0.1 * j, rng)
>>> seen.obstacles.ids, seen.index.tolist()
(('track-0',), [0])
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..obstacles import ObstacleSet
from .base import SENSORS, Sensed, SensorParams, WorldView
from .record import RecordBuilder, SensingRecord
from .sonar import Fan, Ping, SonarConfig
from .tracks import ObstacleTracker

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicles.base import Navigation

__all__ = ["SonarSensor"]


@SENSORS.register("sonar")
class SonarSensor:
    """A forward-looking sonar and the perception behind it: clustering, envelope fitting,
    multi-target tracking."""

    name: ClassVar[str] = "sonar"
    Params: ClassVar[type[SensorParams]] = SonarConfig

    def __init__(self, params: SensorParams, *, dims: int, grow_m: float = 0.0) -> None:
        if not isinstance(params, SonarConfig):
            params = SonarConfig(range_m=params.range_m)
        self.params: SonarConfig = params
        self.dims = dims
        self.grow_m = float(grow_m)
        self.fan = Fan(params, dims)
        self.tracker = ObstacleTracker(params.perception, dims)
        self.reset()

    def reset(self) -> None:
        """No tracks, nothing recorded; the next cycle pings."""
        self.tracker.reset()
        self.truth = np.full(self.tracker.capacity, -1, dtype=np.int64)
        self.next_ping = -np.inf
        self.builder = RecordBuilder(self.dims)
        self.last_ping: Ping | None = None

    def sense(self, world: WorldView, nav: Navigation, t: float,
              rng: np.random.Generator) -> Sensed:
        """Ping when one is due, then report the confirmed tracks and the charted obstacles."""
        if t >= self.next_ping - 1e-9:
            self._ping(world, nav, t, rng)
            period = self.params.period_s
            self.next_ping = self.next_ping + period if t < self.next_ping + period else (
                t + period)
        oset, ks = self.tracker.report(t, nav.position, self.params.range_m, self.grow_m)
        index = self.truth[ks]
        known = world.known
        if known.size:
            charted = world.planning_set(known, t)
            oset = ObstacleSet(np.concatenate([oset.data, charted.data]), self.dims,
                               oset.ids + charted.ids)
            index = np.concatenate([index, known])
        return Sensed(oset, index)

    def _ping(self, world: WorldView, nav: Navigation, t: float,
              rng: np.random.Generator) -> None:
        ping = self.fan.ping(world, nav, t, rng)
        keep = np.ones(len(ping.ranges), dtype=bool)
        if world.known.size and len(keep):
            charted = world.planning_set(world.known, t)
            keep = np.all(charted.gamma(ping.world) > 1.0, axis=1)
        pts = ping.world[keep]
        slot = self.tracker.update(t, pts, ping.ranges[keep], ping.ia[keep], ping.ie[keep],
                                   ping.var[keep], self.fan.view(nav))
        self.last_ping = ping
        self._truth(slot, ping.obstacle[keep])
        self._record(world, t, ping, keep)

    def _truth(self, slot: np.ndarray, label: np.ndarray) -> None:
        """Each track with returns now stands for the obstacle most of them came from."""
        cap = self.tracker.capacity
        if self.truth.shape[0] < cap:
            self.truth = np.concatenate([self.truth, np.full(cap - self.truth.shape[0], -1)])
        self.truth[~self.tracker.alive] = -1
        has = slot >= 0
        if not has.any():
            return
        s, lab = slot[has], label[has] + 1
        width = int(lab.max()) + 1
        votes = np.bincount(s * width + lab, minlength=cap * width).reshape(cap, width)
        seen = votes.sum(axis=1) > 0
        self.truth[seen] = np.argmax(votes[seen], axis=1) - 1

    def _record(self, world: WorldView, t: float, ping: Ping, keep: np.ndarray) -> None:
        tr = self.tracker
        d = self.dims
        ks = np.flatnonzero(tr.alive & tr.confirmed)
        if ks.size:
            moving = tr.moving[ks]
            pos = np.where(moving[:, None], tr.X[ks, :d], 0.0)
            for m in np.flatnonzero(~moving):
                k = ks[m]
                c, s = np.cos(tr.yaw[k]), np.sin(tr.yaw[k])
                mid = 0.5 * (tr.lo[k] + tr.hi[k])
                pos[m, :2] = (c * mid[0] - s * mid[1], s * mid[0] + c * mid[1])
                pos[m, 2:] = mid[2:]
            vel = np.where(moving[:, None], tr.X[ks, d:], 0.0)
            sp = np.sqrt(np.trace(tr.P[ks, :d, :d], axis1=1, axis2=2))
            sv = np.sqrt(np.trace(tr.P[ks, d:, d:], axis1=1, axis2=2))
            truth = self.truth[ks]
            tp = np.full((ks.size, d), np.nan)
            tv = np.full((ks.size, d), np.nan)
            real = truth >= 0
            if real.any():
                true = world.true_set(truth[real], t)
                tp[real], tv[real] = true.centers, true.velocities
            half, yaw = tr.fitted(ks)
            self.builder.add_tracks(t, tr.tid[ks].copy(), moving, pos, vel, sp, sv,
                                    tr.margins(ks), truth, tp, tv, half, yaw,
                                    tr.last_hit[ks] == t)
        if self.builder.wants_returns(t):
            self.builder.add_returns(t, ping.world[keep], ping.obstacle[keep])

    def record(self) -> SensingRecord:
        """The tracks and returns recorded so far."""
        return self.builder.build()
