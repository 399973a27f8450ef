"""An obstacle-free lower bound on the duration of any arm motion between a world's start and goal.

Units: SI (s, rad, m); joint values in FANUC convention.

Definition (documented in ``docs/arm-motions.md``). The world gives the start and goal **flange
positions**; the robot may reach each with any flange orientation and any IK branch. For a pair of
configurations, no motion (whatever its path, obstacles ignored) is faster than the slowest joint
moving alone from rest to rest with its velocity and acceleration limits and **no jerk limit**::

    T_j(d) = 2 sqrt(d / a_j)           if d <= v_j^2 / a_j   (triangle)
           = d / v_j + v_j / a_j       otherwise             (trapezoid)
    T(qa, qb) = max_j T_j(|qb_j - qa_j|)   (J1/J4/J6 also through their other turn when in range)

The bound is ``min T(qa, qb)`` over IK branches (all 8 analytic branches) and flange orientations
at both ends. The orientation minimum is searched: ``n_orientations`` random rotations per end
(seeded), every pair compared, then the best pairs refined by a batched local random search
over both rotation vectors. The search can only miss a lower value, so the figure is the best found; the tests check
it against a denser search (within 1 %) and against the fixed-orientation configurations the
planners use (never above them).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["DurationBound", "rest_to_rest_time", "double_s_time", "line_time", "duration_bound",
           "world_duration_bound"]

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class DurationBound:
    """The obstacle-free lower bound of a world (see the module docstring).

    duration_s : s; q_start, q_goal : (6,) the configurations that attain it (FANUC, rad);
    joint : index of the joint that limits it; evaluated : configuration pairs compared
    """

    duration_s: float
    q_start: np.ndarray = field(repr=False)
    q_goal: np.ndarray = field(repr=False)
    joint: int = 0
    evaluated: int = 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"duration_s": self.duration_s, "q_start": self.q_start.tolist(), "q_goal": self.q_goal.tolist(),
                "limiting_joint": int(self.joint) + 1, "evaluated_pairs": int(self.evaluated)}


def _joint_times(d: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray | None = None) -> np.ndarray:
    d = np.abs(d)
    if jerk is not None:
        return double_s_time(d, vel, acc, jerk)
    return np.where(d <= vel ** 2 / acc, 2.0 * np.sqrt(d / acc), d / vel + vel / acc)


def double_s_time(d: Any, vel: Any, acc: Any, jerk: Any) -> np.ndarray:
    """Time-optimal rest-to-rest duration (s) over a distance ``d`` with velocity, acceleration **and jerk**
    limits (the symmetric "double S" profile, Biagiotti & Melchiorri, *Trajectory Planning for Automatic
    Machines and Robots*, 2008, sec. 3.4), elementwise. ``d = 0`` takes no time.

    Cases: the jerk ramps reach ``acc`` when ``vel jerk >= acc^2``; the profile cruises at ``vel`` when ``d``
    exceeds the distance of its acceleration and deceleration phases; otherwise the peak speed is lower, and
    without a constant-acceleration phase when ``d < 2 acc^3 / jerk^2``.
    """
    d = np.abs(np.asarray(d, float))
    v, a, j = (np.asarray(x, float) for x in (vel, acc, jerk))
    with np.errstate(divide="ignore", invalid="ignore"):
        full = v * j >= a * a
        tj = np.where(full, a / j, np.sqrt(v / j))  # jerk phase of a full-speed acceleration
        ta = np.where(full, tj + v / a, 2.0 * tj)   # its whole acceleration phase
        cruise = ta + d / v                          # reaches vel (needs d >= v ta)
        tj2 = a / j
        ramp = d >= 2.0 * (a * a * a) / (j * j)
        no_cruise = np.where(ramp, tj2 + 2.0 * np.sqrt((tj2 / 2.0) ** 2 + d / a), 0.0)
        t = np.where(d >= v * ta, cruise, no_cruise)
        jerk_only = (d > 0.0) & ~(d >= v * ta) & ~ramp
        if jerk_only.any():
            x = np.broadcast_to(d / (2.0 * j), t.shape)[jerk_only]
            # libm's cbrt, element by element: numpy's vectorised cbrt (SVML) rounds differently from it and
            # from the compiled planner kernels (armplan.planners._cycle_kernels), which must agree bit for bit
            t = np.array(t, dtype=float)
            t[jerk_only] = 4.0 * np.fromiter(map(math.cbrt, x.tolist()), float, len(x))
    return np.where(d > 0.0, t, 0.0)


def line_time(qa: Any, qb: Any, vel: Any, acc: Any, jerk: Any, headroom: float = 0.0) -> np.ndarray:
    """Time-optimal rest-to-rest duration (s) along the joint **line** ``qa -> qb``, all joints synchronised on
    the line (a FANUC ``J`` move ending ``FINE``), ``(..., J) -> (...)``.

    On the line ``q = qa + s (qb - qa)``, ``s`` in ``[0, 1]``, the limits become ``|s'| <= min_j vel_j / |d_j|``
    (and likewise for acceleration and jerk), so the duration is :func:`double_s_time` of ``s`` over 1.
    ``headroom``: the fraction of every limit left unused (the time-optimal timing keeps 1 %).
    """
    d = np.abs(np.asarray(qb, float) - np.asarray(qa, float))
    k = 1.0 - float(headroom)
    with np.errstate(divide="ignore"):
        lim = [k * np.min(np.where(d > 0.0, np.asarray(x, float) / d, np.inf), axis=-1) for x in (vel, acc, jerk)]
    moving = np.isfinite(lim[0])
    safe = [np.where(moving, x, 1.0) for x in lim]
    return np.where(moving, double_s_time(np.ones_like(safe[0]), *safe), 0.0)


def _distances(qa: np.ndarray, qb: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``|qb - qa|`` per joint, through the other turn of a joint (+-2 pi) where that stays in range."""
    d = np.abs(qb - qa)
    for k in (-1.0, 1.0):
        for shifted, other in ((qb + k * TWO_PI, qa), (qa + k * TWO_PI, qb)):
            ok = (shifted >= lo) & (shifted <= hi)
            d = np.where(ok, np.minimum(d, np.abs(shifted - other)), d)
    return d


