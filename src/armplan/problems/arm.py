"""Planning for the arm: the flange path is planned in Cartesian space (paper sec. 4.3), the whole arm is checked.

:class:`ArmProblem` answers the :class:`~armplan.problem.Problem` questions through inverse
kinematics and link capsules.

Cartesian point -> configuration, default ``orientation="fixed"``: a **closed-form,
deterministic, continuous** map. The wrist is fixed by an approach direction (flange x axis)
given by a pitch (angle above the horizontal) and a yaw (angle out of the arm's vertical plane),
J6 = 0, shoulder in front, elbow up, wrist not flipped (|J4| <= 90 deg). The approach is chosen
**once per problem**: on a grid (pitch -90..90 deg by 10, yaw -90..90 deg by 15) the one that
maximises the smaller whole-arm clearance of the start and the goal (joints >= 5 deg inside
their limits). When that common approach leaves less than ``margin + 0.01 m`` at an end point,
start and goal each get the approach maximising their own clearance, and a point ``p`` between
uses the blend ``(1 - w) o_start + w o_goal`` with ``w = |p - s| / (|p - s| + |p - g|)``
(continuous in ``p``). IK of a point is then the 3-DOF position solution of that wrist: one
numba call for all P x M waypoints of a population. See docs/robot.md for why.

``orientation="search"`` keeps the previous collision-aware family (:class:`ArmIK`, up to 73
approach directions per point, first collision-free one kept): slower and discontinuous.

Motion between waypoints: the joint-space line between their configurations (a FANUC ``J``
move); the flange leaves the straight Cartesian segment in between, by at most
``finalize()["flange_deviation_m"]``.

``path_costs`` bisects every joint motion with the displacement bound of
:mod:`armplan.robot.collision` (global bound first, the per-interval bound from the current
geometry where that fails) down to a fixed depth (bounding-sphere pre-check per capsule); once a
path is known to be invalid (unreachable or out-of-bounds waypoint, a sample inside the margin, an
unresolved interval) its remaining motions are refined only to ``PATH_DEPTH`` (0: not at all;
only its grade gets coarser). A path it
scores as valid is valid; ``segments_free`` / ``validate`` use the full rigorous
continuous check (:func:`~armplan.robot.collision.motion_kernel`).
"""
from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from ..errors import InputError
from ..problem import PathCosts, Problem, Validation
from ..result import Status
from ..world import World
from .collision import (DEFAULT_MARGIN, _box_sd, _config_clearances, capsule_spheres, config_clearance_below,
                        motion_kernel, path_cost_kernel, reach_radii)
from .ik import _geometry
from .kinematics import chain_arrays, fk
from .model import RobotModel, load_robot

LIMIT_MARGIN = math.radians(5.0)  #: joints kept this far inside their limits by the IK family
REFINE = 14  #: bisection steps of the pitch (10 deg / 2^14 = 6e-4 deg)


def _candidates() -> np.ndarray:
    """(K, 3) rows (tier, pitch, yaw) of the approach family, in trial order."""
    rows = []
    pref = -math.pi / 2
    t0 = np.radians(np.arange(-90, 91, 10))
    rows += [(0, th, 0.0) for th in sorted(t0, key=lambda t: abs(t - pref))]
    for k, yaw in enumerate((45, -45, 90, -90, 135, -135)):
        ths = np.radians(np.arange(-60, 61, 15))
        rows += [(k + 1, th, math.radians(yaw)) for th in sorted(ths, key=lambda t: abs(t - pref))]
    return np.array(rows, dtype=float)


