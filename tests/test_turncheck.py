"""The turn-aware check (``predict_gaps``): closed forms, turning limits, static envelopes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fluidnav.cones import predict_gaps
from fluidnav.errors import PlannerError
from fluidnav.obstacles import ObstacleSet, circle, sphere
from fluidnav.vehicles import VehicleParams

# -- the turn-aware prediction -------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-50, 50), st.floats(-50, 50), st.floats(-5, 5),  # obstacle position
    st.floats(-1.2, 1.2), st.floats(-1.2, 1.2), st.floats(-0.2, 0.2),  # its velocity
    st.floats(0.5, 6.0), st.floats(-math.pi, math.pi),
)
def test_holding_the_heading_gives_the_closed_form_closest_approach(
    x: float, y: float, z: float, vx: float, vy: float, vz: float, radius: float, psi: float
) -> None:
    """With no turn the vehicle runs straight: the gap is the sampled relative line's minimum."""
    u = 1.5 * np.array([math.cos(psi), math.sin(psi), 0.0])
    c, v = np.array([x, y, z]), np.array([vx, vy, vz])
    gap, k, t, _ = predict_gaps([0, 0, 0], psi, 0.0, 1.5, [psi], [0.0], [c], [v], [radius],
                             vehicle=VEH, horizon_s=20.0, dt_s=0.5)
    ts = np.arange(0.0, 20.0 + 1e-9, 0.5)
    dist = np.linalg.norm(u[None, :] * ts[:, None] - (c[None, :] + v[None, :] * ts[:, None]),
                          axis=1) - radius
    assert gap[0] == pytest.approx(dist.min(), abs=1e-9)
    assert t[0] == pytest.approx(ts[int(np.argmin(dist))])
    assert k[0] == 0
    # and never below the continuous closest approach
    w = v - u
    t_cpa = min(20.0, max(0.0, float(-(c @ w) / max(w @ w, 1e-12))))
    assert gap[0] >= float(np.linalg.norm(c + w * t_cpa)) - radius - 1e-9

VEH = VehicleParams(max_yaw_rate=0.26, max_pitch_rate=0.17)
QUICK = VehicleParams(max_yaw_rate=0.26, max_pitch_rate=0.17, yaw_time_constant_s=0.01)
FAST = VehicleParams(max_yaw_rate=2.6, max_pitch_rate=0.17, yaw_time_constant_s=0.01)


def test_a_turn_takes_the_time_the_rate_limit_needs() -> None:
    """A rock on the turning arc: the instant turn would clear it by 3 m; the real turn hits it."""
    radius = 1.5 / 0.26  # the turning radius at 1.5 m/s and 0.26 rad/s
    phi = math.radians(45.0)
    rock = [radius * math.sin(phi), radius * (1 - math.cos(phi)), 0.0]
    gap, _, _, _ = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [math.pi / 2], [0.0], [rock], [[0, 0, 0]],
                             [1.0], vehicle=QUICK, dt_s=0.05)
    assert gap[0] < -0.5  # within 0.5 m of the rock's centre
    # a vehicle that can turn ten times faster runs east at once and clears it
    fast, _, _, _ = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [math.pi / 2], [0.0], [rock],
                              [[0, 0, 0]], [1.0], vehicle=FAST,
                              dt_s=0.05)
    assert fast[0] > 2.0


def test_prediction_in_2d_is_the_3d_one_in_the_plane() -> None:
    rng = np.random.default_rng(3)
    c = rng.uniform(-40, 40, (4, 2))
    v = rng.uniform(-1, 1, (4, 2))
    rad = rng.uniform(1, 4, 4)
    cand = np.linspace(-math.pi, math.pi, 13)
    g2, k2, t2, _ = predict_gaps([1.0, 2.0], 0.3, 0.0, 1.5, cand, np.zeros(13), c, v, rad,
                              vehicle=VEH, yaw_rate=0.1)
    pad = np.zeros((4, 1))
    g3, k3, t3, _ = predict_gaps([1.0, 2.0, 0.0], 0.3, 0.0, 1.5, cand, np.zeros(13),
                              np.hstack([c, pad]), np.hstack([v, pad]), rad, vehicle=VEH,
                              yaw_rate=0.1)
    np.testing.assert_array_equal(g2, g3)
    np.testing.assert_array_equal(k2, k3)
    np.testing.assert_array_equal(t2, t3)


