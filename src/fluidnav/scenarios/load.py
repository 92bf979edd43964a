"""Scenario files and built-in names in, validated :class:`~fluidnav.sim.config.Scenario` out.

The pipeline is: bytes -> UTF-8 text -> YAML or JSON -> :class:`~.schema.ScenarioModel`
(pydantic, strict) -> semantic checks -> :class:`~fluidnav.sim.config.Scenario` (SI units,
radians). Every failure on the way is a :class:`~fluidnav.errors.ScenarioError` whose message is
one line naming the place and the value, e.g. ``obstacles[2].radius_m: must be > 0, got -1``.

Examples
--------
>>> loaded = load_scenario("sphere")
>>> loaded.scenario.name, len(loaded.scenario.obstacles)
('sphere', 1)
>>> import math
>>> round(math.degrees(loaded.scenario.vehicle.max_yaw_rate), 9)
15.0
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from .. import obstacles as _obs
from ..errors import FluidnavError, ScenarioError
from ..obstacles import SHAPES_2D, SHAPES_3D, Obstacle
from ..planners.base import PLANNERS, PlannerConfig
from ..sensing import SENSORS
from ..sim.config import Scenario, TrackerConfig
from ..sim.currents import CURRENTS
from ..vehicles import VEHICLES
from . import keys as K
from . import schema as S
from .checks import check_reachable
from .messages import format_validation_error, num, one_line, show

__all__ = [
    "LoadedScenario",
    "DEFAULT_SCENARIO",
    "MAX_FILE_BYTES",
    "load_scenario",
    "load_file",
    "load_builtin",
    "scenario_from_data",
    "parse_text",
    "to_scenario",
    "builtin_names",
    "builtin_descriptions",
    "builtin_text",
    "format_validation_error",
]

DEFAULT_SCENARIO = "harbour"
"""The built-in that ``fluidnav demo`` runs."""

MAX_FILE_BYTES = 16 * 2**20
"""Largest scenario file read, bytes."""

_LIBRARY = "library"


@dataclass(frozen=True, slots=True)
class LoadedScenario:
    """A validated scenario: the file's model and the dataclass the core runs.

    Attributes
    ----------
    model : ScenarioModel
        As validated, in file units (degrees), defaults filled in.
    scenario : Scenario
        In SI units and radians.
    source : str
        The path read, or ``builtin:<name>``.
    """

    model: S.ScenarioModel
    scenario: Scenario
    source: str

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self.scenario.name


# -- text ----------------------------------------------------------------------------------------


def yaml12_floats(cls: type[Any]) -> type[Any]:
    """Make ``cls``, a YAML loader or dumper class, take YAML 1.2 floats (``1e-3``) for numbers:
    a loader reads them as floats, a dumper quotes a string that looks like one (so that a
    scenario named ``1e3`` reads back as that name)."""
    cls.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(
            r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
            |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
            |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
            |[-+]?\.(?:inf|Inf|INF)
            |\.(?:nan|NaN|NAN))$""",
            re.X,
        ),
        list("-+0123456789."),
    )
    return cls


