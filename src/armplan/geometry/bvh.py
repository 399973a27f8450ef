"""Broad phase: a bounding-volume hierarchy over the obstacles' axis-aligned boxes (3-D, any one length unit).

Every obstacle kind (:data:`armplan.geometry.shapes.KINDS`, in global index order) contributes one
axis-aligned bounding box (AABB, :func:`query_boxes`; it must hold every point where the kind's kernel may
report a value below the distance to the box, e.g. the enclosing box of a cylinder whose segment
bound measures that box when far); the hierarchy knows nothing
else about it, so new kinds plug in by giving their AABB and their per-obstacle kernels
(:func:`~armplan.geometry.shapes.seg_obstacle_lb`, :func:`~armplan.geometry.shapes.point_obstacle_sd`).
The nearest queries here (:func:`nearest_segment`, :func:`nearest_point`; every check of
:mod:`armplan.robot.collision` goes through them) walk it with a **lower bound** of the
distance from the query (a capsule's segment or a point) to everything under a node, and skip a node
whose bound is not below the best clearance found so far (or below the threshold a check needs):

* outside a node's box, the Euclidean gap between the query's AABB and the node's box bounds the
  distance to every obstacle inside from below (every obstacle lies inside its AABB, which lies inside
  the node's box);
* when the query's AABB touches the node's box, the bound is ``-depth``: the largest half extent of an
  obstacle AABB under the node. A point inside a convex obstacle ``K`` contained in a box ``A`` is no
  deeper in ``K`` than in ``A`` (the complement of ``A`` lies in the complement of ``K``), and a
  point's depth in a box is at most its smallest half extent, so every signed distance of that node's
  obstacles is ``>= -depth``. The per-kind distances must keep to it (exact signed distances do; a
  penetration estimate must not exceed the true depth by more than :data:`BOUND_SLACK`).

Since only provably irrelevant nodes are skipped, a nearest query returns **exactly** the value of the
flat loop over all obstacles (a minimum does not depend on the visiting order, and each candidate is
computed by the same per-obstacle function); the comparison against the flat loop is bit-for-bit
(``tests/geometry/test_bvh.py``). Bounds are compared with a slack of :data:`BOUND_SLACK` m against
rounding.

Layout: flat arrays for the compiled kernels, carried as the trailing ``bvh_*`` fields of
:class:`~armplan.geometry.shapes.ObstacleArrays` (:func:`with_bvh`; without them, i.e. with the defaults,
the queries visit every obstacle). The obstacles are sorted along a Morton (Z-order) curve of
their AABB centres, cut into leaves of :data:`LEAF_SIZE` consecutive obstacles, and the leaves form the
bottom level of a complete binary tree stored as an implicit heap (node ``k`` has children ``2k + 1``,
``2k + 2``; missing leaves are empty boxes that every bound skips). Building it is a sort and
``log2(n)`` vectorised reductions: ``O(n log n)`` numpy (10,000 obstacles: 61 ms best, 120 ms median at
load 17 on 2 cores, 2026-12-16; part of the setup figures of docs/cells.md, "Scale").

Within a leaf, each obstacle's own AABB is tested before its exact distance (the same gap bound, much
cheaper than a segment-box distance). Up to :data:`FLAT_MAX` obstacles (two leaves) the hierarchy is a
single leaf, i.e. the plain loop over all obstacles with that pre-test. Measured (2026-12-16, load about
20 on 2 cores, ``ArmCollision.clearances`` of 3,000 configurations, cells of every kind, medians of 5):
from 4 to 128 obstacles the tree took 0.7-1.0x the flat loop's time, never clearly more, so the tree is
used as soon as it has anything to skip (more than two leaves); the flat loop stays the reference
(``broad_phase="flat"``) and the tiny-world path.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numba as nb
import numpy as np

from ..errors import InputError
from ..params import Param
if TYPE_CHECKING:
    from .obstacles import Obstacles
from .mesh import solid_adjust
from .shapes import (NO_TREE, ObstacleArrays, n_obstacles, point_obstacle_sd, point_obstacles_sd, seg_obstacle_lb,
                     seg_obstacles_lb)

LEAF_SIZE = 4  #: obstacles per leaf
FLAT_MAX = 2 * LEAF_SIZE  #: up to this many obstacles the hierarchy is one leaf (the flat loop), module docstring
BOUND_SLACK = 1e-9  #: m; a node is skipped only when its lower bound exceeds the needed value by this much
MAX_LEVELS = 62  #: stack depth of the traversals (a complete tree over 2^60 leaves)

BROAD_PHASES = ("auto", "bvh", "flat")
#: the declaration of every ``broad_phase`` argument
BROAD_PHASE = Param("broad_phase", "auto", "str", "obstacle broad phase: 'auto' (flat loop up to "
                    f"{FLAT_MAX} obstacles, else a bounding-volume hierarchy), 'bvh' or 'flat' (the brute-force "
                    "reference); same results either way", choices=BROAD_PHASES)


class BVHArrays(NamedTuple):
    """A bounding-volume hierarchy as flat arrays (see the module docstring)."""

    lo: np.ndarray     #: (K, 3) node box lower corners (``+inf`` for an empty node)
    hi: np.ndarray     #: (K, 3) node box upper corners (``-inf`` for an empty node)
    depth: np.ndarray  #: (K,) largest half extent of an obstacle AABB under the node (m)
    first: np.ndarray  #: (K,) int64, a leaf's first position in ``order``
    count: np.ndarray  #: (K,) int64, a leaf's number of obstacles; ``-1`` marks an internal node
    order: np.ndarray  #: (N,) int64, obstacle indices in leaf order
    box_lo: np.ndarray  #: (N, 3) the obstacles' AABBs in leaf order (a cheap bound before the exact distance)
    box_hi: np.ndarray  #: (N, 3)


def _spread_bits(v: np.ndarray) -> np.ndarray:
    """Insert two zero bits between each of the low 21 bits (one axis of a 63-bit Morton code)."""
    v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def morton_order(centres: np.ndarray) -> np.ndarray:
    """Indices sorting ``centres (N, 3)`` along the Z-order curve of their bounding box (stable)."""
    if len(centres) == 0:
        return np.zeros(0, np.int64)
    lo = centres.min(axis=0)
    ext = np.maximum(centres.max(axis=0) - lo, 1e-300)
    cells = np.clip(((centres - lo) / ext * 2097151.0).astype(np.int64), 0, 2097151)
    code = _spread_bits(cells[:, 0]) | (_spread_bits(cells[:, 1]) << np.uint64(1)) | (
        _spread_bits(cells[:, 2]) << np.uint64(2))
    return np.argsort(code, kind="stable").astype(np.int64)


def build_bvh(lo: np.ndarray, hi: np.ndarray, broad_phase: str = "auto") -> BVHArrays:
    """The hierarchy over obstacle AABBs ``lo``, ``hi`` (``(N, 3)`` each, m).

    Parameters
    ----------
    lo, hi : (N, 3) corners of every obstacle's axis-aligned bounding box, ``lo <= hi``
    broad_phase : ``"auto"`` (one leaf up to :data:`FLAT_MAX` obstacles), ``"bvh"`` (always a tree) or
        ``"flat"`` (always one leaf: the brute-force loop)

    Returns
    -------
    BVHArrays
    """
    BROAD_PHASE.validate(broad_phase)
    lo = np.asarray(lo, dtype=float).reshape(-1, 3)
    hi = np.asarray(hi, dtype=float).reshape(-1, 3)
    if lo.shape != hi.shape:
        raise InputError(f"obstacles: {len(lo)} AABB lower corners but {len(hi)} upper corners")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
        raise InputError("obstacles: every bounding box must be finite with lower <= upper")
    n = len(lo)
    half = 0.5 * (hi - lo).max(axis=1) if n else np.zeros(0)
    if broad_phase == "flat" or (broad_phase == "auto" and n <= FLAT_MAX) or n <= LEAF_SIZE:
        nlo = lo.min(axis=0, keepdims=True) if n else np.full((1, 3), np.inf)
        nhi = hi.max(axis=0, keepdims=True) if n else np.full((1, 3), -np.inf)
        dep = np.array([half.max() if n else 0.0])
        return BVHArrays(nlo, nhi, dep, np.zeros(1, np.int64), np.array([n], np.int64), np.arange(n, dtype=np.int64),
                         np.ascontiguousarray(lo), np.ascontiguousarray(hi))
    order = morton_order(0.5 * (lo + hi))
    nleaf = -(-n // LEAF_SIZE)
    p = 1 << max(0, int(nleaf - 1).bit_length())  # leaves, padded to a power of two
    slots = p * LEAF_SIZE
    slo = np.full((slots, 3), np.inf)
    shi = np.full((slots, 3), -np.inf)
    sdep = np.zeros(slots)
    slo[:n], shi[:n], sdep[:n] = lo[order], hi[order], half[order]
    levels_lo = [slo.reshape(p, LEAF_SIZE, 3).min(axis=1)]
    levels_hi = [shi.reshape(p, LEAF_SIZE, 3).max(axis=1)]
    levels_dep = [sdep.reshape(p, LEAF_SIZE).max(axis=1)]
    while len(levels_lo[-1]) > 1:  # bottom-up: a node's box is the union of its two children's
        levels_lo.append(levels_lo[-1].reshape(-1, 2, 3).min(axis=1))
        levels_hi.append(levels_hi[-1].reshape(-1, 2, 3).max(axis=1))
        levels_dep.append(levels_dep[-1].reshape(-1, 2).max(axis=1))
    # heap order: the level of m nodes occupies indices m - 1 .. 2m - 2 (root first)
    nlo = np.ascontiguousarray(np.concatenate(levels_lo[::-1]))
    nhi = np.ascontiguousarray(np.concatenate(levels_hi[::-1]))
    dep = np.ascontiguousarray(np.concatenate(levels_dep[::-1]))
    k = len(nlo)
    first = np.zeros(k, np.int64)
    count = np.full(k, -1, np.int64)
    j = np.arange(p)
    first[p - 1:] = j * LEAF_SIZE
    count[p - 1:] = np.clip(n - j * LEAF_SIZE, 0, LEAF_SIZE)
    return BVHArrays(nlo, nhi, dep, first, count, order, np.ascontiguousarray(lo[order]),
                     np.ascontiguousarray(hi[order]))


def query_boxes(obs: "Obstacles") -> tuple[np.ndarray, np.ndarray]:
    """The boxes the hierarchy is built over, ``lo, hi`` ``(N, 3)`` in global index order: a box must hold
    every point where the obstacle's kernel can report a value below the distance to the box, so for most
    kinds it is the exact AABB (:meth:`~armplan.geometry.Obstacles.aabbs`), for cylinders the AABB of the
    enclosing oriented box (half sizes ``r, r, h``), which their segment bound
    (:func:`~armplan.geometry.shapes.seg_cyl_lb`) measures when far."""
    lo, hi = obs.aabbs()
    if obs.n_cylinders:
        i = obs.n_spheres + obs.n_boxes + obs.n_oboxes
        half = np.stack([obs.cyl_radius, obs.cyl_radius, obs.cyl_half], axis=1)
        ext = np.einsum("yij,yj->yi", np.abs(obs.cyl_rot), half)
        lo, hi = lo.copy(), hi.copy()
        lo[i:i + obs.n_cylinders] = obs.cyl_centers - ext
        hi[i:i + obs.n_cylinders] = obs.cyl_centers + ext
    return lo, hi


def with_bvh(arrays: ObstacleArrays, lo: np.ndarray, hi: np.ndarray, broad_phase: str = "auto") -> ObstacleArrays:
    """``arrays`` with the hierarchy over the boxes ``lo``, ``hi`` (global index order, :func:`query_boxes`)
    in its ``bvh_*`` fields."""
    t = build_bvh(lo, hi, broad_phase)
    return arrays._replace(bvh_lo=t.lo, bvh_hi=t.hi, bvh_depth=t.depth, bvh_first=t.first, bvh_count=t.count,
                           bvh_order=t.order, bvh_box_lo=t.box_lo, bvh_box_hi=t.box_hi)


# ----------------------------------------------------------------------------------------------
# nearest queries (compiled, serial: backend.py's threading policy)


@nb.njit(cache=True)
def _gap(lo: np.ndarray, hi: np.ndarray, k: int, x0: float, y0: float, z0: float, x1: float, y1: float,
         z1: float) -> float:
    """Squared Euclidean gap between box ``k`` of ``lo``/``hi`` and ``[x0, x1] x [y0, y1] x [z0, z1]``."""
    gx = max(lo[k, 0] - x1, x0 - hi[k, 0], 0.0)
    gy = max(lo[k, 1] - y1, y0 - hi[k, 1], 0.0)
    gz = max(lo[k, 2] - z1, z0 - hi[k, 2], 0.0)
    return gx * gx + gy * gy + gz * gz


@nb.njit(cache=True)
def _nearest(a: np.ndarray, b: np.ndarray, point: bool, obs: ObstacleArrays, rad: float, stop_below: float,
             bit: int) -> float:
    """Smallest per-obstacle value minus ``rad`` (segment ``a``-``b``: :func:`seg_obstacle_lb`; the point ``a``
    when ``point``: :func:`point_obstacle_sd`), ``1e300`` without obstacles; returns as soon as a value
    ``< stop_below`` is found (an upper bound of the minimum then). Nearer child first; nodes and obstacles
    whose bound is not below the best value (by :data:`BOUND_SLACK`) are skipped, so the result equals the
    flat loop's. Obstacles whose ``skip`` mask has ``bit`` (the querying link's; 0: none) are left out."""
    first, count, order = obs.bvh_first, obs.bvh_count, obs.bvh_order
    best = 1e300
    if count[0] >= 0 or count[0] == NO_TREE:  # no hierarchy, or a one-leaf root: the kind-by-kind flat loops
        # (several times faster per pair than the per-obstacle dispatch below, and no stack)
        if bit != 0:  # allowed link-obstacle collisions: obstacle by obstacle, the masked ones left out
            skip = obs.skip
            for i in range(n_obstacles(obs)):
                if (skip[i] & bit) == 0:
                    v = point_obstacle_sd(a[0], a[1], a[2], obs, i) - rad if point else seg_obstacle_lb(a, b, obs, i, rad)
                    if v < best:
                        best = v
                        if best < stop_below:
                            return best
            return best
        if point:
            return point_obstacles_sd(a[0], a[1], a[2], obs) - rad
        return seg_obstacles_lb(a, b, obs, rad, stop_below)
    x0, x1 = min(a[0], b[0]), max(a[0], b[0])
    y0, y1 = min(a[1], b[1]), max(a[1], b[1])
    z0, z1 = min(a[2], b[2]), max(a[2], b[2])
    nlo, nhi, dep, blo, bhi = obs.bvh_lo, obs.bvh_hi, obs.bvh_depth, obs.bvh_box_lo, obs.bvh_box_hi
    stack = np.empty(2 * MAX_LEVELS + 2, np.int64)
    bound = np.empty(2 * MAX_LEVELS + 2)
    stack[0] = 0
    bound[0] = -1e300
    top = 1
    while top > 0:
        top -= 1
        k = stack[top]
        if bound[top] - BOUND_SLACK >= best:
            continue
        if count[k] >= 0:
            for j in range(first[k], first[k] + count[k]):
                # the obstacle's own AABB first: outside it, the gap bounds its distance from below
                g = _gap(blo, bhi, j, x0, y0, z0, x1, y1, z1)
                if g > 0.0 and math.sqrt(g) - rad - BOUND_SLACK >= best:
                    continue
                i = order[j]
                if bit != 0 and (obs.skip[i] & bit) != 0:
                    continue
                v = point_obstacle_sd(a[0], a[1], a[2], obs, i) - rad if point else seg_obstacle_lb(a, b, obs, i, rad)
                if v < best:
                    best = v
                    if best < stop_below:
                        return best
            continue
        kl, kr = 2 * k + 1, 2 * k + 2
        g = _gap(nlo, nhi, kl, x0, y0, z0, x1, y1, z1)
        bl = (math.sqrt(g) if g > 0.0 else -dep[kl]) - rad
        g = _gap(nlo, nhi, kr, x0, y0, z0, x1, y1, z1)
        br = (math.sqrt(g) if g > 0.0 else -dep[kr]) - rad
        if bl > br:  # push the farther child first so that the nearer one is visited first
            kl, kr, bl, br = kr, kl, br, bl
        if br - BOUND_SLACK < best:
            stack[top] = kr
            bound[top] = br
            top += 1
        if bl - BOUND_SLACK < best:
            stack[top] = kl
            bound[top] = bl
            top += 1
    return best


# How kernels query (measured 2026-12-16, docs/benchmarks.md, "Arm kernels"): numba takes and drops the
# reference count of every one of the 25 arrays of the obstacle tuple wherever it cannot prove the pair
# redundant, and that proof fails easily: an inlined function that takes the tuple and branches inside
# (a tree-or-flat wrapper), or a kernel loop over triangles, costs ~150 ns per query, 3-4x the whole
# capsule check of a small cell. So a kernel computes `simple = simple_cell(obs)` once per call and
# writes at each site `seg_obstacles_lb(...) if simple else nearest_segment(...)` (and
# `point_solids_sd(...) - rad if simple else nearest_point(...)`): the inlined flat loops on cells
# without a hierarchy and without triangles, one plain call of the general query otherwise (same values).


@nb.njit(cache=True, inline="always")
def simple_cell(obs: ObstacleArrays) -> bool:
    """No hierarchy to walk (none, or a one-leaf root), no mesh triangles and no allowed link-obstacle masks
    (``obs.skip``): the kernels' inlined flat loops apply (comment above). Branch-free on purpose."""
    c = obs.bvh_count[0]
    return ((c >= 0) | (c == NO_TREE)) & (obs.tri_a.shape[0] == 0) & (obs.skip.shape[0] == 0)


