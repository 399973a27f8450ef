"""Tools and payloads on the flange: mounting transform, TCP, collision geometry, mass (SI).

A tool file (``armplan-tool/1`` JSON, or the ``tool`` object of a world) gives::

    {"format": "armplan-tool/1", "name": "spindle", "units": "SI: m, rad, kg",
     "mount": {"xyz": [0, 0, 0], "rpy": [0, 0, 0]},      # flange -> tool base
     "tcp":   {"xyz": [0.4, 0, 0], "rpy": [0, 0, 0]},    # tool base -> tool centre point
     "mass": 12.0, "com": [0.2, 0, 0],                    # kg; COM in the tool base frame
     "inertia": {"ixx": .., "iyy": .., "izz": .., "ixy": .., "ixz": .., "iyz": ..},  # about the COM
     "geometry": [{"capsule": {"p0": [..], "p1": [..], "radius": ..}},
                  {"sphere": {"center": [..], "radius": ..}},
                  {"box": {"size": [..]}, "origin": {"xyz": [..], "rpy": [..]}},
                  {"cylinder": {"radius": .., "length": ..}, "origin": {..}}]}

``flange`` is the model's flange frame (for the FANUC models the URDF ``flange``, x out of the
faceplate). :func:`with_tool` returns a model whose flange **is the TCP**, so every consumer follows
without change: IK solves for TCP poses, the planners and the clearance check see the tool capsules
(attached to the last link, a collision link ``tool`` adjacent to it, so self-collision checks the
tool against every other link), and dynamics (RNEA, gravity torques) carry the tool's mass in the
last link's inertial (parallel-axis theorem). Boxes and cylinders are covered by
:mod:`armplan.robot.fit` (conservative).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as V
from ..errors import RobotModelError
from . import fit
from .dynamics import combine_inertials
from .model import Capsules, RobotModel, transform

TOOL_FORMAT = "armplan-tool/1"
#: Largest magnitude of a tool length (m), angle (rad), mass (kg) and inertia entry (kg m^2). A tool rides on
#: the flange: a coordinate 10 m from it is a unit or typing error, and an unbounded one made every motion
#: check bisect for minutes (the speed bound grows with the tool's reach; found by fuzzing a world's tool).
TOOL_LENGTH_LIMIT = 10.0
TOOL_ANGLE_LIMIT = 100.0
TOOL_MASS_LIMIT = 1.0e4
TOOL_INERTIA_LIMIT = 1.0e5


@dataclass(frozen=True)
class Tool:
    """A rigid tool: ``mount`` (flange -> tool base), ``tcp`` (tool base -> TCP), ``caps`` = capsules in the
    tool base frame ``(p0 (k, 3), p1 (k, 3), radius (k,))``, ``mass`` (kg), ``com (3,)``, ``inertia (3, 3)``."""

    name: str
    mount: np.ndarray = field(repr=False)
    tcp: np.ndarray = field(repr=False)
    caps: fit.Caps = field(repr=False)
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3), repr=False)
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)), repr=False)


def _fail(where: str, problem: str, got: Any = None) -> RobotModelError:
    return V.fail(RobotModelError, where, problem, got, True)


def _vec(v: Any, where: str, n: int = 3, limit: float = TOOL_LENGTH_LIMIT) -> np.ndarray:
    if not isinstance(v, list) or len(v) != n:
        raise _fail(where, f"must be a list of {n} numbers", v)
    return np.array([V.number(RobotModelError, x, f"{where}[{i}]", limit=limit) for i, x in enumerate(v)])


def _pose(d: Any, where: str) -> np.ndarray:
    if d is None:
        return np.eye(4)
    if not isinstance(d, dict):
        raise _fail(where, "must be an object {xyz, rpy}", d)
    V.keys(RobotModelError, d, where, (), ("xyz", "rpy"))
    return transform(_vec(d.get("xyz", [0, 0, 0]), f"{where}.xyz"), _vec(d.get("rpy", [0, 0, 0]), f"{where}.rpy",
                                                                       limit=TOOL_ANGLE_LIMIT))


def _pos(v: Any, where: str) -> float:
    return V.number(RobotModelError, v, where, positive=True, limit=TOOL_LENGTH_LIMIT)


def tool_from_dict(d: Any, where: str = "tool") -> Tool:
    """Validate a tool object (see the module docstring); errors name the field."""
    if not isinstance(d, dict):
        raise _fail(where, "must be an object", d)
    V.keys(RobotModelError, d, where, ("name",), ("format", "units", "mount", "tcp", "mass", "com", "inertia",
                                                 "geometry", "note"))
    if "format" in d and d["format"] != TOOL_FORMAT:
        raise _fail(f"{where}.format", f"unsupported format version (expected '{TOOL_FORMAT}')", d["format"])
    name = V.string(RobotModelError, d["name"], f"{where}.name")
    mass = V.number(RobotModelError, d.get("mass", 0.0), f"{where}.mass", nonneg=True, limit=TOOL_MASS_LIMIT)
    com = _vec(d.get("com", [0, 0, 0]), f"{where}.com")
    inertia = np.zeros((3, 3))
    if "inertia" in d:
        i = d["inertia"]
        if not isinstance(i, dict):
            raise _fail(f"{where}.inertia", "must be an object", i)
        V.keys(RobotModelError, i, f"{where}.inertia", ("ixx", "iyy", "izz"), ("ixy", "ixz", "iyz"))
        g = {k: V.number(RobotModelError, i.get(k, 0.0), f"{where}.inertia.{k}", limit=TOOL_INERTIA_LIMIT)
             for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                            [g["ixz"], g["iyz"], g["izz"]]])
        if np.linalg.eigvalsh(inertia).min() < -1e-9:
            raise _fail(f"{where}.inertia", "must be positive semi-definite", i)
    geo = d.get("geometry", [])
    if not isinstance(geo, list):
        raise _fail(f"{where}.geometry", "must be a list", geo)
    p0s, p1s, rs = [], [], []
    for k, gd in enumerate(geo):
        wg = f"{where}.geometry[{k}]"
        if not isinstance(gd, dict):
            raise _fail(wg, "must be an object", gd)
        V.keys(RobotModelError, gd, wg, (), ("capsule", "sphere", "box", "cylinder", "origin"))
        shapes = [s for s in ("capsule", "sphere", "box", "cylinder") if s in gd]
        if len(shapes) != 1:
            raise _fail(wg, "must have exactly one of capsule, sphere, box, cylinder", sorted(gd))
        s = shapes[0]
        v = gd[s]
        if not isinstance(v, dict):
            raise _fail(f"{wg}.{s}", "must be an object", v)
        if s == "capsule":
            V.keys(RobotModelError, v, f"{wg}.{s}", ("p0", "p1", "radius"))
            caps = (_vec(v["p0"], f"{wg}.{s}.p0")[None], _vec(v["p1"], f"{wg}.{s}.p1")[None],
                    np.array([_pos(v["radius"], f"{wg}.{s}.radius")]))
        elif s == "sphere":
            V.keys(RobotModelError, v, f"{wg}.{s}", ("radius",), ("center",))
            c = _vec(v.get("center", [0, 0, 0]), f"{wg}.{s}.center")
            caps = (c[None], c[None].copy(), np.array([_pos(v["radius"], f"{wg}.{s}.radius")]))
        elif s == "box":
            V.keys(RobotModelError, v, f"{wg}.{s}", ("size",))
            size = _vec(v["size"], f"{wg}.{s}.size")
            if np.any(size <= 0):
                raise _fail(f"{wg}.{s}.size", "must be > 0", v["size"])
            caps = fit.box(size)
        else:
            V.keys(RobotModelError, v, f"{wg}.{s}", ("radius", "length"))
            caps = fit.cylinder(_pos(v["radius"], f"{wg}.{s}.radius"), _pos(v["length"], f"{wg}.{s}.length"))
        caps = fit.transform_caps(caps, _pose(gd.get("origin"), f"{wg}.origin"))
        p0s.append(caps[0])
        p1s.append(caps[1])
        rs.append(caps[2])
    cat = (lambda xs, shape: np.concatenate(xs) if xs else np.zeros(shape))
    return Tool(name=name, mount=_pose(d.get("mount"), f"{where}.mount"), tcp=_pose(d.get("tcp"), f"{where}.tcp"),
                caps=(cat(p0s, (0, 3)), cat(p1s, (0, 3)), cat(rs, (0,))), mass=mass, com=com, inertia=inertia)


def load_tool(path: str | Path) -> Tool:
    """Read an ``armplan-tool/1`` JSON file (SI)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RobotModelError(f"tool '{path}': file not found") from None
    return tool_from_dict(V.loads_json(RobotModelError, text, f"tool '{path}'"), "tool")


