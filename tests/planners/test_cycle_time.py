"""The cycle-time planner (the default arm plan) and its pieces: line times, free end configurations, free ends.

References: the time-optimal, jerk-limited timing of :mod:`armplan.trajectory.topp` (an LP in the phase
plane, checked against toppra in tests/trajectory) for the closed-form line times; forward kinematics and
the independent numpy dense check (:func:`dense_path_clearance`) for the plans and the end configurations.
"""
from __future__ import annotations

import functools

import numpy as np
import pytest

from armplan import planners
from armplan.planners import _cycle_kernels as ck
from armplan.problems import JointProblem, make_problem
from armplan.problems.ends import end_configurations
from armplan.robot.collision import dense_path_clearance
from armplan.robot.model import load_robot
from armplan.trajectory import time_optimal_trajectory
from armplan.trajectory.bounds import double_s_time, line_time
from armplan.world import load_world, world_from_dict

MODEL = load_robot(None)
V, A, J = MODEL.velocity, MODEL.acceleration, MODEL.jerk


def test_double_s_closed_forms():
    v, a, j = 2.0, 4.0, 16.0
    # long move: jerk ramps reach a, cruise at v: T = d / v + v / a + a / j
    assert double_s_time(10.0, v, a, j) == pytest.approx(10.0 / v + v / a + a / j)
    # tiny move: pure jerk profile, d = 2 j tj^3, T = 4 tj
    d = 1e-3
    assert double_s_time(d, v, a, j) == pytest.approx(4.0 * (d / (2.0 * j)) ** (1 / 3))
    assert double_s_time(0.0, v, a, j) == 0.0
    # increasing in d, and continuous at the case boundaries (a reached; v reached)
    ds = np.linspace(1e-4, 3.0, 3000)
    assert np.all(np.diff(double_s_time(ds, v, a, j)) > 0)
    for edge in (2 * a ** 3 / j ** 2, v * (a / j + v / a)):
        lo, hi = double_s_time(edge * (1 - 1e-9), v, a, j), double_s_time(edge * (1 + 1e-9), v, a, j)
        assert hi == pytest.approx(lo, rel=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_line_time_matches_the_time_optimal_timing(seed):
    rng = np.random.default_rng(seed)
    qa = MODEL.random_configurations(1, rng)[0]
    qb = qa + rng.uniform(-1.0, 1.0, 6) * [1.2, 0.5, 0.6, 2.0, 1.5, 2.5]
    qb = np.clip(qb, MODEL.lower + 0.01, MODEL.upper - 0.01)
    tr = time_optimal_trajectory(np.stack([qa, qb]), model=MODEL, torque=False)
    lt = float(line_time(qa, qb, V, A, J, headroom=0.01))
    # the LP timing is within a few per cent of the closed-form optimum, and never faster than it
    assert lt * 0.999 <= tr.duration <= lt * 1.03


def _paths_with_edge_cases(rng: np.random.Generator, n: int, m: int) -> np.ndarray:
    q = MODEL.random_configurations(n * m, rng).reshape(n, m, 6)
    q[: n // 8, 1] = q[: n // 8, 0]                      # a zero move
    q[n // 8: n // 4, :, 2] = q[n // 8: n // 4, :1, 2]    # a joint that never moves
    q[n // 4: n // 2, 1:] = q[n // 4: n // 2, :1] + 1e-3 * (q[n // 4: n // 2, 1:] - q[n // 4: n // 2, :1])  # tiny
    return q


@pytest.mark.parametrize("m", [2, 3, 5, 9, 14])
def test_compiled_line_and_path_times_equal_the_numpy_reference_bit_for_bit(m):
    rng = np.random.default_rng(m)
    q = _paths_with_edge_cases(rng, 160, m)
    qa, qb = np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])
    args = (np.asarray(V, float), np.asarray(A, float), np.asarray(J, float), 0.01)
    np.testing.assert_array_equal(ck.line_times_numba(qa, qb, *args), ck.line_times_numpy(qa, qb, *args))
    for gain in (0.0, 0.35, 1.0):
        np.testing.assert_array_equal(ck.path_times_numba(q, *args, gain), ck.path_times_numpy(q, *args, gain))
    # and the reference is the closed form: the stop-to-stop sum of line times, minus the blend credit
    stop = line_time(q[:, :-1], q[:, 1:], V, A, J, 0.01).sum(axis=1)
    np.testing.assert_allclose(ck.path_times_numpy(q, *args, 0.0), stop, rtol=1e-12)
    assert np.all(ck.path_times_numpy(q, *args, 1.0) <= stop + 1e-12)


def test_numpy_backend_plans_the_same_path():
    jp = make_problem("arm-seed", preset="cycle-time")
    a = planners.get("cycle_time").with_params(backend="numba").solve(jp, rng=3)
    b = planners.get("cycle_time").with_params(backend="numpy").solve(jp, rng=3)
    assert a.success and b.success
    np.testing.assert_array_equal(a.path, b.path)


def test_work_budget_returns_the_best_path_so_far_and_is_counted_not_timed():
    jp = make_problem("arm-workcell", preset="cycle-time")
    full = planners.get("cycle_time").with_params(work=10**9).solve(jp, rng=1)
    cut = planners.get("cycle_time").with_params(work=300).solve(jp, rng=1)
    assert full.success and cut.success and jp.validate(np.asarray(cut.path))
    # the first path is never cut; after it, no restart begins once the budget is spent
    assert cut.extras["restarts"] <= full.extras["restarts"]
    assert cut.extras["motion_checks"] < full.extras["motion_checks"]
    again = planners.get("cycle_time").with_params(work=300).solve(jp, rng=1)
    np.testing.assert_array_equal(again.path, cut.path)


@functools.lru_cache(maxsize=None)
def _plan(world: str, name: str, seed: int = 0):
    jp = make_problem(world, preset="cycle-time")
    return jp, planners.get(name).solve(jp, rng=seed)


def test_cycle_time_plan_is_valid_under_the_independent_check_and_beats_joint_rrt_connect():
    jp, res = _plan("arm-seed", "cycle_time")
    assert res.success, res.message
    arm = jp.arm
    q = np.asarray(res.path, dtype=float)
    fl = arm.flange_positions(q)
    np.testing.assert_allclose(fl[[0, -1]], [arm.start, arm.goal], atol=1e-6)
    assert arm.robot.within_limits(q).all()
    assert dense_path_clearance(arm.robot, arm.world.obstacles, q, arm.frame) >= arm.margin - 1e-3
    # same seed, same path
    again = planners.get("cycle_time").solve(make_problem("arm-seed", preset="cycle-time"), rng=0)
    np.testing.assert_array_equal(again.path, res.path)
    # the stop-to-stop jerk-limited duration it ranks by is below the joint-space RRT-Connect's (seed 0)
    _, rrt = _plan("arm-seed", "rrt_connect_joint")

    def s2s(path):
        p = np.asarray(path, dtype=float)
        return float(line_time(p[:-1], p[1:], V, A, J, 0.01).sum())

    assert s2s(res.path) < s2s(rrt.path)


def test_free_world_gives_the_direct_move_of_the_fastest_pair():
    w = load_world("arm-seed")
    mm = lambda x: [float(v) * 1e3 for v in x]  # noqa: E731 - the world file's units
    free = world_from_dict({"format": "armplan-world/1", "name": "free", "units": "mm", "robot": w.robot,
                            "frame": w.frame, "bounds": {"lower": mm(w.lower), "upper": mm(w.upper)},
                            "start": mm(w.start), "goal": mm(w.goal), "obstacles": []})
    jp = make_problem(free, preset="cycle-time")
    res = planners.get("cycle_time").solve(jp, rng=0)
    assert res.success and res.nodes == 2 and res.extras["found_by"] == "direct"
    assert res.extras["stop_to_stop_s"] == pytest.approx(res.extras["best_line_s"])


def test_end_configurations_reach_the_points_are_free_and_include_the_ik_choice():
    arm = make_problem("arm-workcell")
    sets = end_configurations(arm, 32, 0)
    own = arm.configurations(np.stack([arm.start, arm.goal]))[0]
    for k, p in enumerate((arm.start, arm.goal)):
        q = sets[k]
        assert len(q) > 8
        np.testing.assert_allclose(arm.flange_positions(q), np.broadcast_to(p, (len(q), 3)), atol=1e-6)
        assert arm.robot.within_limits(q).all()
        assert (arm.robot_clearance(q) >= arm.margin).all()
        assert np.abs(q - own[k]).max(axis=1).min() < 1e-9
        # other turns of J4 / J6 are separate configurations
        assert (np.abs(q[:, [3, 5]]) > np.pi).any()


def test_free_ends_accept_another_configuration_and_reject_another_point():
    jp = make_problem("arm-seed", preset="cycle-time")
    assert isinstance(jp, JointProblem) and jp.ends == "free"
    _, res = _plan("arm-seed", "cycle_time")
    q = np.asarray(res.path, dtype=float)
    assert jp.validate(q)
    fixed = JointProblem(jp.arm)  # ends="ik": only the IK's own pair
    if np.abs(q[0] - fixed.start).max() > 1e-9:
        assert not fixed.validate(q)
    moved = q.copy()
    moved[0, 0] += 0.05  # the flange leaves the start point
    assert not jp.validate(moved)


def test_cli_default_arm_plan_is_the_cycle_time_planner(capsys):
    import json

    from armplan.cli import main

    assert main(["plan", "arm-seed", "--json", "--no-trajectory"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and d["planner"] == "cycle_time"


def test_candidate_check_modes_both_give_valid_plans_and_the_choice_is_checked():
    from armplan.errors import InputError

    jp = make_problem("arm-workcell", preset="cycle-time")
    arm = jp.arm
    for mode in ("rigorous", "kernel"):
        res = planners.get("cycle_time").with_params(candidate_check=mode).solve(jp, rng=0)
        assert res.success, (mode, res.message)
        q = np.asarray(res.path, dtype=float)
        assert jp.validate(q)
        assert dense_path_clearance(arm.robot, arm.world.obstacles, q, arm.frame) >= arm.margin - 1e-3
    with pytest.raises(InputError, match="candidate_check"):
        planners.get("cycle_time").with_params(candidate_check="sometimes")


def test_compiled_rrt_connect_takes_over_when_the_restarts_find_nothing():
    # MotionBenchMaker's Fetch: the seeded restarts' 2,000 extensions each found no path where the compiled
    # RRT-Connect (large budgets) does; here the restarts are starved (5 extensions, no two-segment search) on a
    # world whose straight line is blocked, so only the compiled search can find the path
    jp = make_problem("arm-workcell", preset="cycle-time")
    starved = dict(extensions=5, vias=0, restarts=1, max_restarts=2, direct_checks=1)
    res = planners.get("cycle_time").with_params(**starved).solve(jp, rng=0)
    assert res.success and res.extras["found_by"] == "compiled rrt-connect", res.extras.get("found_by")
    q = np.asarray(res.path, dtype=float)
    assert jp.validate(q)
    arm = jp.arm
    assert dense_path_clearance(arm.robot, arm.world.obstacles, q, arm.frame) >= arm.margin - 1e-3
    again = planners.get("cycle_time").with_params(**starved).solve(jp, rng=0)
    np.testing.assert_array_equal(again.path, res.path)
