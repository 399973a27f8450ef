"""World files, format ``armplan-world/2``: every obstacle kind with poses, URDF robots, tools, joint-space ends.

:func:`armplan.world.load_world` reads both versions; ``armplan-world/1`` files are read unchanged by
:mod:`armplan.world`, and a file whose ``format`` is ``armplan-world/2`` comes here. Two passes:

1. the structure is checked against the JSON Schema shipped in the package
   (``armplan/schemas/armplan-world-2.schema.json``, :func:`schema`) with ``jsonschema``; its first error
   becomes one line naming the field, e.g. ``world.obstacles[3].pose.orientation: must have 4 numbers
   [x, y, z, w], got [0, 0, 1]``;
2. the values: finite and within :data:`~armplan.world.COORD_LIMIT`, a non-zero quaternion, bounds in
   order, a Cartesian start and goal inside the bounds and outside every obstacle.

Units are stated in the file (``units: {"length": "mm", "angle": "deg"}``) and converted here: SI
inside (metres, radians). Paths (URDF, SRDF, tool files, mesh package directories) are relative to the
world file. What needs the robot model (joint names and kinds for joint-space ends, the tool's
contents, the URDF itself) is checked when the model is built
(:func:`armplan.robot.world_robot`), with the same one-line errors. The format is described in
``docs/world-format.md``.

This module builds plain data (keyword arguments of :class:`armplan.world.World`): it sits beside
:mod:`armplan.world`, which imports it, and imports nothing of it back.
"""
from __future__ import annotations

import dataclasses

import functools
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from . import _validate as V
from .errors import ArmplanError, WorldError, did_you_mean, one_line
from .geometry.mesh import closed_faces, load_mesh, point_in_solid, triangles
from .geometry.obstacles import Obstacles
from .geometry.shapes import point_obstacle_sd, quaternion_matrix

FORMAT_V2 = "armplan-world/2"
SCHEMA_RESOURCE = "schemas/armplan-world-2.schema.json"
LENGTH_SCALE = {"mm": 1e-3, "m": 1.0, "unit": 1.0}
ANGLE_SCALE = {"deg": math.pi / 180.0, "rad": 1.0}
COORD_LIMIT = 1e9  #: as :data:`armplan.world.COORD_LIMIT` (file units)
#: a rotation within this of a signed permutation is stored as an axis-aligned box (faster kernels)
AXIS_ALIGNED_TOL = 1e-12


@dataclass(frozen=True)
class JointTarget:
    """A start or goal given as a joint configuration, in the file's units until :meth:`si` converts it.

    ``values`` (list form, the robot's joint order) or ``named`` (``(name, value)`` pairs) in file units:
    revolute joints in ``units.angle``, prismatic joints in ``units.length``. ``where`` names the field
    for errors (``world.start.joints``).
    """

    values: tuple[float, ...] | None
    named: tuple[tuple[str, float], ...] | None
    angle_scale: float
    length_scale: float
    where: str

    def si(self, joint_names: tuple[str, ...] | list[str], prismatic: np.ndarray) -> np.ndarray:
        """The configuration in SI (rad, m) in the order of ``joint_names``; ``prismatic (n,)`` bool per joint.

        Raises
        ------
        WorldError
            naming the field when the count or a name does not match the robot.
        """
        names = list(joint_names)
        n = len(names)
        if self.named is not None:
            given = dict(self.named)
            for k in given:
                if k not in names:
                    raise WorldError(f"{self.where}.{k}: not a joint of the robot{did_you_mean(k, names)}; its joints: "
                                     f"{', '.join(names)}")
            missing = [k for k in names if k not in given]
            if missing:
                raise WorldError(f"{self.where}: missing joint '{missing[0]}' (the robot's joints: {', '.join(names)})")
            raw = np.array([given[k] for k in names], dtype=float)
        else:
            assert self.values is not None
            if len(self.values) != n:
                raise WorldError(f"{self.where}: has {len(self.values)} values, the robot has {n} joints "
                                 f"({', '.join(names)})")
            raw = np.array(self.values, dtype=float)
        scale = np.where(np.asarray(prismatic, dtype=bool), self.length_scale, self.angle_scale)
        return raw * scale


