"""One configuration layer: file sections generated from the dataclasses the code uses.

Every section of a scenario file (``vehicle``, ``sensor``, ``planner`` and its ``rolling`` and
``cone``, ``tracker``, a planner's ``options``) is a strict pydantic model GENERATED from the
frozen dataclass that the core takes, and turned back into that dataclass by
:func:`section_from_model`. Nothing is copied field by field: a field added to a dataclass
appears in the files and in the JSON Schema.

How a field appears in a file is its :class:`FileKey`: the key (with its unit, ``_dps`` for a
field in rad/s), a description, whether the file holds degrees, and the bounds of its value.
It comes from, in order:

1. the field's own ``metadata`` (for dataclasses outside this package: a vehicle model, a
   plugin's ``Options``): ``field(default=..., metadata={"file_key": "mass_kg", "doc": "Mass,
   kg.", "degrees": False, "gt": 0})``;
2. the table :data:`KEYS` below (the dataclasses of the core);
3. a generic entry: the field's name, no conversion, any finite value of its type.

A field whose default is itself a dataclass (the tracker's ``autopilot`` gains) is a nested
section generated the same way. A field whose ``FileKey`` says ``flatten`` (the planner's
``flow``: :class:`FlowParams`) puts the keys of its own dataclass directly into the section
(``planner.rho0``), as schema version 1 has them.

Examples
--------
>>> from dataclasses import dataclass, field
>>> @dataclass(frozen=True, kw_only=True)
... class Gains:
...     k_p: float = field(default=0.5, metadata={"doc": "Proportional gain, 1/s.", "gt": 0})
>>> model = section_model(Gains, "GainsModel", "Gains.")
>>> section_from_model(Gains, model(k_p=2.0), "planner.options")
Gains(k_p=2.0)
>>> model(k_i=1.0)
Traceback (most recent call last):
    ...
pydantic_core._pydantic_core.ValidationError: 1 validation error for GainsModel
k_i
  Extra inputs are not permitted [type=extra_forbidden, input_value=1.0, input_type=float]
    ...
"""

from __future__ import annotations

import dataclasses
import keyword
import math
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, create_model

from ..cones import ConeConfig
from ..errors import FluidnavError, ScenarioError
from ..flow import FlowParams
from ..planners.base import PlannerConfig
from ..rolling import RollingConfig
from ..sensing import SensorConfig, SensorParams
from ..tracking import TrackerConfig
from ..vehicles.params import VehicleParams

__all__ = [
    "MAX_M",
    "KEYS",
    "FileKey",
    "Strict",
    "file_keys",
    "section_model",
    "section_from_model",
    "default_of",
    "to_degrees",
    "file_default",
]

MAX_M = 1e7
"""Largest accepted coordinate, size or distance, m (and largest magnitude of most numbers)."""

Ident = Annotated[str, Field(max_length=64, pattern=r"^[^\x00-\x1f\x7f]*$")]


class Strict(BaseModel):
    """Base of every model: unknown keys, strings for numbers, NaN and inf are errors."""

    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        allow_inf_nan=False,
        frozen=True,
        populate_by_name=False,
        defer_build=True,  # the validators are built on first use, inside the scenario's
    )


@dataclass(frozen=True, slots=True)
class FileKey:
    """How one dataclass field appears in a scenario file.

    Attributes
    ----------
    key : str
        The key in the file.
    description : str
        For the JSON Schema; says the unit.
    degrees : bool
        The file holds degrees (or deg/s); the dataclass holds radians (rad/s).
    constraints : dict
        Extra pydantic ``Field`` constraints (``gt``, ``ge``, ``le`` ...) of the value, or of each
        item for a list.
    ordered : bool
        A ``[low, high]`` pair that must satisfy ``low <= high``.
    flatten : bool
        The field is itself a dataclass whose keys sit directly in this section.
    exclude : bool
        Not a file key (set from elsewhere, as the flow's speed from the vehicle's).
    check : callable or None
        A further check of the value: returns it, or raises ``ValueError("must be ..., got
        ...")``.
    """

    key: str
    description: str
    degrees: bool = False
    constraints: dict[str, Any] = dataclasses.field(default_factory=dict)
    ordered: bool = False
    flatten: bool = False
    exclude: bool = False
    check: Callable[[Any], Any] | None = None


