"""RRT-Connect plus shortcutting in joint space, compiled: one serial numba call plans a whole problem.

The same algorithm as :mod:`armplan.planners.rrt_connect_joint` (its Python reference) with the same motion
check (:meth:`JointProblem.segments_free`'s verdict kernel, conservative and continuous), and the problem's
post-processing (node removal, corner cuts, random shortcuts with the length objective) inside the same
call: see :mod:`armplan.planners._rrtc_kernel`. Every joint line of the finished path lies on a line the kernel
proved with the verdict kernel of ``JointProblem.validate`` (the kernel's proof log, checked here by
``witnesses_hold``), so the base class does not prove it a second time: it checks the ends, limits, bounds and
nodes (``validate(path, motions=False)``). ``reprove=True`` (session 5) proves the lines again; a path that
failed a check would make the result fall back to the raw path's checks (it cannot happen while both use the
same kernel, and is tested). Why: the second proof cost about a fifth of a MotionBenchMaker problem.

Two choices beyond session 4's pass, both parameters (``shortcut_floor=0, shortcut_patience=0`` is that
pass): node removal and shortcuts refuse a line that comes closer to an obstacle than half its ends' clearance
(``shortcut_floor``), because the proof of a line that grazes an obstacle costs thousands of samples (one
MotionBenchMaker line: 3154 samples at 0.00 mm) and the base class proves the finished path again; and the
random shortcuts stop after ``shortcut_patience`` candidates in a row without a shorter path. Measured in
docs/mbm.md (session 5).

Seeded: the solve's generator seeds the kernel's own xoshiro256** state, so the same seed gives the same
path. Budgets are kept inside the compiled loop: iterations, tree nodes, motion checks (``max_checks``, the
work budget) and the wall-time limit.

With an objective other than ``length`` the kernel only removes nodes and the problem's own shortcut pass
(:mod:`armplan.problems.shortcut`, in Python) follows, as for every other planner.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .. import _jit
from ..params import Param
from ..problems import JointProblem, Problem
from ..result import Status
from . import _rrtc_kernel as K
from .base import TIME_LIMIT, Outcome, register
from .rrt_connect_joint import RRTConnectJoint

_STATUS = {K.MAX_ITERATIONS: Status.BUDGET_EXHAUSTED, K.MAX_NODES: Status.BUDGET_EXHAUSTED,
           K.TIME_LIMIT: Status.BUDGET_EXHAUSTED, K.WORK_LIMIT: Status.BUDGET_EXHAUSTED}


def seed_state(rng: np.random.Generator) -> np.ndarray:
    """Four uint64 words of generator state drawn from ``rng`` (never all zero: xoshiro's one bad state)."""
    s = rng.integers(0, 2**63, size=4, dtype=np.int64).astype(np.uint64) * np.uint64(2) + np.uint64(1)
    return s


@register
class RRTConnectCompiled(RRTConnectJoint):
    """RRT-Connect plus shortcutting in joint space, one compiled call per problem (numba); edges checked with
    the rigorous continuous whole-arm check; returns a joint path

    Arm and joint problems only (joint-space ends or the IK configurations of start and goal); an arm problem
    is planned through its joint problem and returned in the arm's form, as by ``rrt_connect_joint``.

    References
    ----------
    J. J. Kuffner, S. M. LaValle, RRT-Connect: an efficient approach to single-query path planning,
    IEEE ICRA 2000; R. Geraerts, M. H. Overmars, Creating high-quality paths for motion planning, IJRR 2007
    """

    name = "rrt_connect_compiled"
    requires_arm = True
    PARAMS = (
        Param("step_size", 0.5, "float", "maximum edge length in joint space (rad, Euclidean over the joints; 0.3 "
              "until session 6)",
              range=(0.0, None), open=(True, False)),
        # budgets for robots much harder than the Panda: MotionBenchMaker's Fetch (torso + 7 joints) needs a median
        # 5,000 and up to 880,000 RRT-Connect iterations (VAMP's published counts); 20,000 solved 62 % of it
        Param("max_iterations", 1_000_000, "int", "extensions before giving up", range=(1, None)),
        Param("max_nodes", 500_000, "int", "total tree size at which to give up", range=(2, None)),
        Param("max_checks", 20_000_000, "int", "motion checks before giving up (the work budget)", range=(1, None)),
        Param("shortcut_iterations", None, "int",
              "random shortcut candidates after the corner cuts; null: the problem's (0 when its shortcut is off)",
              range=(0, None)),
        Param("shortcut_floor", 0.5, "float", "node removal and shortcuts refuse a line that comes closer to an "
              "obstacle than this share of its ends' clearance (capped at 1 cm); 0: the session-4 pass",
              range=(0.0, 1.0)),
        Param("shortcut_patience", 3, "int", "random shortcuts stop after this many candidates in a row "
              "without a shorter path (5 until session 6); 0: all of them", range=(0, None)),
        Param("coarse_axes", True, "bool", "motion checks bound the joints' axis distances from each collision "
              "link's bounding-sphere centre instead of every capsule (cheaper samples, a looser speed bound, the "
              "same rigour); false: session 5's check"),
        Param("prune_entries", True, "bool", "motion checks do not measure again, inside an interval, the "
              "clearance entries (links, link pairs) already proven free on all of it (fewer exact distances per "
              "sample, never more samples, the same rigour); false: session 6's check"),
        Param("reprove", False, "bool", "prove the finished path's joint lines again in the base class (session 5) "
              "instead of trusting the kernel's proof log (every segment on a line the kernel proved)"),
        TIME_LIMIT,
    )

    def warm_up(self, problem: Problem) -> None:
        """Compile the kernel once per process on the problem's own array types (a one-check budget)."""
        if not isinstance(problem, JointProblem):
            return
        lim, chk = problem.checker_arrays()

        def run() -> None:
            # every argument given, as in _plan: the same compiled signature (see ArmCollision.motion_free_urdf)
            K.rrtc_plan(problem.start, problem.goal, lim, chk, seed_state(np.random.default_rng(0)), 0.3, 1, 4, 1,
                        0.0, 1, 0.0, 0, True, True)

        _jit.warm_up(("rrt_connect_compiled", problem.dim, lim[6]), run)

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        jp: Any = problem
        p = self.params
        lim, chk = jp.checker_arrays()
        length = jp.objective == "length"
        sc = p["shortcut_iterations"]
        if sc is None:
            sc = jp.shortcut_iterations if jp.shortcut else 0
        step = float(p["step_size"])
        status, raw, q, it, checks, nodes, acc, scn, stats, wit = K.rrtc_plan(
            np.ascontiguousarray(jp.start, dtype=float), np.ascontiguousarray(jp.goal, dtype=float), lim, chk,
            seed_state(rng), step, int(p["max_iterations"]), int(p["max_nodes"]), int(p["max_checks"]),
            -1.0 if deadline is None else float(deadline), int(sc) if length else 0, float(p["shortcut_floor"]),
            int(p["shortcut_patience"]), bool(p["coarse_axes"]), bool(p["prune_entries"]))
        extras: dict[str, Any] = {"tree_nodes": int(nodes), "step_size_rad": step, "motion_checks": int(checks),
                                  "samples": {k: int(v) for k, v in zip(
                                      ("search_checks", "search_samples", "removal_checks", "removal_samples",
                                       "shortcut_checks", "shortcut_samples"), stats)}}
        if status != K.FOUND:
            return Outcome(None, _STATUS[status], f"no joint path after {it} iterations ({nodes} tree nodes, "
                                                  f"{checks} motion checks): {K.STATUS_TEXT[status]}",
                           int(it), int(checks), extras=extras)
        if length:
            extras["shortcut"] = {"objective": "length", "before": float(jp.length(raw)),
                                  "after": float(jp.length(q)), "accepted": int(acc), "checked": int(scn),
                                  "iterations": int(sc), "compiled": True, "floor": float(p["shortcut_floor"]),
                                  "patience": int(p["shortcut_patience"])}
        # the proof log: each segment of q lies on a line the kernel proved; then the base class does not prove
        # the path a second time (only its cheap node checks), unless ``reprove`` asks for it
        proven = length and not p["reprove"] and bool(K.witnesses_hold(q, wit))
        extras["proof"] = "kernel" if proven else "base class"
        # with another objective the problem's own shortcut pass follows (base: prune + polish)
        return Outcome(raw, Status.EXACT, "", int(it), int(checks), extras=extras, refined=q, polished=length,
                       proven=proven)