def with_tool(model: RobotModel, tool: Tool) -> RobotModel:
    """``model`` with ``tool`` on its flange: the flange becomes the TCP (see the module docstring)."""
    ch = model.chain
    last = model.dof - 1
    t_tool = ch.flange @ tool.mount  # last link -> tool base
    masses, coms, inertias = ch.masses.copy(), ch.coms.copy(), ch.inertias.copy()
    if tool.mass > 0:
        r = t_tool[:3, :3]
        masses[last], coms[last], inertias[last] = combine_inertials(
            masses[last], coms[last], inertias[last], tool.mass, r @ tool.com + t_tool[:3, 3], r @ tool.inertia @ r.T)
    chain = dataclasses.replace(ch, flange=t_tool @ tool.tcp, masses=masses, coms=coms, inertias=inertias)
    c = model.capsules
    allowed = set(model.allowed_pairs)
    link_names = model.link_names
    tp0, tp1, trad = tool.caps
    if len(trad):
        owner_tool = len(link_names)
        link_names = link_names + (f"tool:{tool.name}",)
        for o in set(c.owner[c.link == last].tolist()):  # the tool touches the links it is bolted to
            allowed.add((min(o, owner_tool), max(o, owner_tool)))
        rot, tr = t_tool[:3, :3], t_tool[:3, 3]
        c = Capsules(names=c.names + tuple(f"tool:{tool.name}/c{k}" for k in range(len(trad))),
                     link=np.concatenate([c.link, np.full(len(trad), last)]),
                     p0=np.concatenate([c.p0, tp0 @ rot.T + tr]), p1=np.concatenate([c.p1, tp1 @ rot.T + tr]),
                     radius=np.concatenate([c.radius, trad]), owner=np.concatenate([c.owner, np.full(len(trad), owner_tool)]))
    sources = dict(model.sources)
    sources["tool"] = f"{tool.name}: {tool.mass:g} kg, {len(trad)} capsules, TCP = flange of this model"
    return dataclasses.replace(model, name=f"{model.name}+{tool.name}", chain=chain, capsules=c,
                               link_names=link_names, allowed_pairs=frozenset(allowed), sources=sources)