@nb.njit(cache=True)
def nearest_segment(a: np.ndarray, b: np.ndarray, obs: ObstacleArrays, rad: float, stop_below: float,
                    bit: int = 0) -> float:
    """Smallest clearance of the capsule ``a``-``b`` of radius ``rad`` (:func:`seg_obstacle_lb` minimised over
    the obstacles; ``1e300`` without any); returns as soon as it drops below ``stop_below`` (some value below
    it then, an upper bound of the minimum). With ``stop_below = -1e300`` it equals the flat loop
    (:func:`~armplan.geometry.shapes.seg_obstacles_lb`) bit for bit. Inside a closed mesh (a solid) the
    clearance is negative (:func:`~armplan.geometry.mesh.solid_adjust`). A plain (not inlined) call: kernels
    use it where :func:`simple_cell` is false (comment above); closed meshes have triangles, so they always
    come here. ``bit``: the capsule's collision link (``1 << k``, :attr:`~armplan.robot.collision.CapsuleArrays.bit`;
    0: every obstacle): obstacles whose ``skip`` mask has it (allowed collisions) are left out."""
    v = _nearest(a, b, False, obs, rad, stop_below, bit)
    if obs.solid_f.shape[0] > 0 and v >= stop_below and v + rad > 0.0:
        v = solid_adjust(a, b, v, rad, obs.solid_f, obs.solid_i, obs.skip, bit)
    return v