@nb.njit(cache=True)
def _approach_q(px: float, py: float, pz: float, th: float, yaw: float, prm: np.ndarray, out: np.ndarray) -> float:
    """URDF-axis angles t (before axis signs) for a flange position and approach (pitch, yaw off radial).

    Returns the reach excess (m) (0 when the wrist centre is reachable); ``out[6]`` = elbow bend.
    """
    a1, c1, b, l2, al0, l3, be0, c4, gsign = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6], prm[7], prm[8]
    az = math.atan2(py, px)
    ca, sa = math.cos(az + yaw), math.sin(az + yaw)
    ax, ay, azz = math.cos(th) * ca, math.cos(th) * sa, math.sin(th)
    wx, wy, wz = px - c4 * ax, py - c4 * ay, pz - c4 * azz
    r2 = wx * wx + wy * wy
    xp = math.sqrt(max(r2 - b * b, 0.0))
    t1 = math.atan2(wy, wx) - math.atan2(b, xp)
    u = xp - a1
    w = wz - c1
    d = math.sqrt(u * u + w * w)
    excess = 0.0
    if d > l2 + l3:
        excess = d - (l2 + l3)
    elif d < abs(l2 - l3):
        excess = abs(l2 - l3) - d
    if r2 < b * b:
        excess += b - math.sqrt(r2)
    k = min(1.0, max(-1.0, (d * d - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)))
    gam = gsign * math.acos(k)
    al = math.atan2(w, u) - math.atan2(l3 * math.sin(gam), l2 + l3 * math.cos(gam))
    t2 = al0 - al
    t3 = (be0 - (al + gam)) - t2
    # approach in the J4 frame: R03^T a with R03 = Rz(t1) Ry(t2 + t3)
    c1_, s1_ = math.cos(t1), math.sin(t1)
    bx = c1_ * ax + s1_ * ay
    by = -s1_ * ax + c1_ * ay
    phi = t2 + t3
    cp, sp = math.cos(phi), math.sin(phi)
    ex = cp * bx - sp * azz
    ey = by
    ez = sp * bx + cp * azz
    # Rx(t4) Ry(t5) e_x = (cos t5, sin t4 sin t5, -cos t4 sin t5); keep the unflipped wrist |t4| <= pi/2
    t5 = math.acos(min(1.0, max(-1.0, ex)))
    t4 = 0.0
    if math.sqrt(ey * ey + ez * ez) > 1e-12:
        t4 = math.atan2(ey, -ez)
        if t4 > 0.5 * math.pi or t4 < -0.5 * math.pi:
            t4 = math.atan2(-ey, ez)
            t5 = -t5
    out[0] = t1
    out[1] = t2
    out[2] = t3
    out[3] = t4
    out[4] = t5
    out[5] = 0.0
    out[6] = gam
    return excess


@nb.njit(cache=True)
def _limit_excess(t: np.ndarray, signs: np.ndarray, lo: np.ndarray, hi: np.ndarray, clo: float, chi: float,
                  margin: float, qf: np.ndarray, qu: np.ndarray) -> float:
    """FANUC values into ``qf``, URDF into ``qu``; returns the limit excess (rad) with ``margin``."""
    for j in range(6):
        qu[j] = t[j] * signs[j]
    for j in range(6):
        qf[j] = qu[j]
    qf[2] = qu[2] - qu[1]
    v = 0.0
    for j in range(6):
        v += max(0.0, lo[j] + margin - qf[j]) + max(0.0, qf[j] - hi[j] + margin)
    c = qf[1] + qf[2]
    v += max(0.0, clo + margin - c) + max(0.0, c - chi + margin)
    if margin > 0.0:
        ag = abs(t[6])
        v += max(0.0, margin - ag) + max(0.0, ag - (math.pi - margin))
    return v


@nb.njit(cache=True)
def _eval(px, py, pz, th, yaw, prm, signs, lo, hi, clo, chi, lmargin, origins, axes, flange, base, link, p0, p1,
          rad, sc, sr, bc, bh, t, qf, qu, frames, w0, w1, margin):
    """(infeasibility (m + rad), clearance (m)); the clearance is computed only when feasible and is
    exact when ``>= margin`` (early exit below it)."""
    ex = _approach_q(px, py, pz, th, yaw, prm, t)
    v = ex + _limit_excess(t, signs, lo, hi, clo, chi, lmargin, qf, qu)
    if v > 0.0:
        return v, -1e300
    return 0.0, config_clearance_below(qu, origins, axes, flange, base, link, p0, p1, rad, sc, sr, bc, bh, frames,
                                       w0, w1, margin)


