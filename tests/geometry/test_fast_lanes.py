"""The population-in-lanes fitness kernel (``fast._fused_lanes``, and ``_fused_lanes_ws`` in a reused
workspace) gives the one-vulture-at-a-time kernel's (``fast._fused_rows``) numbers bit for bit, and the
paper's CC-AVOA run is unchanged.

Bit for bit is the point: the lanes kernel exists only to make the paper run faster, and
docs/reproduction.md stays true only if every seeded run gives the same path.
"""
from __future__ import annotations

import hashlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import armplan
from armplan.geometry import fast
from armplan.geometry.distance import PUSH_MARGIN, REL_TOL
from armplan.problems.point import PointProblem
from armplan.world import world_from_dict


def _outputs(n):
    return [np.empty(n), np.empty(n), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.bool_)]


def _both(X, k, start, goal, sc, sr, smag, lo, hi, repair, passes):
    """(repaired X, outputs) of the rows kernel and of the lanes kernel on copies of ``X``."""
    d = len(start)
    scx, scy, scz = fast._columns(sc, d)
    z = np.zeros((0, d))
    out = []
    for lanes in (False, True):
        Y = X.copy()
        o = _outputs(len(X))
        if lanes:
            fast._fused_lanes(Y, k, start, goal, scx, scy, scz, sr, smag, REL_TOL, PUSH_MARGIN, passes, lo, hi,
                              repair, *o)
        else:
            fast._fused_rows(Y, k, start, goal, scx, scy, scz, sr, smag, z, z, np.zeros(0), REL_TOL, PUSH_MARGIN,
                             passes, lo, hi, repair, *o)
        out.append((Y, o))
    return out


def _assert_same_bits(res):
    (a, oa), (b, ob) = res
    assert a.tobytes() == b.tobytes()
    for u, v in zip(oa, ob):
        assert u.tobytes() == v.tobytes()


def _world(rng, d, S, span=50.0):
    sc = rng.uniform(0, span, size=(S, d))
    sr = rng.uniform(0.2, 0.2 * span, size=S)
    smag = np.maximum(np.abs(sc).max(axis=1), sr)  # as geometry.obstacles.sphere_mag
    return sc, sr, smag


@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([1, 2, 3]), S=st.sampled_from([0, 1, 5, 14, 33, 70]),
       N=st.sampled_from([1, 3, 50]), k=st.sampled_from([1, 4, 20]), repair=st.booleans(),
       passes=st.sampled_from([1, 3]))
def test_lanes_equal_rows_bit_for_bit(seed, d, S, N, k, repair, passes):
    """Random worlds (overlapping spheres, more than one 32-sphere mask chunk), populations with points
    inside spheres, on sphere surfaces, at centres, out of bounds, NaN and inf."""
    rng = np.random.default_rng(seed)
    sc, sr, smag = _world(rng, d, S)
    lo, hi = np.zeros(d), np.full(d, 50.0)
    X = rng.uniform(-5, 55, size=(N, k * d))
    W = X.reshape(N, k, d)
    for i in range(N):  # put some waypoints on the obstacles: centres, surfaces, just inside
        for j in range(k):
            u = rng.random()
            if S and u < 0.3:
                s = rng.integers(S)
                direction = rng.normal(size=d)
                direction /= np.linalg.norm(direction)
                W[i, j] = sc[s] + direction * sr[s] * rng.choice([0.0, 0.5, 1.0, 1.0 - 1e-12, 1.0 + 1e-12])
    if N > 1 and rng.random() < 0.5:
        X[rng.integers(N), rng.integers(k * d)] = rng.choice([np.nan, np.inf, -np.inf])
    if rng.random() < 0.3:  # duplicated vultures and a vulture at the start: zero-length segments
        X[-1] = X[0]
        X[0, :d] = 0.0
    start, goal = np.zeros(d), np.full(d, 50.0)
    _assert_same_bits(_both(X, k, start, goal, sc, sr, smag, lo, hi, repair, passes))



@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([1, 2, 3]), S=st.sampled_from([0, 5, 14, 40]),
       N=st.sampled_from([1, 7, 50]), k=st.sampled_from([1, 6, 20]), repair=st.booleans(),
       slack=st.sampled_from([0, 7]))
def test_lanes_in_a_dirty_reused_workspace(seed, d, S, N, k, repair, slack):
    """``_fused_lanes_ws`` in a workspace left dirty by garbage (NaN, huge numbers, random bits) gives the
    rows kernel's bits: nothing is read before it is written. ``slack``: extra room at the end of both
    arrays (the kernel must not depend on their exact lengths)."""
    rng = np.random.default_rng(seed)
    sc, sr, smag = _world(rng, d, S)
    lo, hi = np.zeros(d), np.full(d, 50.0)
    start, goal = np.zeros(d), np.full(d, 50.0)
    nf, ni = fast._lanes_sizes(N, k)
    assert [len(a) for a in fast.lanes_workspace(N, k)] == [nf, ni]
    Fw, Iw = np.empty(nf + slack), np.empty(ni + slack, dtype=np.int64)
    scx, scy, scz = fast._columns(sc, d)
    for _ in range(2):  # the second call finds the first call's leftovers too
        Fw[:] = rng.choice([np.nan, -np.inf, 1e300, -3.0, 0.0], size=Fw.shape)
        Iw[:] = rng.integers(-2**62, 2**62, size=Iw.shape)
        X = rng.uniform(-5, 55, size=(N, k * d))
        if N > 1 and rng.random() < 0.5:
            X[rng.integers(N), rng.integers(k * d)] = np.nan
        ref = _both(X, k, start, goal, sc, sr, smag, lo, hi, repair, 3)[0]
        Y, o = X.copy(), _outputs(N)
        fast._fused_lanes_ws(Y, k, start, goal, scx, scy, scz, sr, smag, REL_TOL, PUSH_MARGIN, 3, lo, hi, repair,
                             *o, Fw, Iw)
        _assert_same_bits([ref, (Y, o)])

