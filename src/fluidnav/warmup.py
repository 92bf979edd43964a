"""Compile the numba kernels ahead of the first run (``fluidnav compile``).

Numba compiles a kernel the first time it is called and caches the machine code (``cache=True``,
see :mod:`fluidnav._cache` for where); later processes load it in milliseconds. The first run
after installing therefore spends about a minute compiling, most of it in the rolling
optimiser's search, the flow, the MPC and the clearance (``benchmarks/bench_startup.py``
measures it). :func:`compile_kernels` runs small versions of what runs do (a 3-D demo episode
with every layer, a 2-D one, the flow with fixed coefficients and the rate law, the point
vehicle, the public flow and the point model), so that every kernel they call, with the
argument types they call it with, is compiled and cached: ``make`` calls it after installing,
and ``make wheel`` ships its cache in the wheel.

Examples
--------
>>> [name for name, _ in WORKLOADS][:2]
['harbour, hybrid + rolling + MPC (3-D)', 'planar, hybrid (2-D)']
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from .flow import FlowParams, integrate_point_model, ubar
from .obstacles import ObstacleSet, circle, sphere
from .scenarios.load import DEFAULT_SCENARIO, load_scenario
from .sim.config import Scenario
from .sim.episode import run_episode
from .tracking import TrackerConfig

__all__ = ["WORKLOADS", "compile_kernels"]


def _episode(name: str, t_max_s: float | None = None,
             edit: Callable[[Scenario], Scenario] | None = None) -> Callable[[], None]:
    def run() -> None:
        sc = load_scenario(name).scenario
        if t_max_s is not None:
            sc = dataclasses.replace(sc, t_max_s=min(sc.t_max_s, t_max_s))
        run_episode(edit(sc) if edit is not None else sc)

    return run


def _flow_alone(sc: Scenario) -> Scenario:
    """The flow with fixed coefficients and the rate law (issue 3's configuration)."""
    planner = dataclasses.replace(sc.planner, name="ifds",
                                  rolling=dataclasses.replace(sc.planner.rolling, enabled=False))
    return dataclasses.replace(sc, planner=planner, tracker=TrackerConfig(name="rate"))


def _point_vehicle(sc: Scenario) -> Scenario:
    return dataclasses.replace(sc, vehicle=dataclasses.replace(sc.vehicle, model="point"))


def _remus100() -> None:
    """The REMUS 100 in a cross-current past a crossing vessel: its RK4, the fin autopilots,
    ILOS and the compiled steps between planning cycles (:mod:`fluidnav.sim.steps`)."""
    from .scenarios.load import builtin_text, parse_text, scenario_from_data

    data = parse_text(builtin_text("crossing"))
    data.update(vehicle={"model": "remus100"}, dt_s=0.02, dt_plan_s=0.1, t_max_s=4.0,
                current={"kind": "constant", "velocity_mps": [0.0, 0.3, 0.0]},
                tracker={"guidance": "ilos"})
    run_episode(scenario_from_data(data).scenario)


def _flow() -> None:
    """The public flow and the point model, in 3-D and in the plane (the field pictures)."""
    params = FlowParams(speed=1.5)
    for dim, obstacle in ((3, sphere((20.0, 0.0, 5.0), 4.0)), (2, circle((20.0, 0.0), 4.0))):
        oset = ObstacleSet.from_obstacles([obstacle, obstacle.grown(1.5)])
        goal = np.zeros(dim)
        goal[0] = 40.0
        ubar(np.zeros((4, dim)), goal, oset, params)
        integrate_point_model(start=np.zeros(dim), goal=goal, obstacles=[obstacle],
                              params=params, dt=0.5, tol=1.0, max_steps=200)


WORKLOADS: list[tuple[str, Callable[[], None]]] = [
    (f"{DEFAULT_SCENARIO}, hybrid + rolling + MPC (3-D)", _episode(DEFAULT_SCENARIO)),
    ("planar, hybrid (2-D)", _episode("planar", 40.0)),
    ("crossing, the flow alone and the rate law", _episode("crossing", 30.0, _flow_alone)),
    ("sphere, the point vehicle", _episode("sphere", 20.0, _point_vehicle)),
    ("the REMUS 100 in a current: ILOS, its autopilots, the compiled steps", _remus100),
    ("the public flow and the point model", _flow),
]
"""What :func:`compile_kernels` runs, in order: (what, function)."""


def compile_kernels(progress: Callable[[float], None] | None = None) -> list[str]:
    """Run every workload of :data:`WORKLOADS` once, which compiles and caches the kernels.

    Parameters
    ----------
    progress : callable, optional
        Called with the fraction of the workloads done, after each.

    Returns
    -------
    list of str
        What was run.
    """
    done = []
    for k, (name, work) in enumerate(WORKLOADS):
        work()
        done.append(name)
        if progress is not None:
            progress((k + 1) / len(WORKLOADS))
    return done
