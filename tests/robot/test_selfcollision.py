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
