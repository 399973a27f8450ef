"""Which corners of a joint path may be blended (FANUC ``CNT``) without leaving checked space.

A controller that blends the move into waypoint ``P`` with the move out of it does not follow the
checked chords near ``P``: it starts the next move while the previous one is still decelerating.
FANUC does not publish the geometry of a ``CNT`` corner, so armplan assumes the common
**superposition** model and makes it explicit:

* while corner ``P`` is blended, the position is ``P - u a + v b`` with ``a = P - P_prev``,
  ``b = P_next - P`` and ``u, v`` in ``[0, lam]`` (the unfinished part of the incoming move and the
  started part of the outgoing one; both are monotone in time);
* ``CNTn`` blends within ``lam = n / 200`` of each adjacent chord (``CNT100``: the half of each chord
  nearest the corner, so two corners never share a stretch of chord). This is **our assumption, not
  a FANUC specification**; ``blend="none"`` writes ``FINE`` everywhere for a controller that blends
  more widely.

A corner is written ``CNTn`` only when the whole parallelogram ``{P - u a + v b : u, v in [0, lam]}``
is proven free (:func:`corner_free`): the joint limits are linear, so its four corners inside the
limits put all of it inside; for collisions it is covered by cells, and a cell is free when the
clearance at its centre exceeds the margin by the most any capsule point can move inside the cell,
``sum_j reach[j, c] (hu |A_j| + hv |B_j|)`` (the reach bound of :mod:`armplan.robot.collision`,
URDF joint values, ``A = lam a``, ``B = lam b``, ``hu, hv`` the cell's half sizes in ``u, v``).
Cells that fail the test are split in four, up to a budget; a corner that cannot be proven is
written ``FINE`` (the motion stops there, on the checked chords).
"""
from __future__ import annotations

from typing import Any

import numpy as np

#: CNT values tried per corner, largest first. A fine ladder because a larger blend is faster (measured, session 5:
#: on the cycle_time plans of the generated worlds the corners that turn round an obstacle collide at CNT100 and
#: often at CNT50 -- the region's inside tip reaches the obstacle -- but are free somewhere between; the ladder
#: (100, 50, 25) left them at CNT25 or FINE, this one gives e.g. CNT80 / CNT30 and motions 2-7 % shorter,
#: docs/arm-motions.md). It stops at 25: a smaller quintic blend is slower than stopping under the jerk limit
#: (its curvature must be taken slowly), and execute() would keep FINE anyway.
CNT_LEVELS = (100, 90, 80, 70, 60, 50, 45, 40, 35, 30, 25)
#: clearance evaluations allowed per corner and level
CELL_BUDGET = 4096


def corner_free(coll: Any, P: np.ndarray, a: np.ndarray, b: np.ndarray, lam: float,
                budget: int = CELL_BUDGET) -> bool:
    """True when the blend region ``P - u lam a + v lam b`` (``u, v in [0, 1]``) is proven free.

    ``coll`` is an :class:`~armplan.robot.collision.ArmCollision`; ``P, a, b`` are FANUC joint values.
    """
    model = coll.model
    A, B = lam * np.asarray(a, float), lam * np.asarray(b, float)
    corners = np.stack([P, P - A, P + B, P - A + B])
    if not model.within_limits(corners).all():
        return False
    rA = np.abs(model.to_urdf(A)) @ coll.reach  # (C,): capsule movement per unit of u
    rB = np.abs(model.to_urdf(B)) @ coll.reach
    uc, vc, h = np.array([0.5]), np.array([0.5]), 0.5
    used = 0
    while len(uc):
        used += len(uc)
        if used > budget:
            return False
        cl = coll.clearances(P - uc[:, None] * A + vc[:, None] * B)  # (k, C)
        if np.any(cl < coll.margin):
            return False
        bad = np.any(cl - coll.margin < h * (rA + rB), axis=1)
        h /= 2
        uc = np.concatenate([uc[bad] + du for du in (-h, h) for _ in (0, 1)])
        vc = np.concatenate([vc[bad] + dv for _ in (0, 1) for dv in (-h, h)])
    return True


def corner_cnt(coll: Any, q: np.ndarray, levels: tuple[int, ...] = CNT_LEVELS,
               straight: np.ndarray | None = None) -> np.ndarray:
    """``(n,)`` CNT value per waypoint of ``q (n, 6)``: 0 (``FINE``) at the ends and where no level
    in ``levels`` is proven free. ``straight`` marks waypoints that lie inside a checked chord (the
    midpoints :func:`densify` inserts): their region is a piece of that chord, so they get
    ``levels[0]`` without a check."""
    q = np.asarray(q, float)
    out = np.zeros(len(q), dtype=int)
    for i in range(1, len(q) - 1):
        if straight is not None and straight[i]:
            out[i] = levels[0]
            continue
        a, b = q[i] - q[i - 1], q[i + 1] - q[i]
        for n in levels:
            if corner_free(coll, q[i], a, b, n / 200.0):
                out[i] = n
                break
    return out


def densify(q: np.ndarray, factor: int) -> tuple[np.ndarray, np.ndarray]:
    """``factor - 1`` evenly spaced points inserted in every chord; returns ``(points, inserted mask)``."""
    q = np.asarray(q, float)
    if factor <= 1:
        return q.copy(), np.zeros(len(q), dtype=bool)
    t = np.linspace(0.0, 1.0, factor + 1)[:-1]
    parts = [a + t[:, None] * (b - a) for a, b in zip(q[:-1], q[1:])]
    pts = np.concatenate(parts + [q[-1:]])
    mask = np.ones(len(pts), dtype=bool)
    mask[::factor] = False
    return pts, mask
