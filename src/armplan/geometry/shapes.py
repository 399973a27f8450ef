"""Obstacle shapes beyond spheres and axis-aligned boxes: oriented boxes, cylinders, capsules (3-D, any unit).

The arm's collision kernels (:mod:`armplan.robot.collision`) and any broad phase over them see one
:class:`ObstacleArrays` (structure of arrays, one field group per kind). **Global obstacle index**
order, used by :meth:`armplan.geometry.Obstacles.aabbs`, :meth:`~armplan.geometry.Obstacles.select` and
the per-obstacle kernels here: spheres, axis-aligned boxes, oriented boxes, cylinders, capsules.

Distances (``d`` = signed distance, negative inside), per kind:

* **sphere, box, capsule**: exact (segment vs capsule is segment vs segment minus the radius, which is
  the capsule's signed distance minimised over the segment, inside as well as outside);
* **oriented box**: the segment is moved into the box frame (``R^T (x - c)``, a rigid motion, so
  distances are unchanged) and measured with the exact segment-AABB distance of
  :func:`armplan.geometry.primitives.seg_box_dist` (exact outside; inside, a negative value, as for
  axis-aligned boxes);
* **cylinder** (axis = local z, radius ``r``, half height ``h``): point distances are exact (in the
  cylinder frame, ``(rho - r, |z| - h)`` gives the signed distance in closed form). Segment distances
  are a **conservative lower bound**, exact where it matters: first the distance to the enclosing
  oriented box (half sizes ``r, r, h``; a superset is never farther, and it is met whenever the
  cylinder is); when the clearance this gives the capsule (segment + radius) is below the cylinder's
  size ``r + h``, the exact distance by a certified
  golden-section search (the signed distance along a segment is convex; the Lipschitz remainder of the
  final bracket is subtracted, so the value stays a lower bound, within ``1e-10`` of the segment length
  of the exact one). Beyond the size the box bound stands: at most ``(sqrt(2) - 1) r`` low, where an
  edge of the box sticks out of the mantle. Tested against python-fcl (fcl.Cylinder) and dense
  sampling (tests/geometry/test_shapes.py).

* **triangle** (mesh obstacles, :mod:`armplan.geometry.mesh`): exact, unsigned (a surface has no inside).

Everything a value ``>= 0`` says is a lower bound of the true distance, and a negative value means the
shapes meet: what the checks call free is free.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from .mesh import NO_SOLID_F, NO_SOLID_I, point_triangle_dist, seg_triangle_dist
from .primitives import point_box_sd, seg_point_dist, seg_seg_dist

#: the obstacle kinds in global index order
KINDS = ("sphere", "box", "oriented_box", "cylinder", "capsule", "triangle")


NO_TREE = -2  #: ``bvh_count[0]`` of arrays without a broad-phase hierarchy
_NO_TREE_BOX = np.zeros((1, 3))
_NO_TREE_DEPTH = np.zeros(1)
_NO_TREE_INDEX = np.zeros(1, np.int64)
_NO_TREE_COUNT = np.full(1, NO_TREE, np.int64)
NO_SKIP = np.zeros(0, np.int64)  #: ``ObstacleArrays.skip`` without link-obstacle allowed collisions
# writable like every other field: one numba type for arrays with and without a hierarchy


class ObstacleArrays(NamedTuple):
    """Every obstacle kind as contiguous arrays for the compiled kernels (planning frame, one length unit).

    Rotations map the obstacle's local frame to the planning frame (columns = local axes).
    """

    sphere_centers: np.ndarray  #: (S, 3)
    sphere_radii: np.ndarray    #: (S,)
    box_centers: np.ndarray     #: (B, 3) axis-aligned boxes
    box_half: np.ndarray        #: (B, 3)
    obox_centers: np.ndarray    #: (O, 3) oriented boxes
    obox_rot: np.ndarray        #: (O, 3, 3)
    obox_half: np.ndarray       #: (O, 3)
    cyl_centers: np.ndarray     #: (Y, 3) cylinders, axis = local z
    cyl_rot: np.ndarray         #: (Y, 3, 3)
    cyl_radius: np.ndarray      #: (Y,)
    cyl_half: np.ndarray        #: (Y,) half height
    cap_p0: np.ndarray          #: (K, 3) capsules: segment end points
    cap_p1: np.ndarray          #: (K, 3)
    cap_radius: np.ndarray      #: (K,)
    tri_a: np.ndarray           #: (T, 3) mesh triangles (armplan.geometry.mesh: exact, unsigned)
    tri_b: np.ndarray           #: (T, 3)
    tri_c: np.ndarray           #: (T, 3)
    # the broad phase (armplan.geometry.bvh, which fills them with_bvh); these defaults mean "no hierarchy":
    # every query visits every obstacle
    bvh_lo: np.ndarray = _NO_TREE_BOX          #: (K, 3) node boxes
    bvh_hi: np.ndarray = _NO_TREE_BOX          #: (K, 3)
    bvh_depth: np.ndarray = _NO_TREE_DEPTH     #: (K,) largest obstacle half extent under a node
    bvh_first: np.ndarray = _NO_TREE_INDEX     #: (K,) int64 a leaf's first position in ``bvh_order``
    bvh_count: np.ndarray = _NO_TREE_COUNT     #: (K,) int64 a leaf's size, -1 internal, NO_TREE: no hierarchy
    bvh_order: np.ndarray = _NO_TREE_INDEX     #: (N,) int64 obstacles in leaf order
    bvh_box_lo: np.ndarray = _NO_TREE_BOX      #: (N, 3) their AABBs in leaf order
    bvh_box_hi: np.ndarray = _NO_TREE_BOX      #: (N, 3)
    # closed meshes as solids (armplan.geometry.mesh.solid_arrays; the defaults: none)
    solid_f: np.ndarray = NO_SOLID_F           #: (M + F, 11) solid boxes and grids, then their triangles
    solid_i: np.ndarray = NO_SOLID_I           #: (K,) int64 grid cells and triangle rows
    # allowed collisions between robot links and obstacles (armplan.robot.collision.obstacle_arrays): bit k of
    # skip[i] set = collision link k is never checked against obstacle i; the default (empty): no such entry,
    # and the kernels' inlined flat loops apply (armplan.geometry.bvh.simple_cell)
    skip: np.ndarray = NO_SKIP                 #: (N,) int64 or (0,)


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a quaternion ``[x, y, z, w]`` (ROS order); normalised first.

    Raises ValueError for a zero or non-finite quaternion (callers name the field).
    """
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if not (np.all(np.isfinite(q)) and n > 0.0):
        raise ValueError("quaternion must be finite and non-zero")
    x, y, z, w = q / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_quaternion(r: np.ndarray) -> np.ndarray:
    """``[x, y, z, w]`` (``w >= 0``) of a rotation matrix (Shepperd's method)."""
    r = np.asarray(r, dtype=float)
    t = np.trace(r)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = np.array([(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = np.empty(4)
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
        q[3] = (r[k, j] - r[j, k]) / s
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


# ----------------------------------------------------------------------------------------------
# compiled primitives


@nb.njit(cache=True)
def _to_local(x: float, y: float, z: float, c: np.ndarray, r: np.ndarray) -> tuple[float, float, float]:
    """``R^T (p - c)``: a point in an obstacle's frame."""
    u, v, w = x - c[0], y - c[1], z - c[2]
    return (r[0, 0] * u + r[1, 0] * v + r[2, 0] * w, r[0, 1] * u + r[1, 1] * v + r[2, 1] * w,
            r[0, 2] * u + r[1, 2] * v + r[2, 2] * w)


@nb.njit(cache=True)
def point_obox_sd(x: float, y: float, z: float, c: np.ndarray, r: np.ndarray, h: np.ndarray) -> float:
    """Signed distance of a point to an oriented box (centre ``c``, rotation ``r``, half sizes ``h``)."""
    lx, ly, lz = _to_local(x, y, z, c, r)
    q0, q1, q2 = abs(lx) - h[0], abs(ly) - h[1], abs(lz) - h[2]
    o0, o1, o2 = max(q0, 0.0), max(q1, 0.0), max(q2, 0.0)
    return math.sqrt(o0 * o0 + o1 * o1 + o2 * o2) + min(max(q0, max(q1, q2)), 0.0)


@nb.njit(cache=True)
def _crossing(a: float, d: float, bound: float) -> float:
    """Segment parameter where coordinate ``a + t d`` crosses ``bound``, if inside (0, 1); else 0 (a break
    point already in the list, so harmless)."""
    if d != 0.0:
        t = (bound - a) / d
        if 0.0 < t < 1.0:
            return t
    return 0.0


@nb.njit(cache=True)
def _box_sq(ax: float, ay: float, az: float, dx: float, dy: float, dz: float, hx: float, hy: float, hz: float,
            t: float) -> float:
    """Squared distance of the point at ``t`` from the centred box of half sizes ``h``."""
    ex = max(abs(ax + t * dx) - hx, 0.0)
    ey = max(abs(ay + t * dy) - hy, 0.0)
    ez = max(abs(az + t * dz) - hz, 0.0)
    return ex * ex + ey * ey + ez * ez


@nb.njit(cache=True)
def _piece_min(ax: float, ay: float, az: float, dx: float, dy: float, dz: float, hx: float, hy: float, hz: float,
               t0: float, t1: float) -> float:
    """Minimum of the squared box distance on ``[t0, t1]``, a piece with no face crossing inside: one
    quadratic (the coordinates outside the slab at the midpoint), minimised in closed form."""
    tm = 0.5 * (t0 + t1)
    qa = 0.0
    qb = 0.0
    for a, d, h in ((ax, dx, hx), (ay, dy, hy), (az, dz, hz)):
        p = a + tm * d
        if p < -h:
            al = a + h
        elif p > h:
            al = a - h
        else:
            continue
        qa += d * d
        qb += 2.0 * al * d
    t = t0
    if qa > 0.0:
        t = min(t1, max(t0, -qb / (2.0 * qa)))
    return _box_sq(ax, ay, az, dx, dy, dz, hx, hy, hz, t)


@nb.njit(cache=True)
def _slabs_meet(ax: float, ay: float, az: float, dx: float, dy: float, dz: float, hx: float, hy: float,
                hz: float) -> bool:
    """Does the segment ``a + t d``, ``t in [0, 1]``, meet the centred box (slab clipping)? Decides the
    contact cases where the squared distance has rounded to a tiny positive number."""
    t0, t1 = 0.0, 1.0
    for a, d, h in ((ax, dx, hx), (ay, dy, hy), (az, dz, hz)):
        if d == 0.0:
            if abs(a) > h:
                return False
            continue
        u, v = (-h - a) / d, (h - a) / d
        if u > v:
            u, v = v, u
        t0, t1 = max(t0, u), min(t1, v)
        if t0 > t1:
            return False
    return True


@nb.njit(cache=True)
def seg_box_local(ax: float, ay: float, az: float, bx: float, by: float, bz: float, hx: float, hy: float,
                  hz: float) -> float:
    """Signed distance of segment ``a``-``b`` to the box ``|x_k| <= h_k`` (both in the box frame), without
    heap allocation.

    Outside: exact. The squared distance along the segment is a convex piecewise quadratic with breaks at
    the face-plane crossings; by convexity its minimum lies on one of the two pieces next to the break
    point (end points included) of least value, and each is minimised in closed form. Touching or
    entering: minus the deepest penetration among the break points, the centre-plane crossings and the
    projection of the centre (a negative value, as :func:`~armplan.geometry.primitives.seg_box_dist`).
    """
    dx, dy, dz = bx - ax, by - ay, bz - az
    ts = (0.0, 1.0, _crossing(ax, dx, -hx), _crossing(ax, dx, hx), _crossing(ay, dy, -hy), _crossing(ay, dy, hy),
          _crossing(az, dz, -hz), _crossing(az, dz, hz))
    tm = 0.0
    gm = 1e300
    for t in ts:
        g = _box_sq(ax, ay, az, dx, dy, dz, hx, hy, hz, t)
        if g < gm:
            gm, tm = g, t
    left, right = 0.0, 1.0
    for t in ts:
        if left < t < tm:
            left = t
        if tm < t < right:
            right = t
    best = gm
    if left < tm:
        best = min(best, _piece_min(ax, ay, az, dx, dy, dz, hx, hy, hz, left, tm))
    if tm < right:
        best = min(best, _piece_min(ax, ay, az, dx, dy, dz, hx, hy, hz, tm, right))
    if best > 0.0 and not _slabs_meet(ax, ay, az, dx, dy, dz, hx, hy, hz):
        return math.sqrt(best)
    sd = 0.0
    dd = dx * dx + dy * dy + dz * dz
    tc = 0.0 if dd == 0.0 else min(1.0, max(0.0, -(ax * dx + ay * dy + az * dz) / dd))
    cand = (ts[0], ts[1], ts[2], ts[3], ts[4], ts[5], ts[6], ts[7], _crossing(ax, dx, 0.0), _crossing(ay, dy, 0.0),
            _crossing(az, dz, 0.0), tc)
    for t in cand:
        x, y, z = ax + t * dx, ay + t * dy, az + t * dz
        q0, q1, q2 = abs(x) - hx, abs(y) - hy, abs(z) - hz
        if q0 <= 0.0 and q1 <= 0.0 and q2 <= 0.0:
            sd = min(sd, max(q0, max(q1, q2)))
    return sd  # 0 when the segment only grazes the box


@nb.njit(cache=True)
def seg_aabb_dist(a: np.ndarray, b: np.ndarray, c: np.ndarray, h: np.ndarray) -> float:
    """Signed distance of segment ``a``-``b`` to an axis-aligned box (:func:`seg_box_local`)."""
    return seg_box_local(a[0] - c[0], a[1] - c[1], a[2] - c[2], b[0] - c[0], b[1] - c[1], b[2] - c[2],
                         h[0], h[1], h[2])


@nb.njit(cache=True)
def seg_obox_dist(a: np.ndarray, b: np.ndarray, c: np.ndarray, r: np.ndarray, h: np.ndarray) -> float:
    """Signed distance of segment ``a``-``b`` to an oriented box: the segment moved into the box frame (a
    rigid motion) against the centred box (:func:`seg_box_local`; exact outside)."""
    ax, ay, az = _to_local(a[0], a[1], a[2], c, r)
    bx, by, bz = _to_local(b[0], b[1], b[2], c, r)
    return seg_box_local(ax, ay, az, bx, by, bz, h[0], h[1], h[2])


@nb.njit(cache=True)
def point_cyl_sd(x: float, y: float, z: float, c: np.ndarray, r: np.ndarray, rad: float, hh: float) -> float:
    """Exact signed distance of a point to a solid cylinder (axis = local z, radius ``rad``, half height ``hh``)."""
    lx, ly, lz = _to_local(x, y, z, c, r)
    dr = math.sqrt(lx * lx + ly * ly) - rad
    dz = abs(lz) - hh
    o0, o1 = max(dr, 0.0), max(dz, 0.0)
    return math.sqrt(o0 * o0 + o1 * o1) + min(max(dr, dz), 0.0)


CYL_ITERATIONS = 48  #: golden-section steps of the exact cylinder refinement (bracket 0.618^48 = 1e-10 of the segment)


@nb.njit(cache=True)
def _cyl_local_sd(x: float, y: float, z: float, rad: float, hh: float) -> float:
    dr = math.sqrt(x * x + y * y) - rad
    dz = abs(z) - hh
    o0, o1 = max(dr, 0.0), max(dz, 0.0)
    return math.sqrt(o0 * o0 + o1 * o1) + min(max(dr, dz), 0.0)


@nb.njit(cache=True)
def seg_cyl_lb(a: np.ndarray, b: np.ndarray, c: np.ndarray, r: np.ndarray, rad: float, hh: float,
               slack: float = 0.0) -> float:
    """Conservative signed distance of segment ``a``-``b`` to a cylinder, never above the true one and
    ``<= 0`` when they meet (module docstring).

    First the distance to the enclosing oriented box (half sizes ``rad, rad, hh``, a superset). When that
    is below the cylinder's size plus ``slack`` (``rad + hh + slack``; callers pass the radius of the capsule
    whose axis the segment is, so the refinement covers every capsule clearance below the cylinder's size),
    the exact minimum is bracketed: ``f(t) = sd(a + t (b - a))``
    is convex (signed distance to a convex set) and ``|b - a|``-Lipschitz, so after golden-section steps
    down to a bracket ``[lo, hi]`` holding a minimiser, ``f(t_best) - |b - a| (hi - lo)`` is a rigorous
    lower bound within ``1e-10 |b - a|`` of the exact distance. Beyond the size the box bound stands (at
    most ``(sqrt(2) - 1) rad`` low, where a box edge sticks out of the mantle).
    """
    ax, ay, az = _to_local(a[0], a[1], a[2], c, r)
    bx, by, bz = _to_local(b[0], b[1], b[2], c, r)
    lb = seg_box_local(ax, ay, az, bx, by, bz, rad, rad, hh)  # the enclosing box, a superset
    if lb >= rad + hh + slack:
        return lb
    dx, dy, dz = bx - ax, by - ay, bz - az
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    lo, hi = 0.0, 1.0
    t1 = hi - g * (hi - lo)
    t2 = lo + g * (hi - lo)
    f1 = _cyl_local_sd(ax + t1 * dx, ay + t1 * dy, az + t1 * dz, rad, hh)
    f2 = _cyl_local_sd(ax + t2 * dx, ay + t2 * dy, az + t2 * dz, rad, hh)
    best = min(_cyl_local_sd(ax, ay, az, rad, hh), _cyl_local_sd(bx, by, bz, rad, hh), f1, f2)
    for _ in range(CYL_ITERATIONS):
        if f1 <= f2:  # a minimiser lies in [lo, t2]
            hi, t2, f2 = t2, t1, f1
            t1 = hi - g * (hi - lo)
            f1 = _cyl_local_sd(ax + t1 * dx, ay + t1 * dy, az + t1 * dz, rad, hh)
            best = min(best, f1)
        else:  # in [t1, hi]
            lo, t1, f1 = t1, t2, f2
            t2 = lo + g * (hi - lo)
            f2 = _cyl_local_sd(ax + t2 * dx, ay + t2 * dy, az + t2 * dz, rad, hh)
            best = min(best, f2)
    # every t in [lo, hi] is within (hi - lo) of an evaluated point; 1e-12 x the size covers rounding
    exact = best - length * (hi - lo) - 1e-12 * (rad + hh + length)
    # a positive box distance is a lower bound too; a negative one is only a depth estimate
    return max(lb, exact) if lb > 0.0 else exact


@nb.njit(cache=True)
def n_obstacles(obs: ObstacleArrays) -> int:
    """Number of obstacles of every kind."""
    return (obs.sphere_radii.shape[0] + obs.box_half.shape[0] + obs.obox_half.shape[0]
            + obs.cyl_radius.shape[0] + obs.cap_radius.shape[0] + obs.tri_a.shape[0])


@nb.njit(cache=True)
def seg_obstacle_lb(a: np.ndarray, b: np.ndarray, obs: ObstacleArrays, i: int, rad: float) -> float:
    """Clearance of the capsule ``a``-``b`` of radius ``rad`` to obstacle ``i`` (global index order: spheres,
    boxes, oriented boxes, cylinders, capsules): signed distance minus ``rad``; exact, a lower bound for
    cylinders (module docstring)."""
    n = obs.sphere_radii.shape[0]
    if i < n:
        c = obs.sphere_centers[i]
        return seg_point_dist(a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]) - obs.sphere_radii[i] - rad
    i -= n
    n = obs.box_half.shape[0]
    if i < n:
        return seg_aabb_dist(a, b, obs.box_centers[i], obs.box_half[i]) - rad
    i -= n
    n = obs.obox_half.shape[0]
    if i < n:
        return seg_obox_dist(a, b, obs.obox_centers[i], obs.obox_rot[i], obs.obox_half[i]) - rad
    i -= n
    n = obs.cyl_radius.shape[0]
    if i < n:
        return seg_cyl_lb(a, b, obs.cyl_centers[i], obs.cyl_rot[i], obs.cyl_radius[i], obs.cyl_half[i], rad) - rad
    i -= n
    n = obs.cap_radius.shape[0]
    if i < n:
        return seg_seg_dist(a, b, obs.cap_p0[i], obs.cap_p1[i]) - obs.cap_radius[i] - rad
    i -= n
    return seg_triangle_dist(a, b, obs.tri_a[i], obs.tri_b[i], obs.tri_c[i]) - rad


@nb.njit(cache=True)
def point_obstacle_sd(x: float, y: float, z: float, obs: ObstacleArrays, i: int) -> float:
    """Exact signed distance of a point to obstacle ``i`` (global index order)."""
    n = obs.sphere_radii.shape[0]
    if i < n:
        c = obs.sphere_centers[i]
        return math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - obs.sphere_radii[i]
    i -= n
    n = obs.box_half.shape[0]
    if i < n:
        return point_box_sd(x, y, z, obs.box_centers[i], obs.box_half[i])
    i -= n
    n = obs.obox_half.shape[0]
    if i < n:
        return point_obox_sd(x, y, z, obs.obox_centers[i], obs.obox_rot[i], obs.obox_half[i])
    i -= n
    n = obs.cyl_radius.shape[0]
    if i < n:
        return point_cyl_sd(x, y, z, obs.cyl_centers[i], obs.cyl_rot[i], obs.cyl_radius[i], obs.cyl_half[i])
    i -= n
    n = obs.cap_radius.shape[0]
    if i < n:
        p0, p1 = obs.cap_p0[i], obs.cap_p1[i]
        return seg_point_dist(p0[0], p0[1], p0[2], p1[0], p1[1], p1[2], x, y, z) - obs.cap_radius[i]
    i -= n
    return point_triangle_dist(x, y, z, obs.tri_a[i], obs.tri_b[i], obs.tri_c[i])


@nb.njit(cache=True, inline="always")  # inlined into the kernels: no call with the whole tuple per query
def seg_obstacles_lb(a: np.ndarray, b: np.ndarray, obs: ObstacleArrays, rad: float, stop_below: float) -> float:
    """Smallest :func:`seg_obstacle_lb` (clearance of the capsule ``a``-``b``, radius ``rad``) over all obstacles
    (``1e300 - rad`` without any); returns as soon as it drops below ``stop_below`` (then some value below
    it, an upper bound of the minimum). Kind by kind, cheapest first."""
    best = 1e300
    stop = stop_below + rad  # compared before subtracting the radius
    sc, sr = obs.sphere_centers, obs.sphere_radii
    for i in range(sr.shape[0]):
        v = seg_point_dist(a[0], a[1], a[2], b[0], b[1], b[2], sc[i, 0], sc[i, 1], sc[i, 2]) - sr[i]
        if v < best:
            best = v
            if best < stop:
                return best - rad
    for i in range(obs.cap_radius.shape[0]):
        v = seg_seg_dist(a, b, obs.cap_p0[i], obs.cap_p1[i]) - obs.cap_radius[i]
        if v < best:
            best = v
            if best < stop:
                return best - rad
    for i in range(obs.box_half.shape[0]):
        v = seg_aabb_dist(a, b, obs.box_centers[i], obs.box_half[i])
        if v < best:
            best = v
            if best < stop:
                return best - rad
    for i in range(obs.obox_half.shape[0]):
        v = seg_obox_dist(a, b, obs.obox_centers[i], obs.obox_rot[i], obs.obox_half[i])
        if v < best:
            best = v
            if best < stop:
                return best - rad
    for i in range(obs.cyl_radius.shape[0]):
        v = seg_cyl_lb(a, b, obs.cyl_centers[i], obs.cyl_rot[i], obs.cyl_radius[i], obs.cyl_half[i], rad)
        if v < best:
            best = v
            if best < stop:
                return best - rad
    n = n_obstacles(obs)
    for i in range(n - obs.tri_a.shape[0], n):  # triangles, by global index (seg_triangle_dist, exact)
        best = min(best, seg_obstacle_lb(a, b, obs, i, 0.0))
        if best < stop:
            return best - rad
    return best - rad


@nb.njit(cache=True, inline="always")  # (as seg_obstacles_lb; geometry/bvh.py says why)
def point_solids_sd(x: float, y: float, z: float, obs: ObstacleArrays) -> float:
    """Smallest exact signed distance of a point to every obstacle **except mesh triangles** (``1e300`` without
    any); kind by kind. The kernels' bounding-sphere pre-check on arrays without triangles and without a
    hierarchy (geometry/bvh.py: a triangle loop in the same inlined function costs several times the rest)."""
    best = 1e300
    sc, sr = obs.sphere_centers, obs.sphere_radii
    for i in range(sr.shape[0]):
        v = math.sqrt((x - sc[i, 0]) ** 2 + (y - sc[i, 1]) ** 2 + (z - sc[i, 2]) ** 2) - sr[i]
        if v < best:
            best = v
    for i in range(obs.box_half.shape[0]):
        v = point_box_sd(x, y, z, obs.box_centers[i], obs.box_half[i])
        if v < best:
            best = v
    for i in range(obs.obox_half.shape[0]):
        v = point_obox_sd(x, y, z, obs.obox_centers[i], obs.obox_rot[i], obs.obox_half[i])
        if v < best:
            best = v
    for i in range(obs.cyl_radius.shape[0]):
        v = point_cyl_sd(x, y, z, obs.cyl_centers[i], obs.cyl_rot[i], obs.cyl_radius[i], obs.cyl_half[i])
        if v < best:
            best = v
    for i in range(obs.cap_radius.shape[0]):
        p0, p1 = obs.cap_p0[i], obs.cap_p1[i]
        v = seg_point_dist(p0[0], p0[1], p0[2], p1[0], p1[1], p1[2], x, y, z) - obs.cap_radius[i]
        if v < best:
            best = v
    return best


@nb.njit(cache=True)
def point_obstacles_sd(x: float, y: float, z: float, obs: ObstacleArrays) -> float:
    """Smallest exact signed distance of a point to any obstacle (``1e300`` without any), mesh triangles
    (unsigned) included: :func:`point_solids_sd`, then the triangles."""
    best = point_solids_sd(x, y, z, obs)
    for i in range(obs.tri_a.shape[0]):
        v = point_triangle_dist(x, y, z, obs.tri_a[i], obs.tri_b[i], obs.tri_c[i])
        if v < best:
            best = v
    return best


# ----------------------------------------------------------------------------------------------
# numpy helpers (bounding boxes, references)


def cylinder_aabb(c: np.ndarray, r: np.ndarray, rad: np.ndarray, hh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact axis-aligned bounds ``(lo, hi)`` of cylinders ``c (Y, 3)``, ``r (Y, 3, 3)``, ``rad (Y,)``, ``hh (Y,)``:
    per world axis ``k``, ``hh |a_k| + rad sqrt(1 - a_k^2)`` with ``a`` the unit axis."""
    a = r[:, :, 2]
    ext = hh[:, None] * np.abs(a) + rad[:, None] * np.sqrt(np.clip(1.0 - a * a, 0.0, 1.0))
    return c - ext, c + ext