@yaml12_floats
class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """Safe YAML with YAML 1.2 floats (``1e-3`` is a number) and duplicate keys rejected; read
    by libyaml where PyYAML has it (7 times faster on a 20-obstacle file), the same data."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            duplicate = key in seen
            seen.add(key)
        except TypeError:  # unhashable: construct_mapping reports it
            continue
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
    return loader.construct_mapping(node, deep=True)


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_mapping)


_one_line = one_line
_num = num
_show = show


def _yaml_message(exc: yaml.YAMLError) -> str:
    if isinstance(exc, yaml.reader.ReaderError):
        return (
            f"not a text file: unacceptable character #x{exc.character:04x} "
            f"at position {exc.position}"
        )
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or getattr(exc, "context", None) or str(exc)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"invalid YAML{where}: {_one_line(problem)}"


def _json_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise ScenarioError(f"invalid JSON: duplicate key {k!r}")
        out[k] = v
    return out


def parse_text(text: str, *, fmt: str = "yaml") -> Any:
    """Parse scenario text (``fmt`` ``"yaml"`` or ``"json"``) into plain Python data.

    Raises
    ------
    ScenarioError
        Invalid YAML or JSON, or nesting too deep, with a one-line message.
    """
    try:
        if fmt == "json":
            return json.loads(text, object_pairs_hook=_json_pairs)
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except json.JSONDecodeError as exc:
        raise ScenarioError(
            f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}"
        ) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(_yaml_message(exc)) from None
    except RecursionError:
        raise ScenarioError("nested too deeply") from None


def _read_text(path: Path) -> str:
    try:
        if path.is_dir():
            raise ScenarioError("is a directory, not a scenario file")
        with path.open("rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"cannot read: {exc.strerror or exc}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(f"larger than {MAX_FILE_BYTES // 2**20} MiB; not a scenario file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None


# -- semantic checks and conversion ----------------------------------------------------------


def _fail(path: str, message: str) -> ScenarioError:
    return ScenarioError(f"{path}: {message}")


def _check_len(path: str, values: list[float] | None, n: int) -> None:
    if values is not None and len(values) != n:
        raise _fail(path, f"must have {n} items in a {n}-D scenario, got {len(values)}")


def _label(k: int, o: Any) -> str:
    return f"obstacle {o.id!r} (obstacles[{k}])" if o.id else f"obstacles[{k}] ({o.shape})"


_OPTION_MODELS: dict[type, type[K.Strict]] = {}


def _planner_options(name: str, options: dict[str, Any]) -> Any:
    """The planner's own ``options``, validated by its ``Options`` dataclass (strict)."""
    cls = PLANNERS.get(name)
    opts_cls = getattr(cls, "Options", None)
    if opts_cls is None:
        if options:
            key = next(iter(options))
            raise _fail(f"planner.options.{key}", f"unknown key (planner {name!r} takes no "
                        "options)")
        return None
    model = _OPTION_MODELS.get(opts_cls)
    if model is None:
        model = _OPTION_MODELS[opts_cls] = K.section_model(
            opts_cls, f"{opts_cls.__name__}Model", f"Options of planner {name!r}.")
    try:
        validated = model.model_validate(options)
    except ValidationError as exc:
        raise ScenarioError(format_validation_error(exc, model, "planner.options")) from None
    return K.section_from_model(opts_cls, validated, "planner.options")


def _vehicle(m: S.ScenarioModel) -> Any:
    cls = VEHICLES.get(m.vehicle.model)
    return K.section_from_model(cls.Params, m.vehicle, "vehicle")


def _sensor(m: S.ScenarioModel) -> Any:
    cls = SENSORS.get(m.sensor.model)
    return K.section_from_model(cls.Params, m.sensor, "sensor")


def _current(m: S.ScenarioModel) -> Any:
    """The ``current`` section as its dataclass (None when absent)."""
    if m.current is None:
        return None
    if m.current_mps is not None:
        raise _fail("current", "give either current or current_mps, not both")
    cls = CURRENTS[m.current.kind]
    spec = K.section_from_model(cls, m.current, "current")
    if m.current.kind == "constant":
        _check_len("current.velocity_mps", list(spec.velocity_mps), m.dims)
    if m.current.kind == "profile" and m.dims == 2:
        raise _fail("current.kind", "a depth profile needs a 3-D scenario, got 'profile' "
                    "with dims 2")
    return spec


def _planner(m: S.ScenarioModel) -> PlannerConfig:
    p: Any = m.planner
    if p.name not in PLANNERS:
        raise _fail("planner.name", f"unknown planner {p.name!r} (registered: "
                    f"{', '.join(PLANNERS.names())})")
    config = K.section_from_model(PlannerConfig, p, "planner")
    return replace(config, options=_planner_options(p.name, dict(p.options)))


def _check_family(k: int, shape: Any, dims: Any) -> None:
    """A 3-D shape in a 2-D scenario (or the reverse): one line naming the shapes to use."""
    where = f"obstacles[{k}].shape"
    if shape in SHAPES_3D and dims == 2:
        raise _fail(where, f"{shape!r} is a 3-D shape, in a 2-D scenario (use one of "
                    f"{', '.join(SHAPES_2D)}, with [x, y] positions)")
    if shape in SHAPES_2D and dims == 3:
        raise _fail(where, f"{shape!r} is a 2-D shape, in a 3-D scenario (use one of "
                    f"{', '.join(SHAPES_3D)})")


