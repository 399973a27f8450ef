"""Arm worlds through the CLI: joint path, clearance, trajectory, exports read back."""
from __future__ import annotations

import json

import numpy as np
import pytest

from armplan.cli import main
from armplan.robot import load_robot
from armplan.robot.kinematics import fk

ARM_KEYS = {"joint_path", "joint_names", "clearance_mm", "robot", "margin_mm", "trajectory", "flange_clearance_mm"}


@pytest.fixture(scope="module")
def arm_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("arm")
    out = d / "plan.json"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["plan", "arm-seed", "--iterations", "150", "--json", "--plot", str(d / "arm.png")])
    out.write_text(buf.getvalue())
    return code, json.loads(buf.getvalue()), out, d


def test_arm_json_keys_and_joint_path(arm_plan):
    code, d, _, folder = arm_plan
    assert code == 0 and d["success"], d["message"]
    assert ARM_KEYS <= set(d) and d["robot"] == "fanuc_r2000ic_165f"
    model = load_robot(d["robot"])
    q = np.array(d["joint_path"])
    assert q.shape[1] == 6 and len(q) == d["nodes"]
    flange = fk(model, q, "fanuc_world")[:, 6, :3, 3] * 1e3  # mm, the world's units
    np.testing.assert_allclose(flange, np.array(d["path"]), atol=1e-6)
    np.testing.assert_allclose(flange[0], [-500, 1200, 600], atol=1e-6)
    np.testing.assert_allclose(flange[-1], [300, 200, 2500], atol=1e-6)
    assert model.within_limits(q).all()
    assert d["clearance_mm"] >= d["margin_mm"]  # clearance is to the bare capsules
    assert (folder / "arm.png").stat().st_size > 10_000


def test_trajectory_at_rest_sampled_and_within_limits(arm_plan):
    _, d, _, _ = arm_plan
    tr = d["trajectory"]
    t, q, qd, qdd, tau = (np.array(tr[k]) for k in ("t", "q", "qd", "qdd", "tau"))
    assert np.all(np.diff(t) <= 0.01 + 1e-12) and t[0] == 0.0
    assert q.shape == qd.shape == qdd.shape == tau.shape == (len(t), 6)
    np.testing.assert_allclose(q[0], d["joint_path"][0], atol=1e-9)
    np.testing.assert_allclose(q[-1], d["joint_path"][-1], atol=1e-9)
    for a in (qd, qdd):
        np.testing.assert_allclose(a[[0, -1]], 0.0, atol=1e-9)
    model = load_robot(d["robot"])
    assert np.all(np.abs(qd) <= model.velocity * (1 + 1e-9))
    assert np.all(np.abs(qdd) <= model.acceleration * (1 + 1e-9))
    assert model.within_limits(q, tol=1e-9).all()
    # velocities are the derivative of the positions (central differences on the 10 ms grid)
    dt = t[1] - t[0]
    np.testing.assert_allclose((q[2:] - q[:-2]) / (2 * dt), qd[1:-1], atol=5e-3)
    # holding the 165 kg payload costs real torque on J2/J3 (not a zero-filled field)
    assert np.abs(tau[:, 1]).max() > 500
    assert tr["actuators"]["violations"] == []


