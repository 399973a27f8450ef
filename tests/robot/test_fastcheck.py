"""The fast verdict kernel (armplan.robot.fastcheck) against the reference kernel, dense sampling and python-fcl.

Robots: the spherized Panda with its SRDF (7 dof, 690 self pairs), the UR5 fixture, a 4-dof chain written
here (revolute, prismatic, a box and cylinders: capsule covers), and the bundled FANUC with its self check on.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from armplan.geometry.obstacles import Obstacles
from armplan.robot import ArmCollision, load_robot
from armplan.robot.collision import motion_kernel
from armplan.robot.fastcheck import NEAR, _sample, fast_motion_kernel, fast_workspace
from armplan.robot.selfcollision import sample_pairs, with_sampled_pairs
from armplan.robot.urdf import load_urdf

MBM = Path("/work/shared/benchmarks/mbm-panda")
DATA = Path(__file__).parent / "data"
needs_panda = pytest.mark.skipif(not (MBM / "panda_spherized.urdf").exists(), reason="Panda files not present")

FOUR_DOF = """<?xml version="1.0"?>
<robot name="four_dof">
  <link name="base"><collision><geometry><cylinder radius="0.12" length="0.2"/></geometry>
    <origin xyz="0 0 0.1"/></collision></link>
  <link name="l1"><collision><geometry><cylinder radius="0.06" length="0.5"/></geometry>
    <origin xyz="0 0 0.25"/></collision></link>
  <link name="l2"><collision><geometry><box size="0.5 0.08 0.06"/></geometry>
    <origin xyz="0.25 0 0"/></collision></link>
  <link name="l3"><collision><geometry><cylinder radius="0.03" length="0.4"/></geometry>
    <origin xyz="0.2 0 0" rpy="0 1.5707963 0"/></collision></link>
  <link name="l4"><collision><geometry><sphere radius="0.05"/></geometry><origin xyz="0.08 0 0"/></collision>
    <collision><geometry><sphere radius="0.04"/></geometry><origin xyz="0.16 0 0.03"/></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="100"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5" rpy="1.5707963 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="2" effort="100"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.5 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.3" velocity="0.5" effort="100"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" velocity="2" effort="100"/></joint>