def _build_obstacle(k: int, o: Any, dims: int) -> Obstacle:
    where = f"obstacles[{k}]"
    _check_family(k, o.shape, dims)
    traj = o.trajectory
    if traj is not None:
        for j in range(1, len(traj)):
            if not traj[j][0] > traj[j - 1][0]:
                raise _fail(f"{where}.trajectory[{j}][0]", f"times must increase, got "
                            f"{_num(traj[j][0])} after {_num(traj[j - 1][0])}")
        if o.velocity_mps is not None:
            raise _fail(f"{where}.velocity_mps", "cannot be given with a trajectory (it sets the "
                        "velocity)")
        if o.center_m is not None and list(o.center_m) != list(traj[0][1:]):
            raise _fail(f"{where}.center_m", f"must be the first trajectory point "
                        f"{_show(traj[0][1:])} or be left out, got {_show(o.center_m)}")
        center = tuple(traj[0][1:])
    elif o.center_m is None:
        raise _fail(f"{where}.center_m", "required key is missing (or give a trajectory)")
    else:
        center = tuple(o.center_m)
    if dims == 3:
        orientation = tuple(math.radians(a) for a in o.orientation_deg)
    else:
        orientation = (math.radians(o.orientation_deg), 0.0, 0.0)
    kw: dict[str, Any] = {
        "id": o.id,
        "orientation": orientation,
        "velocity": tuple(o.velocity_mps) if o.velocity_mps is not None else (),
        "trajectory": tuple(tuple(r) for r in traj) if traj is not None else None,
        "appear_at": o.appear_at_s,
        "known": o.known,
    }
    try:
        match o.shape:
            case "sphere" | "circle":
                make = _obs.sphere if dims == 3 else _obs.circle
                return make(center, o.radius_m, **kw)
            case "ellipsoid":
                return _obs.ellipsoid(center, tuple(o.semi_axes_m), **kw)
            case "ellipse":
                return _obs.ellipse(center, tuple(o.semi_axes_m), **kw)
            case "cylinder":
                return _obs.cylinder(center, o.radius_m, o.height_m, exponent=o.exponent, **kw)
            case "cone":
                return _obs.cone(center, o.radius_m, o.height_m, **kw)
            case "cuboid":
                return _obs.cuboid(center, tuple(o.half_extents_m), exponent=o.exponent, **kw)
            case "rectangle":
                return _obs.rectangle(center, tuple(o.half_extents_m), exponent=o.exponent, **kw)
            case "superquadric":
                return _obs.superquadric(center, tuple(o.semi_axes_m), tuple(o.exponents), **kw)
            case "superellipse":
                return _obs.superellipse(center, tuple(o.semi_axes_m), tuple(o.exponents), **kw)
    except (FluidnavError, ValueError, TypeError) as exc:
        raise _fail(where, _one_line(str(exc))) from None
    raise _fail(f"{where}.shape", f"unknown shape {o.shape!r}")  # pragma: no cover


def _inside(o: Obstacle, point: tuple[float, ...], t: float, grow: float) -> bool:
    """Whether ``point`` is closer than ``grow`` to the envelope at ``t`` (or inside it)."""
    local = o.to_local(point, t)
    if any(abs(float(x)) > s + grow for x, s in zip(local, o.semi_axes, strict=True)):
        return False  # every envelope lies in the box of its semi-axes (obstacle frame)
    return bool(float(o.distance(point, t)) < grow)


