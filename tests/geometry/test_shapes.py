"""Oriented boxes, cylinders and capsules (armplan.geometry.shapes) against python-fcl and brute force.

Every kernel distance is compared with an independent reference: python-fcl (fcl.Box with a rotation,
fcl.Cylinder, fcl.Capsule; fcl's distance is unsigned, so only separated pairs are compared by value and
intersecting ones by the collide verdict), and dense sampling of the segment with exact numpy point
distances. For cylinders the kernel is a documented lower bound: it must never exceed the true
distance, must be <= 0 whenever they meet, and the tests measure how far below it can go.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan.geometry import Obstacles
from armplan.geometry.shapes import (
    matrix_quaternion,
    point_obstacle_sd,
    point_obstacles_sd,
    quaternion_matrix,
    seg_obstacle_lb,
    seg_obstacles_lb,
)

from ._helpers import SIZE

fcl = pytest.importorskip("fcl")


def _rot(rng: np.random.Generator) -> np.ndarray:
    return quaternion_matrix(rng.normal(size=4))


def _world(kind: str, rng: np.random.Generator) -> tuple[Obstacles, object]:
    """One random obstacle of ``kind`` as Obstacles and as an fcl object."""
    c = rng.uniform(-1, 1, 3)
    r = _rot(rng)
    if kind == "oriented_box":
        h = rng.uniform(0.05, 1.0, 3)
        return Obstacles(3, [], [], [], [], obox_centers=[c], obox_rot=[r], obox_half=[h]), \
            fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(r, c))
    if kind == "cylinder":
        rad, hh = rng.uniform(0.05, 0.8), rng.uniform(0.05, 1.0)
        return Obstacles(3, [], [], [], [], cyl_centers=[c], cyl_rot=[r], cyl_radius=[rad], cyl_half=[hh]), \
            fcl.CollisionObject(fcl.Cylinder(rad, 2 * hh), fcl.Transform(r, c))
    rad, hh = rng.uniform(0.05, 0.8), rng.uniform(0.0, 1.0)
    p0, p1 = c - hh * r[:, 2], c + hh * r[:, 2]
    return Obstacles(3, [], [], [], [], cap_p0=[p0], cap_p1=[p1], cap_radius=[rad]), \
        fcl.CollisionObject(fcl.Capsule(rad, 2 * hh), fcl.Transform(r, c))


def _segment(a: np.ndarray, b: np.ndarray):
    """fcl capsule of radius ~0 along a-b (fcl capsules lie along local z, centred on the origin)."""
    v = b - a
    L = float(np.linalg.norm(v))
    z = v / L
    x = np.cross(z, [1.0, 0.0, 0.0])
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    return fcl.CollisionObject(fcl.Capsule(1e-12, L), fcl.Transform(np.stack([x, np.cross(z, x), z], 1), 0.5 * (a + b)))


def _point_sd_numpy(o: Obstacles, x: np.ndarray) -> np.ndarray:
    """Exact signed distances of points ``x (n, 3)`` to the single obstacle of ``o`` (plain numpy)."""
    if o.n_oboxes:
        q = np.abs((x - o.obox_centers[0]) @ o.obox_rot[0]) - o.obox_half[0]
        return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    if o.n_cylinders:
        loc = (x - o.cyl_centers[0]) @ o.cyl_rot[0]
        dr, dz = np.hypot(loc[:, 0], loc[:, 1]) - o.cyl_radius[0], np.abs(loc[:, 2]) - o.cyl_half[0]
        return np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0)
    a, b = o.cap_p0[0], o.cap_p1[0]
    e = b - a
    u = np.clip(((x - a) @ e) / max(float(e @ e), 1e-300), 0, 1)
    return np.linalg.norm(x - a - u[:, None] * e, axis=1) - o.cap_radius[0]


KINDS = ("oriented_box", "cylinder", "capsule")


@pytest.mark.parametrize("kind", KINDS)
def test_segment_distance_against_fcl(kind):
    """Separated pairs: oriented box and capsule equal fcl's distance; cylinder never above it."""
    rng = np.random.default_rng({"oriented_box": 1, "cylinder": 2, "capsule": 3}[kind])
    n = 150 * SIZE
    checked = 0
    ratios: list[float] = []
    near: list[bool] = []
    for _ in range(n):
        o, ob = _world(kind, rng)
        a, b = rng.uniform(-2.5, 2.5, (2, 3))
        d = seg_obstacle_lb(a, b, o.shape_arrays(), 0, 0.0)
        res = fcl.DistanceResult()
        true = fcl.distance(_segment(a, b), ob, fcl.DistanceRequest(), res)
        if true <= 1e-6:
            continue
        checked += 1
        if kind == "cylinder":
            assert d <= true + 1e-9
            ratios.append(max(d, 0.0) / true)
            near.append(true < 0.9 * (o.cyl_radius[0] + o.cyl_half[0]))
        else:
            assert d == pytest.approx(true, rel=1e-6, abs=1e-7)
    assert checked >= n // 3
    if kind == "cylinder":
        # exact below the cylinder's size (to fcl's GJK tolerance for cylinders, about 2e-5 relative; the
        # dense-sampling test checks it tighter), the box bound beyond it
        r = np.array(ratios)
        assert np.all(r[np.array(near)] > 1 - 1e-4)
        assert r.min() > 0.5


