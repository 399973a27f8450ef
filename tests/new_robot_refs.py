"""Independent references for the "robot nobody tuned for" tests (session 7, robot7): the fixture paths, the
robot's real collision geometry placed by yourdfpy (its own URDF parser and FK) and the MoveIt scene's objects
built for python-fcl straight from the YAML (not from armplan's converted world)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

HERE = Path(__file__).resolve().parent / "data" / "new_robot"
PKG = HERE / "rk6_description"
URDF = {"rk6": PKG / "urdf" / "rk6.urdf", "rk6_track": PKG / "urdf" / "rk6_track.urdf"}
SRDF = {"rk6": PKG / "srdf" / "rk6.srdf", "rk6_track": PKG / "srdf" / "rk6_track.srdf"}
SCENARIOS = {"rk6_cell": "rk6", "rk6_shelf": "rk6", "track_line": "rk6_track"}
#: the arm's OPW parameters, as written by tests/data/new_robot/make_fixtures.py
OPW = dict(a1=0.35, a2=-0.041, b=0.0, c1=0.675, c2=1.15, c3=1.2, c4=0.215,
           offsets=(0.0, -math.pi / 2, 0.0, 0.0, 0.0, 0.0), signs=(-1.0, 1.0, 1.0, -1.0, 1.0, -1.0))


def problem_files(scenario: str, i: int) -> tuple[Path, Path]:
    d = HERE / "problems" / scenario
    return d / f"scene{i:04d}.yaml", d / f"request{i:04d}.yaml"


def _package(fname: str) -> str:
    return str(PKG / fname[len("package://rk6_description/"):]) if fname.startswith("package://") else fname


def yourdf(robot: str):
    """The URDF through yourdfpy (no meshes loaded: the geometry is read below)."""
    import yourdfpy

    return yourdfpy.URDF.load(str(URDF[robot]), build_scene_graph=True, load_meshes=False,
                              load_collision_meshes=False, filename_handler=_package)


def _rpy(r) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r[0]), math.sin(r[0]), math.cos(r[1]), math.sin(r[1]), math.cos(r[2]), math.sin(r[2])
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def link_geometry(u) -> dict[str, list]:
    """``{link: [(fcl geometry, transform link -> geometry)]}`` of every ``<collision>`` whose file exists."""
    import fcl
    import trimesh

    out: dict[str, list] = {}
    for link in u.robot.links:
        for c in link.collisions:
            t = np.eye(4) if c.origin is None else np.asarray(c.origin, float)
            g = c.geometry
            if g.box is not None:
                geo = fcl.Box(*g.box.size)
            elif g.cylinder is not None:
                geo = fcl.Cylinder(g.cylinder.radius, g.cylinder.length)
            elif g.sphere is not None:
                geo = fcl.Sphere(g.sphere.radius)
            elif g.mesh is not None:
                path = Path(_package(g.mesh.filename))
                if not path.is_file():
                    continue  # the fixture's deliberately missing cover
                m = trimesh.load(str(path), force="mesh")
                sc = np.ones(3) if g.mesh.scale is None else np.broadcast_to(np.asarray(g.mesh.scale, float), 3)
                geo = fcl.BVHModel()
                geo.beginModel(len(m.vertices), len(m.faces))
                geo.addSubModel(np.asarray(m.vertices) * sc, np.asarray(m.faces))
                geo.endModel()
            else:
                continue
            out.setdefault(link.name, []).append((geo, t))
    return out


def scene_objects(scene_file: Path) -> tuple[list, np.ndarray]:
    """python-fcl objects ``[(id, fcl.CollisionObject)]`` of a MoveIt scene (scene frame) and the robot's
    root pose in that frame (the virtual joint)."""
    import fcl

    sc = yaml.safe_load(Path(scene_file).read_text())

    def pose(p):
        t = np.eye(4)
        t[:3, 3] = p["position"]
        x, y, z, w = p["orientation"]
        t[:3, :3] = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                              [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                              [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        return t

    objs = []
    for ob in sc["world"]["collision_objects"]:
        for prim, p in zip(ob.get("primitives", []), ob.get("primitive_poses", [])):
            d = prim["dimensions"]
            geo = {"box": lambda: fcl.Box(*d), "cylinder": lambda: fcl.Cylinder(d[1], d[0]),
                   "sphere": lambda: fcl.Sphere(d[0])}[prim["type"]]()
            t = pose(p)
            objs.append((ob["id"], fcl.CollisionObject(geo, fcl.Transform(t[:3, :3], t[:3, 3]))))
        for mesh, p in zip(ob.get("meshes", []), ob.get("mesh_poses", [])):
            geo = fcl.BVHModel()
            v = np.asarray(mesh["vertices"], float)
            f = np.asarray([tr["vertex_indices"] for tr in mesh["triangles"]])
            geo.beginModel(len(v), len(f))
            geo.addSubModel(v, f)
            geo.endModel()
            t = pose(p)
            objs.append((ob["id"], fcl.CollisionObject(geo, fcl.Transform(t[:3, :3], t[:3, 3]))))
    tf = sc["robot_state"]["multi_dof_joint_state"]["transforms"][0]
    root = pose({"position": tf["translation"], "orientation": tf["rotation"]})
    return objs, root


def acm_allowed(scene_file: Path) -> set[frozenset]:
    sc = yaml.safe_load(Path(scene_file).read_text())
    acm = sc.get("allowed_collision_matrix") or {}
    names, vals = acm.get("entry_names", []), acm.get("entry_values", [])
    return {frozenset((names[i], names[j])) for i in range(len(names)) for j in range(len(names))
            if i != j and vals[i][j]}


def real_clearances(u, geos: dict, joint_names, q: np.ndarray, objs: list, root: np.ndarray,
                    allowed: set, self_pairs: list[tuple[str, str]] = ()) -> tuple[dict, dict]:
    """At configuration ``q`` (URDF values of ``joint_names``): ``{(link, object id): distance}`` over the pairs
    the ACM does not allow, and ``{(link, link): distance}`` of ``self_pairs`` (fcl, real geometry; negative or
    0: contact)."""
    import fcl

    u.update_cfg(dict(zip(joint_names, [float(x) for x in q])))
    placed: dict[str, list] = {}
    for ln, items in geos.items():
        t_link = root @ u.get_transform(ln, u.base_link)
        placed[ln] = [fcl.CollisionObject(g, fcl.Transform((t_link @ t)[:3, :3], (t_link @ t)[:3, 3]))
                      for g, t in items]

    def dist(a, b) -> float:
        req, res = fcl.DistanceRequest(), fcl.DistanceResult()
        return float(fcl.distance(a, b, req, res))

    obs = {}
    for ln, cs in placed.items():
        for oid, o in objs:
            if frozenset((ln, oid)) in allowed:
                continue
            obs[(ln, oid)] = min(dist(c, o) for c in cs)
    selfd = {(a, b): min(dist(x, y) for x in placed[a] for y in placed[b]) for a, b in self_pairs
             if a in placed and b in placed}
    return obs, selfd
