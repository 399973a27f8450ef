"""Whole-arm collision checking: link capsules against spheres and boxes, static and along motions.

Envelope: the tight capsules of the model (fitted to FANUC's meshes) grown by a safety ``margin``
(default 0.02 m, the low end of the reference's 0.02-0.05 m advice; no cable dress-out, no tool).
A configuration is **free** when every capsule's clearance ``d(segment, obstacle) - radius -
obstacle radius`` is ``>= margin`` for every obstacle. Self-collision is not checked (out of
scope: the interference that matters for this arm, J2/J3, is covered by the coupled J2+J3
limit); the base capsule is checked like any other (it does not move).

Continuous checking of the joint-space line ``q(s) = q_a + s (q_b - q_a)``, ``s in [0, 1]``
(:func:`motion_check`). Bound on how far any envelope point can move: a point ``x`` rigidly
attached to link ``k`` has velocity ``sum_{j<=k} qdot_j a_j x (x - o_j)``, so
``|dx/ds| <= sum_j |dq_j| r_jk`` with ``dq = q_b - q_a`` (URDF values; linear in the FANUC ones)
and ``r_jk`` an upper bound of the distance of any point of capsule ``k`` from joint ``j``'s
axis in every configuration: the sum of the chain's translation lengths from joint ``j`` to
link ``k`` plus ``max(|p0|, |p1|) + radius`` (triangle inequality; distance to the axis <=
distance to the joint origin). Between samples ``s_i < s_{i+1}`` every point of capsule ``k``
stays within ``D_k (s - s_i)`` of its place at ``s_i`` and within ``D_k (s_{i+1} - s)`` of its
place at ``s_{i+1}`` (``D_k = sum_j |dq_j| r_jk``), hence its clearance at ``s`` is at least
``max(c_i - D_k (s - s_i), c_{i+1} - D_k (s_{i+1} - s)) >= (c_i + c_{i+1} - D_k (s_{i+1} - s_i)) / 2``
(``c`` = clearance beyond the margin). An interval with ``c_i + c_{i+1} >= D_k Delta s`` for
every capsule is therefore free; otherwise it is bisected. A motion is reported free only when
all of ``[0, 1]`` is covered by such intervals (and colliding as soon as one sample has
``c < 0``, or an interval shrinks below 1e-9 m of movement without a verdict). Joint limits
need only the end points: the limits (box and J2+J3) are convex, so the joint-space line stays
inside them.

Tighter bound (per interval, from the current geometry; :func:`interval_speeds`). Only the points
of each capsule's **segment** need bounding: if every segment point moves at most ``d``, the
clearance (distance of the segment minus the radius) drops by at most ``d``. Let
``r_jc(s) = max_{x in segment c} dist(x(s), axis_j(s))``; it equals the larger of the two end
points' distances (the distance to a line is convex along a segment) and is measured at every
sample (:func:`axis_radii`, rounded up). (1) ``|dx/ds| <= sum_j |dq_j| r_jc(s)`` (the velocity
formula above). (2) ``r_jc`` depends only on ``q_{j+1..k}``: it is measured in link ``j``'s frame,
where axis ``j`` is fixed, and there a segment point moves with speed
``<= sum_{j < j' <= k} |dq_j'| dist(x, axis_j') <= A_jc := sum_{j < j' <= k} |dq_j'| reach[j', c]``;
the distance to a fixed line is 1-Lipschitz and a max of ``A``-Lipschitz functions is
``A``-Lipschitz, so ``|r_jc(u) - r_jc(v)| <= A_jc |u - v|``. (3) On ``[s0, s1]`` (``ds = s1 - s0``),
``r_jc(u) <= min(r_jc(s0) + A_jc (u - s0), r_jc(s1) + A_jc (s1 - u)) <= (r_jc(s0) + r_jc(s1) + A_jc ds) / 2``
(a minimum is at most the mean), and ``r_jc(u) <= reach[j, c]`` always. Hence every segment point of
capsule ``c`` moves with speed at most ``V_c = sum_j |dq_j| min(reach[j, c], (r_jc(s0) + r_jc(s1) +
A_jc ds) / 2)`` on the interval, ``V_c <= D_c``, and the interval test above holds with ``V_c`` in
place of ``D_k``: ``e0 + e1 >= V_c ds`` proves the interval free. Any value ``>= r_jc`` (e.g.
``reach``) may stand in for an unmeasured ``r_jc``. Tested against dense sampling of the segment
points (``test_interval_speed_bound_against_dense_sampling``). Typical gain: the J1/J2 terms use
the actual lever arm instead of the chain length, and the J4 terms of the forearm/wrist capsules
(near the J4 axis) almost vanish; about half the samples of the global bound.
"""
from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numba as nb
import numpy as np

from ..errors import InputError
from ..geometry.obstacles import Obstacles
from ..geometry.primitives import seg_seg_dist
from ..geometry.bvh import BROAD_PHASE, nearest_point, nearest_segment, query_boxes, simple_cell, with_bvh
from ..geometry.shapes import ObstacleArrays, point_solids_sd, seg_obstacles_lb
from .kinematics import ChainArrays, as_configs, chain_arrays, fk_one, rodrigues
from .model import RobotModel

DEFAULT_MARGIN = 0.02  #: m, safety margin added to every capsule radius


# ----------------------------------------------------------------------------------------------
# prepared arrays (the kernels take these NamedTuples, one argument each)


class CapsuleArrays(NamedTuple):
    """The capsules of a model as contiguous arrays for the compiled kernels (link frames, metres)."""

    link: np.ndarray    #: (C,) link index (-1 = base)
    p0: np.ndarray      #: (C, 3) segment end points
    p1: np.ndarray      #: (C, 3)
    radius: np.ndarray  #: (C,)
    centre: np.ndarray  #: (C, 3) bounding-sphere centre (segment midpoint)
    bound: np.ndarray   #: (C,) bounding-sphere radius (half the segment length + radius)
    pair_a: np.ndarray  #: (P,) int64, self-collision pairs: capsule on the proximal body (``link[a] < link[b]``)
    pair_b: np.ndarray  #: (P,) int64, capsule on the distal body
    pair_shift: float   #: m, added to pair clearances (``margin - self_margin``) so one threshold serves all
    bit: np.ndarray     #: (C,) int64 ``1 << collision link`` of a capsule whose link may touch some obstacle
    #: (``ObstacleArrays.skip``, allowed collisions), else 0: the query leaves out nothing


class PathCostSettings(NamedTuple):
    """Resolution of :func:`path_cost_kernel` (see its docstring)."""

    margin: float  #: m, safety margin
    near: float    #: m, bounding-sphere clearance below which a capsule is measured exactly
    maxdepth: int  #: bisection depth of a motion
    coldepth: int  #: depth of an interval with a sample inside the margin
    pathdepth: int  #: depth of the remaining intervals of a path already known to be invalid


# ----------------------------------------------------------------------------------------------
# clearance of one configuration (distances from armplan.geometry.primitives)


@nb.njit(cache=True)
def _capsule_world(frames: np.ndarray, base: np.ndarray, caps: CapsuleArrays, out0: np.ndarray,
                   out1: np.ndarray) -> None:
    link, p0, p1 = caps.link, caps.p0, caps.p1
    for c in range(link.shape[0]):
        t = base if link[c] < 0 else frames[link[c]]
        for r in range(3):
            out0[c, r] = t[r, 0] * p0[c, 0] + t[r, 1] * p0[c, 1] + t[r, 2] * p0[c, 2] + t[r, 3]
            out1[c, r] = t[r, 0] * p1[c, 0] + t[r, 1] * p1[c, 1] + t[r, 2] * p1[c, 2] + t[r, 3]


# Every obstacle query below is written ``seg_obstacles_lb(...) if simple else nearest_segment(...)`` with
# ``simple = simple_cell(obs)`` taken once per kernel call: the smallest clearance of the capsule a-b of
# radius rad (signed distance minus rad; 1e300 without obstacles; a lower bound for cylinders,
# armplan.geometry.shapes), stopping as soon as it drops below stop_below (an upper bound of the minimum
# then); the same value both ways, bit for bit. Not a helper function: geometry/bvh.py says why.