def test_prediction_is_invariant_to_translation() -> None:
    rng = np.random.default_rng(5)
    c, v, rad = rng.uniform(-40, 40, (3, 3)), rng.uniform(-1, 1, (3, 3)), rng.uniform(1, 4, 3)
    cand_psi, cand_theta = rng.uniform(-3, 3, 20), rng.uniform(-0.4, 0.4, 20)
    shift = np.array([1234.5, -987.6, 45.0])
    a = predict_gaps([0, 0, 0], 0.2, 0.1, 1.5, cand_psi, cand_theta, c, v, rad,
                     vehicle=VEH, pitch_rate=-0.05)
    b = predict_gaps(shift, 0.2, 0.1, 1.5, cand_psi, cand_theta, c + shift, v, rad,
                     vehicle=VEH, pitch_rate=-0.05)
    np.testing.assert_allclose(a[0], b[0], atol=1e-9)
    np.testing.assert_array_equal(a[1], b[1])


def test_prediction_with_no_obstacle_and_bad_shapes() -> None:
    gap, k, _, _ = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [0.0, 1.0], [0.0, 0.0],
                             np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0),
                             vehicle=VEH)
    assert np.all(np.isinf(gap)) and np.all(k == -1)
    with pytest.raises(PlannerError, match="cand_pitch"):
        predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [0.0, 1.0], [0.0], [[9, 0, 0]], [[0, 0, 0]],
                     [1.0], vehicle=VEH)
    with pytest.raises(PlannerError, match="radii"):
        predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [0.0], [0.0], [[9, 0, 0]], [[0, 0, 0]],
                     [1.0, 2.0], vehicle=VEH)
    with pytest.raises(PlannerError, match="speed"):
        predict_gaps([0, 0, 0], 0.0, 0.0, 0.0, [0.0], [0.0], [[9, 0, 0]], [[0, 0, 0]],
                     [1.0], vehicle=VehicleParams())


def test_prediction_flags_entering_a_static_envelope() -> None:
    rock = ObstacleSet.from_obstacles([sphere((13.0, 0.0, 0.0), 3.0)])
    none = np.zeros((0, 3))
    kw = dict(vehicle=VEH, static=rock, static_horizon_s=8.0)
    ahead, away = 0.0, math.radians(60.0)
    pred = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [ahead, away], [0.0, 0.0], none, none,
                        np.zeros(0), **kw)  # type: ignore[arg-type]
    assert pred.entered.tolist() == [0, -1]  # straight on runs into it; 60 deg off clears it
    assert np.all(np.isinf(pred.gap))  # no moving obstacle
    # beyond the static horizon it does not count: 4 s at 1.5 m/s is 6 m, the rock is at 10 m
    short = predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [ahead], [0.0], none, none, np.zeros(0),
                         vehicle=VEH, static=rock, static_horizon_s=4.0)
    assert short.entered.tolist() == [-1]
    # starting inside (after a graze) and heading out is not entering; heading deeper is
    for psi, expected in ((math.pi, -1), (0.0, 0)):
        inside = predict_gaps([12.0, 0, 0], psi, 0.0, 1.5, [psi], [0.0], none, none,
                              np.zeros(0), **kw)  # type: ignore[arg-type]
        assert inside.entered.tolist() == [expected]
    # in the plane the same, with a circle
    disc = ObstacleSet.from_obstacles([circle((13.0, 0.0), 3.0)])
    flat = predict_gaps([0, 0], 0.0, 0.0, 1.5, [ahead, away], [0.0, 0.0], np.zeros((0, 2)),
                        np.zeros((0, 2)), np.zeros(0), vehicle=VEH, static=disc,
                        static_horizon_s=8.0)
    assert flat.entered.tolist() == [0, -1]
    with pytest.raises(PlannerError, match="static"):
        predict_gaps([0, 0, 0], 0.0, 0.0, 1.5, [0.0], [0.0], none, none, np.zeros(0),
                     vehicle=VEH, static=disc, static_horizon_s=8.0)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 8.0))