def to_scenario(m: S.ScenarioModel) -> Scenario:
    """The dataclass the core runs, after the checks no single key can make.

    Raises
    ------
    ScenarioError
        Lengths that disagree with ``dims``; depth limits; 2-D scenes with pitch; start inside
        an obstacle that exists at ``t = 0`` (grown by the vehicle's radius); goal or a waypoint
        inside a static obstacle's planning envelope (grown by the vehicle's radius and the
        safety margin: :func:`~.checks.check_reachable`); duplicate obstacle ids;
        trajectories; and whatever the dataclasses themselves reject.
    """
    d = m.dims
    _check_len("start.position_m", m.start.position_m, d)
    _check_len("goal.position_m", m.goal.position_m, d)
    for i, wm in enumerate(m.waypoints_m):
        _check_len(f"waypoints_m[{i}]", wm, d)
    _check_len("current_mps", m.current_mps, d)
    for key in ("dt_plan_s", "dt_control_s"):
        period = getattr(m, key)
        if period is not None and period < m.dt_s:
            raise _fail(key, f"must be >= dt_s ({_num(m.dt_s)}), got {_num(period)}")
    if m.t_max_s < m.dt_s:
        raise _fail("t_max_s", f"must be >= dt_s ({_num(m.dt_s)}), got {_num(m.t_max_s)}")
    if m.t_max_s / m.dt_s > S.MAX_STEPS:
        raise _fail("t_max_s", f"must be at most {S.MAX_STEPS} steps of dt_s, got "
                    f"{_num(m.t_max_s)} / {_num(m.dt_s)}")
    if abs(m.start.pitch_deg) > m.vehicle.max_pitch_deg:
        raise _fail("start.pitch_deg", f"must be within +-{_num(m.vehicle.max_pitch_deg)} "
                    f"(vehicle.max_pitch_deg), got {_num(m.start.pitch_deg)}")
    if d == 2:
        if m.start.pitch_deg != 0:
            raise _fail("start.pitch_deg", f"must be 0 in a 2-D scenario, got "
                        f"{_num(m.start.pitch_deg)}")
        if m.depth_limits_m is not None:
            raise _fail("depth_limits_m", f"only for dims 3, got {_show(m.depth_limits_m)} in a "
                        "2-D scenario")
    depth_limits: tuple[float, float] | None = None
    if m.depth_limits_m is not None:
        lo, hi = m.depth_limits_m
        if not lo < hi:
            raise _fail("depth_limits_m", f"must be [min, max] with min < max, got "
                        f"{_show(m.depth_limits_m)}")
        depth_limits = (lo, hi)
        points = [("start.position_m", m.start.position_m), ("goal.position_m",
                  m.goal.position_m)] + [(f"waypoints_m[{i}]", w) for i, w in
                                         enumerate(m.waypoints_m)]
        for path, pt in points:
            if not lo <= pt[2] <= hi:
                raise _fail(path, f"depth {_num(pt[2])} is outside depth_limits_m "
                            f"[{_num(lo)}, {_num(hi)}]")
    ids: dict[str, int] = {}
    for k, om in enumerate(m.obstacles):
        if om.id:
            if om.id in ids:
                raise _fail(f"obstacles[{k}].id", f"duplicate id {om.id!r} (also "
                            f"obstacles[{ids[om.id]}])")
            ids[om.id] = k
    obstacles = tuple(_build_obstacle(k, om, d) for k, om in enumerate(m.obstacles))

    vehicle = _vehicle(m)
    planner = _planner(m)
    sd = S.StartModel.model_fields
    scenario = Scenario(
        name=m.name,
        description=m.description,
        dims=d,
        dt_s=m.dt_s,
        dt_plan_s=m.dt_plan_s,
        dt_control_s=m.dt_control_s,
        t_max_s=m.t_max_s,
        stall_s=m.stall_s,
        seed=m.seed,
        vehicle=vehicle,
        start=tuple(m.start.position_m),
        heading=_rad(m.start.heading_deg, Scenario, "heading", sd["heading_deg"].default),
        pitch=_rad(m.start.pitch_deg, Scenario, "pitch", sd["pitch_deg"].default),
        goal=tuple(m.goal.position_m),
        goal_tolerance_m=m.goal.tolerance_m,
        waypoints=tuple(tuple(w) for w in m.waypoints_m),
        depth_limits_m=depth_limits,
        sensor=_sensor(m),
        current_mps=tuple(m.current_mps) if m.current_mps is not None else None,
        current=_current(m),
        planner=planner,
        tracker=K.section_from_model(TrackerConfig, m.tracker, "tracker"),
        obstacles=obstacles,
    )

    start, radius = scenario.start, vehicle.radius_m
    for k, (om, o) in enumerate(zip(m.obstacles, obstacles, strict=True)):
        if o.exists_at(0.0) and _inside(o, start, 0.0, radius):
            raise _fail("start.position_m", f"inside {_label(k, om)} at t = 0 (grown by the "
                        f"vehicle radius {_num(radius)} m)")
    check_reachable(scenario)
    return scenario


def _rad(value: float, cls: type, name: str, file_default: Any) -> float:
    """Degrees to radians, the dataclass default itself when the file holds the default."""
    if value == file_default:
        return float(K.default_of(cls, name))
    return math.radians(value)