@nb.njit(cache=True)
def config_clearance_below(qu: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays,
                           frames: np.ndarray, w0: np.ndarray, w1: np.ndarray, margin: float) -> float:
    """Smallest clearance of one configuration, stopping at the first capsule below ``margin``.

    Exact when the result is ``>= margin``; otherwise some clearance ``< margin`` (an upper bound of
    the minimum). Distal capsules first: they meet obstacles most often.
    """
    fk_one(qu, chain, frames)
    _capsule_world(frames, chain.base, caps, w0, w1)
    simple = simple_cell(obs)
    best = 1e300
    for cc in range(w0.shape[0]):
        c = w0.shape[0] - 1 - cc
        r = caps.radius[c]
        best = min(best, seg_obstacles_lb(w0[c], w1[c], obs, r, margin) if simple else
                   nearest_segment(w0[c], w1[c], obs, r, margin, caps.bit[c]))
        if best < margin:
            return best
    if caps.pair_a.shape[0] > 0:
        best = min(best, _pairs_min(w0, w1, caps.pair_a, caps.pair_b, caps.radius, caps.pair_shift, margin))
    return best


@nb.njit(cache=True)
def _pairs_min(w0: np.ndarray, w1: np.ndarray, pa: np.ndarray, pb: np.ndarray, rad: np.ndarray, shift: float,
               stop_below: float) -> float:
    """Smallest self-pair entry (clearance + ``shift``), stopping below ``stop_below``. Plain arrays, not the
    :class:`CapsuleArrays` tuple: passing the tuple per pair cost more than the distance itself."""
    best = 1e300
    for p in range(pa.shape[0]):
        a, b = pa[p], pb[p]
        v = seg_seg_dist(w0[a], w1[a], w0[b], w1[b]) - rad[a] - rad[b] + shift
        if v < best:
            best = v
            if best < stop_below:
                break
    return best


@nb.njit(cache=True)
def _pairs_into(w0: np.ndarray, w1: np.ndarray, pa: np.ndarray, pb: np.ndarray, rad: np.ndarray, shift: float,
                out: np.ndarray, off: int) -> None:
    """``out[off + p]``: self-pair entry ``p`` (clearance + ``shift``), plain arrays as :func:`_pairs_min`."""
    for p in range(pa.shape[0]):
        a, b = pa[p], pb[p]
        out[off + p] = seg_seg_dist(w0[a], w1[a], w0[b], w1[b]) - rad[a] - rad[b] + shift


@nb.njit(cache=True)
def _pair_clearance(w0: np.ndarray, w1: np.ndarray, caps: CapsuleArrays, p: int) -> float:
    """Clearance of self-collision pair ``p`` (capsule-capsule distance minus both radii) plus ``pair_shift``."""
    a, b = caps.pair_a[p], caps.pair_b[p]
    return seg_seg_dist(w0[a], w1[a], w0[b], w1[b]) - caps.radius[a] - caps.radius[b] + caps.pair_shift


@nb.njit(cache=True)
def config_clearances(qu: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays,
                      frames: np.ndarray, w0: np.ndarray, w1: np.ndarray, out: np.ndarray) -> None:
    """``out (C,)``: clearance of every capsule of one configuration (URDF), bare capsules (``inf``-like 1e300
    minus the radius without obstacles)."""
    fk_one(qu, chain, frames)
    _capsule_world(frames, chain.base, caps, w0, w1)
    nc = w0.shape[0]
    simple = simple_cell(obs)
    for c in range(nc):
        r = caps.radius[c]
        out[c] = (seg_obstacles_lb(w0[c], w1[c], obs, r, -1e300) if simple else
                  nearest_segment(w0[c], w1[c], obs, r, -1e300, caps.bit[c]))
    _pairs_into(w0, w1, caps.pair_a, caps.pair_b, caps.radius, caps.pair_shift, out, nc)


@nb.njit(cache=True)
def batch_clearances(qu: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays) -> np.ndarray:
    """``(n, 6)`` URDF configurations -> ``(n, C)`` capsule clearances (without margin)."""
    n = qu.shape[0]
    nc = caps.link.shape[0]
    out = np.empty((n, nc + caps.pair_a.shape[0]))
    frames = np.empty((chain.origins.shape[0] + 1, 4, 4))
    w0 = np.empty((nc, 3))
    w1 = np.empty((nc, 3))
    for i in range(n):
        config_clearances(qu[i], chain, caps, obs, frames, w0, w1, out[i])
    return out


PRUNE_SLACK = 1e-9  #: m: a self pair is skipped by :func:`batch_min_clearances` only this far above the minimum


@nb.njit(cache=True)
def batch_min_clearances(qu: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays) -> np.ndarray:
    """``(n, dof)`` URDF configurations -> ``(n,)`` smallest clearance entry of each, equal bit for bit to
    ``batch_clearances(qu, ...).min(axis=1)`` (``inf`` without entries).

    Same forward kinematics and the same exact value of every capsule-obstacle entry; a self pair is measured
    only when the bounding spheres of its two capsules (segment midpoints, ``CapsuleArrays.bound``) do not
    already put it more than :data:`PRUNE_SLACK` above the smallest entry so far: the sphere bound is a lower
    bound of the pair's clearance, and the slack is far above the rounding of both, so a skipped pair is never
    the minimum. Why: the Panda's 690 pairs are about a third of an exact clearance (MotionBenchMaker,
    docs/mbm.md "Session 7"), and almost all of them are far apart."""
    n = qu.shape[0]
    nc = caps.link.shape[0]
    np_ = caps.pair_a.shape[0]
    out = np.empty(n)
    frames = np.empty((chain.origins.shape[0] + 1, 4, 4))
    w0 = np.empty((nc, 3))
    w1 = np.empty((nc, 3))
    simple = simple_cell(obs)
    for i in range(n):
        fk_one(qu[i], chain, frames)
        _capsule_world(frames, chain.base, caps, w0, w1)
        best = np.inf
        for c in range(nc):
            r = caps.radius[c]
            v = (seg_obstacles_lb(w0[c], w1[c], obs, r, -1e300) if simple else
                 nearest_segment(w0[c], w1[c], obs, r, -1e300, caps.bit[c]))
            if v < best:
                best = v
        shift = caps.pair_shift
        for p in range(np_):
            a, b = caps.pair_a[p], caps.pair_b[p]
            mx = 0.5 * (w0[a, 0] + w1[a, 0] - w0[b, 0] - w1[b, 0])
            my = 0.5 * (w0[a, 1] + w1[a, 1] - w0[b, 1] - w1[b, 1])
            mz = 0.5 * (w0[a, 2] + w1[a, 2] - w0[b, 2] - w1[b, 2])
            if math.sqrt(mx * mx + my * my + mz * mz) - caps.bound[a] - caps.bound[b] + shift > best + PRUNE_SLACK:
                continue
            v = seg_seg_dist(w0[a], w1[a], w0[b], w1[b]) - caps.radius[a] - caps.radius[b] + shift
            if v < best:
                best = v
        out[i] = best
    return out


# ----------------------------------------------------------------------------------------------
# displacement bound from the current geometry (see the module docstring, "Tighter bound")

AXIS_SLACK = 1e-12  #: m, added to measured axis distances (rounding of the cross products)


@nb.njit(cache=True)
def _axes_world(frames: np.ndarray, chain: ChainArrays, aw: np.ndarray) -> None:
    """``aw (6, 7)``: per joint the world axis direction (3), origin (3) and ``(1 + 1e-12) / |axis|``."""
    axes = chain.axes
    for j in range(axes.shape[0]):
        f = frames[j]
        ax = f[0, 0] * axes[j, 0] + f[0, 1] * axes[j, 1] + f[0, 2] * axes[j, 2]
        ay = f[1, 0] * axes[j, 0] + f[1, 1] * axes[j, 1] + f[1, 2] * axes[j, 2]
        az = f[2, 0] * axes[j, 0] + f[2, 1] * axes[j, 1] + f[2, 2] * axes[j, 2]
        aw[j, 0], aw[j, 1], aw[j, 2] = ax, ay, az
        aw[j, 3], aw[j, 4], aw[j, 5] = f[0, 3], f[1, 3], f[2, 3]
        # 0 marks a prismatic joint: the speed it gives any point is its own rate (unit axis)
        aw[j, 6] = 0.0 if chain.kinds[j] == 1 else (1.0 + 1e-12) / math.sqrt(ax * ax + ay * ay + az * az)