@nb.njit(cache=True)
def _arm_ik_kernel(pts, cand, prm, signs, lo, hi, clo, chi, lmargin, margin, origins, axes, flange, base, link,
                   p0, p1, rad, sc, sr, bc, bh, q_out, infeas_out, clear_out, code_out):
    """code: 0 = free, 1 = reachable but the arm collides for every candidate, 2 = unreachable."""
    n = pts.shape[0]
    nk = cand.shape[0]
    nc = link.shape[0]
    t = np.empty(7)
    qf = np.empty(6)
    qu = np.empty(6)
    frames = np.empty((7, 4, 4))
    w0 = np.empty((nc, 3))
    w1 = np.empty((nc, 3))
    cl = np.empty(nc)
    rf = prm[9]
    for i in range(n):
        px, py, pz = pts[i, 0], pts[i, 1], pts[i, 2]
        found = -1
        best_inf = 1e300
        best_inf_k = 0
        best_cl = -1e300
        best_cl_k = -1
        # quick exit: the flange capsule holds a ball of radius rf around the flange point, so a point
        # closer than rf + margin to an obstacle collides in every orientation
        dmin = 1e300
        for s in range(sr.shape[0]):
            dmin = min(dmin, math.sqrt((px - sc[s, 0] + prm[10]) ** 2 + (py - sc[s, 1] + prm[11]) ** 2
                                       + (pz - sc[s, 2] + prm[12]) ** 2) - sr[s])
        for b in range(bh.shape[0]):
            dmin = min(dmin, _box_sd(px - prm[10], py - prm[11], pz - prm[12], bc[b], bh[b]))
        kstart = 0
        if dmin - rf < margin:
            kstart = nk  # skip the search; fall through to the best-effort branch below
            best_cl_k = 0
        for k in range(kstart, nk):
            v, c = _eval(px, py, pz, cand[k, 1], cand[k, 2], prm, signs, lo, hi, clo, chi, lmargin, origins, axes,
                         flange, base, link, p0, p1, rad, sc, sr, bc, bh, t, qf, qu, frames, w0, w1, margin)
            if v == 0.0:
                if c >= margin:
                    found = k
                    break
                if c > best_cl:
                    best_cl = c
                    best_cl_k = k
            elif v < best_inf:
                best_inf = v
                best_inf_k = k
        th_final = 0.0
        yaw_final = 0.0
        if found >= 0:
            th_final = cand[found, 1]
            yaw_final = cand[found, 2]
            # refine towards the tier's previous (preferred-side) grid pitch for continuity
            if found > 0 and cand[found - 1, 0] == cand[found, 0]:
                a = cand[found, 1]
                bnd = cand[found - 1, 1]
                for _ in range(REFINE):
                    mid = 0.5 * (a + bnd)
                    v, c = _eval(px, py, pz, mid, yaw_final, prm, signs, lo, hi, clo, chi, lmargin, origins, axes,
                                 flange, base, link, p0, p1, rad, sc, sr, bc, bh, t, qf, qu, frames, w0, w1, margin)
                    if v == 0.0 and c >= margin:
                        a = mid
                    else:
                        bnd = mid
                th_final = a
            code_out[i] = 0
            infeas_out[i] = 0.0
        elif best_cl_k >= 0:
            th_final = cand[best_cl_k, 1]
            yaw_final = cand[best_cl_k, 2]
            code_out[i] = 1
            infeas_out[i] = 0.0
        else:
            th_final = cand[best_inf_k, 1]
            yaw_final = cand[best_inf_k, 2]
            code_out[i] = 2
            # infeasibility without the margin (graded: how far from reachable)
            ex = _approach_q(px, py, pz, th_final, yaw_final, prm, t)
            infeas_out[i] = ex + _limit_excess(t, signs, lo, hi, clo, chi, 0.0, qf, qu)
        _approach_q(px, py, pz, th_final, yaw_final, prm, t)
        _limit_excess(t, signs, lo, hi, clo, chi, 0.0, qf, qu)
        _config_clearances(qu, origins, axes, flange, base, link, p0, p1, rad, sc, sr, bc, bh, frames, w0, w1, cl)
        c = cl.min()
        for j in range(6):
            q_out[i, j] = qf[j]
        clear_out[i] = c


@nb.njit(cache=True)
def _path_samples(qu, samples, origins, axes, flange, base, link, p0, p1, rad, sc, sr, bc, bh, margin, pen, nbad):
    """Sample each joint motion of each path at ``samples`` interior points; sum of penetrations, count."""
    npth, m = qu.shape[0], qu.shape[1]
    nc = link.shape[0]
    frames = np.empty((7, 4, 4))
    w0 = np.empty((nc, 3))
    w1 = np.empty((nc, 3))
    cl = np.empty(nc)
    q = np.empty(6)
    for p in range(npth):
        s_pen = 0.0
        s_bad = 0
        for k in range(m - 1):
            for s in range(1, samples + 1):
                f = s / (samples + 1.0)
                for j in range(6):
                    q[j] = qu[p, k, j] + f * (qu[p, k + 1, j] - qu[p, k, j])
                _config_clearances(q, origins, axes, flange, base, link, p0, p1, rad, sc, sr, bc, bh, frames, w0,
                                   w1, cl)
                c = cl.min()
                if c < margin:
                    s_pen += margin - c
                    s_bad += 1
        pen[p] = s_pen
        nbad[p] = s_bad


