"""Capsule covers of URDF shapes: every sampled surface point of the shape is inside the fitted set."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armplan.robot import fit

dims = st.floats(0.005, 2.0)


def _box_surface(size: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    h = size / 2
    p = rng.uniform(-h, h, (n, 3))
    ax = rng.integers(0, 3, n)
    p[np.arange(n), ax] = np.where(rng.random(n) < 0.5, -1, 1) * h[ax]
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    return np.concatenate([p, corners])


def _cyl_surface(r: float, length: float, n: int, rng: np.random.Generator) -> np.ndarray:
    phi = rng.uniform(0, 2 * np.pi, n)
    z = rng.uniform(-length / 2, length / 2, n)
    rr = np.where(rng.random(n) < 0.5, r, r * np.sqrt(rng.random(n)))
    z = np.where(rr < r, np.where(rng.random(n) < 0.5, -length / 2, length / 2), z)
    rim = np.stack([r * np.cos(phi), r * np.sin(phi), np.where(rng.random(n) < 0.5, -1, 1) * length / 2], 1)
    return np.concatenate([np.stack([rr * np.cos(phi), rr * np.sin(phi), z], 1), rim])


@settings(max_examples=60, deadline=None)
@given(dims, dims, dims, st.integers(1, 6))
def test_box_cover(x, y, z, pieces):
    size = np.array([x, y, z])
    caps = fit.box(size, max_pieces=pieces)
    pts = _box_surface(size, 3000, np.random.default_rng(0))
    assert fit.covers(caps, pts, tol=0.0).all()
    # not absurdly fat: the capsules fit in the box's circumscribed sphere grown by the box's diagonal
    assert caps[2].max() <= np.linalg.norm(size) / 2 + 1e-12


@settings(max_examples=60, deadline=None)
@given(dims, dims)
def test_cylinder_cover(r, length):
    caps = fit.cylinder(r, length)
    assert fit.covers(caps, _cyl_surface(r, length, 3000, np.random.default_rng(1)), tol=0.0).all()
    vol_cyl = np.pi * r * r * length
    vol_cap = np.pi * caps[2][0] ** 2 * np.linalg.norm(caps[1][0] - caps[0][0]) + 4 / 3 * np.pi * caps[2][0] ** 3
    # the trimmed capsule is never worse than the untrimmed one (radius r, full length)
    assert vol_cap <= np.pi * r * r * length + 4 / 3 * np.pi * r ** 3 + 1e-12 and vol_cap >= vol_cyl


def test_sphere_and_capsule_exact():
    rng = np.random.default_rng(2)
    d = rng.normal(size=(500, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    assert fit.covers(fit.sphere(0.3), 0.3 * d, tol=1e-12).all()
    assert not fit.covers(fit.sphere(0.3), 0.3001 * d).any()
    p0, p1, r = fit.capsule(0.1, 0.5)
    assert np.allclose(p0, [[0, 0, -0.25]]) and np.allclose(p1, [[0, 0, 0.25]]) and r[0] == 0.1


def test_mesh_cover_of_sampled_surfaces():
    trimesh = pytest.importorskip("trimesh")
    rng = np.random.default_rng(3)
    meshes = [trimesh.creation.box(extents=(0.5, 0.2, 0.1)), trimesh.creation.cylinder(0.1, 0.6),
              trimesh.creation.icosphere(2, 0.2), trimesh.creation.annulus(0.1, 0.3, 0.05),
              trimesh.creation.capsule(0.4, 0.1)]
    for k, mesh in enumerate(meshes):
        rot = trimesh.transformations.random_rotation_matrix(rng.random(3))
        mesh.apply_transform(rot)
        caps = fit.points(mesh.vertices)
        pts, _ = trimesh.sample.sample_surface(mesh, 5000, seed=k)
        assert fit.covers(caps, np.asarray(pts), tol=0.0).all()
        assert fit.covers(caps, np.asarray(mesh.vertices), tol=0.0).all()


def test_transform_caps():
    t = np.eye(4)
    t[:3, 3] = [1, 2, 3]
    p0, p1, r = fit.transform_caps(fit.capsule(0.1, 1.0), t)
    assert np.allclose(p0, [[1, 2, 2.5]]) and np.allclose(p1, [[1, 2, 3.5]])