@nb.njit(cache=True)
def segment_axis_radii(t: np.ndarray, p0: np.ndarray, p1: np.ndarray, k: int, aw: np.ndarray, out: np.ndarray) -> None:
    """``out[j]``: distance of the segment ``p0``-``p1`` (body ``k``'s frame, placed by ``t``) from joint ``j``'s
    axis (``aw`` from :func:`_axes_world`), rounded up; 0 for ``j > k``, 1 for a prismatic ``j`` (its rate)."""
    x0 = t[0, 0] * p0[0] + t[0, 1] * p0[1] + t[0, 2] * p0[2] + t[0, 3]
    y0 = t[1, 0] * p0[0] + t[1, 1] * p0[1] + t[1, 2] * p0[2] + t[1, 3]
    z0 = t[2, 0] * p0[0] + t[2, 1] * p0[1] + t[2, 2] * p0[2] + t[2, 3]
    x1 = t[0, 0] * p1[0] + t[0, 1] * p1[1] + t[0, 2] * p1[2] + t[0, 3]
    y1 = t[1, 0] * p1[0] + t[1, 1] * p1[1] + t[1, 2] * p1[2] + t[1, 3]
    z1 = t[2, 0] * p1[0] + t[2, 1] * p1[1] + t[2, 2] * p1[2] + t[2, 3]
    for j in range(aw.shape[0]):
        if j > k:
            out[j] = 0.0
            continue
        if aw[j, 6] == 0.0:
            out[j] = 1.0
            continue
        ax, ay, az, ox, oy, oz = aw[j, 0], aw[j, 1], aw[j, 2], aw[j, 3], aw[j, 4], aw[j, 5]
        vx, vy, vz = x0 - ox, y0 - oy, z0 - oz
        cx, cy, cz = vy * az - vz * ay, vz * ax - vx * az, vx * ay - vy * ax
        d0 = cx * cx + cy * cy + cz * cz
        vx, vy, vz = x1 - ox, y1 - oy, z1 - oz
        cx, cy, cz = vy * az - vz * ay, vz * ax - vx * az, vx * ay - vy * ax
        d1 = cx * cx + cy * cy + cz * cz
        out[j] = math.sqrt(max(d0, d1)) * aw[j, 6] + AXIS_SLACK


@nb.njit(cache=True)
def _capsule_axis_radii(frames: np.ndarray, base: np.ndarray, caps: CapsuleArrays, c: int, aw: np.ndarray,
                        out: np.ndarray) -> None:
    """Column ``c`` of :func:`axis_radii` (``aw`` from :func:`_axes_world` of the same frames)."""
    k = caps.link[c]
    segment_axis_radii(base if k < 0 else frames[k], caps.p0[c], caps.p1[c], k, aw, out[:, c])


@nb.njit(cache=True)
def axis_radii(frames: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, out: np.ndarray, aw: np.ndarray) -> None:
    """``out (6, C)``: distance of capsule ``c``'s **segment** from joint ``j``'s axis in the configuration
    whose frames are ``frames`` (max over the two end points: the distance to a line is convex along a
    segment), rounded up; 0 where ``c`` does not move with ``j``. ``aw (6, 7)`` is a work buffer."""
    _axes_world(frames, chain, aw)
    for c in range(caps.link.shape[0]):
        _capsule_axis_radii(frames, chain.base, caps, c, aw, out)


@nb.njit(cache=True)
def motion_rates(adq: np.ndarray, reach: np.ndarray, link: np.ndarray, amov: np.ndarray) -> None:
    """``amov (6, C)``: rate bound ``A_jc = sum_{j < j' <= link[c]} |dq_j'| reach[j', c]`` at which the
    distance of capsule ``c`` from joint ``j``'s axis can change along the motion (per unit of ``s``)."""
    for c in range(link.shape[0]):
        acc = 0.0
        nj = reach.shape[0]
        for jj in range(nj):
            j = nj - 1 - jj
            amov[j, c] = acc
            if j <= link[c]:
                acc += adq[j] * reach[j, c]


@nb.njit(cache=True)
def capsule_speed(adq: np.ndarray, reach: np.ndarray, amov: np.ndarray, r0: np.ndarray, r1: np.ndarray,
                  ds: float, c: int, j0: int = 0) -> float:
    """Bound ``V_c`` of the speed ``|dx/ds|`` of every point of capsule ``c``'s segment on an interval of
    length ``ds`` whose end configurations have axis distances ``r0``, ``r1`` (module docstring):
    ``V_c = sum_j |dq_j| min(reach[j, c], (r0[j, c] + r1[j, c] + ds A_jc) / 2)``. Any ``r >= `` the true
    axis distance (e.g. ``reach``) is allowed in ``r0``/``r1``. Joints below ``j0`` are left out (the
    motion of a self-collision pair relative to its proximal body, :func:`entry_speed`)."""
    v = 0.0
    for j in range(j0, reach.shape[0]):
        if adq[j] > 0.0:
            g = reach[j, c]
            h = 0.5 * (r0[j, c] + r1[j, c] + ds * amov[j, c])
            v += adq[j] * (h if h < g else g)
    return v


@nb.njit(cache=True)
def interval_deficit(e0: float, e1: float, speed: float, ds: float, rel: float, slack: float) -> float:
    """The interval-free test shared by both bisections (:func:`motion_kernel`, :func:`path_cost_kernel`).

    ``e0``, ``e1``: a capsule's clearance beyond the margin at the interval's ends (exact or lower
    bounds); ``speed``: a bound of its points' speed (:func:`capsule_speed` or the global ``D_c``).
    The capsule is proven free on the whole interval when ``e0 + e1 >= speed ds (1 + rel) + slack``
    (module docstring); returns the deficit ``need - have`` (``<= 0``: proven free). ``rel``, ``slack``
    make the test stricter against rounding (0, 0 in the rigorous check; the population kernel uses
    1e-9 and 1e-12 m so that it never accepts an interval the rigorous check would refuse).
    """
    return speed * ds * (1.0 + rel) + slack - (e0 + e1)


@nb.njit(cache=True)
def entry_speed(adq: np.ndarray, reach: np.ndarray, amov: np.ndarray, r0: np.ndarray, r1: np.ndarray, ds: float,
                c: int, caps: CapsuleArrays) -> float:
    """Speed bound of clearance entry ``c``: a capsule (``c < C``, :func:`capsule_speed`) or self pair
    ``p = c - C``: the pair's distance is invariant under the motion of its proximal body ``k_a``, so only
    joints ``k_a + 1 .. k_b`` count, with capsule ``b``'s axis distances (:mod:`armplan.robot.selfcollision`)."""
    nc = caps.link.shape[0]
    if c < nc:
        return capsule_speed(adq, reach, amov, r0, r1, ds, c, 0)
    p = c - nc
    return capsule_speed(adq, reach, amov, r0, r1, ds, caps.pair_b[p], caps.link[caps.pair_a[p]] + 1)


@nb.njit(cache=True)
def entry_reach_speed(adq: np.ndarray, reach: np.ndarray, c: int, caps: CapsuleArrays) -> float:
    """The global bound ``D_c = sum_j |dq_j| reach[j, c]`` of entry ``c`` (capsule or self pair)."""
    nc = caps.link.shape[0]
    j0, cc = 0, c
    if c >= nc:
        j0, cc = caps.link[caps.pair_a[c - nc]] + 1, caps.pair_b[c - nc]
    v = 0.0
    for j in range(j0, reach.shape[0]):
        v += adq[j] * reach[j, cc]
    return v


@nb.njit(cache=True)
def interval_speeds(adq: np.ndarray, reach: np.ndarray, amov: np.ndarray, r0: np.ndarray, r1: np.ndarray,
                    ds: float, out: np.ndarray, caps: CapsuleArrays) -> None:
    """``out (C + P,)``: :func:`entry_speed` of every capsule and self pair."""
    for c in range(out.shape[0]):
        out[c] = entry_speed(adq, reach, amov, r0, r1, ds, c, caps)


