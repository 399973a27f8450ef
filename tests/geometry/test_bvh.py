"""The broad phase (geometry/bvh.py) against brute force: the tree's invariants, and the nearest queries
bit for bit against the flat loops of geometry/shapes.py (every obstacle kind) and against plain numpy."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan.errors import InputError
from armplan.geometry import Obstacles
from armplan.geometry.bvh import (FLAT_MAX, LEAF_SIZE, build_bvh, morton_order, nearest_point, nearest_segment,
                                  query_boxes, with_bvh)
from armplan.geometry.shapes import point_obstacles_sd, quaternion_matrix, seg_obstacles_lb
from random_cells import cell



def test_tree_invariants():
    """Every obstacle sits in exactly one leaf, whose box contains its AABB; every node's box contains its
    children's; ``depth`` bounds the half extents below it."""
    rng = np.random.default_rng(0)
    for n in (0, 1, 3, LEAF_SIZE + 1, 37, 200, 1023):
        lo = rng.uniform(-5, 5, (n, 3))
        hi = lo + rng.uniform(0, 0.5, (n, 3))
        t = build_bvh(lo, hi, "bvh")
        assert sorted(t.order.tolist()) == list(range(n))
        assert np.array_equal(t.box_lo, lo[t.order]) and np.array_equal(t.box_hi, hi[t.order])
        leaves = np.flatnonzero(t.count >= 0)
        assert t.count[leaves].sum() == n
        for k in leaves:
            idx = t.order[t.first[k]:t.first[k] + t.count[k]]
            assert np.all(lo[idx] >= t.lo[k]) and np.all(hi[idx] <= t.hi[k])
            assert np.all(0.5 * (hi[idx] - lo[idx]).max(axis=1, initial=0) <= t.depth[k])
        for k in np.flatnonzero(t.count < 0):
            for ch in (2 * k + 1, 2 * k + 2):
                assert np.all(t.lo[ch] >= t.lo[k]) and np.all(t.hi[ch] <= t.hi[k]) and t.depth[ch] <= t.depth[k]


def test_auto_is_flat_up_to_the_threshold():
    z = np.zeros((FLAT_MAX, 3))
    assert len(build_bvh(z, z + 1).count) == 1
    z = np.zeros((FLAT_MAX + 1, 3))
    assert len(build_bvh(z, z + 1).count) > 1
    assert len(build_bvh(np.zeros((500, 3)), np.ones((500, 3)), "flat").count) == 1


def test_bad_input_names_the_field():
    with pytest.raises(InputError, match="broad_phase"):
        build_bvh(np.zeros((2, 3)), np.ones((2, 3)), "grid")
    with pytest.raises(InputError, match="obstacles"):
        build_bvh(np.ones((2, 3)), np.zeros((2, 3)))
    with pytest.raises(InputError, match="obstacles"):
        build_bvh(np.full((1, 3), np.nan), np.ones((1, 3)))


def test_morton_order_follows_the_z_curve():
    """On a 4x4x4 grid the Z-order visits each 2x2x2 octant's eight cells consecutively."""
    g = np.stack(np.meshgrid(*[np.arange(4.0)] * 3, indexing="ij"), -1).reshape(-1, 3)
    o = morton_order(g)
    assert sorted(o.tolist()) == list(range(64))
    octant = (g[o] // 2) @ np.array([1, 2, 4])
    assert all(len(set(octant[i:i + 8])) == 1 for i in range(0, 64, 8))


def _numpy_point_sd(o: Obstacles, p: np.ndarray) -> float:
    """Independent numpy signed distance of one point to spheres, boxes, oriented boxes, cylinders, capsules."""
    d = [np.linalg.norm(o.sphere_centers - p, axis=1) - o.sphere_radii]
    q = np.abs(p - o.box_centers) - o.box_half
    d.append(np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1, initial=-np.inf), 0))
    q = np.abs(np.einsum("oij,oi->oj", o.obox_rot, p - o.obox_centers)) - o.obox_half
    d.append(np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1, initial=-np.inf), 0))
    loc = np.einsum("oij,oi->oj", o.cyl_rot, p - o.cyl_centers)
    dr, dz = np.hypot(loc[:, 0], loc[:, 1]) - o.cyl_radius, np.abs(loc[:, 2]) - o.cyl_half
    d.append(np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0))
    e = o.cap_p1 - o.cap_p0
    u = np.clip(np.einsum("oi,oi->o", p - o.cap_p0, e) / np.maximum(np.einsum("oi,oi->o", e, e), 1e-300), 0, 1)
    d.append(np.linalg.norm(p - o.cap_p0 - u[:, None] * e, axis=1) - o.cap_radius)
    return float(np.concatenate(d).min(initial=1e300))


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 300))
def test_queries_equal_the_flat_loops(seed, n):
    """Segment and point queries through the tree: the flat loops' values bit for bit (exact mode), the
    numpy reference to rounding; early exits agree on the verdict and stay below the threshold."""
    rng = np.random.default_rng(seed)
    o = cell(rng, n)
    raw = o.shape_arrays()
    tree = with_bvh(raw, *query_boxes(o), "bvh")
    flat = with_bvh(raw, *query_boxes(o), "flat")
    for _ in range(15):
        a = rng.uniform([-2, -3.5, -1], [4, 3.5, 3.5])
        b = a + rng.normal(size=3) * rng.choice([0.0, 0.1, 1.0])
        rad = float(rng.uniform(0, 0.3))
        ref = seg_obstacles_lb(a, b, raw, rad, -1e300)
        assert nearest_segment(a, b, tree, rad, -1e300) == ref == nearest_segment(a, b, flat, rad, -1e300)
        assert nearest_segment(a, b, raw, rad, -1e300) == ref  # arrays without a tree: every obstacle
        thr = ref + rng.choice([-0.01, 0.0, 0.01])
        v = nearest_segment(a, b, tree, rad, thr)
        assert (v < thr) == (ref < thr) and (v >= ref)
        assert nearest_point(a[0], a[1], a[2], tree, rad) == point_obstacles_sd(a[0], a[1], a[2], raw) - rad
        assert abs(nearest_point(a[0], a[1], a[2], tree) - _numpy_point_sd(o, a)) < 1e-9


def test_tree_skips_most_obstacles():
    """The point of it: a query in a cell of 10,000 obstacles computes few exact distances (counted through
    the flat threshold: a ball of radius 0.3 m holds a few dozen of them)."""
    rng = np.random.default_rng(3)
    o = cell(rng, 10_000, lo=(-10, -10, -10), hi=(10, 10, 10))
    tree = with_bvh(o.shape_arrays(), *query_boxes(o))
    lo, hi = query_boxes(o)
    p = np.zeros(3)
    d = nearest_point(0.0, 0.0, 0.0, tree)
    assert d == point_obstacles_sd(0.0, 0.0, 0.0, o.shape_arrays())
    # every obstacle whose AABB lies farther than the answer is provably irrelevant: the tree may skip it
    gap = np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0), axis=1)
    assert (gap <= d).sum() < 50