def _side(v: float) -> float:
    if v not in (1.0, -1.0):
        raise ValueError(f"must be 1 or -1, got {v:g}")
    return v


_POS = {"gt": 0, "le": MAX_M}
_NONNEG = {"ge": 0, "le": MAX_M}
_RATE = {"gt": 0, "le": 360}
_TIME = {"gt": 0, "le": 1e4}

KEYS: dict[type, dict[str, FileKey]] = {
    VehicleParams: {
        "model": FileKey("model", "Vehicle model: 'kinematic' (constant speed, lagged and "
                         "saturated yaw and pitch rates) or 'point' (follows the flow exactly), "
                         "or another registered model."),
        "speed_mps": FileKey("speed_mps", "Cruise speed U through the water, m/s.",
                             constraints={"gt": 0, "le": 100}),
        "radius_m": FileKey("radius_m", "Radius of the sphere that contains the vehicle, m; "
                            "clearance is measured from it.", constraints={"ge": 0, "le": 1e3}),
        "max_yaw_rate": FileKey("max_yaw_rate_dps", "Largest body yaw rate |r|, deg/s (the "
                                "heading turns at r / cos(pitch)).", degrees=True,
                                constraints=_RATE),
        "max_pitch_rate": FileKey("max_pitch_rate_dps", "Largest pitch rate |q|, deg/s.",
                                  degrees=True, constraints=_RATE),
        "max_pitch": FileKey("max_pitch_deg", "Largest pitch angle |theta|, deg.", degrees=True,
                             constraints={"gt": 0, "lt": 90}),
        "yaw_time_constant_s": FileKey("yaw_time_constant_s", "First-order lag of the yaw rate "
                                       "behind its command, s.", constraints=_TIME),
        "pitch_time_constant_s": FileKey("pitch_time_constant_s", "First-order lag of the pitch "
                                         "rate behind its command, s.", constraints=_TIME),
    },
    SensorParams: {
        "model": FileKey("model", "Sensor model: 'ideal' (every obstacle within range, as it "
                         "is) or 'sonar' (a forward-looking sonar and the perception behind "
                         "it), or another registered model."),
        "range_m": FileKey("range_m", "Sensor range, m: the ideal sensor gives the planner "
                           "every obstacle once it exists and lies within this distance; the "
                           "sonar sees no farther.", constraints=_POS),
    },
    SensorConfig: {
        "velocity_noise_mps": FileKey("velocity_noise_mps", "Standard deviation of the noise on "
                                      "each sensed velocity component, m/s.",
                                      constraints={"ge": 0, "le": 1e3}),
        "position_noise_m": FileKey("position_noise_m", "Standard deviation of the noise on "
                                    "each sensed position component, m.", constraints=_NONNEG),
    },
    FlowParams: {
        "speed": FileKey("speed", "", exclude=True),
        "rho0": FileKey("rho0", "Repulsive response coefficient rho0 (dimensionless, > 0); "
                        "larger turns earlier.", constraints={"gt": 0, "le": 1e3}),
        "sigma0": FileKey("sigma0", "Tangential response coefficient sigma0 (dimensionless, "
                          ">= 0); 0 switches the tangential flow off.",
                          constraints={"ge": 0, "le": 1e3}),
        "theta": FileKey("theta_deg", "Tangent direction theta in 3-D, deg: 0 passes beside, "
                         "+-90 over or under.", degrees=True,
                         constraints={"ge": -360, "le": 360}),
        "tau": FileKey("tau", "Side of the tangential flow in 2-D: +1 or -1 (dimensionless).",
                       constraints={"ge": -MAX_M, "le": MAX_M}, check=_side),
        "lam": FileKey("lambda", "Fading length lambda of a moving obstacle's reference "
                       "velocity (dimensionless, in units of Gamma - 1).", constraints=_POS),
        "dynamic": FileKey("dynamic", "Reference velocity of moving obstacles: the most "
                           "dangerous one's ('priority') or the weighted sum ('weighted')."),
        "tail_effect": FileKey("tail_effect", "Keep modulating behind obstacles the flow moves "
                               "away from (classic IFDS)."),
        "influence_m": FileKey("influence_m", "Range of an obstacle's influence, m: beyond it "
                               "(from the obstacle's bounding sphere) its effect on the flow "
                               "fades smoothly to exactly zero at twice this.", constraints=_POS),
    },
    PlannerConfig: {
        "name": FileKey("name", "Planner: 'hybrid' (the flow proposes, the collision cone "
                        "overrides while a threat holds), 'ifds' (interfered fluid flow only), "
                        "or any registered planner (`fluidnav planners`)."),
        "safety_margin_m": FileKey("safety_margin_m", "Planning envelope = obstacle grown by "
                                   "the vehicle radius plus this, m.",
                                   constraints={"ge": 0, "le": 1e3}),
        "flow": FileKey("flow", "The flow's coefficients.", flatten=True),
        "rolling": FileKey("rolling", "Rolling optimisation (SPEC 5)."),
        "cone": FileKey("cone", "Collision-cone layer (SPEC 6)."),
        "options": FileKey("options", "The planner's own keys (a plugin's), validated by the "
                           "planner named in 'name'."),
    },
    RollingConfig: {
        "enabled": FileKey("enabled", "Optimise (rho0, sigma0, theta) (2-D: tau) every planning "
                           "cycle (SPEC 5); false keeps the planner's fixed coefficients."),
        "horizon_steps": FileKey("horizon_steps", "Prediction horizon N of each candidate, "
                                 "planning steps.", constraints={"ge": 1, "le": 10_000}),
        "step_s": FileKey("step_s", "Prediction step, s.", constraints={"gt": 0, "le": 1e3}),
        "rho0_bounds": FileKey("rho0_bounds", "[low, high] of the repulsive coefficient rho0 "
                               "(dimensionless, > 0).", constraints=_POS, ordered=True),
        "sigma0_bounds": FileKey("sigma0_bounds", "[low, high] of the tangential coefficient "
                                 "sigma0 (dimensionless, >= 0).", constraints=_NONNEG,
                                 ordered=True),
        "theta_bounds": FileKey("theta_bounds_deg", "[low, high] of the tangent direction theta, "
                                "deg.", degrees=True, constraints={"ge": -360, "le": 360},
                                ordered=True),
        "grid": FileKey("grid", "Candidates per axis [rho0, sigma0, theta] of the coarse grid "
                        "(counts).", constraints={"ge": 1, "le": 1000}),
        "smoothness_weight": FileKey("smoothness_weight", "Weight of the turn-smoothness term "
                                     "in the cost (dimensionless, >= 0).", constraints=_NONNEG),
        "refine_iterations": FileKey("refine_iterations", "Local refinements of the best grid "
                                     "candidate per cycle (count).",
                                     constraints={"ge": 0, "le": 1000}),
        "prediction": FileKey("prediction", "How a candidate is predicted: 'cruise' flies the "
                              "flow's direction at the cruise speed, 'flow' the flow's own "
                              "velocity."),
        "swept_check": FileKey("swept_check", "Check the planning envelopes all along each "
                               "predicted step, not only at its end."),
        "cull_margin_m": FileKey("cull_margin_m", "Obstacles farther than the horizon's reach "
                                 "plus this are left out of the prediction, m (none: keep all).",
                                 constraints=_NONNEG),
        "prune": FileKey("prune", "Abandon a candidate's prediction as soon as it can no longer "
                         "beat the best feasible one (exact; only faster)."),
    },
    ConeConfig: {
        "enabled": FileKey("enabled", "Use the collision-cone layer (SPEC 6) in the hybrid "
                           "planner."),
        "kappa": FileKey("kappa", "Not-too-early factor (P 15): evade when the turning time is at "
                         "least kappa times the time to reach the obstacle (dimensionless, > 0).",
                         constraints=_POS),
        "margin_m": FileKey("margin_m", "Added to every obstacle's radius in the cone test, m.",
                            constraints=_NONNEG),
        "lookahead_s": FileKey("lookahead_s", "The guidance point lies speed x lookahead_s ahead "
                               "along the chosen velocity, s.", constraints=_POS),
        "horizon_s": FileKey("horizon_s", "How far ahead the turn-aware check predicts the "
                             "vehicle turning onto its command against every moving "
                             "obstacle, s.", constraints=_POS),
        "static_horizon_s": FileKey("static_horizon_s", "How far ahead the turn-aware check "
                                    "looks for the vehicle entering a static planning "
                                    "envelope, s (0: not at all).", constraints=_NONNEG),
        "gap_m": FileKey("gap_m", "Least predicted gap to a moving obstacle's bounding sphere "
                         "the hybrid planner accepts for its command, m (0: no check).",
                         constraints=_NONNEG),
        "turn_measure": FileKey("turn_measure", "What the not-too-early rule measures: 'edge' "
                                "the turn of the own velocity onto the nearest feasible cone "
                                "edge, 'relative' the turn of the relative velocity (beta - "
                                "alpha)."),
        "pass_behind": FileKey("pass_behind", "Pass behind an obstacle that crosses the line "
                               "of sight at half the vehicle's speed or more (false: the edge "
                               "of smaller turn, as in the paper)."),
    },
    TrackerConfig: {
        "name": FileKey("name", "Tracker: 'rate' (proportional rate law) or 'mpc' (model "
                        "predictive control with rate and rate-change limits)."),
        "lookahead_m": FileKey("lookahead_m", "Line-of-sight look-ahead distance (Delta_h and "
                               "Delta_v), m.", constraints=_POS),
        "k_psi": FileKey("k_psi", "Gain of the rate law on the heading error, 1/s.",
                         constraints=_NONNEG),
        "k_theta": FileKey("k_theta", "Gain of the rate law on the pitch error, 1/s.",
                           constraints=_NONNEG),
        "horizon_steps": FileKey("horizon_steps", "MPC prediction horizon, simulation steps.",
                                 constraints={"ge": 1, "le": 10_000}),
        "w_psi": FileKey("w_psi", "MPC weight of the heading error (dimensionless).",
                         constraints=_NONNEG),
        "w_theta": FileKey("w_theta", "MPC weight of the pitch error (dimensionless).",
                           constraints=_NONNEG),
        "w_r": FileKey("w_r", "MPC weight of the yaw rate (dimensionless).", constraints=_NONNEG),
        "w_q": FileKey("w_q", "MPC weight of the pitch rate (dimensionless).",
                       constraints=_NONNEG),
        "max_rate_change": FileKey("max_rate_change_dps", "Largest change of a rate command per "
                                   "step, deg/s.", degrees=True, constraints={"gt": 0, "le": 360}),
        "guidance": FileKey("guidance", "Line of sight: 'los' (plain), 'ilos' (integral) or "
                            "'alos' (adaptive); the last two hold the path in a current."),
        "ilos_kappa": FileKey("ilos_kappa", "Integral gain kappa of ILOS (dimensionless, > 0).",
                              constraints={"gt": 0, "le": 1e3}),
        "alos_gamma_h": FileKey("alos_gamma_h", "Adaptation gain of ALOS's crab-angle estimate "
                                "in heading, rad/(m s).", constraints={"gt": 0, "le": 10}),
        "alos_gamma_v": FileKey("alos_gamma_v", "Adaptation gain of ALOS's angle-of-attack "
                                "estimate in pitch, rad/(m s).", constraints={"gt": 0, "le": 10}),
        "autopilot": FileKey("autopilot", "Gains of the fin and propeller autopilots of a "
                             "hydrodynamic vehicle (remus100)."),
    },
}
"""File keys of the fields of the core's dataclasses (others carry theirs in ``metadata``)."""