#: default ``robot.self_collision_samples`` of a URDF robot in a world file
SELF_COLLISION_SAMPLES = 2000


@dataclass(frozen=True)
class RobotSpec:
    """The robot of a v2 world: a bundled model ``name``, or a URDF (absolute paths, resolved against the world
    file) with an optional SRDF, planning group, chain ends, package directories and frozen joints (file
    units, converted when the model is built, which knows the joints' kinds)."""

    name: str | None = None
    urdf: str | None = None
    srdf: str | None = None
    group: str | None = None
    base_link: str | None = None
    tip_link: str | None = None
    label: str | None = None
    package_dirs: tuple[tuple[str, str], ...] = ()
    frozen: tuple[tuple[str, float], ...] = ()
    #: seeded random configurations of the self-collision sampling (:func:`armplan.robot.selfcollision.sample_pairs`):
    #: a checked link pair in contact in every one is left unchecked and reported; 0 = off
    self_collision_samples: int = SELF_COLLISION_SAMPLES
    angle_scale: float = 1.0
    length_scale: float = 1.0

    @property
    def display(self) -> str:
        """A name for people: the bundled name, or the URDF's file name."""
        return self.name if self.name is not None else (self.label or Path(str(self.urdf)).stem)


def _samples(v: Any, field: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 100000:
        raise WorldError(f"{field}: must be an integer from 0 to 100000, got {V.short(v)}")
    return int(v)


# ----------------------------------------------------------------------------------------------
# schema pass


@functools.lru_cache(maxsize=1)
def schema() -> dict:
    """The JSON Schema of ``armplan-world/2`` shipped in the package (draft 2020-12)."""
    return json.loads((resources.files("armplan") / SCHEMA_RESOURCE).read_text(encoding="utf-8"))


@functools.lru_cache(maxsize=1)
def _validator() -> Any:
    try:
        import jsonschema
    except ImportError:  # a core dependency; say so instead of a traceback
        raise WorldError("world: reading armplan-world/2 needs the 'jsonschema' package (pip install jsonschema)") \
            from None
    return jsonschema.Draft202012Validator(schema())


def _where(path: Any) -> str:
    s = "world"
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else f".{p}"
    return s


_TYPES = {"number": "a number", "string": "a string", "array": "a list", "object": "an object",
          "integer": "an integer", "boolean": "true or false"}


def _message(err: Any) -> str:
    """One line for one jsonschema error: the field path, then what is wrong in armplan's words."""
    where = _where(err.absolute_path)
    v, inst, sch = err.validator, err.instance, err.schema
    got = V.short(inst)
    if v == "required":
        missing = [k for k in err.validator_value if not (isinstance(inst, dict) and k in inst)]
        return f"{where}.{missing[0] if missing else '?'}: missing required key"
    if v == "additionalProperties" and isinstance(inst, dict):
        props = list(sch.get("properties", {}))
        extra = [k for k in inst if k not in props and not str(k).startswith("x-")]
        k = extra[0] if extra else "?"
        return (f"{where}: unknown key '{one_line(str(k), 60)}'{did_you_mean(str(k), props)}; valid: "
                f"{', '.join(props)} (or x- keys)")
    if v == "enum":
        return f"{where}: unknown value {got}{did_you_mean(str(inst), map(str, err.validator_value))}; valid: " \
               f"{', '.join(map(str, err.validator_value))}"
    if v == "const":
        return f"{where}: must be {json.dumps(err.validator_value)}, got {got}"
    if v == "type":
        want = err.validator_value
        want = " or ".join(_TYPES.get(t, t) for t in (want if isinstance(want, list) else [want]))
        return f"{where}: must be {want}, got {got}"
    if v in ("minItems", "maxItems") and isinstance(inst, list):
        lo, hi = sch.get("minItems"), sch.get("maxItems")
        if where.endswith("orientation"):
            return f"{where}: must have 4 numbers [x, y, z, w] (a quaternion, ROS order), got {got}"
        n = f"{lo}" if lo == hi else f"{lo} to {hi}" if hi is not None else f"at least {lo}"
        return f"{where}: must have {n} entries, got {len(inst)}: {got}"
    if v in ("exclusiveMinimum", "minimum"):
        op = ">" if v == "exclusiveMinimum" else ">="
        return f"{where}: must be {op} {err.validator_value:g}, got {got}"
    if v == "minLength":
        return f"{where}: must not be empty"
    if v == "minProperties":
        return f"{where}: must not be empty"
    if v == "oneOf":
        branches = [b for b in err.validator_value if isinstance(b, dict)]
        keysets = [b.get("required") for b in branches if b.get("required")]
        if keysets and len(keysets) == len(branches):
            opts = " or ".join("+".join(f"'{k}'" for k in ks) for ks in keysets)
            return f"{where}: give exactly one of {opts}"
        desc = sch.get("description") or "is not a valid value"
        return f"{where}: {desc}, got {got}"
    return f"{where}: {one_line(err.message, 200)}"


def _deepest(err: Any) -> Any:
    """Descend into ``oneOf`` alternatives when exactly one of them fits the value's shape (the others fail
    on its type), so that the message is about that alternative's field."""
    while err.validator == "oneOf" and err.context:
        fits = {}
        for e in err.context:
            fits.setdefault(e.relative_schema_path[0], []).append(e)
        shaped = [es for es in fits.values() if not any(x.validator == "type" and not x.relative_path for x in es)]
        if len(shaped) != 1:
            break
        from jsonschema.exceptions import best_match

        err = best_match(shaped[0])
    return err


def check_schema(data: Any) -> None:
    """Raise a one-line :class:`~armplan.errors.WorldError` for the first schema violation of ``data``."""
    from jsonschema.exceptions import best_match

    err = best_match(_validator().iter_errors(data))
    if err is not None:
        raise WorldError(_message(_deepest(err)))


# ----------------------------------------------------------------------------------------------
# values pass


def _num(v: Any, where: str, positive: bool = False, nonneg: bool = False) -> float:
    return V.number(WorldError, v, where, positive, nonneg, limit=COORD_LIMIT)


def _vec(v: Any, where: str, dim: int, positive: bool = False) -> np.ndarray:
    if len(v) != dim:
        raise WorldError(f"{where}: must have {dim} numbers like start (the world is {dim}-D), got {V.short(v)}")
    return np.array([_num(x, f"{where}[{i}]", positive) for i, x in enumerate(v)], dtype=float)


def _rotation(pose: dict, where: str) -> np.ndarray:
    q = pose.get("orientation")
    if q is None:
        return np.eye(3)
    qa = np.array([V.number(WorldError, x, f"{where}.orientation[{i}]", limit=COORD_LIMIT) for i, x in enumerate(q)])
    n = float(np.linalg.norm(qa))
    if not n > 1e-9:
        raise WorldError(f"{where}.orientation: must be a non-zero quaternion [x, y, z, w], got {V.short(q)}")
    return quaternion_matrix(qa)


def _signed_permutation(r: np.ndarray) -> bool:
    return bool(np.all((np.abs(np.abs(r) - 1.0) < AXIS_ALIGNED_TOL) | (np.abs(r) < AXIS_ALIGNED_TOL)))


def _allowed(entries: list, obs: Obstacles, ids: list[str]) -> tuple[tuple, Obstacles]:
    """``allowed_collisions`` entries -> (link pairs, the obstacles with their allowed links). An entry naming an
    obstacle ``id`` (or the object id ``X`` of the pieces ``X#k`` a converter writes) and a link is a
    link-obstacle entry: that link is never checked against that obstacle (every triangle of a mesh); two
    obstacle ids allow nothing (obstacles are not checked against each other); the rest are link pairs,
    checked against the robot's links where the robot is built (:func:`armplan.robot.worldrobot.world_robot`)."""
    short = [i.split("#", 1)[0] if i else "" for i in ids]
    named = (set(ids) | set(short)) - {""}
    pairs: list[tuple[str, str]] = []
    allow: list[set[str]] = [set() for _ in ids]
    for a, b in ((str(a), str(b)) for a, b in entries):
        if a in named and b in named:
            continue
        if a not in named and b not in named:
            pairs.append((a, b))
            continue
        oid, link = (a, b) if a in named else (b, a)
        for i, (full, sh) in enumerate(zip(ids, short)):
            if oid in (full, sh):
                allow[i].add(link)
    if not any(allow):
        return tuple(pairs), obs
    return tuple(pairs), dataclasses.replace(obs, allowed_links=tuple(tuple(sorted(x)) for x in allow))


def _inline_mesh(o: dict, w: str, scale: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Inline ``vertices`` + ``triangles`` (file units) -> vertices times ``scale``, faces, closed (every edge
    of the faces, after merging vertices with equal coordinates, in exactly two faces: watertight)."""
    v = np.array([_vec(p, f"{w}.vertices[{i}]", 3) for i, p in enumerate(o["vertices"])]) * scale
    # compared before the conversion: an index beyond int64 (2**63, 1e20) raised OverflowError (found by fuzzing)
    bad = next((k for k, t in enumerate(o["triangles"]) if any(x >= len(v) for x in t)), None)
    if bad is not None:
        raise WorldError(f"{w}.triangles[{bad}]: index beyond the {len(v)} vertices, got {V.short(o['triangles'][bad])}")
    faces = np.array(o["triangles"], dtype=np.int64).reshape(-1, 3)
    return v, faces, closed_faces(v, faces)


def _obstacles(items: list, dim: int, arm: bool, base: Path | None = None) -> tuple[Obstacles, list[int], list[str]]:
    """File obstacles (file units) -> Obstacles (file units) + global index -> file index, ids (a mesh gives one
    triangle obstacle per face, each mapped to the mesh's file index; ``base``: where mesh files are found)."""
    groups: dict[str, list] = {k: [] for k in ("sphere", "box", "obox", "cyl", "cap", "tri")}
    solids: list = []  # closed meshes: (vertices, faces, first triangle)
    for i, o in enumerate(items):
        w = f"world.obstacles[{i}]"
        t = o["type"]
        oid = o.get("id", "")
        if not arm and (t in ("cylinder", "capsule", "mesh") or (t != "sphere" and "orientation" in o.get("pose", {}))):
            what = f"{t} obstacles" if t in ("cylinder", "capsule", "mesh") else "oriented boxes"
            raise WorldError(f"{w}.type: {what} are supported in arm worlds only (with 'robot'); a point world "
                             "takes spheres and axis-aligned boxes")
        if "pose" in o:
            if dim != 3:
                raise WorldError(f"{w}.pose: poses need a 3-D world (start has {dim} numbers)")
            c = _vec(o["pose"]["position"], f"{w}.pose.position", 3)
            r = _rotation(o["pose"], f"{w}.pose")
        else:
            c = _vec(o["center"], f"{w}.center", dim) if "center" in o else None
            r = np.eye(3)
        if t == "sphere":
            groups["sphere"].append((i, oid, c, _num(o["radius"], f"{w}.radius", positive=True)))
        elif t == "box":
            half = _vec(o["size"], f"{w}.size", dim, positive=True) / 2.0
            if dim != 3 or _signed_permutation(r):
                # an identity or a right-angle rotation: an axis-aligned box with permuted sizes
                groups["box"].append((i, oid, c, np.abs(r) @ half if dim == 3 else half))
            else:
                groups["obox"].append((i, oid, c, r, half))
        elif t == "mesh":
            # armplan.geometry.mesh: file coordinates times scale, in the world's length unit, placed by the pose
            sc = o.get("scale", 1.0)
            scale = (_num(sc, f"{w}.scale", positive=True) if not isinstance(sc, list)
                     else _vec(sc, f"{w}.scale", 3, positive=True))
            if "file" in o:
                f = Path(o["file"])
                try:
                    v, faces, closed = load_mesh(f if f.is_absolute() else (base or Path.cwd()) / f, scale, where=w)
                except ArmplanError as e:
                    raise WorldError(str(e)) from None
            else:
                v, faces, closed = _inline_mesh(o, w, scale)
            # placed once per vertex: the triangles of a closed mesh share exact corner values (ray parity)
            v = v @ r.T + (0.0 if c is None else c)
            a, b, cc = triangles(v, faces)
            if closed:
                solids.append((v, faces, len(groups["tri"])))
            groups["tri"] += [(i, oid, a[k], b[k], cc[k]) for k in range(len(a))]
        elif t == "cylinder":
            groups["cyl"].append((i, oid, c, r, _num(o["radius"], f"{w}.radius", positive=True),
                                  _num(o["height"], f"{w}.height", positive=True) / 2.0))
        else:
            rad = _num(o["radius"], f"{w}.radius", positive=True)
            if "p0" in o:
                p0, p1 = _vec(o["p0"], f"{w}.p0", 3), _vec(o["p1"], f"{w}.p1", 3)
            else:
                h = _num(o["length"], f"{w}.length", nonneg=True) / 2.0
                p0, p1 = c - h * r[:, 2], c + h * r[:, 2]
            groups["cap"].append((i, oid, p0, p1, rad))
    order: list[int] = []
    ids: list[str] = []
    for g in groups.values():
        order += [e[0] for e in g]
        ids += [e[1] for e in g]

    def col(g: str, k: int, shape: tuple) -> np.ndarray:
        return np.array([e[k] for e in groups[g]], dtype=float).reshape((-1, *shape))

    obs = Obstacles(dim, col("sphere", 2, (dim,)), col("sphere", 3, ()), col("box", 2, (dim,)), col("box", 3, (dim,)),
                    **({} if dim != 3 else dict(
                        obox_centers=col("obox", 2, (3,)), obox_rot=col("obox", 3, (3, 3)), obox_half=col("obox", 4, (3,)),
                        cyl_centers=col("cyl", 2, (3,)), cyl_rot=col("cyl", 3, (3, 3)), cyl_radius=col("cyl", 4, ()),
                        cyl_half=col("cyl", 5, ()), cap_p0=col("cap", 2, (3,)), cap_p1=col("cap", 3, (3,)),
                        cap_radius=col("cap", 4, ()), tri_a=col("tri", 2, (3,)), tri_b=col("tri", 3, (3,)),
                        tri_c=col("tri", 4, (3,)), solids=tuple(solids))))
    return obs, order, ids


def _endpoint(v: Any, where: str, dim: int | None, ascale: float, lscale: float
              ) -> tuple[np.ndarray | None, JointTarget | None]:
    if isinstance(v, list):
        return _vec(v, where, dim if dim is not None else len(v)), None
    if "position" in v:
        p = v["position"]
        return _vec(p, f"{where}.position", dim if dim is not None else len(p)), None
    j = v["joints"]
    w = f"{where}.joints"
    if isinstance(j, list):
        vals = tuple(V.number(WorldError, x, f"{w}[{i}]", limit=COORD_LIMIT) for i, x in enumerate(j))
        return None, JointTarget(vals, None, ascale, lscale, w)
    named = tuple((str(k), V.number(WorldError, x, f"{w}.{k}", limit=COORD_LIMIT)) for k, x in j.items())
    return None, JointTarget(None, named, ascale, lscale, w)


def _resolve(path: str, base: Path, where: str, must_exist: bool = True) -> str:
    try:
        p = Path(path)
        if not p.is_absolute():
            p = base / p
        if must_exist and not p.is_file():
            raise WorldError(f"{where}: file not found: {V.short(str(p))}")
        return str(p.resolve())
    except (OSError, ValueError) as e:  # a NUL byte, a name too long for the file system
        if isinstance(e, WorldError):
            raise
        raise WorldError(f"{where}: not a usable file name ({V.short(str(e))})") from None


def parse(data: dict, source: str, base_dir: str | Path | None = None) -> dict[str, Any]:
    """Validate an ``armplan-world/2`` object; return the keyword arguments of :class:`armplan.world.World`.

    ``base_dir``: the directory relative paths (URDF, SRDF, tool) are resolved against (default: the
    world file's directory when ``source`` is a path, else the current directory). Controller frames come
    back as ``(number, xyz (m), wpr (rad))`` tuples under ``tool_frame`` / ``user_frame``.

    Raises
    ------
    WorldError
        naming the first offending field.
    """
    check_schema(data)
    base = Path(base_dir) if base_dir is not None else (
        Path(source).parent if source and not source.startswith(("bundled:", "<")) else Path.cwd())
    units = data["units"]
    length, angle = units["length"], units["angle"]
    ls, asc = LENGTH_SCALE[length], ANGLE_SCALE[angle]
    arm = "robot" in data
    if arm and length == "unit":
        raise WorldError('world.units.length: an arm world needs physical units ("mm" or "m"), got "unit"')
    start, sj = _endpoint(data["start"], "world.start", None, asc, ls)
    if arm and start is not None and len(start) != 3:
        raise WorldError(f"world.start: arm worlds must be 3-D, got {V.short(data['start'])}")
    dim = len(start) if start is not None else 3
    goal, gj = _endpoint(data["goal"], "world.goal", dim, asc, ls)
    if start is None and goal is not None:
        dim = len(goal)
    if dim not in (2, 3):
        raise WorldError(f"world.start: must have 2 or 3 numbers (only 2-D and 3-D worlds exist), got {dim}")
    if (sj is not None or gj is not None) and not arm:
        raise WorldError(f"world.{'start' if sj is not None else 'goal'}.joints: joint-space ends need a robot "
                         "(world.robot)")
    if arm and dim != 3:
        raise WorldError("world.start: arm worlds must be 3-D")
    lower = _vec(data["bounds"]["lower"], "world.bounds.lower", dim)
    upper = _vec(data["bounds"]["upper"], "world.bounds.upper", dim)
    for i in range(dim):
        if not lower[i] < upper[i]:
            raise WorldError(f"world.bounds: lower[{i}] = {lower[i]:g} must be < upper[{i}] = {upper[i]:g}")
    obs, order, ids = _obstacles(data["obstacles"], dim, arm, base)

    robot_spec = None
    robot_label = None
    frame = "fanuc_world"
    if arm:
        r = data["robot"]
        if isinstance(r, str):
            robot_spec = RobotSpec(name=r)
            robot_label = r
        else:
            w = "world.robot"
            frozen = tuple((str(k), V.number(WorldError, x, f"{w}.frozen.{k}", limit=COORD_LIMIT))
                           for k, x in r.get("frozen", {}).items())
            robot_spec = RobotSpec(
                urdf=_resolve(r["urdf"], base, f"{w}.urdf"),
                srdf=_resolve(r["srdf"], base, f"{w}.srdf") if "srdf" in r else None,
                group=r.get("group"), base_link=r.get("base_link"), tip_link=r.get("tip_link"), label=r.get("name"),
                package_dirs=tuple((str(k), _resolve(x, base, f"{w}.package_dirs.{k}", must_exist=False))
                                   for k, x in r.get("package_dirs", {}).items()),
                frozen=frozen, angle_scale=asc, length_scale=ls,
                self_collision_samples=_samples(r.get("self_collision_samples", SELF_COLLISION_SAMPLES), f"{w}.self_collision_samples"))
            robot_label = robot_spec.display
        frame = data.get("frame", "fanuc_world" if robot_spec.name else "base_link")
    elif "frame" in data:
        raise WorldError("world.frame: only arm worlds (with 'robot') have a frame")
    for key in ("tool", "tool_frame", "user_frame", "allowed_collisions", "attached"):
        if key in data and not arm:
            raise WorldError(f"world.{key}: only arm worlds (with 'robot') have a {key.replace('_', ' ')}")

    tool_spec: Any = None
    if "tool" in data:
        t = data["tool"]
        tool_spec = _resolve(t, base, "world.tool") if isinstance(t, str) else t
    frames = {}
    for key in ("tool_frame", "user_frame"):
        if key in data:
            f = data[key]
            lim = (0, 10) if key == "tool_frame" else (0, 9)
            if not lim[0] <= f["number"] <= lim[1]:
                raise WorldError(f"world.{key}.number: must be an integer {lim[0]}..{lim[1]}, got {V.short(f['number'])}")
            xyz = _vec(f.get("xyz", [0, 0, 0]), f"world.{key}.xyz", 3) * ls
            wpr = np.array([V.number(WorldError, x, f"world.{key}.wpr[{i}]") for i, x in
                            enumerate(f.get("wpr", [0, 0, 0]))]) * asc
            frames[key] = (int(f["number"]), xyz, wpr)
    acm, obs = _allowed(data.get("allowed_collisions", []), obs, ids)
    attached = tuple((str(a.get("id", f"object{k}")), str(a["link"]), a["geometry"], tuple(a.get("touch_links", [])),
                      f"world.attached[{k}]") for k, a in enumerate(data.get("attached", [])))

    ref, ref_src = None, None
    if "reference_path" in data:
        rp = data["reference_path"]
        ref = np.array([_vec(p, f"world.reference_path.points[{i}]", dim) for i, p in enumerate(rp["points"])])
        ref_src = rp.get("source", "")

    out = dict(name=data["name"], description=data.get("description", ""), dim=dim, units=length, scale=ls,
               lower=lower * ls, upper=upper * ls, start=None if start is None else start * ls,
               goal=None if goal is None else goal * ls, obstacles=obs.scaled(ls), robot=robot_label, frame=frame,
               reference_path=None if ref is None else ref * ls, reference_source=ref_src,
               extras={k: v for k, v in data.items() if str(k).startswith("x-")}, source=source,
               format=FORMAT_V2, angle_unit=angle, robot_spec=robot_spec, tool_spec=tool_spec,
               allowed_collisions=acm, start_joints=sj, goal_joints=gj, obstacle_ids=tuple(ids),
               obstacle_order=tuple(order), attached=attached, **frames)
    return out


def check_point(p: np.ndarray, label: str, lower: np.ndarray, upper: np.ndarray, obs: Obstacles,
                order: tuple[int, ...], ids: tuple[str, ...], scale: float) -> None:
    """A Cartesian start or goal (SI) of an arm world must lie in the bounds and outside every obstacle (exact
    point distances, every kind). Point worlds use :func:`armplan.geometry.point_issue` instead (the
    planners' own predicate and tolerance)."""
    fp = "(" + ", ".join(f"{x:g}" for x in p / scale) + ")"
    if np.any(p < lower) or np.any(p > upper):
        raise WorldError(f"world.{label}: {fp} lies outside the bounds")
    if obs.dim != 3 or not len(obs):
        return
    arr = obs.shape_arrays()
    for i in range(len(obs)):
        d = point_obstacle_sd(float(p[0]), float(p[1]), float(p[2]), arr, i)
        if d < 0:
            kind, _ = obs.kind_of(i)
            name = f" '{ids[i]}'" if ids[i] else ""
            raise WorldError(f"world.{label}: {fp} lies inside obstacle {order[i]} ({kind.replace('_', ' ')}{name}), "
                             f"depth {-d / scale:.3g}")
    t0 = len(obs) - obs.n_triangles
    for m, (_, _, first) in enumerate(obs.solids):  # inside a closed mesh (a solid; undecided counts as inside)
        if point_in_solid(float(p[0]), float(p[1]), float(p[2]), arr.solid_f, arr.solid_i, m) != 0:
            i = t0 + first
            name = f" '{ids[i]}'" if ids[i] else ""
            raise WorldError(f"world.{label}: {fp} lies inside obstacle {order[i]} (closed mesh{name})")
