"""Exact, batched collision geometry for point paths among spheres and axis-aligned boxes.

Every question is asked for a whole batch: ``points_collide(p (n, d))``,
``segments_collide(a, b)``, ``path_costs(paths (P, M, d))`` (the planners' hot path, numba).
``path_costs`` and ``push_out`` have a numpy reference (:mod:`.distance`) and a numba implementation
(:mod:`.fast`) of the same signature; :mod:`.dispatch` checks the arguments and picks one.
The collision predicates are exact up to a documented, conservative tolerance
(:data:`REL_TOL`, see :mod:`armplan.geometry.distance`): what they call free is free.
"""
from __future__ import annotations

from .dispatch import path_costs, push_out
from .distance import (
    PUSH_MARGIN,
    REL_TOL,
    points_collide,
    points_in_bounds,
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
