"""World files (``armplan-world/1`` here, ``armplan-world/2`` in :mod:`armplan.world_v2`): loading, validation,
bundled worlds.

File units are given by the file's ``units`` key (``unit``, ``mm`` or ``m``).
Inside armplan every length is SI: ``mm`` files are converted to metres on
load, ``m`` files are kept, and dimensionless ``unit`` worlds (the paper's
50 x 50 grids) keep their numbers (scale 1). :attr:`World.scale` converts back
(``file value = SI value / scale``) for printing and exports.

The format is described in ``docs/world-format.md``.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from . import _validate as V
from . import world_v2
from .errors import WorldError, did_you_mean, one_line
from .geometry.obstacles import Obstacles
from .geometry.validate import point_issue

FORMAT = "armplan-world/1"
UNIT_SCALE = {"unit": 1.0, "mm": 1e-3, "m": 1.0}
KNOWN_ROBOTS = ("fanuc_r2000ic_165f", "fanuc_r2000ic_165f_paper")
KNOWN_FRAMES = ("fanuc_world", "base_link")
_REQUIRED = ("format", "name", "bounds", "start", "goal", "obstacles")
_OPTIONAL = ("description", "units", "robot", "frame", "reference_path", "tool", "user_frame")
#: FANUC frame-number ranges: UTOOL 1..10 (0 = the bare faceplate), UFRAME 0..9 (0 = WORLD)
_FRAME_NUMBERS = {"tool": (0, 10), "user_frame": (0, 9)}
_OBSTACLE_KEYS = {"sphere": ("type", "center", "radius"), "box": ("type", "center", "size")}
_SPHERE_KEYS = set(_OBSTACLE_KEYS["sphere"])
_BOX_KEYS = set(_OBSTACLE_KEYS["box"])
COORD_LIMIT = 1e9
"""Largest magnitude of any length in a world file, in file units. It keeps every squared distance,
bounds diagonal and penalty far inside the float range, and the collision tolerance (1e-12 x scale)
below a micro-unit; no real cell or grid comes near it (1e9 mm is 1000 km)."""


@dataclass(frozen=True)
class ControllerFrame:
    """A controller frame an arm program refers to: a tool frame (TCP) or a user frame. SI.

    Attributes
    ----------
    number : int, the controller's frame number (FANUC ``UTOOL_NUM`` 0..10 / ``UFRAME_NUM`` 0..9)
    xyz : (3,) m, origin: the TCP in the flange frame (tool) or the frame in the world frame (user frame)
    wpr : (3,) rad, FANUC W, P, R (rotations about the fixed x, y, z axes, applied in that order)
    """

    number: int
    xyz: np.ndarray = field(default_factory=lambda: np.zeros(3))
    wpr: np.ndarray = field(default_factory=lambda: np.zeros(3))


#: when a world names no tool: UTOOL 1 with its TCP on the flange centre (FANUC's faceplate frame)
DEFAULT_TOOL = ControllerFrame(1)
#: when a world names no user frame: UFRAME 0, the controller's WORLD frame
DEFAULT_USER_FRAME = ControllerFrame(0)


@dataclass(frozen=True)
class World:
    """A validated planning world, all lengths SI (or the dimensionless unit).

    Attributes
    ----------
    name, description : str
    dim : int, 2 or 3
    units : str, the file's unit (``unit``, ``mm``, ``m``)
    scale : float, SI length of one file unit (1e-3 for mm)
    lower, upper : (dim,) arrays, the planning region
    start, goal : (dim,) arrays
    obstacles : :class:`~armplan.geometry.obstacles.Obstacles`
    robot : str or None, the robot model name for arm worlds
    frame : str, ``fanuc_world`` or ``base_link`` (arm worlds)
    reference_path : (n, dim) array or None, a published path for comparison
    reference_source : str or None
    tool, user_frame : :class:`ControllerFrame` or None, arm worlds: the tool (TCP) and user frame
        an exported program names (``None``: not given; exports use :data:`DEFAULT_TOOL` and
        :data:`DEFAULT_USER_FRAME`). Planning uses the flange, not the TCP.
    extras : dict of the file's ``x-`` keys
    source : str, where the world came from (path or ``bundled:NAME``)
    format : str, the file's format version
    angle_unit : str, the file's angle unit (``deg`` for version 1)
    robot_spec : :class:`~armplan.world_v2.RobotSpec` or None (version 2: bundled name or URDF + SRDF;
        the model is built by :func:`armplan.robot.world_robot`)
    tool_spec : path (str) of an ``armplan-tool/1`` file, an inline tool object, or None (version 2)
    allowed_collisions : tuple of (link, link) pairs never checked against each other (version 2)
    start_joints, goal_joints : :class:`~armplan.world_v2.JointTarget` or None: ends given as joint
        configurations (version 2); then ``start`` / ``goal`` are None
    obstacle_ids : per obstacle (global index order) its ``id`` from the file, or ""
    obstacle_order : per obstacle (global index order) its index in the file's list
    attached : geometry fixed to robot links (version 2 ``attached``): ``(id, link, geometry, touch_links, where)``
        tuples, geometry as tool geometry entries (SI, link frame)
    """

    name: str
    description: str
    dim: int
    units: str
    scale: float
    lower: np.ndarray = field(repr=False)
    upper: np.ndarray = field(repr=False)
    start: np.ndarray = field(repr=False)
    goal: np.ndarray = field(repr=False)
    obstacles: Obstacles = field(repr=False)
    robot: str | None = None
    frame: str = "fanuc_world"
    reference_path: np.ndarray | None = field(default=None, repr=False)
    reference_source: str | None = None
    tool: ControllerFrame | None = None
    user_frame: ControllerFrame | None = None
    extras: dict = field(default_factory=dict, repr=False)
    source: str = ""
    format: str = FORMAT
    angle_unit: str = "deg"
    robot_spec: Any = None
    tool_spec: Any = field(default=None, repr=False)
    allowed_collisions: tuple = ()
    start_joints: Any = None
    goal_joints: Any = None
    obstacle_ids: tuple = field(default=(), repr=False)
    obstacle_order: tuple = field(default=(), repr=False)
    attached: tuple = field(default=(), repr=False)

    @property
    def is_arm(self) -> bool:
        return self.robot is not None

    def to_file_units(self, x: np.ndarray) -> np.ndarray:
        """Convert SI lengths to the file's units (mm for mm worlds)."""
        return np.asarray(x, dtype=float) / self.scale

    def summary(self) -> str:
        """One line for people."""
        kind = f"arm world for {self.robot} ({self.frame})" if self.is_arm else f"{self.dim}-D point world"
        o = self.obstacles
        shapes = "".join(f", {n} {k}" for n, k in ((o.n_oboxes, "oriented boxes"), (o.n_cylinders, "cylinders"),
                                                     (o.n_capsules, "capsules"), (o.n_triangles, "mesh triangles"))
                         if n)
        ends = [("joints " + _fmt(np.array(j.values if j.values is not None else [v for _, v in j.named])))
                if p is None else _fmt(self.to_file_units(p))
                for p, j in ((self.start, self.start_joints), (self.goal, self.goal_joints))]
        return (f"{self.name}: {kind}, {o.n_spheres} spheres, {o.n_boxes} boxes{shapes}, "
                f"units {self.units}, start {ends[0]}, goal {ends[1]}")


