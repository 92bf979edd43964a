"""The standard suite: deterministic, feasible by construction; its store and summary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fluidnav.bench import standard
from fluidnav.bench.standard import CATEGORIES, SuiteSpec, episode, episode_ids, parse_id
from fluidnav.bench.store import Key, Row, Store
from fluidnav.bench.summary import ALL, summarize, summary_csv, summary_markdown
from fluidnav.bench.witness import find_witness, fly, witness_clearance
from fluidnav.errors import ScenarioError
from fluidnav.obstacles import ObstacleSet, sphere
from fluidnav.sim.config import Scenario


@pytest.mark.parametrize("dims", [3, 2])
@pytest.mark.parametrize("category", CATEGORIES)
def test_every_category_draws_a_feasible_scene_the_same_everywhere(category: str,
                                                                    dims: int) -> None:
    ep = episode(SuiteSpec(), category, dims, 3)
    standard.episode.cache_clear()
    again = episode(SuiteSpec(), category, dims, 3)
    assert again.data == ep.data and again.scenario == ep.scenario
    sc = ep.scenario
    assert sc.dims == dims and sc.obstacles
    assert ep.witness.clearance_m >= standard.MARGIN
    assert ep.witness.time_s <= 0.6 * sc.t_max_s
    # the witness is right: flown again, it keeps the margin from every obstacle
    w = find_witness(sc, need_m=standard.MARGIN)
    assert w == ep.witness
    moving = [o.is_moving for o in sc.obstacles]
    assert any(moving) == (category in standard.MOVING)
    if category in ("sudden", "late-fast"):
        assert all(o.appear_at is not None and o.appear_at > 0 for o in sc.obstacles)


def test_another_seed_family_or_index_draws_another_scene() -> None:
    a = episode(SuiteSpec(), "traffic", 3, 0).data["obstacles"]
    assert episode(SuiteSpec(seed=1000), "traffic", 3, 0).data["obstacles"] != a
    assert episode(SuiteSpec(), "traffic", 3, 1).data["obstacles"] != a


def test_a_scene_without_a_way_through_has_no_witness() -> None:
    # a sphere appearing right in front of the vehicle: nothing can turn in time
    rock = sphere((12.0, 0.0, 10.0), 8.0, appear_at=1.0)
    sc = Scenario(goal=(100.0, 0.0, 10.0), obstacles=(rock,))
    assert find_witness(sc, need_m=1.0) is None
    # seen from the start, the same rock is passed
    assert find_witness(Scenario(goal=(100.0, 0.0, 10.0), obstacles=(
        sphere((40.0, 0.0, 10.0), 8.0),)), need_m=1.0) is not None


def test_the_witness_clearance_is_the_true_clearance() -> None:
    """The compiled check against the obstacle's own distance, sample by sample."""
    vessel = sphere((40.0, -30.0, 10.0), 3.0, velocity=(0.0, 1.0, 0.0))
    lim = np.array([math.radians(15), math.radians(10), math.radians(30), 0.5, 0.5])
    path = np.empty((400, 3))
    n = fly(np.array([0.0, 0.0, 10.0]), 0.0, np.array([80.0, 0.0, 10.0]), 1.5, lim,
            np.zeros(3), 5.0, math.radians(40.0), 0.0, 10.0, 0.25, 1.0, path)
    assert n > 0
    data = np.ascontiguousarray(ObstacleSet.from_obstacles([vessel]).data)
    got = witness_clearance(path, n, 0.25, data, np.array([-math.inf]), 0.5, math.inf)
    t = 0.25 * np.arange(n)
    slow = min(float(vessel.distance(path[s], t[s])) for s in range(n)) - 0.5
    assert got == pytest.approx(slow, abs=1e-9)


def test_episode_ids_round_trip() -> None:
    ids = episode_ids(2, categories=("crossing", "sudden"), dims=(3, 2))
    assert ids[:3] == ["crossing-3d-0000", "crossing-3d-0001", "crossing-2d-0000"]
    assert [parse_id(i) for i in ids[-1:]] == [("sudden", 2, 1)]
    with pytest.raises(ScenarioError, match="not an episode id: 'crossing-4d-0000'"):
        parse_id("crossing-4d-0000")
    with pytest.raises(ScenarioError, match="current: unknown category 'nope'"):
        SuiteSpec(currents=(("nope", (0.1, 0.0)),))


