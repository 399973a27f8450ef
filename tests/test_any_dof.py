"""Plan -> execute -> exports for robots that are not the bundled 6-axis FANUC (issue 10 "any robot").

The robots: a UR5 from its URDF (tests/robot/data/ur5_dh.urdf, 6 joints, URDF joint convention) and the
7-joint Franka Panda of the MotionBenchMaker set (converted with ``armplan convert moveit``). The references
are independent of the code under test: the dense sampled clearance check of :mod:`armplan.bench.mbm`
(exact clearance every 2 mrad along every joint line) for the planner's paths and the executed samples,
pinocchio's RNEA on the same URDF for the torques, the plan's own joint values for the ROS positions (URDF
robots: identity joint_map) and robot.dynamics' FANUC conversions for the bundled FANUC.
"""
from __future__ import annotations

import contextlib
import io
import json
import re
import tarfile
from pathlib import Path

import numpy as np
import pytest

from armplan import planners
from armplan.bench.mbm import dense_check
from armplan.cli import main
from armplan.convert.moveit import convert
from armplan.export import parse_ls, read_csv, to_ls, to_ros_json
from armplan.problems import JointProblem, make_problem
from armplan.trajectory import Execution, execute
from armplan.trajectory.execution import CONVENTION
from armplan.trajectory.limits import model_limits
from armplan.world import load_world, world_from_dict

from cli_helpers import one_error_line, run_cli

UR5 = Path(__file__).parent / "robot" / "data" / "ur5_dh.urdf"
MBM = Path("/work/shared/benchmarks/mbm-panda")
URDF, SRDF, TAR = MBM / "panda_spherized.urdf", MBM / "panda.srdf", MBM / "problems.tar.bz2"
needs_panda = pytest.mark.skipif(not TAR.exists(), reason="MotionBenchMaker files not present")


def panda_world(scenario: str = "box", k: int = 1) -> dict:
    """The armplan-world/2 dict of one MotionBenchMaker problem (7-dof Panda, joint-space ends)."""
    with tarfile.open(TAR) as t:
        base = f"problems/{scenario}_panda"
        scene, request = (t.extractfile(f"{base}/{n}{k:04d}.yaml").read().decode() for n in ("scene", "request"))
    return convert(scene, request, URDF, SRDF)


def ur5_world() -> dict:
    """A UR5 on a table with a pillar and a ball, joint-space ends (mm, deg), as tests/test_world_urdf_robot.py."""
    return {"format": "armplan-world/2", "name": "ur5-table", "units": {"length": "mm", "angle": "deg"},
            "robot": {"urdf": str(UR5)},
            "bounds": {"lower": [-1000, -1000, -100], "upper": [1000, 1000, 1200]},
            "start": {"joints": [0, -90, 90, -90, -90, 0]},
            "goal": {"joints": [120, -60, 60, -90, -90, 0]},
            "obstacles": [{"type": "box", "id": "table", "center": [0, 0, -60], "size": [1500, 1500, 40]},
                          {"type": "cylinder", "pose": {"position": [300, 300, 300]}, "radius": 60, "height": 600},
                          {"type": "sphere", "center": [-200, 400, 400], "radius": 100}],
            "allowed_collisions": [["base_link", "table"]]}


def _cycle_time_plan(world: dict, seed: int = 0, **kw):
    problem = make_problem(world_from_dict(world), preset="cycle-time", **kw)
    result = planners.get("cycle_time").solve(problem, rng=seed)
    return problem, result


def test_cycle_time_plans_a_urdf_robot_collision_free():
    # the default arm planner on a 6-joint URDF robot: a path, joining the given joint-space ends, that the
    # independent dense check accepts (the 7-joint Panda: test_panda_plan_and_exports_through_the_cli)
    problem, result = _cycle_time_plan(ur5_world())
    assert result.success, result.message
    q = np.asarray(result.joint_path)
    assert q.shape[1] == 6 == problem.robot.dof
    jp = problem if isinstance(problem, JointProblem) else JointProblem(problem)  # joint-space ends: already one
    ok, cmin, why = dense_check(jp, q)
    assert ok, why


