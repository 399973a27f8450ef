"""Exact, batched collision geometry for point paths among spheres and axis-aligned boxes.

Every question is asked for a whole batch: ``points_collide(p (n, d))``,
``segments_collide(a, b)``, ``path_costs(paths (P, M, d))`` (the planners' hot path, numba).
The collision predicates are exact up to a documented, conservative tolerance
(:data:`REL_TOL`, see :mod:`armplan.geometry.distance`): what they call free is free.
"""
from __future__ import annotations

from .distance import (
    PUSH_MARGIN,
    REL_TOL,
    path_costs,
    points_collide,
    points_in_bounds,
    push_out,
    segment_clearance,
    segment_penetration,
    segment_signed_distances,
    segments_collide,
)
from .obstacles import Obstacles
from .validate import PathCheck, PointIssue, dense_check, point_issue, validate_path

__all__ = [
    "Obstacles",
    "PathCheck",
    "PointIssue",
    "PUSH_MARGIN",
    "REL_TOL",
    "dense_check",
    "path_costs",
    "point_issue",
    "points_collide",
    "points_in_bounds",
    "push_out",
    "segment_clearance",
    "segment_penetration",
    "segment_signed_distances",
    "segments_collide",
    "validate_path",
]
