"""The standard underwater suite: twelve categories of episodes, in 3-D and in the plane.

Every episode is a scenario file (schema version 1, as a dict) drawn from its own seeded
stream, ``numpy.random.default_rng([seed, version, category, dims, index])``: the same suite
version, seed and episode id give the same scenario everywhere, whatever else is generated.
Each is a straight transit of 90 to 110 m (at 30 m depth in 3-D, inside depth limits 5 to
80 m) with the obstacles of its category placed on or beside the track; moving obstacles are
aimed at a point of the track at about the time the vehicle gets there, so that a vehicle
that does not avoid would mostly hit them.

**Feasible by construction**: a draw is kept only when a witness exists
(:func:`fluidnav.bench.witness.find_witness`): a manoeuvre the vehicle itself can fly within
its rate and pitch limits and lags, in the current, that reaches the goal within 60 % of the
time limit while keeping the planning margin (1 m) from every obstacle at every instant and
that reacts only after the first obstacle in its way could have been sensed. Otherwise the
episode is drawn again from the same stream. The witness is named in the description.

The categories (``CATEGORIES``): ``static-sparse`` (3 to 6 rocks, pillars, boxes and
ellipsoids near the track), ``static-dense`` (10 to 20 smaller ones), ``standing-point`` (one
obstacle centred exactly on the track, the flow's standing point), ``narrow-gap`` (a 4 to 8 m
gap between the envelopes of two large obstacles on the track), ``overlapping`` (two or three
obstacles merged into one concave blob), ``crossing``, ``head-on``, ``overtaking`` (a slower
vessel ahead), ``sudden`` (a rock appearing 5 to 12 m ahead of the vehicle), ``late-fast`` (a
vessel at 0.8 to 1.2 times the vehicle's speed appearing 20 to 40 m away), ``traffic`` (four
to seven vessels) and ``mixed`` (rocks and vessels).

Examples
--------
>>> ep = episode(SuiteSpec(), "crossing", 3, 0)
>>> ep.id, ep.scenario.dims, len(ep.scenario.obstacles)
('crossing-3d-0000', 3, 1)
>>> episode(SuiteSpec(), "crossing", 3, 0).data == ep.data   # the same everywhere
True
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..obstacles import cylinder
from ..sim.config import Scenario
from .witness import Witness, find_witness

__all__ = ["SUITES", "CATEGORIES", "MOVING", "SuiteSpec", "Episode", "episode", "episode_ids",
           "parse_id"]

SUITES = {"standard": 1}
"""Suite name -> its version (bumped whenever the generator would draw other scenes)."""

CATEGORIES = ("static-sparse", "static-dense", "standing-point", "narrow-gap", "overlapping",
              "crossing", "head-on", "overtaking", "sudden", "late-fast", "traffic", "mixed")
MOVING = ("crossing", "head-on", "overtaking", "late-fast", "traffic", "mixed")
"""The categories with moving obstacles."""

DEPTH = 30.0
DEPTH_LIMITS = (5.0, 80.0)
MARGIN = 1.0
"""The planning margin of every planner, m (and the clearance every witness keeps)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SuiteSpec:
    """What a suite is drawn from.

    Attributes
    ----------
    name : str
        A key of :data:`SUITES`.
    seed : int
        The family of draws: 0 is the evaluation family; the baselines were tuned on others
        (``benchmarks/tune.py``).
    vehicle : str
        A registered vehicle model (``kinematic``, ...), at its default parameters.
    currents : tuple of (category, (vx, vy, vz)) pairs
        A water current (m/s, NED) for the episodes of a category (the 2-D ones take x, y).
    dt_plan_s, dt_control_s : float
        The planner runs every ``dt_plan_s`` (2 Hz, a forward-looking sonar's rate), the
        tracker every ``dt_control_s``; the vehicle integrates every 0.1 s.
    """

    name: str = "standard"
    seed: int = 0
    vehicle: str = "kinematic"
    currents: tuple[tuple[str, tuple[float, ...]], ...] = ()
    dt_plan_s: float = 0.5
    dt_control_s: float = 0.1

    def __post_init__(self) -> None:
        if self.name not in SUITES:
            raise ScenarioError(f"suite: unknown suite {self.name!r} (one of "
                                f"{', '.join(SUITES)})")
        for cat, vec in self.currents:
            if cat not in CATEGORIES:
                raise ScenarioError(f"current: unknown category {cat!r} (one of "
                                    f"{', '.join(CATEGORIES)})")
            if len(vec) not in (2, 3) or not all(math.isfinite(x) for x in vec):
                raise ScenarioError(f"current: {cat}: must be 2 or 3 finite numbers, got "
                                    f"{list(vec)}")

    @property
    def version(self) -> str:
        """``<name>-<version>``, the key of the suite's rows in a results database."""
        return f"{self.name}-{SUITES[self.name]}"

    def current(self, category: str) -> tuple[float, ...] | None:
        """The current of a category, or None."""
        return next((tuple(v) for c, v in self.currents if c == category), None)