# -- the CLI pipeline: convert -> plan (default planner) -> exports, and exports of the saved JSON --------------

def _write(tmp_path: Path, world: dict, name: str) -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(world))
    return p


@pytest.fixture(scope="module")
def panda_cli(tmp_path_factory):
    """``armplan convert moveit`` of MBM box #1, then ``armplan plan --json --set margin=0`` with the default
    planner, once per module (about 3 s CPU): the folder, the world file and the plan's JSON."""
    d = tmp_path_factory.mktemp("panda")
    with tarfile.open(TAR) as t:
        for n in ("scene", "request"):
            (d / f"{n}.yaml").write_bytes(t.extractfile(f"problems/box_panda/{n}0001.yaml").read())
    w = d / "w.json"
    assert main(["convert", "moveit", str(d / "scene.yaml"), str(d / "request.yaml"), "--urdf", str(URDF),
                 "--srdf", str(SRDF), "-o", str(w)]) == 0
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["plan", str(w), "--json", "--set", "margin=0"]) == 0
    plan = json.loads(buf.getvalue())
    assert plan["success"] and plan["planner"] == "cycle_time"
    return d, w, plan


def _plan_json(capsys, world: Path, *extra: str) -> dict:
    code, out, err = run_cli(capsys, "plan", str(world), "--json", *extra)
    assert code == 0, err
    d = json.loads(out)
    assert d["success"] and d["planner"] == "cycle_time"
    assert ("--no-trajectory" in extra) == (d.get("trajectory") is None)
    return d


def _exports(capsys, plan_file: Path, tmp_path: Path) -> tuple[dict, dict]:
    """``armplan export`` of a saved plan: CSV (read back) and ROS JSON; ``.LS`` refused for a non-FANUC robot."""
    files = {}
    for fmt in ("csv", "ros-json"):
        files[fmt] = tmp_path / f"out.{fmt}"
        code, _, err = run_cli(capsys, "export", str(plan_file), "--format", fmt, "-o", str(files[fmt]))
        assert code == 0, err
    code, _, err = run_cli(capsys, "export", str(plan_file), "--format", "ls", "-o", str(tmp_path / "out.ls"))
    assert code == 2 and not (tmp_path / "out.ls").exists()
    assert one_error_line(err).startswith("armplan: error: --format ls: a FANUC TP program is written only")
    return read_csv(files["csv"].read_text()), json.loads(files["ros-json"].read_text())


