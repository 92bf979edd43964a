"""World.within without its k-d tree (up to TREE_MIN static obstacles) against the tree."""

from __future__ import annotations

import numpy as np
import pytest

from fluidnav.obstacles import cuboid, sphere
from fluidnav.sim import world as world_mod
from fluidnav.sim.world import World


def _obstacles(rng: np.random.Generator, n_static: int) -> list:
    obs = [sphere(c, float(rng.uniform(0.5, 4))) if k % 2 else
           cuboid(c, tuple(rng.uniform(0.5, 3, 3)), orientation=tuple(rng.uniform(-1, 1, 3)))
           for k, c in enumerate(rng.uniform(-120, 120, (n_static, 3)))]
    obs += [sphere(c, 2.0, velocity=tuple(rng.uniform(-1, 1, 3)),
                   appear_at=float(rng.uniform(0, 50)) if k % 3 else None)
            for k, c in enumerate(rng.uniform(-120, 120, (12, 3)))]
    return obs


@pytest.mark.parametrize("seed", range(4))
def test_rows_at_once_equal_the_tree(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(seed)
    obs = _obstacles(rng, 150)
    plain = World(obs, 3, grow_m=1.0)
    assert plain._tree is None
    monkeypatch.setattr(world_mod, "TREE_MIN", 0)
    tree = World(obs, 3, grow_m=1.0)
    assert tree._tree is not None
    for _ in range(30):
        p = rng.uniform(-100, 100, 3)
        t = float(rng.uniform(0, 60))
        r = float(rng.uniform(5, 80))
        got = plain.within(p, t, r)
        assert got.dtype == np.int64
        assert got.tolist() == tree.within(p, t, r).tolist()
