"""Planning for the arm: the flange path is planned in Cartesian space (paper sec. 4.3), the whole arm is checked.

:class:`ArmProblem` answers the :class:`~armplan.problems.base.Problem` questions through inverse
kinematics (:mod:`armplan.robot.ik`) and the link capsules of one
:class:`~armplan.robot.collision.ArmCollision` (the owner of the prepared arrays).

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

``orientation="search"`` keeps the previous collision-aware family (:class:`~armplan.robot.ik.SearchIK`, up to 73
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
from typing import Any, ClassVar

import numpy as np

from ..errors import ArmplanError, InputError
from ..params import Param, check, extend
from ..result import Status
from ..geometry.bvh import BROAD_PHASE
from ..robot.collision import DEFAULT_MARGIN, ArmCollision, MotionCheck, PathCostSettings
from ..robot.ik import LIMIT_MARGIN, ApproachIK, SearchIK, _aligned_params, _geometry
from ..robot.ik_numeric import NumericPointIK
from ..robot.kinematics import fk
from ..robot.model import RobotModel, load_robot
from ..robot.worldrobot import world_joint_ends, world_robot
from ..world import World
from .base import PathCosts, Problem, Validation
from .objectives import PARAMS as OBJECTIVE_PARAMS
from .objectives import SHORTCUT, SHORTCUT_ITERATIONS, JointTiming, check_objective
from .shortcut import polish_result, replace_path

SLACK = 0.01  #: m; a common start/goal approach must leave margin + SLACK at both end points
PITCH_GRID = np.radians(np.arange(-90.0, 90.1, 10.0))
YAW_GRID = np.radians(np.arange(-90.0, 90.1, 15.0))
NEAR = 0.05  #: m beyond the margin: capsules whose bounding sphere is farther are not measured exactly
MAX_DEPTH = 6  #: bisection depth of a motion in path_costs (up to 2^6 intervals)
COL_DEPTH = 2  #: depth of a motion interval that already has a sample inside the margin
PATH_DEPTH = 0  #: depth of the remaining motion intervals of a path already known to be invalid
ORIENTATIONS = ("fixed", "search")

#: the keys an arm problem adds to the fitness keys (``orientation`` checks its own shapes)
ARM_PARAMS: tuple[Param, ...] = (
    Param("robot", None, "any", "robot model name or file; null: the world's robot"),
    Param("margin", DEFAULT_MARGIN, "float", "safety margin added to every link capsule (m)", range=(0.0, None)),
    Param("orientation", "fixed", "any", "'fixed' (one closed-form wrist per problem), 'search' (collision-aware "
          "IK family), 'waypoint' (make_problem: the approach of every waypoint is a decision variable, "
          "PoseProblem, paper 4.5.4), a (pitch, yaw) approach in rad, or {'start': (pitch, yaw), 'goal': "
          "(pitch, yaw)}"),
    Param("depth", MAX_DEPTH, "int", "bisection depth of each joint motion in path_costs (2^depth intervals)",
          range=(1, 20)),
    Param("samples", None, "int", "accepted for compatibility and ignored (path_costs bisects: see depth)",
          range=(1, None)),
    Param("clearance", True, "bool", "report the rigorous smallest clearance along the path (a refined check of "
          "every motion, often most of an arm plan's time); false: clearance at the nodes only, clearance_m null"),
    Param("start_q", None, "any", "joint-space start (robot's joint values, rad; null: the world's, else IK of "
          "the Cartesian start)"),
    Param("goal_q", None, "any", "joint-space goal (robot's joint values, rad; null: the world's, else IK of "
          "the Cartesian goal)"),
    BROAD_PHASE,
    *OBJECTIVE_PARAMS,
)


def waypoint_failure(code: np.ndarray, clr: np.ndarray, margin: float, unreachable: Any) -> Validation | None:
    """The verdict on the first waypoint whose IK ``code`` is 2 (``unreachable(i)`` says why) or 1 (the arm
    collides: clearance ``clr`` below ``margin``), else None."""
    for i in range(len(code)):
        if code[i] == 2:
            return Validation(False, unreachable(i), max(i - 1, 0))
        if code[i] == 1:
            return Validation(False, f"waypoint {i}: the arm collides (clearance {clr[i]:.4f} m < margin "
                                     f"{margin:g} m)", max(i - 1, 0))
    return None


class ConfigurationStates:
    """``points_free`` / ``segments_free`` of a problem whose states map to configurations through its IK
    (``configurations``, ``_inb``, ``motion``): a state is free when its IK is reachable and clear and it is
    inside the box; a segment when both ends are and the joint-space line between their configurations is
    free (rigorous continuous check)."""

    def points_free(self, p: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p, dtype=float))
        _, code, _, _ = self.configurations(p)  # type: ignore[attr-defined]
        return (code == 0) & self._inb(p)  # type: ignore[attr-defined]

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.atleast_2d(np.asarray(a, dtype=float))
        b = np.atleast_2d(np.asarray(b, dtype=float))
        d = self.dim  # type: ignore[attr-defined]
        if a.shape != b.shape or a.shape[-1] != d:
            raise InputError(f"a and b: must have the same shape (n, {d}), got {a.shape} and {b.shape}")
        qa, ca, _, _ = self.configurations(a)  # type: ignore[attr-defined]
        qb, cb, _, _ = self.configurations(b)  # type: ignore[attr-defined]
        ok = (ca == 0) & (cb == 0) & self._inb(a) & self._inb(b)  # type: ignore[attr-defined]
        for i in np.flatnonzero(ok):
            ok[i] = self.motion(qa[i], qb[i])[0]  # type: ignore[attr-defined]
        return ok


class ArmProblem(ConfigurationStates, Problem):
    """Whole-arm planning problem: flange path in Cartesian space, IK + capsules for validity.

    Parameters
    ----------
    world : World or str, an arm world (``robot`` set)
    robot : RobotModel, model name or path; default ``world.robot``
    margin : safety margin (m) added to every capsule, default 0.02
    orientation : ``"fixed"`` (default: one closed-form wrist per problem, see the module
        docstring), ``"search"`` (the collision-aware family :class:`~armplan.robot.ik.SearchIK`), or an explicit
        approach ``(pitch, yaw)`` in rad, or ``{"start": (pitch, yaw), "goal": (pitch, yaw)}``
    depth : bisection depth of each joint motion in :meth:`path_costs` (default 6)
    broad_phase : ``"auto"`` (default), ``"bvh"`` or ``"flat"``: how the collision checks find the obstacles
        near the arm (:mod:`armplan.geometry.bvh`); the results are the same bit for bit
    shortcut : after the planner, shortcut the joint path in joint space (rigorous check on every candidate,
        :mod:`armplan.problems.shortcut`); default False (the paper's pipeline)
    shortcut_iterations : candidate shortcuts tried (default 120)
    objective : what the fitness's length term measures (:mod:`armplan.problems.objectives`): ``"length"``
        (default, the paper's Cartesian polyline length, m), ``"time"`` (stop-to-stop cycle time of the
        joint path, s) or ``"joint"`` (weighted joint travel, s)
    **kw : :class:`~armplan.problems.base.Problem` arguments (alpha, beta, penalty, big_m)

    Attributes
    ----------
    default_waypoints : int, the number of intermediate waypoints population planners should
        use on this problem (4; 13 is too many for a 6-joint arm through a few obstacles, see
        docs/robot.md)
    approach : dict with the chosen start and goal approach ``(pitch, yaw)`` in rad
    """

    default_waypoints = 4
    PARAMS: ClassVar[tuple[Param, ...]] = extend(Problem.PARAMS, *ARM_PARAMS)

    def __init__(self, world: World | str, robot: RobotModel | str | None = None, margin: float = DEFAULT_MARGIN,
                 orientation: Any = "fixed", depth: int = MAX_DEPTH, samples: int | None = None,
                 broad_phase: str = "auto",
                 objective: str = "length", shortcut: bool = False, shortcut_iterations: int = SHORTCUT_ITERATIONS.default,
                 start_q: Any = None, goal_q: Any = None, clearance: bool = True, **kw: Any) -> None:
        super().__init__(world, **kw)
        w = self.world
        if not w.is_arm and robot is None:
            raise InputError(f"world '{w.name}' is a point world: use armplan.PointProblem")
        if w.dim != 3:
            raise InputError(f"world '{w.name}': arm worlds are 3-D")
        v = check(ARM_PARAMS, dict(robot=robot, margin=margin, orientation=orientation, depth=depth,
                                    samples=samples, broad_phase=broad_phase), owner="arm problem")
        margin, depth = v["margin"], v["depth"]
        self.robot = load_robot(robot) if robot is not None else world_robot(w)
        self.frame = w.frame
        self.report_clearance = bool(check(ARM_PARAMS, {"clearance": clearance}, owner="arm problem")["clearance"])
        n = self.robot.dof
        #: joint-space ends (the robot's convention, rad) or None: the IK of the Cartesian ends
        # the world's joint-space ends (armplan-world/2 ``joints``, converted to SI and limit-checked there)
        wq = world_joint_ends(w, self.robot)
        self.start_q = _joint_end(start_q if start_q is not None else wq[0], "start_q", n)
        self.goal_q = _joint_end(goal_q if goal_q is not None else wq[1], "goal_q", n)
        self._ends = [None if q is None else fk(self.robot, q, self.frame)[n, :3, 3].copy()
                      for q in (self.start_q, self.goal_q)]
        #: True: the closed-form FANUC-type position IK; False: numeric IK (any chain, :class:`NumericPointIK`)
        self.analytic = _has_analytic_ik(self.robot, self.frame)
        self.margin = float(margin)
        self.depth = int(depth)
        self.samples = samples  # accepted for compatibility; path_costs bisects instead (``depth``)
        self._char = float(np.linalg.norm(w.upper - w.lower))
        self.objective = check_objective(objective)
        self.timing = JointTiming(self.robot)
        self.shortcut = bool(SHORTCUT.validate(shortcut))
        self.shortcut_iterations = int(SHORTCUT_ITERATIONS.validate(shortcut_iterations))
        self._joint: Any = None
        #: the whole-arm checker; the only owner of the prepared arrays (chain, capsules, obstacles)
        self.collision = ArmCollision(self.robot, w.obstacles, self.margin, self.frame, broad_phase=v["broad_phase"])
        self._cost_settings = PathCostSettings(self.margin, self.margin + NEAR, self.depth, COL_DEPTH, PATH_DEPTH)
        #: the planning IK: :class:`~armplan.robot.ik.ApproachIK` (fixed) or :class:`~armplan.robot.ik.SearchIK`
        self.ik: ApproachIK | SearchIK | NumericPointIK
        if not self.analytic:
            if orientation != "fixed":
                raise InputError(f"orientation: robot '{self.robot.name}' has no analytic IK, only 'fixed' (the "
                                 f"flange orientation of the start) is available, got {orientation!r}")
            self.orientation = "fixed"
            self.approach = {}
            self.ik = self._numeric_ik()
        elif isinstance(orientation, str):
            if orientation not in ORIENTATIONS:
                hint = " ('waypoint' goes through make_problem: PoseProblem)" if orientation == "waypoint" else ""
                raise InputError(f"orientation: must be one of {', '.join(ORIENTATIONS)}, a (pitch, yaw) pair or "
                                 f"a dict with 'start' and 'goal', got {orientation!r}{hint}")
            self.orientation = orientation
            if orientation == "search":
                self.ik = SearchIK(self.collision)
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
        if self.orientation == "fixed" and self.analytic:
            self.ik = ApproachIK(self.robot, self.frame, self.start, self.goal, self.approach["start"],
                                 self.approach["goal"])
        self._warm_up()

    def _warm_up(self) -> None:
        """Run every arm kernel once on a tiny input, so that compiling them (first run on a machine) or
        loading them from numba's cache happens here and not inside a planner's ``time_s``."""
        pts = np.stack([self.start, self.goal])
        self.path_costs(pts[None])
        q = self.configurations(pts)[0]
        self.motion(q[0], q[0])

    @property
    def joint_ends(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """``(start_q, goal_q)``: the joint-space ends, each None where the end is Cartesian."""
        return self.start_q, self.goal_q

    @property
    def start(self) -> np.ndarray:
        """Cartesian start (flange position, planning frame, m): the FK of :attr:`start_q` when that is given."""
        return self.world.start if self._ends[0] is None else self._ends[0]

    @property
    def goal(self) -> np.ndarray:
        """Cartesian goal (flange position, m): the FK of :attr:`goal_q` when that is given."""
        return self.world.goal if self._ends[1] is None else self._ends[1]

    def _numeric_ik(self) -> NumericPointIK:
        """Numeric position IK with the flange orientation of the start (of the mid-range configuration when
        the start is Cartesian), seeded from the start configuration; the joint-space ends are known points."""
        q_ref = self.start_q if self.start_q is not None else self.robot.mid
        rot = fk(self.robot, q_ref, self.frame)[self.robot.dof, :3, :3]
        known = [(p, self.robot.to_urdf(q)) for p, q in zip(self._ends, (self.start_q, self.goal_q)) if p is not None]
        return NumericPointIK(self.robot, self.frame, rot, self.robot.to_urdf(q_ref), known)

    def describe(self) -> dict[str, Any]:
        d = super().describe()
        d.update(robot=self.robot.name, margin=self.margin, frame=self.frame, orientation=self.orientation,
                 objective=self.objective, shortcut=self.shortcut,
                 depth=self.depth, approach_deg={k: [math.degrees(x) for x in v] for k, v in self.approach.items()})
        return d

    # -- IK ------------------------------------------------------------------------------------------
    def _choose_approach(self) -> dict[str, tuple[float, float]]:
        """The per-problem approach (module docstring): max-min end-point clearance on the grid."""
        th, yw = np.meshgrid(PITCH_GRID, YAW_GRID, indexing="ij")
        cand = np.stack([th.ravel(), yw.ravel()], 1)
        # in-plane approaches first, so ties (e.g. yaw at pitch +-90 deg) keep J4 = 0
        cand = cand[np.argsort(np.abs(cand[:, 1]), kind="stable")]
        grid = ApproachIK(self.robot, self.frame, self.start, self.goal, (0.0, 0.0), (0.0, 0.0))
        clr = np.empty((2, len(cand)))
        for k, p in enumerate((self.start, self.goal)):
            pts = np.repeat(p[None], len(cand), 0)
            qu, inf = grid.solve_urdf(pts, cand, LIMIT_MARGIN)
            c = self._clearance_urdf(qu)
            clr[k] = np.where(inf == 0.0, c, -np.inf)
        both = clr.min(axis=0)
        i = int(np.argmax(both))
        if both[i] >= self.margin + SLACK:
            return {"start": tuple(cand[i]), "goal": tuple(cand[i])}
        return {"start": tuple(cand[int(np.argmax(clr[0]))]), "goal": tuple(cand[int(np.argmax(clr[1]))])}

    def _clearance_urdf(self, qu: np.ndarray) -> np.ndarray:
        # = clearances_urdf(qu).min(axis=1) bit for bit, without the self pairs that cannot be the minimum
        return self.collision.min_clearances_urdf(qu)

    def configurations(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """IK of flange positions ``(n, 3)``: ``q`` (FANUC), ``code`` (0 free, 1 arm collides, 2 unreachable),
        ``infeasibility`` (m + rad, 0 unless unreachable), ``clearance`` (m, bare capsules, no margin)."""
        p = np.asarray(p, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or not np.all(np.isfinite(p)):
            raise InputError(f"points: must be a finite (n, 3) array, got shape {p.shape}")
        if isinstance(self.ik, SearchIK):
            return self.ik.solve(p)
        qu, inf = self.ik.solve_urdf(p)
        clr = self._clearance_urdf(qu)
        code = np.where(inf > 0.0, 2, np.where(clr < self.margin, 1, 0))
        return self.robot.from_urdf(qu), code, np.where(inf > 0.0, inf, 0.0), clr

    def end_configurations(self) -> tuple[np.ndarray, np.ndarray]:
        """Start and goal configurations ``(2, dof)`` (the joint-space ends where given, else IK) and their
        codes ``(2,)`` (0 free, 1 the arm collides or a limit is violated, 2 unreachable)."""
        q, code, _, _ = self.configurations(np.stack([self.start, self.goal]))
        for k, qk in enumerate((self.start_q, self.goal_q)):
            if qk is not None:
                q[k] = qk
                ok = bool(self.robot.within_limits(qk[None])[0]) and self.robot_clearance(qk)[0] >= self.margin
                code[k] = 0 if ok else 1
        return q, code

    def _inb(self, p: np.ndarray) -> np.ndarray:
        return np.all((p >= self.lower) & (p <= self.upper), axis=-1)

    def motion(self, qa: np.ndarray, qb: np.ndarray, clearance: bool = False) -> MotionCheck:
        """Rigorous continuous check of the joint line ``qa -> qb`` (FANUC) against the obstacles with the
        margin (:meth:`~armplan.robot.collision.ArmCollision.motion_check`); limits are not checked here."""
        return self.collision.motion_check(qa, qb, clearance)

    def joint_path_costs(self, qu: np.ndarray, known: np.ndarray | None = None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Graded collision cost of joint paths ``qu (P, M, 6)`` (**URDF** values) with this problem's margin
        and depth: ``(penetration + unresolved deficit (m), bad count, colliding)`` per path; a path with
        ``colliding == False`` has every joint motion free (the population kernel's guarantee).
        ``known[p]``: the caller already knows path ``p`` invalid (it is only graded coarsely)."""
        qu = np.ascontiguousarray(qu, dtype=float)
        if known is None:
            known = np.zeros(len(qu), dtype=bool)
        pen, unres, nbad, _ = self.collision.path_costs_urdf(qu, self._cost_settings, known)
        return pen + unres, nbad, nbad > 0

    # -- Problem interface -------------------------------------------------------------------------
    def path_costs(self, paths: np.ndarray) -> PathCosts:
        paths = np.asarray(paths, dtype=float)
        if paths.ndim != 3 or paths.shape[2] != 3:
            raise InputError(f"paths: must have shape (P, M, 3), got {paths.shape}")
        npth, m, _ = paths.shape
        length = np.linalg.norm(np.diff(paths, axis=1), axis=2).sum(axis=1)
        flat = np.ascontiguousarray(paths.reshape(-1, 3))
        if isinstance(self.ik, SearchIK):
            q, _, infeas, _ = self.ik.solve(flat)
            qu = self.robot.to_urdf(q)
        else:
            qu, infeas = self.ik.solve_urdf(flat)
        infeas = infeas.reshape(npth, m)
        unreach = infeas > 0.0
        out = ~self._inb(paths)
        known = np.ascontiguousarray(unreach.any(axis=1) | out.any(axis=1))  # invalid anyway: coarse grade
        n = self.robot.dof
        pen, unres, nbad, _ = self.collision.path_costs_urdf(qu.reshape(npth, m, n), self._cost_settings, known)
        if self.objective != "length":  # what the robot does: measured on the joint path
            length = self.timing.measure(self.objective, self.robot.from_urdf(qu).reshape(npth, m, n))
        colliding = (nbad > 0) | unreach.any(axis=1) | out.any(axis=1)
        violation = ((pen + unres) / self._char + unreach.sum(axis=1) + infeas.sum(axis=1) + out.sum(axis=1)
                     + 0.001 * nbad)
        return PathCosts(length=length, violation=violation, colliding=colliding)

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
            n = self.robot.dof
            if q.shape != (len(path), n):
                return Validation(False, f"joint_path must have shape ({len(path)}, {n}), got {q.shape}")
            fl = self.flange_positions(q)
            err = np.linalg.norm(fl - path, axis=1)
            if err.max() > 1e-6:
                i = int(np.argmax(err))
                return Validation(False, f"joint_path[{i}] puts the flange {err[i]:.3g} m from waypoint {i}", i)
            return self.validate_joint_path(q)
        q, code, infeas, clr = self.configurations(path)
        bad = waypoint_failure(code, clr, self.margin, lambda i: f"waypoint {i} {self._fmt(path[i])} is out of reach")
        return bad if bad is not None else self.validate_joint_path(q)

    def validate_joint_path(self, q: np.ndarray, motions: bool = True) -> Validation:
        """Exact check of a joint path ``(n, 6)`` (FANUC): limits, every node free, every joint-space
        line between consecutive nodes free (rigorous continuous check). Start and goal must be the
        flange's end points. ``motions=False``: limits, ends and nodes only (the lines proven by the caller)."""
        q = np.asarray(q, dtype=float)
        n = self.robot.dof
        if q.ndim != 2 or q.shape[1] != n or len(q) < 2 or not np.all(np.isfinite(q)):
            return Validation(False, f"joint path must be a finite (n >= 2, {n}) array")
        fl = self.flange_positions(q[[0, -1]])
        if not (np.allclose(fl[0], self.start, atol=1e-6) and np.allclose(fl[1], self.goal, atol=1e-6)):
            return Validation(False, "joint path does not put the flange at the start and the goal")
        inl = self.robot.within_limits(q)
        if not inl.all():
            i = int(np.flatnonzero(~inl)[0])
            return Validation(False, f"node {i}: joint limits violated", max(i - 1, 0))
        if not motions:  # the cheap part of the check: every node free, all nodes in one call
            clr = self.robot_clearance(q)
            for i in np.flatnonzero(clr < self.margin)[:1]:
                return Validation(False, f"node {i}: the arm collides (clearance {clr[i]:.4f} m, margin "
                                         f"{self.margin:g} m)", max(i - 1, 0), {"clearance_m": float(clr[i])})
        for i in range(len(q) - 1 if motions else 0):
            free, cmin, _, s_hit = self.motion(q[i], q[i + 1])
            if not free:
                return Validation(False, f"segment {i}: the arm collides along the joint motion (at s = {s_hit:.3f}, "
                                         f"clearance {cmin:.4f} m, margin {self.margin:g} m)", i, {"clearance_m": cmin})
        return Validation(True)

    def check_endpoints(self) -> tuple[Status, str] | None:
        pts = np.stack([self.start, self.goal])
        if self.start_q is not None and self.goal_q is not None:
            # joint-space ends: no IK to run (it cost about a tenth of a MotionBenchMaker plan, for nothing)
            code, clr = np.zeros(2, np.int64), np.full(2, np.nan)
        else:
            _, code, _, clr = self.configurations(pts)
        for k, qk in enumerate((self.start_q, self.goal_q)):
            if qk is not None:  # a joint-space end: its limits and clearance, no IK
                status, label = ((Status.INVALID_START, "start_q"), (Status.INVALID_GOAL, "goal_q"))[k]
                if not self.robot.within_limits(qk[None])[0]:
                    return status, f"{label} violates the joint limits of {self.robot.name}"
                c = float(self.robot_clearance(qk)[0])
                if c < self.margin:
                    # clear of contact but inside the safety margin (MoveIt checks with none): say how to plan it
                    hint = (f"; it is clear of contact, within the margin: --set margin={math.floor(max(c, 0.0) * 1e3) / 1e3:g} or less "
                            "plans it") if c >= 0.0 else ""
                    return status, (f"{label}: the arm collides (clearance {c:.4f} m, margin {self.margin:g} m; "
                                    f"{self.nearest_contact(qk)}{hint})")
                code[k] = 0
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
        if not self.analytic:
            return "the numeric IK found no configuration within the limits at the start's flange orientation"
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
        cnodes = cmin = float(self.robot_clearance(q).min())
        dev = 0.0
        for i in range(len(path) - 1):
            if self.report_clearance:
                cmin = min(cmin, self.motion(q[i], q[i + 1], clearance=True)[1])
            s = np.linspace(0.0, 1.0, 17)[1:-1, None]
            fl = self.flange_positions(q[i] + s * (q[i + 1] - q[i]))
            a, b = path[i], path[i + 1]
            ab = b - a
            tt = np.clip(((fl - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
            dev = max(dev, float(np.linalg.norm(fl - (a + tt[:, None] * ab), axis=1).max()))
        if not self.report_clearance:
            return {"joint_path": q.tolist(), "clearance_m": None, "clearance_nodes_m": cnodes, "margin_m": self.margin,
                    "objective": self.objective, "duration_stop_to_stop_s": float(self.timing.duration(q)),
                    "joint_travel_s": float(self.timing.travel(q)), "clearance_beyond_margin_m": None,
                    "robot": self.robot.name, "joint_convention": self._convention(), "flange_deviation_m": dev,
                    "orientation": self.orientation}
        return {"joint_path": q.tolist(), "clearance_m": cmin, "margin_m": self.margin,
                "objective": self.objective, "duration_stop_to_stop_s": float(self.timing.duration(q)),
                "joint_travel_s": float(self.timing.travel(q)),
                "clearance_beyond_margin_m": cmin - self.margin, "robot": self.robot.name,
                "joint_convention": self._convention(), "flange_deviation_m": dev, "orientation": self.orientation}

    def _convention(self) -> str:
        return "URDF, rad" if self.robot._map_identity else "FANUC, rad"

    # -- after the planner ------------------------------------------------------------------------
    def joint_problem(self) -> Any:
        """This arm in joint space (:class:`~armplan.problems.joint.JointProblem`, same objective), cached."""
        if self._joint is None:
            from .joint import JointProblem  # joint.py builds on this module

            self._joint = JointProblem(self, objective=self.objective)
        return self._joint

    def joint_cost(self, q: np.ndarray) -> float:
        """The objective's measure of one joint path ``(n, 6)``: flange polyline length (m) for ``length``."""
        if self.objective == "length":
            return self.length(self.flange_positions(q))
        return float(self.timing.measure(self.objective, np.asarray(q, dtype=float)))

    def polish(self, result: Any) -> Any:
        """With ``shortcut=True``: the joint-space shortcut pass (:mod:`armplan.problems.shortcut`) on the
        result's joint path; ``path`` becomes the flange positions of the new joint nodes."""
        if not (self.shortcut and result.success and result.joint_path is not None):
            return result
        q, info = polish_result(self, result, np.asarray(result.joint_path, dtype=float),
                                self.shortcut_iterations)
        fl = self.flange_positions(q)
        extras = {**result.extras, **self.finalize(fl, joint_path=q), "shortcut": info}
        return replace_path(result, fl, self.length(fl), extras)

    def flange_positions(self, q: np.ndarray) -> np.ndarray:
        """Flange positions ``(n, 3)`` in the planning frame of configurations ``(n, 6)`` (FANUC)."""
        return fk(self.robot, np.atleast_2d(np.asarray(q, dtype=float)), self.frame)[:, self.robot.dof, :3, 3]

    def nearest_contact(self, q: np.ndarray) -> str:
        """Which link comes closest to what at one configuration ``(dof,)`` (model convention), for messages:
        ``"nearest: link 'base_link' and world.obstacles[0] (id 'table')"`` or a self pair.

        The obstacle is found by bisecting the obstacle set with throw-away checkers (about ``log2 N`` of
        them): slow next to a verdict, so only for the error path."""
        col = self.collision
        names = self.robot.link_names
        owner = np.asarray(self.robot.capsules.owner)
        qu = self.robot.to_urdf(np.asarray(q, dtype=float)[None])
        cl = col.clearances_urdf(qu)[0]
        k = int(np.argmin(cl))
        if k >= col.n_capsules:  # a self pair (shifted entries, as the verdict compares them)
            pa, pb = col.capsules.pair_a[k - col.n_capsules], col.capsules.pair_b[k - col.n_capsules]
            return f"nearest: links '{names[owner[pa]]}' and '{names[owner[pb]]}' (self-collision)"
        obs, idx = col.obstacles, np.arange(len(col.obstacles))
        while len(idx) > 1:  # keep the half that holds the smallest clearance of capsule k
            half = idx[:len(idx) // 2]
            sub = ArmCollision(self.robot, obs.select(half), col.margin, col.frame, self_collision=False)
            idx = half if sub.clearances_urdf(qu)[0, k] <= cl[k] else idx[len(idx) // 2:]
        w, i = self.world, int(idx[0])
        where = f"world.obstacles[{w.obstacle_order[i]}]" if len(w.obstacle_order) > i else f"obstacle {i}"
        oid = w.obstacle_ids[i] if len(w.obstacle_ids) > i and w.obstacle_ids[i] else ""
        kind = obs.kind_of(i)[0].replace("_", " ")
        return f"nearest: link '{names[owner[k]]}' and {where} ({kind}{f', id {oid!r}' if oid else ''})"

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
                cmin = min(cmin, self.motion(q[i], q[i + 1], clearance=True)[1])
        else:
            cmin = float("nan")
        return {"length_m": self.length(ref), "clearance_m": cmin, "margin_m": self.margin, "valid": bool(v.valid),
                "reason": v.reason}


def _joint_end(q: Any, field: str, dof: int) -> np.ndarray | None:
    """A joint-space end as a read-only ``(dof,)`` array, or ``None``; an :class:`InputError` naming ``field``."""
    if q is None:
        return None
    try:
        a = np.array(q, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{field}: must be a list of {dof} joint values (rad), got {q!r}") from None
    if a.shape != (dof,) or not np.all(np.isfinite(a)):
        raise InputError(f"{field}: must be {dof} finite joint values (rad), got shape {a.shape}")
    a.setflags(write=False)
    return a


def _has_analytic_ik(robot: RobotModel, frame: str | None) -> bool:
    """Does the closed-form position IK of the FANUC-type 6R arms apply to ``robot`` in ``frame``?"""
    if robot.dof != 6:
        return False
    try:
        _aligned_params(robot, frame, "the arm IK")
    except ArmplanError:
        return False
    return True
