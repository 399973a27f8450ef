"""Planning problems: what a planner sees (OMPL's ProblemDefinition + validity checker).

A planner only talks to a :class:`Problem`. The problem owns the world, the start and goal,
the fitness weights and every collision question, each asked for a whole batch at once:

* ``path_costs(paths)`` -> :class:`PathCosts` for a population of paths ``(P, M, dim)``;
* ``fitness(paths)`` -> ``alpha * length + beta * C`` (paper step 3), shape ``(P,)``;
* ``segments_free(a, b)`` and ``points_free(p)`` -> exact boolean masks;
* ``validate(path)`` -> an exact, independent :class:`Validation` of a finished path;
* ``repair(waypoints)`` -> waypoints pushed out of obstacles (paper step 6).

Point worlds use :class:`PointProblem`; arm worlds use ``armplan.robot.problem.ArmProblem``,
which answers the same questions through inverse kinematics and link envelopes.
Lengths are SI (metres), or the world's dimensionless unit for the paper's grids.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from . import geometry as geo
from .errors import InputError
from .result import Status
from .world import World, load_world

PENALTIES = ("graded", "binary")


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


@dataclass(frozen=True)
class Validation:
    """Exact verdict on one path: ``valid``, and if not, ``reason`` and the first bad ``segment``."""

    valid: bool
    reason: str = ""
    segment: int | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.valid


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
    """

    def __init__(self, world: World | str, *, alpha: float = 1.0, beta: float | None = None,
                 penalty: str = "graded", big_m: float = 1.0) -> None:
        self.world = world if isinstance(world, World) else load_world(world)
        if penalty not in PENALTIES:
            raise InputError(f"penalty: must be one of {', '.join(PENALTIES)}, got '{penalty}'")
        for nm, v in (("alpha", alpha), ("big_m", big_m)) + ((("beta", beta),) if beta is not None else ()):
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise InputError(f"{nm}: must be a finite number > 0, got {v!r}")
        self.alpha = float(alpha)
        diag = float(np.linalg.norm(self.world.upper - self.world.lower))
        self.beta = float(beta) if beta is not None else 10.0 * diag
        self.penalty = penalty
        self.big_m = float(big_m)

    # -- geometry of the planning space ------------------------------------------------------
    @property
    def dim(self) -> int:
        return self.world.dim

    @property
    def lower(self) -> np.ndarray:
        return self.world.lower

    @property
    def upper(self) -> np.ndarray:
        return self.world.upper

    @property
    def start(self) -> np.ndarray:
        return self.world.start

    @property
    def goal(self) -> np.ndarray:
        return self.world.goal

    @property
    def name(self) -> str:
        return self.world.name

    def describe(self) -> dict[str, Any]:
        """Parameters of the problem (for results and storage)."""
        return {"alpha": self.alpha, "beta": self.beta, "penalty": self.penalty, "big_m": self.big_m}

    # -- batched questions ----------------------------------------------------------------------
    @abstractmethod
    def path_costs(self, paths: np.ndarray) -> PathCosts:
        """Costs of a batch of paths ``(P, M, dim)`` (start and goal included)."""

    def fitness(self, paths: np.ndarray) -> np.ndarray:
        """``alpha * L + beta * C`` for a batch of paths ``(P, M, dim)``."""
        c = self.path_costs(paths)
        if self.penalty == "binary":
            pen = np.where(c.colliding, self.big_m, 0.0)
        else:
            pen = np.where(c.colliding, 1.0 + c.violation, 0.0)
        return self.alpha * c.length + self.beta * pen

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

    def length(self, path: np.ndarray) -> float:
        """Euclidean length of a path ``(n, dim)``."""
        path = np.asarray(path, dtype=float)
        return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())

    def _fmt(self, p: np.ndarray) -> str:
        return "(" + ", ".join(f"{x:g}" for x in self.world.to_file_units(p)) + ")"