def _fmt(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


# ----------------------------------------------------------------------------------------------
# validation helpers: each raises WorldError("<path>: <problem>, got <value>")


def _fail(where: str, problem: str, got: Any = None, show_got: bool = True) -> WorldError:
    return V.fail(WorldError, where, problem, got, show_got)


def _number(v: Any, where: str, positive: bool = False) -> float:
    return V.number(WorldError, v, where, positive, limit=COORD_LIMIT)


def _vector(v: Any, where: str, dim: int | None, positive: bool = False) -> np.ndarray:
    if not isinstance(v, list):
        raise _fail(where, "must be a list of numbers", v)
    if dim is None and len(v) not in (2, 3):
        raise _fail(where, "must have 2 or 3 numbers (only 2-D and 3-D worlds exist)", v)
    if dim is not None and len(v) != dim:
        raise _fail(where, f"must have {dim} numbers like start (the world is {dim}-D)", v)
    return np.array([_number(x, f"{where}[{i}]", positive) for i, x in enumerate(v)], dtype=float)


def _string(v: Any, where: str, single_line: bool = False) -> str:
    return V.string(WorldError, v, where, single_line)


def _keys(obj: dict, where: str, required: tuple, optional: tuple = ()) -> None:
    V.keys(WorldError, obj, where, required, optional)


def _choice(v: Any, where: str, valid: tuple) -> str:
    v = _string(v, where)
    if v not in valid:
        raise WorldError(f"{where}: unknown value '{one_line(v, 60)}'{did_you_mean(v, valid)}; valid: {', '.join(valid)}")
    return v


def world_from_dict(data: Any, source: str = "<dict>", base_dir: str | Path | None = None) -> World:
    """Validate a parsed ``armplan-world/1`` or ``armplan-world/2`` object and build a :class:`World`.

    ``base_dir``: where relative paths of a version-2 file (URDF, SRDF, tool) are resolved (default: the
    directory of ``source`` when it is a file path, else the current directory).

    Raises
    ------
    WorldError
        naming the first offending field.
    """
    w = "world"
    if not isinstance(data, dict):
        raise _fail(w, "must be a JSON object", data)
    if data.get("format") == world_v2.FORMAT_V2:
        return _world_v2(data, source, base_dir)
    if "format" in data and data["format"] != FORMAT:
        raise _fail(f"{w}.format", f"unsupported format version (expected '{FORMAT}' or '{world_v2.FORMAT_V2}')",
                    data["format"])
    _keys(data, w, _REQUIRED, _OPTIONAL)
    name = _string(data["name"], f"{w}.name", single_line=True)
    if not name.strip():
        raise _fail(f"{w}.name", "must not be empty", name)
    description = _string(data.get("description", ""), f"{w}.description")
    units = _choice(data.get("units", "unit"), f"{w}.units", tuple(UNIT_SCALE))
    scale = UNIT_SCALE[units]

    start = _vector(data["start"], f"{w}.start", None)
    dim = len(start)
    goal = _vector(data["goal"], f"{w}.goal", dim)

    b = data["bounds"]
    if not isinstance(b, dict):
        raise _fail(f"{w}.bounds", "must be an object with 'lower' and 'upper'", b)
    _keys(b, f"{w}.bounds", ("lower", "upper"))
    lower = _vector(b["lower"], f"{w}.bounds.lower", dim)
    upper = _vector(b["upper"], f"{w}.bounds.upper", dim)
    for i in range(dim):
        if not lower[i] < upper[i]:
            raise WorldError(f"{w}.bounds: lower[{i}] = {lower[i]:g} must be < upper[{i}] = {upper[i]:g}")

    obs = data["obstacles"]
    if not isinstance(obs, list):
        raise _fail(f"{w}.obstacles", "must be a list", obs)
    fast = _obstacles_fast(obs, dim)
    if fast is not None:
        sc, sr, bc, bh, file_index, box_index = fast
    else:
        sc, sr, bc, bh, file_index, box_index = _obstacles_checked(obs, dim, w)

    robot = None
    frame = "fanuc_world"
    if "robot" in data:
        robot = _choice(data["robot"], f"{w}.robot", KNOWN_ROBOTS)
        if dim != 3:
            raise _fail(f"{w}.start", "arm worlds must be 3-D", data["start"])
    if "frame" in data:
        if robot is None:
            raise WorldError(f"{w}.frame: only arm worlds (with 'robot') have a frame")
        frame = _choice(data["frame"], f"{w}.frame", KNOWN_FRAMES)
    if robot is not None and units == "unit":
        raise WorldError(f"{w}.units: an arm world needs physical units ('mm' or 'm'), got \"unit\"")

    ref, ref_src = None, None
    if "reference_path" in data:
        rp = data["reference_path"]
        if not isinstance(rp, dict):
            raise _fail(f"{w}.reference_path", "must be an object with 'points'", rp)
        _keys(rp, f"{w}.reference_path", ("points",), ("source",))
        pts = rp["points"]
        if not isinstance(pts, list) or len(pts) < 2:
            raise _fail(f"{w}.reference_path.points", "must be a list of at least 2 points", pts)
        ref = np.array([_vector(p, f"{w}.reference_path.points[{i}]", dim) for i, p in enumerate(pts)])
        ref_src = _string(rp.get("source", ""), f"{w}.reference_path.source")

    frames: dict[str, ControllerFrame] = {}
    for key in ("tool", "user_frame"):
        if key in data:
            if robot is None:
                raise WorldError(f"{w}.{key}: only arm worlds (with 'robot') have a {key.replace('_', ' ')}")
            frames[key] = _controller_frame(data[key], f"{w}.{key}", key, scale)

    obstacles = Obstacles(dim, np.array(sc).reshape(-1, dim), np.array(sr), np.array(bc).reshape(-1, dim),
                          np.array(bh).reshape(-1, dim))
    file_index += box_index

    extras = {k: v for k, v in data.items() if str(k).startswith("x-")}
    s = scale
    world = World(name=name, description=description, dim=dim, units=units, scale=scale,
                  lower=_ro(lower * s), upper=_ro(upper * s), start=_ro(start * s), goal=_ro(goal * s),
                  obstacles=obstacles.scaled(s), robot=robot, frame=frame,
                  reference_path=None if ref is None else _ro(ref * s), reference_source=ref_src,
                  extras=extras, source=source, **frames)
    for label in ("start", "goal"):
        _check_point(world, label, file_index)
    return world


def _world_v2(data: dict, source: str, base_dir: str | Path | None) -> World:
    kw = world_v2.parse(data, source, base_dir)
    for key, name in (("tool_frame", "tool"), ("user_frame", "user_frame")):
        if key in kw:
            n, xyz, wpr = kw.pop(key)
            kw[name] = ControllerFrame(n, _ro(xyz), _ro(wpr))
    for k in ("lower", "upper", "start", "goal", "reference_path"):
        if kw[k] is not None:
            kw[k] = _ro(kw[k])
    world = World(**kw)
    for label in ("start", "goal"):
        p = getattr(world, label)
        if p is None:
            continue
        if world.is_arm:
            world_v2.check_point(p, label, world.lower, world.upper, world.obstacles, world.obstacle_order,
                                 world.obstacle_ids, world.scale)
        else:
            _check_point(world, label, list(world.obstacle_order))
    return world


def _obstacles_checked(obs: list, dim: int, w: str) -> tuple:
    """The obstacle list validated one obstacle at a time; raises on the first bad field, naming it."""
    sc: list = []
    sr: list = []
    bc: list = []
    bh: list = []
    file_index: list[int] = []  # obstacle column (spheres, then boxes) -> index in the file
    box_index: list[int] = []
    for i, o in enumerate(obs):
        where = f"{w}.obstacles[{i}]"
        if not isinstance(o, dict):
            raise _fail(where, "must be an object", o)
        if "type" not in o:
            raise WorldError(f"{where}.type: missing required key")
        t = _choice(o["type"], f"{where}.type", tuple(_OBSTACLE_KEYS))
        _keys(o, where, _OBSTACLE_KEYS[t])
        c = _vector(o["center"], f"{where}.center", dim)
        if t == "sphere":
            sc.append(c)
            sr.append(_number(o["radius"], f"{where}.radius", positive=True))
            file_index.append(i)
        else:
            box_index.append(i)
            bc.append(c)
            bh.append(_vector(o["size"], f"{where}.size", dim, positive=True) / 2.0)
    return sc, sr, bc, bh, file_index, box_index


def _obstacles_fast(obs: list, dim: int) -> tuple | None:
    """The obstacle list of a well-formed file, validated in bulk, or ``None`` when anything is off.

    Same acceptance rule and the same numbers as :func:`_obstacles_checked` (every value a finite
    ``int``/``float``, never ``bool``, within :data:`COORD_LIMIT`, radii and sizes ``> 0``, exactly the
    keys of its type), but a few C-level passes over all obstacles instead of about ten Python calls per
    number (10,000 boxes: see docs/benchmarks.md, "World files"). It only ever accepts: on ``None`` the
    caller runs the per-obstacle check, which finds and names the first bad field, so every error
    message is the per-obstacle one.
    """
    try:
        types = [o["type"] for o in obs]  # TypeError / KeyError: not an object, or no type
    except (TypeError, KeyError):
        return None
    if not all(type(o) is dict for o in obs):  # a dict subclass (duplicate keys) goes the slow way
        return None
    sph = [i for i, t in enumerate(types) if t == "sphere"]
    box = [i for i, t in enumerate(types) if t == "box"]
    if len(sph) + len(box) != len(obs):
        return None
    if any(obs[i].keys() != _SPHERE_KEYS for i in sph) or any(obs[i].keys() != _BOX_KEYS for i in box):
        return None
    centers = [obs[i]["center"] for i in sph] + [obs[i]["center"] for i in box]
    sizes = [obs[i]["size"] for i in box]
    radii = [obs[i]["radius"] for i in sph]
    lists = centers + sizes
    if not all(type(v) is list and len(v) == dim for v in lists):
        return None
    flat = list(itertools.chain.from_iterable(lists))
    if not set(map(type, flat)) | set(map(type, radii)) <= {int, float}:
        return None
    try:
        c = np.array(flat, dtype=float).reshape(-1, dim) if flat else np.zeros((0, dim))
        r = np.array(radii, dtype=float)
    except OverflowError:  # an int beyond the float range
        return None
    if not (np.all(np.abs(c) <= COORD_LIMIT) and np.all(np.abs(r) <= COORD_LIMIT)):  # NaN fails too
        return None
    ns, nc = len(sph), len(centers)
    if not (np.all(r > 0) and np.all(c[nc:] > 0)):
        return None
    return c[:ns], r, c[ns:nc], c[nc:] / 2.0, sph, box


def _controller_frame(v: Any, where: str, key: str, scale: float) -> ControllerFrame:
    if not isinstance(v, dict):
        raise _fail(where, "must be an object with 'number' and optional 'xyz', 'wpr_deg'", v)
    _keys(v, where, ("number",), ("xyz", "wpr_deg"))
    lo, hi = _FRAME_NUMBERS[key]
    n = v["number"]
    if not isinstance(n, int) or isinstance(n, bool) or not lo <= n <= hi:
        raise _fail(f"{where}.number", f"must be an integer {lo}..{hi}", n)
    xyz = _vector(v.get("xyz", [0, 0, 0]), f"{where}.xyz", 3) * scale
    wpr = np.radians(_vector(v.get("wpr_deg", [0, 0, 0]), f"{where}.wpr_deg", 3))
    return ControllerFrame(n, _ro(xyz), _ro(wpr))


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _check_point(world: World, label: str, file_index: list[int]) -> None:
    """The start or goal must be free by the planners' own predicates, on the SI values they see.

    (The file values would round differently when scaled, so the check runs after scaling.)
    """
    p = getattr(world, label)
    issue = point_issue(p, world.lower, world.upper, world.obstacles)
    if issue is None:
        return
    where, fp = f"world.{label}", _fmt(world.to_file_units(p))
    if issue.kind == "bounds":
        raise WorldError(f"{where}: {fp} lies outside the bounds {_fmt(world.to_file_units(world.lower))}.."
                         f"{_fmt(world.to_file_units(world.upper))}")
    obs, col, s = world.obstacles, issue.obstacle, world.scale
    if col < obs.n_spheres:
        what = (f"obstacle {file_index[col]} (sphere at {_fmt(obs.sphere_centers[col] / s)}, "
                f"radius {obs.sphere_radii[col] / s:g})")
    else:
        j = col - obs.n_spheres
        what = (f"obstacle {file_index[col]} (box at {_fmt(obs.box_centers[j] / s)}, "
                f"size {_fmt(2 * obs.box_half[j] / s)})")
    if issue.kind == "inside":
        raise WorldError(f"{where}: {fp} lies inside {what}, depth {-issue.distance / s:.3g}")
    raise WorldError(f"{where}: {fp} is {issue.distance / s:.3g} from the surface of {what}, closer than the "
                     f"collision tolerance {issue.tolerance / s:.3g} (1e-12 x the coordinates' magnitude) the "
                     "planners use: move it away from the obstacle")


# ----------------------------------------------------------------------------------------------
# loading


def bundled_worlds() -> list[str]:
    """Names of the worlds shipped inside the package."""
    d = resources.files("armplan") / "worlds"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".json"))


