"""armplan-world/2: the shipped JSON Schema, one-line errors naming the field, units, poses, robots, ends."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from armplan.errors import WorldError
from armplan.geometry.shapes import quaternion_matrix
from armplan.world import load_world, world_from_dict
from armplan.world_v2 import schema

HERE = Path(__file__).resolve().parent
MBM = HERE.parents[2] / "shared" / "benchmarks" / "mbm-panda"
if not MBM.exists():
    MBM = Path("/work/shared/benchmarks/mbm-panda")
needs_panda = pytest.mark.skipif(not (MBM / "panda_spherized.urdf").exists(), reason="Panda files not present")

BASE = {
    "format": "armplan-world/2", "name": "t", "units": {"length": "mm", "angle": "deg"},
    "bounds": {"lower": [-2000, -2000, -500], "upper": [3000, 2000, 2500]},
    "robot": "fanuc_r2000ic_165f",
    "start": {"joints": [0, 0, 0, 0, -90, 0]}, "goal": [1500, -800, 600],
    "obstacles": [
        {"type": "box", "id": "table", "size": [800, 600, 40],
         "pose": {"position": [1500, 0, -200], "orientation": [0, 0, 0.3826834, 0.9238795]}},
        {"type": "cylinder", "id": "post", "height": 1000, "radius": 60, "pose": {"position": [1200, 900, 0]}},
        {"type": "capsule", "radius": 50, "p0": [900, -900, 300], "p1": [900, -900, 900]},
        {"type": "sphere", "center": [2000, 1000, 1500], "radius": 100},
        {"type": "box", "center": [0, -1500, 0], "size": [100, 200, 300]},
    ],
}


def _mut(fn):
    d = copy.deepcopy(BASE)
    fn(d)
    return d


def test_schema_is_valid_draft_2020_12_and_accepts_the_examples():
    jsonschema.Draft202012Validator.check_schema(schema())
    jsonschema.validate(BASE, schema())
    from importlib import resources

    jsonschema.validate(json.loads((resources.files("armplan") / "worlds" / "arm-cell.json").read_text()), schema())


def test_loads_units_poses_and_kinds():
    w = world_from_dict(BASE)
    o = w.obstacles
    assert o.counts() == (1, 1, 1, 1, 1, 0) and len(o) == 5
    assert w.format == "armplan-world/2" and w.start is None and w.start_joints is not None
    np.testing.assert_allclose(w.goal, [1.5, -0.8, 0.6])
    np.testing.assert_allclose(o.obox_centers[0], [1.5, 0, -0.2])
    np.testing.assert_allclose(o.obox_half[0], [0.4, 0.3, 0.02])
    np.testing.assert_allclose(o.obox_rot[0], quaternion_matrix([0, 0, 0.3826834, 0.9238795]))
    np.testing.assert_allclose([o.cyl_radius[0], o.cyl_half[0]], [0.06, 0.5])
    np.testing.assert_allclose(o.cap_p0[0], [0.9, -0.9, 0.3])
    # ids and file indices follow the global order (spheres, boxes, oriented boxes, cylinders, capsules)
    assert w.obstacle_order == (3, 4, 0, 1, 2) and w.obstacle_ids == ("", "", "table", "post", "")
    q = w.start_joints.si(["J1", "J2", "J3", "J4", "J5", "J6"], np.zeros(6, bool))
    np.testing.assert_allclose(q, np.radians([0, 0, 0, 0, -90, 0]))


def test_right_angle_rotations_become_axis_aligned_boxes():
    d = _mut(lambda d: d["obstacles"].__setitem__(0, {"type": "box", "size": [800, 600, 40], "pose": {
        "position": [1500, 0, -200], "orientation": [0, 0, np.sqrt(0.5), np.sqrt(0.5)]}}))
    o = world_from_dict(d).obstacles
    assert o.n_oboxes == 0 and o.n_boxes == 2
    np.testing.assert_allclose(o.box_half[0], [0.3, 0.4, 0.02], atol=1e-12)  # sizes swap under 90 deg about z


def test_v1_files_read_unchanged():
    for name in ("arm-seed", "arm-workcell", "2d-dense"):
        w = load_world(name)
        assert w.format == "armplan-world/1" and not w.obstacles.has_shapes and w.start is not None


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["obstacles"][0]["pose"].__setitem__("orientation", [0, 0, 1]),
     "world.obstacles[0].pose.orientation: must have 4 numbers [x, y, z, w]"),
    (lambda d: d["obstacles"][0]["pose"].__setitem__("orientation", [0, 0, 0, 0]),
     "world.obstacles[0].pose.orientation: must be a non-zero quaternion"),
    (lambda d: d["obstacles"][1].pop("radius"), "world.obstacles[1].radius: missing required key"),
    (lambda d: d["obstacles"][1].__setitem__("radus", 3), "world.obstacles[1]: unknown key 'radus' (did you mean 'radius'?)"),
    (lambda d: d["obstacles"][2].__setitem__("type", "cylnder"), "world.obstacles[2].type: unknown value \"cylnder\""),
    (lambda d: d["obstacles"][3].pop("center"), "world.obstacles[3]: give exactly one of 'center' or 'pose'"),
    (lambda d: d["obstacles"][0].__setitem__("size", [1, -2, 3]), "world.obstacles[0].size[1]: must be > 0"),
    (lambda d: d["obstacles"][1].__setitem__("height", 1e12), "world.obstacles[1].height: must be at most 1e+09"),
    (lambda d: d["obstacles"][0]["pose"].__setitem__("position", [0, 0, "a"]),
     "world.obstacles[0].pose.position[2]: must be a number"),
    (lambda d: d.__setitem__("start", {"joint": [1]}), "world.start: must be a point"),
    (lambda d: d.__setitem__("start", {"joints": [1, "a"]}), "world.start.joints[1]: must be a number"),
    (lambda d: d["units"].__setitem__("angle", "grad"), "world.units.angle: unknown value \"grad\" (did you mean 'rad'?)"),
    (lambda d: d.pop("units"), "world.units: missing required key"),
    (lambda d: d["units"].__setitem__("length", "unit"), "world.units.length: an arm world needs physical units"),
    (lambda d: d.__setitem__("goal", [1200, 900, 100]), "world.goal: (1200, 900, 100) lies inside obstacle 1 (cylinder 'post')"),
    (lambda d: d.__setitem__("goal", [9000, 0, 0]), "world.goal: (9000, 0, 0) lies outside the bounds"),
    (lambda d: d.__setitem__("robot", {"urdf": "nope.urdf"}), "world.robot.urdf: file not found"),
    (lambda d: d.__setitem__("foo", 1), "world: unknown key 'foo'"),
    (lambda d: d.__setitem__("tool", 5), "world.tool: must be the path of an armplan-tool/1 file"),
    (lambda d: d.__setitem__("tool_frame", {"number": 11}), "world.tool_frame.number: must be an integer 0..10"),
    (lambda d: d["bounds"].__setitem__("lower", [0, 0, 5000]), "world.bounds: lower[2] = 5000 must be < upper[2]"),
    (lambda d: d.__setitem__("allowed_collisions", [["a"]]), "world.allowed_collisions[0]: must have 2 entries"),
])
def test_errors_name_the_field(mutate, message):
    with pytest.raises(WorldError) as e:
        world_from_dict(_mut(mutate))
    assert str(e.value).startswith(message), str(e.value)
    assert "\n" not in str(e.value)


def test_point_worlds_refuse_the_arm_only_kinds():
    d = {"format": "armplan-world/2", "name": "p", "units": {"length": "unit", "angle": "rad"},
         "bounds": {"lower": [0, 0, 0], "upper": [10, 10, 10]}, "start": [1, 1, 1], "goal": [9, 9, 9],
         "obstacles": [{"type": "sphere", "center": [5, 5, 5], "radius": 1},
                       {"type": "cylinder", "height": 2, "radius": 1, "pose": {"position": [2, 7, 5]}}]}
    with pytest.raises(WorldError, match=r"world.obstacles\[1\].type: cylinder obstacles are supported in arm worlds"):
        world_from_dict(d)
    d["obstacles"].pop()
    w = world_from_dict(d)  # a v2 point world with spheres and boxes plans like a v1 one
    from armplan.problems import make_problem

    assert make_problem(w).validate(np.array([[1, 1, 1], [1, 9, 1], [9, 9, 9.0]])).valid
    with pytest.raises(WorldError, match=r"world.start.joints: joint-space ends need a robot"):
        world_from_dict({**d, "start": {"joints": [0, 0, 0]}})


def test_joint_ends_checked_against_the_robot(tmp_path):
    from armplan.robot import world_joint_ends, world_robot

    w = world_from_dict(BASE)
    m = world_robot(w)
    qs, qg = world_joint_ends(w, m)
    assert qg is None and np.allclose(qs, np.radians([0, 0, 0, 0, -90, 0]))
    for mut, msg in [
        (lambda d: d.__setitem__("start", {"joints": [0, 0, 0, 0, -90]}), "world.start.joints: has 5 values, the robot has 6"),
        (lambda d: d.__setitem__("start", {"joints": [400, 0, 0, 0, 0, 0]}), "world.start.joints: joint J1 = 6.98"),
        (lambda d: d.__setitem__("start", {"joints": {"J1": 0, "J9": 0}}), "world.start.joints.J9: not a joint of the robot"),
        (lambda d: d.__setitem__("start", {"joints": {"J1": 0}}), "world.start.joints: missing joint 'J2'"),
    ]:
        wb = world_from_dict(_mut(mut))
        with pytest.raises(WorldError) as e:
            world_joint_ends(wb, world_robot(wb))
        assert str(e.value).startswith(msg), str(e.value)


def test_relative_paths_tool_file_and_cli(tmp_path, capsys):
    from armplan.cli import main
    from armplan.robot import world_robot

    tool = {"format": "armplan-tool/1", "name": "g", "tcp": {"xyz": [0.3, 0, 0]}, "mass": 10.0,
            "geometry": [{"capsule": {"p0": [0, 0, 0], "p1": [0.2, 0, 0], "radius": 0.05}}]}
    (tmp_path / "tools").mkdir()
    (tmp_path / "tools" / "g.json").write_text(json.dumps(tool))
    d = _mut(lambda d: d.__setitem__("tool", "tools/g.json"))
    (tmp_path / "w.json").write_text(json.dumps(d))
    w = load_world(str(tmp_path / "w.json"))
    assert w.tool_spec == str((tmp_path / "tools" / "g.json").resolve())
    m = world_robot(w)
    assert len(m.capsules) == len(world_robot(world_from_dict(BASE)).capsules) + 1
    assert main(["validate", str(tmp_path / "w.json")]) == 0
    tool["mass"] = -1
    (tmp_path / "tools" / "g.json").write_text(json.dumps(tool))
    assert main(["validate", str(tmp_path / "w.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mass" in err[0]


@needs_panda
def test_urdf_robot_srdf_and_allowed_collisions(tmp_path):
    from armplan.robot import world_joint_ends, world_robot

    d = {"format": "armplan-world/2", "name": "panda", "units": {"length": "m", "angle": "rad"},
         "bounds": {"lower": [-1.5, -1.5, -0.5], "upper": [1.5, 1.5, 1.8]},
         "robot": {"urdf": str(MBM / "panda_spherized.urdf"), "srdf": str(MBM / "panda.srdf"), "group": "panda_arm",
                   "frozen": {"panda_finger_joint1": 0.04}},
         "frame": "base_link",
         "start": {"joints": [0, 0, 0, -1.5, 0, 1.5, 0.7]},
         "goal": {"joints": {f"panda_joint{i + 1}": v for i, v in enumerate([1, 0.3, 0, -2, 0, 2, 0.7])}},
         "obstacles": [{"type": "cylinder", "height": 0.3, "radius": 0.05, "pose": {"position": [0.5, 0.5, 0.2]}}]}
    w = world_from_dict(d)
    m = world_robot(w)
    assert m.dof == 7 and m.joint_names[0] == "panda_joint1"
    qs, qg = world_joint_ends(w, m)
    np.testing.assert_allclose(qg, [1, 0.3, 0, -2, 0, 2, 0.7])
    names = list(m.link_names)
    a, b = "panda_link1", "panda_link5"
    pair = tuple(sorted((names.index(a), names.index(b))))
    assert pair not in m.allowed_pairs
    m2 = world_robot(world_from_dict({**d, "allowed_collisions": [[a, b]]}))
    assert pair in m2.allowed_pairs and m.allowed_pairs < m2.allowed_pairs
    with pytest.raises(WorldError, match=r"world.allowed_collisions\[0\]\[1\]: 'panda_lnk5' is not a collision link"):
        world_robot(world_from_dict({**d, "allowed_collisions": [[a, "panda_lnk5"]]}))


def test_bundled_example_plans_from_its_joint_start():
    from armplan.problems import make_problem

    w = load_world("arm-cell")
    pr = make_problem(w, space="joint")
    assert np.allclose(pr.start, np.radians([0, 0, 0, 0, -90, 0]))
    with pytest.raises(Exception, match="space: world 'arm-cell' gives its start or goal as joint configurations"):
        make_problem(w, space="cartesian")
    # free ends (the cycle-time preset) keep a joint-given end: that configuration only
    pf = make_problem(w, space="joint", ends="free")
    sets = pf.end_sets(n_orientations=16)
    assert len(sets[0]) == 1 and np.allclose(sets[0][0], np.radians([0, 0, 0, 0, -90, 0]))
    other = sets[1][-1]
    q0 = pf.start + np.radians([1, 0, 0, 0, 0, 0])
    assert "does not start at the start" in pf.validate(np.stack([q0, other])).reason


def test_plots_draw_every_kind_and_joint_space_ends(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from armplan.viz.world import draw_world

    w = world_from_dict(BASE)
    fig = plt.figure()
    ax = fig.add_subplot(111, projection="3d")
    n0 = len(ax.collections)
    draw_world(ax, w, {}, ends=(None, w.goal))  # the start is a configuration: no marker, no error
    # sphere + box + oriented box (faces) + cylinder (mantle + 2 caps) + capsule (2 end balls + mantle)
    assert len(ax.collections) - n0 >= 8
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "goal" in labels and "start" not in labels
    fig.savefig(tmp_path / "w.png")
    plt.close(fig)


def test_mutated_worlds_fail_in_one_line(test_size):
    """Every mutated v2 world loads, or is refused with one WorldError line naming a field, never another error."""
    import random

    import sys

    sys.path.insert(0, str(HERE))
    from test_convert_moveit import _mutations

    rnd = random.Random(11)
    for d in _mutations(BASE, rnd, 300 if test_size == "small" else 5000):
        try:
            world_from_dict(d)
        except WorldError as e:
            assert "\n" not in str(e) and str(e).startswith("world")
