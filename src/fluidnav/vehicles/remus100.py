"""Fossen's REMUS 100 in six degrees of freedom (SPEC 9): ``vehicle: {model: remus100}``.

The equations of motion are those of the REMUS 100 model in Fossen's Python Vehicle Simulator
(PVS, ``cybergalactic/PythonVehicleSimulator``, commit ``c717e073``, file
``src/python_vehicle_simulator/vehicles/remus100.py`` and ``lib/gnc.py``; Fossen, *Handbook of
Marine Craft Hydrodynamics and Motion Control*, 2nd ed., 2021, section 8.4.2), re-written here
from the equations, with every parameter a field of :class:`Remus100Params` (defaults from that
commit; ``tests/reference/remus100_pvs.md`` gives each one's source line):

    M nu_r' + C(nu_r) nu_r + D(U_r) nu_r + g(eta) = tau + tau_liftdrag + tau_crossflow
    nu' = nu_r' + [r v_c, -r u_c, 0, 0, 0, 0]                          (PVS's current term)

- NED and SNAME notation: ``eta = [x, y, z, phi, theta, psi]``, ``nu = [u, v, w, p, q, r]``
  the velocity OVER GROUND in body axes, ``nu_r = nu - nu_c`` relative to the water; the body
  origin CO is the centre of the hull (a prolate spheroid of sea water), the CG 2 cm below it;
- ``M = M_RB + M_A``: rigid-body inertia moved from the CG to the CO, added mass from Lamb's
  k-factors; ``C = C_RB + C_A`` from ``M`` (Fossen's ``m2c``), with the Munk moments and the
  pitch terms of ``C_A`` zeroed as PVS does;
- ``D``: linear damping from time constants and damping ratios (surge and sway scaled by
  ``exp(-3 U_r)``); lift and drag of the hull as a low-aspect wing (angle of attack
  ``atan2(w_r, u_r)``); cross-flow drag by strip theory (Hoerner's coefficient);
- ``g``: weight and buoyancy (neutral) about the CO;
- ``tau``: rudder and stern-plane lift ``-1/2 rho U^2 A CL delta`` at ``x = -L/2`` and their
  drag, propeller thrust and torque against rpm from a linearised Wageningen curve;
- actuators: first-order fins (``0.1 s``) and propeller (``1 s``), each saturated
  (``+-15 deg``, ``1525 rpm``).

Signs (checked against PVS's runs): ``delta_r > 0`` turns to starboard (``r > 0``);
``delta_s > 0`` (trailing edge down) pitches the bow down and the vehicle dives.

Differences from PVS, on purpose: fixed-step RK4 (PVS: semi-implicit Euler) in one compiled
kernel, sub-stepped so that no step exceeds ``max_step_s`` (0.02 s) whatever ``dt_s``; the
attitude is a unit quaternion, so nothing happens at +-90 deg of pitch (PVS's ``Tzyx`` divides
by ``cos(theta)`` there): a full stern plane drives the REMUS up to the vertical, where it
corkscrews (``tests/test_remus100.py``); the Euler angles the navigation reports are read from
the quaternion (near +-90 deg heading and roll swing round, the motion stays smooth); the
current is a NED vector from the scenario's current field, its horizontal part turned into
body axes by the heading alone as PVS does (exact in level flight), its vertical part in heave.
PVS's quirks are kept (``remus100_pvs.md``, caveat 6): 21 cross-flow strips of ``L/20``, the
propeller's advance speed from the ground speed, the roll torque / 10, linear surge and sway
damping fading with speed, spurious lift when the water comes from astern.

Examples
--------
>>> veh = Remus100Vehicle(Remus100Params(), dims=3)
>>> s = veh.initial_state((0.0, 0.0, 10.0), 0.0, 0.0)
>>> for _ in range(50):  # 5 s at 1525 rpm
...     s = veh.step(s, (0.0, 0.0, 1525.0), 0.1, None)
>>> nav = veh.navigation(s)
>>> round(float(nav.position[0]), 1), round(nav.speed, 1)
(12.7, 2.5)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numba import njit

from ..errors import ScenarioError
from ..geometry import FloatArray
from ..tracking import AutopilotPlant, FinAutopilot, FinController, TrackerConfig
from .base import VEHICLES, Navigation, Poses
from .params import VehicleParams

__all__ = ["Remus100Params", "Remus100Vehicle", "remus100_rhs", "remus100_step"]

def _p(default: Any, key: str, doc: str, lo: float = 0.0, hi: float = 1e6, *,
       degrees: bool = False, strict: bool = True) -> Any:
    """A parameter field with its file key, unit and bounds (``keys.file_keys`` reads them)."""
    md = {"file_key": key, "doc": doc, "degrees": degrees, "gt" if strict else "ge": lo,
          "le": hi}
    return field(default=default, metadata=md)


_D: dict[str, Any] = dict(lo=-100.0, hi=100.0, strict=False)  # a coordinate, m
_N: dict[str, Any] = dict(strict=False, hi=10.0)  # a dimensionless number >= 0


@dataclass(frozen=True, slots=True, kw_only=True)
class Remus100Params(VehicleParams):
    """Fossen's REMUS 100 (PVS commit c717e07): the planner's limits and the model's physics.

    The planner-facing fields describe this vehicle (measured with this model, see the
    README): ``speed_mps`` 2.5 (PVS's design speed; the model holds it at 1493 rpm and reaches
    2.554 m/s at 1525 rpm), ``radius_m`` 0.8 (half the 1.6 m length: the sphere that contains
    the hull), ``max_yaw_rate`` 7 deg/s (the full rudder holds 7.77 deg/s at 2.5 m/s; 90 % of
    it leaves the heading autopilot authority), ``max_pitch_rate`` 4 deg/s and ``max_pitch``
    20 deg (what the pitch autopilot holds with a third of the stern plane), and the lags of
    the yaw and pitch rates behind their commands as the autopilots close them (1.0, 1.5 s).
    Every other field is a PVS parameter (``tests/reference/remus100_pvs.md`` gives each
    one's source line), SI in code, its unit in its file key; ``None`` is derived as PVS does.
    """

    model: str = "remus100"
    speed_mps: float = 2.5
    radius_m: float = 0.8
    max_yaw_rate: float = math.radians(7.0)
    max_pitch_rate: float = math.radians(4.0)
    max_pitch: float = math.radians(20.0)
    yaw_time_constant_s: float = 1.0
    pitch_time_constant_s: float = 1.5
    water_density: float = _p(1026.0, "water_density_kgpm3", "Sea-water density, kg/m^3.")
    gravity: float = _p(9.81, "gravity_mps2", "Acceleration of gravity, m/s^2.")
    length: float = _p(1.6, "length_m", "Hull length L (a prolate spheroid), m.")
    diameter: float = _p(0.19, "diameter_m", "Hull diameter, m.")
    planform_fraction: float = _p(0.7, "planform_fraction", "Lift area S = this x L x "
                                  "diameter (dimensionless).", hi=1.0)
    cg: tuple[float, float, float] = _p((0.0, 0.0, 0.02), "cg_m", "Centre of gravity from the "
                                        "hull centre CO, [x, y, z], m (z down).", **_D)
    cb: tuple[float, float, float] = _p((0.0, 0.0, 0.0), "cb_m", "Centre of buoyancy from the "
                                        "hull centre CO, [x, y, z], m.", **_D)
    mass: float | None = _p(None, "mass_kg", "Mass, kg (none: the hull's displaced water).")
    inertia: tuple[float, float, float] | None = _p(
        None, "inertia_kgm2", "[Ix, Iy, Iz] about the CG, kg m^2 (none: the spheroid's).")
    buoyancy: float | None = _p(None, "buoyancy_n", "Buoyancy, N (none: the weight).")
    roll_added_inertia_ratio: float = _p(0.3, "roll_added_inertia_ratio", "Added inertia in "
                                         "roll A44 / Ix (dimensionless).", **_N)
    axial_drag_coefficient: float = _p(0.42, "axial_drag_coefficient", "Axial drag "
                                       "coefficient on the frontal area (dimensionless).", **_N)
    oswald_efficiency: float = _p(0.7, "oswald_efficiency", "Oswald efficiency of the hull's "
                                  "induced drag (dimensionless).", hi=1.0)
    crossflow_drag_coefficient: float = _p(1.1977288343558283, "crossflow_drag_coefficient",
                                           "2-D cross-flow drag coefficient (Hoerner at B/2T "
                                           "= 0.5; dimensionless).", **_N)
    crossflow_segments: int = _p(20, "crossflow_segments", "Cross-flow strips of L/n (PVS "
                                 "sums n + 1 of them; count).", lo=1, hi=1000, strict=False)
    surge_time_constant_s: float = _p(20.0, "surge_time_constant_s", "Linear surge damping "
                                      "time constant, s.")
    sway_time_constant_s: float = _p(20.0, "sway_time_constant_s", "Linear sway damping time "
                                     "constant, s.")
    heave_time_constant_s: float = _p(20.0, "heave_time_constant_s", "Linear heave damping "
                                      "time constant, s.")
    roll_damping_ratio: float = _p(0.3, "roll_damping_ratio", "Relative damping in roll.", **_N)
    pitch_damping_ratio: float = _p(0.8, "pitch_damping_ratio", "Relative damping in pitch.",
                                    **_N)
    yaw_damping_time_constant_s: float = _p(1.0, "yaw_damping_time_constant_s", "Linear yaw "
                                            "damping time constant, s.")
    fin_area: float = _p(0.00665, "fin_area_m2", "Area of one fin (two per rudder, two per "
                         "stern plane), m^2.")
    rudder_lift_slope: float = _p(0.5, "rudder_lift_slope_per_rad", "Rudder lift slope, 1/rad.",
                                  hi=100.0, strict=False)
    stern_lift_slope: float = _p(0.7, "stern_lift_slope_per_rad", "Stern-plane lift slope, "
                                 "1/rad.", hi=100.0, strict=False)
    fin_x: float | None = _p(None, "fin_x_m", "x of the fins from the CO, m (none: -L/2).", **_D)
    max_rudder: float = _p(math.radians(15.0), "max_rudder_deg", "Rudder limit, deg.", hi=90.0,
                           degrees=True)
    max_stern_plane: float = _p(math.radians(15.0), "max_stern_plane_deg", "Stern-plane limit, "
                                "deg.", hi=90.0, degrees=True)
    fin_time_constant_s: float = _p(0.1, "fin_time_constant_s", "Fin servo time constant, s.",
                                    hi=100.0)
    max_rpm: float = _p(1525.0, "max_rpm", "Propeller speed limit, rpm.")
    propeller_time_constant_s: float = _p(1.0, "propeller_time_constant_s", "Propeller time "
                                          "constant, s.", hi=100.0)
    propeller_diameter: float = _p(0.14, "propeller_diameter_m", "Propeller diameter, m.")
    thrust_deduction: float = _p(0.1, "thrust_deduction", "Thrust deduction number t.", hi=1.0,
                                 strict=False)
    advance_factor: float = _p(0.944, "advance_factor", "Advance speed / ground speed (1 - "
                               "wake fraction).", hi=1.0)
    advance_ratio_max: float = _p(0.6632, "advance_ratio_max", "Advance ratio at the end of "
                                  "the linearised KT, KQ curves.", hi=10.0)
    kt_0: float = _p(0.4566, "kt_0", "Thrust coefficient at Ja = 0.", **_N)
    kq_0: float = _p(0.07, "kq_0", "Torque coefficient at Ja = 0.", **_N)
    kt_max: float = _p(0.1798, "kt_max", "Thrust coefficient at advance_ratio_max.", **_N)
    kq_max: float = _p(0.0312, "kq_max", "Torque coefficient at advance_ratio_max.", **_N)
    roll_torque_factor: float = _p(0.1, "roll_torque_factor", "Share of the propeller torque "
                                   "that rolls the hull (PVS: 1/10).", hi=1.0, strict=False)
    max_step_s: float = _p(0.02, "max_step_s", "Longest RK4 step, s: dt_s is cut into "
                           "ceil(dt_s / this) equal steps (not PVS).", hi=0.1)

    def __post_init__(self) -> None:
        VehicleParams.__post_init__(self)
        if not self.diameter < self.length:
            raise ScenarioError(f"vehicle.diameter_m: must be < length_m ({self.length}), got "
                                f"{self.diameter}")


# -- the constants of the equations ------------------------------------------------------------

# scalar slots of the constants array
(K_RHO, K_L, K_DIAM, K_S, K_CD0, K_E, K_CD2D, K_NSEG, K_W, K_B, K_CG, K_CB, K_DLIN, K_AR,
 K_CLR, K_CLS, K_XF, K_DMAXR, K_DMAXS, K_NMAX, K_TDELTA, K_TN, K_DPROP, K_TPROP, K_WAKE,
 K_JMAX, K_KT0, K_KQ0, K_KTM, K_KQM, K_ROLLK) = (
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 13, 16, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33,
    34, 35, 36, 37, 38, 39)
N_CONST = 40


def _spheroid_added_mass(a: float, b: float) -> tuple[float, float, float]:
    """Lamb's k-factors ``(k1, k2, k')`` of a prolate spheroid with semi-axes ``a > b``."""
    e = math.sqrt(1.0 - (b / a) ** 2)
    log = math.log((1.0 + e) / (1.0 - e))
    alpha0 = (2.0 * (1.0 - e * e) / e**3) * (0.5 * log - e)
    beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e**3) * log
    k1 = alpha0 / (2.0 - alpha0)
    k2 = beta0 / (2.0 - beta0)
    d = beta0 - alpha0
    kp = e**4 * d / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * d))
    return k1, k2, kp


def model_matrices(p: Remus100Params) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(M_RB, M_A diagonal, M^-1, constants)`` of the equations, from the parameters.

    ``M_RB = H(r_g)^T diag(m, m, m, Ix, Iy, Iz) H(r_g)`` (the rigid body at the CO),
    ``M_A = diag(m k1, m k2, m k2, r44 Ix, k' Iy, k' Iy)``; the constants array holds the
    scalars the kernel reads (slots ``K_*``), the linear damping among them.
    """
    a, b = p.length / 2.0, p.diameter / 2.0
    m = p.mass if p.mass is not None else 4.0 / 3.0 * math.pi * p.water_density * a * b * b
    ix, iy, iz = p.inertia if p.inertia is not None else (
        0.4 * m * b * b, 0.2 * m * (a * a + b * b), 0.2 * m * (a * a + b * b))
    rg = np.asarray(p.cg, dtype=np.float64)
    skew = np.array([[0.0, -rg[2], rg[1]], [rg[2], 0.0, -rg[0]], [-rg[1], rg[0], 0.0]])
    h = np.eye(6)
    h[:3, 3:] = skew.T
    mrb = h.T @ np.diag([m, m, m, ix, iy, iz]) @ h
    k1, k2, kp = _spheroid_added_mass(a, b)
    ma = np.array([m * k1, m * k2, m * k2, p.roll_added_inertia_ratio * ix, kp * iy, kp * iy])
    mtot = mrb + np.diag(ma)
    weight = m * p.gravity
    buoy = p.buoyancy if p.buoyancy is not None else weight
    zgb = p.cg[2] - p.cb[2]
    w_roll = math.sqrt(max(weight * zgb, 0.0) / mtot[3, 3])
    w_pitch = math.sqrt(max(weight * zgb, 0.0) / mtot[4, 4])
    c = np.zeros(N_CONST)
    area = p.planform_fraction * p.length * p.diameter
    c[K_RHO], c[K_L], c[K_DIAM], c[K_S] = p.water_density, p.length, p.diameter, area
    c[K_CD0] = p.axial_drag_coefficient * math.pi * b * b / area
    c[K_E], c[K_CD2D], c[K_NSEG] = p.oswald_efficiency, p.crossflow_drag_coefficient, \
        p.crossflow_segments
    c[K_W], c[K_B] = weight, buoy
    c[K_CG:K_CG + 3], c[K_CB:K_CB + 3] = p.cg, p.cb
    c[K_DLIN:K_DLIN + 6] = (
        mtot[0, 0] / p.surge_time_constant_s, mtot[1, 1] / p.sway_time_constant_s,
        mtot[2, 2] / p.heave_time_constant_s, mtot[3, 3] * 2.0 * p.roll_damping_ratio * w_roll,
        mtot[4, 4] * 2.0 * p.pitch_damping_ratio * w_pitch,
        mtot[5, 5] / p.yaw_damping_time_constant_s)
    c[K_AR] = 2.0 * p.fin_area
    c[K_CLR], c[K_CLS] = p.rudder_lift_slope, p.stern_lift_slope
    c[K_XF] = p.fin_x if p.fin_x is not None else -a
    c[K_DMAXR], c[K_DMAXS], c[K_NMAX] = p.max_rudder, p.max_stern_plane, p.max_rpm
    c[K_TDELTA], c[K_TN] = p.fin_time_constant_s, p.propeller_time_constant_s
    c[K_DPROP], c[K_TPROP], c[K_WAKE] = p.propeller_diameter, p.thrust_deduction, \
        p.advance_factor
    c[K_JMAX], c[K_KT0], c[K_KQ0] = p.advance_ratio_max, p.kt_0, p.kq_0
    c[K_KTM], c[K_KQM], c[K_ROLLK] = p.kt_max, p.kq_max, p.roll_torque_factor
    return mrb, ma, np.asarray(np.linalg.inv(mtot), dtype=np.float64), c


