"""Tools on the flange: TCP IK round trip, tool collision geometry, tool mass in the dynamics."""
from __future__ import annotations

import json

import numpy as np
import pytest

from armplan.errors import RobotModelError
from armplan.geometry.obstacles import Obstacles
from armplan.robot import ArmCollision, fk, ik
from armplan.robot.dynamics import gravity_torques
from armplan.robot.tool import load_tool, tool_from_dict, with_tool

LANCE = {"format": "armplan-tool/1", "name": "lance", "units": "SI: m, rad, kg",
         "mount": {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]},
         "tcp": {"xyz": [1.0, 0.0, 0.0]}, "mass": 20.0, "com": [0.5, 0.0, 0.0],
         "geometry": [{"capsule": {"p0": [0.0, 0.0, 0.0], "p1": [1.0, 0.0, 0.0], "radius": 0.04}},
                      {"box": {"size": [0.1, 0.2, 0.05]}, "origin": {"xyz": [0.05, 0, 0]}}]}


def test_tool_file_roundtrip_and_errors(tmp_path):
    p = tmp_path / "lance.json"
    p.write_text(json.dumps(LANCE))
    t = load_tool(p)
    assert t.mass == 20.0 and np.allclose(t.tcp[:3, 3], [1, 0, 0]) and len(t.caps[2]) >= 2
    with pytest.raises(RobotModelError, match=r"tool.geometry\[0\]: must have exactly one"):
        tool_from_dict({"name": "x", "geometry": [{}]})
    with pytest.raises(RobotModelError, match=r"tool.mass"):
        tool_from_dict({"name": "x", "mass": -1})
    with pytest.raises(RobotModelError, match=r"tool.spin: unknown"):
        tool_from_dict({"name": "x", "spin": 1})


def test_tcp_ik_roundtrip(model, sized):
    m = with_tool(model, tool_from_dict(LANCE))
    q = m.random_configurations(sized(50, 500), 3)
    tcp = fk(m, q)[:, 6]
    # the TCP is 1 m out along the flange x axis
    fl = fk(model, q)[:, 6]
    assert np.allclose(tcp[:, :3, 3], fl[:, :3, 3] + fl[:, :3, 0], atol=1e-12)
    r = ik(m, tcp, q_ref=q)
    assert r.success.all() and np.abs(r.q - q).max() < 1e-7 and r.residual.max() < 1e-9


def test_long_tool_makes_a_clear_pose_collide(model):
    q = np.zeros(6)
    tip = fk(model, q)[6, :3, 3]
    # a sphere 0.6 m in front of the flange: clear of the bare arm, hit by the 1 m lance
    obs = Obstacles(3, np.array([tip + [0.6, 0, 0]]), np.array([0.1]), np.zeros((0, 3)), np.zeros((0, 3)))
    bare = ArmCollision(model, obs)
    tooled = ArmCollision(with_tool(model, tool_from_dict(LANCE)), obs)
    assert bare.free(q)[0] and bare.clearance(q)[0] > 0.2
    assert not tooled.free(q)[0] and tooled.clearance(q)[0] < 0


def test_tool_mass_changes_gravity_torque_as_hand_derived(model):
    tool = tool_from_dict({"name": "mass", "mass": 50.0, "com": [0.3, 0.0, 0.0]})
    m = with_tool(model, tool)
    q = np.zeros(6)  # forearm horizontal along +x: the tool COM is 0.3 m beyond the flange
    tq = np.zeros((1, 6))
    d = gravity_torques(m.chain, model.to_urdf(tq)) - gravity_torques(model.chain, model.to_urdf(tq))
    com = fk(model, q)[6] @ np.array([0.3, 0.0, 0.0, 1.0])  # tool COM in fanuc_world
    g, mass = 9.81, 50.0
    # holding torque = minus the moment of the weight: about an axis u through o, the weight (0, 0, -m g) at
    # c has moment ((c - o) x (0, 0, -m g)) . u; for u = +y that is m g (c - o)_x, so tau = -m g dx.
    # J2: axis +y through x = 0.312 (the J3 axis lies above it, same x); J3: axis -y; J5: axis -y at the
    # wrist centre, 0.215 m behind the flange (tool COM 0.3 m beyond the flange).
    dx = com[0] - 0.312
    assert d[0, 1] == pytest.approx(-mass * g * dx, rel=1e-9)
    assert d[0, 2] == pytest.approx(mass * g * dx, rel=1e-9)
    assert d[0, 4] == pytest.approx(mass * g * (0.215 + 0.3), rel=1e-9)
    assert abs(d[0, 0]) < 1e-9 and abs(d[0, 3]) < 1e-9 and abs(d[0, 5]) < 1e-9


@pytest.mark.parametrize("path, value, field", [
    (("geometry", 0, "capsule", "p1", 1), 1e6, r"tool.geometry\[0\].capsule.p1\[1\]"),
    (("tcp", "xyz", 2), -1e308, r"tool.tcp.xyz\[2\]"),
    (("tcp", "rpy", 0), 1e300, r"tool.tcp.rpy\[0\]"),
    (("mass",), 1e300, r"tool.mass"),
    (("inertia",), {"ixx": 1e300, "iyy": 1, "izz": 1}, r"tool.inertia.ixx"),
    (("geometry", 1, "box", "size", 0), 11.0, r"tool.geometry\[1\].box.size\[0\]"),
])
def test_tool_numbers_beyond_a_flange_tool_are_refused(path, value, field):
    # Found by fuzzing a world's tool: a capsule 1e6 m long loaded, and then every motion check bisected for
    # minutes against a 1 s time limit (its speed bound grows with the tool's reach); 1e308 leaked overflow
    # warnings from the IK. A tool is carried on the flange: 10 m, 100 rad, 1e4 kg bound it.
    d = json.loads(json.dumps(LANCE))
    d["inertia"] = {"ixx": 1, "iyy": 1, "izz": 1}
    d["tcp"]["rpy"] = [0.0, 0.0, 0.0]
    tool_from_dict(d)  # the tool itself (a 1 m lance, 20 kg) is fine
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    with pytest.raises(RobotModelError, match=field + ": must be at most"):
        tool_from_dict(d)
