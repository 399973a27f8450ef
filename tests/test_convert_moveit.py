"""armplan convert moveit: MoveIt scenes/requests -> armplan-world/2, checked against python-fcl built from the YAML.

The MotionBenchMaker problems are read straight from the shared tarball (no extraction). The fcl reference
builds each primitive from the scene YAML on its own (fcl.Transform takes the quaternion as [w, x, y, z],
so a wrong [x, y, z, w] reading in the converter would show).
"""
from __future__ import annotations

import copy
import json
import tarfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from armplan.cli import main
from armplan.convert.moveit import convert
from armplan.geometry.shapes import point_obstacle_sd
from armplan.world import world_from_dict

MBM = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "mbm-panda"
if not MBM.exists():
    MBM = Path("/work/shared/benchmarks/mbm-panda")
URDF, SRDF, TAR = MBM / "panda_spherized.urdf", MBM / "panda.srdf", MBM / "problems.tar.bz2"
pytestmark = pytest.mark.skipif(not TAR.exists(), reason="MotionBenchMaker files not present")


def _problem(scenario: str, k: int) -> tuple[str, str]:
    with tarfile.open(TAR) as t:
        base = f"problems/{scenario}_panda"
        return (t.extractfile(f"{base}/scene{k:04d}.yaml").read().decode(),
                t.extractfile(f"{base}/request{k:04d}.yaml").read().decode())


@pytest.mark.parametrize("scenario,k", [("table_under_pick", 1), ("cage", 3), ("bookshelf_small", 7)])
def test_obstacles_match_fcl_built_from_the_yaml(scenario, k):
    fcl = pytest.importorskip("fcl")
    scene, request = _problem(scenario, k)
    w = world_from_dict(convert(scene, request, URDF, SRDF))
    sc = yaml.safe_load(scene)
    objs = []
    for ob in sc["world"]["collision_objects"]:
        for pr, pp in zip(ob["primitives"], ob["primitive_poses"]):
            x, y, z, qw = pp["orientation"]
            tf = fcl.Transform(np.array([qw, x, y, z]), np.array(pp["position"]))
            d = pr["dimensions"]
            g = {"box": lambda: fcl.Box(*d), "cylinder": lambda: fcl.Cylinder(d[1], d[0]),
                 "sphere": lambda: fcl.Sphere(d[0])}[pr["type"]]()
            objs.append(fcl.CollisionObject(g, tf))
    assert len(w.obstacles) == len(objs)
    arr = w.obstacles.shape_arrays()
    rng = np.random.default_rng(k)
    pts = rng.uniform(-1.2, 1.2, (300, 3))
    probe_req = fcl.DistanceRequest()
    for p in pts:
        ours = min(point_obstacle_sd(*p, arr, i) for i in range(len(w.obstacles)))
        ball = fcl.CollisionObject(fcl.Sphere(1e-9), fcl.Transform(np.eye(3), p))
        ref = min(fcl.distance(ball, o, probe_req, fcl.DistanceResult()) for o in objs)
        if ours > 1e-4:
            assert ours == pytest.approx(ref, rel=1e-4, abs=1e-5)
        else:
            assert ref <= 1e-4


def test_joints_group_acm_and_frame():
    scene, request = _problem("table_under_pick", 1)
    d = convert(scene, request, URDF, SRDF)
    rq, sc = yaml.safe_load(request), yaml.safe_load(scene)
    assert d["robot"]["group"] == "panda_arm" and d["frame"] == "base_link" and d["units"] == {"length": "m", "angle": "rad"}
    np.testing.assert_array_equal(d["start"]["joints"], rq["start_state"]["joint_state"]["position"][:7])
    goal = {c["joint_name"]: c["position"] for c in rq["goal_constraints"][0]["joint_constraints"]}
    assert d["goal"]["joints"] == [goal[f"panda_joint{i}"] for i in range(1, 8)]
    acm = sc["allowed_collision_matrix"]
    n = len(acm["entry_names"])
    true_pairs = sum(acm["entry_values"][i][j] for i in range(n) for j in range(i + 1, n))
    assert len(d["allowed_collisions"]) == true_pairs and d["x-moveit"]["ignored_acm"] == []
    assert "frozen" not in d["robot"]  # the spherized Panda has its fingers as fixed joints
    from armplan.robot import world_joint_ends, world_robot

    w = world_from_dict(d)
    m = world_robot(w)
    qs, qg = world_joint_ends(w, m)
    np.testing.assert_array_equal(qs, d["start"]["joints"])
    names = list(m.link_names)
    for a, b in d["allowed_collisions"]:
        if a in names and b in names and a != b:
            assert tuple(sorted((names.index(a), names.index(b)))) in m.allowed_pairs


