"""A robot nobody tuned for (session 7, robot7): the KUKA-like OPW arm ``rk6`` and its 7-joint linear-track
version, loaded from a ROS-style package (``tests/data/new_robot``, written by its seeded ``make_fixtures.py``):
collision meshes by ``package://`` (STLs in mm with a URDF scale, an OBJ), missing visuals and one missing
collision mesh, a continuous joint, a prismatic joint, a fixed spindle tool whose TCP is the chain's tip, and an
SRDF that misses pairs. Every figure is checked against an independent reference: pinocchio and yourdfpy (FK),
py-opw-kinematics (IK), pinocchio (RNEA with a prismatic joint), trimesh surface samples and python-fcl (the
capsule covers of the meshes)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from armplan.robot import fit
from armplan.robot.kinematics import fk
from armplan.robot.urdf import load_urdf
from new_robot_refs import OPW, PKG, SRDF, URDF, yourdf

N_RANDOM = {"small": 12, "large": 400}


@pytest.fixture(scope="module")
def rk6():
    return load_urdf(URDF["rk6"], SRDF["rk6"])


@pytest.fixture(scope="module")
def track():
    return load_urdf(URDF["rk6_track"], SRDF["rk6_track"])


def test_package_meshes_load_with_their_scale_and_only_the_missing_collision_mesh_is_skipped(rk6, track):
    for m in (rk6, track):
        # the visuals (all missing) are not geometry; the one missing collision mesh is listed, nothing else
        assert m.sources["skipped"].count("not found") == 1 and "link_2_cover.stl" in m.sources["skipped"]
        assert ".dae" not in m.sources["skipped"]
        assert {"base_link", "link_1", "link_2", "link_3", "link_4", "spindle"} <= set(m.link_names)
        # the mm STLs are scaled: the whole arm's capsules lie within its reach (3.2 m), not 1000x further
        c = m.capsules
        assert np.abs(np.concatenate([c.p0, c.p1])).max() < 4.0 and c.radius.max() < 0.5


def test_mesh_covers_contain_the_real_meshes(rk6, test_size):
    """Every sampled surface point of every collision mesh (as yourdfpy places it in its link) is inside that
    link's capsules (``fit`` is conservative), and the mm STL is read at its URDF scale."""
    import trimesh

    u = yourdf("rk6")
    rng = np.random.default_rng(0)
    names = list(rk6.link_names)
    caps = rk6.capsules
    n = 400 if test_size == "small" else 5000
    checked = 0
    for link in u.robot.links:
        if link.name not in names:
            continue
        body, t_body_link = rk6.link_poses[link.name]
        sel = np.asarray(caps.owner) == names.index(link.name)
        mine = (caps.p0[sel], caps.p1[sel], caps.radius[sel])
        for c in link.collisions:
            t = np.eye(4) if c.origin is None else np.asarray(c.origin, float)
            g = c.geometry
            if g.mesh is not None:
                path = PKG / g.mesh.filename[len("package://rk6_description/"):]
                if not path.is_file():
                    continue
                mesh = trimesh.load(str(path), force="mesh")
                sc = 1.0 if g.mesh.scale is None else np.broadcast_to(np.asarray(g.mesh.scale, float), 3)
                pts = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=int(rng.integers(1 << 30)))[0]) * sc
                pts = np.concatenate([pts, np.asarray(mesh.vertices) * sc])
            elif g.cylinder is not None:
                cyl = trimesh.creation.cylinder(g.cylinder.radius, g.cylinder.length, sections=64)
                pts = np.asarray(trimesh.sample.sample_surface(cyl, n, seed=1)[0])
            elif g.box is not None:
                pts = np.asarray(trimesh.sample.sample_surface(trimesh.creation.box(g.box.size), n, seed=2)[0])
            else:
                continue
            tt = t_body_link @ t
            p = pts @ tt[:3, :3].T + tt[:3, 3]
            assert fit.covers(mine, p, tol=1e-9).all(), (link.name, g)
            checked += 1
    assert checked >= 9


