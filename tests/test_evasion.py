"""The cone layer over many obstacles (SPEC 6-7): ``assess``, its choice and its checks."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fluidnav.cones import ConeConfig, assess, cone_geometry, is_threat
from fluidnav.errors import PlannerError
from fluidnav.obstacles import ObstacleSet, circle, sphere

REFERENCE = Path(__file__).resolve().parent / "reference"
CASES = json.loads((REFERENCE / "collision_cone_cases.json").read_text())
TOL = CASES["tolerance"]["abs"]

SETTINGS = settings(deadline=None, max_examples=60, derandomize=True)

coord = st.floats(-40.0, 40.0, allow_nan=False)
speed = st.floats(-3.0, 3.0, allow_nan=False)
vec3 = st.tuples(coord, coord, coord)
vel3 = st.tuples(speed, speed, speed)


def _obstacles(centres: Any, velocities: Any, dim: int = 3, ids: Any = None) -> ObstacleSet:
    make = sphere if dim == 3 else circle
    obs = [
        make(tuple(c), 1.0, velocity=tuple(v), id=(ids[k] if ids else f"b{k}"))
        for k, (c, v) in enumerate(zip(centres, velocities, strict=True))
    ]
    return ObstacleSet.from_obstacles(obs, dim=dim)


@pytest.mark.parametrize("name", sorted(CASES["cases"]))
def test_reference_case_through_assess(name: str) -> None:
    i, e = CASES["cases"][name]["inputs"], CASES["cases"][name]["expected"]
    # act whenever on course; the reference is the paper's rule (the edge of smaller turn)
    cfg = ConeConfig(kappa=0.0, margin_m=1.0, lookahead_s=4.0, pass_behind=False)
    obs = _obstacles([i["PB"]], [i["VB"]])
    ev = assess(i["PA"], i["VA"], obs, [i["R"] - cfg.margin_m], config=cfg, omega_max=0.2,
                speed=1.5)
    assert ev is not None
    assert (ev.threat, ev.threat_id, ev.threats, ev.edge) == (0, "b0", (0,), 0)
    np.testing.assert_allclose(ev.velocity, e["chosen_velocity"], rtol=0, atol=TOL)
    direction = np.asarray(e["chosen_velocity"]) / np.linalg.norm(e["chosen_velocity"])
    np.testing.assert_allclose(ev.guidance_point, np.asarray(i["PA"]) + direction * 1.5 * 4.0,
                               atol=1e-12)
    assert ev.t_first_contact_s == pytest.approx(e["t_first_contact_s"], abs=TOL)
    assert ev.intrusion == 0.0


# -- assess over many obstacles -------------------------------------------------------------

CFG = ConeConfig(kappa=0.0, margin_m=1.0)  # the numbers below assume a 1 m margin


def test_static_obstacles_are_left_to_the_flow() -> None:
    obs = _obstacles([[20, 0, 0]], [[0, 0, 0]])
    assert assess([0, 0, 0], [1.5, 0, 0], obs, [2.0], config=CFG, omega_max=0.2,
                  speed=1.5) is None
    assert assess([0, 0, 0], [1.5, 0, 0], ObstacleSet.empty(3), [], config=CFG,
                  omega_max=0.2, speed=1.5) is None
    moving = _obstacles([[20, 0, 0]], [[-0.5, 0, 0]])
    assert assess([0, 0, 0], [1.5, 0, 0], moving, [2.0], config=ConeConfig(enabled=False),
                  omega_max=0.2, speed=1.5) is None


def test_margin_is_added_inside() -> None:
    # miss distance 3 m: a threat only once the margin is added to the 2.5 m radius
    obs = _obstacles([[30, 3, 0]], [[-0.5, 0, 0]])
    args = ([0, 0, 0], [1.5, 0, 0], obs, [2.5])
    assert assess(*args, config=ConeConfig(kappa=0.0, margin_m=0.0), omega_max=0.2,
                  speed=1.5) is None
    assert assess(*args, config=ConeConfig(kappa=0.0, margin_m=1.0), omega_max=0.2,
                  speed=1.5) is not None


def test_threats_are_sorted_by_time_to_first_contact() -> None:
    obs = _obstacles([[60, 0.5, 0], [25, -0.5, 0], [40, 0, 0]],
                     [[-1, 0, 0], [-0.2, 0, 0], [-0.5, 0, 0]], ids=["far", "near", "mid"])
    ev = assess([0, 0, 0], [1.5, 0, 0], obs, [2.0, 2.0, 2.0], config=CFG, omega_max=0.2,
                speed=1.5)
    assert ev is not None
    t = [cone_geometry([0, 0, 0], [1.5, 0, 0], c, v, 3.0).t_first_contact_s
         for c, v in zip(obs.centers, obs.velocities, strict=True)]
    assert ev.threats == tuple(int(k) for k in np.argsort(t))
    assert ev.threat == ev.threats[0] and ev.threat_id == obs.ids[ev.threat]
    assert ev.t_first_contact_s == pytest.approx(min(t))


def _blocker(v_edge: np.ndarray, t: float, vb: np.ndarray) -> np.ndarray:
    """An obstacle centre that the vehicle flying ``v_edge`` from the origin hits at ``t``."""
    return v_edge * t - vb * t


def _slow_intrusion(
    pa: Any, v: Any, centres: Any, vels: Any, radius: float, skip: int, omega: float
) -> float:
    """Sum of beta - alpha over the obstacles that v makes threats, one pair at a time."""
    total = 0.0
    for k, (c, vb) in enumerate(zip(centres, vels, strict=True)):
        if k == skip:
            continue
        g = cone_geometry(pa, v, c, vb, radius)
        if is_threat(g, omega_max=omega, kappa=0.0):
            total += g.beta - g.alpha
    return total


def test_edge_into_another_cone_is_rejected() -> None:
    pa, va = np.zeros(3), np.array([1.5, 0, 0])
    b1, v1 = np.array([20.0, 1.0, 0.0]), np.array([-1.0, 0, 0])
    g1 = cone_geometry(pa, va, b1, v1, 3.0)
    assert g1.chosen_edge == 0  # the near edge, to port
    v2 = np.array([0.0, 0.3, 0.0])
    b2 = _blocker(g1.edge_velocities[0], 14.0, v2)
    obs = _obstacles([b1, b2], [v1, v2])
    ev = assess(pa, va, obs, [2.0, 2.0], config=CFG, omega_max=0.2, speed=1.5)
    assert ev is not None and ev.threat == 0
    assert ev.edge == 1 and ev.intrusion == 0.0
    np.testing.assert_allclose(ev.velocity, g1.edge_velocities[1], atol=1e-12)
    # both edges blocked: the least total intrusion (checked against the slow path)
    v3 = np.array([0.0, -0.3, 0.0])
    b3 = _blocker(g1.edge_velocities[1], 10.0, v3)
    centres, vels = [b1, b2, b3], [v1, v2, v3]
    obs = _obstacles(centres, vels)
    ev = assess(pa, va, obs, [2.0, 2.0, 2.0], config=CFG, omega_max=0.2, speed=1.5)
    assert ev is not None and ev.threat == 0
    slow = [_slow_intrusion(pa, g1.edge_velocities[e], centres, vels, 3.0, 0, 0.2)
            for e in (0, 1)]
    assert min(slow) > 0.0
    assert ev.edge == int(np.argmin(slow))
    assert ev.intrusion == pytest.approx(min(slow), abs=1e-12)


def test_desired_velocity_checks_the_flow_proposal() -> None:
    pa, va = np.zeros(3), np.array([1.5, 0, 0])
    obs = _obstacles([[20.0, 1.0, 0.0]], [[-1.0, 0, 0]])
    kw: dict[str, Any] = dict(config=CFG, omega_max=0.2, speed=1.5)
    # the current heading is on course, the proposal (30 deg to starboard) is clear
    clear = 1.5 * np.array([math.cos(0.5), math.sin(0.5), 0.0])
    assert assess(pa, va, obs, [2.0], **kw) is not None
    assert assess(pa, va, obs, [2.0], desired_velocity=clear, **kw) is None
    # heading clear but proposing to go back into the cone: evade, turns measured from now
    into = 1.5 * np.array([1.0, 0.02, 0.0])
    ev = assess(pa, clear, obs, [2.0], desired_velocity=into, **kw)
    assert ev is not None
    g = cone_geometry(pa, into, [20.0, 1.0, 0.0], [-1.0, 0, 0], 3.0)
    turns = [math.acos(np.clip(v @ clear / 1.5**2, -1, 1)) for v in g.edge_velocities]
    assert ev.edge == int(np.argmin(turns))
    np.testing.assert_allclose(ev.velocity, g.edge_velocities[ev.edge], atol=1e-12)


def test_no_feasible_edge_flees_and_stays_finite() -> None:
    obs = _obstacles([[0, -30, 0]], [[0, 2.0, 0]])
    ev = assess([0, 0, 0], [0.05, 0, 0], obs, [2.0], config=CFG, omega_max=0.2, speed=1.5)
    assert ev is not None and ev.edge is None
    np.testing.assert_allclose(ev.velocity, [0, 0.05, 0], atol=1e-15)
    np.testing.assert_allclose(ev.guidance_point, [0, 1.5 * CFG.lookahead_s, 0], atol=1e-12)
    stopped = assess([0, 0, 0], [0.0, 0, 0], obs, [2.0], config=CFG, omega_max=0.2, speed=1.5)
    assert stopped is not None and np.all(np.isfinite(stopped.guidance_point))
    np.testing.assert_allclose(stopped.guidance_point, [0, 7.5, 0], atol=1e-12)


def test_assess_in_2d() -> None:
    obs = _obstacles([[20.0, -15.0]], [[0.0, 1.0]], dim=2)
    paper = replace(CFG, pass_behind=False)
    ev = assess([0, 0], [1.5, 0], obs, [2.0], config=paper, omega_max=0.2, speed=1.5)
    expected = CASES["cases"]["crossing"]["expected"]["chosen_velocity"][:2]
    assert ev is not None and ev.edge == 0
    np.testing.assert_allclose(ev.velocity, expected, atol=TOL)


def test_a_crossing_vessel_is_passed_behind() -> None:
    """The reference crossing (a vessel from port crossing at 1 m/s, 2/3 of the vehicle's
    speed): the paper's rule takes the smaller turn, ahead of its bow (edge 0, 5.3 deg);
    ``pass_behind`` takes the far edge (14.98 deg), which passes astern of it."""
    case = CASES["cases"]["crossing"]
    i, e = case["inputs"], case["expected"]
    obs = _obstacles([i["PB"][:2]], [i["VB"][:2]], dim=2)
    ev = assess(i["PA"][:2], i["VA"][:2], obs, [i["R"] - CFG.margin_m], config=CFG,
                omega_max=0.2, speed=1.5)
    assert ev is not None and ev.edge == 1
    np.testing.assert_allclose(ev.velocity, e["edge_velocities"][1][:2], atol=TOL)
    # at the closest approach along the chosen velocity the vessel has already passed
    rel = ev.velocity - np.asarray(i["VB"][:2])
    r = np.asarray(i["PB"][:2], dtype=float) - np.asarray(i["PA"][:2], dtype=float)
    t_cpa = float(r @ rel) / float(rel @ rel)
    assert float((rel * t_cpa - r) @ np.asarray(i["VB"][:2])) < 0.0
    # a slow crosser (below half the speed) and a head-on vessel keep the smaller turn
    slow = _obstacles([[20.0, -6.5]], [[0.0, 0.5]], dim=2)
    ev = assess(i["PA"][:2], i["VA"][:2], slow, [i["R"] - CFG.margin_m], config=CFG,
                omega_max=0.2, speed=1.5)
    assert ev is not None and ev.edge == 0
    head_on = _obstacles([[30.0, 0.5]], [[-1.5, 0.0]], dim=2)
    for cfg in (CFG, replace(CFG, pass_behind=False)):
        ev = assess([0, 0], [1.5, 0], head_on, [2.0], config=cfg, omega_max=0.2, speed=1.5)
        assert ev is not None and ev.edge == 0


@SETTINGS
@given(
    st.lists(st.tuples(vec3, vel3), min_size=1, max_size=6),
    st.tuples(st.floats(0.5, 2.0), st.floats(-math.pi, math.pi), st.floats(-0.5, 0.5)),
    vec3,
)
def test_assess_leaves_the_urgent_cone_and_is_translation_invariant(
    obstacles: Any, own: Any, shift: Any
) -> None:
    spd, psi, theta = own
    va = spd * np.array([math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi),
                         -math.sin(theta)])
    centres = [np.asarray(c) for c, _ in obstacles]
    vels = [np.asarray(v) for _, v in obstacles]
    # coincident centres take r^ from the velocity: leaving "the cone" is then meaningless
    assume(all(np.linalg.norm(c) > 1e-3 for c in centres))
    obs = _obstacles(centres, vels)
    radii = np.full(len(centres), 1.5)
    cfg = ConeConfig(margin_m=1.0)  # the 2.5 m cone radius below assumes a 1 m margin
    ev = assess(np.zeros(3), va, obs, radii, config=cfg, omega_max=0.2, speed=spd)
    obs2 = _obstacles([c + np.asarray(shift) for c in centres], vels)
    ev2 = assess(np.asarray(shift), va, obs2, radii, config=cfg, omega_max=0.2, speed=spd)
    assert (ev is None) == (ev2 is None)
    if ev is None or ev2 is None:
        return
    assert ev.threats == ev2.threats and ev.edge == ev2.edge
    np.testing.assert_allclose(ev.velocity, ev2.velocity, atol=1e-8)
    np.testing.assert_allclose(ev.guidance_point - ev2.guidance_point, -np.asarray(shift),
                               atol=1e-8)
    assert np.all(np.isfinite(ev.velocity)) and np.all(np.isfinite(ev.guidance_point))
    assert np.linalg.norm(ev.guidance_point) == pytest.approx(spd * 5.0)
    k = ev.threat
    g = cone_geometry(np.zeros(3), ev.velocity, centres[k], vels[k], 2.5)
    if ev.edge is not None:
        assert np.linalg.norm(ev.velocity) == pytest.approx(spd, rel=1e-9)
        assert not g.on_collision_course or g.beta - g.alpha < 1e-7  # on the edge, not inside


def test_assess_validates_its_inputs() -> None:
    obs = _obstacles([[20, 0, 0]], [[-0.5, 0, 0]])
    kw: dict[str, Any] = dict(config=CFG, omega_max=0.2, speed=1.5)
    with pytest.raises(PlannerError, match=r"^radii: must have shape \(1,\), got \(2,\)$"):
        assess([0, 0, 0], [1.5, 0, 0], obs, [1.0, 2.0], **kw)
    with pytest.raises(PlannerError, match=r"^radii: must be finite and >= 0, got \[-1.0\]$"):
        assess([0, 0, 0], [1.5, 0, 0], obs, [-1.0], **kw)
    with pytest.raises(PlannerError, match=r"^obstacles: are 3-D for a 2-D vehicle$"):
        assess([0, 0], [1.5, 0], obs, [1.0], **kw)
    with pytest.raises(PlannerError, match=r"^desired_velocity: must have 3 components"):
        assess([0, 0, 0], [1.5, 0, 0], obs, [1.0], desired_velocity=[1, 0], **kw)
    with pytest.raises(PlannerError, match=r"^speed: must be finite and > 0, got -1"):
        assess([0, 0, 0], [1.5, 0, 0], obs, [1.0], config=CFG, omega_max=0.2, speed=-1)
    with pytest.raises(PlannerError, match=r"^cone.kappa: must be finite and >= 0, got -1"):
        ConeConfig(kappa=-1.0)
    with pytest.raises(PlannerError, match=r"^cone.turn_measure: must be 'edge' or 'relative'"):
        ConeConfig(turn_measure="both")  # type: ignore[arg-type]
