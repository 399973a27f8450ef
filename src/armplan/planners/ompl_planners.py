"""OMPL's geometric planners on armplan problems (registered only when ``ompl`` imports).

Every planner of the wheel (``ompl:RRTConnect``, ``ompl:RRTstar``, ``ompl:InformedRRTstar``,
``ompl:BITstar``, ...) is a :class:`~armplan.planners.base.Planner` subclass, so its results go
through the same exact validation and redundant-node removal as armplan's own planners.

Validity is armplan's own geometry, never OMPL's sampling of a motion:

* the ``StateValidityChecker`` calls ``problem.points_free`` on the state;
* a custom ``MotionValidator`` (a Python subclass of ``ompl.base.MotionValidator``, which the
  wheel's bindings allow) calls ``problem.segments_free`` on the motion, the exact segment test,
  so no motion resolution can step over a thin obstacle.

Path simplification is OMPL's ``PathSimplifier`` (shortcutting, B-spline smoothing, vertex
collapsing), run inside the wall-time budget: ``solve`` gets ``1 - simplify_share`` of the
remaining budget and the simplifier the rest, with at least one full pass (measured: one pass
costs about 50 ms on the 2-D worlds with Python validity callbacks; with the default
``simplify_share = 0.3`` that pass overruns a 0.1 s budget by a few tens of milliseconds, because
giving ``solve`` less than 70 ms often leaves it without any solution. ``time_s`` reports the true
wall time, overrun included). ``raw_nodes`` reports the states of the planner's own
solution path before simplification.

Termination: the wall-time budget ``time_limit_s``, and ``stop_at_solution``, which does not depend
on the machine's speed: the path-length objective gets an infinite cost threshold, so every planner,
the asymptotically optimal ones included (RRT*, BIT*, FMT*, ...), returns at its first exact solution
(then simplified) and ``time_limit_s`` is only a cap. (A Python ``PlannerTerminationCondition`` is not
used: PRM-type planners poll it from their roadmap thread, which deadlocks on the interpreter lock.)

OMPL's random generator is process-global and, once started, cannot be re-seeded
deterministically: results are not reproducible by seed (the seed is still recorded).
"""
from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ..errors import unknown
from ..params import Param
from ..problems import Problem
from ..result import Status
from .base import Outcome, Planner, register, registry

ou.setLogLevel(ou.LOG_NONE)  # library code never prints

#: planners of the wheel that plan in a geometric state space from a start to a goal state
OMPL_PLANNERS = ("RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "SORRTstar", "BITstar", "AORRTC",
                 "PRM", "PRMstar", "FMT", "BFMT", "KPIECE1", "BKPIECE1", "LBKPIECE1")
_seeded = [False]


class _ExactMotionValidator(ob.MotionValidator):
    """Motion validity by armplan's exact segment test."""

    def __init__(self, si: Any, problem: Problem, dim: int) -> None:
        super().__init__(si)
        self._problem, self._dim = problem, dim
        self.calls = 0

    def checkMotion(self, s1: Any, s2: Any, *rest: Any) -> bool:  # noqa: N802 (OMPL's name)
        self.calls += 1
        d = self._dim
        a = np.array([[s1[i] for i in range(d)]])
        b = np.array([[s2[i] for i in range(d)]])
        return bool(self._problem.segments_free(a, b)[0])


