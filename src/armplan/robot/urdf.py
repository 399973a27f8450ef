"""Robots from URDF (+ SRDF): a serial chain into a :class:`~armplan.robot.model.RobotModel`.

Input is SI already (URDF: metres, radians, kg). Joint values of the loaded model are the URDF
joint values (``joint_map`` = identity).

What is read (a careful ElementTree parser; xacro must be expanded beforehand):

* **Chain**: from ``base_link`` (default: the URDF root) to ``tip_link``. With an SRDF, ``group``
  (default: the first group with a ``<chain>``) gives both; otherwise the tip is the leaf reached
  through the most movable joints (first in the file on a tie). Revolute, continuous and prismatic
  joints become chain joints; fixed joints on the way are folded into the next joint's origin.
  Continuous joints get the limits ``+-pi`` (joint-space planning does not wrap angles). Mimic
  joints and floating/planar joints in the chain are rejected.
* **Everything else rigid**: every link is attached to the chain body it hangs from (the base,
  or the last chain joint above it); a movable joint off the chain (a gripper finger) is frozen at
  ``frozen`` (default 0 clipped into its limits) and listed in ``model.sources["frozen"]``. Links
  rigidly attached to the base become planning frames (``model.frames``), beside ``base_link``.
* **Limits**: ``lower``, ``upper``, ``velocity`` (default 1 rad/s or m/s when missing or 0, noted
  in ``sources``), ``effort`` (0 or missing: unknown, ``inf``); accelerations are not in URDF: ``2 x velocity`` (estimated, as the
  JSON loader does).
* **Inertials**: each link's ``<inertial>`` (origin xyz/rpy, mass, inertia) is moved into its
  body's frame and the bodies' links are combined (parallel-axis theorem).
* **Collision geometry**: each ``<collision>`` (sphere, box, cylinder, capsule, mesh) is covered by
  capsules (:mod:`armplan.robot.fit`: conservative, coverage tested; a mesh by up to 4 capsules per
  connected component) in its body's frame. A mesh is
  loaded with ``trimesh`` when its file is found (``package://`` resolved through ``package_dirs``
  and next to the URDF); a missing mesh is skipped and listed in ``model.sources["skipped"]``, an
  error only when no link has any usable geometry.
* **SRDF**: the planning group, ``disable_collisions`` pairs, ``group_state`` named poses.

Self-collision: the loaded model checks link pairs (``self_collision=True``) except adjacent links
(a link and its parent link; links without geometry are skipped upwards), pairs in one rigid body
(constant distance), SRDF ``disable_collisions`` pairs and ``allowed`` pairs given here; see
:mod:`armplan.robot.selfcollision` to find always/never-colliding pairs by sampling.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..errors import RobotModelError
from . import fit
from .dynamics import combine_inertials
from .model import PRISMATIC, REVOLUTE, Capsules, Chain, RobotModel, transform

_MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    effort: float
    mimic: bool


@dataclass
class _Link:
    name: str
    inertial: tuple[float, np.ndarray, np.ndarray] | None
    collisions: list[tuple[np.ndarray, ET.Element]] = field(default_factory=list)


#: largest magnitude (m) of a URDF length (origins, collision sizes): a robot's links are metres long, and a
#: 1e308 m cylinder overflowed the capsule fit (found by fuzzing a world's URDF)
LENGTH_LIMIT = 1.0e3
#: largest magnitude of a URDF mass (kg) and inertia entry (kg m^2): the heaviest industrial arms weigh a few
#: tonnes in all; 1e300 overflowed the inertia's rotation into the body frame (found by fuzzing)
MASS_LIMIT = 1.0e5
INERTIA_LIMIT = 1.0e6
#: largest magnitude of a joint limit: revolute in rad (160 turns), prismatic in m (as :data:`LENGTH_LIMIT`); a
#: range of 1e308 overflowed the seeded sampling of random configurations (found by fuzzing)
JOINT_LIMIT = 1.0e3
#: joint speeds (rad/s or m/s) a URDF may give: real arms and tracks move at 0.1-10. A motion is sampled every
#: 10 ms, so its cost grows with its duration: one UR5 joint at 0.01 rad/s made a 130 s motion and a 5 s CPU plan,
#: at 1e-300 a 1e300 s one (found by fuzzing). 0 or missing still means "not published" (1 is used, noted)
VELOCITY_RANGE = (5.0e-2, 1.0e2)


def _floats(s: str | None, n: int, where: str, default: Iterable[float] | None = None,
            limit: float = math.inf) -> np.ndarray:
    if s is None:
        if default is None:
            raise RobotModelError(f"{where}: missing")
        return np.array(list(default), dtype=float)
    try:
        v = np.array([float(x) for x in s.split()], dtype=float)
    except ValueError:
        raise RobotModelError(f"{where}: must be {n} numbers, got {s!r}") from None
    if len(v) != n or not np.all(np.isfinite(v)):
        raise RobotModelError(f"{where}: must be {n} finite numbers, got {s!r}")
    if np.any(np.abs(v) > limit):
        raise RobotModelError(f"{where}: must be at most {limit:g} in magnitude, got {s!r}")
    return v


def _attr_float(e: ET.Element, key: str, where: str, default: float | None = None, limit: float = math.inf) -> float:
    s = e.get(key)
    if s is None:
        if default is None:
            raise RobotModelError(f"{where}.{key}: missing")
        return default
    try:
        v = float(s)
    except ValueError:
        raise RobotModelError(f"{where}.{key}: must be a number, got {s!r}") from None
    if not math.isfinite(v):
        raise RobotModelError(f"{where}.{key}: must be finite, got {s!r}")
    if abs(v) > limit:
        raise RobotModelError(f"{where}.{key}: must be at most {limit:g} in magnitude, got {s!r}")
    return v


def _size(e: ET.Element, key: str, where: str) -> float:
    """A collision shape's length (m): finite, >= 0 (a negative radius is a capsule nothing ever touches),
    at most :data:`LENGTH_LIMIT`."""
    v = _attr_float(e, key, where, limit=LENGTH_LIMIT)
    if v < 0:
        raise RobotModelError(f"{where}.{key}: must be >= 0, got {e.get(key)!r}")
    return v


def _origin(e: ET.Element | None, where: str) -> np.ndarray:
    if e is None:
        return np.eye(4)
    return transform(_floats(e.get("xyz"), 3, f"{where}.origin.xyz", (0, 0, 0), LENGTH_LIMIT),
                     _floats(e.get("rpy"), 3, f"{where}.origin.rpy", (0, 0, 0)))


def _parse_xml(src: str | Path, what: str) -> tuple[ET.Element, Path | None]:
    s = str(src)
    try:
        if s.lstrip().startswith("<"):
            return ET.fromstring(s), None
        p = Path(s)
        return ET.parse(p).getroot(), p.parent
    except FileNotFoundError:
        raise RobotModelError(f"{what} '{s}': file not found") from None
    except ET.ParseError as e:
        raise RobotModelError(f"{what} '{s}': not valid XML ({e})") from None


def _parse_links(root: ET.Element) -> dict[str, _Link]:
    links: dict[str, _Link] = {}
    for k, le in enumerate(root.findall("link")):
        name = le.get("name")
        if not name:
            raise RobotModelError(f"urdf.link[{k}].name: missing")
        w = f"urdf.link[{name}]"
        if name in links:  # a second element of one name silently replaced the first
            raise RobotModelError(f"{w}: two links have this name")
        inertial = None
        ie = le.find("inertial")
        if ie is not None:
            t = _origin(ie.find("origin"), f"{w}.inertial")
            me, ine = ie.find("mass"), ie.find("inertia")
            m = _attr_float(me, "value", f"{w}.inertial.mass", limit=MASS_LIMIT) if me is not None else 0.0
            if m < 0:
                raise RobotModelError(f"{w}.inertial.mass.value: must be >= 0, got {m}")
            g = {kk: (_attr_float(ine, kk, f"{w}.inertial.inertia", 0.0, INERTIA_LIMIT) if ine is not None else 0.0)
                 for kk in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
            it = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                           [g["ixz"], g["iyz"], g["izz"]]])
            rot = t[:3, :3]
            inertial = (m, t[:3, 3].copy(), rot @ it @ rot.T)
        cols = [(_origin(ce.find("origin"), f"{w}.collision[{i}]"), ce.find("geometry"))
                for i, ce in enumerate(le.findall("collision"))]
        links[name] = _Link(name, inertial, [(t, g) for t, g in cols if g is not None])
    return links


def _parse_joints(root: ET.Element, links: dict[str, _Link]) -> dict[str, _Joint]:
    joints: dict[str, _Joint] = {}
    for k, je in enumerate(root.findall("joint")):
        name = je.get("name") or f"joint{k}"
        w = f"urdf.joint[{name}]"
        if name in joints:
            raise RobotModelError(f"{w}: two joints have this name")
        jt = je.get("type", "")
        if jt not in _MOVABLE + ("fixed", "floating", "planar"):
            raise RobotModelError(f"{w}.type: unknown joint type {jt!r}")
        pe, ce = je.find("parent"), je.find("child")
        if pe is None or ce is None or pe.get("link") not in links or ce.get("link") not in links:
            raise RobotModelError(f"{w}: parent and child must name links of the URDF")
        axis = _floats((je.find("axis").get("xyz") if je.find("axis") is not None else None), 3, f"{w}.axis.xyz",
                       (1, 0, 0))
        if jt in _MOVABLE:
            big = float(np.max(np.abs(axis)))  # divided first: the norm of 1e308 entries overflows
            if big < 1e-12:
                raise RobotModelError(f"{w}.axis.xyz: must not be zero")
            axis = axis / big
            axis = axis / float(np.linalg.norm(axis))
        le = je.find("limit")
        lo, hi, vel, eff = -math.pi, math.pi, 0.0, math.inf
        if le is not None:
            vel = _attr_float(le, "velocity", f"{w}.limit", 0.0)
            eff = _attr_float(le, "effort", f"{w}.limit", math.inf)
            eff = eff if eff > 0 else math.inf  # 0 (or missing): not published
            if jt != "continuous":
                lo = _attr_float(le, "lower", f"{w}.limit", 0.0, JOINT_LIMIT)
                hi = _attr_float(le, "upper", f"{w}.limit", 0.0, JOINT_LIMIT)
        elif jt in ("revolute", "prismatic"):
            raise RobotModelError(f"{w}.limit: required for a {jt} joint")
        if jt in ("revolute", "prismatic") and not lo < hi:
            raise RobotModelError(f"{w}.limit: lower = {lo:g} must be < upper = {hi:g}")
        joints[name] = _Joint(name, jt, pe.get("link"), ce.get("link"), _origin(je.find("origin"), w), axis,
                              lo, hi, vel, eff, je.find("mimic") is not None)
    return joints


# ----------------------------------------------------------------------------------------------
# SRDF


@dataclass(frozen=True)
class Srdf:
    """The parts of an SRDF used here."""

    groups: dict[str, tuple[str, ...]]  # name -> ("chain", base, tip), ("joints", names..) or ("groups", names..)
    disabled: tuple[tuple[str, str, str], ...]  # (link1, link2, reason)
    states: dict[str, dict[str, dict[str, float]]]  # group -> state -> joint -> value


def parse_srdf(src: str | Path) -> Srdf:
    """Parse an SRDF (path or XML text): groups (chains and joint lists), disabled pairs, group states."""
    root, _ = _parse_xml(src, "srdf")
    groups: dict[str, Any] = {}
    for g in root.findall("group"):
        ch = g.find("chain")
        if ch is not None:
            groups[g.get("name", "")] = ("chain", ch.get("base_link", ""), ch.get("tip_link", ""))
        elif g.findall("joint"):
            groups[g.get("name", "")] = ("joints",) + tuple(j.get("name", "") for j in g.findall("joint"))
        elif g.findall("group"):  # made of other groups (e.g. Baxter's both_arms = right_arm + left_arm)
            groups[g.get("name", "")] = ("groups",) + tuple(x.get("name", "") for x in g.findall("group"))
    dis = tuple((d.get("link1", ""), d.get("link2", ""), d.get("reason", "")) for d in root.findall("disable_collisions"))
    states: dict[str, dict[str, dict[str, float]]] = {}
    for k, s in enumerate(root.findall("group_state")):
        vals = {}
        for m, j in enumerate(s.findall("joint")):
            # a multi-dof joint's state has several values; the chains here take the first
            w = f"srdf.group_state[{k}].joint[{m}]"
            first = (j.get("value") or "").split()[:1]
            vals[j.get("name", "")] = _attr_float(ET.Element("joint", value=first[0]) if first else j, "value", w)
        states.setdefault(s.get("group", ""), {})[s.get("name", "")] = vals
    return Srdf(groups=groups, disabled=dis, states=states)


# ----------------------------------------------------------------------------------------------
# geometry


def _resolve_mesh(fname: str, urdf_dir: Path | None, package_dirs: dict[str, str | Path]) -> Path | None:
    cands: list[Path] = []
    if fname.startswith("package://"):
        rest = fname[len("package://"):]
        pkg, _, rel = rest.partition("/")
        if pkg in package_dirs:
            cands.append(Path(package_dirs[pkg]) / rel)
        if urdf_dir is not None:
            cands += [urdf_dir / rel, urdf_dir.parent / rel, urdf_dir / rest]
    elif fname.startswith("file://"):
        cands.append(Path(fname[len("file://"):]))
    else:
        p = Path(fname)
        cands.append(p if p.is_absolute() or urdf_dir is None else urdf_dir / p)
    for c in cands:
        try:
            if c.is_file():
                return c
        except (OSError, ValueError):  # a name too long for the file system, a NUL byte: not found
            continue
    return None


def _geometry_caps(geo: ET.Element, where: str, urdf_dir: Path | None, package_dirs: dict[str, str | Path],
                   skipped: list[str]) -> fit.Caps | None:
    for child in geo:
        tag = child.tag
        if tag == "sphere":
            return fit.sphere(_size(child, "radius", f"{where}.sphere"))
        if tag == "box":
            size = _floats(child.get("size"), 3, f"{where}.box.size", limit=LENGTH_LIMIT)
            if np.any(size < 0):  # a negative size made a capsule of negative radius: never in contact
                raise RobotModelError(f"{where}.box.size: must be 3 numbers >= 0, got {child.get('size')!r}")
            return fit.box(size)
        if tag in ("cylinder", "capsule"):
            make = fit.cylinder if tag == "cylinder" else fit.capsule
            return make(_size(child, "radius", f"{where}.{tag}"), _size(child, "length", f"{where}.{tag}"))
        if tag == "mesh":
            fname = child.get("filename", "")
            path = _resolve_mesh(fname, urdf_dir, package_dirs)
            if path is None:
                skipped.append(f"{where}: mesh '{fname}' not found")
                return None
            scale = _floats(child.get("scale"), 3, f"{where}.mesh.scale", (1, 1, 1), LENGTH_LIMIT)
            return _mesh_caps(path, scale, fname, where, skipped)
    skipped.append(f"{where}: no supported geometry")
    return None


#: fitted covers of mesh files: (file, modification time, size, scale) -> capsules (read-only arrays). The fit
#: costs ~50 ms a mesh, and the same meshes come back for every SRDF, group or world of one robot
_MESH_CAPS: dict[tuple, fit.Caps] = {}
_MESH_CAPS_MAX = 256


def _mesh_caps(path: Path, scale: np.ndarray, fname: str, where: str, skipped: list[str]) -> fit.Caps | None:
    try:
        st = path.stat()
        key = (str(path.resolve()), st.st_mtime_ns, st.st_size, tuple(scale.tolist()))
    except OSError:
        key = None
    if key is not None and key in _MESH_CAPS:
        return _MESH_CAPS[key]
    try:
        import trimesh

        with np.errstate(all="ignore"):  # trimesh's vertex merging casts NaN/huge values of a corrupt file
            mesh = trimesh.load(str(path), force="mesh")
            verts = np.asarray(mesh.vertices, dtype=float)
            faces = np.asarray(mesh.faces, dtype=np.int64)
    except Exception as e:  # unreadable mesh: same as missing
        skipped.append(f"{where}: mesh '{fname}' unreadable ({e.__class__.__name__})")
        return None
    if len(verts) == 0:
        skipped.append(f"{where}: mesh '{fname}' is empty")
        return None
    verts = verts * scale
    # a NaN vertex would make NaN capsules, which no distance test ever finds in contact (found by fuzzing)
    if not np.all(np.isfinite(verts)) or np.max(np.abs(verts)) > LENGTH_LIMIT:
        raise RobotModelError(f"{where}: mesh '{fname}' has vertices that are not finite or beyond "
                              f"{LENGTH_LIMIT:g} m (times its scale)")
    caps = fit.mesh(verts, faces)
    for a in caps:
        a.flags.writeable = False  # shared by every model loaded from this file
    if key is not None:
        if len(_MESH_CAPS) >= _MESH_CAPS_MAX:
            _MESH_CAPS.pop(next(iter(_MESH_CAPS)))
        _MESH_CAPS[key] = caps
    return caps


# ----------------------------------------------------------------------------------------------
# loader


def _path_to(joints_by_child: dict[str, _Joint], base: str, tip: str) -> list[_Joint]:
    path = []
    cur = tip
    while cur != base:
        j = joints_by_child.get(cur)
        if j is None:
            raise RobotModelError(f"urdf: link '{tip}' is not below '{base}'")
        path.append(j)
        cur = j.parent
    return path[::-1]


def _default_tip(children: dict[str, list[_Joint]], base: str) -> str:
    best = (-1, base)
    stack = [(base, 0)]  # depth first in file order, without recursion (a URDF may have thousands of links)
    while stack:
        link, nmov = stack.pop()
        kids = children.get(link, [])
        if not kids and nmov > best[0]:
            best = (nmov, link)
        stack.extend((j.child, nmov + (j.type in _MOVABLE)) for j in reversed(kids))
    return best[1]


def _check_tree(links: dict[str, _Link], joints: dict[str, _Joint], root: str,
                children: dict[str, list[_Joint]]) -> None:
    """Every link below the root through exactly one joint: a second parent, a self loop or a cycle off the
    root made the chain walks loop forever (found by fuzzing)."""
    parent: dict[str, str] = {}
    for j in joints.values():
        if j.child == j.parent:
            raise RobotModelError(f"urdf.joint[{j.name}]: parent and child are the same link '{j.child}'")
        if j.child in parent:
            raise RobotModelError(f"urdf.joint[{j.name}]: link '{j.child}' is already the child of joint "
                                  f"'{parent[j.child]}' (a URDF is a tree: one parent joint per link)")
        parent[j.child] = j.name
    seen, stack = {root}, [root]
    while stack:
        for j in children.get(stack.pop(), []):
            if j.child not in seen:
                seen.add(j.child)
                stack.append(j.child)
    lost = [ln for ln in links if ln not in seen]
    if lost:
        raise RobotModelError(f"urdf: link '{lost[0]}' is not connected to the root link '{root}' (a cycle of "
                              "joints)")


def _motion(j: _Joint, v: float) -> np.ndarray:
    t = np.eye(4)
    if j.type == "prismatic":
        t[:3, 3] = j.axis * v
    elif j.type in ("revolute", "continuous"):
        a = j.axis
        k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        t[:3, :3] = np.eye(3) + math.sin(v) * k + (1 - math.cos(v)) * (k @ k)
    return t


def load_urdf(urdf: str | Path, srdf: str | Path | None = None, *, group: str | None = None,
              base_link: str | None = None, tip_link: str | None = None, name: str | None = None,
              package_dirs: dict[str, str | Path] | None = None, frozen: dict[str, float] | None = None,
              allowed: Iterable[tuple[str, str]] = (), default_frame: str | None = None,
              require_geometry: bool = True) -> RobotModel:
    """Load a serial chain from a URDF (path or XML text) and optional SRDF into a :class:`RobotModel`.

    Parameters
    ----------
    urdf, srdf : file paths or XML text
    group : SRDF planning group (default: the first group with a chain)
    base_link, tip_link : chain ends (override the group); the tip becomes the flange
    name : model name (default: the URDF robot name)
    package_dirs : ``{package: directory}`` for ``package://`` mesh references
    frozen : values of movable joints off the chain (default 0 clipped into the limits)
    allowed : extra URDF link-name pairs never checked for self-collision (an allowed-collision matrix)
    default_frame : planning frame (default ``base_link``, the chain's base)
    require_geometry : raise when no link has usable collision geometry

    Raises
    ------
    RobotModelError
        naming the offending element, e.g. ``urdf.joint[j2].limit: required for a revolute joint``.
    """
    root, urdf_dir = _parse_xml(urdf, "urdf")
    if root.tag != "robot":
        raise RobotModelError(f"urdf: root element must be <robot>, got <{root.tag}>")
    links = _parse_links(root)
    joints = _parse_joints(root, links)
    by_child = {j.child: j for j in joints.values()}
    children: dict[str, list[_Joint]] = {}
    for j in joints.values():
        children.setdefault(j.parent, []).append(j)
    roots = [ln for ln in links if ln not in by_child]
    if len(roots) != 1:
        raise RobotModelError(f"urdf: must have exactly one root link, got {roots[:5]}"
                              + (f" and {len(roots) - 5} more" if len(roots) > 5 else ""))
    _check_tree(links, joints, roots[0], children)
    sr = parse_srdf(srdf) if srdf is not None else None
    if sr is not None and (base_link is None or tip_link is None):
        chains = {k: v for k, v in sr.groups.items() if v[0] == "chain"}
        if group is not None and group not in sr.groups:
            raise RobotModelError(f"srdf: unknown group '{group}'; groups: {', '.join(sr.groups)}")
        g = sr.groups[group] if group is not None else (next(iter(chains.values())) if chains else None)
        seen = {group}
        while g is not None and g[0] == "groups" and len(g) == 2 and g[1] in sr.groups and g[1] not in seen:
            seen.add(g[1])
            g = sr.groups[g[1]]  # a group of one group is that group
        if g is not None and g[0] == "groups":
            raise RobotModelError(f"srdf: group '{group}' is made of the groups {', '.join(g[1:])}: a tree of "
                                  f"chains, and armplan plans one serial chain; plan each arm's own group instead")
        if g is not None and g[0] == "chain":
            base_link = base_link or g[1]
            tip_link = tip_link or g[2]
        elif g is not None:  # a joint list: the chain spans the first joint's parent to the last's child
            js = [joints[n] for n in g[1:] if n in joints and joints[n].type in _MOVABLE]
            if js:
                base_link = base_link or js[0].parent
                tip_link = tip_link or js[-1].child
    base = base_link or roots[0]
    for k, v in (("base_link", base), ("tip_link", tip_link)):
        if v is not None and v not in links:
            raise RobotModelError(f"urdf: {k} '{v}' is not a link of the URDF")
    tip = tip_link or _default_tip(children, base)
    path = _path_to(by_child, base, tip)
    upstream = _path_to(by_child, roots[0], base) if base != roots[0] else []
    for j in upstream:
        if j.type != "fixed":
            raise RobotModelError(f"urdf.joint[{j.name}]: the chain's base '{base}' must be fixed to the root")
    chain_joints = [j for j in path if j.type in _MOVABLE]
    for j in path:
        if j.type in ("floating", "planar"):
            raise RobotModelError(f"urdf.joint[{j.name}].type: {j.type} joints are not supported in the chain")
        if j.mimic and j.type in _MOVABLE:
            raise RobotModelError(f"urdf.joint[{j.name}].mimic: mimic joints are not supported in the chain")
    if not chain_joints:
        raise RobotModelError(f"urdf: no movable joint between '{base}' and '{tip}'")
    for j in chain_joints:  # the planned joints only: a frozen finger's speed is never used
        if j.velocity != 0 and not VELOCITY_RANGE[0] <= j.velocity <= VELOCITY_RANGE[1]:
            raise RobotModelError(f"urdf.joint[{j.name}].limit.velocity: must be 0 (not published) or from "
                                  f"{VELOCITY_RANGE[0]:g} to {VELOCITY_RANGE[1]:g} "
                                  f"({'m' if j.type == 'prismatic' else 'rad'}/s), got {j.velocity:g}")
    in_chain = {j.name for j in chain_joints}
    frozen = dict(frozen or {})
    frozen_used: dict[str, float] = {}

    # each link: (body index, transform body -> link); body -1 is the chain's base link
    t_root_base = np.eye(4)
    for j in upstream:
        t_root_base = t_root_base @ j.origin
    t_up = np.linalg.inv(t_root_base)
    body: dict[str, tuple[int, np.ndarray]] = {roots[0]: (-1, t_up)}
    for j in upstream:  # the root and the links down to the base are fixed to the base
        t_up = t_up @ j.origin
        body[j.child] = (-1, t_up)
    chain_index = {j.name: i for i, j in enumerate(chain_joints)}
    origins: list[np.ndarray] = [np.eye(4)] * len(chain_joints)
    order: list[str] = []
    queue = [roots[0]]
    while queue:  # breadth first: a joint's parent link is placed before its child
        ln = queue.pop(0)
        order.append(ln)
        for j in children.get(ln, []):
            if j.child not in body:
                bi, tp = body[ln]
                if j.name in chain_index:
                    origins[chain_index[j.name]] = tp @ j.origin
                    body[j.child] = (chain_index[j.name], np.eye(4))
                else:
                    v = 0.0
                    if j.type in _MOVABLE:
                        v = float(frozen.get(j.name, min(max(0.0, j.lower), j.upper)))
                        frozen_used[j.name] = v
                    body[j.child] = (bi, tp @ j.origin @ _motion(j, v))
            queue.append(j.child)
    nj = len(chain_joints)
    bi_tip, t_tip = body[tip]
    flange = t_tip

    # inertials per body
    masses, coms, inertias = np.zeros(nj), np.zeros((nj, 3)), np.zeros((nj, 3, 3))
    base_m, base_c, base_i = 0.0, np.zeros(3), np.zeros((3, 3))
    for ln in order:
        lk = links[ln]
        if lk.inertial is None:
            continue
        bi, t = body[ln]
        m, c, it = lk.inertial
        c_b = t[:3, :3] @ c + t[:3, 3]
        i_b = t[:3, :3] @ it @ t[:3, :3].T
        if bi < 0:
            base_m, base_c, base_i = combine_inertials(base_m, base_c, base_i, m, c_b, i_b)
        else:
            masses[bi], coms[bi], inertias[bi] = combine_inertials(masses[bi], coms[bi], inertias[bi], m, c_b, i_b)

    # collision geometry per link
    skipped: list[str] = []
    cnames, clink, cowner, cp0, cp1, crad = [], [], [], [], [], []
    coll_links: list[str] = []
    for ln in order:
        lk = links[ln]
        bi, t = body[ln]
        got = []
        for i, (tg, geo) in enumerate(lk.collisions):
            caps = _geometry_caps(geo, f"urdf.link[{ln}].collision[{i}]", urdf_dir, package_dirs or {}, skipped)
            if caps is not None:
                got.append(fit.transform_caps(caps, t @ tg))
        if not got:
            continue
        coll_links.append(ln)
        k = 0
        for p0, p1, r in got:
            for a, b, rr in zip(p0, p1, r):
                cnames.append(f"{ln}/c{k}")
                clink.append(bi)
                cowner.append(len(coll_links) - 1)
                cp0.append(a)
                cp1.append(b)
                crad.append(rr)
                k += 1
    if require_geometry and not cnames:
        raise RobotModelError("urdf: no usable collision geometry (" + ("; ".join(skipped[:3]) or "no <collision>")
                              + "); pass require_geometry=False to load without")

    # self-collision exclusions at the level of URDF links with geometry
    parent_of = {j.child: j.parent for j in joints.values()}
    coll_set = set(coll_links)

    def geo_parent(ln: str) -> str | None:
        p = parent_of.get(ln)
        while p is not None and p not in coll_set:
            p = parent_of.get(p)
        return p

    idx = {ln: i for i, ln in enumerate(coll_links)}
    pairs: set[tuple[int, int]] = set()

    def add(a: str, b: str) -> None:
        if a in idx and b in idx and a != b:
            pairs.add((min(idx[a], idx[b]), max(idx[a], idx[b])))

    for ln in coll_links:
        p = geo_parent(ln)
        if p is not None:
            add(ln, p)
        for ln2 in coll_links:
            if body[ln][0] == body[ln2][0]:
                add(ln, ln2)
    srdf_pairs = 0
    if sr is not None:
        for a, b, _ in sr.disabled:
            before = len(pairs)
            add(a, b)
            srdf_pairs += len(pairs) > before
    for a, b in allowed:
        for x in (a, b):
            if x not in links:
                raise RobotModelError(f"allowed: '{x}' is not a link of the URDF")
        add(a, b)

    # limits and frames
    names = tuple(j.name for j in chain_joints)
    lo = np.array([j.lower for j in chain_joints])
    hi = np.array([j.upper for j in chain_joints])
    defaulted = [j.name for j in chain_joints if not j.velocity > 0]
    vel = np.array([j.velocity if j.velocity > 0 else 1.0 for j in chain_joints])
    frames = {"base_link": np.eye(4)}
    for ln, (bi, t) in body.items():
        if bi < 0 and ln != "base_link":
            frames[ln] = np.linalg.inv(t)
    dframe = default_frame or "base_link"
    if dframe not in frames:
        raise RobotModelError(f"default_frame: '{dframe}' is not a link fixed to the base; "
                              f"frames: {', '.join(sorted(frames))}")
    chain = Chain(origins=np.array(origins), axes=np.array([j.axis for j in chain_joints]), masses=masses,
                  coms=coms, inertias=inertias, flange=flange, base=frames[dframe],
                  gravity=np.array([0.0, 0.0, -9.81]),
                  kinds=[PRISMATIC if j.type == "prismatic" else REVOLUTE for j in chain_joints])
    capsules = Capsules(names=tuple(cnames), link=clink, p0=np.array(cp0).reshape(-1, 3),
                        p1=np.array(cp1).reshape(-1, 3), radius=np.array(crad), owner=cowner)
    states: dict[str, np.ndarray] = {}
    if sr is not None:
        for grp in sr.states.values():
            for sname, vals in grp.items():
                if all(n in vals for n in names):
                    states[sname] = np.array([vals[n] for n in names])
    src = str(urdf) if urdf_dir is not None else "<urdf text>"
    sources = {"urdf": src, "chain": f"{base} -> {tip}", "acceleration": "estimated: 2 x velocity (URDF has none)",
               "jerk": "estimated: 4 x acceleration (URDF has none)",
               "capsules": "fitted by armplan.robot.fit (conservative covers of the URDF collision geometry)"}
    if sr is not None:
        sources["srdf"] = str(srdf) if not str(srdf).lstrip().startswith("<") else "<srdf text>"
        sources["srdf_disabled_pairs"] = str(srdf_pairs)
    if skipped:
        sources["skipped"] = "; ".join(skipped)
    if frozen_used:
        sources["frozen"] = ", ".join(f"{k}={v:g}" for k, v in frozen_used.items())
    if defaulted:
        sources["velocity"] = "defaulted to 1 (missing in the URDF): " + ", ".join(defaulted)
    return RobotModel(
        name=name or root.get("name", "robot"), description=f"loaded from URDF {src}", joint_names=names,
        lower=lo, upper=hi, coupled=np.zeros((0, nj)), coupled_lower=np.zeros(0), coupled_upper=np.zeros(0),
        velocity=vel, acceleration=2.0 * vel, chain=chain, capsules=capsules, frames=frames,
        default_frame=dframe, fanuc_flange=np.eye(4),
        base_inertial={"mass": base_m, "com": base_c, "inertia": base_i} if base_m > 0 else {},
        sources=sources, source=src, joint_map=np.eye(nj), effort=np.array([j.effort for j in chain_joints]),
        link_names=tuple(coll_links), allowed_pairs=frozenset(pairs), self_collision=True, named_states=states,
        link_poses={ln: (bi, t.copy()) for ln, (bi, t) in body.items()})


__all__ = ["Srdf", "load_urdf", "parse_srdf"]
