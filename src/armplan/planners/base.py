"""Planner base classes.

* :class:`Planner` stores hyperparameters (validated against ``defaults``), runs ``solve`` and
  turns whatever path the algorithm found into a validated, pruned, frozen :class:`PlanResult`.
  No planner can return a colliding path as a success: the base class validates exactly.
* :class:`PopulationPlanner` owns the loop of every population metaheuristic (mealpy's pattern):
  subclasses implement :meth:`~PopulationPlanner.initialize` and :meth:`~PopulationPlanner.step`;
  the base evaluates the whole population in one array call, records the best fitness per
  iteration, and enforces the budgets (iterations, evaluations, wall time) and the seed.

Path encoding (paper sec. 2.1.1): a vulture is ``K`` intermediate waypoints between the fixed
start and goal, flattened row by row, ``x = [p1_x, p1_y(, p1_z), p2_x, ...]``, in the **world's
own coordinates** (SI metres for arm worlds in the world file's frame, the dimensionless grid
for the paper's 2-D/3-D worlds). AVOA is neither translation- nor scale-invariant (avoa-spec
sec. 2), so this frame is part of the algorithm and is fixed here rather than normalised.
Defaults: ``K = 20`` in 2-D (D = 40, the paper's setting) and ``K = 13`` in 3-D (D = 39, the
nearest multiple of 3 to the paper's D = 40).
"""
from __future__ import annotations

import dataclasses
import inspect
import re
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from collections.abc import Mapping
from typing import Any, Callable, ClassVar

import numpy as np

from .. import _jit
from ..errors import InputError
from ..params import FrozenParams, Param, by_name, check
from ..params import defaults as param_defaults
from ..params import describe as describe_params
from ..problems import Problem
from ..result import PlanResult, Status

registry: dict[str, type["Planner"]] = {}

RngLike = int | np.random.Generator | None


def register(cls: type["Planner"]) -> type["Planner"]:
    """Class decorator: make a planner available as ``armplan.planners.get(cls.name)``."""
    if cls.name in registry and registry[cls.name] is not cls:
        raise ValueError(f"planner name '{cls.name}' registered twice")
    registry[cls.name] = cls
    return cls


def _doc_summary(doc: str) -> tuple[str, str]:
    """``(first paragraph, References section)`` of a numpy-style docstring, each on one line."""
    summary = " ".join(doc.split("\n\n", 1)[0].split())
    m = re.search(r"^References\n-{3,}\n(.*?)(?:\n\n|\Z)", doc, re.S | re.M)
    return summary, " ".join(m.group(1).split()) if m else ""


def _params_section(params: tuple[Param, ...]) -> str:
    """A numpy-style ``Parameters`` section written from the declarations (their one source)."""
    rows = []
    for p in params:
        bound = p.interval_text() or (f"one of {', '.join(map(str, p.choices))}" if p.choices else "")
        rows.append(f"{p.name} : {p.type}{', ' + bound if bound else ''}, default {p.default!r}\n    {p.doc}")
    return "Parameters\n----------\n" + "\n".join(rows)


def make_rng(rng: RngLike) -> tuple[np.random.Generator, int | None]:
    """A Generator and the integer seed it came from (``None`` for a passed-in Generator)."""
    if isinstance(rng, np.random.Generator):
        return rng, None
    if rng is None:
        seed = int(np.random.SeedSequence().entropy % (2**32))
        return np.random.default_rng(seed), seed
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and rng >= 0:
        return np.random.default_rng(int(rng)), int(rng)
    raise InputError(f"rng: must be a non-negative int seed or a numpy Generator, got {rng!r}")


#: the wall-time budget parameter shared by every planner that has one
TIME_LIMIT = Param("time_limit_s", None, "float", "wall-time budget in seconds; null: none", range=(0, None),
                   open=(True, False))


def default_waypoints(dim: int) -> int:
    """The paper's D = 40: 20 waypoints in 2-D, 13 in 3-D."""
    return 20 if dim == 2 else 13