@dataclass(frozen=True, slots=True)
class Episode:
    """One generated episode: its id, its scenario file (a dict) and the scenario."""

    id: str
    category: str
    dims: int
    index: int
    data: dict[str, Any] = field(repr=False)
    scenario: Scenario = field(repr=False)
    witness: Witness


def parse_id(episode_id: str) -> tuple[str, int, int]:
    """``crossing-3d-0007`` -> ``("crossing", 3, 7)``."""
    try:
        cat, dims, index = episode_id.rsplit("-", 2)
        d = int(dims.rstrip("d"))
        i = int(index)
    except ValueError:
        raise ScenarioError(f"episode: not an episode id: {episode_id!r}") from None
    if cat not in CATEGORIES or d not in (2, 3) or i < 0:
        raise ScenarioError(f"episode: not an episode id: {episode_id!r}")
    return cat, d, i


def episode_ids(count: int, *, categories: tuple[str, ...] = CATEGORIES,
                dims: tuple[int, ...] = (3, 2)) -> list[str]:
    """The ids of ``count`` episodes per category and dimension, category by category."""
    return [f"{c}-{d}d-{i:04d}" for c in categories for d in dims for i in range(count)]


# -- obstacles as file entries ---------------------------------------------------------------


def _r(x: float) -> float:
    return round(float(x), 3)


def _vec(v: Any) -> list[float]:
    return [_r(x) for x in v]


def _body(rng: np.random.Generator, c: np.ndarray, size: float, dims: int, *,
          kinds: tuple[str, ...], vel: np.ndarray | None = None, oid: str = "",
          appear: float | None = None) -> dict[str, Any]:
    """One obstacle of a kind drawn from ``kinds`` (3-D names; the plane uses their 2-D
    kin), about ``size`` m across its smaller axes."""
    kind = kinds[int(rng.integers(len(kinds)))]
    yaw = float(rng.uniform(-180.0, 180.0))
    if vel is not None and float(np.linalg.norm(vel[:2])) > 0:
        yaw = math.degrees(math.atan2(vel[1], vel[0]))
    out: dict[str, Any] = {"id": oid}
    center = _vec(c[:dims])
    if kind == "sphere":
        out |= {"shape": "sphere" if dims == 3 else "circle", "center_m": center,
                "radius_m": _r(size)}
    elif kind == "ellipsoid":
        axes = [2.0 * size, size, size]
        out |= {"shape": "ellipsoid" if dims == 3 else "ellipse", "center_m": center,
                "semi_axes_m": _vec(axes[:dims]),
                "orientation_deg": [_r(yaw), 0.0, 0.0] if dims == 3 else _r(yaw)}
    elif kind == "cylinder":
        if dims == 3:
            out |= {"shape": "cylinder", "center_m": center, "radius_m": _r(size),
                    "height_m": _r(rng.uniform(20.0, 60.0))}
        else:
            out |= {"shape": "circle", "center_m": center, "radius_m": _r(size)}
    else:  # cuboid
        he = [size * float(rng.uniform(0.8, 1.6)), size, size * float(rng.uniform(0.6, 1.0))]
        out |= {"shape": "cuboid" if dims == 3 else "rectangle", "center_m": center,
                "half_extents_m": _vec(he[:dims]),
                "orientation_deg": [_r(yaw), 0.0, 0.0] if dims == 3 else _r(yaw)}
    if vel is not None:
        out["velocity_mps"] = _vec(vel[:dims])
    if appear is not None:
        out["appear_at_s"] = _r(appear)
    return out


