"""A tool given in the world file (geometry + mass + inertia + TCP) end to end: IK to a TCP goal, planning, the
whole-arm + tool clearance, execute() dynamics, and the CLI (``armplan plan WORLD --json``).

References: the TCP and the tool capsules rebuilt here from the bare robot's flange frame and the tool's mount
(not through :func:`armplan.robot.tool.with_tool`); python-fcl distances of every capsule (arm and tool) to the
cell's obstacles along the executed motion; pinocchio's RNEA on the bare robot's chain with the tool as a
separate rigid body (its own mass, COM and rotated inertia) and the payload as a point mass at the TCP.
"""
from __future__ import annotations

import contextlib
import copy
import io
import json

import numpy as np
import pytest

from armplan.cli import main
from armplan.planners import get
from armplan.problems import make_problem
from armplan.robot import load_robot
from armplan.robot import dynamics as dyn
from armplan.robot.collision import ArmCollision, capsule_segments
from armplan.robot.kinematics import fk
from armplan.robot.tool import tool_from_dict
from armplan.trajectory import execute
from armplan.world import load_world, world_from_dict

from fcl_refs import fcl_capsule, fcl_obstacles  # noqa: E402  (tests/fcl_refs.py)

#: a spindle: mount turned and raised, TCP off-axis and tilted, an off-centre COM, a full inertia tensor
TOOL = {"format": "armplan-tool/1", "name": "spindle", "units": "SI: m, rad, kg",
        "mount": {"xyz": [0.0, 0.0, 0.02], "rpy": [0.0, 0.0, 0.3]},
        "tcp": {"xyz": [0.45, 0.0, 0.05], "rpy": [0.0, 0.4, 0.0]},
        "mass": 40.0, "com": [0.2, 0.01, 0.02],
        "inertia": {"ixx": 0.3, "iyy": 1.2, "izz": 1.1, "ixy": 0.01, "ixz": -0.02, "iyz": 0.0},
        "geometry": [{"capsule": {"p0": [0.03, 0.0, 0.0], "p1": [0.40, 0.0, 0.04], "radius": 0.07}},
                     {"sphere": {"center": [0.08, 0.0, 0.0], "radius": 0.11}}]}
HOME_DEG = [0, 0, 0, 0, -90, 0]
GOAL_MM = [1500, -1200, 200]  # a TCP position above the table
PAYLOAD_KG = 12.0


def _world(**over) -> dict:
    """A cell in mm / deg: a table turned 30 deg, a post, an overhead pipe, a ball; start = joints, goal = TCP."""
    w = {"format": "armplan-world/2", "name": "tool-cell", "units": {"length": "mm", "angle": "deg"},
         "bounds": {"lower": [-1000, -2500, -700], "upper": [3000, 2500, 2500]},
         "robot": "fanuc_r2000ic_165f", "frame": "fanuc_world", "tool": copy.deepcopy(TOOL),
         "tool_frame": {"number": 2, "xyz": [450, 0, 50], "wpr": [0, 22.918312, 0]},
         "start": {"joints": HOME_DEG}, "goal": GOAL_MM,
         "obstacles": [
             {"type": "box", "id": "table", "size": [1200, 700, 60],
              "pose": {"position": [1600, -1200, -300], "orientation": [0, 0, 0.258819, 0.9659258]}},
             {"type": "cylinder", "id": "post", "height": 1600, "radius": 90, "pose": {"position": [1500, -300, 100]}},
             {"type": "capsule", "id": "pipe", "radius": 70, "p0": [800, -1800, 1900], "p1": [2400, -400, 1900]},
             {"type": "sphere", "id": "lamp", "center": [2300, 900, 1600], "radius": 150}]}
    w.update(over)
    return w


@pytest.fixture(scope="module")
def bare():
    return load_robot("fanuc_r2000ic_165f")


def _tcp_and_tool_caps(bare, q):
    """TCP frames and the tool's capsules in the world, from the bare flange frame, the mount and the tool's
    own capsules (tool base frame)."""
    tool = tool_from_dict(TOOL)
    fl = fk(bare, q, "fanuc_world")[:, 6]  # (n, 4, 4) bare flange
    base = fl @ tool.mount
    tcp = base @ tool.tcp
    p0, p1, r = tool.caps
    a = np.einsum("nij,cj->nci", base[:, :3, :3], p0) + base[:, None, :3, 3]
    b = np.einsum("nij,cj->nci", base[:, :3, :3], p1) + base[:, None, :3, 3]
    return tcp, a, b, r