_BOUNDS = ("gt", "ge", "lt", "le", "min_length", "max_length")


def _from_metadata(f: dataclasses.Field[Any]) -> FileKey | None:
    md = f.metadata
    if not md or not any(k in md for k in ("file_key", "doc", "degrees", *_BOUNDS)):
        return None
    return FileKey(
        md.get("file_key", f.name), md.get("doc", f"{f.name} (SI units, angles in rad)."),
        degrees=bool(md.get("degrees", False)),
        constraints={k: md[k] for k in _BOUNDS if k in md},
        ordered=bool(md.get("ordered", False)), exclude=bool(md.get("exclude", False)),
    )


def file_keys(cls: type) -> dict[str, FileKey]:
    """Every init field of dataclass ``cls`` with its file key (see the module docstring):
    the field's metadata, else :data:`KEYS` (of ``cls`` or a base class), else a generic one."""
    tables = [KEYS[c] for c in getattr(cls, "__mro__", (cls,)) if c in KEYS]
    out: dict[str, FileKey] = {}
    for f in dataclasses.fields(cls):
        if f.name.startswith("_") or not f.init:
            continue
        fk = _from_metadata(f)
        if fk is None:
            fk = next((t[f.name] for t in tables if f.name in t), None)
        if fk is None:
            fk = FileKey(f.name, f"{cls.__name__}.{f.name} (see SPEC; SI units, angles in rad).")
        if not fk.exclude:
            out[f.name] = fk
    return out


