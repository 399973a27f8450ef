"""armplan: collision-free paths and executable joint trajectories for industrial robot arms.

Problem, planner and result are separate objects:

>>> import armplan
>>> problem = armplan.make_problem("2d-dense")          # a bundled world, or a path to a JSON file
>>> planner = armplan.planners.get("ccavoa", iterations=300)
>>> result = planner.solve(problem, rng=7)
>>> bool(result), round(result.length, 2)                # doctest: +SKIP
(True, 72.1)

Units: SI inside (metres, radians, seconds); the paper's 2-D/3-D grids are dimensionless.
"""
from __future__ import annotations

from . import planners
from .errors import ArmplanError, InputError, RobotModelError, UnknownNameError, WorldError
from .problems import PointProblem, Problem, make_problem
from .result import PlanResult, Status
from .world import World, bundled_worlds, load_world

__version__ = "0.1.0"


def __getattr__(name: str):
    # the heavier subpackages load on first use: ``armplan.trajectory.execute(...)``, ``armplan.export``
    if name in ("trajectory", "export", "robot", "geometry", "viz", "bench"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'armplan' has no attribute {name!r}")


def plan(world: str | World, planner: str = "ccavoa", rng: int | None = 0, **params) -> PlanResult:
    """Plan on a world with a registered planner in one call (see :mod:`armplan.planners`)."""
    return planners.get(planner, **params).solve(make_problem(world), rng=rng)


__all__ = ["ArmplanError", "InputError", "PlanResult", "PointProblem", "Problem", "RobotModelError", "Status",
           "UnknownNameError", "World", "WorldError", "bundled_worlds", "load_world", "make_problem", "plan",
           "planners", "__version__"]