def rest_to_rest_time(qa: Any, qb: Any, vel: Any, acc: Any, lower: Any = None, upper: Any = None,
                      jerk: Any = None, line: bool = False) -> np.ndarray:
    """Minimum rest-to-rest time ``T(qa, qb)`` (s) of the module docstring, ``(..., 6) -> (...)``.

    ``lower, upper`` (rad) enable the other turns of joints whose range exceeds 2 pi. ``jerk`` (per joint):
    each joint's time is the jerk-limited :func:`double_s_time` instead (the floor of jerk-limited motions).
    ``line`` (with ``jerk``): the synchronised straight joint line's time instead, :func:`line_time` (the floor
    of a direct joint move ending at rest, not of every motion: the joints must keep in step).
    """
    qa, qb = np.asarray(qa, float), np.asarray(qb, float)
    vel, acc = np.asarray(vel, float), np.asarray(acc, float)
    if lower is not None and upper is not None:
        d = _distances(qa, qb, np.asarray(lower, float), np.asarray(upper, float))
    else:
        d = np.abs(qb - qa)
    if line:
        if jerk is None:
            raise InputError("line: the straight-line time needs the jerk limits (jerk=...)")
        t = line_time(np.zeros_like(d), d, vel, acc, np.asarray(jerk, float))
        return np.where(np.isnan(d).any(axis=-1), np.nan, t)  # unreachable branches stay NaN
    return _joint_times(d, vel, acc, None if jerk is None else np.asarray(jerk, float)).max(axis=-1)


def _poses(p: np.ndarray, R: np.ndarray) -> np.ndarray:
    T = np.broadcast_to(np.eye(4), (len(R), 4, 4)).copy()
    T[:, :3, :3] = R
    T[:, :3, 3] = p
    return T


