"""Planning problems: what a planner sees (OMPL's ProblemDefinition + validity checker).

A planner only talks to a :class:`Problem`. The problem owns the world, the start and goal,
the fitness weights and every collision question, each asked for a whole batch at once:

* ``path_costs(paths)`` -> :class:`PathCosts` for a population of paths ``(P, M, dim)``;
* ``fitness(paths)`` -> ``alpha * length + beta * C`` (paper step 3), shape ``(P,)``;
* ``segments_free(a, b)`` and ``points_free(p)`` -> exact boolean masks;
* ``validate(path)`` -> an exact, independent :class:`Validation` of a finished path;
* ``repair(waypoints)`` -> waypoints pushed out of obstacles (paper step 6).

Point worlds use :class:`~armplan.problems.point.PointProblem`; arm worlds use
:class:`~armplan.problems.arm.ArmProblem`, which answers the same questions through inverse kinematics and
link envelopes; :class:`~armplan.problems.joint.JointProblem` is the same arm seen in its joint space.
Lengths are SI (metres), or the world's dimensionless unit for the paper's grids.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar

import numpy as np

from ..errors import InputError
from ..params import Param, check
from ..result import PlanResult, Status
from ..world import World, load_world

PENALTIES = ("graded", "binary")

_POSITIVE = dict(range=(0.0, None), open=(True, False))
#: the fitness keys every problem has (paper step 3)
FITNESS_PARAMS: tuple[Param, ...] = (
    Param("alpha", 1.0, "float", "weight of the path length (paper step 3)", **_POSITIVE),
    Param("beta", None, "float", "weight of the collision penalty C, in length units; null: 10 x the bounds "
          "diagonal (any invalid path then costs more than any valid one)", **_POSITIVE),
    Param("penalty", "graded", "str", "'graded': C = 1 + violation (a slope towards validity); 'binary': the "
          "paper's plateau C = M", choices=PENALTIES),
    Param("big_m", 1.0, "float", "the paper's M of the binary penalty (C = M)", **_POSITIVE),
)


@dataclass(frozen=True)
class PathCosts:
    """Fitness ingredients of a batch of paths.

    length : (P,) Euclidean length in the planning space
    violation : (P,) >= 0, how badly each path is invalid (0 when valid); graded measure
        (e.g. summed penetration depth / characteristic length, unreachable waypoints, ...)
    colliding : (P,) bool, the path is invalid
    """

    length: np.ndarray
    violation: np.ndarray
    colliding: np.ndarray


def weigh_terms(length: np.ndarray, violation: np.ndarray, colliding: np.ndarray, alpha: float, beta: float,
                binary: bool, big_m: float) -> np.ndarray:
    """The fitness ``alpha * L + beta * C`` (paper step 3), ``C = M`` (binary) or ``1 + violation``
    (graded) for a colliding path and 0 otherwise: **the one place the formula is written**.

    :meth:`Problem.weigh` runs it on numpy arrays; compiled loops that need the fitness between two
    kernel calls (:mod:`armplan.planners._avoa_kernels`) compile this same function with numba
    (array expressions only, so both give the same numbers bit for bit).
    """
    pen = np.where(colliding, big_m, 0.0) if binary else np.where(colliding, 1.0 + violation, 0.0)
    return alpha * length + beta * pen


@dataclass(frozen=True)
class Validation:
    """Exact verdict on one path: ``valid``, and if not, ``reason`` and the first bad ``segment``."""

    valid: bool
    reason: str = ""
    segment: int | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.valid


def _from_world(attr: str, doc: str) -> Any:
    """A read-only property that answers with ``self.world.<attr>``."""
    return property(lambda self: getattr(self.world, attr), doc=doc)


class BoxSpace:
    """Mixin for a problem with a planning space of its own (joint space, positions + approaches): the box
    ``_lo``/``_hi`` ``(dim,)`` and the end states ``_ends`` ``(2, dim)``, set by the subclass."""

    _lo: np.ndarray
    _hi: np.ndarray
    _ends: np.ndarray

    @property
    def dim(self) -> int:
        """Dimension of the planning space."""
        return len(self._lo)

    @property
    def lower(self) -> np.ndarray:
        """``(dim,)`` lower corner of the planning box."""
        return self._lo

    @property
    def upper(self) -> np.ndarray:
        """``(dim,)`` upper corner of the planning box."""
        return self._hi

    @property
    def start(self) -> np.ndarray:
        """``(dim,)`` start state."""
        return self._ends[0]

    @property
    def goal(self) -> np.ndarray:
        """``(dim,)`` goal state."""
        return self._ends[1]


class Problem(ABC):
    """A planning problem in a box-bounded Cartesian space of dimension ``dim``.

    Parameters
    ----------
    world : World or str (path or bundled name)
    alpha : weight of the path length (paper step 3)
    beta : weight of the collision penalty C(P), in length units; default 10 x the bounds diagonal,
        so that any invalid path costs more than any valid one
    penalty : ``"graded"`` (default) or ``"binary"``. ``binary`` is the paper's plateau
        ``C = M`` for any collision. ``graded`` is ``C = 1 + violation`` for an invalid path: it keeps
        the plateau (every invalid path is worse than every valid one) and adds a slope towards
        validity, which the population can follow; see docs/design.md.
    big_m : the paper's M for the binary penalty (C = M), default 1

    ``PARAMS`` declares every key of the class (:mod:`armplan.params`); ``armplan problems`` lists them.
    """

    PARAMS: ClassVar[tuple[Param, ...]] = FITNESS_PARAMS

    def __init__(self, world: World | str, *, alpha: float = 1.0, beta: float | None = None,
                 penalty: str = "graded", big_m: float = 1.0) -> None:
        self.world = world if isinstance(world, World) else load_world(world)
        v = check(FITNESS_PARAMS, dict(alpha=alpha, beta=beta, penalty=penalty, big_m=big_m), owner="problem")
        self.alpha = v["alpha"]
        diag = float(np.linalg.norm(self.world.upper - self.world.lower))
        self.beta = v["beta"] if v["beta"] is not None else 10.0 * diag
        self.penalty = v["penalty"]
        self.big_m = v["big_m"]

    # -- geometry of the planning space: the world's box (JointProblem overrides it with the joint box) --
    dim = _from_world("dim", "Dimension of the planning space.")
    lower = _from_world("lower", "``(dim,)`` lower corner of the planning box.")
    upper = _from_world("upper", "``(dim,)`` upper corner of the planning box.")
    start = _from_world("start", "``(dim,)`` start point.")
    goal = _from_world("goal", "``(dim,)`` goal point.")
    name = _from_world("name", "The world's name.")

    def describe(self) -> dict[str, Any]:
        """Parameters of the problem (for results and storage)."""
        return {"alpha": self.alpha, "beta": self.beta, "penalty": self.penalty, "big_m": self.big_m}

    # -- batched questions ----------------------------------------------------------------------
    @abstractmethod
    def path_costs(self, paths: np.ndarray) -> PathCosts:
        """Costs of a batch of paths ``(P, M, dim)`` (start and goal included)."""

    def fitness(self, paths: np.ndarray) -> np.ndarray:
        """``alpha * L + beta * C`` for a batch of paths ``(P, M, dim)``."""
        return self.weigh(self.path_costs(paths))

    def weigh(self, c: PathCosts) -> np.ndarray:
        """The fitness ``alpha * L + beta * C`` of costs ``c`` (paper step 3), by :func:`weigh_terms`."""
        return weigh_terms(c.length, c.violation, c.colliding, self.alpha, self.beta, self.penalty == "binary",
                           self.big_m)

    def weights(self) -> tuple[float, float, bool, float]:
        """``(alpha, beta, binary, big_m)``: the arguments :func:`weigh_terms` takes after the costs."""
        return float(self.alpha), float(self.beta), self.penalty == "binary", float(self.big_m)

    @abstractmethod
    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Exact: is each straight motion ``a[i] -> b[i]`` valid? ``(n, dim), (n, dim) -> (n,) bool``."""

    @abstractmethod
    def points_free(self, p: np.ndarray) -> np.ndarray:
        """Exact: is each point valid (inside bounds, outside obstacles, reachable)? ``(n, dim) -> (n,)``."""

    @abstractmethod
    def validate(self, path: np.ndarray) -> Validation:
        """Exact, independent check of one finished path ``(n, dim)``."""

    def repair(self, waypoints: np.ndarray) -> np.ndarray:
        """Push waypoints ``(P, K, dim)`` that lie inside obstacles out to the surface (paper step 6)."""
        return waypoints

    def decode(self, X: np.ndarray, k: int) -> np.ndarray:
        """Flat vultures ``(N, k * dim)`` -> paths ``(N, k + 2, dim)`` with start and goal."""
        X = np.asarray(X, dtype=float)
        d = self.dim
        paths = np.empty((len(X), k + 2, d))
        paths[:, 0] = self.start
        paths[:, -1] = self.goal
        paths[:, 1:-1] = X.reshape(len(X), k, d)
        return paths

    def population_objective(self, k: int, repair: bool = False) -> Callable[[np.ndarray], np.ndarray]:
        """``X (N, k * dim) -> fitness (N,)`` for flat vultures.

        With ``repair`` the returned function first repairs ``X`` **in place** (paper step 6,
        Lamarckian: the population keeps the repaired positions). Subclasses may fuse the steps.
        """
        d = self.dim

        def objective(X: np.ndarray) -> np.ndarray:
            if repair:
                X[...] = self.repair(np.asarray(X).reshape(len(X), k, d)).reshape(len(X), k * d)
            return self.fitness(self.decode(X, k))

        return objective

    def check_endpoints(self) -> tuple[Status, str] | None:
        """``None`` when start and goal are valid, else the status and message to return."""
        ok = self.points_free(np.stack([self.start, self.goal]))
        if not ok[0]:
            return Status.INVALID_START, f"start {self._fmt(self.start)} is not a valid state"
        if not ok[1]:
            return Status.INVALID_GOAL, f"goal {self._fmt(self.goal)} is not a valid state"
        return None

    def finalize(self, path: np.ndarray) -> dict[str, Any]:
        """Problem-specific outputs for a valid final path (e.g. the joint path of an arm)."""
        return {}

    def polish(self, result: PlanResult) -> PlanResult:
        """A successful, validated and pruned result improved by the problem (default: unchanged).

        Called by :meth:`Planner.solve` last; whatever it returns must be valid under :meth:`validate`
        (the arm problems shortcut the joint path here, :mod:`armplan.problems.shortcut`).
        """
        return result

    def length(self, path: np.ndarray) -> float:
        """Euclidean length of a path ``(n, dim)``."""
        path = np.asarray(path, dtype=float)
        return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())

    def _fmt(self, p: np.ndarray) -> str:
        return "(" + ", ".join(f"{x:g}" for x in self.world.to_file_units(p)) + ")"