def _check_files(plan: dict, csv: dict, ros: dict, dof: int, names: list[str]) -> None:
    tr = plan["trajectory"]
    q, qd, qdd, tau = (np.asarray(tr[k]) for k in ("q", "qd", "qdd", "tau"))
    assert q.shape[1] == dof and tr["convention"].startswith("URDF") and tr["joint_names"] == names
    for k, v in (("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)):
        assert csv[k].shape == v.shape
        np.testing.assert_allclose(csv[k], v, rtol=1e-10, atol=1e-9)
    # ROS: URDF values, i.e. the plan's own values for a URDF robot (identity joint_map): bit for bit
    assert ros["joint_names"] == names
    for key, v in (("positions", q), ("velocities", qd), ("accelerations", qdd), ("effort", tau)):
        np.testing.assert_array_equal(np.array([p[key] for p in ros["points"]]), v)
    assert np.array_equal(np.asarray(tr["joint_map"]), np.eye(dof))


def test_ur5_plan_and_exports_through_the_cli(tmp_path, capsys):
    world = _write(tmp_path, ur5_world(), "ur5.json")
    plan = _plan_json(capsys, world)
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    csv, ros = _exports(capsys, tmp_path / "plan.json", tmp_path)
    _check_files(plan, csv, ros, 6, [f"joint{k}" for k in range(1, 7)])
    # the lead's silent wrong answer: joint3 of the start is +90 deg in the plan and in the ROS message
    assert ros["points"][0]["positions"][2] == pytest.approx(np.pi / 2, abs=1e-12)
    # URDF efforts are the torque limits (the UR5 file gives 150 N m on every joint)
    lim = plan["trajectory"]["actuators"]["limits"]
    assert lim["tau_peak"] == [150.0] * 6 and plan["trajectory"]["actuators"]["limits_status"]["tau_peak"] == \
        "URDF effort"


@needs_panda
def test_panda_plan_and_exports_through_the_cli(panda_cli, tmp_path, capsys):
    _, world, plan = panda_cli
    names = [f"panda_joint{k}" for k in range(1, 8)]
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    csv, ros = _exports(capsys, tmp_path / "plan.json", tmp_path)
    _check_files(plan, csv, ros, 7, names)
    jp = make_problem(world_from_dict(json.loads(world.read_text())), preset="cycle-time", margin=0.0)
    assert isinstance(jp, JointProblem)  # joint-space ends
    ok, _, why = dense_check(jp, np.asarray(plan["joint_path"]))
    assert ok, why
    # the HTML report of the saved plan: one column of joint curves per joint (J7 included)
    code, _, err = run_cli(capsys, "report", str(tmp_path / "plan.json"), "--world", str(world), "-o",
                           str(tmp_path / "r.html"))
    assert code == 0, err
    html = (tmp_path / "r.html").read_text()
    assert '"J7 position (deg)"' in html and '"J8 position (deg)"' not in html


@needs_panda
def test_panda_torques_equal_pinocchio_rnea(panda_cli, capsys):
    # independent reference: pinocchio's RNEA on the same URDF and the same samples (no payload, no friction:
    # a URDF robot gets neither by default, the module docstring of armplan.trajectory.execution)
    pin = pytest.importorskip("pinocchio")
    tr = panda_cli[2]["trajectory"]
    q, qd, qdd, tau = (np.asarray(tr[k]) for k in ("q", "qd", "qdd", "tau"))
    model = pin.buildModelFromUrdf(str(URDF))
    keep = [model.getJointId(n) for n in tr["joint_names"]]
    model = pin.buildReducedModel(model, [i for i in range(1, model.njoints) if i not in keep], pin.neutral(model))
    data = model.createData()
    ref = np.array([pin.rnea(model, data, a, b, c) for a, b, c in zip(q, qd, qdd)])
    assert np.abs(ref).max() > 10.0  # gravity on the shoulder: a real comparison
    np.testing.assert_allclose(tau, ref, rtol=1e-9, atol=1e-9)
    assert tr["payload_kg"] == 0.0


@needs_panda
def test_panda_joint_names_option(panda_cli, tmp_path, capsys):
    _, world, _ = panda_cli
    seven = ",".join(f"j{k}" for k in range(7))
    code, _, err = run_cli(capsys, "plan", str(world), "--joint-names", "a,b,c,d,e,f")
    assert code == 2
    assert one_error_line(err) == ("armplan: error: --joint-names: must be 7 names (the robot's joints), got 6 in "
                                   "'a,b,c,d,e,f'")
    plan = _plan_json(capsys, world, "--set", "margin=0", "--joint-names", seven)
    assert plan["joint_names"] == [f"panda_joint{k}" for k in range(1, 8)]  # the robot's; the option names the motion
    assert plan["trajectory"]["joint_names"] == seven.split(",")
    ex_file = tmp_path / "plan.json"
    ex_file.write_text(json.dumps(plan))
    out = tmp_path / "r.json"
    assert run_cli(capsys, "export", str(ex_file), "--format", "ros-json", "-o", str(out))[0] == 0
    assert json.loads(out.read_text())["joint_names"] == seven.split(",")
    code, _, err = run_cli(capsys, "export", str(ex_file), "--format", "ros-json", "-o", str(out),
                           "--joint-names", "a,b")
    assert code == 2 and "--joint-names: must be 7 names" in one_error_line(err)


# -- the library: execute() on 7 joints, the JSON round trip, the FANUC still in its convention ---------------

@needs_panda
def test_execute_7dof_respects_limits_at_1ms():
    problem, result = _cycle_time_plan(panda_world(), margin=0.0)
    ex = execute(problem, result, dt=0.001)
    m = problem.robot
    assert ex.dof == 7 and ex.samples.q.shape[1] == 7 and np.diff(ex.samples.t).max() <= 0.001 + 1e-12
    lim = model_limits(m)
    s = ex.samples
    assert m.within_limits(s.q).all()
    tol = 1e-6
    assert (np.abs(s.qd) <= lim.vel * (1 + tol)).all() and (np.abs(s.qdd) <= lim.acc * (1 + tol)).all()
    assert (np.abs(s.jerk) <= lim.jerk * (1 + tol)).all()
    assert (np.abs(s.tau) <= m.effort * (1 + tol)).all() and ex.actuators.violations == ()
    # the sampled motion, densely checked (every 2 mrad between the 1 ms samples) by the independent checker
    jp = problem if isinstance(problem, JointProblem) else JointProblem(problem)
    ok, _, why = dense_check(jp, s.q[np.r_[True, np.any(np.diff(s.q, axis=0) != 0, axis=1)]])
    assert ok, why
    back = Execution.from_dict(json.loads(json.dumps(ex.to_dict())))
    assert back.dof == 7 and back.joint_names == ex.joint_names and back.convention == ex.convention
    np.testing.assert_array_equal(back.samples.q, ex.samples.q)
    np.testing.assert_array_equal(back.joint_map, np.eye(7))
    np.testing.assert_array_equal(back.actuators.limits.tau_peak, ex.actuators.limits.tau_peak)


def test_unknown_urdf_effort_is_no_torque_limit(tmp_path):
    # a URDF without efforts: no torque limit is invented (inf), the status names the joints, and the JSON
    # (null for inf) reads back to inf
    text = re.sub(r'effort="[^"]*"', 'effort="0"', UR5.read_text())
    (tmp_path / "ur5_noeffort.urdf").write_text(text)
    w = ur5_world()
    w["robot"] = {"urdf": str(tmp_path / "ur5_noeffort.urdf")}
    problem, result = _cycle_time_plan(w)
    ex = execute(problem, result)
    lim = ex.actuators.limits
    assert np.isinf(lim.tau_peak).all() and np.isinf(lim.tau_cont).all()
    assert lim.status["tau_peak"] == "URDF effort; none (no torque limit) for " + ", ".join(ex.joint_names)
    assert ex.actuators.violations == () and np.isfinite(ex.actuators.D)
    d = json.loads(json.dumps(ex.to_dict()))
    assert d["actuators"]["limits"]["tau_peak"] == [None] * 6
    assert np.isinf(Execution.from_dict(d).actuators.limits.tau_peak).all()


def test_fanuc_ros_export_stays_in_urdf_convention():
    # the bundled FANUC (FANUC convention): ROS positions are j3 = J2 + J3, efforts tau2 = tau_J2 - tau_J3,
    # exactly robot.dynamics' conversions; a JSON written before joint_map existed reads back with the FANUC map
    from armplan.robot.dynamics import fanuc_to_urdf, torque_fanuc_to_urdf

    problem = make_problem(load_world("arm-cell"), preset="cycle-time")
    result = planners.get("cycle_time").solve(problem, rng=0)
    ex = execute(problem, result)
    assert ex.convention == CONVENTION
    for e in (ex, Execution.from_dict({k: v for k, v in json.loads(json.dumps(ex.to_dict())).items()
                                       if k != "joint_map"})):
        msg = to_ros_json(e)
        np.testing.assert_array_equal(np.array([p["positions"] for p in msg["points"]]), fanuc_to_urdf(ex.samples.q))
        np.testing.assert_array_equal(np.array([p["effort"] for p in msg["points"]]),
                                      torque_fanuc_to_urdf(ex.samples.tau))
    assert parse_ls(to_ls(ex)).points.shape == (len(ex.waypoints), 6)
