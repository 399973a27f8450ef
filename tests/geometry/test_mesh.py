"""Mesh obstacles (geometry/mesh.py): exact point/segment-triangle distances against dense sampling and
python-fcl's BVHModel; loading STL/OBJ/PLY with trimesh, the placement, and one-line errors."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan.errors import InputError
from armplan.geometry.mesh import load_triangles, point_triangle_dist, quaternion_rotation, seg_triangle_dist


def _dense_tri_points(a, b, c, k=120):
    u, v = np.meshgrid(np.linspace(0, 1, k), np.linspace(0, 1, k))
    m = (u + v) <= 1
    u, v = u[m], v[m]
    return a + u[:, None] * (b - a) + v[:, None] * (c - a)


@given(seed=st.integers(0, 2**32 - 1))
def test_segment_triangle_distance_against_dense_sampling(seed):
    """Never above the sampled minimum (up to rounding), and within the sampling resolution of it."""
    rng = np.random.default_rng(seed)
    a, b, c = rng.uniform(-1, 1, (3, 3))
    if rng.random() < 0.2:
        c = a + rng.uniform(0, 1) * (b - a)  # degenerate (a segment)
    p = rng.uniform(-1.5, 1.5, 3)
    q = p + rng.normal(size=3) * rng.choice([0.0, 0.3, 1.5])
    d = seg_triangle_dist(p, q, a, b, c)
    tp = _dense_tri_points(a, b, c)
    sp = p + np.linspace(0, 1, 300)[:, None] * (q - p)
    dense = np.sqrt(((sp[:, None, :] - tp[None]) ** 2).sum(-1)).min()
    edge = max(np.linalg.norm(b - a), np.linalg.norm(c - a), np.linalg.norm(q - p))
    assert d <= dense + 1e-12
    assert dense - d <= 2.0 * edge / 119 + 1e-9  # dense-grid resolution
    assert abs(point_triangle_dist(p[0], p[1], p[2], a, b, c) - np.sqrt(((tp - p) ** 2).sum(-1)).min()) \
        <= 2.0 * edge / 119 + 1e-9


def test_segment_crossing_the_face_is_zero():
    a, b, c = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.0, 1, 0])
    assert seg_triangle_dist(np.array([0.2, 0.2, -1]), np.array([0.2, 0.2, 1]), a, b, c) < 1e-15
    assert seg_triangle_dist(np.array([0.8, 0.8, -1]), np.array([0.8, 0.8, 1]), a, b, c) > 0.4


def test_against_fcl_bvhmodel():
    """Capsule-triangle-mesh distances vs python-fcl (BVHModel of a random triangle soup)."""
    fcl = pytest.importorskip("fcl")
    rng = np.random.default_rng(2)
    verts = rng.uniform(-1, 1, (30, 3))
    tris = rng.integers(0, 30, (10, 3))
    tris = tris[(tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])]
    m = fcl.BVHModel()
    m.beginModel(len(verts), len(tris))
    m.addSubModel(verts, tris)
    m.endModel()
    mesh = fcl.CollisionObject(m, fcl.Transform())
    checked = 0
    for _ in range(60):
        ctr = rng.uniform(-2.5, 2.5, 3)
        z = rng.normal(size=3)
        z /= np.linalg.norm(z)
        x = np.cross(z, [1.0, 0, 0]) if abs(z[0]) < 0.9 else np.cross(z, [0, 1.0, 0])
        x /= np.linalg.norm(x)
        rot = np.stack([x, np.cross(z, x), z], 1)
        ln, r = rng.uniform(0.1, 1.0), rng.uniform(0.01, 0.2)
        p, q = ctr - 0.5 * ln * z, ctr + 0.5 * ln * z
        ours = min(seg_triangle_dist(p, q, *verts[t]) for t in tris) - r
        cap = fcl.CollisionObject(fcl.Capsule(r, ln), fcl.Transform(rot, ctr))
        res = fcl.DistanceResult()
        d = fcl.distance(cap, mesh, fcl.DistanceRequest(), res)
        if ours > 1e-3:
            assert abs(d - ours) < 1e-6 * max(1.0, ours) + 1e-6
            checked += 1
        else:  # contact: fcl reports it as a collision
            hit = fcl.collide(cap, mesh, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
            assert hit or ours > -1e-9
    assert checked > 20


@pytest.mark.parametrize("ext", ["stl", "obj", "ply"])
def test_load_places_the_mesh(tmp_path, ext):
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(2.0, 1.0, 0.5))
    f = tmp_path / f"part.{ext}"
    box.export(f)
    q = np.array([0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)])  # 90 deg about z
    a, b, c = load_triangles(f, scale=[1.0, 2.0, 1.0], position=[1.0, 0.0, 0.0], orientation=q)
    pts = np.concatenate([a, b, c])
    assert len(a) == 12
    # scaled to 2 x 2 x 0.5, rotated 90 deg about z (still 2 x 2), moved by +1 in x
    assert np.allclose(pts.min(axis=0), [0.0, -1.0, -0.25]) and np.allclose(pts.max(axis=0), [2.0, 1.0, 0.25])
    assert np.allclose(quaternion_rotation(q, "q") @ [1.0, 0, 0], [0.0, 1.0, 0.0])


def test_load_errors_name_the_field(tmp_path):
    with pytest.raises(InputError, match=r"^obstacles\[2\]\.file: no such file"):
        load_triangles(tmp_path / "nope.stl", where="obstacles[2]")
    bad = tmp_path / "bad.stl"
    bad.write_text("not a mesh at all")
    with pytest.raises(InputError, match=r"^obstacles\[0\]\.file"):
        load_triangles(bad, where="obstacles[0]")
    trimesh = pytest.importorskip("trimesh")
    f = tmp_path / "b.stl"
    trimesh.creation.box().export(f)
    with pytest.raises(InputError, match=r"\.scale"):
        load_triangles(f, scale=-1.0)
    with pytest.raises(InputError, match=r"\.orientation"):
        load_triangles(f, orientation=[0, 0, 0, 0])
    with pytest.raises(InputError, match=r"\.position"):
        load_triangles(f, position=[0, 1])