MAX_BISECTION = 64  #: deepest bisection of one motion before it is called colliding without a verdict
#: most configuration samples of one motion check before it is called colliding without a verdict: a line
#: that grazes the margin needs ~sqrt(L / (c eps)) samples, so with the depth limit alone one check could run
#: for minutes past a planner's time limit (found by fuzzing: a 1e6 m tool); ~1 s of samples, never reached by
#: a normal motion (2-100 samples)
MAX_MOTION_SAMPLES = 1 << 17


@nb.njit(cache=True)
def bisection_stack(ne: int, nj: int, nk: int) -> tuple:
    """The stack of a motion bisection (depth <= :data:`MAX_BISECTION`): interval ends ``s0, s1``, their entry
    values ``c0, c1 (., ne)``, axis distances ``r0, r1 (., nj, nk)`` and depths."""
    n = MAX_BISECTION + 2
    return (np.empty(n), np.empty(n), np.empty((n, ne)), np.empty((n, ne)), np.empty((n, nj, nk)),
            np.empty((n, nj, nk)), np.empty(n, dtype=np.int64))


@nb.njit(cache=True)
def motion_kernel(qa: np.ndarray, qb: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays,
                  reach: np.ndarray, margin: float, tol: float, stop_at_collision: bool
                  ) -> tuple[bool, float, float, float, int]:
    """Continuous check of the URDF joint line ``qa -> qb`` (see the module docstring).

    Returns ``(free, min_clearance_sampled, clearance_lower_bound, s_first_collision, n_samples)``;
    clearances are without the margin. With ``stop_at_collision=False`` the bisection continues
    until the lower bound is within ``tol`` of the sampled minimum on every interval (clearance
    mode). An interval is accepted by :func:`interval_deficit` with the :func:`capsule_speed` bound
    (geometry of its end samples).
    """
    nc = caps.link.shape[0]
    ne = nc + caps.pair_a.shape[0]  # clearance entries: capsules, then self pairs
    nj = chain.origins.shape[0]
    adq = np.abs(qb - qa)
    amov = np.empty((nj, nc))
    motion_rates(adq, reach, caps.link, amov)
    vk = np.empty(ne)
    frames = np.empty((nj + 1, 4, 4))
    w0 = np.empty((nc, 3))
    w1 = np.empty((nc, 3))
    q = np.empty(nj)
    maxdepth = MAX_BISECTION
    st_s0, st_s1, st_c0, st_c1, st_r0, st_r1, st_d = bisection_stack(ne, nj, nc)
    ca = np.empty(ne)
    cb = np.empty(ne)
    cm = np.empty(ne)
    rm = np.empty((nj, nc))
    pts = np.empty((nj, 7))
    for j in range(nj):
        q[j] = qa[j]
    config_clearances(q, chain, caps, obs, frames, w0, w1, ca)
    axis_radii(frames, chain, caps, st_r0[0], pts)
    config_clearances(qb, chain, caps, obs, frames, w0, w1, cb)
    axis_radii(frames, chain, caps, st_r1[0], pts)
    nsamp = 2
    cmin = min(ca.min(), cb.min())
    lower = 1e300
    free = True
    s_hit = -1.0
    if ca.min() < margin:
        free = False
        s_hit = 0.0
    elif cb.min() < margin:
        free = False
        s_hit = 1.0
    if not free and stop_at_collision:
        return False, cmin, cmin, s_hit, nsamp
    st_s0[0] = 0.0
    st_s1[0] = 1.0
    st_c0[0] = ca
    st_c1[0] = cb
    st_d[0] = 0
    top = 1
    while top > 0:
        top -= 1
        s0, s1, depth = st_s0[top], st_s1[top], st_d[top]
        ds = s1 - s0
        interval_speeds(adq, reach, amov, st_r0[top], st_r1[top], ds, vk, caps)
        ok = True
        lb = 1e300
        maxmove = 0.0
        for c in range(ne):
            if interval_deficit(st_c0[top, c] - margin, st_c1[top, c] - margin, vk[c], ds, 0.0, 0.0) > 0.0:
                ok = False
            v = 0.5 * (st_c0[top, c] + st_c1[top, c] - vk[c] * ds)
            if v < lb:
                lb = v
            maxmove = max(maxmove, vk[c] * ds)
        if stop_at_collision:
            accept = ok
        else:
            # clearance mode: refine until the bound is tight; the verdict still needs ``ok``
            accept = (ok or not free) and lb >= cmin - tol
        if accept:
            lower = min(lower, lb)
            continue
        if maxmove < 1e-9 or depth >= maxdepth or nsamp >= MAX_MOTION_SAMPLES:
            # no verdict at this resolution (or within the sample budget): conservatively colliding
            if free:
                free = False
                s_hit = s0
            if stop_at_collision:
                return False, cmin, min(lower, lb), s_hit, nsamp
            lower = min(lower, lb)
            continue
        sm = 0.5 * (s0 + s1)
        for j in range(nj):
            q[j] = qa[j] + sm * (qb[j] - qa[j])
        config_clearances(q, chain, caps, obs, frames, w0, w1, cm)
        axis_radii(frames, chain, caps, rm, pts)
        nsamp += 1
        m = cm.min()
        if m < cmin:
            cmin = m
        if m < margin:
            if free:
                free = False
                s_hit = sm
            if stop_at_collision:
                return False, cmin, min(lower, m), s_hit, nsamp
        # right half [sm, s1] stays at ``top``, left half [s0, sm] goes above it (processed first)
        st_s0[top + 1] = s0
        st_s1[top + 1] = sm
        st_d[top + 1] = depth + 1
        st_c0[top + 1] = st_c0[top]
        st_c1[top + 1] = cm
        st_r0[top + 1] = st_r0[top]
        st_r1[top + 1] = rm
        st_s0[top] = sm
        st_c0[top] = cm
        st_r0[top] = rm
        st_d[top] = depth + 1
        top += 2
    lower = min(lower, cmin)
    return free, cmin, lower, s_hit, nsamp


# ----------------------------------------------------------------------------------------------
# public API


def reach_radii(model: RobotModel) -> np.ndarray:
    """``(dof, C)`` bound of the distance of any point of capsule ``c`` from joint ``j``'s axis (m).

    0 where capsule ``c`` does not move with joint ``j`` (it is proximal to it). See the module
    docstring for the bound. A prismatic joint ``j``: 1 (the speed per unit rate it gives every distal
    point); its travel (the larger of ``|lower|``, ``|upper|``, chain values) lengthens the chain.
    """
    caps = model.capsules
    ch = model.chain
    lens = np.linalg.norm(ch.origins[:, :3, 3], axis=1)  # |translation| of joint i's origin
    pris = ch.kinds == 1
    if pris.any():
        lo, hi = model.to_urdf(model.lower), model.to_urdf(model.upper)
        lens = lens + np.where(pris, np.maximum(np.abs(lo), np.abs(hi)), 0.0)
    out = np.zeros((model.dof, len(caps)))
    for c in range(len(caps)):
        k = int(caps.link[c])
        ext = max(np.linalg.norm(caps.p0[c]), np.linalg.norm(caps.p1[c])) + caps.radius[c]
        for j in range(k + 1):
            out[j, c] = 1.0 if pris[j] else lens[j + 1:k + 1].sum() + ext
    return out


def capsule_arrays(model: RobotModel, pairs: tuple[np.ndarray, np.ndarray] | None = None,
                   pair_shift: float = 0.0, skip: np.ndarray | None = None) -> CapsuleArrays:
    """The :class:`CapsuleArrays` of a model, with the self-collision capsule ``pairs`` (default none); ``skip``:
    the obstacles' allowed link masks (:func:`link_masks`), which give each capsule whose collision link appears
    in one its :attr:`CapsuleArrays.bit` (every other capsule: 0, nothing left out)."""
    c = model.capsules
    cen, crad = capsule_spheres(model)
    pa, pb = (np.zeros(0, np.int64), np.zeros(0, np.int64)) if pairs is None else pairs
    bit = np.zeros(len(c.radius), np.int64)
    if skip is not None and len(skip):
        bit = np.left_shift(np.int64(1), c.owner.astype(np.int64)) & np.bitwise_or.reduce(skip)
    return CapsuleArrays(np.ascontiguousarray(c.link), np.ascontiguousarray(c.p0), np.ascontiguousarray(c.p1),
                         np.ascontiguousarray(c.radius), cen, crad, np.ascontiguousarray(pa, dtype=np.int64),
                         np.ascontiguousarray(pb, dtype=np.int64), float(pair_shift), np.ascontiguousarray(bit))