_ROCKS = ("sphere", "cylinder", "cuboid", "ellipsoid")


def _rocks(rng: np.random.Generator, n: int, length: float, dims: int, *, size: tuple[float,
           float], lateral: float, gap: float, prefix: str = "s",
           placed: list[tuple[np.ndarray, float]] | None = None) -> list[dict[str, Any]]:
    """``n`` static bodies along the track, ``gap`` m apart (bounding spheres) and clear of
    the start and the goal; the first lies across the track."""
    placed = placed if placed is not None else []
    out = []
    start, goal = np.array([0.0, 0.0, DEPTH]), np.array([length, 0.0, DEPTH])
    for j in range(n):
        for _ in range(200):
            s = float(rng.uniform(*size))
            lat = float(rng.uniform(-s, s)) if j == 0 else float(rng.uniform(-lateral, lateral))
            c = np.array([rng.uniform(0.15, 0.85) * length, lat,
                          DEPTH + float(rng.uniform(-4.0, 4.0))])
            bound = 2.2 * s
            ends = min(float(np.linalg.norm(c - start)), float(np.linalg.norm(c - goal)))
            if ends > bound + 12.0 and all(float(np.linalg.norm(c - pc)) > bound + pr + gap
                                           for pc, pr in placed):
                break
        placed.append((c, bound))
        out.append(_body(rng, c, s, dims, kinds=_ROCKS, oid=f"{prefix}{j}"))
    return out


def _vessel(rng: np.random.Generator, u: float, length: float, dims: int, oid: str, *,
            az: Callable[[], float], speed: tuple[float, float],
            meet: tuple[float, float] = (0.3, 0.75), detect_m: float = 40.0
            ) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """A vessel aimed at a point of the track at about the time the vehicle gets there;
    returns its entry, its centre at t = 0 and its velocity."""
    start = np.array([0.0, 0.0, DEPTH])
    for _ in range(200):
        s = float(rng.uniform(*meet)) * length
        t_meet = s / u * float(rng.uniform(0.9, 1.1))
        v = u * float(rng.uniform(*speed))
        a = az()
        el = float(rng.uniform(-0.1, 0.1)) if dims == 3 else 0.0
        vel = v * np.array([math.cos(el) * math.cos(a), math.cos(el) * math.sin(a),
                            -math.sin(el)])
        point = np.array([s, float(rng.uniform(-1.5, 1.5)), DEPTH + float(rng.uniform(-1, 1))])
        c0 = point - vel * t_meet
        if float(np.linalg.norm(c0 - start)) >= detect_m:
            break
    size = float(rng.uniform(1.0, 3.5))
    return _body(rng, c0, size, dims, kinds=("sphere", "ellipsoid"), vel=vel, oid=oid), c0, vel


def _sign(rng: np.random.Generator) -> float:
    return 1.0 if rng.random() < 0.5 else -1.0


def _deg(lo: float, hi: float, rng: np.random.Generator) -> Callable[[], float]:
    return lambda: math.radians(_sign(rng) * float(rng.uniform(lo, hi)))


def _late(rng: np.random.Generator, u: float, length: float, dims: int) -> dict[str, Any]:
    """A vessel near the vehicle's speed appearing 20 to 40 m from it (on its straight run)."""
    for _ in range(200):
        body, c0, vel = _vessel(rng, u, length, dims, "fast", az=_deg(45.0, 180.0, rng),
                                speed=(0.8, 1.2), meet=(0.4, 0.8), detect_m=45.0)
        d_appear = float(rng.uniform(20.0, 40.0))
        t = np.arange(0.0, length / u, 0.1)
        own = np.stack([u * t, 0 * t, DEPTH + 0 * t], axis=1)
        dist = np.linalg.norm(c0 + t[:, None] * vel - own, axis=1)
        close = np.flatnonzero(dist <= d_appear)
        if close.size and close[0] > 0:
            body["appear_at_s"] = _r(t[close[0]])
            return body
    raise ScenarioError("late-fast: no draw")  # pragma: no cover - 200 tries


