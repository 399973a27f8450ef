"""The robot model of a world: bundled name or URDF (+ SRDF), the world's allowed collisions and tool.

:func:`world_robot` is the one place a :class:`~armplan.world.World` becomes a
:class:`~armplan.robot.model.RobotModel` (the arm problems call it). Version-1 worlds name a bundled
model; version-2 worlds (:mod:`armplan.world_v2`) may give a URDF with an SRDF, a planning group, frozen
joints off the chain, link pairs never checked against each other (``allowed_collisions``, as MoveIt's
allowed-collision matrix) and a tool (:mod:`armplan.robot.tool`). Errors name the world's field.
Models are cached per world content (URDF parsing costs milliseconds; a benchmark builds hundreds of
problems on one robot).
"""
from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import WorldError, did_you_mean
from ..world import World
from .model import RobotModel, load_robot
from .selfcollision import link_pairs, sample_pairs, with_sampled_pairs
from .tool import attach, geometry_caps, load_tool, tool_from_dict, with_tool
from .urdf import load_urdf

_CACHE: dict[Any, RobotModel] = {}
_CACHE_MAX = 32


def _prismatic_joints(urdf: str) -> set[str]:
    try:
        root = ET.parse(urdf).getroot()
    except (ET.ParseError, OSError):
        return set()  # load_urdf reports the file's problem itself
    return {j.get("name", "") for j in root.iter("joint") if j.get("type") == "prismatic"}


def _key(world: World) -> Any:
    spec = world.robot_spec
    files = []
    if spec is not None and spec.urdf is not None:
        files = [f for f in (spec.urdf, spec.srdf) if f]
    if isinstance(world.tool_spec, str):
        files.append(world.tool_spec)
    stamps = tuple((f, Path(f).stat().st_mtime_ns) for f in files if Path(f).exists())
    tool = world.tool_spec if isinstance(world.tool_spec, str) else repr(world.tool_spec)
    return (repr(spec) if spec is not None else world.robot, stamps, tool, world.allowed_collisions,
            repr(world.attached))


def world_robot(world: World) -> RobotModel:
    """The robot model of an arm world (see the module docstring).

    Raises
    ------
    WorldError
        for a point world, or an allowed-collision link the model does not have;
    RobotModelError
        for a bad URDF, SRDF or tool, naming the element or field.
    """
    if not world.is_arm:
        raise WorldError(f"world '{world.name}' is a point world: it has no robot")
    key = _key(world)
    if key in _CACHE:
        return _CACHE[key]
    spec = world.robot_spec
    if spec is None or spec.name is not None:
        model = load_robot(spec.name if spec is not None else world.robot)
    else:
        pris = _prismatic_joints(spec.urdf)
        frozen = {k: v * (spec.length_scale if k in pris else spec.angle_scale) for k, v in spec.frozen}
        model = load_urdf(spec.urdf, spec.srdf, group=spec.group, base_link=spec.base_link, tip_link=spec.tip_link,
                          name=spec.label, package_dirs=dict(spec.package_dirs) or None, frozen=frozen or None)
    if world.allowed_collisions:
        names = list(model.link_names)
        add = set(model.allowed_pairs)
        for k, pair in enumerate(world.allowed_collisions):
            idx = []
            for m, ln in enumerate(pair):
                if ln not in names:
                    raise WorldError(f"world.allowed_collisions[{k}][{m}]: '{ln}' is not a collision link of the robot"
                                     f"{did_you_mean(ln, names)}")
                idx.append(names.index(ln))
            i, j = sorted(idx)
            if i != j:
                add.add((i, j))
        model = dataclasses.replace(model, allowed_pairs=frozenset(add))
    if world.tool_spec is not None:
        tool = load_tool(world.tool_spec) if isinstance(world.tool_spec, str) else \
            tool_from_dict(world.tool_spec, "world.tool")
        model = with_tool(model, tool)
    for oid, link, geo, touch, where in world.attached:  # objects fixed to links (MoveIt attached objects)
        model = attach(model, link, geometry_caps(geo, where), oid, touch, where)
    if spec is not None and spec.name is None and spec.self_collision_samples > 0:
        # after the world's allowed collisions, tool and attached objects: their pairs count as well (a tool
        # always touching the wrist it is bolted to); cached with the model, per world content
        model = _drop_always_pairs(model, spec.self_collision_samples)
    if len(_CACHE) >= _CACHE_MAX:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = model
    return model


def _drop_always_pairs(model: RobotModel, samples: int) -> RobotModel:
    """``model`` without the checked link pairs in contact in every one of ``samples`` seeded random
    configurations (MoveIt's setup assistant's "always in collision"), listed in
    ``model.sources["self_collision_added"]``.

    SRDFs in the wild miss such pairs (a sensor flange bolted round the wrist, a tool on its link); checking
    them would refuse every configuration. Only "always" is added: a pair "never" seen in contact may still
    touch in a configuration the samples missed, so leaving it unchecked would not be safe (MoveIt adds it
    for speed; ``with_sampled_pairs(model, report, ("always", "never"))`` does that on request).
    """
    if not model.self_collision or not len(link_pairs(model)):
        return model
    report = sample_pairs(model, samples, seed=0)  # checked pairs only
    if not report.always:
        return model
    added = "; ".join(f"{a}-{b}" for a, b in report.always)
    sources = {**model.sources, "self_collision_added": f"{added} (in contact in every one of {samples} seeded "
                                                         "random configurations: not checked)"}
    return dataclasses.replace(with_sampled_pairs(model, report, ("always",)), sources=sources)


def world_joint_ends(world: World, model: RobotModel) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The start and goal configurations (model convention, SI) of a world that gives them as joints, else None.

    Raises
    ------
    WorldError
        naming the field when the values do not fit the robot (count, names, limits).
    """
    pris = np.asarray(model.chain.kinds) == 1
    out: list[np.ndarray | None] = []
    for label, jt in (("start", world.start_joints), ("goal", world.goal_joints)):
        if jt is None:
            out.append(None)
            continue
        q = jt.si(model.joint_names, pris)
        ex = model.limit_excess(q[None])[0]
        if ex > 1e-9:
            lo, hi = np.asarray(model.lower), np.asarray(model.upper)
            bad = [i for i in range(len(q)) if not lo[i] - 1e-9 <= q[i] <= hi[i] + 1e-9]
            what = (f"joint {model.joint_names[bad[0]]} = {q[bad[0]]:.6g} outside [{lo[bad[0]]:.6g}, {hi[bad[0]]:.6g}] "
                    "(SI)") if bad else "a coupled joint limit is exceeded"
            raise WorldError(f"{jt.where}: {what}")
        out.append(q)
    return out[0], out[1]


__all__ = ["world_joint_ends", "world_robot"]