def obstacle_arrays(obs: Obstacles, broad_phase: str = "auto", model: RobotModel | None = None) -> ObstacleArrays:
    """The :class:`ObstacleArrays` of a 3-D obstacle set with its broad phase (``broad_phase``:
    :data:`~armplan.geometry.bvh.BROAD_PHASE`) and, given the ``model``, the allowed link masks of
    ``obs.allowed_links`` (:func:`link_masks`; without such entries none: the unmasked kernels)."""
    if obs.dim != 3:
        raise InputError(f"obstacles: arm worlds are 3-D, got dim {obs.dim}")
    arr = with_bvh(obs.shape_arrays(), *query_boxes(obs), broad_phase)
    if model is not None and obs.allowed_links:
        skip = link_masks(obs, model)
        if skip.any():  # entries that name only links without collision geometry leave nothing to skip
            arr = arr._replace(skip=skip)
    return arr


#: most collision links a link-obstacle mask can name (bits of an int64)
MAX_MASK_LINKS = 63


def link_masks(obs: Obstacles, model: RobotModel) -> np.ndarray:
    """``(N,)`` int64: bit ``k`` of entry ``i`` set when collision link ``k`` of ``model`` is never checked
    against obstacle ``i`` (``obs.allowed_links``; a URDF link without collision geometry is accepted and
    masks nothing).

    Raises
    ------
    InputError
        for a name that is no link of the model, or a model of more than :data:`MAX_MASK_LINKS` collision links.
    """
    names = list(model.link_names)
    if len(names) > MAX_MASK_LINKS:
        raise InputError(f"allowed_collisions: link-obstacle entries need at most {MAX_MASK_LINKS} collision links, "
                         f"the robot has {len(names)}")
    index = {n: k for k, n in enumerate(names)}
    out = np.zeros(len(obs), np.int64)
    for i, links in enumerate(obs.allowed_links):
        for ln in links:
            if ln in index:
                out[i] |= np.int64(1) << np.int64(index[ln])
            elif ln not in model.link_poses:
                raise InputError(f"allowed_collisions: '{ln}' (allowed to touch obstacle {i}) is not a link of the "
                                 "robot")
    return out


class MotionCheck(NamedTuple):
    """Verdict of one continuous joint-motion check (clearances in metres, bare capsules, no margin)."""

    free: bool
    clearance: float        #: smallest sampled clearance
    lower_bound: float      #: rigorous lower bound of the clearance along the motion
    s_hit: float            #: motion parameter of the first collision found (-1 when free)


