"""Planning problems: what a planner sees (OMPL's ProblemDefinition + validity checker).

Layer: above the model layer (:mod:`armplan.robot`, :mod:`armplan.geometry`) and the trajectory
math (:mod:`armplan.trajectory`), below the planners. See docs/design.md for the layer table.

* :mod:`.base` -- :class:`Problem` (the interface every planner talks to), :class:`PathCosts`,
  :class:`Validation`, the endpoint checks;
* :mod:`.point` -- :class:`PointProblem`, a point among spheres and boxes (paper secs. 2-3);
* :mod:`.arm` -- :class:`ArmProblem`, the flange path of a robot arm in Cartesian space, the whole arm checked;
* :mod:`.joint` -- :class:`JointProblem`, the same arm planned in its joint space (any planner on a box);
* :mod:`.pose` -- :class:`PoseProblem`, Cartesian waypoints with a free flange approach each
  (``orientation="waypoint"``, paper sec. 4.5.4);
* :mod:`.dual_loop` -- :class:`DualLoopArmProblem`, the paper's ``F = alpha L + beta C + gamma D``.

:func:`make_problem` picks the class from a registry keyed by the world's kind (``"point"``, ``"arm"``).
"""
from __future__ import annotations

from typing import Any, Callable

from ..errors import InputError, unknown
from ..params import Param, by_name, extend, unknown_name
from ..world import World, load_world
from .arm import ArmProblem
from .base import FITNESS_PARAMS, PENALTIES, PathCosts, Problem, Validation
from .dual_loop import DUAL_LOOP_PARAMS, DualLoopArmProblem
from .joint import JointProblem
from .objectives import OBJECTIVE, OBJECTIVES
from .point import PointProblem
from .pose import PoseProblem

#: the key that turns an arm problem into the dual loop (``--dual-loop`` on the command line)
DUAL_LOOP = Param("dual_loop", False, "bool", "arm worlds: add the dynamic penalty gamma D to the fitness "
                  "(paper 4.5.3; enables gamma, payload_kg, smoothing)")

#: world kind -> the declared keys :func:`make_problem` accepts for it (``armplan problems`` lists them)
PROBLEM_PARAMS: dict[str, tuple[Param, ...]] = {
    "point": PointProblem.PARAMS,
    # ``samples`` is an ignored constructor argument kept for old code, not a key worth offering
    "arm": extend(ArmProblem.PARAMS, DUAL_LOOP, *DUAL_LOOP_PARAMS,
                  Param("objective", "length", "str", OBJECTIVE.doc + "; dual: the paper's dual loop (= dual_loop)",
                        choices=(*OBJECTIVES, "dual")),
                  Param("space", "cartesian", "str", "cartesian: waypoints are flange positions (ArmProblem); joint: "
                        "waypoints are configurations (JointProblem)", choices=("cartesian", "joint")),
                  Param("ends", "ik", "str", "space=joint: ik (paths start and end at the arm IK's configurations) or "
                        "free (at any free configuration with the flange at the start / goal point)",
                        choices=("ik", "free")),
                  Param("preset", None, "str", "arm presets: paper (the paper's formulation) or cycle-time (time "
                        "objective, joint space, shortcut); explicit keys win", choices=("paper", "cycle-time")),
                  drop=("samples",)),
}
#: problem keys only an arm world accepts (a point world names them in its error)
ARM_KEYS = tuple(n for n in by_name(PROBLEM_PARAMS["arm"]) if n not in by_name(PROBLEM_PARAMS["point"]))
#: keys only the dual loop uses
DUAL_LOOP_KEYS = tuple(p.name for p in DUAL_LOOP_PARAMS)
#: arm presets: problem keys (and ``space``: plan the arm in ``"cartesian"`` or ``"joint"`` space).
#: ``paper`` is the paper's formulation unchanged (docs/reproduction.md uses it); ``cycle-time`` is the
#: product default of ``armplan plan`` on arm worlds: the stop-to-stop cycle time as objective, joint-space
#: search (waypoints are configurations, so the wrist orientation is free at every waypoint), and the
#: joint-space shortcut pass afterwards (docs/robot.md, "Arm objectives, shortcut pass and presets").
ARM_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"space": "cartesian"},
    "cycle-time": {"space": "joint", "objective": "time", "shortcut": True, "ends": "free"},
}
SPACES = ("cartesian", "joint")


def world_kind(world: World) -> str:
    """The registry key of a world: ``"arm"`` when it names a robot, else ``"point"``."""
    return "arm" if world.is_arm else "point"


def problem_params(kind: str) -> tuple[Param, ...]:
    """The declared keys of the problems of a world kind (``"point"``, ``"arm"``, or a registered one)."""
    if kind not in PROBLEM_PARAMS:
        raise unknown("world kind", kind, PROBLEM_PARAMS)
    return PROBLEM_PARAMS[kind]


