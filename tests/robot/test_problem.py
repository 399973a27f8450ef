import numpy as np
import pytest

from armplan.result import Status
from armplan.robot.problem import ArmProblem
from armplan.world import load_world, world_from_dict


@pytest.fixture(scope="module")
def seed():
    return ArmProblem("arm-seed")


@pytest.fixture(scope="module")
def workcell():
    return ArmProblem("arm-workcell")


def test_endpoints_reachable_and_free(seed, workcell):
    for pr in (seed, workcell):
        assert pr.check_endpoints() is None
        assert pr.points_free(np.stack([pr.start, pr.goal])).all()
        q, code, _, clr = pr.configurations(np.stack([pr.start, pr.goal]))
        assert (code == 0).all() and (clr >= pr.margin).all() and pr.robot.within_limits(q).all()


def test_straight_line_of_arm_seed_collides(seed):
    assert not seed.segments_free(seed.start[None], seed.goal[None])[0]
    c = seed.path_costs(np.stack([seed.start, seed.goal])[None])
    assert c.colliding[0] and c.violation[0] > 0


def test_reference_path_of_workcell(workcell):
    ref = workcell.world.reference_path
    v = workcell.validate(ref)
    fin = workcell.finalize(ref)
    # reported in the docs: the published path (flange only) brings the arm into the margin / obstacles
    assert isinstance(fin["clearance_m"], float) and len(fin["joint_path"]) == len(ref)
    assert v.valid == (fin["clearance_m"] >= workcell.margin - 1e-4) or not v.valid


def test_unreachable_goal_gives_invalid_goal():
    w = load_world("arm-seed")
    d = {"format": "armplan-world/1", "name": "far", "units": "m", "robot": "fanuc_r2000ic_165f",
         "bounds": {"lower": [-5, -5, -1], "upper": [5, 5, 5]}, "start": w.start.tolist(), "goal": [4.0, 0, 0.5],
         "obstacles": []}
    pr = ArmProblem(world_from_dict(d))
    status, msg = pr.check_endpoints()
    assert status == Status.INVALID_GOAL and "out of reach" in msg and "beyond the flange reach" in msg


def test_colliding_start_gives_invalid_start():
    d = {"format": "armplan-world/1", "name": "blocked", "units": "m", "robot": "fanuc_r2000ic_165f",
         "bounds": {"lower": [-3, -3, -1], "upper": [3, 3, 3]}, "start": [1.5, 0, 0.0], "goal": [1.5, 0.5, 0.0],
         "obstacles": [{"type": "box", "center": [1.5, 0, 1.0], "size": [4, 4, 1.6]}]}
    pr = ArmProblem(world_from_dict(d))
    status, msg = pr.check_endpoints()
    assert status == Status.INVALID_START and "collides" in msg


def test_path_costs_batch_and_consistency(seed):
    rng = np.random.default_rng(0)
    base = seed.start + (seed.goal - seed.start) * np.linspace(0, 1, 8)[None, :, None]
    paths = base + rng.normal(scale=0.2, size=(20, 8, 3))
    paths[:, 0], paths[:, -1] = seed.start, seed.goal
    c = seed.path_costs(paths)
    assert c.length.shape == c.violation.shape == c.colliding.shape == (20,)
    assert np.all((c.violation > 0) == c.colliding)
    # a path judged valid by the rigorous check must not be judged colliding at the waypoints
    for p in paths:
        if seed.validate(p):
            assert seed.points_free(p).all()


def test_ik_is_a_function_of_position(seed):
    rng = np.random.default_rng(1)
    p = rng.uniform(seed.lower, seed.upper, size=(200, 3))
    q1 = seed.configurations(p)[0]
    q2 = seed.configurations(p[::-1].copy())[0][::-1]
    assert np.array_equal(q1, q2)


def test_finalize_joint_path(workcell):
    # a simple valid detour through the waypoints' neighbourhood: start, high point, goal
    mid = np.array([1.9, 0.0, 0.6])
    path = np.stack([workcell.start, mid, workcell.goal])
    if workcell.validate(path):
        f = workcell.finalize(path)
        q = np.array(f["joint_path"])
        assert q.shape == (3, 6) and f["clearance_m"] >= workcell.margin - 1e-4
        assert f["robot"] == "fanuc_r2000ic_165f"
