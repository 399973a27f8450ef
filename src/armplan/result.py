"""Planning results: a frozen record that is truthy on success and says why it failed."""
from __future__ import annotations

import enum
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from ._json import jsonable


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
    joint_path : (n, 6) array or None, arm worlds: the configuration (FANUC convention, rad) at each
        point of ``path``; ``None`` for point worlds and on failure
    extras : dict, planner- or problem-specific outputs (e.g. ``clearance_m`` for arm worlds)

    A ``joint_path`` handed in through ``extras`` (what :meth:`Problem.finalize` returns) is moved
    to the attribute (replacing it), so there is one place to read it.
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
    joint_path: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        jp = self.joint_path
        if "joint_path" in self.extras:
            ex = dict(self.extras)
            # extras are the newer word: ``dataclasses.replace(r, extras={..., "joint_path": q})`` keeps the
            # old attribute and hands the new joint path in extras
            jp = ex.pop("joint_path")
            object.__setattr__(self, "extras", ex)
        if jp is not None:
            jp = np.array(jp, dtype=float)
            jp.setflags(write=False)
        object.__setattr__(self, "joint_path", jp)

    def __bool__(self) -> bool:
        return bool(self.success)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of every field (SI, as the object; arrays as lists, ``inf`` as ``None``).

        :meth:`from_dict` rebuilds an equal result. ``extras`` values are made JSON-ready the same way
        (arrays become lists and come back as lists).
        """
        out: dict[str, Any] = {}
        for f in fields(self):
            out[f.name] = jsonable(getattr(self, f.name))
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "PlanResult":
        """Inverse of :meth:`to_dict`; a missing or malformed key raises ``InputError`` naming it."""
        from .errors import InputError

        if not isinstance(data, dict):
            raise InputError(f"result: must be an object, got {type(data).__name__}")
        for k in ("success", "status", "message", "planner"):
            if k not in data:
                raise InputError(f"result.{k}: missing")
        try:
            status = Status(data["status"])
        except ValueError:
            raise InputError(f"result.status: unknown status {data['status']!r}; valid: "
                             f"{', '.join(s.value for s in Status)}") from None
        kw: dict[str, Any] = {}
        for k in ("path", "raw_path", "joint_path"):
            v = data.get(k)
            kw[k] = None if v is None else _array(v, f"result.{k}")
        hist = data.get("history")
        kw["history"] = np.zeros(0) if not hist else _array(hist, "result.history")
        length = data.get("length")
        return cls(success=bool(data["success"]), status=status, message=str(data["message"]),
                   planner=str(data["planner"]), params=dict(data.get("params") or {}),
                   length=float("inf") if length is None else float(length),
                   nodes=int(data.get("nodes", 0)), raw_nodes=int(data.get("raw_nodes", 0)),
                   iterations=int(data.get("iterations", 0)), evaluations=int(data.get("evaluations", 0)),
                   time_s=float(data.get("time_s", 0.0)), seed=data.get("seed"),
                   extras=dict(data.get("extras") or {}), **kw)


def _array(v: Any, where: str) -> np.ndarray:
    from .errors import InputError

    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}: must be a list of numbers") from None
    return a

