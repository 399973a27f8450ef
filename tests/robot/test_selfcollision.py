"""Self-collision pairs: adjacency and SRDF exclusions, pair clearances, sampled always/never pairs."""
from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest

from armplan.robot.selfcollision import (link_pairs, sample_pairs, seg_seg_dist, self_pairs, link_clearances,
                                         with_sampled_pairs)
from armplan.robot.urdf import load_urdf

MBM = Path("/work/shared/benchmarks/mbm-panda")
needs_panda = pytest.mark.skipif(not (MBM / "panda_spherized.urdf").exists(), reason="Panda files not present")


def test_seg_seg_distance_against_dense_sampling():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 1, 401)
    for k in range(200):
        p0, p1, q0, q1 = rng.normal(size=(4, 3))
        if k % 5 == 0:
            p1 = p0.copy()  # a point
        if k % 7 == 0:
            q1 = q0 + 1e-3 * (p1 - p0)  # nearly parallel
        a = p0 + t[:, None] * (p1 - p0)
        b = q0 + t[:, None] * (q1 - q0)
        dense = np.linalg.norm(a[:, None] - b[None], axis=2).min()
        d = seg_seg_dist(p0, p1, q0, q1)
        assert d <= dense + 1e-12 and d >= dense - 2e-2 * (np.linalg.norm(p1 - p0) + np.linalg.norm(q1 - q0))


@needs_panda
def test_panda_pairs_respect_adjacency_and_srdf():
    m = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    names = m.link_names
    checked = {(names[i], names[j]) for i, j in link_pairs(m)}
    assert ("panda_link0", "panda_link1") not in checked  # adjacent
    assert ("panda_link0", "panda_link2") not in checked  # SRDF "Never"
    assert ("panda_hand", "panda_link7") not in checked and ("panda_hand", "panda_leftfinger") not in checked
    assert ("panda_link1", "panda_link5") in checked and ("panda_link0", "panda_hand") in checked
    # without the SRDF, more pairs are checked
    bare = load_urdf(MBM / "panda_spherized.urdf")
    assert len(link_pairs(bare)) > len(link_pairs(m))
    ia, ib = self_pairs(m)
    assert len(ia) > 0 and np.all(m.capsules.link[ia] < m.capsules.link[ib])
    # the SRDF's ready pose is free of self-collision, a folded pose is not
    cl = link_clearances(m, m.named_states["ready"], link_pairs(m))
    assert cl.min() > 0
    folded = np.array([0.0, 1.2, 0.0, -3.0, 0.0, 0.2, 0.0])
    assert link_clearances(m, folded, link_pairs(m)).min() < 0


@needs_panda
def test_sampling_finds_a_pair_missing_from_the_srdf():
    # a sensor ring bolted to link 6 that encloses link 7's first sphere: in contact in every configuration,
    # not adjacent to link 7, not in the SRDF
    text = (MBM / "panda_spherized.urdf").read_text().replace("</robot>", """
      <link name="sensor"><collision><origin xyz="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
      <joint name="sensor_mount" type="fixed"><parent link="panda_link6"/><child link="sensor"/>
        <origin xyz="0.088 0 0" rpy="3.14159265359 0 0"/></joint></robot>""")
    m = load_urdf(text, MBM / "panda.srdf")
    rep = sample_pairs(m, samples=2000, seed=1)
    assert ("panda_link7", "sensor") in rep.always or ("sensor", "panda_link7") in rep.always
    assert rep.to_dict()["samples"] == 2000
    m2 = with_sampled_pairs(m, rep)
    assert len(link_pairs(m2)) == len(link_pairs(m)) - len(rep.always) - len(rep.never)
    # deterministic
    assert sample_pairs(m, samples=2000, seed=1).always == rep.always


def test_fanuc_self_collision_pairs(model):
    m = dataclasses.replace(model, self_collision=True)
    pairs = link_pairs(m)
    names = m.link_names
    assert ("J1_link", "J2_link") not in {(names[i], names[j]) for i, j in pairs}  # adjacent
    assert len(pairs) == 21 - 6
    rep = sample_pairs(m, samples=3000, seed=0)
    # no non-adjacent pair overlaps in every configuration; the wrist never reaches the upper arm
    assert rep.always == () and ("J2_link", "J6_link") in rep.never
    # folding the wrist back onto the forearm is a self-collision of J3_link and J5_link
    q = np.array([0.0, 0.0, 0.0, 0.0, 2.18, 0.0])
    k = [(names[i], names[j]) for i, j in pairs].index(("J3_link", "J5_link"))
    assert link_clearances(m, q, pairs)[0, k] < 0
    assert link_clearances(m, np.zeros(6), pairs)[0, k] > 0


