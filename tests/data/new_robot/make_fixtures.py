"""Write the "robot nobody tuned for" fixtures (session 7, helper robot7): seeded, deterministic.

Run from the repository root (it imports armplan only to keep the generated start/goal states valid)::

    PYTHONPATH=src python tests/data/new_robot/make_fixtures.py

What it writes under ``tests/data/new_robot/`` (all SI: metres, radians, kg):

* ``rk6_description/`` (a ROS-style package): ``urdf/rk6.urdf``, a KUKA-like ortho-parallel-wrist 6-axis arm
  (own offsets: c1 0.675, a1 0.35, a2 -0.041, c2 1.15, c3 1.2, c4 0.215 m; joint axes with KUKA's sign
  flips, the arm stretched along x at q = 0, joint a6 continuous, a fixed spindle tool with its TCP
  as the chain's tip); ``urdf/rk6_track.urdf``, the same arm on a 3 m linear track (a prismatic first joint:
  7 joints); ``srdf/rk6.srdf`` and ``srdf/rk6_track.srdf`` (planning group, an *incomplete* list of
  disabled pairs); ``meshes/collision/*.stl|obj`` written with trimesh (two STLs in millimetres, loaded with
  ``scale="0.001 0.001 0.001"`` as vendors ship them), referenced as ``package://rk6_description/...``; the
  ``<visual>`` meshes are referenced and missing; one collision mesh is missing too.
* ``problems/<scenario>/sceneNNNN.yaml, requestNNNN.yaml``: MoveIt planning scenes + motion plan requests in
  MotionBenchMaker's layout (boxes, cylinders with quaternion poses, an inline mesh, an allowed collision
  matrix, the robot placed by the virtual joint), 10 problems per scenario: ``rk6_cell``, ``rk6_shelf``
  (6-axis), ``track_line`` (7 joints). Start and goal are seeded random configurations that armplan's model
  finds valid (the planners' benchmark then checks paths independently).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import trimesh
import yaml

HERE = Path(__file__).resolve().parent
PKG = HERE / "rk6_description"
PER_SCENARIO = 10

#: OPW parameters of the arm (m, rad), written into the URDF below and used by the tests
OPW = dict(a1=0.35, a2=-0.041, b=0.0, c1=0.675, c2=1.15, c3=1.2, c4=0.215,
           offsets=(0.0, -math.pi / 2, 0.0, 0.0, 0.0, 0.0), signs=(-1.0, 1.0, 1.0, -1.0, 1.0, -1.0))
J4_AT = 0.5  #: joint a4 sits this far along the forearm from joint a3 (m)
J6_AT = 0.1  #: joint a6 sits this far from the wrist centre (m)
TOOL_LEN = 0.25  #: TCP along the tool's z from tool0 (m)


def _meshes() -> None:
    d = PKG / "meshes" / "collision"
    d.mkdir(parents=True, exist_ok=True)
    # base: a plinth with a round turret seat, in mm (vendor STL)
    plate = trimesh.creation.box((800, 800, 50))
    plate.apply_translation((0, 0, 25))
    seat = trimesh.creation.cylinder(radius=330, height=250, sections=24)
    seat.apply_translation((0, 0, 175))
    trimesh.util.concatenate([plate, seat]).export(d / "base.stl")
    # link 1 (frame at joint a1, 0.675 m up): turret casting below the frame, shoulder ahead of it (OBJ, m)
    turret = trimesh.creation.cylinder(radius=0.3, height=0.38, sections=20)
    turret.apply_translation((0, 0, -0.2))
    shoulder = trimesh.creation.box((0.55, 0.45, 0.3))
    shoulder.apply_translation((0.2, 0, 0.0))
    trimesh.util.concatenate([turret, shoulder]).export(d / "link_1.obj")
    # link 2 (upper arm along x from joint a2, 1.15 m), in mm
    arm = trimesh.creation.box((1350, 240, 300))
    arm.apply_translation((575, 0, 0))
    arm.export(d / "link_2.stl")
    # link 3 (elbow housing around joint a3, forearm start), m, binary STL
    elbow = trimesh.creation.box((0.62, 0.32, 0.3))
    elbow.apply_translation((0.16, 0, 0.03))
    elbow.export(d / "link_3.stl")
    # link 4 (forearm tube from joint a4 to the wrist centre, along x)
    tube = trimesh.creation.cylinder(radius=0.095, height=OPW["c3"] - J4_AT, sections=16)
    tube.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, (0, 1, 0)))
    tube.apply_translation(((OPW["c3"] - J4_AT) / 2, 0, 0))
    tube.export(d / "link_4.stl")
    # the spindle's motor (a cone-ish casting on the tool), in tool0's frame (z out of the flange)
    cone = trimesh.creation.cone(radius=0.07, height=0.12, sections=16)
    cone.apply_translation((0, 0, 0.02))
    cone.export(d / "spindle.stl")


def _joint(name, kind, parent, child, xyz, rpy=(0, 0, 0), axis=None, lim=None):
    s = f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{" ".join(f"{v:.6g}" for v in xyz)}" rpy="{" ".join(f"{v:.9g}" for v in rpy)}"/>\n'
    if axis is not None:
        s += f'    <axis xyz="{" ".join(f"{v:g}" for v in axis)}"/>\n'
    if lim is not None:
        lo, hi, vel, eff = lim
        s += (f'    <limit effort="{eff:g}" velocity="{vel:.6g}"/>\n' if lo is None else
              f'    <limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{eff:g}" velocity="{vel:.6g}"/>\n')
    return s + "  </joint>\n"


def _link(name, collisions=(), mass=None, visual=True):
    s = f'  <link name="{name}">\n'
    if visual:
        s += (f'    <visual>\n      <geometry>\n        <mesh filename="package://rk6_description/meshes/visual/'
              f'{name}.dae"/>\n      </geometry>\n    </visual>\n')
    for geo, xyz, rpy in collisions:
        s += (f'    <collision>\n      <origin xyz="{" ".join(f"{v:.6g}" for v in xyz)}" '
              f'rpy="{" ".join(f"{v:.9g}" for v in rpy)}"/>\n      <geometry>\n        {geo}\n'
              '      </geometry>\n    </collision>\n')
    if mass is not None:
        m, com, ii = mass
        s += (f'    <inertial>\n      <origin xyz="{" ".join(f"{v:.6g}" for v in com)}" rpy="0 0 0"/>\n'
              f'      <mass value="{m:g}"/>\n      <inertia ixx="{ii[0]:g}" ixy="0" ixz="0" iyy="{ii[1]:g}" iyz="0" '
              f'izz="{ii[2]:g}"/>\n    </inertial>\n')
    return s + "  </link>\n"


def _mesh(f, mm=False):
    sc = ' scale="0.001 0.001 0.001"' if mm else ""
    return f'<mesh filename="package://rk6_description/meshes/collision/{f}"{sc}/>'


def _arm(parent: str, xyz=(0, 0, 0)) -> str:
    """Links and joints of the 6-axis arm, its base fixed to ``parent`` (or the root when parent is None)."""
    o = OPW
    d = math.radians
    s = ""
    if parent is not None:
        s += _joint("carriage_to_base", "fixed", parent, "base_link", xyz)
    s += _link("base_link", [(_mesh("base.stl", mm=True), (0, 0, 0), (0, 0, 0))], (180.0, (0, 0, 0.15), (20, 20, 30)))
    s += _link("link_1", [(_mesh("link_1.obj"), (0, 0, 0), (0, 0, 0))], (220.0, (0.05, 0, -0.1), (18, 20, 15)))
    s += _joint("joint_a1", "revolute", "base_link", "link_1", (0, 0, o["c1"]), axis=(0, 0, -1),
                lim=(d(-185), d(185), d(136), 9000))
    s += _link("link_2", [(_mesh("link_2.stl", mm=True), (0, 0, 0), (0, 0, 0)),
                          ('<cylinder radius="0.19" length="0.46"/>', (0, 0, 0), (math.pi / 2, 0, 0)),
                          (_mesh("link_2_cover.stl"), (0.5, 0, 0.16), (0, 0, 0))],  # the cover: missing file
                   (160.0, (0.55, 0, 0), (3, 25, 25)))
    s += _joint("joint_a2", "revolute", "link_1", "link_2", (o["a1"], 0, 0), axis=(0, 1, 0),
                lim=(d(-140), d(-5), d(130), 9000))
    s += _link("link_3", [(_mesh("link_3.stl"), (0, 0, 0), (0, 0, 0))], (90.0, (0.1, 0, 0.02), (2, 4, 4)))
    s += _joint("joint_a3", "revolute", "link_2", "link_3", (o["c2"], 0, 0), axis=(0, 1, 0),
                lim=(d(-120), d(155), d(130), 6000))
    s += _link("link_4", [(_mesh("link_4.stl"), (0, 0, 0), (0, 0, 0))], (40.0, (0.35, 0, 0), (0.3, 2, 2)))
    s += _joint("joint_a4", "revolute", "link_3", "link_4", (J4_AT, 0, -o["a2"]), axis=(-1, 0, 0),
                lim=(d(-350), d(350), d(292), 1500))
    s += _link("link_5", [('<box size="0.17 0.2 0.17"/>', (0, 0, 0), (0, 0, 0))], (12.0, (0, 0, 0), (0.1, 0.1, 0.1)))
    s += _joint("joint_a5", "revolute", "link_4", "link_5", (o["c3"] - J4_AT, 0, 0), axis=(0, 1, 0),
                lim=(d(-125), d(125), d(258), 1200))
    s += _link("link_6", [('<cylinder radius="0.065" length="0.035"/>', (0.0175, 0, 0), (0, math.pi / 2, 0))],
               (3.0, (0.02, 0, 0), (0.01, 0.01, 0.01)))
    s += _joint("joint_a6", "continuous", "link_5", "link_6", (J6_AT, 0, 0), axis=(-1, 0, 0),
                lim=(None, None, d(284), 700))
    s += _link("tool0", visual=False)
    s += _joint("link_6-tool0", "fixed", "link_6", "tool0", (o["c4"] - J6_AT, 0, 0), rpy=(0, math.pi / 2, 0))
    s += _link("spindle", [('<cylinder radius="0.045" length="0.2"/>', (0, 0, 0.13), (0, 0, 0)),
                           (_mesh("spindle.stl"), (0, 0, 0), (0, 0, 0))], (25.0, (0, 0, 0.08), (0.2, 0.2, 0.05)))
    s += _joint("tool0-spindle", "fixed", "tool0", "spindle", (0, 0, 0))
    s += _link("tcp", visual=False)
    s += _joint("spindle-tcp", "fixed", "spindle", "tcp", (0, 0, TOOL_LEN))
    return s


def _urdfs() -> None:
    (PKG / "urdf").mkdir(parents=True, exist_ok=True)
    (PKG / "package.xml").write_text('<?xml version="1.0"?>\n<package format="3">\n  <name>rk6_description</name>\n'
                                     '  <version>0.0.1</version>\n  <description>armplan test fixture (robot7, '
                                     'session 7)</description>\n  <maintainer email="none@example.com">armplan'
                                     '</maintainer>\n  <license>Apache-2.0</license>\n</package>\n')
    head = '<?xml version="1.0"?>\n<!-- generated by tests/data/new_robot/make_fixtures.py; SI units -->\n'
    (PKG / "urdf" / "rk6.urdf").write_text(head + '<robot name="rk6">\n' + _link("world", visual=False)
                                           + _joint("world-base", "fixed", "world", "base_link", (0, 0, 0))
                                           + _arm(None) + "</robot>\n")
    track = (_link("track_base", [('<box size="4.2 0.7 0.2"/>', (1.5, 0, 0.1), (0, 0, 0))],
                   (900.0, (1.5, 0, 0.1), (40, 1300, 1300)))
             + _link("carriage", [('<box size="0.95 0.95 0.12"/>', (0, 0, 0.06), (0, 0, 0))],
                     (300.0, (0, 0, 0.06), (25, 25, 45)))
             + _joint("track_joint", "prismatic", "track_base", "carriage", (0, 0, 0.2), axis=(1, 0, 0),
                      lim=(0.0, 3.0, 1.6, 20000))
             + _arm("carriage", (0, 0, 0.12)))
    (PKG / "urdf" / "rk6_track.urdf").write_text(head + '<robot name="rk6_track">\n' + track + "</robot>\n")


def _srdfs() -> None:
    (PKG / "srdf").mkdir(parents=True, exist_ok=True)
    # incomplete on purpose: link_4-link_6 and spindle-link_5 are missing (as in many SRDFs in the wild)
    dis = [("base_link", "link_1", "Adjacent"), ("link_1", "link_2", "Adjacent"), ("link_2", "link_3", "Adjacent"),
           ("link_3", "link_4", "Adjacent"), ("link_4", "link_5", "Adjacent"), ("link_5", "link_6", "Adjacent"),
           ("link_1", "link_3", "Never")]
    for name, base, extra in (("rk6", "base_link", []),
                              ("rk6_track", "track_base", [("track_base", "carriage", "Adjacent"),
                                                           ("carriage", "link_1", "Adjacent")])):
        s = f'<?xml version="1.0"?>\n<robot name="{name}">\n  <group name="manipulator">\n' \
            f'    <chain base_link="{base}" tip_link="tcp"/>\n  </group>\n'
        s += '  <group_state name="home" group="manipulator">\n'
        home = ([("track_joint", 0.5)] if name == "rk6_track" else []) + [
            ("joint_a1", 0), ("joint_a2", -math.pi / 2), ("joint_a3", math.pi / 2), ("joint_a4", 0),
            ("joint_a5", math.pi / 2), ("joint_a6", 0)]
        s += "".join(f'    <joint name="{j}" value="{v:.9g}"/>\n' for j, v in home) + "  </group_state>\n"
        s += "".join(f'  <disable_collisions link1="{a}" link2="{b}" reason="{r}"/>\n' for a, b, r in dis + extra)
        (PKG / "srdf" / f"{name}.srdf").write_text(s + "</robot>\n")


def _quat_z(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def _quat(axis, ang) -> list[float]:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return [float(x) for x in a * math.sin(ang / 2)] + [math.cos(ang / 2)]


def _prim(oid, kind, dims, pos, quat):
    return {"id": oid, "primitives": [{"type": kind, "dimensions": [float(x) for x in dims]}],
            "primitive_poses": [{"position": [float(x) for x in pos], "orientation": [float(x) for x in quat]}]}


def _bracket() -> dict:
    """An inline MoveIt mesh (shape_msgs/Mesh): a small L bracket, closed."""
    m = trimesh.util.concatenate([trimesh.creation.box((0.3, 0.3, 0.04)),
                                  trimesh.creation.box((0.04, 0.3, 0.3)).apply_translation((-0.13, 0, 0.17))])
    return {"vertices": [[float(x) for x in v] for v in m.vertices],
            "triangles": [{"vertex_indices": [int(x) for x in f]} for f in m.faces]}


def _scene(kind: str, rng: np.random.Generator, links: list[str]) -> tuple[dict, list[str]]:
    j = lambda s: float(rng.uniform(-s, s))  # noqa: E731  small seeded jitter, as MotionBenchMaker varies scenes
    objs: list[dict] = []
    if kind == "rk6_cell":
        objs.append(_prim("floor", "box", (4.0, 4.0, 0.05), (0, 0, -0.025), [0, 0, 0, 1]))
        objs.append(_prim("table", "box", (0.9, 1.4, 0.06), (1.55 + j(0.05), j(0.1), 0.55), _quat_z(0.3 + j(0.1))))
        objs.append(_prim("pillar", "cylinder", (2.2, 0.12), (0.3 + j(0.05), -1.35 + j(0.05), 1.1), [0, 0, 0, 1]))
        objs.append(_prim("pipe", "cylinder", (1.6, 0.06), (0.9 + j(0.05), 1.2, 1.9 + j(0.05)),
                          _quat((1, 0.3, 0), math.pi / 2)))
        objs.append(_prim("fence", "box", (0.05, 3.0, 1.8), (-1.5, j(0.1), 0.9), _quat((0.1, 0.2, 1.0), 0.35)))
        objs.append({"id": "fixture", "meshes": [_bracket()],
                     "mesh_poses": [{"position": [1.45 + j(0.05), 0.4 + j(0.05), 0.6],
                                     "orientation": _quat_z(-0.6 + j(0.2))}]})
        acm_objects = ["floor"]
    elif kind == "rk6_shelf":
        objs.append(_prim("floor", "box", (4.0, 4.0, 0.05), (0, 0, -0.025), [0, 0, 0, 1]))
        yaw = j(0.2)
        c, s = math.cos(yaw), math.sin(yaw)
        x0 = 1.75 + j(0.05)
        for k, z in enumerate((0.4, 0.95, 1.5)):
            objs.append(_prim(f"board{k}", "box", (0.5, 1.6, 0.03), (x0, 0.0, z), _quat_z(yaw)))
        for k, y in enumerate((-0.8, 0.8)):
            objs.append(_prim(f"side{k}", "box", (0.5, 0.03, 1.6), (x0 - s * y, c * y, 0.8), _quat_z(yaw)))
        objs.append(_prim("back", "box", (0.03, 1.6, 1.6), (x0 + 0.25 * c, 0.25 * s, 0.8), _quat_z(yaw)))
        objs.append(_prim("box_on_shelf", "box", (0.2, 0.25, 0.18), (x0 - 0.05, 0.3 + j(0.2), 1.05), _quat_z(0.4)))
        objs.append(_prim("can", "cylinder", (0.25, 0.06), (x0 - 0.1, -0.4 + j(0.2), 0.54), [0, 0, 0, 1]))
        acm_objects = ["floor"]
    else:  # track_line: a conveyor beside the track, pillars, a bracket mesh on the conveyor
        objs.append(_prim("floor", "box", (8.0, 5.0, 0.05), (1.5, 0, -0.025), [0, 0, 0, 1]))
        objs.append(_prim("conveyor", "box", (4.0, 0.6, 0.7), (1.5 + j(0.1), 1.45, 0.35), _quat_z(j(0.03))))
        for k, x in enumerate((-0.2, 3.2)):
            objs.append(_prim(f"pillar{k}", "cylinder", (2.6, 0.15), (x, -1.3 + j(0.05), 1.3), [0, 0, 0, 1]))
        objs.append(_prim("gantry", "box", (4.5, 0.2, 0.2), (1.5, 0.0, 2.9 + j(0.05)), _quat((1, 0, 0), 0.2)))
        objs.append({"id": "part", "meshes": [_bracket()],
                     "mesh_poses": [{"position": [1.0 + j(0.3), 1.4, 0.9], "orientation": _quat_z(j(1.0))}]})
        acm_objects = ["floor"]
    n = len(links)
    names = links + acm_objects
    m = len(names)
    vals = [[False] * m for _ in range(m)]
    for i in range(n):  # the robot's base stands on the floor: allowed (a MoveIt cell's usual ACM entry)
        if links[i] in ("base_link", "track_base", "carriage"):
            vals[i][n] = vals[n][i] = True
    for a, b in (("link_5", "spindle"), ("link_1", "link_3")):
        if a in links and b in links:
            ia, ib = links.index(a), links.index(b)
            vals[ia][ib] = vals[ib][ia] = True
    return {"name": "", "robot_model_name": "rk6_track" if kind == "track_line" else "rk6",
            "fixed_frame_transforms": [{"child_frame_id": "world",
                                        "transform": {"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}}],
            "allowed_collision_matrix": {"entry_names": names, "entry_values": vals},
            "world": {"collision_objects": objs}}, acm_objects


def _problems() -> None:
    sys.path.insert(0, str(HERE.parents[2] / "src"))
    from armplan.convert.moveit import convert
    from armplan.problems import make_problem
    from armplan.world import world_from_dict

    urdf = {"rk6": PKG / "urdf" / "rk6.urdf", "rk6_track": PKG / "urdf" / "rk6_track.urdf"}
    srdf = {k: PKG / "srdf" / f"{k}.srdf" for k in urdf}
    for si, kind in enumerate(("rk6_cell", "rk6_shelf", "track_line")):
        robot = "rk6_track" if kind == "track_line" else "rk6"
        from armplan.robot.urdf import load_urdf

        model = load_urdf(urdf[robot], srdf[robot])
        links = list(model.link_names)
        out = HERE / "problems" / kind
        out.mkdir(parents=True, exist_ok=True)
        rng = np.random.default_rng(1000 + si)
        # the robot stands away from the scene origin, turned (the virtual joint of the scene's robot state)
        place = {"translation": [0.2, -0.1, 0.0], "rotation": _quat_z(0.15)} if robot == "rk6" else \
            {"translation": [0.0, 0.0, 0.0], "rotation": [0, 0, 0, 1]}
        k = 0
        tries = 0
        while k < PER_SCENARIO:
            tries += 1
            if tries > 5000:
                raise RuntimeError(f"{kind}: could not place {PER_SCENARIO} valid problems")
            scene, _ = _scene(kind, rng, links)
            scene["robot_state"] = {"joint_state": {"name": list(model.joint_names),
                                                    "position": [0.0] * model.dof},
                                    "multi_dof_joint_state": {"joint_names": ["virtual_joint"],
                                                              "transforms": [place]}}
            q = model.random_configurations(2, int(rng.integers(1 << 31)))
            req = {"group_name": "manipulator", "planner_id": "RRTConnect", "allowed_planning_time": 10,
                   "num_planning_attempts": 1, "max_velocity_scaling_factor": 0, "max_acceleration_scaling_factor": 0,
                   "workspace_parameters": {"min_corner": [-3, -3, -3], "max_corner": [3, 3, 3],
                                            "header": {"frame_id": ""}},
                   "start_state": {"joint_state": {"name": list(model.joint_names),
                                                   "position": [round(float(x), 9) for x in q[0]]}},
                   "goal_constraints": [{"joint_constraints": [
                       {"joint_name": n, "position": round(float(x), 9), "tolerance_above": 0.001,
                        "tolerance_below": 0.001, "weight": 1.0} for n, x in zip(model.joint_names, q[1])]}]}
            w = world_from_dict(convert(scene, req, urdf[robot], srdf[robot]), "probe")
            try:
                p = make_problem(w, space="joint", margin=0.0)
            except Exception:  # start or goal in collision under the model: draw again
                continue
            if p.check_endpoints() is not None:
                continue
            k += 1
            (out / f"scene{k:04d}.yaml").write_text(yaml.safe_dump(scene, sort_keys=False, default_flow_style=None))
            (out / f"request{k:04d}.yaml").write_text(yaml.safe_dump(req, sort_keys=False, default_flow_style=None))
        print(f"{kind}: {PER_SCENARIO} problems ({tries} draws)")


def main() -> None:
    _meshes()
    _urdfs()
    _srdfs()
    _problems()


if __name__ == "__main__":
    main()
