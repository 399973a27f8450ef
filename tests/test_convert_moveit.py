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
     "scene.world.collision_objects[0].meshes: meshes are not supported yet"),
    (lambda s, r: s["world"]["collision_objects"][0]["primitives"][0].__setitem__("type", "cone"),
     "scene.world.collision_objects[0].primitives[0].type: cones are not supported yet"),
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