def _point(world: World, **kw: Any) -> Problem:
    return PointProblem(world, **kw)


def _arm(world: World, **kw: Any) -> Problem:
    preset = kw.pop("preset", None)
    if preset is not None:
        if preset not in ARM_PRESETS:
            raise InputError(f"preset: must be one of {', '.join(ARM_PRESETS)}, got {preset!r}")
        kw = {**ARM_PRESETS[preset], **kw}
    space = kw.pop("space", "cartesian")
    if space not in SPACES:
        raise InputError(f"space: must be one of {', '.join(SPACES)}, got {space!r}")
    # a Cartesian problem checks a planner's joint path by its flange positions, so its ends are free anyway
    ends = kw.pop("ends", "ik")
    if kw.get("orientation") == "waypoint":  # the approach of every waypoint is a variable (paper 4.5.4)
        if space == "joint":
            raise InputError("orientation: 'waypoint' is a Cartesian encoding; in joint space (space=joint, the "
                             "cycle-time preset) every waypoint is a configuration already: use --preset paper or "
                             "--set space=cartesian")
        if kw.get("dual_loop") or kw.get("objective") == "dual":
            raise InputError("orientation: 'waypoint' is not available with the dual loop")
        return PoseProblem(_arm(world, **{**kw, "orientation": "fixed"}))
    if space == "joint":
        return JointProblem(_arm_cartesian(world, **kw), ends=ends)
    if world.start_joints is not None or world.goal_joints is not None:
        # a Cartesian plan re-solves its end points by IK and could start in another configuration
        raise InputError(f"space: world '{world.name}' gives its start or goal as joint configurations; plan it in "
                         "joint space (space=joint, or the default preset cycle-time)")
    return _arm_cartesian(world, **kw)


def _arm_cartesian(world: World, **kw: Any) -> Problem:
    if kw.get("objective") == "dual":  # the paper's dual loop: length + collision + dynamic penalty
        kw.pop("objective")
        kw["dual_loop"] = True
    if kw.pop("dual_loop", False):
        return DualLoopArmProblem(world, **kw)
    for k in DUAL_LOOP_KEYS:
        if k in kw:
            raise InputError(f"{k}: only used by the dual loop (--dual-loop / dual_loop=true)")
    return ArmProblem(world, **kw)


#: world kind -> factory ``(world, **keys) -> Problem``; extend with :func:`register_problem`
PROBLEM_KINDS: dict[str, Callable[..., Problem]] = {"point": _point, "arm": _arm}


def register_problem(kind: str, factory: Callable[..., Problem], params: tuple[Param, ...] = FITNESS_PARAMS) -> None:
    """Register (or replace) the factory :func:`make_problem` uses for worlds of ``kind``, with the
    declared keys it accepts."""
    PROBLEM_KINDS[kind] = factory
    PROBLEM_PARAMS[kind] = tuple(params)


def make_problem(world: World | str, **kw: Any) -> Problem:
    """The problem of a world (bundled name, path or :class:`World`), chosen by its kind.

    Keyword arguments are the problem's declared keys (:func:`problem_params`: ``alpha``, ``beta``,
    ``penalty``, ``big_m``; point worlds also ``backend``; arm worlds also ``robot``, ``margin``,
    ``orientation``, ``depth``, ``samples`` and ``dual_loop`` with ``gamma``, ``payload_kg``,
    ``smoothing``). Each is validated by its declaration; an unknown key gets a did-you-mean; ``objective``
    also takes ``dual`` (= ``dual_loop=True``), ``space`` picks :class:`ArmProblem` (``cartesian``) or its
    :class:`JointProblem` (``joint``), ``preset`` (:data:`ARM_PRESETS`; explicit keys win). Without a preset
    an arm world gets the paper's formulation.
    """
    w = world if isinstance(world, World) else load_world(world)
    kind = world_kind(w)
    decls = problem_params(kind)
    names = by_name(decls)
    for k in kw:
        if k not in names:
            other = [o for o, d in PROBLEM_PARAMS.items() if o != kind and k in by_name(d)]
            if other:
                raise InputError(f"{k}: only for {other[0]} worlds, and '{w.name}' is "
                                 f"{'an' if kind[0] in 'aeiou' else 'a'} {kind} world")
            raise unknown_name(f"{kind} problem '{w.name}'", k, names, kind="key")
    given = {k: names[k].validate(v) for k, v in kw.items()}
    return PROBLEM_KINDS[kind](w, **given)


__all__ = ["ARM_KEYS", "ARM_PRESETS", "SPACES", "DUAL_LOOP", "DUAL_LOOP_KEYS", "ArmProblem", "DualLoopArmProblem", "JointProblem", "PENALTIES", "PROBLEM_KINDS",
           "PROBLEM_PARAMS", "PathCosts", "PointProblem", "PoseProblem", "Problem", "Validation", "make_problem", "problem_params",
           "register_problem", "world_kind"]
