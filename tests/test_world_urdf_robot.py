"""A URDF robot without an SRDF, given in a world file, as a new user brings one (units: the world file's mm/deg).

Found by trying it: a UR5 world with joint-space ends failed inside the FANUC-type analytic IK (the free-ends
search of the cycle-time preset ran the closed-form branches on a chain they do not fit), and the UR5's
base/shoulder pair, which touches in every configuration, refused every start. These tests hold the fixes:
no analytic IK where it does not apply, the always-in-contact pairs left unchecked and reported, and a
colliding joint-space end named by link and obstacle.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from armplan.problems import make_problem
from armplan.world import load_world

from cli_helpers import one_error_line, run_cli, without_compile_notice

UR5 = Path(__file__).parent / "robot" / "data" / "ur5_dh.urdf"


def _world(tmp_path: Path, table_z: float = -60.0, acm: bool = True, **extra) -> Path:
    w = {"format": "armplan-world/2", "name": "ur5-table", "units": {"length": "mm", "angle": "deg"},
         "robot": {"urdf": str(UR5)},
         "bounds": {"lower": [-1000, -1000, -100], "upper": [1000, 1000, 1200]},
         "start": {"joints": [0, -90, 90, -90, -90, 0]},
         "goal": {"joints": [120, -60, 60, -90, -90, 0]},
         "obstacles": [{"type": "box", "id": "table", "center": [0, 0, table_z], "size": [1500, 1500, 40]},
                       {"type": "cylinder", "pose": {"position": [300, 300, 300]}, "radius": 60, "height": 600},
                       {"type": "sphere", "center": [-200, 400, 400], "radius": 100}]}
    if acm:
        w["allowed_collisions"] = [["base_link", "table"]]  # the robot stands on the table
    for k, v in extra.items():
        if k.startswith("robot."):
            w["robot"][k[6:]] = v
        else:
            w[k] = v
    p = tmp_path / "ur5.json"
    p.write_text(json.dumps(w))
    return p


def test_always_in_contact_pair_is_left_unchecked_and_reported(tmp_path):
    # Hand-derived: the base cylinder (r 0.075 m) fills z = 0 .. 0.08 m; link2's sphere (r 0.06 m) sits on the
    # joint-1 axis at z = 0.089159 m (joint 2's origin, D-H d1) whatever the joints do, 0.009 m above the
    # cylinder's top: the two overlap in every configuration, and no other pair can (the rest move apart).
    model = make_problem(load_world(_world(tmp_path)), preset="cycle-time").robot
    assert model.sources["self_collision_added"].startswith("base_link-link2 (")
    names = model.link_names
    assert (names.index("base_link"), names.index("link2")) in model.allowed_pairs


def test_plan_a_urdf_robot_with_joint_ends(tmp_path, capsys):
    code, out, err = run_cli(capsys, "plan", str(_world(tmp_path)), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["success"] and d["joint_names"] == [f"joint{k}" for k in range(1, 7)]
    assert d["self_collision_added"].startswith("base_link-link2")
    q = np.asarray(d["joint_path"])  # rad
    assert q.shape[1] == 6 and np.allclose(q[0], np.radians([0, -90, 90, -90, -90, 0]), atol=1e-9)
    assert "self-collision pairs left unchecked: base_link-link2" in without_compile_notice(err)


def test_plan_a_urdf_robot_with_a_cartesian_goal(tmp_path, capsys):
    # free ends on a chain without closed-form IK: the numeric IK's configuration is the end
    code, out, err = run_cli(capsys, "plan", str(_world(tmp_path, goal={"position": [300, -400, 300]})), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["success"]
    assert np.allclose(d["path"][-1], [300, -400, 300], atol=1e-3)


def test_colliding_joint_start_names_the_link_and_the_obstacle(tmp_path, capsys):
    code, out, err = run_cli(capsys, "plan", str(_world(tmp_path, acm=False)))
    assert code == 1
    assert "invalid-start" in out and "start_q: the arm collides" in out
    assert "nearest: link 'base_link' and world.obstacles[0] (box, id 'table')" in out


def test_sampling_off_reports_the_self_pair(tmp_path, capsys):
    code, out, _ = run_cli(capsys, "plan", str(_world(tmp_path, **{"robot.self_collision_samples": 0})))
    assert code == 1
    assert "nearest: links 'base_link' and 'link2' (self-collision)" in out


@pytest.mark.parametrize("bad", [-1, 2.5, True, "many", 10 ** 6])
def test_bad_sample_count_is_one_line(tmp_path, capsys, bad):
    code, _, err = run_cli(capsys, "plan", str(_world(tmp_path, **{"robot.self_collision_samples": bad})))
    assert code == 2
    assert "world.robot.self_collision_samples" in one_error_line(without_compile_notice(err))


def test_cylinder_by_center_is_the_cylinder_by_pose(tmp_path, capsys):
    # a post: `center` alone means the axis is the frame's z, as a box's `center` means axis-aligned
    w = json.loads(_world(tmp_path).read_text())
    by_pose = load_world(_world(tmp_path)).obstacles
    w["obstacles"][1] = {"type": "cylinder", "center": [300, 300, 300], "radius": 60, "height": 600}
    p = tmp_path / "c.json"
    p.write_text(json.dumps(w))
    by_center = load_world(p).obstacles
    for f in ("cyl_centers", "cyl_rot", "cyl_radius", "cyl_half"):
        assert np.array_equal(getattr(by_pose, f), getattr(by_center, f))
    w["obstacles"][1] = {"type": "cylinder", "radius": 60, "height": 600}
    p.write_text(json.dumps(w))
    code, _, err = run_cli(capsys, "validate", str(p))
    assert code == 2 and "world.obstacles[1]" in one_error_line(err)