@dataclass
class Outcome:
    """What an algorithm hands back to :meth:`Planner.solve` before validation."""

    path: np.ndarray | None
    status: Status = Status.EXACT
    message: str = ""
    iterations: int = 0
    evaluations: int = 0
    history: np.ndarray = field(default_factory=lambda: np.zeros(0))
    extras: dict[str, Any] = field(default_factory=dict)
    #: optional: the planner's own post-processed version of ``path`` (e.g. OMPL's simplifier);
    #: ``path`` stays the raw path (``raw_path``, ``raw_nodes``) and this one is pruned and returned
    refined: np.ndarray | None = None
    #: ``refined`` is already pruned and polished by the planner (e.g. the compiled RRT-Connect's own node
    #: removal and shortcutting): when it validates, it is returned as it is (no prune, no problem.polish)
    polished: bool = False
    #: every joint line of ``refined`` was proven free by the same rigorous check the problem's ``validate`` uses
    #: (a planner's proof log, e.g. the compiled RRT-Connect's witnesses): ``validate(refined, motions=False)``
    #: then checks everything but the motions (ends, limits, bounds), so the path is not proven twice
    proven: bool = False


class Planner(ABC):
    """A planner: hyperparameters only; :meth:`solve` takes the problem.

    Subclasses set ``name``, ``PARAMS`` (one :class:`~armplan.params.Param` per tunable: default,
    type, range or choices, doc) and implement :meth:`_plan`. The class docstring is the one source of
    the planner's documentation: its first paragraph is ``description`` and its ``References`` section
    is ``reference`` (unless the class sets them), and a ``Parameters`` section is written into it from
    ``PARAMS``. ``defaults`` is derived from ``PARAMS``. ``params`` is read-only; :meth:`with_params`
    makes a validated copy.
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    reference: ClassVar[str] = ""
    PARAMS: ClassVar[tuple[Param, ...]] = ()
    #: ``{name: default}`` of ``PARAMS`` (derived; read-only)
    defaults: ClassVar[Mapping[str, Any]] = FrozenParams()
    #: population planners and anytime planners can stop at a wall-time budget
    supports_time_budget: ClassVar[bool] = True
    #: planners that only make sense for an arm (joint-space planners) set this
    requires_arm: ClassVar[bool] = False

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "PARAMS" not in cls.__dict__ and "defaults" in cls.__dict__:
            # a planner written against the old interface (a plain ``defaults`` dict): infer
            cls.PARAMS = tuple(Param.infer(k, v) for k, v in cls.__dict__["defaults"].items())
        by_name(cls.PARAMS)  # a name declared twice is a bug in the class
        cls.defaults = FrozenParams(param_defaults(cls.PARAMS))
        doc = inspect.cleandoc(cls.__dict__.get("__doc__") or "")
        if doc:
            summary, reference = _doc_summary(doc)
            if "description" not in cls.__dict__:
                cls.description = summary
            if "reference" not in cls.__dict__ and reference:
                cls.reference = reference
            if cls.PARAMS and not re.search(r"^Parameters\n-{3,}$", doc, re.M):
                head, refs, tail = doc.partition("\nReferences\n")  # numpydoc order: Parameters first
                cls.__doc__ = f"{head.rstrip()}\n\n{_params_section(cls.PARAMS)}\n{refs}{tail}".rstrip()

    def __init__(self, **params: Any) -> None:
        self._params = check(self.PARAMS, params, owner=f"planner '{self.name}'")
        self._check_params(self._params)

    @property
    def params(self) -> FrozenParams:
        """The validated hyperparameters (read-only; see :meth:`with_params`)."""
        return self._params

    def with_params(self, **params: Any) -> "Planner":
        """A new planner of this class with ``params`` changed (validated like the constructor)."""
        return type(self)(**{**self._params, **params})

    @classmethod
    def param_schema(cls) -> dict[str, dict[str, Any]]:
        """``{name: {"default", "type", "range" | "choices", "doc", ...}}`` of every parameter."""
        return describe_params(cls.PARAMS)

    def _check_params(self, p: Mapping[str, Any]) -> None:
        """Constraints between parameters (each value alone is checked by its declaration)."""

    def __repr__(self) -> str:
        changed = {k: v for k, v in self.params.items() if self.defaults.get(k) != v}
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in changed.items())})"

    def not_applicable(self, problem: Problem) -> str | None:
        """``None`` when this planner can plan on ``problem``, else the one-line reason (which
        :meth:`solve` raises as an :class:`~armplan.errors.InputError`; campaigns can skip the pair)."""
        if self.requires_arm and not getattr(problem.world, "is_arm", False):
            return (f"planner '{self.name}': plans in joint space and needs an arm world, "
                    f"got point world '{problem.world.name}'")
        return None

    @abstractmethod
    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        """Run the algorithm; return the raw path (start ... goal) or None with a status."""

    def warm_up(self, problem: Problem) -> None:
        """Compile this planner's numba kernels before :meth:`solve` starts its clock (default: none).

        Called by every solve; use :func:`armplan._jit.warm_up` so the work happens once per process.
        Compilation that still happens inside a solve is left out of ``time_s`` but not of a deadline.
        """

    def solve(self, problem: Problem, rng: RngLike = None, *, time_limit_s: float | None = None) -> PlanResult:
        """Plan on ``problem``. Same seed, same result (wall-time budgets aside).

        Parameters
        ----------
        problem : Problem
        rng : int seed or numpy Generator (``None``: fresh entropy, recorded in ``result.seed``)
        time_limit_s : optional wall-time budget; overrides a ``time_limit_s`` parameter

        Returns
        -------
        PlanResult
            truthy when a valid path was found; never a colliding path marked as success.
        """
        t0, gen, seed, deadline, early = self._begin(problem, rng, time_limit_s)
        if early is not None:
            return early
        out = self._plan(problem, gen, deadline)
        return self._finish(problem, out, seed, t0)

    def _begin(self, problem: Problem, rng: RngLike, time_limit_s: float | None
               ) -> tuple[float, np.random.Generator, int | None, float | None, PlanResult | None]:
        """Common start of every ``solve``: clock, seed, deadline, and the endpoint check.

        Returns ``(t0, generator, seed, deadline, early)``; ``early`` is the finished result when
        the start or the goal is invalid (a status, not an exception).
        """
        # compile the problem's and the planner's kernels before the clock starts (once per process)
        warm = getattr(problem, "warm_up", None)
        if warm is not None:
            _jit.warm_up(("problem", type(problem)), warm)
        self.warm_up(problem)
        t0 = _jit.start_clock()  # time_s leaves out any numba compilation (see armplan._jit)
        reason = self.not_applicable(problem)
        if reason is not None:
            raise InputError(reason)
        gen, seed = make_rng(rng)
        # the argument is checked like the parameter (which its declaration has checked already)
        limit = TIME_LIMIT.validate(time_limit_s) if time_limit_s is not None else self.params.get("time_limit_s")
        deadline = None if limit is None else t0 + float(limit)
        bad = problem.check_endpoints()
        early = None
        if bad is not None:
            early = PlanResult(False, bad[0], bad[1], self.name, dict(self.params), seed=seed,
                               time_s=_jit.elapsed(t0)[0])
        return t0, gen, seed, deadline, early

    # -- turning a raw path into a trustworthy result ----------------------------------------
    def _finish(self, problem: Problem, out: Outcome, seed: int | None, t0: float) -> PlanResult:
        def time_s() -> float:
            t, comp = _jit.elapsed(t0)
            if comp > 0:
                out.extras["compile_s"] = comp
            return t

        common = dict(planner=self.name, params=dict(self.params), seed=seed, iterations=out.iterations,
                      evaluations=out.evaluations, history=np.asarray(out.history, dtype=float))
        if out.path is None:
            return PlanResult(False, out.status if out.status != Status.EXACT else Status.NO_SOLUTION,
                              out.message or "no valid path found", time_s=time_s(),
                              extras=out.extras, **common)
        raw = np.asarray(out.path, dtype=float)

        def done(path: np.ndarray, polish: bool) -> PlanResult:
            extras = {**out.extras, **problem.finalize(path)}
            res = PlanResult(True, Status.EXACT, out.message or "found a valid path", path=path, raw_path=raw,
                             length=problem.length(path), nodes=len(path), raw_nodes=len(raw),
                             time_s=0.0, extras=extras, **common)
            # a problem may improve a valid result (e.g. the arm's joint-space shortcut); part of the plan time
            if polish:
                res = problem.polish(res)
            t = time_s()
            if "compile_s" in out.extras:
                res = dataclasses.replace(res, extras={**res.extras, "compile_s": out.extras["compile_s"]})
            return dataclasses.replace(res, time_s=t)

        if out.polished and out.refined is not None:
            # one exact check of the planner's finished path; the raw path is kept for the record only
            ref = np.asarray(out.refined, dtype=float)
            if problem.validate(ref, motions=False) if out.proven else problem.validate(ref):
                return done(ref, False)
        raw_check = problem.validate(raw)
        if not raw_check:  # a planner's "found" path that fails the exact check is a failure
            status = Status.NO_SOLUTION if out.status == Status.EXACT else out.status
            msg = out.message or f"best path found is invalid: {raw_check.reason}"
            return PlanResult(False, status, msg, raw_path=raw, raw_nodes=len(raw),
                              time_s=time_s(), extras=out.extras, **common)
        base = raw
        if out.refined is not None:
            ref = np.asarray(out.refined, dtype=float)
            if problem.validate(ref):
                base = ref
                out.extras["refined_nodes"] = len(ref)
        path = prune(problem, base)
        check = problem.validate(path)
        if not check:  # cannot happen if segments_free and validate agree; never trust it silently
            path, check = base, problem.validate(base)
        return done(path, True)


#: segments per check call of the greedy prune (scanned from the far end, so most calls find a visible node)
_PRUNE_CHUNK = 256


def prune(problem: Problem, path: np.ndarray, max_dp: int = 80, deadline: float | None = None) -> np.ndarray:
    """Redundant-node removal: the shortest sub-sequence of ``path`` whose segments are all free.

    A waypoint is dropped whenever its neighbours see each other; done optimally by a shortest
    path over the visibility DAG of the nodes (one batched ``segments_free`` call), which never
    yields a longer path than greedy shortcutting. Paths longer than ``max_dp`` nodes use the
    greedy farthest-visible rule to bound the number of checks. ``deadline``
    (``time.perf_counter()`` value): checked before every call of at most ``max(max_dp^2 / 2,``
    :data:`_PRUNE_CHUNK`) segment checks; once it has passed, the path pruned so far (the rest
    unchanged, so as valid as ``path``) is returned.
    """
    path = np.asarray(path, dtype=float)
    n = len(path)
    if n <= 2:
        return path.copy()

    def late() -> bool:
        return deadline is not None and time.perf_counter() >= deadline

    if n > max_dp:
        keep = [0]
        i = 0
        while i < n - 1:
            j = i + 1
            # the farthest visible node: scan back from the goal in chunks, stop at the first chunk
            # that sees one (the same node as testing every later node at once, with fewer checks)
            for hi in range(n, i + 1, -_PRUNE_CHUNK):
                if late():
                    return np.concatenate([path[keep], path[i + 1:]])
                js = np.arange(max(i + 1, hi - _PRUNE_CHUNK), hi)
                ok = js[problem.segments_free(np.repeat(path[i:i + 1], len(js), 0), path[js])]
                if len(ok):
                    j = int(ok.max())
                    break
            keep.append(j)
            i = j
        return path[keep]
    if late():
        return path.copy()
    ii, jj = np.triu_indices(n, k=2)
    free = np.zeros((n, n), dtype=bool)
    free[np.arange(n - 1), np.arange(1, n)] = True  # consecutive segments are the raw path's own
    if len(ii):
        free[ii, jj] = problem.segments_free(path[ii], path[jj])
    seg = np.linalg.norm(path[None, :, :] - path[:, None, :], axis=-1)
    best = np.full(n, np.inf)
    hops = np.zeros(n, dtype=int)
    prev = np.full(n, -1)
    best[0] = 0.0
    for j in range(1, n):
        cand = np.where(free[:j, j], best[:j] + seg[:j, j], np.inf)
        # ties (collinear points) broken towards fewer nodes
        key = cand + 1e-12 * hops[:j]
        i = int(np.argmin(key))
        best[j], prev[j], hops[j] = cand[i], i, hops[i] + 1
    order = [n - 1]
    while order[-1] != 0:
        order.append(int(prev[order[-1]]))
    return path[order[::-1]]


# ------------------------------------------------------------------------------------------------
# population planners


@dataclass
class PopulationState:
    """The state a population step works on. ``X`` and ``fit`` are replaced or edited in place."""

    X: np.ndarray
    fit: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    rng: np.random.Generator
    t: int = 0
    T: int = 1
    data: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class OptimizeResult:
    """Result of :meth:`PopulationPlanner.optimize` on a plain box-bounded objective."""

    x: np.ndarray
    fun: float
    iterations: int
    evaluations: int
    history: np.ndarray
    stop: str  # "iterations", "evaluations" or "time"


class PopulationPlanner(Planner):
    """Base of AVOA-like planners. Subclasses implement ``initialize`` and ``step``.

    ``step`` receives an ``evaluate(X) -> f`` callable that evaluates a whole batch in one call
    and counts evaluations; a step may call it more than once (greedy CC-AVOA calls it twice)
    and must then declare so in :meth:`evals_per_iteration` so budgets are kept exactly.
    """

    PARAMS: ClassVar[tuple[Param, ...]] = (
        Param("population", 50, "int", "population size N (at least 2: the two best guide the rest)",
              range=(2, None)),
        Param("iterations", 500, "int", "iterations T", range=(1, None)),
        Param("waypoints", None, "int", "intermediate waypoints K of a path; null: the problem's default "
              "(20 in 2-D, 13 in 3-D, fewer for an arm)", range=(1, None)),
        Param("max_evaluations", None, "int", "objective-evaluation budget; null: none", range=(1, None)),
        TIME_LIMIT,
        Param("repair", True, "bool", "repair colliding waypoints before evaluation (paper step 6, Lamarckian)"),
    )

    # -- to implement --------------------------------------------------------------------------
    @abstractmethod
    def initialize(self, rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray, n: int) -> np.ndarray:
        """The initial population ``(n, D)`` inside ``[lb, ub]``."""

    def setup(self, state: PopulationState) -> None:
        """Hook after the initial population was evaluated (e.g. build the best-vulture archive)."""

    @abstractmethod
    def step(self, state: PopulationState, evaluate: Callable[[np.ndarray], np.ndarray]) -> None:
        """One iteration: move the population and evaluate it (``state.t`` is 0-based)."""

    def warm_up(self, problem: Problem) -> None:
        """A tiny untimed run (2 iterations, 4 vultures) compiles the step kernels before the clock
        starts, so that a first solve after install does not spend its time budget compiling."""
        def tiny() -> None:
            p = {**self.params, "population": 4, "iterations": 2, "max_evaluations": None, "time_limit_s": None}
            try:
                type(self)(**p)._plan(problem, np.random.default_rng(0), None)
            except Exception:  # noqa: BLE001 - best effort: the real solve reports any real problem
                pass

        _jit.warm_up(("planner", type(self), type(problem), str(self.params.get("backend"))), tiny)

    def evals_per_iteration(self, n: int) -> int:
        """Objective evaluations one :meth:`step` makes for population size ``n``."""
        return n

    # -- the loop ------------------------------------------------------------------------------
    def optimize(self, objective: Callable[[np.ndarray], np.ndarray], lb: np.ndarray, ub: np.ndarray,
                 rng: RngLike = None, *, repair: Callable[[np.ndarray], np.ndarray] | None = None,
                 deadline: float | None = None) -> OptimizeResult:
        """Minimise a batched ``objective((N, D)) -> (N,)`` over the box ``[lb, ub]``.

        Uses this planner's ``population``, ``iterations``, ``max_evaluations`` and
        ``time_limit_s``. ``repair``, if given, maps a batch of positions to repaired positions
        before evaluation (Lamarckian: the repaired positions replace the population's).
        """
        gen, _ = make_rng(rng)
        lb = np.asarray(lb, dtype=float)
        ub = np.asarray(ub, dtype=float)
        if lb.shape != ub.shape or lb.ndim != 1 or not np.all(lb < ub):
            raise InputError("lb, ub: must be 1-D arrays of equal length with lb < ub everywhere")
        p = self.params
        n, T = int(p["population"]), int(p["iterations"])
        max_ev = p["max_evaluations"]
        if deadline is None and p.get("time_limit_s") is not None:
            deadline = time.perf_counter() + float(p["time_limit_s"])
        best = {"x": None, "f": np.inf}
        count = [0]

        def evaluate(X: np.ndarray) -> np.ndarray:
            if repair is not None:
                X[...] = repair(X)
            f = np.asarray(objective(X), dtype=float)
            if f.shape != (len(X),):
                raise InputError(f"objective: must return shape ({len(X)},), got {f.shape}")
            f = np.where(np.isnan(f), np.inf, f)  # a NaN fitness must never win a comparison
            count[0] += len(X)
            i = int(np.argmin(f))
            if f[i] < best["f"]:
                best["f"], best["x"] = float(f[i]), X[i].copy()
            return f

        X = np.clip(self.initialize(gen, lb, ub, n), lb, ub)
        state = PopulationState(X=X, fit=np.zeros(n), lb=lb, ub=ub, rng=gen, t=0, T=T)
        state.fit = evaluate(state.X)
        self.setup(state)
        hist: list[float] = []
        stop = self._iterate(state, evaluate, objective, 0, max_ev, deadline, best, count, hist)
        return OptimizeResult(x=best["x"], fun=best["f"], iterations=len(hist), evaluations=count[0],
                              history=np.array(hist), stop=stop)

    def _iterate(self, state: PopulationState, evaluate: Callable[[np.ndarray], np.ndarray], objective: Any,
                 t0: int, max_ev: int | None, deadline: float | None, best: dict[str, Any], count: list[int],
                 hist: list[float]) -> str:
        """Iterations ``t0 .. T - 1`` of the loop (appending the best-so-far to ``hist``); returns
        why it stopped (``"iterations"``, ``"evaluations"`` or ``"time"``). A subclass may run the
        same iterations faster (AVOA's fused kernels) as long as every number stays the same."""
        per = self.evals_per_iteration(len(state.X))
        for t in range(t0, state.T):
            if max_ev is not None and count[0] + per > max_ev:
                return "evaluations"
            if deadline is not None and time.perf_counter() >= deadline:
                return "time"
            state.t = t
            self.step(state, evaluate)
            hist.append(best["f"])
        return "iterations"

    def _waypoints(self, problem: Problem) -> int:
        """``K``: the ``waypoints`` parameter, else the problem's default, else the paper's D = 40."""
        # a problem may know a better default (the arm needs fewer waypoints than a grid world)
        return (self.params["waypoints"] or getattr(problem, "default_waypoints", None)
                or default_waypoints(problem.dim))

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        return self._plan_k(problem, rng, deadline, self._waypoints(problem))

    def _plan_k(self, problem: Problem, rng: np.random.Generator, deadline: float | None, k: int) -> Outcome:
        """Optimise ``k`` waypoints and turn the best vulture into an outcome."""
        lb = np.tile(problem.lower, k)
        ub = np.tile(problem.upper, k)
        # the repair (paper step 6) is fused into the objective: it edits the population in place
        objective = problem.population_objective(k, repair=bool(self.params["repair"]))

        res = self.optimize(objective, lb, ub, rng, deadline=deadline)
        path = problem.decode(res.x[None, :], k)[0]
        budget = res.stop != "iterations"
        check = problem.validate(path)
        if not check:
            status = Status.BUDGET_EXHAUSTED if budget else Status.NO_SOLUTION
            return Outcome(None, status, f"best path after {res.iterations} iterations "
                           f"({res.evaluations} evaluations) still collides: {check.reason}",
                           res.iterations, res.evaluations, res.history, {"best_fitness": res.fun,
                                                                           "best_invalid_path": path})
        return Outcome(path, Status.EXACT, "", res.iterations, res.evaluations, res.history,
                       {"best_fitness": res.fun, "stop": res.stop})