class ArmIK:
    """Collision-aware position IK of one model in one world (the family in the module docstring)."""

    def __init__(self, model: RobotModel, obstacles: Any, margin: float, frame: str | None = None) -> None:
        g = _geometry(model, frame)
        if not g.flange_is_x or abs(g.pre[0, 1]) + abs(g.pre[1, 0]) > 1e-12:
            raise InputError("the arm IK family needs the flange along J6 and a planning frame aligned with base_link")
        self.model = model
        self.margin = float(margin)
        self._pre = g.pre
        gsign = 1.0 if math.sin(g.be0 - g.al0) >= 0 else -1.0
        # radius of the ball around the flange origin inside the flange-link capsules (J6_link)
        caps = model.capsules
        fo = model.chain.flange[:3, 3]
        rf = 0.0
        for c in np.flatnonzero(caps.link == 5):
            d = caps.p1[c] - caps.p0[c]
            tt = 0.0 if d @ d == 0 else float(np.clip((fo - caps.p0[c]) @ d / (d @ d), 0, 1))
            rf = max(rf, caps.radius[c] - float(np.linalg.norm(caps.p0[c] + tt * d - fo)))
        self.flange_ball = rf
        # prm[10:13]: planning-frame -> J1-frame offset, to measure obstacles (planning frame) from the point
        self._prm = np.array([g.a1, g.c1, g.b, g.l2, g.al0, g.l3, g.be0, g.c4, gsign, rf, *g.pre[:3, 3]])
        self._signs = g.signs.copy()
        self._cand = _candidates()
        self._chain = chain_arrays(model, frame)
        c = model.capsules
        self._caps = (np.ascontiguousarray(c.link), np.ascontiguousarray(c.p0), np.ascontiguousarray(c.p1),
                      np.ascontiguousarray(c.radius))
        self._obs = (np.ascontiguousarray(obstacles.sphere_centers), np.ascontiguousarray(obstacles.sphere_radii),
                     np.ascontiguousarray(obstacles.box_centers), np.ascontiguousarray(obstacles.box_half))

    def solve(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(n, 3)`` -> ``q (n, 6)`` FANUC, ``code (n,)`` (0 free, 1 collides, 2 unreachable),
        ``infeasibility (n,)`` (m + rad, 0 unless unreachable), ``clearance (n,)`` (m, tight capsules)."""
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        loc = np.ascontiguousarray(p + self._pre[:3, 3])
        n = len(p)
        q = np.empty((n, 6))
        inf = np.empty(n)
        clr = np.empty(n)
        code = np.empty(n, dtype=np.int64)
        m = self.model
        _arm_ik_kernel(loc, self._cand, self._prm, self._signs, np.ascontiguousarray(m.lower),
                       np.ascontiguousarray(m.upper), float(m.coupled_lower[0]), float(m.coupled_upper[0]),
                       LIMIT_MARGIN, self.margin, *self._chain, *self._caps, *self._obs, q, inf, clr, code)
        return q, code, inf, clr




# ----------------------------------------------------------------------------------------------
# the default map: one approach per problem (blended between start and goal), closed form

SLACK = 0.01  #: m; a common start/goal approach must leave margin + SLACK at both end points
PITCH_GRID = np.radians(np.arange(-90.0, 90.1, 10.0))
YAW_GRID = np.radians(np.arange(-90.0, 90.1, 15.0))
NEAR = 0.05  #: m beyond the margin: capsules whose bounding sphere is farther are not measured exactly
MAX_DEPTH = 6  #: bisection depth of a motion in path_costs (up to 2^6 intervals)
COL_DEPTH = 2  #: depth of a motion interval that already has a sample inside the margin
PATH_DEPTH = 0  #: depth of the remaining motion intervals of a path already known to be invalid
ORIENTATIONS = ("fixed", "search")


@nb.njit(cache=True)
def _fixed_ik_kernel(pts: np.ndarray, loc: np.ndarray, s: np.ndarray, g: np.ndarray, os_: np.ndarray,
                     og: np.ndarray, prm: np.ndarray, signs: np.ndarray, lo: np.ndarray, hi: np.ndarray, clo: float,
                     chi: float, lmargin: float, qu_out: np.ndarray, infeas_out: np.ndarray) -> None:
    """Closed-form IK of points (``pts`` planning frame, ``loc`` J1 frame) with the blended approach.

    ``qu_out`` URDF values; ``infeas_out`` reach excess (m) + limit excess (rad) with ``lmargin``.
    """
    t = np.empty(7)
    qf = np.empty(6)
    qu = np.empty(6)
    for i in range(pts.shape[0]):
        ds = math.sqrt((pts[i, 0] - s[0]) ** 2 + (pts[i, 1] - s[1]) ** 2 + (pts[i, 2] - s[2]) ** 2)
        dg = math.sqrt((pts[i, 0] - g[0]) ** 2 + (pts[i, 1] - g[1]) ** 2 + (pts[i, 2] - g[2]) ** 2)
        w = ds / (ds + dg) if ds + dg > 0.0 else 0.0
        th = (1.0 - w) * os_[0] + w * og[0]
        yaw = (1.0 - w) * os_[1] + w * og[1]
        ex = _approach_q(loc[i, 0], loc[i, 1], loc[i, 2], th, yaw, prm, t)
        v = _limit_excess(t, signs, lo, hi, clo, chi, lmargin, qf, qu)
        for j in range(6):
            qu_out[i, j] = qu[j]
        infeas_out[i] = ex + v


class ArmProblem(Problem):
    """Whole-arm planning problem: flange path in Cartesian space, IK + capsules for validity.

    Parameters
    ----------
    world : World or str, an arm world (``robot`` set)
    robot : RobotModel, model name or path; default ``world.robot``
    margin : safety margin (m) added to every capsule, default 0.02
    orientation : ``"fixed"`` (default: one closed-form wrist per problem, see the module
        docstring), ``"search"`` (the collision-aware family :class:`ArmIK`), or an explicit
        approach ``(pitch, yaw)`` in rad, or ``{"start": (pitch, yaw), "goal": (pitch, yaw)}``
    depth : bisection depth of each joint motion in :meth:`path_costs` (default 6)
    **kw : :class:`~armplan.problem.Problem` arguments (alpha, beta, penalty, big_m)

    Attributes
    ----------
    default_waypoints : int, the number of intermediate waypoints population planners should
        use on this problem (4; 13 is too many for a 6-joint arm through a few obstacles, see
        docs/robot.md)
    approach : dict with the chosen start and goal approach ``(pitch, yaw)`` in rad
    """

    default_waypoints = 4

    def __init__(self, world: World | str, robot: RobotModel | str | None = None, margin: float = DEFAULT_MARGIN,
                 orientation: Any = "fixed", depth: int = MAX_DEPTH, samples: int | None = None, **kw: Any) -> None:
        super().__init__(world, **kw)
        w = self.world
        if not w.is_arm and robot is None:
            raise InputError(f"world '{w.name}' is a point world: use armplan.PointProblem")
        if w.dim != 3:
            raise InputError(f"world '{w.name}': arm worlds are 3-D")
        if not (isinstance(margin, (int, float)) and np.isfinite(margin) and margin >= 0):
            raise InputError(f"margin: must be a finite number >= 0, got {margin!r}")
        if not (isinstance(depth, (int, np.integer)) and not isinstance(depth, bool) and 1 <= depth <= 20):
            raise InputError(f"depth: must be an integer in 1..20, got {depth!r}")
        self.robot = load_robot(robot if robot is not None else w.robot)
        self.frame = w.frame
        self.margin = float(margin)
        self.depth = int(depth)
        self.samples = samples  # accepted for compatibility; path_costs bisects instead (``depth``)
        self._obs = w.obstacles
        self._chain = chain_arrays(self.robot, self.frame)
        c = self.robot.capsules
        self._caps = (np.ascontiguousarray(c.link), np.ascontiguousarray(c.p0), np.ascontiguousarray(c.p1),
                      np.ascontiguousarray(c.radius))
        self._spheres = capsule_spheres(self.robot)
        o = self._obs
        self._obsa = (np.ascontiguousarray(o.sphere_centers), np.ascontiguousarray(o.sphere_radii),
                      np.ascontiguousarray(o.box_centers), np.ascontiguousarray(o.box_half))
        self._reach = np.ascontiguousarray(reach_radii(self.robot))
        self._char = float(np.linalg.norm(w.upper - w.lower))
        g = _geometry(self.robot, self.frame)
        if not g.flange_is_x or abs(g.pre[0, 1]) + abs(g.pre[1, 0]) > 1e-12:
            raise InputError("the arm IK needs the flange along J6 and a planning frame aligned with base_link")
        self._pre = g.pre
        gsign = 1.0 if math.sin(g.be0 - g.al0) >= 0 else -1.0
        self._prm = np.array([g.a1, g.c1, g.b, g.l2, g.al0, g.l3, g.be0, g.c4, gsign])
        self._signs = g.signs.copy()
        m = self.robot
        self._lim = (np.ascontiguousarray(m.lower), np.ascontiguousarray(m.upper), float(m.coupled_lower[0]),
                     float(m.coupled_upper[0]))
        self._ik: ArmIK | None = None
        if isinstance(orientation, str):
            if orientation not in ORIENTATIONS:
                raise InputError(f"orientation: must be one of {', '.join(ORIENTATIONS)}, a (pitch, yaw) pair or "
                                 f"a dict with 'start' and 'goal', got {orientation!r}")
            self.orientation = orientation
            if orientation == "search":
                self._ik = ArmIK(self.robot, self._obs, self.margin, self.frame)
                self.approach = {}
            else:
                self.approach = self._choose_approach()
        else:
            self.orientation = "fixed"
            if isinstance(orientation, dict) and set(orientation) == {"start", "goal"}:
                a = {k: tuple(float(x) for x in orientation[k]) for k in ("start", "goal")}
            else:
                try:
                    pair = tuple(float(x) for x in orientation)
                except TypeError:
                    pair = ()
                if len(pair) != 2:
                    raise InputError(f"orientation: must be 'fixed', 'search', (pitch, yaw) or "
                                     f"{{'start': ..., 'goal': ...}}, got {orientation!r}")
                a = {"start": pair, "goal": pair}
            if not all(np.isfinite(a["start"] + a["goal"])):
                raise InputError(f"orientation: angles must be finite, got {orientation!r}")
            self.approach = a
        if self.orientation == "fixed":
            self._os = np.array(self.approach["start"], dtype=float)
            self._og = np.array(self.approach["goal"], dtype=float)

    def describe(self) -> dict[str, Any]:
        d = super().describe()
        d.update(robot=self.robot.name, margin=self.margin, frame=self.frame, orientation=self.orientation,
                 depth=self.depth, approach_deg={k: [math.degrees(x) for x in v] for k, v in self.approach.items()})
        return d

    # -- IK ------------------------------------------------------------------------------------------
    def _choose_approach(self) -> dict[str, tuple[float, float]]:
        """The per-problem approach (module docstring): max-min end-point clearance on the grid."""
        th, yw = np.meshgrid(PITCH_GRID, YAW_GRID, indexing="ij")
        cand = np.stack([th.ravel(), yw.ravel()], 1)
        # in-plane approaches first, so ties (e.g. yaw at pitch +-90 deg) keep J4 = 0
        cand = cand[np.argsort(np.abs(cand[:, 1]), kind="stable")]
        clr = np.empty((2, len(cand)))
        for k, p in enumerate((self.start, self.goal)):
            pts = np.repeat(p[None], len(cand), 0)
            qu, inf = self._ik_fixed(pts, cand, cand, LIMIT_MARGIN)
            c = self._clearance_urdf(qu)
            clr[k] = np.where(inf == 0.0, c, -np.inf)
        both = clr.min(axis=0)
        i = int(np.argmax(both))
        if both[i] >= self.margin + SLACK:
            return {"start": tuple(cand[i]), "goal": tuple(cand[i])}
        return {"start": tuple(cand[int(np.argmax(clr[0]))]), "goal": tuple(cand[int(np.argmax(clr[1]))])}

    def _ik_fixed(self, p: np.ndarray, os_: np.ndarray | None = None, og: np.ndarray | None = None,
                  lmargin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """``(n, 3)`` -> URDF ``q (n, 6)`` and infeasibility ``(n,)``; per-point approaches if given ``(n, 2)``."""
        p = np.ascontiguousarray(p, dtype=float)
        n = len(p)
        loc = np.ascontiguousarray(p + self._pre[:3, 3])
        qu = np.empty((n, 6))
        inf = np.empty(n)
        if os_ is None:
            _fixed_ik_kernel(p, loc, self.start, self.goal, self._os, self._og, self._prm, self._signs, *self._lim,
                             lmargin, qu, inf)
        else:  # explicit approach per point (w = 0 by passing the point itself as "start")
            for i in range(n):
                _fixed_ik_kernel(p[i:i + 1], loc[i:i + 1], p[i], p[i], os_[i], og[i], self._prm, self._signs,
                                 *self._lim, lmargin, qu[i:i + 1], inf[i:i + 1])
        return qu, inf

    def _clearance_urdf(self, qu: np.ndarray) -> np.ndarray:
        from .collision import batch_clearances

        return batch_clearances(np.ascontiguousarray(qu), *self._chain, *self._caps, *self._obsa).min(axis=1)

    def configurations(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """IK of flange positions ``(n, 3)``: ``q`` (FANUC), ``code`` (0 free, 1 arm collides, 2 unreachable),
        ``infeasibility`` (m + rad, 0 unless unreachable), ``clearance`` (m, bare capsules, no margin)."""
        p = np.asarray(p, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or not np.all(np.isfinite(p)):
            raise InputError(f"points: must be a finite (n, 3) array, got shape {p.shape}")
        if self._ik is not None:
            return self._ik.solve(p)
        qu, inf = self._ik_fixed(p)
        clr = self._clearance_urdf(qu)
        code = np.where(inf > 0.0, 2, np.where(clr < self.margin, 1, 0))
        return self.robot.from_urdf(qu), code, np.where(inf > 0.0, inf, 0.0), clr

    def _inb(self, p: np.ndarray) -> np.ndarray:
        return np.all((p >= self.lower) & (p <= self.upper), axis=-1)

    def _motion(self, qa: np.ndarray, qb: np.ndarray, clearance: bool = False) -> tuple[bool, float, float, float]:
        r = self.robot
        free, cmin, lb, s_hit, _ = motion_kernel(r.to_urdf(qa), r.to_urdf(qb), *self._chain, *self._caps,
                                                 *self._obsa, self._reach, self.margin, 1e-4, not clearance)
        return bool(free), float(cmin), float(lb), float(s_hit)

    # -- Problem interface -------------------------------------------------------------------------
    def path_costs(self, paths: np.ndarray) -> PathCosts:
        paths = np.asarray(paths, dtype=float)
        if paths.ndim != 3 or paths.shape[2] != 3:
            raise InputError(f"paths: must have shape (P, M, 3), got {paths.shape}")
        npth, m, _ = paths.shape
        length = np.linalg.norm(np.diff(paths, axis=1), axis=2).sum(axis=1)
        flat = np.ascontiguousarray(paths.reshape(-1, 3))
        if self._ik is None:
            qu, infeas = self._ik_fixed(flat)
        else:
            q, _, infeas, _ = self._ik.solve(flat)
            qu = self.robot.to_urdf(q)
        pen = np.empty(npth)
        unres = np.empty(npth)
        nbad = np.empty(npth, dtype=np.int64)
        ns = np.empty(npth, dtype=np.int64)
        infeas = infeas.reshape(npth, m)
        unreach = infeas > 0.0
        out = ~self._inb(paths)
        known = np.ascontiguousarray(unreach.any(axis=1) | out.any(axis=1))  # invalid anyway: coarse grade
        path_cost_kernel(np.ascontiguousarray(qu.reshape(npth, m, 6)), *self._chain, *self._caps, *self._spheres,
                         *self._obsa, self._reach, self.margin, self.margin + NEAR, self.depth, COL_DEPTH,
                         pen, unres, nbad, ns, known, PATH_DEPTH)
        colliding = (nbad > 0) | unreach.any(axis=1) | out.any(axis=1)
        violation = ((pen + unres) / self._char + unreach.sum(axis=1) + infeas.sum(axis=1) + out.sum(axis=1)
                     + 0.001 * nbad)
        return PathCosts(length=length, violation=violation, colliding=colliding)

    def points_free(self, p: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p, dtype=float))
        _, code, _, _ = self.configurations(p)
        return (code == 0) & self._inb(p)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.atleast_2d(np.asarray(a, dtype=float))
        b = np.atleast_2d(np.asarray(b, dtype=float))
        if a.shape != b.shape:
            raise InputError(f"a and b: must have the same shape (n, 3), got {a.shape} and {b.shape}")
        qa, ca, _, _ = self.configurations(a)
        qb, cb, _, _ = self.configurations(b)
        ok = (ca == 0) & (cb == 0) & self._inb(a) & self._inb(b)
        for i in np.flatnonzero(ok):
            ok[i] = self._motion(qa[i], qb[i])[0]
        return ok

    def validate(self, path: np.ndarray, joint_path: np.ndarray | None = None) -> Validation:
        """Exact check of a flange path; with ``joint_path`` (FANUC, one row per waypoint) the given
        configurations are checked instead of the IK of the waypoints (they must reach the waypoints)."""
        path = np.asarray(path, dtype=float)
        if path.ndim != 2 or path.shape[1] != 3 or len(path) < 2:
            return Validation(False, "path must be an (n >= 2, 3) array")
        if not np.allclose(path[0], self.start) or not np.allclose(path[-1], self.goal):
            return Validation(False, "path does not start at the start and end at the goal")
        inb = self._inb(path)
        for i in np.flatnonzero(~inb)[:1]:
            return Validation(False, f"waypoint {i} {self._fmt(path[i])} lies outside the bounds", max(i - 1, 0))
        if joint_path is not None:
            q = np.asarray(joint_path, dtype=float)
            if q.shape != (len(path), 6):
                return Validation(False, f"joint_path must have shape ({len(path)}, 6), got {q.shape}")
            fl = fk(self.robot, q, self.frame)[:, 6, :3, 3]
            err = np.linalg.norm(fl - path, axis=1)
            if err.max() > 1e-6:
                i = int(np.argmax(err))
                return Validation(False, f"joint_path[{i}] puts the flange {err[i]:.3g} m from waypoint {i}", i)
            return self.validate_joint_path(q)
        q, code, infeas, clr = self.configurations(path)
        for i in range(len(path)):
            if code[i] == 2:
                return Validation(False, f"waypoint {i} {self._fmt(path[i])} is out of reach", max(i - 1, 0))
            if code[i] == 1:
                return Validation(False, f"waypoint {i}: the arm collides (clearance {clr[i]:.4f} m < margin "
                                         f"{self.margin:g} m)", max(i - 1, 0))
        return self.validate_joint_path(q)

    def validate_joint_path(self, q: np.ndarray) -> Validation:
        """Exact check of a joint path ``(n, 6)`` (FANUC): limits, every node free, every joint-space
        line between consecutive nodes free (rigorous continuous check). Start and goal must be the
        flange's end points."""
        q = np.asarray(q, dtype=float)
        if q.ndim != 2 or q.shape[1] != 6 or len(q) < 2 or not np.all(np.isfinite(q)):
            return Validation(False, "joint path must be a finite (n >= 2, 6) array")
        fl = fk(self.robot, q[[0, -1]], self.frame)[:, 6, :3, 3]
        if not (np.allclose(fl[0], self.start, atol=1e-6) and np.allclose(fl[1], self.goal, atol=1e-6)):
            return Validation(False, "joint path does not put the flange at the start and the goal")
        inl = self.robot.within_limits(q)
        if not inl.all():
            i = int(np.flatnonzero(~inl)[0])
            return Validation(False, f"node {i}: joint limits violated", max(i - 1, 0))
        for i in range(len(q) - 1):
            free, cmin, _, s_hit = self._motion(q[i], q[i + 1])
            if not free:
                return Validation(False, f"segment {i}: the arm collides along the joint motion (at s = {s_hit:.3f}, "
                                         f"clearance {cmin:.4f} m, margin {self.margin:g} m)", i, {"clearance_m": cmin})
        return Validation(True)

    def check_endpoints(self) -> tuple[Status, str] | None:
        pts = np.stack([self.start, self.goal])
        _, code, infeas, clr = self.configurations(pts)
        for k, (status, label) in enumerate(((Status.INVALID_START, "start"), (Status.INVALID_GOAL, "goal"))):
            where = f"{label} {self._fmt(pts[k])} mm" if self.world.units == "mm" else f"{label} {self._fmt(pts[k])}"
            if not self._inb(pts[k]):
                return status, f"{where} lies outside the bounds"
            if code[k] == 2:
                why = self._why_unreachable(pts[k])
                return status, f"{where} is out of reach of {self.robot.name}: {why}"
            if code[k] == 1:
                how = ("in every IK orientation tried" if self.orientation == "search"
                       else "with every approach direction of the fixed-wrist grid")
                return status, (f"{where}: the arm collides {how} (best clearance {clr[k]:.3f} m, "
                                f"margin {self.margin:g} m)")
        return None

    def _why_unreachable(self, p: np.ndarray) -> str:
        g = _geometry(self.robot, self.frame)
        loc = p + g.pre[:3, 3]
        r = math.hypot(loc[0], loc[1])
        d = math.hypot(r - g.a1, loc[2] - g.c1)
        reach = g.l2 + g.l3 + g.c4
        if d > reach:
            return f"{d - reach:.3f} m beyond the flange reach ({reach:.3f} m from the J2 axis)"
        return "no flange approach direction of the IK family satisfies the joint limits"

    def finalize(self, path: np.ndarray, joint_path: np.ndarray | None = None) -> dict[str, Any]:
        """Outputs of a valid path: ``joint_path`` (FANUC, rad), ``clearance_m`` (smallest distance of the
        **bare** capsules to the obstacles along the whole motion, margin not subtracted), ``margin_m``,
        ``clearance_beyond_margin_m`` (= clearance - margin, >= 0 for a valid path), ``flange_deviation_m``."""
        path = np.asarray(path, dtype=float)
        if joint_path is None:
            q = self.configurations(path)[0]
        else:
            q = np.asarray(joint_path, dtype=float)
        cmin = float(self.robot_clearance(q).min())
        dev = 0.0
        for i in range(len(path) - 1):
            _, c, lb, _ = self._motion(q[i], q[i + 1], clearance=True)
            cmin = min(cmin, c)
            s = np.linspace(0.0, 1.0, 17)[1:-1, None]
            fl = fk(self.robot, q[i] + s * (q[i + 1] - q[i]), self.frame)[:, 6, :3, 3]
            a, b = path[i], path[i + 1]
            ab = b - a
            tt = np.clip(((fl - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
            dev = max(dev, float(np.linalg.norm(fl - (a + tt[:, None] * ab), axis=1).max()))
        return {"joint_path": q.tolist(), "clearance_m": cmin, "margin_m": self.margin,
                "clearance_beyond_margin_m": cmin - self.margin, "robot": self.robot.name,
                "joint_convention": "FANUC, rad", "flange_deviation_m": dev, "orientation": self.orientation}

    def flange_positions(self, q: np.ndarray) -> np.ndarray:
        """Flange positions ``(n, 3)`` in the planning frame of configurations ``(n, 6)`` (FANUC)."""
        return fk(self.robot, np.atleast_2d(np.asarray(q, dtype=float)), self.frame)[:, 6, :3, 3]

    def robot_clearance(self, q: np.ndarray) -> np.ndarray:
        """Smallest bare-capsule clearance (m, no margin) of configurations ``(n, 6)`` (FANUC)."""
        return self._clearance_urdf(self.robot.to_urdf(np.atleast_2d(np.asarray(q, dtype=float))))

    def evaluate_reference(self) -> dict[str, Any]:
        """The world's reference path (e.g. the paper's P[1]..P[8]) under this problem's IK and margin.

        Returns ``dict(length_m, clearance_m, margin_m, valid, reason)``: flange path length; the
        smallest distance of the **bare** capsules to the obstacles along the joint motions (the
        margin is *not* included: the path is valid only if ``clearance_m >= margin_m``).
        """
        ref = self.world.reference_path
        if ref is None:
            raise InputError(f"world '{self.world.name}' has no reference_path")
        ref = np.asarray(ref, dtype=float)
        v = self.validate(ref)
        q, code, _, clr = self.configurations(ref)
        cmin = float(clr.min())
        if (code < 2).all():
            for i in range(len(ref) - 1):
                cmin = min(cmin, self._motion(q[i], q[i + 1], clearance=True)[1])
        else:
            cmin = float("nan")
        return {"length_m": self.length(ref), "clearance_m": cmin, "margin_m": self.margin, "valid": bool(v.valid),
                "reason": v.reason}
