"""Pydantic's validation errors as one line: ``path: problem, got value``.

``obstacles[2].radius_m: must be > 0, got -1``; ``planner: unknown key 'rh0' (did you mean
'rho0'?)``. The tags of the file's tagged unions (an obstacle's ``shape``, the vehicle's
``model``) are left out of the path.

Examples
--------
>>> from pydantic import ValidationError
>>> from fluidnav.scenarios.schema import ScenarioModel
>>> try:
...     ScenarioModel.model_validate({"schema_version": 1, "start": {"position_m": [0, 0, 5]},
...                                   "goal": {"position_m": [9, 0, 5]},
...                                   "vehicle": {"speed_mps": -1.0}})
... except ValidationError as exc:
...     print(format_validation_error(exc))
vehicle.speed_mps: must be > 0, got -1
"""

from __future__ import annotations

import difflib
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from . import schema as S

__all__ = ["format_validation_error", "one_line", "show", "num"]


def one_line(text: str) -> str:
    """``text`` with every run of white space as one space."""
    return " ".join(str(text).split())


def num(v: float) -> str:
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def show(v: Any, limit: int = 60) -> str:
    """A value as the user wrote it, short (numbers without a needless ``.0``)."""

    def text(x: Any, depth: int = 0) -> str:
        if depth > 5:
            return "..."
        if x is None:
            return "null"
        if isinstance(x, bool):
            return "true" if x else "false"
        if isinstance(x, int):
            return str(x) if abs(x) < 10**30 else f"{str(x)[:12]}... ({len(str(x))} digits)"
        if isinstance(x, float):
            return num(x)
        if isinstance(x, str):
            return repr(x[:limit])
        if isinstance(x, list | tuple):
            return "[" + ", ".join(text(y, depth + 1) for y in x[:20]) + "]"
        if isinstance(x, dict):
            items = list(x.items())[:20]
            return "{" + ", ".join(f"{text(k, depth + 1)}: {text(w, depth + 1)}"
                                   for k, w in items) + "}"
        return repr(x)[:limit]

    s = one_line(text(v))
    return s if len(s) <= limit else s[: limit - 3] + "..."


def _is_tag(loc: tuple[int | str, ...], i: int) -> bool:
    """Is ``loc[i]`` the tag of a tagged union (``obstacles[k].<shape>``, ``vehicle.<model>``)?"""
    item = loc[i]
    if i >= 2 and loc[i - 2] == "obstacles" and isinstance(loc[i - 1], int):
        return item in S.SHAPE_MODELS
    return i == 1 and loc[0] in ("vehicle", "current") and item in S.TAGGED[str(loc[0])][1]


def _path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for i, item in enumerate(loc):
        if isinstance(item, int):
            out += f"[{item}]"
        elif _is_tag(loc, i):
            continue
        else:
            out += ("." if out else "") + str(item)
    return out


