"""A world whose start or goal is made invalid, shared by the point and arm conformance suites."""
from __future__ import annotations

import dataclasses

import numpy as np

from armplan.world import World


def bad_endpoint(world: World, which: str, how: str, beyond: float) -> World:
    """``world`` with ``which`` ("start"/"goal") moved into its first obstacle (``how == "obstacle"``) or
    ``beyond`` bound extents past the upper bound (outside the bounds, and for an arm out of reach)."""
    o = world.obstacles
    if how == "obstacle":
        p = o.sphere_centers[0] if o.n_spheres else o.box_centers[0]
    else:
        p = world.upper + beyond * (world.upper - world.lower)
    p = np.array(p, dtype=float)
    p.setflags(write=False)
    return dataclasses.replace(world, **{which: p})
