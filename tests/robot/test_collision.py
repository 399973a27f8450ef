import numpy as np
import pytest

from armplan.geometry.obstacles import Obstacles
from armplan.geometry.primitives import seg_box_dist
from armplan.robot.collision import ArmCollision, capsule_segments


def _random_obstacles(rng, ns=4, nb=2):
    sc = rng.uniform([-1.5, -1.5, -0.5], [2.5, 1.5, 2.0], size=(ns, 3))
    sr = rng.uniform(0.05, 0.3, size=ns)
    bc = rng.uniform([-1.5, -1.5, -0.5], [2.5, 1.5, 2.0], size=(nb, 3))
    bh = rng.uniform(0.05, 0.3, size=(nb, 3))
    return Obstacles(3, sc, sr, bc, bh)


def test_segment_box_distance_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(300):
        a, b = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        c, h = rng.uniform(-0.3, 0.3, 3), rng.uniform(0.05, 0.4, 3)
        t = np.linspace(0, 1, 20001)[:, None]
        p = a + t * (b - a)
        q = np.abs(p - c) - h
        sd = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(1), 0)
        d = seg_box_dist(a, b, c, h)
        if sd.min() > 0:
            assert abs(d - sd.min()) < 1e-4 and d <= sd.min() + 1e-12
        else:
            assert d <= 0 and d >= sd.min() - 1e-4  # inside: at most the true depth (sampling resolution 1e-4)


def test_against_fcl(any_model, sized):
    fcl = pytest.importorskip("fcl")
    rng = np.random.default_rng(1)
    obs = _random_obstacles(rng, 3, 2)
    col = ArmCollision(any_model, obs, margin=0.0)
    q = any_model.random_configurations(sized(150, 2000), 2)
    ours = col.clearances(q)
    a, b = capsule_segments(any_model, q)
    rad = any_model.capsules.radius
    geoms = [(fcl.Sphere(r), fcl.Transform(c)) for c, r in zip(obs.sphere_centers, obs.sphere_radii)]
    geoms += [(fcl.Box(*(2 * h)), fcl.Transform(c)) for c, h in zip(obs.box_centers, obs.box_half)]
    objs = [fcl.CollisionObject(g, t) for g, t in geoms]
    req = fcl.DistanceRequest(enable_nearest_points=False, enable_signed_distance=True)
    creq = fcl.CollisionRequest()
    checked = 0
    for i in range(len(q)):
        for c in range(len(rad)):
            axis = b[i, c] - a[i, c]
            ln = np.linalg.norm(axis)
            # fcl's capsule is along its local z, centred
            z = axis / ln if ln > 1e-9 else np.array([0, 0, 1.0])
            x = np.cross(z, [1.0, 0, 0]) if abs(z[0]) < 0.9 else np.cross(z, [0, 1.0, 0])
            x /= np.linalg.norm(x)
            rot = np.stack([x, np.cross(z, x), z], 1)
            cap = fcl.CollisionObject(fcl.Capsule(rad[c], max(ln, 1e-9)), fcl.Transform(rot, 0.5 * (a[i, c] + b[i, c])))
            d_fcl = min(fcl.distance(cap, o, req, fcl.DistanceResult()) for o in objs)
            hit = any(fcl.collide(cap, o, creq, fcl.CollisionResult()) for o in objs)
            assert hit == (ours[i, c] < 0) or abs(ours[i, c]) < 1e-6
            if d_fcl > 1e-6:
                # fcl's capsule-box distance is iterative (GJK) and overestimates by up to ~0.5 mm;
                # ours is exact (see the brute-force test), so it may only be smaller
                assert -1e-8 <= d_fcl - ours[i, c] < 1e-3
                checked += 1
    assert checked > 100


