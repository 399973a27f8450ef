"""Motion figures of an arm plan (bench columns): the executed motion, against direct recomputation."""
from __future__ import annotations

import numpy as np

from armplan import planners
from armplan.bench.stats import summarize
from armplan.problems import make_problem
from armplan.trajectory import execute_joint_path
from armplan.trajectory.motion import motion_figures
from armplan.world import load_world


def test_motion_figures_are_the_executed_motion():
    pr = make_problem(load_world("arm-seed"))
    res = planners.get("rrt_connect_joint").solve(pr, rng=0)
    assert res.success
    jp = np.asarray(res.joint_path)
    f = motion_figures(pr, jp, bound_s=1.0)
    ex = execute_joint_path(pr, jp)
    # the figures are those of execute()'s motion (what every export writes) ...
    assert f.duration_s == ex.duration and f.ratio == ex.duration
    assert f.corners == ex.corners and f.mode == ex.mode and f.timing == ex.timing == "time-optimal"
    # (not a timing of the raw joint path: smoothing, the proven CNT sizes and the FINE choice change it; on this
    # plan the raw timing blends a corner execute() may not, 2.09 s vs 2.34 s, session 4)
    # independent recomputation on the execution's own samples and a 1 ms resampling of its trajectory
    s = ex.samples
    fl = pr.flange_positions(s.q)
    assert f.flange_travel_m == np.linalg.norm(np.diff(fl, axis=0), axis=1).sum()
    np.testing.assert_allclose(f.joint_travel, np.abs(np.diff(s.q, axis=0)).sum(axis=0), rtol=1e-12)
    w = pr.world
    assert f.flange_travel_m >= np.linalg.norm(w.goal - w.start) - 1e-9
    assert np.all(f.joint_travel >= np.abs(jp[-1] - jp[0]) - 1e-9)
    dense = ex.trajectory.sample_uniform(1e-3)
    peak_dense = np.abs(dense.jerk).max(axis=0)
    assert np.all(f.peak_jerk <= peak_dense + 1e-9) and 0 < f.jerk_ratio <= 1 + 1e-9
    # the rigorous chain clearance lies below every sampled clearance and above the planning margin
    sampled = float(pr.collision.clearance(dense.q).min())
    assert pr.margin - 1e-3 <= f.clearance_m <= sampled + 1e-12
    d = f.to_dict()
    row = {"world": "arm-seed", "label": "x", "success": 1, "length": 1.0, "gap_pct": None, "nodes": 3,
           "raw_nodes": 3, "time_s": 0.1, "iterations": 1, "evaluations": 1, "extras": d}
    s = summarize([row])[0]
    assert s["duration_median_s"] == d["duration_s"] and s["duration_ratio_median"] == d["duration_ratio"]
