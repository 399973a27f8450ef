"""Any mealpy optimiser as an armplan planner: ``mealpy:OriginalGWO``, ``mealpy:OriginalAVOA``, ...

The optimiser runs on armplan's own path fitness with the same encoding as
:meth:`PopulationPlanner._plan <armplan.planners.base.PopulationPlanner._plan>`: ``K`` waypoints
between the fixed start and goal, in world coordinates, ``D = K * dim``. mealpy evaluates one
candidate per call (its maintainers declined batch evaluation), so each call decodes one path and
asks ``problem.fitness`` for a batch of one.

Parameters: ``population`` (mealpy ``pop_size``), ``iterations`` (``epoch``), ``waypoints``,
``max_evaluations`` (mealpy termination ``max_fe``), ``time_limit_s``, ``repair`` (Baldwinian: a
candidate is evaluated as its repaired path, since mealpy offers no way to write a repaired position
back into its population; off by default), plus every keyword the mealpy class's constructor takes
(e.g. ``p1`` of ``OriginalAVOA``) with mealpy's defaults.

mealpy's own limits are declared in the ranges, so a value outside them is a one-line error naming our
field, before mealpy sees it: ``epoch`` at most 100,000 (:data:`EPOCH_CAP`), ``pop_size`` at most
10,000 and at least 2, 5 or 10 depending on the optimiser (asked of mealpy once per class), ``max_fe``
at least 10. The wall-time budget is kept by us, not by mealpy's ``max_time`` (which refuses budgets
under 0.1 s and is checked only at the end of an epoch): the objective stops the run at the first
evaluation past the deadline, and the result is the best of the epochs completed by then.
"""
from __future__ import annotations

import inspect
import time
from typing import Any, ClassVar

import numpy as np

import mealpy
from mealpy import FloatVar

from ..errors import InputError, unknown
from ..problems import Problem
from ..result import Status
from ..params import Param, extend
from .base import TIME_LIMIT, Outcome, Planner, default_waypoints, registry

_CLASSES: dict[str, type["MealpyPlanner"]] = {}

#: mealpy's validators (mealpy 3): ``epoch`` in [1, 100000], ``pop_size`` in [lo, 10000] with lo 2, 5 or 10
#: by optimiser, termination ``max_fe`` in [10, 1e9]
EPOCH_CAP = 100_000
POP_CAP = 10_000
FE_RANGE = (10, 1_000_000_000)


_TABLE: dict[str, type] = {}


def _all_optimizers() -> dict[str, type]:
    # mealpy's own registry: {"OriginalGWO": class, ...} (verbose=False: it prints otherwise)
    if not _TABLE:
        _TABLE.update(mealpy.get_all_optimizers(verbose=False))
    return _TABLE



class MealpyPlanner(Planner):
    """Base of the ``mealpy:*`` planners; :func:`make` builds one subclass per optimiser."""

    mealpy_class: ClassVar[type | None] = None
    reference: ClassVar[str] = "mealpy (Van Thieu & Mirjalili 2023), github.com/thieu1995/mealpy"
    BASE_PARAMS: ClassVar[tuple[Param, ...]] = (
        Param("population", 50, "int", "mealpy pop_size (the range is mealpy's for this optimiser)",
              range=(2, POP_CAP)),
        Param("iterations", 500, "int", "mealpy epoch (at most 100000, mealpy's cap)", range=(2, EPOCH_CAP)),
        Param("waypoints", None, "int", "intermediate waypoints K of a path; null: 20 in 2-D, 13 in 3-D",
              range=(1, None)),
        Param("max_evaluations", None, "int", "objective-evaluation budget (mealpy max_fe, kept exactly); "
              "null: none", range=FE_RANGE),
        TIME_LIMIT,
        Param("repair", False, "bool", "evaluate a candidate as its repaired path (Baldwinian)"),
    )
    PARAMS: ClassVar[tuple[Param, ...]] = BASE_PARAMS

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        d = problem.dim
        k = self.params["waypoints"] or default_waypoints(d)
        lb, ub = np.tile(problem.lower, k), np.tile(problem.upper, k)
        start, goal = problem.start[None, :], problem.goal[None, :]
        repair = bool(self.params["repair"])

        def decode(x: np.ndarray) -> np.ndarray:
            w = np.asarray(x, dtype=float).reshape(1, k, d)
            if repair:
                w = problem.repair(w)
            return np.concatenate([start[None], w, goal[None]], axis=1)

        cap = self.params["max_evaluations"]
        calls = [0]

        def obj(x: np.ndarray) -> float:
            # mealpy checks max_fe only at the end of an epoch; refuse the calls past the budget
            # (they are not evaluated, so not counted) to keep max_evaluations exact
            if cap is not None and calls[0] >= cap:
                return float("inf")
            if deadline is not None and time.perf_counter() >= deadline:
                raise _OutOfTime  # our budget, kept to one evaluation (module docstring)
            calls[0] += 1
            return float(problem.fitness(decode(x))[0])

        base = {p.name for p in self.BASE_PARAMS}
        own = {n: v for n, v in self.params.items() if n not in base}
        term: dict[str, Any] = {"max_epoch": int(self.params["iterations"])}
        if self.params["max_evaluations"] is not None:
            term["max_fe"] = int(self.params["max_evaluations"])
        spec = {"obj_func": obj, "bounds": FloatVar(lb=lb.tolist(), ub=ub.tolist()), "minmax": "min",
                "log_to": None}
        seed = int(rng.integers(0, 2**31 - 1))
        try:  # mealpy validates its own keywords (p1, ...): a refusal is our input error, naming the planner
            model = self.mealpy_class(epoch=int(self.params["iterations"]), pop_size=int(self.params["population"]),
                                      **own)
        except ValueError as e:
            raise InputError(f"planner '{self.name}': mealpy refused the parameters: {e}") from None
        timed_out = False
        try:
            best = model.solve(spec, termination=term, seed=seed)
        except _OutOfTime:
            timed_out = True
            best = model.g_best  # the best of the completed epochs (None: still initialising)
        hist = np.asarray(model.history.list_global_best_fit, dtype=float)
        evals = calls[0]
        stop = "iterations" if len(hist) >= self.params["iterations"] and not timed_out else "budget"
        if best is None or best.solution is None:
            return Outcome(None, Status.BUDGET_EXHAUSTED, f"mealpy {self.mealpy_class.__name__}: the time budget "
                           "ran out before the first population was evaluated", len(hist), evals, hist,
                           {"stop": "budget"})
        path = decode(best.solution)[0]
        extras = {"best_fitness": float(best.target.fitness), "stop": stop}
        if not problem.validate(path).valid:
            st = Status.BUDGET_EXHAUSTED if stop == "budget" else Status.NO_SOLUTION
            return Outcome(None, st, f"mealpy {self.mealpy_class.__name__}: best path still collides",
                           len(hist), evals, hist, extras)
        return Outcome(path, Status.EXACT, "", len(hist), evals, hist, extras)


