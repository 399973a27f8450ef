"""Arm objectives (length / time / joint) and the joint-space shortcut pass."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.planners import get
from armplan.problems import ArmProblem, DualLoopArmProblem, JointProblem, make_problem
from armplan.problems.objectives import JointTiming
from armplan.trajectory.bounds import rest_to_rest_time
from armplan.robot.collision import dense_path_clearance


def _reference_time(d: float, v: float, a: float) -> float:
    """Independent reference: the farthest a joint can go rest-to-rest in time ``T`` is ``a T^2 / 4`` (accelerate
    half the time, brake the other half) while the peak speed ``a T / 2`` stays below ``v``, else
    ``v T - v^2 / a``; the shortest time for ``d`` is found by bisection on that reach."""
    def reach(t: float) -> float:
        return a * t * t / 4 if a * t / 2 <= v else v * t - v * v / a
    lo, hi = 0.0, 1.0
    while reach(hi) < d:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if reach(mid) < d else (lo, mid)
    return hi


@pytest.mark.parametrize("d", [1e-3, 0.05, 0.3, 1.0, 3.0])
def test_rest_to_rest_time_matches_simulation(d):
    v, a = 2.0, 4.0
    assert rest_to_rest_time(np.zeros(1), np.array([d]), np.array([v]), np.array([a])) == pytest.approx(
        _reference_time(d, v, a), rel=1e-9)


def test_stop_to_stop_duration_is_sum_of_slowest_joints(model):
    tm = JointTiming(model)
    q = model.random_configurations(4, 3)
    seg = [rest_to_rest_time(a, b, tm.vel, tm.acc) for a, b in zip(q[:-1], q[1:])]
    assert tm.duration(q) == pytest.approx(sum(seg), rel=1e-12)
    assert tm.travel(q) == pytest.approx(float((np.abs(np.diff(q, axis=0)) / tm.vel).sum()), rel=1e-12)
    # removing a node never makes the stop-to-stop motion longer (subadditive segment costs)
    assert tm.duration(q[[0, 2, 3]]) <= tm.duration(q) + 1e-12


def test_objective_changes_only_the_length_term():
    base = ArmProblem("arm-seed")
    rng = np.random.default_rng(0)
    paths = base.start + (base.goal - base.start) * np.linspace(0, 1, 5)[None, :, None]
    paths = paths + rng.normal(scale=0.1, size=(12, 5, 3))
    paths[:, 0], paths[:, -1] = base.start, base.goal
    c0 = base.path_costs(paths)
    for obj in ("time", "joint"):
        pr = ArmProblem("arm-seed", objective=obj)
        c = pr.path_costs(paths)
        np.testing.assert_array_equal(c.colliding, c0.colliding)
        np.testing.assert_array_equal(c.violation, c0.violation)
        q = pr.configurations(paths.reshape(-1, 3))[0].reshape(12, 5, 6)
        np.testing.assert_allclose(c.length, pr.timing.measure(obj, q), rtol=1e-12)
        assert pr.describe()["objective"] == obj


def test_bad_objective_names_the_field():
    with pytest.raises(InputError, match="^objective: .*length, time, joint.*speed"):
        ArmProblem("arm-seed", objective="speed")
    with pytest.raises(InputError, match="^shortcut: "):
        ArmProblem("arm-seed", shortcut="yes")


def test_make_problem_objective_dual_is_the_dual_loop():
    assert isinstance(make_problem("arm-seed", objective="dual"), DualLoopArmProblem)
    assert make_problem("arm-seed", objective="time").objective == "time"
    with pytest.raises(InputError, match="objective: only for arm worlds"):
        make_problem("2d-dense", objective="time")


@pytest.mark.parametrize("space", ["cartesian", "joint"])
def test_shortcut_is_valid_never_worse_and_seeded(space):
    arm = ArmProblem("arm-workcell", objective="time", shortcut=True)
    prob = arm if space == "cartesian" else JointProblem(arm)
    name, kw = ("ccavoa", {"iterations": 60, "population": 20}) if space == "cartesian" else ("rrt_connect_joint", {})
    r = get(name, **kw).solve(prob, rng=3)
    assert r, r.message
    info = r.extras["shortcut"]
    assert info["after"] <= info["before"] + 1e-12 and info["objective"] == "time"
    q = np.asarray(r.joint_path, dtype=float)
    assert arm.timing.duration(q) == pytest.approx(info["after"], rel=1e-12)
    assert arm.validate_joint_path(q)
    best = dense_path_clearance(arm.robot, arm.world.obstacles, q, arm.frame)
    assert best >= arm.margin - 1e-3
    if space == "cartesian":
        np.testing.assert_allclose(arm.flange_positions(q), r.path, atol=1e-9)
        assert r.length == pytest.approx(arm.length(r.path), rel=1e-12) and r.nodes == len(r.path)
    r2 = get(name, **kw).solve(prob, rng=3)
    np.testing.assert_array_equal(np.asarray(r2.joint_path), q)


def test_shortcut_off_by_default_keeps_the_paper_pipeline():
    r = get("ccavoa", iterations=30, population=20).solve(ArmProblem("arm-seed"), rng=0)
    assert r and "shortcut" not in r.extras and r.extras["objective"] == "length"


def test_presets_paper_is_the_paper_and_cycle_time_plans_in_joint_space():
    from armplan.problems import ARM_PRESETS

    paper = make_problem("arm-seed", preset="paper")
    assert isinstance(paper, ArmProblem) and paper.objective == "length" and not paper.shortcut
    assert paper.describe() == ArmProblem("arm-seed").describe()
    ct = make_problem("arm-seed", preset="cycle-time")
    assert isinstance(ct, JointProblem) and ct.objective == "time" and ct.shortcut
    assert make_problem("arm-seed", preset="cycle-time", space="cartesian").objective == "time"
    assert set(ARM_PRESETS) == {"paper", "cycle-time"}
    with pytest.raises(InputError, match="^preset: "):
        make_problem("arm-seed", preset="fast")


def test_cli_preset_paper_reproduces_the_python_paper_plan(capsys):
    import json

    from armplan.cli import main

    assert main(["plan", "arm-seed", "--preset", "paper", "--iterations", "40", "--json", "--no-trajectory"]) == 0
    d = json.loads(capsys.readouterr().out)
    r = get("ccavoa", iterations=40).solve(ArmProblem("arm-seed"), rng=0)
    np.testing.assert_allclose(np.array(d["path"]) * 1e-3, r.path, atol=1e-12)
    assert main(["plan", "arm-seed", "--iterations", "40", "--json", "--no-trajectory"]) == 0
    c = json.loads(capsys.readouterr().out)
    assert c["success"] and len(c["joint_path"]) == c["nodes"] == len(c["path"])
    tm = ArmProblem("arm-seed").timing
    assert tm.duration(np.array(c["joint_path"])) < tm.duration(np.array(d["joint_path"]))
