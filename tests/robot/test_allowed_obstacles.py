"""Allowed collisions between robot links and obstacles (MoveIt's link-object ACM entries): a per-obstacle mask
of collision links that skip it, inside the same checks (static clearances, both continuous modes, the
population kernel, the fast verdict kernel), for every broad phase.

References: python-fcl per capsule over the obstacles its link may not touch (spheres and boxes); the
unmasked checker run per link on the obstacle subset that link must avoid (so closed meshes stay whole);
dense sampling of motions. The world file and the MoveIt converter carry the entries; a world without
any such entry takes the unmasked code path (its results are those of main, checked bit for bit when the
masks were added: docs/cells.md)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.geometry.obstacles import Obstacles
from armplan.robot.collision import ArmCollision, PathCostSettings, capsule_segments

MBM = Path("/work/shared/benchmarks/mbm-panda")
if not MBM.exists():
    MBM = Path(__file__).resolve().parents[3] / "shared" / "benchmarks" / "mbm-panda"
URDF, SRDF = MBM / "panda_spherized.urdf", MBM / "panda.srdf"
pytestmark = pytest.mark.skipif(not URDF.exists(), reason="Panda URDF not present")


@pytest.fixture(scope="module")
def panda():
    from armplan.robot.urdf import load_urdf

    return load_urdf(URDF, SRDF)


def _box_mesh(centre, size):
    """A closed box mesh (12 triangles, outward faces) as ``(vertices, faces)``."""
    import trimesh

    b = trimesh.creation.box(size)
    return np.asarray(b.vertices) + np.asarray(centre), np.asarray(b.faces, dtype=np.int64)


def _cell(rng, allowed=True, mesh=False):
    """A ball inside panda_link0 (every configuration touches it), allowed for link0, a ball above the base
    allowed for panda_hand, random boxes and spheres around; with ``mesh``, also a closed box mesh around the
    base (a solid: link0 is inside it in every configuration), allowed for panda_link0 and panda_link1."""
    n = 12

    def away(m):  # centres outside a 0.4 m cylinder around the fixed base, so that no random one pins link0
        p = rng.uniform(-0.8, 0.8, (4 * m, 3))
        return p[np.hypot(p[:, 0], p[:, 1]) > 0.4][:m]

    sc = np.vstack([[0.0, 0.0, 0.05], [0.45, 0.0, 0.55], away(n)])
    sr = np.concatenate([[0.03, 0.06], rng.uniform(0.03, 0.1, n)])
    bc = away(4)
    bh = rng.uniform(0.03, 0.12, (4, 3))
    allow = [("panda_link0",), ("panda_hand",)] + [()] * (n + 4)
    kw = {}
    if mesh:
        v, f = _box_mesh([0.0, 0.0, 0.05], [0.5, 0.5, 0.2])
        t = v[f]
        kw = dict(tri_a=t[:, 0], tri_b=t[:, 1], tri_c=t[:, 2], solids=((v, f, 0),))
        allow += [("panda_link0", "panda_link1")] * len(f)
    return Obstacles(3, sc, sr, bc, bh, allowed_links=tuple(allow) if allowed else (), **kw)


def _expected(panda, obs, q, broad):
    """Per capsule: its clearance among the obstacles its link may not touch (the unmasked checker, run once per
    collision link on that link's obstacle subset)."""
    names = panda.link_names
    owner = panda.capsules.owner
    out = np.empty((len(q), len(owner)))
    for k in np.unique(owner):
        keep = [i for i in range(len(obs)) if names[k] not in obs.allowed_links[i]]
        sub = dataclasses.replace(obs.select(keep), allowed_links=())
        c = ArmCollision(panda, sub, broad_phase=broad, self_collision=False).clearances(q)
        out[:, owner == k] = c[:, owner == k]
    return out


@pytest.mark.parametrize("mesh", [False, True])
@pytest.mark.parametrize("broad", ["bvh", "flat"])
def test_masked_clearances_equal_the_subset_checks(panda, broad, mesh):
    rng = np.random.default_rng(4)
    obs = _cell(rng, mesh=mesh)
    q = panda.random_configurations(150, 3)
    masked = ArmCollision(panda, obs, broad_phase=broad, self_collision=False)
    got = masked.clearances(q)
    np.testing.assert_array_equal(got, _expected(panda, obs, q, broad))
    assert masked.capsules.bit.any()
    # without the mask link0 is inside the first ball (and the solid) in every configuration
    plain = ArmCollision(panda, dataclasses.replace(obs, allowed_links=()), broad_phase=broad, self_collision=False)
    assert not plain.capsules.bit.any() and plain.obstacle_arrays.skip.shape == (0,)
    assert not plain.free(q).any()
    free = masked.free(q)
    assert free.sum() > 10
    # the fast verdict kernel (robot.fastcheck, which takes the flat loops on small cells) at rest: never free
    # where the rigorous check is not, and free often (it would never be if it ignored the masks)
    qu = np.ascontiguousarray(panda.to_urdf(q[:40]))
    fast = np.array([masked.motion_free_urdf(u, u)[0] for u in qu])
    assert not (fast & ~free[:40]).any() and fast.sum() > 3


def test_masked_clearances_against_fcl(panda):
    """Each capsule against python-fcl over the spheres and boxes its link may touch left out."""
    fcl = pytest.importorskip("fcl")
    rng = np.random.default_rng(7)
    obs = _cell(rng)
    q = panda.random_configurations(40, 9)
    ours = ArmCollision(panda, obs, margin=0.0, self_collision=False).clearances(q)
    a, b = capsule_segments(panda, q)
    rad, owner, names = panda.capsules.radius, panda.capsules.owner, panda.link_names
    objs = [fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(c)) for c, r in zip(obs.sphere_centers, obs.sphere_radii)]
    objs += [fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(c)) for c, h in zip(obs.box_centers, obs.box_half)]
    req, creq = fcl.DistanceRequest(), fcl.CollisionRequest()
    checked = hits = skipped = 0
    for i in range(len(q)):
        for c in range(len(rad)):
            axis = b[i, c] - a[i, c]
            ln = float(np.linalg.norm(axis))
            z = axis / ln if ln > 1e-9 else np.array([0, 0, 1.0])
            x = np.cross(z, [1.0, 0, 0]) if abs(z[0]) < 0.9 else np.cross(z, [0, 1.0, 0])
            x /= np.linalg.norm(x)
            cap = fcl.CollisionObject(fcl.Capsule(rad[c], max(ln, 1e-9)),
                                      fcl.Transform(np.stack([x, np.cross(z, x), z], 1), 0.5 * (a[i, c] + b[i, c])))
            mine = [o for o, al in zip(objs, obs.allowed_links) if names[owner[c]] not in al]
            skipped += len(objs) - len(mine)
            d = min(fcl.distance(cap, o, req, fcl.DistanceResult()) for o in mine)
            hit = any(fcl.collide(cap, o, creq, fcl.CollisionResult()) for o in mine)
            hits += hit
            if hit:
                assert ours[i, c] <= 1e-9
            elif d > 1e-3:
                assert abs(ours[i, c] - d) < 2e-3  # fcl's GJK for boxes is within ~1 mm; spheres are exact
                checked += 1
    assert checked > 200 and skipped > 0


