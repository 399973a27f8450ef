"""execute(): the default timing, one corner per CNT, the branch-and-bound clearance, the URDF joint names.

References: the per-chord continuous check (every chord refined, no pruning) for the clearance; the
URDF file's own joint elements for the names; the proven CNT parallelogram of each corner for the blends.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from importlib import resources

import numpy as np
import pytest

import armplan
from armplan.trajectory import DEFAULT_TIMING, execute
from armplan.trajectory.execution import chain_clearance


@pytest.fixture(scope="module")
def planned():
    problem = armplan.make_problem("arm-workcell")
    result = armplan.planners.get("ccavoa", iterations=100).solve(problem, rng=0)
    assert result, result.message
    return problem, result


@pytest.fixture(scope="module")
def motion(planned):
    problem, result = planned
    return execute(problem, result)


def test_default_timing_is_time_optimal(motion):
    assert DEFAULT_TIMING == "time-optimal" and motion.timing == "time-optimal"
    assert type(motion.trajectory).__name__ == "TimeOptimalTrajectory"
    assert max(v for k, v in motion.trajectory.verification.items() if k != "gravity") <= 1.0 + 1e-9


def test_blends_stay_inside_their_proven_cnt_region(motion):
    """The time-optimal motion blends a corner only where the program says CNTn, at most n/200 of the
    shorter chord (the parallelogram corner_cnt proved free), and stops (FINE) everywhere else."""
    path = motion.trajectory.path
    Q = motion.waypoints
    keep = np.concatenate([[True], np.linalg.norm(np.diff(Q, axis=0), axis=1) > 1e-9])
    assert np.array_equal(path.waypoints, Q[keep])
    cnt = motion.cnt[keep]
    assert (cnt > 0).any(), "no blended corner to check"
    L = np.linalg.norm(np.diff(path.waypoints, axis=0), axis=1)
    for k, (corner, d) in enumerate(zip(path.corner, path.blend_size), start=1):
        if cnt[k] == 0:
            assert corner == "stop"
        elif corner == "blend":
            assert d <= cnt[k] / 200 * min(L[k - 1], L[k]) * (1 + 1e-12)
    assert np.array_equal(path.stops, cnt == 0)


def test_chain_clearance_equals_checking_every_chord(motion, planned):
    problem, _ = planned
    coll = problem.collision
    q = motion.samples.q
    q = q[np.concatenate([[True], np.any(np.diff(q, axis=0) != 0, axis=1)])]
    every = min(coll.motion(a, b, clearance=True)[2] for a, b in zip(q[:-1], q[1:]))
    fast = chain_clearance(coll, q)
    assert every - 1e-12 <= fast <= every + 1e-4  # the same bound, within the check's 0.1 mm tolerance
    assert fast == pytest.approx(motion.metrics.clearance_m, abs=1e-12)
    # a rigorous lower bound: never above the clearance of any configuration along the chords
    t = np.linspace(0, 1, 7)[:, None, None]
    dense = (q[:-1][None] + t * (q[1:] - q[:-1])[None]).reshape(-1, 6)
    assert fast <= coll.clearance(dense).min() + 1e-12
    assert chain_clearance(coll, q[:1]) == pytest.approx(float(coll.clearance(q[:1])[0]))


def test_ros_joint_names_default_to_the_urdf(motion):
    urdf = ET.fromstring((resources.files("armplan") / "models" / "fanuc_r2000ic_165f.urdf").read_text())
    names = [j.get("name") for j in urdf.iter("joint") if j.get("type") in ("revolute", "prismatic")]
    assert list(motion.joint_names) == names
    from armplan.export import to_ros_json

    assert to_ros_json(motion)["joint_names"] == names
    assert to_ros_json(motion, joint_names=[f"a{i}" for i in range(6)])["joint_names"] == [f"a{i}" for i in range(6)]


def test_paper_preset_keeps_the_quintic(capsys):
    import json

    from armplan.cli import main

    main(["plan", "arm-seed", "--preset", "paper", "--iterations", "60", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and d["trajectory"]["timing"] == "quintic"
    main(["plan", "arm-seed", "--planner", "rrt_connect_joint", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and d["trajectory"]["timing"] == "time-optimal"


def test_reachability_execution_matches_the_lp_one(planned, motion):
    """The default (O(N) reachability) execution against the session-3 LP timing on the same plan: a duration
    within a few per cent, every limit verified, and both recorded by name."""
    problem, result = planned
    old = execute(problem, result, timing="time-optimal-lp")
    assert old.timing == "time-optimal-lp"
    assert abs(motion.duration / old.duration - 1) < 0.04, (motion.duration, old.duration)
    for m in (motion, old):
        assert max(v for k, v in m.trajectory.verification.items() if k != "gravity") <= 1.0 + 1e-9
        assert not m.actuators.violations


#: a cycle_time plan on arm-seed (seed 1, session 4): one corner, blendable (CNT), where stopping is faster
_SEED_PATH = np.array([[1.840016, -0.362917, -0.518673, 1.03271, 1.079863, -4.443079],
                       [1.726214, -0.414225, -0.516813, 1.172939, 1.025573, -4.20054],
                       [0.325053, -0.212202, 1.155003, 0.662554, 0.787557, -1.519582]])


@pytest.mark.parametrize("which", ["seed-path", "workcell-plan"])
def test_execution_keeps_the_faster_of_blended_and_fine(which, planned, motion):
    """The kept motion is never slower than the stop-at-every-waypoint one (``blend="none"``, timed on its
    own); when that one was faster it *is* that motion (FINE everywhere) and says so; the exports follow."""
    from armplan.export import parse_ls, to_ls
    from armplan.trajectory import Execution, execute_joint_path
    from armplan.trajectory.execution import CORNERS

    if which == "seed-path":
        problem = armplan.make_problem("arm-seed")
        m = execute_joint_path(problem, _SEED_PATH)
        fine = execute_joint_path(problem, _SEED_PATH, blend="none")
        assert m.corners == "fine-faster"  # this path's one blendable corner costs time (measured, session 4)
    else:
        problem, result = planned
        m, fine = motion, execute(problem, result, blend="none")
    assert m.corners in CORNERS and fine.corners == "fine" and fine.alternative_duration_s is None
    assert m.duration <= fine.duration * (1 + 1e-9)
    if m.corners == "fine-faster":
        assert np.all(m.cnt == 0) and m.mode == "rest-to-rest"
        assert m.duration == pytest.approx(fine.duration, rel=1e-12)
        assert m.alternative_duration_s > m.duration
        assert set(parse_ls(to_ls(m)).terms) == {"FINE"}
    elif m.corners == "blended":
        assert np.any(m.cnt[1:-1] > 0)
        assert m.alternative_duration_s is None or m.alternative_duration_s >= m.duration
    back = Execution.from_dict(m.to_dict())
    assert back.corners == m.corners and back.alternative_duration_s == m.alternative_duration_s
