"""Planner registry: every planner is a small class registered by name.

>>> from armplan import planners
>>> planner = planners.get("ccavoa", iterations=200)
>>> result = planner.solve(problem, rng=0)            # doctest: +SKIP

Unknown names and parameters raise :class:`~armplan.errors.UnknownNameError` with the valid
ones and a "did you mean".
"""
from __future__ import annotations

import difflib
import importlib
from typing import Any

from ..errors import UnknownNameError
from .base import Planner, PopulationPlanner, registry

# Built-in planners register themselves on import.
_BUILTIN = ("avoa", "ccavoa", "rrt", "astar", "memetic", "rrt_connect_joint", "rrt_connect_compiled", "cycle_time",
            "visibility")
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


def _family_names(prefix: str) -> list[str]:
    """Every name of a dynamic family (``mealpy:`` builds its classes on demand)."""
    if prefix == "mealpy:":
        try:
            from .mealpy_planners import _all_optimizers
        except ImportError:
            return []
        return [f"mealpy:{n}" for n in _all_optimizers()]
    return [n for n in registry if n.startswith(prefix)]


def _unknown_planner(name: str, candidates: list[str]) -> UnknownNameError:
    """The unknown-planner error: the few closest names, the built-in ones and how to list the rest."""
    close = difflib.get_close_matches(name.lower(), [c.lower() for c in candidates], n=1, cutoff=0.5)
    spelled = {c.lower(): c for c in candidates}
    hint = f" (did you mean '{spelled[close[0]]}'?)" if close else ""
    own = sorted(n for n in registry if ":" not in n)
    families = sorted({n.split(":", 1)[0] for n in candidates if ":" in n})
    more = "".join(f", {f}:NAME" for f in families)
    return UnknownNameError(f"unknown planner '{name}'{hint}; valid: {', '.join(own)}{more} "
                            f"('armplan planners' lists them all)")


def canonical(name: str) -> str:
    """The registered spelling of a planner name, matched case-insensitively (``CCAVOA`` -> ``ccavoa``,
    ``mealpy:originalgwo`` -> ``mealpy:OriginalGWO``); raises with a short suggestion list."""
    if not isinstance(name, str) or not name:
        raise UnknownNameError(f"planner: must be a non-empty name, got {name!r}")
    _load(optional=False)
    if name in registry:
        return name
    _load()
    if name in registry:
        return name
    low = name.lower()
    prefix = next((f for f in ("mealpy:", "ompl:") if low.startswith(f)), None)
    candidates = sorted(set(registry) | (set(_family_names(prefix)) if prefix else set()))
    exact = [c for c in candidates if c.lower() == low]
    if len(exact) == 1:
        return exact[0]
    raise _unknown_planner(name, candidates)


def get(name: str, **params: Any) -> Planner:
    """A planner instance by registered name (case-insensitive) with the given hyperparameters."""
    name = canonical(name)
    if name not in registry and name.startswith("mealpy:"):  # dynamic family: built on first use
        from .mealpy_planners import make

        return make(name, **params)
    return registry[name](**params)


def describe() -> list[dict[str, Any]]:
    """``[{"name", "description", "reference", "params"}, ...]`` for every registered planner;
    ``params`` maps each name to ``{"default", "type", "range" | "choices", "doc", ...}``."""
    _load()
    return [{"name": n, "description": registry[n].description, "reference": registry[n].reference,
             "requires_arm": registry[n].requires_arm, "params": registry[n].param_schema()}
            for n in sorted(registry)]


__all__ = ["Planner", "PopulationPlanner", "get", "canonical", "names", "describe", "registry"]