def _obstacles(cat: str, rng: np.random.Generator, u: float, length: float,
               dims: int) -> list[dict[str, Any]]:
    """The obstacles of one draw of a category."""
    if cat == "static-sparse":
        return _rocks(rng, int(rng.integers(3, 7)), length, dims, size=(2.0, 6.0),
                      lateral=12.0, gap=4.0)
    if cat == "static-dense":
        return _rocks(rng, int(rng.integers(10, 21)), length, dims, size=(1.5, 3.5),
                      lateral=18.0, gap=3.5)
    if cat == "standing-point":
        c = np.array([rng.uniform(0.4, 0.6) * length, 0.0, DEPTH])
        kinds = ("sphere", "cuboid", "cylinder", "ellipsoid")
        body = _body(rng, c, float(rng.uniform(4.0, 10.0)), dims, kinds=kinds, oid="block")
        if "orientation_deg" in body:  # square to the track: the standing point stays put
            body["orientation_deg"] = [0.0, 0.0, 0.0] if dims == 3 else 0.0
        return [body]
    if cat == "narrow-gap":
        x = float(rng.uniform(0.4, 0.6)) * length
        gap = float(rng.uniform(4.0, 8.0))  # between the envelopes
        mid = float(rng.uniform(-2.0, 2.0))
        out = []
        for j, side in enumerate((-1.0, 1.0)):
            r = float(rng.uniform(8.0, 15.0))
            # a cylinder's envelope is wider than the solid (SPEC 1.2)
            env = cylinder((0.0, 0.0, 0.0), r, 100.0).semi_axes[0] if dims == 3 else r
            c = np.array([x, mid + side * (gap / 2.0 + env), DEPTH])
            if dims == 3:
                out.append({"id": f"wall{j}", "shape": "cylinder", "center_m": _vec(c),
                            "radius_m": _r(r), "height_m": 100.0})
            else:
                out.append({"id": f"wall{j}", "shape": "circle", "center_m": _vec(c[:2]),
                            "radius_m": _r(r)})
        return out
    if cat == "overlapping":
        c = np.array([rng.uniform(0.4, 0.6) * length, rng.uniform(-2.0, 2.0), DEPTH])
        out = []
        for j in range(int(rng.integers(2, 4))):
            s = float(rng.uniform(3.0, 6.0))
            off = rng.uniform(-1.0, 1.0, 3) * np.array([0.8, 0.8, 0.3]) * s
            out.append(_body(rng, c + off, s, dims, kinds=("sphere", "ellipsoid", "cuboid"),
                             oid=f"blob{j}"))
        return out
    if cat == "crossing":
        return [_vessel(rng, u, length, dims, "crosser", az=_deg(60.0, 120.0, rng),
                        speed=(0.3, 0.9))[0]]
    if cat == "head-on":
        return [_vessel(rng, u, length, dims, "oncoming", az=_deg(165.0, 180.0, rng),
                        speed=(0.3, 0.9))[0]]
    if cat == "overtaking":
        v = u * float(rng.uniform(0.2, 0.5))
        a = math.radians(float(rng.uniform(-10.0, 10.0)))
        vel = v * np.array([math.cos(a), math.sin(a), 0.0])
        c0 = np.array([rng.uniform(15.0, 0.8 * length * (1 - v / u)), rng.uniform(-1.0, 1.0),
                       DEPTH + float(rng.uniform(-0.5, 0.5))])
        return [_body(rng, c0, float(rng.uniform(1.0, 3.0)), dims,
                      kinds=("sphere", "ellipsoid"), vel=vel, oid="slow")]
    if cat == "sudden":
        s = float(rng.uniform(2.0, 4.0))
        x = float(rng.uniform(0.35, 0.7)) * length
        c = np.array([x, rng.uniform(-1.0, 1.0), DEPTH + float(rng.uniform(-0.5, 0.5))])
        ahead = s + MARGIN + 0.5 + float(rng.uniform(5.0, 12.0))
        return [_body(rng, c, s, dims, kinds=("sphere",), oid="sudden",
                      appear=(x - ahead) / u)]
    if cat == "late-fast":
        return [_late(rng, u, length, dims)]
    if cat == "traffic":
        return [_vessel(rng, u, length, dims, f"v{j}", az=_deg(30.0, 180.0, rng),
                        speed=(0.2, 0.9), meet=(0.2, 0.85))[0]
                for j in range(int(rng.integers(4, 8)))]
    if cat == "mixed":
        vessels = [_vessel(rng, u, length, dims, f"v{j}", az=_deg(30.0, 180.0, rng),
                           speed=(0.2, 0.9))[0] for j in range(int(rng.integers(1, 4)))]
        return _rocks(rng, int(rng.integers(2, 6)), length, dims, size=(2.0, 5.0),
                      lateral=12.0, gap=4.0) + vessels
    raise ScenarioError(f"category: unknown category {cat!r} (one of {', '.join(CATEGORIES)})")


