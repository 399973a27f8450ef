"""The fast continuous motion check: link-level bounding spheres before capsules, link pairs before capsule pairs.

Same argument as :func:`armplan.robot.collision.motion_kernel` (read its module docstring first), applied to
fewer, coarser clearance **entries**, each evaluated through a cheap conservative bound first:

* Groups: the capsules of one collision link (``Capsules.owner``; all on one body ``k_g``). Group ``g``'s
  obstacle entry is ``E_g(s) = min_{c in g}`` clearance of capsule ``c`` to the obstacles; a self-collision
  entry of the group pair ``(A, B)`` (``k_A < k_B``) is ``min`` over the checked capsule pairs of the two
  links of their capsule-capsule clearance, plus ``pair_shift`` (as in :class:`~armplan.robot.collision.CapsuleArrays`).
  A configuration is free exactly when every entry is ``>= margin`` (the same condition as the capsule
  entries, regrouped).
* Speed: a minimum of functions with rates ``<= V_c`` has rate ``<= max_c V_c``. Capsule ``c``'s bound
  ``V_c = sum_j |dq_j| min(reach[j, c], (r0[j, c] + r1[j, c] + ds A_jc) / 2)`` is at most the same formula
  with every per-capsule quantity replaced by its maximum over the group (``reach``, the measured axis
  distances ``r`` and the rates ``A``), which is what is used (:func:`_group_speed`). A pair entry sums
  joints ``k_A + 1 .. k_B`` only, with group ``B``'s quantities (its distance is invariant under body
  ``k_A``'s motion: :mod:`armplan.robot.selfcollision`).
* Values at a sample are **lower bounds** of the entries, exact below ``near`` (``>= margin``): a group's
  bounding sphere (centre ``o_g`` in its body frame, radius ``R_g`` covering every capsule of the group)
  gives ``E_g >= clearance(sphere)``; only when that is below ``near`` is each capsule's bounding sphere
  tried, and only a capsule whose sphere is below ``near`` is measured exactly. For a pair,
  ``|o_A - o_B| - R_A - R_B`` bounds every capsule pair of the two links from below; capsule spheres, then
  exact segment distances below ``near``. An interval test ``e0 + e1 >= V ds`` with lower bounds ``e`` is
  still a proof (the true entries are larger), and a sample is declared colliding only when an entry is
  ``< margin <= near``, where it is exact (a minimum of exact values below ``near`` and bounds above).

The sphere clearance to the obstacles is the exact signed distance of its centre minus its radius
(:func:`~armplan.geometry.bvh.nearest_point`, every obstacle kind), three to four times cheaper per query than
the obstacle kernel of a degenerate capsule (a segment ``o``-``o`` of radius ``R``, the first version) and never
smaller (that one is only a lower bound for cylinders), so every bound above stays a valid lower bound.

This kernel only gives verdicts (stop at the first collision); the clearance-refining mode stays with
:func:`~armplan.robot.collision.motion_kernel`. Tests: ``tests/robot/test_fastcheck.py`` (verdicts vs
the reference kernel and dense sampling on the Panda, a UR5-like arm, a 4-dof chain and the FANUC; lower
bounds vs exact clearances and python-fcl).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from ..geometry.bvh import nearest_point, nearest_segment, simple_cell
from ..geometry.primitives import seg_seg_dist
from ..geometry.shapes import ObstacleArrays, point_solids_sd, seg_obstacles_lb
from .collision import (AXIS_SLACK, MAX_BISECTION, MAX_MOTION_SAMPLES, CapsuleArrays, _axes_world, bisection_stack,
                        fk_fast, motion_rates, segment_axis_radii)
from .kinematics import ChainArrays

NEAR = 0.03  #: m beyond the margin: a bound above ``margin + NEAR`` is not refined to the exact value
CLEAR_BAND = 0.05  #: m above the smallest clearance sampled so far: clearance mode refines bounds below it


class GroupArrays(NamedTuple):
    """Collision links (groups of capsules) and their checked pairs, for :func:`fast_motion_kernel`."""

    body: np.ndarray      #: (G,) int64 body (link index, -1 = base) of each group
    centre: np.ndarray    #: (G, 3) bounding-sphere centre in the body frame (m)
    radius: np.ndarray    #: (G,) bounding-sphere radius covering every capsule of the group (m)
    cap_start: np.ndarray  #: (G + 1,) int64 offsets into ``caps``
    caps: np.ndarray      #: (C,) int64 capsule indices grouped
    reach: np.ndarray     #: (dof, G) max over the group's capsules of the axis-distance bound ``reach``
    pair_a: np.ndarray    #: (Q,) int64 proximal group of each checked group pair
    pair_b: np.ndarray    #: (Q,) int64 distal group
    pp_start: np.ndarray  #: (Q + 1,) int64 offsets into ``pp``
    pp: np.ndarray        #: (P,) int64 capsule-pair indices (into ``CapsuleArrays.pair_a/pair_b``) grouped
    extent: np.ndarray    #: (G,) largest distance of a capsule end point of the group from ``centre`` (m, no radii)


def group_arrays(link: np.ndarray, owner: np.ndarray, p0: np.ndarray, p1: np.ndarray, radius: np.ndarray,
                 pair_a: np.ndarray, pair_b: np.ndarray, reach: np.ndarray) -> GroupArrays:
    """Build the :class:`GroupArrays` of capsules (body ``link``, collision link ``owner``, end points in body
    frames, radii) and their checked capsule pairs (``pair_a`` proximal, ``pair_b`` distal).

    A group's sphere: centre = midpoint of the bounding box of its capsules' end points, radius = the largest
    end-point distance plus that capsule's radius (a capsule lies in the sphere around ``o`` of radius
    ``max(|p0 - o|, |p1 - o|) + r``: the distance to ``o`` is convex along the segment).
    """
    owners = np.unique(owner)
    gid = {int(o): i for i, o in enumerate(owners)}
    g_of = np.array([gid[int(o)] for o in owner], dtype=np.int64)
    ng = len(owners)
    body = np.empty(ng, np.int64)
    centre = np.empty((ng, 3))
    rad = np.empty(ng)
    order = np.argsort(g_of, kind="stable")
    start = np.searchsorted(g_of[order], np.arange(ng + 1)).astype(np.int64)
    greach = np.zeros((reach.shape[0], ng))
    ext = np.zeros(ng)
    for g in range(ng):
        cs = order[start[g]:start[g + 1]]
        bodies = np.unique(link[cs])
        if len(bodies) != 1:
            raise ValueError(f"collision link {int(owners[g])} spans bodies {bodies.tolist()}")
        body[g] = bodies[0]
        pts = np.concatenate([p0[cs], p1[cs]])
        o = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        centre[g] = o
        dist = np.maximum(np.linalg.norm(p0[cs] - o, axis=1), np.linalg.norm(p1[cs] - o, axis=1))
        rad[g] = float(np.max(dist + radius[cs])) * (1.0 + 1e-12) + 1e-12
        ext[g] = float(np.max(dist)) * (1.0 + 1e-12) + 1e-12
        greach[:, g] = reach[:, cs].max(axis=1)
    ga, gb = g_of[pair_a], g_of[pair_b]
    key = ga * ng + gb
    uk, inv = np.unique(key, return_inverse=True)
    porder = np.argsort(inv, kind="stable")
    pstart = np.searchsorted(inv[porder], np.arange(len(uk) + 1)).astype(np.int64)
    return GroupArrays(body, np.ascontiguousarray(centre), rad, start, np.ascontiguousarray(order.astype(np.int64)),
                       np.ascontiguousarray(greach), (uk // ng).astype(np.int64), (uk % ng).astype(np.int64),
                       pstart, np.ascontiguousarray(porder.astype(np.int64)), ext)


FLAT_FAST = 64  #: obstacles up to which this kernel ignores the hierarchy (flat loops, same values: see flat_cell)


@nb.njit(cache=True, inline="always")
def flat_cell(obs) -> bool:
    """The inlined flat loops apply: :func:`~armplan.geometry.bvh.simple_cell`, or no mesh triangles, no allowed
    link-obstacle masks (``obs.skip``: the flat loops do not read them) and at most :data:`FLAT_FAST` obstacles. The hierarchy's values are the flat loops' bit for bit (geometry/bvh.py), but
    each of its queries is a plain call that copies the 27-array tuple; this kernel makes up to ~100 queries
    per sample, so below a few dozen obstacles the tree costs 5-8x the flat loops (MotionBenchMaker's 12-21
    obstacle shelves: 50-84 us per sample against 9-17 us, measured in docs/mbm.md)."""
    n = (obs.sphere_radii.shape[0] + obs.box_half.shape[0] + obs.obox_half.shape[0] + obs.cyl_radius.shape[0]
         + obs.cap_radius.shape[0])
    return simple_cell(obs) | ((obs.tri_a.shape[0] == 0) & (obs.skip.shape[0] == 0) & (n <= FLAT_FAST))


@nb.njit(cache=True)
def _to_world(t: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    for r in range(3):
        out[r] = t[r, 0] * p[0] + t[r, 1] * p[1] + t[r, 2] * p[2] + t[r, 3]


@nb.njit(cache=True)
def _sample(qu: np.ndarray, chain: ChainArrays, caps, grp: GroupArrays, obs, near: float, frames: np.ndarray,
            gw: np.ndarray, cw0: np.ndarray, cw1: np.ndarray, done: np.ndarray, out: np.ndarray,
            rg: np.ndarray, aw: np.ndarray, coarse_axes: bool = False, act: np.ndarray | None = None) -> None:
    """Entry lower bounds ``out (G + Q,)`` (exact below ``near``) and group axis distances ``rg (dof, G)`` of
    one configuration (module docstring). ``coarse_axes``: ``rg`` from the group's centre instead of every
    capsule (:func:`group_axis_radii`). ``act (G + Q,)`` bool: only the entries marked are measured, the others
    get ``1e300`` (the bisection's entries already proven on the whole interval being split)."""
    base = chain.base
    fk_fast(qu, chain, frames)
    ng = grp.body.shape[0]
    c0 = np.empty(3)
    for g in range(ng):
        k = grp.body[g]
        t = base if k < 0 else frames[k]
        _to_world(t, grp.centre[g], gw[g])
    for c in range(done.shape[0]):
        done[c] = False
    simple = flat_cell(obs)  # the query is chosen at each site (robot/collision.py, geometry/bvh.py say why)
    # obstacle entries: group sphere, capsule spheres, exact capsules
    for g in range(ng):
        if act is not None and not act[g]:
            out[g] = 1e300
            continue
        rg_ = grp.radius[g]
        lb = point_solids_sd(gw[g, 0], gw[g, 1], gw[g, 2], obs) - rg_ if simple else nearest_point(
            gw[g, 0], gw[g, 1], gw[g, 2], obs, rg_, caps.bit[grp.caps[grp.cap_start[g]]])  # one link per group
        if lb < near:
            k = grp.body[g]
            t = base if k < 0 else frames[k]
            lb = 1e300
            for i in range(grp.cap_start[g], grp.cap_start[g + 1]):
                c = grp.caps[i]
                _to_world(t, caps.centre[c], c0)
                rb = caps.bound[c]
                v = point_solids_sd(c0[0], c0[1], c0[2], obs) - rb if simple else nearest_point(
                    c0[0], c0[1], c0[2], obs, rb, caps.bit[c])
                if v < near and caps.bound[c] > caps.radius[c]:  # (a sphere's bounding sphere is itself)
                    _to_world(t, caps.p0[c], cw0[c])
                    _to_world(t, caps.p1[c], cw1[c])
                    done[c] = True
                    rc_ = caps.radius[c]
                    v = (seg_obstacles_lb(cw0[c], cw1[c], obs, rc_, -1e300) if simple else
                         nearest_segment(cw0[c], cw1[c], obs, rc_, -1e300, caps.bit[c]))
                if v < lb:
                    lb = v
        out[g] = lb
    # self pairs: group spheres, capsule spheres, exact segment distances
    shift = caps.pair_shift
    for q in range(grp.pair_a.shape[0]):
        if act is not None and not act[ng + q]:
            out[ng + q] = 1e300
            continue
        ga, gb = grp.pair_a[q], grp.pair_b[q]
        dx = gw[ga, 0] - gw[gb, 0]
        dy = gw[ga, 1] - gw[gb, 1]
        dz = gw[ga, 2] - gw[gb, 2]
        lb = math.sqrt(dx * dx + dy * dy + dz * dz) - grp.radius[ga] - grp.radius[gb] + shift
        if lb < near:
            ka, kb = grp.body[ga], grp.body[gb]
            ta = base if ka < 0 else frames[ka]
            tb = frames[kb]
            lb = 1e300
            for i in range(grp.pp_start[q], grp.pp_start[q + 1]):
                p = grp.pp[i]
                a, b = caps.pair_a[p], caps.pair_b[p]
                if not done[a]:
                    _to_world(ta, caps.p0[a], cw0[a])
                    _to_world(ta, caps.p1[a], cw1[a])
                    done[a] = True
                if not done[b]:
                    _to_world(tb, caps.p0[b], cw0[b])
                    _to_world(tb, caps.p1[b], cw1[b])
                    done[b] = True
                # capsule bounding spheres first: the midpoints of the world segments
                mx = 0.5 * (cw0[a, 0] + cw1[a, 0] - cw0[b, 0] - cw1[b, 0])
                my = 0.5 * (cw0[a, 1] + cw1[a, 1] - cw0[b, 1] - cw1[b, 1])
                mz = 0.5 * (cw0[a, 2] + cw1[a, 2] - cw0[b, 2] - cw1[b, 2])
                v = math.sqrt(mx * mx + my * my + mz * mz) - caps.bound[a] - caps.bound[b] + shift
                if v < near and caps.bound[a] + caps.bound[b] > caps.radius[a] + caps.radius[b]:
                    v = seg_seg_dist(cw0[a], cw1[a], cw0[b], cw1[b]) - caps.radius[a] - caps.radius[b] + shift
                if v < lb:
                    lb = v
        out[ng + q] = lb
    # axis distances of every capsule's segment, maximised over each group
    _axes_world(frames, chain, aw)
    nj = rg.shape[0]
    if coarse_axes:
        group_axis_radii(grp, gw, aw, rg)
        return
    rc = np.empty(nj)
    for g in range(ng):
        k = grp.body[g]
        t = base if k < 0 else frames[k]
        for j in range(nj):
            rg[j, g] = 0.0
        for i in range(grp.cap_start[g], grp.cap_start[g + 1]):
            c = grp.caps[i]
            segment_axis_radii(t, caps.p0[c], caps.p1[c], k, aw, rc)
            for j in range(nj):
                if rc[j] > rg[j, g]:
                    rg[j, g] = rc[j]


@nb.njit(cache=True)
def group_axis_radii(grp: GroupArrays, gw: np.ndarray, aw: np.ndarray, rg: np.ndarray) -> None:
    """``rg (dof, G)``: per group and joint, ``|o_g - axis_j| + extent_g`` (rounded up), an upper bound of the
    axis distance of every point of the group's capsule segments (the distance to a line is 1-Lipschitz, and
    every segment point lies within ``extent_g`` of the centre ``o_g``: ``gw``, world frame); 0 where the group
    does not move with joint ``j``, 1 for a prismatic ``j`` (as :func:`~armplan.robot.collision.segment_axis_radii`).

    One cross product per group and joint instead of two per capsule: on the spherized Panda (59 spheres in 11
    links) the axis part of a sample drops about tenfold. The bound is looser by at most twice the extent
    (about a link's half length), and the tight speed bound only uses it where the global one fails, so a
    proof costs somewhat more samples (measured in docs/mbm.md, session 6)."""
    nj = rg.shape[0]
    for g in range(grp.body.shape[0]):
        k = grp.body[g]
        e = grp.extent[g]
        x, y, z = gw[g, 0], gw[g, 1], gw[g, 2]
        for j in range(nj):
            if j > k:
                rg[j, g] = 0.0
            elif aw[j, 6] == 0.0:
                rg[j, g] = 1.0
            else:
                ax, ay, az = aw[j, 0], aw[j, 1], aw[j, 2]
                vx, vy, vz = x - aw[j, 3], y - aw[j, 4], z - aw[j, 5]
                cx, cy, cz = vy * az - vz * ay, vz * ax - vx * az, vx * ay - vy * ax
                rg[j, g] = math.sqrt(cx * cx + cy * cy + cz * cz) * aw[j, 6] + e + AXIS_SLACK


@nb.njit(cache=True)
def _inside(t: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """Is the origin of frame ``t`` inside the box ``lo..hi``?"""
    for r in range(3):
        if not (lo[r] <= t[r, 3] <= hi[r]):
            return False
    return True


@nb.njit(cache=True)
def _group_speed(adq: np.ndarray, greach: np.ndarray, amov: np.ndarray, r0: np.ndarray, r1: np.ndarray, ds: float,
                 g: int, j0: int) -> float:
    """Group ``g``'s speed bound on an interval from joint ``j0`` on (module docstring)."""
    v = 0.0
    for j in range(j0, greach.shape[0]):
        if adq[j] > 0.0:
            h = 0.5 * (r0[j, g] + r1[j, g] + ds * amov[j, g])
            gg = greach[j, g]
            v += adq[j] * (h if h < gg else gg)
    return v


@nb.njit(cache=True)
def fast_workspace(nj: int, nc: int, ng: int, ne: int) -> tuple:
    """The work arrays of one :func:`fast_motion_kernel` call (joints, capsules, groups, entries), for a caller
    that makes many calls on one robot (:mod:`armplan.planners._rrtc_kernel`: one allocation per plan instead of
    some twenty per motion check)."""
    n = MAX_BISECTION + 2
    st_s0, st_s1, st_c0, st_c1, st_r0, st_r1, st_d = bisection_stack(ne, nj, ng)
    return (np.empty(nj), np.empty((nj, nc)), np.empty((nj, ng)), np.empty(ne), np.empty(ne, np.int64),
            np.empty(ne, np.int64), np.empty((nj + 1, 4, 4)), np.empty((ng, 3)), np.empty((nc, 3)), np.empty((nc, 3)),
            np.empty(nc, np.bool_), np.empty((nj, 7)), np.empty(nj), st_s0, st_s1, st_c0, st_c1, st_r0, st_r1, st_d,
            np.ones(ne, np.bool_), np.empty((n, ne), np.int64), np.empty(n, np.int64))


@nb.njit(cache=True)
def fast_motion_kernel(qa: np.ndarray, qb: np.ndarray, chain: ChainArrays, caps, grp: GroupArrays, obs,
                       reach: np.ndarray, margin: float, near: float, clearance: bool = False, tol: float = 1e-4,
                       fl_lo: np.ndarray | None = None, fl_hi: np.ndarray | None = None,
                       b_first: bool = False, floor_ratio: float = 0.0, floor_cap: float = 0.0,
                       coarse_axes: bool = False, prune: bool = False, ws: tuple | None = None
                       ) -> tuple[bool, float, float, float, int]:
    """Continuous check of the URDF joint line ``qa -> qb`` (module docstring; the bisection of
    :func:`~armplan.robot.collision.motion_kernel` on the grouped entries).

    Returns ``(free, smallest sampled entry, clearance lower bound, s of the first collision (-1 when free),
    samples)``. Verdict mode (``clearance=False``) stops at the first collision; entries at or above ``near``
    (``>= margin``) are lower bounds there, and a free motion's lower bound is reported as ``margin``. Clearance
    mode refines every interval until its lower bound is within ``tol`` of the sampled minimum (the true
    minimum lies between the two); there the end points are measured exactly and every later sample exactly
    below ``cmin + CLEAR_BAND`` (``cmin``: the smallest clearance sampled so far), so the sampled minimum is
    always an exact value while entries far above it stay cheap bounds (valid in every interval test).
    With ``fl_lo``/``fl_hi`` (verdict mode, planning frame, m) the motion is also refused when the flange of
    ``qa`` or ``qb`` lies outside that box (the joint problem's node rule), reported at ``s`` = 0 or 1.
    ``b_first`` (verdict mode): sample ``qb`` before ``qa``. A planner extending from a node known to be free
    gives it, so that a colliding new node costs one sample instead of two (``s`` = 1 is then reported even if
    ``qa`` collides too); the verdict is the same.
    ``floor_ratio`` > 0 (verdict mode): the line is also refused (reported as not free at the sample, though it
    may not collide) as soon as an interior sample comes closer than ``margin + floor_ratio * min(c_a, c_b,
    floor_cap)``, where ``c_a``, ``c_b`` are the ends' smallest entries above the margin: a shortcut that
    would graze an obstacle more closely than its own ends is dropped early instead of being proven at great
    cost (the number of samples of a proof grows as the clearance along the line shrinks). "Free" is still a
    proof of the margin.
    ``coarse_axes``: the tight speed bound takes each group's axis distances from its centre
    (:func:`group_axis_radii`: cheaper per sample, looser, still rigorous).
    ``prune`` (verdict mode): an entry whose interval test passes on an interval is proven free on all of it,
    so the halves of that interval neither test nor measure it again (each interval carries the list of its
    entries not yet proven; the midpoint sample measures only those). The intervals split are a subset of
    those split without it, so a line never costs more samples; a sample is called colliding only where an
    entry still measured is below the margin, exactly as before; "free" still means every entry passed its
    interval test on every piece of the line. The verdicts can differ only where the plain bisection gives up
    without one (depth or resolution) inside an interval this one has already proven. The shortcut floor
    looks at the measured entries only.
    ``ws``: the work arrays (:func:`fast_workspace` of this robot's sizes), reused across calls; every value the
    check reads is written first in the same call, so the result does not depend on earlier calls.
    """
    ng = grp.body.shape[0]
    nq = grp.pair_a.shape[0]
    ne = ng + nq
    nj = chain.origins.shape[0]
    nc = caps.link.shape[0]
    if ws is None:
        w = fast_workspace(nj, nc, ng, ne)
    else:
        w = ws
    (adq, camov, amov, dk, j0s, gs, frames, gw, cw0, cw1, done, aw, q, st_s0, st_s1, st_c0, st_c1, st_r0, st_r1,
     st_d, act, st_act, st_na) = w
    for j in range(nj):
        adq[j] = abs(qb[j] - qa[j])
    motion_rates(adq, reach, caps.link, camov)
    amov[:] = 0.0
    for g in range(ng):
        for i in range(grp.cap_start[g], grp.cap_start[g + 1]):
            c = grp.caps[i]
            for j in range(nj):
                if camov[j, c] > amov[j, g]:
                    amov[j, g] = camov[j, c]
    # the global bound D per entry (the tight bound is only tried where it fails)
    for e in range(ne):
        if e < ng:
            g, j0 = e, 0
        else:
            g, j0 = grp.pair_b[e - ng], grp.body[grp.pair_a[e - ng]] + 1
        gs[e] = g
        j0s[e] = j0
        v = 0.0
        for j in range(j0, nj):
            v += adq[j] * grp.reach[j, g]
        dk[e] = v
    maxdepth = MAX_BISECTION
    act[:] = True  # the entries a sample measures (all but inside a pruned bisection)
    if b_first and not clearance:
        _sample(qb, chain, caps, grp, obs, near, frames, gw, cw0, cw1, done, st_c1[0], st_r1[0], aw, coarse_axes,
                act)
        m = st_c1[0].min() if ne > 0 else 1e300
        if (fl_lo is not None and fl_hi is not None and not _inside(frames[nj], fl_lo, fl_hi)) or m < margin:
            return False, m, m, 1.0, 1
    _sample(qa, chain, caps, grp, obs, 1e300 if clearance else near, frames, gw, cw0, cw1, done, st_c0[0],
            st_r0[0], aw, coarse_axes, act)
    nsamp = 1
    if fl_lo is not None and fl_hi is not None and not _inside(frames[nj], fl_lo, fl_hi):
        return False, 1e300, 1e300, 0.0, nsamp
    cmin = st_c0[0].min() if ne > 0 else 1e300
    free = True
    s_hit = -1.0
    if cmin < margin:
        free, s_hit = False, 0.0
        if not clearance:
            return False, cmin, cmin, 0.0, nsamp
    if not (b_first and not clearance):
        _sample(qb, chain, caps, grp, obs, 1e300 if clearance else near, frames, gw, cw0, cw1, done, st_c1[0],
                st_r1[0], aw, coarse_axes, act)
        if fl_lo is not None and fl_hi is not None and not _inside(frames[nj], fl_lo, fl_hi):
            return False, cmin, cmin, 1.0, nsamp + 1
    nsamp += 1
    m = st_c1[0].min() if ne > 0 else 1e300
    cmin = min(cmin, m)
    if m < margin and free:
        free, s_hit = False, 1.0
        if not clearance:
            return False, cmin, cmin, 1.0, nsamp
    lower = 1e300
    floor = -1e300
    if floor_ratio > 0.0 and not clearance and ne > 0:
        ce = min(st_c0[0].min(), st_c1[0].min(), margin + floor_cap) - margin
        floor = margin + floor_ratio * (ce if ce > 0.0 else 0.0)
    prune = prune and not clearance  # clearance mode refines every entry
    # per stack level the entries still to prove on its interval (all of them without ``prune``)
    for e in range(ne):
        st_act[0, e] = e
    st_na[0] = ne
    st_s0[0], st_s1[0], st_d[0] = 0.0, 1.0, 0  # the whole motion, depth 0
    top = 1
    while top > 0:
        top -= 1
        s0, s1, depth = st_s0[top], st_s1[top], st_d[top]
        ds = s1 - s0
        ok = True
        maxmove = 0.0
        lb = 1e300
        na = 0  # entries kept for the halves (compacted in place)
        for ii in range(st_na[top]):
            e = st_act[top, ii]
            have = st_c0[top, e] + st_c1[top, e] - 2.0 * margin
            if not clearance and dk[e] * ds <= have:
                if not prune:
                    st_act[top, na] = e
                    na += 1
                continue
            v = _group_speed(adq, grp.reach, amov, st_r0[top], st_r1[top], ds, gs[e], j0s[e]) * ds
            if v > have:
                ok = False
                maxmove = max(maxmove, v)
            if v > have or not prune:
                st_act[top, na] = e
                na += 1
            if clearance:
                lb = min(lb, 0.5 * (st_c0[top, e] + st_c1[top, e] - v))
                maxmove = max(maxmove, v)
        if clearance:
            # refine until the bound is tight; the verdict still needs ``ok``
            if (ok or not free) and lb >= cmin - tol:
                lower = min(lower, lb)
                continue
        elif ok:
            continue
        if maxmove < 1e-9 or depth >= maxdepth or nsamp >= MAX_MOTION_SAMPLES:
            # no verdict at this resolution (or within the sample budget): conservatively colliding
            if free:
                free, s_hit = False, s0
            if not clearance:
                return False, cmin, cmin, s0, nsamp
            lower = min(lower, lb)
            continue
        sm = 0.5 * (s0 + s1)
        for j in range(nj):
            q[j] = qa[j] + sm * (qb[j] - qa[j])
        # right half [sm, s1] stays at ``top`` (its start becomes the midpoint), left half [s0, sm] above it
        st_s0[top + 1] = s0
        st_s1[top + 1] = sm
        st_d[top + 1] = depth + 1
        st_c0[top + 1] = st_c0[top]
        st_r0[top + 1] = st_r0[top]
        st_na[top] = na
        st_na[top + 1] = na
        st_act[top + 1, :na] = st_act[top, :na]
        if prune:
            act[:] = False
            for ii in range(na):
                act[st_act[top, ii]] = True
        nr = max(near, cmin + CLEAR_BAND) if clearance else near
        _sample(q, chain, caps, grp, obs, nr, frames, gw, cw0, cw1, done, st_c1[top + 1], st_r1[top + 1], aw,
                coarse_axes, act)
        nsamp += 1
        m = st_c1[top + 1].min() if ne > 0 else 1e300
        cmin = min(cmin, m)
        if m < margin and free:
            free, s_hit = False, sm
            if not clearance:
                return False, cmin, cmin, sm, nsamp
        if m < floor:
            return False, cmin, cmin, sm, nsamp
        st_s0[top] = sm
        st_c0[top] = st_c1[top + 1]
        st_r0[top] = st_r1[top + 1]
        st_d[top] = depth + 1
        top += 2
    if not clearance:
        return True, cmin, margin, -1.0, nsamp
    return free, cmin, min(lower, cmin), s_hit, nsamp


# ----------------------------------------------------------------------------------------------
# Python entry. Why: measured (cProfile, 2026-12-16) on the NamedTuple calls from Python, numba's dispatcher
# went through ``_compile_for_args`` on every call -- a Python ``typeof`` of every field (~50 arrays), then the
# overload lookup: 0.6-1 ms for a trivial motion, 25-40x the check itself. Plain tuples of arrays are
# fingerprinted in C, so Python callers hand the arrays over as plain tuples (:func:`plain`) and the trampoline
# rebuilds the NamedTuples inside compiled code, where that is free (about 15-25 us a call, same values).


def plain(*nts: tuple) -> tuple:
    """The NamedTuple arguments ``nts`` as plain tuples, for the ``*_t`` trampolines; read-only arrays are
    copied (writable), so that every robot gives the trampolines the same numba types: one compile, not one per
    model (the JSON models' chains are read-only, the URDF ones are not)."""
    return tuple(tuple(np.require(x, requirements="W") if isinstance(x, np.ndarray) else x for x in t) for t in nts)


def as_q(x: np.ndarray) -> np.ndarray:
    """A configuration as the trampolines' one argument type: float64, C-contiguous and writable (a read-only
    array is another numba type, i.e. another compile)."""
    return np.require(x, np.float64, ("C", "W"))


#: flange bounds that refuse nothing, so that every trampoline call has one type signature (one compile)
NO_BOUNDS = (np.full(3, -np.inf), np.full(3, np.inf))


@nb.njit(cache=True)
def fast_motion_kernel_t(qa: np.ndarray, qb: np.ndarray, chain_t: tuple, caps_t: tuple, grp_t: tuple,
                         obs_t: tuple, reach: np.ndarray, margin: float, near: float, clearance: bool, tol: float,
                         fl_lo: np.ndarray, fl_hi: np.ndarray) -> tuple[bool, float, float, float, int]:
    """:func:`fast_motion_kernel` with the chain, capsule, group and obstacle arrays as plain tuples
    (:func:`plain`) and every argument given (flange bounds :data:`NO_BOUNDS` for none): the same values,
    dispatched in microseconds."""
    return fast_motion_kernel(qa, qb, ChainArrays(*chain_t), CapsuleArrays(*caps_t), GroupArrays(*grp_t),
                              ObstacleArrays(*obs_t), reach, margin, near, clearance, tol, fl_lo, fl_hi)