def test_mesh_fit_is_tighter_than_one_capsule_and_still_covers(test_size):
    """The slab covers (session 7): a plinth, a squat casting and a two-body mesh, randomly turned; every
    sampled surface point inside, and the union smaller than the one-capsule cover's."""
    import trimesh

    rng = np.random.default_rng(5)
    two = trimesh.util.concatenate([trimesh.creation.cylinder(0.3, 0.38, sections=20),
                                    trimesh.creation.box((0.55, 0.45, 0.3)).apply_translation((0.2, 0, 0.25))])
    shapes = [trimesh.creation.box((0.8, 0.8, 0.05)), trimesh.creation.cylinder(0.33, 0.25, sections=24), two,
              trimesh.creation.annulus(0.1, 0.3, 0.05), trimesh.creation.icosphere(2, 0.2)]
    n = 3000 if test_size == "small" else 30000
    for k, mesh in enumerate(shapes):
        mesh = mesh.copy()
        mesh.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        caps = fit.mesh(mesh.vertices, mesh.faces)
        pts = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=k)[0])
        assert fit.covers(caps, pts, tol=0.0).all() and fit.covers(caps, np.asarray(mesh.vertices), tol=0.0).all()
        one = fit._one(np.asarray(mesh.vertices))
        union = fit._union_volume(list(zip(*caps)), 32)
        assert union <= fit._union_volume([one[1:]], 32) * 1.02
        if k in (0, 2):  # a plinth and two bodies: much less than one fat capsule (a squat disc alone: a
            assert union < 0.8 * one[0], (k, union, one[0])  # sphere is about as small as capsules get)


def test_joint_kinds_limits_and_the_tool_tcp(rk6, track):
    assert rk6.joint_names == ("joint_a1", "joint_a2", "joint_a3", "joint_a4", "joint_a5", "joint_a6")
    assert track.joint_names == ("track_joint",) + rk6.joint_names
    assert list(track.chain.kinds) == [1, 0, 0, 0, 0, 0, 0] and list(rk6.chain.kinds) == [0] * 6
    assert (track.lower[0], track.upper[0], track.velocity[0]) == (0.0, 3.0, 1.6)  # metres, m/s
    assert rk6.lower[5] == -math.pi and rk6.upper[5] == math.pi  # continuous: +-pi, no wrap
    assert rk6.upper[1] == pytest.approx(math.radians(-5)) and rk6.velocity[0] == pytest.approx(math.radians(136))
    assert rk6.effort[5] == 700.0
    # the chain's tip is the TCP 0.25 m out of the spindle: arm stretched along x at q = 0, tool z along x
    f = fk(rk6, np.zeros((1, 6)))[0, -1]
    assert np.allclose(f[:3, 3], [0.35 + 1.15 + 1.2 + 0.215 + 0.25, 0, 0.675 + 0.041], atol=1e-12)
    assert np.allclose(f[:3, 2], [1, 0, 0], atol=1e-8)  # the URDF writes pi/2 to 9 digits


def test_fk_equals_yourdfpy_and_pinocchio_on_both_robots(rk6, track, test_size):
    pin = pytest.importorskip("pinocchio")
    n = N_RANDOM[test_size]
    for name, m in (("rk6", rk6), ("rk6_track", track)):
        q = m.random_configurations(n, 3)
        ours = fk(m, q)[:, -1]
        u = yourdf(name)
        pm = pin.buildModelFromUrdf(str(URDF[name]))
        pd = pm.createData()
        fid = pm.getFrameId("tcp")
        for k in range(n):
            u.update_cfg(dict(zip(m.joint_names, q[k])))
            assert np.abs(u.get_transform("tcp", m.sources["chain"].split(" -> ")[0]) - ours[k]).max() < 1e-10
            qp = []
            for j in range(1, pm.njoints):  # pinocchio: a continuous joint is (cos, sin)
                v = q[k, m.joint_names.index(pm.names[j])]
                qp += [math.cos(v), math.sin(v)] if pm.joints[j].nq == 2 else [v]
            pin.framesForwardKinematics(pm, pd, np.array(qp))
            assert np.abs(pd.oMf[fid].homogeneous - ours[k]).max() < 1e-10