</robot>
"""


def four_dof(tmp_path_factory) -> object:
    p = tmp_path_factory.mktemp("robots") / "four_dof.urdf"
    p.write_text(FOUR_DOF)
    return load_urdf(p)


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    ur5 = load_urdf(DATA / "ur5_dh.urdf")
    # its test spheres sit on the joint origins, so some pairs touch in every configuration: sampled away
    ur5 = with_sampled_pairs(ur5, sample_pairs(ur5, samples=2000, seed=0))
    out = {"ur5": ur5, "four": four_dof(tmp_path_factory),
           "fanuc": dataclasses.replace(load_robot("fanuc_r2000ic_165f"), self_collision=True)}
    if (MBM / "panda_spherized.urdf").exists():
        out["panda"] = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    return out


def _reach(m) -> float:
    """A rough reach of the arm (m), to scatter obstacles where the links go."""
    from armplan.robot.kinematics import fk

    q = m.random_configurations(200, 0)
    return float(np.linalg.norm(fk(m, q)[:, :, :3, 3], axis=2).max())


def _obstacles(rng, reach: float, ns: int = 3, nb: int = 3) -> Obstacles:
    sc = rng.uniform(-0.8, 0.8, (ns, 3)) * reach
    bc = rng.uniform(-0.8, 0.8, (nb, 3)) * reach
    return Obstacles(3, sc, rng.uniform(0.05, 0.2, ns) * reach, bc, rng.uniform(0.05, 0.2, (nb, 3)) * reach)


def _dense_min(col: ArmCollision, qa, qb, n: int = 400) -> float:
    s = np.linspace(0.0, 1.0, n)[:, None]
    return float(col.clearance(qa + s * (qb - qa)).min())


@pytest.mark.parametrize("name", ["panda", "ur5", "four", "fanuc"])
def test_fast_verdicts_are_rigorous_and_agree_with_the_reference(robots, name, sized):
    """Free verdicts have no contact on a dense sampling; a motion the reference kernel finds a colliding
    sample on is never free; the two kernels disagree only where the reference is also undecided."""
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    rng = np.random.default_rng({"panda": 1, "ur5": 2, "four": 3, "fanuc": 4}[name])
    reach = _reach(m)
    n_free = n_col = n_refused = n_coarse = n_coarse_lost = 0
    for w in range(sized(3, 12)):
        margin = [0.0, 0.02][w % 2]
        col = ArmCollision(m, _obstacles(rng, reach), margin=margin)
        qs = m.random_configurations(300, rng)
        qs = qs[col.free(qs)]
        for i in range(min(sized(25, 150), len(qs) // 2)):
            qa, qb = qs[2 * i], qs[2 * i + 1]
            qb = qa + rng.uniform(0.1, 1.0) * (qb - qa)
            fast = col.motion_check(qa, qb)
            ua, ub = m.to_urdf(qa), m.to_urdf(qb)
            ref = motion_kernel(ua, ub, col.chain, col.capsules, col.obstacle_arrays, col.reach, margin, 1e-4, True)
            # the new end first (qa is free here): the same verdict
            bf = fast_motion_kernel(ua, ub, col.chain, col.capsules, col.groups, col.obstacle_arrays, col.reach,
                                    margin, margin + NEAR, False, 1e-4, None, None, True)
            assert bf[0] == fast.free
            # the shortcut floor only refuses: same samples until it refuses, never "free" where bf is not
            fl = fast_motion_kernel(ua, ub, col.chain, col.capsules, col.groups, col.obstacle_arrays, col.reach,
                                    margin, margin + NEAR, False, 1e-4, None, None, True, 0.5, 0.01)
            assert fl[4] <= bf[4] and (not fl[0] or fl == bf)
            n_refused += bool(bf[0] and not fl[0])
            # axis distances from the group centres: another rigorous proof (looser speed bound, same samples
            # up to the first interval where it differs); a colliding sample is exact, so "colliding" agrees
            co = fast_motion_kernel(ua, ub, col.chain, col.capsules, col.groups, col.obstacle_arrays, col.reach,
                                    margin, margin + NEAR, False, 1e-4, None, None, True, 0.0, 0.0, True)
            if co[0]:
                n_coarse += 1
                assert _dense_min(col, qa, qb) >= margin - 1e-9
            n_coarse_lost += bool(bf[0] and not co[0])
            if fast.free:
                n_free += 1
                assert _dense_min(col, qa, qb) >= margin - 1e-9
                assert ref[0], "the reference kernel found no proof of a motion the fast one proved free"
            else:
                n_col += 1
                assert fast.clearance < margin and 0.0 <= fast.s_hit <= 1.0
            if ref[1] < margin:
                assert not fast.free
    assert n_free > 10 and n_col > 3
    assert n_coarse >= n_free - n_coarse_lost and n_coarse_lost <= 0.1 * n_free


def _shapes(rng, reach: float, size: float = 1.0) -> Obstacles:
    """Spheres, boxes, oriented boxes, cylinders and capsules around the robot (sizes scaled by ``size``)."""
    from scipy.spatial.transform import Rotation

    rot = Rotation.random(4, random_state=int(rng.integers(1 << 30))).as_matrix()
    c = rng.uniform(-0.8, 0.8, (10, 3)) * reach
    r = reach * size
    return Obstacles(3, c[:2], rng.uniform(0.05, 0.2, 2) * r, c[2:4], rng.uniform(0.05, 0.2, (2, 3)) * r,
                     obox_centers=c[4:6], obox_rot=rot[:2], obox_half=rng.uniform(0.05, 0.15, (2, 3)) * r,
                     cyl_centers=c[6:8], cyl_rot=rot[2:], cyl_radius=rng.uniform(0.03, 0.1, 2) * r,
                     cyl_half=rng.uniform(0.05, 0.2, 2) * r, cap_p0=c[8:], cap_p1=c[8:] + 0.2 * r,
                     cap_radius=rng.uniform(0.02, 0.08, 2) * r)


@pytest.mark.parametrize("name", ["panda", "ur5", "four", "fanuc"])
def test_min_clearances_equal_the_minimum_of_every_entry_bit_for_bit(robots, name, sized):
    """``ArmCollision.min_clearances_urdf`` (self pairs skipped by their bounding spheres) against the minimum of
    every exact entry (``clearances_urdf``), colliding configurations included, among every obstacle kind."""
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    rng = np.random.default_rng(31)
    n_free = n_col = 0
    for w in range(4):
        col = ArmCollision(m, _shapes(rng, _reach(m), [1.0, 0.5, 0.25, 0.1][w]), margin=0.01)
        qu = m.to_urdf(m.random_configurations(sized(100, 1000), rng))
        want = col.clearances_urdf(qu).min(axis=1)
        got = col.min_clearances_urdf(qu)
        assert np.array_equal(got, want)
        n_free += int((want >= col.margin).sum())
        n_col += int((want < col.margin).sum())
    assert n_free > 10 and n_col > 10


@pytest.mark.parametrize("name", ["panda", "ur5", "four", "fanuc"])
def test_pruned_bisection_is_rigorous_and_never_costs_more_samples(robots, name, sized):
    """``prune`` (entries proven on an interval are not measured inside it): never more samples than the plain
    bisection, free wherever it is free, never free where it found a colliding sample, and every free verdict
    clean on a dense sampling; with the coarse axis distances and without."""
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    rng = np.random.default_rng({"panda": 21, "ur5": 22, "four": 23, "fanuc": 24}[name])
    reach = _reach(m)
    n_free = n_col = 0
    for w in range(sized(3, 12)):
        margin = [0.0, 0.02][w % 2]
        col = ArmCollision(m, _obstacles(rng, reach), margin=margin)
        qs = m.random_configurations(300, rng)
        qs = qs[col.free(qs)]
        g = col.groups
        ws = fast_workspace(m.dof, len(col.capsules.link), len(g.body), len(g.body) + len(g.pair_a))
        for i in range(min(sized(25, 150), len(qs) // 2)):
            qa, qb = qs[2 * i], qs[2 * i + 1]
            qb = qa + rng.uniform(0.1, 1.0) * (qb - qa)
            ua, ub = m.to_urdf(qa), m.to_urdf(qb)
            for coarse in (False, True):
                args = (ua, ub, col.chain, col.capsules, col.groups, col.obstacle_arrays, col.reach, margin,
                        margin + NEAR, False, 1e-4, None, None, True, 0.0, 0.0, coarse)
                plain, pr = fast_motion_kernel(*args, False), fast_motion_kernel(*args, True)
                # one workspace reused across the motions of a world (rrt_connect_compiled's way): the same results
                assert fast_motion_kernel(*args, True, ws) == pr
                assert pr[4] <= plain[4]
                assert pr[0] or not plain[0]
                if plain[1] < margin:  # an exact colliding sample: a real contact on the line
                    assert not pr[0]
                if pr[0]:
                    n_free += 1
                    if not plain[0] or i % 4 == 0:  # the dense check where the verdicts differ, and on a share
                        assert _dense_min(col, qa, qb) >= margin - 1e-9
                else:
                    n_col += 1
    assert n_free > 10 and n_col > 3


@pytest.mark.parametrize("name", ["panda", "ur5", "four", "fanuc"])
def test_sample_bounds_are_lower_bounds_exact_below_near(robots, name, sized):
    """Per configuration every entry (group min over capsules, group pair min over capsule pairs) is at most
    the exact value from the reference clearances, and equal to it below margin + NEAR."""
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    rng = np.random.default_rng(11)
    col = ArmCollision(m, _obstacles(rng, _reach(m), 4, 4), margin=0.01)
    grp, caps = col.groups, col.capsules
    nc, ng = len(caps.link), len(grp.body)
    nj = m.dof
    q = m.random_configurations(sized(60, 600), rng)
    exact = col.clearances_urdf(m.to_urdf(q))
    near = col.margin + NEAR
    bufs = (np.empty((nj + 1, 4, 4)), np.empty((ng, 3)), np.empty((nc, 3)), np.empty((nc, 3)),
            np.empty(nc, np.bool_))
    for i in range(len(q)):
        out = np.empty(ng + len(grp.pair_a))
        rg = np.empty((nj, ng))
        _sample(m.to_urdf(q[i]), col.chain, caps, grp, col.obstacle_arrays, near, *bufs, out, rg, np.empty((nj, 7)))
        want = np.array([exact[i, grp.caps[grp.cap_start[g]:grp.cap_start[g + 1]]].min() for g in range(ng)]
                        + [exact[i, nc + grp.pp[grp.pp_start[k]:grp.pp_start[k + 1]]].min()
                           for k in range(len(grp.pair_a))])
        assert np.all(out <= want + 1e-12)
        low = want < near
        assert np.allclose(out[low], want[low], atol=1e-12)
        assert np.array_equal(out.min(initial=np.inf) >= col.margin, col.free(q[i])[0])
        # the coarse axis distances: the same entries, and axis distances at least the per-capsule ones
        out2, rg2 = np.empty_like(out), np.empty_like(rg)
        _sample(m.to_urdf(q[i]), col.chain, caps, grp, col.obstacle_arrays, near, *bufs, out2, rg2,
                np.empty((nj, 7)), True)
        assert np.array_equal(out, out2) and np.all(rg2 >= rg)
        # a mask of the entries to measure (a pruned bisection): the same values there, 1e300 elsewhere
        act = rng.random(len(out)) < 0.5
        out3 = np.empty_like(out)
        _sample(m.to_urdf(q[i]), col.chain, caps, grp, col.obstacle_arrays, near, *bufs, out3, rg2,
                np.empty((nj, 7)), True, act)
        assert np.array_equal(out3[act], out[act]) and np.all(out3[~act] == 1e300)


@pytest.mark.parametrize("name", ["panda", "ur5", "four", "fanuc"])
def test_coarse_axis_distances_bound_every_point_of_every_capsule(robots, name, sized):
    """``group_axis_radii`` against the distances of 9 points along every capsule segment from every joint
    axis it moves with, computed here in numpy from the world frames (revolute joints; prismatic: 1)."""
    if name not in robots:
        pytest.skip("Panda files not present")
    from armplan.robot.collision import _axes_world, fk_fast
    from armplan.robot.fastcheck import group_axis_radii

    m = robots[name]
    col = ArmCollision(m, _obstacles(np.random.default_rng(0), _reach(m)), margin=0.0)  # (obstacles unused)
    grp, caps, ch = col.groups, col.capsules, col.chain
    nj, ng = m.dof, len(grp.body)
    frames, aw, gw, rg = np.empty((nj + 1, 4, 4)), np.empty((nj, 7)), np.empty((ng, 3)), np.empty((nj, ng))
    t = np.linspace(0.0, 1.0, 9)[:, None]
    for qq in m.random_configurations(sized(40, 400), np.random.default_rng(5)):
        fk_fast(m.to_urdf(qq), ch, frames)
        _axes_world(frames, ch, aw)
        tr = [ch.base if grp.body[g] < 0 else frames[grp.body[g]] for g in range(ng)]
        for g in range(ng):
            gw[g] = tr[g][:3, :3] @ grp.centre[g] + tr[g][:3, 3]
        group_axis_radii(grp, gw, aw, rg)
        for g in range(ng):
            k = grp.body[g]
            cs = grp.caps[grp.cap_start[g]:grp.cap_start[g + 1]]
            loc = np.concatenate([caps.p0[c] + t * (caps.p1[c] - caps.p0[c]) for c in cs])
            pts = loc @ tr[g][:3, :3].T + tr[g][:3, 3]
            for j in range(nj):
                if j > k:
                    assert rg[j, g] == 0.0
                elif ch.kinds[j] == 1:
                    assert rg[j, g] == 1.0
                else:
                    u = aw[j, :3] / np.linalg.norm(aw[j, :3])
                    d = np.linalg.norm(np.cross(pts - aw[j, 3:6], u), axis=1).max()
                    assert rg[j, g] >= d - 1e-12


def test_fast_verdict_against_fcl(robots, sized):
    """Static verdicts (a motion of length 0) equal python-fcl's capsule-obstacle collision with the margin
    (capsules grown by the margin), away from a 1 mm band where fcl's GJK distance is inexact."""
    fcl = pytest.importorskip("fcl")
    from armplan.robot.collision import capsule_segments

    m = robots["panda"] if "panda" in robots else robots["ur5"]
    rng = np.random.default_rng(7)
    col = ArmCollision(m, _obstacles(rng, _reach(m), 3, 3), margin=0.02, self_collision=False)
    obs = col.obstacles
    objs = [fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(c)) for c, r in zip(obs.sphere_centers, obs.sphere_radii)]
    objs += [fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(c)) for c, h in zip(obs.box_centers, obs.box_half)]
    req = fcl.DistanceRequest(enable_signed_distance=True)
    n_both = 0
    for q in m.random_configurations(sized(40, 400), rng):
        a, b = capsule_segments(m, q)
        d = np.inf
        for c in range(len(a)):
            ax = b[c] - a[c]
            ln = float(np.linalg.norm(ax))
            z = ax / ln if ln > 1e-12 else np.array([0.0, 0.0, 1.0])
            v = np.cross([0.0, 0.0, 1.0], z)
            rot = np.eye(3) if np.linalg.norm(v) < 1e-12 else _rot(v, z)
            shape = fcl.Capsule(m.capsules.radius[c], ln) if ln > 1e-12 else fcl.Sphere(m.capsules.radius[c])
            cap = fcl.CollisionObject(shape, fcl.Transform(rot, 0.5 * (a[c] + b[c])))
            d = min(d, min(fcl.distance(cap, o, req, fcl.DistanceResult()) for o in objs))
        if abs(d - col.margin) < 1e-3:
            continue
        assert col.motion_check(q, q).free == (d >= col.margin)
        n_both += 1
    assert n_both > 10


