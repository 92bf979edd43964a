"""A forward-looking sonar: beams in a fan, returns from the surfaces they meet.

The fan spans ``horizontal_fov`` by ``vertical_fov`` about the vehicle's nose (body frame: x
forward, y starboard, z down), with a beam every ``horizontal_resolution`` across and a row of
beams every ``vertical_resolution`` up and down (one row in 2-D). Every ``1 / update_rate_hz``
seconds it pings: each beam returns the point where it first meets a true envelope within
``range_m`` (what lies behind a nearer surface is not seen), detected with a probability that
falls from ``detection_probability`` near the sonar to ``far_detection_probability`` at
``range_m`` (quadratically in range), with Gaussian noise of ``range_noise_m`` on its range and
``bearing_noise`` on each of its angles; and ``clutter_per_ping`` false returns on average
(Poisson) fall anywhere in the fan, uniform in range and angle. Every draw comes from the
episode's generator.

The defaults are those of a Blueprint Subsea Oculus M750d in its 750 kHz mode, or a Tritech
Gemini 720is: a 130 deg x 20 deg fan, beams about 1 deg apart, range resolution of a few mm
(the noise here is larger: an object's surface is rough), 10 pings a second; their 120 m
range is cut to 60 m, where small objects are still seen reliably. Those are imaging sonars
that do not resolve the elevation within their 20 deg; the rows here (2.5 deg apart) give it,
as a 3-D forward-looking sonar (or a pair of them, tilted) does.

Examples
--------
>>> from fluidnav.obstacles import sphere
>>> from fluidnav.sim.world import World
>>> from fluidnav.vehicles import Navigation
>>> world = World([sphere((30.0, 0.0, 10.0), 3.0, id="rock")], 3)
>>> nav = Navigation(np.array([0.0, 0.0, 10.0]), np.array([1.5, 0.0, 0.0]), 0.0, 0.0,
...                  0.0, 0.0, 1.5)
>>> fan = Fan(SonarConfig(clutter_per_ping=0.0), 3)
>>> ping = fan.ping(world, nav, 0.0, np.random.default_rng(1))
>>> bool(np.all(ping.obstacle == 0)), bool(np.all(ping.body[:, 0] > 26.0))
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..errors import ScenarioError
from ..geometry import FloatArray, rotation_matrix, rotation_matrix_2d
from .base import SensorParams, WorldView
from .config import PerceptionConfig
from .raycast import cast_rays
from .tracks import View

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicles.base import Navigation

__all__ = ["SonarConfig", "Fan", "Ping"]


def _deg(key: str, doc: str, default_deg: float, **bounds: float) -> Any:
    return field(default=math.radians(default_deg), metadata={
        "file_key": key, "doc": doc, "degrees": True, **bounds})


def _num(doc: str, default: float, **bounds: float) -> Any:
    return field(default=default, metadata={"doc": doc, **bounds})


@dataclass(frozen=True, slots=True, kw_only=True)
class SonarConfig(SensorParams):
    """A forward-looking sonar and the perception behind it (``sensor.model: sonar``).

    Angles in rad (degrees in files); see the module's docstring for what each does and
    which real sonars the defaults resemble.
    """

    model: str = "sonar"
    horizontal_fov: float = _deg(
        "horizontal_fov_deg", "Width of the fan, deg.", 130.0, gt=0, le=360)
    vertical_fov: float = _deg(
        "vertical_fov_deg", "Height of the fan, deg (3-D only).", 20.0, ge=0, lt=180)
    horizontal_resolution: float = _deg(
        "horizontal_resolution_deg", "Spacing of the beams across the fan, deg.", 1.0,
        gt=0, le=90)
    vertical_resolution: float = _deg(
        "vertical_resolution_deg", "Spacing of the rows of beams up the fan, deg.", 2.5,
        gt=0, le=90)
    update_rate_hz: float = _num(
        "Pings per second, Hz.", 10.0, gt=0, le=1000)
    range_noise_m: float = _num(
        "Standard deviation of a return's range, m.", 0.05, ge=0, le=100)
    bearing_noise: float = _deg(
        "bearing_noise_deg", "Standard deviation of each of a return's angles, deg.", 0.5,
        ge=0, le=90)
    detection_probability: float = _num(
        "Probability that a beam meeting a surface near the sonar returns it.", 0.95,
        ge=0, le=1)
    far_detection_probability: float = _num(
        "The same at range_m (it falls quadratically with range in between).", 0.6,
        ge=0, le=1)
    clutter_per_ping: float = _num(
        "Mean number of false returns per ping (Poisson), anywhere in the fan.", 5.0,
        ge=0, le=1e5)
    perception: PerceptionConfig = field(
        default_factory=PerceptionConfig, metadata={
            "doc": "How the returns become tracked objects (clustering, association, "
                   "filtering, confirmation and deletion, planning margins)."})

    def __post_init__(self) -> None:
        SensorParams.__post_init__(self)
        for name in ("horizontal_fov", "horizontal_resolution", "vertical_resolution",
                     "update_rate_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ScenarioError(f"sensor.{name}: must be > 0, got {v}")
        for name in ("detection_probability", "far_detection_probability"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ScenarioError(f"sensor.{name}: must be in [0, 1], got {v}")

    @property
    def period_s(self) -> float:
        """Time between pings, s."""
        return 1.0 / self.update_rate_hz


class Ping(NamedTuple):
    """The returns of one ping (``n`` of them).

    Attributes
    ----------
    t : float, s
    body : (n, D) m, in the body frame at the ping
    world : (n, D) m, in the world frame
    ranges : (n,) m
    ia, ie : (n,) int, the beam across and the row of each return
    var : (n,) m^2, the variance of each component of a return's position
    obstacle : (n,) int, the obstacle (index in the scenario) each return came from, -1 for
        clutter: the truth, for the record only
    """

    t: float
    body: FloatArray
    world: FloatArray
    ranges: FloatArray
    ia: np.ndarray
    ie: np.ndarray
    var: FloatArray
    obstacle: np.ndarray


class Fan:
    """The beams of a sonar and what one ping of them returns.

    Parameters
    ----------
    config : SonarConfig
    dims : int
        2 or 3 (one row of beams in 2-D).
    """

    def __init__(self, config: SonarConfig, dims: int) -> None:
        self.config = config
        self.dims = dims
        h = config.horizontal_fov
        self.n_az = max(2, int(round(h / config.horizontal_resolution)) + 1)
        self.az = np.linspace(-0.5 * h, 0.5 * h, self.n_az)
        self.az_step = h / (self.n_az - 1)
        v = config.vertical_fov if dims == 3 else 0.0
        if dims == 3 and v > 0.0:
            self.n_el = max(2, int(round(v / config.vertical_resolution)) + 1)
            self.el = np.linspace(-0.5 * v, 0.5 * v, self.n_el)
            self.el_step = v / (self.n_el - 1)
        else:
            self.n_el, self.el, self.el_step = 1, np.zeros(1), config.vertical_resolution
        self.half_h, self.half_v = 0.5 * h, 0.5 * v
        el, az = np.meshgrid(self.el, self.az, indexing="ij")  # beam b = ie * n_az + ia
        self.beam_az, self.beam_el = az.ravel(), el.ravel()
        self.dirs = _directions(self.beam_az, self.beam_el, dims)

    def rotation(self, nav: Navigation) -> FloatArray:
        """Body to world at ``nav`` (no roll)."""
        if self.dims == 3:
            return rotation_matrix(nav.heading, nav.pitch, 0.0)
        return rotation_matrix_2d(nav.heading)

    def view(self, nav: Navigation) -> View:
        """Where this fan looks from at ``nav``, for the tracker."""
        c = self.config
        return View(np.asarray(nav.position, dtype=np.float64), self.rotation(nav),
                    self.half_h, self.half_v, c.range_m, self.az_step, self.el_step,
                    self.n_az, self.n_el)

    def ping(self, world: WorldView, nav: Navigation, t: float,
             rng: np.random.Generator) -> Ping:
        """The returns of a ping at ``t`` from the vehicle at ``nav``."""
        c = self.config
        d = self.dims
        p = np.asarray(nav.position, dtype=np.float64)
        rot = self.rotation(nav)
        idx = world.within(p, t, c.range_m)
        n_rays = self.dirs.shape[0]
        if idx.size:
            rows = world.true_set(idx, t).data
            bound = np.linalg.norm(rows[:, 3 : 3 + d], axis=1)  # the box of the semi-axes
            r, k = cast_rays(p, self.dirs @ rot.T, rows, bound, c.range_m)
        else:
            r, k = np.full(n_rays, math.inf), np.full(n_rays, -1, dtype=np.int64)
        u = rng.random(n_rays)
        hit = np.isfinite(r)
        frac = np.where(hit, r, 0.0) / c.range_m
        pd = c.detection_probability + (c.far_detection_probability
                                        - c.detection_probability) * frac**2
        beams = np.flatnonzero(hit & (u < pd))
        m = beams.size
        noise = rng.standard_normal((m, d))
        rr = r[beams] + c.range_noise_m * noise[:, 0]
        az = self.beam_az[beams] + c.bearing_noise * noise[:, 1]
        el = (self.beam_el[beams] + c.bearing_noise * noise[:, 2]) if d == 3 else np.zeros(m)
        label = idx[k[beams]] if m else np.zeros(0, dtype=np.int64)
        n_c = int(rng.poisson(c.clutter_per_ping)) if c.clutter_per_ping > 0 else 0
        if n_c:
            rc = rng.uniform(1.0, c.range_m, n_c)
            azc = rng.uniform(-self.half_h, self.half_h, n_c)
            elc = rng.uniform(-self.half_v, self.half_v, n_c) if d == 3 else np.zeros(n_c)
            rr = np.concatenate([rr, rc])
            az = np.concatenate([az, azc])
            el = np.concatenate([el, elc])
            label = np.concatenate([label, np.full(n_c, -1, dtype=np.int64)])
        rr = np.maximum(rr, 0.0)
        body = rr[:, None] * _directions(az, el, d)
        ia = np.clip(np.rint((az + self.half_h) / self.az_step), 0, self.n_az - 1)
        ie = np.clip(np.rint((el + self.half_v) / self.el_step), 0, self.n_el - 1)
        var = c.range_noise_m**2 + (rr * c.bearing_noise) ** 2
        return Ping(t, body, p + body @ rot.T, rr, ia.astype(np.int64), ie.astype(np.int64),
                    var, label)


def _directions(az: FloatArray, el: FloatArray, dims: int) -> FloatArray:
    """Unit vectors (body frame) at azimuths ``az`` (to starboard) and elevations ``el`` (up)."""
    if dims == 2:
        return np.stack([np.cos(az), np.sin(az)], axis=1)
    ce = np.cos(el)
    return np.stack([ce * np.cos(az), ce * np.sin(az), -np.sin(el)], axis=1)