class OmplPlanner(Planner):
    """Base of the ``ompl:*`` planners; subclasses set ``name`` and ``ompl_class``."""

    ompl_class: ClassVar[str] = ""
    reference: ClassVar[str] = "OMPL (Sucan, Moll, Kavraki 2012), ompl.kavrakilab.org"
    PARAMS: ClassVar[tuple[Param, ...]] = (
        Param("time_limit_s", 0.1, "float", "wall-time budget in seconds (OMPL planners run on wall time)",
              range=(0.0, None), open=(True, False)),
        Param("range", None, "float", "the planner's maximum motion length (setRange); null: OMPL's default",
              range=(0.0, None), open=(True, False)),
        Param("simplify", True, "bool", "run OMPL's PathSimplifier inside the budget"),
        Param("simplify_share", 0.3, "float", "share of the remaining budget left to the simplifier",
              range=(0.0, 1.0), open=(False, True)),
        Param("stop_at_solution", False, "bool", "end the search at the first exact solution (then simplify)"),
    )
    supports_time_budget: ClassVar[bool] = True

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        if deadline is None:
            deadline = time.perf_counter() + float(self.params["time_limit_s"])
        if not _seeded[0]:
            # OMPL's RNG is process-wide; seeding again after sampling started is not deterministic
            ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
            _seeded[0] = True
        d = problem.dim
        space = ob.RealVectorStateSpace(d)
        bounds = ob.RealVectorBounds(d)
        for i in range(d):
            bounds.setLow(i, float(problem.lower[i]))
            bounds.setHigh(i, float(problem.upper[i]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        checks = [0]

        def state_valid(s: Any) -> bool:
            checks[0] += 1
            return bool(problem.points_free(np.array([[s[i] for i in range(d)]]))[0])

        si.setStateValidityChecker(state_valid)
        mv = _ExactMotionValidator(si, problem, d)
        si.setMotionValidator(mv)
        si.setup()
        pdef = ob.ProblemDefinition(si)
        start, goal = space.allocState(), space.allocState()
        for i in range(d):
            start[i] = float(problem.start[i])
            goal[i] = float(problem.goal[i])
        pdef.setStartAndGoalStates(start, goal)
        objective = ob.PathLengthOptimizationObjective(si)
        if self.params["stop_at_solution"]:
            # any solution satisfies an infinite threshold: the optimising planners (RRT*, PRM*, BIT*, ...)
            # then return at their first exact solution, which they add to pdef only when they return
            objective.setCostThreshold(ob.Cost(float("inf")))
        pdef.setOptimizationObjective(objective)
        planner = getattr(og, self.ompl_class)(si)
        if self.params["range"] is not None and hasattr(planner, "setRange"):
            planner.setRange(float(self.params["range"]))
        planner.setProblemDefinition(pdef)
        planner.setup()
        t_solve = time.perf_counter()
        remaining = deadline - t_solve
        share = float(self.params["simplify_share"]) if self.params["simplify"] else 0.0
        status = planner.solve(max(1e-3, (1.0 - share) * remaining))
        t_solve = time.perf_counter() - t_solve
        st = status.getStatus() if hasattr(status, "getStatus") else status
        extras = {"ompl_status": status.asString() if hasattr(status, "asString") else str(status),
                  "state_checks": checks[0], "motion_checks": mv.calls, "solve_s": t_solve}
        if not pdef.hasExactSolution():
            msg = f"OMPL {self.ompl_class}: {extras['ompl_status']}"
            if st == ob.PlannerStatus.INVALID_START:
                return Outcome(None, Status.INVALID_START, msg, extras=extras)
            if st == ob.PlannerStatus.INVALID_GOAL:
                return Outcome(None, Status.INVALID_GOAL, msg, extras=extras)
            return Outcome(None, Status.BUDGET_EXHAUSTED, msg, extras=extras)
        path = pdef.getSolutionPath()

        def points() -> np.ndarray:
            pts = np.array([[path.getState(k)[i] for i in range(d)] for k in range(path.getStateCount())])
            # AORRTC's solution for a free straight line comes back as [goal, goal] (seen on the suite's
            # 3-D worlds): the path must join start and goal, the exact validation checks what is added
            tol = 1e-9 * float(np.linalg.norm(problem.upper - problem.lower))
            if len(pts) == 0 or np.abs(pts[0] - problem.start).max() > tol:
                pts = np.concatenate([np.asarray(problem.start, float)[None], pts.reshape(-1, d)])
            if np.abs(pts[-1] - problem.goal).max() > tol:
                pts = np.concatenate([pts, np.asarray(problem.goal, float)[None]])
            return pts

        raw_pts = points()
        refined = None
        if self.params["simplify"]:
            t_simp = time.perf_counter()
            ps = og.PathSimplifier(si)
            ps.simplify(path, max(0.0, deadline - time.perf_counter()), True)
            extras["simplify_s"] = time.perf_counter() - t_simp
            refined = points()
        # raw_path / raw_nodes: the planner's own solution; the simplified path is what is pruned
        return Outcome(raw_pts, Status.EXACT, "", iterations=0, evaluations=checks[0] + mv.calls, extras=extras,
                       refined=refined)


def _make_class(name: str) -> type[OmplPlanner]:
    cls = type(f"Ompl{name}", (OmplPlanner,), {
        "name": f"ompl:{name}", "ompl_class": name,
        "description": f"OMPL {name} with armplan's exact validity (point and segment checks)",
        "__module__": __name__,
    })
    return cls


for _n in OMPL_PLANNERS:
    if hasattr(og, _n) and f"ompl:{_n}" not in registry:
        globals()[f"Ompl{_n}"] = register(_make_class(_n))


def make(name: str, **params: Any) -> Planner:
    """The ``ompl:NAME`` planner with ``params``; unknown names raise with a did-you-mean."""
    if name in registry:
        return registry[name](**params)
    raise unknown("planner", name, [k for k in registry if k.startswith("ompl:")])
