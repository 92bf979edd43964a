"""The perception behind the sonar: filter consistency, confirmation and deletion, clutter,
envelopes that contain what was seen, margins that shrink as the velocity is learnt."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import chi2

from fluidnav.obstacles import ObstacleSet, sphere
from fluidnav.sensing import PerceptionConfig, SonarConfig
from fluidnav.sensing.kalman import cv_predict, cv_update
from fluidnav.sensing.perception import SonarSensor
from fluidnav.sensing.sonar import Fan
from fluidnav.sensing.tracks import ObstacleTracker
from fluidnav.sim.config import Scenario
from fluidnav.sim.episode import run_episode
from fluidnav.sim.world import World
from fluidnav.vehicles import Navigation
from fluidnav.viz.shapes import evade_intervals


def _nav(x: float, y: float = 0.0, z: float = 20.0, psi: float = 0.0) -> Navigation:
    return Navigation(np.array([x, y, z]), 1.5 * np.array([math.cos(psi), math.sin(psi), 0.0]),
                      psi, 0.0, 0.0, 0.0, 1.5)


def test_kalman_filter_matches_the_textbook_update() -> None:
    x, P = np.array([0.0, 0.0, 1.0, 2.0]), np.diag([1.0, 1.0, 4.0, 4.0])
    x1, P1 = cv_predict(x, P, 0.5, 0.1)
    F = np.block([[np.eye(2), 0.5 * np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
    Q = 0.1 * np.block([[0.5**3 / 3 * np.eye(2), 0.5**2 / 2 * np.eye(2)],
                        [0.5**2 / 2 * np.eye(2), 0.5 * np.eye(2)]])
    np.testing.assert_allclose(x1, F @ x)
    np.testing.assert_allclose(P1, F @ P @ F.T + Q)
    z, R = np.array([0.7, 0.9]), 0.2 * np.eye(2)
    x2, P2, nis = cv_update(x1, P1, z, R)
    H = np.hstack([np.eye(2), np.zeros((2, 2))])
    S = H @ P1 @ H.T + R
    K = P1 @ H.T @ np.linalg.inv(S)
    np.testing.assert_allclose(x2, x1 + K @ (z - H @ x1))
    np.testing.assert_allclose(P2, (np.eye(4) - K @ H) @ P1, atol=1e-12)
    y = z - H @ x1
    assert nis == pytest.approx(float(y @ np.linalg.solve(S, y)))


def _crossing_run(seed: int, cfg: PerceptionConfig, sigma: float, steps: int,
                  dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Two point-like targets crossing the fan (each a tight cluster of returns, noise sigma)
    whose motion follows the filter's own model; the NEES of position and velocity of each
    target's track at every ping."""
    rng = np.random.default_rng(seed)
    d, q, n = 3, cfg.process_noise, 4
    fan = Fan(SonarConfig(), d)
    view = fan.view(_nav(0.0))._replace(kappa=0.0, var_floor=0.0)
    F = np.block([[np.eye(d), dt * np.eye(d)], [np.zeros((d, d)), np.eye(d)]])
    Q = q * np.block([[dt**3 / 3 * np.eye(d), dt**2 / 2 * np.eye(d)],
                      [dt**2 / 2 * np.eye(d), dt * np.eye(d)]])
    sv = np.array([0.2, 0.3, 0.15])  # well inside the prior; they keep 12 m apart in range
    truth = [np.concatenate([[30.0, -12.0, 20.0], rng.normal(0.0, 1.0, 3) * sv]),
             np.concatenate([[42.0, 12.0, 18.0], rng.normal(0.0, 1.0, 3) * sv])]
    truth[0][3:5] += (0.0, 0.8)  # across the fan, one each way: they cross at different ranges
    truth[1][3:5] += (0.0, -0.8)
    tracker = ObstacleTracker(cfg, d)
    out_p, out_v = np.full((steps, 2), np.nan), np.full((steps, 2), np.nan)
    chol = np.linalg.cholesky(Q + 1e-15 * np.eye(2 * d))
    owner: dict[int, int] = {}
    for j in range(steps):
        t = j * dt
        pts = []
        for x in truth:
            pts.append(x[:d] + rng.normal(0.0, sigma, (n, d)))
        points = np.vstack(pts)
        b = points - view.origin
        az = np.arctan2(b[:, 1], b[:, 0])
        el = np.arctan2(-b[:, 2], np.hypot(b[:, 0], b[:, 1]))
        ia = np.clip(np.rint((az + view.half_h) / view.az_step), 0, view.n_az - 1)
        ie = np.clip(np.rint((el + view.half_v) / view.el_step), 0, view.n_el - 1)
        slot = tracker.update(t, points, np.linalg.norm(b, axis=1), ia.astype(np.int64),
                              ie.astype(np.int64),
                              np.full(len(points), sigma**2), view)
        for i in range(2):
            ks = np.unique(slot[i * n:(i + 1) * n])
            if ks.size != 1 or ks[0] < 0:
                continue
            k = int(ks[0])
            if owner.setdefault(k, i) != i:
                continue
            e = tracker.X[k] - truth[i]
            P = tracker.P[k]
            out_p[j, i] = e[:d] @ np.linalg.solve(P[:d, :d], e[:d])
            out_v[j, i] = e[d:] @ np.linalg.solve(P[d:, d:], e[d:])
        truth = [F @ x + chol @ rng.standard_normal(2 * d) for x in truth]
    return out_p, out_v