def test_a_current_per_category() -> None:
    spec = SuiteSpec(currents=(("crossing", (0.0, 0.3, 0.0)),))
    ep = episode(spec, "crossing", 3, 0)
    assert ep.scenario.current_mps == (0.0, 0.3, 0.0)
    assert ep.witness.clearance_m >= standard.MARGIN  # flown in the current
    assert episode(spec, "crossing", 2, 0).scenario.current_mps == (0.0, 0.3)
    assert episode(spec, "head-on", 3, 0).scenario.current_mps is None


def _row(i: int, planner: str, status: str, clear: float) -> Row:
    return Row(key=Key("standard-1", f"crossing-3d-{i:04d}", planner, "cfg", i),
               category="crossing", dims=3, status=status,
               metrics={"min_clearance_m": clear, "path_length_ratio": 1.0 + 0.01 * i,
                        "smoothness_deg_per_m": 2.0, "plan_hist": [[40, 10], [80, 1]]})


def test_the_store_keeps_one_row_per_key(tmp_path) -> None:
    path = tmp_path / "bench.sqlite"
    with Store(path) as store:
        assert store.add([_row(0, "hybrid", "reached", 3.0)]) == 1
        assert store.add([_row(0, "hybrid", "collided", -1.0), _row(1, "hybrid", "reached",
                                                                    2.0)]) == 1
    with Store(path) as store:  # reopened: the first row is the one kept
        rows = store.rows("standard-1")
        assert [r.status for r in rows] == ["reached", "reached"]
        assert store.keys("standard-1") == {r.key for r in rows}
        assert store.rows("other") == []


def test_the_summary_counts_and_ranks() -> None:
    rows = [_row(i, "hybrid", "reached", 2.0 + i) for i in range(20)]
    rows += [_row(i, "vo", "reached" if i % 4 else "collided", -0.5 if i % 4 == 0 else 1.0)
             for i in range(20)]
    cells = summarize(rows)
    h, v = cells[("hybrid", "crossing", 3)], cells[("vo", ALL, 0)]
    assert (h.episodes, h.success, h.collision) == (20, 1.0, 0.0)
    assert (v.success, v.collision, v.timeout) == (0.75, 0.25, 0.0)
    assert h.clearance_p5_m == pytest.approx(np.percentile(2.0 + np.arange(20), 5))
    assert h.path_ratio == pytest.approx(1.095)
    # 10 cycles in bin 40 and one in bin 80: the median in the first, the p95 in the second
    assert h.plan_ms_median == pytest.approx(10 ** (-3 + 40.5 * 0.05))
    assert h.plan_ms_p95 == pytest.approx(10 ** (-3 + 80.5 * 0.05))
    md = summary_markdown(cells)
    assert "| crossing (moving) | **100** | 75 |" in md
    lines = summary_csv(cells).splitlines()
    assert lines[0].startswith("planner,category,dims,episodes,success")
    assert "hybrid,crossing,3,20,1,0,0," in lines[1]


def test_the_same_version_and_seed_draw_the_same_scenes_in_another_process() -> None:
    """Nothing but (suite version, seed family, episode id) decides a scene: a fresh
    interpreter that draws the episodes in another order gets the same files."""
    import hashlib
    import json
    import subprocess
    import sys

    ids = ["traffic-3d-0001", "late-fast-2d-0000", "narrow-gap-3d-0002"]
    code = ("import hashlib, json\nfrom fluidnav.bench.standard import SuiteSpec, episode, "
            "parse_id\n"
            f"for eid in {ids[::-1]!r}:\n"
            "    ep = episode(SuiteSpec(), *parse_id(eid))\n"
            "    print(eid, hashlib.sha256(json.dumps(ep.data, sort_keys=True).encode())"
            ".hexdigest())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=300).stdout.split()
    there = dict(zip(out[::2], out[1::2], strict=True))
    for eid in ids:
        data = episode(SuiteSpec(), *parse_id(eid)).data
        assert there[eid] == hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()
