"""Segment-to-box distance against python-fcl (capsule of radius 0 along the segment vs a box)."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.geometry import segment_signed_distances

from ._helpers import SIZE, obstacles

fcl = pytest.importorskip("fcl")


def _capsule(a: np.ndarray, b: np.ndarray, r: float):
    """fcl capsules lie along their local z axis, centred on the origin."""
    v = b - a
    L = float(np.linalg.norm(v))
    z = v / L
    x = np.cross(z, [1.0, 0.0, 0.0])
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    R = np.stack([x, np.cross(z, x), z], axis=1)
    return fcl.CollisionObject(fcl.Capsule(r, L), fcl.Transform(R, 0.5 * (a + b)))


def test_box_distance_matches_fcl():
    rng = np.random.default_rng(7)
    n = 40 * SIZE
    checked = 0
    for _ in range(n):
        c = rng.uniform(-5, 5, 3)
        h = rng.uniform(0.2, 3.0, 3)
        a, b = rng.uniform(-12, 12, (2, 3))
        obs = obstacles(3, boxes=[(c, h)])
        sd = segment_signed_distances(a[None], b[None], obs)[0, 0]
        if sd <= 1e-3:  # fcl reports 0 or an unsigned value for intersecting shapes
            continue
        box = fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(np.eye(3), c))
        got = fcl.distance(_capsule(a, b, 0.0), box, fcl.DistanceRequest(), fcl.DistanceResult())
        assert got == pytest.approx(sd, rel=1e-6, abs=1e-6)
        checked += 1
    assert checked >= n // 4


def test_intersection_agrees_with_fcl():
    rng = np.random.default_rng(8)
    for _ in range(40 * SIZE):
        c = rng.uniform(-5, 5, 3)
        h = rng.uniform(0.2, 3.0, 3)
        a, b = rng.uniform(-8, 8, (2, 3))
        sd = segment_signed_distances(a[None], b[None], obstacles(3, boxes=[(c, h)]))[0, 0]
        if abs(sd) < 1e-3:
            continue
        box = fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(np.eye(3), c))
        res = fcl.CollisionResult()
        hit = fcl.collide(_capsule(a, b, 1e-9), box, fcl.CollisionRequest(), res) > 0
        assert hit is bool(sd < 0)