def test_filter_errors_are_consistent_with_its_covariance() -> None:
    """NEES of position and velocity, averaged over 60 seeded runs of two crossing targets,
    within the 99 % chi-square bounds at (nearly) every ping (Bar-Shalom's test)."""
    cfg = PerceptionConfig(initial_speed_sigma_mps=2.0)
    runs, steps = 60, 80
    pos, vel = [], []
    for seed in range(runs):
        p, v = _crossing_run(seed, cfg, 0.3, steps, 0.1)
        pos.append(p)
        vel.append(v)
    for nees in (np.stack(pos), np.stack(vel)):  # (runs, steps, 2 targets)
        flat = nees.transpose(1, 0, 2).reshape(steps, -1)[10:]  # after a second
        tracked = np.isfinite(flat)
        assert tracked.mean() > 0.95  # a target keeps its track (a few leave the fan)
        m = tracked.sum(axis=1)
        lo, hi = chi2.ppf(0.005, 3 * m) / m, chi2.ppf(0.995, 3 * m) / m
        mean = np.nanmean(flat, axis=1)
        inside = (mean >= lo) & (mean <= hi)
        assert inside.mean() >= 0.9, (lo, hi, mean.round(2))
        total = np.nansum(flat) / tracked.sum()
        n = int(tracked.sum())
        assert chi2.ppf(0.005, 3 * n) / n <= total <= chi2.ppf(0.995, 3 * n) / n * 1.05


class _Scene:
    """A WorldView whose obstacles the test changes at will."""

    def __init__(self, obstacles: list, grow_m: float = 1.5) -> None:
        self.dims = 3
        self.grow_m = grow_m
        self.obstacles = list(obstacles)
        self.known = np.zeros(0, dtype=np.int64)
        self.ids = tuple(f"o{k}" for k in range(len(obstacles)))

    def within(self, position: np.ndarray, t: float, range_m: float) -> np.ndarray:
        return np.array([k for k, o in enumerate(self.obstacles) if o is not None
                         and o.exists_at(t)], dtype=np.int64)

    def _set(self, index: np.ndarray, t: float, grow: float) -> ObstacleSet:
        gone = sphere((1e6, 0.0, 0.0), 1.0)  # what the record asks of a removed one
        obs = [(self.obstacles[k] or gone).grown(grow) for k in index]
        return ObstacleSet.from_obstacles(obs, t, dim=3)

    def planning_set(self, index: np.ndarray, t: float) -> ObstacleSet:
        return self._set(index, t, self.grow_m)

    def true_set(self, index: np.ndarray, t: float) -> ObstacleSet:
        return self._set(index, t, 0.0)


def test_confirmed_after_m_hits_and_dropped_after_n_misses() -> None:
    """Reported from its confirm_hits-th ping; gone after delete_misses pings of nothing
    where it was when seen only briefly, after static_delete_misses once settled."""
    from fluidnav.sensing.tracks import SETTLED_HITS

    cfg = PerceptionConfig()
    for pings, misses in ((cfg.confirm_hits + 1, cfg.delete_misses),
                          (SETTLED_HITS + 2, cfg.static_delete_misses)):
        scene = _Scene([sphere((30.0, 0.0, 20.0), 2.0)])
        sonar = SonarSensor(SonarConfig(clutter_per_ping=0.0, detection_probability=1.0,
                                        far_detection_probability=1.0), dims=3, grow_m=1.5)
        rng = np.random.default_rng(0)
        seen = [len(sonar.sense(scene, _nav(0.0), 0.1 * j, rng).obstacles)
                for j in range(pings)]
        assert seen == [0] * (cfg.confirm_hits - 1) + [1] * (pings - cfg.confirm_hits + 1)
        scene.obstacles[0] = None  # it is gone: in view, nothing where it was
        gone = [len(sonar.sense(scene, _nav(0.0), 0.1 * (pings + j), rng).obstacles)
                for j in range(misses + 2)]
        assert gone == [1] * (misses - 1) + [0] * 3