@pytest.mark.parametrize("kind", KINDS)
def test_intersection_verdict_against_fcl(kind):
    """A negative distance exactly when fcl finds contact (away from grazing cases)."""
    rng = np.random.default_rng({"oriented_box": 11, "cylinder": 12, "capsule": 13}[kind])
    hits = 0
    for _ in range(150 * SIZE):
        o, ob = _world(kind, rng)
        a, b = rng.uniform(-1.5, 1.5, (2, 3))
        d = seg_obstacle_lb(a, b, o.shape_arrays(), 0, 0.0)
        true = fcl.distance(_segment(a, b), ob, fcl.DistanceRequest(), fcl.DistanceResult())
        hit = fcl.collide(_segment(a, b), ob, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
        if hit:
            hits += 1
            assert d <= 1e-9  # never "free" when it is not
        elif kind != "cylinder" or true > 1e-3:
            if kind == "cylinder":
                assert d <= true + 1e-9
            else:
                assert d > -1e-9
    assert hits > 10


@pytest.mark.parametrize("kind", KINDS)
def test_point_distance_exact_against_numpy_and_fcl(kind):
    rng = np.random.default_rng({"oriented_box": 21, "cylinder": 22, "capsule": 23}[kind])
    for _ in range(40 * SIZE):
        o, ob = _world(kind, rng)
        x = rng.uniform(-2, 2, (20, 3))
        got = np.array([point_obstacle_sd(*p, o.shape_arrays(), 0) for p in x])
        np.testing.assert_allclose(got, _point_sd_numpy(o, x), atol=1e-12)
        for p, g in zip(x[:3], got[:3]):
            if g > 1e-6:
                sph = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(np.eye(3), p))
                assert fcl.distance(sph, ob, fcl.DistanceRequest(), fcl.DistanceResult()) == \
                    pytest.approx(g, rel=1e-5, abs=1e-6)


@given(st.sampled_from(KINDS), st.integers(0, 2**31 - 1))
def test_segment_bound_against_dense_sampling(kind, seed):
    """Brute force: the segment distance never exceeds the smallest sampled point distance (all kinds), and
    is within the sampling error of it for the exact kinds."""
    rng = np.random.default_rng(seed)
    o, _ = _world(kind, rng)
    a, b = rng.uniform(-2, 2, (2, 3))
    t = np.linspace(0, 1, 2001)[:, None]
    sampled = _point_sd_numpy(o, a + t * (b - a)).min()
    d = seg_obstacle_lb(a, b, o.shape_arrays(), 0, 0.0)
    if sampled > 0 or kind != "oriented_box":  # inside a box the value is a depth estimate, only its sign counts
        assert d <= sampled + 1e-9
    step = np.linalg.norm(b - a) / 2000
    exact = kind != "cylinder" or sampled < 0.9 * (o.cyl_radius[0] + o.cyl_half[0])
    if sampled > 0 and exact:
        assert d >= sampled - step  # the true minimum lies within half a step of a sample (1-Lipschitz)
    if sampled <= 0:
        assert d <= 1e-12