def test_exports_read_back(arm_plan, capsys):
    from armplan.export import parse_ls, read_csv

    _, d, plan, folder = arm_plan
    for fmt, name in (("ls", "P.LS"), ("csv", "p.csv"), ("ros-json", "p.json")):
        assert main(["export", str(plan), "--format", fmt, "-o", str(folder / name)]) == 0
    tr = d["trajectory"]
    # .LS: the execution's waypoints (rad after reading; the file holds degrees, 3 decimals), FINE at its stops
    prog = parse_ls((folder / "P.LS").read_text())
    np.testing.assert_allclose(prog.points, np.array(tr["waypoints"]), atol=np.radians(0.0005) + 1e-12)
    assert prog.terms == ["FINE" if c == 0 else f"CNT{c}" for c in tr["cnt"]]
    assert f"armplan {d['world']}" in prog.remarks and f"margin {d['margin_mm']:.1f} mm" in prog.remarks
    np.testing.assert_allclose(prog.points[[0, -1]], np.array(d["joint_path"])[[0, -1]], atol=np.radians(0.0005))
    csv = read_csv((folder / "p.csv").read_text())
    np.testing.assert_allclose(csv["q"], tr["q"], atol=1e-10)
    ros = json.loads((folder / "p.json").read_text())
    assert ros["joint_names"] == d["joint_names"] == tr["joint_names"]
    pts = ros["points"]
    q0 = np.array(d["joint_path"][0])
    np.testing.assert_allclose(pts[0]["positions"][2], q0[1] + q0[2], atol=1e-9)  # URDF j3 = J2 + J3
    last = pts[-1]["time_from_start"]
    assert last["sec"] + last["nanosec"] * 1e-9 == pytest.approx(tr["t"][-1], abs=1e-6)
    names = "joint_1,joint_2,joint_3,joint_4,joint_5,joint_6"
    assert main(["export", str(plan), "--format", "ros-json", "-o", str(folder / "n.json"), "--joint-names",
                 names]) == 0
    assert json.loads((folder / "n.json").read_text())["joint_names"] == names.split(",")
    capsys.readouterr()
    assert main(["export", str(plan), "--format", "ros-json", "-o", str(folder / "n.json"), "--joint-names",
                 "a,b"]) == 2
    assert "--joint-names: must be 6 names (the robot's joints)" in capsys.readouterr().err


def test_export_needs_a_trajectory(tmp_path, capsys):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"world": "arm-seed", "success": False, "trajectory": None}))
    assert main(["export", str(f), "--format", "ls", "-o", str(tmp_path / "x.ls")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trajectory: missing (the plan failed)" in err
    f.write_text("{not json")
    assert main(["export", str(f), "--format", "ls", "-o", str(tmp_path / "x.ls")]) == 2
    assert "not valid JSON" in capsys.readouterr().err


def test_unreachable_goal_says_why(tmp_path, capsys):
    w = json.loads(open(__import__("armplan").world.__file__.replace("world.py", "worlds/arm-seed.json")).read())
    w["goal"] = [2400, 0, 2900]  # inside the bounds, beyond the arm's reach
    w["obstacles"] = []
    f = tmp_path / "far.json"
    f.write_text(json.dumps(w))
    code = main(["plan", str(f), "--json", "--iterations", "5"])
    d = json.loads(capsys.readouterr().out)
    assert code == 1 and d["success"] is False and d["path"] is None and d["joint_path"] is None
    assert d["status"] == "invalid-goal" and "reach" in d["message"]


def test_dual_loop_flag_only_for_arm_worlds(capsys):
    assert main(["plan", "2d-dense", "--dual-loop"]) == 2
    assert "--dual-loop: only for arm worlds" in capsys.readouterr().err


def test_plan_takes_joint_names_and_the_ros_export_follows(tmp_path, capsys):
    """``armplan plan --joint-names``: the motion carries the names, the ROS export uses them by default;
    a bad list or a point world is one line naming the option, exit 2."""
    import contextlib
    import io

    names = "j_a,j_b,j_c,j_d,j_e,j_f"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["plan", "arm-seed", "--json", "--joint-names", names]) == 0
    d = json.loads(buf.getvalue())
    assert d["trajectory"]["joint_names"] == names.split(",")
    assert d["joint_names"] != names.split(",")  # the robot's own names stay the robot's
    plan = tmp_path / "plan.json"
    plan.write_text(buf.getvalue())
    assert main(["export", str(plan), "--format", "ros-json", "-o", str(tmp_path / "r.json")]) == 0
    assert json.loads((tmp_path / "r.json").read_text())["joint_names"] == names.split(",")
    capsys.readouterr()
    for argv in (["plan", "arm-seed", "--joint-names", "a,b,c,d,e,e"], ["plan", "2d-dense", "--joint-names", names]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and "--joint-names" in err, err
