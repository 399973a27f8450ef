"""What one configuration sample of the verdict kernel costs, and its axis-distance part (docs/mbm.md, session 5).

Per configuration, CPU, on 2000 configurations of the start-goal line of the first problem of two
MotionBenchMaker scenarios: the whole ``fastcheck._sample``; the same with the axis distances from the group
centres (``coarse_axes``, session 6), and without the self pairs; forward kinematics + joint axes + the axis
distances of every capsule (the part only the tight speed bound needs); forward kinematics alone.

Usage::

    PYTHONPATH=src python benchmarks/sample_cost.py
"""
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mbm as B  # noqa: E402
from armplan.robot.collision import _axes_world, fk_fast, segment_axis_radii  # noqa: E402
from armplan.robot.fastcheck import _sample  # noqa: E402

@nb.njit
def axis_part(Q, chain, caps, grp, frames, aw, rg):
    nj = rg.shape[0]; rc = np.empty(nj)
    for qi in range(Q.shape[0]):
        fk_fast(Q[qi], chain, frames)
        _axes_world(frames, chain, aw)
        for g in range(grp.body.shape[0]):
            k = grp.body[g]; t = chain.base if k < 0 else frames[k]
            for j in range(nj): rg[j, g] = 0.0
            for i in range(grp.cap_start[g], grp.cap_start[g + 1]):
                c = grp.caps[i]
                segment_axis_radii(t, caps.p0[c], caps.p1[c], k, aw, rc)
                for j in range(nj):
                    if rc[j] > rg[j, g]: rg[j, g] = rc[j]

@nb.njit
def fk_only(Q, chain, frames):
    for qi in range(Q.shape[0]):
        fk_fast(Q[qi], chain, frames)

@nb.njit
def samples(Q, chain, caps, grp, obs, near, frames, gw, cw0, cw1, done, out, rg, aw, coarse=False):
    for qi in range(Q.shape[0]):
        _sample(Q[qi], chain, caps, grp, obs, near, frames, gw, cw0, cw1, done, out, rg, aw, coarse)

for c in B.mbm_cases(("bookshelf_small", "table_pick"), 1):
    p = c.build(); lim, chk = p.checker_arrays()
    chain, caps, grp, obs, reach, margin, near, flo, fhi = chk
    rng = np.random.default_rng(0)
    # configurations along the start -> goal line (near the shelves at the ends)
    s = rng.uniform(0, 1, 2000)[:, None]
    Q = np.ascontiguousarray(p.start + s * (p.goal - p.start))
    nj = chain.origins.shape[0]; ng = grp.body.shape[0]; nc = caps.link.shape[0]; ne = ng + grp.pair_a.shape[0]
    frames = np.empty((nj + 1, 4, 4)); gw = np.empty((ng, 3)); cw0 = np.empty((nc, 3)); cw1 = np.empty((nc, 3))
    done = np.empty(nc, np.bool_); out = np.empty(ne); rg = np.empty((nj, ng)); aw = np.empty((nj, 7))
    # the same groups without their self pairs: the obstacle part alone
    solo = grp._replace(pair_a=grp.pair_a[:0], pair_b=grp.pair_b[:0], pp_start=grp.pp_start[:1], pp=grp.pp[:0])
    args = (Q, chain, caps, grp, obs, near, frames, gw, cw0, cw1, done, out, rg, aw)
    print(c.scenario, f"{ng} groups, {len(grp.pair_a)} group pairs, {len(caps.pair_a)} capsule pairs")
    for f, args in 3 * (("sample", args), ("sample, coarse axes", args + (True,)),
                    ("sample, coarse axes, no self pairs", (Q, chain, caps, solo) + args[4:] + (True,)),
                    ("axis", (Q, chain, caps, grp, frames, aw, rg)), ("fk", (Q, chain, frames))):  # 3 rounds
        fn = {"axis": axis_part, "fk": fk_only}.get(f, samples)
        fn(*args); ts = []
        for r in range(5):
            t = time.process_time(); fn(*args); ts.append(time.process_time() - t)
        print(c.scenario, f, f"{1e6 * np.median(ts) / len(Q):.2f} us per configuration")