@nb.njit(cache=True)
def nearest_point(x: float, y: float, z: float, obs: ObstacleArrays, rad: float = 0.0, bit: int = 0) -> float:
    """Smallest signed distance of the point ``(x, y, z)`` to the obstacles minus ``rad`` (``1e300`` without
    any; the flat loop's value bit for bit, :func:`~armplan.geometry.shapes.point_obstacles_sd`), leaving out
    the obstacles the collision link ``bit`` may touch (as :func:`nearest_segment`). A plain call, like
    :func:`nearest_segment`."""
    count = obs.bvh_count
    if obs.solid_f.shape[0] > 0:  # closed meshes: the containment test takes the point as an array
        p = np.empty(3)
        p[0], p[1], p[2] = x, y, z
        v = _nearest(p, p, True, obs, rad, -1e300, bit)
        return solid_adjust(p, p, v, rad, obs.solid_f, obs.solid_i, obs.skip, bit) if v + rad > 0.0 else v
    if (count[0] < 0 and count[0] != NO_TREE) or bit != 0:  # a real tree or masks: the per-obstacle path takes
        # the point as an array
        p = np.empty(3)
        p[0], p[1], p[2] = x, y, z
        return _nearest(p, p, True, obs, rad, -1e300, bit)
    return point_obstacles_sd(x, y, z, obs) - rad
