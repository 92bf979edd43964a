"""Every registered planner passes the checker; the checker catches faulty planners."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fluidnav import FlowParams, PlannerError
from fluidnav.obstacles import ObstacleSet, sphere
from fluidnav.planners import PLANNERS, Command, HybridPlanner, IFDSPlanner, check_planner
from fluidnav.planners.base import Observation, PlannerConfig, make_planner
from fluidnav.rolling import RollingConfig
from fluidnav.sim.config import Scenario
from fluidnav.vehicles import VehicleParams

SLOW_TURNS = VehicleParams(max_yaw_rate=math.radians(10))


def _instances(dims: int) -> list:
    flow = FlowParams(speed=1.5)
    return [
        IFDSPlanner(flow, dims),
        IFDSPlanner(flow, dims, rolling=RollingConfig(enabled=True)),
        HybridPlanner(IFDSPlanner(flow, dims), vehicle=SLOW_TURNS),
        HybridPlanner(IFDSPlanner(flow, dims, rolling=RollingConfig(enabled=True))),
    ]


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("index", range(4))
def test_every_planner_passes_the_checker(dims: int, index: int) -> None:
    planner = _instances(dims)[index]
    assert planner.name in PLANNERS
    check_planner(planner)


def test_registry_names() -> None:
    assert {"ifds", "hybrid"} <= set(PLANNERS)
    assert PLANNERS.origin("hybrid") == "built-in"


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("name", PLANNERS.names())
def test_every_registered_planner_builds_from_a_scenario_and_passes(dims: int, name: str) -> None:
    for module in getattr(PLANNERS.get(name), "requires", ()):
        pytest.importorskip(module, reason=f"planner {name!r} needs {module} (its extra)")
    start, goal = ((0.0, 0.0, 10.0), (100.0, 0.0, 10.0)) if dims == 3 else ((0.0, 0.0),
                                                                            (100.0, 0.0))
    sc = Scenario(dims=dims, start=start, goal=goal, planner=PlannerConfig(name=name))
    planner = make_planner(sc)
    assert planner.name == name and planner.dims == dims
    check_planner(planner)


def test_an_unknown_planner_name_lists_the_registered_ones() -> None:
    with pytest.raises(ValueError, match=r"planner.name: unknown name 'nope' \(registered: .*"
                       r"hybrid"):
        make_planner(Scenario(planner=PlannerConfig(name="nope")))


class _Mutating:
    name = "mutating"
    dims = 3

    def reset(self, seed: int | None = None) -> None:
        pass

    def plan(self, observation: Observation) -> Command:
        observation.position[0] += 1.0
        return Command(direction=np.array([1.0, 0, 0]), target=np.zeros(3), path_psi=0.0)


class _Random:
    name = "random"
    dims = 3

    def __init__(self) -> None:
        self.rng = np.random.default_rng()

    def reset(self, seed: int | None = None) -> None:
        pass  # ignores the seed: not reproducible

    def plan(self, observation: Observation) -> Command:
        d = self.rng.normal(size=3)
        return Command(direction=d / np.linalg.norm(d), target=np.zeros(3), path_psi=0.0)


class _NaN(_Mutating):
    def plan(self, observation: Observation) -> Command:
        return Command(direction=np.array([1.0, 0, 0]), target=np.array([np.nan, 0, 0]),
                       path_psi=0.0)


@pytest.mark.parametrize(
    ("planner", "message"),
    [
        (_Mutating(), "plan() mutated observation.position"),
        (_Random(), "not deterministic for the same seed"),
        (_NaN(), "target is not finite"),
        (object(), "does not implement Planner"),
    ],
)
def test_checker_catches_faults(planner: object, message: str) -> None:
    with pytest.raises(PlannerError, match=message.replace("(", r"\(").replace(")", r"\)")):
        check_planner(planner)  # type: ignore[arg-type]


def test_hybrid_evades_a_head_on_vessel_and_tracks_open_water() -> None:
    planner = HybridPlanner(IFDSPlanner(FlowParams(speed=1.5), 3), vehicle=SLOW_TURNS)
    vessel = sphere((20.0, 0.0, 10.0), 2.0, velocity=(-1.0, 0.0, 0.0))
    ob = Observation(t=0.0, position=np.array([0.0, 0.0, 10.0]), velocity=np.array([1.5, 0, 0]),
                     heading=0.0, pitch=0.0, speed=1.5, goal=np.array([100.0, 0.0, 10.0]),
                     obstacles=ObstacleSet.from_obstacles([vessel.grown(1.5)]))
    cmd = planner.plan(ob)
    assert cmd.mode == "evade"
    assert cmd.threat == 0
    # the guidance point leaves the vessel's line
    assert abs(cmd.target[1]) > 1.0
    open_water = Observation(t=0.0, position=np.array([0.0, 0.0, 10.0]),
                             velocity=np.array([1.5, 0, 0]), heading=0.0, pitch=0.0, speed=1.5,
                             goal=np.array([100.0, 0.0, 10.0]), obstacles=ObstacleSet.empty(3))
    after = planner.plan(open_water)
    assert after.mode == "track"  # heading already agrees with the flow