def default_of(cls: type, name: str) -> Any:
    """The default of dataclass field ``name`` of ``cls``."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            if f.default_factory is not dataclasses.MISSING:
                return f.default_factory()
            raise KeyError(f"{cls.__name__}.{name} has no default")
    raise KeyError(f"{cls.__name__} has no field {name!r}")


def to_degrees(value: Any) -> Any:
    """Radians to degrees, rounded to 10 decimals so that defaults read back exactly."""
    if isinstance(value, tuple | list):
        return [to_degrees(v) for v in value]
    return round(math.degrees(value), 10)


def file_default(value: Any, fk: FileKey) -> Any:
    """A dataclass default as the file holds it (degrees, lists)."""
    if fk.degrees:
        return to_degrees(value)
    if isinstance(value, tuple):
        return list(value)
    return value


def _file_type(hint: Any, fk: FileKey) -> Any:
    """The pydantic type in the file for a dataclass field annotation ``hint``."""
    if fk.check is not None:
        return Annotated[_plain_type(hint, fk), AfterValidator(fk.check)]
    return _plain_type(hint, fk)


def _plain_type(hint: Any, fk: FileKey) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if hint is bool:
        return bool
    if hint is str:
        return Annotated[str, Field(**fk.constraints)] if fk.constraints else Ident
    if origin is Literal:
        return hint
    if hint is float:
        return Annotated[float, Field(**(fk.constraints or {"ge": -MAX_M, "le": MAX_M}))]
    if hint is int:
        return Annotated[int, Field(**(fk.constraints or {"ge": -(2**31), "le": 2**31}))]
    if origin is tuple and args:
        if len(args) == 2 and args[1] is Ellipsis:
            item = _plain_type(args[0], fk)
            return Annotated[list[item], Field(max_length=10_000)]  # type: ignore[valid-type]
        if len(set(args)) == 1:
            item = _plain_type(args[0], fk)
            n = len(args)
            return Annotated[list[item], Field(min_length=n, max_length=n)]  # type: ignore[valid-type]
    if origin in (Union, types.UnionType) and type(None) in args:
        rest = [a for a in args if a is not type(None)]
        if len(rest) == 1:
            return _plain_type(rest[0], fk) | None
    raise TypeError(f"no file type for annotation {hint!r} of key {fk.key!r}")


def _factory(cls: type[BaseModel]) -> Callable[[], Any]:
    """``cls`` as a default factory (all of its keys have defaults)."""
    return lambda: cls()


SectionHook = Callable[[str, FileKey, Any], tuple[Any, Any] | None]
"""``(field name, file key, default) -> (pydantic type, FieldInfo)`` for a field a caller
builds itself (a nested section), or None for the generic rule."""


def section_fields(cls: type, hook: SectionHook | None = None) -> dict[str, Any]:
    """The pydantic fields (``name -> (type, FieldInfo)``) of dataclass ``cls``'s section,
    flattened fields included."""
    hints = typing.get_type_hints(cls)
    fields: dict[str, Any] = {}
    for fname, fk in file_keys(cls).items():
        default = default_of(cls, fname)
        custom = hook(fname, fk, default) if hook is not None else None
        if custom is not None:
            fields[fk.key] = custom
            continue
        if fk.flatten:
            fields.update(section_fields(type(default)))
            continue
        if dataclasses.is_dataclass(default):  # a nested section (tracker.autopilot)
            sub = section_model(type(default), f"{type(default).__name__}Model",
                                fk.description)
            fields[fk.key] = (sub, Field(default_factory=_factory(sub),
                                         description=fk.description))
            continue
        ftype = _file_type(hints[fname], fk)
        dflt = file_default(default, fk)
        if keyword.iskeyword(fk.key):  # ``lambda``: a field under the dataclass's own name
            fields[fname] = (ftype, Field(dflt, alias=fk.key, description=fk.description))
        else:
            fields[fk.key] = (ftype, Field(dflt, description=fk.description))
    return fields


def section_model(cls: type, name: str, doc: str, hook: SectionHook | None = None,
                  **extra: Any) -> type[Strict]:
    """A strict model with one key per field of dataclass ``cls``, defaults from ``cls``;
    ``extra`` adds or replaces fields (``name=(type, FieldInfo)``)."""
    fields = section_fields(cls, hook) | extra
    model: type[Strict] = create_model(name, __base__=Strict, __doc__=doc, **fields)
    return model


def _attr(model: BaseModel, fk: FileKey, fname: str) -> Any:
    return getattr(model, fname if keyword.iskeyword(fk.key) else fk.key)


def section_kwargs(cls: type, model: BaseModel, where: str,
                   nested: Callable[[str, Any], Any] | None = None) -> dict[str, Any]:
    """The keyword arguments of ``cls`` from its section model (file units -> SI, lists ->
    tuples); ``nested(field name, value)`` converts nested sections (None: unchanged)."""
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for fname, fk in file_keys(cls).items():
        if fk.flatten:
            sub = type(default_of(cls, fname))
            kwargs[fname] = build(sub, section_kwargs(sub, model, where), where)
            continue
        v = _attr(model, fk, fname)
        if fk.ordered and v is not None and v[0] > v[1]:
            raise ScenarioError(f"{where}.{fk.key}: must be [low, high] with low <= high, got "
                                f"[{_num(v[0])}, {_num(v[1])}]")
        if fk.degrees:
            if v == file_default(default_of(cls, fname), fk):
                v = default_of(cls, fname)  # the default to the bit, not via degrees
            elif isinstance(v, list):
                v = tuple(math.radians(x) for x in v)
            else:
                v = math.radians(v)
        elif isinstance(v, list) and typing.get_origin(hints[fname]) in (tuple, Union,
                                                                         types.UnionType):
            v = _tuples(v)
        elif isinstance(v, BaseModel) and nested is not None:
            v = nested(fname, v)
        kwargs[fname] = v
    return kwargs


def _tuples(v: Any) -> Any:
    """Lists (of lists) from a file as the tuples (of tuples) a frozen dataclass holds."""
    return tuple(_tuples(x) for x in v) if isinstance(v, list) else v


def build(cls: type, kwargs: dict[str, Any], where: str) -> Any:
    """``cls(**kwargs)``, its own validation errors as ``where: message``."""
    try:
        return cls(**kwargs)
    except (FluidnavError, ValueError, TypeError) as exc:
        raise ScenarioError(f"{where}: {' '.join(str(exc).split())}") from None


def section_from_model(cls: type, model: BaseModel, where: str) -> Any:
    """Dataclass ``cls`` from its section model (nested dataclass sections converted too)."""

    def nested(fname: str, value: BaseModel) -> Any:
        sub = type(default_of(cls, fname))
        return section_from_model(sub, value, f"{where}.{file_keys(cls)[fname].key}")

    return build(cls, section_kwargs(cls, model, where, nested), where)


def _num(v: float) -> str:
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)