def test_opw_ik_of_the_new_arm_equals_py_opw_kinematics(rk6, test_size):
    """The OPW parameters as data describe the URDF chain (the solver checks it), and on the TCP poses of random
    configurations every branch equals py-opw-kinematics' on the same OPW end frame (mod 2 pi)."""
    opw = pytest.importorskip("py_opw_kinematics")
    from armplan.robot.opw import OPWParameters, OPWSolver, opw_fk

    p = OPWParameters(**OPW)
    s = OPWSolver(rk6, p)
    ref = opw.Robot(opw.KinematicModel(a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4,
                                       offsets=tuple(p.offsets), flip_axes=tuple(x < 0 for x in p.signs)),
                    degrees=False)
    q = rk6.random_configurations(N_RANDOM[test_size] * 4, 9)
    tcp = fk(rk6, q)[:, -1]
    end = np.array([ref.forward(tuple(x)).as_matrix() for x in q])  # py-opw's own FK of the OPW end frame
    assert np.abs(opw_fk(p, s.theta(q)) - end).max() < 1e-10
    ours = s.branches(tcp, q)
    for k in range(len(q)):
        theirs = np.array([np.asarray(x) for x in ref.inverse(ref.forward(tuple(q[k])))])
        mine = ours[k][~np.isnan(ours[k, :, 0])]
        assert len(mine) == len(theirs) > 0
        for x in theirs:
            assert np.abs(np.angle(np.exp(1j * (mine - x)))).max(axis=1).min() < 1e-7
    r = s.solve(tcp, q)  # the generating configuration is found, within the limits and to 1e-9 of the TCP pose
    assert r.success.all() and r.residual.max() < 1e-9


def test_rnea_with_a_prismatic_joint_equals_pinocchio(track, test_size):
    pin = pytest.importorskip("pinocchio")
    from armplan.robot.dynamics import gravity_torques, kinetic_energy, rnea

    pm = pin.buildModelFromUrdf(str(URDF["rk6_track"]))
    pd = pm.createData()
    rng = np.random.default_rng(4)
    n = N_RANDOM[test_size] * 8  # >= 64: the "auto" backend's compiled kernel
    q, qd, qdd = track.random_configurations(n, 4), rng.normal(size=(n, 7)), rng.normal(size=(n, 7))

    def qpin(x):
        out = []
        for j in range(1, pm.njoints):
            v = x[track.joint_names.index(pm.names[j])]
            out += [math.cos(v), math.sin(v)] if pm.joints[j].nq == 2 else [v]
        return np.array(out)

    tau = rnea(track.chain, q, qd, qdd)
    ref = np.array([pin.rnea(pm, pd, qpin(a), b, c) for a, b, c in zip(q, qd, qdd)])
    assert np.abs(tau - ref).max() < 1e-8 * max(1.0, np.abs(ref).max())
    # the track joint carries a force; gravity acts across a horizontal track, so it holds nothing at rest
    assert np.abs(gravity_torques(track.chain, q)[:, 0]).max() < 1e-8
    ke = kinetic_energy(track.chain, q, qd)
    ke_ref = np.array([pin.computeKineticEnergy(pm, pd, qpin(a), b) for a, b in zip(q, qd)])
    assert np.abs(ke - ke_ref).max() < 1e-8 * ke_ref.max()


def test_incomplete_srdf_pairs_are_found_by_sampling(rk6, track):
    from armplan.robot.selfcollision import sample_pairs

    for m in (rk6, track):
        rep = sample_pairs(m, 1000, seed=0)
        # the forearm tube and the flange around the wrist centre touch in every configuration; not in the SRDF
        assert ("link_4", "link_6") in rep.always
