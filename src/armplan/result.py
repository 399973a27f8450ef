"""Planning results: a frozen record that is truthy on success and says why it failed."""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np


class Status(str, enum.Enum):
    """Outcome of a planning run (after OMPL's PlannerStatus)."""

    EXACT = "exact"                        #: a valid path from start to goal
    NO_SOLUTION = "no-solution"            #: the planner finished its search without a valid path
    BUDGET_EXHAUSTED = "budget-exhausted"  #: a budget (time, evaluations) ran out before a valid path
    INVALID_START = "invalid-start"        #: the start is in collision, out of bounds or out of reach
    INVALID_GOAL = "invalid-goal"          #: the goal is in collision, out of bounds or out of reach
    UNREACHABLE = "unreachable"            #: (arm) no joint motion connects start and goal

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class PlanResult:
    """The outcome of :meth:`Planner.solve`.

    ``bool(result)`` is ``result.success``. ``path`` always starts at the start and ends at the
    goal when ``success``; on failure it is ``None`` (a colliding path is never returned as a
    path). Lengths are SI (the world's unit for dimensionless worlds).

    Attributes
    ----------
    success : bool
    status : Status
    message : str, one line for people
    path : (n, dim) array or None, after redundant-node removal
    raw_path : (m, dim) array or None, the planner's path before pruning
    length : float, length of ``path`` (``inf`` on failure)
    nodes, raw_nodes : int, number of points in ``path`` / ``raw_path`` (start and goal included)
    iterations, evaluations : int
    time_s : float, wall time of ``solve``
    seed : int or None
    planner : str
    params : dict, the planner's full parameter set
    history : (iterations,) array, best fitness per iteration (empty for non-population planners)
    extras : dict, planner- or problem-specific outputs (e.g. ``joint_path`` for arm worlds)
    """

    success: bool
    status: Status
    message: str
    planner: str
    params: dict = field(default_factory=dict)
    path: np.ndarray | None = field(default=None, repr=False)
    raw_path: np.ndarray | None = field(default=None, repr=False)
    length: float = float("inf")
    nodes: int = 0
    raw_nodes: int = 0
    iterations: int = 0
    evaluations: int = 0
    time_s: float = 0.0
    seed: int | None = None
    history: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    extras: dict[str, Any] = field(default_factory=dict, repr=False)

    def __bool__(self) -> bool:
        return bool(self.success)