@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([1, 2, 3]), far=st.sampled_from([0.0, 1e3, 1e9, 1e20]),
       repair=st.booleans())
def test_lanes_prefilter_tolerance_edges(seed, d, far, repair):
    """Segments whose bounding box lies within a few ulps of a sphere's grown radius on one axis (there the
    exact reject decides), in a population whose largest coordinate (one vulture far out, which grows the
    pre-filters' per-sphere tolerance above the segments' own) differs from theirs: still the rows' bits.
    ``far = 1e20`` is beyond the float32 repair pre-filter's range (session 8): its float64 fallback."""
    rng = np.random.default_rng(seed)
    S, N, k = 9, 8, 5
    sc, sr, smag = _world(rng, d, S)
    X = rng.uniform(0, 50, size=(N, k * d))
    W = X.reshape(N, k, d)
    for i in range(N - 1):
        for j in range(k - 1):  # waypoints j, j + 1 at offset r (1 + e) from a centre along one axis
            s, ax = rng.integers(S), rng.integers(d)
            off = sr[s] * (1.0 + rng.choice([-1e-15, 0.0, 1e-15, 1e-12, 2e-12])) + rng.choice([0.0, 50 * REL_TOL])
            p = sc[s].copy()
            p[ax] += off * rng.choice([-1.0, 1.0])
            W[i, j] = p
            W[i, j + 1] = p
            if d > 1:
                W[i, j + 1, (ax + 1) % d] += rng.uniform(-5, 5)
    if far:
        X[-1] = far * rng.uniform(0.5, 1.0, size=k * d)
    lo, hi = np.zeros(d), np.full(d, 50.0)
    start, goal = np.zeros(d), np.full(d, 50.0)
    _assert_same_bits(_both(X, k, start, goal, sc, sr, smag, lo, hi, repair, 3))


@pytest.mark.parametrize("world", ["2d-dense", "2d-sparse", "3d-moderate"])
def test_lanes_equal_rows_on_recorded_like_populations(world):
    """The bundled worlds with the problem's own arrays, populations spread over the bounds."""
    p = PointProblem(world)
    obj = p.population_objective(20, repair=True)
    k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, _ = obj.fused_args[0]
    assert len(bh) == 0  # these worlds take the lanes kernel
    rng = np.random.default_rng(3)
    for _ in range(5):
        X = rng.uniform(np.tile(lo, k), np.tile(hi, k), size=(50, k * len(lo)))
        for repair in (True, False):
            _assert_same_bits(_both(X, k, start, goal, sc, sr, smag, lo, hi, repair, passes))


def test_worlds_with_boxes_keep_the_rows_kernel():
    p = PointProblem(world_from_dict({"format": "armplan-world/1", "name": "b", "bounds": {"lower": [0, 0],
                     "upper": [10, 10]}, "start": [0, 0], "goal": [10, 10], "obstacles": [
                     {"type": "box", "center": [5, 5], "size": [2, 2]}, {"type": "sphere", "center": [2, 7],
                                                                                "radius": 1}]}))
    X = np.random.default_rng(0).uniform(0, 10, size=(20, 6))
    f = p.population_objective(3, repair=True)(X.copy())
    ref = PointProblem(p.world, backend="numpy").population_objective(3, repair=True)(X.copy())
    np.testing.assert_allclose(f, ref, rtol=1e-12)


#: sha256 (first 16 hex digits) of the best-so-far history and the path of the paper's CC-AVOA
#: (preset="paper", N=50, T=500, K=20) before the lanes kernel (commit 55a769d); they must not change
PINNED_PAPER = {("2d-dense", 0): "fc62586af5f00210", ("2d-dense", 1): "5db507ba494e062d",
                ("3d-moderate", 0): "af55900fa7652fe1", ("3d-moderate", 1): "23fc6a4a6b2ab658"}
#: the same digest of numpy's tan and power on a fixed probe, on the machine that pinned the runs: numpy
#: picks its SIMD tan/power by CPU (SVML with AVX-512), and a run's trajectory follows their last bits
PINNED_PROBE = "0f952e12982809e6"


def _digest(*arrays) -> str:
    m = hashlib.sha256()
    for a in arrays:
        m.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return m.hexdigest()[:16]


@pytest.mark.parametrize("world,seed", sorted(PINNED_PAPER))
def test_paper_run_is_unchanged(world, seed):
    rng = np.random.default_rng(20261216)
    xi, g = rng.random(4096), rng.standard_normal(4096)
    if _digest(np.tan((xi - 0.5) * np.pi), np.abs(g) ** (1.0 / 1.5)) != PINNED_PROBE:
        pytest.skip("numpy's tan/power give other last bits on this CPU: the pinned run hashes do not apply "
                    "(test_lanes_equal_rows_* still compare the kernels)")
    r = armplan.planners.get("ccavoa", preset="paper").solve(PointProblem(world), rng=seed)
    assert _digest(r.history, r.path) == PINNED_PAPER[world, seed]