def test_masked_motions_against_dense_sampling(panda):
    rng = np.random.default_rng(5)
    obs = _cell(rng, mesh=True)
    ac = ArmCollision(panda, obs, self_collision=False)
    qa = panda.random_configurations(40, 8)
    qb = np.clip(qa + rng.normal(0, 0.3, qa.shape), panda.lower, panda.upper)
    nfree = nfast = 0
    for a, b in zip(qa, qb):
        s = np.linspace(0, 1, 60)[:, None]
        dense = _expected(panda, obs, a + s * (b - a), "bvh").min()
        ua, ub = panda.to_urdf(a[None])[0], panda.to_urdf(b[None])[0]
        verdicts = [ac.motion_check(a, b, clearance=cl).free for cl in (False, True)]
        verdicts.append(ac.motion_free_urdf(np.ascontiguousarray(ua), np.ascontiguousarray(ub))[0])
        for free in verdicts:
            if free:
                assert dense >= ac.margin - 1e-12  # never accepts a motion the dense check rejects
        if dense < ac.margin:
            assert not any(verdicts)
        nfree += bool(verdicts[0])
        nfast += bool(verdicts[2])
    assert nfree > 3 and nfast > 3  # (a kernel that ignored the masks would find link0 in the ball every time)
    # the population kernel: a path it scores free is free for the rigorous check
    qu = panda.to_urdf(np.stack([qa[:10], qb[:10]], axis=1).reshape(-1, panda.dof)).reshape(10, 2, -1)
    _, _, nbad, _ = ac.path_costs_urdf(qu, PathCostSettings(ac.margin, ac.margin + 0.03, 18, 6, 10),
                                       np.zeros(10, bool))
    for k in range(10):
        if nbad[k] == 0:
            assert ac.motion_check(qa[k], qb[k]).free


def test_unknown_link_is_one_line(panda):
    obs = Obstacles(3, np.zeros((1, 3)), np.array([0.1]), np.zeros((0, 3)), np.zeros((0, 3)),
                    allowed_links=(("panda_lnk0",),))
    with pytest.raises(InputError, match=r"^allowed_collisions: 'panda_lnk0' .* is not a link of the robot$"):
        ArmCollision(panda, obs)


