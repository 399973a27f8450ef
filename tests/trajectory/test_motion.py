"""Motion figures of an arm plan (bench columns) against direct recomputation."""
from __future__ import annotations

import numpy as np

from armplan import planners
from armplan.bench.stats import summarize
from armplan.problems import make_problem
from armplan.trajectory import time_optimal_trajectory
from armplan.trajectory.motion import motion_figures
from armplan.trajectory.path import chord_check
from armplan.world import load_world


def test_motion_figures_of_a_joint_plan():
    pr = make_problem(load_world("arm-seed"))
    res = planners.get("rrt_connect_joint").solve(pr, rng=0)
    assert res.success
    jp = np.asarray(res.joint_path)
    f = motion_figures(pr, jp, bound_s=1.0)
    tr = time_optimal_trajectory(jp, model=pr.robot, check=chord_check(pr))
    assert f.duration_s == tr.duration and f.ratio == tr.duration
    w = pr.world
    assert f.flange_travel_m >= np.linalg.norm(w.goal - w.start) - 1e-9
    assert np.all(f.joint_travel >= np.abs(jp[-1] - jp[0]) - 1e-9)
    assert f.clearance_m >= pr.margin - 1e-3  # sampled clearance of a checked motion
    assert 0 < f.jerk_ratio <= 1 + 1e-9
    d = f.to_dict()
    row = {"world": "arm-seed", "label": "x", "success": 1, "length": 1.0, "gap_pct": None, "nodes": 3,
           "raw_nodes": 3, "time_s": 0.1, "iterations": 1, "evaluations": 1, "extras": d}
    s = summarize([row])[0]
    assert s["duration_median_s"] == d["duration_s"] and s["duration_ratio_median"] == d["duration_ratio"]
