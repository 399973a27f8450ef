"""MoveIt input: a planning scene and a motion plan request -> an ``armplan-world/2`` world.

>>> from armplan.convert.moveit import convert                               # doctest: +SKIP
>>> world = convert("scene0001.yaml", "request0001.yaml", "panda.urdf", "panda.srdf")
>>> armplan.world.world_from_dict(world)                                    # or json.dump it

What is read (MoveIt's message fields, as ``moveit_msgs`` YAML; positions, orientations as lists
``[x, y, z]`` / ``[x, y, z, w]`` or as ``{x:, y:, z:, w:}`` mappings):

* scene ``world.collision_objects[]``: ``id``, the object ``pose`` if present (newer MoveIt: shape poses
  are relative to it; composed), ``primitives[]`` with ``primitive_poses[]``: ``box`` ``[x, y, z]``,
  ``sphere`` ``[radius]``, ``cylinder`` and ``cone`` ``[height, radius]`` (MoveIt's ``SolidPrimitive``
  order; axis along the local z, shapes centred on their bounding box), as names or MoveIt's numbers
  1-4; ``meshes[]`` (``vertices``, ``triangles[].vertex_indices``) with ``mesh_poses[]``; ``planes[]``
  (``coef [a, b, c, d]``) with ``plane_poses[]``. A box whose rotation is a right-angle one becomes an
  axis-aligned box; a cone its enclosing cylinder; a mesh an inline world mesh (a solid when watertight);
  a plane a box behind it, away from the robot (:func:`_obstacle_entry`). ``operation`` REMOVE objects
  are skipped;
* scene ``robot_state.attached_collision_objects[]``: ``link_name``, ``object`` (its shapes in the link's
  frame), ``touch_links`` -> the world's ``attached`` entries (:func:`_attached`; geometry moving with the
  link, a mesh as capsules around its bodies); a link the model does not have, a plane, or an object
  in another frame is refused naming the object;
* scene ``allowed_collision_matrix`` (``entry_names`` x ``entry_values``): every allowed pair of robot
  links, and of a robot link and a world object, becomes an ``allowed_collisions`` entry (a link-object
  entry: that link is never checked against any shape of that object); a link and an attached object: one
  of its ``touch_links``; an attached and a world object: the pair ``attached:<id>``, object;
  object-object entries and names of neither kind are listed under ``x-moveit.ignored_acm``;
* scene ``robot_state.multi_dof_joint_state``: the virtual joint's transform places the robot's root in
  the scene frame; obstacles are written in the robot's base frame (``frame: base_link``);
* request ``group_name`` (the SRDF planning group), ``start_state.joint_state`` (names, positions; the
  scene's ``robot_state`` when the request has none), the first ``goal_constraints[].joint_constraints``
  (joint-space goals only; pose goals are refused). Joints outside the group (fingers) are frozen at
  their start values (``robot.frozen``).

Units: MoveIt is SI, and so is the world written (``units: {"length": "m", "angle": "rad"}``), so no
value is rounded. ``bounds`` (the region the flange must stay in) is the cube of half side the robot's
reach around its base: MoveIt's ``workspace_parameters`` bound a mobile base, not the arm.

Cost: the robot model (URDF parse, capsule fit, about 0.1 s) is cached per file; a scene and request
are then read and converted in a few milliseconds (docs/cells.md has the measured figures).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as V
from ..errors import InputError
from ..geometry.shapes import matrix_quaternion, quaternion_matrix
from ..robot.model import RobotModel
from ..robot.tool import attach, geometry_caps
from ..robot.urdf import load_urdf

FORMAT = "armplan-world/2"
_PRIMITIVES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone", "box": "box", "sphere": "sphere",
               "cylinder": "cylinder", "cone": "cone", "BOX": "box", "SPHERE": "sphere", "CYLINDER": "cylinder",
               "CONE": "cone"}
_MODELS: dict[Any, RobotModel] = {}


def _load(src: Any, what: str) -> dict:
    """A YAML file path (or text containing a newline) or an already parsed mapping."""
    if isinstance(src, dict):
        return src
    s = str(src)
    if "\n" in s:
        text, label = s, what
    else:
        text = V.read_text(InputError, Path(s), f"{what} '{s}'")
        label = f"{what} '{s}'"
    data = V.loads_yaml(InputError, text, label, what, fast=True)
    if not isinstance(data, dict):
        raise InputError(f"{what}: must be a YAML mapping, got {V.short(data)}")
    return data


def _get(d: Any, key: str, where: str, default: Any = ...) -> Any:
    if isinstance(d, dict) and key in d:
        return d[key]
    if default is not ...:
        return default
    raise InputError(f"{where}.{key}: missing required key")


def _list(v: Any, where: str) -> list:
    if not isinstance(v, list):
        raise InputError(f"{where}: must be a list, got {V.short(v)}")
    return v


def _map(v: Any, where: str) -> dict:
    if not isinstance(v, dict):
        raise InputError(f"{where}: must be a mapping, got {V.short(v)}")
    return v


def _vec(v: Any, where: str, n: int, keys: str) -> np.ndarray:
    if isinstance(v, dict):
        try:
            v = [v[k] for k in keys]
        except KeyError as e:
            raise InputError(f"{where}.{e.args[0]}: missing required key") from None
    if not isinstance(v, list) or len(v) != n:
        raise InputError(f"{where}: must be {n} numbers [{', '.join(keys)}], got {V.short(v)}")
    return np.array([V.number(InputError, x, f"{where}[{i}]", limit=1e9) for i, x in enumerate(v)])


def _pose(p: Any, where: str) -> np.ndarray:
    """A geometry_msgs/Pose (``position``, ``orientation`` [x, y, z, w]) as a 4x4 transform."""
    if not isinstance(p, dict):
        raise InputError(f"{where}: must be a pose with 'position' and 'orientation', got {V.short(p)}")
    t = np.eye(4)
    t[:3, 3] = _vec(_get(p, "position", where, [0, 0, 0]), f"{where}.position", 3, "xyz")
    q = _vec(_get(p, "orientation", where, [0, 0, 0, 1]), f"{where}.orientation", 4, "xyzw")
    try:
        t[:3, :3] = quaternion_matrix(q)
    except ValueError:
        raise InputError(f"{where}.orientation: must be a non-zero quaternion [x, y, z, w], got {V.short(list(q))}") \
            from None
    return t


def _transform(tf: Any, where: str) -> np.ndarray:
    """A geometry_msgs/Transform (``translation``, ``rotation``) as a 4x4 transform."""
    return _pose({"position": _get(tf, "translation", where, [0, 0, 0]),
                  "orientation": _get(tf, "rotation", where, [0, 0, 0, 1])}, where)


def robot_model(urdf: str | Path, srdf: str | Path | None = None, group: str | None = None,
                frozen: dict[str, float] | None = None) -> RobotModel:
    """The URDF robot (cached per files, their modification times, group and frozen joints)."""
    files = [Path(urdf)] + ([Path(srdf)] if srdf is not None else [])
    for f in files:
        if not f.exists():
            raise InputError(f"{'urdf' if f == files[0] else 'srdf'}: file not found: {V.short(str(f))}")
    key = (tuple((str(f.resolve()), f.stat().st_mtime_ns) for f in files), group,
           tuple(sorted((frozen or {}).items())))
    if key not in _MODELS:
        _MODELS[key] = load_urdf(urdf, srdf, group=group, frozen=frozen)
    return _MODELS[key]


def _reach(model: RobotModel) -> float:
    """A bound of every capsule point's distance from the chain's base (m): the joint offsets, the flange
    and the farthest capsule end, by the triangle inequality (prismatic travel added)."""
    ch = model.chain
    lens = float(np.linalg.norm(ch.origins[:, :3, 3], axis=1).sum() + np.linalg.norm(ch.flange[:3, 3]))
    pris = np.asarray(ch.kinds) == 1
    if pris.any():
        lo, hi = np.asarray(model.lower), np.asarray(model.upper)
        lens += float(np.maximum(np.abs(lo), np.abs(hi))[pris].sum())
    c = model.capsules
    ext = float(np.max(np.maximum(np.linalg.norm(c.p0, axis=1), np.linalg.norm(c.p1, axis=1)) + c.radius)) \
        if len(c) else 0.0
    return lens + ext


PLANE_HALF_SIDE = 2.0  #: a plane's box: half side in the plane, in units of the robot's reach
PLANE_THICKNESS = 1.0  #: a plane's box: thickness behind the plane, in units of the robot's reach


def _dims(kind: str, dims: Any, where: str) -> list[float]:
    if not isinstance(dims, list):
        raise InputError(f"{where}.dimensions: must be a list of numbers, got {V.short(dims)}")
    d = [V.number(InputError, x, f"{where}.dimensions[{i}]", positive=True) for i, x in enumerate(dims)]
    need = {"box": 3, "sphere": 1, "cylinder": 2, "cone": 2}[kind]
    if len(d) < need:
        raise InputError(f"{where}.dimensions: a {kind} needs {need} numbers, got {V.short(dims)}")
    return d


def _pose_dict(t: np.ndarray) -> dict:
    return {"position": [float(x) for x in t[:3, 3]], "orientation": [float(x) for x in matrix_quaternion(t[:3, :3])]}


def _mesh(m: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    """A shape_msgs/Mesh (``vertices`` as points, ``triangles`` as ``vertex_indices``) -> vertices, faces."""
    m = _map(m, where)
    verts = _list(_get(m, "vertices", where), f"{where}.vertices")
    tris = _list(_get(m, "triangles", where), f"{where}.triangles")
    if len(verts) < 3 or not tris:
        raise InputError(f"{where}: a mesh needs at least 3 vertices and 1 triangle")
    v = np.array([_vec(p, f"{where}.vertices[{i}]", 3, "xyz") for i, p in enumerate(verts)])
    f = np.empty((len(tris), 3), np.int64)
    for i, t in enumerate(tris):
        idx = t.get("vertex_indices") if isinstance(t, dict) else t
        if not (isinstance(idx, list) and len(idx) == 3 and all(isinstance(x, int) and not isinstance(x, bool)
                                                                and 0 <= x < len(v) for x in idx)):
            raise InputError(f"{where}.triangles[{i}].vertex_indices: must be 3 indices into the {len(v)} vertices, "
                             f"got {V.short(idx)}")
        f[i] = idx
    return v, f


def _shapes(ob: dict, w: str, oid: str) -> list[tuple]:
    """The shapes of a collision object: ``(kind, data, pose in the object frame, where, id)``; kind one of
    box, sphere, cylinder, cone (data = dimensions), mesh (vertices, faces), plane (coefficients)."""
    out: list[tuple] = []
    for key, pkey in (("primitives", "primitive_poses"), ("meshes", "mesh_poses"), ("planes", "plane_poses")):
        items = _list(ob.get(key) or [], f"{w}.{key}")
        poses = _list(ob.get(pkey) or [], f"{w}.{pkey}")
        if len(items) != len(poses):
            raise InputError(f"{w}.{pkey}: {len(poses)} poses for {len(items)} {key}")
        for m, (it, pp) in enumerate(zip(items, poses)):
            wp = f"{w}.{key}[{m}]"
            t = _pose(pp, f"{w}.{pkey}[{m}]")
            if key == "primitives":
                t_ = _get(_map(it, wp), "type", wp)
                kind = _PRIMITIVES.get(t_) if isinstance(t_, (int, str)) and not isinstance(t_, bool) else None
                if kind is None:
                    raise InputError(f"{wp}.type: unknown primitive; valid: box, sphere, cylinder, cone, got {V.short(t_)}")
                data: Any = _dims(kind, _get(it, "dimensions", wp), wp)
            elif key == "meshes":
                kind, data = "mesh", _mesh(it, wp)
            else:
                kind = "plane"
                data = _vec(_get(_map(it, wp), "coef", wp), f"{wp}.coef", 4, "abcd")
                if not np.linalg.norm(data[:3]) > 1e-12:
                    raise InputError(f"{wp}.coef: the normal (a, b, c) must not be zero, got {V.short(data.tolist())}")
            out.append((kind, data, t, wp, oid))
    n = len(out)
    return [(k, d, t, wp, sid if n == 1 else f"{sid}#{i}") for i, (k, d, t, wp, sid) in enumerate(out)]


def _obstacle_entry(e: tuple, t_obj: np.ndarray, reach: float) -> dict:
    """One world obstacle from a shape of :func:`_shapes` placed by ``t_obj`` (object -> base frame).

    A cone becomes its enclosing cylinder (same height and base radius: SolidPrimitive shapes are centred
    on their bounding box). A plane ``a x + b y + c z + d = 0`` becomes a box on the side of the plane away
    from the robot's base (the base frame's origin; on the plane: the side ``a x + b y + c z + d <= 0``), one
    face on the plane, :data:`PLANE_HALF_SIDE` x reach half side around the base's projection and
    :data:`PLANE_THICKNESS` x reach thick: every point of the plane the robot can reach lies on that face,
    so whatever touches MoveIt's (thin) plane touches the box."""
    kind, data, t_loc, where, sid = e
    t = t_obj @ t_loc
    if kind == "sphere":
        o: dict[str, Any] = {"type": "sphere", "center": [float(x) for x in t[:3, 3]], "radius": data[0]}
    elif kind == "box":
        o = {"type": "box", "size": data[:3], "pose": _pose_dict(t)}
    elif kind in ("cylinder", "cone"):  # SolidPrimitive: HEIGHT = 0, RADIUS = 1
        o = {"type": "cylinder", "height": data[0], "radius": data[1], "pose": _pose_dict(t)}
        if kind == "cone":
            o["description"] = "MoveIt cone, as its enclosing cylinder"
    elif kind == "mesh":
        v, f = data
        o = {"type": "mesh", "vertices": v.tolist(), "triangles": f.tolist(), "pose": _pose_dict(t)}
    else:
        nrm = float(np.linalg.norm(data[:3]))
        n = t[:3, :3] @ (data[:3] / nrm)
        p = t[:3, :3] @ (-data[3] / nrm * data[:3] / nrm) + t[:3, 3]  # a point of the plane, base frame
        side = float(n @ -p)  # signed distance of the base origin along n
        m = n if side < -1e-9 else -n  # into the box: away from the robot (on the plane: a x + b y + c z + d <= 0)
        foot = -side * n  # the base origin's projection onto the plane
        thick = PLANE_THICKNESS * reach
        tb = np.eye(4)
        tb[:3, :3], tb[:3, 3] = _frame_z(m), foot + 0.5 * thick * m
        half = PLANE_HALF_SIDE * reach
        o = {"type": "box", "size": [2 * half, 2 * half, thick], "pose": _pose_dict(tb),
             "description": "MoveIt plane, as a box behind it (away from the robot)"}
    if sid:
        o["id"] = sid
    return o