def _draw(spec: SuiteSpec, cat: str, dims: int, index: int, rng: np.random.Generator,
          u: float) -> dict[str, Any]:
    """One draw of the episode's scenario file."""
    length = float(rng.uniform(90.0, 110.0))
    start = [0.0, 0.0, DEPTH][:dims]
    goal = [_r(length), 0.0, DEPTH][:dims]
    data: dict[str, Any] = {
        "schema_version": 1, "name": f"{spec.name}{SUITES[spec.name]}-{cat}-{dims}d-{index:04d}",
        "dims": dims, "dt_s": 0.1, "dt_plan_s": spec.dt_plan_s,
        "dt_control_s": spec.dt_control_s, "t_max_s": _r(math.ceil(2.0 * length / u + 30.0)),
        "seed": index, "vehicle": {"model": spec.vehicle},
        "start": {"position_m": start, "heading_deg": 0.0},
        "goal": {"position_m": goal, "tolerance_m": 1.0},
        "planner": {"name": "hybrid", "safety_margin_m": MARGIN},
        "obstacles": _obstacles(cat, rng, u, length, dims),
    }
    if dims == 3:
        data["depth_limits_m"] = list(DEPTH_LIMITS)
    current = spec.current(cat)
    if current is not None:
        data["current_mps"] = [float(x) for x in (list(current) + [0.0])[:dims]]
    return data


def _speed(vehicle: str) -> float:
    from ..vehicles import VEHICLES

    return float(VEHICLES.get(vehicle).Params().speed_mps)


@functools.lru_cache(maxsize=256)
def episode(spec: SuiteSpec, category: str, dims: int, index: int) -> Episode:
    """Episode ``index`` of a category and dimension of the suite (drawn again until it has
    a witness; see the module docstring).

    Raises
    ------
    ScenarioError
        An unknown category, or no feasible draw in 100 (a generator bug).
    """
    from ..scenarios import scenario_from_data

    if category not in CATEGORIES:
        raise ScenarioError(f"category: unknown category {category!r} (one of "
                            f"{', '.join(CATEGORIES)})")
    if dims not in (2, 3):
        raise ScenarioError(f"dims: must be 2 or 3, got {dims}")
    rng = np.random.default_rng([spec.seed, SUITES[spec.name], CATEGORIES.index(category),
                                 dims, index])
    u = _speed(spec.vehicle)
    for _ in range(100):
        data = _draw(spec, category, dims, index, rng, u)
        try:
            sc = scenario_from_data(data).scenario
        except ScenarioError:
            continue  # the start or goal inside an obstacle: draw again
        w = find_witness(sc, need_m=MARGIN)
        if w is None:
            continue
        data["description"] = (f"{spec.version} {category} ({dims}-D) #{index}, seed "
                               f"{spec.seed}; feasible: {w.label} keeps {w.clearance_m:.2f} m, "
                               f"reaches the goal at {w.time_s:.0f} s")
        sc = replace(sc, description=data["description"])
        return Episode(f"{category}-{dims}d-{index:04d}", category, dims, index, data, sc, w)
    raise ScenarioError(f"{category}-{dims}d-{index:04d}: no feasible draw in 100")


def episodes(spec: SuiteSpec, ids: list[str]) -> Iterator[Episode]:
    """The episodes of ``ids`` (see :func:`episode_ids`), in order."""
    for eid in ids:
        cat, dims, index = parse_id(eid)
        yield episode(spec, cat, dims, index)