def _fcl_min_clearance(obs, a, b, rad):
    """Smallest python-fcl distance of the capsules ``a[k]``-``b[k]`` (radius ``rad``) to the obstacles (m)."""
    fcl = pytest.importorskip("fcl")
    objs = fcl_obstacles(fcl, obs)
    req = fcl.DistanceRequest()
    best = np.inf
    for p, q, r in zip(a, b, rad):
        cap = fcl_capsule(fcl, p, q, r)
        best = min(best, min(fcl.distance(cap, o, req, fcl.DistanceResult()) for o in objs))
    return best


def _pinocchio_torques(bare, q, qd, qdd, payload):
    """FANUC-convention joint torques (with the default friction) by pinocchio: the bare chain, the tool as its
    own body on the last joint, the payload as a point mass at the TCP."""
    pin = pytest.importorskip("pinocchio")
    ch = bare.chain
    tool = tool_from_dict(TOOL)
    model = pin.Model()
    parent = 0
    for i in range(6):
        o = np.asarray(ch.origins[i])
        parent = model.addJoint(parent, pin.JointModelRevoluteUnaligned(np.asarray(ch.axes[i], float)),
                                pin.SE3(o[:3, :3], o[:3, 3]), f"J{i + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(float(ch.masses[i]), np.asarray(ch.coms[i], float),
                                                    np.asarray(ch.inertias[i], float)), pin.SE3.Identity())
    t_base = np.asarray(ch.flange) @ tool.mount  # last joint frame -> tool base
    rot = t_base[:3, :3]
    model.appendBodyToJoint(parent, pin.Inertia(tool.mass, rot @ tool.com + t_base[:3, 3], rot @ tool.inertia @ rot.T),
                            pin.SE3.Identity())
    if payload:
        tcp = t_base @ tool.tcp
        model.appendBodyToJoint(parent, pin.Inertia(payload, tcp[:3, 3], np.zeros((3, 3))), pin.SE3.Identity())
    model.gravity.linear = np.asarray(ch.gravity, float)
    data = model.createData()
    qu, qdu, qddu = dyn.fanuc_to_urdf(q), dyn.fanuc_to_urdf(qd), dyn.fanuc_to_urdf(qdd)
    tu = np.array([pin.rnea(model, data, qu[k], qdu[k], qddu[k]) for k in range(len(q))])
    return dyn.torque_urdf_to_fanuc(tu) + dyn.DEFAULT_FRICTION.torque(qd)


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    d = tmp_path_factory.mktemp("toolworld")
    f = d / "tool-cell.json"
    f.write_text(json.dumps(_world()))
    w = load_world(str(f))
    p = make_problem(w, preset="cycle-time")
    r = get("cycle_time").solve(p, 0)
    return f, w, p, r


def test_world_tool_reaches_the_tcp_goal(planned, bare):
    _, w, p, r = planned
    assert p.robot.name == "fanuc_r2000ic_165f+spindle" and "tool:spindle" in p.robot.link_names
    assert r, r.message
    q = np.asarray(r.joint_path)
    np.testing.assert_allclose(q[0], np.radians(HOME_DEG), atol=1e-12)
    tcp, _, _, _ = _tcp_and_tool_caps(bare, q)
    np.testing.assert_allclose(tcp[-1, :3, 3], np.array(GOAL_MM) / 1e3, atol=1e-6)  # IK solved for the TCP
    flange = fk(bare, q[-1:], "fanuc_world")[0, 6, :3, 3]
    assert np.linalg.norm(flange - np.array(GOAL_MM) / 1e3) > 0.3  # ... not for the bare flange
    np.testing.assert_allclose(fk(p.robot, q, "fanuc_world")[:, 6], tcp, atol=1e-12)  # the model's flange is the TCP