class ArmCollision:
    """Collision checker of one model in one world frame against one obstacle set.

    The one owner of the prepared arrays (:attr:`chain`, :attr:`capsules`, :attr:`obstacle_arrays`,
    :attr:`reach`): problems and IK families that need them take them from here.

    Self-collision (:mod:`armplan.robot.selfcollision`): with ``self_collision`` (default: the model's
    ``self_collision`` flag; off for the bundled FANUC JSON models, on for URDF-loaded ones) every
    checked capsule pair is one more clearance entry of the same checks, static and continuous: a pair
    is free when its capsule-capsule clearance is ``>= self_margin``. To serve both with one threshold,
    a pair's entry is its clearance ``+ (margin - self_margin)`` (:attr:`CapsuleArrays.pair_shift`); the
    clearances reported by :meth:`clearance` and :meth:`motion_check` are the smallest entries.

    Parameters
    ----------
    model : RobotModel
    obstacles : Obstacles in the planning frame, metres
    margin : safety margin (m) added to every capsule, default 0.02
    frame : planning frame (default: the model's)
    self_collision : check link pairs (default ``model.self_collision``)
    self_margin : m, required capsule-capsule clearance of a checked pair (default 0: the fitted capsules
        already cover the links)
    broad_phase : ``"auto"`` (default), ``"bvh"`` or ``"flat"`` (:mod:`armplan.geometry.bvh`): how the checks
        find the obstacles near a capsule; every result is the same bit for bit
    """

    def __init__(self, model: RobotModel, obstacles: Obstacles, margin: float = DEFAULT_MARGIN,
                 frame: str | None = None, self_collision: bool | None = None, self_margin: float = 0.0,
                 broad_phase: str = "auto") -> None:
        if not (np.isfinite(margin) and margin >= 0):
            raise InputError(f"margin: must be a finite number >= 0, got {margin!r}")
        if not (np.isfinite(self_margin) and self_margin >= 0):
            raise InputError(f"self_margin: must be a finite number >= 0, got {self_margin!r}")
        self.broad_phase = BROAD_PHASE.validate(broad_phase)
        from .selfcollision import self_pairs  # the pair rules live with the sampling tools

        self.model = model
        self.obstacles = obstacles
        self.margin = float(margin)
        self.self_margin = float(self_margin)
        self.frame = frame
        self.chain = chain_arrays(model, frame)
        use_self = model.self_collision if self_collision is None else bool(self_collision)
        pairs = self_pairs(dataclasses.replace(model, self_collision=True)) if use_self else None
        self.obstacle_arrays = obstacle_arrays(obstacles, self.broad_phase, model)
        self.capsules = capsule_arrays(model, pairs, self.margin - self.self_margin, self.obstacle_arrays.skip)
        self.n_capsules = len(model.capsules)
        self.n_pairs = 0 if pairs is None else len(pairs[0])
        self.reach = np.ascontiguousarray(reach_radii(model))
        from .fastcheck import group_arrays  # the fast verdict kernel builds on this module

        c = model.capsules
        #: collision links and their checked pairs, for the fast verdict (:mod:`armplan.robot.fastcheck`)
        self.groups = group_arrays(c.link, c.owner, c.p0, c.p1, c.radius, self.capsules.pair_a,
                                   self.capsules.pair_b, self.reach)

    @property
    def plain(self) -> tuple[tuple, tuple, tuple, tuple]:
        """``(chain, capsules, groups, obstacle_arrays)`` as plain tuples for the compiled trampolines
        (:func:`armplan.robot.fastcheck.plain`: why, measured, is in the comment above it)."""
        p = self.__dict__.get("_plain")
        if p is None:
            from .fastcheck import plain

            p = self.__dict__["_plain"] = plain(self.chain, self.capsules, self.groups, self.obstacle_arrays)
        return p

    def motion_free_urdf(self, ua: np.ndarray, ub: np.ndarray) -> tuple[bool, float, float]:
        """Verdict of the URDF joint line ``ua -> ub`` by the fast kernel (:mod:`armplan.robot.fastcheck`):
        ``(free, smallest sampled entry (a lower bound above margin + NEAR), s of the first collision or -1)``."""
        from .fastcheck import NEAR, NO_BOUNDS, as_q, fast_motion_kernel_t

        free, cmin, _, s_hit, _ = fast_motion_kernel_t(as_q(ua),
                                                       as_q(ub), *self.plain,
                                                       self.reach, self.margin, self.margin + NEAR, False, 1e-4,
                                                       *NO_BOUNDS)
        return bool(free), float(cmin), float(s_hit)

    def clearances_urdf(self, qu: np.ndarray) -> np.ndarray:
        """``(n, dof)`` URDF configurations -> ``(n, C + P)`` clearance entries (m, bare capsules): the
        capsule-obstacle clearances, then the self pairs' (shifted, see the class docstring)."""
        ch, ca, _, ob = self.plain
        return batch_clearances_t(np.require(qu, np.float64, ("C", "W")), ch, ca, ob)

    def min_clearances_urdf(self, qu: np.ndarray) -> np.ndarray:
        """``(n, dof)`` URDF configurations -> ``(n,)`` smallest clearance entry of each (m): equal bit for bit
        to ``clearances_urdf(qu).min(axis=1)``, skipping the self pairs that cannot be the minimum
        (:func:`batch_min_clearances`)."""
        ch, ca, _, ob = self.plain
        return batch_min_clearances_t(np.require(qu, np.float64, ("C", "W")), ch, ca, ob)

    def clearances(self, q: np.ndarray) -> np.ndarray:
        """``(n, dof)`` configurations -> ``(n, C)`` capsule-obstacle distances (m, tight capsules)."""
        qa, single = as_configs(q, dof=self.model.dof)
        out = self.clearances_urdf(self.model.to_urdf(qa))[:, :self.n_capsules]
        return out[0] if single else out

    def self_clearances(self, q: np.ndarray) -> np.ndarray:
        """``(n, dof)`` configurations -> ``(n, P)`` capsule-capsule clearances of the checked self pairs (m)."""
        qa, single = as_configs(q, dof=self.model.dof)
        out = self.clearances_urdf(self.model.to_urdf(qa))[:, self.n_capsules:] - self.capsules.pair_shift
        return out[0] if single else out

    def clearance(self, q: np.ndarray) -> np.ndarray:
        """Smallest clearance entry per configuration (m; negative = penetration): capsule-obstacle, and the
        self pairs shifted by ``margin - self_margin``."""
        qa, _ = as_configs(q, dof=self.model.dof)
        return self.clearances_urdf(self.model.to_urdf(qa)).min(axis=1, initial=np.inf)

    def free(self, q: np.ndarray) -> np.ndarray:
        """Configurations whose every capsule is at least ``margin`` from every obstacle (and every checked
        self pair at least ``self_margin`` apart)."""
        return self.clearance(q) >= self.margin

    def motion_check(self, qa: np.ndarray, qb: np.ndarray, clearance: bool = False, tol: float = 1e-4
                     ) -> MotionCheck:
        """Continuous check of the joint line ``qa -> qb`` (FANUC values), see the module docstring.

        With ``clearance=True`` the motion is refined until the lower bound is within ``tol`` of the
        sampled minimum (so the true minimum clearance lies between the two); otherwise the check stops
        at the first collision.
        """
        ua = self.model.to_urdf(np.asarray(qa, dtype=float))
        ub = self.model.to_urdf(np.asarray(qb, dtype=float))
        if not clearance:
            # verdict only: the fast kernel (same proof, coarser entries; a free motion's lower bound is the margin)
            free, cmin, s_hit = self.motion_free_urdf(ua, ub)
            return MotionCheck(free, cmin, self.margin if free else cmin, s_hit)
        from .fastcheck import NO_BOUNDS, as_q, fast_motion_kernel_t

        # clearance mode: the grouped kernel, exact near the smallest clearance; motion_kernel is its reference
        free, cmin, lb, s_hit, _ = fast_motion_kernel_t(as_q(ua),
                                                        as_q(ub), *self.plain,
                                                        self.reach, self.margin, self.margin, True, float(tol),
                                                        *NO_BOUNDS)
        return MotionCheck(bool(free), float(cmin), float(lb), float(s_hit))

    def motion(self, qa: np.ndarray, qb: np.ndarray, clearance: bool = False, tol: float = 1e-4
               ) -> tuple[bool, float, float]:
        """``(free, clearance_sampled, clearance_lower_bound)`` of :meth:`motion_check`."""
        r = self.motion_check(qa, qb, clearance, tol)
        return r.free, r.clearance, r.lower_bound

    def motions_free(self, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
        """Batched :meth:`motion` verdicts for ``(n, 6)`` start and end configurations."""
        qa, _ = as_configs(qa, "qa", self.model.dof)
        qb, _ = as_configs(qb, "qb", self.model.dof)
        ua, ub = self.model.to_urdf(qa), self.model.to_urdf(qb)
        out = np.empty(len(qa), dtype=bool)
        for i in range(len(qa)):
            out[i] = self.motion_free_urdf(ua[i], ub[i])[0]
        return out

    def path_costs_urdf(self, qu: np.ndarray, settings: PathCostSettings, known: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Graded conservative cost of joint paths ``qu (P, M, 6)`` (URDF) by :func:`path_cost_kernel`.

        Returns per path ``(penetration (m), unresolved deficit (m), bad samples/intervals, samples)``;
        ``bad == 0`` proves every motion free with ``settings.margin``; ``known[p]``: the caller knows
        path ``p`` invalid, grade it coarsely (``settings.pathdepth``).
        """
        qu = np.require(qu, np.float64, ("C", "W"))  # one numba type for the trampoline (read-only is another)
        npth = len(qu)
        pen = np.empty(npth)
        unres = np.empty(npth)
        nbad = np.empty(npth, dtype=np.int64)
        ns = np.empty(npth, dtype=np.int64)
        ch, ca, _, ob = self.plain
        path_cost_kernel_t(qu, ch, ca, ob, self.reach, tuple(settings), np.ascontiguousarray(known, dtype=np.bool_),
                           pen, unres, nbad, ns)
        return pen, unres, nbad, ns


def capsule_segments(model: RobotModel, q: np.ndarray, frame: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """World end points of every capsule, ``(n, C, 3)`` twice (for plots and cross-checks)."""
    from .kinematics import fk

    qa, single = as_configs(q, dof=model.dof)
    fr = fk(model, qa, frame)
    c = model.capsules
    base = model.frame(frame)
    t = np.where((c.link < 0)[None, :, None, None], base[None, None], fr[:, np.maximum(c.link, 0)])
    a = np.einsum("ncij,cj->nci", t[..., :3, :3], c.p0) + t[..., :3, 3]
    b = np.einsum("ncij,cj->nci", t[..., :3, :3], c.p1) + t[..., :3, 3]
    return (a[0], b[0]) if single else (a, b)


# ----------------------------------------------------------------------------------------------
# population kernel: bounding-sphere pre-check, conservative bisection per joint motion


def capsule_spheres(model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """Bounding sphere of every capsule in its link frame: centre ``(C, 3)`` (segment midpoint) and
    radius ``(C,)`` (half the segment length + capsule radius)."""
    c = model.capsules
    cen = 0.5 * (c.p0 + c.p1)
    return np.ascontiguousarray(cen), np.ascontiguousarray(0.5 * np.linalg.norm(c.p1 - c.p0, axis=1) + c.radius)


@nb.njit(cache=True)
def fk_fast(qu: np.ndarray, chain: ChainArrays, out: np.ndarray) -> None:
    """:func:`~armplan.robot.kinematics.fk_one` without temporaries (rows 0-2 of each frame only).

    Same chain, same rotation (:func:`~armplan.robot.kinematics.rodrigues`), same result to rounding; the
    bottom row of ``out`` is not written.
    """
    origins, axes, flange, base, kinds = chain
    nj = origins.shape[0]
    for j in range(nj + 1):
        prev = base if j == 0 else out[j - 1]
        o = origins[j] if j < nj else flange
        slide = 0.0
        if j < nj and kinds[j] == 0:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = rodrigues(axes[j], qu[j])
        else:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
            if j < nj:
                slide = qu[j]
        for r in range(3):
            a0 = prev[r, 0] * o[0, 0] + prev[r, 1] * o[1, 0] + prev[r, 2] * o[2, 0]
            a1 = prev[r, 0] * o[0, 1] + prev[r, 1] * o[1, 1] + prev[r, 2] * o[2, 1]
            a2 = prev[r, 0] * o[0, 2] + prev[r, 1] * o[1, 2] + prev[r, 2] * o[2, 2]
            a3 = prev[r, 0] * o[0, 3] + prev[r, 1] * o[1, 3] + prev[r, 2] * o[2, 3] + prev[r, 3]
            if slide != 0.0:  # prismatic: translate along the axis in the joint frame
                a3 += slide * (a0 * axes[j, 0] + a1 * axes[j, 1] + a2 * axes[j, 2])
            out[j, r, 0] = a0 * r00 + a1 * r10 + a2 * r20
            out[j, r, 1] = a0 * r01 + a1 * r11 + a2 * r21
            out[j, r, 2] = a0 * r02 + a1 * r12 + a2 * r22
            out[j, r, 3] = a3


@nb.njit(cache=True)
def capsule_clear_fast(qu: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays, near: float,
                       frames: np.ndarray, a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Per capsule a **lower bound** of its clearance (bare capsule, no margin), exact when ``< near``.

    The bounding sphere of the capsule is tested first (VAMP's order): its clearance bounds the
    capsule's from below; only capsules whose sphere comes closer than ``near`` are measured exactly.
    """
    base = chain.base
    link, p0, p1, cen, crad = caps.link, caps.p0, caps.p1, caps.centre, caps.bound
    fk_fast(qu, chain, frames)
    simple = simple_cell(obs)
    for c in range(link.shape[0]):
        t = base if link[c] < 0 else frames[link[c]]
        x = t[0, 0] * cen[c, 0] + t[0, 1] * cen[c, 1] + t[0, 2] * cen[c, 2] + t[0, 3]
        y = t[1, 0] * cen[c, 0] + t[1, 1] * cen[c, 1] + t[1, 2] * cen[c, 2] + t[1, 3]
        z = t[2, 0] * cen[c, 0] + t[2, 1] * cen[c, 1] + t[2, 2] * cen[c, 2] + t[2, 3]
        lb = point_solids_sd(x, y, z, obs) - crad[c] if simple else nearest_point(x, y, z, obs, crad[c], caps.bit[c])
        if lb >= near:
            out[c] = lb
            continue
        for r in range(3):
            a[r] = t[r, 0] * p0[c, 0] + t[r, 1] * p0[c, 1] + t[r, 2] * p0[c, 2] + t[r, 3]
            b[r] = t[r, 0] * p1[c, 0] + t[r, 1] * p1[c, 1] + t[r, 2] * p1[c, 2] + t[r, 3]
        out[c] = (seg_obstacles_lb(a, b, obs, 0.0, -1e300) if simple else
                  nearest_segment(a, b, obs, 0.0, -1e300, caps.bit[c])) - caps.radius[c]
    if caps.pair_a.shape[0] > 0:
        _pairs_exact(frames, base, caps, out)


@nb.njit(cache=True)
def _pairs_exact(frames: np.ndarray, base: np.ndarray, caps: CapsuleArrays, out: np.ndarray) -> None:
    """``out[C + p]``: exact clearance (plus ``pair_shift``) of every self pair from the link frames."""
    link, p0, p1 = caps.link, caps.p0, caps.p1
    nc = link.shape[0]
    e = np.empty((4, 3))
    for p in range(caps.pair_a.shape[0]):
        ia, ib = caps.pair_a[p], caps.pair_b[p]
        ta = base if link[ia] < 0 else frames[link[ia]]
        tb = frames[link[ib]]
        for r in range(3):
            e[0, r] = ta[r, 0] * p0[ia, 0] + ta[r, 1] * p0[ia, 1] + ta[r, 2] * p0[ia, 2] + ta[r, 3]
            e[1, r] = ta[r, 0] * p1[ia, 0] + ta[r, 1] * p1[ia, 1] + ta[r, 2] * p1[ia, 2] + ta[r, 3]
            e[2, r] = tb[r, 0] * p0[ib, 0] + tb[r, 1] * p0[ib, 1] + tb[r, 2] * p0[ib, 2] + tb[r, 3]
            e[3, r] = tb[r, 0] * p1[ib, 0] + tb[r, 1] * p1[ib, 1] + tb[r, 2] * p1[ib, 2] + tb[r, 3]
        out[nc + p] = seg_seg_dist(e[0], e[1], e[2], e[3]) - caps.radius[ia] - caps.radius[ib] + caps.pair_shift


@nb.njit(cache=True)
def _penetration(clear: np.ndarray, margin: float) -> float:
    """Summed depth of the capsules of one sample inside the margin (m): ``sum max(0, margin - clear_c)``."""
    d = 0.0
    for c in range(clear.shape[0]):
        if clear[c] < margin:
            d += margin - clear[c]
    return d


REL_SLACK = 1e-9  #: relative tightening of the population kernel's interval test (rounding)
ABS_SLACK = 1e-12  #: m, absolute tightening of the population kernel's interval test


@nb.njit(cache=True)
def path_cost_kernel(qu: np.ndarray, chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays,
                     reach: np.ndarray, cfg: PathCostSettings, known: np.ndarray, pen_out: np.ndarray,
                     unres_out: np.ndarray, nbad_out: np.ndarray, nsamp_out: np.ndarray) -> None:
    """Graded, conservative collision cost of the joint-space paths ``qu (P, M, 6)`` (URDF values).

    Every waypoint and the joint line between consecutive waypoints. Each motion is bisected
    like :func:`motion_kernel`: an interval is proven free when ``e0 + e1 >= V_c ds`` for every
    capsule (``e`` = clearance lower bound beyond the margin), tested first with the global
    ``D_c = sum_j |dq_j| reach[j, c]`` and, only for the capsules that fail it, with the tighter
    :func:`interval_speeds` bound. The axis distances of a sample are measured only for the capsules
    that fail the global test on one of its two child intervals; the others get ``reach`` (a valid
    upper bound), so the bound used here is never tighter than :func:`motion_kernel`'s. Down to
    ``maxdepth``; intervals with a sample inside the margin are refined only to ``coldepth`` (enough
    to grade them). Once a path is known to be invalid (a waypoint or sample inside the margin, an
    interval left unresolved at ``maxdepth``, or from the start when ``known[p]``: the caller knows it
    invalid, e.g. unreachable or out-of-bounds waypoints), its remaining intervals are refined only
    to ``min(maxdepth, pathdepth)`` and their unresolved ones are not graded: the verdict is already
    "colliding", only the grade gets coarser (mostly the penetration found so far). Per path: ``pen`` = summed penetration into the margin-grown capsules over all
    samples (m), ``unres`` = summed bound deficit of intervals left without a verdict (m), ``nbad`` =
    number of bad samples and intervals. ``nbad == 0`` implies every motion is free (the argument of
    :func:`motion_kernel`; the bisection there accepts every interval accepted here: same midpoints,
    exact clearances >= the lower bounds used here, a bound at most this one, and the test here is
    stricter by a relative 1e-9 and 1e-12 m against rounding).
    """
    npth, m = qu.shape[0], qu.shape[1]
    link = caps.link
    nc = link.shape[0]
    npair = caps.pair_a.shape[0]
    ne = nc + npair  # clearance entries: capsules, then self pairs
    nj = chain.origins.shape[0]
    margin, near, maxdepth, coldepth = cfg.margin, cfg.near, cfg.maxdepth, cfg.coldepth
    npool = maxdepth + 4  # live samples <= stack entries + 1 <= maxdepth + 3
    pdepth = min(maxdepth, cfg.pathdepth)
    # serial on purpose (threading policy: numba's pool slows several-fold when the other core is busy)
    for p in range(npth):
        frames = np.empty((nj + 1, 4, 4))
        a = np.empty(3)
        b = np.empty(3)
        aw = np.empty((nj, 7))
        e = np.empty((m, ne))
        rw = np.empty((m, nj, nc))
        adq = np.empty(nj)
        amov = np.empty((nj, nc))
        dk = np.empty(ne)
        need = np.empty(nc, dtype=np.bool_)
        q = np.empty(nj)
        pc = np.empty((npool, ne))
        pr = np.empty((npool, nj, nc))
        ps = np.empty(npool)
        ref = np.zeros(npool, dtype=np.int64)
        fl = np.empty(npool, dtype=np.int64)
        st_i0 = np.empty(maxdepth + 2, dtype=np.int64)
        st_i1 = np.empty(maxdepth + 2, dtype=np.int64)
        st_d = np.empty(maxdepth + 2, dtype=np.int64)
        pen = 0.0
        unres = 0.0
        nbad = 0
        ns = m
        for k in range(m):
            capsule_clear_fast(qu[p, k], chain, caps, obs, near, frames, a, b, e[k])
            axis_radii(frames, chain, caps, rw[k], aw)
            d = _penetration(e[k], margin)
            if d > 0.0:
                pen += d
                nbad += 1
        for k in range(m - 1):
            for j in range(nj):
                adq[j] = abs(qu[p, k + 1, j] - qu[p, k, j])
            motion_rates(adq, reach, link, amov)
            for c in range(ne):
                dk[c] = entry_reach_speed(adq, reach, c, caps)
            # sample pool: slots 0, 1 = the motion's end points; free list = the rest
            pc[0] = e[k]
            pc[1] = e[k + 1]
            pr[0] = rw[k]
            pr[1] = rw[k + 1]
            ps[0] = 0.0
            ps[1] = 1.0
            ref[0] = 1
            ref[1] = 1
            nfree = 0
            for i in range(npool - 1, 1, -1):
                fl[nfree] = i
                nfree += 1
            st_i0[0] = 0
            st_i1[0] = 1
            st_d[0] = 0
            top = 1
            while top > 0:
                top -= 1
                i0, i1, depth = st_i0[top], st_i1[top], st_d[top]
                ds = ps[i1] - ps[i0]
                ok = True
                col = False
                deficit = 0.0
                for c in range(ne):
                    e0 = pc[i0, c] - margin
                    e1 = pc[i1, c] - margin
                    if e0 < 0.0 or e1 < 0.0:
                        col = True
                    # the global bound first, the per-interval one only where that fails
                    if interval_deficit(e0, e1, dk[c], ds, REL_SLACK, ABS_SLACK) > 0.0:
                        short = interval_deficit(e0, e1, entry_speed(adq, reach, amov, pr[i0], pr[i1], ds, c, caps),
                                                 ds, REL_SLACK, ABS_SLACK)
                        if short > 0.0:
                            ok = False
                            deficit += short
                done = ok
                coarse = known[p] or nbad > 0
                if not ok and depth >= (coldepth if col else (pdepth if coarse else maxdepth)):
                    if not col and not coarse:
                        unres += deficit
                        nbad += 1
                    done = True
                if done:
                    for i in (i0, i1):
                        ref[i] -= 1
                        if ref[i] == 0:
                            fl[nfree] = i
                            nfree += 1
                    continue
                nfree -= 1
                im = fl[nfree]
                sm = 0.5 * (ps[i0] + ps[i1])
                ps[im] = sm
                ref[im] = 2
                for j in range(nj):
                    q[j] = qu[p, k, j] + sm * (qu[p, k + 1, j] - qu[p, k, j])
                capsule_clear_fast(q, chain, caps, obs, near, frames, a, b, pc[im])
                ns += 1
                d = _penetration(pc[im], margin)
                if d > 0.0:
                    pen += d
                    nbad += 1
                # axis distances only where a child interval fails the global test (of the capsule
                # itself or of a self pair whose distal capsule it is)
                have_aw = False
                half = 0.5 * ds
                for c in range(ne):
                    # (a heuristic for where to measure, not a verdict: the verdict is interval_deficit's)
                    thr = dk[c] * half * (1.0 + REL_SLACK) + ABS_SLACK + 2.0 * margin
                    fail = pc[i0, c] + pc[im, c] < thr or pc[im, c] + pc[i1, c] < thr
                    if c < nc:
                        need[c] = fail
                    elif fail:
                        need[caps.pair_b[c - nc]] = True
                for c in range(nc):
                    if need[c]:
                        if not have_aw:
                            _axes_world(frames, chain, aw)
                            have_aw = True
                        _capsule_axis_radii(frames, chain.base, caps, c, aw, pr[im])
                    else:
                        for j in range(nj):
                            pr[im, j, c] = reach[j, c]
                # right half [sm, s1] at ``top``, left half [s0, sm] above it (processed first)
                st_i0[top] = im
                st_i1[top] = i1
                st_d[top] = depth + 1
                st_i0[top + 1] = i0
                st_i1[top + 1] = im
                st_d[top + 1] = depth + 1
                top += 2
        pen_out[p] = pen
        unres_out[p] = unres
        nbad_out[p] = nbad
        nsamp_out[p] = ns


def dense_path_clearance(model: RobotModel, obstacles: Obstacles, q: np.ndarray, frame: str | None = None,
                         step: float = 0.004, box_points: int = 200) -> float:
    """Plain reference check for tests: smallest bare-capsule clearance (m) along a joint path ``(n, 6)``.

    Every joint line sampled so that no joint moves more than ``step`` rad between samples; FK, then
    numpy distances (spheres exact; boxes, oriented boxes, cylinders and capsules by ``box_points`` points
    along each capsule axis with exact point distances, which over-estimates by at most half their
    spacing). Independent of the numba kernels; slow.
    """
    q = np.asarray(q, dtype=float)
    qs = []
    for a, b in zip(q[:-1], q[1:]):
        n = max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1)
        qs.append(a + np.linspace(0, 1, n)[:, None] * (b - a))
    qs = np.concatenate(qs) if qs else q
    p0, p1 = capsule_segments(model, qs, frame)
    rad = model.capsules.radius
    best = np.inf
    d = p1 - p0
    dd = np.maximum(np.einsum("ncj,ncj->nc", d, d), 1e-300)
    for c, r in zip(obstacles.sphere_centers, obstacles.sphere_radii):
        t = np.clip(np.einsum("ncj,ncj->nc", c - p0, d) / dd, 0, 1)
        best = min(best, float((np.linalg.norm(p0 + t[..., None] * d - c, axis=2) - r - rad).min()))
    for c, h in zip(obstacles.box_centers, obstacles.box_half):
        for t in np.linspace(0, 1, box_points):
            qd = np.abs(p0 + t * d - c) - h
            sd = np.linalg.norm(np.maximum(qd, 0), axis=2) + np.minimum(qd.max(axis=2), 0)
            best = min(best, float((sd - rad).min()))
    # the other kinds: exact point distances (numpy, in each obstacle's frame) at box_points along each axis
    o = obstacles
    for t in np.linspace(0, 1, box_points) if o.has_shapes else ():
        x = p0 + t * d
        for c, r, h in zip(o.obox_centers, o.obox_rot, o.obox_half):
            qd = np.abs((x - c) @ r) - h
            sd = np.linalg.norm(np.maximum(qd, 0), axis=2) + np.minimum(qd.max(axis=2), 0)
            best = min(best, float((sd - rad).min()))
        for c, r, rc, hh in zip(o.cyl_centers, o.cyl_rot, o.cyl_radius, o.cyl_half):
            loc = (x - c) @ r
            dr, dz = np.hypot(loc[..., 0], loc[..., 1]) - rc, np.abs(loc[..., 2]) - hh
            sd = np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0)
            best = min(best, float((sd - rad).min()))
        for a, b, rc in zip(o.cap_p0, o.cap_p1, o.cap_radius):
            e = b - a
            u = np.clip(((x - a) @ e) / max(float(e @ e), 1e-300), 0, 1)
            sd = np.linalg.norm(x - a - u[..., None] * e, axis=2) - rc
            best = min(best, float((sd - rad).min()))
    return best


