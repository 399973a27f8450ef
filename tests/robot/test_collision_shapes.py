"""Whole-arm checks (ArmCollision) among oriented boxes, cylinders and capsules.

References: python-fcl per link capsule (fcl.Box with a rotation, fcl.Cylinder, fcl.Capsule) for
configurations, the plain numpy dense checker (``dense_path_clearance``) for motions, and the verdicts of
the population kernel against the rigorous check.
"""
from __future__ import annotations

import numpy as np
import pytest

from armplan.geometry.obstacles import Obstacles
from armplan.geometry.shapes import quaternion_matrix
from armplan.robot.collision import ArmCollision, PathCostSettings, capsule_segments, dense_path_clearance

from fcl_refs import fcl_capsule, fcl_obstacles  # noqa: E402  (tests/fcl_refs.py)

LO, HI = np.array([-1.5, -1.5, -0.5]), np.array([2.5, 1.5, 2.0])


def _shapes(rng: np.random.Generator, n: int = 2) -> Obstacles:
    rot = [quaternion_matrix(rng.normal(size=4)) for _ in range(3 * n)]
    c = rng.uniform(LO, HI, (3 * n, 3))
    ax = np.array([r[:, 2] for r in rot[2 * n:]])
    hc = rng.uniform(0.0, 0.3, n)
    return Obstacles(3, [], [], [], [],
                     obox_centers=c[:n], obox_rot=rot[:n], obox_half=rng.uniform(0.05, 0.3, (n, 3)),
                     cyl_centers=c[n:2 * n], cyl_rot=rot[n:2 * n], cyl_radius=rng.uniform(0.05, 0.3, n),
                     cyl_half=rng.uniform(0.05, 0.4, n),
                     cap_p0=c[2 * n:] - hc[:, None] * ax, cap_p1=c[2 * n:] + hc[:, None] * ax,
                     cap_radius=rng.uniform(0.05, 0.25, n))


def test_configuration_clearance_against_fcl(model, sized):
    fcl = pytest.importorskip("fcl")
    rng = np.random.default_rng(31)
    obs = _shapes(rng, 2)
    col = ArmCollision(model, obs, margin=0.0)
    q = model.random_configurations(sized(80, 1000), 4)
    ours = col.clearances(q)
    a, b = capsule_segments(model, q)
    rad = model.capsules.radius
    objs = fcl_obstacles(fcl, obs)
    req, creq = fcl.DistanceRequest(), fcl.CollisionRequest()
    checked = hits = 0
    for i in range(len(q)):
        for c in range(len(rad)):
            cap = fcl_capsule(fcl, a[i, c], b[i, c], rad[c])
            d_fcl = min(fcl.distance(cap, o, req, fcl.DistanceResult()) for o in objs)
            hit = any(fcl.collide(cap, o, creq, fcl.CollisionResult()) for o in objs)
            hits += hit
            if hit:
                assert ours[i, c] <= 1e-9  # never free when it is not
            elif d_fcl > 1e-3:
                # ours is exact or (cylinders far away) a lower bound; fcl's GJK overestimates by up to ~1 mm
                assert ours[i, c] <= d_fcl + 1e-8
                assert ours[i, c] > 0.0
                checked += 1
    assert checked > 100 and hits > 5


def test_motion_check_against_dense_sampling(model, sized):
    """A free verdict is free at every dense sample of the motion (plain numpy reference); the lower bound of
    the clearance mode is below the dense minimum; the population kernel never accepts what the rigorous
    check refuses."""
    rng = np.random.default_rng(32)
    n = sized(30, 300)
    margin = 0.02
    free_n = col_n = 0
    for k in range(n):
        obs = _shapes(rng, 2)
        col = ArmCollision(model, obs, margin=margin)
        qa, qb = model.random_configurations(2, 500 + k)
        qb = qa + 0.3 * (qb - qa)
        free, cmin, lb = col.motion(qa, qb)
        dense = dense_path_clearance(model, obs, np.stack([qa, qb]), step=0.002)
        if free:
            free_n += 1
            assert dense >= margin - 1e-3  # the reference samples boxes/cylinders along the axis (<= 1 mm high)
        else:
            col_n += 1
        fr, cm, lower = col.motion(qa, qb, clearance=True)
        assert fr == free
        if dense > 0:
            assert lower <= dense + 1e-9
        qu = model.to_urdf(np.stack([qa, qb]))[None]
        settings = PathCostSettings(margin, margin + 0.05, 8, 2, 0)
        _, _, nbad, _ = col.path_costs_urdf(qu, settings, np.zeros(1, dtype=bool))
        if nbad[0] == 0:
            assert free
    assert free_n >= n // 10 and col_n >= n // 10, (free_n, col_n)


def test_cylinder_at_the_wrist(model):
    """A vertical cylinder through the wrist at the home pose collides; moved aside it is free, and its
    clearance (within the cylinder's size, so exact) matches the numpy dense reference."""
    q0 = np.zeros(6)
    a, b = capsule_segments(model, q0)
    wrist = 0.5 * (a[-1] + b[-1])
    cyl = Obstacles(3, [], [], [], [], cyl_centers=[wrist], cyl_rot=[np.eye(3)], cyl_radius=[0.05], cyl_half=[0.5])
    assert not ArmCollision(model, cyl).free(q0)
    far = Obstacles(3, [], [], [], [], cyl_centers=[wrist + [0, 0.7, 0]], cyl_rot=[np.eye(3)], cyl_radius=[0.05],
                    cyl_half=[0.5])
    col = ArmCollision(model, far, margin=0.0)
    assert col.free(q0) and col.clearance(q0)[0] < 0.55  # below radius + half height: the exact branch
    ref = dense_path_clearance(model, far, np.stack([q0, q0]), box_points=4000)
    assert col.clearance(q0)[0] == pytest.approx(ref, abs=1e-3)
    assert col.clearance(q0)[0] <= ref + 1e-12
