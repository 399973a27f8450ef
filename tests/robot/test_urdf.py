"""URDF (+ SRDF) loading: the FANUC from its URDF, the Panda against pinocchio, the UR5 against D-H."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from armplan.errors import RobotModelError
from armplan.robot import fk, jacobian, load_robot
from armplan.robot.model import PRISMATIC
from armplan.robot.urdf import load_urdf, parse_srdf

MBM = Path(__file__).resolve().parents[3] / "shared" / "benchmarks" / "mbm-panda"
if not MBM.exists():
    MBM = Path("/work/shared/benchmarks/mbm-panda")
PANDA, PANDA_SRDF = MBM / "panda_spherized.urdf", MBM / "panda.srdf"
DATA = Path(__file__).parent / "data"
FANUC_URDF = Path(__file__).resolve().parents[2] / "src" / "armplan" / "models" / "fanuc_r2000ic_165f.urdf"
needs_panda = pytest.mark.skipif(not PANDA.exists(), reason="MotionBenchMaker Panda files not present")


def test_fanuc_urdf_same_fk_inertials_and_capsules(model):
    u = load_urdf(FANUC_URDF, tip_link="flange", default_frame="fanuc_world")
    q = model.random_configurations(200, 1)
    for frame in ("fanuc_world", "base_link"):
        assert np.abs(fk(model, q, frame) - fk(u, model.to_urdf(q), frame)).max() <= 1e-9
    assert np.allclose(u.chain.masses, model.chain.masses) and np.allclose(u.chain.inertias, model.chain.inertias)
    assert np.allclose(u.chain.coms, model.chain.coms)
    assert np.array_equal(u.capsules.link, model.capsules.link)
    assert np.abs(u.capsules.p0 - model.capsules.p0).max() < 1e-12
    assert np.abs(u.capsules.p1 - model.capsules.p1).max() < 1e-12
    assert np.allclose(u.capsules.radius, model.capsules.radius)
    assert np.allclose(u.velocity, model.velocity) and u.joint_names == model.joint_names
    # URDF joint 3 carries the coupled J2+J3 limit of the JSON model
    assert math.isclose(u.lower[2], model.coupled_lower[0]) and math.isclose(u.upper[2], model.coupled_upper[0])
    # the default tip is the deepest leaf, tool0 = the FANUC flange frame (z out of the faceplate)
    t = load_urdf(FANUC_URDF, default_frame="fanuc_world")
    assert np.abs(fk(t, model.to_urdf(q))[:, 6] - fk(model, q)[:, 6] @ model.fanuc_flange).max() <= 1e-9


@needs_panda
def test_panda_fk_matches_pinocchio():
    pin = pytest.importorskip("pinocchio")
    m = load_urdf(PANDA, PANDA_SRDF)
    assert m.dof == 7 and m.joint_names[0] == "panda_joint1" and m.sources["chain"] == "panda_link0 -> panda_link8"
    pm = pin.buildModelFromUrdf(str(PANDA))
    pd = pm.createData()
    fid = pm.getFrameId("panda_link8")
    q = m.random_configurations(50, 3)
    ours = fk(m, q)
    for i in range(len(q)):
        qp = np.zeros(pm.nq)
        for k, n in enumerate(m.joint_names):
            qp[pm.joints[pm.getJointId(n)].idx_q] = q[i, k]
        pin.framesForwardKinematics(pm, pd, qp)
        assert np.abs(ours[i, 7] - pd.oMf[fid].homogeneous).max() < 1e-12
        for k in range(7):
            jid = pm.getJointId(m.joint_names[k])
            assert np.abs(ours[i, k] - pd.oMi[jid].homogeneous).max() < 1e-12
    # SRDF: named states, disabled pairs; the fingers are fixed in this URDF (attached to link 7's body)
    assert np.allclose(m.named_states["ready"], [0, -0.785, 0, -2.356, 0, 1.571, 0.785])
    assert set(m.link_names) >= {"panda_hand", "panda_leftfinger", "panda_link7"}
    assert int(m.sources["srdf_disabled_pairs"]) > 0


@needs_panda
def test_panda_missing_meshes_are_not_an_error_when_geometry_is_usable(tmp_path):
    with pytest.raises(RobotModelError, match="no usable collision geometry"):
        load_urdf(MBM / "panda.urdf", PANDA_SRDF)
    m = load_urdf(MBM / "panda.urdf", PANDA_SRDF, require_geometry=False)
    assert len(m.capsules) == 0 and "not found" in m.sources["skipped"]
    # one usable primitive is enough; the meshes are listed as skipped
    text = (MBM / "panda.urdf").read_text().replace(
        '<mesh filename="package://meshes/collision/hand.obj"/>', '<box size="0.05 0.2 0.08"/>')
    m = load_urdf(text, PANDA_SRDF)
    assert m.link_names == ("panda_hand",) and "link0.obj" in m.sources["skipped"]


def _dh(q: np.ndarray) -> np.ndarray:
    d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    a = [0, -0.425, -0.39225, 0, 0, 0]
    al = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    t = np.eye(4)
    for th, di, ai, ali in zip(q, d, a, al):
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(ali), math.sin(ali)
        t = t @ np.array([[ct, -st * ca, st * sa, ai * ct], [st, ct * ca, -ct * sa, ai * st], [0, sa, ca, di],
                          [0, 0, 0, 1]])
    return t


def test_ur5_fixture_matches_dh():
    m = load_urdf(DATA / "ur5_dh.urdf")
    assert m.dof == 6 and m.sources["chain"] == "base_link -> tool0"
    for q in np.random.default_rng(0).uniform(-3, 3, (30, 6)):
        assert np.abs(fk(m, q)[6] - _dh(q)).max() < 1e-12


def test_jacobian_matches_finite_differences_with_a_prismatic_joint():
    urdf = """<robot name="rp"><link name="b"/><link name="l1"><collision><geometry><sphere radius="0.1"/></geometry>
      </collision></link><link name="l2"/><link name="l3"/>
      <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/><origin xyz="0 0 0.3" rpy="0.1 0 0"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="10"/></joint>
      <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.2 0 0" rpy="0 0.3 0"/>
        <axis xyz="1 0 0"/><limit lower="0" upper="0.5" velocity="0.2" effort="100"/></joint>
      <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0 0.1 0"/>
        <axis xyz="0 1 1"/></joint></robot>"""
    m = load_urdf(urdf)
    assert list(m.chain.kinds) == [0, PRISMATIC, 0] and m.upper[2] == pytest.approx(math.pi)
    q = np.array([0.4, 0.3, -0.7])
    t0 = fk(m, q)[3]
    # prismatic: moving j2 by h moves the flange along the joint axis by h
    t1 = fk(m, q + [0, 0.01, 0])[3]
    ax = fk(m, q)[1][:3, :3] @ m.chain.axes[1]
    assert np.allclose(t1[:3, 3] - t0[:3, 3], 0.01 * ax, atol=1e-12)
    jac = jacobian(m, q)
    h = 1e-6
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = h
        num = (fk(m, q + dq)[3][:3, 3] - fk(m, q - dq)[3][:3, 3]) / (2 * h)
        assert np.allclose(jac[:3, k], num, atol=1e-8)


def test_srdf_parse_and_errors(tmp_path):
    s = parse_srdf(PANDA_SRDF) if PANDA_SRDF.exists() else None
    if s is not None:
        assert s.groups["panda_arm"] == ("chain", "panda_link0", "panda_link8")
        assert ("panda_link0", "panda_link1", "Adjacent") in s.disabled
    with pytest.raises(RobotModelError, match=r"urdf.joint\[j\].limit: required"):
        load_urdf('<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
                  '<parent link="a"/><child link="b"/></joint></robot>', require_geometry=False)
    with pytest.raises(RobotModelError, match="not valid XML"):
        load_urdf("<robot")
    with pytest.raises(RobotModelError, match="file not found"):
        load_urdf(tmp_path / "none.urdf")
    with pytest.raises(RobotModelError, match="tip_link 'nope'"):
        load_urdf(DATA / "ur5_dh.urdf", tip_link="nope")


@pytest.mark.parametrize("value, problem", [("continuous", "must be a number, got 'continuous'"),
                                            ("", "must be a number, got ''"), ("nan", "must be finite")])
def test_srdf_group_state_value_errors_name_the_field(value, problem):
    # found by fuzzing the SRDF behind a world: a non-number state value was a ValueError traceback
    x = f'<robot name="r"><group_state name="home" group="arm"><joint name="j1" value="{value}"/></group_state></robot>'
    with pytest.raises(RobotModelError, match=r"^srdf.group_state\[0\].joint\[0\].value: " + problem):
        parse_srdf(x)
    ok = parse_srdf(x.replace(f'value="{value}"', 'value="0.5 1"'))  # a multi-dof state: the first value
    assert ok.states == {"arm": {"home": {"j1": 0.5}}}


def test_mesh_geometry_is_loaded_with_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(0.4, 0.1, 0.1))
    box.export(tmp_path / "part.stl")
    (tmp_path / "r.urdf").write_text(
        '<robot name="m"><link name="a"/><link name="b"><collision><origin xyz="0.2 0 0"/><geometry>'
        '<mesh filename="package://pkg/part.stl" scale="1 1 1"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>')
    m = load_urdf(tmp_path / "r.urdf", package_dirs={"pkg": tmp_path})
    assert 1 <= len(m.capsules) <= 4  # session 7: up to 4 slab capsules per mesh body (robot/fit.py)
    from armplan.robot.fit import covers

    pts = trimesh.sample.sample_surface(box, 2000, seed=0)[0] + [0.2, 0, 0]
    assert covers((m.capsules.p0, m.capsules.p1, m.capsules.radius), np.asarray(pts)).all()


def test_bundled_fanuc_json_still_loads(model):
    assert model.dof == 6 and model.opw is not None and load_robot("fanuc_r2000ic_165f_paper").dof == 6


def test_a_group_of_groups_is_refused_by_name_and_a_group_of_one_group_is_that_group():
    # MotionBenchMaker's Baxter requests plan 'both_arms' = right_arm + left_arm (a tree): the message said
    # "unknown group 'both_arms'", which sent the user looking for a typo
    urdf = (DATA / "ur5_dh.urdf").read_text()
    base = '<robot name="r"><group name="arm"><chain base_link="base_link" tip_link="tool0"/></group>{}</robot>'
    two = base.format('<group name="left"><chain base_link="base_link" tip_link="wrist_1_link"/></group>'
                      '<group name="both"><group name="arm"/><group name="left"/></group>')
    with pytest.raises(RobotModelError, match="^srdf: group 'both' is made of the groups arm, left: a tree"):
        load_urdf(urdf, two, group="both")
    one = base.format('<group name="alias"><group name="arm"/></group>')
    assert load_urdf(urdf, one, group="alias").dof == load_urdf(urdf, one, group="arm").dof == 6


@pytest.mark.parametrize("edit, field", [
    (('length="0.08"', 'length="1e308"'), r"urdf.link\[base_link\].collision\[0\].cylinder.length"),
    (('xyz="0 0 0.089159"', 'xyz="0 0 1e9"'), r"origin.xyz: must be at most 1000"),
])
def test_urdf_lengths_beyond_a_robot_are_refused_in_one_line(edit, field):
    # found by fuzzing the URDF behind a world: a 1e308 m cylinder passed and overflowed the capsule fit
    text = (DATA / "ur5_dh.urdf").read_text()
    assert edit[0] in text
    with pytest.raises(RobotModelError, match=field):
        load_urdf(text.replace(edit[0], edit[1], 1))


def test_mesh_covers_are_cached_per_file_and_refitted_when_it_changes(tmp_path):
    """The fitted cover of a mesh file is reused (same file, time, size, scale) and refitted when the file
    changes; the cached arrays are read-only, so no model built from them can change another's."""
    import trimesh

    from armplan.robot import fit
    from armplan.robot import urdf as U

    box = trimesh.creation.box(extents=(0.2, 0.1, 0.1))
    mesh = tmp_path / "part.stl"
    box.export(mesh)
    text = (DATA / "ur5_dh.urdf").read_text().replace('<sphere radius="0.06"/>', '<mesh filename="part.stl"/>', 1)
    (tmp_path / "r.urdf").write_text(text)
    a = load_urdf(tmp_path / "r.urdf")
    caps = next(v for k, v in U._MESH_CAPS.items() if k[0] == str(mesh.resolve()))
    assert all(not x.flags.writeable for x in caps)
    back = trimesh.load(str(mesh), force="mesh")  # as the loader reads it (STL: float32, merged vertices)
    ref = fit.mesh(np.asarray(back.vertices, float), np.asarray(back.faces))
    assert all(np.array_equal(x, y) for x, y in zip(caps, ref))
    b = load_urdf(tmp_path / "r.urdf")
    assert np.array_equal(a.capsules.p0, b.capsules.p0) and np.array_equal(a.capsules.radius, b.capsules.radius)
    trimesh.creation.box(extents=(0.6, 0.1, 0.1)).export(mesh)  # a longer part: another size on disk, refitted
    c = load_urdf(tmp_path / "r.urdf")
    i = [k for k, n in enumerate(c.capsules.names) if n.startswith("link1/")]
    assert np.ptp(np.r_[c.capsules.p0[i], c.capsules.p1[i]], axis=0).max() > np.ptp(np.r_[a.capsules.p0[i], a.capsules.p1[i]], axis=0).max()
