"""`armplan bench` plans arm worlds as `armplan plan` does (the cycle-time preset), with `--preset paper`
beside it; worlds with joint-space ends run; the obstacle-free bound of two given configurations is the
hand-derived rest-to-rest time (units: rad, s)."""
from __future__ import annotations

import json

import numpy as np

from armplan.bench import run_campaign
from armplan.problems import make_problem
from armplan.trajectory.bounds import world_duration_bound

from cli_helpers import run_cli


def _rest_to_rest(d: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    # trapezoid (cruise at v) when the distance allows it, else triangle: t = d/v + v/a or 2 sqrt(d/a)
    t = np.where(d >= v * v / a, d / v + v / a, 2.0 * np.sqrt(d / a))
    return float(t.max())


def test_bound_of_two_given_configurations_is_the_rest_to_rest_time():
    p = make_problem("arm-workcell", preset="cycle-time")
    m = p.robot
    qs = m.mid.copy()
    qg = qs + np.array([0.9, -0.3, 0.4, 1.7, -0.2, 0.05])
    from armplan.problems import ArmProblem

    arm = ArmProblem(p.world, start_q=qs, goal_q=qg)
    b = world_duration_bound(arm)
    ref = _rest_to_rest(np.abs(qg - qs), np.asarray(m.velocity), np.asarray(m.acceleration))
    assert abs(b.duration_s - ref) <= 1e-12 * ref
    assert np.array_equal(b.q_start, qs) and np.array_equal(b.q_goal, qg)


def test_bench_runs_a_world_with_joint_ends_and_keeps_the_paper_preset_apart():
    c = run_campaign(["arm-cell", "arm-seed"], ["rrt_connect_joint"], 1, jobs=1)
    rows = {r["world"]: r for r in c.store.rows()}
    assert set(rows) == {"arm-cell", "arm-seed"} and all(r["success"] for r in rows.values())
    ex = rows["arm-cell"]["extras"]  # decoded by the store
    assert ex["bound_s"] > 0 and ex["duration_s"] >= ex["bound_s"]
    paper = run_campaign(["arm-cell", "arm-seed"], ["rrt_connect_joint"], 1, jobs=1, preset="paper")
    assert [r["world"] for r in paper.store.rows()] == ["arm-seed (paper)"]
    assert paper.skipped and paper.skipped[0][0] == "arm-cell (paper)" and "joint" in paper.skipped[0][2]


def test_bench_cli_preset_option(capsys):
    code, out, err = run_cli(capsys, "bench", "arm-cell", "--planners", "rrt_connect_joint", "--runs", "1",
                             "--jobs", "1", "--preset", "paper", "--format", "json")
    assert code == 2 and "preset paper" in err
    code, out, err = run_cli(capsys, "bench", "arm-seed", "--planners", "rrt_connect_joint", "--runs", "1",
                             "--jobs", "1", "--preset", "paper", "--format", "json")
    assert code == 0, err
    assert "arm-seed (paper)" in out


def test_problem_keys_reach_every_world_and_name_the_rows():
    c = run_campaign(["arm-seed"], ["rrt_connect_joint"], 1, jobs=1, problem_params={"margin": 0.0})
    (row,) = c.store.rows()
    assert row["world"] == "arm-seed (margin=0.0)" and row["success"]
    from armplan.bench.campaign import _problem

    assert _problem("arm-seed", "cycle-time", (("margin", 0.0),)).arm.margin == 0.0


def test_bench_cli_problem_set(capsys):
    code, out, err = run_cli(capsys, "bench", "arm-seed", "--planners", "rrt_connect_joint", "--runs", "1",
                             "--jobs", "1", "--set", "problem.margin=0", "--format", "json")
    assert code == 0, err
    assert "arm-seed (margin=0)" in out
    code, _, err = run_cli(capsys, "bench", "arm-seed", "--planners", "rrt_connect_joint", "--runs", "1",
                           "--jobs", "1", "--set", "problem.bogus=1")
    assert code == 2 and "bogus" in err and len(err.strip().splitlines()) == 1
