"""The scenario file format (schema version 1): strict pydantic v2 models.

Files carry SI units and degrees, with the unit in every key (``speed_mps``, ``heading_deg``);
:mod:`fluidnav.scenarios.load` turns a validated :class:`ScenarioModel` into the
:class:`fluidnav.sim.config.Scenario` dataclass (radians) that the core runs. Nothing outside
``fluidnav.scenarios`` sees these models.

Every model forbids unknown keys, accepts no strings for numbers, no ``NaN`` or ``inf`` and no
coordinate or size beyond :data:`MAX_M`. Defaults are read from the dataclasses of the core
(:class:`~fluidnav.sim.config.VehicleParams`, :class:`~fluidnav.rolling.RollingConfig`, ...),
never written twice. The sections ``planner.rolling``, ``planner.cone`` and ``tracker`` are
built from the fields of their dataclasses, so a field added there appears in the files and in
the JSON Schema without a change here (with a generic description until it gets a proper one in
:data:`KEYS`).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Annotated, Any, Literal, Union

from pydantic import ConfigDict, Discriminator, Field, Tag, field_validator

from .. import obstacles as _obs
from ..cones import ConeConfig
from ..planners.base import PlannerConfig
from ..rolling import RollingConfig
from ..sim.config import Scenario, SensorConfig
from ..sim.currents import CURRENTS
from ..tracking import TrackerConfig
from ..vehicles import VEHICLES, VehicleParams
from .keys import (
    KEYS,
    MAX_M,
    FileKey,
    Ident,
    Strict,
    default_of,
    file_keys,
    section_model,
    to_degrees,
)

__all__ = [
    "SCHEMA_VERSION",
    "MAX_M",
    "KEYS",
    "FileKey",
    "file_keys",
    "section_model",
    "ScenarioModel",
    "VehicleModel",
    "VEHICLE_MODELS",
    "CurrentModel",
    "CURRENT_MODELS",
    "StartModel",
    "GoalModel",
    "SensorModel",
    "PlannerModel",
    "RollingModel",
    "ConeModel",
    "TrackerModel",
    "ObstacleModel",
    "SHAPE_MODELS",
    "SECTION_DATACLASSES",
    "TAGGED",
    "json_schema",
]

SCHEMA_VERSION = 1

MAX_STEPS = 10_000_000
"""Largest accepted ``t_max_s / dt_s``."""

_Strict = Strict
_default = default_of


def _deg_default(cls: type, name: str) -> Any:
    return to_degrees(default_of(cls, name))


def _factory(cls: type[Strict]) -> Callable[[], Any]:
    """``cls`` as a default factory (all of its keys have defaults)."""
    return lambda: cls()


def _param_default(func: Callable[..., Any], name: str) -> Any:
    """The default of keyword ``name`` of ``func`` (shape constructors)."""
    return inspect.signature(func).parameters[name].default


# -- reusable constrained numbers ----------------------------------------------------------------

Coord = Annotated[float, Field(ge=-MAX_M, le=MAX_M)]
Size = Annotated[float, Field(gt=0, le=MAX_M)]
Angle = Annotated[float, Field(ge=-360, le=360)]
Speed = Annotated[float, Field(ge=-1e3, le=1e3)]
Point = Annotated[list[Coord], Field(min_length=2, max_length=3)]
Point3 = Annotated[list[Coord], Field(min_length=3, max_length=3)]
Point2 = Annotated[list[Coord], Field(min_length=2, max_length=2)]
Vel3 = Annotated[list[Speed], Field(min_length=3, max_length=3)]
Vel2 = Annotated[list[Speed], Field(min_length=2, max_length=2)]
Sizes3 = Annotated[list[Size], Field(min_length=3, max_length=3)]
Sizes2 = Annotated[list[Size], Field(min_length=2, max_length=2)]
Exponent = Annotated[float, Field(ge=0.5, le=32)]
Exps3 = Annotated[list[Exponent], Field(min_length=3, max_length=3)]
Exps2 = Annotated[list[Exponent], Field(min_length=2, max_length=2)]
Row4 = Annotated[list[Coord], Field(min_length=4, max_length=4)]
Row3 = Annotated[list[Coord], Field(min_length=3, max_length=3)]


# -- vehicle, mission, sensing -------------------------------------------------------------------


def _vehicle_model(name: str) -> type[Strict]:
    cls = VEHICLES.get(name)
    doc = (cls.__doc__ or name).strip().splitlines()[0]
    return section_model(
        cls.Params, f"VehicleModel_{name.replace('-', '_')}", f"The vehicle: {doc}",
        model=(Literal[name], Field(name, description=KEYS[VehicleParams]["model"].description)),
    )


VEHICLE_MODELS: dict[str, type[Strict]] = {n: _vehicle_model(n) for n in VEHICLES.names()}
"""The ``vehicle`` section of each registered model, generated from its parameter class."""


def _vehicle_tag(v: Any) -> str:
    model = v.get("model", "kinematic") if isinstance(v, dict) else getattr(v, "model", None)
    return model if isinstance(model, str) else "?"


VehicleModel: Any = Annotated[
    Union[tuple(Annotated[m, Tag(n)] for n, m in VEHICLE_MODELS.items())],  # noqa: UP007
    Discriminator(_vehicle_tag),
]
"""The ``vehicle`` section: one of :data:`VEHICLE_MODELS`, chosen by its ``model`` key."""


def _current_model(kind: str, cls: type) -> type[Strict]:
    doc = (cls.__doc__ or kind).strip().splitlines()[0]
    return section_model(cls, f"CurrentModel_{kind}", f"The ocean current: {doc}")


CURRENT_MODELS: dict[str, type[Strict]] = {k: _current_model(k, c) for k, c in CURRENTS.items()}
"""The ``current`` section of each kind (constant, profile, netcdf), from its dataclass."""


def _current_tag(v: Any) -> str:
    kind = v.get("kind", "constant") if isinstance(v, dict) else getattr(v, "kind", None)
    return kind if isinstance(kind, str) else "?"


CurrentModel: Any = Annotated[
    Union[tuple(Annotated[m, Tag(n)] for n, m in CURRENT_MODELS.items())],  # noqa: UP007
    Discriminator(_current_tag),
]
"""The ``current`` section: one of :data:`CURRENT_MODELS`, chosen by its ``kind`` key."""


class StartModel(_Strict):
    """Where and how the vehicle starts."""

    position_m: Point = Field(
        description="Start position [x, y, z] (2-D: [x, y]), m, NED (z is depth, down positive)."
    )
    heading_deg: Angle = Field(
        _deg_default(Scenario, "heading"),
        description="Initial heading psi, deg, from north (x) towards east (y).",
    )
    pitch_deg: Angle = Field(
        _deg_default(Scenario, "pitch"),
        description="Initial pitch theta, deg, positive nose-up (must be 0 in 2-D).",
    )


class GoalModel(_Strict):
    """Where the vehicle goes."""

    position_m: Point = Field(description="Goal position [x, y, z] (2-D: [x, y]), m, NED.")
    tolerance_m: float = Field(
        _default(Scenario, "goal_tolerance_m"), gt=0, le=MAX_M,
        description="The episode ends 'reached' within this distance of the goal, m.",
    )


SensorModel = section_model(SensorConfig, "SensorModel", "What the planner can see (SPEC 10).")
RollingModel = section_model(
    RollingConfig, "RollingModel", "Rolling optimisation of the response coefficients (SPEC 5)."
)
ConeModel = section_model(ConeConfig, "ConeModel", "Collision-cone layer (SPEC 6).")
TrackerModel = section_model(TrackerConfig, "TrackerModel", "Guidance and tracking (SPEC 8).")

SECTION_DATACLASSES: dict[str, type] = {
    "vehicle": VehicleParams,
    "sensor": SensorConfig,
    "planner": PlannerConfig,
    "planner.rolling": RollingConfig,
    "planner.cone": ConeConfig,
    "tracker": TrackerConfig,
}
"""The dataclass each section of the file is generated from."""


def _planner_field(fname: str, fk: FileKey, default: Any) -> tuple[Any, Any] | None:
    if fname == "rolling":
        return RollingModel, Field(default_factory=_factory(RollingModel),
                                   description=fk.description)
    if fname == "cone":
        return ConeModel, Field(default_factory=_factory(ConeModel), description=fk.description)
    if fname == "options":
        return (Annotated[dict[str, Any], Field(max_length=1000)],
                Field(default_factory=dict, description=fk.description))
    return None


PlannerModel = section_model(PlannerConfig, "PlannerModel", "The planner (SPEC 3-7).",
                             hook=_planner_field)


# -- obstacles -----------------------------------------------------------------------------------


class _ObstacleBase(_Strict):
    shape: str = Field(description="The solid: selects the keys below.")
    id: Ident = Field(
        "", description="A name for messages, plots and metrics (unique in a scenario)."
    )
    appear_at_s: float | None = Field(
        None, ge=0, le=MAX_M,
        description="Time before which the obstacle does not exist (a sudden obstacle), s.",
    )


class _Obstacle3D(_ObstacleBase):
    center_m: Point3 | None = Field(
        None,
        description="Centre at t = 0, [x, y, z], m, NED. Leave out with a trajectory (its first "
        "point is the centre).",
    )
    orientation_deg: Annotated[list[Angle], Field(min_length=3, max_length=3)] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="[yaw, pitch, roll] from the obstacle frame to the world frame (z-y-x), deg.",
    )
    velocity_mps: Vel3 | None = Field(
        None, description="Constant velocity [vx, vy, vz], m/s (none: at rest)."
    )
    trajectory: Annotated[list[Row4], Field(min_length=2, max_length=100_000)] | None = Field(
        None,
        description="Piecewise-linear path of the centre, rows [t_s, x_m, y_m, z_m] with "
        "increasing t_s (s, m); held at its ends. Replaces velocity_mps.",
    )


class _Obstacle2D(_ObstacleBase):
    center_m: Point2 | None = Field(
        None,
        description="Centre at t = 0, [x, y], m. Leave out with a trajectory (its first point is "
        "the centre).",
    )
    orientation_deg: Angle = Field(
        0.0, description="Yaw from the obstacle frame to the world frame, deg (one number in "
        "2-D, not [yaw, pitch, roll])."
    )
    velocity_mps: Vel2 | None = Field(
        None, description="Constant velocity [vx, vy], m/s (none: at rest)."
    )

    @field_validator("orientation_deg", mode="before")
    @classmethod
    def _one_angle(cls, v: Any) -> Any:
        if isinstance(v, list | tuple):
            raise ValueError(f"must be one number in a 2-D scenario (the yaw, deg), got "
                             f"{list(v)}")
        return v
    trajectory: Annotated[list[Row3], Field(min_length=2, max_length=100_000)] | None = Field(
        None,
        description="Piecewise-linear path of the centre, rows [t_s, x_m, y_m] with increasing "
        "t_s (s, m); held at its ends. Replaces velocity_mps.",
    )


_RADIUS = "Radius of the solid, m."
_EXPONENT = "Envelope exponent along the obstacle's axes (dimensionless, > 1); larger is boxier."


class SphereModel(_Obstacle3D):
    """Sphere (paper, Fig. 1)."""

    shape: Literal["sphere"] = Field(description="A sphere.")
    radius_m: Size = Field(description=_RADIUS)


class EllipsoidModel(_Obstacle3D):
    """Ellipsoid."""

    shape: Literal["ellipsoid"] = Field(description="An ellipsoid.")
    semi_axes_m: Sizes3 = Field(description="Semi-axes [a, b, c] in the obstacle frame, m.")


class CylinderModel(_Obstacle3D):
    """Cylinder along the obstacle's z axis, centred (paper, Fig. 2)."""

    shape: Literal["cylinder"] = Field(description="A cylinder along the obstacle's z axis.")
    radius_m: Size = Field(description=_RADIUS)
    height_m: Size = Field(description="Height of the cylinder (along its axis), m.")
    exponent: float = Field(
        _param_default(_obs.cylinder, "exponent"), gt=1, le=32,
        description="Envelope exponent along the axis (dimensionless, > 1).",
    )