def test_link_clearance_is_min_over_capsule_pairs(model):
    m = dataclasses.replace(model, self_collision=True)
    pairs = link_pairs(m)
    q = m.random_configurations(5, 9)
    from armplan.robot.collision import capsule_segments

    a, b = capsule_segments(m, q, "base_link")
    cl = link_clearances(m, q, pairs)
    c = m.capsules
    for n in range(len(q)):
        for k, (i, j) in enumerate(pairs):
            best = np.inf
            for x, y in itertools.product(np.flatnonzero(c.owner == i), np.flatnonzero(c.owner == j)):
                best = min(best, seg_seg_dist(a[n, x], b[n, x], a[n, y], b[n, y]) - c.radius[x] - c.radius[y])
            assert cl[n, k] == pytest.approx(best, abs=1e-12)


# ------------------------------------------------------------------------------------------------
# self-collision inside ArmCollision: static entries and the rigorous continuous check


def _empty():
    from armplan.geometry.obstacles import Obstacles

    return Obstacles.empty(3)


def _dense_self_min(m, qa, qb, n=2001):
    pairs = link_pairs(m)
    s = np.linspace(0, 1, n)[:, None]
    return link_clearances(m, qa + s * (qb - qa), pairs).min()


@needs_panda
def test_panda_arm_collision_self_entries_match_link_clearances():
    from armplan.robot import ArmCollision

    m = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    col = ArmCollision(m, _empty(), margin=0.02)
    assert col.n_pairs > 0 and col.capsules.pair_shift == pytest.approx(0.02)
    q = m.random_configurations(50, 4)
    sc = col.self_clearances(q)
    assert np.allclose(sc.min(axis=1), link_clearances(m, q, link_pairs(m)).min(axis=1), atol=1e-12)
    assert np.array_equal(col.free(q), sc.min(axis=1) >= 0.0)
    # no self pairs when switched off: every configuration is free in an empty world
    assert ArmCollision(m, _empty(), self_collision=False).free(q).all()


@needs_panda
def test_panda_continuous_self_check_is_rigorous(sized):
    """A motion reported free has no self-contact on a dense sampling; one with a dense self-contact is
    reported colliding; seeded random motions between free configurations."""
    from armplan.robot import ArmCollision

    m = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    col = ArmCollision(m, _empty(), margin=0.0)
    rng = np.random.default_rng(5)
    qs = m.random_configurations(400, rng)
    qs = qs[col.free(qs)]
    n_free = n_hit = 0
    for i in range(sized(40, 400)):
        qa, qb = qs[2 * i % len(qs)], qs[(2 * i + 1) % len(qs)]
        qb = qa + 0.5 * (qb - qa)
        r = col.motion_check(qa, qb)
        dense = _dense_self_min(m, qa, qb)
        if r.free:
            n_free += 1
            assert dense >= -1e-9, (qa, qb, dense)
            assert r.lower_bound <= dense + 1e-9
        if dense < -1e-6:
            n_hit += 1
            assert not r.free
    # motions through a self-collision (the midpoint) whose end points are free and within the limits
    bad = m.random_configurations(3000, rng)
    bad = bad[~col.free(bad)]
    for qm in bad[:sized(60, 600)]:
        for step in (0.3, 0.6, 1.0, 1.5):
            d = rng.normal(size=7)
            d *= step / np.linalg.norm(d)
            qa, qb = qm - d, qm + d
            if not (m.within_limits(qa) and m.within_limits(qb) and col.free(qa)[0] and col.free(qb)[0]):
                continue
            r = col.motion_check(qa, qb)
            assert not r.free and r.clearance < 0.0
            n_hit += 1
            break
    assert n_free > 5 and n_hit > 0
    # batched verdicts agree
    qa, qb = qs[:20], qs[20:40]
    assert np.array_equal(col.motions_free(qa, qb), [col.motion_check(a, b).free for a, b in zip(qa, qb)])


def test_fanuc_self_collision_in_motion_check(model):
    from armplan.robot import ArmCollision

    col = ArmCollision(model, _empty(), self_collision=True)
    bare = ArmCollision(model, _empty())
    qa = np.zeros(6)
    qb = np.array([0.0, 0.0, 0.0, 0.0, 2.18, 0.0])  # the wrist folds back into the forearm
    assert bare.motion_check(qa, qb).free and bare.free(qb)[0]
    r = col.motion_check(qa, qb)
    assert not r.free and not col.free(qb)[0] and 0.0 < r.s_hit <= 1.0
    ok = col.motion_check(qa, np.array([0.5, 0.2, -0.1, 1.0, 0.8, 0.0]))
    m = dataclasses.replace(model, self_collision=True)
    assert ok.free and _dense_self_min(m, qa, np.array([0.5, 0.2, -0.1, 1.0, 0.8, 0.0])) >= 0.0