class _OutOfTime(Exception):
    """Raised by the objective at the deadline to stop mealpy's loop."""


def _population_floor(cls: type) -> int:
    """The smallest ``pop_size`` mealpy's constructor of ``cls`` accepts (2, 5 or 10; asked of mealpy)."""
    for p in (2, 5, 10, 20):
        try:
            cls(epoch=2, pop_size=p)
            return p
        except ValueError:
            continue
    return 2  # an optimiser with some other rule: mealpy's refusal is then reported by solve  # pragma: no cover


def _own_params(cls: type) -> tuple[Param, ...]:
    """The keywords of a mealpy class's constructor, declared from their defaults (mealpy checks
    their values itself; a refusal becomes an InputError naming the planner)."""
    out = []
    for n, prm in inspect.signature(cls.__init__).parameters.items():
        if n in ("self", "epoch", "pop_size", "kwargs", "args") or prm.kind in (prm.VAR_KEYWORD, prm.VAR_POSITIONAL):
            continue
        if prm.default is not inspect.Parameter.empty:
            out.append(Param.infer(n, prm.default, f"mealpy {cls.__name__} keyword '{n}' (checked by mealpy)"))
    return tuple(out)


def _population_param(cls: type) -> Param:
    lo = _population_floor(cls)
    default = max(lo, int(MealpyPlanner.BASE_PARAMS[0].default))
    return Param("population", default, "int", f"mealpy pop_size (mealpy's range for {cls.__name__})",
                 range=(lo, POP_CAP))


def planner_class(name: str) -> type[MealpyPlanner]:
    """The planner class of ``mealpy:NAME`` (built and registered on first use)."""
    full = name if name.startswith("mealpy:") else f"mealpy:{name}"
    if full in registry:
        return registry[full]  # type: ignore[return-value]
    opt = full.split(":", 1)[1]
    table = _all_optimizers()
    if opt not in table:
        raise unknown("planner", full, [f"mealpy:{n}" for n in table])
    cls = table[opt]
    new = type(f"Mealpy{opt}", (MealpyPlanner,), {
        "name": full, "mealpy_class": cls, "__module__": __name__,
        "description": f"mealpy {opt} on armplan's path fitness (one candidate per call)",
        "PARAMS": extend(MealpyPlanner.BASE_PARAMS, *_own_params(cls), _population_param(cls)),
    })
    registry[full] = new  # dynamic family: registered on demand, never twice
    _CLASSES[full] = new
    return new


def make(name: str, **params: Any) -> Planner:
    """A ``mealpy:NAME`` planner; unknown names raise with a did-you-mean."""
    return planner_class(name)(**params)


# a few are listed in armplan.planners.names() up front (and so run in the conformance test);
# any other mealpy optimiser is built on demand by name. (OriginalPSO is not listed: it is a fine
# baseline but does not find a valid path on 2d-dense at the test budgets, measured up to T=600.)
for _n in ("OriginalAVOA", "OriginalGWO"):
    try:
        planner_class(_n)
    except Exception:  # pragma: no cover - a mealpy version without one of them
        pass