class ConeModel3D(_Obstacle3D):
    """Cone with its base centre at ``center_m``, apex towards -z (paper, Fig. 3)."""

    shape: Literal["cone"] = Field(description="A cone; center_m is the centre of its base.")
    radius_m: Size = Field(description="Radius of the base, m.")
    height_m: Size = Field(description="Height from the base to the apex, m.")


class CuboidModel(_Obstacle3D):
    """Box (paper, Fig. 4)."""

    shape: Literal["cuboid"] = Field(description="A box.")
    half_extents_m: Sizes3 = Field(description="Half the box's extents [hx, hy, hz], m.")
    exponent: float = Field(
        _param_default(_obs.cuboid, "exponent"), gt=1, le=32, description=_EXPONENT
    )


class SuperquadricModel(_Obstacle3D):
    """Superquadric as given (SPEC 1.1)."""

    shape: Literal["superquadric"] = Field(description="A superquadric envelope as given.")
    semi_axes_m: Sizes3 = Field(description="Semi-axes [a, b, c], m.")
    exponents: Exps3 = Field(description="Exponents [p, q, r] (dimensionless, 0.5 to 32).")


class CircleModel(_Obstacle2D):
    """Circle (2-D)."""

    shape: Literal["circle"] = Field(description="A circle (2-D).")
    radius_m: Size = Field(description=_RADIUS)