class PointProblem(Problem):
    """A point robot in a 2-D or 3-D world of spheres and boxes (paper sections 2-3).

    The start and goal are taken from the world; the collision model is exact (see
    :mod:`armplan.geometry`). ``backend`` selects the population kernel: ``"auto"`` (numba) or
    ``"numpy"`` (the pure-numpy reference the tests compare it with).
    """

    def __init__(self, world: World | str, *, backend: str = "auto", **kw: Any) -> None:
        super().__init__(world, **kw)
        if backend not in ("auto", "numba", "numpy"):
            raise InputError(f"backend: must be one of auto, numba, numpy, got '{backend}'")
        self.backend = backend
        if self.world.is_arm:
            raise InputError(f"world '{self.world.name}' is an arm world: use armplan.robot.problem.ArmProblem")
        w = self.world
        self._obs = w.obstacles
        # violation is normalised by the bounds diagonal so that beta keeps its meaning in any unit
        self._char = float(np.linalg.norm(w.upper - w.lower))

    @property
    def obstacles(self) -> geo.Obstacles:
        return self._obs

    def path_costs(self, paths: np.ndarray) -> PathCosts:
        paths = np.asarray(paths, dtype=float)
        length, pen, ncol = geo.path_costs(paths, self._obs, backend=self.backend)
        out = ~geo.points_in_bounds(paths, self.lower, self.upper).all(axis=-1)
        colliding = (ncol > 0) | out
        return PathCosts(length=length, violation=pen / self._char + out, colliding=colliding)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        inb = geo.points_in_bounds(a, self.lower, self.upper) & geo.points_in_bounds(b, self.lower, self.upper)
        return inb & ~geo.segments_collide(a, b, self._obs)

    def points_free(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        return geo.points_in_bounds(p, self.lower, self.upper) & ~geo.points_collide(p, self._obs)

    def validate(self, path: np.ndarray) -> Validation:
        chk = geo.validate_path(np.asarray(path, dtype=float), self.lower, self.upper, self._obs)
        return Validation(chk.valid, chk.reason, chk.segment)

    def repair(self, waypoints: np.ndarray) -> np.ndarray:
        return geo.push_out(waypoints, self._obs, self.lower, self.upper, backend=self.backend)

    # The population fast path: repair, decode and score in one compiled call (the public
    # functions re-check shapes and finiteness on every call, which costs more than the kernels
    # themselves at N = 50). Same numbers as repair + fitness(decode(X)); tests compare them.
    def population_objective(self, k: int, repair: bool = False) -> Callable[[np.ndarray], np.ndarray]:
        if self.backend == "numpy":
            return super().population_objective(k, repair)
        from .geometry import fast
        from .geometry.distance import PUSH_MARGIN

        lo, hi = np.array(self.lower, dtype=float), np.array(self.upper, dtype=float)
        start, goal = np.array(self.start, dtype=float), np.array(self.goal, dtype=float)
        args = (self._obs, lo, hi, repair, self.alpha, self.beta, self.penalty == "binary", self.big_m, self._char,
                3, PUSH_MARGIN)

        def objective(X: np.ndarray) -> np.ndarray:
            if X.dtype == np.float64 and X.flags.c_contiguous and X.flags.writeable:
                return fast.fused_fitness(X, k, start, goal, *args)
            Y = np.ascontiguousarray(X, dtype=np.float64).copy()
            f = fast.fused_fitness(Y, k, start, goal, *args)
            if repair:
                X[...] = Y
            return f

        return objective


def make_problem(world: World | str, **kw: Any) -> Problem:
    """The right problem class for a world: :class:`PointProblem` or ``ArmProblem``."""
    w = world if isinstance(world, World) else load_world(world)
    arm_only = [k for k in ("dual_loop", "gamma", "payload_kg", "margin", "robot", "orientation") if k in kw]
    if w.is_arm:
        if kw.pop("dual_loop", False):
            from .robot.dual_loop import DualLoopArmProblem

            return DualLoopArmProblem(w, **kw)
        for k in ("gamma", "payload_kg"):
            if k in kw:
                raise InputError(f"{k}: only used by the dual loop (--dual-loop / dual_loop=true)")
        from .robot.problem import ArmProblem  # the arm stack is only imported when needed

        return ArmProblem(w, **kw)
    if arm_only:
        raise InputError(f"{arm_only[0]}: only for arm worlds, and '{w.name}' is a point world")
    return PointProblem(w, **kw)