def test_motion_check_against_dense_sampling(model, sized):
    """Free verdicts are free at every dense sample; every bound brackets the dense minimum; colliding
    verdicts are either confirmed by the dense samples or within the bound's resolution of the margin."""
    rng = np.random.default_rng(5)
    n = sized(40, 400)
    margin, tol = 0.02, 1e-4
    verdicts = {"free": 0, "confirmed": 0, "conservative": 0}
    for k in range(n):
        obs = _random_obstacles(rng, 5, 2)
        col = ArmCollision(model, obs, margin=margin)
        qa, qb = model.random_configurations(2, 100 + k)
        qb = qa + 0.3 * (qb - qa)
        free, cmin, lb = col.motion(qa, qb)
        s = np.linspace(0, 1, 801)[:, None]
        dense = col.clearance(qa + s * (qb - qa)).min()
        fr, cm, lower = col.motion(qa, qb, clearance=True)
        assert fr == free
        if dense >= 0.0:
            # clearance mode: the true minimum lies in [lower, cm] and cm - lower <= tol; dense samples the
            # same motion, so its minimum is >= the true minimum >= lower and >= cm - tol. (Not for motions
            # that penetrate an obstacle: inside a box the distance is a depth estimate, not Lipschitz.)
            assert lower <= dense + 1e-12, (k, lower, dense)
            assert dense >= cm - tol - 1e-12 and cm - lower <= tol + 1e-12, (k, cm, lower, dense)
        if free:  # exact-safe: a motion judged free is free at every sample, with the margin
            assert dense >= margin - 1e-12
            verdicts["free"] += 1
        elif dense < margin:
            verdicts["confirmed"] += 1
        else:  # conservative: the bound could not prove it, so the true minimum is within tol of the margin
            assert lower < margin
            verdicts["conservative"] += 1
    # both outcomes occur, and conservative verdicts are the exception
    assert verdicts["free"] >= n // 10 and verdicts["confirmed"] >= n // 10, verdicts
    assert verdicts["conservative"] <= max(1, n // 20), verdicts


def test_batch_verdicts(model):
    obs = Obstacles(3, [[1.5, 0, 1.3]], [0.2], np.zeros((0, 3)), np.zeros((0, 3)))
    col = ArmCollision(model, obs)
    assert not col.free(np.zeros(6))  # the wrist sits in the sphere
    assert col.free(np.radians([90, 0, 0, 0, 0, 0]))
    v = col.motions_free(np.zeros((2, 6)) + np.radians([90, 0, 0, 0, 0, 0]), np.radians([[0, 0, 0, 0, 0, 0],
                                                                                       [120, 0, 0, 0, 0, 0]]))
    assert list(v) == [False, True]


def test_no_obstacles(model):
    col = ArmCollision(model, Obstacles.empty(3))
    assert col.free(np.zeros(6)) and col.motion(np.zeros(6), np.ones(6))[0]


def test_interval_speed_bound_against_dense_sampling(any_model, sized):
    """The per-interval speed bound V_c (geometry of the end samples, ``interval_speeds``) bounds the
    displacement of densely sampled points of every capsule segment, from both interval ends."""
    from armplan.robot.collision import axis_radii, capsule_arrays, interval_speeds, motion_rates, reach_radii
    from armplan.robot.kinematics import ChainArrays, fk_one

    m = any_model
    rng = np.random.default_rng(7)
    reach = np.ascontiguousarray(reach_radii(m))
    c = m.capsules
    link, p0, p1 = np.ascontiguousarray(c.link), np.ascontiguousarray(c.p0), np.ascontiguousarray(c.p1)
    ch = m.chain
    origins, axes, flange, base = (np.ascontiguousarray(x) for x in (ch.origins, ch.axes, ch.flange, np.eye(4)))
    chain = ChainArrays(origins, axes, flange, base, np.ascontiguousarray(ch.kinds))
    caps = capsule_arrays(m)
    nc = len(link)
    frames = np.empty((7, 4, 4))
    tt = np.linspace(0, 1, 5)[:, None]
    worst = 0.0
    for k in range(sized(60, 600)):
        qa, qb = m.to_urdf(m.random_configurations(2, 1000 + k))
        qb = qa + rng.uniform(0.05, 1.0) * (qb - qa)
        adq = np.abs(qb - qa)
        amov = np.empty((6, nc))
        motion_rates(adq, reach, link, amov)
        s0 = rng.uniform(0, 0.8)
        s1 = min(1.0, s0 + rng.choice([0.01, 0.05, 0.2, 1.0]))
        u = np.linspace(s0, s1, 201)
        pts = []
        for s in u:
            fk_one(qa + s * (qb - qa), chain, frames)
            t = np.where((link < 0)[:, None, None], base[None], frames[np.maximum(link, 0)])
            a = np.einsum("cij,cj->ci", t[:, :3, :3], p0) + t[:, :3, 3]
            b = np.einsum("cij,cj->ci", t[:, :3, :3], p1) + t[:, :3, 3]
            pts.append(a[:, None] + tt[None] * (b - a)[:, None])  # (C, 5, 3) points along each segment
        pts = np.array(pts)  # (U, C, 5, 3)
        r = []
        for s in (s0, s1):
            fk_one(qa + s * (qb - qa), chain, frames)
            rr = np.empty((6, nc))
            axis_radii(frames, chain, caps, rr, np.empty((6, 7)))
            r.append(rr)
        v = np.empty(nc)
        interval_speeds(adq, reach, amov, r[0], r[1], s1 - s0, v, caps)
        # the old global bound is never tighter than the new one
        assert np.all(v <= (adq[:, None] * reach).sum(0) + 1e-12)
        d0 = np.linalg.norm(pts - pts[0], axis=3).max(axis=2)  # (U, C) displacement from s0
        d1 = np.linalg.norm(pts - pts[-1], axis=3).max(axis=2)
        assert np.all(d0 <= v[None] * (u - s0)[:, None] + 1e-12)
        assert np.all(d1 <= v[None] * (s1 - u)[:, None] + 1e-12)
        with np.errstate(invalid="ignore", divide="ignore"):
            worst = max(worst, float(np.nanmax(d0[-1] / (v * (s1 - s0)))))
    assert 0.2 < worst <= 1.0  # not vacuous