class EllipseModel(_Obstacle2D):
    """Ellipse (2-D)."""

    shape: Literal["ellipse"] = Field(description="An ellipse (2-D).")
    semi_axes_m: Sizes2 = Field(description="Semi-axes [a, b], m.")


class RectangleModel(_Obstacle2D):
    """Rectangle (2-D)."""

    shape: Literal["rectangle"] = Field(description="A rectangle (2-D).")
    half_extents_m: Sizes2 = Field(description="Half the rectangle's extents [hx, hy], m.")
    exponent: float = Field(
        _param_default(_obs.rectangle, "exponent"), gt=1, le=32, description=_EXPONENT
    )


class SuperellipseModel(_Obstacle2D):
    """Superellipse (2-D)."""

    shape: Literal["superellipse"] = Field(description="A superellipse envelope (2-D) as given.")
    semi_axes_m: Sizes2 = Field(description="Semi-axes [a, b], m.")
    exponents: Exps2 = Field(description="Exponents [p, q] (dimensionless, 0.5 to 32).")


SHAPE_MODELS: dict[str, type[_ObstacleBase]] = {
    "sphere": SphereModel,
    "ellipsoid": EllipsoidModel,
    "cylinder": CylinderModel,
    "cone": ConeModel3D,
    "cuboid": CuboidModel,
    "superquadric": SuperquadricModel,
    "circle": CircleModel,
    "ellipse": EllipseModel,
    "rectangle": RectangleModel,
    "superellipse": SuperellipseModel,
}
"""The model of each shape name (3-D: the first six, 2-D: the last four)."""