def scenario_from_data(data: Any, *, source: str = "<data>") -> LoadedScenario:
    """Validate parsed data (a mapping) and convert it.

    Raises
    ------
    ScenarioError
        With a one-line message ``path: problem, got value`` (no file name).
    """
    if data is None:
        raise ScenarioError("the file is empty (expected a mapping with schema_version, start, "
                            "goal, ...)")
    if not isinstance(data, dict):
        kind = {list: "a list", str: "a string", int: "a number", float: "a number",
                bool: "a boolean"}.get(type(data), type(data).__name__)
        raise ScenarioError(f"scenario: must be a mapping of keys (schema_version, start, goal, "
                            f"...), got {kind}")
    try:
        model = S.ScenarioModel.model_validate(data)
    except ValidationError as exc:
        obstacles = data.get("obstacles")
        if isinstance(obstacles, list):  # a shape of the other family: its keys' lengths fail
            for k, o in enumerate(obstacles):
                if isinstance(o, dict):
                    _check_family(k, o.get("shape"), data.get("dims", K.default_of(Scenario,
                                                                                   "dims")))
        raise ScenarioError(format_validation_error(exc)) from None
    except RecursionError:
        raise ScenarioError("nested too deeply") from None
    return LoadedScenario(model=model, scenario=to_scenario(model), source=source)


# -- files and built-ins -----------------------------------------------------------------------


_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")


def _load_text(text: str, *, fmt: str, label: str, source: str, stem: str) -> LoadedScenario:
    try:
        data = parse_text(text, fmt=fmt)
        if isinstance(data, dict) and "name" not in data and _NAME.match(stem):
            data = {**data, "name": stem}
        return scenario_from_data(data, source=source)
    except ScenarioError as exc:
        raise ScenarioError(f"{label}: {exc}") from None


def load_file(path: str | Path) -> LoadedScenario:
    """Load a YAML (or ``.json``) scenario file.

    A file without ``name`` takes its file name (without the suffix) as the name.

    Raises
    ------
    ScenarioError
        ``<path>: <place>: <problem>``, one line.
    """
    p = Path(path)
    try:
        text = _read_text(p)
    except ScenarioError as exc:
        raise ScenarioError(f"{p}: {exc}") from None
    fmt = "json" if p.suffix.lower() == ".json" else "yaml"
    return _load_text(text, fmt=fmt, label=str(p), source=str(p), stem=p.stem)


def _library() -> Any:
    return resources.files("fluidnav.scenarios").joinpath(_LIBRARY)


def builtin_names() -> list[str]:
    """Names of the built-in scenarios, sorted."""
    return sorted(
        e.name[: -len(".yaml")] for e in _library().iterdir() if e.name.endswith(".yaml")
    )


def builtin_text(name: str) -> str:
    """The YAML text of built-in ``name``."""
    if name not in builtin_names():
        raise ScenarioError(f"{name!r}: no such built-in scenario (one of "
                            f"{', '.join(builtin_names())})")
    return str(_library().joinpath(f"{name}.yaml").read_text(encoding="utf-8"))


def builtin_descriptions() -> list[tuple[str, str]]:
    """``(name, first line of its description)`` of every built-in, without validating."""
    out = []
    for name in builtin_names():
        data = parse_text(builtin_text(name))
        desc = str(data.get("description", "")) if isinstance(data, dict) else ""
        out.append((name, desc.strip().splitlines()[0] if desc.strip() else ""))
    return out


def load_builtin(name: str) -> LoadedScenario:
    """Load built-in scenario ``name`` (see :func:`builtin_names`)."""
    text = builtin_text(name)
    return _load_text(text, fmt="yaml", label=name, source=f"builtin:{name}", stem=name)


def load_scenario(source: str | Path) -> LoadedScenario:
    """Load a scenario from a file path or a built-in name.

    An existing file wins over a built-in of the same name.

    Parameters
    ----------
    source : str or Path
        A YAML or JSON file, or the name of a built-in (``fluidnav scenarios`` lists them).

    Returns
    -------
    LoadedScenario

    Raises
    ------
    ScenarioError
        A file that does not exist and is not a built-in, or any problem in the file; one line.
    """
    text = str(source)
    path = Path(source)
    if isinstance(source, Path) or path.exists():
        return load_file(path)
    if text in builtin_names():
        return load_builtin(text)
    if path.suffix.lower() in (".yaml", ".yml", ".json") or "/" in text or "\\" in text:
        raise ScenarioError(f"{text}: no such file")
    raise ScenarioError(f"{text}: no such file or built-in scenario (built-ins: "
                        f"{', '.join(builtin_names())})")