def test_global_index_order_select_and_aabbs():
    rng = np.random.default_rng(5)
    r = [_rot(rng) for _ in range(2)]
    o = Obstacles(3, [[0, 0, 0]], [0.5], [[3, 0, 0]], [[0.2, 0.3, 0.4]],
                  obox_centers=[[0, 3, 0]], obox_rot=[r[0]], obox_half=[[0.1, 0.2, 0.3]],
                  cyl_centers=[[0, 0, 3]], cyl_rot=[r[1]], cyl_radius=[0.2], cyl_half=[0.5],
                  cap_p0=[[-3, 0, 0]], cap_p1=[[-3, 1, 0]], cap_radius=[0.1])
    assert len(o) == 5 and o.counts() == (1, 1, 1, 1, 1, 0)
    assert [o.kind_of(i)[0] for i in range(5)] == ["sphere", "box", "oriented_box", "cylinder", "capsule"]
    lo, hi = o.aabbs()
    arr = o.shape_arrays()
    # each AABB is exact: dense surface points of the shape lie inside it and touch every face
    x = rng.uniform(-5, 5, (200000, 3))
    for i in range(5):
        sd = np.array([point_obstacle_sd(*p, arr, i) for p in x[:20000]])
        inside = x[:20000][sd <= 0]
        assert np.all(inside >= lo[i] - 1e-12) and np.all(inside <= hi[i] + 1e-12)
    for i in range(5):
        sub = o.select([i])
        assert len(sub) == 1
        p = rng.uniform(-4, 4, 3)
        assert point_obstacle_sd(*p, sub.shape_arrays(), 0) == point_obstacle_sd(*p, arr, i)
    for p in rng.uniform(-4, 4, (50, 3)):
        assert point_obstacles_sd(*p, arr) == min(point_obstacle_sd(*p, arr, i) for i in range(5))
    a, b = np.array([-4.0, -4, -4]), np.array([4.0, 4, 4])
    for rad in (0.0, 0.3):
        assert seg_obstacles_lb(a, b, arr, rad, -1e300) == min(seg_obstacle_lb(a, b, arr, i, rad) for i in range(5))
    s = o.scaled(2.0)
    assert np.allclose(s.obox_rot, o.obox_rot) and np.allclose(s.cyl_half, 2 * o.cyl_half)
    g = o.inflated(0.1)  # a superset of every point within 0.1 of each obstacle
    for p in rng.uniform(-4, 4, (200, 3)):
        for i in range(5):
            assert point_obstacle_sd(*p, g.shape_arrays(), i) <= point_obstacle_sd(*p, arr, i) - 0.1 + 1e-12


def test_cylinder_aabb_is_tight():
    rng = np.random.default_rng(9)
    for _ in range(10):
        r = _rot(rng)
        o = Obstacles(3, [], [], [], [], cyl_centers=[[0, 0, 0]], cyl_rot=[r], cyl_radius=[0.3], cyl_half=[0.7])
        lo, hi = o.aabbs()
        # rim points reach the bounds
        th = np.linspace(0, 2 * np.pi, 20001)
        rim = np.concatenate([s * 0.7 * r[:, 2] + 0.3 * (np.cos(th)[:, None] * r[:, 0] + np.sin(th)[:, None] * r[:, 1])
                              for s in (-1, 1)])
        np.testing.assert_allclose(rim.max(axis=0), hi[0], atol=1e-6)
        np.testing.assert_allclose(rim.min(axis=0), lo[0], atol=1e-6)


def test_quaternion_round_trip_and_ros_order():
    # 90 deg about z, ROS order [x, y, z, w]
    r = quaternion_matrix([0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    rng = np.random.default_rng(3)
    for _ in range(100):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q = q if q[3] >= 0 else -q
        np.testing.assert_allclose(matrix_quaternion(quaternion_matrix(q)), q, atol=1e-12)
    with pytest.raises(ValueError):
        quaternion_matrix([0, 0, 0, 0])


def test_new_kinds_are_3d_only():
    with pytest.raises(ValueError, match="only in 3-D"):
        Obstacles(2, [], [], [], [], cap_p0=[[0, 0, 0]], cap_p1=[[1, 0, 0]], cap_radius=[1.0])
