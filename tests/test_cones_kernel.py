"""The compiled cones (cones/kernel.py) against the vectorised numpy form they replace.

Every field of ``_Cones`` must be the same value (bit for bit, NaN where NaN) for the shapes a
planning cycle uses: one own velocity against K obstacles, C candidate velocities against K,
one pair; in 2-D and 3-D, with the degenerate cases of cone.py's docstring mixed in.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from fluidnav.cones.cone import (
    ConeGeometry,
    _Cones,
    _cones,
    _maybe_on_course,
    _threats,
    cone_geometries_prepared,
    cone_geometry,
)
from fluidnav.cones.kernel import any_maybe_on_course, any_threat
from fluidnav.cones.reference import cones_numpy


def _same(fast: _Cones, slow: _Cones) -> None:
    for name, a, b in zip(_Cones._fields, fast, slow, strict=True):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape, name
        assert a.dtype == b.dtype, name
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name


def _scene(rng: np.random.Generator, dim: int, k: int) -> tuple[np.ndarray, ...]:
    """A vehicle and k obstacles, with coincident, inside, parallel, still and fast ones."""
    pa = rng.normal(0.0, 5.0, dim)
    va = rng.normal(0.0, 1.0, dim)
    pb = pa + rng.normal(0.0, 20.0, (k, dim))
    vb = rng.normal(0.0, 1.0, (k, dim))
    rad = rng.uniform(0.0, 6.0, k)
    kind = rng.integers(0, 8, k)
    pb[kind == 1] = pa  # coincident centres
    vb[kind == 2] = va  # no relative motion
    pb[kind == 3] = pa + 0.5 * rad[kind == 3, None] * rng.normal(size=(int(np.sum(kind == 3)),
                                                                   dim)) / 10  # inside
    par = kind == 4  # head-on: r parallel to V_AB
    pb[par] = pa + 3.0 * (va - vb[par])
    vb[kind == 5] *= 4.0  # faster than the vehicle: infeasible edges
    vert = kind == 6  # a vertical line of sight and relative velocity
    if dim == 3 and vert.any():
        pb[vert] = pa + np.array([0.0, 0.0, 10.0])
        vb[vert] = va - np.array([0.0, 0.0, 1.0])
    vb[kind == 7] = 0.0
    return pa, va, pb, vb, rad


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("seed", range(40))
def test_kernel_equals_numpy_for_the_cycle_shapes(dim: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    k = int(rng.integers(1, 12))
    pa, va, pb, vb, rad = _scene(rng, dim, k)
    ref = va + rng.normal(0.0, 0.3, dim) if seed % 2 else va
    # one own velocity against K (assess), C candidates against K (the evasive velocity)
    _same(_cones(pa, va, pb, vb, rad, v_ref=ref), cones_numpy(pa, va, pb, vb, rad, ref))
    cands = rng.normal(0.0, 1.0, (3, 1, dim))
    cands[0, 0] = vb[0]
    _same(_cones(pa, cands, pb, vb, rad, v_ref=ref), cones_numpy(pa, cands, pb, vb, rad, ref))
    # one pair (cone_geometry), the turn measured from va itself
    _same(_cones(pa, va, pb[0], vb[0], np.asarray(rad[0])),
          cones_numpy(pa, va, pb[0], vb[0], np.asarray(rad[0])))


vec3 = st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=200, deadline=None)
@given(pa=vec3, va=vec3, pb=vec3, vb=vec3, rad=st.floats(0.0, 30.0))
@example(  # (d closing)**2 on a 0-d array is libm's pow, 1 ulp off the product here
    pa=np.array([0.0, 0.0, -5.960464477539063e-08]), va=np.array([0.0, 28.68666331159602, 8.0]),
    pb=np.array([0.0, 28.68666331159602, 8.0]), vb=np.array([0.0, 0.0, -6.3619833681250455]),
    rad=6.0)
def test_kernel_equals_numpy_for_any_pair(pa: np.ndarray, va: np.ndarray, pb: np.ndarray,
                                          vb: np.ndarray, rad: float) -> None:
    r = np.asarray(rad)
    _same(_cones(pa, va, pb, vb, r), cones_numpy(pa, va, pb, vb, r))
    _same(_cones(pa[:2], va[:2], pb[:2], vb[:2], r), cones_numpy(pa[:2], va[:2], pb[:2],
                                                                 vb[:2], r))


def test_other_shapes_fall_back_to_numpy() -> None:
    rng = np.random.default_rng(1)
    pa, va, pb, vb, rad = _scene(rng, 3, 4)
    pas = pa + rng.normal(0.0, 1.0, (4, 3))  # one position per obstacle
    _same(_cones(pas, va, pb, vb, rad), cones_numpy(pas, va, pb, vb, rad))


@pytest.mark.parametrize("dim", [2, 3])
def test_compiled_prefilter_equals_numpy(dim: int) -> None:
    rng = np.random.default_rng(10 + dim)
    seen = set()
    for _ in range(400):
        k = int(rng.integers(1, 6))
        pa, va, pb, vb, rad = _scene(rng, dim, k)
        want = bool(_maybe_on_course(pa, va, pb, vb, rad).any())
        assert any_maybe_on_course(pa, va, pb, vb, rad) == want
        seen.add(want)
        for j in range(k):  # each obstacle alone, where rounding would show
            one = bool(_maybe_on_course(pa, va, pb[j:j + 1], vb[j:j + 1], rad[j:j + 1])[0])
            assert any_maybe_on_course(pa, va, pb[j:j + 1], vb[j:j + 1], rad[j:j + 1]) == one
    assert seen == {True, False}


@pytest.mark.parametrize("measure", ["edge", "relative"])
@pytest.mark.parametrize("dim", [2, 3])
def test_compiled_threat_test_equals_numpy(dim: int, measure: str) -> None:
    """``any_threat`` (assess's early return) says what ``_threats(_cones(...)).any()`` says,
    on scenes with every degenerate case, for slow and quick turners and timing factors."""
    rng = np.random.default_rng(30 + dim)
    seen = set()
    for _ in range(400):
        k = int(rng.integers(1, 10))
        pa, va, pb, vb, rad = _scene(rng, dim, k)
        vd = va + rng.normal(0.0, 0.5, dim) if rng.random() < 0.5 else va
        omega = float(rng.choice([0.05, 0.2, 1.0]))
        kappa = float(rng.choice([0.5, 1.0, 3.0]))
        want = bool(_threats(_cones(pa, vd, pb, vb, rad, v_ref=va), omega, kappa,
                             measure).any())  # type: ignore[arg-type]
        assert any_threat(pa, vd, va, pb, vb, rad, omega, kappa, measure == "edge") == want
        seen.add(want)
    assert seen == {True, False}


@pytest.mark.parametrize("dim", [2, 3])
def test_two_velocities_in_one_call_equal_cone_geometry_of_each(dim: int) -> None:
    """``cone_geometries_prepared`` (the hybrid planner's hold: the proposal and the velocity
    now against the obstacle it evades, the turns measured from the velocity now) equals
    ``cone_geometry`` of each, bit for bit: every field for the velocity now, all but the
    turns and the chosen edge for the proposal."""
    rng = np.random.default_rng(40 + dim)
    turn_fields = {"edge_turn", "chosen_edge", "chosen_velocity"}
    for _ in range(300):
        pa, va, pb, vb, rad = _scene(rng, dim, 1)
        prop = va + rng.normal(0.0, 0.7, dim)
        ahead, now = cone_geometries_prepared(pa, np.stack((prop, va)), pb[0], vb[0],
                                              float(rad[0]), va)
        for got, want, skip in ((ahead, cone_geometry(pa, prop, pb[0], vb[0], float(rad[0])),
                                 turn_fields),
                                (now, cone_geometry(pa, va, pb[0], vb[0], float(rad[0])),
                                 set())):
            for name in ConeGeometry.__slots__:
                if name in skip:
                    continue
                a, b = np.asarray(getattr(got, name)), np.asarray(getattr(want, name))
                assert a.dtype == b.dtype, name
                assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