def _unwrap_model(annotation: Any) -> Any:
    """The model class, or the models of a tagged union by tag, inside a field annotation."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        if arg is S.SphereModel:
            return S.SHAPE_MODELS
        if arg is S.VEHICLE_MODELS.get("kinematic"):
            return S.VEHICLE_MODELS
        if arg is S.CURRENT_MODELS.get("constant"):
            return S.CURRENT_MODELS
        found = _unwrap_model(arg)
        if found is not None:
            return found
    return None


def _keys_at(loc: tuple[int | str, ...], root: Any = None) -> list[str]:
    """The keys a mapping at ``loc`` of ``root`` (the scenario) may have (for 'did you mean')."""
    cur: Any = S.ScenarioModel if root is None else root
    for item in loc:
        if isinstance(cur, dict):  # a tagged union: the tag chooses the model
            if isinstance(item, str) and item in cur:
                cur = cur[item]
            continue
        if isinstance(item, int) or not (isinstance(cur, type) and issubclass(cur, BaseModel)):
            continue
        fields = {(f.alias or n): f for n, f in cur.model_fields.items()}
        if item not in fields:
            return []
        cur = _unwrap_model(fields[item].annotation)
        if cur is None:
            return []
    if isinstance(cur, dict):
        return [k for k, m in S.TAGGED.values() if m is cur][:1]
    if isinstance(cur, type) and issubclass(cur, BaseModel):
        return [(f.alias or n) for n, f in cur.model_fields.items()]
    return []


_NAME_RULE = "letters, digits, '.', '_' or '-' (at most 64, starting with a letter or digit)"


def _describe(err: Any, root: Any = None, prefix: str = "") -> str:
    """One pydantic error (a dict of ``ValidationError.errors()``) as ``path: message``."""
    loc = tuple(err.get("loc", ()))
    path = ".".join(p for p in (prefix, _path(loc)) if p).replace(".[", "[") or "scenario"
    kind = err.get("type", "")
    ctx = err.get("ctx") or {}
    value = err.get("input")
    got = f", got {show(value)}"
    if kind == "missing":
        return f"{path}: required key is missing"
    if kind == "extra_forbidden":
        parent = ".".join(p for p in (prefix, _path(loc[:-1])) if p) or "scenario"
        key = loc[-1] if loc else "?"
        hint = ""
        close = difflib.get_close_matches(str(key), _keys_at(loc[:-1], root), n=1, cutoff=0.6)
        if close:
            hint = f" (did you mean {close[0]!r}?)"
        return f"{parent}: unknown key {key!r}{hint}"
    bounds = {
        "greater_than": (">", "gt"),
        "greater_than_equal": (">=", "ge"),
        "less_than": ("<", "lt"),
        "less_than_equal": ("<=", "le"),
    }
    if kind in bounds:
        op, k = bounds[kind]
        return f"{path}: must be {op} {num(ctx.get(k, float('nan')))}{got}"
    simple = {
        "finite_number": "must be a finite number",
        "float_type": "must be a number",
        "int_type": "must be an integer",
        "bool_type": "must be true or false",
        "string_type": "must be a string",
        "list_type": "must be a list",
        "tuple_type": "must be a list",
        "dict_type": "must be a mapping of keys",
        "model_type": "must be a mapping of keys",
        "model_attributes_type": "must be a mapping of keys",
    }
    if kind in simple:
        return f"{path}: {simple[kind]}{got}"
    if kind == "literal_error":
        return f"{path}: must be one of {ctx.get('expected')}{got}"
    if kind == "too_short":
        return f"{path}: must have at least {ctx.get('min_length')} items, got " \
               f"{ctx.get('actual_length')}"
    if kind == "too_long":
        return f"{path}: must have at most {ctx.get('max_length')} items, got " \
               f"{ctx.get('actual_length')}"
    if kind == "string_too_long":
        return f"{path}: must be at most {ctx.get('max_length')} characters long"
    if kind == "string_pattern_mismatch":
        rule = _NAME_RULE if path == "name" else "a single line without control characters"
        return f"{path}: must be {rule}{got}"
    if kind == "union_tag_invalid" and (path == "vehicle" or loc[:1] == ("vehicle",)):
        models = ", ".join(S.VEHICLE_MODELS)
        tag = value.get("model") if isinstance(value, dict) else ctx.get("tag")
        if not isinstance(tag, str):
            return f"vehicle.model: must be a model name (one of {models}), got {show(tag)}"
        return f"vehicle.model: unknown model {show(tag)} (one of {models})"
    if kind == "union_tag_invalid" and (path == "current" or loc[:1] == ("current",)):
        kinds = ", ".join(S.CURRENT_MODELS)
        tag = value.get("kind") if isinstance(value, dict) else ctx.get("tag")
        return f"current.kind: unknown kind {show(tag)} (one of {kinds})"
    if kind == "union_tag_invalid":
        shapes = ", ".join(S.SHAPE_MODELS)
        tag = value.get("shape") if isinstance(value, dict) else ctx.get("tag")
        if not isinstance(tag, str):
            return f"{path}.shape: must be a shape name (one of {shapes}), got {show(tag)}"
        return f"{path}.shape: unknown shape {show(tag)} (one of {shapes})"
    if kind == "union_tag_not_found":
        return f"{path}.shape: required key is missing (one of {', '.join(S.SHAPE_MODELS)})"
    if kind == "value_error":
        return f"{path}: {one_line(str(ctx.get('error', err.get('msg', ''))))}"
    msg = str(err.get("msg", "invalid"))
    return f"{path}: {one_line(msg[:1].lower() + msg[1:])}{got}"


def format_validation_error(exc: ValidationError, root: Any = None, prefix: str = "") -> str:
    """The first error of ``exc`` as one line, with ``(and N more errors)`` when there are more."""
    errors = exc.errors(include_url=False)
    if not errors:  # pragma: no cover - pydantic always reports one
        return "invalid scenario"
    first = _describe(errors[0], root, prefix)
    more = len(errors) - 1
    if more:
        first += f" (and {more} more error{'s' if more > 1 else ''})"
    return first


