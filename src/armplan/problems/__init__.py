"""Planning problems: what a planner sees (OMPL's ProblemDefinition + validity checker).

Layer: above the model layer (:mod:`armplan.robot`, :mod:`armplan.geometry`) and the trajectory
math (:mod:`armplan.trajectory`), below the planners. See docs/design.md for the layer table.

* :mod:`.base` -- :class:`Problem` (the interface every planner talks to), :class:`PathCosts`,
  :class:`Validation`, the endpoint checks;
* :mod:`.point` -- :class:`PointProblem`, a point among spheres and boxes (paper secs. 2-3);
* :mod:`.arm` -- :class:`ArmProblem`, the flange path of a robot arm in Cartesian space, the whole arm checked;
* :mod:`.joint` -- :class:`JointProblem`, the same arm planned in its joint space (any planner on a box);
* :mod:`.dual_loop` -- :class:`DualLoopArmProblem`, the paper's ``F = alpha L + beta C + gamma D``.

:func:`make_problem` picks the class from a registry keyed by the world's kind (``"point"``, ``"arm"``).
"""
from __future__ import annotations

from typing import Any, Callable

from ..errors import InputError
from ..world import World, load_world
from .arm import ArmProblem
from .base import PENALTIES, PathCosts, Problem, Validation
from .dual_loop import DualLoopArmProblem
from .joint import JointProblem
from .point import PointProblem

#: problem keys only an arm world accepts (a point world names them in its error)
ARM_KEYS = ("dual_loop", "gamma", "payload_kg", "margin", "robot", "orientation", "depth")
#: keys only the dual loop uses
DUAL_LOOP_KEYS = ("gamma", "payload_kg", "smoothing")


def world_kind(world: World) -> str:
    """The registry key of a world: ``"arm"`` when it names a robot, else ``"point"``."""
    return "arm" if world.is_arm else "point"


def _point(world: World, **kw: Any) -> Problem:
    arm_only = [k for k in ARM_KEYS if k in kw]
    if arm_only:
        raise InputError(f"{arm_only[0]}: only for arm worlds, and '{world.name}' is a point world")
    return PointProblem(world, **kw)


def _arm(world: World, **kw: Any) -> Problem:
    if kw.pop("dual_loop", False):
        return DualLoopArmProblem(world, **kw)
    for k in DUAL_LOOP_KEYS:
        if k in kw:
            raise InputError(f"{k}: only used by the dual loop (--dual-loop / dual_loop=true)")
    return ArmProblem(world, **kw)


#: world kind -> factory ``(world, **keys) -> Problem``; extend with :func:`register_problem`
PROBLEM_KINDS: dict[str, Callable[..., Problem]] = {"point": _point, "arm": _arm}


def register_problem(kind: str, factory: Callable[..., Problem]) -> None:
    """Register (or replace) the factory :func:`make_problem` uses for worlds of ``kind``."""
    PROBLEM_KINDS[kind] = factory


def make_problem(world: World | str, **kw: Any) -> Problem:
    """The problem of a world (bundled name, path or :class:`World`), chosen by its kind.

    Keyword arguments are the problem's keys (``alpha``, ``beta``, ``penalty``, ``big_m``; for arm
    worlds also ``margin``, ``orientation``, ``depth``, ``robot`` and ``dual_loop`` with ``gamma``,
    ``payload_kg``, ``smoothing``).
    """
    w = world if isinstance(world, World) else load_world(world)
    return PROBLEM_KINDS[world_kind(w)](w, **kw)


__all__ = ["ARM_KEYS", "ArmProblem", "DualLoopArmProblem", "JointProblem", "PENALTIES", "PROBLEM_KINDS", "PathCosts",
           "PointProblem", "Problem", "Validation", "make_problem", "register_problem", "world_kind"]
