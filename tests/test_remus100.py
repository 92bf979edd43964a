"""Fossen's REMUS 100 (vehicles/remus100.py) against Fossen's own simulator (PVS).

The reference is ``tests/reference/remus100_pvs.json`` (PVS commit c717e07, its runs and their
tolerances; ``remus100_pvs.md`` says how they were made). This model integrates with RK4, so
the runs are held to ``tol_any_integrator`` against PVS's values, and to a ``tol_same_scheme``
sized tolerance against the reference's own RK4 column where it gives one.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fluidnav.errors import ScenarioError
from fluidnav.tracking import AutopilotGains, TrackerConfig
from fluidnav.vehicles import make_vehicle
from fluidnav.vehicles import remus100 as R

REF = json.loads((Path(__file__).parent / "reference" / "remus100_pvs.json").read_text())
CASES = REF["cases"]
P = R.Remus100Params()
MRB, MA, MINV, C = R.model_matrices(P)


def _state(eta, nu, act, current=(0.0, 0.0, 0.0)) -> np.ndarray:
    s = np.zeros(R.N_STATE)
    s[:3] = eta[:3]
    s[3:7] = R.quaternion_from_euler(*eta[3:])
    s[7:13], s[13:16], s[16:19] = nu, act, current
    return s


def _current(vc: float, bc_deg: float) -> np.ndarray:
    b = math.radians(bc_deg)
    return np.array([vc * math.cos(b), vc * math.sin(b), 0.0])


def _run(T: float, *, dr=0.0, ds=0.0, n=1525.0, t_step=20.0, current=(0.0, 0.0, 0.0),
         dt=0.02) -> np.ndarray:
    """PVS's loop from rest: the step command from sample round(t_step / dt) on."""
    s = _state(np.zeros(6), np.zeros(6), np.zeros(3))
    cur = np.asarray(current, dtype=np.float64)
    k_step = round(t_step / dt)
    steps = round(T / dt)
    out = np.empty((steps + 1, R.N_STATE))
    out[0] = s
    before = np.array([0.0, 0.0, n])
    after = np.array([math.radians(dr), math.radians(ds), n])
    for k in range(steps):
        s = R.remus100_step(s, after if k >= k_step else before, cur, dt, P.max_step_s, MRB, MA,
                            MINV, C)
        out[k + 1] = s
    return out


def _expected(case: str, key: str) -> dict:
    return CASES[case]["expected"][key]


def _close(value: float, case: str, key: str) -> None:
    e = _expected(case, key)
    assert abs(value - e["value"]) <= e["tol_any_integrator"], (case, key, value, e["value"])
    rk4 = e.get("value_rk4_dt0.02")
    if rk4 is not None:  # the same ODE and scheme: floating point and step timing only
        assert abs(value - rk4) <= max(10 * e["tol_same_scheme"], 1e-9 * abs(rk4)), (
            case, key, value, rk4)


