"""Planner registry: every planner is a small class registered by name.

>>> from armplan import planners
>>> planner = planners.get("ccavoa", iterations=200)
>>> result = planner.solve(problem, rng=0)            # doctest: +SKIP

Unknown names and parameters raise :class:`~armplan.errors.UnknownNameError` with the valid
ones and a "did you mean".
"""
from __future__ import annotations

import importlib
from typing import Any

from ..errors import unknown
from .base import Planner, PopulationPlanner, registry

# Built-in planners register themselves on import.
_BUILTIN = ("avoa", "ccavoa", "rrt", "astar", "memetic", "rrt_connect_joint", "visibility")
_OPTIONAL = ("ompl_planners", "mealpy_planners")  # register only when their library is installed
_loaded: set[str] = set()


def _load(optional: bool = True) -> None:
    """Import the planner modules (they register themselves). The optional families (OMPL, mealpy)
    are imported only when a listing or one of their names asks for them: importing mealpy alone
    takes about a second."""
    if "builtin" not in _loaded:
        _loaded.add("builtin")
        for mod in _BUILTIN:
            importlib.import_module(f"{__name__}.{mod}")
    if optional and "optional" not in _loaded:
        _loaded.add("optional")
        for mod in _OPTIONAL:
            try:
                importlib.import_module(f"{__name__}.{mod}")
            except ImportError:
                pass


def names() -> list[str]:
    """Names of all registered planners."""
    _load()
    return sorted(registry)


def get(name: str, **params: Any) -> Planner:
    """A planner instance by registered name with the given hyperparameters."""
    _load(optional=False)
    if name not in registry:
        _load()
    if name not in registry:
        if name.startswith("mealpy:") or name.startswith("ompl:"):
            # dynamic families: resolved by their module
            fam = "mealpy_planners" if name.startswith("mealpy:") else "ompl_planners"
            try:
                m = importlib.import_module(f"{__name__}.{fam}")
            except ImportError as e:
                raise unknown("planner", name, registry) from e
            return m.make(name, **params)
        raise unknown("planner", name, registry)
    return registry[name](**params)


def describe() -> list[dict[str, Any]]:
    """``[{"name", "params", "description"}, ...]`` for every registered planner."""
    _load()
    return [{"name": n, "params": dict(registry[n].defaults), "description": registry[n].description}
            for n in sorted(registry)]


__all__ = ["Planner", "PopulationPlanner", "get", "names", "describe", "registry"]