# -- the kernel ---------------------------------------------------------------------------------

# state layout: position (3), unit quaternion body -> NED [w, x, y, z] (4), nu over ground
# (6), fins and propeller (3), the current of the last step, NED (3)
S_POS, S_QUAT, S_NU, S_ACT, S_CUR, N_STATE = 0, 3, 7, 13, 16, 19


@njit(cache=True, inline="always")
def _sat(x: float, lim: float) -> float:  # pragma: no cover - compiled
    return lim if x > lim else (-lim if x < -lim else x)


# Long on purpose: the right-hand side of the 6-DOF model in one compiled function (current,
# propeller, Coriolis, damping, hull lift and cross-flow drag, restoring forces, fins, actuator
# and quaternion kinematics), read top to bottom in the order of PVS's dynamics(); split up, the
# intermediate quantities would travel through arguments on the innermost path of the model.
@njit(cache=True)
def remus100_rhs(
    s: FloatArray, cmd: FloatArray, mrb: FloatArray, ma: FloatArray, minv: FloatArray,
    c: FloatArray, out: FloatArray, work: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Time derivative of state ``s`` (19,) under the command ``cmd`` (3,) into ``out`` (19,).

    ``cmd`` = rudder and stern-plane angles (rad) and propeller speed (rpm) commanded; the
    current is ``s[16:19]`` (NED, m/s). The constants come from :func:`model_matrices`;
    ``work`` is scratch space, (5, 6).
    """
    qw, qx, qy, qz = s[3], s[4], s[5], s[6]
    # rotation body -> NED
    r00, r01, r02 = 1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qw * qz), 2.0 * (
        qx * qz + qw * qy)
    r10, r11, r12 = 2.0 * (qx * qy + qw * qz), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (
        qy * qz - qw * qx)
    r20, r21, r22 = 2.0 * (qx * qz - qw * qy), 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (
        qx * qx + qy * qy)
    psi = math.atan2(r10, r00)
    nu = s[7:13]
    # the current in body axes (heading only, as PVS) and its derivative
    cp, sp = math.cos(psi), math.sin(psi)
    u_c, v_c = s[16] * cp + s[17] * sp, -s[16] * sp + s[17] * cp
    nur, dl, g, tau, cn = work[0], work[1], work[2], work[3], work[4]
    for i in range(3, 6):
        nur[i] = nu[i]
    nur[0], nur[1], nur[2] = nu[0] - u_c, nu[1] - v_c, nu[2] - s[18]
    alpha = math.atan2(nur[2], nur[0])
    speed = math.sqrt(nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2])
    u_r = math.sqrt(nur[0] * nur[0] + nur[1] * nur[1] + nur[2] * nur[2])
    dr, ds, n = _sat(s[13], c[K_DMAXR]), _sat(s[14], c[K_DMAXS]), _sat(s[15], c[K_NMAX])
    # propeller (linearised KT, KQ in the advance ratio)
    rho, dp, n_rps = c[K_RHO], c[K_DPROP], n / 60.0
    if n_rps > 0.0:
        va = c[K_WAKE] * speed
        x_prop = rho * dp**4 * (c[K_KT0] * abs(n_rps) * n_rps
                                + (c[K_KTM] - c[K_KT0]) / c[K_JMAX] * (va / dp) * abs(n_rps))
        k_prop = rho * dp**5 * (c[K_KQ0] * abs(n_rps) * n_rps
                                + (c[K_KQM] - c[K_KQ0]) / c[K_JMAX] * (va / dp) * abs(n_rps))
    else:
        x_prop = rho * dp**4 * c[K_KT0] * abs(n_rps) * n_rps
        k_prop = rho * dp**5 * c[K_KQ0] * abs(n_rps) * n_rps
    # Coriolis and centripetal forces C(nu_r) nu_r (Fossen's m2c, written out): with
    # a = M11 nu1 + M12 nu2 and b = M21 nu1 + M22 nu2, C nu = [nu2 x a, nu1 x a + nu2 x b];
    # C_A's Munk moments and pitch terms (8 entries) are zeroed as PVS does
    ur, vr, wr, pr, qr, rr = nur[0], nur[1], nur[2], nur[3], nur[4], nur[5]
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += mrb[0, j] * nur[j]
        a1 += mrb[1, j] * nur[j]
        a2 += mrb[2, j] * nur[j]
        b0 += mrb[3, j] * nur[j]
        b1 += mrb[4, j] * nur[j]
        b2 += mrb[5, j] * nur[j]
    ca0, ca1, ca2 = ma[0] * ur, ma[1] * vr, ma[2] * wr
    cb0, cb1, cb2 = ma[3] * pr, ma[4] * qr, ma[5] * rr
    a0, a1, a2, b0, b1, b2 = a0 + ca0, a1 + ca1, a2 + ca2, b0 + cb0, b1 + cb1, b2 + cb2
    cn[0] = qr * a2 - rr * a1 - (ca2 * qr - ca1 * rr)
    cn[1] = rr * a0 - pr * a2 - ca0 * rr
    cn[2] = pr * a1 - qr * a0 + ca0 * qr
    cn[3] = vr * a2 - wr * a1 + qr * b2 - rr * b1
    cn[4] = wr * a0 - ur * a2 + rr * b0 - pr * b2 - (-ca2 * ur + ca0 * wr)
    cn[5] = ur * a1 - vr * a0 + pr * b1 - qr * b0 - (ca1 * ur - ca0 * vr)
    for i in range(6):
        dl[i] = c[K_DLIN + i]
    fade = math.exp(-3.0 * u_r)
    dl[0], dl[1] = dl[0] * fade, dl[1] * fade
    # lift and drag of the hull as a wing of span = diameter (Beard and McLain)
    span, area = c[K_DIAM], c[K_S]
    ar = span * span / area
    cl = math.pi * ar / (1.0 + math.sqrt(1.0 + (ar / 2.0) ** 2)) * alpha
    cd = c[K_CD0] + cl * cl / (math.pi * c[K_E] * ar)
    f_drag = 0.5 * rho * u_r * u_r * area * cd
    f_lift = 0.5 * rho * u_r * u_r * area * cl
    # cross-flow drag, strip theory (PVS: n + 1 strips of L / n from -L/2)
    length, nseg = c[K_L], int(c[K_NSEG])
    dx, x_l, y_h, n_h = length / nseg, -length / 2.0, 0.0, 0.0
    kcf = 0.5 * rho * c[K_DIAM] * c[K_CD2D]
    for _ in range(nseg + 1):
        vv = nur[1] + x_l * nur[5]
        ucf = abs(vv) * vv
        y_h -= kcf * ucf * dx
        n_h -= kcf * x_l * ucf * dx
        x_l += dx
    # restoring forces: k = R^T e_z, the down direction in body axes
    wgt, byc = c[K_W], c[K_B]
    kx, ky, kz = r20, r21, r22
    ax = c[K_CG] * wgt - c[K_CB] * byc
    ay = c[K_CG + 1] * wgt - c[K_CB + 1] * byc
    az = c[K_CG + 2] * wgt - c[K_CB + 2] * byc
    g[0], g[1], g[2] = -(wgt - byc) * kx, -(wgt - byc) * ky, -(wgt - byc) * kz
    g[3], g[4], g[5] = -(ay * kz - az * ky), -(az * kx - ax * kz), -(ax * ky - ay * kx)
    # fins
    u_rh2 = nur[0] * nur[0] + nur[1] * nur[1]
    u_rv2 = nur[0] * nur[0] + nur[2] * nur[2]
    kr, ks = 0.5 * rho * c[K_AR] * c[K_CLR], 0.5 * rho * c[K_AR] * c[K_CLS]
    y_r, z_s = -kr * u_rh2 * dr, -ks * u_rv2 * ds
    tau[0] = (1.0 - c[K_TPROP]) * x_prop - kr * u_rh2 * dr * dr - ks * u_rv2 * ds * ds
    tau[1], tau[2], tau[3] = y_r, z_s, k_prop * c[K_ROLLK]
    tau[4], tau[5] = -c[K_XF] * z_s, c[K_XF] * y_r
    tau[0] += math.cos(alpha) * (-f_drag) - math.sin(alpha) * (-f_lift)
    tau[2] += math.sin(alpha) * (-f_drag) + math.cos(alpha) * (-f_lift)
    tau[1] += y_h
    tau[5] += n_h
    for i in range(6):
        tau[i] = tau[i] - g[i] - dl[i] * nur[i] - cn[i]
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += minv[i, j] * tau[j]
        out[7 + i] = acc
    out[7] += nu[5] * v_c
    out[8] -= nu[5] * u_c
    # actuators: first-order lags of the saturated states
    out[13], out[14] = (cmd[0] - dr) / c[K_TDELTA], (cmd[1] - ds) / c[K_TDELTA]
    out[15] = (cmd[2] - n) / c[K_TN]
    # kinematics: position rate R nu, quaternion rate q * (0, omega) / 2
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    out[0] = r00 * u + r01 * v + r02 * w
    out[1] = r10 * u + r11 * v + r12 * w
    out[2] = r20 * u + r21 * v + r22 * w
    out[3] = 0.5 * (-qx * p - qy * q - qz * r)
    out[4] = 0.5 * (qw * p + qy * r - qz * q)
    out[5] = 0.5 * (qw * q + qz * p - qx * r)
    out[6] = 0.5 * (qw * r + qx * q - qy * p)
    out[16], out[17], out[18] = 0.0, 0.0, 0.0


@njit(cache=True)
def remus100_step(
    s: FloatArray, cmd: FloatArray, current: FloatArray, dt: float, max_step: float,
    mrb: FloatArray, ma: FloatArray, minv: FloatArray, c: FloatArray,
) -> FloatArray:  # pragma: no cover - compiled
    """The state ``dt`` later: classical RK4 in ``ceil(dt / max_step)`` equal steps.

    The current (NED, m/s) is held over the step; after each RK4 step the quaternion is
    normalised and the actuator states clipped to their limits.
    """
    x = s.copy()
    x[16], x[17], x[18] = current[0], current[1], current[2]
    n = int(math.ceil(dt / max_step - 1e-9))
    n = max(n, 1)
    h = dt / n
    k1 = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    k3 = np.empty(N_STATE)
    k4 = np.empty(N_STATE)
    tmp = np.empty(N_STATE)
    work = np.empty((5, 6))
    for _ in range(n):
        remus100_rhs(x, cmd, mrb, ma, minv, c, k1, work)
        for i in range(N_STATE):
            tmp[i] = x[i] + 0.5 * h * k1[i]
        remus100_rhs(tmp, cmd, mrb, ma, minv, c, k2, work)
        for i in range(N_STATE):
            tmp[i] = x[i] + 0.5 * h * k2[i]
        remus100_rhs(tmp, cmd, mrb, ma, minv, c, k3, work)
        for i in range(N_STATE):
            tmp[i] = x[i] + h * k3[i]
        remus100_rhs(tmp, cmd, mrb, ma, minv, c, k4, work)
        for i in range(N_STATE):
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        qn = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6])
        for i in range(3, 7):
            x[i] /= qn
        x[13] = _sat(x[13], c[K_DMAXR])
        x[14] = _sat(x[14], c[K_DMAXS])
        x[15] = _sat(x[15], c[K_NMAX])
    return x


@njit(cache=True)
def _navigation(s: FloatArray) -> tuple[float, float, float, float, float, float]:
    # pragma: no cover - compiled
    """``(phi, theta, psi, v_N, v_E, v_D)``: Euler angles (rad) and the velocity through the
    water (NED, m/s) of state ``s``."""
    w, x, y, z = s[3], s[4], s[5], s[6]
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    st = min(1.0, max(-1.0, 2.0 * (w * y - z * x)))
    theta = math.asin(st)
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    u, v, ww = s[7], s[8], s[9]
    vn = (1.0 - 2.0 * (y * y + z * z)) * u + 2.0 * (x * y - w * z) * v + 2.0 * (x * z + w * y) * ww
    ve = 2.0 * (x * y + w * z) * u + (1.0 - 2.0 * (x * x + z * z)) * v + 2.0 * (y * z - w * x) * ww
    vd = 2.0 * (x * z - w * y) * u + 2.0 * (y * z + w * x) * v + (1.0 - 2.0 * (x * x + y * y)) * ww
    return phi, theta, psi, vn - s[16], ve - s[17], vd - s[18]


# -- attitude helpers ---------------------------------------------------------------------------


def quaternion_from_euler(phi: float, theta: float, psi: float) -> FloatArray:
    """Unit quaternion ``[w, x, y, z]`` of the z-y-x Euler angles (rad), body -> NED."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def euler_from_quaternion(q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(phi, theta, psi)`` (rad) of unit quaternions ``q`` (..., 4); ``theta`` in
    [-pi/2, pi/2], ``psi`` in (-pi, pi]."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    phi = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    psi = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def rotation(q: FloatArray) -> FloatArray:
    """Rotation matrix body -> NED of the unit quaternion ``q`` (4,)."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def steady_rpm(p: Remus100Params, speed: float) -> float:
    """Propeller speed (rpm) of steady straight and level running at ``speed`` (m/s).

    The surge balance ``(1 - t) X_prop(n, U) = 1/2 rho U^2 S CD_0 + D_11 exp(-3 U) U`` is a
    quadratic in ``n`` (the roll that the propeller torque leaves is neglected: 1 deg).
    """
    _, _, _, c = model_matrices(p)
    u = float(speed)
    drag = 0.5 * c[K_RHO] * u * u * c[K_S] * c[K_CD0] + c[K_DLIN] * math.exp(-3.0 * u) * u
    k = (1.0 - c[K_TPROP]) * c[K_RHO] * c[K_DPROP] ** 4
    a2, a1 = k * c[K_KT0], k * (c[K_KTM] - c[K_KT0]) / c[K_JMAX] * (c[K_WAKE] * u / c[K_DPROP])
    return 60.0 * (-a1 + math.sqrt(a1 * a1 + 4.0 * a2 * drag)) / (2.0 * a2)


@VEHICLES.register("remus100")
class Remus100Vehicle:
    """Fossen's REMUS 100 AUV in 6 DOF (PVS), steered by fin and propeller autopilots.

    State (19,): position NED (m), attitude quaternion ``[w, x, y, z]``, ``nu = [u, v, w, p, q,
    r]`` over ground in body axes (m/s, rad/s), rudder and stern plane (rad), propeller (rpm),
    and the current of the last step (NED, m/s). Command ``(delta_r, delta_s, n)``. In a 2-D
    scene the model still moves in 6 DOF (the pitch autopilot holds it level) and reports
    the horizontal plane.
    """

    name: ClassVar[str] = "remus100"
    Params: ClassVar[type[VehicleParams]] = Remus100Params
    follows_flow: ClassVar[bool] = False

    def __init__(self, params: VehicleParams, dims: int = 3) -> None:
        if not isinstance(params, Remus100Params):
            base = {f: getattr(params, f) for f in VehicleParams.__dataclass_fields__}
            params = Remus100Params(**base)
        self.params: Remus100Params = params
        self.dims = dims
        self._mrb, self._ma, self._minv, self._c = model_matrices(params)
        self.rpm_cruise = steady_rpm(params, params.speed_mps)
        if self.rpm_cruise > params.max_rpm:
            raise ScenarioError(f"vehicle.speed_mps: must be reachable below max_rpm "
                                f"({params.max_rpm:g}), needs {self.rpm_cruise:.0f} rpm at "
                                f"{params.speed_mps:g} m/s")
        self._zero = np.zeros(3)
        self._cur = np.zeros(3)  # the current and the command of a step, reused every step
        self._cmd = np.zeros(3)

    def initial_state(self, position: Any, heading: float, pitch: float) -> FloatArray:
        """At the pose, running straight at the cruise speed with the propeller at its rpm."""
        s = np.zeros(N_STATE)
        p = np.asarray(position, dtype=np.float64)
        s[: p.shape[0]] = p
        s[S_QUAT:S_QUAT + 4] = quaternion_from_euler(0.0, pitch if self.dims == 3 else 0.0,
                                                     heading)
        s[S_NU] = self.params.speed_mps
        s[S_ACT + 2] = self.rpm_cruise
        return s

    def navigation(self, state: FloatArray) -> Navigation:
        """Position, velocity through the water (NED), Euler heading and pitch, body rates."""
        d = self.dims
        _, theta, psi, vn, ve, vd = _navigation(state)
        vel = np.array([vn, ve, vd])[:d]
        return Navigation(
            position=state[:d], velocity=vel, heading=psi, pitch=theta if d == 3 else 0.0,
            yaw_rate=float(state[S_NU + 5]), pitch_rate=float(state[S_NU + 4]),
            speed=self.params.speed_mps,
        )

    def step(self, state: FloatArray, command: Any, dt: float,
             current: FloatArray | None) -> FloatArray:
        """:func:`remus100_step` under ``command = (delta_r, delta_s, n)`` in ``current``."""
        cur = self._zero
        if current is not None:  # the kernel reads both buffers and keeps neither
            cur = self._cur
            cur.fill(0.0)
            cur[: len(current)] = current
        cmd = self._cmd
        cmd[0], cmd[1], cmd[2] = command[0], command[1], command[2]
        return remus100_step(state, cmd, cur, float(dt), self.params.max_step_s, self._mrb,
                             self._ma, self._minv, self._c)

    def controller(self, tracker: TrackerConfig, dt: float) -> FinController:
        """Heading, pitch and speed autopilots with ``tracker.autopilot``'s gains."""
        p = self.params
        plant = AutopilotPlant(
            max_rudder=p.max_rudder, max_stern_plane=p.max_stern_plane, max_rpm=p.max_rpm,
            rpm_per_mps=self.rpm_cruise / p.speed_mps, speed_mps=p.speed_mps,
            max_yaw_rate=p.max_yaw_rate, max_pitch=p.max_pitch,
            max_pitch_rate=p.max_pitch_rate, yaw_time_constant_s=p.yaw_time_constant_s,
        )
        return FinController(FinAutopilot(tracker.autopilot, plant, dt, dims=self.dims))

    def poses(self, states: FloatArray) -> Poses:
        """Positions, Euler heading and pitch, body yaw and pitch rates."""
        _, theta, psi = euler_from_quaternion(states[:, S_QUAT:S_QUAT + 4])
        return Poses(states[:, : self.dims].copy(), psi, theta if self.dims == 3 else
                     np.zeros(len(states)), states[:, S_NU + 5].copy(),
                     states[:, S_NU + 4].copy())

    def columns(self, states: FloatArray) -> dict[str, FloatArray]:
        """Roll, body velocities over ground, fins (deg) and rpm."""
        phi, _, _ = euler_from_quaternion(states[:, S_QUAT:S_QUAT + 4])
        nu, act = states[:, S_NU:S_NU + 6], states[:, S_ACT:S_ACT + 3]
        return {
            "phi_deg": np.degrees(phi), "u_mps": nu[:, 0].copy(), "v_mps": nu[:, 1].copy(),
            "w_mps": nu[:, 2].copy(), "p_dps": np.degrees(nu[:, 3]),
            "delta_r_deg": np.degrees(act[:, 0]), "delta_s_deg": np.degrees(act[:, 1]),
            "rpm": act[:, 2].copy(),
        }
