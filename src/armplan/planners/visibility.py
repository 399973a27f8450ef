"""Exact planner for 2-D point worlds: the tangent visibility graph of :mod:`armplan.optimum`.

The optimum among circles and axis-aligned boxes is computed exactly (Dijkstra over tangent
segments, box corners and arcs). The returned path is the optimum around the obstacles grown by
``margin`` (relative to the bounds diagonal), with every arc replaced by its circumscribed polygon
(``arc_step`` radians per chord), so that it passes the conservative validator like every other
planner's path; ``extras["exact_length"]`` is the exact optimum, ``length`` the returned polyline's
(a few 1e-6 relative longer). A world without a path is answered ``no-solution`` with the reason.
"""
from __future__ import annotations

import math

import numpy as np

from ..params import Param
from ..problem import Problem
from ..result import Status
from .base import TIME_LIMIT, Outcome, Planner, register


@register
class Visibility(Planner):
    """Exact 2-D shortest path among circles and boxes (tangent visibility graph with arcs); 2-D point
    worlds only

    References
    ----------
    Lozano-Perez & Wesley 1979 (visibility graphs); tangent graphs with arcs, e.g. Liu & Arimoto 1992
    """

    name = "visibility"
    PARAMS = (
        Param("arc_step", 0.05, "float", "radians per chord of the polygon that replaces every arc",
              range=(0.0, 1.0), open=(True, False)),
        Param("margin", 1e-6, "float", "obstacle growth relative to the bounds diagonal (the path must pass "
              "the conservative validator)", range=(0.0, 1e-3), open=(True, False)),
        TIME_LIMIT,
    )
    supports_time_budget = False

    def warm_up(self, problem: Problem) -> None:
        from .. import _jit
        from ..optimum import exact_applies, warm_up

        if exact_applies(problem.world):
            _jit.warm_up(("optimum",), warm_up)

    def not_applicable(self, problem: Problem) -> str | None:
        from ..optimum import exact_applies

        w = problem.world
        if exact_applies(w):
            return None
        return (f"planner '{self.name}': exact only for 2-D point worlds, got "
                f"{'an arm world' if w.is_arm else f'a {w.dim}-D world'} '{w.name}'")

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        from ..optimum import shortest_path

        w = problem.world
        length, poly = shortest_path(w, arc_step=float(self.params["arc_step"]),
                                     margin=float(self.params["margin"]))
        if not math.isfinite(length):
            return Outcome(None, Status.NO_SOLUTION,
                           "no path exists: the exact visibility graph does not connect start and goal",
                           extras={"exact_length": math.inf})
        return Outcome(poly, Status.EXACT, "exact optimum (tangent visibility graph)", iterations=1,
                       extras={"exact_length": float(length)})
