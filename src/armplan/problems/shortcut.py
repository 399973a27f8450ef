"""Joint-space shortcutting after any planner, every candidate motion proven free by the rigorous check.

Corner cuts, then random shortcutting (Geraerts & Overmars 2007, "Creating high-quality paths for
motion planning"): each interior node is first replaced, where that is better and free, by a point of
the segment before it joined straight to the next node; then pick two points on the joint path (on segments ``i < j``, at uniform fractions), and replace the
piece between them by the straight joint line when that is (1) better for the problem's objective and
(2) proven free by :meth:`JointProblem.segments_free` (the continuous whole-arm check with the margin;
both new nodes inside the limits and their flange inside the bounds). The two cut pieces lie on joint
lines that were already proven free, so the new path is free whenever the new line is; the finished
path is validated exactly once more before it replaces the planner's.

Better means a smaller value of the objective's measure (:mod:`armplan.problems.objectives`): the
stop-to-stop duration for ``time``, the weighted travel for ``joint``, the flange polyline length
(Cartesian problem) or the joint-space length (joint problem) for ``length``. Removing a node never
increases any of them (they are sums of subadditive segment costs), so the planner's pruned path is the
start. Seeded: the same seed gives the same path.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from ..result import PlanResult

from .objectives import SHORTCUT_ITERATIONS as _ITER

SHORTCUT_ITERATIONS = _ITER.default  #: random candidate shortcuts tried per path (default)
CORNER_FRACTIONS = (0.5, 0.8, 0.95)  #: where on the segment before a node its corner cut starts


def shortcut_joint_path(q: np.ndarray, cost: Callable[[np.ndarray], float],
                        segment_free: Callable[[np.ndarray, np.ndarray], bool], rng: np.random.Generator,
                        iterations: int = SHORTCUT_ITERATIONS) -> tuple[np.ndarray, int, int]:
    """Shortcut a valid joint path ``q (n, 6)`` (module docstring).

    Parameters
    ----------
    cost : path ``(m, 6)`` -> objective value (smaller is better)
    segment_free : ``(a, b)`` -> is the joint line ``a -> b`` free (rigorous)
    rng : seeded generator; ``iterations`` candidates are drawn

    Returns
    -------
    (path, accepted, checked): the shortened path, the number of accepted shortcuts and of motion checks.
    """
    q = np.array(q, dtype=float)
    best = cost(q)
    accepted = checked = 0
    # first, deterministically, every corner cut short: node k replaced by a point of the segment before it
    # (which also removes tiny segments a population leaves next to a node), then random pairs
    corners = [(k - 1, t, k, 1.0) for k in range(len(q) - 2, 0, -1) for t in CORNER_FRACTIONS]
    for it in range(len(corners) + int(iterations)):
        n = len(q)
        if n < 3:
            break
        if it < len(corners):
            i, ta, j, tb = corners[it]
            if j >= n - 1:
                continue
        else:
            i, j = np.sort(rng.choice(n - 1, size=2, replace=False))
            ta, tb = rng.random(2)
        a = q[i] + ta * (q[i + 1] - q[i])
        b = q[j] + tb * (q[j + 1] - q[j])
        parts = [q[:i + 1], a[None]] if ta > 0.0 else [q[:i + 1]]
        parts += [b[None], q[j + 1:]] if tb < 1.0 else [q[j + 1:]]
        cand = np.concatenate(parts)
        c = cost(cand)
        if not c < best - 1e-12:
            continue
        checked += 1
        if segment_free(a, b):
            q, best = cand, c
            accepted += 1
    return q, accepted, checked


def polish_result(problem: Any, result: PlanResult, q0: np.ndarray, iterations: int) -> tuple[np.ndarray, dict]:
    """Shortcut the joint path ``q0`` of a successful ``result`` of an arm or joint ``problem``.

    ``problem`` provides ``joint_cost(q)`` (the objective's measure of a joint path) and
    ``joint_problem()`` (the :class:`~armplan.problems.joint.JointProblem` whose ``segments_free`` and
    ``validate`` are used). Returns the joint path (``q0`` itself when nothing better was proven) and
    ``extras["shortcut"]``: the measure before and after, accepted shortcuts and motion checks.
    """
    jp = problem.joint_problem()
    rng = np.random.default_rng(0 if result.seed is None else result.seed)
    before = float(problem.joint_cost(q0))
    q, accepted, checked = shortcut_joint_path(q0, problem.joint_cost,
                                               lambda a, b: bool(jp.segments_free(a[None], b[None])[0]), rng,
                                               iterations)
    if accepted and not jp.validate(q):  # never trust it silently: the exact check has the last word
        q, accepted = np.asarray(q0, dtype=float), 0
    info = {"objective": problem.objective, "before": before, "after": float(problem.joint_cost(q)),
            "accepted": accepted, "checked": checked, "iterations": int(iterations)}
    return q, info


def replace_path(result: PlanResult, path: np.ndarray, length: float, extras: dict) -> PlanResult:
    """``result`` with a new ``path`` (and its ``length``, ``nodes``) and ``extras``."""
    return dataclasses.replace(result, path=path, length=length, nodes=len(path), extras=extras)