ObstacleModel = Annotated[
    SphereModel | EllipsoidModel | CylinderModel | ConeModel3D | CuboidModel | SuperquadricModel
    | CircleModel | EllipseModel | RectangleModel | SuperellipseModel,
    Field(discriminator="shape"),
]


# -- the scenario --------------------------------------------------------------------------------


class ScenarioModel(_Strict):
    """A fluidnav scenario (schema version 1): world, vehicle, mission and methods.

    Units are in the keys: metres (``_m``), seconds (``_s``), m/s (``_mps``), degrees
    (``_deg``) and deg/s (``_dps``). Positions are North-East-Down: ``z`` is depth.
    """

    model_config = ConfigDict(title="fluidnav scenario")

    schema_version: int = Field(
        description=f"Version of this file format; must be {SCHEMA_VERSION}."
    )
    name: str = Field(
        _default(Scenario, "name"), pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$",
        description="Short name (letters, digits, '.', '_', '-'); the default output directory "
        "is out/<name>.",
    )
    description: str = Field(
        _default(Scenario, "description"), max_length=2000,
        description="Free text; its first line is shown by `fluidnav scenarios`.",
    )
    dims: int = Field(
        _default(Scenario, "dims"), ge=2, le=3,
        description="3 (x, y, depth) or 2 (the horizontal plane, no pitch).",
    )
    dt_s: float = Field(
        _default(Scenario, "dt_s"), gt=0, le=10, description="Simulation step, s."
    )
    dt_plan_s: float | None = Field(
        _default(Scenario, "dt_plan_s"), gt=0, le=1e3,
        description="Planning period, s (a multiple of dt_s; none: every step).",
    )
    dt_control_s: float | None = Field(
        _default(Scenario, "dt_control_s"), gt=0, le=1e3,
        description="Control period (tracker or autopilots), s (a multiple of dt_s; none: with "
        "the planner).",
    )
    t_max_s: float = Field(
        _default(Scenario, "t_max_s"), gt=0, le=1e7,
        description="The episode ends 'timeout' at this time, s.",
    )
    stall_s: float = Field(
        _default(Scenario, "stall_s"), gt=0, le=1e7,
        description="The episode ends 'stalled' (saying which obstacles block it) when the "
        "vehicle has come no nearer to its current goal, by 1 m, for this long, s.",
    )
    seed: int = Field(
        _default(Scenario, "seed"), ge=0, le=2**63 - 1,
        description="Seed of the episode's random generator (sensor noise); --seed overrides it.",
    )
    vehicle: VehicleModel = Field(
        default_factory=_factory(VEHICLE_MODELS["kinematic"]),
        description="The vehicle (SPEC 9): its 'model' key chooses the other keys.",
    )
    start: StartModel = Field(description="Start position and attitude.")
    goal: GoalModel = Field(description="Goal position and tolerance.")
    waypoints_m: Annotated[list[Point], Field(max_length=10_000)] = Field(
        default_factory=list,
        description="Optional reference path: points [x, y(, z)] visited in order before the "
        "goal, m.",
    )
    depth_limits_m: Annotated[list[Coord], Field(min_length=2, max_length=2)] | None = Field(
        None,
        description="Optional [min, max] depth the vehicle must keep, m (3-D only).",
    )
    sensor: SensorModel = Field(  # type: ignore[valid-type]
        default_factory=_factory(SensorModel), description="What the planner can see (SPEC 10)."
    )
    current_mps: Annotated[list[Speed], Field(min_length=2, max_length=3)] | None = Field(
        None, description="Optional uniform ocean current [vx, vy(, vz)], m/s (the same as "
        "current: {kind: constant, velocity_mps: [...]})."
    )
    current: CurrentModel | None = Field(
        None, description="Optional ocean current (SPEC 9): 'kind' chooses constant, a depth "
        "profile or a NetCDF grid; the vehicle moves through it and the planner is told it.",
    )
    planner: PlannerModel = Field(  # type: ignore[valid-type]
        default_factory=_factory(PlannerModel), description="The planner (SPEC 3-7)."
    )
    tracker: TrackerModel = Field(  # type: ignore[valid-type]
        default_factory=_factory(TrackerModel), description="Guidance and tracking (SPEC 8)."
    )
    obstacles: Annotated[list[ObstacleModel], Field(max_length=100_000)] = Field(
        default_factory=list,
        description="The obstacles, each selected by its 'shape' key.",
    )

    @field_validator("schema_version")
    @classmethod
    def _version(cls, v: int) -> int:
        if v != SCHEMA_VERSION:
            raise ValueError(
                f"this fluidnav reads schema version {SCHEMA_VERSION} only, got {v}"
            )
        return v


TAGGED: dict[str, tuple[str, dict[str, Any]]] = {
    "obstacles": ("shape", SHAPE_MODELS),
    "vehicle": ("model", VEHICLE_MODELS),
    "current": ("kind", CURRENT_MODELS),
}
"""The tagged unions of the file: where they are, their tag key and their models by tag."""


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a scenario file (draft 2020-12), with a description for every key."""
    schema = ScenarioModel.model_json_schema(by_alias=True, mode="validation")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", **schema}