def attach(model: RobotModel, link: str, caps: fit.Caps, name: str, touch_links: tuple[str, ...] = (),
           where: str = "attached") -> RobotModel:
    """``model`` with extra collision geometry on a URDF link (a MoveIt attached object): the capsules
    ``caps`` (link frame, m) move with the link's body, as one more collision link ``attached:<name>``, never
    checked against the collision links of that body (it is bolted there) nor against ``touch_links``;
    checked against every obstacle and every other link.

    Raises
    ------
    RobotModelError
        naming ``where`` when the model does not know the link (JSON models have no URDF links; a link
        the URDF does not have) or a touch link is not a collision link.
    """
    if link not in model.link_poses:
        known = sorted(model.link_poses)
        raise RobotModelError(f"{where}.link: the robot has no link '{link}' to attach to"
                              + (f"; links: {', '.join(known)}" if known else " (a URDF robot is needed)"))
    body, t = model.link_poses[link]
    p0, p1, rad = fit.transform_caps(caps, t)
    c = model.capsules
    owner = len(model.link_names)
    names = model.link_names + (f"attached:{name}",)
    allowed = set(model.allowed_pairs)
    for o in set(c.owner[c.link == body].tolist()):
        allowed.add((min(o, owner), max(o, owner)))
    for k, tl in enumerate(touch_links):
        if tl not in model.link_names:
            if tl in model.link_poses:
                continue  # a link without collision geometry: nothing to allow
            raise RobotModelError(f"{where}.touch_links[{k}]: '{tl}' is not a link of the robot")
        o = model.link_names.index(tl)
        allowed.add((min(o, owner), max(o, owner)))
    c = Capsules(names=c.names + tuple(f"attached:{name}/c{k}" for k in range(len(rad))),
                 link=np.concatenate([c.link, np.full(len(rad), body)]), p0=np.concatenate([c.p0, p0]),
                 p1=np.concatenate([c.p1, p1]), radius=np.concatenate([c.radius, rad]),
                 owner=np.concatenate([c.owner, np.full(len(rad), owner)]))
    sources = dict(model.sources)
    sources[f"attached:{name}"] = f"{len(rad)} capsules on link {link}"
    return dataclasses.replace(model, capsules=c, link_names=names, allowed_pairs=frozenset(allowed), sources=sources)


def geometry_caps(geo: Any, where: str) -> fit.Caps:
    """The capsules of a list of tool geometry entries (``{"capsule"|"sphere"|"box"|"cylinder": .., "origin"}``,
    SI; as a tool's ``geometry``); errors name ``{where}.geometry[k]``."""
    return tool_from_dict({"name": "geometry", "geometry": geo}, where).caps