def _rot(v: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Rotation taking the z axis onto the unit vector ``z`` (``v = e_z x z``)."""
    s, c = np.linalg.norm(v), float(z[2])
    k = v / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


@needs_panda
def test_panda_group_structure(robots):
    m = robots["panda"]
    col = ArmCollision(m, Obstacles.empty(3))
    g = col.groups
    assert len(g.body) == len(set(m.capsules.owner.tolist()))
    assert sorted(g.pp.tolist()) == list(range(col.n_pairs))
    assert np.all(g.body[g.pair_a] < g.body[g.pair_b])
    # every capsule lies in its group's sphere
    for k in range(len(g.body)):
        cs = g.caps[g.cap_start[k]:g.cap_start[k + 1]]
        for c in cs:
            for p in (m.capsules.p0[c], m.capsules.p1[c]):
                assert np.linalg.norm(p - g.centre[k]) + m.capsules.radius[c] <= g.radius[k] + 1e-12


@pytest.mark.parametrize("name", ["panda", "four", "fanuc"])
def test_clearance_mode_brackets_the_minimum_like_the_reference(robots, name, sized):
    """Clearance mode: lower bound <= dense minimum <= sampled minimum, both within ``tol`` of the reference
    kernel's, and the same verdict."""
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    rng = np.random.default_rng(21)
    col = ArmCollision(m, _obstacles(rng, _reach(m)), margin=0.01)
    qs = m.random_configurations(200, rng)
    qs = qs[col.free(qs)]
    tol = 1e-4
    for i in range(min(sized(12, 80), len(qs) // 2)):
        qa, qb = qs[2 * i], qs[2 * i] + 0.4 * (qs[2 * i + 1] - qs[2 * i])
        r = col.motion_check(qa, qb, clearance=True, tol=tol)
        ref = motion_kernel(m.to_urdf(qa), m.to_urdf(qb), col.chain, col.capsules, col.obstacle_arrays, col.reach,
                            col.margin, tol, False)
        dense = _dense_min(col, qa, qb, 2000)
        assert r.lower_bound <= dense + 1e-9 and r.clearance >= r.lower_bound
        assert r.clearance <= dense + 1e-3  # the dense grid can miss the minimum by its own spacing only
        assert r.clearance - r.lower_bound <= tol + 1e-12 or not r.free
        assert abs(r.clearance - ref[1]) <= tol + 1e-9 or not r.free
        assert r.free == ref[0]
