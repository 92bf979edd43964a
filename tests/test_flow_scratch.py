"""The flow in reused scratch arrays (flow.kernel._ubar_ws, the rolling search's path) against
ubar_point_into, bit for bit: one scratch for many points and for sets of fewer obstacles."""

from __future__ import annotations

import numpy as np
import pytest

import fluidnav as fn
from fluidnav.flow import ubar_point_into
from fluidnav.flow.kernel import _ubar_ws, ubar_scratch


def _set(rng: np.random.Generator, k: int, dim: int) -> np.ndarray:
    obs = []
    for j in range(k):
        c = rng.uniform(-40.0, 40.0, dim)
        v = rng.uniform(-1.0, 1.0, dim) if j % 3 == 0 else np.zeros(dim)
        if dim == 2:
            obs.append(fn.circle(c, float(rng.uniform(1, 4)), velocity=v))
        elif j % 2:
            obs.append(fn.sphere(c, float(rng.uniform(1, 4)), velocity=v))
        else:
            obs.append(fn.cuboid(c, rng.uniform(1.0, 3.0, 3), orientation=rng.uniform(-1, 1, 3),
                                 velocity=v))
    return np.ascontiguousarray(fn.ObstacleSet.from_obstacles(obs).data)


@pytest.mark.parametrize("dim", [2, 3])
def test_scratch_flow_equals_the_kernel(dim: int) -> None:
    rng = np.random.default_rng(dim)
    scr = ubar_scratch(40, dim)  # more rows than any set below
    prm = fn.FlowParams(speed=1.5, sigma0=0.4).array
    goal = np.full(dim, 100.0)
    for k in (0, 1, 3, 8, 25, 40):
        data = _set(rng, k, dim)
        for _ in range(20):
            p = rng.uniform(-50.0, 50.0, dim)
            a, b = np.empty(dim), np.empty(dim)
            ubar_point_into(p, goal, data, prm, a)
            _ubar_ws(p, goal, data, prm, b, scr)
            assert a.tobytes() == b.tobytes(), (k, p)