def _frame_z(n: np.ndarray) -> np.ndarray:
    """A rotation whose third column is the unit vector ``n``."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(a, n)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(n, x), n])


def _rpy(r: np.ndarray) -> list[float]:
    """URDF roll-pitch-yaw of a rotation (``R = Rz(yaw) Ry(pitch) Rx(roll)``)."""
    sp = -float(r[2, 0])
    pitch = math.asin(max(-1.0, min(1.0, sp)))
    if abs(sp) < 1.0 - 1e-12:
        return [math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])]
    return [0.0, pitch, math.atan2(-r[0, 1], r[1, 1])]  # gimbal lock: the roll folded into the yaw


def _attached(ao: Any, w: str, model: RobotModel) -> dict:
    """A MoveIt attached collision object -> a world ``attached`` entry (geometry in the link frame, SI):
    primitives as tool geometry (a cone as its enclosing cylinder), a mesh as capsules around each of its
    bodies (:func:`armplan.robot.fit.mesh`, conservative); planes cannot be carried by a link."""
    from ..robot import fit

    ao = _map(ao, w)
    link = _get(ao, "link_name", w)
    ob = _map(_get(ao, "object", w), f"{w}.object")
    oid = str(ob.get("id", "")) or f"attached{w.rsplit('[', 1)[-1].rstrip(']')}"
    if not isinstance(link, str) or link not in model.link_poses:
        raise InputError(f"{w}.link_name: attached object '{oid}': the robot has no link {V.short(link)} to carry it")
    hdr = ob.get("header") or {}
    fid = hdr.get("frame_id", "") if isinstance(hdr, dict) else ""
    if fid not in ("", link, "/" + link):
        raise InputError(f"{w}.object.header.frame_id: attached object '{oid}' must be given in its link's frame "
                         f"'{link}', got {V.short(fid)}")
    t_obj = _pose(ob["pose"], f"{w}.object.pose") if isinstance(ob.get("pose"), dict) else np.eye(4)
    geo: list[dict] = []
    for kind, data, t_loc, where, _ in _shapes(ob, f"{w}.object", oid):
        t = t_obj @ t_loc
        origin = {"xyz": [float(x) for x in t[:3, 3]], "rpy": _rpy(t[:3, :3])}
        if kind == "sphere":
            geo.append({"sphere": {"center": origin["xyz"], "radius": data[0]}})
        elif kind == "box":
            geo.append({"box": {"size": data[:3]}, "origin": origin})
        elif kind in ("cylinder", "cone"):
            geo.append({"cylinder": {"radius": data[1], "length": data[0]}, "origin": origin})
        elif kind == "mesh":
            v = data[0] @ t[:3, :3].T + t[:3, 3]
            for a, b, rr in zip(*fit.mesh(v, data[1])):  # each body of the mesh, up to 4 capsules each
                geo.append({"capsule": {"p0": a.tolist(), "p1": b.tolist(), "radius": float(rr)}})
        else:
            raise InputError(f"{where}: attached object '{oid}': a plane cannot be attached to a link")
    if not geo:
        raise InputError(f"{w}.object: attached object '{oid}' has no shapes")
    touch = ao.get("touch_links") or []
    if not isinstance(touch, list) or not all(isinstance(x, str) for x in touch):
        raise InputError(f"{w}.touch_links: must be a list of link names, got {V.short(touch)}")
    return {"id": oid, "link": link, "geometry": geo, "touch_links": list(touch)}  # a copy: _acm may add links


def convert(scene: Any, request: Any, urdf: str | Path, srdf: str | Path | None = None, *,
            group: str | None = None, name: str | None = None, relative_to: str | Path | None = None) -> dict:
    """A MoveIt planning scene and motion plan request as an ``armplan-world/2`` world (a dict).

    Parameters
    ----------
    scene, request : YAML file paths, YAML text, or parsed mappings
    urdf, srdf : the robot's files (the SRDF gives the planning group and disabled collision pairs)
    group : planning group (default: the request's ``group_name``)
    name : world name (default: the scene's name, else the scene file's stem)
    relative_to : write the URDF/SRDF paths relative to this directory (where the world file will be);
        default absolute

    Raises
    ------
    InputError
        naming the offending field (``scene.world.collision_objects[3].primitives[0].type: ...``).
    """
    sc = _load(scene, "scene")
    rq = _load(request, "request")
    group = group or _get(rq, "group_name", "request", None) or None
    if group is not None and not isinstance(group, str):
        raise InputError(f"request.group_name: must be a string, got {V.short(group)}")
    # start state: the request's, else the scene's robot state
    js = _get(_map(_get(rq, "start_state", "request", {}) or {}, "request.start_state"), "joint_state",
              "request.start_state", None)
    where_js = "request.start_state.joint_state"
    if not js or not _get(js, "name", where_js, None):
        js = _get(_map(_get(sc, "robot_state", "scene", {}) or {}, "scene.robot_state"), "joint_state",
                  "scene.robot_state", {})
        where_js = "scene.robot_state.joint_state"
    names = _get(_map(js, where_js), "name", where_js)
    pos = _get(js, "position", where_js)
    if not isinstance(names, list) or not isinstance(pos, list) or len(names) != len(pos):
        raise InputError(f"{where_js}: 'name' and 'position' must be lists of the same length")
    start = {str(n): V.number(InputError, p, f"{where_js}.position[{i}]") for i, (n, p) in enumerate(zip(names, pos))}

    goals = _get(rq, "goal_constraints", "request")
    if not isinstance(goals, list) or not goals:
        raise InputError("request.goal_constraints: must be a non-empty list")
    jc = _get(_map(goals[0], "request.goal_constraints[0]"), "joint_constraints", "request.goal_constraints[0]", None)
    if not jc:
        raise InputError("request.goal_constraints[0].joint_constraints: only joint-space goals are supported "
                         "(position/orientation constraints are not)")
    goal = {}
    for i, c in enumerate(_list(jc, "request.goal_constraints[0].joint_constraints")):
        w = f"request.goal_constraints[0].joint_constraints[{i}]"
        goal[str(_get(_map(c, w), "joint_name", w))] = V.number(InputError, _get(c, "position", w), f"{w}.position")

    # the model: chain joints of the group; joints off it (fingers) frozen at their start values
    probe = robot_model(urdf, srdf, group)
    chain = list(probe.joint_names)
    for j in chain:
        if j not in start:
            raise InputError(f"{where_js}.name: has no joint '{j}' of group '{group}'")
        if j not in goal:
            raise InputError(f"request.goal_constraints[0].joint_constraints: has no joint '{j}' of group '{group}'")
    extra = sorted(set(goal) - set(chain))
    if extra:
        raise InputError(f"request.goal_constraints[0].joint_constraints: joint '{extra[0]}' is not in group "
                         f"'{group}' ({', '.join(chain)})")
    frozen = _frozen_known({k: v for k, v in start.items() if k not in chain}, urdf)
    model = robot_model(urdf, srdf, group, frozen)
    clamped = _onto_limits(model, chain, start, goal, _movable_joints(urdf))

    # the robot's root in the scene frame (the virtual joint); obstacles go into the base frame
    t_root = np.eye(4)
    mdj = _get(_map(_get(sc, "robot_state", "scene", {}) or {}, "scene.robot_state"), "multi_dof_joint_state",
               "scene.robot_state", None)
    if mdj and _get(_map(mdj, "scene.robot_state.multi_dof_joint_state"), "transforms",
                    "scene.robot_state.multi_dof_joint_state", None):
        tfs = _list(mdj["transforms"], "scene.robot_state.multi_dof_joint_state.transforms")
        t_root = _transform(_map(tfs[0], "scene.robot_state.multi_dof_joint_state.transforms[0]"),
                            "scene.robot_state.multi_dof_joint_state.transforms[0]")
    to_base = np.linalg.inv(t_root)
    attached = []
    rs = _map(_get(sc, "robot_state", "scene", {}) or {}, "scene.robot_state")
    carrier = model
    for k, ao in enumerate(_list(rs.get("attached_collision_objects") or [], "scene.robot_state.attached_collision_objects")):
        wa = f"scene.robot_state.attached_collision_objects[{k}]"
        attached.append(_attached(ao, wa, model))
        a = attached[-1]
        carrier = attach(carrier, a["link"], geometry_caps(a["geometry"], wa), a["id"], (), wa)
    reach = _reach(carrier)  # with the attached objects: the planes' boxes must cover what they can reach

    obstacles: list[dict] = []
    ids: list[str] = []
    objs = _get(_map(_get(sc, "world", "scene", {}) or {}, "scene.world"), "collision_objects", "scene.world", []) or []
    if not isinstance(objs, list):
        raise InputError("scene.world.collision_objects: must be a list")
    for k, ob in enumerate(objs):
        w = f"scene.world.collision_objects[{k}]"
        if not isinstance(ob, dict):
            raise InputError(f"{w}: must be a mapping, got {V.short(ob)}")
        op = ob.get("operation", 0)
        if op in (1, "REMOVE", "remove"):
            continue
        oid = str(ob.get("id", ""))
        ids.append(oid)
        t_obj = _pose(ob["pose"], f"{w}.pose") if isinstance(ob.get("pose"), dict) else np.eye(4)
        obstacles += [_obstacle_entry(e, to_base @ t_obj, reach) for e in _shapes(ob, w, oid)]

    allowed, ignored = _acm(sc, set(model.link_names), set(ids), {a["id"]: a for a in attached})
    rel = Path(relative_to).resolve() if relative_to is not None else None

    def path(p: str | Path) -> str:
        a = Path(p).resolve()
        if rel is None:
            return str(a)
        r = _relpath(a, rel)  # relative only inside the world's folder: a "../../" path breaks when it moves
        return str(a) if r.startswith("..") else r

    robot: dict[str, Any] = {"urdf": path(urdf)}
    if srdf is not None:
        robot["srdf"] = path(srdf)
    if group:
        robot["group"] = group
    if frozen:
        robot["frozen"] = frozen
    label = name or str(sc.get("name") or "") or (Path(str(scene)).stem if not isinstance(scene, dict) and
                                                  "\n" not in str(scene) else "moveit-scene")
    world: dict[str, Any] = {
        "format": FORMAT, "name": label,
        "description": f"converted from a MoveIt planning scene ({len(obstacles)} primitives) and motion plan request",
        "units": {"length": "m", "angle": "rad"},
        "bounds": {"lower": [-reach] * 3, "upper": [reach] * 3},
        "robot": robot, "frame": "base_link",
        "start": {"joints": [start[j] for j in chain]},
        "goal": {"joints": [goal[j] for j in chain]},
        "obstacles": obstacles,
    }
    if attached:
        world["attached"] = attached
    if allowed:
        world["allowed_collisions"] = [list(p) for p in allowed]
    world["x-moveit"] = {"group": group, "joint_names": chain, "object_ids": ids, "ignored_acm": [list(p) for p in ignored]}
    if clamped:
        world["x-moveit"]["onto_limits"] = clamped
    return world


def _relpath(a: Path, base: Path) -> str:
    import os

    try:
        return os.path.relpath(a, base)
    except ValueError:  # another drive (Windows)
        return ".."


_JOINTS: dict[Any, dict[str, tuple[float, float]]] = {}


def _movable_joints(urdf: str | Path) -> dict[str, tuple[float, float]]:
    """Movable joints of a URDF with their limits (cached per file and modification time)."""
    import xml.etree.ElementTree as ET

    p = Path(urdf)
    key = (str(p.resolve()), p.stat().st_mtime_ns)
    if key not in _JOINTS:
        out = {}
        try:
            root = ET.parse(str(p)).getroot()
        except (ET.ParseError, OSError):
            root = None  # load_urdf reports the file's problem itself
        for j in root.iter("joint") if root is not None else ():
            if j.get("type") in ("revolute", "continuous", "prismatic"):
                lim = j.find("limit")
                lo = float(lim.get("lower", -math.inf)) if lim is not None and j.get("type") != "continuous" else -math.inf
                hi = float(lim.get("upper", math.inf)) if lim is not None and j.get("type") != "continuous" else math.inf
                out[j.get("name", "")] = (lo, hi)
        _JOINTS[key] = out
    return _JOINTS[key]


#: how far (rad or m) a start or goal value may lie outside its URDF limit and be put onto it: URDF limits are
#: often written to 5 decimals (Fetch's +-3.14159 for +-pi), and MotionBenchMaker's goals sit on the true bound
#: (-3.1415926 is 2.7e-6 beyond -3.14159); anything farther is refused by the world loader, naming the joint
LIMIT_SLACK = 1e-5


def _onto_limits(model: Any, chain: list[str], start: dict[str, float], goal: dict[str, float],
                 movable: dict[str, tuple[float, float]]) -> list[dict[str, Any]]:
    """Put start/goal values onto the model's limits where that changes nothing physical (in place): a
    continuous joint's value turned by whole turns into its range (the same pose), a value within
    :data:`LIMIT_SLACK` beyond a limit onto the limit. Returns what was changed, for the world's record."""
    out = []
    names = list(model.joint_names)
    for label, ends in (("start", start), ("goal", goal)):
        for j in chain:
            k = names.index(j)
            v, lo, hi = ends[j], float(model.lower[k]), float(model.upper[k])
            if lo <= v <= hi:
                continue
            if movable.get(j, (0.0, 0.0))[0] == -math.inf and hi - lo >= 2 * math.pi - 1e-12:  # continuous
                w = lo + math.fmod(math.fmod(v - lo, 2 * math.pi) + 2 * math.pi, 2 * math.pi)
            elif lo - LIMIT_SLACK <= v <= hi + LIMIT_SLACK:
                w = min(max(v, lo), hi)
            else:
                continue
            if lo <= w <= hi:
                ends[j] = w
                out.append({"end": label, "joint": j, "given": v, "used": w})
    return out


def _frozen_known(frozen: dict[str, float], urdf: str | Path) -> dict[str, float]:
    """The frozen values of the URDF's movable joints, clipped into their limits (a MoveIt state may hold
    fingers a little beyond the URDF's limits); joints the URDF has as fixed are dropped."""
    mov = _movable_joints(urdf)
    return {n: min(max(v, mov[n][0]), mov[n][1]) for n, v in frozen.items() if n in mov}


def _acm(sc: dict, links: set[str], objects: set[str], attached: dict[str, dict]
         ) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """The allowed collision matrix's true entries ``(kept, ignored)``: link pairs and link-object pairs (a
    world object id) are kept; a link and an attached object become one of its ``touch_links`` (``attached``
    is updated in place); an attached and a world object become the pair of its collision link
    ``attached:<id>`` and the object; object-object entries (obstacles are not checked against each other)
    and names armplan does not know are ignored."""
    acm = _map(sc.get("allowed_collision_matrix") or {}, "scene.allowed_collision_matrix")
    names = acm.get("entry_names") or []
    vals = acm.get("entry_values") or []
    if not isinstance(names, list) or not isinstance(vals, list):
        raise InputError("scene.allowed_collision_matrix: 'entry_names' and 'entry_values' must be lists")
    allowed, ignored = [], []
    for i, row in enumerate(vals):
        if i >= len(names):
            raise InputError(f"scene.allowed_collision_matrix.entry_values[{i}]: more rows than entry_names")
        ev = row.get("enabled") if isinstance(row, dict) else row  # ROS 1 YAML: {enabled: [...]}
        if not isinstance(ev, list) or len(ev) != len(names):
            raise InputError(f"scene.allowed_collision_matrix.entry_values[{i}]: must be {len(names)} true/false values")
        for j in range(i + 1, len(names)):
            if ev[j] is not True:
                continue
            a, b = str(names[i]), str(names[j])
            ka, kb = (("link" if n in links else "object" if n in objects else "attached" if n in attached else "")
                      for n in (a, b))
            kinds = {ka, kb}
            if kinds in ({"link"}, {"link", "object"}):
                allowed.append((a, b))
            elif kinds == {"link", "attached"}:
                att, link = (a, b) if ka == "attached" else (b, a)
                if link not in attached[att]["touch_links"]:
                    attached[att]["touch_links"].append(link)
            elif kinds == {"attached", "object"}:
                att, obj = (a, b) if ka == "attached" else (b, a)
                allowed.append((f"attached:{att}", obj))
            else:
                ignored.append((a, b))
    return allowed, ignored


def convert_files(scene: str | Path, request: str | Path, urdf: str | Path, srdf: str | Path | None = None,
                  out: str | Path | None = None, **kw: Any) -> dict:
    """:func:`convert`, and write the world as JSON to ``out`` (paths in it relative to ``out``'s folder)."""
    if out is not None:
        kw.setdefault("relative_to", Path(out).resolve().parent)
    world = convert(scene, request, urdf, srdf, **kw)
    if out is not None:
        Path(out).write_text(json.dumps(world, indent=1) + "\n", encoding="utf-8")
    return world