def load_world(path_or_name: str | Path) -> World:
    """Load and validate a world file, or a bundled world by name (see :func:`bundled_worlds`).

    Raises
    ------
    WorldError
        for an unreadable file, invalid JSON or any invalid field; the message names the field.
    """
    s = str(path_or_name)
    p = Path(s)
    try:
        exists = p.exists()
    except (OSError, ValueError) as e:  # a name too long for the file system, a NUL byte
        raise WorldError(f"world {V.short(s)}: not a usable file name ({e})") from None
    if not exists and "/" not in s and not s.endswith((".json", ".yaml", ".yml")):
        names = bundled_worlds()
        if s not in names:
            raise WorldError(f"world '{s}': no such file and no bundled world of that name"
                             f"{did_you_mean(s, names)}; bundled: {', '.join(names)}")
        text = (resources.files("armplan") / "worlds" / f"{s}.json").read_text()
        return _parse(text, f"bundled:{s}", yaml=False)
    text = V.read_text(WorldError, p, f"world '{s}'")
    return _parse(text, s, yaml=p.suffix in (".yaml", ".yml"))


def _parse(text: str, source: str, yaml: bool) -> World:
    # YAML is optional (PyYAML) and limited to JSON's data model: no aliases, no duplicate keys
    label = f"world '{source}'"
    data = V.loads_yaml(WorldError, text, label, "world") if yaml else V.loads_json(WorldError, text, label, "world")
    return world_from_dict(data, source)