def test_first_clear_stops_at_the_first_candidate_that_keeps_the_gap(seed: int,
                                                                      need: float) -> None:
    """The same gaps as predicting every candidate, up to the first that keeps ``stop_below``
    and enters nothing; the rest are not predicted."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(1, 5))
    centers = rng.uniform(-30.0, 30.0, (k, 3))
    vels = rng.uniform(-1.5, 1.5, (k, 3))
    radii = rng.uniform(1.0, 5.0, k)
    rock = ObstacleSet.from_obstacles([sphere(rng.uniform(-20.0, 20.0, 3), 4.0)])
    psi = rng.uniform(-math.pi, math.pi, 30)
    theta = rng.uniform(-0.3, 0.3, 30)
    args = ([0.0, 0.0, 0.0], 0.3, 0.0, 1.5, psi, theta, centers, vels, radii)
    kw = dict(vehicle=VEH, stop_below=need, static=rock, static_horizon_s=10.0)
    every = predict_gaps(*args, **kw)
    first = predict_gaps(*args, first_clear=True, **kw)
    ok = (every.gap >= need) & (every.entered < 0)
    n = int(np.flatnonzero(ok)[0]) + 1 if ok.any() else len(psi)
    for a, b in zip(first, every, strict=True):
        np.testing.assert_array_equal(a[:n], b[:n])
    assert np.isnan(first.gap[n:]).all() and np.isnan(first.t_s[n:]).all()
    assert (first.obstacle[n:] == -1).all() and (first.entered[n:] == -2).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_largest_finds_the_candidate_of_largest_gap(seed: int) -> None:
    """The first candidate of largest gap (entering counts as -inf), its gap in full, as when
    every candidate is predicted; no other candidate has a larger reported gap."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(1, 5))
    args = ([0.0, 0.0, 0.0], 0.3, 0.0, 1.5, rng.uniform(-math.pi, math.pi, 30),
            rng.uniform(-0.3, 0.3, 30), rng.uniform(-30.0, 30.0, (k, 3)),
            rng.uniform(-1.5, 1.5, (k, 3)), rng.uniform(1.0, 5.0, k))
    rock = ObstacleSet.from_obstacles([sphere(rng.uniform(-20.0, 20.0, 3), 4.0)])
    kw = dict(vehicle=VEH, static=rock, static_horizon_s=10.0)
    every = predict_gaps(*args, **kw)
    fast = predict_gaps(*args, largest=True, **kw)
    full = np.where(every.entered >= 0, -math.inf, every.gap)
    quick = np.where(fast.entered >= 0, -math.inf, fast.gap)
    best = int(np.argmax(full))
    assert int(np.argmax(quick)) == best
    assert quick[best] == full[best]
    assert (quick <= full).all()


def test_largest_stops_the_headings_that_cannot_win() -> None:
    """A vessel dead ahead: turning away (first) keeps the largest gap; every heading after it
    that comes nearer is stopped and reported -inf, and the answer is the full prediction's."""
    psi = np.radians([90.0, 0.0, 10.0, -10.0, 60.0])
    args = ([0.0, 0.0, 0.0], 0.0, 0.0, 1.5, psi, np.zeros(5), [[40.0, 0.0, 0.0]],
            [[-1.0, 0.0, 0.0]], [3.0])
    every = predict_gaps(*args, vehicle=VEH)
    fast = predict_gaps(*args, vehicle=VEH, largest=True)
    assert int(np.argmax(every.gap)) == 0
    assert fast.gap[0] == every.gap[0]
    assert np.isneginf(fast.gap[1:]).all() and np.isfinite(every.gap[1:]).all()
