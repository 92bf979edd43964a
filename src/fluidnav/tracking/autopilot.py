"""Fin and propeller autopilots: heading -> rudder, pitch -> stern planes, speed -> rpm.

A hydrodynamic vehicle (Fossen's REMUS 100, :mod:`fluidnav.vehicles.remus100`) is not steered
by rate commands but by its fins and propeller. :class:`FinAutopilot` closes three loops every
control period ``dt``:

- heading, cascaded: the yaw-rate command ``r_c = sat(k_h wrap(psi_d - psi), r_max)`` (the
  planner's turn-rate limit), followed by ``r_d`` slewing at most ``r_max / T_yaw`` per
  second (a heading command that jumps, as a planner's may from one cycle to the next, does
  not throw the rudder from one stop to the other), then the rudder ``delta_r = sat(k_ff r_d +
  k_r (r_d - r) + k_ri int(r_d - r), delta_max)``; ``delta_r > 0`` turns to starboard;
- pitch, the PID of Fossen's ``depthHeadingAutopilot`` (PVS) without its depth loop (the line of
  sight turns the depth error into the pitch command): ``delta_s = sat(k_p (theta - theta_r) +
  k_d q + k_i int(theta - theta_r), delta_max)``, where the reference ``theta_r`` follows the
  command ``theta_d`` (within the pitch limit) at most at the pitch-rate limit ``q_max``;
  ``delta_s > 0`` pitches the bow down;
- speed: ``n = sat(n_ff(U_d) + k_u (U_d - U) + k_ui int(U_d - U), 0, n_max)`` with the
  feed-forward ``n_ff = U_d x rpm_per_mps`` (the model's own steady speed per rpm), ``U`` the
  speed through the water.

Every integrator stops while its actuator is saturated in the direction of its error (anti
windup). This room knows nothing of the model: the vehicle hands its limits and its steady
speed per rpm in an :class:`AutopilotPlant`.

Examples
--------
>>> import math
>>> plant = AutopilotPlant(max_rudder=math.radians(15), max_stern_plane=math.radians(15),
...                        max_rpm=1525.0, rpm_per_mps=597.0, speed_mps=2.5,
...                        max_yaw_rate=math.radians(7), max_pitch=math.radians(20),
...                        max_pitch_rate=math.radians(4), yaw_time_constant_s=1.0)
>>> ap = FinAutopilot(AutopilotGains(), plant, dt=0.02)
>>> for _ in range(60):  # the yaw-rate reference slews up to the limit in 1 s
...     dr, ds, n = ap.step(0.0, 0.0, 0.0, 0.0, 2.5, math.radians(90.0), 0.0)
>>> round(math.degrees(dr), 1), round(ds, 6), round(n, 1)
(15.0, 0.0, 1492.5)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from ..errors import PlannerError
from ..geometry import FloatArray

__all__ = ["AutopilotGains", "AutopilotPlant", "FinAutopilot", "FinController", "autopilot_step"]


def _g(default: float, key: str, doc: str) -> Any:
    return field(default=default, metadata={"file_key": key, "doc": doc, "ge": 0, "le": 1e5})


@dataclass(frozen=True, slots=True, kw_only=True)
class AutopilotGains:
    """Gains of :class:`FinAutopilot` (``tracker.autopilot`` in a scenario file).

    The pitch gains are PVS's ``depthHeadingAutopilot`` (``Kp_theta = 5``, ``Kd_theta = 2``,
    ``Ki_theta = 0.3``); the heading and speed gains were tuned on the REMUS 100 model
    (``tests/test_remus100.py`` pins their step responses): a 90 deg heading step turns at
    the yaw-rate limit and settles within 2 deg without overshooting by more than 3 deg.
    """

    heading_gain: float = _g(0.6, "heading_gain_per_s", "Yaw-rate command per heading error, "
                             "1/s.")
    yaw_rate_feedforward: float = _g(1.6, "yaw_rate_feedforward_s", "Rudder per commanded "
                                     "yaw rate (rad per rad/s), s.")
    yaw_rate_gain: float = _g(3.0, "yaw_rate_gain_s", "Rudder per yaw-rate error (rad per "
                              "rad/s), s.")
    yaw_rate_integral: float = _g(1.0, "yaw_rate_integral", "Rudder per integrated yaw-rate "
                                  "error (rad per rad; dimensionless).")
    pitch_gain: float = _g(5.0, "pitch_gain", "Stern plane per pitch error (rad per rad; PVS "
                           "Kp_theta).")
    pitch_rate_gain: float = _g(2.0, "pitch_rate_gain_s", "Stern plane per pitch rate (rad per "
                                "rad/s; PVS Kd_theta), s.")
    pitch_integral: float = _g(0.3, "pitch_integral_per_s", "Stern plane per integrated pitch "
                               "error (rad per rad s; PVS Ki_theta), 1/s.")
    speed_gain: float = _g(300.0, "speed_gain_rpm_per_mps", "Propeller speed per speed error, "
                           "rpm per m/s.")
    speed_integral: float = _g(60.0, "speed_integral_rpm_per_m", "Propeller speed per "
                               "integrated speed error, rpm per m.")


@dataclass(frozen=True, slots=True, kw_only=True)
class AutopilotPlant:
    """What the autopilots know of the vehicle: its actuator limits and its cruise.

    Angles in rad, rates in rad/s, ``rpm_per_mps`` the propeller speed that holds each m/s of
    steady straight running.
    """

    max_rudder: float
    max_stern_plane: float
    max_rpm: float
    rpm_per_mps: float
    speed_mps: float
    max_yaw_rate: float
    max_pitch: float
    max_pitch_rate: float
    yaw_time_constant_s: float


@njit(cache=True, inline="always")
def _sat(x: float, lim: float) -> float:  # pragma: no cover - compiled
    return lim if x > lim else (-lim if x < -lim else x)


@njit(cache=True, inline="always")
def _wrap(a: float) -> float:  # pragma: no cover - compiled
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# gains and plant in one array, in this order (what autopilot_step reads)
_K_NAMES = ("heading_gain", "yaw_rate_feedforward", "yaw_rate_gain", "yaw_rate_integral",
            "pitch_gain", "pitch_rate_gain", "pitch_integral", "speed_gain", "speed_integral",
            "max_rudder", "max_stern_plane", "max_rpm", "rpm_per_mps", "speed_mps",
            "max_yaw_rate", "max_pitch", "max_pitch_rate", "yaw_time_constant_s")
_K_DT, _K_DIMS, N_K = 18, 19, 20
# the state: the three integrators, the two references and whether they are set
A_IR, A_ITH, A_IU, A_RREF, A_THREF, A_SET, N_A = 0, 1, 2, 3, 4, 5, 6


# Long on purpose: the three loops of one control step, compiled as one call (the 50 Hz path
# of a hydrodynamic vehicle; the episode's compiled steps call it too).
@njit(cache=True)
def autopilot_step(k: FloatArray, st: FloatArray, psi: float, theta: float, r: float, q: float,
                   speed: float, psi_d: float, theta_d: float
                   ) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """:meth:`FinAutopilot.step` on the gains and plant ``k`` (``N_K``) and the state ``st``
    (``N_A``, updated in place): ``(delta_r, delta_s, n)``."""
    dt = k[_K_DT]
    if st[A_SET] == 0.0:
        st[A_RREF], st[A_THREF], st[A_SET] = r, theta, 1.0
    r_c = _sat(k[0] * _wrap(psi_d - psi), k[14])
    r_d = st[A_RREF] + _sat(r_c - st[A_RREF], k[14] / k[17] * dt)
    st[A_RREF] = r_d
    e_r = r_d - r
    rud = k[1] * r_d + k[2] * e_r
    rudder = _sat(rud + k[3] * st[A_IR], k[9])
    if abs(rudder) < k[9] or e_r * rudder < 0.0:
        st[A_IR] += e_r * dt
    theta_c = _sat(theta_d, k[15]) if k[_K_DIMS] == 3.0 else 0.0
    theta_r = st[A_THREF] + _sat(theta_c - st[A_THREF], k[16] * dt)
    st[A_THREF] = theta_r
    e_th = _wrap(theta - theta_r)
    sp = k[4] * e_th + k[5] * q
    stern = _sat(sp + k[6] * st[A_ITH], k[10])
    if abs(stern) < k[10] or e_th * stern < 0.0:
        st[A_ITH] += e_th * dt
    e_u = k[13] - speed
    n_ff = k[12] * k[13]
    rpm = n_ff + k[7] * e_u + k[8] * st[A_IU]
    n = 0.0 if rpm < 0.0 else rpm  # Python's min(max(rpm, 0), max_rpm), tie for tie
    n = k[11] if k[11] < n else n
    if (0.0 < rpm < k[11]) or (rpm >= k[11] and e_u < 0.0) or (rpm <= 0.0 and e_u > 0.0):
        st[A_IU] += e_u * dt
    return rudder, stern, n


class FinAutopilot:
    """Heading, pitch and speed autopilots (module docstring), stepped every ``dt`` s.

    Parameters
    ----------
    gains : AutopilotGains
    plant : AutopilotPlant
    dt : float
        Control period, s.
    dims : int
        3, or 2 (the pitch is then held at 0).
    """

    def __init__(self, gains: AutopilotGains, plant: AutopilotPlant, dt: float,
                 dims: int = 3) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise PlannerError(f"autopilot.dt: must be finite and > 0, got {dt}")
        self.gains = gains
        self.plant = plant
        self.dt = float(dt)
        self.dims = dims
        self.k = np.array([float(getattr(gains if hasattr(gains, n) else plant, n))
                           for n in _K_NAMES] + [self.dt, float(dims)])
        """The gains, the plant and the period as :func:`autopilot_step` reads them."""
        self.state = np.zeros(N_A)
        """The integrators and references (:func:`autopilot_step`'s ``st``)."""

    def reset(self) -> None:
        """Empty the integrators; the references start from the vehicle's state."""
        self.state[:] = 0.0

    def step(self, psi: float, theta: float, r: float, q: float, speed: float, psi_d: float,
             theta_d: float) -> tuple[float, float, float]:
        """``(delta_r, delta_s, n)``: fin angles (rad) and propeller speed (rpm), within the
        plant's limits, for the next ``dt``."""
        return autopilot_step(self.k, self.state, psi, theta, r, q, speed, psi_d, theta_d)


class FinController:
    """:class:`FinAutopilot` behind the vehicles' controller protocol: the desired heading
    and pitch and the navigation in, ``(delta_r, delta_s, n)`` (rad, rad, rpm) out. The speed
    fed back is that through the water (``|nav.velocity|``)."""

    def __init__(self, autopilot: FinAutopilot) -> None:
        self.autopilot = autopilot

    def reset(self) -> None:
        """Empty the autopilots' integrators."""
        self.autopilot.reset()

    def step(self, nav: Any, psi_d: float, theta_d: float,
             command: Any) -> tuple[float, float, float]:
        """Fin angles and rpm towards ``psi_d``, ``theta_d`` at the cruise speed."""
        v = nav.velocity
        speed = math.sqrt(float(v @ v))
        return self.autopilot.step(nav.heading, nav.pitch, nav.yaw_rate, nav.pitch_rate, speed,
                                   psi_d, theta_d)