def _ik_all(model: Any, p: np.ndarray, R: np.ndarray, frame: str | None) -> np.ndarray:
    """All valid IK configurations ``(n, 8, 6)`` (NaN rows where invalid) for position ``p`` and rotations ``R``."""
    from ..robot.ik import ik

    return ik(model, _poses(p, R), frame=frame).solutions


def _branches(model: Any, T: np.ndarray, frame: str | None) -> np.ndarray:
    """The analytic branches ``(n, 8, 6)`` of poses ``T``, NaN where unreachable or out of limits
    (the refinement's inner loop: no pose-error re-check or numeric fallback, the final pair is
    re-checked with :func:`~armplan.robot.ik.ik`)."""
    from ..robot.ik import _analytic

    sols, reach = _analytic(model, T, np.zeros((len(T), 6)), frame)
    ok = reach & model.within_limits(sols.reshape(-1, 6)).reshape(reach.shape)
    return np.where(ok[..., None], sols, np.nan)


def duration_bound(model: Any, p_start: Any, p_goal: Any, frame: str | None = None, *,
                   n_orientations: int = 256, refine: int = 12, rounds: int = 40, seed: int = 0,
                   jerk: bool = False, line: bool = False) -> DurationBound:
    """Lower bound on the duration of any motion between two flange positions (module docstring).

    Parameters
    ----------
    model : RobotModel; p_start, p_goal : (3,) m, flange positions in ``frame``
    n_orientations : random flange orientations tried per end; refine : best pairs refined, for
        ``rounds`` rounds of the local search
    seed : seed of the orientation sample
    jerk : also keep the model's jerk limits (each joint's :func:`double_s_time`): the floor of any jerk-limited
        motion, obstacles ignored (the issue's bound, the default, has none)
    line : with ``jerk``, rank each pair by its synchronised straight joint line (:func:`line_time`, no headroom):
        the fastest direct joint move (``J ... FINE``) between the two points, obstacles ignored -- what a
        planner whose best path is one straight joint line can reach at best

    Raises
    ------
    InputError
        when no orientation reaches one of the points within the joint limits.
    """
    from scipy.spatial.transform import Rotation

    pa, pb = np.asarray(p_start, float).reshape(3), np.asarray(p_goal, float).reshape(3)
    vel, acc = np.asarray(model.velocity, float), np.asarray(model.acceleration, float)
    lo, hi = np.asarray(model.lower, float), np.asarray(model.upper, float)
    jk = np.asarray(model.jerk, float) if jerk or line else None
    rng = np.random.default_rng(seed)
    Ra = Rotation.random(n_orientations, random_state=rng)
    Rb = Rotation.random(n_orientations, random_state=rng)
    Sa = _ik_all(model, pa, Ra.as_matrix(), frame).reshape(-1, 6)
    Sb = _ik_all(model, pb, Rb.as_matrix(), frame).reshape(-1, 6)
    ia, ib = np.flatnonzero(~np.isnan(Sa[:, 0])), np.flatnonzero(~np.isnan(Sb[:, 0]))
    if not len(ia):
        raise InputError("start: no flange orientation reaches it within the joint limits")
    if not len(ib):
        raise InputError("goal: no flange orientation reaches it within the joint limits")
    A, B = Sa[ia], Sb[ib]
    best = np.full(len(A), np.inf)
    arg = np.zeros(len(A), dtype=int)
    for c in range(0, len(B), 256):  # pairwise in chunks
        t = rest_to_rest_time(A[:, None], B[None, c:c + 256], vel, acc, lo, hi, jk, line)
        k = np.argmin(t, axis=1)
        tk = t[np.arange(len(A)), k]
        better = tk < best
        best[better], arg[better] = tk[better], c + k[better]
    evaluated = len(A) * len(B)
    order = np.argsort(best)[:refine]
    cands = [(float(best[i]), A[i], B[arg[i]]) for i in order]
    # refinement: a batched local search over both rotation vectors (all candidates at once, one
    # IK call per round): perturb, keep improvements, shrink the step when a round brings none
    rv_a, rv_b = Ra.as_rotvec(), Rb.as_rotvec()
    K = len(order)
    X = np.concatenate([rv_a[ia[order] // 8], rv_b[ib[arg[order]] // 8]], axis=1)  # (K, 6)
    ba, bb = ia[order] % 8, ib[arg[order]] % 8
    fx = best[order].copy()
    sigma = np.full(K, 0.2)
    lam = 48
    for _ in range(rounds):
        Y = X[:, None] + sigma[:, None, None] * rng.standard_normal((K, lam, 6))
        Ya, Yb = Rotation.from_rotvec(Y[..., :3].reshape(-1, 3)), Rotation.from_rotvec(Y[..., 3:].reshape(-1, 3))
        Ta = _poses(pa, Ya.as_matrix())
        Tb = _poses(pb, Yb.as_matrix())
        S = _branches(model, np.concatenate([Ta, Tb]), frame)
        qa = S[:K * lam][np.arange(K * lam), np.repeat(ba, lam)]
        qb = S[K * lam:][np.arange(K * lam), np.repeat(bb, lam)]
        t = rest_to_rest_time(qa, qb, vel, acc, lo, hi, jk, line)
        t = np.where(np.isnan(t), np.inf, t).reshape(K, lam)
        evaluated += K * lam
        k = np.argmin(t, axis=1)
        tk = t[np.arange(K), k]
        better = tk < fx
        X[better], fx[better] = Y[better, k[better]], tk[better]
        sigma = np.where(better, sigma, sigma * 0.6)
    for i in range(K):  # the refined pairs, re-solved with the checked IK
        R = Rotation.from_rotvec(np.stack([X[i, :3], X[i, 3:]])).as_matrix()
        qa = _ik_all(model, pa, R[:1], frame)[0, ba[i]]
        qb = _ik_all(model, pb, R[1:], frame)[0, bb[i]]
        if not (np.isnan(qa[0]) or np.isnan(qb[0])):
            cands.append((float(rest_to_rest_time(qa, qb, vel, acc, lo, hi, jk, line)), qa, qb))
    t, qa, qb = min(cands, key=lambda c: c[0])
    d = _distances(qa, qb, lo, hi)
    joint = int(np.argmax(_joint_times(d, vel, acc, jk)))
    return DurationBound(float(t), np.asarray(qa).copy(), np.asarray(qb).copy(), joint, evaluated)


def world_duration_bound(problem: Any, **kw: Any) -> DurationBound:
    """:func:`duration_bound` of an arm problem's start and goal (its robot and planning frame).

    When the world gives both ends as joint configurations there is nothing to choose: the bound is the
    rest-to-rest time between exactly those two (no other turn either: the motion must end there), for any
    chain. Otherwise the ends are flange points and the bound searches IK branches and orientations, which
    needs the closed-form IK (``RobotModelError`` for other chains)."""
    arm = getattr(problem, "arm", problem)  # a joint-space problem's flange points are its arm problem's
    qs, qg = getattr(arm, "start_q", None), getattr(arm, "goal_q", None)
    if qs is not None and qg is not None:
        m = problem.robot
        vel, acc = np.asarray(m.velocity, float), np.asarray(m.acceleration, float)
        jk = np.asarray(m.jerk, float) if kw.get("jerk") or kw.get("line") else None
        t = float(rest_to_rest_time(qs, qg, vel, acc, jerk=jk, line=bool(kw.get("line")) and jk is not None))
        j = int(np.argmax(_joint_times(np.abs(np.asarray(qg, float) - qs), vel, acc, jk)))
        return DurationBound(t, np.array(qs, float), np.array(qg, float), j, 1)
    return duration_bound(problem.robot, arm.start, arm.goal, getattr(problem, "frame", None), **kw)
