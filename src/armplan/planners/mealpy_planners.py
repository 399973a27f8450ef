"""Any mealpy optimiser as an armplan planner: ``mealpy:OriginalGWO``, ``mealpy:OriginalAVOA``, ...

The optimiser runs on armplan's own path fitness with the same encoding as
:meth:`PopulationPlanner._plan <armplan.planners.base.PopulationPlanner._plan>`: ``K`` waypoints
between the fixed start and goal, in world coordinates, ``D = K * dim``. mealpy evaluates one
candidate per call (its maintainers declined batch evaluation), so each call decodes one path and
asks ``problem.fitness`` for a batch of one.

Parameters: ``population`` (mealpy ``pop_size``), ``iterations`` (``epoch``), ``waypoints``,
``max_evaluations`` and ``time_limit_s`` (mealpy termination ``max_fe`` / ``max_time``), ``repair``
(Baldwinian: a candidate is evaluated as its repaired path, since mealpy offers no way to write a
repaired position back into its population; off by default), plus every keyword the mealpy class's
constructor takes (e.g. ``p1`` of ``OriginalAVOA``) with mealpy's defaults.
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
        Param("population", 50, "int", "mealpy pop_size", range=(2, None)),
        Param("iterations", 500, "int", "mealpy epoch", range=(2, None)),
        Param("waypoints", None, "int", "intermediate waypoints K of a path; null: 20 in 2-D, 13 in 3-D",
              range=(1, None)),
        Param("max_evaluations", None, "int", "objective-evaluation budget (mealpy max_fe, kept exactly); "
              "null: none", range=(1, None)),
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
            calls[0] += 1
            return float(problem.fitness(decode(x))[0])

        base = {p.name for p in self.BASE_PARAMS}
        own = {n: v for n, v in self.params.items() if n not in base}
        model = self.mealpy_class(epoch=int(self.params["iterations"]), pop_size=int(self.params["population"]),
                                  **own)
        term: dict[str, Any] = {"max_epoch": int(self.params["iterations"])}
        if self.params["max_evaluations"] is not None:
            term["max_fe"] = int(self.params["max_evaluations"])
        if deadline is not None:
            term["max_time"] = max(1e-3, deadline - time.perf_counter())
        spec = {"obj_func": obj, "bounds": FloatVar(lb=lb.tolist(), ub=ub.tolist()), "minmax": "min",
                "log_to": None}
        try:
            best = model.solve(spec, termination=term, seed=int(rng.integers(0, 2**31 - 1)))
        except ValueError as e:  # mealpy validates its own arguments: surface that as our input error
            raise InputError(f"planner '{self.name}': mealpy refused the parameters: {e}") from None
        hist = np.asarray(model.history.list_global_best_fit, dtype=float)
        path = decode(best.solution)[0]
        evals = calls[0]
        stop = "iterations" if len(hist) >= self.params["iterations"] else "budget"
        extras = {"best_fitness": float(best.target.fitness), "stop": stop}
        if not problem.validate(path).valid:
            st = Status.BUDGET_EXHAUSTED if stop == "budget" else Status.NO_SOLUTION
            return Outcome(None, st, f"mealpy {self.mealpy_class.__name__}: best path still collides",
                           len(hist), evals, hist, extras)
        return Outcome(path, Status.EXACT, "", len(hist), evals, hist, extras)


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
        "PARAMS": extend(MealpyPlanner.BASE_PARAMS, *_own_params(cls)),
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