def _euler(states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return R.euler_from_quaternion(states[..., 3:7])


# -- the equations ---------------------------------------------------------------------------


@pytest.mark.parametrize("check", REF["rhs_checks"], ids=lambda c: c["name"])
def test_right_hand_side_matches_pvs(check: dict) -> None:
    """Every force term at once: PVS's nu_dot, actuator rates and eta_dot at four states."""
    i = check["inputs"]
    s = _state(np.array(i["eta"], float), i["nu"], i["u_actual"],
               _current(i["V_c_m_s"], i["beta_c_deg"]))
    out = np.zeros(R.N_STATE)
    R.remus100_rhs(s, np.array(i["u_control"], float), MRB, MA, MINV, C, out, np.empty((5, 6)))
    tol = check["tol_abs"]
    np.testing.assert_allclose(out[7:13], check["nu_dot"], rtol=0, atol=tol)
    np.testing.assert_allclose(out[13:16], check["u_actual_dot"], rtol=0, atol=tol)
    np.testing.assert_allclose(out[:3], check["eta_dot_from_nu_k"][:3], rtol=0, atol=tol)
    # the quaternion's rate is PVS's Euler-angle rate T(phi, theta) omega
    h = 1e-7
    q2 = s[3:7] + h * out[3:7]
    rates = (np.array(R.euler_from_quaternion(q2 / np.linalg.norm(q2)))
             - np.array(R.euler_from_quaternion(s[3:7]))) / h
    np.testing.assert_allclose(rates, check["eta_dot_from_nu_k"][3:], rtol=0, atol=1e-7)


def test_parameters_are_pvs() -> None:
    pr = REF["parameters"]
    assert MRB[0, 0] == pytest.approx(pr["mass_inertia"]["m"]["value"], rel=1e-14)
    np.testing.assert_allclose(MRB, pr["mass_inertia"]["MRB_CO"]["value"], rtol=1e-13)
    np.testing.assert_allclose(MA, pr["added_mass"]["MA_diag"]["value"], rtol=1e-12)
    np.testing.assert_allclose(C[R.K_DLIN:R.K_DLIN + 6], pr["damping"]["D_linear_diag"]["value"],
                               rtol=1e-12)
    assert C[R.K_CD0] == pytest.approx(pr["damping"]["CD_0"]["value"], rel=1e-13)


# -- reference runs --------------------------------------------------------------------------


def test_straight_at_1525_rpm_settles_at_the_design_speed() -> None:
    a = _run(300.0)
    u = a[:, 7]
    assert abs(u[-1] - 2.5) <= 0.05 * 2.5  # the issue's 5 % of 2.5 m/s
    _close(u[-1], "a_straight_1525", "u_ss_m_s")
    _close(a[-1, 2], "a_straight_1525", "z_end_m")
    phi, theta, _ = _euler(a)
    _close(math.degrees(phi[-1]), "a_straight_1525", "phi_ss_deg")
    _close(math.degrees(theta.min()), "a_straight_1525", "theta_min_transient_deg")
    t95 = np.interp(0.95 * u[-1], u[:400], 0.02 * np.arange(400))
    _close(t95, "a_straight_1525", "t_95pct_u_s")


def _turning_diameter(s: np.ndarray) -> tuple[float, float]:
    phi, theta, _ = R.euler_from_quaternion(s[3:7])
    ground = R.rotation(s[3:7]) @ s[7:10]
    psi_dot = (math.sin(phi) * s[11] + math.cos(phi) * s[12]) / math.cos(theta)
    return 2.0 * math.hypot(ground[0], ground[1]) / abs(psi_dot), math.degrees(s[12])


@pytest.mark.parametrize("case, rudder", [("c_turn_rudder_plus15", 15.0),
                                          ("c_turn_rudder_minus15", -15.0),
                                          ("c_turn_rudder_plus5", 5.0)])
def test_rudder_step_turning_circle(case: str, rudder: float) -> None:
    """PVS's steady turning circles: 36.92 m (+15 deg), 36.97 m (-15 deg), 80.73 m (+5)."""
    run = _run(300.0, dr=rudder)
    diameter, r = _turning_diameter(run[-1])
    _close(diameter, case, "turning_diameter_kinematic_m")
    _close(r, case, "r_ss_deg_s")
    _close(math.degrees(math.atan2(run[-1, 8], run[-1, 7])), case, "drift_angle_beta_deg")
    assert np.sign(r) == np.sign(rudder)  # delta_r > 0 turns to starboard


def test_stern_plane_step() -> None:
    run = _run(200.0, ds=5.0)
    _, theta, _ = _euler(run)
    _close(math.degrees(theta[-1]), "d_sternplane_plus5", "theta_ss_deg")
    zdot = (run[-1, 2] - run[-2, 2]) / 0.02
    assert zdot == pytest.approx(_expected("d_sternplane_plus5", "zdot_ss_m_s")["value"],
                                 abs=1e-3)
    _close(run[3000, 2], "d_sternplane_plus5", "z_at_60s_m")


def test_stopped_propeller_drifts_with_the_current() -> None:
    """Propeller stopped, 0.5 m/s towards east: the vehicle drifts at the current's speed."""
    run = _run(300.0, n=0.0, current=_current(0.5, 90.0))
    ground = R.rotation(run[3000, 3:7]) @ run[3000, 7:10]
    _close(ground[1], "e_drift_current_east", "ground_velocity_NED_at_60s_m_s.1")
    _close(run[3000, 1], "e_drift_current_east", "position_at_60s_m.1")
    late = R.rotation(run[-1, 3:7]) @ run[-1, 7:10]
    np.testing.assert_allclose(late, [0.0, 0.5, 0.0], atol=2e-4)


# -- limits, attitude, integration -------------------------------------------------------------


def test_fins_and_propeller_never_exceed_their_limits() -> None:
    rng = np.random.default_rng(3)
    s = _state(np.zeros(6), np.array([2.0, 0, 0, 0, 0, 0]), np.zeros(3))
    lim = np.array([P.max_rudder, P.max_stern_plane, P.max_rpm])
    for _ in range(3000):
        cmd = rng.uniform(-3.0, 3.0, 3) * lim  # three times beyond every limit
        s = R.remus100_step(s, cmd, np.array([0.3, -0.2, 0.0]), 0.05, P.max_step_s, MRB, MA,
                            MINV, C)
        assert np.all(np.abs(s[13:16]) <= lim)
        assert np.all(np.isfinite(s))


def test_climbs_through_the_vertical_without_a_singularity() -> None:
    """Full stern plane: the REMUS has no trim, pitches up to the vertical and corkscrews
    about it. Near +-90 deg the Euler heading and roll swing round (gimbal lock; PVS's Tzyx
    divides by cos(theta) there) while the body rates stay small; the quaternion has no
    singularity, so the motion stays smooth and the position follows the velocity."""
    run = _run(90.0, ds=-15.0, t_step=5.0)
    phi, theta, psi = _euler(run)
    near = theta > math.radians(85.0)
    assert theta.max() > math.radians(88.5) and near.sum() > 1000
    assert np.ptp(np.unwrap(psi[near])) > math.radians(90.0)  # heading spins round...
    assert np.abs(run[near, 10:13]).max() < math.radians(10.0)  # ...the body hardly turns
    assert np.all(np.isfinite(run))
    np.testing.assert_allclose(np.linalg.norm(run[:, 3:7], axis=1), 1.0, atol=1e-12)
    ground = np.einsum("nij,nj->ni", np.stack([R.rotation(q) for q in run[:, 3:7]]),
                       run[:, 7:10])
    dz = np.diff(run[:, 2]) / 0.02
    np.testing.assert_allclose(dz, 0.5 * (ground[1:, 2] + ground[:-1, 2]), atol=2e-3)
    assert ground[near, 2].max() < -2.4  # climbing nearly straight up at 2.5 m/s


def test_substeps_make_dt_irrelevant() -> None:
    veh = make_vehicle(R.Remus100Params(), 3)
    s1 = s5 = veh.initial_state((0.0, 0.0, 10.0), 0.3, 0.0)
    cmd = (0.1, -0.05, 1400.0)
    for _ in range(50):
        s5 = veh.step(s5, cmd, 0.02, None)
    s1 = veh.step(s1, cmd, 1.0, None)  # 50 RK4 steps of 0.02 s inside
    np.testing.assert_allclose(s1, s5, rtol=0, atol=1e-12)


def test_parameters_from_the_file_and_their_errors() -> None:
    assert R.Remus100Params(max_rpm=1000.0).max_rpm == 1000.0
    with pytest.raises(ScenarioError, match="vehicle.speed_mps: must be reachable below"):
        make_vehicle(R.Remus100Params(speed_mps=2.5, max_rpm=1000.0), 3)
    with pytest.raises(ScenarioError, match="vehicle.diameter_m: must be < length_m"):
        R.Remus100Params(diameter=2.0)


def test_steady_rpm_inverts_the_straight_run() -> None:
    u_ss = _expected("a_straight_1525", "u_ss_m_s")["value"]
    assert R.steady_rpm(P, u_ss) == pytest.approx(1525.0, abs=0.05)


# -- the autopilots ----------------------------------------------------------------------------


def _closed_loop(psi_d: float, theta_d: float, T: float, dt: float = 0.02,
                 gains: AutopilotGains | None = None) -> tuple[np.ndarray, np.ndarray]:
    veh = make_vehicle(R.Remus100Params(), 3)
    ctl = veh.controller(TrackerConfig(autopilot=gains or AutopilotGains()), dt)
    s = veh.initial_state((0.0, 0.0, 30.0), 0.0, 0.0)
    states, cmds = [s], []
    for _ in range(round(T / dt)):
        u = ctl.step(veh.navigation(s), psi_d, theta_d, None)
        cmds.append(u)
        s = veh.step(s, u, dt, None)
        states.append(s)
    return np.array(states), np.array(cmds)


def test_heading_autopilot_turns_at_the_rate_limit_and_settles() -> None:
    states, cmds = _closed_loop(math.radians(90.0), 0.0, 60.0)
    _, _, psi = _euler(states)
    r = states[:, 12]
    assert abs(math.degrees(psi[-1]) - 90.0) < 0.5
    assert math.degrees(psi.max()) < 93.0  # overshoot below 3 deg
    assert np.abs(cmds[:, 0]).max() <= P.max_rudder
    mid = (psi > math.radians(20.0)) & (psi < math.radians(70.0))
    np.testing.assert_allclose(r[mid], P.max_yaw_rate, atol=math.radians(1.0))
    assert np.mean(np.linalg.norm(states[-500:, 7:10], axis=1)) == pytest.approx(2.5, abs=0.02)


def test_pitch_autopilot_holds_a_pitch_command() -> None:
    states, _ = _closed_loop(0.0, math.radians(-10.0), 40.0)
    _, theta, _ = _euler(states)
    assert math.degrees(theta[-1]) == pytest.approx(-10.0, abs=0.3)
    assert states[-1, 2] > 40.0  # it dives
    states, _ = _closed_loop(0.0, math.radians(40.0), 30.0)  # beyond max_pitch: held at it
    _, theta, _ = _euler(states)
    assert np.degrees(theta[-100:]).max() == pytest.approx(20.0, abs=0.5)


# -- every built-in with the REMUS 100 ---------------------------------------------------------


def _with_remus(name: str, **over: object) -> object:
    from fluidnav.scenarios.load import builtin_text, parse_text, scenario_from_data

    data = parse_text(builtin_text(name))
    data["vehicle"] = {"model": "remus100"}
    data.update(over)
    return scenario_from_data(data).scenario


def _builtins() -> list[str]:
    from fluidnav.scenarios.load import builtin_names

    return builtin_names()


@pytest.mark.parametrize("name", _builtins())
def test_every_builtin_is_reached_by_the_remus100(name: str) -> None:
    """``vehicle: {model: remus100}`` in each built-in (its own dt_s; the model sub-steps):
    the goal is reached, never nearer than 0 m, the fins and rpm within their limits."""
    from fluidnav.metrics import episode_metrics
    from fluidnav.sim.episode import run_episode

    res = run_episode(_with_remus(name))  # type: ignore[arg-type]
    m = episode_metrics(res)
    assert res.status == "reached", (name, res.status, m["time_s"])
    assert m["min_clearance_m"] is None or m["min_clearance_m"] > 0.0
    assert np.abs(res.extra["delta_r_deg"]).max() <= 15.0 + 1e-9
    assert np.abs(res.extra["delta_s_deg"]).max() <= 15.0 + 1e-9
    assert 0.0 <= res.extra["rpm"].min() and res.extra["rpm"].max() <= 1525.0 + 1e-9


def test_rates_of_their_own() -> None:
    """dt 0.02 s, planner at 10 Hz, autopilots at 50 Hz: the planner runs every fifth step."""
    from fluidnav.sim.episode import run_episode

    sc = _with_remus("sphere", dt_s=0.02, dt_plan_s=0.1, dt_control_s=0.02)
    assert (sc.plan_every, sc.control_every) == (5, 1)  # type: ignore[attr-defined]
    res = run_episode(sc)  # type: ignore[arg-type]
    assert res.status == "reached"
    planned = np.flatnonzero(np.isfinite(res.planning_s))
    assert set(np.diff(planned)) == {5}
    assert res.t[1] == pytest.approx(0.02)


def test_the_rudder_flips_beside_a_box_as_the_known_limits_say() -> None:
    # README, Known limits: beside a rotated wreck in a cross-current the rolling optimiser's
    # choice flips between cycles and the REMUS 100's rudder follows (examples/
    # wreck-cross-current.yaml); these are the figures the README gives, 13 s alongside it
    import copy

    import yaml

    from fluidnav.scenarios import scenario_from_data
    from fluidnav.sim.episode import run_episode

    root = Path(__file__).resolve().parents[1]
    base = yaml.safe_load((root / "examples" / "wreck-cross-current.yaml").read_text())
    figures = {}
    for label, planner in (("default", None), ("rolling off", {"rolling": {"enabled": False}}),
                           ("ifds fixed", {"name": "ifds", "rolling": {"enabled": False}})):
        data = copy.deepcopy(base)
        if planner is not None:
            data["planner"] = planner
        res = run_episode(scenario_from_data(data).scenario)
        assert res.status == "reached" and float(np.nanmin(res.clearance)) > 1.8
        window = (res.t >= 25.0) & (res.t <= 38.0)
        rudder = np.asarray(res.extra["delta_r_deg"])[window]
        fast = rudder - np.convolve(rudder, np.ones(21) / 21, mode="same")  # minus its 1-s mean
        extrema = int(np.sum(np.diff(np.sign(np.diff(rudder))) != 0))
        figures[label] = (extrema, float(fast[10:-10].std()))
    assert figures["default"][0] == pytest.approx(36, abs=3)
    assert figures["default"][1] == pytest.approx(1.97, abs=0.1)
    assert figures["rolling off"][0] == pytest.approx(13, abs=3)
    assert figures["rolling off"][1] == pytest.approx(0.69, abs=0.1)
    assert figures["ifds fixed"][0] == pytest.approx(12, abs=3)
    assert figures["ifds fixed"][1] == pytest.approx(0.23, abs=0.1)
