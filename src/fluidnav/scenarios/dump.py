"""The scenario as run: every key with its value, in file units, and its YAML text.

``scenario.yaml`` of a run directory is :func:`dump_yaml` of :func:`as_run_dict`: loading it
again gives an equal scenario, with every default filled in.

Examples
--------
>>> from fluidnav.scenarios import load_scenario
>>> text = dump_yaml(as_run_dict(load_scenario("sphere").model, seed=3))
>>> "seed: 3" in text and "max_yaw_rate_dps: 15.0" in text
True
"""

from __future__ import annotations

from typing import Any

import yaml

from . import schema as S
from .load import yaml12_floats

__all__ = ["as_run_dict", "dump_yaml"]


def as_run_dict(model: S.ScenarioModel, *, seed: int | None = None) -> dict[str, Any]:
    """The scenario as run: every key with its value, defaults filled in, in file units.

    Loading :func:`dump_yaml` of this again gives an equal :class:`Scenario`.

    Parameters
    ----------
    model : ScenarioModel
    seed : int, optional
        The seed actually used (``--seed``), written instead of the file's.
    """
    d = model.model_dump(mode="json", by_alias=True)
    if seed is not None:
        d["seed"] = int(seed)
    first = ("shape", "id", "center_m")
    last = ("orientation_deg", "velocity_mps", "trajectory", "appear_at_s")
    d["obstacles"] = [
        {k: o[k] for k in first}
        | {k: v for k, v in o.items() if k not in first + last}
        | {k: o[k] for k in last}
        for o in d["obstacles"]
    ]
    return d


@yaml12_floats
class _Dumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):  # type: ignore[misc]
    """Block mappings; lists of scalars inline (``[x, y, z]``); a string that reads as a
    YAML 1.2 float quoted. Written by libyaml where PyYAML has it (the same text, 5 times
    faster)."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = all(not isinstance(x, dict | list) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def dump_yaml(run_dict: dict[str, Any]) -> str:
    """YAML text of a run dict (key order kept, lists of numbers inline)."""
    return yaml.dump(
        run_dict, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=100,
        allow_unicode=True,
    )