# ----------------------------------------------------------------------------------------------
# Python entries with plain tuples (see :func:`armplan.robot.fastcheck.plain` for why)


@nb.njit(cache=True)
def batch_clearances_t(qu: np.ndarray, chain_t: tuple, caps_t: tuple, obs_t: tuple) -> np.ndarray:
    """:func:`batch_clearances` with plain-tuple arrays."""
    return batch_clearances(qu, ChainArrays(*chain_t), CapsuleArrays(*caps_t), ObstacleArrays(*obs_t))


@nb.njit(cache=True)
def batch_min_clearances_t(qu: np.ndarray, chain_t: tuple, caps_t: tuple, obs_t: tuple) -> np.ndarray:
    """:func:`batch_min_clearances` with plain-tuple arrays."""
    return batch_min_clearances(qu, ChainArrays(*chain_t), CapsuleArrays(*caps_t), ObstacleArrays(*obs_t))


@nb.njit(cache=True)
def path_cost_kernel_t(qu: np.ndarray, chain_t: tuple, caps_t: tuple, obs_t: tuple, reach: np.ndarray,
                       cfg_t: tuple, known: np.ndarray, pen_out: np.ndarray, unres_out: np.ndarray,
                       nbad_out: np.ndarray, nsamp_out: np.ndarray) -> None:
    """:func:`path_cost_kernel` with plain-tuple arrays and settings."""
    path_cost_kernel(qu, ChainArrays(*chain_t), CapsuleArrays(*caps_t), ObstacleArrays(*obs_t), reach,
                     PathCostSettings(*cfg_t), known, pen_out, unres_out, nbad_out, nsamp_out)