def _synthetic():
    scene = {"robot_state": {"joint_state": {"name": [f"panda_joint{i}" for i in range(1, 8)], "position": [0.0] * 7},
                             "multi_dof_joint_state": {"joint_names": ["virtual_joint"], "transforms": [
                                 {"translation": [0.5, 0.0, 0.1], "rotation": [0, 0, np.sqrt(0.5), np.sqrt(0.5)]}]}},
             "world": {"collision_objects": [{
                 "id": "rack", "pose": {"position": {"x": 1.0, "y": 0.0, "z": 0.0},
                                        "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                 "primitives": [{"type": "box", "dimensions": [0.1, 0.2, 0.3]}, {"type": 3, "dimensions": [0.4, 0.05]}],
                 "primitive_poses": [{"position": [0, 0, 0.5], "orientation": [0, 0, 0, 1]},
                                     {"position": [0, 0.3, 0], "orientation": [np.sqrt(0.5), 0, 0, np.sqrt(0.5)]}]}]}}
    request = {"group_name": "panda_arm", "start_state": {"joint_state": {"name": [], "position": []}},
               "goal_constraints": [{"joint_constraints": [{"joint_name": f"panda_joint{i}", "position": 0.1 * i}
                                                           for i in range(1, 8)]}]}
    return scene, request


def test_object_pose_and_virtual_joint_compose():
    scene, request = _synthetic()
    d = convert(scene, request, URDF, SRDF)
    box, cyl = d["obstacles"]
    # scene point (1, 0, 0.5); the base sits at (0.5, 0, 0.1) turned 90 deg about z: base = R^T (p - t)
    np.testing.assert_allclose(box["pose"]["position"], [0, -0.5, 0.4], atol=1e-12)
    np.testing.assert_allclose(cyl["pose"]["position"], [0.3, -0.5, -0.1], atol=1e-12)
    assert (cyl["height"], cyl["radius"]) == (0.4, 0.05) and box["id"] == "rack#0"
    w = world_from_dict(d)
    # the cylinder's axis: local z turned 90 deg about scene x, then -90 deg about z into the base frame
    np.testing.assert_allclose(w.obstacles.cyl_rot[0][:, 2], [-1, 0, 0], atol=1e-12)
    assert w.obstacles.n_boxes == 1  # right-angle rotations give an axis-aligned box
    np.testing.assert_allclose(w.obstacles.box_half[0], [0.1, 0.05, 0.15])  # sizes swapped by the 90 deg turn
    assert d["start"]["joints"] == [0.0] * 7  # the request had no state: the scene's


@pytest.mark.parametrize("edit, message", [
    (lambda s, r: s["world"]["collision_objects"][0].__setitem__("meshes", [{"triangles": []}]),
     "scene.world.collision_objects[0].mesh_poses: 0 poses for 1 meshes"),
    (lambda s, r: s["world"]["collision_objects"][0].update(meshes=[{"vertices": [[0, 0, 0]] * 3, "triangles": [
        {"vertex_indices": [0, 1, 3]}]}], mesh_poses=[{"position": [0, 0, 0]}]),
     "scene.world.collision_objects[0].meshes[0].triangles[0].vertex_indices: must be 3 indices into the 3"),
    (lambda s, r: s["world"]["collision_objects"][0]["primitives"][0].__setitem__("type", "torus"),
     "scene.world.collision_objects[0].primitives[0].type: unknown primitive"),
    (lambda s, r: s["world"]["collision_objects"][0].update(planes=[{"coef": [0, 0, 0, 1]}], plane_poses=[{}]),
     "scene.world.collision_objects[0].planes[0].coef: the normal (a, b, c) must not be zero"),
    (lambda s, r: s["robot_state"].__setitem__("attached_collision_objects", [{"link_name": "no_link", "object": {
        "id": "cup", "primitives": [{"type": "sphere", "dimensions": [0.05]}], "primitive_poses": [{}]}}]),
     "scene.robot_state.attached_collision_objects[0].link_name: attached object 'cup': the robot has no link"),
    (lambda s, r: s["robot_state"].__setitem__("attached_collision_objects", [{"link_name": "panda_hand", "object": {
        "id": "sheet", "planes": [{"coef": [0, 0, 1, 0]}], "plane_poses": [{}]}}]),
     "scene.robot_state.attached_collision_objects[0].object.planes[0]: attached object 'sheet': a plane cannot"),
    (lambda s, r: s["world"]["collision_objects"][0]["primitives"][1].__setitem__("dimensions", [0.4]),
     "scene.world.collision_objects[0].primitives[1].dimensions: a cylinder needs 2 numbers"),
    (lambda s, r: s["world"]["collision_objects"][0]["primitive_poses"][0].__setitem__("orientation", [0, 0, 0, 0]),
     "scene.world.collision_objects[0].primitive_poses[0].orientation: must be a non-zero quaternion"),
    (lambda s, r: r["goal_constraints"][0].__setitem__("joint_constraints", []),
     "request.goal_constraints[0].joint_constraints: only joint-space goals are supported"),
    (lambda s, r: r["goal_constraints"][0]["joint_constraints"].pop(),
     "request.goal_constraints[0].joint_constraints: has no joint 'panda_joint7'"),
    (lambda s, r: r.__setitem__("group_name", "hand_group"), "srdf: unknown group 'hand_group'"),
])
def test_errors_name_the_field(edit, message):
    scene, request = _synthetic()
    s, r = copy.deepcopy(scene), copy.deepcopy(request)
    edit(s, r)
    from armplan.errors import ArmplanError

    with pytest.raises(ArmplanError) as e:
        convert(s, r, URDF, SRDF)
    assert str(e.value).startswith(message) or message in str(e.value), str(e.value)
    assert "\n" not in str(e.value)


def test_cli_writes_a_world_that_plans_are_made_from(tmp_path, capsys):
    scene, request = _problem("table_pick", 2)
    (tmp_path / "s.yaml").write_text(scene)
    (tmp_path / "r.yaml").write_text(request)
    out = tmp_path / "w.json"
    code = main(["convert", "moveit", str(tmp_path / "s.yaml"), str(tmp_path / "r.yaml"), "--urdf", str(URDF),
                 "--srdf", str(SRDF), "-o", str(out)])
    assert code == 0 and "wrote" in capsys.readouterr().out
    assert main(["validate", str(out)]) == 0
    assert json.loads(out.read_text())["format"] == "armplan-world/2"
    (tmp_path / "bad.yaml").write_text("world: [1, 2\n")
    assert main(["convert", "moveit", str(tmp_path / "bad.yaml"), str(tmp_path / "r.yaml"), "--urdf", str(URDF),
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not valid YAML" in err[0]


def _mutations(base, rnd, n):
    """``n`` copies of ``base`` with one value replaced by a wrong-typed one or one key removed."""
    vals = [None, True, -1, 0, 1e300, "x", [], {}, [1, 2], [0, 0, 0, 0], {"a": 1}, 10**30, float("nan")]

    def paths(d, p=()):
        yield p
        if isinstance(d, dict):
            for k, v in d.items():
                yield from paths(v, p + (k,))
        elif isinstance(d, list):
            for i, v in enumerate(d):
                yield from paths(v, p + (i,))

    ps = list(paths(base))[1:]
    for _ in range(n):
        d = copy.deepcopy(base)
        p = rnd.choice(ps)
        t = d
        for k in p[:-1]:
            t = t[k]
        if rnd.random() < 0.75:
            t[p[-1]] = rnd.choice(vals)
        elif isinstance(t, dict):
            del t[p[-1]]
        else:
            t.pop(p[-1])
        yield d


def test_mutated_scenes_and_requests_fail_in_one_line(test_size):
    """Every mutated input converts and loads, or is refused with one ArmplanError line, never another error."""
    import random

    from armplan.errors import ArmplanError

    rnd = random.Random(5)
    scene, request = _synthetic()
    n = 150 if test_size == "small" else 3000
    for which, base in (("scene", scene), ("request", request)):
        for d in _mutations(base, rnd, n):
            s, r = (d, request) if which == "scene" else (scene, d)
            try:
                world_from_dict(convert(s, r, URDF, SRDF))
            except ArmplanError as e:
                assert "\n" not in str(e)


def _scene_with(**obj):
    scene, request = _synthetic()
    scene["world"]["collision_objects"] = [dict(id="thing", **obj)]
    return scene, request


def _base_from_scene():
    """The synthetic scene's virtual joint: the base at (0.5, 0, 0.1) turned 90 deg about z; scene -> base."""
    t = np.eye(4)
    t[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    t[:3, 3] = [0.5, 0, 0.1]
    return np.linalg.inv(t)


def test_mesh_objects_convert_to_solid_meshes_matching_fcl():
    fcl = pytest.importorskip("fcl")
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(0.3, 0.2, 0.4))
    pose = {"position": [0.9, 0.2, 0.3], "orientation": [0, 0, np.sin(0.3), np.cos(0.3)]}
    scene, request = _scene_with(meshes=[{"vertices": [{"x": a, "y": b, "z": c} for a, b, c in box.vertices],
                                          "triangles": [{"vertex_indices": [int(i) for i in f]} for f in box.faces]}],
                                 mesh_poses=[pose])
    d = convert(scene, request, URDF, SRDF)
    assert d["obstacles"][0]["type"] == "mesh" and d["obstacles"][0]["id"] == "thing"
    w = world_from_dict(d)
    assert w.obstacles.n_triangles == 12 and len(w.obstacles.solids) == 1
    # fcl reference from the YAML alone: the mesh placed by its pose, then into the base frame
    x, y, z, qw = pose["orientation"]
    tb = _base_from_scene()
    m = fcl.BVHModel()
    m.beginModel(len(box.vertices), len(box.faces))
    m.addSubModel(np.asarray(box.vertices, float), np.asarray(box.faces, np.int32))
    m.endModel()
    r = trimesh.transformations.quaternion_matrix([qw, x, y, z])
    r[:3, 3] = pose["position"]
    t = tb @ r
    obj = fcl.CollisionObject(m, fcl.Transform(t[:3, :3], t[:3, 3]))
    from armplan.geometry.bvh import nearest_point, query_boxes, with_bvh

    arr = with_bvh(w.obstacles.shape_arrays(), *query_boxes(w.obstacles))
    rng = np.random.default_rng(0)
    inside_pts = (np.asarray(box.vertices).mean(0) + rng.uniform(-0.09, 0.09, (20, 3))) @ t[:3, :3].T + t[:3, 3]
    placed = box.copy()
    placed.apply_transform(t)
    pts = rng.uniform(-1.2, 1.2, (200, 3))
    pts[:100] = placed.vertices.mean(0) + rng.uniform(-0.3, 0.3, (100, 3))  # near and inside the part
    inside = placed.contains(pts)
    assert 5 < inside.sum() < 100
    for p, inn in zip(pts, inside):
        ref = fcl.distance(fcl.CollisionObject(fcl.Sphere(1e-9), fcl.Transform(np.eye(3), p)), obj,
                           fcl.DistanceRequest(), fcl.DistanceResult())  # unsigned: the surface
        assert nearest_point(*p, arr) == pytest.approx(-ref if inn else ref, abs=1e-6)
    assert all(nearest_point(*p, arr) < 0 for p in inside_pts)  # a closed mesh: a solid


def test_cone_becomes_its_enclosing_cylinder():
    scene, request = _scene_with(primitives=[{"type": "cone", "dimensions": [0.4, 0.1]}],
                                 primitive_poses=[{"position": [1.0, 0.0, 0.3], "orientation": [0.3, 0.1, 0, 0.95]}])
    d = convert(scene, request, URDF, SRDF)
    o = d["obstacles"][0]
    assert o["type"] == "cylinder" and (o["height"], o["radius"]) == (0.4, 0.1) and "cone" in o["description"]
    w = world_from_dict(d)
    arr = w.obstacles.shape_arrays()
    # points of the cone (SolidPrimitive: centred on its bounding box, tip along +z) lie in the cylinder
    rng = np.random.default_rng(1)
    zz = rng.uniform(-0.2, 0.2, 500)
    rr = rng.uniform(0, 1, 500) * 0.1 * (0.2 - zz) / 0.4
    ph = rng.uniform(0, 2 * np.pi, 500)
    local = np.column_stack([rr * np.cos(ph), rr * np.sin(ph), zz])
    q = np.array(scene["world"]["collision_objects"][0]["primitive_poses"][0]["orientation"])
    from armplan.geometry.shapes import quaternion_matrix

    t = np.eye(4)
    t[:3, :3], t[:3, 3] = quaternion_matrix(q), [1.0, 0.0, 0.3]
    t = _base_from_scene() @ t
    for p in local @ t[:3, :3].T + t[:3, 3]:
        assert point_obstacle_sd(*p, arr, 0) <= 1e-12


@pytest.mark.parametrize("coef", [[0, 0, 1, 0], [0, 0, -2, 0]])
def test_plane_becomes_a_box_behind_it(coef):
    """The floor z = 0 of the scene (the base 0.1 above it), whichever way its normal points: a box whose top
    face is the plane, below it, covering everything within the robot's reach."""
    scene, request = _scene_with(planes=[{"coef": coef}], plane_poses=[{"position": [0, 0, 0]}])
    d = convert(scene, request, URDF, SRDF)
    w = world_from_dict(d)
    arr = w.obstacles.shape_arrays()
    reach = d["bounds"]["upper"][0]
    rng = np.random.default_rng(2)
    pts = rng.uniform(-reach, reach, (2000, 3))
    pts = pts[np.linalg.norm(pts, axis=1) <= reach]
    sd = np.array([point_obstacle_sd(*p, arr, 0) for p in pts])
    below = pts[:, 2] < -0.1  # base frame: the scene's z = 0 is at base z = -0.1
    assert np.all(sd[below] <= 1e-12) and np.all(sd[~below] >= -1e-12)
    assert np.allclose(sd[~below], pts[~below, 2] + 0.1, atol=1e-9)


def test_attached_object_moves_with_its_link():
    yourdfpy = pytest.importorskip("yourdfpy")
    from armplan.robot import world_robot
    from armplan.robot.collision import ArmCollision, capsule_segments

    scene, request = _synthetic()
    scene["robot_state"]["attached_collision_objects"] = [{
        "link_name": "panda_hand", "touch_links": ["panda_leftfinger", "panda_rightfinger"],
        "object": {"id": "cup", "header": {"frame_id": "panda_hand"},
                   "primitives": [{"type": "sphere", "dimensions": [0.04]}, {"type": "box", "dimensions": [0.05, 0.05, 0.1]}],
                   "primitive_poses": [{"position": [0, 0, 0.15]},
                                       {"position": [0.1, 0, 0.1], "orientation": [0, np.sin(0.4), 0, np.cos(0.4)]}]}}]
    d = convert(scene, request, URDF, SRDF)
    assert d["attached"][0]["link"] == "panda_hand" and len(d["attached"][0]["geometry"]) == 2
    w = world_from_dict(d)
    m = world_robot(w)
    k = [i for i, n in enumerate(m.capsules.names) if n.startswith("attached:cup/")]
    assert len(k) >= 2 and "attached:cup" in m.link_names
    # the sphere's centre follows panda_hand, as yourdfpy places the link
    u = yourdfpy.URDF.load(str(URDF), load_meshes=False, build_collision_scene_graph=False)
    q = np.array([0.3, -0.4, 0.2, -1.9, 0.1, 1.6, 0.5])
    u.update_cfg(dict(zip(m.joint_names, q)))
    hand = u.get_transform("panda_hand", u.base_link)
    a, b = capsule_segments(m, q, "base_link")
    np.testing.assert_allclose(a[k[0]], hand[:3, :3] @ [0, 0, 0.15] + hand[:3, 3], atol=1e-9)
    assert m.capsules.radius[k[0]] == pytest.approx(0.04)
    # an obstacle where the cup is: colliding with it, free without it
    from armplan.geometry.obstacles import Obstacles

    c = a[k[0]]
    obs = Obstacles(3, c[None] + [0, 0, 0.0], np.array([0.01]), np.zeros((0, 3)), np.zeros((0, 3)))
    bare = world_robot(world_from_dict({**d, "attached": []}))
    assert not ArmCollision(m, obs, margin=0.0).free(q) and ArmCollision(bare, obs, margin=0.0).free(q)
