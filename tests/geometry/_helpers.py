"""Shared helpers of the geometry tests: size knob, obstacle builders, brute-force references."""
from __future__ import annotations

import os

import numpy as np

from armplan.geometry import Obstacles

_SIZES = {"small": 1, "large": 20}  # the values tests/conftest.py accepts (it rejects others)


def size_factor() -> int:
    """Multiplier of the random case counts from ``ARMPLAN_TEST_SIZE`` (small, default, or large)."""
    raw = os.environ.get("ARMPLAN_TEST_SIZE", "small").strip().lower() or "small"
    return _SIZES.get(raw, 1)


SIZE = size_factor()


def obstacles(dim: int, spheres=(), boxes=()) -> Obstacles:
    """``spheres``: [(center, r)], ``boxes``: [(center, half)] -> Obstacles."""
    sc = np.array([c for c, _ in spheres], dtype=float).reshape(-1, dim)
    sr = np.array([r for _, r in spheres], dtype=float)
    bc = np.array([c for c, _ in boxes], dtype=float).reshape(-1, dim)
    bh = np.array([h for _, h in boxes], dtype=float).reshape(-1, dim)
    return Obstacles(dim, sc, sr, bc, bh)


def random_obstacles(rng: np.random.Generator, dim: int, n_spheres: int, n_boxes: int,
                     lo: float = 0.0, hi: float = 50.0) -> Obstacles:
    span = hi - lo
    return Obstacles(dim,
                     rng.uniform(lo, hi, (n_spheres, dim)), rng.uniform(0.02, 0.12, n_spheres) * span,
                     rng.uniform(lo, hi, (n_boxes, dim)), rng.uniform(0.01, 0.08, (n_boxes, dim)) * span)


def sample_sdf(q: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Signed distance of each point ``q (k, d)`` to each obstacle, ``(k, S + B)``, plain formulas."""
    ds = np.sqrt(((q[:, None, :] - obs.sphere_centers[None]) ** 2).sum(-1)) - obs.sphere_radii[None]
    e = np.abs(q[:, None, :] - obs.box_centers[None]) - obs.box_half[None]
    db = np.sqrt((np.maximum(e, 0.0) ** 2).sum(-1)) + np.minimum(e.max(-1, initial=-np.inf), 0.0)
    return np.concatenate([ds, db.reshape(len(q), obs.n_boxes)], axis=1)


def plain_free(q: np.ndarray, obs: Obstacles) -> np.ndarray:
    """The plain definition for points ``(k, d)``: dist >= r to spheres, not lo < q < hi in boxes."""
    dist = np.sqrt(((q[:, None, :] - obs.sphere_centers[None]) ** 2).sum(-1))
    in_s = (dist < obs.sphere_radii[None]).any(axis=1)
    in_b = ((q[:, None, :] > obs.box_lo[None]) & (q[:, None, :] < obs.box_hi[None])).all(-1).any(axis=1)
    return ~(in_s | in_b)


def along(a: np.ndarray, b: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """Points ``a + t (b - a)`` the way a sampling checker computes them."""
    return a[None, :] + ts[:, None] * (b - a)[None, :]