def test_clutter_alone_triggers_no_long_evasion() -> None:
    """Open water and 100 false returns a ping (twenty times the default): the few chance
    clusters of clutter the tracker confirms are dropped before they make the vehicle evade
    for more than 2 s."""
    sonar = SonarConfig(clutter_per_ping=100.0)
    res = run_episode(Scenario(t_max_s=150.0, sensor=sonar, seed=3))
    assert res.status == "reached"
    assert all(b - a <= 2.0 for a, b in evade_intervals(res))
    rec = res.sensing
    assert np.all(rec.obstacle == -1)  # there is nothing else to track
    assert len(np.unique(rec.track)) >= 5  # and some clutter was confirmed


def test_each_envelope_contains_what_was_seen_of_its_object() -> None:
    """A pass by a rock, a pillar and a vessel: after every ping each confirmed track's
    envelope (grown by nothing) contains every return of the ping given to it, and a resting
    one every return ever given to it."""
    from fluidnav.obstacles import cylinder, ellipsoid

    world = World([sphere((40.0, -8.0, 20.0), 5.0), cylinder((55.0, 10.0, 20.0), 2.0, 40.0),
                   ellipsoid((60.0, -30.0, 20.0), (6.0, 2.0, 2.0),
                             orientation=(math.pi / 2, 0.0, 0.0), velocity=(0.0, 1.0, 0.0))],
                  3, 0.0)
    sonar = SonarSensor(SonarConfig(), dims=3, grow_m=0.0)
    tracker = sonar.tracker
    rng = np.random.default_rng(4)
    history: dict[int, list[np.ndarray]] = {}
    state: dict[int, bool] = {}
    checked = 0
    for j in range(250):
        t = 0.1 * j
        nav = _nav(1.5 * t, 0.0, 20.0, math.radians(5.0) * math.sin(0.2 * t))
        ping = sonar.fan.ping(world, nav, t, rng)
        slot = tracker.update(t, ping.world, ping.ranges, ping.ia, ping.ie, ping.var,
                              sonar.fan.view(nav))
        oset, ks = tracker.report(t, nav.position, 1e3, 0.0)
        for row, k in enumerate(ks):
            mine = ping.world[slot == k]
            tid = int(tracker.tid[k])
            if state.get(tid) != bool(tracker.moving[k]):  # a new envelope: a new history
                history[tid] = []
                state[tid] = bool(tracker.moving[k])
            history[tid].append(mine)
            pts = np.vstack(history[tid]) if not tracker.moving[k] else mine
            if len(pts):
                g = oset.take([row]).gamma(pts)[:, 0]
                assert np.all(g <= 1.0 + 1e-9), (tid, float(g.max()))
                checked += len(pts)
    assert checked > 10_000


def test_margin_grows_with_velocity_uncertainty() -> None:
    """A moving track's margin is margin_sigmas (sigma_p + sigma_v margin_time_s), capped: at
    its cap for a fresh track, and falling as the filter learns the velocity."""
    cfg = PerceptionConfig()
    world = World([sphere((35.0, -10.0, 20.0), 2.0, velocity=(0.0, 0.8, 0.0))], 3, 1.5)
    sonar = SonarSensor(SonarConfig(clutter_per_ping=0.0), dims=3, grow_m=1.5)
    rng = np.random.default_rng(2)
    margins, moving = [], 0
    for j in range(120):
        sonar.sense(world, _nav(0.0), 0.1 * j, rng)
        tr = sonar.tracker
        ks = np.flatnonzero(tr.alive & tr.confirmed)
        assert ks.size <= 1
        if ks.size:
            k, d = int(ks[0]), 3
            sp = math.sqrt(np.trace(tr.P[k, :d, :d]))
            sv = math.sqrt(np.trace(tr.P[k, d:, d:]))
            want = min(cfg.max_margin_m, cfg.margin_sigmas * (sp + sv * cfg.margin_time_s))
            margins.append(want)
            if tr.moving[k]:
                moving += 1
                assert tr.margins(ks)[0] == pytest.approx(want)
    assert moving > 50
    assert margins[0] == cfg.max_margin_m
    assert margins[-1] < 0.6 * cfg.max_margin_m


def test_a_charted_obstacle_is_known_from_the_start() -> None:
    rock = sphere((200.0, 0.0, 20.0), 5.0, known=True, id="charted")
    near = replace(sphere((40.0, 0.0, 20.0), 4.0, id="near"), known=True)
    world = World([rock, near], 3, 1.5)
    sonar = SonarSensor(SonarConfig(clutter_per_ping=0.0), dims=3, grow_m=1.5)
    rng = np.random.default_rng(0)
    for j in range(10):
        seen = sonar.sense(world, _nav(0.0), 0.1 * j, rng)
        assert seen.obstacles.ids == ("charted", "near")  # no track of the charted rock
        assert seen.index.tolist() == [0, 1]