def test_world_tool_geometry_is_checked(bare):
    """An obstacle hit by the tool at the start, 0.15 m and more from the bare arm: the tool world refuses the
    start, the same world without the tool does not."""
    q0 = np.radians(HOME_DEG)[None]
    _, a, b, r = _tcp_and_tool_caps(bare, q0)
    ball = b[0, 0]  # the far end of the spindle's capsule
    obs_bare = load_world_dict(_world(obstacles=[{"type": "sphere", "center": (ball * 1e3).tolist(), "radius": 40}],
                                      goal=GOAL_MM)).obstacles
    assert ArmCollision(bare, obs_bare).clearance(q0)[0] > 0.15
    with_tool = make_problem(load_world_dict(_world(obstacles=[{"type": "sphere", "center": (ball * 1e3).tolist(),
                                                                 "radius": 40}])), preset="cycle-time")
    res = get("cycle_time").solve(with_tool, 0)
    assert not res and res.status.value == "invalid-start", res.message
    without = _world(obstacles=[{"type": "sphere", "center": (ball * 1e3).tolist(), "radius": 40}])
    del without["tool"]
    res = get("cycle_time").solve(make_problem(load_world_dict(without), preset="cycle-time"), 0)
    assert res.status.value != "invalid-start", res.message


def load_world_dict(d: dict):
    return world_from_dict(d, "test")


def test_world_tool_execution_clearance_and_torques(planned, bare):
    _, w, p, r = planned
    ex = execute(p, r, payload_kg=PAYLOAD_KG)
    s = ex.samples
    assert ex.payload_kg == PAYLOAD_KG and len(s.t) > 20
    # whole arm + tool clearance along the executed motion, by python-fcl on the capsules rebuilt here
    idx = np.unique(np.linspace(0, len(s.t) - 1, 40).astype(int))
    qs = s.q[idx]
    a, b = capsule_segments(p.robot, qs, "fanuc_world")
    _, ta, tb, tr = _tcp_and_tool_caps(bare, qs)
    tool_rows = np.array([n.startswith("tool:") for n in p.robot.capsules.names])
    np.testing.assert_allclose(a[:, tool_rows], ta, atol=1e-12)  # with_tool placed the tool where we do
    np.testing.assert_allclose(b[:, tool_rows], tb, atol=1e-12)
    rad = p.robot.capsules.radius
    fcl_min = min(_fcl_min_clearance(w.obstacles, a[k], b[k], rad) for k in range(len(qs)))
    tool_min = min(_fcl_min_clearance(w.obstacles, ta[k], tb[k], tr) for k in range(len(qs)))
    margin = p.arm.margin
    assert fcl_min >= margin - 2e-3 and tool_min >= margin - 2e-3  # fcl's GJK: ~1 mm on boxes/cylinders
    assert ex.metrics.clearance_m <= fcl_min + 2e-3  # the rigorous minimum is below every sample's
    # dynamics: the execution's torques = pinocchio with the tool as its own body and the payload at the TCP
    ref = _pinocchio_torques(bare, s.q, s.qd, s.qdd, PAYLOAD_KG)
    assert np.abs(s.tau - ref).max() < 1e-8 * max(1.0, np.abs(ref).max())
    # the tool changes the torques (40 kg about 0.2-0.5 m beyond the flange): compare with the bare arm
    plain = dyn.rnea_fanuc(bare.chain, s.q, s.qd, s.qdd, payload=PAYLOAD_KG, friction=dyn.DEFAULT_FRICTION)
    assert np.abs(s.tau - plain)[:, 1:3].max() > 100.0


def test_world_tool_through_the_cli(planned, bare):
    f, w, p, _ = planned
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["plan", str(f), "--json"])
    d = json.loads(buf.getvalue())
    assert code == 0 and d["success"], d["message"]
    assert d["robot"] == "fanuc_r2000ic_165f+spindle"
    q = np.array(d["joint_path"])
    tcp, _, _, _ = _tcp_and_tool_caps(bare, q)
    np.testing.assert_allclose(tcp[:, :3, 3] * 1e3, np.array(d["path"]), atol=1e-6)  # the path is the TCP's
    np.testing.assert_allclose(tcp[-1, :3, 3] * 1e3, GOAL_MM, atol=1e-3)
    tr = d["trajectory"]
    assert tr["tool"]["number"] == 2 and tr["tool"]["source"] == "world"
    assert d["clearance_mm"] >= d["margin_mm"] - 1e-9
    tq, tqd, tqdd = (np.array(tr[k]) for k in ("q", "qd", "qdd"))
    ref = _pinocchio_torques(bare, tq, tqd, tqdd, tr["payload_kg"])
    assert np.abs(np.array(tr["tau"]) - ref).max() < 1e-6 * max(1.0, np.abs(ref).max())
