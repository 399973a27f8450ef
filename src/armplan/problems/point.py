"""The point robot of the paper (sections 2-3): a point in a 2-D or 3-D world of spheres and boxes."""
from __future__ import annotations

from typing import Any, Callable, ClassVar

import numpy as np

from .. import geometry as geo
from ..geometry import dispatch
from ..backend import BACKEND, resolve
from ..params import Param, extend
from ..errors import InputError
from ..result import Status
from ..world import World
from .base import PathCosts, Problem, Validation


def point_terms(length: np.ndarray, pen: np.ndarray, ncol: np.ndarray, out: np.ndarray, char: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(length, violation, colliding)`` of a point path from the geometry's raw terms: penetration
    normalised by the bounds diagonal ``char`` (so that ``beta`` keeps its meaning in any unit), plus
    one for a path that leaves the bounds; colliding if a segment collides or a point is out.

    Array expressions only: compiled loops compile this same function (see
    :func:`~armplan.problems.base.weigh_terms`).
    """
    return length, pen / char + out, (ncol > 0) | out


class PointProblem(Problem):
    """A point robot in a 2-D or 3-D world of spheres and boxes (paper sections 2-3).

    The start and goal are taken from the world; the collision model is exact (see
    :mod:`armplan.geometry`). ``backend`` selects the population kernel: ``"auto"`` (numba) or
    ``"numpy"`` (the pure-numpy reference the tests compare it with).
    """

    PARAMS: ClassVar[tuple[Param, ...]] = extend(Problem.PARAMS, BACKEND)

    def __init__(self, world: World | str, *, backend: str = "auto", **kw: Any) -> None:
        super().__init__(world, **kw)
        resolve(backend)  # checked once here; the kernels resolve it again (cheap) when called
        self.backend = backend
        if self.world.is_arm:
            raise InputError(f"world '{self.world.name}' is an arm world: use armplan.problems.ArmProblem")
        w = self.world
        if w.obstacles.has_shapes:  # the point kernels know spheres and axis-aligned boxes only
            raise InputError(f"world '{w.name}': oriented boxes, cylinders and capsules are supported in arm worlds "
                             "only; a point world takes spheres and boxes")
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
        return self._costs(length, pen, ncol, out)

    def _costs(self, length: np.ndarray, pen: np.ndarray, ncol: np.ndarray, out: np.ndarray) -> PathCosts:
        """The geometry's raw terms as :class:`PathCosts` (:func:`point_terms`)."""
        return PathCosts(*point_terms(length, pen, ncol, out, self._char))

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        inb = geo.points_in_bounds(a, self.lower, self.upper) & geo.points_in_bounds(b, self.lower, self.upper)
        return inb & ~dispatch.segments_collide(a, b, self._obs, backend=self.backend)

    def points_free(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        return geo.points_in_bounds(p, self.lower, self.upper) & ~dispatch.points_collide(p, self._obs, backend=self.backend)

    def warm_up(self) -> None:
        """Compile the population kernels (fused repair + fitness, push-out) and the free-space tests on a tiny batch, so a
        planner's clock does not run while numba compiles (see :mod:`armplan._jit`)."""
        X = np.tile(np.asarray(self.start, dtype=float), (2, 2))
        for repair in (True, False):
            self.population_objective(2, repair=repair)(X.copy())
        self.repair(X.reshape(2, 2, self.dim))
        s = np.asarray(self.start, dtype=float)[None]
        self.segments_free(s, s)
        self.points_free(s)

    def check_endpoints(self) -> tuple[Status, str] | None:
        """As the base class, saying why: outside the bounds, inside an obstacle, or within the
        collision tolerance of its surface (the world loader refuses the same points)."""
        for status, label, p in ((Status.INVALID_START, "start", self.start), (Status.INVALID_GOAL, "goal", self.goal)):
            issue = geo.point_issue(p, self.lower, self.upper, self._obs)
            if issue is not None:
                return status, f"{label} {self._fmt(p)} is not a valid state: it {issue.text}"
        return None

    def validate(self, path: np.ndarray) -> Validation:
        path = np.asarray(path, dtype=float)
        # a population planner checks its best path to say why it failed, then Planner._finish checks the
        # same path as the gate of every result: one check of ~0.3 ms per CC-AVOA run (~45 ms) was a repeat.
        # The verdict is a pure function of the path's numbers and this (immutable) problem.
        key = (path.shape, path.tobytes())
        last = getattr(self, "_last_check", None)
        if last is not None and last[0] == key:
            return last[1]
        res = self._validate(path)
        self._last_check = (key, res)
        return res

    def _validate(self, path: np.ndarray) -> Validation:
        # a path that does not join start and goal is no answer, whatever its segments (an OMPL
        # planner once returned [goal, goal] of length 0 as "exact")
        if path.ndim == 2 and len(path) >= 1 and path.shape[1] == self.dim:
            tol = 1e-9 * max(1.0, float(np.linalg.norm(np.asarray(self.upper) - np.asarray(self.lower))))
            if np.abs(path[0] - self.start).max() > tol or np.abs(path[-1] - self.goal).max() > tol:
                return Validation(False, "path does not start at the start and end at the goal")
        chk = geo.validate_path(path, self.lower, self.upper, self._obs)
        return Validation(chk.valid, chk.reason, chk.segment)

    def repair(self, waypoints: np.ndarray) -> np.ndarray:
        return geo.push_out(waypoints, self._obs, self.lower, self.upper, backend=self.backend)

    # The population fast path: repair, decode and score in one compiled call (the public
    # functions re-check shapes and finiteness on every call, which costs more than the kernels
    # themselves at N = 50). Same numbers as repair + fitness(decode(X)); tests compare them.
    def population_objective(self, k: int, repair: bool = False) -> Callable[[np.ndarray], np.ndarray]:
        if resolve(self.backend) == "numpy":
            return super().population_objective(k, repair)
        from ..geometry import fast
        from ..geometry.distance import PUSH_MARGIN, REL_TOL

        lo, hi = np.array(self.lower, dtype=float), np.array(self.upper, dtype=float)
        start, goal = np.array(self.start, dtype=float), np.array(self.goal, dtype=float)
        args = (self._obs, lo, hi, repair, 3, PUSH_MARGIN)

        def objective(X: np.ndarray) -> np.ndarray:
            # the kernel returns the raw terms; the weights are applied by Problem.weigh alone
            if X.dtype == np.float64 and X.flags.c_contiguous and X.flags.writeable:
                return self.weigh(self._costs(*fast.fused_costs(X, k, start, goal, *args)))
            Y = np.ascontiguousarray(X, dtype=np.float64).copy()
            f = self.weigh(self._costs(*fast.fused_costs(Y, k, start, goal, *args)))
            if repair:
                X[...] = Y
            return f

        # for loops that call the kernel from compiled code (armplan.planners._avoa_fused): the raw-term
        # kernel's own arguments, then those of point_terms and weigh_terms, which such a loop compiles
        objective.fused_args = (  # type: ignore[attr-defined]
            (int(k), start, goal, *fast._push_args(self._obs), REL_TOL, PUSH_MARGIN, 3, lo, hi, bool(repair)),
            (float(self._char), *self.weights()))
        return objective