def test_masks_follow_select_scale_and_counts(panda):
    obs = _cell(np.random.default_rng(1))
    assert obs.scaled(2.0).allowed_links == obs.allowed_links
    assert obs.select([1, 2]).allowed_links == (("panda_hand",), ())
    assert obs.select([3, 4]).allowed_links == ()  # no entry left: the unmasked code path
    with pytest.raises(ValueError, match="allowed_links: 2 entries for 18 obstacles"):
        dataclasses.replace(obs, allowed_links=(("a",), ()))


def test_world_file_and_converter_carry_link_object_entries(tmp_path):
    from armplan.convert.moveit import convert
    from armplan.world import world_from_dict

    scene = {"robot_state": {"joint_state": {"name": [f"panda_joint{i}" for i in range(1, 8)],
                                             "position": [0.0, -0.5, 0, -2.0, 0, 1.6, 0.7]}},
             "world": {"collision_objects": [
                 {"id": "stand", "primitives": [{"type": "cylinder", "dimensions": [0.08, 0.03]}],
                  "primitive_poses": [{"position": [0, 0, 0.04]}]},
                 {"id": "wall", "primitives": [{"type": "box", "dimensions": [0.1, 2, 2]}],
                  "primitive_poses": [{"position": [1.5, 0, 0.5]}]}]},
             "allowed_collision_matrix": {"entry_names": ["panda_link0", "panda_link1", "stand", "wall"],
                                          "entry_values": [[False, True, True, False], [True, False, False, False],
                                                           [True, False, False, True], [False, False, True, False]]}}
    request = {"group_name": "panda_arm", "goal_constraints": [{"joint_constraints": [
        {"joint_name": f"panda_joint{i}", "position": p} for i, p in enumerate([0.3, -0.4, 0, -2.1, 0, 1.7, 0.7], 1)]}]}
    d = convert(scene, request, URDF, SRDF)
    assert ["panda_link0", "stand"] in d["allowed_collisions"] and ["panda_link0", "panda_link1"] in \
        d["allowed_collisions"]
    assert d["x-moveit"]["ignored_acm"] == [["stand", "wall"]]
    w = world_from_dict(d)
    al = dict(zip(w.obstacle_ids, w.obstacles.allowed_links))
    assert al == {"stand": ("panda_link0",), "wall": ()}
    assert w.allowed_collisions == (("panda_link0", "panda_link1"),)
    from armplan.planners import get
    from armplan.problems import make_problem

    p = make_problem(w, space="joint", margin=0.0)
    r = get("rrt_connect_compiled").solve(p, 0)
    assert r, r.message  # the start is free only because link0 may touch the stand
    d2 = dict(d, allowed_collisions=[["panda_link0", "panda_link1"]])
    r2 = get("rrt_connect_compiled").solve(make_problem(world_from_dict(d2), space="joint", margin=0.0), 0)
    assert not r2 and "start" in (str(r2.status) + r2.message).lower()


def test_converter_attached_object_entries():
    """A link and an attached object: a touch link; an attached and a world object: that collision link's
    link-object entry."""
    from armplan.convert.moveit import convert
    from armplan.world import world_from_dict

    js = {"name": [f"panda_joint{i}" for i in range(1, 8)], "position": [0.0, -0.5, 0, -2.0, 0, 1.6, 0.7]}
    scene = {"robot_state": {"joint_state": js, "attached_collision_objects": [
                 {"link_name": "panda_hand", "object": {"id": "probe", "primitives": [
                     {"type": "sphere", "dimensions": [0.02]}], "primitive_poses": [{"position": [0, 0, 0.12]}]}}]},
             "world": {"collision_objects": [
                 {"id": "post", "primitives": [{"type": "box", "dimensions": [0.1, 0.1, 0.1]}],
                  "primitive_poses": [{"position": [0.9, 0.9, 0.05]}]}]},
             "allowed_collision_matrix": {"entry_names": ["panda_link7", "probe", "post"],
                                          "entry_values": [[False, True, False], [True, False, True],
                                                           [False, True, False]]}}
    request = {"group_name": "panda_arm", "goal_constraints": [{"joint_constraints": [
        {"joint_name": f"panda_joint{i}", "position": p} for i, p in enumerate([0.3, -0.4, 0, -2.1, 0, 1.7, 0.7], 1)]}]}
    d = convert(scene, request, URDF, SRDF)
    assert d["attached"][0]["touch_links"] == ["panda_link7"]
    assert d["allowed_collisions"] == [["attached:probe", "post"]]
    w = world_from_dict(d)
    assert dict(zip(w.obstacle_ids, w.obstacles.allowed_links)) == {"post": ("attached:probe",)}
    from armplan.problems import make_problem

    p = make_problem(w, space="joint", margin=0.0)
    col = p.arm.collision
    names = col.model.link_names
    bits = col.capsules.bit[col.model.capsules.owner == names.index("attached:probe")]
    assert (bits != 0).all() and not col.capsules.bit[col.model.capsules.owner != names.index("attached:probe")].any()
