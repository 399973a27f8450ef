"""Closed meshes are solids (geometry/mesh.py: ray-parity containment, solid_adjust): containment against
trimesh's ``contains`` and exact geometry, hypothesis over rotations and grid-aligned points, and the nearest
queries of the broad phase (tree and flat) report a point or capsule inside a closed mesh as contact."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan.geometry.bvh import nearest_point, nearest_segment, query_boxes, with_bvh
from armplan.geometry.mesh import point_in_solid, solid_arrays, triangles
from armplan.geometry.obstacles import Obstacles

trimesh = pytest.importorskip("trimesh")


def _meshes():
    rng = np.random.default_rng(3)
    out = {"box": trimesh.creation.box(extents=(1.0, 2.0, 3.0)), "icosphere": trimesh.creation.icosphere(3),
           "torus": trimesh.creation.torus(1.0, 0.3), "annulus": trimesh.creation.annulus(0.3, 1.0, 0.5),
           "cylinder": trimesh.creation.cylinder(0.5, 2.0, sections=40)}
    for m in out.values():
        m.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
    # a box with a box-shaped cavity (two shells): the cavity is outside
    outer, inner = trimesh.creation.box(extents=(2, 2, 2)), trimesh.creation.box(extents=(1, 1, 1))
    inner.invert()
    out["hollow"] = trimesh.util.concatenate([outer, inner])
    return out


MESHES = _meshes()


def _obstacles(mesh, closed=True):
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    a, b, c = triangles(v, f)
    z = np.zeros((0, 3))
    return Obstacles(3, z, np.zeros(0), z, z, tri_a=a, tri_b=b, tri_c=c, solids=((v, f, 0),) if closed else ())


@pytest.mark.parametrize("name", sorted(MESHES))
def test_containment_against_trimesh(name):
    mesh = MESHES[name]
    assert mesh.is_watertight
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    sf, si = solid_arrays(((v, f, 0),))
    rng = np.random.default_rng(0)
    lo, hi = v.min(axis=0), v.max(axis=0)
    pts = rng.uniform(lo - 0.2, hi + 0.2, (4000, 3))
    got = np.array([point_in_solid(p[0], p[1], p[2], sf, si, 0) for p in pts])
    ref = mesh.contains(pts)
    assert (got < 0).sum() == 0  # random points are never within rounding of an edge
    assert np.array_equal(got == 1, ref)
    assert 100 < ref.sum() < 3900


@given(seed=st.integers(0, 2**32 - 1))
def test_containment_of_a_box_exact_and_on_grid_points(seed):
    """An axis-aligned box mesh against the exact box test, including points whose x or y equal a vertex's
    (the ray through an edge or a corner): those may be undecided (-1), never wrong."""
    rng = np.random.default_rng(seed)
    ext = rng.uniform(0.1, 2.0, 3)
    mesh = trimesh.creation.box(extents=ext)
    rot = trimesh.transformations.random_rotation_matrix(rng.random(3)) if rng.random() < 0.5 else np.eye(4)
    mesh.apply_transform(rot)
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    sf, si = solid_arrays(((v, f, 0),))
    pts = rng.uniform(v.min(axis=0) - 0.1, v.max(axis=0) + 0.1, (200, 3))
    k = rng.integers(0, len(v), 50)
    pts[:50, :2] = v[k, :2]  # rays through corners
    pts[50:80, 0] = v[k[:30], 0]  # rays in the plane of an edge
    # exact inside test in the box's own frame
    local = np.abs((pts - rot[:3, 3]) @ rot[:3, :3]) - ext / 2
    inside_ref = np.all(local < 0, axis=1)
    on_surface = np.abs(np.where(inside_ref, local.max(axis=1), np.linalg.norm(np.maximum(local, 0), axis=1))) < 1e-9
    got = np.array([point_in_solid(p[0], p[1], p[2], sf, si, 0) for p in pts])
    decided = (got >= 0) & ~on_surface
    assert np.array_equal((got == 1)[decided], inside_ref[decided])
    assert decided[80:].all()  # random points are decided


def test_solid_adjust_makes_inside_capsules_collide():
    mesh = trimesh.creation.box(extents=(2.0, 2.0, 2.0))
    obs = _obstacles(mesh)
    arr = obs.shape_arrays()
    for tree in ("flat", "bvh"):
        o = with_bvh(arr, *query_boxes(obs), tree)
        a, b = np.array([-0.3, 0.1, 0.0]), np.array([0.4, -0.2, 0.3])
        rad = 0.1
        d = 1.0 - 0.4  # nearest face from b (x = 1)
        v = nearest_segment(a, b, o, rad, -1e300)
        assert v == pytest.approx(-d - rad, abs=1e-12)
        assert nearest_point(0.0, 0.0, 0.0, o, 0.05) == pytest.approx(-1.0 - 0.05)
        # outside: the unsigned surface distance, unchanged
        assert nearest_segment(np.array([1.5, 0, 0]), np.array([2.0, 0, 0]), o, rad, -1e300) == \
            pytest.approx(0.5 - rad)
        assert nearest_point(0.0, 0.0, 1.5, o, 0.0) == pytest.approx(0.5)
        # an open mesh (same triangles, no solid) stays a surface
        op = _obstacles(mesh, closed=False)
        oo = with_bvh(op.shape_arrays(), *query_boxes(op), tree)
        assert nearest_segment(a, b, oo, rad, -1e300) == pytest.approx(d - rad)


def test_hollow_cavity_is_free():
    obs = _obstacles(MESHES["hollow"])
    o = with_bvh(obs.shape_arrays(), *query_boxes(obs), "bvh")
    assert nearest_point(0.0, 0.0, 0.0, o, 0.0) == pytest.approx(0.5)  # in the cavity: outside the solid
    assert nearest_point(0.75, 0.0, 0.0, o, 0.0) == pytest.approx(-0.25)  # in the wall


def test_select_and_scaled_keep_solids():
    obs = _obstacles(MESHES["box"])
    assert len(obs.select(np.arange(len(obs))).solids) == 1
    assert obs.select(np.arange(len(obs) - 1)).solids == ()  # a closed mesh missing a face is open
    s = obs.scaled(1000.0)
    assert np.array_equal(s.solids[0][0], obs.solids[0][0] * 1000.0)
    assert np.array_equal(s.tri_a, obs.tri_a * 1000.0)


def test_flat_point_loop_includes_triangles():
    """point_obstacles_sd (the flat loop behind nearest_point for small worlds) = the per-obstacle minimum,
    triangles included (it once skipped them, so bounding-sphere pre-checks could miss a small mesh)."""
    from armplan.geometry.shapes import point_obstacle_sd, point_obstacles_sd

    tet = trimesh.creation.box(extents=(1, 1, 1))
    obs = _obstacles(tet, closed=False)
    arr = obs.shape_arrays()
    rng = np.random.default_rng(1)
    for p in rng.uniform(-2, 2, (50, 3)):
        ref = min(point_obstacle_sd(p[0], p[1], p[2], arr, i) for i in range(len(obs)))
        assert point_obstacles_sd(p[0], p[1], p[2], arr) == ref
        o = with_bvh(arr, *query_boxes(obs), "flat")
        assert nearest_point(p[0], p[1], p[2], o, 0.0) == ref
